//! Validation cases of the `ebullition-lbm` crate.

use super::Case;

/// The `lbm/*` cases.
pub(crate) fn cases() -> Vec<Case> {
    vec![]
}
