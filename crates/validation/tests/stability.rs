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
    // check warns below CONTACT_PERIOD_STEPS (120), between where the map's cluster loses most
    // of its bonds on both couplings (70 steps a period: 12 and 14 of 15) and where it keeps
    // them all (150). At 100, between the two, the count is a few bonds of chaos (4 and 8).
    assert!((70.0..=150.0).contains(&CONTACT_PERIOD_STEPS));
    for row in ["grains-psm", "grains-ibm"] {
        let kept = run_point(&point(MapAxis::ContactPeriod, row, 150.0), FULL_STEPS);
        assert_eq!(kept.verdict, Verdict::Stable, "{row}: {:?}", kept.message);
        assert!(kept.broken_bonds <= 1, "{row}: {kept:?}");
        let lost = run_point(&point(MapAxis::ContactPeriod, row, 70.0), FULL_STEPS);
        assert_eq!(lost.verdict, Verdict::BondsLost, "{row}: {lost:?}");
    }
}
