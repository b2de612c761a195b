//! Validation cases of the `ebullition-dem` crate.

use super::Case;

/// The `dem/*` cases.
pub(crate) fn cases() -> Vec<Case> {
    vec![]
}
