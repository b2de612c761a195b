//! The fused collide-and-stream kernel (pull scheme, two lattices, structure of arrays
//! `f[q * n + cell]`, layout "fzyx" in waLBerla's terms).
//!
//! One pass per step: for every cell, pull the nine populations from the neighbours' post-collision
//! values, collide, write the cell's own nine post-collision values into the other buffer. Rows are
//! processed in parallel; each task owns its destination rows, so no `unsafe` is needed. Every cell
//! is first streamed as if the box were periodic (a branch-free loop over the row's interior that
//! the compiler vectorises); the cells next to walls, solids and open edges are then recomputed
//! from their link rules. Each cell's result depends only on the source buffer, so the outcome
//! does not depend on the number of threads.

use crate::boundary::rules::{Links, SOLID, wrap};
use crate::collision::relax::Relax;
use crate::dispatch::{self, Level};
use crate::inplace::Phase;

mod moments;
use crate::solids::SolidCover;
use crate::stencil::{CX, CY};
pub(crate) use moments::{Planes, Window, macroscopic_row, moments_row_body, sums, whole};
use rayon::prelude::*;

/// Below this many cells a step runs on the calling thread (thread dispatch would cost more).
const SERIAL_CELLS: usize = 16 * 1024;

/// Splits a population buffer into its nine direction planes.
pub(crate) fn planes_mut(buf: &mut [f64], n: usize) -> [&mut [f64]; 9] {
    let mut it = buf.chunks_exact_mut(n);
    std::array::from_fn(|_| it.next().expect("a population buffer holds nine planes"))
}

/// What a step needs besides the operator and the buffers.
#[derive(Clone, Copy)]
pub(crate) struct StepInput<'a> {
    pub src: &'a [f64],
    pub links: &'a Links,
    /// Uniform force density.
    pub g: [f64; 2],
    /// Per-cell force density (fx, fy), when active.
    pub field: Option<(&'a [f64], &'a [f64])>,
    /// Partially covered cells, when any ([`crate::solids`]).
    pub solids: Option<&'a SolidCover>,
    /// `src` is the in-place array in this phase ([`crate::inplace`]), not a post-collision
    /// buffer. The readers ([`macroscopic_row`]) take it; the two-lattice step does not.
    pub in_place: Option<Phase>,
    /// In place with f32 storage ([`crate::lattice::Storage::F32`]): the array, and `src` is
    /// empty.
    pub src32: &'a [f32],
}

/// What the solid terms of one row write (empty slices without a cover): the momentum of the
/// row's sparse pairs, and that of its dense cells (nx values each).
pub(crate) struct SolidOut<'a> {
    pub pairs: &'a mut [[f64; 2]],
    pub mx: &'a mut [f64],
    pub my: &'a mut [f64],
}

/// Where the fused step writes the moments of the new populations (see [`step`]): ρ, u_x, u_y,
/// one value per cell, and the force density of their half-force shift (uniform; the force
/// field is taken as zero).
pub(crate) struct MomentsOut<'a> {
    pub rho: &'a mut [f64],
    pub ux: &'a mut [f64],
    pub uy: &'a mut [f64],
    pub g: [f64; 2],
}

/// One fused step from `input.src` into `dst`, dispatching to the monomorphised kernel.
///
/// With `moments`, each block of rows also fills the moments of the populations it has just
/// written (what the next step's pull will see), one row behind the step, while those rows are
/// in cache: row j once rows j − 1, j and j + 1 of the block are written. The first and last
/// row of each block need a neighbour block's rows: they are returned, for the caller to fill
/// from the new buffer once the step is done.
///
/// With `input.solids`, the covered cells get their solid terms on top of the fluid collision
/// (read back from their post-collision populations), and the momentum each (cell, body) pair
/// exchanged goes into `exchanged`: one value per sparse pair, and one per cell of the dense
/// cover (`[mx, my]`, each `nx * ny` values, or empty without a cover).
pub(crate) fn step<O: Relax>(
    op: O,
    input: StepInput<'_>,
    dst: &mut [f64],
    moments: Option<MomentsOut<'_>>,
    exchanged: Exchanged<'_>,
) -> Vec<usize> {
    let forced = input.g != [0.0, 0.0];
    match (input.field.is_some(), forced) {
        (true, _) => step_with::<O, true, true>(op, input, dst, moments, exchanged),
        (false, true) => step_with::<O, true, false>(op, input, dst, moments, exchanged),
        (false, false) => step_with::<O, false, false>(op, input, dst, moments, exchanged),
    }
}

