//! The bodies' part of the divergence check, and the errors that name step, time and place.

use super::Simulation;
use crate::divergence::{OVERLAP_LIMIT, Place, SimulationError};
use crate::phases::GrainPhase;
use crate::phases::grains::LIGHT_BODY_RATIO;
use crate::units::CS_LATTICE;
use ebullition_dem::DemError;

impl Simulation {
    /// The bodies' part of the divergence check.
    pub(super) fn check_bodies(&self, step: u64) -> Result<(), SimulationError> {
        let time_s = self.time_s();
        let u_max = self
            .fluid
            .as_ref()
            .map(|f| f.mach_limit * CS_LATTICE * self.units.h_si / self.dt_s);
        if let Some(g) = &self.grains {
            let p = g.dem.particles();
            for i in 0..p.len() {
                let (x, v) = (p.position[i], p.velocity[i]);
                let place = Place::Grain {
                    index: i,
                    x: x.x,
                    y: x.y,
                };
                if !(x.is_finite() && v.is_finite()) {
                    return Err(diverged(
                        step,
                        time_s,
                        place,
                        format!("grain state not finite (velocity {v:?})"),
                        "DEM step too large: lower dem.safety_factor".into(),
                    ));
                }
                if let Some(u) = u_max
                    && v.length() > u
                {
                    return Err(diverged(
                        step,
                        time_s,
                        place,
                        format!("grain speed {:.3e} m/s above the Mach limit", v.length()),
                        "grain faster than the fluid can follow: lower lattice.dt, or the \
                         contacts blew up (lower dem.safety_factor)"
                            .into(),
                    ));
                }
            }
            let overlap = g.dem.max_overlap_ratio();
            if overlap.is_nan() || overlap > OVERLAP_LIMIT {
                return Err(diverged(
                    step,
                    time_s,
                    Place::Skeleton,
                    format!("largest overlap {overlap:.3} of the smaller radius > {OVERLAP_LIMIT}"),
                    "grain overlap blew up: DEM step too large (lower dem.safety_factor) or a \
                     drive pushes harder than the contacts hold"
                        .into(),
                ));
            }
        }
        if let Some(r) = &self.rigid {
            for (index, d) in r.disks.iter().enumerate() {
                let (x, v) = (d.centre, d.velocity);
                let place = Place::Disk {
                    index,
                    x: x.x,
                    y: x.y,
                };
                if !(x.is_finite() && v.is_finite() && d.angular_velocity.is_finite()) {
                    return Err(diverged(
                        step,
                        time_s,
                        place,
                        format!("rigid disk state not finite (velocity {v:?})"),
                        "a free disk too light for its added mass: take the implicit added \
                         mass (RigidAddedMass::Implicit) or lower the step"
                            .into(),
                    ));
                }
                if let Some(u) = u_max
                    && v.length() > u
                {
                    return Err(diverged(
                        step,
                        time_s,
                        place,
                        format!(
                            "rigid disk speed {:.3e} m/s above the Mach limit",
                            v.length()
                        ),
                        "the disk moves faster than the fluid can follow: lower lattice.dt, or \
                         a light disk's added mass is unstable (take the implicit one)"
                            .into(),
                    ));
                }
            }
        }
        if let Some(b) = &self.bubbles {
            let bb = &b.bubbles;
            for i in 0..bb.len() {
                let (x, v) = (bb.positions()[i], bb.velocities()[i]);
                let place = Place::Bubble {
                    index: i,
                    x: x.x,
                    y: x.y,
                };
                let light = bb.density(i) / b.rho_fluid < LIGHT_BODY_RATIO;
                if !(x.is_finite() && v.is_finite() && bb.radii()[i].is_finite()) {
                    let unstabilised =
                        !b.implicit && b.virtual_mass.coefficient == 0.0 && self.fluid.is_some();
                    let cause = if light && unstabilised {
                        "NaN in the bubble velocity: a light bubble without the implicit added \
                         mass or the virtual mass (set ibm.implicit_added_mass = true)"
                    } else {
                        "NaN in the bubble velocity: contact or fluid load too stiff for the \
                         step (lower lattice.dt or dem.safety_factor)"
                    };
                    return Err(diverged(
                        step,
                        time_s,
                        place,
                        format!("bubble state not finite (velocity {v:?})"),
                        cause.into(),
                    ));
                }
                if let Some(u) = u_max
                    && v.length() > u
                {
                    return Err(diverged(
                        step,
                        time_s,
                        place,
                        format!("bubble speed {:.3e} m/s above the Mach limit", v.length()),
                        "bubble faster than the Mach limit allows: lower lattice.dt or the \
                         drive velocity"
                            .into(),
                    ));
                }
                if !(0.0..=self.width).contains(&x.x) && self.walls[0]
                    || !(0.0..=self.height).contains(&x.y) && self.walls[1]
                {
                    return Err(diverged(
                        step,
                        time_s,
                        place,
                        "bubble left the domain".into(),
                        "the wall contact α k_n is too soft for the drive (raise \
                         capillary.contact_reduction) or the step too large"
                            .into(),
                    ));
                }
            }
        }
        Ok(())
    }
}

fn diverged(
    step: u64,
    time_s: f64,
    place: Place,
    quantity: String,
    cause: String,
) -> SimulationError {
    SimulationError::Diverged {
        step,
        time_s,
        place,
        quantity,
        cause,
    }
}

/// A DEM failure inside the sub-cycle, named with the fluid step and the grain.
pub(super) fn grain_error(e: DemError, step: u64, time_s: f64, g: &GrainPhase) -> SimulationError {
    match e {
        DemError::Diverged { particle, .. } => {
            let x = g.dem.particles().position[particle];
            diverged(
                step,
                time_s,
                Place::Grain {
                    index: particle,
                    x: x.x,
                    y: x.y,
                },
                "grain state not finite".into(),
                "DEM step too large (lower dem.safety_factor) or contacts too stiff".into(),
            )
        }
        other => SimulationError::Dem(other),
    }
}
