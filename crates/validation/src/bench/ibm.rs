//! Benchmarks of the `ebullition-ibm` crate.
//!
//! - `ibm/markers`: the cost of one forcing pass (interpolate, correct, spread) per marker, on a
//!   sand-like scene of synthetic fields.
//! - `ibm/sand-share`: the IBM time of a coupled step (clearing its share of the force field,
//!   stencils, N_s = 3 capped passes, loads) as a fraction of one fluid-only step
//!   (`Lattice::step`, the fused collide-and-stream) on the same 500 × 500 grid. Reported
//!   apart, with the other parts of a coupled step: the moments pass (`Lattice::macroscopic`
//!   over the whole lattice, and `Lattice::macroscopic_rows` over the rows near the bodies that
//!   the IBM and the internal-fluid term read) and the per-body internal-fluid moments (one
//!   body after the other, as `coupling` calls them now, and all at once with
//!   `internal_moments_all`), and the fused step that reads the next step's moments inside
//!   the collide-and-stream (`Lattice::step_with_moments`, `step_with_moments_ms`; what the
//!   moments then add to a step is `step_with_moments_ms − fluid_step_ms`).
//! - Both also report the IBM step and the fluid step on one thread as thread CPU time
//!   (`*_cpu_1thread*`, the mean over `8 reps` steps from `/proc/thread-self/schedstat`): on a
//!   shared machine the wall-clock medians move with the other tenants, the CPU time far less.

use super::{Bench, median_seconds, with_threads};

use ebullition_ibm::setup::{SyntheticFluid, sand_like_bodies};
use ebullition_ibm::{
    DeltaKernel, Forcing, Grid, IbmConfig, ImmersedBoundary, InternalMoments, MarkerSpacing,
    internal_moments, internal_moments_all, rows_near_bodies,
};
use ebullition_lbm::{Edges, Lattice, LatticeConfig};
use serde_json::{Value, json};

/// The `ibm/*` benchmarks.
pub(crate) fn benches() -> Vec<Bench> {
    vec![Bench {
        id: "ibm/",
        run: run_benches,
    }]
}

/// The sand preset's settings: Roma 3-point kernel, κ = 0.65, 3 capped passes; 527 grains on
/// 500 × 500 cells, markers every 0.7 cells on the κR circles (≈ 30 000 markers, the issue's
/// scene).
const N: usize = 500;
const GRAINS: usize = 527;
const KAPPA: f64 = 0.65;
const SPACING: f64 = 0.7;
const PASSES: usize = 3;

fn setup() -> anyhow::Result<(ImmersedBoundary, Vec<ebullition_ibm::BodyKinematics>)> {
    let grid = Grid::new(N, N, [false, false]);
    let config = IbmConfig {
        kernel: DeltaKernel::Roma3,
        forcing: Forcing::Passes { passes: PASSES },
        thickness_lattice: 1.0,
    };
    let mut ibm = ImmersedBoundary::new(config, grid)?;
    let bodies = sand_like_bodies(N, GRAINS, KAPPA);
    for b in &bodies {
        ibm.add_body(b, MarkerSpacing::Target { spacing: SPACING })?;
    }
    Ok((ibm, bodies))
}

