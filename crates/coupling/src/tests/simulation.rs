//! The three-phase [`Simulation`]: composition, invariants, presets, determinism.

use super::common::*;
use crate::scene::*;
use crate::*;
use glam::DVec2;

/// The DEM-only scene has no lattice: `run.dt` is its outer step.
#[test]
fn dem_only_scene_allocates_no_lattice() {
    let mut s = empty("dem", 0.02, 0.02);
    s.dem = Some(sand_dem());
    s.grain = vec![
        Grain::new(0.01, 0.005, 2e-3),
        Grain::new(0.0149, 0.005, 2e-3),
    ];
    s.run.dt = Some(1e-4);
    let mut sim = Simulation::from_scene(&s).unwrap();
    assert!(sim.fluid().is_none());
    assert!(sim.bubbles().is_none());
    assert!(
        sim.substeps() > 1,
        "5e7 N/m on a 2 mm grain needs sub-cycling at 1e-4 s"
    );
    for _ in 0..20 {
        sim.step().unwrap();
    }
    // Both sink under (ρ_s − ρ_f) V g.
    let g = sim.grain_records();
    assert!(g.iter().all(|g| g.y < 0.005));
    approx::assert_abs_diff_eq!(sim.time_s(), 20.0 * 1e-4, epsilon = 1e-15);
}

/// The fluid-only scene has no DEM, no bubbles, no immersed boundary and no sub-steps.
#[test]
fn fluid_only_scene_has_no_bodies() {
    let mut s = empty("fluid", 0.004, 0.004);
    s.lattice = Some(lattice(2e-4, 6.6667e-5, 0.505));
    let mut sim = Simulation::from_scene(&s).unwrap();
    assert!(sim.grains().is_none() && sim.bubbles().is_none());
    assert!(sim.fluid().unwrap().immersed.is_none());
    assert_eq!(sim.substeps(), 0);
    for _ in 0..60 {
        sim.step().unwrap();
    }
    // At rest without gravity in the fluid; round-off only.
    let f = sim.fluid_fields().unwrap();
    assert!(f.speed().iter().all(|&u| u < 1e-14));
}

/// Gravity acts on the bodies as (ρ − ρ_f) V g, not on the fluid: a closed box with a neutrally
/// buoyant grain starts at rest and stays at rest.
#[test]
fn closed_box_with_a_neutral_grain_stays_at_rest() {
    let mut s = empty("neutral", 0.004, 0.004);
    s.lattice = Some(lattice(1e-4, 1e-3, 0.53));
    s.dem = Some(Dem {
        density: 1000.0,
        ..sand_dem()
    });
    s.grain = vec![Grain::new(0.002, 0.002, 5e-4)];
    let mut sim = Simulation::from_scene(&s).unwrap();
    let g = sim.grains().unwrap();
    assert!(
        g.implicit && !g.virtual_mass,
        "a grain as light as the fluid takes the implicit added mass"
    );
    for _ in 0..100 {
        sim.step().unwrap();
    }
    let f = sim.fluid_fields().unwrap();
    let u_max = f.speed().into_iter().fold(0.0, f64::max);
    let v = sim.grains().unwrap().dem.particles().velocity[0];
    // Everything starts exactly at rest and no force is unbalanced: the only motion is
    // round-off (1e-16 of the lattice unit h/Δt = 0.1 m/s), far below 1e-12 m/s.
    assert!(u_max < 1e-12, "fluid speed {u_max:e} m/s");
    assert!(v.length() < 1e-12, "grain speed {:e} m/s", v.length());
}

