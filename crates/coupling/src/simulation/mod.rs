//! [`Simulation`]: the three-phase model built from a [`Scene`], one coupled step at a time.
//!
//! A bundle of phases, each `Option`al and built only when the scene has it
//! (the fluid, grain, bubble and rigid-disk phases, private to the crate), plus the unit scales and the clock. One
//! [`Simulation::step`] is one fluid step Δt, in the order of ARCHITECTURE.md:
//!
//! 1. fluid moments ρ, u* (only on the rows the IBM reads);
//! 2. immersed boundary, iterated, for every body (grains at κR, then bubbles at R with the
//!    growth term Ṙ n̂); each body gets the markers' reaction plus the internal-fluid term;
//! 3. the light bodies' (bubbles', and grains' lighter than 1.2 ρ_f) response mass
//!    K = −J Δt from the IBM's linear response to their rigid motion;
//! 4. grains and bubbles sub-cycled together over n_sub = ⌈Δt/Δt_DEM⌉ sub-steps (Δt_DEM = C ×
//!    the critical step of grain–grain, grain–wall, bond, bubble–grain, bubble–wall and
//!    bubble–bubble contacts, added masses included): the fluid loads are held, gravity with
//!    buoyancy (ρ − ρ_f) V g, contacts, bonds and the bubble–grain forces (equal and opposite,
//!    from one evaluation, with a critical dashpot) are recomputed every sub-step; light bodies
//!    carry K as added mass, heavy grains the virtual mass C_V ρ_f V with the acceleration of
//!    the last step (constant extrapolation); bubbles meet the walls at the kernel's reach,
//!    damped (the phase's wall contact);
//! 5. the light bodies' correction: one joint forcing with their velocity changes, added to the
//!    force field and the velocity before collide-and-stream, so that the fluid gets exactly
//!    minus what they took (the fluid phase's `correct`);
//! 6. with grains or rigid disks on partially saturated cells (`[coupling] grains = "psm"`,
//!    [`SimulationBuilder::rigid_coupling`]), their cover from the disks as the sub-cycle left
//!    them; fused collide-and-stream with the force field
//!    (and the solid term of the covered cells), then each grain's exchanged force, torque and
//!    internal-fluid term, held over the next step's sub-cycle (the phase's `solid`);
//! 7. bubble radii from the hydrostatic pressure (the markers follow next step);
//! 8. the divergence check ([`SimulationError::Diverged`] names step, time, place and cause).
//!
//! The fluid load on a body is the mean of this and the previous fluid step's load
//! ([`LoadFilter::TwoStepMean`], as for the coupling's rigid disks): the direct forcing leaves a
//! mode that alternates in sign from step to step, which a free light body would answer. The
//! impulse given to the bodies then equals that given to the fluid up to half of one step's
//! load at the ends of the run (no drift); [`Simulation::set_load_filter`] switches it off.

mod advance;
mod builder;
mod checks;
mod implicit;
mod loads;
mod profile;
mod sources;

pub use advance::Advance;
pub use builder::{MAX_SUBSTEPS, SimulationBuilder};
pub use profile::StepProfile;

use profile::Lap;

use checks::grain_error;
use loads::{deliver, gather};
use sources::{BubbleSide, BubbleSources, GrainSources};

use crate::bodies::LoadFilter;
use crate::divergence::{FLUID_CHECK_INTERVAL, SimulationError};
use crate::phases::solid::SolidBodies;
use crate::phases::{BubblePhase, FluidPhase, GrainPhase};
use crate::rigid::{Motion, RigidPhase};
use crate::scene::Scene;
use crate::units::SceneUnits;
use ebullition_ibm::BodyKinematics;
use glam::DVec2;

/// How the grains' virtual mass extrapolates their acceleration: constant (a_ex = aⁿ), not
/// linear, because contacts make a grain's acceleration jump and 2aⁿ − aⁿ⁻¹ doubles the jump
/// (docs/journal/2026-12-coupling.md, "Virtual mass").
const GRAIN_EXTRAPOLATION: ebullition_ibm::Extrapolation = ebullition_ibm::Extrapolation::Constant;

