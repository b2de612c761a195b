//! The three phases a scene may enable, each built only when the scene has it: the fluid
//! (lattice, moments, immersed boundary), the grains (DEM, with their partially saturated
//! cells when the scene couples them so) and the bubbles.

pub mod bubbles;
pub mod fluid;
pub mod grains;
pub mod settle;
pub mod solid;

pub use bubbles::BubblePhase;
pub use fluid::{FluidPhase, LatticeLoad};
pub use grains::{GrainDraft, GrainPhase};

/// The part of an implicit body's response mass K (`[row][mode]`, SI) that the sub-cycle uses
/// as added mass: the translational ½ (K_xx + K_yy) and the rotational K_ωω (both at least 0).
pub fn sub_cycle_added_mass(k: &[[f64; 3]; 3]) -> (f64, f64) {
    (0.5 * (k[0][0] + k[1][1]).max(0.0), k[2][2].max(0.0))
}
