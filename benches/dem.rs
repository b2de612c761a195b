//! Criterion benchmarks of the dem crate (being written).
use criterion::{Criterion, criterion_group, criterion_main};

fn noop(_c: &mut Criterion) {}
criterion_group!(benches, noop);
criterion_main!(benches);
