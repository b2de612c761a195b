//! Criterion benchmarks of the fluid kernel (filled by the lbm work).
use criterion::{Criterion, criterion_group, criterion_main};

fn noop(_c: &mut Criterion) {}
criterion_group!(benches, noop);
criterion_main!(benches);
