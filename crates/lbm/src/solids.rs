//! Partially saturated cells (Noble & Torczynski 1998): moving solids that cover cells in part.
//!
//! A coupling (grains of a DEM, say) tells the lattice, per cell, which bodies cover it, by how
//! much (the solid fraction ε ∈ [0, 1]) and how fast the body moves there (u_s, lattice units).
//! The lattice knows nothing of the bodies: a [`SolidEntry`] is a cell, a body tag, a fraction and
//! a velocity. Several bodies may share a cell; their fractions add up to at most 1.
//!
//! ## The collision
//!
//! With the fluid operator Ω^f of the lattice (BGK, TRT or MRT, with its Guo forcing), a covered
//! cell collides as
//!
//! f_q ← f_q + Ω_q^f + Σ_n B_n [f_q^eq(ρ, u_s,n) − f_q^eq(ρ, u)],
//!
//! the *superposition* solid term of Noble & Torczynski written with the operator's own
//! post-collision state: f + (1 − B) Ω^f + Σ_n B_n Ω^{s,n} with
//! Ω^{s,n} = f^eq(ρ, u_s,n) − f + [f^* − f^eq(ρ, u)] and f^* = f + Ω^f the operator's
//! post-collision populations (for BGK, f^* − f^eq = (1 − 1/τ)(f − f^eq)). Under TRT and MRT the
//! non-equilibrium that is kept is that of the operator itself, each moment relaxed at its own
//! rate. ρ and u = (Σ f c + F/2)/ρ are the cell's own, as in the fluid collision.
//!
//! **The Guo term is not weighted by 1 − B**: the force density F of the cell (the uniform force
//! and the force field, e.g. a bubble's immersed boundary) acts on the fluid of a covered cell in
//! full, and reaches the body through the solid term of the following steps. A hydrostatic drive
//! that balances the pressure gradient then leaves a body at rest unloaded, and a force spread
//! into a covered cell is neither lost nor counted twice.
//!
//! Body n receives, in the step, the momentum the solid term took from the fluid of the cell,
//! −B_n Σ_q [f_q^eq(ρ, u_s,n) − f_q^eq(ρ, u)] c_q = B_n ρ (u − u_s,n) (lattice units, per
//! step); [`crate::Lattice::solid_exchange`] lists it per (cell, body) pair. The fluid's
//! momentum changes by F − Σ_n of it, to round-off.
//!
//! ## The weight
//!
//! [`SolidWeighting`] picks B_n(ε_n, τ⁺): the fraction itself (the default), or the
//! Noble–Torczynski weight, which tends to 0 for ε < 1 as τ⁺ → ½ (so that only fully covered
//! cells act at the τ of the paper's scenes). Both use τ⁺, the relaxation time of the viscosity.
//!
//! ## The layout
//!
//! The cells one body covers alone are kept as per-cell arrays and swept a row at a time,
//! vectorised; the cells bodies share, and covered cells under a link rule, as a
//! list of (cell, body) pairs. A caller that covers every step builds the cover in place, in
//! parallel blocks of rows ([`crate::Lattice::build_solid_cover`]), and reads what each body
//! received cell by cell ([`crate::Lattice::solid_cells`]).

use crate::boundary::rules::{Links, SOLID};
use crate::collision::{close_mass, density_velocity};
use crate::dispatch::{self, Level};
use crate::error::LbmError;
use crate::stencil::W;
use serde::{Deserialize, Serialize};

pub(crate) mod dense;

use dense::DenseCover;
pub use dense::{Overlap, SolidRows};

/// How a cell's solid fraction ε becomes the weight B of its solid term.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum SolidWeighting {
    /// B = ε: the weight is the covered area, at every τ.
    #[default]
    Fraction,
    /// B = ε (τ⁺ − ½)/((1 − ε) + (τ⁺ − ½)) (Noble & Torczynski 1998): tends to ε at large τ and
    /// to 0 for ε < 1 as τ⁺ → ½.
    NobleTorczynski,
}

impl SolidWeighting {
    /// The weight B for solid fraction `fraction` (in [0, 1]) at viscous relaxation time
    /// `tau_plus`.
    pub fn weight(self, fraction: f64, tau_plus: f64) -> f64 {
        match self {
            SolidWeighting::Fraction => fraction,
            SolidWeighting::NobleTorczynski => {
                let t = tau_plus - 0.5;
                fraction * t / ((1.0 - fraction) + t)
            }
        }
    }

