//! In-place streaming: the AA pattern (Bailey et al. 2009) on one population array.
//!
//! The two-lattice kernel ([`crate::kernel`]) reads nine values of every cell from one array
//! and writes nine into the other: with write-allocate that is 27 values of memory traffic per
//! cell update, and the step runs at the memory limit on lattices that do not fit in cache. The
//! AA pattern keeps one array and alternates two steps, each of which reads and writes the same
//! nine places per cell, 18 values in all:
//!
//! - **even** ([`Phase::Local`] before, [`Phase::Swapped`] after): each cell reads its nine
//!   pre-collision populations from its own slots, f_q = A[q][x], collides, and writes the
//!   post-collision f*_q into its own slot of the opposite direction, A[q̄][x];
//! - **odd** ([`Phase::Swapped`] before, [`Phase::Local`] after): each cell pulls
//!   f_q = A[q̄][x − c_q] (what the neighbour wrote there in the even step), collides, and
//!   pushes f*_q into A[q][x + c_q], where that neighbour's next even step reads it.
//!
//! In the odd step the places cell x reads, (q̄, x − c_q), are exactly the places it writes,
//! (q, x + c_q) with q → q̄: no two cells touch the same value, so the result does not depend
//! on the order of the cells or the number of threads.
//!
//! The AA pattern is chosen over the esoteric twist (Geier & Schönherr 2017) because its even
//! step is purely local and its odd step moves each value along its own link, which keeps the
//! fused row structure of the two-lattice kernel (a branch-free vectorised sweep per row, then
//! the cells next to walls, solids and open edges). The esoteric twist saves nothing in
//! traffic over it and needs a rotated index for every direction.
//!
//! ## Walls, solids and open edges
//!
//! Every link rule of [`crate::boundary`] (bounce-back, moving wall, velocity, pressure) makes
//! the incoming population from the cell's own post-collision populations
//! ([`Links::rule_value`]). So each cell next to a wall applies its rules right after its own
//! collision and stores the result where its next step reads it: in the even step in its own
//! slot (q, x) of each incoming direction q that does not stream (instead of f*_q̄, which only
//! that rule reads), in the odd step in the same slot, which the wall side never writes.
//! Populations leaving into a wall, a solid or across an open edge are not pushed. Solid
//! cells are not updated: their kept populations stay in their own slots, A[q][x], in both
//! phases, and no fluid cell reads or writes them.
//!
//! ## What the array holds between steps
//!
//! - [`Phase::Local`] (after an odd step, and after initialisation): A[q][x] is the
//!   pre-collision (pulled) population f_q of cell x;
//! - [`Phase::Swapped`] (after an even step): the pulled f_q of a fluid cell is
//!   A[q̄][x − c_q] where direction q streams, and A[q][x] where a rule makes it.
//!
//! The phase follows the step counter's parity (even counts are [`Phase::Local`]), so a
//! checkpoint's step count names its phase; [`crate::lattice::LatticeState`] records it too.
//!
//! ## Threads
//!
//! The even step is local: blocks of rows in parallel. In the odd step, row j writes rows
//! j − 1 … j + 1. Each block's inner rows go first, in parallel (they touch only the block's
//! rows); then the row on each side of every seam k between blocks (rows k − 1 and k, which
//! touch rows k − 2 … k + 1), in parallel; last the seam of the periodic wrap, rows ny − 1 and
//! 0. No `unsafe` is needed: each pass splits the planes into disjoint row ranges. With
//! moments asked for, the first pass's tasks fill them one row behind the step.
//!
//! ## Storage
//!
//! The array's element is a [`Slot`]: `f64`, or `f32` holding f − w_q. The vectorised sweep
//! collides in the slot's own arithmetic ([`Slot::collide`]: BGK and TRT in f32 on the
//! deviations, MRT widened to f64); the cells it leaves out load through the slot, collide in
//! f64 and store back.

mod read;
mod row;
#[cfg(test)]
mod tests;

pub(crate) use read::{apply_mask_change, into_in_place, moments_row, pulled, shift};
pub(crate) use row::{RowInput, row_body};

use crate::collision::relax::Relax;
use crate::dispatch::{self, Level};
use crate::kernel::{self, Exchanged, MomentsOut, SolidOut};
use crate::solids::SolidCover;
use rayon::prelude::*;
use std::ops::Range;

/// Below this many cells a step runs on the calling thread (as the two-lattice kernel).
const SERIAL_CELLS: usize = 16 * 1024;

/// The phase of the in-place array between two steps (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Phase {
    /// Every cell's pulled populations in its own slots.
    Local,
    /// The post-collision populations stored reversed, after an even step.
    Swapped,
}

