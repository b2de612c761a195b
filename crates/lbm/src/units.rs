//! SI ↔ lattice units. A [`Units`] holds the three scales — grid spacing h (m), time step Δt (s)
//! and reference density ρ₀ (kg/m³) — and converts lengths, times, velocities, viscosities,
//! densities, pressures, accelerations and force densities. The derived checks say whether a
//! set-up is inside the method's range: ν implied by τ, Mach number, grid Reynolds number.
//!
//! ```
//! use ebullition_lbm::units::Units;
//! // The paper's tube scene: h = 0.2 mm, water, τ = 0.5001.
//! let u = Units::from_tau(2e-4, 1e-6, 0.5001, 1000.0)?;
//! assert!((u.dt_si() - 1.333e-6).abs() < 1e-9);
//! assert!((u.nu_lattice(1e-6) - 0.0001 / 3.0).abs() < 1e-15);
//! assert!(u.mach(0.2) < 0.1);
//! # Ok::<(), ebullition_lbm::LbmError>(())
//! ```

use crate::error::{LbmError, tau_ok};

/// c_s in lattice units, 1/√3.
pub const CS_LATTICE: f64 = 0.577_350_269_189_625_8;

/// The three scales of a lattice in SI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Units {
    h_si: f64,
    dt_si: f64,
    rho0_si: f64,
}

fn positive(name: &'static str, v: f64) -> Result<f64, LbmError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(LbmError::InvalidParameter {
            name,
            value: v,
            hint: "a unit scale must be finite and > 0 (SI: m, s, kg/m³)",
        })
    }
}

impl Units {
    /// Scales from h (m), Δt (s) and ρ₀ (kg/m³).
    pub fn new(h_si: f64, dt_si: f64, rho0_si: f64) -> Result<Self, LbmError> {
        Ok(Self {
            h_si: positive("h_si", h_si)?,
            dt_si: positive("dt_si", dt_si)?,
            rho0_si: positive("rho0_si", rho0_si)?,
        })
    }

    /// Scales from h (m), the fluid's kinematic viscosity ν (m²/s) and the relaxation time τ:
    /// Δt = ν_lattice h²/ν with ν_lattice = (τ − ½)/3.
    pub fn from_tau(h_si: f64, nu_si: f64, tau: f64, rho0_si: f64) -> Result<Self, LbmError> {
        let tau = tau_ok("tau", tau)?;
        let nu_si = positive("nu_si", nu_si)?;
        let h = positive("h_si", h_si)?;
        Self::new(h, (tau - 0.5) / 3.0 * h * h / nu_si, rho0_si)
    }

    /// Grid spacing h, m.
    pub fn h_si(&self) -> f64 {
        self.h_si
    }

    /// Time step Δt, s.
    pub fn dt_si(&self) -> f64 {
        self.dt_si
    }

    /// Reference density ρ₀, kg/m³.
    pub fn rho0_si(&self) -> f64 {
        self.rho0_si
    }

    /// Length: m → lattice.
    pub fn length_lattice(&self, x_si: f64) -> f64 {
        x_si / self.h_si
    }

    /// Length: lattice → m.
    pub fn length_si(&self, x_lattice: f64) -> f64 {
        x_lattice * self.h_si
    }

    /// Time: s → steps.
    pub fn time_lattice(&self, t_si: f64) -> f64 {
        t_si / self.dt_si
    }

    /// Time: steps → s.
    pub fn time_si(&self, t_lattice: f64) -> f64 {
        t_lattice * self.dt_si
    }

    /// Velocity: m/s → lattice.
    pub fn velocity_lattice(&self, u_si: f64) -> f64 {
        u_si * self.dt_si / self.h_si
    }

    /// Velocity: lattice → m/s.
    pub fn velocity_si(&self, u_lattice: f64) -> f64 {
        u_lattice * self.h_si / self.dt_si
    }

    /// Kinematic viscosity: m²/s → lattice.
    pub fn nu_lattice(&self, nu_si: f64) -> f64 {
        nu_si * self.dt_si / (self.h_si * self.h_si)
    }

    /// Kinematic viscosity: lattice → m²/s.
    pub fn nu_si(&self, nu_lattice: f64) -> f64 {
        nu_lattice * self.h_si * self.h_si / self.dt_si
    }

    /// The relaxation time that gives viscosity ν (m²/s): τ = ½ + 3 ν_lattice.
    pub fn tau_for(&self, nu_si: f64) -> f64 {
        0.5 + 3.0 * self.nu_lattice(nu_si)
    }