/// The three-phase model of one scene (see the module docs).
#[derive(Clone, Debug)]
pub struct Simulation {
    pub(crate) units: SceneUnits,
    pub(crate) dt_s: f64,
    pub(crate) step: u64,
    pub(crate) substeps: usize,
    pub(crate) dt_sub_s: f64,
    pub(crate) height: f64,
    pub(crate) width: f64,
    pub(crate) walls: [bool; 2],
    /// Which axes are periodic (x, y).
    pub(crate) periodic: [bool; 2],
    pub(crate) load_filter: LoadFilter,
    pub(crate) fluid: Option<FluidPhase>,
    pub(crate) grains: Option<GrainPhase>,
    pub(crate) bubbles: Option<BubblePhase>,
    pub(crate) rigid: Option<RigidPhase>,
    /// The bodies on partially saturated cells (grains, rigid disks), if any.
    pub(crate) solid: Option<SolidBodies>,
    pub(crate) kinematics: Vec<BodyKinematics>,
    /// The fluid buffers hold the moments of the current populations on every row, read
    /// inside the last step's collide-and-stream ([`FluidPhase::stream_with_moments`]).
    pub(crate) moments_ready: bool,
    /// Where the step time goes, while profiling.
    pub(crate) profile: Option<StepProfile>,
}

impl Simulation {
    /// Builds what `scene` enables: a lattice only with a `[lattice]` section, a DEM only with
    /// grains, bubbles only with `[[bubble]]`s, the immersed boundary only with a lattice and
    /// bodies. Fails with the scene key, or with what the crates rejected. A
    /// [`SimulationBuilder`] adds what a scene file cannot say (rigid disks, open edges).
    pub fn from_scene(scene: &Scene) -> Result<Self, SimulationError> {
        SimulationBuilder::new(scene).build()
    }

    /// A builder starting from `scene`.
    pub fn builder(scene: &Scene) -> SimulationBuilder {
        SimulationBuilder::new(scene)
    }

    /// Starts the fluid from the velocity field `ux`, `uy` (m/s, one value per cell, index
    /// `i + nx j`) at the reference density, with the non-equilibrium part of the populations
    /// from the velocity gradient (a developed flow starts without a viscous transient). Only
    /// before the first step.
    pub fn initialise_flow(&mut self, ux: &[f64], uy: &[f64]) -> Result<(), SimulationError> {
        if self.step > 0 {
            return Err(SimulationError::Setup {
                what: "initialise_flow: the flow is set before the first step".into(),
            });
        }
        let Some(fluid) = &mut self.fluid else {
            return Err(SimulationError::Setup {
                what: "initialise_flow: the scene has no lattice".into(),
            });
        };
        let to_lattice = |u: &[f64]| -> Vec<f64> {
            u.iter()
                .map(|&v| self.units.velocity_lattice(DVec2::new(v, 0.0)).x)
                .collect()
        };
        let (ux, uy) = (to_lattice(ux), to_lattice(uy));
        let rho = vec![1.0; ux.len()];
        fluid.lattice.initialise(
            &rho,
            &ux,
            &uy,
            ebullition_lbm::NonEquilibrium::FromVelocityGradient,
        )?;
        self.moments_ready = false;
        Ok(())
    }

    /// Changes how rigid disk `index` moves from the next step on (e.g. a prescribed velocity
    /// that changes in time). Fails for an index that does not exist.
    pub fn set_rigid_motion(
        &mut self,
        index: usize,
        motion: Motion,
    ) -> Result<(), SimulationError> {
        match self.rigid.as_mut().and_then(|r| r.disks.get_mut(index)) {
            Some(d) => {
                d.motion = motion;
                Ok(())
            }
            None => Err(SimulationError::Setup {
                what: format!("set_rigid_motion: there is no rigid disk {index}"),
            }),
        }
    }

