//! The bodies as the immersed boundary sees them: adapters that implement
//! [`ebullition_ibm::BoundaryBody`] for a grain, a bubble and a rigid disk, in lattice units.
//! The stepper gathers every body's kinematics through them and hands each its markers'
//! reaction back through them (in SI, into the phase's raw marker load), so `ibm` needs nothing
//! of `dem` or `bubble`, nor they of it.

use crate::phases::{BubblePhase, GrainPhase};
use crate::rigid::RigidPhase;
use crate::units::SceneUnits;
use ebullition_ibm::{BoundaryBody, HydroLoad};
use glam::DVec2;

/// Grain `index` of a grain phase: markers at κR, no growth.
pub(crate) struct GrainBoundary<'a> {
    /// The phase.
    pub phase: &'a mut GrainPhase,
    /// The grain.
    pub index: usize,
    /// The unit scales.
    pub units: &'a SceneUnits,
}

impl BoundaryBody for GrainBoundary<'_> {
    fn centre(&self) -> DVec2 {
        self.units
            .position_lattice(self.phase.dem.particles().position[self.index])
    }
    fn boundary_radius(&self) -> f64 {
        let r = self.phase.dem.particles().radius[self.index];
        self.units.length_lattice(self.phase.kappa * r)
    }
    fn velocity(&self) -> DVec2 {
        self.units
            .velocity_lattice(self.phase.dem.particles().velocity[self.index])
    }
    fn angular_velocity(&self) -> f64 {
        let w = self.phase.dem.particles().angular_velocity[self.index];
        self.units.rate_lattice(w)
    }
    fn set_hydro_load(&mut self, load: HydroLoad) {
        self.phase.marker.force[self.index] = self.units.force_si(load.force);
        self.phase.marker.torque[self.index] = self.units.torque_si(load.torque);
    }
}

/// Bubble `index` of a bubble phase: markers at R, moving out at Ṙ.
pub(crate) struct BubbleBoundary<'a> {
    /// The phase.
    pub phase: &'a mut BubblePhase,
    /// The bubble.
    pub index: usize,
    /// The unit scales.
    pub units: &'a SceneUnits,
}

impl BoundaryBody for BubbleBoundary<'_> {
    fn centre(&self) -> DVec2 {
        self.units
            .position_lattice(self.phase.bubbles.positions()[self.index])
    }
    fn boundary_radius(&self) -> f64 {
        self.units
            .length_lattice(self.phase.bubbles.radii()[self.index])
    }
    fn velocity(&self) -> DVec2 {
        self.units
            .velocity_lattice(self.phase.bubbles.velocities()[self.index])
    }
    fn angular_velocity(&self) -> f64 {
        let w = self.phase.bubbles.angular_velocities()[self.index];
        self.units.rate_lattice(w)
    }
    fn growth_rate(&self) -> f64 {
        self.phase.bubbles.radius_rates()[self.index] * self.units.dt_si / self.units.h_si
    }
    fn set_hydro_load(&mut self, load: HydroLoad) {
        self.phase.marker.force[self.index] = self.units.force_si(load.force);
        self.phase.marker.torque[self.index] = self.units.torque_si(load.torque);
    }
}

/// Rigid disk `index`: markers at κR, its centre taken back into the domain along a periodic
/// axis.
pub(crate) struct DiskBoundary<'a> {
    /// The phase.
    pub phase: &'a mut RigidPhase,
    /// The disk.
    pub index: usize,
    /// The unit scales.
    pub units: &'a SceneUnits,
    /// Which axes are periodic.
    pub periodic: [bool; 2],
    /// The domain's width and height, m.
    pub extent: DVec2,
}

impl BoundaryBody for DiskBoundary<'_> {
    fn centre(&self) -> DVec2 {
        let mut c = self.phase.disks[self.index].centre;
        for axis in 0..2 {
            if self.periodic[axis] {
                c[axis] = c[axis].rem_euclid(self.extent[axis]);
            }
        }
        self.units.position_lattice(c)
    }
    fn boundary_radius(&self) -> f64 {
        let d = &self.phase.disks[self.index];
        self.units.length_lattice(d.kappa * d.radius)
    }
    fn velocity(&self) -> DVec2 {
        self.units
            .velocity_lattice(self.phase.disks[self.index].velocity)
    }
    fn angular_velocity(&self) -> f64 {
        self.units
            .rate_lattice(self.phase.disks[self.index].angular_velocity)
    }
    fn set_hydro_load(&mut self, load: HydroLoad) {
        self.phase.marker.force[self.index] = self.units.force_si(load.force);
        self.phase.marker.torque[self.index] = self.units.torque_si(load.torque);
    }
}
