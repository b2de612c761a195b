//! The lattice: configuration, populations, force field, geometry, and the step.

use crate::boundary::rules::{Links, SOLID};
use crate::boundary::{Edge, EdgeKind, Edges};
use crate::collision::{Bgk, Collision, Mrt, Relaxation, Trt};
use crate::error::{LbmError, Quantity, finite};
use crate::kernel::{self, StepInput};
use crate::stencil::{CX, CY, W, equilibrium_d2q9};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

#[path = "state.rs"]
mod state;
pub use state::LatticeState;

fn one() -> f64 {
    1.0
}

/// Configuration of a [`Lattice`]. Checked by [`Lattice::new`], so that stepping cannot fail on
/// bad parameters. All values in lattice units (h = 1, Δt = 1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LatticeConfig {
    /// Cells in x (≥ 1). No default.
    pub nx: usize,
    /// Cells in y (≥ 1). No default.
    pub ny: usize,
    /// Viscous relaxation time τ (τ⁺ for TRT; > ½): ν_lattice = (τ − ½)/3. No default.
    pub tau: f64,
    /// Collision operator. Default: TRT, Λ = 3/16, τ⁻ ≤ 10.
    #[serde(default)]
    pub collision: Collision,
    /// The four edges. Default: all periodic.
    #[serde(default)]
    pub edges: Edges,
    /// Uniform body-force density (F_x, F_y), lattice units (ρ h/Δt²). Default (0, 0).
    #[serde(default)]
    pub force: [f64; 2],
    /// Reference density ρ₀: initial density, the density of moving-wall and velocity rules, and
    /// the density reported in solid cells. Default 1.
    #[serde(default = "one")]
    pub rho0: f64,
}

impl LatticeConfig {
    /// A periodic TRT lattice of nx × ny cells with relaxation time `tau` and no force.
    pub fn new(nx: usize, ny: usize, tau: f64) -> Self {
        Self {
            nx,
            ny,
            tau,
            collision: Collision::default(),
            edges: Edges::periodic(),
            force: [0.0, 0.0],
            rho0: 1.0,
        }
    }

    /// The same with this collision operator.
    pub fn with_collision(mut self, collision: Collision) -> Self {
        self.collision = collision;
        self
    }

    /// The same with these edges.
    pub fn with_edges(mut self, edges: Edges) -> Self {
        self.edges = edges;
        self
    }

    /// The same with this uniform force density.
    pub fn with_force(mut self, force: [f64; 2]) -> Self {
        self.force = force;
        self
    }
}

/// How [`Lattice::initialise`] sets the non-equilibrium part of the populations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum NonEquilibrium {
    /// f = f^eq(ρ, u) only.
    #[default]
    None,
    /// f = f^eq + f^(1) with the Chapman–Enskog first-order part from the velocity gradient,
    /// f_q^(1) = −3 τ w_q ρ (c_qα c_qβ − δ_αβ/3) ∂_α u_β (central differences; one-sided at
    /// non-periodic edges).
    FromVelocityGradient,
}

/// The collision operator, resolved to its monomorphised kernel type.
#[derive(Clone, Copy, Debug)]
enum Operator {
    Bgk(Bgk),
    Trt(Trt),
    Mrt(Mrt),
}

/// A D2Q9 lattice: populations (two buffers), geometry, force field and step counter.
///
/// Cell (i, j) has index `i + nx * j` and its centre at ((i + ½), (j + ½)) in lattice units;
/// the box's edges lie at x = 0, nx and y = 0, ny.
#[derive(Clone, Debug)]
pub struct Lattice {
    config: LatticeConfig,
    relaxation: Relaxation,
    op: Operator,
    /// Post-collision populations of the last step, `f[q * n + cell]`.
    f: Vec<f64>,
    /// The other buffer.
    f_next: Vec<f64>,
    force_x: Vec<f64>,
    force_y: Vec<f64>,
    force_field_active: bool,
    solid: Vec<bool>,
    links: Links,
    step: u64,
}

