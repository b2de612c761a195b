//! Grains on partially saturated cells (`[coupling] grains = "psm"`): the impulse balance of
//! fluid, grains and a bubble whose markers overlap grain cells, restart and thread count.

use super::common::*;
use crate::checkpoint::Checkpoint;
use crate::scene::*;
use crate::{InternalFluidTerm, LoadFilter, Simulation};
use glam::DVec2;

/// A periodic box of 40 × 40 cells (0.2 mm) with a bubble of 7.5 cells driven up at 0.05 m/s
/// and two quartz grains of 5 cells on partially saturated cells, κ = 1, 0.4 cells from the
/// bubble's surface (above and to the right): the bubble's Roma-3 stencils (reach 1.5 cells)
/// overlap the grains' cells, while the bodies stay out of contact over the test.
fn bubble_beside_grains() -> Scene {
    let h = 2.0e-4;
    let l = 40.0 * h;
    let mut s = empty("psm-overlap", l, l);
    s.domain.x_edges = EdgePair::Periodic;
    s.domain.y_edges = EdgePair::Periodic;
    s.lattice = Some(lattice(h, 4.0e-5, 0.503));
    s.environment.gravity = 0.0;
    s.ibm.hydraulic_radius_factor = 1.0;
    s.ibm.virtual_mass = 0.0;
    s.coupling.grains = GrainCoupling::Psm;
    s.dem = Some(sand_dem());
    let (xb, yb, rb, rg, gap) = (0.5 * l, 0.4 * l, 1.5e-3, 1.0e-3, 0.4 * h);
    s.bubble = vec![BubbleEntry {
        drive: DriveKind::VerticalVelocity,
        drive_value: 0.05,
        ..bubble(xb, yb, rb)
    }];
    let d = rb + rg + gap;
    s.grain = vec![Grain::new(xb, yb + d, rg), Grain::new(xb + d, yb, rg)];
    s
}

/// Step by step, the fluid's momentum changes by minus what the bubble's markers took (its raw
/// reaction and implicit share, within the step) and minus what the grains' cells exchanged
/// (in the same collision); each grain receives that exchange over the next step's sub-cycle,
/// so its momentum changes by exactly the exchange of the step before. Periodic box, no
/// gravity, no virtual mass, no internal-fluid term: nothing else moves momentum.
#[test]
fn fluid_grains_and_bubble_close_their_impulse_to_round_off() {
    let scene = bubble_beside_grains();
    let mut sim = Simulation::builder(&scene)
        .internal_term(InternalFluidTerm::Omitted)
        .build()
        .unwrap();
    sim.set_load_filter(LoadFilter::None);
    let units = *sim.units();
    let dt = sim.dt_s();
    let grain_momentum = |sim: &Simulation| -> Vec<DVec2> {
        let p = sim.grains().unwrap().dem.particles();
        (0..p.len()).map(|k| p.mass[k] * p.velocity[k]).collect()
    };
    let mut p_fluid = sim.fluid_momentum_si().unwrap();
    let mut p_grains = grain_momentum(&sim);
    let mut exchange_before: Option<Vec<DVec2>> = None;
    let mut held_before: Vec<DVec2> = Vec::new();
    let mut overlap = false;
    let mut biggest = 0.0f64;
    for n in 0..20 {
        sim.step().unwrap();
        let solid = sim.solid.as_ref().unwrap();
        let exchange: Vec<DVec2> = solid
            .loads
            .iter()
            .map(|l| units.force_si(l.force) * dt)
            .collect();
        let b = sim.bubbles().unwrap();
        assert_eq!(b.contact.force[0], DVec2::ZERO, "step {n}: no contact");
        let bubble = b.marker.force[0] * dt + b.implicit_marker.force[0] * dt;
        let p = sim.fluid_momentum_si().unwrap();
        let lost = p - p_fluid;
        let balance = lost + bubble + exchange.iter().sum::<DVec2>();
        let scale = units.momentum_si(DVec2::splat(1e-6)).length();
        assert!(
            balance.length() < 1e-9 * scale.max(bubble.length()),
            "step {n}: fluid {lost:?}, bubble {bubble:?}, grains {exchange:?}"
        );
        // The grains gain, in this step, what their cells took in the step before. The DEM's
        // velocity Verlet takes the first sub-step with the last sub-step's force, so a change
        // of the held load from E' to E reaches the velocity half a sub-step late: the gain is
        // E − ½ (Δt_sub/Δt)(E − E'), and the rest follows in the next step.
        let now = grain_momentum(&sim);
        let half = 0.5 * sim.dt_sub_s() / dt;
        if let Some(before) = &exchange_before {
            for k in 0..now.len() {
                let gained = now[k] - p_grains[k];
                let older = held_before.get(k).copied().unwrap_or(DVec2::ZERO);
                let expected = before[k] - half * (before[k] - older);
                assert!(
                    (gained - expected).length() <= 1e-12 * before[k].length().max(1e-30),
                    "step {n}, grain {k}: gained {gained:?}, exchanged {:?}",
                    before[k]
                );
                biggest = biggest.max(gained.length());
            }
            held_before.clone_from(before);
        }
        // The bubble's stencils reach into cells the grains cover.
        let fluid = sim.fluid.as_ref().unwrap();
        let (fx, fy) = fluid.lattice.force_field();
        overlap |= fluid
            .lattice
            .solid_exchange()
            .any(|e| fx[e.cell] != 0.0 || fy[e.cell] != 0.0);
        p_fluid = p;
        p_grains = now;
        exchange_before = Some(exchange);
    }
    assert!(overlap, "the bubble's markers must force grain cells");
    assert!(
        biggest > 0.0,
        "the grains must take momentum from the fluid"
    );
}

