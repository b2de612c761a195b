//! The critical time step.
//!
//! # Critical step (docs/model.md §3)
//!
//! Δt_crit = 2/ω_max, ω_max² the largest of k_n/m*, 3k_t/m*, k_roll (1/I₁ + 1/I₂) over all
//! pairs that can touch (bounded by the two lightest disks, or the lightest against a wall or
//! fixed particle) and of K_n^b/m*, 3K_t^b/m*, k_r (1/I₁ + 1/I₂) over the bonds, with
//! m* = m₁m₂/(m₁ + m₂) (added masses included). The step is C · Δt_crit with C = 0.1 by default.
//! A fixed step above Δt_crit is refused ([`DemError::TimeStepAboveCritical`]);
//! [`Dem::advance`](super::Dem::advance) sub-cycles any outer step with stable sub-steps
//! instead.

use super::TimeStep;
use crate::bond::{Bond, BondLaw};
use crate::contact::ContactLaw;
use crate::contact::linear_spring_dashpot as lsd;
use crate::error::DemError;
use crate::particles::Particles;

/// The critical time step and the mode that limits it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CriticalStep {
    /// 2/ω_max (s); infinite when no contact or bond can form.
    pub dt_s: f64,
    /// ω_max (rad/s).
    pub omega_max: f64,
    /// The limiting mode: `normal`, `tangential`, `rolling`, `bond-normal`,
    /// `bond-tangential` or `bond-rotation`.
    pub mode: &'static str,
}

/// The critical step of docs/model.md §3 for these particles and laws.
///
/// `walls` says whether walls exist (a disk against a wall has m* = m).
pub fn critical_step(
    particles: &Particles,
    contact: &ContactLaw,
    walls: bool,
    bond_law: Option<&BondLaw>,
    bonds: &[Bond],
) -> CriticalStep {
    let m_eff = |i: usize| particles.mass[i] + particles.added_mass[i];
    let i_eff = |i: usize| particles.inertia[i] + particles.added_inertia[i];
    let mut best = (0.0f64, "normal");
    let mut consider = |w2: f64, mode: &'static str| {
        if w2 > best.0 {
            best = (w2, mode);
        }
    };
    // The two lightest movable disks bound m* of any pair; a wall or fixed particle gives m.
    let mut light = [f64::INFINITY; 2];
    let mut any_fixed = false;
    let mut max_r2_over_i = 0.0f64;
    for i in 0..particles.len() {
        if particles.fixed[i] {
            any_fixed = true;
            continue;
        }
        let m = m_eff(i);
        if m < light[0] {
            light = [m, light[0]];
        } else if m < light[1] {
            light[1] = m;
        }
        max_r2_over_i = max_r2_over_i.max(particles.radius[i].powi(2) / i_eff(i));
    }
    let mut m_star = f64::INFINITY;
    if light[1].is_finite() {
        m_star = light[0] * light[1] / (light[0] + light[1]);
    }
    if (walls || any_fixed) && light[0].is_finite() {
        m_star = m_star.min(light[0]);
    }
    if m_star.is_finite() {
        consider(contact.normal_stiffness_n_per_m / m_star, "normal");
        consider(
            3.0 * contact.tangential_stiffness_n_per_m / m_star,
            "tangential",
        );
        if contact.rolling_coefficient() > 0.0 {
            // k_roll (1/I₁ + 1/I₂) ≤ k_t (R₁²/I₁ + R₂²/I₂) since R_eff ≤ R₁, R₂.
            consider(
                2.0 * contact.tangential_stiffness_n_per_m * max_r2_over_i,
                "rolling",
            );
        }
    }
    if let Some(law) = bond_law {
        for b in bonds.iter().filter(|b| !b.broken) {
            let inv = |k: usize| {
                if particles.fixed[k] {
                    (0.0, 0.0)
                } else {
                    (1.0 / m_eff(k), 1.0 / i_eff(k))
                }
            };
            let ((mi, ii), (mj, ij)) = (inv(b.i), inv(b.j));
            if mi + mj == 0.0 {
                continue;
            }
            let m_red = 1.0 / (mi + mj);
            // A dashpot of ratio ζ lowers the explicit step's limit to 2(√(1 + ζ²) − ζ)/ω.
            let z = law.damping_ratio;
            let damped = ((1.0 + z * z).sqrt() - z).powi(-2);
            consider(law.normal_stiffness_n_per_m / m_red * damped, "bond-normal");
            consider(
                3.0 * law.tangential_stiffness_n_per_m / m_red * damped,
                "bond-tangential",
            );
            let kr = law.rotational_stiffness(particles.radius[b.i], particles.radius[b.j]);
            consider(kr * (ii + ij) * damped, "bond-rotation");
        }
    }
    let omega = best.0.sqrt();
    CriticalStep {
        dt_s: if omega > 0.0 {
            2.0 / omega
        } else {
            f64::INFINITY
        },
        omega_max: omega,
        mode: best.1,
    }
}

/// The time step that `time_step` chooses given the critical step: C · Δt_crit, or the fixed
/// step if it is not above Δt_crit.
pub(super) fn choose(time_step: TimeStep, critical: &CriticalStep) -> Result<f64, DemError> {
    Ok(match time_step {
        TimeStep::FractionOfCritical { fraction } => {
            if !(fraction > 0.0 && fraction <= 1.0) {
                return Err(DemError::OutOfRange {
                    what: "time-step fraction C",
                    value: fraction,
                    lo: 0.0,
                    hi: 1.0,
                    fix: "use 0 < C ≤ 1 (0.1 is safe)",
                });
            }
            if !critical.dt_s.is_finite() {
                return Err(DemError::NonPositive {
                    what: "critical step stiffness (no contact or bond can form)",
                    value: 0.0,
                    fix: "use TimeStep::Fixed when no contact can form",
                });
            }
            fraction * critical.dt_s
        }
        TimeStep::Fixed { dt_s } => {
            lsd::positive("time step (s)", dt_s)?;
            if dt_s > critical.dt_s {
                return Err(DemError::TimeStepAboveCritical {
                    dt_s,
                    critical_s: critical.dt_s,
                    mode: critical.mode,
                });
            }
            dt_s
        }
    })
}