    /// The viscosity (m²/s) implied by relaxation time τ.
    pub fn nu_si_from_tau(&self, tau: f64) -> f64 {
        self.nu_si((tau - 0.5) / 3.0)
    }

    /// Density: kg/m³ → lattice.
    pub fn density_lattice(&self, rho_si: f64) -> f64 {
        rho_si / self.rho0_si
    }

    /// Density: lattice → kg/m³.
    pub fn density_si(&self, rho_lattice: f64) -> f64 {
        rho_lattice * self.rho0_si
    }

    /// Pressure (deviation): lattice → Pa.
    pub fn pressure_si(&self, p_lattice: f64) -> f64 {
        p_lattice * self.rho0_si * self.h_si * self.h_si / (self.dt_si * self.dt_si)
    }

    /// Acceleration: m/s² → lattice.
    pub fn acceleration_lattice(&self, a_si: f64) -> f64 {
        a_si * self.dt_si * self.dt_si / self.h_si
    }

    /// Force density: N/m³ → lattice.
    pub fn force_density_lattice(&self, f_si: f64) -> f64 {
        f_si / self.rho0_si * self.dt_si * self.dt_si / self.h_si
    }

    /// Force density: lattice → N/m³.
    pub fn force_density_si(&self, f_lattice: f64) -> f64 {
        f_lattice * self.rho0_si * self.h_si / (self.dt_si * self.dt_si)
    }

    /// Mach number u/c_s of a speed (m/s).
    pub fn mach(&self, u_si: f64) -> f64 {
        self.velocity_lattice(u_si).abs() / CS_LATTICE
    }

    /// Grid Reynolds number u h/ν of a speed (m/s) and viscosity (m²/s).
    pub fn grid_reynolds(&self, u_si: f64, nu_si: f64) -> f64 {
        u_si.abs() * self.h_si / nu_si
    }

    /// Checks a set-up: τ implied by ν must exceed ½, and the Mach number of `u_max_si` must stay
    /// at or below `mach_limit` (0.1–0.3 usual). Returns the τ.
    pub fn check(&self, nu_si: f64, u_max_si: f64, mach_limit: f64) -> Result<f64, LbmError> {
        let tau = self.tau_for(nu_si);
        if !(tau.is_finite() && tau > 0.5) {
            return Err(LbmError::UnitsOutOfRange {
                what: "tau",
                value: tau,
                hint: "ν Δt/h² must be > 0: check ν, h and Δt",
            });
        }
        let mach = self.mach(u_max_si);
        if mach.is_nan() || mach > mach_limit {
            return Err(LbmError::UnitsOutOfRange {
                what: "Mach",
                value: mach,
                hint: "the lattice velocity is too high: reduce Δt (raises τ) or refine h",
            });
        }
        Ok(tau)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn round_trips_and_paper_numbers() {
        // Sand scene: h = 0.2 mm, Δt = 0.1333 µs, τ = 0.50001 gives ν = 1e-6 (docs/model.md §5).
        let u = Units::from_tau(2e-4, 1e-6, 0.50001, 1000.0).unwrap();
        assert_abs_diff_eq!(u.dt_si(), 1.3333e-7, epsilon = 1e-10);
        assert_abs_diff_eq!(u.nu_si_from_tau(0.50001), 1e-6, epsilon = 1e-18);
        assert_abs_diff_eq!(u.tau_for(1e-6), 0.50001, epsilon = 1e-14);
        let v = 0.123;
        assert_abs_diff_eq!(u.velocity_si(u.velocity_lattice(v)), v, epsilon = 1e-15);
        assert_abs_diff_eq!(
            u.force_density_si(u.force_density_lattice(9810.0)),
            9810.0,
            epsilon = 1e-9
        );
        assert_abs_diff_eq!(u.grid_reynolds(0.2, 1e-6), 40.0, epsilon = 1e-12);
        assert!(u.check(1e-6, 0.2, 0.1).is_ok());
        assert!(matches!(
            u.check(1e-6, 1e3, 0.1),
            Err(LbmError::UnitsOutOfRange { what: "Mach", .. })
        ));
        assert!(Units::from_tau(2e-4, 1e-6, 0.5, 1000.0).is_err());
        assert!(Units::new(0.0, 1.0, 1.0).is_err());
    }
}
