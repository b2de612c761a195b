//! The dense part of a cover: every cell that one body covers alone, away from the link rules,
//! as per-cell arrays that the kernel sweeps a row at a time.
//!
//! A grain covers most of its cells alone (its interior and most of its edge), so the cover
//! keeps, per cell, the body, its weight B and its velocity u_s; the kernel adds their solid
//! term over each row's covered span in one vectorised loop ([`dense_row_body`]), with the
//! momentum each cell gave its body written per cell. The cells that two or more bodies share,
//! and the covered cells that the link rules recompute (next to walls, lattice solids and open
//! edges), keep their (cell, body) pairs in the sparse list of [`super::SolidCover`].
//!
//! The cover is rebuilt each step in blocks of rows, in parallel ([`SolidRows`]): a block
//! first clears the cells its rows held in the last cover (their span), so a moving body
//! touches only the cells near it.

use super::{SolidCover, SolidEntry, SolidWeighting, add_solid_terms};
use crate::boundary::rules::Links;
use crate::error::LbmError;
use rayon::prelude::*;

/// A dense cell that no body covers.
pub(crate) const NO_BODY: u32 = u32::MAX;
/// A dense cell whose pairs are in the sparse list (shared by bodies, or under a link rule).
pub(crate) const SPARSE: u32 = u32::MAX - 1;

/// Cells per chunk of [`dense_row_body`]'s stack buffers.
const CHUNK: usize = 256;

/// Rows per parallel block of a cover's build.
const ROWS_PER_BLOCK: usize = 8;

/// What to do where the fractions of the bodies sharing a cell add up to more than 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Overlap {
    /// Refuse the cover (the caller promised fractions that add up to at most 1).
    Refuse,
    /// Scale the cell's fractions down to add up to 1 (bodies that overlap, as touching
    /// grains do by their contact's overlap).
    Scale,
}

/// The per-cell arrays of the cells covered by one body alone (`nx * ny` values each, once a
/// cover was set), and the build's scratch.
#[derive(Clone, Debug, Default)]
pub(crate) struct DenseCover {
    /// The covering body's tag, [`NO_BODY`] or [`SPARSE`].
    pub body: Vec<u32>,
    /// The weight B of the body (its fraction while the cover is built); 0 where `body` is not
    /// a tag.
    pub weight: Vec<f64>,
    /// The body's velocity at the cell centre (lattice units).
    pub vx: Vec<f64>,
    /// See `vx`.
    pub vy: Vec<f64>,
    /// The momentum the body received from the cell in the last step (lattice units).
    pub mx: Vec<f64>,
    /// See `mx`.
    pub my: Vec<f64>,
    /// Per row, the span `[lo, hi)` of the cells whose `body` is not [`NO_BODY`].
    pub extent: Vec<[u32; 2]>,
    /// Per block of rows, its sparse entries (scratch of the build).
    blocks: Vec<Vec<SolidEntry>>,
    /// The blocks' sparse entries joined (scratch of the build).
    joined: Vec<SolidEntry>,
}

impl DenseCover {
    /// The arrays for an `nx` × `ny` lattice, allocated on the first cover.
    fn ensure(&mut self, nx: usize, ny: usize) {
        let n = nx * ny;
        if self.body.len() != n || self.extent.len() != ny {
            self.body = vec![NO_BODY; n];
            self.weight = vec![0.0; n];
            self.vx = vec![0.0; n];
            self.vy = vec![0.0; n];
            self.mx = vec![0.0; n];
            self.my = vec![0.0; n];
            self.extent = vec![[0, 0]; ny];
        }
    }
}

/// One block of rows of a cover being built ([`crate::Lattice::build_solid_cover`]): the
/// caller adds the (cell, body) pairs of these rows, in any order.
pub struct SolidRows<'a> {
    nx: usize,
    j0: usize,
    body: &'a mut [u32],
    fraction: &'a mut [f64],
    vx: &'a mut [f64],
    vy: &'a mut [f64],
    extent: &'a mut [[u32; 2]],
    sparse: &'a mut Vec<SolidEntry>,
    error: Option<LbmError>,
}

