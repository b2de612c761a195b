//! Validation cases of the `ebullition-ibm` crate.

use super::Case;

/// The `ibm/*` cases.
pub(crate) fn cases() -> Vec<Case> {
    vec![]
}
