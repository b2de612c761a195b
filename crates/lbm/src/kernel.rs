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
use crate::collision::CollisionOperator;
use crate::dispatch::{self, Level};
use crate::inplace::{Phase, Whole};
use crate::solids::SolidCover;
use crate::stencil::{CX, CY};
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
pub(crate) fn step<O: CollisionOperator>(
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

fn step_with<O: CollisionOperator, const FORCED: bool, const FIELD: bool>(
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
fn span<O: CollisionOperator, const FORCED: bool, const FIELD: bool>(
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
        op.collide::<FORCED>(&mut f, fx, fy);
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
pub(crate) fn row_kernel_body<O: CollisionOperator, const FORCED: bool, const FIELD: bool>(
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
        op.collide::<FORCED>(&mut f, fx, fy);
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
        op.collide::<FORCED>(&mut f, fx, fy);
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

/// Read access to the nine post-collision planes, row by row: the whole source buffer
/// ([`Global`]) or the rows of one block that the fused step has just written ([`Window`]).
pub(crate) trait Planes {
    /// Row `j` (nx values) of plane `q`.
    fn row(&self, q: usize, j: usize) -> &[f64];
    /// The value of plane `q` at flat cell `cell`.
    fn get(&self, q: usize, cell: usize) -> f64;
}

/// The whole post-collision buffer `f[q * n + cell]`.
pub(crate) struct Global<'a> {
    pub src: &'a [f64],
    pub nx: usize,
    pub n: usize,
}

impl Planes for Global<'_> {
    #[inline(always)]
    fn row(&self, q: usize, j: usize) -> &[f64] {
        let start = q * self.n + j * self.nx;
        &self.src[start..start + self.nx]
    }
    #[inline(always)]
    fn get(&self, q: usize, cell: usize) -> f64 {
        self.src[q * self.n + cell]
    }
}

/// Consecutive rows of the nine planes, starting at flat cell `first` (a row start).
pub(crate) struct Window<'a> {
    pub planes: [&'a [f64]; 9],
    pub first: usize,
    pub nx: usize,
}

impl Planes for Window<'_> {
    #[inline(always)]
    fn row(&self, q: usize, j: usize) -> &[f64] {
        let start = j * self.nx - self.first;
        &self.planes[q][start..start + self.nx]
    }
    #[inline(always)]
    fn get(&self, q: usize, cell: usize) -> f64 {
        self.planes[q][cell - self.first]
    }
}

/// Fills one row of ρ, u_x, u_y (each of length nx) from the pulled populations, with the
/// half-force shift u = (Σ f c + F/2)/ρ; solid cells get (ρ₀, 0, 0). Same structure as the step:
/// a vectorised periodic pass over the interior, then the end cells and the link-rule cells.
/// At `level` (picked once per sweep, by the thread that starts it).
pub(crate) fn macroscopic_row(
    level: Level,
    input: &StepInput<'_>,
    j: usize,
    r: &mut [f64],
    a: &mut [f64],
    b: &mut [f64],
) {
    let links = input.links;
    if let Some(phase) = input.in_place {
        let (g, field) = (input.g, input.field);
        if input.src32.is_empty() {
            dispatch::inplace_moments_row(
                level,
                &whole(input.src, links),
                links,
                phase,
                g,
                field,
                j,
                r,
                a,
                b,
            );
        } else {
            dispatch::inplace_moments_row(
                level,
                &whole(input.src32, links),
                links,
                phase,
                g,
                field,
                j,
                r,
                a,
                b,
            );
        }
        return;
    }
    let planes = Global {
        src: input.src,
        nx: links.nx,
        n: links.nx * links.ny,
    };
    dispatch::moments_row(level, &planes, links, input.g, input.field, j, r, a, b);
}

/// The whole in-place array `a` of a lattice with these links.
pub(crate) fn whole<'a, S>(a: &'a [S], links: &Links) -> Whole<'a, S> {
    Whole {
        a,
        nx: links.nx,
        n: links.nx * links.ny,
    }
}

