//! Criterion benchmarks of the ibm crate: one forcing step (3 capped passes) on the sand-like
//! scene, and one implicit step on a single cylinder.

// `criterion_group!` generates a public function that cannot carry a doc comment.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use ebullition_ibm::setup::{SyntheticFluid, sand_like_bodies};
use ebullition_ibm::{
    BodyKinematics, DeltaKernel, Forcing, Grid, IbmConfig, ImmersedBoundary, MarkerSpacing,
};
use glam::DVec2;

fn sand_passes(c: &mut Criterion) {
    let grid = Grid::new(500, 500, [false, false]);
    let config = IbmConfig {
        kernel: DeltaKernel::Roma3,
        forcing: Forcing::Passes { passes: 3 },
        thickness_lattice: 1.0,
    };
    let mut ibm = ImmersedBoundary::new(config, grid).expect("valid config");
    let bodies = sand_like_bodies(500, 527, 0.65);
    for b in &bodies {
        ibm.add_body(b, MarkerSpacing::Target { spacing: 0.7 })
            .expect("valid body");
    }
    let mut fluid = SyntheticFluid::new(grid, 0.01, false);
    c.bench_function("ibm/sand-passes-3", |bench| {
        bench.iter(|| {
            ibm.clear_spread(&mut fluid.fx, &mut fluid.fy);
            ibm.step(&mut fluid.view(), &bodies).expect("valid step")
        })
    });
}

fn cylinder_implicit(c: &mut Criterion) {
    let grid = Grid::new(128, 128, [true, true]);
    let config = IbmConfig {
        forcing: Forcing::Implicit {
            tolerance: 1e-4,
            reference_speed: 0.02,
            max_iterations: 300,
        },
        ..IbmConfig::default()
    };
    let mut ibm = ImmersedBoundary::new(config, grid).expect("valid config");
    let body = BodyKinematics {
        centre: DVec2::new(64.0, 64.0),
        radius: 16.0,
        velocity: DVec2::new(0.02, 0.0),
        ..Default::default()
    };
    ibm.add_body(&body, MarkerSpacing::default())
        .expect("valid body");
    let fluid = SyntheticFluid::new(grid, 0.01, false);
    c.bench_function("ibm/cylinder-implicit", |bench| {
        bench.iter(|| {
            let mut f = fluid.clone();
            ibm.step(&mut f.view(), &[body]).expect("valid step")
        })
    });
}

criterion_group!(benches, sand_passes, cylinder_implicit);
criterion_main!(benches);
