//! The `dem/*` validation cases at `Mode::Quick`, through the same code path as
//! `ebullition validate`.

use ebullition_validation::Mode;
use ebullition_validation::validate::assert_passes;

#[test]
fn restitution() {
    assert_passes("dem/restitution", Mode::Quick);
}

#[test]
fn critical_step() {
    assert_passes("dem/critical-step", Mode::Quick);
}

#[test]
fn incline_roll() {
    assert_passes("dem/incline-roll", Mode::Quick);
}

#[test]
fn incline_slide() {
    assert_passes("dem/incline-slide", Mode::Quick);
}

#[test]
fn energy() {
    assert_passes("dem/energy", Mode::Quick);
}

#[test]
fn momentum() {
    assert_passes("dem/momentum", Mode::Quick);
}

#[test]
fn bond_pull() {
    assert_passes("dem/bond-pull", Mode::Quick);
}

#[test]
fn bond_shear() {
    assert_passes("dem/bond-shear", Mode::Quick);
}

#[test]
fn cantilever() {
    assert_passes("dem/cantilever", Mode::Quick);
}

#[test]
fn deposition() {
    assert_passes("dem/deposition", Mode::Quick);
}