/// Over one coupled step the impulse the fluid load gives the bubbles equals minus the change
/// of the fluid's momentum (periodic box: no walls take a share): the explicit marker reaction
/// plus the implicit added mass's share, which the fluid receives within the step. On the first
/// step the held marker load is this step's load (nothing to average with yet).
#[test]
fn impulse_to_the_bodies_is_minus_the_impulse_to_the_fluid() {
    let mut s = tube_fast(0.2); // 30 × 60 cells
    s.domain.x_edges = EdgePair::Periodic;
    s.domain.y_edges = EdgePair::Periodic;
    s.bubble.truncate(1);
    let mut sim = Simulation::from_scene(&s).unwrap();
    let mut p_prev = sim.fluid_momentum_si().unwrap();
    let mut total_fluid = DVec2::ZERO;
    let mut total_bodies = DVec2::ZERO;
    let mut raw_first = DVec2::ZERO;
    let mut raw_last = DVec2::ZERO;
    let units = *sim.units();
    for n in 0..30 {
        sim.step().unwrap();
        let p = sim.fluid_momentum_si().unwrap();
        let dp_fluid = p - p_prev;
        p_prev = p;
        let b = sim.bubbles().unwrap();
        let implicit = b.implicit_marker.force[0] * sim.dt_s();
        assert!(
            n == 0 || implicit != DVec2::ZERO,
            "the implicit added mass is on"
        );
        let applied = b.marker.force[0] * sim.dt_s() + implicit;
        let raw = b.previous.as_ref().unwrap().0.force[0] * sim.dt_s() + implicit;
        // Step by step, the unfiltered reaction is exactly minus the fluid's gain. The
        // momentum is a sum over 1800 cells of O(1e-6) terms: 1e-10 relative is round-off.
        let scale = units.momentum_si(DVec2::splat(1e-6)).length();
        assert!(
            (dp_fluid + raw).length() < 1e-9 * scale.max(raw.length()),
            "step {n}: fluid {dp_fluid:?} vs body {raw:?}"
        );
        if n == 0 {
            raw_first = raw - implicit;
            assert_eq!(applied, raw, "first step: nothing to average");
        }
        raw_last = raw - implicit;
        total_fluid += dp_fluid;
        total_bodies += applied;
    }
    // Over the run the two-step mean gives the bodies Σ raw + ½ (raw_0 − raw_N).
    let expected = -total_fluid + 0.5 * (raw_first - raw_last);
    assert!(
        (total_bodies - expected).length() < 1e-9 * total_fluid.length().max(1e-30),
        "bodies {total_bodies:?} vs {expected:?}"
    );
    assert!(total_fluid.y > 0.0, "the rising bubble drags the fluid up");
}

/// The tube: two free bubbles start to rise and the fluid holds them back (the first 30 steps).
#[test]
fn tube_bubbles_rise() {
    let mut sim = Simulation::from_scene(&tube_fast(0.4)).unwrap(); // 60 × 120 cells
    for _ in 0..30 {
        sim.step().unwrap();
    }
    let b = sim.bubble_records();
    assert_eq!(b.len(), 2);
    for r in &b {
        assert!(r.vy > 0.0 && r.y > 0.003, "{r:?}");
        // The fluid holds it back: the hydrodynamic force points down.
        assert!(r.fy_hydro < 0.0, "{r:?}");
        // It grows on the way up (P falls), by ΔR/R ≈ ρ g Δy / (2 P) ≈ 5e-7 per mm.
        assert!(r.radius > 0.001, "{r:?}");
    }
}