    /// A short name (`fraction`, `noble-torczynski`).
    pub fn name(self) -> &'static str {
        match self {
            SolidWeighting::Fraction => "fraction",
            SolidWeighting::NobleTorczynski => "noble-torczynski",
        }
    }
}

/// One body's cover of one cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolidEntry {
    /// The cell index `i + nx j`.
    pub cell: usize,
    /// The caller's tag for the body (returned with the exchanged momentum).
    pub body: u32,
    /// The solid fraction ε of this body in this cell, in [0, 1].
    pub fraction: f64,
    /// The body's velocity at the cell centre, lattice units.
    pub velocity: [f64; 2],
}

/// The momentum one body received from one cell in the last step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolidExchange {
    /// The cell index `i + nx j`.
    pub cell: usize,
    /// The body's tag, as in its [`SolidEntry`].
    pub body: u32,
    /// The weight B the collision used.
    pub weight: f64,
    /// The momentum received (lattice units, per step: ρ h²/Δt per unit thickness).
    pub momentum: [f64; 2],
}

/// Refuses a fraction outside [0, 1] or not finite, and a velocity not finite.
#[inline(always)]
fn check_entry(fraction: f64, velocity: [f64; 2]) -> Result<(), LbmError> {
    if !(fraction.is_finite() && (0.0..=1.0).contains(&fraction)) {
        return Err(LbmError::InvalidParameter {
            name: "solid fraction",
            value: fraction,
            hint: "a solid fraction must lie in [0, 1]",
        });
    }
    if !(velocity[0].is_finite() && velocity[1].is_finite()) {
        let v = if velocity[0].is_finite() {
            velocity[1]
        } else {
            velocity[0]
        };
        return Err(LbmError::InvalidParameter {
            name: "solid velocity",
            value: v,
            hint: "a solid body's velocity must be finite",
        });
    }
    Ok(())
}

/// Sum of the fractions of one cell above which [`SolidCover::set`] refuses the cover: 1 plus a
/// few roundings of the caller's own normalisation.
const FRACTION_SUM_LIMIT: f64 = 1.0 + 1e-12;

/// The covered cells of a lattice: the cells one body covers alone as per-cell arrays
/// (`dense`), the others in cell order with their (weight, velocity, body) pairs.
#[derive(Clone, Debug, Default)]
pub(crate) struct SolidCover {
    /// The cells one body covers alone, away from the link rules.
    pub dense: DenseCover,
    /// Sparse covered cells, ascending.
    pub cells: Vec<u32>,
    /// The link code of each covered cell (0: plain streaming).
    pub codes: Vec<u32>,
    /// `pairs[pair_start[k]..pair_start[k + 1]]` belong to `cells[k]`.
    pub pair_start: Vec<u32>,
    /// `cells[row_start[j]..row_start[j + 1]]` lie in row j.
    pub row_start: Vec<u32>,
    /// Per pair: its cell index, body tag, weight B, body velocity.
    pub pair_cell: Vec<u32>,
    /// See `pair_cell`.
    pub body: Vec<u32>,
    pub weight: Vec<f64>,
    pub velocity: Vec<[f64; 2]>,
    /// Per pair: the momentum the body received in the last step.
    pub exchanged: Vec<[f64; 2]>,
}

