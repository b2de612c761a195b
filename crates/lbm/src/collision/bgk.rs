//! BGK (single relaxation time) collision with Guo forcing:
//! f_q ← f_q − (f_q − f_q^eq)/τ + (1 − 1/(2τ)) w_q [3 (c_q − u) + 9 (c_q·u) c_q]·F.

use super::{
    BUILD_FMA, CollisionOperator, W3_32, W32, close_mass, close_mass_shifted, density_velocity,
    dot, fma,
};
use crate::forcing::guo;
use crate::stencil::{CX, CY, W};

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

impl Bgk {
    /// [`CollisionOperator::collide`] with a·b + c fused or not (`FUSED`, see
    /// [`super::relax`]).
    #[inline(always)]
    pub(crate) fn collide_as<const FORCED: bool, const FUSED: bool>(
        &self,
        f: &mut [f64; 9],
        fx: f64,
        fy: f64,
    ) {
        let (rho, ux, uy) = density_velocity(f, fx, fy);
        let t = 1.0 - 1.5 * (ux * ux + uy * uy);
        let om = self.omega;
        let pre = 1.0 - 0.5 * om;
        let uf = ux * fx + uy * fy;
        for q in 0..9 {
            let cu = dot(q, ux, uy);
            // f − ω (f − f^eq) = (1 − ω) f + ω w ρ (1 + 3cu + 4.5cu² − 1.5u²).
            let poly = fma::<FUSED>(cu, fma::<FUSED>(4.5, cu, 3.0), t);
            let mut v = fma::<FUSED>(1.0 - om, f[q], om * W[q] * rho * poly);
            if FORCED {
                let cf = dot(q, fx, fy);
                v += pre * (guo::even_part(W[q], cu, cf, uf) + guo::odd_part(W[q], cf));
            }
            f[q] = v;
        }
        close_mass(f, rho);
    }

    /// The same operator on the deviations g = f − w, in f32: with δρ = Σ g = ρ − 1 and
    /// j = ρu, f^eq − f = 3 w (c·j) + w (δρ − 1.5 j·u + 4.5 (c·j)(c·u)) − g, and the rest
    /// deviation from the mass closure. The odd part's weights ([`W3_32`]) carry exactly the
    /// momentum j.
    #[inline(always)]
    pub(crate) fn collide_shifted_f32<const FORCED: bool>(
        &self,
        g: &mut [f32; 9],
        fx: f64,
        fy: f64,
    ) {
        let om = self.omega as f32;
        let (fx, fy) = (fx as f32, fy as f32);
        let drho = g.iter().sum::<f32>();
        let rho = 1.0 + drho;
        let jx = g[1] - g[3] + g[5] - g[6] - g[7] + g[8] + 0.5 * fx;
        let jy = g[2] - g[4] + g[5] + g[6] - g[7] - g[8] + 0.5 * fy;
        let inv = 1.0 / rho;
        let (ux, uy) = (jx * inv, jy * inv);
        let e = drho - 1.5 * (jx * ux + jy * uy);
        let pre = 1.0 - 0.5 * om;
        let uf = ux * fx + uy * fy;
        for q in 1..9 {
            let (w, b) = if q < 5 {
                (W32[0], W3_32[0])
            } else {
                (W32[1], W3_32[1])
            };
            let (cx, cy) = (CX[q] as f32, CY[q] as f32);
            let (cu, cj) = (cx * ux + cy * uy, cx * jx + cy * jy);
            let mut v = g[q] + om * (b * cj + w * (4.5 * cj * cu + e) - g[q]);
            if FORCED {
                let cf = cx * fx + cy * fy;
                v += pre * (w * (9.0 * cu * cf - 3.0 * uf) + b * cf);
            }
            g[q] = v;
        }
        close_mass_shifted(g, drho);
    }
}

impl CollisionOperator for Bgk {
    #[inline(always)]
    fn collide<const FORCED: bool>(&self, f: &mut [f64; 9], fx: f64, fy: f64) {
        self.collide_as::<FORCED, BUILD_FMA>(f, fx, fy);
    }
}
