//! The crate's error enum and its warnings.
//!
//! Every configuration is checked when it is built ([`crate::Hydrostatic::new`],
//! [`crate::Bubbles::new`], [`crate::GrainInteraction::new`], …), so that stepping cannot fail
//! on bad parameters. Problems that make a run meaningless are [`BubbleError`]s; problems that
//! leave it well defined but probably not what was meant (a bubble denser than the fluid sinks)
//! are [`BubbleWarning`]s, pushed onto a `Vec` the caller passes in and may print or ignore.

use thiserror::Error;

/// What is wrong with a bubble configuration, and how to fix it.
#[derive(Clone, Debug, PartialEq, Error)]
#[non_exhaustive]
pub enum BubbleError {
    /// A bubble radius is zero, negative or not finite.
    #[error("bubble {index}: radius {radius} m is not positive; give every bubble a radius > 0")]
    NonPositiveRadius {
        /// Index of the bubble in the list.
        index: usize,
        /// The radius given (m).
        radius: f64,
    },
    /// A bubble's initial gas density is zero, negative or not finite.
    #[error(
        "bubble {index}: density {density} kg/m³ is not positive; give the gas a density > 0 (the paper uses 100 kg/m³)"
    )]
    NonPositiveDensity {
        /// Index of the bubble in the list.
        index: usize,
        /// The density given (kg/m³).
        density: f64,
    },
    /// A bubble's position, velocity or drive is not finite.
    #[error("bubble {index}: {what} is not finite ({value}); give finite numbers")]
    NonFiniteBubble {
        /// Index of the bubble in the list.
        index: usize,
        /// Which quantity (`"position"`, `"velocity"`, `"drive"`).
        what: &'static str,
        /// The offending value, as printed.
        value: String,
    },
    /// A bubble starts outside the vertical extent [0, H] of the domain, where the hydrostatic
    /// pressure is not defined.
    #[error(
        "bubble {index}: starts at height y = {y} m, outside the domain 0 ≤ y ≤ {top_height} m; move it inside or raise top_height"
    )]
    OutsideDomain {
        /// Index of the bubble in the list.
        index: usize,
        /// Its height (m).
        y: f64,
        /// The height of the domain's top H (m).
        top_height: f64,
    },
    /// The contact angle θ is outside (0, π).
    #[error(
        "contact angle θ = {angle_rad} rad is outside (0, π); give it in radians, e.g. 0.5236 for 30° (water on quartz)"
    )]
    ContactAngleOutOfRange {
        /// The angle given (rad).
        angle_rad: f64,
    },
    /// The hydrostatic pressure P = P_top + ρ_f g (H − y) is not positive somewhere in 0 ≤ y ≤ H,
    /// so the isothermal law P V = const has no solution there.
    #[error(
        "the hydrostatic pressure is {pressure} Pa ≤ 0 at y = {y} m (top_pressure = {top_pressure} Pa); raise top_pressure above 0 (the paper's gas sits near 1.0e7 Pa)"
    )]
    NonPositivePressure {
        /// The pressure at the top P_top (Pa).
        top_pressure: f64,
        /// Height where P is lowest (m).
        y: f64,
        /// The pressure there (Pa).
        pressure: f64,
    },
    /// A scalar parameter is outside its allowed range.
    #[error("{name} = {value} is invalid: it must be {expected}")]
    InvalidParameter {
        /// The parameter's name, as in the config.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range, in words.
        expected: &'static str,
    },
    /// Per-bubble data of the wrong length (a restart state, added masses, …).
    #[error("{what}: {got} entries for {expected} bubbles; give one entry per bubble")]
    LengthMismatch {
        /// Which data.
        what: &'static str,
        /// Entries given.
        got: usize,
        /// Bubbles there are.
        expected: usize,
    },
}

/// Checks that `value` is finite and `> 0`.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, BubbleError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(BubbleError::InvalidParameter {
            name,
            value,
            expected: "finite and > 0",
        })
    }
}

/// Checks that `value` is finite and `≥ 0`.
pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<f64, BubbleError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(BubbleError::InvalidParameter {
            name,
            value,
            expected: "finite and ≥ 0",
        })
    }
}

/// Something legal but probably unintended; the run is still well defined.
#[derive(Clone, Debug, PartialEq, Error)]
#[non_exhaustive]
pub enum BubbleWarning {
    /// The bubble's gas is denser than the fluid: (ρ_b − ρ_f) V g points down and it will sink.
    #[error(
        "bubble {index}: gas density {density} kg/m³ is above the fluid's {fluid_density} kg/m³, so it will sink; lower its density if it should rise"
    )]
    DenserThanFluid {
        /// Index of the bubble.
        index: usize,
        /// Its gas density ρ_b (kg/m³).
        density: f64,
        /// The fluid density ρ_f (kg/m³).
        fluid_density: f64,
    },
    /// The largest capillary force is below 1 % of the bubble's net buoyancy, so surface tension
    /// cannot hold it on a grain (docs/model.md §4: with b = 1 m this is the normal case in 2D).
    #[error(
        "bubble {index}: the largest capillary force is {ratio:.3e} of its net buoyancy (below 1 %), so grains cannot hold it by surface tension"
    )]
    CapillaryNegligible {
        /// Index of the bubble.
        index: usize,
        /// Largest capillary force / |(ρ_b − ρ_f) V g|.
        ratio: f64,
    },
}
