//! Isothermal growth: the bubble's volume follows the hydrostatic pressure at its depth.
//!
//! The paper's eq. 5, P₁V₁/T₁ = P₂V₂/T₂, at constant temperature: P V = P_ref V_ref, with the
//! reference pair fixed when the bubble is made. The pressure is the analytic hydrostatic one
//! (the lattice fluid carries no gravity, docs/model.md §1):
//!
//! P(y) = P_top + ρ_f g (H − y),
//!
//! with P_top the pressure at the domain's top y = H. The radius follows from the volume:
//! V = π R² b for a disk of thickness b (so R ∝ P^(−1/2)) and V = 4/3 π R³ for a sphere
//! (R ∝ P^(−1/3)). The gas mass is fixed, so the gas density ρ_b = m / V falls as the bubble
//! rises.
//!
//! The radius is always computed from the reference pair, never by accumulating increments:
//! moving a bubble down and back up restores its radius exactly.
//!
//! ```
//! use ebullition_bubble::{Hydrostatic, HydrostaticConfig, growth};
//! use ebullition_dem::force::Volume;
//!
//! let water = Hydrostatic::new(&HydrostaticConfig { top_height: 10.0, top_pressure: 1.0e5, ..Default::default() })?;
//! let disk = Volume::Disk { thickness_m: 1.0 };
//! let (p0, v0) = (water.pressure(0.0), disk.of_radius(1e-3));
//! // At the top the pressure is lower, so the bubble is larger: R = R₀ (P₀ / P)^(1/2).
//! let r = growth::radius_at_pressure(disk, p0, v0, water.pressure(10.0));
//! assert!((r - 1e-3 * (p0 / 1.0e5).sqrt()).abs() < 1e-15);
//! # Ok::<(), ebullition_bubble::BubbleError>(())
//! ```

use crate::error::{BubbleError, non_negative, positive};
use ebullition_dem::force::Volume;
use std::f64::consts::PI;

/// The fluid column that sets the bubbles' pressure (SI units).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HydrostaticConfig {
    /// Pressure at the domain's top y = H, P_top (Pa). Default: `1.0e7` (about 1000 m of water,
    /// where the paper's gas sits).
    #[serde(default = "default_top_pressure")]
    pub top_pressure: f64,
    /// Height of the domain's top H (m); the domain spans 0 ≤ y ≤ H. Default: `0.06` (the
    /// paper's tube).
    #[serde(default = "default_top_height")]
    pub top_height: f64,
    /// Fluid density ρ_f (kg/m³). Default: `1000.0`.
    #[serde(default = "default_fluid_density")]
    pub fluid_density: f64,
    /// Magnitude g of the gravitational acceleration, which points along −y (m/s²).
    /// Default: `9.81`.
    #[serde(default = "default_gravity")]
    pub gravity: f64,
}

fn default_top_pressure() -> f64 {
    1.0e7
}
fn default_top_height() -> f64 {
    0.06
}
fn default_fluid_density() -> f64 {
    1000.0
}
fn default_gravity() -> f64 {
    9.81
}

impl Default for HydrostaticConfig {
    fn default() -> Self {
        Self {
            top_pressure: default_top_pressure(),
            top_height: default_top_height(),
            fluid_density: default_fluid_density(),
            gravity: default_gravity(),
        }
    }
}

/// A checked [`HydrostaticConfig`]: P(y) > 0 everywhere in 0 ≤ y ≤ H.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hydrostatic {
    config: HydrostaticConfig,
}

impl Hydrostatic {
    /// Checks `config`: ρ_f > 0, g ≥ 0, H > 0, all finite, and P > 0 over the whole domain.
    pub fn new(config: &HydrostaticConfig) -> Result<Self, BubbleError> {
        positive("fluid_density", config.fluid_density)?;
        non_negative("gravity", config.gravity)?;
        positive("top_height", config.top_height)?;
        if !config.top_pressure.is_finite() {
            return Err(BubbleError::InvalidParameter {
                name: "top_pressure",
                value: config.top_pressure,
                expected: "finite",
            });
        }
        let checked = Self { config: *config };
        // With g ≥ 0 the pressure is lowest at the top; check both ends all the same.
        for y in [config.top_height, 0.0] {
            let p = checked.pressure(y);
            if p <= 0.0 {
                return Err(BubbleError::NonPositivePressure {
                    top_pressure: config.top_pressure,
                    y,
                    pressure: p,
                });
            }
        }
        Ok(checked)
    }

    /// The configuration it was built from.
    pub fn config(&self) -> &HydrostaticConfig {
        &self.config
    }

    /// Fluid density ρ_f (kg/m³).
    pub fn fluid_density(&self) -> f64 {
        self.config.fluid_density
    }

    /// Magnitude of gravity g (m/s²), pointing along −y.
    pub fn gravity(&self) -> f64 {
        self.config.gravity
    }

    /// The gravity vector (0, −g) (m/s²).
    pub fn gravity_vector(&self) -> glam::DVec2 {
        glam::DVec2::new(0.0, -self.config.gravity)
    }

    /// Hydrostatic pressure P = P_top + ρ_f g (H − y) (Pa) at height `y` (m), with `y` clamped
    /// to the domain 0 ≤ y ≤ H (a bubble that overshoots a wall keeps the wall's pressure, so
    /// P stays positive and stepping cannot fail).
    #[inline]
    pub fn pressure(&self, y: f64) -> f64 {
        let c = &self.config;
        let y = y.clamp(0.0, c.top_height);
        c.top_pressure + c.fluid_density * c.gravity * (c.top_height - y)
    }

