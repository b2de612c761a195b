//! The capillary force of a three-phase contact (paper eqs. 3 and 4).
//!
//! While a bubble (radius R_b) overlaps a grain (radius R_p), the gas–water interface meets the
//! grain along a contact line. Integrating the surface tension's component along the line of
//! centres over that line gives
//!
//! - 2D (eq. 3): F_C = 2 R_p T_s sin φ sin(θ − φ),
//! - 3D (eq. 4): F_C = 2π R_p T_s sin φ sin(θ − φ),
//!
//! with T_s the surface tension (0.0756 N/m), θ the contact angle, and φ the angle at the
//! grain's centre between the line of centres and the contact line, here taken from the
//! intersection of the two circles ([`contact_line_angle`]).
//!
//! **Units and the out-of-plane convention.** Eq. 3 is the paper's quasi-3D closure: it is in
//! newtons *per body* and is **not** multiplied by the thickness b, unlike every other 2D force
//! in this crate and in `dem` (a strictly two-dimensional meniscus would give 2 b T_s sin(θ − φ)).
//! With b = 1 m it is about 1e-3 of a millimetre bubble's buoyancy (docs/model.md §4), which
//! [`negligible_capillary_warnings`] reports.
//!
//! **Sign and direction.** F_C > 0 pulls the bubble towards the grain (and the grain towards
//! the bubble, equally and oppositely), along the line of centres; it makes no torque. It is
//! zero at φ = 0 and φ = θ, largest at φ = θ/2 with 2 R_p T_s sin²(θ/2) (2D) or
//! 2π R_p T_s sin²(θ/2) (3D), and negative (pushing out) for φ > θ. A bubble held against a
//! load sits on the stable branch φ ∈ (θ/2, θ); a load above the maximum detaches it.
//!
//! ```
//! use ebullition_bubble::capillary::{Capillary, CapillaryConfig};
//! use ebullition_dem::force::Volume;
//!
//! let cap = Capillary::new(&CapillaryConfig::default(), Volume::default())?; // θ = 30°, 2D
//! let r_grain = 2e-3;
//! let max = cap.max_force(r_grain);
//! assert_eq!(cap.force(r_grain, cap.contact_angle() / 2.0), max);
//! assert_eq!(cap.force(r_grain, cap.contact_angle()), 0.0);
//! # Ok::<(), ebullition_bubble::BubbleError>(())
//! ```

use crate::Bubbles;
use crate::error::{BubbleError, BubbleWarning, positive};
use crate::growth::Hydrostatic;
use ebullition_dem::force::Volume;
use std::f64::consts::PI;

/// The capillary law's parameters.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CapillaryConfig {
    /// Contact angle θ (rad), in (0, π). Default: `π/6` (30°, water on quartz).
    #[serde(default = "default_contact_angle")]
    pub contact_angle_rad: f64,
    /// Surface tension T_s (N/m). Default: `0.0756` (water at 0 °C, the paper's value).
    #[serde(default = "default_surface_tension")]
    pub surface_tension: f64,
}

fn default_contact_angle() -> f64 {
    PI / 6.0
}
fn default_surface_tension() -> f64 {
    0.0756
}

impl Default for CapillaryConfig {
    fn default() -> Self {
        Self {
            contact_angle_rad: default_contact_angle(),
            surface_tension: default_surface_tension(),
        }
    }
}

/// A checked capillary law for disks (eq. 3) or spheres (eq. 4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Capillary {
    theta: f64,
    surface_tension: f64,
    /// 2 (eq. 3) or 2π (eq. 4).
    prefactor: f64,
}

impl Capillary {
    /// Checks `config` (θ in (0, π), T_s > 0) and picks eq. 3 for disks, eq. 4 for spheres.
    pub fn new(config: &CapillaryConfig, volume: Volume) -> Result<Self, BubbleError> {
        let theta = config.contact_angle_rad;
        if !(theta.is_finite() && theta > 0.0 && theta < PI) {
            return Err(BubbleError::ContactAngleOutOfRange { angle_rad: theta });
        }
        positive("surface_tension", config.surface_tension)?;
        let prefactor = match volume {
            Volume::Disk { .. } => 2.0,
            Volume::Sphere => 2.0 * PI,
        };
        Ok(Self {
            theta,
            surface_tension: config.surface_tension,
            prefactor,
        })
    }

    /// The contact angle θ (rad).
    pub fn contact_angle(&self) -> f64 {
        self.theta
    }