impl SolidRows<'_> {
    /// The rows of this block.
    pub fn rows(&self) -> std::ops::Range<usize> {
        self.j0..self.j0 + self.extent.len()
    }

    /// Body `body` covers cell (i, j) (j in [`SolidRows::rows`]) by the fraction `fraction`
    /// (in [0, 1]) and moves there at `velocity` (lattice units). A cell out of range, a
    /// fraction outside [0, 1], a velocity that is not finite, a tag of `u32::MAX − 1` or more
    /// and a (cell, body) pair given twice make the whole build fail.
    #[inline]
    pub fn add(&mut self, i: usize, j: usize, body: u32, fraction: f64, velocity: [f64; 2]) {
        if let Err(e) = self.check(i, j, body, fraction, velocity) {
            self.error.get_or_insert(e);
            return;
        }
        let r = j - self.j0;
        let c = r * self.nx + i;
        match self.body[c] {
            NO_BODY => {
                self.body[c] = body;
                self.fraction[c] = fraction;
                self.vx[c] = velocity[0];
                self.vy[c] = velocity[1];
                let e = &mut self.extent[r];
                e[0] = e[0].min(i as u32);
                e[1] = e[1].max(i as u32 + 1);
            }
            SPARSE => self.push(c, body, fraction, velocity),
            b if b == body => {
                self.error.get_or_insert(duplicate(body));
            }
            _ => {
                // A second body: both pairs go to the sparse list.
                self.move_to_sparse(c);
                self.push(c, body, fraction, velocity);
            }
        }
    }

    /// Body `body` covers the cells `i..i + len` of row `j` whole, moving at (`vx`, `vy(t)`)
    /// in the t-th: [`SolidRows::add`] for each, in one pass where none of them is covered
    /// yet (the interior of a grain).
    #[inline]
    pub fn add_whole(
        &mut self,
        i: usize,
        len: usize,
        j: usize,
        body: u32,
        vx: f64,
        vy: impl Fn(usize) -> f64,
    ) {
        if len == 0 {
            return;
        }
        let r = j.wrapping_sub(self.j0);
        let c = r.wrapping_mul(self.nx).wrapping_add(i);
        let free = i + len <= self.nx
            && r < self.extent.len()
            && body < SPARSE
            && vx.is_finite()
            && self.body[c..c + len].iter().all(|&b| b == NO_BODY);
        if !free {
            for t in 0..len {
                self.add(i + t, j, body, 1.0, [vx, vy(t)]);
            }
            return;
        }
        let span = c..c + len;
        self.body[span.clone()].fill(body);
        self.fraction[span.clone()].fill(1.0);
        self.vx[span.clone()].fill(vx);
        let mut bad = None;
        for (t, v) in self.vy[span].iter_mut().enumerate() {
            *v = vy(t);
            if !v.is_finite() {
                bad = Some(*v);
            }
        }
        if let Some(Err(e)) = bad.map(|v| super::check_entry(1.0, [vx, v])) {
            self.error.get_or_insert(e);
        }
        let e = &mut self.extent[r];
        e[0] = e[0].min(i as u32);
        e[1] = e[1].max((i + len) as u32);
    }

    /// Moves the dense pair of block cell `c` to the sparse list.
    fn move_to_sparse(&mut self, c: usize) {
        let (b, f, v) = (self.body[c], self.fraction[c], [self.vx[c], self.vy[c]]);
        self.push(c, b, f, v);
        self.body[c] = SPARSE;
        self.fraction[c] = 0.0;
    }

    /// After the caller's pairs: the first error, if any; else the covered cells under a link
    /// rule moved to the sparse list, the received momentum (`mx`, `my`, the block's slices)
    /// zeroed over each row's span, the dense fractions turned into weights, and the sparse
    /// pairs sorted and, by `overlap`, scaled.
    fn finish(
        mut self,
        links: &Links,
        weighting: SolidWeighting,
        tau_plus: f64,
        overlap: Overlap,
        mx: &mut [f64],
        my: &mut [f64],
    ) -> Result<(), LbmError> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        let (nx, j0) = (self.nx, self.j0);
        for r in 0..self.extent.len() {
            let [lo, hi] = self.extent[r];
            if lo >= hi {
                self.extent[r] = [0, 0];
                continue;
            }
            let j = j0 + r;
            for &(cell, _) in
                &links.fixups[links.row_start[j] as usize..links.row_start[j + 1] as usize]
            {
                let c = cell as usize - j0 * nx;
                if self.body[c] < SPARSE {
                    self.move_to_sparse(c);
                }
            }
            // Nothing received yet under this cover.
            let span = r * nx + lo as usize..r * nx + hi as usize;
            mx[span.clone()].fill(0.0);
            my[span.clone()].fill(0.0);
            if weighting != SolidWeighting::Fraction {
                for (w, &k) in self.fraction[span.clone()].iter_mut().zip(&self.body[span]) {
                    if k < SPARSE {
                        *w = weighting.weight(*w, tau_plus);
                    }
                }
            }
        }
        self.sparse.sort_unstable_by_key(|e| (e.cell, e.body));
        if overlap == Overlap::Scale {
            scale_shared(self.sparse);
        }
        Ok(())
    }

    fn push(&mut self, c: usize, body: u32, fraction: f64, velocity: [f64; 2]) {
        self.sparse.push(SolidEntry {
            cell: self.j0 * self.nx + c,
            body,
            fraction,
            velocity,
        });
    }

    #[inline(always)]
    fn check(
        &self,
        i: usize,
        j: usize,
        body: u32,
        fraction: f64,
        velocity: [f64; 2],
    ) -> Result<(), LbmError> {
        if i >= self.nx || !self.rows().contains(&j) {
            return Err(LbmError::InvalidParameter {
                name: "solid cell",
                value: (i + self.nx * j) as f64,
                hint: "a solid entry's cell must lie on the lattice (and in the block's rows)",
            });
        }
        if body >= SPARSE {
            return Err(LbmError::InvalidParameter {
                name: "solid body",
                value: f64::from(body),
                hint: "a body's tag must be below u32::MAX - 1",
            });
        }
        super::check_entry(fraction, velocity)
    }
}

