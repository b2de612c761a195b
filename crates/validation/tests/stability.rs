//! The limits `check` cites from the stability map (docs/stability.md) hold on the map's own
//! scene: each is run on both sides, the full number of steps.

use ebullition_io::scene::check::{
    CONTACT_PERIOD_STEPS, LIGHT_GRAIN_RATIO_RAN, TAU_HALF_DIVERGED, TAU_HALF_HELD,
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

#[test]
fn bgk_diverges_below_the_tau_check_accepts_at_one_step_and_at_one_viscosity() {
    // At the base's Δt: held at 3e-2, diverged at 1e-2 (grid Reynolds 1.6 and 4.8).
    let r = run_point(&point(MapAxis::TauMinusHalf, "bgk", 3e-2), FULL_STEPS);
    assert_eq!(r.verdict, Verdict::Stable, "{:?}", r.message);
    let r = run_point(
        &point(MapAxis::TauMinusHalf, "bgk", TAU_HALF_DIVERGED),
        FULL_STEPS,
    );
    assert_eq!(r.verdict, Verdict::Diverged);
    assert!(r.cause.unwrap().starts_with("fluid"), "{:?}", r.cause);
    // At one viscosity (the grid Reynolds number kept, the Mach number halved and doubled):
    // diverged at 2.5e-3 (Δt/4), ran at the τ − ½ check accepts (2Δt).
    let r = run_point(
        &point(MapAxis::TauFixedViscosity, "bgk", 2.5e-3),
        FULL_STEPS,
    );
    assert_eq!(r.verdict, Verdict::Diverged, "{r:?}");
    let r = run_point(
        &point(MapAxis::TauFixedViscosity, "bgk", TAU_HALF_HELD),
        FULL_STEPS,
    );
    assert_ne!(r.verdict, Verdict::Diverged, "{:?}", r.message);
    // MRT holds where BGK did not.
    let mrt = run_point(
        &point(MapAxis::TauMinusHalf, "mrt", TAU_HALF_DIVERGED),
        FULL_STEPS,
    );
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
