//! A bubble on a grain pulled off by a quasi-statically raised load (cases `bubble/detachment`,
//! `bubble/detachment-contact`).

use super::golden_max;
use ebullition_bubble::bubble::{BubbleSpec, Bubbles};
use ebullition_bubble::capillary::{
    Capillary, CapillaryConfig, contact_line_angle, distance_at_angle,
};
use ebullition_bubble::contact::{
    GrainContact, GrainInteraction, GrainInteractionConfig, LinearContact,
};
use ebullition_bubble::error::BubbleError;
use ebullition_bubble::growth::{Hydrostatic, HydrostaticConfig};
use ebullition_bubble::integrator::Integrator;
use ebullition_dem::force::{BodyView, ConstantForce, ForceSource, Loads, Volume};
use glam::DVec2;

/// A bubble attached on top of a fixed grain, pulled up by a load that is raised
/// quasi-statically until it detaches (cases `bubble/detachment`, `bubble/detachment-contact`).
///
/// Gravity is off; the load is a constant upward force on the bubble, and a viscous damping
/// force −c v (c twice critical at the start) makes the motion overdamped, so that from an
/// equilibrium under a smaller load the bubble creeps monotonically to the equilibrium of the
/// new load if there is one, and detaches if there is none. The critical load is bracketed by
/// bisection, each trial starting from the equilibrium of the largest load that held.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DetachmentSetup {
    /// Disk (eq. 3) or sphere (eq. 4).
    pub volume: Volume,
    /// Grain radius R_p (m).
    pub r_grain: f64,
    /// Bubble radius R_b (m).
    pub r_bubble: f64,
    /// Bubble gas density (kg/m³).
    pub density: f64,
    /// The capillary law.
    pub capillary: CapillaryConfig,
    /// The contact law; α = 0 for capillarity alone.
    pub contact: LinearContact,
    /// The bisection stops when the bracket is narrower than this fraction of the load.
    pub rel_tol: f64,
}

impl DetachmentSetup {
    /// The paper's contact angle and surface tension, a 1 mm bubble on a 1.5 mm grain, ρ_b =
    /// 100 kg/m³, the contact law `contact`, bisection to `rel_tol`.
    pub fn new(volume: Volume, contact: LinearContact, rel_tol: f64) -> Self {
        Self {
            volume,
            r_grain: 1.5e-3,
            r_bubble: 1.0e-3,
            density: 100.0,
            capillary: CapillaryConfig::default(),
            contact,
            rel_tol,
        }
    }

    fn law(&self) -> Result<GrainInteraction, BubbleError> {
        GrainInteraction::new(
            &GrainInteractionConfig {
                contact: GrainContact::Linear(self.contact),
                capillary: Some(self.capillary),
            },
            self.volume,
        )
    }

    /// The holding force H(d) = F_C(φ(d)) − α k_n δ(d) (N) at centre distance `d` (m).
    pub fn holding_force(&self, d: f64) -> Result<f64, BubbleError> {
        let cap = Capillary::new(&self.capillary, self.volume)?;
        let delta = self.r_bubble + self.r_grain - d;
        let fc = contact_line_angle(self.r_grain, self.r_bubble, d)
            .map_or(0.0, |phi| cap.force(self.r_grain, phi));
        Ok(fc - self.contact.stiffness() * delta)
    }

