//! The immersed boundary method on plain field views: regularised delta kernels, Lagrangian
//! markers, interpolation and spreading, multi-direct forcing, and what a moving (or growing)
//! circular body needs to exchange momentum with a lattice fluid.
//!
//! The crate depends on no other workspace crate: it reads and writes slices of density,
//! velocity and force density on a [`Grid`] (`coupling` hands it `lbm`'s fields). Bodies are
//! circles (grains at a hydraulic radius κR, bubbles at R) described by [`BodyKinematics`];
//! the [`BoundaryBody`] trait is the seam that `dem` and `bubble` bodies plug into.
//!
//! # Units
//!
//! Lattice units throughout: h = 1, Δt = 1, cell (i, j) centred at (i + ½, j + ½). Forces and
//! torques are per body of thickness b = [`IbmConfig::thickness_lattice`] (b/h; default 1,
//! i.e. per unit depth). Conversion to SI happens once, in `coupling`.
//!
//! # Modules
//!
//! - [`kernel`]: [`DeltaKernel`] (Peskin 4-point, Roma 3-point, 2-point hat), one file each.
//! - [`field`]: [`Grid`] (size, periodic axes), [`FluidView`], [`FluidViewMut`] (optional fluid
//!   mask: kernels are clipped to fluid nodes and renormalised).
//! - [`markers`]: [`Markers`] in structure of arrays, placed on circles by [`MarkerSpacing`].
//! - [`stencil`]: interpolation and spreading as adjoints; race-free parallel spreading.
//! - [`forcing`]: multi-direct forcing, capped passes or implicit conjugate gradients, and
//!   the [`ForcingReport`] with the slip left.
//! - [`boundary`]: [`ImmersedBoundary`], the bodies' markers and one forcing step.
//! - [`body`]: [`BoundaryBody`], [`RigidCircle`], [`BodyKinematics`], [`HydroLoad`].
//! - [`internal_fluid`]: the internal-fluid term (cell fractions α_c inside a body).
//! - [`setup`]: a synthetic fluid state on a hand-made grid and a sand-like set of bodies, to run
//!   the forcing on without a fluid solver.
//! - [`virtual_mass`]: the virtual-mass scheme of Schwarz, Kempe & Fröhlich (2015) for light
//!   bodies.
//!
//! # Example
//!
//! A disk moving at speed 0.01 through fluid at rest: the implicit correction removes the slip,
//! and the force on the disk is minus the force spread to the fluid.
//!
//! ```
//! use ebullition_ibm::*;
//! use glam::DVec2;
//!
//! let grid = Grid::new(48, 48, [true, true]);
//! let config = IbmConfig {
//!     forcing: Forcing::Implicit { tolerance: 1e-6, reference_speed: 0.01, max_iterations: 500 },
//!     ..IbmConfig::default()
//! };
//! let mut ibm = ImmersedBoundary::new(config, grid)?;
//! let disk = BodyKinematics {
//!     centre: DVec2::new(24.0, 24.0),
//!     radius: 8.0,
//!     velocity: DVec2::new(0.01, 0.0),
//!     ..Default::default()
//! };
//! ibm.add_body(&disk, MarkerSpacing::default())?;
//!
//! let n = grid.cells();
//! let (rho, mut ux, mut uy) = (vec![1.0; n], vec![0.0; n], vec![0.0; n]);
//! let (mut fx, mut fy) = (vec![0.0; n], vec![0.0; n]);
//! let mut view = FluidViewMut {
//!     grid, density: &rho, ux: &mut ux, uy: &mut uy, fx: &mut fx, fy: &mut fy, fluid: None,
//! };
//! let report = ibm.step(&mut view, &[disk])?;
//! assert!(report.max_slip <= 1.0001e-6 * 0.01);
//! let on_fluid: f64 = fx.iter().sum();
//! assert!((ibm.loads()[0].force.x + on_fluid).abs() < 1e-12 * on_fluid.abs());
//! # Ok::<(), IbmError>(())
//! ```

pub mod body;
pub mod boundary;
mod error;
pub mod field;
pub mod forcing;
pub mod internal_fluid;
pub mod kernel;
pub mod markers;
pub mod response;
pub mod setup;
pub mod stencil;
pub mod virtual_mass;

pub use body::{BodyKinematics, BoundaryBody, HydroLoad, RigidCircle};
pub use boundary::{IbmConfig, ImmersedBoundary};
pub use error::IbmError;
pub use field::{FluidView, FluidViewMut, Grid, rows_near_bodies};
pub use forcing::{Forcing, ForcingReport};
pub use internal_fluid::{InternalFluid, InternalMoments, internal_moments, internal_moments_all};
pub use kernel::DeltaKernel;
pub use markers::{MarkerSpacing, Markers};
pub use response::RigidResponse;
pub use stencil::{Stencil, Stencils};
pub use virtual_mass::{AccelerationHistory, Extrapolation, VirtualMass};

/// The vector type of the crate (f64, two-dimensional).
pub type Vec2 = glam::DVec2;
