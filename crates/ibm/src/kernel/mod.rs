//! Regularised delta kernels: the weights that tie a Lagrangian marker to the lattice nodes
//! around it.
//!
//! **Which one should I use?** [`DeltaKernel::Peskin4`] is the smoothest and the most forgiving
//! about marker spacing (it reaches two cells either side), and the default. [`DeltaKernel::Roma3`]
//! costs 9 nodes instead of 16 and keeps the pores between close grains open with a larger
//! hydraulic radius (the sand preset uses it). [`DeltaKernel::Hat2`] (bilinear) is the cheapest and
//! the least smooth: force and velocity jump as a marker crosses a cell.
//!
//! The two-dimensional kernel is the tensor product D(x, y) = φ(x) φ(y) of a one-dimensional φ
//! in lattice units (h = 1). All three satisfy the partition of unity Σ_j φ(x − j) = 1 and the
//! first-moment condition Σ_j (x − j) φ(x − j) = 0 for every x, so interpolation is exact for
//! linear fields and spreading conserves force and torque.

mod hat2;
mod peskin4;
mod roma3;

pub use hat2::hat2;
pub use peskin4::peskin4;
pub use roma3::roma3;

use serde::{Deserialize, Serialize};

/// The regularised delta kernel of an immersed boundary.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[non_exhaustive]
pub enum DeltaKernel {
    /// Peskin (2002) 4-point kernel, support 4 cells (half-width 2). The default.
    #[default]
    Peskin4,
    /// Roma, Peskin & Berger (1999) 3-point kernel, support 3 cells (half-width 1.5).
    Roma3,
    /// The 2-point hat (bilinear interpolation), support 2 cells (half-width 1).
    Hat2,
}

impl DeltaKernel {
    /// All kernels, for tests and sweeps.
    pub const ALL: [DeltaKernel; 3] = [DeltaKernel::Peskin4, DeltaKernel::Roma3, DeltaKernel::Hat2];

    /// The one-dimensional weight φ(r) at distance `r` (lattice units) from the marker.
    #[inline]
    pub fn weight(self, r: f64) -> f64 {
        match self {
            DeltaKernel::Peskin4 => peskin4(r),
            DeltaKernel::Roma3 => roma3(r),
            DeltaKernel::Hat2 => hat2(r),
        }
    }

    /// Half the support width in lattice units: φ(r) = 0 for |r| ≥ this.
    pub fn half_width(self) -> f64 {
        match self {
            DeltaKernel::Peskin4 => 2.0,
            DeltaKernel::Roma3 => 1.5,
            DeltaKernel::Hat2 => 1.0,
        }
    }

    /// Number of lattice nodes per axis that a marker touches (4, 3 or 2).
    pub fn support(self) -> usize {
        match self {
            DeltaKernel::Peskin4 => 4,
            DeltaKernel::Roma3 => 3,
            DeltaKernel::Hat2 => 2,
        }
    }

    /// A short name for reports.
    pub fn name(self) -> &'static str {
        match self {
            DeltaKernel::Peskin4 => "peskin4",
            DeltaKernel::Roma3 => "roma3",
            DeltaKernel::Hat2 => "hat2",
        }
    }

    /// The nodes and one-dimensional weights along one axis for a marker at index-space
    /// coordinate `s` (the marker position minus ½, since node j sits at j + ½).
    ///
    /// Returns the first (unwrapped) node index and `support()` weights, of which the ones past
    /// `support()` are zero. All nodes of one marker share one square root: with r the offset
    /// from the node below or nearest, the weights are the closed forms below (each equal to
    /// [`DeltaKernel::weight`] at that node's distance, to round-off; tested).
    #[inline]
    pub(crate) fn axis_weights(self, s: f64) -> (i64, [f64; 4]) {
        match self {
            DeltaKernel::Peskin4 => {
                // Nodes i − 1 … i + 2, i = ⌊s⌋, r = s − i ∈ [0, 1), q = √(1 + 4r − 4r²).
                let i = s.floor();
                let r = s - i;
                let q = (1.0 + 4.0 * r - 4.0 * r * r).max(0.0).sqrt();
                let w = [
                    (3.0 - 2.0 * r - q) * 0.125,
                    (3.0 - 2.0 * r + q) * 0.125,
                    (1.0 + 2.0 * r + q) * 0.125,
                    (1.0 + 2.0 * r - q) * 0.125,
                ];
                (i as i64 - 1, w.map(|x| x.max(0.0)))
            }
            DeltaKernel::Roma3 => {
                // Nodes first … first + 2, r = s − (first + 1) ∈ (−½, ½], q = √(1 − 3r²).
                let first = (s - 1.5).floor() as i64 + 1;
                let r = s - (first + 1) as f64;
                let q = (1.0 - 3.0 * r * r).max(0.0).sqrt();
                // Products with the reciprocals rather than divisions (this runs once per
                // marker and axis each step); the stencil renormalises the sum anyway.
                const SIXTH: f64 = 1.0 / 6.0;
                const THIRD: f64 = 1.0 / 3.0;
                let w = [
                    (2.0 - 3.0 * r - q) * SIXTH,
                    (1.0 + q) * THIRD,
                    (2.0 + 3.0 * r - q) * SIXTH,
                    0.0,
                ];
                (first, w.map(|x| x.max(0.0)))
            }
            DeltaKernel::Hat2 => {
                let i = s.floor();
                let r = s - i;
                (i as i64, [1.0 - r, r, 0.0, 0.0])
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::abs_diff_eq;

    #[test]
    fn kernels_vanish_outside_their_support_and_are_even() {
        for k in DeltaKernel::ALL {
            let w = k.half_width();
            assert_eq!(k.weight(w), 0.0);
            assert_eq!(k.weight(-w - 0.3), 0.0);
            for r in [0.0, 0.1, 0.5, 0.9, 1.2, 1.7] {
                assert!(
                    abs_diff_eq!(k.weight(r), k.weight(-r), epsilon = 1e-15),
                    "{k:?} at {r}"
                );
                assert!(k.weight(r) >= 0.0);
            }
        }
    }

    #[test]
    fn kernels_are_continuous_at_their_breakpoints() {
        for (k, b) in [(DeltaKernel::Peskin4, 1.0), (DeltaKernel::Roma3, 0.5)] {
            let eps = 1e-9;
            assert!(
                abs_diff_eq!(k.weight(b - eps), k.weight(b + eps), epsilon = 1e-7),
                "{k:?}"
            );
        }
    }

    #[test]
    fn closed_form_axis_weights_match_the_kernel() {
        for k in DeltaKernel::ALL {
            for m in 0..=200 {
                let s = 3.0 + m as f64 / 100.0;
                let (first, w) = k.axis_weights(s);
                for (a, &wa) in w.iter().enumerate().take(k.support()) {
                    let direct = k.weight(s - (first + a as i64) as f64);
                    assert!(
                        abs_diff_eq!(wa, direct, epsilon = 1e-14),
                        "{k:?} s={s} node {a}"
                    );
                }
            }
        }
    }

    #[test]
    fn axis_weights_cover_the_whole_kernel() {
        for k in DeltaKernel::ALL {
            for s in [3.0, 3.2, 3.5, 3.999] {
                let (first, w) = k.axis_weights(s);
                let sum: f64 = w.iter().sum();
                assert!(
                    abs_diff_eq!(sum, 1.0, epsilon = 1e-14),
                    "{k:?} s={s} sum={sum}"
                );
                assert!(first as f64 <= s + 1.0 && first as f64 >= s - k.half_width());
            }
        }
    }
}