    /// Sets the uniform acceleration of the fluid (m/s²) from the next step on, replacing the
    /// one the builder set (gravity in the fluid, if the scene has it, stays).
    pub fn set_fluid_acceleration(&mut self, acceleration: DVec2) -> Result<(), SimulationError> {
        let Some(fluid) = &mut self.fluid else {
            return Err(SimulationError::Setup {
                what: "set_fluid_acceleration: the scene has no lattice".into(),
            });
        };
        let a = DVec2::new(
            self.units.acceleration_lattice(acceleration.x),
            self.units.acceleration_lattice(acceleration.y),
        );
        let g = fluid.gravity_force;
        fluid.lattice.set_uniform_force([g[0] + a.x, g[1] + a.y])?;
        // The moments read inside the last collide-and-stream carry the old force's shift.
        self.moments_ready = false;
        Ok(())
    }

    /// Chooses how fluid loads of successive steps are combined (default
    /// [`LoadFilter::TwoStepMean`]; see the module docs).
    pub fn set_load_filter(&mut self, filter: LoadFilter) {
        self.load_filter = filter;
    }

    /// The unit scales.
    pub fn units(&self) -> &SceneUnits {
        &self.units
    }

    /// The fluid step Δt (s).
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// What the packing's settling did before the run (`packing.settle = "dry"`; `None`
    /// without it, and after a resume from a checkpoint, which holds the settled state).
    pub fn settled(&self) -> Option<&crate::SettleReport> {
        self.grains.as_ref().and_then(|g| g.settled.as_ref())
    }

    /// Fluid steps taken.
    pub fn step_count(&self) -> u64 {
        self.step
    }

    /// Simulated time (s): steps × Δt.
    pub fn time_s(&self) -> f64 {
        self.step as f64 * self.dt_s
    }

    /// DEM sub-steps per fluid step (0 without bodies).
    pub fn substeps(&self) -> usize {
        self.substeps
    }

    /// The DEM sub-step (s; 0 without bodies).
    pub fn dt_sub_s(&self) -> f64 {
        self.dt_sub_s
    }

    /// The fluid phase, if the scene has a lattice.
    pub(crate) fn fluid(&self) -> Option<&FluidPhase> {
        self.fluid.as_ref()
    }

    /// The grain phase, if the scene has grains.
    pub(crate) fn grains(&self) -> Option<&GrainPhase> {
        self.grains.as_ref()
    }

    /// How many grains are on the immersed boundary (they come first in its body order): all of
    /// them, or none when they are on partially saturated cells.
    pub(crate) fn immersed_grains(&self) -> usize {
        self.grains
            .as_ref()
            .filter(|g| !g.on_cells)
            .map_or(0, |g| g.dem.particles().len())
    }

    /// The bubble phase, if the scene has bubbles.
    pub(crate) fn bubbles(&self) -> Option<&BubblePhase> {
        self.bubbles.as_ref()
    }