/// Where a step writes the momentum the bodies received: per sparse pair, and per dense cell
/// (x and y, `nx * ny` values each, or empty without a cover).
pub(crate) type Exchanged<'a> = (&'a mut [[f64; 2]], [&'a mut [f64]; 2]);

/// `exchanged` cut into the pairs of each block of `rows_per_block` rows (all empty without a
/// cover).
fn exchange_blocks<'a>(
    solids: Option<&SolidCover>,
    mut exchanged: &'a mut [[f64; 2]],
    ny: usize,
    rows_per_block: usize,
    nblocks: usize,
) -> Vec<&'a mut [[f64; 2]]> {
    (0..nblocks)
        .map(|b| {
            let len = solids.map_or(0, |c| {
                let j0 = b * rows_per_block;
                let j1 = (j0 + rows_per_block).min(ny);
                c.first_pair_of_row(j1) - c.first_pair_of_row(j0)
            });
            let (head, rest) = std::mem::take(&mut exchanged).split_at_mut(len);
            exchanged = rest;
            head
        })
        .collect()
}

fn step_with<O: Relax, const FORCED: bool, const FIELD: bool>(
    op: O,
    input: StepInput<'_>,
    dst: &mut [f64],
    moments: Option<MomentsOut<'_>>,
    (exchanged, dense): Exchanged<'_>,
) -> Vec<usize> {
    let (nx, ny) = (input.links.nx, input.links.ny);
    let n = nx * ny;
    // The instruction-set level of the whole sweep, picked here on the calling thread (the
    // tasks below run on others).
    let level = Level::current();
    let serial = n < SERIAL_CELLS;
    let rows_per_block = if serial {
        ny
    } else {
        (ny / (8 * rayon::current_num_threads())).max(1)
    };
    let block_len = rows_per_block * nx;
    let mut chunks = planes_mut(dst, n).map(|p| p.chunks_mut(block_len));
    let nblocks = ny.div_ceil(rows_per_block);
    let exchange = exchange_blocks(input.solids, exchanged, ny, rows_per_block, nblocks);
    // The dense cells' momentum, in the blocks' rows (empty chunks without a cover).
    let dense_len = if dense[0].is_empty() { 0 } else { block_len };
    let mut dense_chunks = dense.map(|v| {
        let mut c = v.chunks_mut(dense_len.max(1));
        (0..nblocks).map(move |_| c.next().unwrap_or_default())
    });
    let blocks: Vec<Block<'_>> = exchange
        .into_iter()
        .map(|e| {
            let planes = std::array::from_fn(|q| chunks[q].next().expect("one chunk per block"));
            let m = dense_chunks
                .each_mut()
                .map(|c| c.next().expect("one chunk per block"));
            (planes, e, m)
        })
        .collect();
    let Some(out) = moments else {
        let body = |(b, (mut block, exch, mut m)): (usize, Block<'_>)| {
            let rows = block[0].len() / nx;
            let mut scratch = field_scratch::<FIELD>();
            for r in 0..rows {
                let j = b * rows_per_block + r;
                let row = block.each_mut().map(|p| &mut p[r * nx..(r + 1) * nx]);
                let solid = row_solid_out(&input, b * rows_per_block, j, exch, &mut m, r, nx);
                dispatch::row_kernel::<O, FORCED, FIELD>(
                    level,
                    op,
                    &input,
                    j,
                    row,
                    solid,
                    &mut scratch,
                );
            }
        };
        if serial {
            blocks.into_iter().enumerate().for_each(body);
        } else {
            blocks.into_par_iter().enumerate().for_each(body);
        }
        return Vec::new();
    };
    let g = out.g;
    let links = input.links;
    let mut m = [out.rho, out.ux, out.uy].map(|v| v.chunks_mut(block_len));
    let items: Vec<_> = blocks
        .into_iter()
        .map(|block| {
            let [r, a, b] = m.each_mut().map(|c| c.next().expect("one chunk per block"));
            (block, (r, a, b))
        })
        .collect();
    type Item<'b> = (Block<'b>, (&'b mut [f64], &'b mut [f64], &'b mut [f64]));
    let body = |(b, ((mut block, exch, mut m), (mr, ma, mb))): (usize, Item<'_>)| {
        let rows = block[0].len() / nx;
        let j0 = b * rows_per_block;
        let mut scratch = field_scratch::<FIELD>();
        for r in 0..rows {
            let row = block.each_mut().map(|p| &mut p[r * nx..(r + 1) * nx]);
            let solid = row_solid_out(&input, j0, j0 + r, &mut *exch, &mut m, r, nx);
            dispatch::row_kernel::<O, FORCED, FIELD>(
                level,
                op,
                &input,
                j0 + r,
                row,
                solid,
                &mut scratch,
            );
            if r >= 2 {
                // Rows r − 2, r − 1 and r of the block are written: the moments of row r − 1.
                let window = Window {
                    planes: block.each_ref().map(|p| &**p),
                    first: j0 * nx,
                    nx,
                };
                let cells = (r - 1) * nx..r * nx;
                dispatch::moments_row(
                    level,
                    &window,
                    links,
                    g,
                    None,
                    j0 + r - 1,
                    &mut mr[cells.clone()],
                    &mut ma[cells.clone()],
                    &mut mb[cells],
                );
            }
        }
    };
    if serial {
        items.into_iter().enumerate().for_each(body);
    } else {
        items.into_par_iter().enumerate().for_each(body);
    }
    let mut left = Vec::new();
    for b in 0..nblocks {
        let j0 = b * rows_per_block;
        let rows = rows_per_block.min(ny - j0);
        if rows >= 3 {
            left.extend([j0, j0 + rows - 1]);
        } else {
            left.extend(j0..j0 + rows);
        }
    }
    left
}

/// The solid outputs of row `j` (row `r` of the block that starts at row `j0`): its pairs
/// within the exchange slice `exch` of the block, its cells within the block's dense slices
/// `m`.
#[inline(always)]
fn row_solid_out<'e>(
    input: &StepInput<'_>,
    j0: usize,
    j: usize,
    exch: &'e mut [[f64; 2]],
    m: &'e mut [&mut [f64]; 2],
    r: usize,
    nx: usize,
) -> SolidOut<'e> {
    let pairs = match input.solids {
        Some(c) => {
            let base = c.first_pair_of_row(j0);
            &mut exch[c.first_pair_of_row(j) - base..c.first_pair_of_row(j + 1) - base]
        }
        None => &mut exch[..0],
    };
    let [mx, my] = m.each_mut().map(|v| {
        if v.is_empty() {
            &mut v[..]
        } else {
            &mut v[r * nx..(r + 1) * nx]
        }
    });
    SolidOut { pairs, mx, my }
}

