//! The `lbm/*` validation cases at `Mode::Quick`: the same code path as `ebullition validate`.

use ebullition_validation::Mode;
use ebullition_validation::validate::assert_passes;

#[test]
fn couette() {
    assert_passes("lbm/couette", Mode::Quick);
}

#[test]
fn poiseuille_bgk() {
    assert_passes("lbm/poiseuille-bgk", Mode::Quick);
}

#[test]
fn poiseuille_trt() {
    assert_passes("lbm/poiseuille-trt", Mode::Quick);
}

#[test]
fn taylor_green() {
    assert_passes("lbm/taylor-green", Mode::Quick);
}

#[test]
fn taylor_green_order() {
    assert_passes("lbm/taylor-green-order", Mode::Quick);
}

#[test]
fn conservation() {
    assert_passes("lbm/conservation", Mode::Quick);
}

#[test]
fn hydrostatic() {
    assert_passes("lbm/hydrostatic", Mode::Quick);
}

#[test]
fn extreme_tau_trt() {
    assert_passes("lbm/extreme-tau-trt", Mode::Quick);
}

#[test]
fn extreme_tau_mrt() {
    assert_passes("lbm/extreme-tau-mrt", Mode::Quick);
}

#[test]
fn extreme_tau_bgk() {
    assert_passes("lbm/extreme-tau-bgk", Mode::Quick);
}

#[test]
fn shear_layer_bgk() {
    assert_passes("lbm/shear-layer-bgk", Mode::Quick);
}

#[test]
fn shear_layer_trt() {
    assert_passes("lbm/shear-layer-trt", Mode::Quick);
}

#[test]
fn shear_layer_mrt() {
    assert_passes("lbm/shear-layer-mrt", Mode::Quick);
}
