//! The three phases a scene may enable, each built only when the scene has it: the fluid
//! (lattice, moments, immersed boundary), the grains (DEM) and the bubbles.

pub mod bubbles;
pub mod fluid;
pub mod grains;

pub use bubbles::BubblePhase;
pub use fluid::{FluidPhase, Immersed, LatticeLoad};
pub use grains::{GrainDraft, GrainPhase};