impl SolidCover {
    /// Replaces the cover by `entries` (sorted here by cell and body), with weights from
    /// `weighting` at `tau_plus`. Refuses a cell out of range, a fraction outside [0, 1] or not
    /// finite, a velocity not finite, a (cell, body) pair twice, and fractions of one cell that
    /// add up to more than 1.
    pub fn set(
        &mut self,
        links: &Links,
        tau_plus: f64,
        weighting: SolidWeighting,
        entries: &mut [SolidEntry],
    ) -> Result<(), LbmError> {
        let (nx, ny) = (links.nx, links.ny);
        let n = nx * ny;
        if !entries.is_sorted_by_key(|e| (e.cell, e.body)) {
            entries.sort_unstable_by_key(|e| (e.cell, e.body));
        }
        let m = entries.len();
        for v in [&mut self.cells, &mut self.pair_cell, &mut self.codes] {
            v.clear();
            v.reserve_exact(m);
        }
        self.pair_start.clear();
        self.pair_start.reserve_exact(m + 1);
        self.row_start.clear();
        self.body.clear();
        self.body.reserve_exact(m);
        self.weight.clear();
        self.weight.reserve_exact(m);
        self.velocity.clear();
        self.velocity.reserve_exact(m);
        let mut sum = 0.0;
        let mut last: Option<(usize, u32)> = None;
        for e in entries.iter() {
            // Sorted, so a cell out of range can only be the last ones.
            if e.cell >= n {
                return Err(LbmError::InvalidParameter {
                    name: "solid cell",
                    value: e.cell as f64,
                    hint: "a solid entry's cell index must be below nx * ny",
                });
            }
            check_entry(e.fraction, e.velocity)?;
            match last {
                Some((cell, body)) if cell == e.cell => {
                    if body == e.body {
                        return Err(dense::duplicate(e.body));
                    }
                }
                _ => {
                    sum = 0.0;
                    self.pair_start.push(self.body.len() as u32);
                    self.cells.push(e.cell as u32);
                    self.codes.push(links.codes[e.cell]);
                }
            }
            last = Some((e.cell, e.body));
            sum += e.fraction;
            if sum > FRACTION_SUM_LIMIT {
                return Err(LbmError::InvalidParameter {
                    name: "solid fraction sum",
                    value: sum,
                    hint: "the fractions of the bodies sharing a cell must add up to at most 1: \
                           scale them down where bodies overlap",
                });
            }
            self.pair_cell.push(e.cell as u32);
            self.body.push(e.body);
            self.weight.push(e.fraction);
            self.velocity.push(e.velocity);
        }
        // The weights from the fractions, in a pass of their own (a division per pair for
        // Noble–Torczynski, none for the fraction itself).
        if weighting != SolidWeighting::Fraction {
            for w in &mut self.weight {
                *w = weighting.weight(*w, tau_plus);
            }
        }
        self.pair_start.push(self.body.len() as u32);
        let mut k = 0;
        for j in 0..=ny {
            while k < self.cells.len() && (self.cells[k] as usize) < j * nx {
                k += 1;
            }
            self.row_start.push(k as u32);
        }
        self.exchanged.clear();
        self.exchanged.reserve_exact(self.body.len());
        self.exchanged.resize(self.body.len(), [0.0; 2]);
        Ok(())
    }

    /// The pair index of the first pair in row `j` (j = ny: the number of pairs).
    pub fn first_pair_of_row(&self, j: usize) -> usize {
        self.pair_start[self.row_start[j] as usize] as usize
    }

    /// Adds the solid terms to the sparse covered cells of row `j`: `d` holds the row's
    /// post-collision populations (the fluid operator's, with the force `force_at(i)` and the
    /// link rules already applied); each covered cell's ρ and u are read back from them
    /// ([`add_solid_terms`]). `exchanged` holds the pairs of the row. Lattice-solid cells are
    /// left alone.
    ///
    /// The body of the two wrappers of [`dispatch::add_row`] (one per instruction-set level),
    /// inlined into each.
    #[inline(always)]
    pub fn add_row_body(
        &self,
        links: &Links,
        j: usize,
        force_at: impl Fn(usize) -> (f64, f64),
        d: &mut [&mut [f64]; 9],
        exchanged: &mut [[f64; 2]],
    ) {
        let nx = links.nx;
        let first = self.first_pair_of_row(j);
        let (lo, hi) = (self.row_start[j] as usize, self.row_start[j + 1] as usize);
        for k in lo..hi {
            let cell = self.cells[k] as usize;
            let i = cell - j * nx;
            let (p0, p1) = (self.pair_start[k] as usize, self.pair_start[k + 1] as usize);
            let out = &mut exchanged[p0 - first..p1 - first];
            if self.codes[k] & SOLID != 0 {
                out.fill([0.0; 2]);
                continue;
            }
            let mut f: [f64; 9] = std::array::from_fn(|q| d[q][i]);
            let (fx, fy) = force_at(i);
            add_solid_terms(
                &mut f,
                fx,
                fy,
                &self.weight[p0..p1],
                &self.velocity[p0..p1],
                out,
            );
            for q in 0..9 {
                d[q][i] = f[q];
            }
        }
    }

