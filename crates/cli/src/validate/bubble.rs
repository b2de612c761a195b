//! Validation cases of the `ebullition-bubble` crate.

use super::Case;

/// The `bubble/*` cases.
pub(crate) fn cases() -> Vec<Case> {
    vec![]
}
