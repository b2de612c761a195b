//! Reading the in-place array: a cell's pulled populations, the moments of a row, the array
//! from a post-collision buffer (a two-lattice checkpoint or an initial state), and the array
//! after the solid mask changes.

use super::{Phase, Slot, Slots};
use crate::boundary::rules::{Links, SOLID, STREAM, rule, wrap};
use crate::kernel::sums;
use crate::stencil::{CX, CY, OPPOSITE, W};

/// The pre-collision populations of cell (i, j) (a solid cell: its kept populations) from the
/// in-place array `a` in `phase`: bit for bit what the two-lattice kernel pulls.
#[inline]
pub(crate) fn pulled<S: Slot>(
    a: &impl Slots<S>,
    links: &Links,
    phase: Phase,
    i: usize,
    j: usize,
) -> [f64; 9] {
    let cell = i + links.nx * j;
    let code = links.codes[cell];
    if code & SOLID != 0 || phase == Phase::Local {
        return std::array::from_fn(|q| a.get(q, cell).load(W[q]));
    }
    std::array::from_fn(|q| {
        if rule(code, q) == STREAM {
            a.get(OPPOSITE[q], links.wrapped_source(i, j, q)).load(W[q])
        } else {
            a.get(q, cell).load(W[q])
        }
    })
}

/// ρ, u_x, u_y of row j (each of length nx) from the in-place array (any [`Slots`] that
/// hold rows j − 1 … j + 1), with the half-force shift u = (Σ f c + F/2)/ρ (F = `g` plus
/// `field`); solid cells get (ρ₀, 0, 0). The same sums in the same order as the two-lattice
/// moments, so the same bits.
///
/// The body of the two wrappers of [`crate::dispatch::inplace_moments_row`], inlined into each.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn moments_row<S: Slot>(
    a: &impl Slots<S>,
    links: &Links,
    phase: Phase,
    [gx, gy]: [f64; 2],
    field: Option<(&[f64], &[f64])>,
    j: usize,
    r: &mut [f64],
    ua: &mut [f64],
    ub: &mut [f64],
) {
    let (nx, ny) = (links.nx, links.ny);
    let field = field.map(|(fx, fy)| (&fx[j * nx..(j + 1) * nx], &fy[j * nx..(j + 1) * nx]));
    let g = [gx, gy];
    match phase {
        Phase::Local => {
            let s: [&[S]; 9] = std::array::from_fn(|q| a.row(q, j));
            for x in 0..nx {
                let f = std::array::from_fn(|q| s[q][x].load(W[q]));
                write_moments(x, &f, g, field, r, ua, ub);
            }
        }
        Phase::Swapped => {
            if nx >= 3 {
                // Interior cells: f_q from plane q̄, row j − c_y, column x − c_x.
                let s: [&[S]; 9] = std::array::from_fn(|q| {
                    let start = (1 - CX[q] as isize) as usize;
                    &a.row(OPPOSITE[q], wrap(j, CY[q], ny))[start..start + nx - 2]
                });
                for x in 0..nx - 2 {
                    let f = std::array::from_fn(|q| s[q][x].load(W[q]));
                    write_moments(x + 1, &f, g, field, r, ua, ub);
                }
            }
            let ends: &[usize] = if nx == 1 { &[0] } else { &[0, nx - 1] };
            for &i in ends {
                write_moments(i, &pulled(a, links, phase, i, j), g, field, r, ua, ub);
            }
        }
    }
    let (lo, hi) = (links.row_start[j] as usize, links.row_start[j + 1] as usize);
    for &(cell, code) in &links.fixups[lo..hi] {
        let i = cell as usize - j * nx;
        if code & SOLID != 0 {
            (r[i], ua[i], ub[i]) = (links.rho0, 0.0, 0.0);
        } else if phase == Phase::Swapped {
            write_moments(i, &pulled(a, links, phase, i, j), g, field, r, ua, ub);
        }
    }
}

/// ρ and u of cell `x` of a row from its pulled populations `f`, into `r`, `ua`, `ub` (a
/// function, inlined into each instruction-set wrapper; see `row::sweep`).
#[inline(always)]
fn write_moments(
    x: usize,
    f: &[f64; 9],
    [gx, gy]: [f64; 2],
    field: Option<(&[f64], &[f64])>,
    r: &mut [f64],
    ua: &mut [f64],
    ub: &mut [f64],
) {
    let (rho, jx, jy) = sums(f);
    let inv = 1.0 / rho;
    r[x] = rho;
    (ua[x], ub[x]) = match field {
        Some((fx, fy)) => (
            (jx + 0.5 * (gx + fx[x])) * inv,
            (jy + 0.5 * (gy + fy[x])) * inv,
        ),
        None => ((jx + 0.5 * gx) * inv, (jy + 0.5 * gy) * inv),
    };
}