impl Lattice {
    /// Checks `config` and builds a lattice at rest with density ρ₀.
    pub fn new(config: LatticeConfig) -> Result<Self, LbmError> {
        let (nx, ny) = (config.nx, config.ny);
        if nx == 0 || ny == 0 {
            return Err(LbmError::EmptyGrid { nx, ny });
        }
        if nx.checked_mul(ny).is_none_or(|n| n > (1 << 31)) {
            return Err(LbmError::GridTooLarge { nx, ny });
        }
        let relaxation = config.collision.relaxation(config.tau)?;
        config.edges.validate()?;
        finite("force x", config.force[0])?;
        finite("force y", config.force[1])?;
        if !(config.rho0.is_finite() && config.rho0 > 0.0) {
            return Err(LbmError::InvalidParameter {
                name: "rho0",
                value: config.rho0,
                hint: "the reference density must be finite and > 0 (1 is usual)",
            });
        }
        let op = match config.collision {
            Collision::Bgk => Operator::Bgk(Bgk::new(relaxation.tau_plus)),
            Collision::Trt { .. } => {
                Operator::Trt(Trt::new(relaxation.tau_plus, relaxation.tau_minus))
            }
            Collision::Mrt { .. } => Operator::Mrt(Mrt::new(
                relaxation.tau_plus,
                relaxation.tau_minus,
                relaxation.s_bulk,
                relaxation.s_epsilon,
            )),
        };
        let n = nx * ny;
        let solid = vec![false; n];
        let links = Links::new(nx, ny, config.edges, &solid, config.rho0);
        let mut lattice = Self {
            relaxation,
            op,
            f: vec![0.0; 9 * n],
            f_next: vec![0.0; 9 * n],
            force_x: vec![0.0; n],
            force_y: vec![0.0; n],
            force_field_active: false,
            solid,
            links,
            step: 0,
            config,
        };
        lattice.initialise_uniform(lattice.config.rho0, [0.0, 0.0]);
        Ok(lattice)
    }

    /// Cells in x.
    pub fn nx(&self) -> usize {
        self.config.nx
    }

    /// Cells in y.
    pub fn ny(&self) -> usize {
        self.config.ny
    }

    /// Number of cells, nx · ny.
    pub fn len(&self) -> usize {
        self.config.nx * self.config.ny
    }

    /// Always false: a lattice has at least one cell.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Index of cell (i, j): `i + nx * j`.
    pub fn cell(&self, i: usize, j: usize) -> usize {
        i + self.config.nx * j
    }

    /// Centre of cell (i, j) in lattice units: (i + ½, j + ½).
    pub fn cell_centre(&self, i: usize, j: usize) -> [f64; 2] {
        [i as f64 + 0.5, j as f64 + 0.5]
    }

    /// The configuration the lattice was built from.
    pub fn config(&self) -> &LatticeConfig {
        &self.config
    }

    /// The resolved relaxation times (τ⁺, capped τ⁻, MRT rates).
    pub fn relaxation(&self) -> Relaxation {
        self.relaxation
    }

    /// The effective TRT magic parameter Λ = (τ⁺ − ½)(τ⁻ − ½) after the τ⁻ cap.
    pub fn effective_magic(&self) -> f64 {
        self.relaxation.effective_magic()
    }

    /// Kinematic viscosity, lattice units: (τ − ½)/3.
    pub fn nu_lattice(&self) -> f64 {
        self.relaxation.nu_lattice()
    }

    /// The four edges.
    pub fn edges(&self) -> &Edges {
        &self.config.edges
    }

    /// The kind of one edge.
    pub fn edge(&self, edge: Edge) -> &EdgeKind {
        self.config.edges.get(edge)
    }

    /// Solid-cell mask, one flag per cell (index `i + nx * j`). Solid cells are not updated;
    /// fluid cells bounce back from them half-way.
    pub fn solid_mask(&self) -> &[bool] {
        &self.solid
    }

