//! The strain-softening bond of Wang et al. (paper §2.3, eqs. 14–16; docs/model.md §3).
//!
//! Normal force, with δ the bond's overlap (negative in tension) measured from the distance at
//! bonding d₀ (δ = d₀ − |x₂ − x₁|; d₀ = R₁ + R₂ for disks bonded while touching, so a bond made
//! across a small gap starts unloaded), δ₁ = −F_bn/K_n^b and δ₂ = δ₁ − F_bn/k_sf:
//!
//! - F = K_n^b δ for δ ≥ δ₁ (compression included: a bonded pair uses K_n^b alone);
//! - F = −F_bn + k_sf (δ₁ − δ) for δ₂ < δ < δ₁ (linear softening, k_sf > 0);
//! - broken for good once δ ≤ δ₂. [`Softening::Brittle`] is k_sf → ∞: broken once δ < δ₁.
//! - Unloading inside the softening branch follows the secant to the origin (damage is kept):
//!   with δ_min the most tensile overlap reached, F = F_env(δ_min) δ/δ_min for δ_min < δ < 0.
//!
//! The work to break a bond monotonically is ½ F_bn |δ₂|.
//!
//! Tangential: an elastic spring F_t = K_t^b ξ on the slip ξ of the contact points (as in the
//! unbonded law), which breaks the bond when |F_t| > F_bt + μ max(F, 0) (shear strength plus
//! friction on compression).
//!
//! Rotation (eq. 16): a torque k_r Δθ, Δθ = (θ₂ − θ₁) − (θ₂ − θ₁)_bonding, on body 1 and its
//! negative on body 2. **k_r from K_n^b:** spread the normal stiffness uniformly over a bond
//! of width w = 2 λ min(R₁, R₂) (λ = [`BondLaw::width_factor`], default 1), i.e. K_n^b/w per unit
//! width; a relative rotation Δθ stretches the strip at lateral position s by s Δθ, so
//! k_r = ∫_{−w/2}^{w/2} (K_n^b / w) s² ds = K_n^b w² / 12.
//!
//! A broken bond whose disks still touch becomes an ordinary frictional contact (the unbonded
//! law, with fresh history); a bond never re-forms.

use crate::contact::linear_spring_dashpot::positive;
use crate::error::DemError;
use glam::DVec2;

/// How the normal force softens past the tensile strength.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Softening {
    /// Breaks at the peak (k_sf → ∞): the sand preset.
    Brittle,
    /// Linear softening with stiffness k_sf > 0 (the paper's K_sf = −k_sf).
    Linear {
        /// Softening stiffness k_sf (N/m).
        stiffness_n_per_m: f64,
    },
}

/// The bond law's parameters (per thickness b).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BondLaw {
    /// Bonded normal stiffness K_n^b (N/m). Default: `5e6` (the paper's silt).
    #[serde(default = "default_knb")]
    pub normal_stiffness_n_per_m: f64,
    /// Bonded tangential stiffness K_t^b (N/m). Default: `1e5` (the paper's silt).
    #[serde(default = "default_ktb")]
    pub tangential_stiffness_n_per_m: f64,
    /// Tensile strength F_bn (N). Default: `5.0` (the paper).
    #[serde(default = "default_fbn")]
    pub tensile_strength_n: f64,
    /// Shear strength F_bt (N). Default: `2.5` (the paper).
    #[serde(default = "default_fbt")]
    pub shear_strength_n: f64,
    /// Softening branch. Default: linear with k_sf = K_n^b (docs/model.md's silt choice).
    #[serde(default = "default_softening")]
    pub softening: Softening,
    /// Friction coefficient μ added to the shear strength on compression. Default: `0.5`.
    #[serde(default = "default_mu")]
    pub friction: f64,
    /// Bond width factor λ: w = 2 λ min(R₁, R₂) sets k_r = K_n^b w²/12. Default: `1.0`.
    #[serde(default = "default_width")]
    pub width_factor: f64,
    /// Damping ratio ζ of the bond's normal, tangential and rotational dashpots: c = 2 ζ √(K m*)
    /// on the pair's relative velocity (m* = m₁m₂/(m₁ + m₂), added masses included) and
    /// c_r = 2 ζ √(k_r I*) on its relative angular velocity (I* likewise); 1 is critical.
    /// The dashpots do not count towards breaking (the strengths are compared with the
    /// springs' forces). Default: `0.0` (elastic bonds, as the paper's).
    #[serde(default)]
    pub damping_ratio: f64,
}

