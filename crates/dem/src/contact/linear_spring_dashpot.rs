//! Linear spring–dashpot normal contact with a Cundall–Strack tangential spring.
//!
//! Cundall & Strack (1979), Géotechnique 29(1), 47–65, doi:10.1680/geot.1979.29.1.47;
//! the force-zero end of contact as in Schwager & Pöschel (2007), Granular Matter 9, 465,
//! doi:10.1007/s10035-007-0065-z.
//!
//! For a pair with overlap δ = R₁ + R₂ − |x₂ − x₁| ≥ 0, unit normal n from 1 to 2 and
//! tangent t = n rotated by +90°:
//!
//! - normal force (compressive, on 2 along +n): F_n = max(0, k_n δ + c_n δ̇), with
//!   c_n = 2 ζ √(m* k_n), m* = m₁m₂/(m₁ + m₂) (m against a wall or a fixed particle);
//! - **end-of-contact rule: the force returns to zero.** The contact never pulls (the
//!   `max(0, ·)`); the pair stays a contact, with zero force, until the overlap is back to
//!   zero. ζ follows from the restitution coefficient e by inverting the exact closed form
//!   of this law ([`restitution_from_damping_ratio`]), not the overlap-rule formula
//!   e = exp(−πζ/√(1−ζ²)): the force-zero rule keeps the force continuous at separation,
//!   so velocity Verlet keeps its second order through a collision;
//! - tangential spring: ξ accumulates the relative tangential displacement of 2 with respect
//!   to 1 at the contact point, F_t = k_t ξ on 1 (along t), clipped to |k_t ξ| ≤ μ F_n (the
//!   spring is then reset to the Coulomb limit, ξ = ±μF_n/k_t);
//! - rolling resistance (optional): a spring on the relative rotation, k_roll = k_t R_eff²
//!   (R_eff = R₁R₂/(R₁+R₂)), clipped to μ_r R_eff F_n.

use crate::error::DemError;

/// Rolling resistance between touching disks.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub enum RollingResistance {
    /// None (the paper). The default.
    #[default]
    None,
    /// Elastic–plastic spring: torque −k_roll θ_r with k_roll = k_t R_eff², limited to
    /// μ_r R_eff F_n.
    ElasticPlastic {
        /// Rolling friction coefficient μ_r (dimensionless).
        coefficient: f64,
    },
}

/// The unbonded contact law, grain–grain and grain–wall.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactLaw {
    /// Normal stiffness k_n (N/m, per thickness b). Default: `5e7` (the paper).
    #[serde(default = "default_kn")]
    pub normal_stiffness_n_per_m: f64,
    /// Tangential stiffness k_t (N/m). Default: `2e5` (the paper).
    #[serde(default = "default_kt")]
    pub tangential_stiffness_n_per_m: f64,
    /// Normal restitution coefficient e ∈ (0.1, 1], sets the dashpot. Default: `0.5`.
    #[serde(default = "default_e")]
    pub restitution: f64,
    /// Coulomb friction coefficient μ ≥ 0. Default: `0.5`.
    #[serde(default = "default_mu")]
    pub friction: f64,
    /// Rolling resistance. Default: none.
    #[serde(default)]
    pub rolling: RollingResistance,
}

fn default_kn() -> f64 {
    5e7
}
fn default_kt() -> f64 {
    2e5
}
fn default_e() -> f64 {
    0.5
}
fn default_mu() -> f64 {
    0.5
}

impl Default for ContactLaw {
    fn default() -> Self {
        Self {
            normal_stiffness_n_per_m: default_kn(),
            tangential_stiffness_n_per_m: default_kt(),
            restitution: default_e(),
            friction: default_mu(),
            rolling: RollingResistance::None,
        }
    }
}

/// The smallest restitution the force-zero linear dashpot reaches with ζ ≤ [`MAX_DAMPING_RATIO`].
pub const MIN_RESTITUTION: f64 = 0.02;
/// The largest damping ratio searched when inverting e(ζ).
pub const MAX_DAMPING_RATIO: f64 = 50.0;

