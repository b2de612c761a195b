//! The seam between the coupled step and whatever bodies a scene has.
//!
//! A [`BodySet`] hands out the kinematics of its bodies (in a fixed order) and takes back, per
//! body, the hydrodynamic load and the internal-fluid term of the fluid step ([`FluidLoad`]).
//! [`RigidDisks`] is the set the validation cases use; `dem` grains and `bubble` bubbles plug in
//! through their own adapters. `()` is the empty set: a scene without bodies pays nothing.

mod rigid_disk;

pub use rigid_disk::{LoadFilter, Motion, RigidDisk, RigidDisks};

use ebullition_ibm::{BodyKinematics, HydroLoad, MarkerSpacing};
use glam::DVec2;

/// What the fluid gave one body over one fluid step (lattice units, per thickness b).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FluidLoad {
    /// The markers' reaction force and torque.
    pub hydro: HydroLoad,
    /// ρ_f d/dt Σ α_c u_c h² b (zero when the internal-fluid term is off).
    pub internal_force: DVec2,
    /// ρ_f d/dt Σ α_c (x_c − X_c) × u_c h² b.
    pub internal_torque: f64,
}

/// A set of bodies coupled to the fluid through the immersed boundary.
pub trait BodySet {
    /// The number of bodies.
    fn len(&self) -> usize;
    /// True when there are none.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Appends the kinematics of every body, in a fixed order.
    fn gather(&self, out: &mut Vec<BodyKinematics>);
    /// How many markers body `index` carries.
    fn marker_spacing(&self, index: usize) -> MarkerSpacing;
    /// Advances every body over one fluid step (Δt = 1) with the loads of this step, in the
    /// order of [`BodySet::gather`]; `step` is the fluid step just taken.
    fn advance(&mut self, loads: &[FluidLoad], step: u64) -> Result<(), crate::CouplingError>;
}

impl BodySet for () {
    fn len(&self) -> usize {
        0
    }
    fn gather(&self, _out: &mut Vec<BodyKinematics>) {}
    fn marker_spacing(&self, _index: usize) -> MarkerSpacing {
        MarkerSpacing::default()
    }
    fn advance(&mut self, _loads: &[FluidLoad], _step: u64) -> Result<(), crate::CouplingError> {
        Ok(())
    }
}
