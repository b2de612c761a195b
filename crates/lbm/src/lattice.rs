//! The lattice: configuration, populations, force field, geometry, and the step.

use crate::boundary::rules::Links;
use crate::boundary::{Edge, EdgeKind, Edges};
use crate::collision::{Bgk, Collision, Mrt, Relaxation, Trt};
use crate::error::{LbmError, finite};
use crate::inplace::{self, Phase};
use crate::solids::SolidCover;
use crate::stencil::equilibrium_d2q9;
use serde::{Deserialize, Serialize};

#[path = "state.rs"]
mod state;
pub use state::{LatticeState, PopulationLayout};

mod guard;
mod init;
mod moments;
mod solids;
mod step;
pub use guard::Guard;
pub use solids::{SoleSpan, SolidCells};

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
    /// How each step streams the populations. Default: [`Streaming::InPlace`].
    #[serde(default)]
    pub streaming: Streaming,
    /// How the populations are stored. Default: [`Storage::F64`].
    #[serde(default)]
    pub storage: Storage,
}

/// How the populations are stored between steps, and so in which precision the step collides.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Storage {
    /// f64.
    #[default]
    F64,
    /// f32, each population shifted by its lattice weight (f − w_q is stored), so that the
    /// deviation from rest keeps f32's relative precision: half the memory and traffic of
    /// f64. BGK and TRT collide the bulk of the lattice in f32 on those deviations (twice the
    /// cells a vector); MRT, and the cells next to walls, open edges and covered cells, collide
    /// in f64. With [`Streaming::InPlace`] only. The error it costs is measured in the
    /// validation guide (`lbm/storage-f32`).
    F32,
}

/// How a step streams the populations: between two arrays, or in place in one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Streaming {
    /// Two arrays: each step pulls from one and writes the other. The yardstick kernel and the
    /// test oracle.
    TwoLattice,
    /// One array, streamed in place by the AA pattern (Bailey et al. 2009): each cell update
    /// reads and writes nine values, against nine reads, nine writes and nine write-allocate
    /// reads, and the populations take half the memory. The same populations to the bit as
    /// [`Streaming::TwoLattice`], with every operator, force, boundary and solid cover.
    #[default]
    InPlace,
}

impl LatticeConfig {
    /// A periodic TRT lattice of nx × ny cells with relaxation time `tau` and no force,
    /// streamed in place.
    pub fn new(nx: usize, ny: usize, tau: f64) -> Self {
        Self {
            nx,
            ny,
            tau,
            collision: Collision::default(),
            edges: Edges::periodic(),
            force: [0.0, 0.0],
            rho0: 1.0,
            streaming: Streaming::InPlace,
            storage: Storage::F64,
        }
    }

    /// The same with this storage of the populations.
    pub fn with_storage(mut self, storage: Storage) -> Self {
        self.storage = storage;
        self
    }

    /// The same with this way of streaming.
    pub fn with_streaming(mut self, streaming: Streaming) -> Self {
        self.streaming = streaming;
        self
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
    /// Post-collision populations of the last step, `f[q * n + cell]`; in place, the one
    /// array in the phase of the step count ([`crate::inplace`]).
    f: Vec<f64>,
    /// The other buffer (empty in place).
    f_next: Vec<f64>,
    /// The in-place array with f32 storage ([`Storage::F32`]; `f` is then empty).
    f32: Vec<f32>,
    force_x: Vec<f64>,
    force_y: Vec<f64>,
    force_field_active: bool,
    solid: Vec<bool>,
    links: Links,
    /// Partially covered cells ([`crate::solids`]), once a cover was set.
    solids: Option<SolidCover>,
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
        if config.storage == Storage::F32 && config.streaming == Streaming::TwoLattice {
            return Err(LbmError::Unsupported {
                what: "f32 storage",
                with: "with two-lattice streaming",
                hint: "use streaming = in-place, or f64 storage",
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
            f_next: match config.streaming {
                Streaming::TwoLattice => vec![0.0; 9 * n],
                Streaming::InPlace => Vec::new(),
            },
            f32: Vec::new(),
            force_x: vec![0.0; n],
            force_y: vec![0.0; n],
            force_field_active: false,
            solid,
            links,
            solids: None,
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
        let old_links = self.in_place().then(|| self.links.clone());
        for (cell, (&now, was)) in mask.iter().zip(self.solid.iter_mut()).enumerate() {
            if now && !*was && old_links.is_none() {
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
        if let Some(old) = old_links {
            let phase = self.phase();
            if self.narrow() {
                inplace::apply_mask_change(&mut self.f32, &old, &self.links, phase, &rest);
            } else {
                inplace::apply_mask_change(&mut self.f, &old, &self.links, phase, &rest);
            }
        }
        Ok(())
    }

    /// Whether the lattice streams in place ([`Streaming::InPlace`]).
    pub(crate) fn in_place(&self) -> bool {
        self.config.streaming == Streaming::InPlace
    }

    /// Whether the populations are stored as f32 ([`Storage::F32`]).
    pub(crate) fn narrow(&self) -> bool {
        self.config.storage == Storage::F32
    }

    /// The phase of the in-place array ([`crate::inplace`]); meaningless for two lattices.
    pub(crate) fn phase(&self) -> Phase {
        Phase::after(self.step)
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

    /// Bytes the population arrays take: two arrays of 9 values a cell, or one in place (of
    /// f32 with [`Storage::F32`]).
    pub fn population_bytes(&self) -> usize {
        (self.f.len() + self.f_next.len()) * std::mem::size_of::<f64>()
            + self.f32.len() * std::mem::size_of::<f32>()
    }

    /// Number of steps taken since construction.
    pub fn step_count(&self) -> u64 {
        self.step
    }
}