/// The error of a (cell, body) pair given twice.
pub(crate) fn duplicate(body: u32) -> LbmError {
    LbmError::InvalidParameter {
        name: "solid body",
        value: f64::from(body),
        hint: "a body covers a cell once: merge its entries for that cell",
    }
}

impl SolidCover {
    /// Rebuilds the cover: `fill` adds the pairs of each block of rows (called in parallel, one
    /// block at a time per call); the pairs of one cell are then merged by `overlap`, and the
    /// fractions become weights by `weighting` at `tau_plus`. On error the cover is left empty.
    pub fn build(
        &mut self,
        links: &Links,
        tau_plus: f64,
        weighting: SolidWeighting,
        overlap: Overlap,
        fill: &(dyn Fn(&mut SolidRows<'_>) + Sync),
    ) -> Result<(), LbmError> {
        let (nx, ny) = (links.nx, links.ny);
        let d = &mut self.dense;
        d.ensure(nx, ny);
        let nblocks = ny.div_ceil(ROWS_PER_BLOCK);
        d.blocks.resize_with(nblocks, Vec::new);
        let len = ROWS_PER_BLOCK * nx;
        let results: Vec<Result<(), LbmError>> = d
            .body
            .par_chunks_mut(len)
            .zip(d.weight.par_chunks_mut(len))
            .zip(d.vx.par_chunks_mut(len))
            .zip(d.vy.par_chunks_mut(len))
            .zip(d.mx.par_chunks_mut(len).zip(d.my.par_chunks_mut(len)))
            .zip(d.extent.par_chunks_mut(ROWS_PER_BLOCK))
            .zip(d.blocks.par_iter_mut())
            .enumerate()
            .map(
                |(b, ((((((body, fraction), vx), vy), (mx, my)), extent), sparse))| {
                    // The cells these rows held in the last cover; each row's span is empty
                    // (lo > hi) until a cell is added.
                    clear_spans(body, fraction, extent, nx, [nx as u32, 0]);
                    sparse.clear();
                    let mut rows = SolidRows {
                        nx,
                        j0: b * ROWS_PER_BLOCK,
                        body,
                        fraction,
                        vx,
                        vy,
                        extent,
                        sparse,
                        error: None,
                    };
                    fill(&mut rows);
                    rows.finish(links, weighting, tau_plus, overlap, mx, my)
                },
            )
            .collect();
        let joined = &mut d.joined;
        joined.clear();
        if let Some(e) = results.into_iter().find_map(Result::err) {
            self.clear_dense();
            // An empty sparse list cannot fail.
            let _ = self.set(links, tau_plus, weighting, &mut []);
            return Err(e);
        }
        joined.reserve(d.blocks.iter().map(Vec::len).sum());
        for b in &d.blocks {
            joined.extend_from_slice(b);
        }
        let mut joined = std::mem::take(&mut d.joined);
        let result = self.set(links, tau_plus, weighting, &mut joined);
        self.dense.joined = joined;
        if result.is_err() {
            self.clear_dense();
            // An empty sparse list cannot fail.
            let _ = self.set(links, tau_plus, weighting, &mut []);
        }
        result
    }

    /// Removes every dense cell (the arrays stay allocated).
    fn clear_dense(&mut self) {
        let d = &mut self.dense;
        let nx = d.body.len() / d.extent.len().max(1);
        clear_spans(&mut d.body, &mut d.weight, &mut d.extent, nx, [0, 0]);
    }

    /// Whether any cell is covered.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty() && self.dense.extent.iter().all(|e| e[0] >= e[1])
    }
}

/// Clears the cells of each row's span (`extent`, rows of `nx` cells of `body` and `weight`) and
/// sets every span to `reset`.
fn clear_spans(
    body: &mut [u32],
    weight: &mut [f64],
    extent: &mut [[u32; 2]],
    nx: usize,
    reset: [u32; 2],
) {
    for (r, e) in extent.iter_mut().enumerate() {
        if e[0] < e[1] {
            let span = r * nx + e[0] as usize..r * nx + e[1] as usize;
            body[span.clone()].fill(NO_BODY);
            weight[span].fill(0.0);
        }
        *e = reset;
    }
}

/// Scales the fractions of each cell of `sorted` (entries sorted by cell) down to add up to 1
/// where they add up to more.
fn scale_shared(sorted: &mut [SolidEntry]) {
    let mut start = 0;
    while start < sorted.len() {
        let cell = sorted[start].cell;
        let mut end = start + 1;
        while end < sorted.len() && sorted[end].cell == cell {
            end += 1;
        }
        let sum: f64 = sorted[start..end].iter().map(|e| e.fraction).sum();
        if sum > 1.0 {
            for e in &mut sorted[start..end] {
                e.fraction /= sum;
            }
        }
        start = end;
    }
}

/// The solid terms of the dense cells `lo..hi` of one row, after the row's fluid collision:
/// `d` holds the row's post-collision populations; `force` is the force density per cell of
/// the row (the uniform force plus the field, `None`: the uniform force `g` alone); `weight`,
/// `vx`, `vy` the row's dense cover, `mx`, `my` the row's received momentum (written over the
/// whole span). A cell of weight 0 keeps its populations to the bit.
///
/// Each covered cell gets what [`add_solid_terms`] gives a cell of one body, the same
/// operations in the same order; the loop runs over the span with a select per cell, so the
/// compiler vectorises it whatever the mix of covered and uncovered cells.
///
/// The body of the two wrappers of [`crate::dispatch::dense_row`], inlined into each.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn dense_row_body(
    d: &mut [&mut [f64]; 9],
    lo: usize,
    hi: usize,
    g: [f64; 2],
    force: Option<(&[f64], &[f64])>,
    weight: &[f64],
    vx: &[f64],
    vy: &[f64],
    mx: &mut [f64],
    my: &mut [f64],
) {
    // The populations in place; the received momentum through stack buffers of CHUNK cells,
    // so that the loop writes nine streams (as the fluid kernel's does) and the compiler
    // vectorises it.
    let (mut ox, mut oy) = ([0.0; CHUNK], [0.0; CHUNK]);
    let mut x0 = lo;
    while x0 < hi {
        let m = CHUNK.min(hi - x0);
        let span = x0..x0 + m;
        let mut dd = d.each_mut().map(|p| &mut p[span.clone()]);
        let (b, sx, sy) = (&weight[span.clone()], &vx[span.clone()], &vy[span.clone()]);
        match force {
            Some((bx, by)) => {
                let (bx, by) = (&bx[span.clone()], &by[span.clone()]);
                for t in 0..m {
                    let (fx, fy) = (g[0] + bx[t], g[1] + by[t]);
                    [ox[t], oy[t]] = dense_cell(&mut dd, t, fx, fy, b[t], [sx[t], sy[t]]);
                }
            }
            None => {
                for t in 0..m {
                    [ox[t], oy[t]] = dense_cell(&mut dd, t, g[0], g[1], b[t], [sx[t], sy[t]]);
                }
            }
        }
        mx[span.clone()].copy_from_slice(&ox[..m]);
        my[span].copy_from_slice(&oy[..m]);
        x0 += m;
    }
}