/// The nine destination planes of one block of rows, the exchange slots of its pairs and its
/// dense cells' momentum (x, y).
type Block<'a> = ([&'a mut [f64]; 9], &'a mut [[f64; 2]], [&'a mut [f64]; 2]);

/// Cells per chunk of the force-field path (two buffers of this many values).
pub(crate) const CHUNK: usize = 512;

/// The force-field path's two chunk buffers (`2 × CHUNK` values, empty without a field), made
/// once per block of rows: zeroed per row, as stack arrays, they cost two 4 kB `memset`s a row,
/// a third of the instructions of a step on 150 × 300 cells (callgrind).
pub(crate) fn field_scratch<const FIELD: bool>() -> Vec<f64> {
    if FIELD {
        vec![0.0; 2 * CHUNK]
    } else {
        Vec::new()
    }
}

/// Collides a span of cells: sources `s`, destinations `d` (all of one length), force
/// `(bx, by)` per cell when `FIELD`, else the uniform `(gx, gy)`.
#[inline(always)]
fn span<O: Relax, const FORCED: bool, const FIELD: bool>(
    op: O,
    s: [&[f64]; 9],
    d: [&mut [f64]; 9],
    bx: &[f64],
    by: &[f64],
    gx: f64,
    gy: f64,
) {
    let m = s[0].len();
    let s = s.map(|v| &v[..m]);
    let d = d.map(|v| &mut v[..m]);
    let (bx, by) = if FIELD {
        (&bx[..m], &by[..m])
    } else {
        (bx, by)
    };
    for x in 0..m {
        let mut f: [f64; 9] = std::array::from_fn(|q| s[q][x]);
        let (fx, fy) = if FIELD { (bx[x], by[x]) } else { (gx, gy) };
        op.relax::<FORCED>(&mut f, fx, fy);
        for q in 0..9 {
            d[q][x] = f[q];
        }
    }
}

