//! TRT (two relaxation times), Ginzburg, Verhaeghe & d'Humières (2008), with Guo forcing split by
//! parity. For each pair (q, q̄ = opposite):
//!
//! f⁺ = (f_q + f_q̄)/2, f⁻ = (f_q − f_q̄)/2, f^{eq+} = w ρ (1 + 4.5 (c·u)² − 1.5 u²), f^{eq−} = 3 w ρ c·u,
//! f_q ← f_q − ω⁺ (f⁺ − f^{eq+}) − ω⁻ (f⁻ − f^{eq−}) + (1 − ω⁺/2) S⁺ + (1 − ω⁻/2) S⁻,
//!
//! with S± the even/odd Guo parts ([`crate::forcing::guo`]). τ⁺ sets the viscosity; τ⁻ comes from
//! the magic parameter Λ = (τ⁺ − ½)(τ⁻ − ½), capped (see [`super::Collision::Trt`]).
//!
//! The code below is that formula rearranged for the hot loop: the pair sums and differences
//! give both the moments and f±, and the rates are folded into the weights.

use super::{BUILD_FMA, CollisionOperator, W3_32, W32, close_mass, close_mass_shifted, fma};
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

impl Trt {
    /// [`CollisionOperator::collide`] with a·b + c fused or not (`FUSED`, see
    /// [`super::relax`]).
    #[inline(always)]
    pub(crate) fn collide_as<const FORCED: bool, const FUSED: bool>(
        &self,
        f: &mut [f64; 9],
        fx: f64,
        fy: f64,
    ) {
        let (op, om) = (self.omega_plus, self.omega_minus);
        // Pair sums and differences: E/W, N/S, NE/SW, NW/SE.
        let (s1, d1) = (f[1] + f[3], f[1] - f[3]);
        let (s2, d2) = (f[2] + f[4], f[2] - f[4]);
        let (s5, d5) = (f[5] + f[7], f[5] - f[7]);
        let (s6, d6) = (f[6] + f[8], f[6] - f[8]);
        let rho = f[0] + ((s1 + s2) + (s5 + s6));
        let mut jx = d1 + (d5 - d6);
        let mut jy = d2 + (d5 + d6);
        if FORCED {
            jx += 0.5 * fx;
            jy += 0.5 * fy;
        }
        let inv = 1.0 / rho;
        let (ux, uy) = (jx * inv, jy * inv);
        let t = 1.0 - 1.5 * (ux * ux + uy * uy);
        // Rate-weighted equilibrium scales: ω⁺ w ρ (even), ω⁻ 3 w ρ (odd), and ½ ω± for f±.
        let (ep1, ep5) = (op * W[1] * rho, op * W[5] * rho);
        let (em1, em5) = (om * 3.0 * W[1] * rho, om * 3.0 * W[5] * rho);
        let (hp, hm) = (0.5 * op, 0.5 * om);
        let c = [ux, uy, ux + uy, uy - ux];
        let (wp, wm) = ([ep1, ep1, ep5, ep5], [em1, em1, em5, em5]);
        let s = [s1, s2, s5, s6];
        let d = [d1, d2, d5, d6];
        let pairs = [(1usize, 3usize), (2, 4), (5, 7), (6, 8)];
        let mut f0 = fma::<FUSED>(1.0 - op, f[0], op * W[0] * rho * t);
        if FORCED {
            let uf = ux * fx + uy * fy;
            let pre_p = 1.0 - hp;
            let pre_m = 1.0 - hm;
            let cf = [fx, fy, fx + fy, fy - fx];
            f0 -= pre_p * 3.0 * W[0] * uf;
            for k in 0..4 {
                let w = if k < 2 { W[1] } else { W[5] };
                let cu = c[k];
                let mut dp = fma::<FUSED>(wp[k], fma::<FUSED>(4.5 * cu, cu, t), -hp * s[k]);
                let mut dm = fma::<FUSED>(wm[k], cu, -hm * d[k]);
                dp += pre_p * w * (9.0 * cu * cf[k] - 3.0 * uf);
                dm += pre_m * 3.0 * w * cf[k];
                let (q, o) = pairs[k];
                f[q] += dp + dm;
                f[o] += dp - dm;
            }
        } else {
            for k in 0..4 {
                let cu = c[k];
                let dp = fma::<FUSED>(wp[k], fma::<FUSED>(4.5 * cu, cu, t), -hp * s[k]);
                let dm = fma::<FUSED>(wm[k], cu, -hm * d[k]);
                let (q, o) = pairs[k];
                f[q] += dp + dm;
                f[o] += dp - dm;
            }
        }
        f[0] = f0;
        close_mass(f, rho);
    }

