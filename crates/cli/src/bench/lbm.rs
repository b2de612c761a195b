//! Benchmarks of the `ebullition-lbm` crate.

use super::Bench;

/// The `lbm/*` benchmarks.
pub(crate) fn benches() -> Vec<Bench> {
    vec![]
}
