//! TRT (two relaxation times), Ginzburg, Verhaeghe & d'Humières (2008), with Guo forcing split by
//! parity. For each pair (q, q̄ = opposite):
//!
//! f⁺ = (f_q + f_q̄)/2, f⁻ = (f_q − f_q̄)/2, f^{eq+} = w ρ (1 + 4.5 (c·u)² − 1.5 u²), f^{eq−} = 3 w ρ c·u,
//! f_q ← f_q − ω⁺ (f⁺ − f^{eq+}) − ω⁻ (f⁻ − f^{eq−}) + (1 − ω⁺/2) S⁺ + (1 − ω⁻/2) S⁻,
//!
//! with S± the even/odd Guo parts ([`crate::forcing::guo`]). τ⁺ sets the viscosity; τ⁻ comes from
//! the magic parameter Λ = (τ⁺ − ½)(τ⁻ − ½), capped (see [`super::Collision::Trt`]).

use super::{CollisionOperator, close_mass, density_velocity, dot};
use crate::forcing::guo;
use crate::stencil::W;

/// The TRT operator with rates ω⁺ = 1/τ⁺ and ω⁻ = 1/τ⁻.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trt {
    /// ω⁺ = 1/τ⁺ (even moments: viscosity).
    pub omega_plus: f64,
    /// ω⁻ = 1/τ⁻ (odd moments).
    pub omega_minus: f64,
}

impl Trt {
    /// TRT for relaxation times τ⁺, τ⁻ (unchecked: use [`super::Collision::relaxation`]).
    pub fn new(tau_plus: f64, tau_minus: f64) -> Self {
        Self {
            omega_plus: 1.0 / tau_plus,
            omega_minus: 1.0 / tau_minus,
        }
    }
}

/// The four (q, opposite) pairs of D2Q9.
const PAIRS: [(usize, usize); 4] = [(1, 3), (2, 4), (5, 7), (6, 8)];

impl CollisionOperator for Trt {
    #[inline(always)]
    fn collide<const FORCED: bool>(&self, f: &mut [f64; 9], fx: f64, fy: f64) {
        let (rho, ux, uy) = density_velocity(f, fx, fy);
        let usq = 1.5 * (ux * ux + uy * uy);
        let (op, om) = (self.omega_plus, self.omega_minus);
        let (pre_p, pre_m) = (1.0 - 0.5 * op, 1.0 - 0.5 * om);
        let uf = ux * fx + uy * fy;
        // Rest population: purely even.
        let feq0 = W[0] * rho * (1.0 - usq);
        let mut v0 = f[0] - op * (f[0] - feq0);
        if FORCED {
            v0 += pre_p * guo::even_part(W[0], 0.0, 0.0, uf);
        }
        f[0] = v0;
        for (q, o) in PAIRS {
            let w = W[q];
            let cu = dot(q, ux, uy);
            let feq_p = w * rho * (1.0 + 4.5 * cu * cu - usq);
            let feq_m = w * rho * 3.0 * cu;
            let fp = 0.5 * (f[q] + f[o]);
            let fm = 0.5 * (f[q] - f[o]);
            let mut dp = -op * (fp - feq_p);
            let mut dm = -om * (fm - feq_m);
            if FORCED {
                let cf = dot(q, fx, fy);
                dp += pre_p * guo::even_part(w, cu, cf, uf);
                dm += pre_m * guo::odd_part(w, cf);
            }
            f[q] += dp + dm;
            f[o] += dp - dm;
        }
        close_mass(f, rho);
    }
}