    /// The surface tension T_s (N/m).
    pub fn surface_tension(&self) -> f64 {
        self.surface_tension
    }

    /// F_C (N per body; not scaled by b) for a grain of radius `r_grain` (m) and contact-line
    /// angle `phi` (rad): 2 R_p T_s sin φ sin(θ − φ) in 2D, 2π R_p T_s sin φ sin(θ − φ) in 3D.
    /// Positive pulls bubble and grain together.
    #[inline]
    pub fn force(&self, r_grain: f64, phi: f64) -> f64 {
        self.prefactor * r_grain * self.surface_tension * phi.sin() * (self.theta - phi).sin()
    }

    /// The largest capillary force (N per body), at φ = θ/2: 2 R_p T_s sin²(θ/2) in 2D,
    /// 2π R_p T_s sin²(θ/2) in 3D.
    #[inline]
    pub fn max_force(&self, r_grain: f64) -> f64 {
        let s = (0.5 * self.theta).sin();
        self.prefactor * r_grain * self.surface_tension * s * s
    }

    /// F_C (N) for a bubble of radius `r_bubble` whose centre is `distance` (m) from the
    /// centre of a grain of radius `r_grain`; zero without a three-phase contact.
    #[inline]
    pub fn force_at_distance(&self, r_grain: f64, r_bubble: f64, distance: f64) -> f64 {
        contact_line_angle(r_grain, r_bubble, distance).map_or(0.0, |phi| self.force(r_grain, phi))
    }
}

/// The angle φ (rad, in [0, π]) at the grain's centre between the line of centres and the
/// contact line, where a grain of radius `r_grain` and a bubble of radius `r_bubble` with
/// centres `distance` apart intersect; `None` when the circles do not cross (apart, touching,
/// or one inside the other), i.e. without a three-phase contact.
///
/// cos φ follows from the law of cosines, sin φ from the triangle's area by Kahan's
/// cancellation-free form of Heron's formula, so φ stays accurate for shallow overlaps.
pub fn contact_line_angle(r_grain: f64, r_bubble: f64, distance: f64) -> Option<f64> {
    let (p, b, d) = (r_grain, r_bubble, distance);
    if !(d < p + b && d > (p - b).abs()) {
        return None;
    }
    // Kahan: sides sorted x ≥ y ≥ z, area = ¼ √((x+(y+z))(z−(x−y))(z+(x−y))(x+(y−z))).
    let mut s = [p, b, d];
    s.sort_by(|u, v| v.total_cmp(u));
    let [x, y, z] = s;
    let q = (x + (y + z)) * (z - (x - y)) * (z + (x - y)) * (x + (y - z));
    let area = 0.25 * q.max(0.0).sqrt();
    let sin_phi = 2.0 * area / (p * d);
    let cos_phi = (p * p + d * d - b * b) / (2.0 * p * d);
    Some(sin_phi.atan2(cos_phi))
}

/// The centre distance (m) at which a grain of radius `r_grain` and a bubble of radius
/// `r_bubble` meet at contact-line angle `phi` (rad), on the branch where the bubble's centre
/// lies beyond the contact line's chord: d = R_p cos φ + √(R_b² − R_p² sin² φ). `None` if the
/// bubble is too small to reach that angle (R_b < R_p sin φ).
pub fn distance_at_angle(r_grain: f64, r_bubble: f64, phi: f64) -> Option<f64> {
    let h = r_grain * phi.sin();
    let under = r_bubble * r_bubble - h * h;
    (under >= 0.0).then(|| r_grain * phi.cos() + under.sqrt())
}

