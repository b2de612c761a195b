//! One row of the in-place step: the straight runs of cells that only stream, as a vectorised
//! sweep, then cell by cell the periodic ends and the cells next to walls, solids and open
//! edges.

use super::Rows;
use crate::boundary::rules::{Links, SOLID, STREAM, wrap};
use crate::collision::CollisionOperator;
use crate::stencil::{CX, CY, OPPOSITE};

/// What a row needs besides the populations: the link rules and the forces.
#[derive(Clone, Copy)]
pub(crate) struct RowInput<'a> {
    pub links: &'a Links,
    /// Uniform force density.
    pub g: [f64; 2],
    /// Per-cell force density (fx, fy), when active.
    pub field: Option<(&'a [f64], &'a [f64])>,
}

/// Cells per chunk of the force-field path (two buffers of this many values), as in the
/// two-lattice kernel.
const CHUNK: usize = 512;

/// The force-field path's chunk buffers (empty without a field), made once per block of rows.
pub(crate) fn field_scratch<const FIELD: bool>() -> Vec<f64> {
    if FIELD {
        vec![0.0; 2 * CHUNK]
    } else {
        Vec::new()
    }
}

/// The rule code of incoming direction q in a cell's code.
#[inline(always)]
fn rule(code: u32, q: usize) -> u32 {
    (code >> (3 * q)) & 7
}

/// Collides a run of cells in place: `s[p]` is the slice of plane p the run reads and writes
/// (all of one length); force `(bx, by)` per cell when `FIELD`, else `(gx, gy)`.
#[inline(always)]
fn span<O: CollisionOperator, const FORCED: bool, const FIELD: bool, const ODD: bool>(
    op: O,
    s: [&mut [f64]; 9],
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
        let v: [f64; 9] = std::array::from_fn(|p| s[p][x]);
        // Even: f_q in slot q; odd: f_q in the slot of q̄ (the neighbour's reversed store).
        let mut f: [f64; 9] = if ODD {
            std::array::from_fn(|q| v[OPPOSITE[q]])
        } else {
            v
        };
        let (fx, fy) = if FIELD { (bx[x], by[x]) } else { (gx, gy) };
        op.collide::<FORCED>(&mut f, fx, fy);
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
fn cell<O: CollisionOperator, const FORCED: bool, const ODD: bool>(
    op: O,
    links: &Links,
    rows: &mut Rows<'_>,
    (i, j, code): (usize, usize, u32),
    fx: f64,
    fy: f64,
) {
    if code & SOLID != 0 {
        return;
    }
    let here = rows.offset(j) + i;
    let mut p: [f64; 9] = std::array::from_fn(|q| {
        if ODD && rule(code, q) == STREAM {
            let src = links.wrapped_source(i, j, q);
            rows.planes[OPPOSITE[q]][rows.index(src)]
        } else {
            rows.planes[q][here]
        }
    });
    op.collide::<FORCED>(&mut p, fx, fy);
    if ODD {
        // Push each population whose link streams; the rules' populations stay here.
        for q in 0..9 {
            let o = OPPOSITE[q];
            if rule(code, o) == STREAM {
                let dst = rows.index(links.wrapped_source(i, j, o));
                rows.planes[q][dst] = p[q];
            }
        }
        for q in 1..9 {
            let r = rule(code, q);
            if r != STREAM {
                rows.planes[q][here] = links.rule_value(r, q, i, j, |k| p[k]);
            }
        }
    } else {
        for q in 0..9 {
            let o = OPPOSITE[q];
            let r = rule(code, o);
            rows.planes[o][here] = if r == STREAM {
                p[q]
            } else {
                links.rule_value(r, o, i, j, |k| p[k])
            };
        }
    }
}

/// Steps row j of `rows` in place: the even step unless `ODD`.
///
/// The body of the two wrappers of [`crate::dispatch::inplace_row`], inlined into each.
#[inline(always)]
pub(crate) fn row_body<
    O: CollisionOperator,
    const FORCED: bool,
    const FIELD: bool,
    const ODD: bool,
>(
    op: O,
    input: &RowInput<'_>,
    rows: &mut Rows<'_>,
    j: usize,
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
    let mut sweep = |a: usize, b: usize| {
        if a >= b {
            return;
        }
        let starts: [usize; 9] = std::array::from_fn(|p| {
            (rows.offset(shift[p].0) as isize + a as isize + shift[p].1) as usize
        });
        let mut planes = rows.planes.iter_mut();
        let s: [&mut [f64]; 9] = std::array::from_fn(|p| {
            let plane = planes.next().expect("nine planes");
            &mut plane[starts[p]..starts[p] + (b - a)]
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
                    span::<O, FORCED, true, ODD>(op, sc, &bx[..len], &by[..len], 0.0, 0.0);
                    x0 += len;
                }
            }
            _ => span::<O, FORCED, false, ODD>(op, s, &[], &[], gx, gy),
        }
    };
    let mut start = lo;
    for &(c, _) in fix {
        let i = c as usize - j * nx;
        if i >= hi {
            break;
        }
        if i >= start {
            sweep(start, i);
            start = i + 1;
        }
    }
    sweep(start, hi);
    // The cells outside the vectorised range that only stream (the odd step's ends).
    for i in (0..lo).chain(hi..nx) {
        let code = links.codes[j * nx + i];
        if code == 0 {
            let (fx, fy) = force_at(i);
            cell::<O, FORCED, ODD>(op, links, rows, (i, j, 0), fx, fy);
        }
    }
    for &(c, code) in fix {
        let i = c as usize - j * nx;
        let (fx, fy) = force_at(i);
        cell::<O, FORCED, ODD>(op, links, rows, (i, j, code), fx, fy);
    }
}
