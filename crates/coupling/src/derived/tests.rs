//! The derived quantities against the presets and against what a build allocates.

use super::*;
use crate::Simulation;
use crate::scene::*;

fn tube_like(lattice: bool) -> Scene {
    Scene {
        name: "small".into(),
        description: String::new(),
        domain: Domain {
            width: 0.003,
            height: 0.004,
            thickness: 1.0,
            x_edges: EdgePair::Wall,
            y_edges: EdgePair::Wall,
            inflow: None,
            outflow: None,
        },
        fluid: Fluid::default(),
        environment: Environment::default(),
        lattice: lattice.then_some(LatticeSection {
            spacing: 1e-4,
            dt: 2e-4,
            tau: 0.56,
            collision: Operator::Trt,
            trt_magic: 0.1875,
            tau_minus_max: 10.0,
            mrt_bulk_rate: 1.0,
            gravity_in_fluid: false,
            mach_limit: 0.3,
            streaming: Default::default(),
            storage: Default::default(),
        }),
        ibm: Ibm::default(),
        coupling: Coupling::default(),
        dem: None,
        grain: vec![],
        packing: None,
        bonds: None,
        capillary: Capillary::default(),
        bubble: vec![BubbleEntry {
            x: 0.0015,
            y: 0.0015,
            radius: 5e-4,
            density: 100.0,
            drive: DriveKind::VerticalVelocity,
            drive_value: 0.01,
            drive_ramp: 0.0,
        }],
        run: Run {
            end_time: 1e-2,
            output_interval: 10,
            snapshot_times: vec![],
            dt: if lattice { None } else { Some(1e-4) },
        },
        output: Default::default(),
    }
}

/// h = 0.1 mm, Δt = 0.2 ms, τ = 0.56: ν = 0.02 h²/Δt = 1e-6 m²/s, the fluid's.
#[test]
fn viscosity_mach_and_reynolds_of_a_small_scene() {
    let d = derived(&tube_like(true));
    let nu = d.nu_si.unwrap();
    assert!((nu / 1e-6 - 1.0).abs() < 1e-12, "{nu}");
    assert!(d.viscosity_mismatch.unwrap().abs() < 1e-12);
    assert!((d.tau_for_fluid.unwrap() - 0.56).abs() < 1e-12);
    // u = 0.01 m/s is 0.02 h/Δt: Ma = 0.02 √3, Re_h = 0.02/0.02 = 1.
    assert!((d.mach.unwrap() - 0.02 * 3f64.sqrt()).abs() < 1e-12);
    assert!((d.grid_reynolds.unwrap() - 1.0).abs() < 1e-12);
    assert_eq!(d.steps, 50);
    assert_eq!(d.cell_updates, 30.0 * 40.0 * 50.0);
    assert_eq!(d.hydrostatic_density_contrast, None);
    // 2π · 5 h at 1 h: 32 markers.
    assert_eq!(d.markers, Some(32));
}

/// The memory `derived` counts is what the simulation's lattice, buffers and immersed
/// boundary hold.
#[test]
fn memory_matches_the_buffers_the_build_allocates() {
    let scene = tube_like(true);
    let d = derived(&scene);
    let sim = Simulation::from_scene(&scene).unwrap();
    let fluid = sim.fluid().unwrap();
    let l = &fluid.lattice;
    let f64s = size_of::<f64>();
    // The population arrays the lattice holds (one, in place).
    assert_eq!(d.memory.populations_bytes, l.population_bytes());
    let (fx, fy) = l.force_field();
    assert_eq!(d.memory.force_field_bytes, (fx.len() + fy.len()) * f64s);
    assert_eq!(d.memory.solid_mask_bytes, l.solid_mask().len());
    let b = &fluid.buffers;
    assert_eq!(
        d.memory.moment_buffers_bytes,
        (b.rho.len() + b.ux.len() + b.uy.len()) * f64s
    );
    let immersed = fluid.immersed.as_ref().unwrap();
    assert_eq!(d.markers, Some(immersed.ibm.markers().x.len()));
    let correction = immersed.correction.as_ref().unwrap();
    let fields = correction.ux.len() + correction.uy.len();
    let fields = fields + correction.fx.len() + correction.fy.len();
    assert_eq!(d.memory.ibm_cells_bytes, (2 * 2 * l.len() + fields) * f64s);
    assert_eq!(d.memory_bytes, d.memory.total_bytes());
    assert!(d.memory_bytes > 30 * 40 * 200);
}

/// Without a lattice nothing fluid is derived and nothing fluid is allocated.
#[test]
fn no_lattice_no_fluid_quantities() {
    let d = derived(&tube_like(false));
    assert_eq!((d.nu_si, d.mach, d.markers), (None, None, None));
    assert_eq!(d.cell_updates, 0.0);
    // Only the small state of the bodies: no per-cell buffer.
    assert_eq!(d.memory_bytes, d.memory.small_state_bytes);
    assert_eq!(d.memory.populations_bytes + d.memory.ibm_cells_bytes, 0);
}