    /// One coupled fluid step (see the module docs). On error the state is that of the failed
    /// step: do not step further.
    pub fn step(&mut self) -> Result<(), SimulationError> {
        let on = self.profile.is_some();
        let whole = Lap::start(on);
        let step = self.step + 1;
        let time_s = self.time_s();
        if let Some(b) = &mut self.bubbles {
            // The time at the end of this step, as `time_s` will report it.
            b.ramp_drives(step as f64 * self.dt_s);
        }
        let (periodic, extent) = (self.periodic, DVec2::new(self.width, self.height));
        if let Some(fluid) = &mut self.fluid {
            let lap = Lap::start(on);
            let disks = self.rigid.as_mut().map(|r| (r, periodic, extent));
            gather(
                &self.units,
                self.grains.as_mut(),
                self.bubbles.as_mut(),
                disks,
                &mut self.kinematics,
            );
            let moments_s = fluid.force_with(&self.kinematics, self.moments_ready)?;
            self.moments_ready = false;
            if let Some(im) = &fluid.immersed {
                let disks = self.rigid.as_mut().map(|r| (r, periodic, extent));
                deliver(
                    &im.loads,
                    &self.units,
                    self.load_filter,
                    self.grains.as_mut(),
                    self.bubbles.as_mut(),
                    disks,
                );
            }
            lap.stop(&mut self.profile, |p| &mut p.forcing_s);
            if let (Some(p), Some(s)) = (self.profile.as_mut(), moments_s) {
                p.moments_s += s;
                p.moments_reads += 1;
            }
        }
        let lap = Lap::start(on);
        self.respond()?;
        lap.stop(&mut self.profile, |p| &mut p.response_s);
        if self.substeps > 0 {
            let lap = Lap::start(on);
            self.advance_bodies(step, time_s)?;
            lap.stop(&mut self.profile, |p| &mut p.bodies_s);
        }
        if let (Some(fluid), Some(solid)) = (&mut self.fluid, &mut self.solid) {
            let lap = Lap::start(on);
            let (units, grains, rigid) = (&self.units, &self.grains, &self.rigid);
            solid.cover(
                &mut fluid.lattice,
                |disks| {
                    if let Some(g) = grains.as_ref().filter(|g| g.on_cells) {
                        let p = g.dem.particles();
                        disks.extend(
                            (0..p.len()).map(|k| SolidBodies::grain_disk(p, k, g.kappa, units)),
                        );
                    }
                    if let Some(r) = rigid.as_ref().filter(|r| r.on_cells) {
                        disks.extend(r.disks.iter().map(|d| SolidBodies::rigid_disk(d, units)));
                    }
                },
                periodic,
            )?;
            lap.stop(&mut self.profile, |p| &mut p.cover_s);
        }
        if let Some(fluid) = &mut self.fluid {
            if step.is_multiple_of(FLUID_CHECK_INTERVAL) {
                // The whole lattice afresh after the step (with this step's force field).
                let lap = Lap::start(on);
                fluid.stream();
                lap.stop(&mut self.profile, |p| &mut p.stream_s);
                let lap = Lap::start(on);
                fluid.check(true, &self.units, step, time_s)?;
                lap.stop(&mut self.profile, |p| &mut p.checks_s);
                if let Some(p) = &mut self.profile {
                    p.stream_steps += 1;
                }
            } else {
                // The velocity the collision uses, on the rows this step read, before the step
                // (which leaves the buffers alone) reads the next step's moments into them.
                let lap = Lap::start(on);
                fluid.check(false, &self.units, step, time_s)?;
                lap.stop(&mut self.profile, |p| &mut p.checks_s);
                let lap = Lap::start(on);
                self.moments_ready = fluid.stream_with_moments();
                let with_moments = self.moments_ready;
                lap.stop(&mut self.profile, |p| {
                    if with_moments {
                        &mut p.stream_moments_s
                    } else {
                        &mut p.stream_s
                    }
                });
                if let Some(p) = &mut self.profile {
                    if with_moments {
                        p.stream_moments_steps += 1;
                    } else {
                        p.stream_steps += 1;
                    }
                }
            }
        }
        if let (Some(fluid), Some(solid)) = (&self.fluid, &mut self.solid) {
            let lap = Lap::start(on);
            solid.take_exchange(&fluid.lattice, periodic);
            let (n_g, n_r) = (solid.grains, solid.rigid);
            if let Some(g) = self.grains.as_mut().filter(|g| g.on_cells) {
                solid.loads_si(0..n_g, &self.units, &mut g.held, &mut g.marker, None);
            }
            if let Some(r) = self.rigid.as_mut().filter(|r| r.on_cells) {
                let (exchange, internal) = &mut r.now;
                solid.loads_si(
                    n_g..n_g + n_r,
                    &self.units,
                    &mut r.held,
                    exchange,
                    Some(internal),
                );
                r.marker.clone_from(exchange);
            }
            lap.stop(&mut self.profile, |p| &mut p.cover_s);
        }
        self.step = step;
        let lap = Lap::start(on);
        self.check_bodies(step)?;
        lap.stop(&mut self.profile, |p| &mut p.checks_s);
        whole.stop(&mut self.profile, |p| &mut p.total_s);
        if let Some(p) = &mut self.profile {
            p.steps += 1;
        }
        Ok(())
    }

    /// Switches the step profile on (from zero) or off ([`StepProfile`]).
    pub fn set_profiling(&mut self, on: bool) {
        self.profile = on.then(StepProfile::default);
    }

    /// The step profile since profiling was switched on; `None` while it is off.
    pub fn profile(&self) -> Option<&StepProfile> {
        self.profile.as_ref()
    }

