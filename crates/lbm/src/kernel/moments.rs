//! The moment read-outs of the kernel: ρ, u of a row from the pulled populations (the
//! two-lattice buffer through [`Planes`], the in-place array through
//! [`crate::inplace::Slots`]), in the summation order every read-out shares.

use super::StepInput;
use crate::boundary::rules::{Links, SOLID, wrap};
use crate::dispatch::{self, Level};
use crate::inplace::Whole;
use crate::stencil::{CX, CY};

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
