//! Macroscopic reads: the populations of a cell, ρ and u on every row or on chosen rows, and
//! the totals of mass and momentum.

use super::Lattice;
use crate::boundary::rules::SOLID;
use crate::dispatch::Level;
use crate::inplace;
use crate::kernel::{self, StepInput};
use rayon::prelude::*;

impl Lattice {
    /// The pre-collision populations of cell (i, j) (after streaming; what the next collision
    /// sees). For a solid cell: its kept populations.
    pub fn populations(&self, i: usize, j: usize) -> [f64; 9] {
        if self.in_place() {
            let (links, phase) = (&self.links, self.phase());
            return if self.narrow() {
                inplace::pulled(&kernel::whole(&self.f32, links), links, phase, i, j)
            } else {
                inplace::pulled(&kernel::whole(&self.f, links), links, phase, i, j)
            };
        }
        let cell = self.cell(i, j);
        let code = self.links.codes[cell];
        if code & SOLID != 0 {
            let n = self.len();
            return std::array::from_fn(|q| self.f[q * n + cell]);
        }
        self.links.pulled(&self.f, i, j, code)
    }

    /// Fills `rho`, `ux`, `uy` (one value per cell) from the populations with the half-force
    /// shift: ρ = Σ f, u = (Σ f c + F/2)/ρ, F = uniform force + force field. Solid cells get
    /// ρ₀ and u = 0.
    ///
    /// # Panics
    /// If a slice does not have [`Lattice::len`] elements.
    pub fn macroscopic(&self, rho: &mut [f64], ux: &mut [f64], uy: &mut [f64]) {
        let n = self.len();
        assert!(
            rho.len() == n && ux.len() == n && uy.len() == n,
            "macroscopic: each output needs nx * ny = {n} values"
        );
        let nx = self.nx();
        let input = self.step_input();
        let level = Level::current();
        let rows = rho
            .par_chunks_mut(nx)
            .zip(ux.par_chunks_mut(nx))
            .zip(uy.par_chunks_mut(nx))
            .enumerate();
        rows.for_each(|(j, ((r, a), b))| kernel::macroscopic_row(level, &input, j, r, a, b));
    }

    /// ρ, u_x, u_y exactly as [`Lattice::macroscopic`] computes them (bit for bit), but only on
    /// the rows j in `rows` (half-open ranges of row indices, in any order, overlapping or not);
    /// the other rows of the outputs are left untouched. The cost scales with the rows asked
    /// for: a coupling that needs the moments only where the immersed boundary reads them (the
    /// rows of the markers' stencils and of the bodies' interiors) pays for those rows only.
    /// Parallel over the rows, each row written by one task.
    ///
    /// # Panics
    /// If a slice does not have [`Lattice::len`] elements or a range ends beyond
    /// [`Lattice::ny`].
    pub fn macroscopic_rows(
        &self,
        rows: &[std::ops::Range<usize>],
        rho: &mut [f64],
        ux: &mut [f64],
        uy: &mut [f64],
    ) {
        let n = self.len();
        assert!(
            rho.len() == n && ux.len() == n && uy.len() == n,
            "macroscopic_rows: each output needs nx * ny = {n} values"
        );
        let (nx, ny) = (self.nx(), self.ny());
        let mut wanted = vec![false; ny];
        for r in rows {
            assert!(
                r.end <= ny,
                "macroscopic_rows: row range {r:?} reaches beyond ny = {ny}"
            );
            if r.start < r.end {
                wanted[r.clone()].fill(true);
            }
        }
        moments_of_rows(&self.step_input(), nx, &wanted, rho, ux, uy);
    }

    /// ρ, u_x, u_y as new vectors (see [`Lattice::macroscopic`]).
    pub fn fields(&self) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let n = self.len();
        let (mut r, mut a, mut b) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        self.macroscopic(&mut r, &mut a, &mut b);
        (r, a, b)
    }

    /// Per-row sums over fluid cells of (Σ f, Σ f c_x + F_x/2, Σ f c_y + F_y/2), summed in row
    /// order, so the result does not depend on the thread count.
    fn totals(&self) -> [f64; 3] {
        let nx = self.nx();
        let (rho, ux, uy) = self.fields();
        let rows: Vec<[f64; 3]> = (0..self.ny())
            .into_par_iter()
            .map(|j| {
                let mut t = [0.0; 3];
                for cell in j * nx..(j + 1) * nx {
                    if self.solid[cell] {
                        continue;
                    }
                    t[0] += rho[cell];
                    t[1] += rho[cell] * ux[cell];
                    t[2] += rho[cell] * uy[cell];
                }
                t
            })
            .collect();
        rows.iter()
            .fold([0.0; 3], |a, t| [a[0] + t[0], a[1] + t[1], a[2] + t[2]])
    }

    /// Total mass Σ ρ over fluid cells (lattice units).
    pub fn total_mass(&self) -> f64 {
        self.totals()[0]
    }

    /// Total momentum Σ ρu over fluid cells, with the half-force shift (lattice units).
    pub fn total_momentum(&self) -> [f64; 2] {
        let t = self.totals();
        [t[1], t[2]]
    }

    /// What the kernels read: populations, link rules, forces.
    pub(super) fn step_input(&self) -> StepInput<'_> {
        StepInput {
            src: &self.f,
            links: &self.links,
            g: self.config.force,
            field: self
                .force_field_active
                .then_some((&self.force_x[..], &self.force_y[..])),
            solids: None,
            in_place: self.in_place().then(|| self.phase()),
            src32: &self.f32,
        }
    }
}

/// ρ, u_x, u_y of the rows (of `nx` cells) marked in `wanted`, in parallel over rows.
pub(super) fn moments_of_rows(
    input: &StepInput<'_>,
    nx: usize,
    wanted: &[bool],
    rho: &mut [f64],
    ux: &mut [f64],
    uy: &mut [f64],
) {
    let level = Level::current();
    rho.par_chunks_mut(nx)
        .zip(ux.par_chunks_mut(nx))
        .zip(uy.par_chunks_mut(nx))
        .enumerate()
        .filter(|(j, _)| wanted[*j])
        .for_each(|(j, ((r, a), b))| kernel::macroscopic_row(level, input, j, r, a, b));
}