impl Phase {
    /// The phase of the array after `step` steps from initialisation.
    pub(crate) fn after(step: u64) -> Phase {
        if step.is_multiple_of(2) {
            Phase::Local
        } else {
            Phase::Swapped
        }
    }
}

/// How the in-place array stores a population: `f64` as it is, or `f32` shifted by the
/// direction's lattice weight, f − w_q (FluidX3D's storage): a population near rest is then
/// stored as its small deviation, with f32's relative precision on that deviation.
pub(crate) trait Slot: Copy + Send + Sync + 'static {
    /// The population of a direction of weight `w` that this slot holds.
    fn load(self, w: f64) -> f64;
    /// The slot that holds population `v` of a direction of weight `w`.
    fn store(v: f64, w: f64) -> Self;
    /// The slices as `f64` slices where the slots are `f64` (the solid cover's sweep runs on
    /// them in place), or as they are.
    fn as_f64(s: [&mut [Self]; 9]) -> Wide<'_, Self>;
    /// Collides one cell's slots, in direction order, in the slots' own arithmetic: f64 with
    /// [`Relax::relax`], f32 on the deviations with [`Relax::relax_shifted_f32`]. The vectorised sweep's cells go through
    /// here; the cells it leaves out (walls, open edges, covered cells) collide in f64 on the
    /// loaded populations.
    fn collide<O: Relax, const FORCED: bool>(op: O, f: &mut [Self; 9], fx: f64, fy: f64);
}

/// Nine slices of slots, seen as `f64` where they are ([`Slot::as_f64`]).
pub(crate) enum Wide<'a, S> {
    /// The slots are `f64`.
    F64([&'a mut [f64]; 9]),
    /// Narrower slots.
    Narrow([&'a mut [S]; 9]),
}

impl Slot for f64 {
    #[inline(always)]
    fn load(self, _w: f64) -> f64 {
        self
    }
    #[inline(always)]
    fn store(v: f64, _w: f64) -> Self {
        v
    }
    #[inline(always)]
    fn as_f64(s: [&mut [f64]; 9]) -> Wide<'_, f64> {
        Wide::F64(s)
    }
    #[inline(always)]
    fn collide<O: Relax, const FORCED: bool>(op: O, f: &mut [f64; 9], fx: f64, fy: f64) {
        op.relax::<FORCED>(f, fx, fy);
    }
}

impl Slot for f32 {
    #[inline(always)]
    fn load(self, w: f64) -> f64 {
        f64::from(self) + w
    }
    #[inline(always)]
    fn store(v: f64, w: f64) -> Self {
        (v - w) as f32
    }
    #[inline(always)]
    fn as_f64(s: [&mut [f32]; 9]) -> Wide<'_, f32> {
        Wide::Narrow(s)
    }
    #[inline(always)]
    fn collide<O: Relax, const FORCED: bool>(op: O, g: &mut [f32; 9], fx: f64, fy: f64) {
        op.relax_shifted_f32::<FORCED>(g, fx, fy);
    }
}

/// Read access to the in-place array's slots, row by row: the whole array ([`Whole`]) or the
/// rows of one task ([`Rows`]).
pub(crate) trait Slots<S: Slot> {
    /// Row `j` (nx slots) of plane `q`.
    fn row(&self, q: usize, j: usize) -> &[S];
    /// The slot of plane `q` at flat cell `cell`.
    fn get(&self, q: usize, cell: usize) -> S;
}

/// The whole in-place array `a[q * n + cell]`.
pub(crate) struct Whole<'a, S> {
    pub a: &'a [S],
    pub nx: usize,
    pub n: usize,
}

impl<S: Slot> Slots<S> for Whole<'_, S> {
    #[inline(always)]
    fn row(&self, q: usize, j: usize) -> &[S] {
        let start = q * self.n + j * self.nx;
        &self.a[start..start + self.nx]
    }
    #[inline(always)]
    fn get(&self, q: usize, cell: usize) -> S {
        self.a[q * self.n + cell]
    }
}

/// Mutable rows `first_row ..` of the nine planes (each a whole number of rows of `nx` cells).
pub(crate) struct Rows<'a, S = f64> {
    pub planes: [&'a mut [S]; 9],
    first_row: usize,
    nx: usize,
}

impl<S> Rows<'_, S> {
    /// The index in each plane of the start of lattice row `j`.
    #[inline(always)]
    pub(crate) fn offset(&self, j: usize) -> usize {
        (j - self.first_row) * self.nx
    }

    /// The index in each plane of flat lattice cell `cell`.
    #[inline(always)]
    pub(crate) fn index(&self, cell: usize) -> usize {
        cell - self.first_row * self.nx
    }
}

