//! The `ibm/*` validation cases at `Mode::Quick`, through the same code path as
//! `ebullition validate`.

use ebullition_validation::Mode;
use ebullition_validation::validate::assert_passes;

#[test]
fn ibm_momentum_balance() {
    assert_passes("ibm/momentum-balance", Mode::Quick);
}

#[test]
fn ibm_no_slip() {
    assert_passes("ibm/no-slip", Mode::Quick);
}

#[test]
fn ibm_no_slip_passes() {
    assert_passes("ibm/no-slip-passes", Mode::Quick);
}

#[test]
fn ibm_schafer_turek_2d1() {
    assert_passes("ibm/schafer-turek-2d1", Mode::Quick);
}

#[test]
fn ibm_settling_disk() {
    assert_passes("ibm/settling-disk", Mode::Quick);
}

#[test]
fn ibm_light_body_added_mass() {
    assert_passes("ibm/light-body-added-mass", Mode::Quick);
}

#[test]
fn ibm_light_body_explicit_virtual_mass() {
    assert_passes("ibm/light-body-explicit-virtual-mass", Mode::Quick);
}

#[test]
fn ibm_light_body_no_virtual_mass() {
    assert_passes("ibm/light-body-no-virtual-mass", Mode::Quick);
}

#[test]
fn ibm_light_body_convergence() {
    assert_passes("ibm/light-body-convergence", Mode::Quick);
}
