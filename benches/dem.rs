//! Criterion benchmarks of the dem crate: one full DEM step of the settled benchmark bed
//! (`ebullition_dem::packing::bench_bed`) at 1e3 and 1e4 disks, reported as particle-steps
//! (throughput elements).

// `criterion_group!` generates a public function that cannot carry a doc comment.
#![allow(missing_docs)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use ebullition_dem::GravityBuoyancy;
use ebullition_dem::packing::bench_bed;

fn dem_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("dem/step");
    group.sample_size(20);
    for n in [1_000usize, 10_000] {
        let mut dem = bench_bed(n, 1, 500).expect("bench bed builds");
        // The bed's gravity: 1 m/s² downwards, no surrounding fluid.
        let mut gravity = GravityBuoyancy::default();
        gravity.gravity.y = -1.0;
        gravity.fluid_density = 0.0;
        group.throughput(Throughput::Elements(n as u64));
        group.bench_function(format!("{n}"), |b| {
            b.iter(|| dem.step(&mut gravity).expect("bench bed is stable"))
        });
    }
    group.finish();
}

criterion_group!(benches, dem_step);
criterion_main!(benches);
