//! [`Simulation`]: the three-phase model built from a [`Scene`], one coupled step at a time.
//!
//! A bundle of phases, each `Option`al and built only when the scene has it
//! ([`FluidPhase`], [`GrainPhase`], [`BubblePhase`]), plus the unit scales and the clock. One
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
//!    damped ([`crate::phases::bubbles::WallContact`]);
//! 5. the light bodies' correction: one joint forcing with their velocity changes, added to the
//!    force field and the velocity before collide-and-stream, so that the fluid gets exactly
//!    minus what they took ([`FluidPhase::correct`]);
//! 6. fused collide-and-stream with the force field;
//! 7. bubble radii from the hydrostatic pressure (the markers follow next step);
//! 8. the divergence check ([`SimulationError::Diverged`] names step, time, place and cause).
//!
//! The fluid load on a body is the mean of this and the previous fluid step's load
//! ([`LoadFilter::TwoStepMean`], as for the coupling's rigid disks): the direct forcing leaves a
//! mode that alternates in sign from step to step, which a free light body would answer. The
//! impulse given to the bodies then equals that given to the fluid up to half of one step's
//! load at the ends of the run (no drift); [`Simulation::set_load_filter`] switches it off.

mod checks;
mod loads;
mod sources;

use checks::grain_error;
use loads::{gather, hold};
use sources::{BubbleSide, BubbleSources, GrainSources};

use crate::bodies::LoadFilter;
use crate::divergence::{FLUID_CHECK_INTERVAL, SimulationError};
use crate::phases::{BubblePhase, FluidPhase, GrainDraft, GrainPhase, sub_cycle_added_mass};
use crate::scene::Scene;
use crate::units::SceneUnits;
use ebullition_bubble::Drive;
use ebullition_ibm::{BodyKinematics, RigidResponse};
use glam::DVec2;
use rayon::prelude::*;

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
    pub(crate) load_filter: LoadFilter,
    pub(crate) fluid: Option<FluidPhase>,
    pub(crate) grains: Option<GrainPhase>,
    pub(crate) bubbles: Option<BubblePhase>,
    pub(crate) kinematics: Vec<BodyKinematics>,
    /// The fluid buffers hold the moments of the current populations on every row, read
    /// inside the last step's collide-and-stream ([`FluidPhase::stream_with_moments`]).
    pub(crate) moments_ready: bool,
}