    /// Replaces the solid-cell mask. Fluid cells keep their populations (the stored values
    /// their new bounce-back links read are already theirs); newly solid cells get f^eq(ρ₀, 0),
    /// from which they start if they turn fluid again (a moving obstacle needs more care than
    /// this: no momentum is exchanged for the covered or uncovered fluid). The step counter is
    /// kept.
    pub fn set_solid_mask(&mut self, mask: &[bool]) -> Result<(), LbmError> {
        let n = self.len();
        if mask.len() != n {
            return Err(LbmError::FieldLength {
                name: "solid mask",
                got: mask.len(),
                expected: n,
            });
        }
        let rest = equilibrium_d2q9(self.config.rho0, 0.0, 0.0);
        for (cell, (&now, was)) in mask.iter().zip(self.solid.iter_mut()).enumerate() {
            if now && !*was {
                for q in 0..9 {
                    self.f[q * n + cell] = rest[q];
                }
            }
            *was = now;
        }
        self.links = Links::new(
            self.nx(),
            self.ny(),
            self.config.edges,
            &self.solid,
            self.config.rho0,
        );
        Ok(())
    }

    /// Uniform body-force density (lattice units).
    pub fn uniform_force(&self) -> [f64; 2] {
        self.config.force
    }

    /// Sets the uniform body-force density (lattice units).
    pub fn set_uniform_force(&mut self, force: [f64; 2]) -> Result<(), LbmError> {
        finite("force x", force[0])?;
        finite("force y", force[1])?;
        self.config.force = force;
        Ok(())
    }

    /// Mutable per-cell force density `(fx, fy)` (SoA, index `i + nx * j`, lattice units),
    /// added to the uniform force in the next step's collision (and in [`Lattice::macroscopic`]).
    /// Calling this activates the field; [`Lattice::disable_force_field`] switches it off again.
    pub fn force_field_mut(&mut self) -> (&mut [f64], &mut [f64]) {
        self.force_field_active = true;
        (&mut self.force_x, &mut self.force_y)
    }

    /// The per-cell force density `(fx, fy)` (zero unless set).
    pub fn force_field(&self) -> (&[f64], &[f64]) {
        (&self.force_x, &self.force_y)
    }

    /// Zeroes the force field and returns to the kernel without it.
    pub fn disable_force_field(&mut self) {
        self.force_x.fill(0.0);
        self.force_y.fill(0.0);
        self.force_field_active = false;
    }

    /// Whether the per-cell force field is active.
    pub fn force_field_active(&self) -> bool {
        self.force_field_active
    }

    /// Number of steps taken since construction.
    pub fn step_count(&self) -> u64 {
        self.step
    }

    /// The force density acting on a cell: uniform + field.
    #[inline]
    fn force_at(&self, cell: usize) -> (f64, f64) {
        let [gx, gy] = self.config.force;
        if self.force_field_active {
            (gx + self.force_x[cell], gy + self.force_y[cell])
        } else {
            (gx, gy)
        }
    }