/// The grains' loads and internal-fluid history travel in the checkpoint, and the run does not
/// depend on the thread count.
#[test]
fn psm_restarts_bit_for_bit_and_ignores_the_thread_count() {
    let mut scene = sand_fast(80.0, 12);
    scene.coupling.grains = GrainCoupling::Psm;
    scene.ibm.hydraulic_radius_factor = 0.9;
    scene.bubble[0].drive_value = 0.05;
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let mut sim = Simulation::from_scene(&scene).unwrap();
                for _ in 0..12 {
                    sim.step().unwrap();
                }
                let bytes = Checkpoint::encode(&sim, "scene");
                let mut restored = Checkpoint::decode(&bytes, "memory")
                    .unwrap()
                    .restore(&scene)
                    .unwrap();
                for _ in 0..8 {
                    sim.step().unwrap();
                    restored.step().unwrap();
                    assert_eq!(sim.state_hash(), restored.state_hash());
                }
                let g = sim.grains().unwrap();
                assert!(sim.solid.as_ref().unwrap().internal_previous.is_some());
                assert!(g.held.force.iter().any(|f| *f != DVec2::ZERO));
                assert_eq!(g.dem.state(), restored.grains().unwrap().dem.state());
                sim.state_hash()
            })
    };
    assert_eq!(run(1), run(2));
}

/// A scene with grains lighter than 1.2 ρ_f on partially saturated cells is refused, naming
/// the key.
#[test]
fn light_grains_on_psm_are_refused_by_key() {
    let mut scene = sand_fast(40.0, 4);
    scene.coupling.grains = GrainCoupling::Psm;
    scene.dem.as_mut().unwrap().density = 1100.0;
    match Simulation::from_scene(&scene) {
        Err(crate::SimulationError::Scene { key, message }) => {
            assert_eq!(key, "coupling.grains");
            assert!(message.contains("ibm"), "{message}");
        }
        other => panic!("expected a scene error, got {:?}", other.map(|_| ())),
    }
}

/// The fluid's momentum and angular momentum (lattice units, population momentum Σ f c, about
/// `centre`).
fn fluid_moments(sim: &Simulation, centre: DVec2) -> (DVec2, f64) {
    let l = &sim.fluid.as_ref().unwrap().lattice;
    let (mut p, mut a) = (DVec2::ZERO, 0.0);
    for j in 0..l.ny() {
        for i in 0..l.nx() {
            let f = l.populations(i, j);
            let m = DVec2::new(
                f[1] - f[3] + f[5] - f[6] - f[7] + f[8],
                f[2] - f[4] + f[5] + f[6] - f[7] - f[8],
            );
            let r = DVec2::new(i as f64 + 0.5, j as f64 + 0.5) - centre;
            p += m;
            a += r.perp_dot(m);
        }
    }
    (p, a)
}

/// A bed of 30 sand grains on partially saturated cells falls through a periodic box of
/// 150 × 150 cells: step by step the fluid's momentum changes by minus the force the grains'
/// cells took, and its angular momentum about the box's centre by minus their torques plus the
/// moments of their forces about it (streaming moves angular momentum exactly, and the fluid at
/// the periodic seam stays at rest over the test, so nothing crosses it).
#[test]
fn a_falling_bed_closes_momentum_and_angular_momentum_with_the_fluid() {
    let mut scene = sand_fast(150.0, 30);
    scene.domain.x_edges = EdgePair::Periodic;
    scene.domain.y_edges = EdgePair::Periodic;
    scene.bubble.clear();
    scene.bonds = None;
    scene.coupling.grains = GrainCoupling::Psm;
    scene.ibm.hydraulic_radius_factor = 0.85;
    let l = 150.0 * 2.0e-4;
    scene.packing.as_mut().unwrap().region = Some([0.3 * l, 0.3 * l, 0.7 * l, 0.7 * l]);
    scene.packing.as_mut().unwrap().count = 30;
    scene.packing.as_mut().unwrap().radius_min = 0.6e-3;
    scene.packing.as_mut().unwrap().radius_max = 0.9e-3;
    let mut sim = Simulation::from_scene(&scene).unwrap();
    let units = *sim.units();
    let centre = DVec2::splat(75.0);
    let (mut p, mut a) = fluid_moments(&sim, centre);
    let mut spun = false;
    for n in 0..40 {
        sim.step().unwrap();
        let (p1, a1) = fluid_moments(&sim, centre);
        let solid = sim.solid.as_ref().unwrap();
        let grains = sim.grains().unwrap().dem.particles();
        let (mut force, mut torque) = (DVec2::ZERO, 0.0);
        for (k, load) in solid.loads.iter().enumerate() {
            let x = units.position_lattice(grains.position[k]) - centre;
            force += load.force;
            torque += load.torque + x.perp_dot(load.force);
            spun |= load.torque.abs() > 1e-9 * load.force.length();
        }
        let scale = force.length().max(1e-30);
        assert!(
            (p1 - p + force).length() < 1e-10 * scale.max(1e-6),
            "step {n}: fluid {:?} against grains {force:?}",
            p1 - p
        );
        assert!(
            (a1 - a + torque).abs() < 1e-10 * (75.0 * scale).max(1e-4),
            "step {n}: fluid {} against grains {torque}",
            a1 - a
        );
        (p, a) = (p1, a1);
    }
    assert!(spun, "the grains must take torques from the fluid");
    assert!(
        sim.grains()
            .unwrap()
            .dem
            .particles()
            .velocity
            .iter()
            .all(|v| v.y < 0.0),
        "the bed falls"
    );
}

