//! The 2-point hat kernel φ(r) = max(0, 1 − |r|): bilinear interpolation. It satisfies the
//! partition of unity and the zero first moment, but its derivative jumps at the nodes.

/// The 2-point hat kernel φ(r), `r` in lattice units.
#[inline]
pub fn hat2(r: f64) -> f64 {
    (1.0 - r.abs()).max(0.0)
}
