//! # ebullition-lbm
//!
//! A D2Q9 lattice Boltzmann solver for the pore water of the ebullition model, built to stay
//! accurate and stable as τ → ½ (the paper runs at τ = 0.5001 and 0.50001): BGK, TRT and MRT
//! collision, Guo forcing (uniform force plus a per-cell force-density field), periodic edges,
//! half-way bounce-back walls and solid cells, moving walls, velocity inflow and pressure outflow.
//!
//! ## Units
//!
//! Lattice units throughout: h = 1, Δt = 1, ρ₀ ≈ 1, f64. Cell (i, j) has index `i + nx * j` and
//! its centre at (i + ½, j + ½); the box's edges lie at x = 0, nx and y = 0, ny. The kinematic
//! viscosity is ν_lattice = (τ − ½)/3, the pressure p = ρ/3. Conversion from and to SI happens in
//! one place, [`units`].
//!
//! ## Quick start
//!
//! ```
//! use ebullition_lbm::{Collision, Edges, Guard, Lattice, LatticeConfig};
//!
//! // A force-driven channel: periodic in x, walls at y = 0 and y = 8.
//! let config = LatticeConfig::new(4, 8, 0.8)
//!     .with_collision(Collision::trt())
//!     .with_edges(Edges::channel_x())
//!     .with_force([1e-6, 0.0]);
//! let mut lattice = Lattice::new(config)?;
//! lattice.advance(2000, Guard::default())?;
//! let (rho, ux, _uy) = lattice.fields();
//! // Centre-line speed of the parabola g H²/(8ν); TRT with Λ = 3/16 is exact at steady state.
//! let u_centre = 1e-6 * 64.0 / (8.0 * lattice.nu_lattice());
//! let j = 3; // cell centre at y = 3.5, u = g y (H − y)/(2ν)
//! let exact = 1e-6 * 3.5 * 4.5 / (2.0 * lattice.nu_lattice());
//! assert!((ux[lattice.cell(0, j)] - exact).abs() < 1e-3 * u_centre);
//! assert!((rho[0] - 1.0).abs() < 1e-12);
//! # Ok::<(), ebullition_lbm::LbmError>(())
//! ```
//!
//! ## One step, and who writes what
//!
//! [`Lattice::macroscopic`] fills caller-owned ρ, u with u = (Σ f c + F/2)/ρ; a coupling (the
//! immersed boundary) may then write the per-cell force field ([`Lattice::force_field_mut`]);
//! [`Lattice::step`] collides with F = uniform + field and the same u (computed inside the
//! kernel), and streams. [`Lattice::advance`] steps with the divergence guard.
//!
//! ## CPU features
//!
//! The fluid kernel's hot loops are compiled three times, for the x86-64-v4 level (AVX-512), the
//! x86-64-v3 level (AVX2, FMA) and the build's baseline, and the level is picked at run time: a
//! crate that depends on this one gets the wide code without `-C target-cpu=native`.
//! [`cpu_level`] reports the level in use; `EBULLITION_CPU=baseline` or `x86-64-v3` lowers it.
//! The v3 and v4 levels fuse the collision's multiply-adds, as a native build does at every
//! level: the levels agree to the bit in a native build, and a portable build's baseline level
//! differs from its v3 and v4 ones in the last bits.
//!
//! ## Streaming and storage
//!
//! [`Streaming::InPlace`] (the default) streams on one population array by the AA pattern;
//! [`Streaming::TwoLattice`] is the yardstick, with the same results to the bit.
//! [`Storage::F32`] stores the populations in f32, shifted by their lattice weights, and
//! collides BGK and TRT in f32 on those deviations.
//!
//! ## Modules
//!
//! - [`lattice`]: [`Lattice`], [`LatticeConfig`], initial states, the step, totals, the guard;
//! - [`stencil`]: the [`Stencil`] trait and [`D2Q9`];
//! - [`collision`]: [`Collision`] (configuration) and the operators [`collision::Bgk`],
//!   [`collision::Trt`], [`collision::Mrt`];
//! - [`forcing`]: Guo forcing, split by parity;
//! - [`boundary`]: edge kinds and link rules (bounce-back, moving wall, velocity, pressure);
//! - [`solids`]: partially saturated cells, moving solids that cover cells in part
//!   ([`Lattice::set_solid_cover`]; [`Lattice::build_solid_cover`] and
//!   [`Lattice::solid_cells`] for a caller that covers every step);
//! - [`setup`]: set-ups that return a lattice to run (the benchmark problem);
//! - [`units`]: SI ↔ lattice conversion with derived checks;
//! - [`error`]: the error type, [`LbmError`].

pub mod boundary;
pub mod collision;
mod dispatch;
pub mod error;
pub mod forcing;
mod inplace;
mod kernel;
pub mod lattice;
pub mod setup;
pub mod solids;
pub mod stencil;
pub mod units;

pub use boundary::{Edge, EdgeKind, Edges, InflowProfile};
pub use collision::{Collision, CollisionOperator, Relaxation};
pub use dispatch::cpu_level;
pub use error::{LbmError, Quantity};
pub use lattice::{
    Guard, Lattice, LatticeConfig, NonEquilibrium, PopulationLayout, SoleSpan, SolidCells, Storage,
    Streaming,
};
pub use solids::{Overlap, SolidEntry, SolidExchange, SolidRows, SolidWeighting};
pub use stencil::{D2Q9, Stencil};
