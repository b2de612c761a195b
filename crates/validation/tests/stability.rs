//! The limits `check` cites from the stability map (docs/stability.md) hold on the map's own
//! scene: each is run on both sides, the full number of steps.

use ebullition_io::scene::check::{
    BUILT_IN_THROUGHPUT, CONTACT_PERIOD_STEPS, GRID_REYNOLDS_DIVERGED, GRID_REYNOLDS_STABLE,
    LIGHT_GRAIN_RATIO_RAN, check,
};
use ebullition_validation::stability::{FULL_STEPS, MapAxis, MapPoint, Verdict, plan, run_point};

/// The full plan's point on `axis` and `row` at `value`.
fn point(axis: MapAxis, row: &str, value: f64) -> MapPoint {
    plan(false)
        .points
        .into_iter()
        .find(|p| p.axis == axis && p.row == row && p.value == value)
        .unwrap_or_else(|| panic!("no point {row} = {value}"))
}

fn grid_reynolds(p: &MapPoint) -> f64 {
    check(&p.scene, BUILT_IN_THROUGHPUT, "built-in").derived["grid_reynolds"]
        .as_f64()
        .unwrap()
}

#[test]
fn bgk_holds_to_the_grid_reynolds_number_check_accepts_and_diverges_past_it() {
    let held = point(MapAxis::TauMinusHalf, "bgk", 3e-2);
    let lost = point(MapAxis::TauMinusHalf, "bgk", 1e-2);
    assert!((grid_reynolds(&held) / GRID_REYNOLDS_STABLE - 1.0).abs() < 0.01);
    assert!((grid_reynolds(&lost) / GRID_REYNOLDS_DIVERGED - 1.0).abs() < 0.01);
    let r = run_point(&held, FULL_STEPS);
    assert_eq!(r.verdict, Verdict::Stable, "{:?}", r.message);
    let r = run_point(&lost, FULL_STEPS);
    assert_eq!(r.verdict, Verdict::Diverged);
    assert!(r.cause.unwrap().starts_with("fluid"), "{:?}", r.cause);
    // MRT holds where BGK did not.
    let mrt = run_point(&point(MapAxis::TauMinusHalf, "mrt", 1e-2), FULL_STEPS);
    assert_eq!(mrt.verdict, Verdict::Stable, "{:?}", mrt.message);
}

#[test]
fn light_grains_on_the_immersed_boundary_diverge_below_the_ratio_check_names() {
    let r = run_point(&point(MapAxis::DensityRatio, "grains-ibm", 1.5), FULL_STEPS);
    assert_eq!(r.verdict, Verdict::Diverged, "{r:?}");
    let r = run_point(
        &point(MapAxis::DensityRatio, "grains-ibm", LIGHT_GRAIN_RATIO_RAN),
        FULL_STEPS,
    );
    assert_ne!(r.verdict, Verdict::Diverged, "{:?}", r.message);
}

#[test]
fn bonds_survive_from_about_the_contact_period_check_accepts() {
    // check warns below CONTACT_PERIOD_STEPS (120); the map's cluster keeps its bonds from 100
    // steps a period on partially saturated cells and from 150 on the immersed boundary, and
    // loses them at 70 on both.
    assert!((100.0..=150.0).contains(&CONTACT_PERIOD_STEPS));
    let psm = run_point(
        &point(MapAxis::ContactPeriod, "grains-psm", 100.0),
        FULL_STEPS,
    );
    assert_eq!(psm.verdict, Verdict::Stable, "{:?}", psm.message);
    let ibm = run_point(
        &point(MapAxis::ContactPeriod, "grains-ibm", 150.0),
        FULL_STEPS,
    );
    assert_eq!(ibm.verdict, Verdict::Stable, "{:?}", ibm.message);
    assert_eq!(ibm.broken_bonds, 0);
    for row in ["grains-psm", "grains-ibm"] {
        let lost = run_point(&point(MapAxis::ContactPeriod, row, 70.0), FULL_STEPS);
        assert_eq!(lost.verdict, Verdict::BondsLost, "{row}: {lost:?}");
    }
}
