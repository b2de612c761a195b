//! The Peskin (2002) 4-point kernel. Peskin, C. S., "The immersed boundary method",
//! Acta Numerica 11 (2002) 479–517, doi:10.1017/S0962492902000077, eq. 6.27.
//!
//! φ(r) = (3 − 2|r| + √(1 + 4|r| − 4r²)) / 8 for |r| ≤ 1,
//! φ(r) = (5 − 2|r| − √(−7 + 12|r| − 4r²)) / 8 for 1 ≤ |r| ≤ 2, and 0 beyond. It satisfies the
//! partition of unity, the zero first moment, the even–odd condition and Σ φ² = 3/8.

/// The Peskin 4-point kernel φ(r), `r` in lattice units.
#[inline]
pub fn peskin4(r: f64) -> f64 {
    let a = r.abs();
    if a < 1.0 {
        (3.0 - 2.0 * a + (1.0 + 4.0 * a - 4.0 * a * a).sqrt()) * 0.125
    } else if a < 2.0 {
        (5.0 - 2.0 * a - (-7.0 + 12.0 * a - 4.0 * a * a).max(0.0).sqrt()) * 0.125
    } else {
        0.0
    }
}
