//! The capped passes run task by task over fixed bands of rows, so that a task's fields stay in
//! cache over all its passes.
//!
//! Bodies whose stencils touch a common node belong to one *cluster* (found from the bounding
//! boxes of their stencils). Distinct clusters touch disjoint nodes, so a pass over one cluster
//! neither reads nor writes what another cluster's pass touches: running all the passes of one
//! group of clusters before the next gives the same numbers as running each pass over every
//! marker, bit for bit (each node receives the contributions of the same markers, in increasing
//! marker order; tested against the pass-by-pass form).
//!
//! A cluster whose rows lie within [t H, (t + 2) H) for the band of its first row t
//! (H = [`TASK_ROWS`]) belongs to task t. The even tasks own disjoint row ranges and run in
//! parallel, then the odd ones; the few clusters taller than H run last, one after the other.
//! The split depends on the geometry only, never on the thread count. It is kept from step to
//! step while the bodies' stencil boxes do not change (grains at rest), and the next step's
//! clearing of the force density ([`clear`]) runs on it too, task by task in parallel.
//!
//! Within a task the kernel's support is fixed once ([`run_task_s`]) and separable stencils take
//! direct row loops with one bounds check per field and stencil; the arithmetic per node is the
//! pass-by-pass form's, so the results stay bit for bit the same.
//!
//! [`run_task_s`]: tasks::run_task_s

use crate::boundary::Workspace;
use crate::field::FluidViewMut;
use std::ops::Range;

mod clearing;
mod clustering;
mod tasks;
pub(crate) use clearing::clear;
use clustering::split;
use tasks::passes_on_split;

/// Rows per band of the task split.
pub const TASK_ROWS: usize = 32;

/// Per-step scratch of the clustered passes, reused from step to step.
#[derive(Clone, Debug, Default)]
pub(crate) struct ClusterScratch {
    /// Stencil box of each body `[i_lo, i_hi, j_lo, j_hi]`, or `None` (no node touched).
    boxes: Vec<Option<[usize; 4]>>,
    /// Union–find parent per body.
    parent: Vec<u32>,
    /// Bodies sorted by first row, for the sweep.
    sorted: Vec<u32>,
    /// Box of each cluster root.
    cluster_box: Vec<Option<[usize; 4]>>,
    /// Task of each body (`usize::MAX` for the sequential remainder).
    task_of: Vec<usize>,
    /// Markers in task order.
    order: Vec<u32>,
    /// Per task (index t, then the remainder last): its range in `order`.
    ranges: Vec<Range<usize>>,
    /// The boxes, marker count and task count the task split below was made for: a step whose
    /// bodies' stencil boxes are unchanged (grains at rest move by less than a cell) reuses it.
    split_boxes: Vec<Option<[usize; 4]>>,
    split_markers: usize,
    split_tasks: usize,
    /// True when `order` and `ranges` describe the current stencils (set by [`passes`], reset
    /// by [`invalidate`]): [`clear`] then runs task by task.
    valid: bool,
    /// Marker vectors in task order: ρ and the slip of the first interpolation.
    rho_m: Vec<f64>,
    s0x: Vec<f64>,
    s0y: Vec<f64>,
    /// Marker vectors in task order: velocity at the marker, strength, slip.
    ux: Vec<f64>,
    uy: Vec<f64>,
    gx: Vec<f64>,
    gy: Vec<f64>,
}

/// Skips `skip` entries of `f`, returns the next `take` and leaves `f` at the rest.
fn cut<'a>(f: &mut &'a mut [f64], skip: usize, take: usize) -> &'a mut [f64] {
    let rest = std::mem::take(f);
    let (_, rest) = rest.split_at_mut(skip);
    let (mine, rest) = rest.split_at_mut(take);
    *f = rest;
    mine
}

/// Interpolates ρ and u* at the markers and runs `count` passes as [`super::passes`] does, task
/// by task (each task interpolates its own markers first, so that its rows are read once while
/// they are in cache). On return `ws.rho_m` holds ρ at the markers, `ws.sx`, `ws.sy` the slip
/// U − u* before any correction (not times Δs), `ws.gx`, `ws.gy` the strengths and `ws.ux_m`,
/// `ws.uy_m` the velocity interpolated after the last pass; the same values, bit for bit, as
/// [`crate::stencil::Stencils::interpolate3`] followed by the pass-by-pass form.
pub(crate) fn passes(ws: &mut Workspace, view: &mut FluidViewMut<'_>, count: usize) -> usize {
    let Workspace {
        markers,
        stencils,
        rho_m,
        ux_m,
        uy_m,
        sx,
        sy,
        gx,
        gy,
        clusters: cs,
        ..
    } = ws;
    let grid = *stencils.grid();
    let (nx, ny) = (grid.nx, grid.ny);
    // Boxes of the bodies' stencils.
    cs.boxes.clear();
    for r in &markers.ranges {
        cs.boxes.push(stencils.range_box(r.clone()));
    }
    let tasks = ny.div_ceil(TASK_ROWS);
    let rest = tasks;
    let n = markers.len();
    let slot = |t: usize| {
        if t == rest {
            tasks
        } else if t.is_multiple_of(2) {
            t / 2
        } else {
            tasks.div_ceil(2) + t / 2
        }
    };
    if !(cs.split_markers == n && cs.split_tasks == tasks && cs.split_boxes == cs.boxes) {
        split(cs, markers, tasks);
    }
    cs.valid = true;
    for v in [
        &mut cs.ux,
        &mut cs.uy,
        &mut cs.rho_m,
        &mut cs.s0x,
        &mut cs.s0y,
    ] {
        v.resize(n, 0.0);
    }
    for v in [&mut cs.gx, &mut cs.gy] {
        v.clear();
        v.resize(n, 0.0);
    }
    passes_on_split(cs, markers, stencils, view, count, (nx, ny), tasks, &slot);
    for (i, &k) in cs.order.iter().enumerate() {
        let k = k as usize;
        gx[k] = cs.gx[i];
        gy[k] = cs.gy[i];
        ux_m[k] = cs.ux[i];
        uy_m[k] = cs.uy[i];
        rho_m[k] = cs.rho_m[i];
        sx[k] = cs.s0x[i];
        sy[k] = cs.s0y[i];
    }
    count
}

/// Marks the task split as stale (the stencils are about to be rebuilt).
pub(crate) fn invalidate(cs: &mut ClusterScratch) {
    cs.valid = false;
}