fn run_benches(mode: super::Mode) -> anyhow::Result<Vec<Value>> {
    let threads = 2;
    let reps = mode.pick(5, 20);
    with_threads(threads, || -> anyhow::Result<Vec<Value>> {
        let (mut ibm, bodies) = setup()?;
        let markers = ibm.markers().len();
        let grid = *ibm.grid();
        let mut fluid = SyntheticFluid::new(grid, 0.01, false);
        let ibm_step = median_seconds(reps, || {
            let (fx, fy) = (&mut fluid.fx, &mut fluid.fy);
            ibm.clear_spread(fx, fy);
            let mut view = fluid.view();
            ibm.step(&mut view, &bodies).expect("bench scene is valid");
        });
        // The internal-fluid moments a coupled step takes per body (crates/coupling calls
        // `internal_moments` once per body, sequentially, after the IBM step).
        let internal = median_seconds(reps, || {
            let view = fluid.view();
            let view = view.as_view();
            let mut sum = 0.0;
            for b in &bodies {
                sum += internal_moments(&view, b, 1.0).volume;
            }
            std::hint::black_box(sum);
        });
        let mut moments_out = vec![InternalMoments::default(); bodies.len()];
        let internal_parallel = median_seconds(reps, || {
            let view = fluid.view();
            internal_moments_all(&view.as_view(), &bodies, 1.0, &mut moments_out);
        });
        let mut lattice =
            Lattice::new(LatticeConfig::new(N, N, 0.505).with_edges(Edges::closed()))?;
        lattice.force_field_mut();
        let fluid_step = median_seconds(reps, || lattice.step());
        let (mut rho, mut ux, mut uy) = (vec![0.0; N * N], vec![0.0; N * N], vec![0.0; N * N]);
        let moments = median_seconds(reps, || lattice.macroscopic(&mut rho, &mut ux, &mut uy));
        // The step that reads the next step's moments inside it (what `coupling` runs).
        let fused_step = median_seconds(reps, || {
            lattice.step_with_moments(&mut rho, &mut ux, &mut uy)
        });
        // The rows the IBM reads: the stencils (kernel half-width + 1 around the κR circles)
        // and the internal-fluid circles of radius R = κR / κ.
        let contact: Vec<_> = bodies
            .iter()
            .map(|b| ebullition_ibm::BodyKinematics {
                radius: b.radius / KAPPA,
                ..*b
            })
            .collect();
        let reach = DeltaKernel::Roma3.half_width() + 1.0;
        let rows = rows_near_bodies(&grid, &contact, reach);
        let row_count: usize = rows.iter().map(|r| r.len()).sum();
        let moments_rows = median_seconds(reps, || {
            lattice.macroscopic_rows(&rows, &mut rho, &mut ux, &mut uy)
        });
        let cpu = one_thread_cpu(reps)?;
        Ok(vec![
            json!({
                "name": "ibm/markers",
                "markers": markers,
                "threads": threads,
                "ns_per_marker_iteration": ibm_step * 1e9 / (markers * PASSES) as f64,
                "bodies": GRAINS,
                "kernel": "roma3",
                "passes": PASSES,
                "ns_per_marker_iteration_cpu_1thread": cpu.0 * 1e9 / (markers * PASSES) as f64,
                "note": "one IBM step (stencils, 3 passes, final slip, loads) per marker per pass; _cpu_1thread: the mean thread CPU time of one step on one thread (robust to other tenants)",
            }),
            json!({
                "name": "ibm/sand-share",
                "markers": markers,
                "threads": threads,
                "fraction": ibm_step / fluid_step,
                "bodies": GRAINS,
                "cells": N * N,
                "kernel": "roma3",
                "kappa": KAPPA,
                "passes": PASSES,
                "ibm_step_ms": ibm_step * 1e3,
                "fluid_step_ms": fluid_step * 1e3,
                "moments_ms": moments * 1e3,
                "moments_fraction": moments / fluid_step,
                "moments_rows_ms": moments_rows * 1e3,
                "moments_rows": row_count,
                "fraction_with_moments_rows": (ibm_step + moments_rows) / fluid_step,
                "step_with_moments_ms": fused_step * 1e3,
                "fraction_with_fused_moments": (ibm_step + fused_step - fluid_step) / fluid_step,
                "ibm_step_cpu_1thread_ms": cpu.0 * 1e3,
                "fluid_step_cpu_1thread_ms": cpu.1 * 1e3,
                "fraction_cpu_1thread": cpu.0 / cpu.1,
                "internal_fluid_ms": internal * 1e3,
                "internal_fluid_parallel_ms": internal_parallel * 1e3,
                "note": "fraction = IBM step (clear_spread + step) / fused collide-and-stream; the moments pass (whole lattice, and only the rows near the bodies) and the per-body internal-fluid moments a coupled step also needs are reported apart",
            }),
        ])
    })?
}

/// CPU time of the calling thread in seconds (`/proc/thread-self/schedstat`, Linux), or `None`.
pub(super) fn thread_cpu_seconds() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = s.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// The mean thread CPU time of `reps` calls of `f` (after one warm-up), or NaN where the
/// thread's CPU time cannot be read. The kernel updates it at scheduler ticks, so only a total
/// over many calls is accurate.
pub(super) fn mean_cpu_seconds(reps: usize, mut f: impl FnMut()) -> f64 {
    f();
    let t0 = thread_cpu_seconds();
    for _ in 0..reps.max(1) {
        f();
    }
    match (t0, thread_cpu_seconds()) {
        (Some(a), Some(b)) => (b - a) / reps.max(1) as f64,
        _ => f64::NAN,
    }
}

/// The IBM step and the fluid step on one thread, as thread CPU time (mean of `8 reps`):
/// what the other tenants of a loaded machine change least.
fn one_thread_cpu(reps: usize) -> anyhow::Result<(f64, f64)> {
    with_threads(1, || -> anyhow::Result<(f64, f64)> {
        let (mut ibm, bodies) = setup()?;
        let mut fluid = SyntheticFluid::new(*ibm.grid(), 0.01, false);
        let ibm_step = mean_cpu_seconds(8 * reps, || {
            let (fx, fy) = (&mut fluid.fx, &mut fluid.fy);
            ibm.clear_spread(fx, fy);
            let mut view = fluid.view();
            ibm.step(&mut view, &bodies).expect("bench scene is valid");
        });
        let mut lattice =
            Lattice::new(LatticeConfig::new(N, N, 0.505).with_edges(Edges::closed()))?;
        lattice.force_field_mut();
        let fluid_step = mean_cpu_seconds(8 * reps, || lattice.step());
        Ok((ibm_step, fluid_step))
    })?
}
