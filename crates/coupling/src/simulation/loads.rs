//! The bodies' kinematics for the immersed boundary, and the fluid loads they hold over the
//! sub-cycle.

use crate::bodies::LoadFilter;
use crate::boundary::{BubbleBoundary, DiskBoundary, GrainBoundary};
use crate::phases::fluid::LatticeLoad;
use crate::phases::{BubblePhase, GrainPhase};
use crate::rigid::RigidPhase;
use crate::units::SceneUnits;
use ebullition_dem::Loads;
use ebullition_ibm::{BodyKinematics, BoundaryBody, HydroLoad};
use glam::DVec2;

/// The rigid disks as [`gather`] takes them: the phase, which axes are periodic, and the
/// domain's extent (m).
pub(super) type Disks<'a> = (&'a mut RigidPhase, [bool; 2], DVec2);

/// The bodies' kinematics in lattice units through their [`BoundaryBody`] adapters, in the
/// immersed boundary's order: grains (at κR, unless they are on partially saturated cells), bubbles (at R, with Ṙ), rigid disks (at κR).
pub(super) fn gather(
    units: &SceneUnits,
    grains: Option<&mut GrainPhase>,
    bubbles: Option<&mut BubblePhase>,
    disks: Option<Disks<'_>>,
    out: &mut Vec<BodyKinematics>,
) {
    out.clear();
    if let Some(phase) = grains.filter(|g| !g.on_cells) {
        for index in 0..phase.dem.particles().len() {
            out.push(
                GrainBoundary {
                    phase: &mut *phase,
                    index,
                    units,
                }
                .kinematics(),
            );
        }
    }
    if let Some(phase) = bubbles {
        for index in 0..phase.bubbles.len() {
            out.push(
                BubbleBoundary {
                    phase: &mut *phase,
                    index,
                    units,
                }
                .kinematics(),
            );
        }
    }
    if let Some((phase, periodic, extent)) = disks.filter(|(r, _, _)| !r.on_cells) {
        for index in 0..phase.disks.len() {
            let body = DiskBoundary {
                phase: &mut *phase,
                index,
                units,
                periodic,
                extent,
            };
            out.push(body.kinematics());
        }
    }
}

/// Hands every body its markers' reaction of this step through its [`BoundaryBody`] adapter
/// (into the phase's raw marker load, SI), and holds the loads ([`hold`]). `loads` is in the
/// order of [`gather`].
pub(super) fn deliver(
    loads: &[LatticeLoad],
    units: &SceneUnits,
    filter: LoadFilter,
    grains: Option<&mut GrainPhase>,
    bubbles: Option<&mut BubblePhase>,
    disks: Option<Disks<'_>>,
) {
    let mut rest = loads;
    let mut take = |n: usize| {
        let (now, after) = rest.split_at(n);
        rest = after;
        now
    };
    let hydro = |l: &LatticeLoad| HydroLoad {
        force: l.force,
        torque: l.torque,
    };
    if let Some(phase) = grains.filter(|g| !g.on_cells) {
        let now = take(phase.dem.particles().len());
        for (index, l) in now.iter().enumerate() {
            GrainBoundary {
                phase: &mut *phase,
                index,
                units,
            }
            .set_hydro_load(hydro(l));
        }
        let g = phase;
        hold(
            now,
            units,
            filter,
            &mut g.previous,
            &mut g.marker,
            &mut g.held,
        );
    }
    if let Some(phase) = bubbles {
        let now = take(phase.bubbles.len());
        for (index, l) in now.iter().enumerate() {
            BubbleBoundary {
                phase: &mut *phase,
                index,
                units,
            }
            .set_hydro_load(hydro(l));
        }
        let b = phase;
        hold(
            now,
            units,
            filter,
            &mut b.previous,
            &mut b.marker,
            &mut b.held,
        );
    }
    if let Some((phase, periodic, extent)) = disks.filter(|(r, _, _)| !r.on_cells) {
        let now = take(phase.disks.len());
        for (index, l) in now.iter().enumerate() {
            let mut body = DiskBoundary {
                phase: &mut *phase,
                index,
                units,
                periodic,
                extent,
            };
            body.set_hydro_load(hydro(l));
        }
        let r = phase;
        hold(
            now,
            units,
            filter,
            &mut r.previous,
            &mut r.marker,
            &mut r.held,
        );
        if let Some(p) = &r.previous {
            r.now.clone_from(p);
        }
    }
}

/// Sets the held load (filtered marker reaction plus internal term) and the filtered marker
/// reaction from this step's raw marker reaction (in `marker`, SI, as [`deliver`] left it) and
/// the internal-fluid term of `loads` (lattice units).
fn hold(
    loads: &[LatticeLoad],
    units: &SceneUnits,
    filter: LoadFilter,
    previous: &mut Option<(Loads, Loads)>,
    marker: &mut Loads,
    held: &mut Loads,
) {
    let n = loads.len();
    let raw_m = marker.clone();
    let mut raw_i = Loads::new(n);
    for (k, l) in loads.iter().enumerate() {
        raw_i.force[k] = units.force_si(l.internal_force);
        raw_i.torque[k] = units.torque_si(l.internal_torque);
    }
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
