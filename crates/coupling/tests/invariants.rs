//! Invariants of the coupled step with rigid disks, in lattice units (h = Δt = ρ = b = 1, so
//! SI and lattice values coincide).

use ebullition_coupling::scene::*;
use ebullition_coupling::*;
use ebullition_ibm::{DeltaKernel, Forcing, IbmConfig};
use glam::DVec2;

/// A scene of `n` × `n` cells at relaxation time `tau`, in lattice units.
fn lattice_box(n: usize, tau: f64, edges: EdgePair) -> Scene {
    let mut scene = Scene::new("box", Domain::new(n as f64, n as f64), Run::new(1e9))
        .with_lattice(LatticeSection::new(1.0, 1.0, tau));
    scene.domain.x_edges = edges;
    scene.domain.y_edges = edges;
    scene.fluid.density = 1.0;
    scene.fluid.viscosity = (tau - 0.5) / 3.0;
    scene.environment.gravity = 0.0;
    scene
}

/// In a periodic box the fluid's momentum changes by exactly minus the impulse the markers give
/// the body, step by step (Newton's third law through the force field).
#[test]
fn impulse_to_the_fluid_is_minus_the_impulse_to_the_body() {
    for forcing in [
        Forcing::Passes { passes: 3 },
        Forcing::Implicit {
            tolerance: 1e-6,
            reference_speed: 0.02,
            max_iterations: 200,
        },
    ] {
        let motion = Motion::Prescribed {
            velocity: DVec2::new(0.02, -0.01),
            angular_velocity: 1e-3,
        };
        let disk = RigidDisk::new(DVec2::new(20.3, 19.6), 6.0, 1.0).with_motion(motion);
        let config = IbmConfig {
            kernel: DeltaKernel::Roma3,
            forcing,
            thickness_lattice: 1.0,
        };
        let mut sim = Simulation::builder(&lattice_box(40, 0.7, EdgePair::Periodic))
            .rigid_disks(vec![disk])
            .ibm_config(config)
            .build()
            .unwrap();
        let p0 = sim.fluid_momentum_si().unwrap();
        let mut impulse = DVec2::ZERO;
        for _ in 0..50 {
            sim.step().unwrap();
            let d = sim.rigid_disk_records()[0];
            impulse += DVec2::new(d.fx_markers, d.fy_markers);
        }
        let fluid = sim.fluid_momentum_si().unwrap() - p0;
        // Round-off of 1600 cells × 50 steps on momenta of order 1e-1.
        assert!(
            (fluid + impulse).length() < 1e-10 * impulse.length().max(1e-3),
            "{forcing:?}: fluid {fluid:?} body {impulse:?}"
        );
        assert!(impulse.length() > 0.0);
    }
}

/// A scene without bodies costs nothing but the fluid step: no immersed boundary is built.
#[test]
fn a_scene_without_bodies_steps_the_fluid() {
    let mut sim = Simulation::from_scene(&lattice_box(16, 0.8, EdgePair::Periodic)).unwrap();
    sim.initialise_flow(&[0.01; 256], &[0.0; 256]).unwrap();
    sim.step().unwrap();
    assert!(sim.forcing_report().is_none());
    assert_eq!(sim.step_count(), 1);
    let p = sim.fluid_momentum_si().unwrap();
    approx::assert_abs_diff_eq!(p.x, 0.01 * 256.0, epsilon = 1e-12);
}

/// A disk placed outside the lattice is refused, naming the body.
#[test]
fn body_outside_the_lattice_is_named() {
    let disks = vec![
        RigidDisk::new(DVec2::new(8.0, 8.0), 3.0, 1.0),
        RigidDisk::new(DVec2::new(30.0, 8.0), 3.0, 1.0),
    ];
    let err = Simulation::builder(&lattice_box(16, 0.8, EdgePair::Wall))
        .rigid_disks(disks)
        .build()
        .unwrap_err();
    assert!(err.to_string().contains("body 1"), "{err}");
}