/// The tube's light bubbles (ρ_b/ρ_f = 0.1) rise for 0.08 s (1200 steps, 90 × 180 cells) without
/// diverging, with the implicit added mass and no explicit virtual mass (the presets' way).
/// The speed is checked against the force balance of a 2D disk, (ρ_f − ρ_b) π R² g =
/// ½ ρ_f U² 2R C_D, with C_D between 0.8 and 2.5 (a cylinder at Re ≈ 300, walls included):
/// 0.10–0.19 m/s; having reached it within U/a₀ (a₀ = (ρ_f − ρ_b) g/(ρ_b + ρ_f)), a bubble has
/// risen at least the slow speed times the rest of the run. The two bubbles start mirrored
/// about the centre line and stay so.
#[test]
fn light_bubbles_in_a_tube_rise_without_diverging() {
    let scene = tube_fast(0.6);
    let width = scene.domain.width;
    let mut sim = Simulation::from_scene(&scene).unwrap();
    assert!(
        sim.bubbles().unwrap().implicit,
        "the implicit added mass is the default"
    );
    for _ in 0..1200 {
        sim.step().unwrap();
    }
    let (rho_f, rho_b, r, g) = (1000.0, 100.0, 1e-3, 9.81);
    let speed = |c_d: f64| ((rho_f - rho_b) * std::f64::consts::PI * r * g / (rho_f * c_d)).sqrt();
    let (slow, fast) = (speed(2.5), speed(0.8));
    let a0 = (rho_f - rho_b) * g / (rho_b + rho_f);
    let rise = slow * (sim.time_s() - fast / a0);
    let b = sim.bubble_records();
    for rec in &b {
        assert!(rec.y - 0.003 > rise, "risen less than {rise:.4} m: {rec:?}");
        assert!(
            (slow..fast).contains(&rec.vy),
            "rise speed {} m/s outside {slow:.3}–{fast:.3}: {rec:?}",
            rec.vy
        );
    }
    // Mirror symmetry about the centre line (x ↦ W − x): round-off only.
    assert!(
        (b[0].x - (width - b[1].x)).abs() < 1e-9 * width,
        "{:?} vs {:?}",
        b[0],
        b[1]
    );
    approx::assert_abs_diff_eq!(b[0].y, b[1].y, epsilon = 1e-9 * width);
}

/// The same bubbles with neither the implicit added mass nor the virtual mass: the explicit
/// coupling of a body ten times lighter than the fluid diverges within a few steps (Uhlmann
/// 2005: below ρ_b/ρ_f ≈ 1.2) and stops with the typed divergence error.
#[test]
fn light_bubbles_without_added_mass_diverge() {
    let mut scene = tube_fast(0.6);
    scene.ibm.implicit_added_mass = false;
    scene.ibm.virtual_mass = 0.0;
    let mut sim = Simulation::from_scene(&scene).unwrap();
    let err = (0..200)
        .find_map(|_| sim.step().err())
        .expect("must diverge");
    match &err {
        SimulationError::Diverged { step, .. } => assert!(*step < 50, "{err}"),
        other => panic!("{other}"),
    }
}

/// Both bubbles rise to the lid (36 mm, 0.24 s) and rest under it for 0.07 s: the contact
/// α k_n = 5e6 N/m (α = 0.1) holds a bubble ten times lighter than water without ringing
/// (with the explicit virtual mass the same lid made it rattle until the run diverged). At rest
/// the buoyancy (ρ_f − ρ_b) V g is carried by the contact: the overlap is that force over α k_n
/// (5.5e-9 m), and the bubble's speed falls to a creeping drift along the lid.
#[test]
fn light_bubbles_come_to_rest_under_the_lid() {
    let scene = tube_fast(0.6);
    let lid = scene.domain.height;
    let mut sim = Simulation::from_scene(&scene).unwrap();
    for _ in 0..4700 {
        sim.step().unwrap();
    }
    let b = sim.bubble_records();
    // The contact acts at the kernel's reach (1.5 h for Roma 3) below the lid.
    let reach = 1.5 * 2.0e-4;
    for rec in &b {
        let gap = lid - reach - (rec.y + rec.radius);
        assert!(gap.abs() < 1e-6, "not at the lid: gap {gap:e} m, {rec:?}");
        assert!(rec.vy.abs() < 1e-3, "still moving vertically: {rec:?}");
        assert!(rec.vx.abs() < 0.05, "sliding fast along the lid: {rec:?}");
    }
}

/// The three presets' small forms build and step.
#[test]
fn small_presets_build_and_step() {
    for (scene, steps) in [
        (tube_fast(0.2), 20),
        (sand_fast(100.0, 12), 5),
        (silt_fast(30.0, 40), 5),
    ] {
        let mut sim =
            Simulation::from_scene(&scene).unwrap_or_else(|e| panic!("{}: {e}", scene.name));
        for _ in 0..steps {
            sim.step().unwrap_or_else(|e| panic!("{}: {e}", scene.name));
        }
        assert_eq!(sim.step_count(), steps);
        if scene.has_grains() {
            let g = sim.grain_records();
            assert!(!g.is_empty());
            assert!(sim.substeps() >= 1);
        }
    }
}

