//! `ebullition-suite`: the workspace's cross-crate integration tests (`tests/`) and criterion
//! benchmarks (`benches/`). It has no API of its own; see the `ebullition-*` crates.
