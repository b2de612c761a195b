//! The bodies' kinematics for the immersed boundary, and the fluid loads they hold over the
//! sub-cycle.

use crate::bodies::LoadFilter;
use crate::phases::fluid::LatticeLoad;
use crate::phases::{BubblePhase, GrainPhase};
use crate::units::SceneUnits;
use ebullition_dem::Loads;
use ebullition_ibm::BodyKinematics;

/// The bodies' kinematics in lattice units, grains (at κR) first, then bubbles (at R, with Ṙ).
pub(super) fn gather(
    units: &SceneUnits,
    grains: Option<&GrainPhase>,
    bubbles: Option<&BubblePhase>,
    out: &mut Vec<BodyKinematics>,
) {
    out.clear();
    if let Some(g) = grains {
        let p = g.dem.particles();
        for i in 0..p.len() {
            out.push(BodyKinematics {
                centre: units.position_lattice(p.position[i]),
                radius: units.length_lattice(g.kappa * p.radius[i]),
                velocity: units.velocity_lattice(p.velocity[i]),
                angular_velocity: units.rate_lattice(p.angular_velocity[i]),
                growth_rate: 0.0,
            });
        }
    }
    if let Some(b) = bubbles {
        let bb = &b.bubbles;
        for i in 0..bb.len() {
            out.push(BodyKinematics {
                centre: units.position_lattice(bb.positions()[i]),
                radius: units.length_lattice(bb.radii()[i]),
                velocity: units.velocity_lattice(bb.velocities()[i]),
                angular_velocity: units.rate_lattice(bb.angular_velocities()[i]),
                growth_rate: bb.radius_rates()[i] * units.dt_si / units.h_si,
            });
        }
    }
}

/// Converts this step's lattice loads to SI and sets the held load (filtered marker reaction
/// plus internal term) and the filtered marker reaction.
pub(super) fn hold(
    loads: &[LatticeLoad],
    units: &SceneUnits,
    filter: LoadFilter,
    previous: &mut Option<(Loads, Loads)>,
    marker: &mut Loads,
    held: &mut Loads,
) {
    let n = loads.len();
    let mut raw_m = Loads::new(n);
    let mut raw_i = Loads::new(n);
    for (k, l) in loads.iter().enumerate() {
        raw_m.force[k] = units.force_si(l.force);
        raw_m.torque[k] = units.torque_si(l.torque);
        raw_i.force[k] = units.force_si(l.internal_force);
        raw_i.torque[k] = units.torque_si(l.internal_torque);
    }
    marker.clone_from(&raw_m);
    held.clone_from(&raw_m);
    held.add_all(&raw_i);
    if let (LoadFilter::TwoStepMean, Some((pm, pi))) = (filter, previous.as_ref()) {
        for k in 0..n {
            marker.force[k] = 0.5 * (raw_m.force[k] + pm.force[k]);
            marker.torque[k] = 0.5 * (raw_m.torque[k] + pm.torque[k]);
            held.force[k] = marker.force[k] + 0.5 * (raw_i.force[k] + pi.force[k]);
            held.torque[k] = marker.torque[k] + 0.5 * (raw_i.torque[k] + pi.torque[k]);
        }
    }
    *previous = Some((raw_m, raw_i));
}
