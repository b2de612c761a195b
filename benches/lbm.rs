//! Criterion benchmarks of the fluid kernel: one fused collide-and-stream step, reported as
//! lattice updates per second (criterion's "elements": divide by 1e6 for MLUPS).
//!
//! - `trt-f64/{nx}x{ny}`: the `lbm/trt-f64` problem (TRT, fully periodic, no force field, no
//!   solid cells), the same as `ebullition bench`;
//! - `operator/{bgk,trt,mrt}`: each collision operator on the tube scene's 150 × 300 lattice;
//! - `walls-field/trt`: the same with walls all round and an active force field (the coupled
//!   step's case).

// `criterion_group!` generates a public function that cannot carry a doc comment.
#![allow(missing_docs)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use ebullition_lbm::setup::benchmark_lattice;
use ebullition_lbm::{Collision, Edges, Lattice, LatticeConfig};
use std::time::Duration;

fn trt_f64(c: &mut Criterion) {
    let mut g = c.benchmark_group("trt-f64");
    g.sample_size(10).measurement_time(Duration::from_secs(3));
    for (nx, ny) in [(150, 300), (500, 500)] {
        let mut lattice = benchmark_lattice(nx, ny).expect("valid benchmark lattice");
        g.throughput(Throughput::Elements((nx * ny) as u64));
        g.bench_function(format!("{nx}x{ny}"), |b| b.iter(|| lattice.step()));
    }
    g.finish();
}

fn operators(c: &mut Criterion) {
    let mut g = c.benchmark_group("operator");
    g.sample_size(10).measurement_time(Duration::from_secs(2));
    let (nx, ny) = (150, 300);
    g.throughput(Throughput::Elements((nx * ny) as u64));
    for op in [Collision::Bgk, Collision::trt(), Collision::mrt()] {
        let mut lattice = Lattice::new(LatticeConfig::new(nx, ny, 0.6).with_collision(op))
            .expect("valid lattice");
        g.bench_function(op.name(), |b| b.iter(|| lattice.step()));
    }
    g.finish();
}

fn walls_and_field(c: &mut Criterion) {
    let mut g = c.benchmark_group("walls-field");
    g.sample_size(10).measurement_time(Duration::from_secs(2));
    let (nx, ny) = (150, 300);
    g.throughput(Throughput::Elements((nx * ny) as u64));
    let mut lattice = Lattice::new(LatticeConfig::new(nx, ny, 0.6).with_edges(Edges::closed()))
        .expect("valid lattice");
    let (fx, _) = lattice.force_field_mut();
    fx.iter_mut()
        .enumerate()
        .for_each(|(k, v)| *v = 1e-6 * (k % 3) as f64);
    g.bench_function("trt", |b| b.iter(|| lattice.step()));
    g.finish();
}

criterion_group!(benches, trt_f64, operators, walls_and_field);
criterion_main!(benches);
