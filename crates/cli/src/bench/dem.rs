//! Benchmarks of the `ebullition-dem` crate.

use super::Bench;

/// The `dem/*` benchmarks.
pub(crate) fn benches() -> Vec<Bench> {
    vec![]
}