impl ContactLaw {
    /// Checks the parameters (positive stiffnesses, e in range, μ ≥ 0).
    pub fn validate(&self) -> Result<(), DemError> {
        positive("normal stiffness k_n (N/m)", self.normal_stiffness_n_per_m)?;
        positive(
            "tangential stiffness k_t (N/m)",
            self.tangential_stiffness_n_per_m,
        )?;
        let lo = restitution_from_damping_ratio(MAX_DAMPING_RATIO).restitution;
        if !(self.restitution >= lo && self.restitution <= 1.0) {
            return Err(DemError::OutOfRange {
                what: "restitution e",
                value: self.restitution,
                lo,
                hi: 1.0,
                fix: "use 0 < e ≤ 1 (1 for elastic contacts)",
            });
        }
        if !(self.friction >= 0.0 && self.friction.is_finite()) {
            return Err(DemError::OutOfRange {
                what: "friction μ",
                value: self.friction,
                lo: 0.0,
                hi: f64::INFINITY,
                fix: "use μ ≥ 0 (0 for frictionless)",
            });
        }
        if let RollingResistance::ElasticPlastic { coefficient } = self.rolling
            && !(coefficient >= 0.0 && coefficient.is_finite())
        {
            return Err(DemError::OutOfRange {
                what: "rolling resistance μ_r",
                value: coefficient,
                lo: 0.0,
                hi: f64::INFINITY,
                fix: "use μ_r ≥ 0 or RollingResistance::None",
            });
        }
        Ok(())
    }

    /// The damping ratio ζ of the normal dashpot for this restitution.
    pub fn damping_ratio(&self) -> f64 {
        damping_ratio_from_restitution(self.restitution)
    }

    /// The rolling resistance coefficient μ_r (0 when there is none).
    pub fn rolling_coefficient(&self) -> f64 {
        match self.rolling {
            RollingResistance::None => 0.0,
            RollingResistance::ElasticPlastic { coefficient } => coefficient,
        }
    }
}

pub(crate) fn positive(what: &'static str, value: f64) -> Result<(), DemError> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(DemError::NonPositive {
            what,
            value,
            fix: "give a positive, finite value",
        })
    }
}

/// The closed-form outcome of one head-on collision under the force-zero linear dashpot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CollisionOutcome {
    /// Restitution e = separation speed / approach speed.
    pub restitution: f64,
    /// ω₀ t_f: the time at which the force returns to zero, in units of 1/ω₀ (ω₀ = √(k/m*)).
    pub force_duration: f64,
    /// ω₀ t_c: the time at which the overlap returns to zero (the contact's end, after a
    /// short force-free flight), in units of 1/ω₀.
    pub overlap_duration: f64,
}

/// The exact outcome of a collision of approach speed 1 with damping ratio `zeta` ≥ 0.
///
/// The overlap obeys δ̈ + 2ζω₀δ̇ + ω₀²δ = 0, δ(0) = 0, δ̇(0) = v₀ while F = k δ + c δ̇ > 0;
/// the force vanishes at ω₀t_f given below, after which the disks fly apart freely.
pub fn restitution_from_damping_ratio(zeta: f64) -> CollisionOutcome {
    // Unit ω₀ and v₀: δ(t), δ̇(t) in the three regimes.
    let (tf, d, dd) = if zeta < 1.0 - 1e-9 {
        let wd = (1.0 - zeta * zeta).sqrt();
        // g ∝ (1 − 2ζ²) sin(ω_d t)/ω_d + 2ζ cos(ω_d t) = 0
        let tf = (2.0 * zeta * wd).atan2(2.0 * zeta * zeta - 1.0) / wd;
        let ex = (-zeta * tf).exp();
        let (s, c) = (wd * tf).sin_cos();
        (tf, ex * s / wd, ex * (c - zeta * s / wd))
    } else if zeta > 1.0 + 1e-9 {
        let s = (zeta * zeta - 1.0).sqrt();
        let tf = (2.0 * zeta * s / (2.0 * zeta * zeta - 1.0)).atanh() / s;
        let ex = (-zeta * tf).exp();
        let (sh, ch) = ((s * tf).sinh(), (s * tf).cosh());
        (tf, ex * sh / s, ex * (ch - zeta * sh / s))
    } else {
        let tf: f64 = 2.0;
        let ex = (-tf).exp();
        (tf, tf * ex, (1.0 - tf) * ex)
    };
    if zeta == 0.0 {
        return CollisionOutcome {
            restitution: 1.0,
            force_duration: std::f64::consts::PI,
            overlap_duration: std::f64::consts::PI,
        };
    }
    let e = -dd;
    CollisionOutcome {
        restitution: e,
        force_duration: tf,
        overlap_duration: tf + d / e,
    }
}

/// The damping ratio ζ that gives restitution `e` under the force-zero rule (bisection on the
/// monotone closed form; e = 1 gives 0).
pub fn damping_ratio_from_restitution(e: f64) -> f64 {
    if e >= 1.0 {
        return 0.0;
    }
    let (mut lo, mut hi) = (0.0, MAX_DAMPING_RATIO);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if restitution_from_damping_ratio(mid).restitution > e {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The dashpot coefficient c_n = 2ζ√(m* k_n) (N·s/m).
#[inline]
pub fn dashpot(zeta: f64, reduced_mass: f64, kn: f64) -> f64 {
    2.0 * zeta * (reduced_mass * kn).sqrt()
}

/// Contact parameters prepared once for the hot loop.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Prepared {
    pub kn: f64,
    pub kt: f64,
    pub zeta: f64,
    pub mu: f64,
    pub mu_roll: f64,
}

impl Prepared {
    pub(crate) fn new(law: &ContactLaw) -> Self {
        Self {
            kn: law.normal_stiffness_n_per_m,
            kt: law.tangential_stiffness_n_per_m,
            zeta: law.damping_ratio(),
            mu: law.friction,
            mu_roll: law.rolling_coefficient(),
        }
    }
}

/// The history of one unbonded contact.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct History {
    /// Tangential spring elongation ξ (m).
    pub tangential_m: f64,
    /// Rolling spring angle θ_r (rad).
    pub rolling_rad: f64,
}