/// Turns the two-lattice kernel's post-collision buffer `b` (`f[q * n + cell]`, solid cells
/// holding their kept values) into the in-place array in `phase` that steps on to the same
/// bits, in place: with three saved rows beside it, not a second array (the memory bound of
/// `check` counts one).
pub(crate) fn into_in_place(b: &mut [f64], links: &Links, phase: Phase) {
    let (nx, ny) = (links.nx, links.ny);
    let n = nx * ny;
    let row_copy = |b: &[f64], j: usize| -> Vec<f64> {
        (0..9)
            .flat_map(|q| b[q * n + j * nx..q * n + (j + 1) * nx].to_vec())
            .collect()
    };
    // The original rows: row 0 (the last row's upper neighbour), the previous and this one.
    let first = row_copy(b, 0);
    let mut prev = row_copy(b, ny - 1);
    for j in 0..ny {
        let cur = row_copy(b, j);
        {
            // B[q][cell] of the original buffer, wherever it is kept now.
            let get = |b: &[f64], q: usize, cell: usize| -> f64 {
                let (r, i) = (cell / nx, cell % nx);
                let saved = if r == j {
                    &cur
                } else if r + 1 == j || (j == 0 && r + 1 == ny) {
                    &prev
                } else if r == 0 {
                    &first
                } else {
                    return b[q * n + cell];
                };
                saved[q * nx + i]
            };
            for i in 0..nx {
                let cell = i + nx * j;
                let code = links.codes[cell];
                if code & SOLID != 0 {
                    continue;
                }
                let out: [f64; 9] = match phase {
                    Phase::Local => links.pulled_with(|q, c| get(b, q, c), i, j, code),
                    // What an even step writes, with b's populations as its post-collision
                    // ones, in direction order of the slots.
                    Phase::Swapped => std::array::from_fn(|o| {
                        let q = OPPOSITE[o];
                        match rule(code, o) {
                            STREAM => cur[q * nx + i],
                            r => links.rule_value(r, o, i, j, |k| cur[k * nx + i]),
                        }
                    }),
                };
                for q in 0..9 {
                    b[q * n + cell] = out[q];
                }
            }
        }
        prev = cur;
    }
}

/// Shifts each population of the array `a` (`n` cells) by its direction's weight, f − w_q:
/// what f32 storage keeps ([`Slot`] for `f32`).
pub(crate) fn shift(a: &mut [f64], n: usize) {
    for (q, plane) in a.chunks_exact_mut(n).enumerate() {
        for v in plane {
            *v -= W[q];
        }
    }
}

/// Updates the in-place array `a` in `phase` for a new solid mask: `old` and `new` are the link
/// rules before and after. Newly solid cells get `rest`; the populations that a changed link
/// now brings are taken from where the old links left them, so the array steps on as the
/// two-lattice kernel does from its post-collision buffer under the same change.
pub(crate) fn apply_mask_change<S: Slot>(
    a: &mut [S],
    old: &Links,
    new: &Links,
    phase: Phase,
    rest: &[f64; 9],
) {
    let (nx, ny) = (new.nx, new.ny);
    let n = nx * ny;
    let solid = |l: &Links, cell: usize| l.codes[cell] & SOLID != 0;
    // The post-collision population q of cell y under the old links, in the Local phase: a
    // solid keeps it; a fluid cell pushed it to y + c_q if that link streamed, else (into a
    // solid, the only kind of link a mask changes) its bounce-back rule kept it in slot q̄.
    let at = |a: &[S], q: usize, cell: usize| a[q * n + cell].load(W[q]);
    let old_post = |a: &[S], q: usize, y: usize| -> f64 {
        if solid(old, y) {
            return at(a, q, y);
        }
        let z = old.wrapped_source(y % nx, y / nx, OPPOSITE[q]);
        if !solid(old, z) && rule(old.codes[z], q) == STREAM {
            at(a, q, z)
        } else {
            at(a, OPPOSITE[q], y)
        }
    };
    let mut writes: Vec<(usize, f64)> = Vec::new();
    for cell in 0..n {
        let (i, j) = (cell % nx, cell / nx);
        let (was, is) = (solid(old, cell), solid(new, cell));
        if is {
            if !was {
                writes.extend((0..9).map(|q| (q * n + cell, rest[q])));
            }
            continue;
        }
        let code = new.codes[cell];
        match phase {
            Phase::Swapped => {
                // A BOUNCE link stores what a streaming one would: only a cell that turns
                // fluid needs its slots, from its kept populations.
                if was {
                    let kept: [f64; 9] = std::array::from_fn(|q| at(a, q, cell));
                    for q in 0..9 {
                        let o = OPPOSITE[q];
                        let v = match rule(code, o) {
                            STREAM => kept[q],
                            r => new.rule_value(r, o, i, j, |k| kept[k]),
                        };
                        writes.push((o * n + cell, v));
                    }
                }
            }
            Phase::Local => {
                if !was && code == old.codes[cell] {
                    continue;
                }
                let own: [f64; 9] = std::array::from_fn(|q| old_post(a, q, cell));
                for q in 0..9 {
                    if !was && rule(code, q) == rule(old.codes[cell], q) {
                        continue;
                    }
                    let v = match rule(code, q) {
                        STREAM => old_post(a, q, new.wrapped_source(i, j, q)),
                        r => new.rule_value(r, q, i, j, |k| own[k]),
                    };
                    writes.push((q * n + cell, v));
                }
            }
        }
    }
    for (k, v) in writes {
        a[k] = S::store(v, W[k / n]);
    }
}
