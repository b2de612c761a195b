//! The coupled stepper of ebullition: it composes the lattice Boltzmann fluid (`lbm`), the
//! immersed boundary (`ibm`), the grains (`dem`) and the bubbles (`bubble`) into one model.
//! [`Simulation::from_scene`] builds exactly the phases a [`scene::Scene`] enables (fluid only,
//! fluid with bodies, grains only, bubbles only, all three), and [`Simulation::step`] advances
//! them by one fluid step in the order of ARCHITECTURE.md. [`ImmersedStep`] with [`RigidDisks`] is the
//! fluid–rigid-disk coupling the validation cases use.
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
//! - [`simulation`]: [`Simulation`], the three-phase model.
//! - [`phases`]: the fluid ([`phases::FluidPhase`]), grain ([`phases::GrainPhase`]) and bubble
//!   ([`phases::BubblePhase`]) phases, each built only when the scene has it.
//! - [`units`]: [`SceneUnits`], lattice ↔ SI.
//! - [`readout`]: SI read-outs ([`BubbleRecord`], [`GrainRecord`], [`BreakageRecord`],
//!   [`FluidFields`]) and [`Simulation::state_hash`].
//! - [`divergence`]: [`SimulationError`], [`Place`].
//! - [`adapter`]: lbm fields → ibm views.
//! - [`stepper`]: [`ImmersedStep`], the fluid–rigid-disk step.
//! - [`bodies`]: the [`BodySet`] seam, [`RigidDisks`] with the virtual mass.
//! - [`scene`]: the scene description (SI units, serde), as read by the CLI from TOML.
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
pub mod checkpoint;
pub mod derived;
pub mod divergence;
mod error;
pub mod measure;
pub mod phases;
pub mod readout;
pub mod scene;
pub mod simulation;
pub mod stepper;
pub mod units;

pub use bodies::{BodySet, FluidLoad, LoadFilter, Motion, RigidDisk, RigidDisks};
pub use derived::{Derived, derived};
pub use divergence::{Place, SimulationError};
pub use ebullition_dem::BreakMode;
pub use error::CouplingError;
pub use readout::{BreakageRecord, BubbleRecord, Composition, FluidFields, GrainRecord, Half};
pub use simulation::Simulation;
pub use stepper::{ImmersedStep, InternalFluidTerm};
pub use units::SceneUnits;
