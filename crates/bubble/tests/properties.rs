//! Invariant and property tests of the bubble crate: the capillary law's direction, support
//! and bound, action and reaction of every bubble–grain law, growth monotone in depth and
//! reversible, and bit-for-bit restarts.

use ebullition_bubble::capillary::{Capillary, CapillaryConfig, contact_line_angle};
use ebullition_bubble::{
    BodyView, BubblePairs, BubbleSpec, Bubbles, Drive, ForceSource, GrainContact, GrainInteraction,
    GrainInteractionConfig, Hydrostatic, HydrostaticConfig, Integrator, LinearContact, Loads,
    Volume, Walls, WallsConfig,
};
use glam::DVec2;
use proptest::prelude::*;

fn volume(sphere: bool) -> Volume {
    if sphere {
        Volume::Sphere
    } else {
        Volume::Disk { thickness_m: 1.0 }
    }
}

fn law(sphere: bool, contact: u8, theta: f64) -> GrainInteraction {
    let contact = match contact {
        0 => GrainContact::None,
        1 => GrainContact::Linear(LinearContact::default()),
        _ => GrainContact::LaplacePressure {
            surface_tension: 0.0756,
        },
    };
    GrainInteraction::new(
        &GrainInteractionConfig {
            contact,
            capillary: Some(CapillaryConfig {
                contact_angle_rad: theta,
                ..Default::default()
            }),
        },
        volume(sphere),
    )
    .unwrap()
}

/// A bubble near a grain: radii 0.1–3 mm, centre distance from 0 to 1.2 (R_b + R_p), any
/// direction.
fn pair_geometry() -> impl Strategy<Value = (f64, f64, f64, f64)> {
    (
        1e-4..3e-3f64,
        1e-4..3e-3f64,
        0.0..1.2f64,
        0.0..std::f64::consts::TAU,
    )
}

proptest! {
    #[test]
    fn capillary_acts_along_the_line_of_centres_and_never_exceeds_its_maximum(
        (rb, rg, s, angle) in pair_geometry(),
        theta in 0.05..3.1f64,
        sphere in any::<bool>(),
    ) {
        let l = law(sphere, 0, theta);
        let d = s * (rb + rg);
        let xb = DVec2::new(0.3, 0.2);
        let xg = xb + d * DVec2::from_angle(angle);
        let cap = *l.capillary().unwrap();
        match l.pair(xb, rb, xg, rg) {
            None => prop_assert!(d >= rb + rg - 1e-15 * (rb + rg)),
            Some(p) => {
                // Along the line of centres: the cross product vanishes to round-off.
                let sep = xg - xb;
                prop_assert!(approx::abs_diff_eq!(p.on_bubble.perp_dot(sep), 0.0, epsilon = 1e-12 * p.on_bubble.length() * sep.length() + 1e-300));
                // Never above 2 R_p T_s sin²(θ/2) (× π in 3D), to a few ulps.
                prop_assert!(p.capillary <= cap.max_force(rg) * (1.0 + 8.0 * f64::EPSILON));
                // Positive capillary pulls the bubble towards the grain.
                if p.capillary > 0.0 && sep.length() > 0.0 {
                    prop_assert!(p.on_bubble.dot(sep) > 0.0);
                }
                // No three-phase contact line when one circle holds the other.
                if p.contact_line_angle.is_none() {
                    prop_assert_eq!(p.capillary, 0.0);
                    prop_assert!(d <= (rb - rg).abs() * (1.0 + 1e-12));
                }
            }
        }
    }

    #[test]
    fn capillary_vanishes_without_overlap(
        (rb, rg, _, angle) in pair_geometry(),
        gap in 0.0..1e-2f64,
        sphere in any::<bool>(),
    ) {
        let cap = Capillary::new(&CapillaryConfig::default(), volume(sphere)).unwrap();
        let d = (rb + rg) * (1.0 + gap);
        prop_assert_eq!(cap.force_at_distance(rg, rb, d), 0.0);
        prop_assert!(contact_line_angle(rg, rb, d).is_none());
        let l = law(sphere, 1, 0.5);
        prop_assert!(l.pair(DVec2::ZERO, rb, d * DVec2::from_angle(angle), rg).is_none());
    }

    #[test]
    fn bubble_grain_forces_are_equal_and_opposite(
        bubbles in prop::collection::vec((0.0..6e-3f64, 0.0..6e-3f64, 5e-4..2e-3f64), 1..4),
        grains in prop::collection::vec((0.0..6e-3f64, 0.0..6e-3f64, 5e-4..2e-3f64), 1..12),
        contact in 0u8..3,
        sphere in any::<bool>(),
    ) {
        let l = law(sphere, contact, 0.6);
        let unzip = |set: &[(f64, f64, f64)]| {
            let x: Vec<DVec2> = set.iter().map(|&(x, y, _)| DVec2::new(x, y)).collect();
            let r: Vec<f64> = set.iter().map(|&(_, _, r)| r).collect();
            (x, vec![DVec2::ZERO; set.len()], vec![0.0; set.len()], r, vec![1.0; set.len()])
        };
        let (bx, bv, bw, br, bm) = unzip(&bubbles);
        let (gx, gv, gw, gr, gm) = unzip(&grains);
        let bview = BodyView::new(&bx, &bv, &bw, &br, &bm);
        let gview = BodyView::new(&gx, &gv, &gw, &gr, &gm);
        let (mut on_b, mut on_g) = (Loads::new(bview.len()), Loads::new(gview.len()));
        l.on_bubbles(gview).accumulate(0.0, &bview, &mut on_b);
        l.on_grains(bview).accumulate(0.0, &gview, &mut on_g);
        // One pass gives the same numbers as the two sources.
        let (mut both_b, mut both_g) = (Loads::new(bview.len()), Loads::new(gview.len()));
        l.accumulate_both(&bview, &gview, &mut both_b, &mut both_g);
        prop_assert_eq!(&both_b, &on_b);
        prop_assert_eq!(&both_g, &on_g);
        // Pair by pair the grain gets exactly the negated force, so the totals cancel up to
        // the rounding of the sums.
        let total: DVec2 = on_b.force.iter().chain(&on_g.force).copied().sum();
        let scale: f64 = on_b.force.iter().chain(&on_g.force).map(|f| f.length()).sum();
        prop_assert!(total.length() <= 1e-14 * scale + 1e-300);
        prop_assert!(on_b.torque.iter().chain(&on_g.torque).all(|&t| t == 0.0));
        // Bubble–bubble contact within the set: the forces cancel too.
        let mut pairs = BubblePairs::new(&LinearContact::default()).unwrap();
        let mut own = Loads::new(bview.len());
        pairs.accumulate(0.0, &bview, &mut own);
        let total: DVec2 = own.force.iter().copied().sum();
        let scale: f64 = own.force.iter().map(|f| f.length()).sum();
        prop_assert!(total.length() <= 1e-14 * scale + 1e-300);
    }

    #[test]
    fn growth_is_monotone_in_depth_and_reversible(
        top_pressure in 1e3..1e8f64,
        top_height in 0.01..100.0f64,
        r0 in 1e-5..1e-2f64,
        start in 0.0..1.0f64,
        path in prop::collection::vec(0.0..1.0f64, 1..20),
        sphere in any::<bool>(),
    ) {
        let hydro = Hydrostatic::new(&HydrostaticConfig { top_pressure, top_height, ..Default::default() }).unwrap();
        let y0 = start * top_height;
        let mut b = Bubbles::new(volume(sphere), &hydro, &[BubbleSpec::new(DVec2::new(0.0, y0), r0)], &mut Vec::new()).unwrap();
        let mut last: Option<(f64, f64)> = None;
        let mut heights: Vec<f64> = path.iter().map(|s| s * top_height).collect();
        heights.sort_by(f64::total_cmp);
        // Monotone: higher (shallower) means larger.
        for &y in &heights {
            b.set_position(0, DVec2::new(0.0, y));
            b.grow(&hydro, 1.0);
            let r = b.radii()[0];
            if let Some((y_prev, r_prev)) = last {
                prop_assert!(y >= y_prev && r >= r_prev, "y {y_prev} → {y}, R {r_prev} → {r}");
            }
            last = Some((y, r));
        }
        // Reversible: wander down and up, come back, get the starting radius back.
        for &s in path.iter().rev() {
            b.set_position(0, DVec2::new(0.0, s * top_height));
            b.grow(&hydro, 1.0);
        }
        b.set_position(0, DVec2::new(0.0, y0));
        b.grow(&hydro, 1.0);
        prop_assert!(approx::relative_eq!(b.radii()[0], r0, epsilon = 0.0, max_relative = 4.0 * f64::EPSILON));
    }

    #[test]
    fn walls_push_into_the_box(x in -0.01..0.11f64, y in -0.01..0.21f64, r in 1e-4..5e-3f64) {
        let w = Walls::new(&WallsConfig {
            min: DVec2::ZERO,
            max: DVec2::new(0.1, 0.2),
            contact: LinearContact::default(),
        })
        .unwrap();
        let f = w.force(DVec2::new(x, y), r);
        if x - r > 0.0 && x + r < 0.1 && y - r > 0.0 && y + r < 0.2 {
            prop_assert_eq!(f, DVec2::ZERO);
        }
        if x < r && x + r < 0.1 { prop_assert!(f.x > 0.0); }
        if y > 0.2 - r && y - r > 0.0 { prop_assert!(f.y < 0.0); }
    }
}

