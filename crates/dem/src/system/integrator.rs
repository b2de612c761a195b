//! The integrator: velocity Verlet steps, with force sources evaluated every step
//! ([`Dem::step`]) or held over sub-steps ([`Dem::advance`]).
//!
//! # Integrator: velocity Verlet
//!
//! Velocity Verlet (kick–drift–kick) because it is second order, symplectic for the
//! conservative part (the energy of elastic contacts does not drift) and needs one force
//! evaluation per step; symplectic Euler is only first order. Per step Δt:
//!
//! 1. v½ = vⁿ + Δt/2 · aⁿ, xⁿ⁺¹ = xⁿ + Δt v½ (the same for ω and θ);
//! 2. the velocity-dependent forces (dashpots, global damping) use the predicted velocity
//!    v* = v½ + Δt/2 · aⁿ, which is second-order accurate at tⁿ⁺¹ (using v½ instead would make
//!    every dashpot first order); the tangential springs grow by the exact drift v½ Δt;
//! 3. aⁿ⁺¹ from all forces at xⁿ⁺¹, then vⁿ⁺¹ = v½ + Δt/2 · aⁿ⁺¹.
//!
//! The body equation is (m + m_a) a = F_contact + F_bond + F_sources + F_extra − c m v with
//! c the global (mass-proportional) damping rate, and the same for rotation with I.
//!
//! # Sub-cycling
//!
//! [`Dem::advance`] evaluates the force sources once, holds them over ⌈Δt_outer/Δt⌉ equal
//! sub-steps and recomputes contacts and bonds every sub-step; the held loads' impulse over the
//! outer step is exactly F Δt_outer.

use super::Dem;
use crate::contact::linear_spring_dashpot as lsd;
use crate::error::DemError;
use crate::force::{BodyView, ForceSource, Loads};
use crate::particles::Particles;
use glam::DVec2;
use rayon::prelude::*;

/// Particles per task in the per-step loops: about four tasks per thread, between 256 and
/// 4096. Every per-particle and per-pair result is computed independently of the split, so
/// the split may follow the thread count without changing any result.
pub(super) fn step_grain(n: usize) -> usize {
    (n / (4 * rayon::current_num_threads()).max(1)).clamp(256, 4096)
}

/// What the integrator carries from step to step, besides the particles.
#[derive(Clone, Debug)]
pub(super) struct IntegratorState {
    /// The simulated time (s).
    pub(super) time: f64,
    /// Steps (sub-steps) taken.
    pub(super) steps: u64,
    /// Total force per particle at the current time (N), used by the next kick.
    pub(super) force: Vec<DVec2>,
    /// Total torque per particle at the current time (N·m).
    pub(super) torque: Vec<f64>,
    /// Predicted velocities v* at the force time (m/s).
    pub(super) vel_pred: Vec<DVec2>,
    /// Predicted angular velocities at the force time (rad/s).
    pub(super) angvel_pred: Vec<f64>,
    /// 1/(m + m_a), 0 for fixed particles.
    pub(super) inv_mass: Vec<f64>,
    /// 1/(I + I_a), 0 for fixed particles.
    pub(super) inv_inertia: Vec<f64>,
    /// Set by `particles_mut`: derived arrays and the neighbour list are refreshed next step.
    pub(super) dirty: bool,
    /// Whether any extra force or torque is non-zero (refreshed with the inverse masses).
    pub(super) has_extra: bool,
    /// Pair, wall and bond forces of each particle's own pairs (N).
    pub(super) own_force: Vec<DVec2>,
    /// Pair, wall and bond torques of each particle's own pairs (N·m).
    pub(super) own_torque: Vec<f64>,
}

impl IntegratorState {
    /// The state at t = 0 of `particles`, before any force is known.
    pub(super) fn new(particles: &Particles) -> Self {
        let n = particles.len();
        Self {
            time: 0.0,
            steps: 0,
            force: vec![DVec2::ZERO; n],
            torque: vec![0.0; n],
            vel_pred: particles.velocity.clone(),
            angvel_pred: particles.angular_velocity.clone(),
            inv_mass: vec![0.0; n],
            inv_inertia: vec![0.0; n],
            dirty: false,
            has_extra: false,
            own_force: vec![DVec2::ZERO; n],
            own_torque: vec![0.0; n],
        }
    }
}

