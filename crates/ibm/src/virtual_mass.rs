//! The virtual-mass scheme of Schwarz, Kempe & Fröhlich (2015), "A temporal discretization
//! scheme to compute the motion of light particles in viscous flows by an immersed boundary
//! method", J. Comput. Phys. 281, 591–613, doi:10.1016/j.jcp.2014.10.039.
//!
//! Explicit coupling of a body to the fluid is unstable when the body is lighter than about
//! 1.2 (without the internal-fluid term) or 0.3 (with it) times the fluid. The scheme adds a
//! virtual mass m_V = C_V ρ_f V to both sides of the body equation, implicitly on the left and
//! explicitly, with an extrapolated acceleration, on the right:
//!
//! (m + m_V)(U^{n+1} − U^n)/Δt = RHS + m_V (dU/dt)_extrapolated,
//!
//! and the same for rotation with I_V = C_V ρ_f V R²/2 (the moment of a disk of fluid). At a
//! steady acceleration both sides agree and the scheme is consistent; the virtual mass keeps
//! the effective inertia positive. The integrators of `dem` and `bubble` take m_V as a per-body
//! added mass and m_V a_extrapolated as an extra force; [`VirtualMass`] computes both.

use glam::DVec2;
use serde::{Deserialize, Serialize};

/// How the acceleration is extrapolated to the new time level.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Extrapolation {
    /// a_ex = a^n, the acceleration of the last step.
    Constant,
    /// a_ex = 2 a^n − a^{n−1}. The default.
    #[default]
    Linear,
}

/// Virtual-mass settings: the coefficient C_V and the extrapolation order.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VirtualMass {
    /// C_V, dimensionless, ≥ 0; 0 turns the scheme off. Default: `1.0` (0.5–1 is the useful range).
    pub coefficient: f64,
    /// How the explicit side extrapolates the acceleration. Default: `Linear`.
    pub extrapolation: Extrapolation,
}

impl Default for VirtualMass {
    fn default() -> Self {
        VirtualMass {
            coefficient: 1.0,
            extrapolation: Extrapolation::Linear,
        }
    }
}

impl VirtualMass {
    /// The scheme switched off (C_V = 0).
    pub fn off() -> Self {
        VirtualMass {
            coefficient: 0.0,
            ..Self::default()
        }
    }

    /// The added mass m_V = C_V ρ_f V.
    pub fn added_mass(&self, rho_fluid: f64, volume: f64) -> f64 {
        self.coefficient * rho_fluid * volume
    }

    /// The added moment of inertia I_V = C_V ρ_f V R² / 2.
    pub fn added_inertia(&self, rho_fluid: f64, volume: f64, radius: f64) -> f64 {
        0.5 * self.coefficient * rho_fluid * volume * radius * radius
    }

    /// The explicit force m_V a_ex and torque I_V α_ex from a body's acceleration history.
    pub fn explicit_load(
        &self,
        history: &AccelerationHistory,
        rho_fluid: f64,
        volume: f64,
        radius: f64,
    ) -> (DVec2, f64) {
        let (a, alpha) = history.extrapolated(self.extrapolation);
        (
            self.added_mass(rho_fluid, volume) * a,
            self.added_inertia(rho_fluid, volume, radius) * alpha,
        )
    }
}

/// The last two accelerations of a body (linear and angular), for extrapolation. Serialised
/// as it is (both entries and the record count), so a checkpoint restores it exactly.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct AccelerationHistory {
    linear: [DVec2; 2],
    angular: [f64; 2],
    count: u8,
}

impl AccelerationHistory {
    /// No history: the extrapolated acceleration is zero.
    pub fn new() -> Self {
        Self::default()
    }

    /// Records the accelerations of the step just taken, (U^{n+1} − U^n)/Δt and the angular one.
    pub fn record(&mut self, linear: DVec2, angular: f64) {
        self.linear = [linear, self.linear[0]];
        self.angular = [angular, self.angular[0]];
        self.count = (self.count + 1).min(2);
    }

    /// The extrapolated acceleration (linear, angular). Linear extrapolation falls back to
    /// constant while only one step is known.
    pub fn extrapolated(&self, order: Extrapolation) -> (DVec2, f64) {
        match (order, self.count) {
            (_, 0) => (DVec2::ZERO, 0.0),
            (Extrapolation::Linear, 2) => (
                2.0 * self.linear[0] - self.linear[1],
                2.0 * self.angular[0] - self.angular[1],
            ),
            _ => (self.linear[0], self.angular[0]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn steady_acceleration_is_reproduced() {
        let mut h = AccelerationHistory::new();
        let a = DVec2::new(0.0, -2e-5);
        h.record(a, 1e-6);
        h.record(a, 1e-6);
        let vm = VirtualMass::default();
        let (f, t) = vm.explicit_load(&h, 1.0, 100.0, 5.0);
        assert_eq!(f, 100.0 * a);
        assert_abs_diff_eq!(t, 0.5 * 100.0 * 25.0 * 1e-6, epsilon = 1e-15);
    }
}
