//! Tests of the stepper that read its phases directly (composition, invariants, presets,
//! determinism, properties over random scenes). They live in the crate because the phases are
//! private; `tests/` holds what the public API alone can check.

mod checkpoint;
mod common;
mod properties;
mod psm;
mod settle;
mod simulation;