/// A value outside its domain is refused with its dotted key.
#[test]
fn bad_scene_values_name_their_key() {
    let mut s = tube_fast(0.2);
    s.lattice.as_mut().unwrap().tau = 0.5;
    match Simulation::from_scene(&s) {
        Err(SimulationError::Scene { key, .. }) => assert_eq!(key, "lattice.tau"),
        other => panic!("expected a scene error, got {other:?}"),
    }
}

/// A Mach number above the limit stops the run with the step, the cell and the cure.
#[test]
fn mach_above_the_limit_names_step_cell_and_cause() {
    let mut s = tube_fast(0.2);
    s.lattice.as_mut().unwrap().mach_limit = 1e-4;
    let mut sim = Simulation::from_scene(&s).unwrap();
    let err = (0..200).find_map(|_| sim.step().err()).expect("must stop");
    match &err {
        SimulationError::Diverged { place, cause, .. } => {
            // The first to exceed the limit is the bubble (its speed is checked against the
            // same Mach limit) or a fluid cell near it.
            assert!(
                matches!(place, Place::Cell { .. } | Place::Bubble { .. }),
                "{err}"
            );
            assert!(cause.contains("lower lattice.dt"), "{err}");
        }
        other => panic!("{other}"),
    }
}

/// The same three-phase scene on 1 and 2 threads gives bit-identical states. A grain sits on
/// top of the bubble, 20 µm away, and the bubble is driven up at 0.05 m/s (contact after ten
/// steps),
/// and the packing holds bonded pairs.
#[test]
fn one_and_two_threads_are_bit_identical() {
    let mut scene = sand_fast(80.0, 12);
    scene.bubble[0].drive_value = 0.05;
    let b = scene.bubble[0].clone();
    scene.grain = vec![Grain::new(b.x, b.y + b.radius + 1.5e-3 + 2e-5, 1.5e-3)];
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let mut sim = Simulation::from_scene(&scene).unwrap();
                let mut touched = false;
                for _ in 0..40 {
                    sim.step().unwrap();
                    touched |= sim.bubbles().unwrap().contact.force[0] != DVec2::ZERO;
                }
                assert!(touched, "the bubble must push the grain");
                assert!(!sim.intact_bonds().is_empty() || sim.grain_records().len() < 2);
                sim.state_hash()
            })
    };
    assert_eq!(run(1), run(2));
}

/// Bubble–grain contact is equal and opposite: with the fluid and gravity off the momentum of
/// bubble and grain together stays at its start, while the driven-free bubble pushes the
/// grain away.
#[test]
fn bubble_grain_contact_conserves_momentum() {
    let mut s = empty("contact", 0.02, 0.02);
    s.environment.gravity = 0.0;
    s.dem = Some(sand_dem());
    s.grain = vec![Grain::new(0.01, 0.0125 - 2e-5, 1.5e-3)];
    s.bubble = vec![BubbleEntry {
        drive: DriveKind::InitialVelocity,
        drive_value: 0.05,
        ..bubble(0.01, 0.01, 1e-3)
    }];
    s.run.dt = Some(1e-5);
    let mut sim = Simulation::from_scene(&s).unwrap();
    let momentum = |sim: &Simulation| {
        let g = sim.grains().unwrap().dem.particles();
        let b = &sim.bubbles().unwrap().bubbles;
        g.mass[0] * g.velocity[0] + b.masses()[0] * b.velocities()[0]
    };
    let p0 = momentum(&sim);
    for _ in 0..200 {
        sim.step().unwrap();
    }
    let g = sim.grains().unwrap().dem.particles();
    assert!(g.velocity[0].y > 0.0, "the grain is pushed up");
    // The grain integrates with velocity Verlet (its force enters at two half kicks), the
    // bubble with semi-implicit Euler: per sub-step the two impulses match up to half a
    // sub-step of the force change, so the total is conserved to that order; the contact is
    // over long before the end, so what is left is round-off of the sum of ~2000 sub-steps.
    let p = momentum(&sim);
    assert!(
        (p - p0).length() < 1e-9 * p0.length(),
        "momentum {p:?} vs {p0:?}"
    );
}