/// What one contact evaluation returns: force on body 1 (global frame) and the torques on 1
/// and 2.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PairLoad {
    /// Force on body 1 (N); body 2 gets its negative.
    pub force: glam::DVec2,
    /// Torque on body 1 (N·m).
    pub torque_1: f64,
    /// Torque on body 2 (N·m).
    pub torque_2: f64,
}

/// Evaluates the law for one touching pair and updates its history.
///
/// `n`: unit normal from 1 to 2; `delta`: overlap (m, ≥ 0); `r1`, `r2`: lever arms from the
/// centres to the contact (m; `r2` = 0 for a wall); `damp`: the dashpot c_n = 2ζ√(m* k_n)
/// (N·s/m);
/// `vrel_drift`: relative velocity of 2 w.r.t. 1 over the step (the displacement increment over
/// `dt`) and `w_drift` the angular velocities over the step; `vrel_now`: the predicted
/// relative velocity at the force's time (for the dashpot); `r_eff`: rolling radius (m).
#[inline(always)]
pub(crate) fn evaluate(
    p: &Prepared,
    h: &mut History,
    n: glam::DVec2,
    delta: f64,
    r1: f64,
    r2: f64,
    damp: f64,
    r_eff: f64,
    dt: f64,
    vrel_drift: glam::DVec2,
    w_drift: (f64, f64),
    vrel_now: glam::DVec2,
) -> PairLoad {
    let t = n.perp();
    // Normal: F_n = max(0, k δ + c δ̇), δ̇ = −v_rel·n.
    let fn_ = (p.kn * delta - damp * vrel_now.dot(n)).max(0.0);
    // Tangential: slip of the contact point of 2 relative to that of 1.
    let vt = vrel_drift.dot(t) - (w_drift.0 * r1 + w_drift.1 * r2);
    let mut xi = h.tangential_m + vt * dt;
    let limit = p.mu * fn_;
    let mut ft = p.kt * xi;
    if ft.abs() > limit {
        ft = limit.copysign(ft);
        xi = ft / p.kt;
    }
    h.tangential_m = xi;
    let force = -fn_ * n + ft * t;
    let mut torque_1 = r1 * ft;
    let mut torque_2 = r2 * ft;
    if p.mu_roll > 0.0 {
        let k_roll = p.kt * r_eff * r_eff;
        let mut th = h.rolling_rad + (w_drift.1 - w_drift.0) * dt;
        let lim = p.mu_roll * r_eff * fn_;
        let mut tr = k_roll * th;
        if tr.abs() > lim {
            tr = lim.copysign(tr);
            th = tr / k_roll;
        }
        h.rolling_rad = th;
        torque_1 += tr;
        torque_2 -= tr;
    }
    PairLoad {
        force,
        torque_1,
        torque_2,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::{abs_diff_eq, assert_abs_diff_eq};

    #[test]
    fn elastic_limit_is_half_period() {
        let o = restitution_from_damping_ratio(1e-12);
        assert_abs_diff_eq!(o.restitution, 1.0, epsilon = 1e-9);
        assert_abs_diff_eq!(o.overlap_duration, std::f64::consts::PI, epsilon = 1e-6);
    }

    #[test]
    fn inversion_round_trips_across_regimes() {
        for e in [0.95, 0.9, 0.5, 0.2, 0.135, 0.1, 0.05] {
            let z = damping_ratio_from_restitution(e);
            let back = restitution_from_damping_ratio(z).restitution;
            assert!(
                abs_diff_eq!(back, e, epsilon = 1e-12),
                "e {e} zeta {z} back {back}"
            );
        }
    }

    #[test]
    fn regimes_join_continuously_at_critical_damping() {
        let a = restitution_from_damping_ratio(1.0 - 1e-7).restitution;
        let b = restitution_from_damping_ratio(1.0).restitution;
        let c = restitution_from_damping_ratio(1.0 + 1e-7).restitution;
        assert_abs_diff_eq!(a, b, epsilon = 1e-6);
        assert_abs_diff_eq!(b, c, epsilon = 1e-6);
    }
}