impl<S: Slot> Slots<S> for Rows<'_, S> {
    #[inline(always)]
    fn row(&self, q: usize, j: usize) -> &[S] {
        let start = self.offset(j);
        &self.planes[q][start..start + self.nx]
    }
    #[inline(always)]
    fn get(&self, q: usize, cell: usize) -> S {
        self.planes[q][self.index(cell)]
    }
}

/// Splits a population array into its nine direction planes.
fn planes_of<S>(buf: &mut [S], n: usize) -> [&mut [S]; 9] {
    let mut it = buf.chunks_exact_mut(n);
    std::array::from_fn(|_| it.next().expect("a population array holds nine planes"))
}

/// Splits the nine planes into the views of the sorted, disjoint row ranges `ranges`.
fn split_rows<'a, S>(
    planes: [&'a mut [S]; 9],
    ranges: &[Range<usize>],
    nx: usize,
) -> Vec<Rows<'a, S>> {
    let mut per_plane = planes.map(|mut rest: &'a mut [S]| {
        let mut at = 0;
        let mut parts = Vec::with_capacity(ranges.len());
        for r in ranges {
            let tail = std::mem::take(&mut rest)
                .split_at_mut((r.start - at) * nx)
                .1;
            let (mid, tail) = tail.split_at_mut((r.end - r.start) * nx);
            parts.push(mid);
            rest = tail;
            at = r.end;
        }
        parts.into_iter()
    });
    ranges
        .iter()
        .map(|r| Rows {
            planes: std::array::from_fn(|p| per_plane[p].next().expect("one part per range")),
            first_row: r.start,
            nx,
        })
        .collect()
}

/// One in-place step of the array `buf` (`f[q * n + cell]`): the even step from
/// [`Phase::Local`] when `odd` is false, the odd step from [`Phase::Swapped`] when it is true.
/// With `input.solids`, the momentum each (cell, body) pair exchanged goes into `exchanged`,
/// as in the two-lattice step ([`crate::kernel::step`]).
///
/// With `moments`, each task also fills the moments of the populations it has just written,
/// one row behind the step, while they are in cache: row m once rows m − 1 … m + 1 are
/// stepped, for the rows whose neighbours the same task steps. The other rows are returned,
/// for the caller to fill from the array once the step is done.
pub(crate) fn step<S: Slot, O: Relax>(
    op: O,
    input: RowInput<'_>,
    buf: &mut [S],
    odd: bool,
    exchanged: Exchanged<'_>,
    moments: Option<MomentsOut<'_>>,
) -> Vec<usize> {
    let forced = input.g != [0.0, 0.0];
    let (e, m) = (exchanged, moments);
    match (input.field.is_some(), forced, odd) {
        (true, _, false) => step_with::<S, O, true, true, false>(op, input, buf, e, m),
        (true, _, true) => step_with::<S, O, true, true, true>(op, input, buf, e, m),
        (false, true, false) => step_with::<S, O, true, false, false>(op, input, buf, e, m),
        (false, true, true) => step_with::<S, O, true, false, true>(op, input, buf, e, m),
        (false, false, false) => step_with::<S, O, false, false, false>(op, input, buf, e, m),
        (false, false, true) => step_with::<S, O, false, false, true>(op, input, buf, e, m),
    }
}

/// The solid outputs of each row: its pairs' slots and its dense cells' (all empty without a
/// cover).
fn row_outs<'a>(
    solids: Option<&SolidCover>,
    (mut pairs, [mx, my]): Exchanged<'a>,
    nx: usize,
    ny: usize,
) -> Vec<Option<SolidOut<'a>>> {
    let (mut cx, mut cy) = (mx.chunks_mut(nx), my.chunks_mut(nx));
    (0..ny)
        .map(|j| {
            let len = solids.map_or(0, |c| c.first_pair_of_row(j + 1) - c.first_pair_of_row(j));
            let (head, rest) = std::mem::take(&mut pairs).split_at_mut(len);
            pairs = rest;
            Some(SolidOut {
                pairs: head,
                mx: cx.next().unwrap_or_default(),
                my: cy.next().unwrap_or_default(),
            })
        })
        .collect()
}