/// Stepping N + M steps equals stepping N, saving the states, rebuilding and stepping M, bit
/// for bit (the restart contract).
#[test]
fn restart_from_states_is_bit_for_bit() {
    let hydro = Hydrostatic::new(&HydrostaticConfig {
        top_pressure: 1e5,
        ..Default::default()
    })
    .unwrap();
    let specs = [
        BubbleSpec::new(DVec2::new(0.01, 0.003), 1e-3),
        BubbleSpec {
            drive: Drive::VerticalVelocity { velocity: 0.2 },
            ..BubbleSpec::new(DVec2::new(0.02, 0.003), 1.2e-3)
        },
    ];
    let walls = Walls::new(&WallsConfig {
        min: DVec2::ZERO,
        max: DVec2::new(0.03, 0.06),
        contact: LinearContact::default(),
    })
    .unwrap();
    let run = |b: &mut Bubbles, from: usize, to: usize| {
        let mut it = Integrator::new(b.len());
        let dt = 1e-5;
        for n in from..to {
            let mut sources = (hydro.gravity_buoyancy(b.volume()), walls);
            it.step(b, n as f64 * dt, dt, &mut sources);
            b.grow(&hydro, dt);
        }
    };
    let mut straight = Bubbles::new(Volume::default(), &hydro, &specs, &mut Vec::new()).unwrap();
    run(&mut straight, 0, 3000);
    let mut first = Bubbles::new(Volume::default(), &hydro, &specs, &mut Vec::new()).unwrap();
    run(&mut first, 0, 1000);
    let mut resumed = Bubbles::from_states(Volume::default(), &first.states()).unwrap();
    run(&mut resumed, 1000, 3000);
    assert_eq!(resumed.states(), straight.states());
    assert!(straight.positions()[0].y > 0.003);
    assert_eq!(straight.velocities()[1].y, 0.2);
}
