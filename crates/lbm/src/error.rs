//! The crate's one error type.

use thiserror::Error;

/// What the divergence guard found wrong in a cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Quantity {
    /// The density or a velocity component is NaN or infinite.
    NotFinite,
    /// The density is zero or negative.
    NonPositiveDensity {
        /// The density found (lattice units).
        rho: f64,
    },
    /// The Mach number |u|/c_s exceeds the limit.
    Mach {
        /// The Mach number found.
        mach: f64,
        /// The limit it exceeded.
        limit: f64,
    },
}

impl std::fmt::Display for Quantity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Quantity::NotFinite => write!(f, "density or velocity is NaN/Inf"),
            Quantity::NonPositiveDensity { rho } => write!(f, "density {rho} is not positive"),
            Quantity::Mach { mach, limit } => write!(f, "Mach number {mach:.4} exceeds {limit}"),
        }
    }
}

/// Everything that can go wrong in `ebullition-lbm`. Every message says how to fix it.
#[derive(Clone, Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum LbmError {
    /// The grid has no cells.
    #[error("empty grid {nx} x {ny}: both nx and ny must be at least 1")]
    EmptyGrid {
        /// Cells in x.
        nx: usize,
        /// Cells in y.
        ny: usize,
    },
    /// The grid is too large to index with 32-bit cell numbers.
    #[error("grid {nx} x {ny} has more than 2^31 cells: use a smaller grid")]
    GridTooLarge {
        /// Cells in x.
        nx: usize,
        /// Cells in y.
        ny: usize,
    },
    /// A relaxation time is at or below the stability limit ½ (or not finite).
    #[error(
        "relaxation time {name} = {value} must be finite and > 0.5 (ν_lattice = (τ − ½)/3 > 0): \
         raise τ, or refine Δt/h so that ν Δt/h² > 0"
    )]
    TauTooSmall {
        /// Which relaxation time (`tau`, `tau_minus_max`, …).
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// A parameter is NaN, infinite or out of its range.
    #[error("parameter {name} = {value} is invalid: {hint}")]
    InvalidParameter {
        /// The parameter's name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What range it must lie in.
        hint: &'static str,
    },
    /// The lattice's configuration does not support this operation.
    #[error("{what} is not supported {with}: {hint}")]
    Unsupported {
        /// The operation.
        what: &'static str,
        /// The configuration that does not support it.
        with: &'static str,
        /// What to do instead.
        hint: &'static str,
    },
    /// One periodic edge is paired with a non-periodic one.
    #[error(
        "the {axis} edges must both be periodic or both non-periodic: set both to Periodic, \
         or neither"
    )]
    UnpairedPeriodic {
        /// `"x"` (left/right) or `"y"` (bottom/top).
        axis: &'static str,
    },
    /// A field slice has the wrong length.
    #[error(
        "field {name} has {got} values but the grid has {expected} cells: pass one value per cell, index i + nx*j"
    )]
    FieldLength {
        /// The field's name.
        name: &'static str,
        /// Its length.
        got: usize,
        /// nx * ny.
        expected: usize,
    },
    /// A field value is NaN or infinite, or a density is not positive.
    #[error(
        "field {name} at cell ({i}, {j}) is {value}: initial fields must be finite (and ρ > 0)"
    )]
    BadFieldValue {
        /// The field's name.
        name: &'static str,
        /// Cell index in x.
        i: usize,
        /// Cell index in y.
        j: usize,
        /// The value found.
        value: f64,
    },
    /// Gravity in the fluid is too strong for a weakly compressible solver.
    #[error(
        "gravity in the fluid gives a density contrast g·H/c_s² = {contrast:.4} above 0.01: \
         keep gravity out of the fluid (reduced pressure, the default) or use a smaller box/g"
    )]
    GravityTooStrong {
        /// 3 |g| H, the relative density contrast over the box.
        contrast: f64,
    },
    /// The divergence guard found an unstable state.
    #[error(
        "unstable at step {step}, cell ({i}, {j}): {quantity}; raise τ, lower the velocity \
         (Mach), or use TRT/MRT (τ → ½ needs them)"
    )]
    Unstable {
        /// The step count when the check ran.
        step: u64,
        /// Cell index in x.
        i: usize,
        /// Cell index in y.
        j: usize,
        /// What was wrong.
        quantity: Quantity,
    },
    /// A lattice-unit figure derived from SI inputs is out of the method's range.
    #[error("{what} = {value:.4} is out of range: {hint}")]
    UnitsOutOfRange {
        /// The derived figure (`Mach`, `tau`, …).
        what: &'static str,
        /// Its value.
        value: f64,
        /// How to bring it into range.
        hint: &'static str,
    },
}

/// Checks that `value` is finite.
pub(crate) fn finite(name: &'static str, value: f64) -> Result<f64, LbmError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(LbmError::InvalidParameter {
            name,
            value,
            hint: "must be a finite number",
        })
    }
}

/// Checks a relaxation time: finite and > ½.
pub(crate) fn tau_ok(name: &'static str, value: f64) -> Result<f64, LbmError> {
    if value.is_finite() && value > 0.5 {
        Ok(value)
    } else {
        Err(LbmError::TauTooSmall { name, value })
    }
}
