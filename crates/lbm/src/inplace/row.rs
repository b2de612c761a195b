//! One row of the in-place step: the straight runs of cells that only stream, as a vectorised
//! sweep, then cell by cell the periodic ends and the cells next to walls, solids and open
//! edges.

use super::{Rows, Slot, Wide};
use crate::boundary::rules::{Links, SOLID, STREAM, rule, wrap};
use crate::collision::relax::Relax;
use crate::dispatch::Level;
use crate::kernel::{CHUNK, SolidOut};
use crate::solids::dense::dense_cell_values;
use crate::solids::{SolidCover, add_solid_terms};
use crate::stencil::{CX, CY, OPPOSITE, W};

/// What a row needs besides the populations: the link rules and the forces.
#[derive(Clone, Copy)]
pub(crate) struct RowInput<'a> {
    pub links: &'a Links,
    /// Uniform force density.
    pub g: [f64; 2],
    /// Per-cell force density (fx, fy), when active.
    pub field: Option<(&'a [f64], &'a [f64])>,
    /// Partially covered cells, when any ([`crate::solids`]).
    pub solids: Option<&'a SolidCover>,
}

/// The solid pairs of one sparse covered cell: weights, body velocities, and the slots of the
/// momentum each body receives.
type Pairs<'p> = (&'p [f64], &'p [[f64; 2]], &'p mut [[f64; 2]]);

/// Collides a run of cells in place: `s[p]` is the slice of plane p the run reads and writes
/// (all of one length); force `(bx, by)` per cell when `FIELD`, else `(gx, gy)`.
#[inline(always)]
fn span<S: Slot, O: Relax, const FORCED: bool, const FIELD: bool, const ODD: bool>(
    op: O,
    s: [&mut [S]; 9],
    bx: &[f64],
    by: &[f64],
    gx: f64,
    gy: f64,
) {
    let m = s[0].len();
    let s = s.map(|v| &mut v[..m]);
    let (bx, by) = if FIELD {
        (&bx[..m], &by[..m])
    } else {
        (bx, by)
    };
    for x in 0..m {
        let v: [S; 9] = std::array::from_fn(|p| s[p][x]);
        // Even: f_q in slot q; odd: f_q in the slot of q̄ (the neighbour's reversed store).
        let mut f: [S; 9] = if ODD {
            std::array::from_fn(|q| v[OPPOSITE[q]])
        } else {
            v
        };
        let (fx, fy) = if FIELD { (bx[x], by[x]) } else { (gx, gy) };
        S::collide::<O, FORCED>(op, &mut f, fx, fy);
        for q in 0..9 {
            if ODD {
                s[q][x] = f[q];
            } else {
                s[OPPOSITE[q]][x] = f[q];
            }
        }
    }
}

/// Steps one cell (i, j) with rule code `code` and force (fx, fy) (see the module docs of
/// [`crate::inplace`]); solid cells are left alone.
#[inline(always)]
fn cell<S: Slot, O: Relax, const FORCED: bool, const ODD: bool>(
    op: O,
    links: &Links,
    rows: &mut Rows<'_, S>,
    (i, j, code): (usize, usize, u32),
    fx: f64,
    fy: f64,
    pairs: Option<Pairs<'_>>,
) {
    if code & SOLID != 0 {
        if let Some((_, _, out)) = pairs {
            out.fill([0.0; 2]);
        }
        return;
    }
    let here = rows.offset(j) + i;
    let mut p: [f64; 9] = std::array::from_fn(|q| {
        if ODD && rule(code, q) == STREAM {
            let src = links.wrapped_source(i, j, q);
            rows.planes[OPPOSITE[q]][rows.index(src)].load(W[q])
        } else {
            rows.planes[q][here].load(W[q])
        }
    });
    op.relax::<FORCED>(&mut p, fx, fy);
    if let Some((weight, velocity, out)) = pairs {
        add_solid_terms(&mut p, fx, fy, weight, velocity, out);
    }
    if ODD {
        // Push each population whose link streams; the rules' populations stay here.
        for q in 0..9 {
            let o = OPPOSITE[q];
            if rule(code, o) == STREAM {
                let dst = rows.index(links.wrapped_source(i, j, o));
                rows.planes[q][dst] = S::store(p[q], W[q]);
            }
        }
        for q in 1..9 {
            let r = rule(code, q);
            if r != STREAM {
                rows.planes[q][here] = S::store(links.rule_value(r, q, i, j, |k| p[k]), W[q]);
            }
        }
    } else {
        for q in 0..9 {
            let o = OPPOSITE[q];
            let r = rule(code, o);
            let v = if r == STREAM {
                p[q]
            } else {
                links.rule_value(r, o, i, j, |k| p[k])
            };
            rows.planes[o][here] = S::store(v, W[o]);
        }
    }
}

