//! The one place where lattice and SI units meet.
//!
//! The fluid (`lbm`) and the immersed boundary (`ibm`) work in lattice units: h = 1, Δt = 1,
//! ρ₀ = 1. The grains (`dem`) and bubbles (`bubble`) work in SI, per disk of thickness b.
//! [`SceneUnits`] holds the three scales h (m), Δt (s), ρ_f (kg/m³, the fluid's density is the
//! lattice's ρ₀ = 1) and the thickness b (m), and converts every quantity that crosses the seam.
//!
//! # Forces from the immersed boundary
//!
//! The IBM runs with `thickness_lattice = 1`: its forces are per lattice unit of depth. A
//! lattice force density f (per cell) has units ρ₀ h/Δt² (force per volume: kg m⁻² s⁻²). The
//! force on a body is the sum over cells of f times the cell's volume h² · depth, so
//!
//! F_SI = F_lattice · ρ₀ h/Δt² · h² · b = F_lattice · ρ₀ h³ b / Δt²,
//!
//! where F_lattice = Σ f (one cell area h² = 1, one lattice depth) is what the IBM reports, and
//! the factor b/h turns a per-lattice-depth quantity into one per disk of thickness b (the
//! lattice depth is h). Torques carry one more length: T_SI = T_lattice · ρ₀ h⁴ b / Δt². The
//! internal-fluid term ρ_f d/dt Σ α u h² is a force in the same units. Velocities:
//! u_SI = u_lattice h/Δt; momenta of the lattice fluid (Σ ρ u per cell, per lattice depth):
//! p_SI = p_lattice · ρ₀ h³ b / Δt, so an impulse F_lattice · 1 step converts like F_SI Δt. The
//! test `lattice_force_times_dt_is_the_si_impulse` checks these against each other.

use glam::DVec2;

/// c_s in lattice units, 1/√3: the lattice's own constant.
pub use ebullition_lbm::units::CS_LATTICE;

/// The lattice viscosity (h²/Δt) of relaxation time τ: ν = c_s² (τ − ½) = (τ − ½)/3.
#[inline]
pub fn nu_lattice_of_tau(tau: f64) -> f64 {
    (tau - 0.5) / 3.0
}

/// The relaxation time of a lattice viscosity (h²/Δt): τ = ½ + 3 ν.
#[inline]
pub fn tau_of_nu_lattice(nu_lattice: f64) -> f64 {
    0.5 + 3.0 * nu_lattice
}

/// The scales that convert between the lattice and SI (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneUnits {
    /// Lattice spacing h (m).
    pub h_si: f64,
    /// Fluid time step Δt (s).
    pub dt_si: f64,
    /// Fluid density ρ_f (kg/m³), the lattice's ρ₀ = 1.
    pub rho_si: f64,
    /// Out-of-plane thickness b of every disk (m).
    pub thickness_si: f64,
}

impl SceneUnits {
    /// Lattice length (cells) of `x_si` (m).
    #[inline]
    pub fn length_lattice(&self, x_si: f64) -> f64 {
        x_si / self.h_si
    }

    /// SI length (m) of `x_lattice` (cells).
    #[inline]
    pub fn length_si(&self, x_lattice: f64) -> f64 {
        x_lattice * self.h_si
    }

    /// A position (m) in lattice units (cells; the box's corner at the origin in both).
    #[inline]
    pub fn position_lattice(&self, x_si: DVec2) -> DVec2 {
        x_si / self.h_si
    }

    /// A velocity (m/s) in lattice units (h/Δt).
    #[inline]
    pub fn velocity_lattice(&self, u_si: DVec2) -> DVec2 {
        u_si * (self.dt_si / self.h_si)
    }

    /// A lattice speed (h/Δt) in m/s.
    #[inline]
    pub fn speed_si(&self, u_lattice: f64) -> f64 {
        u_lattice * self.h_si / self.dt_si
    }

    /// A speed (m/s) in lattice units (h/Δt).
    #[inline]
    pub fn speed_lattice(&self, u_si: f64) -> f64 {
        u_si * self.dt_si / self.h_si
    }

    /// A kinematic viscosity (m²/s) in lattice units (h²/Δt).
    #[inline]
    pub fn viscosity_lattice(&self, nu_si: f64) -> f64 {
        nu_si * self.dt_si / (self.h_si * self.h_si)
    }

    /// A lattice kinematic viscosity (h²/Δt) in m²/s.
    #[inline]
    pub fn viscosity_si(&self, nu_lattice: f64) -> f64 {
        nu_lattice * self.h_si * self.h_si / self.dt_si
    }

    /// A rate (1/s: angular velocity, growth rate over a radius) per lattice step.
    #[inline]
    pub fn rate_lattice(&self, rate_si: f64) -> f64 {
        rate_si * self.dt_si
    }

    /// A lattice density in kg/m³.
    #[inline]
    pub fn density_si(&self, rho_lattice: f64) -> f64 {
        rho_lattice * self.rho_si
    }

