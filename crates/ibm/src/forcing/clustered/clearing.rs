//! Clearing the force density task by task on the split of the last passes.

use super::{ClusterScratch, TASK_ROWS, cut};
use crate::stencil::RunOp;
use rayon::prelude::*;

/// Zeroes `(fx, fy)` on every node the stencils touch, task by task on the split the last
/// [`passes`] made (even tasks in parallel, then the odd ones, then the tall clusters): each
/// task zeroes only rows it owns. Returns `false`, doing nothing, when there is no valid split
/// (the caller then clears marker by marker). Zeroing is idempotent, so the result does not
/// depend on the order.
///
/// [`passes`]: super::passes
pub(crate) fn clear(
    cs: &ClusterScratch,
    stencils: &crate::stencil::Stencils,
    fx: &mut [f64],
    fy: &mut [f64],
) -> bool {
    let grid = *stencils.grid();
    let (nx, ny) = (grid.nx, grid.ny);
    let tasks = ny.div_ceil(TASK_ROWS);
    if !cs.valid || cs.split_tasks != tasks || cs.order.len() != stencils.len() {
        return false;
    }
    let slot = |t: usize| {
        if t.is_multiple_of(2) {
            t / 2
        } else {
            tasks.div_ceil(2) + t / 2
        }
    };
    for phase in 0..2 {
        let mut list: Vec<ClearTask<'_>> = Vec::new();
        let (mut a, mut b) = (&mut *fx, &mut *fy);
        let mut row = 0;
        for t in (phase..tasks).step_by(2) {
            let (r0, r1) = (t * TASK_ROWS, ((t + 2) * TASK_ROWS).min(ny));
            let (skip, take) = ((r0 - row) * nx, (r1 - r0) * nx);
            row = r1;
            let fields = [cut(&mut a, skip, take), cut(&mut b, skip, take)];
            list.push((r0 * nx, fields, &cs.order[cs.ranges[slot(t)].clone()]));
            if r1 == ny {
                break;
            }
        }
        list.into_par_iter()
            .for_each(|(offset, mut fields, order)| match stencils.support() {
                2 => clear_markers::<2>(stencils, &mut fields, offset, nx, order),
                3 => clear_markers::<3>(stencils, &mut fields, offset, nx, order),
                _ => clear_markers::<4>(stencils, &mut fields, offset, nx, order),
            });
    }
    let mut fields = [fx, fy];
    for &k in &cs.order[cs.ranges[tasks].clone()] {
        stencils.spread_in(k as usize, &mut fields, 0, &Clear);
    }
    true
}

/// Zeroes the nodes of `order`'s markers in two fields that start at cell `offset`.
fn clear_markers<const S: usize>(
    stencils: &crate::stencil::Stencils,
    fields: &mut [&mut [f64]; 2],
    offset: usize,
    nx: usize,
    order: &[u32],
) {
    let len = (S - 1) * nx + S;
    for &k in order {
        let k = k as usize;
        match stencils.separable::<S>(k) {
            Some((base, _, _)) => {
                let at = base - offset;
                for field in fields.iter_mut() {
                    let span = &mut field[at..at + len];
                    for b in 0..S {
                        span[b * nx..b * nx + S].fill(0.0);
                    }
                }
            }
            None => stencils.spread_in(k, fields, offset, &Clear),
        }
    }
}

/// One task of [`clear`]: the offset of its rows, its slices of the two fields, its markers.
type ClearTask<'a> = (usize, [&'a mut [f64]; 2], &'a [u32]);

/// Zeroes a run of the two targets.
struct Clear;

impl RunOp<2> for Clear {
    #[inline(always)]
    fn run<const L: usize>(
        &self,
        out: &mut [&mut [f64]; 2],
        local: usize,
        _: usize,
        _: usize,
        _: &[f64; L],
    ) {
        out[0][local..local + L].fill(0.0);
        out[1][local..local + L].fill(0.0);
    }
}