/// Where the run starting at column `a` begins in each plane, with the rows and column
/// shifts `shift` of the planes.
#[inline(always)]
fn starts<S>(rows: &Rows<'_, S>, shift: &[(usize, isize); 9], a: usize) -> [usize; 9] {
    std::array::from_fn(|p| (rows.offset(shift[p].0) as isize + a as isize + shift[p].1) as usize)
}

/// The vectorised sweep of the cells `cols` of row j, which only stream (a function, not a
/// closure, so that it is compiled into each instruction-set wrapper of
/// [`crate::dispatch::inplace_row`]: a closure's own code did not get the wrapper's
/// features, and the dispatched kernel ran at the baseline's speed).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn sweep<S: Slot, O: Relax, const FORCED: bool, const FIELD: bool, const ODD: bool>(
    op: O,
    input: &RowInput<'_>,
    rows: &mut Rows<'_, S>,
    j: usize,
    shift: &[(usize, isize); 9],
    cols: std::ops::Range<usize>,
    scratch: &mut [f64],
) {
    let (a, b) = (cols.start, cols.end);
    if a >= b {
        return;
    }
    let nx = input.links.nx;
    let [gx, gy] = input.g;
    let st = starts(rows, shift, a);
    let mut planes = rows.planes.iter_mut();
    let s: [&mut [S]; 9] = std::array::from_fn(|p| {
        let plane = planes.next().expect("nine planes");
        &mut plane[st[p]..st[p] + (b - a)]
    });
    match input.field {
        Some((fx, fy)) if FIELD => {
            let (fxr, fyr) = (&fx[j * nx + a..j * nx + b], &fy[j * nx + a..j * nx + b]);
            let (bx, by) = scratch.split_at_mut(CHUNK);
            let mut s = s;
            let mut x0 = 0;
            while x0 < b - a {
                let len = CHUNK.min(b - a - x0);
                for k in 0..len {
                    bx[k] = gx + fxr[x0 + k];
                    by[k] = gy + fyr[x0 + k];
                }
                let sc = s.each_mut().map(|v| &mut v[x0..x0 + len]);
                span::<S, O, FORCED, true, ODD>(op, sc, &bx[..len], &by[..len], 0.0, 0.0);
                x0 += len;
            }
        }
        _ => span::<S, O, FORCED, false, ODD>(op, s, &[], &[], gx, gy),
    }
}

/// Steps row j of `rows` in place: the even step unless `ODD`. With a cover, the sparse
/// covered cells get their solid terms within their own step, before their link rules; the
/// dense ones after the row's sweep, where the sweep left their post-collision populations.
/// `solid` receives the momentum of the row's pairs and dense cells, as in the two-lattice
/// kernel.
///
/// The body of the two wrappers of [`crate::dispatch::inplace_row`], inlined into each.
#[inline(always)]
pub(crate) fn row_body<
    S: Slot,
    O: Relax,
    const FORCED: bool,
    const FIELD: bool,
    const ODD: bool,