    /// The force unit ρ₀ h³ b/Δt² (N per lattice force per lattice depth, scaled to b).
    #[inline]
    pub fn force_unit(&self) -> f64 {
        self.rho_si * self.h_si.powi(3) * self.thickness_si / (self.dt_si * self.dt_si)
    }

    /// An IBM force (lattice units, per lattice depth) in N per disk of thickness b.
    #[inline]
    pub fn force_si(&self, f_lattice: DVec2) -> DVec2 {
        f_lattice * self.force_unit()
    }

    /// An IBM torque (lattice units, per lattice depth) in N·m per disk of thickness b.
    #[inline]
    pub fn torque_si(&self, t_lattice: f64) -> f64 {
        t_lattice * self.force_unit() * self.h_si
    }

    /// A momentum of the lattice fluid (Σ ρ u, per lattice depth) in kg·m/s per thickness b.
    #[inline]
    pub fn momentum_si(&self, p_lattice: DVec2) -> DVec2 {
        p_lattice * (self.rho_si * self.h_si.powi(3) * self.thickness_si / self.dt_si)
    }

    /// A mass of the lattice fluid (Σ ρ, per lattice depth) in kg per thickness b.
    #[inline]
    pub fn mass_si(&self, m_lattice: f64) -> f64 {
        m_lattice * self.rho_si * self.h_si * self.h_si * self.thickness_si
    }

    /// The implicit added mass K = −J Δt in SI of an immersed-boundary response J (the load
    /// (F_x, F_y, T) per unit of each rigid mode (U_x, U_y, ω), lattice units, `j[row][mode]`;
    /// see `ebullition_ibm::RigidResponse`): kg for force–translation, kg·m for the cross
    /// terms, kg·m² for torque–rotation.
    pub fn response_mass_si(&self, j: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
        let mut k = [[0.0; 3]; 3];
        for (row, (kr, jr)) in k.iter_mut().zip(j).enumerate() {
            for (mode, (km, jm)) in kr.iter_mut().zip(jr).enumerate() {
                let lengths = (row == 2) as i32 + (mode == 2) as i32;
                *km = self.mass_si(-jm) * self.h_si.powi(lengths);
            }
        }
        k
    }

    /// An acceleration (m/s²) in lattice units (h/Δt²).
    #[inline]
    pub fn acceleration_lattice(&self, a_si: f64) -> f64 {
        a_si * self.dt_si * self.dt_si / self.h_si
    }

    /// The centre (m) of lattice cell (i, j): ((i + ½) h, (j + ½) h).
    #[inline]
    pub fn cell_centre_si(&self, i: usize, j: usize) -> DVec2 {
        DVec2::new((i as f64 + 0.5) * self.h_si, (j as f64 + 0.5) * self.h_si)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tube() -> SceneUnits {
        SceneUnits {
            h_si: 2e-4,
            dt_si: 6.6667e-5,
            rho_si: 1000.0,
            thickness_si: 1.0,
        }
    }

    /// A uniform lattice force density g_lat on every cell of a 1 cm² patch, one lattice depth
    /// scaled to b, is the SI force ρ g V: check the force unit against that.
    #[test]
    fn force_unit_matches_a_body_force_density() {
        let u = tube();
        let a_si = 9.81;
        let g_lat = u.acceleration_lattice(a_si); // force density ρ₀ g in lattice units (ρ₀ = 1)
        let cells = (0.01 / u.h_si) * (0.01 / u.h_si);
        let f_si = u.force_si(DVec2::new(0.0, g_lat * cells)).y;
        let expected = 1000.0 * a_si * 0.01 * 0.01 * u.thickness_si;
        assert!(
            (f_si / expected - 1.0).abs() < 1e-12,
            "{f_si} vs {expected}"
        );
    }

    /// F Δt in SI equals the momentum a lattice force gives in one step (p = F · 1).
    #[test]
    fn lattice_force_times_dt_is_the_si_impulse() {
        let u = tube();
        let f = DVec2::new(3e-4, -2e-5);
        let impulse = u.force_si(f) * u.dt_si;
        let momentum = u.momentum_si(f);
        assert!((impulse - momentum).length() < 1e-12 * momentum.length());
    }

    /// τ = 0.5001 at h = 0.2 mm and Δt = 1.3333 µs is water's 1e-6 m²/s, both ways.
    #[test]
    fn viscosity_round_trips_through_tau() {
        let u = SceneUnits {
            dt_si: 1.3333e-6,
            ..tube()
        };
        let nu = u.viscosity_si(nu_lattice_of_tau(0.5001));
        assert!((nu / 1e-6 - 1.0).abs() < 1e-4, "{nu}");
        let tau = tau_of_nu_lattice(u.viscosity_lattice(nu));
        assert!((tau - 0.5001).abs() < 1e-14, "{tau}");
        assert!((u.speed_si(u.speed_lattice(0.3)) - 0.3).abs() < 1e-15);
        assert_eq!(CS_LATTICE, ebullition_lbm::units::CS_LATTICE);
    }
}
