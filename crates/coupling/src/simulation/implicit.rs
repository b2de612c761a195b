//! The implicit added mass of the light bodies (stage 3 and the end of stage 5): their
//! response masses K = −J Δt before the sub-cycle, and the correction of the fluid with their
//! velocity changes after it, which gives each body the rest of what the fluid gives it.

use super::Simulation;
use super::profile::Lap;
use crate::InternalFluidTerm;
use crate::divergence::SimulationError;
use crate::phases::sub_cycle_added_mass;
use ebullition_bubble::Drive;
use ebullition_ibm::RigidResponse;
use glam::DVec2;
use rayon::prelude::*;

impl Simulation {
    /// The implicit added mass: the IBM response of every body that takes it (grains and
    /// bubbles with `ibm.implicit_added_mass`), its mass K = −J Δt in SI, and the grains'
    /// added masses for the sub-cycle (the bubbles' are set with their virtual mass).
    pub(super) fn respond(&mut self) -> Result<(), SimulationError> {
        let Some(fluid) = self.fluid.as_ref() else {
            return Ok(());
        };
        let Some(im) = fluid.immersed.as_ref() else {
            return Ok(());
        };
        let view = fluid.buffers.view();
        let n_g = self.immersed_grains();
        let n_b = self.bubbles.as_ref().map_or(0, |b| b.bubbles.len());
        let grains = self.grains.as_ref().is_some_and(|g| g.implicit);
        let bubbles = self.bubbles.as_ref().is_some_and(|b| b.implicit);
        let disks = self.rigid.as_ref().is_some_and(|r| r.implicit());
        // The bodies that take the response, in the immersed boundary's order.
        let mut chosen: Vec<usize> = Vec::new();
        if grains {
            chosen.extend(0..n_g);
        }
        if bubbles {
            chosen.extend(n_g..n_g + n_b);
        }
        if disks {
            chosen.extend(n_g + n_b..im.kinematics.len());
        }
        if chosen.is_empty() {
            return Ok(());
        }
        let responses: Vec<RigidResponse> = chosen
            .par_iter()
            .map(|&body| RigidResponse::of(&im.ibm, body, &im.kinematics[body], &view))
            .collect();
        // K = −J Δt; without the internal-fluid term the body's load is the markers' alone,
        // and so is its Jacobian.
        let internal = im.internal_term;
        let units = self.units;
        let mass = |k: usize| {
            let r = &responses[k];
            let j = match internal {
                InternalFluidTerm::Included => r.jacobian(),
                InternalFluidTerm::Omitted => r.marker_jacobian(),
            };
            units.response_mass_si(&j)
        };
        let mut k = 0;
        if let Some(g) = &mut self.grains
            && grains
        {
            let (mut m, mut i_a) = (Vec::with_capacity(n_g), Vec::with_capacity(n_g));
            for i in 0..n_g {
                let km = mass(k);
                k += 1;
                g.response_mass[i] = km;
                let (m0, i0) = g.base_added[i];
                let (t, r) = sub_cycle_added_mass(&km);
                m.push(m0 + t);
                i_a.push(i0 + r);
            }
            g.dem.set_added_masses(&m, &i_a)?;
        }
        if let Some(b) = &mut self.bubbles
            && bubbles
        {
            for i in 0..n_b {
                b.response_mass[i] = mass(k);
                k += 1;
            }
        }
        if let Some(r) = &mut self.rigid
            && disks
        {
            for i in 0..r.disks.len() {
                r.response_mass[i] = mass(k);
                k += 1;
            }
        }
        Ok(())
    }

