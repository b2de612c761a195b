//! Discrete gas bubbles for gas-charged sediment: rigid circles driven by buoyancy, pushed by
//! the fluid, held back or pulled by grains through surface tension, and growing as the
//! pressure falls on their way up (the discrete bubble model of the paper, §2.1 and §3.2,
//! eqs. 1–5 and 24–26; docs/model.md §4).
//!
//! **Units**: SI throughout (m, s, kg, N, Pa). **Out-of-plane convention**, the same as `dem`'s:
//! in 2D a bubble is a disk of thickness b ([`Volume::Disk`], default b = 1 m); its volume
//! V = π R² b, gas mass, and all forces are per disk of thickness b — except the capillary
//! force of eq. 3, which is the paper's quasi-3D closure in newtons per body and is not scaled
//! by b ([`capillary`]). With [`Volume::Sphere`] the 3D formulas are used (V = 4/3 π R³,
//! eqs. 4 and 25) while the centre still moves in the plane.
//!
//! **Forces** are `dem`'s [`ForceSource`]s acting on the bubbles' [`BodyView`]:
//! - gravity and buoyancy together, (ρ_b − ρ_f) V g: [`Hydrostatic::gravity_buoyancy`] (dem's
//!   `GravityBuoyancy`; the lattice fluid carries no gravity);
//! - the hydrodynamic force and torque handed in by the coupling: a held `dem` [`Loads`];
//! - bubble–grain contact F = α k_n δ (eq. 26), the capillary force (eqs. 3–4) while bubble
//!   and grain overlap, or the detachment force of eqs. 24–25 as an option:
//!   [`GrainInteraction`], with one source for each side (equal and opposite);
//! - bubble–wall contact: [`Walls`]; bubble–bubble contact (no coalescence): [`BubblePairs`].
//!
//! The [`Integrator`] (semi-implicit Euler) accepts a per-bubble added mass and extra force for
//! the virtual-mass scheme, and applies the [`Drive`] of each bubble. [`Bubbles::grow`] updates
//! the radii from the isothermal law with P = P_top + ρ_f g (H − y) and records Ṙ for the
//! markers.
//!
//! | module | what |
//! |---|---|
//! | [`bubble`] | [`BubbleSpec`], [`Drive`], the set [`Bubbles`], the restart [`BubbleState`] |
//! | [`growth`] | [`Hydrostatic`] pressure, isothermal radius, growth rate |
//! | [`capillary`] | eqs. 3–4, the contact-line angle φ from the two circles |
//! | [`detachment`] | eqs. 24–25 (inner-pressure detachment force) |
//! | [`contact`] | bubble–grain interaction (eq. 26 + capillary), bubble–wall and bubble–bubble contact |
//! | [`integrator`] | Newton's law with added mass, extra force and drives |
//! | [`error`] | [`BubbleError`], [`BubbleWarning`] |
//!
//! A bubble rising freely (no fluid coupling) while it grows:
//!
//! ```
//! use ebullition_bubble::{Bubbles, BubbleSpec, Hydrostatic, HydrostaticConfig, Integrator};
//! use ebullition_dem::force::Volume;
//! use glam::DVec2;
//!
//! let water = Hydrostatic::new(&HydrostaticConfig {
//!     top_pressure: 1.0e5, top_height: 0.06, ..Default::default()
//! })?;
//! let mut warnings = Vec::new();
//! let mut bubbles = Bubbles::new(
//!     Volume::Disk { thickness_m: 1.0 },
//!     &water,
//!     &[BubbleSpec::new(DVec2::new(0.015, 0.003), 1e-3)],
//!     &mut warnings,
//! )?;
//! assert!(warnings.is_empty());
//! let mut gravity = water.gravity_buoyancy(bubbles.volume());
//! let mut integrator = Integrator::new(bubbles.len());
//! let dt = 1e-4;
//! for n in 0..100 {
//!     integrator.step(&mut bubbles, n as f64 * dt, dt, &mut gravity);
//!     bubbles.grow(&water, dt);
//! }
//! assert!(bubbles.positions()[0].y > 0.003);
//! assert!(bubbles.radii()[0] > 1e-3); // lower pressure, larger bubble
//! assert!(bubbles.radius_rates()[0] > 0.0);
//! # Ok::<(), ebullition_bubble::BubbleError>(())
//! ```

pub mod bubble;
pub mod capillary;
pub mod contact;
pub mod detachment;
pub mod error;
pub mod growth;
pub mod integrator;

pub use bubble::{BubbleSpec, BubbleState, Bubbles, Drive};
pub use capillary::{Capillary, CapillaryConfig};
pub use contact::{
    BubblePairs, GrainContact, GrainInteraction, GrainInteractionConfig, LinearContact, Walls,
    WallsConfig,
};
pub use ebullition_dem::force::{BodyView, ForceSource, Loads, Volume};
pub use error::{BubbleError, BubbleWarning};
pub use growth::{Hydrostatic, HydrostaticConfig};
pub use integrator::Integrator;
