//! BGK (single relaxation time) collision with Guo forcing:
//! f_q ← f_q − (f_q − f_q^eq)/τ + (1 − 1/(2τ)) w_q [3 (c_q − u) + 9 (c_q·u) c_q]·F.

use super::{CollisionOperator, close_mass, density_velocity, dot, fma};
use crate::forcing::guo;
use crate::stencil::W;

/// The BGK operator with rate ω = 1/τ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bgk {
    /// ω = 1/τ.
    pub omega: f64,
}

impl Bgk {
    /// BGK for relaxation time `tau` (unchecked: use [`super::Collision::relaxation`]).
    pub fn new(tau: f64) -> Self {
        Self { omega: 1.0 / tau }
    }
}

impl CollisionOperator for Bgk {
    #[inline(always)]
    fn collide<const FORCED: bool>(&self, f: &mut [f64; 9], fx: f64, fy: f64) {
        let (rho, ux, uy) = density_velocity(f, fx, fy);
        let t = 1.0 - 1.5 * (ux * ux + uy * uy);
        let om = self.omega;
        let pre = 1.0 - 0.5 * om;
        let uf = ux * fx + uy * fy;
        for q in 0..9 {
            let cu = dot(q, ux, uy);
            // f − ω (f − f^eq) = (1 − ω) f + ω w ρ (1 + 3cu + 4.5cu² − 1.5u²).
            let poly = fma(cu, fma(4.5, cu, 3.0), t);
            let mut v = fma(1.0 - om, f[q], om * W[q] * rho * poly);
            if FORCED {
                let cf = dot(q, fx, fy);
                v += pre * (guo::even_part(W[q], cu, cf, uf) + guo::odd_part(W[q], cf));
            }
            f[q] = v;
        }
        close_mass(f, rho);
    }
}