    /// Stage 4 and 5: the sub-cycle of grains and bubbles, virtual mass, growth.
    fn advance_bodies(&mut self, step: u64, t0: f64) -> Result<(), SimulationError> {
        let dt_f = self.dt_s;
        if let Some(b) = &mut self.bubbles {
            b.prepare_virtual_mass()?;
        }
        if let Some(g) = &mut self.grains {
            g.start_velocity.clear();
            let p = g.dem.particles();
            g.start_velocity.extend(
                p.velocity
                    .iter()
                    .copied()
                    .zip(p.angular_velocity.iter().copied()),
            );
        }
        let starts: Vec<(DVec2, f64)> = self.bubbles.as_ref().map_or_else(Vec::new, |b| {
            b.bubbles
                .velocities()
                .iter()
                .copied()
                .zip(b.bubbles.angular_velocities().iter().copied())
                .collect()
        });
        let dt = self.dt_sub_s;
        let on = self.profile.is_some();
        for s in 0..self.substeps {
            let t = t0 + s as f64 * dt;
            if let Some(g) = &mut self.grains {
                let lap = Lap::start(on);
                let result = match &mut self.bubbles {
                    Some(b) => {
                        let mut src = GrainSources {
                            held: &g.held,
                            virtual_load: g.virtual_mass.then_some(&g.virtual_load),
                            carry: g.implicit.then_some(&g.implicit_carry),
                            gravity: g.gravity,
                            bubbles: Some(BubbleSide {
                                law: &b.interaction,
                                view: b.bubbles.view(),
                                now: &mut b.contact,
                                before: &mut b.contact_before,
                                dashpot: b.immersed.then_some(&b.dashpot),
                            }),
                        };
                        g.dem.step(&mut src)
                    }
                    None => {
                        let mut src = GrainSources {
                            held: &g.held,
                            virtual_load: g.virtual_mass.then_some(&g.virtual_load),
                            carry: g.implicit.then_some(&g.implicit_carry),
                            gravity: g.gravity,
                            bubbles: None,
                        };
                        g.dem.step(&mut src)
                    }
                };
                result.map_err(|e| grain_error(e, step, t0, g))?;
                lap.stop(&mut self.profile, |p| &mut p.dem_s);
            }
            if let Some(b) = &mut self.bubbles {
                let mut src = BubbleSources {
                    held: &b.held,
                    contact: self
                        .grains
                        .is_some()
                        .then_some((&b.contact, &b.contact_before)),
                    phase_gravity: b.gravity,
                    walls: &mut b.walls,
                    pairs: b.pairs,
                };
                b.integrator.step(&mut b.bubbles, t, dt, &mut src);
            }
        }
        if let Some(g) = &mut self.grains {
            let n_before = g.breakage_steps.len();
            let n_now = g.dem.breakages().len();
            g.breakage_steps
                .extend(std::iter::repeat_n(step, n_now - n_before));
            if g.virtual_mass {
                // The extrapolated force is held over the next fluid step like the fluid load
                // (the added mass itself sits in the particles since the build).
                let p = g.dem.particles();
                for (i, (u0, w0)) in g.start_velocity.iter().enumerate() {
                    let a = (p.velocity[i] - *u0) / dt_f;
                    let alpha = (p.angular_velocity[i] - w0) / dt_f;
                    g.history[i].record(a, alpha);
                    let (a_ex, alpha_ex) = g.history[i].extrapolated(GRAIN_EXTRAPOLATION);
                    let (f, t) = (p.added_mass[i] * a_ex, p.added_inertia[i] * alpha_ex);
                    g.virtual_load.force[i] = f;
                    g.virtual_load.torque[i] = t;
                }
            }
        }
        if let Some(r) = &mut self.rigid {
            r.advance(dt_f);
        }
        self.finish_implicit(&starts)?;
        if let Some(r) = &mut self.rigid {
            r.finish(dt_f);
        }
        if let Some(b) = &mut self.bubbles {
            for (i, (u0, w0)) in starts.iter().enumerate() {
                let a = (b.bubbles.velocities()[i] - *u0) / dt_f;
                let alpha = (b.bubbles.angular_velocities()[i] - w0) / dt_f;
                b.history[i].record(a, alpha);
            }
            b.bubbles.grow(&b.hydrostatic, dt_f);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