impl Simulation {
    /// Builds what `scene` enables: a lattice only with a `[lattice]` section, a DEM only with
    /// grains, bubbles only with `[[bubble]]`s, the immersed boundary only with a lattice and
    /// bodies. Fails with the scene key, or with what the crates rejected.
    pub fn from_scene(scene: &Scene) -> Result<Self, SimulationError> {
        scene
            .validate()
            .map_err(|(key, message)| SimulationError::Scene { key, message })?;
        let dt_s = scene.dt();
        let units = SceneUnits {
            h_si: scene.lattice.as_ref().map_or(1.0, |l| l.spacing),
            dt_si: dt_s,
            rho_si: scene.fluid.density,
            thickness_si: scene.domain.thickness,
        };
        let draft = GrainDraft::new(scene)?;
        let bubbles = BubblePhase::new(scene)?;

        // The sub-step: C × the smallest critical step of every contact that can form.
        let safety = scene.dem.as_ref().map_or(0.1, |d| d.safety_factor);
        let substepping = scene.dem.as_ref().is_none_or(|d| d.substepping);
        let mut critical = draft.as_ref().map_or(f64::INFINITY, |g| g.critical_s);
        if let Some(b) = &bubbles {
            let k = crate::phases::bubbles::contact_law(scene).stiffness();
            let m_b = b.lightest_mass();
            let mut omega2 = 0.0f64;
            if k > 0.0 {
                omega2 = omega2.max(k / m_b); // a wall
                if b.bubbles.len() > 1 {
                    omega2 = omega2.max(2.0 * k / m_b);
                }
                if let Some(g) = &draft {
                    let m_g = g.lightest_mass();
                    omega2 = omega2.max(k * (m_b + m_g) / (m_b * m_g));
                }
            }
            if omega2 > 0.0 {
                critical = critical.min(2.0 / omega2.sqrt());
            }
        }
        let has_bodies = draft.is_some() || bubbles.is_some();
        let substeps = if !has_bodies {
            0
        } else if !critical.is_finite() {
            1
        } else if substepping {
            ((dt_s / (safety * critical)) * (1.0 - 1e-12))
                .ceil()
                .max(1.0) as usize
        } else if dt_s > critical {
            return Err(SimulationError::Setup {
                what: format!(
                    "dem-unstable: the fluid step {dt_s:.3e} s exceeds the contacts' critical \
                     step {critical:.3e} s with sub-cycling off; set dem.substepping = true or \
                     lower the step"
                ),
            });
        } else {
            1
        };
        let dt_sub_s = if substeps > 0 {
            dt_s / substeps as f64
        } else {
            0.0
        };
        let grains = match draft {
            Some(d) => Some(d.build(scene, dt_sub_s)?),
            None => None,
        };
        let mut kinematics = Vec::new();
        gather(&units, grains.as_ref(), bubbles.as_ref(), &mut kinematics);
        let mut implicit = Vec::with_capacity(kinematics.len());
        if let Some(g) = &grains {
            implicit.extend(std::iter::repeat_n(g.implicit, g.dem.particles().len()));
        }
        if let Some(b) = &bubbles {
            implicit.extend(std::iter::repeat_n(b.implicit, b.bubbles.len()));
        }
        let fluid = FluidPhase::new(scene, &units, &kinematics, &implicit)?;
        Ok(Simulation {
            units,
            dt_s,
            step: 0,
            substeps,
            dt_sub_s,
            height: scene.domain.height,
            width: scene.domain.width,
            walls: [
                scene.domain.x_edges == crate::scene::EdgePair::Wall,
                scene.domain.y_edges == crate::scene::EdgePair::Wall,
            ],
            load_filter: LoadFilter::TwoStepMean,
            fluid,
            grains,
            bubbles,
            kinematics,
            moments_ready: false,
        })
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
    pub fn fluid(&self) -> Option<&FluidPhase> {
        self.fluid.as_ref()
    }

    /// The fluid phase, mutably (e.g. to impose an initial flow).
    pub fn fluid_mut(&mut self) -> Option<&mut FluidPhase> {
        self.fluid.as_mut()
    }

    /// The grain phase, if the scene has grains.
    pub fn grains(&self) -> Option<&GrainPhase> {
        self.grains.as_ref()
    }

    /// The grain phase, mutably.
    pub fn grains_mut(&mut self) -> Option<&mut GrainPhase> {
        self.grains.as_mut()
    }

    /// The bubble phase, if the scene has bubbles.
    pub fn bubbles(&self) -> Option<&BubblePhase> {
        self.bubbles.as_ref()
    }

    /// The bubble phase, mutably.
    pub fn bubbles_mut(&mut self) -> Option<&mut BubblePhase> {
        self.bubbles.as_mut()
    }

    /// One coupled fluid step (see the module docs). On error the state is that of the failed
    /// step: do not step further.
    pub fn step(&mut self) -> Result<(), SimulationError> {
        let step = self.step + 1;
        let time_s = self.time_s();
        if let Some(fluid) = &mut self.fluid {
            gather(
                &self.units,
                self.grains.as_ref(),
                self.bubbles.as_ref(),
                &mut self.kinematics,
            );
            fluid.force_with(&self.kinematics, self.moments_ready)?;
            self.moments_ready = false;
            if let Some(im) = &fluid.immersed {
                let n_g = self.grains.as_ref().map_or(0, |g| g.dem.particles().len());
                let (on_grains, on_bubbles) = im.loads.split_at(n_g);
                if let Some(g) = &mut self.grains {
                    hold(
                        on_grains,
                        &self.units,
                        self.load_filter,
                        &mut g.previous,
                        &mut g.marker,
                        &mut g.held,
                    );
                }
                if let Some(b) = &mut self.bubbles {
                    hold(
                        on_bubbles,
                        &self.units,
                        self.load_filter,
                        &mut b.previous,
                        &mut b.marker,
                        &mut b.held,
                    );
                }
            }
        }
        self.respond()?;
        if self.substeps > 0 {
            self.advance_bodies(step, time_s)?;
        }
        if let Some(fluid) = &mut self.fluid {
            if step.is_multiple_of(FLUID_CHECK_INTERVAL) {
                // The whole lattice afresh after the step (with this step's force field).
                fluid.stream();
                fluid.check(true, &self.units, step, time_s)?;
            } else {
                // The velocity the collision uses, on the rows this step read, before the step
                // (which leaves the buffers alone) reads the next step's moments into them.
                fluid.check(false, &self.units, step, time_s)?;
                self.moments_ready = fluid.stream_with_moments();
            }
        }
        self.step = step;
        self.check_bodies(step)?;
        Ok(())
    }

    /// The implicit added mass: the IBM response of every body that takes it (grains and
    /// bubbles with `ibm.implicit_added_mass`), its mass K = −J Δt in SI, and the grains'
    /// added masses for the sub-cycle (the bubbles' are set with their virtual mass).
    fn respond(&mut self) -> Result<(), SimulationError> {
        let Some(im) = self.fluid.as_ref().and_then(|f| f.immersed.as_ref()) else {
            return Ok(());
        };
        let view = self
            .fluid
            .as_ref()
            .map(|f| f.buffers.view())
            .expect("a fluid");
        let n_g = self.grains.as_ref().map_or(0, |g| g.dem.particles().len());
        let grains = self.grains.as_ref().is_some_and(|g| g.implicit);
        let bubbles = self.bubbles.as_ref().is_some_and(|b| b.implicit);
        let range = match (grains, bubbles) {
            (false, false) => return Ok(()),
            (true, true) => 0..im.kinematics.len(),
            (true, false) => 0..n_g,
            (false, true) => n_g..im.kinematics.len(),
        };
        let offset = range.start;
        let responses: Vec<RigidResponse> = range
            .into_par_iter()
            .map(|body| RigidResponse::of(&im.ibm, body, &im.kinematics[body], &view))
            .collect();
        let mass = |r: &RigidResponse| self.units.response_mass_si(&r.jacobian());
        if let Some(g) = &mut self.grains
            && grains
        {
            let (mut m, mut i_a) = (Vec::with_capacity(n_g), Vec::with_capacity(n_g));
            for k in 0..n_g {
                let km = mass(&responses[k - offset]);
                g.response_mass[k] = km;
                let (m0, i0) = g.base_added[k];
                let (t, r) = sub_cycle_added_mass(&km);
                m.push(m0 + t);
                i_a.push(i0 + r);
            }
            g.dem.set_added_masses(&m, &i_a)?;
        }
        if let Some(b) = &mut self.bubbles
            && bubbles
        {
            for k in 0..b.bubbles.len() {
                b.response_mass[k] = mass(&responses[n_g + k - offset]);
            }
        }
        Ok(())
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
        for s in 0..self.substeps {
            let t = t0 + s as f64 * dt;
            if let Some(g) = &mut self.grains {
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
        self.finish_implicit(&starts)?;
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

    /// The end of an implicit step. The fluid gets the correction of every implicit body for
    /// its velocity change δV over the step ([`FluidPhase::correct`]: the markers then move with
    /// the new velocities within the step, and the impulses balance exactly). Each body took
    /// ½ (K_xx + K_yy) and K_ωω of its response mass K as added mass over the sub-cycle; the
    /// rest of what the correction gives it (cross terms, K_xx ≠ K_yy near a wall, the
    /// neighbours' share in a packing) a bubble gets now as a velocity change, a grain as a
    /// load over the next step (`GrainPhase::implicit_carry`). `bubble_starts`: the bubbles'
    /// velocities before the sub-cycle.
    fn finish_implicit(&mut self, bubble_starts: &[(DVec2, f64)]) -> Result<(), SimulationError> {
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
        let n_g = self.grains.as_ref().map_or(0, |g| g.dem.particles().len());
        let units = self.units;
        let dt_f = self.dt_s;
        let change_si: Vec<(DVec2, f64)> = bodies
            .iter()
            .map(|&b| {
                if b < n_g {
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
        let loads = fluid.correct(&change)?;
        for ((&b, l), &(du, dw)) in bodies.iter().zip(&loads).zip(&change_si) {
            let marker = (units.force_si(l.force), units.torque_si(l.torque));
            let total = (
                marker.0 + units.force_si(l.internal_force),
                marker.1 + units.torque_si(l.internal_torque),
            );
            if b < n_g {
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

#[cfg(test)]
mod tests;