    /// The reference critical load max over δ of [F_C(φ(δ)) − α k_n δ] (N) and the distance
    /// where it is reached (m): the analytic 2 R_p T_s sin²(θ/2) (2D) or 2π R_p T_s sin²(θ/2)
    /// (3D) when α k_n = 0, else a scan and a golden-section search over δ.
    pub fn reference(&self) -> Result<(f64, f64), BubbleError> {
        let cap = Capillary::new(&self.capillary, self.volume)?;
        let theta = cap.contact_angle();
        let d_max = distance_at_angle(self.r_grain, self.r_bubble, 0.5 * theta).ok_or(
            BubbleError::InvalidParameter {
                name: "r_bubble",
                value: self.r_bubble,
                expected: "at least r_grain sin(θ/2)",
            },
        )?;
        if self.contact.stiffness() == 0.0 {
            return Ok((cap.max_force(self.r_grain), d_max));
        }
        let (lo, hi) = self.distance_range()?;
        let h = |d: f64| self.holding_force(d).unwrap_or(f64::NEG_INFINITY);
        let n = 2000;
        let step = (hi - lo) / n as f64;
        let best = (0..=n)
            .map(|k| lo + step * k as f64)
            .max_by(|a, b| h(*a).total_cmp(&h(*b)))
            .unwrap_or(lo);
        let d = golden_max(h, (best - step).max(lo), (best + step).min(hi), 1e-14 * hi);
        Ok((h(d), d))
    }

    /// The distances over which a three-phase contact exists, ((R_b − R_p) or 0, R_b + R_p).
    fn distance_range(&self) -> Result<(f64, f64), BubbleError> {
        let lo = (self.r_bubble - self.r_grain).abs();
        Ok((lo + 1e-9 * self.r_bubble, self.r_bubble + self.r_grain))
    }

