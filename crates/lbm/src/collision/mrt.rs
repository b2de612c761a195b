//! MRT collision in the Lallemand & Luo (2000) moment basis, *Phys. Rev. E* 61, 6546, with Guo
//! forcing transformed to moment space as (I − S/2) M S_q.
//!
//! Moments m = M f, in the order (ρ, e, ε, j_x, q_x, j_y, q_y, p_xx, p_xy). The rows of M are
//! orthogonal, so M⁻¹ = Mᵀ diag(1/|row|²). The operator is
//!
//! f ← f − M⁻¹ S (M f − m^eq) + M⁻¹ (I − S/2) M S_q,
//!
//! with m^eq = M f^eq(ρ, u) (the same second-order equilibrium as BGK and TRT) and
//! S = diag(0, s_e, s_ε, 1, s_q, 1, s_q, s_ν, s_ν). With s_e = s_ε = s_ν = 1/τ⁺ and s_q = 1/τ⁻
//! it is TRT exactly; with all rates 1/τ it is BGK. The rate on j is immaterial: with
//! u = (Σ f c + F/2)/ρ the momentum gains exactly F for any value.

use super::{CollisionOperator, close_mass, density_velocity, dot};
use crate::stencil::W;

/// The Lallemand & Luo moment matrix M (rows: ρ, e, ε, j_x, q_x, j_y, q_y, p_xx, p_xy).
pub const M: [[f64; 9]; 9] = [
    [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0],
    [-4.0, -1.0, -1.0, -1.0, -1.0, 2.0, 2.0, 2.0, 2.0],
    [4.0, -2.0, -2.0, -2.0, -2.0, 1.0, 1.0, 1.0, 1.0],
    [0.0, 1.0, 0.0, -1.0, 0.0, 1.0, -1.0, -1.0, 1.0],
    [0.0, -2.0, 0.0, 2.0, 0.0, 1.0, -1.0, -1.0, 1.0],
    [0.0, 0.0, 1.0, 0.0, -1.0, 1.0, 1.0, -1.0, -1.0],
    [0.0, 0.0, -2.0, 0.0, 2.0, 1.0, 1.0, -1.0, -1.0],
    [0.0, 1.0, -1.0, 1.0, -1.0, 0.0, 0.0, 0.0, 0.0],
    [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, -1.0, 1.0, -1.0],
];

/// Squared norms of the rows of [`M`].
pub const ROW_NORM2: [f64; 9] = [9.0, 36.0, 36.0, 6.0, 12.0, 6.0, 12.0, 4.0, 4.0];

/// The MRT operator: the diagonal of S.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mrt {
    /// Relaxation rates per moment (ρ, e, ε, j_x, q_x, j_y, q_y, p_xx, p_xy).
    pub rates: [f64; 9],
}

impl Mrt {
    /// MRT with shear rate 1/τ⁺, q rate 1/τ⁻ and the given bulk (e) and ε rates (unchecked: use
    /// [`super::Collision::relaxation`]).
    pub fn new(tau_plus: f64, tau_minus: f64, s_bulk: f64, s_epsilon: f64) -> Self {
        let (sn, sq) = (1.0 / tau_plus, 1.0 / tau_minus);
        Self {
            rates: [0.0, s_bulk, s_epsilon, 1.0, sq, 1.0, sq, sn, sn],
        }
    }
}

impl CollisionOperator for Mrt {
    #[inline(always)]
    fn collide<const FORCED: bool>(&self, f: &mut [f64; 9], fx: f64, fy: f64) {
        let (rho, ux, uy) = density_velocity(f, fx, fy);
        let usq = 1.5 * (ux * ux + uy * uy);
        let uf = ux * fx + uy * fy;
        let mut d = [0.0; 9];
        let mut s = [0.0; 9];
        for q in 0..9 {
            let cu = dot(q, ux, uy);
            d[q] = f[q] - W[q] * rho * (1.0 + 3.0 * cu + 4.5 * cu * cu - usq);
            if FORCED {
                let cf = dot(q, fx, fy);
                s[q] = W[q] * (9.0 * cu * cf - 3.0 * uf + 3.0 * cf);
            }
        }
        // Moment-space update, divided by the row norms (M⁻¹ = Mᵀ diag(1/|row|²)).
        let mut c = [0.0; 9];
        for k in 1..9 {
            let mut md = 0.0;
            let mut ms = 0.0;
            for q in 0..9 {
                md += M[k][q] * d[q];
                if FORCED {
                    ms += M[k][q] * s[q];
                }
            }
            let sk = self.rates[k];
            let mut v = -sk * md;
            if FORCED {
                v += (1.0 - 0.5 * sk) * ms;
            }
            c[k] = v / ROW_NORM2[k];
        }
        for q in 0..9 {
            let mut v = 0.0;
            for k in 1..9 {
                v += M[k][q] * c[k];
            }
            f[q] += v;
        }
        close_mass(f, rho);
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Bgk, Trt};
    use super::*;

    #[test]
    fn rows_are_orthogonal_with_the_stated_norms() {
        for a in 0..9 {
            for b in 0..9 {
                let p: f64 = (0..9).map(|q| M[a][q] * M[b][q]).sum();
                let expect = if a == b { ROW_NORM2[a] } else { 0.0 };
                assert_eq!(p, expect);
            }
        }
    }

    #[test]
    fn reduces_to_trt_and_bgk() {
        let f0 = [0.41, 0.12, 0.1, 0.105, 0.11, 0.03, 0.026, 0.028, 0.029];
        let (tp, tm) = (0.7, 1.9);
        let mut a = f0;
        let mut b = f0;
        Mrt::new(tp, tm, 1.0 / tp, 1.0 / tp).collide::<true>(&mut a, 1e-3, -2e-3);
        Trt::new(tp, tm).collide::<true>(&mut b, 1e-3, -2e-3);
        for q in 0..9 {
            assert!((a[q] - b[q]).abs() < 1e-15, "q {q}: {} vs {}", a[q], b[q]);
        }
        let mut c = f0;
        Mrt::new(tp, tp, 1.0 / tp, 1.0 / tp).collide::<true>(&mut a.clone(), 0.0, 0.0);
        let mut a2 = f0;
        Mrt::new(tp, tp, 1.0 / tp, 1.0 / tp).collide::<true>(&mut a2, 1e-3, 0.0);
        Bgk::new(tp).collide::<true>(&mut c, 1e-3, 0.0);
        for q in 0..9 {
            assert!((a2[q] - c[q]).abs() < 1e-15);
        }
    }
}
