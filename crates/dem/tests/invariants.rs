//! Invariant and property tests: sub-cycling impulse, packing generation, and the typed errors for bad input.

use ebullition_dem::packing::{PackingSpec, PackingTarget, generate, sand_skeleton, silt_skeleton};
use ebullition_dem::{
    BondCreation, ContactLaw, Dem, DemConfig, DemError, Domain, Loads, Particles, TimeStep, Wall,
};
use glam::DVec2;

fn pair(gap: f64) -> (DemConfig, Particles) {
    let mut p = Particles::new(1.0);
    p.push_disk(DVec2::new(-1e-3, 0.0), 1e-3, 2650.0);
    p.push_disk(DVec2::new(1e-3 + gap, 0.0), 1e-3, 2650.0);
    (
        DemConfig::new(Domain::new(DVec2::splat(-0.01), DVec2::splat(0.01))),
        p,
    )
}

#[test]
fn held_loads_give_their_exact_impulse_over_an_outer_step() {
    let (mut config, p) = pair(1e-4);
    config.contact.normal_stiffness_n_per_m = 1e6;
    let mut dem = Dem::new(config, p, Vec::new(), BondCreation::None).unwrap();
    let dt_outer = 7.3 * dem.dt_s();
    let mut held = Loads::new(2);
    held.add(0, DVec2::new(1e-3, 2e-3), 0.0);
    let before = dem.particles().velocity[0];
    let n_sub = dem.advance(dt_outer, &mut held).unwrap();
    assert_eq!(n_sub, 8);
    let m = dem.particles().mass[0];
    let dv = dem.particles().velocity[0] - before;
    let expected = DVec2::new(1e-3, 2e-3) * dt_outer / m;
    assert!(
        (dv - expected).length() < 1e-12 * expected.length(),
        "{dv} vs {expected}"
    );
}

#[test]
fn bond_breakage_is_recorded_with_time_position_and_mode() {
    let (mut config, mut p) = pair(0.0);
    config.bond = Some(ebullition_dem::BondLaw {
        softening: ebullition_dem::Softening::Brittle,
        ..Default::default()
    });
    p.velocity[1] = DVec2::new(1.0, 0.0);
    let mut dem = Dem::new(
        config,
        p,
        Vec::new(),
        BondCreation::GapTolerance { gap_m: 1e-9 },
    )
    .unwrap();
    assert_eq!(dem.bonds().len(), 1);
    for _ in 0..2000 {
        dem.step(&mut ()).unwrap();
    }
    let b = dem.breakages();
    assert_eq!(b.len(), 1);
    assert_eq!(b[0].mode, ebullition_dem::BreakMode::Tension);
    assert_eq!(b[0].particles, (0, 1));
    assert!(b[0].time_s > 0.0 && b[0].position.x.abs() < 1e-4);
}

#[test]
fn the_paper_skeletons_can_be_generated() {
    for (spec, count, fraction) in [(sand_skeleton(1), 527, 0.68), (silt_skeleton(1), 823, 0.53)] {
        let p = generate(&spec).unwrap();
        assert_eq!(p.len(), count);
        let area: f64 = p.radius.iter().map(|r| std::f64::consts::PI * r * r).sum();
        let size = spec.region_max - spec.region_min;
        // The expected fraction N π E[R²] / A; a 527-sample mean is within a few per cent.
        assert!((area / (size.x * size.y) / fraction - 1.0).abs() < 0.05);
        for i in 0..p.len() {
            let (x, r) = (p.position[i], p.radius[i]);
            assert!(r >= spec.radius_min_m && r <= spec.radius_max_m);
            assert!(x.x - r >= spec.region_min.x && x.x + r <= spec.region_max.x);
            assert!(x.y - r >= spec.region_min.y && x.y + r <= spec.region_max.y);
            for j in 0..i {
                assert!(
                    (p.position[j] - x).length() >= r + p.radius[j],
                    "overlap {i} {j}"
                );
            }
        }
        // Seeded: the same seed gives the same packing.
        assert_eq!(generate(&spec).unwrap().position, p.position);
    }
}

#[test]
fn packing_keeps_obstacles_free() {
    let mut spec = PackingSpec::new(DVec2::ZERO, DVec2::splat(0.02), 1e-3, 1.5e-3, 2650.0, 3);
    spec.target = PackingTarget::AreaFraction { fraction: 0.5 };
    spec.obstacles.push(ebullition_dem::packing::Obstacle {
        centre: DVec2::splat(0.01),
        radius_m: 3e-3,
    });
    let p = generate(&spec).unwrap();
    for i in 0..p.len() {
        assert!((p.position[i] - DVec2::splat(0.01)).length() >= 3e-3 + p.radius[i]);
    }
}