/// Disks on partially saturated cells driven through each other, into a wall and out of the
/// lattice through another keep finite, bounded loads: shared cells are scaled to a sum of 1,
/// cells beyond a wall are dropped, and a disk that has left covers nothing. (Rigid disks on the
/// grains' code path: the DEM itself refuses overlapping or escaping grains.)
#[test]
fn disks_driven_through_each_other_and_the_walls_keep_finite_bounded_loads() {
    let h = 2.0e-4;
    let l = 40.0 * h;
    let mut s = empty("psm-hostile", l, l);
    s.lattice = Some(lattice(h, 4.0e-5, 0.503));
    let r = 1.0e-3;
    // 0.05 m/s is 0.01 h/Δt (Mach 0.017): at a fixed speed into a wall the squeezed fluid
    // leaves the gap at about U R/δ, and at 0.25 m/s that reaches the Mach limit (a clean
    // `Diverged` at step 50 naming the cell).
    let v = 0.05;
    let disk = |x: f64, y: f64, vx: f64, vy: f64| {
        crate::RigidDisk::new(DVec2::new(x, y), r, 2.65).with_motion(crate::Motion::Prescribed {
            velocity: DVec2::new(vx, vy),
            angular_velocity: 0.0,
        })
    };
    let disks = vec![
        // Two disks closing head on, through each other.
        disk(0.3 * l, 0.6 * l, v, 0.0),
        disk(0.3 * l + 2.2 * r, 0.6 * l, -v, 0.0),
        // One into the bottom wall and through it.
        disk(0.7 * l, 0.3 * l, 0.0, -v),
        // One out through the right wall.
        disk(0.8 * l, 0.5 * l, v, 0.0),
    ];
    let mut sim = Simulation::builder(&s)
        .rigid_disks(disks)
        .rigid_coupling(GrainCoupling::Psm)
        .build()
        .unwrap();
    let units = *sim.units();
    // Each covered cell exchanges B ρ |u − u_s| ≤ ρ (|u| + |u_s|) per step, both below the Mach
    // limit: a bound of 2 ρ (0.3 c_s) per cell over a disk's area (and its ring of cut cells).
    let cells = std::f64::consts::PI * (r / h + 1.0).powi(2);
    let bound = units
        .force_si(DVec2::new(2.0 * 0.3 / 3f64.sqrt() * cells, 0.0))
        .x;
    // Until the disk headed down is a radius below the wall.
    let steps = ((0.3 * l + 1.1 * r) / v / sim.dt_s()) as usize;
    let mut largest = [0.0f64; 4];
    for n in 0..steps {
        sim.step().unwrap();
        for (k, d) in sim.rigid_disk_records().iter().enumerate() {
            let f = DVec2::new(d.fx_hydro, d.fy_hydro);
            assert!(
                f.is_finite() && d.torque_hydro.is_finite(),
                "step {n}, disk {k}: {f:?}"
            );
            assert!(
                f.length() < bound,
                "step {n}, disk {k}: |F| = {} ≥ {bound}",
                f.length()
            );
            largest[k] = largest[k].max(f.length());
        }
        let lattice = &sim.fluid.as_ref().unwrap().lattice;
        let mut per_cell = vec![0.0; lattice.nx() * lattice.ny()];
        for e in lattice.solid_exchange() {
            per_cell[e.cell] += e.weight;
        }
        assert!(
            per_cell.iter().all(|&b| b <= 1.0 + 1e-12),
            "step {n}: a cell over 1"
        );
    }
    let records = sim.rigid_disk_records();
    // By the end the first two have passed through each other and the others have left.
    assert!(records[0].x > records[1].x, "{records:?}");
    assert!(records[2].y < 0.0 && records[3].x > l + r, "{records:?}");
    let lattice = &sim.fluid.as_ref().unwrap().lattice;
    assert!(
        lattice.solid_exchange().all(|e| e.body < 2),
        "the disks that left cover nothing"
    );
    assert!(
        largest.iter().all(|&f| f > 0.0),
        "every disk met the fluid: {largest:?}"
    );
}
