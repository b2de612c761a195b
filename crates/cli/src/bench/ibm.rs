//! Benchmarks of the `ebullition-ibm` crate.

use super::Bench;

/// The `ibm/*` benchmarks.
pub(crate) fn benches() -> Vec<Bench> {
    vec![]
}