/// Cell `t` of the rows `dd` of [`dense_row_body`]: the solid term of weight `b` and body
/// velocity `us` where `b` is not 0 (a select, so that the loop stays vectorised whatever the
/// mix of covered and uncovered cells), and the momentum the body received.
#[inline(always)]
fn dense_cell(
    dd: &mut [&mut [f64]; 9],
    t: usize,
    fx: f64,
    fy: f64,
    b: f64,
    us: [f64; 2],
) -> [f64; 2] {
    let mut f: [f64; 9] = std::array::from_fn(|q| dd[q][t]);
    let out = dense_cell_values(&mut f, fx, fy, b, us);
    for q in 0..9 {
        dd[q][t] = f[q];
    }
    out
}

/// The populations `f` of one dense cell after its solid term of weight `b` and body velocity
/// `us` (unchanged where `b` is 0, by a select), and the momentum the body received: what
/// [`dense_row_body`] does to each cell, for the in-place kernel's cells outside its sweep.
#[inline(always)]
pub(crate) fn dense_cell_values(
    f: &mut [f64; 9],
    fx: f64,
    fy: f64,
    b: f64,
    us: [f64; 2],
) -> [f64; 2] {
    let f0 = *f;
    let mut out = [[0.0; 2]];
    add_solid_terms(f, fx, fy, &[b], &[us], &mut out);
    let covered = b != 0.0;
    for q in 0..9 {
        f[q] = if covered { f[q] } else { f0[q] };
    }
    out[0]
}
