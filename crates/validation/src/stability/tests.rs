use super::*;
use ebullition_io::scene::Scene;

/// The base point runs its steps and keeps every bond: what makes `bonds-lost` a verdict on
/// the setting, not on the scene.
#[test]
fn the_base_point_runs_and_keeps_its_bonds() {
    let base = MapPoint {
        axis: MapAxis::TauMinusHalf,
        row: "mrt",
        value: 3e-3,
        scene: base_scene(),
        steps_factor: 1.0,
    };
    let r = run_point(&base, QUICK_STEPS);
    assert_eq!(r.verdict, Verdict::Stable, "{:?}", r.message);
    assert_eq!(r.steps, QUICK_STEPS);
    assert!(r.bonds >= 15, "{} bonds", r.bonds);
    assert_eq!(r.broken_bonds, 0);
    assert!(r.max_mach > 0.0 && r.max_mach < 0.1, "Ma {}", r.max_mach);
}

/// Every point changes what its axis says and keeps h and Δt; the contact axis reaches its
/// steps per period.
#[test]
fn the_points_change_one_thing() {
    let base = base_scene();
    let l0 = base.lattice.clone().unwrap();
    let period = |s: &Scene| derived(s).contact_period.unwrap().fluid_steps;
    for p in plan(false).points {
        let l = p.scene.lattice.as_ref().unwrap();
        let nu = (l.tau - 0.5) * l.spacing * l.spacing / (3.0 * l.dt);
        assert!((p.scene.fluid.viscosity / nu - 1.0).abs() < 1e-9);
        if p.axis == MapAxis::TauFixedViscosity {
            // ν of τ − ½ = 1e-2 at the base's Δt; the same simulated time; the base's period.
            assert!((nu / (1e-2 * l0.spacing * l0.spacing / (3.0 * l0.dt)) - 1.0).abs() < 1e-9);
            assert!((l.tau - 0.5 - p.value).abs() < 1e-15);
            assert!((p.steps_factor * l.dt / l0.dt - 1.0).abs() < 1e-12);
            assert!((period(&p.scene) / period(&base) - 1.0).abs() < 1e-9);
            continue;
        }
        assert_eq!(p.steps_factor, 1.0);
        assert_eq!((l.spacing, l.dt), (l0.spacing, l0.dt));
        match p.axis {
            MapAxis::TauMinusHalf => assert!((l.tau - 0.5 - p.value).abs() < 1e-15),
            MapAxis::DensityRatio => {
                let rho = if p.row == "bubble" {
                    p.scene.bubble[0].density
                } else {
                    p.scene.dem.as_ref().unwrap().density
                };
                assert!((rho / p.scene.fluid.density / p.value - 1.0).abs() < 1e-12);
            }
            MapAxis::ContactPeriod => {
                let n = period(&p.scene);
                assert!((n / p.value - 1.0).abs() < 1e-9, "{n} against {}", p.value);
            }
            MapAxis::TauFixedViscosity => unreachable!(),
        }
    }
}

fn point(row: &'static str, value: f64, verdict: Verdict) -> PointResult {
    PointResult {
        axis: MapAxis::TauMinusHalf,
        row,
        value,
        verdict,
        cause: (verdict == Verdict::Diverged).then_some("fluid-nan"),
        message: None,
        steps: 1,
        bonds: 0,
        broken_bonds: 0,
        max_mach: 0.0,
        max_density_deviation: 0.0,
        fluid_steps_per_contact_period: None,
        wall_s: 0.0,
    }
}

/// A row's stable range is the run of stable values down from its largest; a failure above a
/// stable value ends it there.
#[test]
fn limits_walk_down_from_the_largest_value() {
    use Verdict::*;
    let pts = vec![
        point("a", 1e-3, Diverged),
        point("a", 1e-2, BondsLost),
        point("a", 1e-1, Stable),
        point("a", 1e-5, Stable),
        point("b", 1e-1, Diverged),
        point("b", 1e-2, Stable),
    ];
    let l = report::limits(&pts);
    assert_eq!(l[0].stable_from, Some(1e-1));
    assert_eq!(l[0].runs_from, Some(1e-2));
    assert_eq!(l[0].last_failure, Some((1e-2, "bonds-lost".to_string())));
    assert_eq!(l[1].stable_from, None);
    assert_eq!(l[1].runs_from, None);
    assert_eq!(l[1].last_failure, Some((1e-1, "fluid-nan".to_string())));
}
