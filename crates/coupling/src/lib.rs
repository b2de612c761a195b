//! The coupled stepper of ebullition: it composes the lattice Boltzmann fluid (`lbm`), the
//! immersed boundary (`ibm`), the grains (`dem`) and the bubbles (`bubble`) into one model.
//! [`Simulation::from_scene`] builds exactly the phases a [`scene::Scene`] enables (fluid only,
//! fluid with bodies, grains only, bubbles only, all three), and [`Simulation::step`] advances
//! them by one fluid step in the order of ARCHITECTURE.md. [`SimulationBuilder`] adds what a
//! scene file cannot say yet (rigid disks, fixed, prescribed or free; open edges): every
//! fluid–body benchmark of the validation suite is built that way and steps through the same
//! code as `ebullition run`. The immersed boundary sees every body through
//! `ebullition_ibm::BoundaryBody`, and the grains and bubbles feel their forces through
//! `ebullition_dem::ForceSource`.
//!
//! # Units
//!
//! Lattice units (h = 1, Δt = 1, ρ_f = 1) in the fluid and the immersed boundary; SI (per disk
//! of thickness b) in the grains, the bubbles and every read-out. The conversion happens in one
//! module, [`units`] (forces: F_SI = F_lattice ρ_f h³ b/Δt²).
//!
//! # One step
//!
//! [`Simulation::step`]: (1) moments ρ, u* on the rows near the bodies; (2) IBM for every body
//! (grains at κR, bubbles at R with Ṙ n̂), reaction plus internal-fluid term; (3) the light
//! bodies' response masses (`ebullition_ibm::RigidResponse`); (4) grains and bubbles sub-cycled
//! together below the contacts' critical step, fluid loads held, contacts every sub-step, light
//! bodies with the response as added mass, heavy grains with the virtual mass; (5) the light
//! bodies' correction of the fluid within the step; (6) fused collide-and-stream with the force
//! field; (7) bubble growth; (8) divergence check ([`SimulationError::Diverged`] names step,
//! time, place and cause).
//!
//! # Modules
//!
//! - [`simulation`]: [`Simulation`] (the stepper) and [`SimulationBuilder`].
//! - [`scene`]: the scene description (SI units, serde), as read by the CLI from TOML.
//! - [`rigid`]: [`RigidDisk`], [`Motion`], [`RigidAddedMass`].
//! - [`readout`]: SI read-outs ([`BubbleRecord`], [`GrainRecord`], [`RigidDiskRecord`],
//!   [`BreakageRecord`], [`FluidFields`], [`Composition`]) and [`Simulation::state_hash`].
//! - [`derived`](mod@derived): what a scene implies before anything is built ([`Derived`]).
//! - [`checkpoint`]: checkpoints a run continues from bit for bit.
//! - [`divergence`]: [`SimulationError`], [`Place`].
//! - [`units`]: [`SceneUnits`], lattice ↔ SI.
//! - [`measure`]: the paper's measures on grain records.
//! - [`bodies`]: [`InternalFluidTerm`] and [`LoadFilter`], how every body takes its fluid load.
//!
//! The phases (fluid, grains, bubbles, rigid disks), the adapters between `lbm`'s fields and
//! `ibm`'s views, and the bodies' `BoundaryBody` adapters are private: a caller reads a
//! simulation through its read-outs.
//!
//! # Three phases
//!
//! A 4 × 4 mm water box with a driven bubble under a grain:
//!
//! ```
//! use ebullition_coupling::scene::*;
//! use ebullition_coupling::Simulation;
//!
//! let h = 1e-4; // lattice spacing, m
//! let dt = h * h * 0.01 / 1e-6; // τ = 0.53 for water
//! let scene = Scene::new("three-phase", Domain::new(0.004, 0.004), Run::new(1e-2))
//!     .with_lattice(LatticeSection::new(h, dt, 0.53))
//!     .with_dem(Dem::new(5e7, 2e5))
//!     .with_grain(Grain::new(0.002, 0.0027, 5e-4))
//!     .with_bubble(BubbleEntry::new(0.002, 0.0015, 5e-4).driven_up(0.01));
//! let mut sim = Simulation::from_scene(&scene)?;
//! assert!(sim.substeps() > 1); // the contacts are stiffer than the fluid step allows
//! for _ in 0..20 {
//!     sim.step()?;
//! }
//! let bubble = sim.bubble_records()[0];
//! assert!((bubble.vy - 0.01).abs() < 1e-12); // the drive holds the vertical velocity
//! assert!(bubble.fy_hydro < 0.0); // the fluid resists
//! assert!(sim.fluid_fields().unwrap().speed().iter().any(|&u| u > 0.0));
//! # Ok::<(), ebullition_coupling::SimulationError>(())
//! ```
//!
//! # Rigid disks
//!
//! A cylinder dragged through a periodic box (lattice units: h = Δt = ρ = 1): the implicit
//! correction keeps the slip tiny.
//!
//! ```
//! use ebullition_coupling::scene::*;
//! use ebullition_coupling::{Motion, RigidDisk, Simulation};
//! use ebullition_ibm::{Forcing, IbmConfig};
//! use glam::DVec2;
//!
//! let mut scene = Scene::new("drag", Domain::new(48.0, 48.0), Run::new(20.0))
//!     .with_lattice(LatticeSection::new(1.0, 1.0, 0.8));
//! (scene.fluid.density, scene.fluid.viscosity) = (1.0, 0.1);
//! scene.domain.x_edges = EdgePair::Periodic;
//! scene.domain.y_edges = EdgePair::Periodic;
//! let motion = Motion::Prescribed { velocity: DVec2::new(0.02, 0.0), angular_velocity: 0.0 };
//! let disk = RigidDisk::new(DVec2::new(24.0, 24.0), 6.0, 1.0).with_motion(motion);
//! let config = IbmConfig {
//!     forcing: Forcing::Implicit { tolerance: 1e-5, reference_speed: 0.01, max_iterations: 200 },
//!     ..IbmConfig::default()
//! };
//! let mut sim = Simulation::builder(&scene).rigid_disks(vec![disk]).ibm_config(config).build()?;
//! for _ in 0..20 {
//!     sim.step()?;
//!     assert!(sim.forcing_report().unwrap().max_slip <= 1.001e-5 * 0.02);
//! }
//! assert!(sim.rigid_disk_records()[0].fx_hydro < 0.0); // drag opposes the motion
//! # Ok::<(), ebullition_coupling::SimulationError>(())
//! ```

mod adapter;
pub mod bodies;
mod boundary;
pub mod checkpoint;
pub mod cover;
pub mod derived;
pub mod divergence;
pub mod measure;
mod phases;
pub mod readout;
pub mod rigid;
pub mod scene;
pub mod simulation;
pub mod units;

pub use bodies::{InternalFluidTerm, LoadFilter};
pub use derived::{Derived, derived};
pub use divergence::{Place, SimulationError};
pub use ebullition_dem::BreakMode;
pub use phases::settle::SettleReport;
pub use readout::{
    BreakageRecord, BubbleRecord, Composition, FluidFields, GrainRecord, Half, RigidDiskRecord,
};
pub use rigid::{Motion, RigidAddedMass, RigidDisk};
pub use simulation::{Advance, MAX_SUBSTEPS, Simulation, SimulationBuilder, StepProfile};
pub use units::SceneUnits;

#[cfg(test)]
mod tests;