>(
    level: Level,
    op: O,
    input: &RowInput<'_>,
    rows: &mut Rows<'_, S>,
    j: usize,
    solid: SolidOut<'_>,
    scratch: &mut [f64],
) {
    let links = input.links;
    let (nx, ny) = (links.nx, links.ny);
    let [gx, gy] = input.g;
    let force_at = |i: usize| -> (f64, f64) {
        match input.field {
            Some((fx, fy)) if FIELD => (gx + fx[j * nx + i], gy + fy[j * nx + i]),
            _ => (gx, gy),
        }
    };
    let fix = &links.fixups[links.row_start[j] as usize..links.row_start[j + 1] as usize];
    // The sparse covered cells of the row (cell indices of the cover, ascending).
    let sparse = match input.solids {
        Some(c) => c.row_start[j] as usize..c.row_start[j + 1] as usize,
        None => 0..0,
    };
    // The cells the sweep leaves out, ascending and once each: (column, code, sparse index).
    let singles = Merged::new(fix, input.solids, sparse.clone(), j * nx);
    // The vectorised range: the whole row in the even step; in the odd step the cells whose
    // neighbours lie in the row's own columns.
    let (lo, hi) = match (ODD, nx >= 3) {
        (false, _) => (0, nx),
        (true, true) => (1, nx - 1),
        (true, false) => (0, 0),
    };
    // Where plane p's run starts, relative to the run's first cell: the row and column the
    // run's cells write in it.
    let shift: [(usize, isize); 9] = std::array::from_fn(|p| {
        if ODD {
            (wrap(j, -CY[p], ny), CX[p] as isize)
        } else {
            (j, 0)
        }
    });
    let mut start = lo;
    for (i, _, _) in singles.clone() {
        if i >= hi {
            break;
        }
        if i >= start {
            sweep::<S, O, FORCED, FIELD, ODD>(op, input, rows, j, &shift, start..i, scratch);
            start = i + 1;
        }
    }
    sweep::<S, O, FORCED, FIELD, ODD>(op, input, rows, j, &shift, start..hi, scratch);
    // The cells outside the vectorised range that only stream (the odd step's ends).
    for i in (0..lo).chain(hi..nx) {
        let code = links.codes[j * nx + i];
        // The ends are a row's first and last cells: covered if the sparse list starts or ends
        // there.
        let covered = input.solids.is_some_and(|c| {
            !sparse.is_empty()
                && (c.cells[sparse.start] as usize == j * nx + i
                    || c.cells[sparse.end - 1] as usize == j * nx + i)
        });
        if code == 0 && !covered {
            let (fx, fy) = force_at(i);
            cell::<S, O, FORCED, ODD>(op, links, rows, (i, j, 0), fx, fy, None);
        }
    }
    let SolidOut { pairs, mx, my } = solid;
    let first_pair = input.solids.map_or(0, |c| c.first_pair_of_row(j));
    for (i, code, k) in singles {
        let (fx, fy) = force_at(i);
        let cell_pairs = match (input.solids, k) {
            (Some(c), Some(k)) => {
                let (p0, p1) = (c.pair_start[k] as usize, c.pair_start[k + 1] as usize);
                Some((
                    &c.weight[p0..p1],
                    &c.velocity[p0..p1],
                    &mut pairs[p0 - first_pair..p1 - first_pair],
                ))
            }
            _ => None,
        };
        cell::<S, O, FORCED, ODD>(op, links, rows, (i, j, code), fx, fy, cell_pairs);
    }
    // The dense cells: their post-collision populations are where the sweep put them, in the
    // cell's own row (even) or pushed along each link (odd).
    if let (Some(cover), false) = (input.solids, mx.is_empty()) {
        let field = if FIELD { input.field } else { None };
        let st = starts(rows, &shift, lo);
        let mut planes = rows.planes.iter_mut();
        let mut d: [&mut [S]; 9] = std::array::from_fn(|p| {
            let plane = planes.next().expect("nine planes");
            &mut plane[st[p]..st[p] + (hi - lo)]
        });
        if !ODD {
            // Plane q̄ holds post-collision q: put the slices in direction order.
            d = reorder(d);
        }
        match S::as_f64(d) {
            Wide::F64(mut d) => {
                cover.add_dense_cols(level, j, lo..hi, input.g, field, &mut d, mx, my)
            }
            Wide::Narrow(d) => {
                // Narrow slots: the sweep runs on a widened copy of the span.
                let len = hi - lo;
                let mut wide: Vec<f64> = (0..9)
                    .flat_map(|q| d[q].iter().map(move |v| v.load(W[q])))
                    .collect();
                let mut it = wide.chunks_exact_mut(len.max(1));
                let mut dw: [&mut [f64]; 9] =
                    std::array::from_fn(|_| it.next().unwrap_or_default());
                cover.add_dense_cols(level, j, lo..hi, input.g, field, &mut dw, mx, my);
                for q in 0..9 {
                    for (s, &v) in d[q].iter_mut().zip(dw[q].iter()) {
                        *s = S::store(v, W[q]);
                    }
                }
            }
        }
        // The odd step's end columns, gathered from where their pushes went.
        for i in (0..lo).chain(hi..nx) {
            let [e0, e1] = cover.dense.extent[j].map(|v| v as usize);
            let c = j * nx + i;
            if i < e0 || i >= e1 {
                continue;
            }
            let at: [usize; 9] =
                std::array::from_fn(|q| rows.index(links.wrapped_source(i, j, OPPOSITE[q])));
            let mut f: [f64; 9] = std::array::from_fn(|q| rows.planes[q][at[q]].load(W[q]));
            let (fx, fy) = force_at(i);
            let dn = &cover.dense;
            [mx[i], my[i]] = dense_cell_values(&mut f, fx, fy, dn.weight[c], [dn.vx[c], dn.vy[c]]);
            for q in 0..9 {
                rows.planes[q][at[q]] = S::store(f[q], W[q]);
            }
        }
    }
}

