//! The Roma, Peskin & Berger (1999) 3-point kernel. Roma, A. M., Peskin, C. S., Berger, M. J.,
//! "An adaptive version of the immersed boundary method", J. Comput. Phys. 153 (1999) 509–534,
//! doi:10.1006/jcph.1999.6293.
//!
//! φ(r) = (1 + √(1 − 3r²)) / 3 for |r| ≤ ½,
//! φ(r) = (5 − 3|r| − √(1 − 3(1 − |r|)²)) / 6 for ½ ≤ |r| ≤ 3/2, and 0 beyond. It satisfies the
//! partition of unity and the zero first moment.

/// The Roma 3-point kernel φ(r), `r` in lattice units.
#[inline]
pub fn roma3(r: f64) -> f64 {
    let a = r.abs();
    if a < 0.5 {
        (1.0 + (1.0 - 3.0 * a * a).sqrt()) / 3.0
    } else if a < 1.5 {
        let b = 1.0 - a;
        (5.0 - 3.0 * a - (1.0 - 3.0 * b * b).max(0.0).sqrt()) / 6.0
    } else {
        0.0
    }
}
