//! The detachment force of the bubble's inner (Laplace) pressure on a grain (paper eqs. 24–25).
//!
//! Which one should I use? The paper found this force "too small to push the gas bubble and
//! the neighbouring solid particles apart" and uses the linear contact law of eq. 26 instead
//! ([`crate::contact::LinearContact`]); so does this crate by default. This law is offered as
//! the option [`crate::contact::GrainContact::LaplacePressure`] to reproduce that finding.
//!
//! - 2D (eq. 24): F_p = (4 T / R_b) π R_p sin φ, as printed. Eq. 24 is a pressure times a
//!   length, i.e. newtons per metre of thickness; this crate multiplies it by the thickness b
//!   to make it a force per disk (with b = 1 m it is the paper's number).
//! - 3D (eq. 25): F_p = (2 T / R_b) π R_p² sin² φ: the Laplace pressure 2T/R_b over the contact
//!   disk of radius R_p sin φ.
//!
//! φ is the contact-line angle of [`crate::capillary::contact_line_angle`]; the force pushes
//! bubble and grain apart along the line of centres.

use ebullition_dem::force::Volume;
use std::f64::consts::PI;

/// F_p (N per body, ≥ 0, repulsive) for surface tension `surface_tension` (N/m), bubble radius
/// `r_bubble`, grain radius `r_grain` (m) and contact-line angle `phi` (rad); eq. 24 (times b)
/// for disks, eq. 25 for spheres.
#[inline]
pub fn laplace_detachment_force(
    volume: Volume,
    surface_tension: f64,
    r_bubble: f64,
    r_grain: f64,
    phi: f64,
) -> f64 {
    let s = phi.sin();
    match volume {
        Volume::Disk { thickness_m } => {
            4.0 * surface_tension / r_bubble * PI * r_grain * s * thickness_m
        }
        Volume::Sphere => 2.0 * surface_tension / r_bubble * PI * r_grain * r_grain * s * s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn sphere_form_is_laplace_pressure_times_contact_area() {
        let (t, rb, rp, phi) = (0.0756, 1e-3, 2e-3, 0.4);
        let f = laplace_detachment_force(Volume::Sphere, t, rb, rp, phi);
        let area = PI * (rp * phi.sin()).powi(2);
        assert_relative_eq!(f, 2.0 * t / rb * area, epsilon = 0.0, max_relative = 1e-15);
    }

    #[test]
    fn disk_form_scales_with_thickness() {
        let f1 = laplace_detachment_force(Volume::Disk { thickness_m: 1.0 }, 0.07, 1e-3, 1e-3, 0.3);
        let f2 = laplace_detachment_force(Volume::Disk { thickness_m: 0.5 }, 0.07, 1e-3, 1e-3, 0.3);
        assert_relative_eq!(f1, 2.0 * f2, epsilon = 0.0, max_relative = 1e-15);
        assert!(f1 > 0.0);
    }
}
