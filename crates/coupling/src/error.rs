//! The crate's error type.

use ebullition_ibm::IbmError;
use ebullition_lbm::LbmError;
use thiserror::Error;

/// What can go wrong in a coupled step or its set-up.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum CouplingError {
    /// The immersed boundary rejected a body or a view; the message names the body.
    #[error("immersed boundary: {0}")]
    Ibm(#[from] IbmError),
    /// The fluid rejected its configuration or diverged; the message names step and cell.
    #[error("lattice Boltzmann: {0}")]
    Lbm(#[from] LbmError),
    /// A body's velocity became non-finite or faster than the Mach limit allows.
    #[error(
        "body {body} unstable at step {step}: speed {speed:e} (lattice units); a light body needs \
         the internal-fluid term and a virtual mass (C_V ≈ 1), or a smaller time step"
    )]
    BodyUnstable {
        /// The body's index.
        body: usize,
        /// The fluid step.
        step: u64,
        /// Its speed, lattice units.
        speed: f64,
    },
    /// A set-up parameter is out of range.
    #[error("set-up: {what}")]
    BadSetup {
        /// What is wrong and how to fix it.
        what: String,
    },
}