    /// The same operator on the deviations g = f − w, in f32. With δρ = Σ g = ρ − 1, the pair
    /// sums σ = g_q + g_q̄ (= f_q + f_q̄ − 2w) and j = ρu,
    ///
    /// ω⁺ (f^{eq+} − f⁺) = ω⁺ w (δρ − 1.5 j·u + 4.5 (c·j)(c·u)) − ω⁺ σ / 2,
    /// ω⁻ (f^{eq−} − f⁻) = ω⁻ (3 w (c·j) − d / 2),
    ///
    /// and the rest deviation from the mass closure: no term is of the size of w itself, and
    /// the odd part's weights ([`W3_32`]) carry exactly the momentum j.
    #[inline(always)]
    pub(crate) fn collide_shifted_f32<const FORCED: bool>(
        &self,
        g: &mut [f32; 9],
        fx: f64,
        fy: f64,
    ) {
        let (op, om) = (self.omega_plus as f32, self.omega_minus as f32);
        let (fx, fy) = (fx as f32, fy as f32);
        let (s1, d1) = (g[1] + g[3], g[1] - g[3]);
        let (s2, d2) = (g[2] + g[4], g[2] - g[4]);
        let (s5, d5) = (g[5] + g[7], g[5] - g[7]);
        let (s6, d6) = (g[6] + g[8], g[6] - g[8]);
        let drho = g[0] + ((s1 + s2) + (s5 + s6));
        let rho = 1.0 + drho;
        let mut jx = d1 + (d5 - d6);
        let mut jy = d2 + (d5 + d6);
        if FORCED {
            jx += 0.5 * fx;
            jy += 0.5 * fy;
        }
        let inv = 1.0 / rho;
        let (ux, uy) = (jx * inv, jy * inv);
        // δρ − 1.5 j·u: the even equilibrium's deviation per unit weight, but for 4.5 (c·j)(c·u).
        let e = drho - 1.5 * (jx * ux + jy * uy);
        let [w1, w5] = W32;
        let [b1, b5] = W3_32;
        let wp = [op * w1, op * w1, op * w5, op * w5];
        let b = [b1, b1, b5, b5];
        let hp = 0.5 * op;
        let cu = [ux, uy, ux + uy, uy - ux];
        let cj = [jx, jy, jx + jy, jy - jx];
        let s = [s1, s2, s5, s6];
        let d = [d1, d2, d5, d6];
        let pairs = [(1usize, 3usize), (2, 4), (5, 7), (6, 8)];
        let (uf, pre_p, pre_m, cf) = if FORCED {
            (
                ux * fx + uy * fy,
                1.0 - hp,
                1.0 - 0.5 * om,
                [fx, fy, fx + fy, fy - fx],
            )
        } else {
            (0.0, 0.0, 0.0, [0.0; 4])
        };
        for k in 0..4 {
            let mut dp = wp[k] * (4.5 * cj[k] * cu[k] + e) - hp * s[k];
            let mut dm = om * (b[k] * cj[k] - 0.5 * d[k]);
            if FORCED {
                let w = if k < 2 { w1 } else { w5 };
                dp += pre_p * w * (9.0 * cu[k] * cf[k] - 3.0 * uf);
                dm += pre_m * b[k] * cf[k];
            }
            let (q, o) = pairs[k];
            g[q] += dp + dm;
            g[o] += dp - dm;
        }
        close_mass_shifted(g, drho);
    }
}

impl CollisionOperator for Trt {
    #[inline(always)]
    fn collide<const FORCED: bool>(&self, f: &mut [f64; 9], fx: f64, fy: f64) {
        self.collide_as::<FORCED, BUILD_FMA>(f, fx, fy);
    }
}
