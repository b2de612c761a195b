//! The crate's one error type.

use glam::DVec2;

/// Everything that can go wrong when building or stepping a DEM system.
///
/// Each variant carries the diagnosis; its message says how to fix it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DemError {
    /// A parameter that must be positive and finite is not.
    #[error("{what} must be positive and finite, got {value}: {fix}")]
    NonPositive {
        /// Which parameter (with its unit).
        what: &'static str,
        /// The offending value.
        value: f64,
        /// How to fix it.
        fix: &'static str,
    },
    /// A parameter lies outside its allowed range.
    #[error("{what} = {value} lies outside [{lo}, {hi}]: {fix}")]
    OutOfRange {
        /// Which parameter.
        what: &'static str,
        /// The offending value.
        value: f64,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
        /// How to fix it.
        fix: &'static str,
    },
    /// A particle has a non-positive or non-finite radius, mass or inertia.
    #[error(
        "particle {index}: {what} = {value} must be positive and finite; give each disk a positive radius and density"
    )]
    BadParticle {
        /// The particle index.
        index: usize,
        /// Which property.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// Two particles overlap at the start by more than the tolerance.
    #[error(
        "particles {a} and {b} overlap by {depth:.3e} m at the start (more than {tolerance:.3e} m allowed): move them apart, generate the packing with a gap, or raise the initial-overlap tolerance"
    )]
    Overlap {
        /// First particle.
        a: usize,
        /// Second particle.
        b: usize,
        /// Overlap depth (m).
        depth: f64,
        /// Allowed overlap (m).
        tolerance: f64,
    },
    /// A particle overlaps a wall at the start by more than the tolerance.
    #[error(
        "particle {particle} overlaps wall {wall} by {depth:.3e} m at the start (more than {tolerance:.3e} m allowed): move the particle inside"
    )]
    WallOverlap {
        /// The particle.
        particle: usize,
        /// The wall index.
        wall: usize,
        /// Overlap depth (m).
        depth: f64,
        /// Allowed overlap (m).
        tolerance: f64,
    },
    /// A particle lies outside the domain.
    #[error(
        "particle {index} at ({x:.6e}, {y:.6e}) m lies outside the domain [{min:?}, {max:?}]: enlarge the domain or move the particle"
    )]
    OutsideDomain {
        /// The particle.
        index: usize,
        /// x (m).
        x: f64,
        /// y (m).
        y: f64,
        /// Domain lower corner (m).
        min: DVec2,
        /// Domain upper corner (m).
        max: DVec2,
    },
    /// A degenerate domain or one too small for its periodic images.
    #[error("bad domain: {reason}")]
    BadDomain {
        /// What is wrong and how to fix it.
        reason: String,
    },
    /// A fixed time step above the critical one (no sub-cycling asked for).
    #[error(
        "time step {dt_s:.3e} s exceeds the critical step {critical_s:.3e} s (limited by the {mode} mode): use TimeStep::FractionOfCritical, a step below the critical one, or Dem::advance, which sub-cycles"
    )]
    TimeStepAboveCritical {
        /// The requested step (s).
        dt_s: f64,
        /// The critical step 2/ω_max (s).
        critical_s: f64,
        /// Which mode limits it (normal, tangential, rotation, bond-normal, ...).
        mode: &'static str,
    },
    /// A bond names a particle that does not exist or bonds a particle to itself.
    #[error("bond ({a}, {b}) is invalid for {n} particles: bond two different existing particles")]
    BadBond {
        /// First particle.
        a: usize,
        /// Second particle.
        b: usize,
        /// Number of particles.
        n: usize,
    },
    /// Bonds were requested but no bond law was configured.
    #[error("bonds were given but the configuration has no bond law: set DemConfig::bond")]
    NoBondLaw,
    /// The state became non-finite while stepping.
    #[error(
        "particle {particle} became non-finite at step {step} (t = {time_s:.6e} s): the step is too large for the forces applied (external forces, added mass) — reduce it"
    )]
    Diverged {
        /// The step number.
        step: u64,
        /// The time (s).
        time_s: f64,
        /// The first non-finite particle.
        particle: usize,
    },
    /// Packing generation could not reach its target.
    #[error(
        "packing generation failed: {reason}; lower the area fraction, enlarge the region or narrow the radius range"
    )]
    Packing {
        /// What went wrong.
        reason: String,
    },
    /// A saved state ([`crate::DemState`]) does not fit the system it is restored into.
    #[error(
        "saved DEM state does not fit this system: {reason}; restore a state into a system built from the same scene"
    )]
    StateMismatch {
        /// What differs.
        reason: String,
    },
}