/// The loads of the force sources: scratch and the part included in the stored forces.
#[derive(Clone, Debug)]
pub(super) struct ExternalLoads {
    /// Scratch: the loads being evaluated.
    pub(super) ext: Loads,
    /// The loads included in the stored forces.
    pub(super) last: Loads,
    /// Whether the sources were evaluated at the current time already.
    pub(super) primed: bool,
}

impl ExternalLoads {
    /// No loads yet, for `n` particles.
    pub(super) fn new(n: usize) -> Self {
        Self {
            ext: Loads::new(n),
            last: Loads::new(n),
            primed: false,
        }
    }
}

impl Dem {
    /// One step of Δt ([`Dem::dt_s`]) with `sources` evaluated at the new positions every step.
    /// Sources see the positions at t + Δt and the predicted velocities v* (second-order
    /// accurate at t + Δt), as the dashpots do.
    ///
    /// Fails only if the state becomes non-finite ([`DemError::Diverged`]).
    pub fn step(&mut self, sources: &mut impl ForceSource) -> Result<(), DemError> {
        if !self.loads.primed {
            self.eval_sources_now(sources);
            self.swap_in_ext();
            self.loads.primed = true;
        }
        let dt = self.settings.dt;
        self.advance_one(dt, Some(sources))?;
        std::mem::swap(&mut self.loads.ext, &mut self.loads.last);
        Ok(())
    }

    fn eval_sources_now(&mut self, sources: &mut impl ForceSource) {
        self.loads.ext.clear();
        let view = BodyView::new(
            &self.particles.position,
            &self.particles.velocity,
            &self.particles.angular_velocity,
            &self.particles.radius,
            &self.particles.mass,
        );
        sources.accumulate(self.integ.time, &view, &mut self.loads.ext);
    }

    /// Advances by an outer step `dt_outer` (s) with ⌈dt_outer/Δt⌉ equal stable sub-steps,
    /// `sources` evaluated once at the start and held over all of them (docs/model.md §3: the
    /// hydrodynamic force of one fluid step). Contacts and bonds are recomputed every sub-step.
    /// Returns the number of sub-steps.
    pub fn advance(
        &mut self,
        dt_outer: f64,
        sources: &mut impl ForceSource,
    ) -> Result<usize, DemError> {
        lsd::positive("outer step (s)", dt_outer)?;
        let n_sub = ((dt_outer / self.settings.dt) * (1.0 - 1e-12))
            .ceil()
            .max(1.0) as usize;
        let dt = dt_outer / n_sub as f64;
        self.eval_sources_now(sources);
        self.swap_in_ext();
        self.loads.primed = true;
        for _ in 0..n_sub {
            self.advance_one::<()>(dt, None)?;
        }
        Ok(n_sub)
    }

    fn advance_one<S: ForceSource + ?Sized>(
        &mut self,
        dt: f64,
        sources: Option<&mut S>,
    ) -> Result<(), DemError> {
        if self.integ.dirty {
            self.refresh_after_edit();
        }
        let disp = self.kick_drift(dt).map_err(|particle| DemError::Diverged {
            step: self.integ.steps + 1,
            time_s: self.integ.time + dt,
            particle,
        })?;
        if disp > 0.5 * self.settings.skin {
            self.rebuild();
        }
        self.compute_internal(dt);
        if let Some(f) = sources {
            self.loads.ext.clear();
            let view = BodyView::new(
                &self.particles.position,
                &self.integ.vel_pred,
                &self.integ.angvel_pred,
                &self.particles.radius,
                &self.particles.mass,
            );
            f.accumulate(self.integ.time + dt, &view, &mut self.loads.ext);
        }
        self.gather_and_kick(dt, true);
        self.integ.time += dt;
        self.integ.steps += 1;
        Ok(())
    }