    /// The pre-collision populations of cell (i, j) (after streaming; what the next collision
    /// sees). For a solid cell: its kept populations.
    pub fn populations(&self, i: usize, j: usize) -> [f64; 9] {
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
        let rows = rho
            .par_chunks_mut(nx)
            .zip(ux.par_chunks_mut(nx))
            .zip(uy.par_chunks_mut(nx))
            .enumerate();
        rows.for_each(|(j, ((r, a), b))| kernel::macroscopic_row(&input, j, r, a, b));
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

    /// Starts from the equilibrium of uniform ρ and u.
    pub fn initialise_uniform(&mut self, rho: f64, u: [f64; 2]) {
        let n = self.len();
        let r = vec![rho; n];
        let a = vec![u[0]; n];
        let b = vec![u[1]; n];
        self.initialise_unchecked(&r, &a, &b, NonEquilibrium::None);
    }

    /// Starts from given fields ρ, u (one value per cell): f = f^eq(ρ, u) − (3/2) w c·F
    /// (so that the half-force-shifted velocity is exactly u), plus the non-equilibrium part if
    /// asked. Resets the step counter. Exact everywhere except in the cells on a pressure edge,
    /// whose anti-bounce-back rule takes the wall velocity from the stored populations (there
    /// the start is correct to O(u²)).
    pub fn initialise(
        &mut self,
        rho: &[f64],
        ux: &[f64],
        uy: &[f64],
        neq: NonEquilibrium,
    ) -> Result<(), LbmError> {
        let n = self.len();
        for (name, v) in [("rho", rho), ("ux", ux), ("uy", uy)] {
            if v.len() != n {
                return Err(LbmError::FieldLength {
                    name,
                    got: v.len(),
                    expected: n,
                });
            }
            if let Some(c) = v
                .iter()
                .position(|x| !x.is_finite() || (name == "rho" && *x <= 0.0))
            {
                return Err(LbmError::BadFieldValue {
                    name,
                    i: c % self.nx(),
                    j: c / self.nx(),
                    value: v[c],
                });
            }
        }
        self.initialise_unchecked(rho, ux, uy, neq);
        Ok(())
    }

    fn initialise_unchecked(&mut self, rho: &[f64], ux: &[f64], uy: &[f64], neq: NonEquilibrium) {
        let (nx, ny) = (self.nx(), self.ny());
        let n = nx * ny;
        let tau = self.relaxation.tau_plus;
        let rho0 = self.config.rho0;
        let mut f = std::mem::take(&mut self.f);
        for j in 0..ny {
            for i in 0..nx {
                let cell = i + nx * j;
                let code = self.links.codes[cell];
                if code & SOLID != 0 {
                    let e = equilibrium_d2q9(rho0, 0.0, 0.0);
                    for q in 0..9 {
                        f[q * n + cell] = e[q];
                    }
                    continue;
                }
                let (r, a, b) = (rho[cell], ux[cell], uy[cell]);
                let (fx, fy) = self.force_at(cell);
                let mut p = equilibrium_d2q9(r, a, b);
                for q in 0..9 {
                    p[q] -= 1.5 * W[q] * (f64::from(CX[q]) * fx + f64::from(CY[q]) * fy);
                }
                if neq == NonEquilibrium::FromVelocityGradient {
                    let g = self.gradient(ux, uy, i, j);
                    for q in 0..9 {
                        let (cx, cy) = (f64::from(CX[q]), f64::from(CY[q]));
                        let qxx = cx * cx - 1.0 / 3.0;
                        let qyy = cy * cy - 1.0 / 3.0;
                        let qxy = cx * cy;
                        let contraction = qxx * g[0][0] + qyy * g[1][1] + qxy * (g[0][1] + g[1][0]);
                        p[q] -= 3.0 * tau * W[q] * r * contraction;
                    }
                }
                self.links.unpull(&mut f, i, j, code, &p, [a, b]);
            }
        }
        self.f = f;
        self.f_next.copy_from_slice(&self.f);
        self.step = 0;
    }

    /// ∂_α u_β at cell (i, j) as `g[α][β]` (central differences, one-sided at closed edges).
    fn gradient(&self, ux: &[f64], uy: &[f64], i: usize, j: usize) -> [[f64; 2]; 2] {
        let (nx, ny) = (self.nx(), self.ny());
        let px = self.config.edges.left.is_periodic();
        let py = self.config.edges.bottom.is_periodic();
        let diff = |v: &[f64], along_x: bool| -> f64 {
            let (k, len, periodic) = if along_x { (i, nx, px) } else { (j, ny, py) };
            if len == 1 {
                return 0.0;
            }
            let at = |k: usize| {
                if along_x {
                    v[k + nx * j]
                } else {
                    v[i + nx * k]
                }
            };
            let (lo, hi) = if periodic {
                ((k + len - 1) % len, (k + 1) % len)
            } else {
                (k.saturating_sub(1), (k + 1).min(len - 1))
            };
            let span = if periodic { 2.0 } else { (hi - lo) as f64 };
            (at(hi) - at(lo)) / span
        };
        [
            [diff(ux, true), diff(uy, true)],
            [diff(ux, false), diff(uy, false)],
        ]
    }

    /// The exact discrete hydrostatic state of the gravity-in-fluid mode (docs/model.md §1):
    /// uniform force F = ρ₀ g, ρ(x) = ρ₀ + 3 ρ₀ g·(x − x̄) with x̄ the centroid of the fluid cells
    /// (so the total mass is ρ₀ per fluid cell), at rest. With BGK, TRT or MRT, Guo forcing and
    /// half-way bounce-back walls this state is stationary to round-off.
    ///
    /// Allowed only where the density contrast 3 |g| H ≤ 0.01 (H the box extent along g);
    /// otherwise [`LbmError::GravityTooStrong`].
    pub fn initialise_hydrostatic(&mut self, g: [f64; 2]) -> Result<(), LbmError> {
        finite("gravity x", g[0])?;
        finite("gravity y", g[1])?;
        let (nx, ny) = (self.nx() as f64, self.ny() as f64);
        let contrast = 3.0 * (g[0].abs() * nx + g[1].abs() * ny);
        if contrast > 0.01 {
            return Err(LbmError::GravityTooStrong { contrast });
        }
        let rho0 = self.config.rho0;
        self.config.force = [rho0 * g[0], rho0 * g[1]];
        let n = self.len();
        let nx = self.nx();
        let (mut sx, mut sy, mut count) = (0.0, 0.0, 0usize);
        for cell in 0..n {
            if !self.solid[cell] {
                sx += (cell % nx) as f64 + 0.5;
                sy += (cell / nx) as f64 + 0.5;
                count += 1;
            }
        }
        let (cx, cy) = (sx / count.max(1) as f64, sy / count.max(1) as f64);
        let rho: Vec<f64> = (0..n)
            .map(|cell| {
                let x = (cell % nx) as f64 + 0.5 - cx;
                let y = (cell / nx) as f64 + 0.5 - cy;
                rho0 + 3.0 * rho0 * (g[0] * x + g[1] * y)
            })
            .collect();
        let zero = vec![0.0; n];
        self.initialise_unchecked(&rho, &zero, &zero, NonEquilibrium::None);
        Ok(())
    }

    /// What the kernels read: populations, link rules, forces.
    fn step_input(&self) -> StepInput<'_> {
        StepInput {
            src: &self.f,
            links: &self.links,
            g: self.config.force,
            field: self
                .force_field_active
                .then_some((&self.force_x[..], &self.force_y[..])),
        }
    }

