//! The shortest period of a contact or bond with the fluid's added mass, in fluid steps
//! (`check`'s `contact-period-unresolved`).

use super::{grain_count, grain_radius_range, stiffest};
use crate::scene::Scene;
use std::f64::consts::{PI, TAU};

/// The stiffest contact or bond mode a fluid step holds its load over.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactPeriod {
    /// Its period 2π/ω with the added mass on each body (s).
    pub period_s: f64,
    /// Which mode: `normal`, `tangential`, `bond-normal`, `bond-tangential`, `bubble-grain`.
    pub mode: &'static str,
    /// The period over the fluid step.
    pub fluid_steps: f64,
}

/// The stiffest mode among the grains' contacts and bonds and a bubble's contact with a grain,
/// each body carrying the 2D added mass of a disk, ρ_f π R² b (C_a = 1), besides its own: two
/// of the smallest grains at the smallest density bound a pair's mass from below (m*/2 each
/// way, as the DEM's critical step takes it). A mode whose period spans few fluid steps is
/// driven by a load that the coupling holds constant over each step, and its bonds see that
/// staircase. `None` without moving grains.
pub(super) fn contact_period(s: &Scene) -> Option<ContactPeriod> {
    let dem = s.dem.as_ref()?;
    let (r_min, r_max) = grain_radius_range(s);
    if r_max == 0.0 {
        return None;
    }
    let rho_min = crate::phases::grains::lightest_grain_density(s)?;
    let b = s.domain.thickness;
    let area = PI * r_min * r_min * b;
    let m = (rho_min + s.fluid.density) * area;
    let m_star = if grain_count(s) >= 2 { 0.5 * m } else { m };
    let mut w2 = vec![
        (dem.normal_stiffness / m_star, "normal"),
        (3.0 * dem.tangential_stiffness / m_star, "tangential"),
    ];
    if let Some(bonds) = &s.bonds {
        let pair = 0.5 * m;
        w2.push((bonds.normal_stiffness / pair, "bond-normal"));
        w2.push((3.0 * bonds.tangential_stiffness / pair, "bond-tangential"));
    }
    for bub in &s.bubble {
        let v = PI * bub.radius * bub.radius * b;
        let m_b = (bub.density + s.fluid.density) * v;
        let pair = 1.0 / (1.0 / m_b + 1.0 / m);
        w2.push((
            s.capillary.contact_reduction * dem.normal_stiffness / pair,
            "bubble-grain",
        ));
    }
    let (omega2, mode) = stiffest(w2);
    let period_s = TAU / omega2.sqrt();
    period_s.is_finite().then(|| ContactPeriod {
        period_s,
        mode,
        fluid_steps: period_s / s.dt(),
    })
}