/// Speed of the full `tube-fast` step (150 × 300, two bubbles with 32 markers each, Roma 3,
/// 3 passes): `cargo test --release -p ebullition-coupling --test simulation -- --ignored
/// --nocapture tube_fast_speed`. Prints steps per second and the projected wall time of the
/// whole preset; asserts only that the steps succeed (timings belong to the report, not to a
/// pass/fail on a shared machine).
#[test]
#[ignore = "timing run; prints steps/s"]
fn tube_fast_speed() {
    let scene = tube_fast(1.0);
    let mut sim = Simulation::from_scene(&scene).unwrap();
    for _ in 0..10 {
        sim.step().unwrap();
    }
    let steps = 140;
    let start = std::time::Instant::now();
    for _ in 0..steps {
        sim.step().unwrap();
    }
    let wall = start.elapsed().as_secs_f64();
    let rate = steps as f64 / wall;
    println!(
        "tube-fast: {rate:.0} steps/s on {} threads; whole preset ({} steps) ≈ {:.0} s",
        rayon::current_num_threads(),
        scene.steps(),
        scene.steps() as f64 / rate
    );
    // The parts: the fused collide-and-stream alone, and the full moments pass the IBM needs
    // (lbm offers moments only for the whole lattice).
    let mut fluid = sim.fluid().unwrap().clone();
    let start = std::time::Instant::now();
    for _ in 0..steps {
        fluid.lattice.step();
    }
    let stream = start.elapsed().as_secs_f64() / steps as f64;
    let start = std::time::Instant::now();
    for _ in 0..steps {
        fluid.buffers.read_moments(&fluid.lattice);
    }
    let moments = start.elapsed().as_secs_f64() / steps as f64;
    println!(
        "per step: coupled {:.3} ms, collide-and-stream {:.3} ms, moments pass {:.3} ms",
        1e3 / rate,
        1e3 * stream,
        1e3 * moments
    );
}

/// A grain as light as the tube's bubbles (ρ = 100 kg/m³, κ = 1) takes the implicit added
/// mass as the bubbles do (grains lighter than 1.2 ρ_f) and rises like a bubble of the same
/// size in the same tube: the two integrators (velocity Verlet for grains, semi-implicit Euler
/// for bubbles) and the bubble's growth (ΔR/R ≈ 1e-5) differ by far less than 2 % in the rise
/// speed after 0.04 s.
#[test]
fn a_light_grain_rises_like_a_bubble() {
    let mut bubble_scene = tube_fast(0.6);
    bubble_scene.bubble.truncate(1);
    let mut grain_scene = bubble_scene.clone();
    let b = grain_scene.bubble.remove(0);
    grain_scene.dem = Some(Dem {
        density: 100.0,
        ..sand_dem()
    });
    grain_scene.grain = vec![Grain::new(b.x, b.y, b.radius)];
    let mut with_bubble = Simulation::from_scene(&bubble_scene).unwrap();
    let mut with_grain = Simulation::from_scene(&grain_scene).unwrap();
    assert!(with_grain.grains().unwrap().implicit);
    for _ in 0..600 {
        with_bubble.step().unwrap();
        with_grain.step().unwrap();
    }
    let vb = with_bubble.bubble_records()[0].vy;
    let vg = with_grain.grains().unwrap().dem.particles().velocity[0].y;
    assert!(vb > 0.1, "the bubble rises: {vb} m/s");
    assert!(
        (vg / vb - 1.0).abs() < 0.02,
        "grain {vg} m/s vs bubble {vb} m/s"
    );
}

