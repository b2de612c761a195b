//! Reading the in-place array: a cell's pulled populations, the moments of a row, the array
//! from a post-collision buffer (a two-lattice checkpoint or an initial state), and the array
//! after the solid mask changes.

use super::Phase;
use crate::boundary::rules::{Links, SOLID, STREAM, wrap};
use crate::kernel::sums;
use crate::stencil::{CX, CY, OPPOSITE};

/// The rule code of incoming direction q in a cell's code.
#[inline(always)]
fn rule(code: u32, q: usize) -> u32 {
    (code >> (3 * q)) & 7
}

/// The pre-collision populations of cell (i, j) (a solid cell: its kept populations) from the
/// in-place array `a` in `phase`: bit for bit what the two-lattice kernel pulls.
#[inline]
pub(crate) fn pulled(a: &[f64], links: &Links, phase: Phase, i: usize, j: usize) -> [f64; 9] {
    let n = links.nx * links.ny;
    let cell = i + links.nx * j;
    let code = links.codes[cell];
    if code & SOLID != 0 || phase == Phase::Local {
        return std::array::from_fn(|q| a[q * n + cell]);
    }
    std::array::from_fn(|q| {
        if rule(code, q) == STREAM {
            a[OPPOSITE[q] * n + links.wrapped_source(i, j, q)]
        } else {
            a[q * n + cell]
        }
    })
}

/// ρ, u_x, u_y of row j (each of length nx) from the in-place array, with the half-force shift
/// u = (Σ f c + F/2)/ρ (F = `g` plus `field`); solid cells get (ρ₀, 0, 0). The same sums in the
/// same order as the two-lattice moments, so the same bits.
#[allow(clippy::too_many_arguments)]
pub(crate) fn moments_row(
    a: &[f64],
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
    let n = nx * ny;
    let field = field.map(|(fx, fy)| (&fx[j * nx..(j + 1) * nx], &fy[j * nx..(j + 1) * nx]));
    let write = |x: usize, f: &[f64; 9], r: &mut [f64], ua: &mut [f64], ub: &mut [f64]| {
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
    };
    match phase {
        Phase::Local => {
            let s: [&[f64]; 9] = std::array::from_fn(|q| &a[q * n + j * nx..q * n + (j + 1) * nx]);
            for x in 0..nx {
                write(x, &std::array::from_fn(|q| s[q][x]), r, ua, ub);
            }
        }
        Phase::Swapped => {
            if nx >= 3 {
                // Interior cells: f_q from plane q̄, row j − c_y, column x − c_x.
                let s: [&[f64]; 9] = std::array::from_fn(|q| {
                    let start = OPPOSITE[q] * n + wrap(j, CY[q], ny) * nx + 1;
                    let start = (start as isize - CX[q] as isize) as usize;
                    &a[start..start + nx - 2]
                });
                for x in 0..nx - 2 {
                    write(x + 1, &std::array::from_fn(|q| s[q][x]), r, ua, ub);
                }
            }
            let ends: &[usize] = if nx == 1 { &[0] } else { &[0, nx - 1] };
            for &i in ends {
                write(i, &pulled(a, links, phase, i, j), r, ua, ub);
            }
        }
    }
    let (lo, hi) = (links.row_start[j] as usize, links.row_start[j + 1] as usize);
    for &(cell, code) in &links.fixups[lo..hi] {
        let i = cell as usize - j * nx;
        if code & SOLID != 0 {
            (r[i], ua[i], ub[i]) = (links.rho0, 0.0, 0.0);
        } else if phase == Phase::Swapped {
            write(i, &pulled(a, links, phase, i, j), r, ua, ub);
        }
    }
}

/// The in-place array in `phase` that steps on as the two-lattice kernel would from its
/// post-collision buffer `b` (`f[q * n + cell]`, solid cells holding their kept values).
pub(crate) fn from_post_collision(b: &[f64], links: &Links, phase: Phase) -> Vec<f64> {
    let (nx, ny) = (links.nx, links.ny);
    let n = nx * ny;
    let mut a = vec![0.0; 9 * n];
    for j in 0..ny {
        for i in 0..nx {
            let cell = i + nx * j;
            let code = links.codes[cell];
            if code & SOLID != 0 {
                for q in 0..9 {
                    a[q * n + cell] = b[q * n + cell];
                }
                continue;
            }
            match phase {
                Phase::Local => {
                    let f = links.pulled(b, i, j, code);
                    for q in 0..9 {
                        a[q * n + cell] = f[q];
                    }
                }
                // What an even step writes, with b's populations as its post-collision ones.
                Phase::Swapped => {
                    for q in 0..9 {
                        let o = OPPOSITE[q];
                        a[o * n + cell] = match rule(code, o) {
                            STREAM => b[q * n + cell],
                            r => links.rule_value(r, o, i, j, |k| b[k * n + cell]),
                        };
                    }
                }
            }
        }
    }
    a
}

/// Updates the in-place array `a` in `phase` for a new solid mask: `old` and `new` are the link
/// rules before and after. Newly solid cells get `rest`; the populations that a changed link
/// now brings are taken from where the old links left them, so the array steps on as the
/// two-lattice kernel does from its post-collision buffer under the same change.
pub(crate) fn apply_mask_change(
    a: &mut [f64],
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
    let old_post = |a: &[f64], q: usize, y: usize| -> f64 {
        if solid(old, y) {
            return a[q * n + y];
        }
        let z = old.wrapped_source(y % nx, y / nx, OPPOSITE[q]);
        if !solid(old, z) && rule(old.codes[z], q) == STREAM {
            a[q * n + z]
        } else {
            a[OPPOSITE[q] * n + y]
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
                    let kept: [f64; 9] = std::array::from_fn(|q| a[q * n + cell]);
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
        a[k] = v;
    }
}
