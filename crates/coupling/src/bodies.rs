//! How the stepper treats every body's fluid load: the internal-fluid term of the body
//! equation, and the filter over successive steps' loads.

/// Whether the body equation includes the internal-fluid term.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum InternalFluidTerm {
    /// ρ_f d/dt Σ α_c u_c h² b (and its torque) on the right-hand side. The default; without
    /// it the added mass is wrong (docs/model.md §2).
    #[default]
    Included,
    /// Left out, as in the paper's step list (for demonstrating the error).
    Omitted,
}

/// How a body combines the fluid loads of successive steps ([`crate::Simulation::set_load_filter`]).
///
/// The direct forcing targets the half-step velocity u = u* + F/(2ρ), so the fluid momentum at
/// the markers overshoots by the correction and the next step takes it back: the load carries a
/// mode that alternates sign from step to step (factor −1 per step with an exact correction,
/// 1 − 2κ with passes that remove a fraction κ). A fixed or prescribed body does not care; a
/// free light body answers it and the coupling diverges. The mean of the last two loads removes
/// that mode exactly, keeps a steady load exact, and keeps the impulse given to the body equal
/// to that given to the fluid up to half of one step's load (no drift).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum LoadFilter {
    /// Each step's load as it comes.
    None,
    /// The mean of this step's and the previous step's load.
    #[default]
    TwoStepMean,
}