/// The nine slices with slice p moved to place p̄.
fn reorder<S>(d: [&mut [S]; 9]) -> [&mut [S]; 9] {
    let mut slots: [Option<&mut [S]>; 9] = Default::default();
    for (p, s) in d.into_iter().enumerate() {
        slots[OPPOSITE[p]] = Some(s);
    }
    slots.map(|s| s.expect("each direction once"))
}

/// The row's fix-up cells and sparse covered cells (`sparse`, indices into the cover's cells),
/// merged by column: (column, link code, the cover's index where covered). `row0` is the row's
/// first flat cell. An iterator, so that a row allocates nothing.
#[derive(Clone)]
struct Merged<'a> {
    fix: std::iter::Peekable<std::slice::Iter<'a, (u32, u32)>>,
    cover: Option<&'a SolidCover>,
    k: usize,
    end: usize,
    row0: usize,
}

impl<'a> Merged<'a> {
    fn new(
        fix: &'a [(u32, u32)],
        cover: Option<&'a SolidCover>,
        sparse: std::ops::Range<usize>,
        row0: usize,
    ) -> Self {
        Merged {
            fix: fix.iter().peekable(),
            cover,
            k: sparse.start,
            end: sparse.end,
            row0,
        }
    }
}

impl Iterator for Merged<'_> {
    type Item = (usize, u32, Option<usize>);

    #[inline(always)]
    fn next(&mut self) -> Option<Self::Item> {
        let next_fix = self.fix.peek().map(|&&(c, _)| c as usize);
        let next_cov = self
            .cover
            .filter(|_| self.k < self.end)
            .map(|c| c.cells[self.k] as usize);
        match (next_fix, next_cov) {
            (None, None) => None,
            (Some(a), b) if b.is_none_or(|b| a < b) => {
                Some((a - self.row0, self.fix.next().expect("peeked").1, None))
            }
            (a, Some(b)) => {
                let code = match a {
                    Some(a) if a == b => self.fix.next().expect("peeked").1,
                    _ => 0,
                };
                self.k += 1;
                Some((b - self.row0, code, Some(self.k - 1)))
            }
            (Some(_), None) => unreachable!("covered by the first arm"),
        }
    }
}