/// A grain's own density, initial velocity and spin, and a fixed grain: the fixed one stays
/// where it is, the moving one starts at its velocity (gravity and buoyancy change it by
/// (1 − ρ_f/ρ) g Δt per step) and carries the mass of its own density.
#[test]
fn grains_take_their_own_density_velocity_and_fixing() {
    let mut s = empty("grains", 0.04, 0.04);
    s.dem = Some(sand_dem());
    let fixed = Grain {
        fixed: true,
        ..Grain::new(0.01, 0.01, 2e-3)
    };
    let thrown = Grain {
        density: Some(7800.0),
        velocity: [0.05, 0.02],
        spin: 3.0,
        ..Grain::new(0.03, 0.03, 2e-3)
    };
    s.grain = vec![fixed, thrown];
    s.run.dt = Some(1e-5);
    let mut sim = Simulation::from_scene(&s).unwrap();
    let steps = 10;
    for _ in 0..steps {
        sim.step().unwrap();
    }
    let p = sim.grains().unwrap().dem.particles();
    assert_eq!(
        p.position[0],
        DVec2::new(0.01, 0.01),
        "the fixed grain does not move"
    );
    assert_eq!(p.velocity[0], DVec2::ZERO);
    let volume = std::f64::consts::PI * 2e-3 * 2e-3 * s.domain.thickness;
    assert!((p.mass[1] / (7800.0 * volume) - 1.0).abs() < 1e-12);
    let g = s.environment.gravity * (1.0 - s.fluid.density / 7800.0);
    let t = steps as f64 * 1e-5;
    assert!(
        (p.velocity[1].x - 0.05).abs() < 1e-12,
        "{}",
        p.velocity[1].x
    );
    assert!(
        (p.velocity[1].y - (0.02 - g * t)).abs() < 1e-9,
        "{}",
        p.velocity[1].y
    );
    assert!((p.angular_velocity[1] - 3.0).abs() < 1e-12);
}

/// `bubble.drive_ramp`: a held vertical velocity rises linearly from rest to `drive_value`
/// over the ramp, exactly as min(1, t/ramp) at the end of each step, and a run checkpointed
/// mid-ramp continues bit for bit.
#[test]
fn a_ramped_drive_rises_from_rest_and_resumes_bit_for_bit() {
    let mut s = tube_fast(0.3);
    let dt = s.dt();
    let ramp = 20.0 * dt;
    for b in &mut s.bubble {
        b.drive = DriveKind::VerticalVelocity;
        b.drive_value = 0.05;
        b.drive_ramp = ramp;
    }
    let mut sim = Simulation::from_scene(&s).unwrap();
    assert_eq!(sim.bubbles().unwrap().bubbles.velocities()[0].y, 0.0);
    for n in 1..=30u32 {
        sim.step().unwrap();
        let vy = sim.bubbles().unwrap().bubbles.velocities()[0].y;
        let expected = 0.05 * (sim.time_s() / ramp).min(1.0);
        assert_eq!(vy, expected, "step {n}");
    }
    // A checkpoint at step 10 of the 20-step ramp.
    let mut first = Simulation::from_scene(&s).unwrap();
    for _ in 0..10 {
        first.step().unwrap();
    }
    let bytes = crate::checkpoint::Checkpoint::encode(&first, "scene text");
    let saved = crate::checkpoint::Checkpoint::decode(&bytes, "memory").unwrap();
    let mut resumed = saved.restore(&s).unwrap();
    for _ in 0..20 {
        first.step().unwrap();
        resumed.step().unwrap();
    }
    let (a, b) = (
        &first.bubbles().unwrap().bubbles,
        &resumed.bubbles().unwrap().bubbles,
    );
    assert_eq!(a.positions(), b.positions());
    assert_eq!(a.velocities(), b.velocities());
    // Only the held drives ramp.
    let mut free = tube_fast(0.3);
    free.bubble[0].drive_ramp = 1e-3;
    let e = Simulation::from_scene(&free).unwrap_err().to_string();
    assert!(e.contains("bubble[0].drive_ramp"), "{e}");
}
