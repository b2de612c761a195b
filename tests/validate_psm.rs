//! The `psm/*` validation cases at `Mode::Quick`, through the same code path as
//! `ebullition validate`.

use ebullition_validation::Mode;
use ebullition_validation::validate::assert_passes;

#[test]
fn psm_permeability_square_array() {
    assert_passes("psm/permeability-square-array", Mode::Quick);
}

#[test]
fn psm_release_start() {
    assert_passes("psm/release-start", Mode::Quick);
}

#[test]
fn psm_weighting_tau() {
    assert_passes("psm/weighting-tau", Mode::Quick);
}

#[test]
fn psm_schafer_turek_2d1() {
    assert_passes("psm/schafer-turek-2d1", Mode::Quick);
}

#[test]
fn psm_settling_disk() {
    assert_passes("psm/settling-disk", Mode::Quick);
}

#[test]
fn psm_lubrication() {
    assert_passes("psm/lubrication", Mode::Quick);
}

#[test]
fn psm_random_bed_permeability() {
    assert_passes("psm/random-bed-permeability", Mode::Quick);
}

#[test]
fn psm_schafer_turek_2d2() {
    assert_passes("psm/schafer-turek-2d2", Mode::Quick);
}
