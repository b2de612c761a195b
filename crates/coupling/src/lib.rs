//! The coupled stepper of ebullition: it composes the lattice Boltzmann fluid (`lbm`) and the
//! immersed boundary (`ibm`) with the bodies a scene has. This first slice couples rigid disks;
//! `dem` grains and `bubble` bubbles plug into the same [`BodySet`] seam.
//!
//! # Units
//!
//! Lattice units (h = 1, Δt = 1, ρ_f ≈ 1) inside a step; the validation set-ups in
//! [`scenarios`] convert their physical parameters once, at the top.
//!
//! # One step
//!
//! [`ImmersedStep::step`]: (1) moments ρ, u* = (Σ f c + G/2)/ρ; (2) IBM passes (or the implicit
//! correction) write 2ρ Σ δu into the lattice's force field and give each body its reaction; the
//! internal-fluid term comes from the corrected u; (3) the fused collide-and-stream with
//! F = G + f_IBM; (4) the bodies advance ([`BodySet::advance`]).
//!
//! # Modules
//!
//! - [`adapter`]: lbm fields → ibm views.
//! - [`stepper`]: [`ImmersedStep`], the coupled step.
//! - [`bodies`]: the [`BodySet`] seam, [`RigidDisks`] with the virtual mass.
//! - [`scene`]: the scene description (SI units, serde), as read by the CLI from TOML.
//! - [`scenarios`]: the fluid-coupled validation set-ups (moving cylinder, Schäfer–Turek 2D-1,
//!   settling disk, light bodies).
//!
//! # Example
//!
//! A cylinder dragged through a periodic box: the implicit correction keeps the slip tiny.
//!
//! ```
//! use ebullition_coupling::*;
//! use ebullition_ibm::{Forcing, IbmConfig};
//! use ebullition_lbm::{Lattice, LatticeConfig};
//! use glam::DVec2;
//!
//! let mut lattice = Lattice::new(LatticeConfig::new(48, 48, 0.8))?;
//! let motion = Motion::Prescribed { velocity: DVec2::new(0.02, 0.0), angular_velocity: 0.0 };
//! let mut bodies = RigidDisks::new(vec![
//!     RigidDisk::new(DVec2::new(24.0, 24.0), 6.0, 1.0).with_motion(motion),
//! ]);
//! let config = IbmConfig {
//!     forcing: Forcing::Implicit { tolerance: 1e-5, reference_speed: 0.01, max_iterations: 200 },
//!     ..IbmConfig::default()
//! };
//! let mut coupled =
//!     ImmersedStep::new(config, InternalFluidTerm::Included, 1.0, &lattice, &bodies)?;
//! for _ in 0..20 {
//!     let report = coupled.step(&mut lattice, &mut bodies)?;
//!     assert!(report.max_slip <= 1.001e-5 * 0.02);
//! }
//! assert!(bodies.disks[0].last_load.hydro.force.x < 0.0); // drag opposes the motion
//! # Ok::<(), CouplingError>(())
//! ```

pub mod adapter;
pub mod bodies;
pub mod divergence;
mod error;
pub mod phases;
pub mod readout;
pub mod scenarios;
pub mod scene;
pub mod simulation;
pub mod stepper;
pub mod units;

pub use bodies::{BodySet, FluidLoad, LoadFilter, Motion, RigidDisk, RigidDisks};
pub use divergence::{Place, SimulationError};
pub use error::CouplingError;
pub use readout::{BreakageRecord, BubbleRecord, FluidFields, GrainRecord, Half};
pub use simulation::Simulation;
pub use stepper::{ImmersedStep, InternalFluidTerm};
pub use units::SceneUnits;