    /// The stable equilibrium distance (m) under load `load` (N): H(d) = load on the branch
    /// of larger overlap than the maximum's, by bisection.
    fn equilibrium(&self, load: f64, d_star: f64) -> Result<f64, BubbleError> {
        let (lo_limit, _) = self.distance_range()?;
        // Walk inwards from the maximum until the holding force drops below the load.
        let mut lo = d_star;
        let mut step = 1e-3 * self.r_grain;
        while self.holding_force(lo)? >= load && lo > lo_limit {
            lo = (lo - step).max(lo_limit);
            step *= 2.0;
        }
        if self.holding_force(lo)? >= load {
            return Err(BubbleError::InvalidParameter {
                name: "load",
                value: load,
                expected: "below the holding force somewhere on the stable branch (choose radii for which the holding force falls below the load at large overlap)",
            });
        }
        let mut hi = d_star;
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if self.holding_force(mid)? < load {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok(0.5 * (lo + hi))
    }

    /// Runs the quasi-static load ramp and returns the measured critical load.
    pub fn run(&self) -> Result<DetachmentOutcome, BubbleError> {
        let law = self.law()?;
        let (reference, d_star) = self.reference()?;
        let hydro = Hydrostatic::new(&HydrostaticConfig {
            gravity: 0.0,
            top_height: 1.0,
            ..Default::default()
        })?;
        // Start at the stable equilibrium under half the largest holding force.
        let load0 = 0.5 * reference;
        let d0 = self.equilibrium(load0, d_star)?;
        let phi0 = contact_line_angle(self.r_grain, self.r_bubble, d0).unwrap_or(f64::NAN);
        let spec = BubbleSpec {
            density: self.density,
            ..BubbleSpec::new(DVec2::new(0.0, d0), self.r_bubble)
        };
        let bubbles = Bubbles::new(self.volume, &hydro, &[spec], &mut Vec::new())?;
        let grain = DVec2::ZERO;
        let (gx, gv, gw, gr, gm) = ([grain], [DVec2::ZERO], [0.0], [self.r_grain], [1.0]);
        let grains = BodyView::new(&gx, &gv, &gw, &gr, &gm);

        // Stiffness of the holding force at the start, for the damping and the step.
        let m = bubbles.masses()[0];
        let eps = 1e-6 * self.r_bubble;
        let k0 = ((self.holding_force(d0 + eps)? - self.holding_force(d0 - eps)?) / (2.0 * eps))
            .abs()
            .max(f64::MIN_POSITIVE);
        let omega = (k0 / m).sqrt();
        let c = 2.0 * 2.0 * (k0 * m).sqrt(); // ζ = 2: overdamped
        let dt = 0.05 / omega;
        // A trial counts as holding once the static residual is below a tenth of the bracket
        // tolerance: then the largest holding force is at least load (1 − rel_tol/10).
        let residual_tol = 0.1 * self.rel_tol;
        let max_steps = 200_000_000u64;

        let mut out = DetachmentOutcome {
            critical_load: f64::NAN,
            reference,
            initial_phi: phi0,
            contact_angle: self.capillary.contact_angle_rad,
            phi_at_max: contact_line_angle(self.r_grain, self.r_bubble, d_star).unwrap_or(f64::NAN),
            trials: 0,
            undecided: 0,
            steps: 0,
        };
        let mut lo = (load0, bubbles.clone());
        let mut hi = f64::INFINITY;
        let mut integrator = Integrator::new(1);
        loop {
            let load = if hi.is_finite() {
                0.5 * (lo.0 + hi)
            } else {
                1.5 * lo.0
            };
            let mut b = lo.1.clone();
            b.set_velocity(0, DVec2::ZERO);
            let mut pull = ConstantForce {
                force: DVec2::new(0.0, load),
                torque: 0.0,
            };
            let mut held = None;
            let mut steps = 0u64;
            while held.is_none() {
                let mut damping = Damping { c };
                let mut sources = (law.on_bubbles(grains), &mut pull, &mut damping);
                integrator.step(&mut b, steps as f64 * dt, dt, &mut sources);
                steps += 1;
                let gap = (b.positions()[0] - grain).length() - self.r_bubble - self.r_grain;
                if gap >= 0.0 {
                    held = Some(false);
                } else if steps.is_multiple_of(64) {
                    let mut static_load = Loads::new(1);
                    (law.on_bubbles(grains), &mut pull).accumulate(
                        0.0,
                        &b.view(),
                        &mut static_load,
                    );
                    let v = b.velocities()[0].length();
                    if static_load.force[0].length() <= residual_tol * load
                        && v * c <= residual_tol * load
                    {
                        held = Some(true);
                    }
                }
                if steps >= max_steps {
                    out.undecided += 1;
                    held = Some(true);
                }
            }
            out.trials += 1;
            out.steps += steps;
            if held == Some(true) {
                lo = (load, b);
            } else {
                hi = load;
            }
            if hi.is_finite() && hi - lo.0 <= self.rel_tol * lo.0 {
                break;
            }
            if out.trials > 200 {
                break;
            }
        }
        out.critical_load = 0.5 * (lo.0 + hi);
        Ok(out)
    }
}

/// Viscous damping −c v on every body (c in N·s/m).
struct Damping {
    c: f64,
}

impl ForceSource for Damping {
    fn accumulate(&mut self, _t: f64, bodies: &BodyView<'_>, loads: &mut Loads) {
        for i in 0..bodies.len() {
            loads.add(i, -self.c * bodies.velocity[i], 0.0);
        }
    }
}

/// What [`DetachmentSetup::run`] measured.
#[derive(Clone, Debug, PartialEq)]
pub struct DetachmentOutcome {
    /// The load at which the bubble detached (N): the middle of the final bracket.
    pub critical_load: f64,
    /// The reference: max over δ of [F_C(φ(δ)) − α k_n δ] (N).
    pub reference: f64,
    /// The contact-line angle of the starting equilibrium (rad).
    pub initial_phi: f64,
    /// The contact angle θ (rad).
    pub contact_angle: f64,
    /// The contact-line angle where the holding force is largest (rad): θ/2 when α k_n = 0,
    /// smaller with a contact force. The starting state is stable when `initial_phi` is above it.
    pub phi_at_max: f64,
    /// Loads tried.
    pub trials: usize,
    /// Trials that neither settled nor detached within the step limit (counted as holding).
    pub undecided: usize,
    /// Time steps taken over all trials.
    pub steps: u64,
}