    /// One fused collide-and-stream step, with F = uniform force + force field.
    pub fn step(&mut self) {
        self.collide_and_stream(None);
    }

    /// The fused step into the other buffer, then the swap; with `moments`, the kernel's
    /// moments of the new populations (see [`Lattice::step_with_moments`]). Returns the rows
    /// the kernel left for the caller (the seams of its row blocks; none without `moments`).
    fn collide_and_stream(&mut self, moments: Option<kernel::MomentsOut<'_>>) -> Vec<usize> {
        let input = StepInput {
            src: &self.f,
            links: &self.links,
            g: self.config.force,
            field: self
                .force_field_active
                .then_some((&self.force_x[..], &self.force_y[..])),
        };
        let left = match self.op {
            Operator::Bgk(op) => kernel::step(op, input, &mut self.f_next, moments),
            Operator::Trt(op) => kernel::step(op, input, &mut self.f_next, moments),
            Operator::Mrt(op) => kernel::step(op, input, &mut self.f_next, moments),
        };
        std::mem::swap(&mut self.f, &mut self.f_next);
        self.step += 1;
        left
    }

    /// [`Lattice::step`], then ρ, u_x, u_y of the new populations in `rho`, `ux`, `uy` (every
    /// cell), bit for bit what [`Lattice::macroscopic`] would give right after the step **with
    /// the force field zero** (u = (Σ f c + G/2)/ρ with the uniform force G alone, computed as
    /// G + 0). For a coupling that zeroes its share of the force field before reading the
    /// moments: it then needs no separate moments pass.
    ///
    /// The moments are taken inside the step, one row behind it while the rows just written
    /// are in cache (a separate pass reads all nine populations again from memory); the first
    /// and last row of each block of the step's rows are filled afterwards from the new buffer.
    /// Every value depends only on the populations, so the result does not depend on the number
    /// of threads.
    ///
    /// # Panics
    /// If a slice does not have [`Lattice::len`] elements.
    pub fn step_with_moments(&mut self, rho: &mut [f64], ux: &mut [f64], uy: &mut [f64]) {
        let n = self.len();
        assert!(
            rho.len() == n && ux.len() == n && uy.len() == n,
            "step_with_moments: each output needs nx * ny = {n} values"
        );
        let [gx, gy] = self.config.force;
        // G + 0, as `macroscopic` forms G + f with f = 0.
        let g = [gx + 0.0, gy + 0.0];
        let left = self.collide_and_stream(Some(kernel::MomentsOut {
            rho: &mut *rho,
            ux: &mut *ux,
            uy: &mut *uy,
            g,
        }));
        // The rows at the blocks' seams, from the new buffer.
        let (nx, ny) = (self.nx(), self.ny());
        let mut wanted = vec![false; ny];
        for j in left {
            wanted[j] = true;
        }
        let input = StepInput {
            src: &self.f,
            links: &self.links,
            g,
            field: None,
        };
        moments_of_rows(&input, nx, &wanted, rho, ux, uy);
    }