    /// dP/dy = −ρ_f g inside the domain (Pa/m), 0 outside it (where the pressure is clamped).
    #[inline]
    pub fn pressure_gradient(&self, y: f64) -> f64 {
        if (0.0..=self.config.top_height).contains(&y) {
            -self.config.fluid_density * self.config.gravity
        } else {
            0.0
        }
    }

    /// Gravity and buoyancy together, (ρ_b − ρ_f) V g, as `dem`'s force source, for bodies
    /// whose volume follows from their radius by `volume`.
    pub fn gravity_buoyancy(&self, volume: Volume) -> ebullition_dem::force::GravityBuoyancy {
        ebullition_dem::force::GravityBuoyancy::new(
            self.gravity_vector(),
            self.config.fluid_density,
            volume,
        )
    }
}

/// The radius (m) of a body of volume `v` (m³): R = √(V / (π b)) for a disk, ∛(3V / (4π))
/// for a sphere. The inverse of [`Volume::of_radius`].
#[inline]
pub fn radius_of_volume(volume: Volume, v: f64) -> f64 {
    match volume {
        Volume::Disk { thickness_m } => (v / (PI * thickness_m)).sqrt(),
        Volume::Sphere => (3.0 * v / (4.0 * PI)).cbrt(),
    }
}

/// The radius (m) at pressure `p` (Pa) of a bubble whose gas had volume `v_ref` (m³) at
/// pressure `p_ref` (Pa): V = P_ref V_ref / P (isothermal), then [`radius_of_volume`].
#[inline]
pub fn radius_at_pressure(volume: Volume, p_ref: f64, v_ref: f64, p: f64) -> f64 {
    radius_of_volume(volume, p_ref * v_ref / p)
}

/// The exponent n of R ∝ P^(−1/n): 2 for a disk, 3 for a sphere.
#[inline]
pub fn dimension(volume: Volume) -> f64 {
    match volume {
        Volume::Disk { .. } => 2.0,
        Volume::Sphere => 3.0,
    }
}

/// The instantaneous growth rate Ṙ = −(R / (n P)) dP/dy · v_y (m/s) of a bubble of radius `r`
/// (m) rising at vertical velocity `v_y` (m/s) through height `y` (m); n from [`dimension`].
///
/// This is the analytic rate; [`crate::Bubbles::grow`] also records the finite-difference rate
/// of its last update, which is what the immersed boundary's markers should use (it moves the
/// markers exactly to the new radius).
pub fn growth_rate(hydro: &Hydrostatic, volume: Volume, r: f64, y: f64, v_y: f64) -> f64 {
    -r / (dimension(volume) * hydro.pressure(y)) * hydro.pressure_gradient(y) * v_y
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::{assert_relative_eq, relative_eq};

    #[test]
    fn radius_of_volume_inverts_volume_of_radius() {
        for volume in [Volume::Disk { thickness_m: 0.3 }, Volume::Sphere] {
            for r in [1e-5, 1e-3, 0.7] {
                let back = radius_of_volume(volume, volume.of_radius(r));
                // A square or cube root after a product: a few ulps.
                assert!(
                    relative_eq!(back, r, epsilon = 0.0, max_relative = 4.0 * f64::EPSILON),
                    "{volume:?} {r}"
                );
            }
        }
    }

    #[test]
    fn pressure_is_hydrostatic_and_clamped() {
        let h = Hydrostatic::new(&HydrostaticConfig {
            top_pressure: 2.0e5,
            top_height: 2.0,
            ..Default::default()
        })
        .unwrap();
        assert_eq!(h.pressure(2.0), 2.0e5);
        assert_eq!(h.pressure(0.0), 2.0e5 + 1000.0 * 9.81 * 2.0);
        assert_eq!(h.pressure(5.0), 2.0e5);
        assert_eq!(h.pressure(-1.0), h.pressure(0.0));
    }

    #[test]
    fn non_positive_pressure_is_an_error() {
        let err = Hydrostatic::new(&HydrostaticConfig {
            top_pressure: 0.0,
            ..Default::default()
        })
        .unwrap_err();
        assert!(matches!(err, BubbleError::NonPositivePressure { .. }));
        assert!(err.to_string().contains("raise top_pressure"));
    }

    #[test]
    fn analytic_growth_rate_matches_a_finite_difference() {
        let h = Hydrostatic::new(&HydrostaticConfig {
            top_pressure: 1.0e4,
            top_height: 10.0,
            ..Default::default()
        })
        .unwrap();
        for volume in [Volume::default(), Volume::Sphere] {
            let (y, vy, dt) = (4.0, 0.3, 1e-4);
            let (p0, v0) = (h.pressure(y), volume.of_radius(1e-3));
            let r = |y: f64| radius_at_pressure(volume, p0, v0, h.pressure(y));
            let fd = (r(y + vy * dt) - r(y - vy * dt)) / (2.0 * dt);
            let exact = growth_rate(&h, volume, 1e-3, y, vy);
            // Central difference: error O((v dt / L)²) with L = P/(ρ g) ≈ 7 m, far below 1e-8.
            assert_relative_eq!(fd, exact, epsilon = 0.0, max_relative = 1e-8);
        }
    }
}