    /// First half kick and drift; fills the predicted velocities.
    /// Returns the largest displacement since the last rebuild, or the first non-finite particle.
    fn kick_drift(&mut self, dt: f64) -> Result<f64, usize> {
        let grain = step_grain(self.integ.force.len());
        let p = &mut self.particles;
        let (force, torque) = (&self.integ.force, &self.integ.torque);
        let (inv_m, inv_i) = (&self.integ.inv_mass, &self.integ.inv_inertia);
        let (min, max) = (
            self.settings.config.domain.min,
            self.settings.config.domain.max,
        );
        let periodic = self.settings.periodic;
        let x_ref = &self.verlet.x_ref;
        let h = 0.5 * dt;
        let result = p
            .position
            .par_chunks_mut(grain)
            .zip(p.velocity.par_chunks_mut(grain))
            .zip(p.angle.par_chunks_mut(grain))
            .zip(p.angular_velocity.par_chunks_mut(grain))
            .zip(self.integ.vel_pred.par_chunks_mut(grain))
            .zip(self.integ.angvel_pred.par_chunks_mut(grain))
            .enumerate()
            .map(|(c, (((((xs, vs), ths), ws), vps), wps))| {
                let base = c * grain;
                let end = base + xs.len();
                let mut worst = 0.0f64;
                let mut bad = usize::MAX;
                let inputs = force[base..end]
                    .iter()
                    .zip(&torque[base..end])
                    .zip(&inv_m[base..end])
                    .zip(&inv_i[base..end])
                    .zip(&x_ref[base..end]);
                let outputs = xs
                    .iter_mut()
                    .zip(vs.iter_mut())
                    .zip(ths.iter_mut())
                    .zip(ws.iter_mut())
                    .zip(vps.iter_mut())
                    .zip(wps.iter_mut());
                for (o, (((((f, t), im), ii), xr), (((((x, v), th), w), vp), wp))) in
                    inputs.zip(outputs).enumerate()
                {
                    // Fixed particles have zero inverse mass: their velocity stays prescribed.
                    let a = *f * *im;
                    let alpha = *t * *ii;
                    let vh = *v + h * a;
                    let wh = *w + h * alpha;
                    let mut xn = *x + dt * vh;
                    if periodic.on[0] {
                        if xn.x < min.x {
                            xn.x += periodic.len.x;
                        } else if xn.x >= max.x {
                            xn.x -= periodic.len.x;
                        }
                    }
                    if periodic.on[1] {
                        if xn.y < min.y {
                            xn.y += periodic.len.y;
                        } else if xn.y >= max.y {
                            xn.y -= periodic.len.y;
                        }
                    }
                    *x = xn;
                    *v = vh;
                    *w = wh;
                    *th += dt * wh;
                    *vp = vh + h * a;
                    *wp = wh + h * alpha;
                    let disp = periodic.image(xn - *xr).length_squared();
                    if !(disp.is_finite() && wh.is_finite()) && bad == usize::MAX {
                        bad = base + o;
                    }
                    worst = worst.max(disp);
                }
                (worst, bad)
            })
            .reduce(|| (0.0, usize::MAX), |a, b| (a.0.max(b.0), a.1.min(b.1)));
        if result.1 != usize::MAX {
            Err(result.1)
        } else {
            Ok(result.0.sqrt())
        }
    }