/// Collides and streams row `j` into its nine destination rows `d` (each of length nx); the
/// partially covered cells go through [`dispatch::add_row`] at `level`.
///
/// The body of the two wrappers of [`dispatch::row_kernel`] (one per instruction-set level),
/// inlined into each, with every helper it calls. The wrappers are not inlined, nor are those
/// of [`moments_row_body`]: inlined both into the block loop of [`step_with`], the step with a
/// force field and the moments took ≈ 10 % longer (one thread, thread CPU time, 500 × 500,
/// MRT: 2.4–2.6 ms against 2.7–2.9), the same arithmetic either way.
#[inline(always)]
pub(crate) fn row_kernel_body<O: Relax, const FORCED: bool, const FIELD: bool>(
    level: Level,
    op: O,
    input: &StepInput<'_>,
    j: usize,
    mut d: [&mut [f64]; 9],
    solid: SolidOut<'_>,
    scratch: &mut [f64],
) {
    let links = input.links;
    let (nx, ny) = (links.nx, links.ny);
    let n = nx * ny;
    let src = input.src;
    let [gx, gy] = input.g;
    // Start of the source row of each direction (periodic wrap in y).
    let base: [usize; 9] = std::array::from_fn(|q| q * n + wrap(j, CY[q], ny) * nx);
    let force_at = |i: usize| -> (f64, f64) {
        match input.field {
            Some((fx, fy)) if FIELD => (gx + fx[j * nx + i], gy + fy[j * nx + i]),
            _ => (gx, gy),
        }
    };
    if nx >= 3 {
        // Interior x = 1..nx-1: straight slices, shifted by −c_x.
        let m = nx - 2;
        let s: [&[f64]; 9] = std::array::from_fn(|q| {
            let start = (base[q] as isize + 1 - CX[q] as isize) as usize;
            &src[start..start + m]
        });
        let mut dd = d.each_mut().map(|p| &mut p[1..1 + m]);
        match input.field {
            Some((fx, fy)) if FIELD => {
                // The field rows are copied through the chunk buffers: the compiler then
                // needs no run-time alias checks for two more streams and still vectorises.
                let (fxr, fyr) = (
                    &fx[j * nx + 1..j * nx + 1 + m],
                    &fy[j * nx + 1..j * nx + 1 + m],
                );
                let (bx, by) = scratch.split_at_mut(CHUNK);
                let mut x0 = 0;
                while x0 < m {
                    let len = CHUNK.min(m - x0);
                    for k in 0..len {
                        bx[k] = gx + fxr[x0 + k];
                        by[k] = gy + fyr[x0 + k];
                    }
                    let sc: [&[f64]; 9] = std::array::from_fn(|q| &s[q][x0..x0 + len]);
                    let dc = dd.each_mut().map(|p| &mut p[x0..x0 + len]);
                    span::<O, FORCED, true>(op, sc, dc, &bx[..len], &by[..len], 0.0, 0.0);
                    x0 += len;
                }
            }
            _ => span::<O, FORCED, false>(op, s, dd, &[], &[], gx, gy),
        }
    }
    // The two end cells, with periodic wrap in x.
    let ends: &[usize] = if nx == 1 { &[0] } else { &[0, nx - 1] };
    for &i in ends {
        let mut f: [f64; 9] = std::array::from_fn(|q| src[base[q] + wrap(i, CX[q], nx)]);
        let (fx, fy) = force_at(i);
        op.relax::<FORCED>(&mut f, fx, fy);
        for q in 0..9 {
            d[q][i] = f[q];
        }
    }
    // Cells next to walls, solids and open edges: recompute with their link rules.
    let (lo, hi) = (links.row_start[j] as usize, links.row_start[j + 1] as usize);
    for &(cell, code) in &links.fixups[lo..hi] {
        let cell = cell as usize;
        let i = cell - j * nx;
        if code & SOLID != 0 {
            for q in 0..9 {
                d[q][i] = src[q * n + cell];
            }
            continue;
        }
        let mut f = links.pulled(src, i, j, code);
        let (fx, fy) = force_at(i);
        op.relax::<FORCED>(&mut f, fx, fy);
        for q in 0..9 {
            d[q][i] = f[q];
        }
    }
    // Partially covered cells: their solid terms on top of the fluid collision, the dense
    // cells in one vectorised sweep of the row's covered span, then the sparse ones.
    if let Some(cover) = input.solids {
        if !solid.mx.is_empty() {
            let field = if FIELD { input.field } else { None };
            cover.add_dense_row(level, j, input.g, field, &mut d, solid.mx, solid.my);
        }
        dispatch::add_row(level, cover, links, j, force_at, &mut d, solid.pairs);
    }
}
