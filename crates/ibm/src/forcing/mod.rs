//! Multi-direct forcing: the corrections that make the fluid velocity at the markers equal to
//! the markers' prescribed velocity, sharing one force field and one velocity with the fluid.
//!
//! **Which one should I use?** [`Forcing::Implicit`] when the slip matters (validation, light
//! bubbles): it solves for the marker forces to a tolerance. [`Forcing::Passes`] with the
//! default 3 passes (Breugem 2012) when speed matters more (the sand scene): each unrelaxed
//! pass only shrinks the rigid-motion part of the slip by about 0.62 (Peskin 4), 0.49 (Roma 3)
//! or 0.34 (hat), and the report says how much slip is left.
//!
//! One pass (docs/model.md §2, lattice units, Δt = 1): interpolate u at the markers, form the slip
//! δU_k = U_k − u(X_k), spread δU_k Δs_k into δu, add δu to u and 2ρ δu to the force density
//! (ρ of the node, held fixed over the passes). The force on body b is the reaction,
//! F_b = −Σ_passes Σ_k 2 ρ_k δU_k Δs_k b with ρ_k the density interpolated at the marker, so
//! the force spread to the fluid equals minus the force on the markers to round-off.
//!
//! The implicit form solves M g = s for the marker strengths g (g_k = Σ δU_k Δs_k), with
//! M = I ∘ S symmetric positive (semi-)definite, by conjugate gradients (Wu & Shu 2009), and
//! applies g in one spread. Its residual is the remaining slip.

mod clustered;
mod conjugate_gradient;
mod multi_direct;

pub(crate) use clustered::ClusterScratch;
pub use clustered::TASK_ROWS;

pub(crate) use clustered::{
    clear as clustered_clear, invalidate as invalidate_split, passes as clustered_passes,
};
pub(crate) use conjugate_gradient::implicit;
pub(crate) use multi_direct::passes;

use serde::{Deserialize, Serialize};

/// How the slip at the markers is removed in each fluid step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub enum Forcing {
    /// The paper's unrelaxed passes, capped at `passes` (default 3).
    Passes {
        /// Number of interpolate–correct–spread passes, ≥ 1.
        passes: usize,
    },
    /// Conjugate gradients on M = interpolation ∘ spreading until the largest marker slip is
    /// at most `tolerance` times the largest slip before the correction (the slip the last
    /// fluid step produced), or below round-off of `reference_speed`.
    Implicit {
        /// Relative slip reduction per step, in (0, 1). Suggested: `1e-4`.
        tolerance: f64,
        /// The scene's velocity scale (lattice units, > 0): a slip below 1e-12 of it needs no
        /// iteration.
        reference_speed: f64,
        /// Iteration cap, ≥ 1. Suggested: `200`.
        max_iterations: usize,
    },
}

impl Default for Forcing {
    fn default() -> Self {
        Forcing::Passes { passes: 3 }
    }
}

/// What one forcing step did and how much slip is left (lattice units).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ForcingReport {
    /// Spreads applied to the fluid (the passes; 1 for the implicit form).
    pub passes: usize,
    /// Conjugate-gradient iterations (0 for passes).
    pub cg_iterations: usize,
    /// Largest |U_k − u(X_k)| before any correction.
    pub initial_max_slip: f64,
    /// Largest |U_k − u(X_k)| after the correction, from a fresh interpolation.
    pub max_slip: f64,
    /// Root mean square of the slip after the correction.
    pub rms_slip: f64,
    /// Largest prescribed marker speed |U_k|.
    pub max_marker_speed: f64,
    /// Markers whose stencil holds no fluid node (deep inside a wall); they exert no force.
    pub unsupported_markers: usize,
}