/// Pushes a [`BubbleWarning::CapillaryNegligible`] for each bubble of `bubbles` whose largest
/// capillary force on a grain of radius `r_grain` (m) is below 1 % of its net buoyancy
/// |(ρ_b − ρ_f) V g|. Bubbles with no net buoyancy (g = 0 or neutral) are never flagged.
pub fn negligible_capillary_warnings(
    bubbles: &Bubbles,
    capillary: &Capillary,
    hydro: &Hydrostatic,
    r_grain: f64,
    warnings: &mut Vec<BubbleWarning>,
) {
    let view = bubbles.view();
    for i in 0..view.len() {
        let v = bubbles.volume().of_radius(view.radius[i]);
        let net = ((view.mass[i] - hydro.fluid_density() * v) * hydro.gravity()).abs();
        if net > 0.0 {
            let ratio = capillary.max_force(r_grain) / net;
            if ratio < 0.01 {
                warnings.push(BubbleWarning::CapillaryNegligible { index: i, ratio });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::{abs_diff_eq, assert_abs_diff_eq, assert_relative_eq};

    #[test]
    fn angle_from_the_law_of_cosines() {
        // R_p = 3, R_b = 4, d = 5: the contact line meets the grain at a right angle to the
        // bubble's radius, cos φ = (9 + 25 − 16) / 30 = 3/5.
        let phi = contact_line_angle(3.0, 4.0, 5.0).unwrap();
        assert_abs_diff_eq!(phi, (0.6f64).acos(), epsilon = 1e-15);
        // d = 4: cos φ = (9 + 16 − 16) / 24 = 3/8.
        let phi = contact_line_angle(3.0, 4.0, 4.0).unwrap();
        assert_abs_diff_eq!(phi, (0.375f64).acos(), epsilon = 1e-15);
        // A shallow overlap: φ ≈ √(2 δ R_b / (R_p (R_p + R_b))) to leading order.
        let delta = 1e-10;
        let phi = contact_line_angle(1.0, 1.0, 2.0 - delta).unwrap();
        let approx = (delta).sqrt();
        assert_relative_eq!(phi, approx, epsilon = 0.0, max_relative = 1e-3);
    }

    #[test]
    fn no_contact_line_apart_touching_or_inside() {
        assert_eq!(contact_line_angle(1.0, 1.0, 2.0), None);
        assert_eq!(contact_line_angle(1.0, 1.0, 2.5), None);
        assert_eq!(contact_line_angle(1.0, 3.0, 1.5), None);
        assert_eq!(contact_line_angle(3.0, 1.0, 1.5), None);
    }

    #[test]
    fn distance_at_angle_inverts_the_angle() {
        for &(p, b) in &[(1.0, 1.0), (2.0e-3, 1.5e-3), (1.0e-3, 4.0e-3)] {
            for k in 1..10 {
                let phi = 0.1 * k as f64;
                if let Some(d) = distance_at_angle(p, b, phi) {
                    let back = contact_line_angle(p, b, d).unwrap();
                    assert!(
                        abs_diff_eq!(back, phi, epsilon = 1e-12),
                        "{p} {b} {phi} {back}"
                    );
                }
            }
        }
    }

    #[test]
    fn capillarity_is_negligible_for_a_unit_thickness_disk_but_not_a_small_sphere() {
        use crate::{BubbleSpec, HydrostaticConfig};
        use glam::DVec2;
        let hydro = Hydrostatic::new(&HydrostaticConfig::default()).unwrap();
        let spec = [BubbleSpec::new(DVec2::new(0.05, 0.025), 1.5e-3)];
        let mut w = Vec::new();
        let disk = Bubbles::new(Volume::default(), &hydro, &spec, &mut w).unwrap();
        let cap = Capillary::new(&CapillaryConfig::default(), Volume::default()).unwrap();
        negligible_capillary_warnings(&disk, &cap, &hydro, 2e-3, &mut w);
        // Sand (docs/model.md §4): 2 R_p T_s sin²(15°) ≈ 2e-5 N against ≈ 0.062 N of buoyancy.
        match w[..] {
            [BubbleWarning::CapillaryNegligible { index: 0, ratio }] => {
                assert!(ratio > 1e-4 && ratio < 1e-3, "{ratio}")
            }
            _ => panic!("{w:?}"),
        }
        let small = [BubbleSpec::new(DVec2::new(0.05, 0.025), 1e-4)];
        let sphere = Bubbles::new(Volume::Sphere, &hydro, &small, &mut w).unwrap();
        let cap3 = Capillary::new(&CapillaryConfig::default(), Volume::Sphere).unwrap();
        let before = w.len();
        negligible_capillary_warnings(&sphere, &cap3, &hydro, 1e-4, &mut w);
        assert_eq!(w.len(), before);
    }

    #[test]
    fn contact_angle_outside_zero_pi_is_an_error() {
        for bad in [0.0, PI, -0.1, 4.0, f64::NAN] {
            let cfg = CapillaryConfig {
                contact_angle_rad: bad,
                ..Default::default()
            };
            assert!(matches!(
                Capillary::new(&cfg, Volume::default()),
                Err(BubbleError::ContactAngleOutOfRange { .. })
            ));
        }
    }
}