/// The passes of a step: each a list of tasks that may run in parallel, a task being the row
/// range it may touch and the rows it steps (see the module docs).
fn passes(
    ny: usize,
    rows_per_block: usize,
    odd: bool,
    serial: bool,
) -> Vec<Vec<(Range<usize>, Vec<usize>)>> {
    if serial || ny < 2 * rows_per_block {
        return vec![vec![(0..ny, (0..ny).collect())]];
    }
    let nblocks = ny / rows_per_block;
    let blocks: Vec<Range<usize>> = (0..nblocks)
        .map(|b| {
            b * rows_per_block..if b + 1 == nblocks {
                ny
            } else {
                (b + 1) * rows_per_block
            }
        })
        .collect();
    if !odd {
        return vec![
            blocks
                .into_iter()
                .map(|r| (r.clone(), r.collect()))
                .collect(),
        ];
    }
    // Each block's inner rows; the rows k − 1 and k around each inner seam k (blocks hold
    // at least four rows, so the ranges k − 2 … k + 1 are disjoint); the periodic wrap's seam.
    let inner = blocks
        .iter()
        .map(|r| (r.clone(), (r.start + 1..r.end - 1).collect()))
        .collect();
    let seams = blocks[1..]
        .iter()
        .map(|r| (r.start - 2..r.start + 2, vec![r.start - 1, r.start]))
        .collect();
    vec![inner, seams, vec![(0..ny, vec![ny - 1, 0])]]
}

/// One row's moment outputs: ρ, u_x, u_y.
type MomentRow<'a> = (&'a mut [f64], &'a mut [f64], &'a mut [f64]);

fn step_with<S: Slot, O: Relax, const FORCED: bool, const FIELD: bool, const ODD: bool>(
    op: O,
    input: RowInput<'_>,
    buf: &mut [S],
    exchanged: Exchanged<'_>,
    moments: Option<MomentsOut<'_>>,
) -> Vec<usize> {
    let (nx, ny) = (input.links.nx, input.links.ny);
    let n = nx * ny;
    // Picked on the calling thread; the tasks below run on others.
    let level = Level::current();
    let serial = n < SERIAL_CELLS;
    let rows_per_block = (ny / (8 * rayon::current_num_threads())).max(4);
    let mut outs = row_outs(input.solids, exchanged, nx, ny);
    let g_moments = moments.as_ref().map_or([0.0; 2], |m| m.g);
    let mut moment_rows: Vec<Option<MomentRow<'_>>> = match moments {
        Some(m) => m
            .rho
            .chunks_mut(nx)
            .zip(m.ux.chunks_mut(nx))
            .zip(m.uy.chunks_mut(nx))
            .map(|((r, a), b)| Some((r, a, b)))
            .collect(),
        None => Vec::new(),
    };
    let after = if ODD { Phase::Local } else { Phase::Swapped };
    for (k, pass) in passes(ny, rows_per_block, ODD, serial)
        .into_iter()
        .enumerate()
    {
        let ranges: Vec<Range<usize>> = pass.iter().map(|(r, _)| r.clone()).collect();
        let tasks: Vec<_> = split_rows(planes_of(buf, n), &ranges, nx)
            .into_iter()
            .zip(pass)
            .map(|(view, (_, js))| {
                // The first pass's tasks step runs of rows: the moments of the inner ones.
                let ms: Vec<(usize, MomentRow<'_>)> = match (k, js.first(), js.last()) {
                    (0, Some(&a), Some(&b)) if !moment_rows.is_empty() => (a + 1..b)
                        .filter_map(|m| moment_rows[m].take().map(|o| (m, o)))
                        .collect(),
                    _ => Vec::new(),
                };
                let rows: Vec<_> = js
                    .into_iter()
                    .map(|j| (j, outs[j].take().expect("each row stepped once")))
                    .collect();
                (view, rows, ms)
            })
            .collect();
        let run = |(mut view, rows, ms): (Rows<'_, S>, Vec<(usize, SolidOut<'_>)>, Vec<_>)| {
            let mut scratch = kernel::field_scratch::<FIELD>();
            let mut ms = ms.into_iter().peekable();
            for (j, out) in rows {
                dispatch::inplace_row::<S, O, FORCED, FIELD, ODD>(
                    level,
                    op,
                    &input,
                    &mut view,
                    j,
                    out,
                    &mut scratch,
                );
                while let Some((m, (r, a, b))) = ms.next_if(|(m, _)| m + 1 == j) {
                    let links = input.links;
                    dispatch::inplace_moments_row(
                        level, &view, links, after, g_moments, None, m, r, a, b,
                    );
                }
            }
        };
        if tasks.len() > 1 {
            tasks.into_par_iter().for_each(run);
        } else {
            tasks.into_iter().for_each(run);
        }
    }
    moment_rows
        .iter()
        .enumerate()
        .filter_map(|(j, m)| m.is_some().then_some(j))
        .collect()
}