fn default_knb() -> f64 {
    5e6
}
fn default_ktb() -> f64 {
    1e5
}
fn default_fbn() -> f64 {
    5.0
}
fn default_fbt() -> f64 {
    2.5
}
fn default_softening() -> Softening {
    Softening::Linear {
        stiffness_n_per_m: default_knb(),
    }
}
fn default_mu() -> f64 {
    0.5
}
fn default_width() -> f64 {
    1.0
}

impl Default for BondLaw {
    fn default() -> Self {
        Self {
            normal_stiffness_n_per_m: default_knb(),
            tangential_stiffness_n_per_m: default_ktb(),
            tensile_strength_n: default_fbn(),
            shear_strength_n: default_fbt(),
            softening: default_softening(),
            friction: default_mu(),
            width_factor: default_width(),
            damping_ratio: 0.0,
        }
    }
}

impl BondLaw {
    /// Checks all stiffnesses and strengths are positive.
    pub fn validate(&self) -> Result<(), DemError> {
        positive(
            "bond normal stiffness K_n^b (N/m)",
            self.normal_stiffness_n_per_m,
        )?;
        positive(
            "bond tangential stiffness K_t^b (N/m)",
            self.tangential_stiffness_n_per_m,
        )?;
        positive("bond tensile strength F_bn (N)", self.tensile_strength_n)?;
        positive("bond shear strength F_bt (N)", self.shear_strength_n)?;
        positive("bond width factor λ", self.width_factor)?;
        if !(self.damping_ratio >= 0.0 && self.damping_ratio.is_finite()) {
            return Err(DemError::OutOfRange {
                what: "bond damping ratio ζ",
                value: self.damping_ratio,
                lo: 0.0,
                hi: f64::INFINITY,
                fix: "use ζ ≥ 0 (1 is critical damping)",
            });
        }
        if let Softening::Linear { stiffness_n_per_m } = self.softening {
            positive("softening stiffness k_sf (N/m)", stiffness_n_per_m)?;
        }
        if !(self.friction >= 0.0 && self.friction.is_finite()) {
            return Err(DemError::OutOfRange {
                what: "bond friction μ",
                value: self.friction,
                lo: 0.0,
                hi: f64::INFINITY,
                fix: "use μ ≥ 0",
            });
        }
        Ok(())
    }

    /// δ₁ = −F_bn / K_n^b (m): the overlap at the peak tensile force.
    pub fn peak_overlap(&self) -> f64 {
        -self.tensile_strength_n / self.normal_stiffness_n_per_m
    }

    /// δ₂ (m): the overlap at breakage (δ₁ for a brittle bond).
    pub fn breaking_overlap(&self) -> f64 {
        match self.softening {
            Softening::Brittle => self.peak_overlap(),
            Softening::Linear { stiffness_n_per_m } => {
                self.peak_overlap() - self.tensile_strength_n / stiffness_n_per_m
            }
        }
    }

    /// The rotational stiffness k_r = K_n^b w²/12 (N·m/rad), w = 2λ min(R₁, R₂).
    pub fn rotational_stiffness(&self, r1: f64, r2: f64) -> f64 {
        let w = 2.0 * self.width_factor * r1.min(r2);
        self.normal_stiffness_n_per_m * w * w / 12.0
    }