#[test]
fn bad_input_gives_typed_errors() {
    // Overlap beyond the tolerance names the pair and the depth.
    let (config, p) = pair(-1e-4);
    match Dem::new(config, p, Vec::new(), BondCreation::None) {
        Err(DemError::Overlap {
            a: 0, b: 1, depth, ..
        }) => assert!((depth - 1e-4).abs() < 1e-12),
        other => panic!("expected Overlap, got {other:?}"),
    }
    // Non-positive radius.
    let (config, mut p) = pair(0.0);
    p.radius[1] = 0.0;
    assert!(matches!(
        Dem::new(config, p, Vec::new(), BondCreation::None),
        Err(DemError::BadParticle { index: 1, .. })
    ));
    // Non-positive mass.
    let (config, mut p) = pair(0.0);
    p.mass[0] = -1.0;
    assert!(matches!(
        Dem::new(config, p, Vec::new(), BondCreation::None),
        Err(DemError::BadParticle { index: 0, .. })
    ));
    // Non-positive stiffness.
    let (mut config, p) = pair(0.0);
    config.contact = ContactLaw {
        normal_stiffness_n_per_m: 0.0,
        ..ContactLaw::default()
    };
    assert!(matches!(
        Dem::new(config, p, Vec::new(), BondCreation::None),
        Err(DemError::NonPositive { .. })
    ));
    // Outside the domain.
    let (config, mut p) = pair(0.0);
    p.position[1].x = 0.5;
    assert!(matches!(
        Dem::new(config, p, Vec::new(), BondCreation::None),
        Err(DemError::OutsideDomain { index: 1, .. })
    ));
    // A fixed step above the critical one, without sub-cycling.
    let (mut config, p) = pair(0.0);
    config.time_step = TimeStep::Fixed { dt_s: 1.0 };
    let err = Dem::new(config, p, Vec::new(), BondCreation::None).unwrap_err();
    assert!(matches!(
        err,
        DemError::TimeStepAboveCritical { mode: "normal", .. }
    ));
    assert!(err.to_string().contains("sub-cycles"));
    // Bonds without a law, and a bond to a missing particle.
    let (config, p) = pair(0.0);
    assert!(matches!(
        Dem::new(
            config.clone(),
            p.clone(),
            Vec::new(),
            BondCreation::Explicit {
                pairs: vec![(0, 1)]
            }
        ),
        Err(DemError::NoBondLaw)
    ));
    let mut with_law = config;
    with_law.bond = Some(Default::default());
    assert!(matches!(
        Dem::new(
            with_law,
            p,
            Vec::new(),
            BondCreation::Explicit {
                pairs: vec![(0, 5)]
            }
        ),
        Err(DemError::BadBond { a: 0, b: 5, .. })
    ));
    // A disk pushed into a wall.
    let (config, p) = pair(0.0);
    let wall = Wall::Segment {
        a: DVec2::new(-0.01, -0.5e-3),
        b: DVec2::new(0.01, -0.5e-3),
    };
    assert!(matches!(
        Dem::new(config, p, vec![wall], BondCreation::None),
        Err(DemError::WallOverlap { .. })
    ));
}

#[test]
fn config_rejects_unknown_fields() {
    use serde::Deserialize;
    use serde::de::value::{Error, MapDeserializer};
    // Every ContactLaw field has a default, so only the misspelling can fail.
    let parse = |key: &'static str| {
        ContactLaw::deserialize(MapDeserializer::<_, Error>::new(
            vec![(key, 0.3f64)].into_iter(),
        ))
    };
    assert_eq!(parse("friction").unwrap().friction, 0.3);
    let err = parse("frictoin").unwrap_err().to_string();
    assert!(err.contains("unknown field"), "{err}");
}

#[test]
fn added_mass_and_extra_force_enter_the_body_equation() {
    let mut p = Particles::new(1.0);
    p.push_disk(DVec2::ZERO, 1e-3, 2650.0);
    let mut config = DemConfig::new(Domain::new(DVec2::splat(-1.0), DVec2::splat(1.0)));
    config.time_step = TimeStep::Fixed { dt_s: 1e-4 };
    let mut dem = Dem::new(config, p, Vec::new(), BondCreation::None).unwrap();
    let m = dem.particles().mass[0];
    // Set after construction: the system picks the change up at the next step.
    dem.particles_mut().added_mass[0] = 0.5 * m;
    dem.particles_mut().extra_force[0] = DVec2::new(3e-3, 0.0);
    dem.particles_mut().extra_torque[0] = 1e-9;
    for _ in 0..100 {
        dem.step(&mut ()).unwrap();
    }
    let t = dem.time_s();
    // Constant force: velocity Verlet is exact, v = F t / (m + m_a).
    let v = dem.particles().velocity[0].x;
    let expected = 3e-3 * t / (1.5 * m);
    assert!((v - expected).abs() < 1e-12 * expected, "{v} vs {expected}");
    let w = dem.particles().angular_velocity[0];
    let w_expected = 1e-9 * t / dem.particles().inertia[0];
    assert!(
        (w - w_expected).abs() < 1e-12 * w_expected,
        "{w} vs {w_expected}"
    );
}