/// ρ, Σ f c_x and Σ f c_y of one cell's nine populations, summed in the order every moment
/// read-out of this module uses (so they agree to the bit).
#[inline(always)]
pub(crate) fn sums(f: &[f64; 9]) -> (f64, f64, f64) {
    (
        f[0] + ((f[1] + f[3]) + (f[2] + f[4])) + ((f[5] + f[7]) + (f[6] + f[8])),
        (f[1] - f[3]) + ((f[5] - f[7]) - (f[6] - f[8])),
        (f[2] - f[4]) + ((f[5] - f[7]) + (f[6] - f[8])),
    )
}

/// [`macroscopic_row`] on any [`Planes`] that hold rows j − 1, j and j + 1 (wrapped).
///
/// Each cell's velocity is its Σ f c shifted and divided as soon as its sums are known: in
/// the vectorised interior loop for the periodic cells, then cell by cell for the end cells
/// and the link-rule cells that overwrite them (the same operations on the same sums as a
/// separate pass over the row would do, so the same bits, without a second sweep).
///
/// The body of the two wrappers of [`dispatch::moments_row`], inlined into each.
#[inline(always)]
pub(crate) fn moments_row_body<P: Planes>(
    planes: &P,
    links: &Links,
    [gx, gy]: [f64; 2],
    field: Option<(&[f64], &[f64])>,
    j: usize,
    r: &mut [f64],
    a: &mut [f64],
    b: &mut [f64],
) {
    let (nx, ny) = (links.nx, links.ny);
    // The source row of each direction (periodic wrap in y).
    let src_row: [usize; 9] = std::array::from_fn(|q| wrap(j, CY[q], ny));
    let field = field.map(|(fx, fy)| (&fx[j * nx..(j + 1) * nx], &fy[j * nx..(j + 1) * nx]));
    // ρ, Σ f c and u = (Σ f c + F/2)/ρ of every cell as if the box were periodic.
    if nx >= 3 {
        let m = nx - 2;
        let s: [&[f64]; 9] = std::array::from_fn(|q| {
            let start = (1 - CX[q] as isize) as usize;
            &planes.row(q, src_row[q])[start..start + m]
        });
        let (rr, aa, bb) = (&mut r[1..1 + m], &mut a[1..1 + m], &mut b[1..1 + m]);
        let cell_sums = |x: usize| sums(&std::array::from_fn(|q| s[q][x]));
        match field {
            Some((fxr, fyr)) => {
                let (fxr, fyr) = (&fxr[1..1 + m], &fyr[1..1 + m]);
                for x in 0..m {
                    let (rho, jx, jy) = cell_sums(x);
                    let inv = 1.0 / rho;
                    rr[x] = rho;
                    aa[x] = (jx + 0.5 * (gx + fxr[x])) * inv;
                    bb[x] = (jy + 0.5 * (gy + fyr[x])) * inv;
                }
            }
            None => {
                for x in 0..m {
                    let (rho, jx, jy) = cell_sums(x);
                    let inv = 1.0 / rho;
                    rr[x] = rho;
                    aa[x] = (jx + 0.5 * gx) * inv;
                    bb[x] = (jy + 0.5 * gy) * inv;
                }
            }
        }
    }
    // ρ and u of one cell from its pulled populations.
    let moments = |f: &[f64; 9], i: usize| -> (f64, f64, f64) {
        let (rho, jx, jy) = sums(f);
        let inv = 1.0 / rho;
        match field {
            Some((fxr, fyr)) => (
                rho,
                (jx + 0.5 * (gx + fxr[i])) * inv,
                (jy + 0.5 * (gy + fyr[i])) * inv,
            ),
            None => (rho, (jx + 0.5 * gx) * inv, (jy + 0.5 * gy) * inv),
        }
    };
    let ends: &[usize] = if nx == 1 { &[0] } else { &[0, nx - 1] };
    for &i in ends {
        let f: [f64; 9] = std::array::from_fn(|q| planes.row(q, src_row[q])[wrap(i, CX[q], nx)]);
        (r[i], a[i], b[i]) = moments(&f, i);
    }
    let (lo, hi) = (links.row_start[j] as usize, links.row_start[j + 1] as usize);
    for &(cell, code) in &links.fixups[lo..hi] {
        let i = cell as usize - j * nx;
        (r[i], a[i], b[i]) = if code & SOLID == 0 {
            moments(&links.pulled_with(|q, c| planes.get(q, c), i, j, code), i)
        } else {
            (links.rho0, 0.0, 0.0)
        };
    }
}