    /// The normal force (N, positive in compression) at overlap `delta` (m) for a bond whose
    /// most tensile overlap so far is `*min_overlap` (m, ≤ 0), which it updates; `None` when the
    /// bond breaks (δ ≤ δ₂, or δ < δ₁ for a brittle bond).
    pub fn normal_force(&self, delta: f64, min_overlap: &mut f64) -> Option<f64> {
        let k = self.normal_stiffness_n_per_m;
        if delta >= 0.0 {
            return Some(k * delta);
        }
        let d1 = self.peak_overlap();
        match self.softening {
            Softening::Brittle => {
                if delta < d1 {
                    None
                } else {
                    Some(k * delta)
                }
            }
            Softening::Linear {
                stiffness_n_per_m: ksf,
            } => {
                let d2 = self.breaking_overlap();
                if delta <= d2 {
                    return None;
                }
                if delta < *min_overlap {
                    *min_overlap = delta;
                }
                let dmin = *min_overlap;
                if dmin >= d1 {
                    Some(k * delta)
                } else {
                    let envelope = -self.tensile_strength_n + ksf * (d1 - dmin);
                    Some(envelope * delta / dmin)
                }
            }
        }
    }
}

/// How a bond broke.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum BreakMode {
    /// Opened past δ₂ (or past δ₁ for a brittle bond).
    Tension,
    /// Tangential force above F_bt + μ F_n.
    Shear,
}

/// A record of one bond breakage.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Breakage {
    /// Time of breakage (s).
    pub time_s: f64,
    /// The bonded particles (lower index first).
    pub particles: (usize, usize),
    /// The bond's contact point at breakage (m).
    pub position: DVec2,
    /// Tension or shear.
    pub mode: BreakMode,
}

/// One bond and its state.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Bond {
    /// First particle (the lower index).
    pub i: usize,
    /// Second particle.
    pub j: usize,
    /// Distance between centres at bonding d₀ (m).
    pub rest_distance_m: f64,
    /// Relative rotation θ_j − θ_i at bonding (rad).
    pub rest_rotation_rad: f64,
    /// Most tensile overlap reached δ_min (m, ≤ 0): the damage.
    pub min_overlap_m: f64,
    /// Tangential spring elongation ξ (m).
    pub tangential_m: f64,
    /// Normal force at the last evaluation (N, compression positive).
    pub normal_force_n: f64,
    /// Tangential force at the last evaluation (N).
    pub tangential_force_n: f64,
    /// Whether the bond has broken (for good).
    pub broken: bool,
}

impl Bond {
    /// A fresh bond between `i` and `j` at centre distance `distance` (m) and relative
    /// rotation `rotation` (rad).
    pub fn new(i: usize, j: usize, distance: f64, rotation: f64) -> Self {
        let (i, j, rotation) = if i < j {
            (i, j, rotation)
        } else {
            (j, i, -rotation)
        };
        Self {
            i,
            j,
            rest_distance_m: distance,
            rest_rotation_rad: rotation,
            min_overlap_m: 0.0,
            tangential_m: 0.0,
            normal_force_n: 0.0,
            tangential_force_n: 0.0,
            broken: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn peak_softening_and_secant() {
        let law = BondLaw {
            softening: Softening::Linear {
                stiffness_n_per_m: 2.5e6,
            },
            ..BondLaw::default()
        };
        let d1 = law.peak_overlap();
        let d2 = law.breaking_overlap();
        assert_abs_diff_eq!(d1, -1e-6, epsilon = 1e-18);
        assert_abs_diff_eq!(d2, -3e-6, epsilon = 1e-18);
        let mut m = 0.0;
        assert_eq!(law.normal_force(d1, &mut m), Some(-5.0));
        let mid = 0.5 * (d1 + d2);
        let f_mid = law.normal_force(mid, &mut m).unwrap();
        assert_abs_diff_eq!(f_mid, -2.5, epsilon = 1e-9);
        // Secant back: half way to the origin gives half the force.
        let f_back = law.normal_force(0.5 * mid, &mut m).unwrap();
        assert_abs_diff_eq!(f_back, 0.5 * f_mid, epsilon = 1e-9);
        assert_eq!(law.normal_force(d2, &mut m), None);
    }

    #[test]
    fn brittle_breaks_at_peak() {
        let law = BondLaw {
            softening: Softening::Brittle,
            ..BondLaw::default()
        };
        let mut m = 0.0;
        let d1 = law.peak_overlap();
        assert!(law.normal_force(d1, &mut m).is_some());
        assert!(law.normal_force(d1 * 1.000001, &mut m).is_none());
    }
}
