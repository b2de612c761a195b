//! The `bubble/*` validation cases at `Mode::Quick`, through the same code path as
//! `ebullition validate --case bubble/`.

use ebullition_validation::Mode;
use ebullition_validation::validate::assert_passes;

#[test]
fn growth_2d() {
    assert_passes("bubble/growth-2d", Mode::Quick);
}

#[test]
fn growth_3d() {
    assert_passes("bubble/growth-3d", Mode::Quick);
}

#[test]
fn capillary_max() {
    assert_passes("bubble/capillary-max", Mode::Quick);
}

#[test]
fn detachment() {
    assert_passes("bubble/detachment", Mode::Quick);
}

#[test]
fn detachment_contact() {
    assert_passes("bubble/detachment-contact", Mode::Quick);
}

#[test]
fn contact_momentum() {
    assert_passes("bubble/contact-momentum", Mode::Quick);
}

#[test]
fn free_rise() {
    assert_passes("bubble/free-rise", Mode::Quick);
}