    /// The divergence guard: scans every fluid cell and returns [`LbmError::Unstable`] for the
    /// first one (in index order) whose density or velocity is not finite, whose density is not
    /// positive, or whose Mach number |u|/c_s exceeds `mach_limit`.
    pub fn check_stability(&self, mach_limit: f64) -> Result<(), LbmError> {
        let nx = self.nx();
        let cs = (1.0f64 / 3.0).sqrt();
        let (rho, ux, uy) = self.fields();
        let bad: Option<(usize, Quantity)> = (0..self.ny())
            .into_par_iter()
            .map(|j| {
                for cell in j * nx..(j + 1) * nx {
                    if self.solid[cell] {
                        continue;
                    }
                    let (r, a, b) = (rho[cell], ux[cell], uy[cell]);
                    if !(r.is_finite() && a.is_finite() && b.is_finite()) {
                        return Some((cell, Quantity::NotFinite));
                    }
                    if r <= 0.0 {
                        return Some((cell, Quantity::NonPositiveDensity { rho: r }));
                    }
                    let mach = (a * a + b * b).sqrt() / cs;
                    if mach > mach_limit {
                        return Some((
                            cell,
                            Quantity::Mach {
                                mach,
                                limit: mach_limit,
                            },
                        ));
                    }
                }
                None
            })
            .find_first(|r| r.is_some())
            .flatten();
        match bad {
            None => Ok(()),
            Some((cell, quantity)) => Err(LbmError::Unstable {
                step: self.step,
                i: cell % nx,
                j: cell / nx,
                quantity,
            }),
        }
    }

    /// Takes `steps` steps, running the divergence guard every `guard.every` steps and after the
    /// last one. Stops with [`LbmError::Unstable`] at the first failed check.
    pub fn advance(&mut self, steps: u64, guard: Guard) -> Result<(), LbmError> {
        let every = guard.every.max(1);
        for s in 1..=steps {
            self.step();
            if s % every == 0 || s == steps {
                self.check_stability(guard.mach_limit)?;
            }
        }
        Ok(())
    }
}

/// How often and how strictly [`Lattice::advance`] checks for divergence.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Guard {
    /// Steps between checks (≥ 1; the check costs about one macroscopic pass). Default 100.
    pub every: u64,
    /// Largest Mach number |u|/c_s accepted. Default 0.5 (the method is accurate only well
    /// below that; above it the state is taken as diverging).
    pub mach_limit: f64,
}

impl Default for Guard {
    fn default() -> Self {
        Self {
            every: 100,
            mach_limit: 0.5,
        }
    }
}

/// ρ, u_x, u_y of the rows (of `nx` cells) marked in `wanted`, in parallel over rows.
fn moments_of_rows(
    input: &StepInput<'_>,
    nx: usize,
    wanted: &[bool],
    rho: &mut [f64],
    ux: &mut [f64],
    uy: &mut [f64],
) {
    rho.par_chunks_mut(nx)
        .zip(ux.par_chunks_mut(nx))
        .zip(uy.par_chunks_mut(nx))
        .enumerate()
        .filter(|(j, _)| wanted[*j])
        .for_each(|(j, ((r, a), b))| kernel::macroscopic_row(input, j, r, a, b));
}