    /// Sums each particle's loads (own pairs, reverse pairs, external, extra, damping), stores
    /// them and, when `kick` is set, applies the closing half kick over `dt`.
    pub(super) fn gather_and_kick(&mut self, dt: f64, kick: bool) {
        let alpha = self.settings.config.global_damping_per_s;
        let grain = step_grain(self.integ.force.len());
        let (rev_start, rev, pair_load) = (
            &self.verlet.rev_start,
            &self.verlet.rev,
            &self.verlet.pair_load,
        );
        let (own_f, own_t) = (&self.integ.own_force, &self.integ.own_torque);
        let ext = &self.loads.ext;
        let p = &mut self.particles;
        let (vp, wp) = (&self.integ.vel_pred, &self.integ.angvel_pred);
        let (mass, inertia) = (&p.mass, &p.inertia);
        let (xf, xt) = (&p.extra_force, &p.extra_torque);
        let (inv_m, inv_i) = (&self.integ.inv_mass, &self.integ.inv_inertia);
        let h = if kick { 0.5 * dt } else { 0.0 };
        let has_extra = self.integ.has_extra;
        self.integ
            .force
            .par_chunks_mut(grain)
            .zip(self.integ.torque.par_chunks_mut(grain))
            .zip(p.velocity.par_chunks_mut(grain))
            .zip(p.angular_velocity.par_chunks_mut(grain))
            .enumerate()
            .for_each(|(c, (((fs, ts), vs), ws))| {
                let base = c * grain;
                let end = base + fs.len();
                let lin = own_f[base..end]
                    .iter()
                    .zip(&ext.force[base..end])
                    .zip(&xf[base..end])
                    .zip(&mass[base..end])
                    .zip(&vp[base..end])
                    .zip(&inv_m[base..end]);
                let ang = own_t[base..end]
                    .iter()
                    .zip(&ext.torque[base..end])
                    .zip(&xt[base..end])
                    .zip(&inertia[base..end])
                    .zip(&wp[base..end])
                    .zip(&inv_i[base..end]);
                let starts = rev_start[base..=end].windows(2);
                let outs = fs
                    .iter_mut()
                    .zip(ts.iter_mut())
                    .zip(vs.iter_mut())
                    .zip(ws.iter_mut());
                for (
                    (((((((of, ef), xfi), m), vpi), im), (((((ot, et), xti), ii_), wpi), ii)), se),
                    (((f_out, t_out), v), w),
                ) in lin.zip(ang).zip(starts).zip(outs)
                {
                    let mut f = *of;
                    let mut t = *ot;
                    for &k in &rev[se[0] as usize..se[1] as usize] {
                        let l = &pair_load[k as usize];
                        f -= l.force;
                        t += l.torque_2;
                    }
                    f += *ef;
                    t += *et;
                    // Only read what is in use: the zipped references cost nothing untouched.
                    if has_extra {
                        f += *xfi;
                        t += *xti;
                    }
                    if alpha > 0.0 {
                        f -= alpha * *m * *vpi;
                        t -= alpha * *ii_ * *wpi;
                    }
                    *f_out = f;
                    *t_out = t;
                    *v += f * (h * *im);
                    *w += t * (h * *ii);
                }
            });
    }

    /// Replaces the external part of the stored forces by `self.loads.ext` (what the next kick uses).
    fn swap_in_ext(&mut self) {
        for i in 0..self.integ.force.len() {
            self.integ.force[i] += self.loads.ext.force[i] - self.loads.last.force[i];
            self.integ.torque[i] += self.loads.ext.torque[i] - self.loads.last.torque[i];
        }
        // Element-wise: `Loads::clone_from` would allocate a copy (the derived default).
        let (ext, last) = (&self.loads.ext, &mut self.loads.last);
        last.force.copy_from_slice(&ext.force);
        last.torque.copy_from_slice(&ext.torque);
    }

    pub(super) fn fill_kin_at_rest(&mut self) {
        let p = &self.particles;
        self.integ.vel_pred.clone_from(&p.velocity);
        self.integ.angvel_pred.clone_from(&p.angular_velocity);
    }

    /// After `particles_mut`: derived arrays, the neighbour list and the stored forces (with the
    /// same external part as before) are brought up to date with the edited particles.
    fn refresh_after_edit(&mut self) {
        self.integ.dirty = false;
        self.refresh_inverse_masses();
        self.fill_kin_at_rest();
        self.rebuild();
        std::mem::swap(&mut self.loads.ext, &mut self.loads.last);
        self.compute_internal(0.0);
        self.gather_and_kick(0.0, false);
        std::mem::swap(&mut self.loads.ext, &mut self.loads.last);
    }

    pub(super) fn refresh_inverse_masses(&mut self) {
        let p = &self.particles;
        for i in 0..p.len() {
            let free = !p.fixed[i];
            self.integ.inv_mass[i] = if free {
                1.0 / (p.mass[i] + p.added_mass[i])
            } else {
                0.0
            };
            self.integ.inv_inertia[i] = if free {
                1.0 / (p.inertia[i] + p.added_inertia[i])
            } else {
                0.0
            };
        }
        self.integ.has_extra = p.extra_force.iter().any(|f| *f != DVec2::ZERO)
            || p.extra_torque.iter().any(|t| *t != 0.0);
    }
}