    /// The dense cells of row `j` (see [`dense::dense_row_body`]), at `level`: `mx`, `my` are
    /// the row's slots of the received momentum.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn add_dense_row(
        &self,
        level: Level,
        j: usize,
        g: [f64; 2],
        field: Option<(&[f64], &[f64])>,
        d: &mut [&mut [f64]; 9],
        mx: &mut [f64],
        my: &mut [f64],
    ) {
        let nx = d[0].len();
        self.add_dense_cols(level, j, 0..nx, g, field, d, mx, my);
    }

    /// [`SolidCover::add_dense_row`] on the columns `cols` of row `j` alone: `d[q]` holds the
    /// post-collision population q of those columns (`cols.len()` values, wherever the kernel
    /// keeps them), `mx`, `my` the whole row's slots.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn add_dense_cols(
        &self,
        level: Level,
        j: usize,
        cols: std::ops::Range<usize>,
        g: [f64; 2],
        field: Option<(&[f64], &[f64])>,
        d: &mut [&mut [f64]; 9],
        mx: &mut [f64],
        my: &mut [f64],
    ) {
        let [lo, hi] = self.dense.extent[j].map(|v| (v as usize).clamp(cols.start, cols.end));
        if lo >= hi {
            return;
        }
        let nx = mx.len();
        let row = j * nx + cols.start..(j + 1) * nx;
        let dn = &self.dense;
        let field = field.map(|(fx, fy)| (&fx[row.clone()], &fy[row.clone()]));
        dispatch::dense_row(
            level,
            d,
            lo - cols.start,
            hi - cols.start,
            g,
            field,
            [&dn.weight[row.clone()], &dn.vx[row.clone()], &dn.vy[row]],
            &mut mx[cols.start..],
            &mut my[cols.start..],
        );
    }
}

/// One covered cell after its fluid collision: each body's equilibrium shift
/// B_n [f^eq(ρ, u_s,n) − f^eq(ρ, u)], with the momentum each body received in `exchanged`.
///
/// `f` holds the post-collision populations f^* = f + Ω^f. Every operator conserves ρ and,
/// with Guo's forcing, leaves the momentum at ρu + F/2 (the momentum moments relax towards ρu
/// and take (1 − 1/(2τ_j)) F, so that Σ f^* c = ρu − F/2 + F = ρu + F/2 at any rate), so the
/// cell's pre-collision ρ and u = (Σ f c + F/2)/ρ are read back from f^* with the force's sign
/// turned, and the cell needs neither its pulled populations nor a second collision.
#[inline(always)]
pub(crate) fn add_solid_terms(
    f: &mut [f64; 9],
    fx: f64,
    fy: f64,
    weight: &[f64],
    velocity: &[[f64; 2]],
    exchanged: &mut [[f64; 2]],
) {
    let (rho, ux, uy) = density_velocity(f, -fx, -fy);
    let u2 = ux * ux + uy * uy;
    // c_q · u for q = 1..8, written out (the same sums as `dot`).
    let cu = [ux, uy, -ux, -uy, ux + uy, -ux + uy, -ux - uy, ux - uy];
    for ((&b, &[sx, sy]), out) in weight.iter().zip(velocity).zip(exchanged.iter_mut()) {
        let s2 = sx * sx + sy * sy;
        let cs = [sx, sy, -sx, -sy, sx + sy, -sx + sy, -sx - sy, sx - sy];
        let br = b * rho;
        let mut shift = [0.0; 8];
        for q in 0..8 {
            let (a, c) = (cu[q], cs[q]);
            shift[q] = br * W[q + 1] * (3.0 * (c - a) + 4.5 * (c * c - a * a) - 1.5 * (s2 - u2));
            f[q + 1] += shift[q];
        }
        // Σ shift c, in direction order.
        let mx = shift[0] - shift[2] + shift[4] - shift[5] - shift[6] + shift[7];
        let my = shift[1] - shift[3] + shift[4] + shift[5] - shift[6] - shift[7];
        *out = [-mx, -my];
    }
    // The rest population takes the (zero) mass of the shifts, so the cell keeps ρ exactly; a
    // cell whose weights are all 0 keeps its populations to the bit.
    if weight.iter().any(|&b| b != 0.0) {
        close_mass(f, rho);
    }
}

#[cfg(test)]
mod tests;