    /// The end of an implicit step. The fluid gets the correction of every implicit body for
    /// its velocity change δV over the step ([`FluidPhase::correct`]: the markers then move with
    /// the new velocities within the step, and the impulses balance exactly). Each body took
    /// ½ (K_xx + K_yy) and K_ωω of its response mass K as added mass over the sub-cycle; the
    /// rest of what the correction gives it (cross terms, K_xx ≠ K_yy near a wall, the
    /// neighbours' share in a packing) a bubble gets now as a velocity change, a grain as a
    /// load over the next step (`GrainPhase::implicit_carry`). `bubble_starts`: the bubbles'
    /// velocities before the sub-cycle.
    pub(super) fn finish_implicit(
        &mut self,
        bubble_starts: &[(DVec2, f64)],
    ) -> Result<(), SimulationError> {
        let n_g = self.immersed_grains();
        let Some(fluid) = &mut self.fluid else {
            return Ok(());
        };
        let Some(bodies) = fluid
            .immersed
            .as_ref()
            .and_then(|im| im.correction.as_ref())
            .map(|c| c.bodies.clone())
        else {
            return Ok(());
        };
        let n_gb = n_g + self.bubbles.as_ref().map_or(0, |b| b.bubbles.len());
        let units = self.units;
        let dt_f = self.dt_s;
        let change_si: Vec<(DVec2, f64)> = bodies
            .iter()
            .map(|&b| {
                if b >= n_gb {
                    self.rigid.as_ref().expect("rigid disks").change(b - n_gb)
                } else if b < n_g {
                    let g = self.grains.as_ref().expect("grains");
                    let p = g.dem.particles();
                    let (u0, w0) = g.start_velocity[b];
                    (p.velocity[b] - u0, p.angular_velocity[b] - w0)
                } else {
                    let bb = &self.bubbles.as_ref().expect("bubbles").bubbles;
                    let (u0, w0) = bubble_starts[b - n_g];
                    (
                        bb.velocities()[b - n_g] - u0,
                        bb.angular_velocities()[b - n_g] - w0,
                    )
                }
            })
            .collect();
        let change: Vec<(DVec2, f64)> = change_si
            .iter()
            .map(|&(du, dw)| (units.velocity_lattice(du), units.rate_lattice(dw)))
            .collect();
        let lap = Lap::start(self.profile.is_some());
        let loads = fluid.correct(&change)?;
        lap.stop(&mut self.profile, |p| &mut p.correction_s);
        for ((&b, l), &(du, dw)) in bodies.iter().zip(&loads).zip(&change_si) {
            let marker = (units.force_si(l.force), units.torque_si(l.torque));
            let total = (
                marker.0 + units.force_si(l.internal_force),
                marker.1 + units.torque_si(l.internal_torque),
            );
            if b >= n_gb {
                let internal = (
                    units.force_si(l.internal_force),
                    units.torque_si(l.internal_torque),
                );
                let r = self.rigid.as_mut().expect("rigid disks");
                r.correct(b - n_gb, marker, internal, dt_f);
            } else if b < n_g {
                let g = self.grains.as_mut().expect("grains");
                let (t, r) = sub_cycle_added_mass(&g.response_mass[b]);
                g.implicit_carry.force[b] = total.0 + t * du / dt_f;
                g.implicit_carry.torque[b] = total.1 + r * dw / dt_f;
            } else {
                let k = b - n_g;
                let bp = self.bubbles.as_mut().expect("bubbles");
                bp.implicit_load.force[k] = total.0;
                bp.implicit_load.torque[k] = total.1;
                bp.implicit_marker.force[k] = marker.0;
                bp.implicit_marker.torque[k] = marker.1;
                let (t, r) = sub_cycle_added_mass(&bp.response_mass[k]);
                let rest = (total.0 * dt_f + t * du, total.1 * dt_f + r * dw);
                let mass = bp.bubbles.masses()[k] + bp.added_mass(k);
                let (v, radius) = (bp.bubbles.volume_of(k), bp.bubbles.radii()[k]);
                let inertia = bp.bubbles.moment_of_inertia(k)
                    + bp.virtual_mass.added_inertia(bp.rho_fluid, v, radius)
                    + r;
                let mut u = bp.bubbles.velocities()[k] + rest.0 / mass;
                if let Drive::VerticalVelocity { velocity } = bp.bubbles.drives()[k] {
                    u.y = velocity;
                }
                let w = bp.bubbles.angular_velocities()[k] + rest.1 / inertia;
                bp.bubbles.set_velocity(k, u);
                bp.bubbles.set_angular_velocity(k, w);
            }
        }
        Ok(())
    }
}
