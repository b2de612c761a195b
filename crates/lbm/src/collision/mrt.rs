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
//!
//! The kernel writes M f, m^eq (e^eq = −2ρ + 3ρu², ε^eq = ρ − 3ρu², q^eq = −ρu,
//! p_xx^eq = ρ(u_x² − u_y²), p_xy^eq = ρ u_x u_y), the Guo moments
//! (0, 6 u·F, −6 u·F, F_x, −F_x, F_y, −F_y, 2(u_x F_x − u_y F_y), u_x F_y + u_y F_x) and M⁻¹ out by
//! hand; a unit test checks it against the matrix form above.

use super::{CollisionOperator, close_mass};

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
        // Moments m = M f, written out (rows of [`M`]).
        let axes = (f[1] + f[2]) + (f[3] + f[4]);
        let diags = (f[5] + f[6]) + (f[7] + f[8]);
        let rho = f[0] + axes + diags;
        let e = 2.0 * diags - axes - 4.0 * f[0];
        let eps = 4.0 * f[0] - 2.0 * axes + diags;
        let (d13, d24) = (f[1] - f[3], f[2] - f[4]);
        let (d57, d68) = (f[5] - f[7], f[6] - f[8]);
        let jx = d13 + (d57 - d68);
        let jy = d24 + (d57 + d68);
        let qx = (d57 - d68) - 2.0 * d13;
        let qy = (d57 + d68) - 2.0 * d24;
        let pxx = (f[1] + f[3]) - (f[2] + f[4]);
        let pxy = (f[5] + f[7]) - (f[6] + f[8]);
        // Velocity with the half-force shift, and the equilibrium moments of the same
        // second-order f^eq as BGK/TRT.
        let (hx, hy) = if FORCED {
            (0.5 * fx, 0.5 * fy)
        } else {
            (0.0, 0.0)
        };
        let inv = 1.0 / rho;
        let (ux, uy) = ((jx + hx) * inv, (jy + hy) * inv);
        let ru2 = rho * (ux * ux + uy * uy);
        let r = &self.rates;
        // Δm = −S (m − m^eq) + (I − S/2) M S_q; the j rate is 1, so Δj = F exactly.
        let mut de = -r[1] * (e - (3.0 * ru2 - 2.0 * rho));
        let mut deps = -r[2] * (eps - (rho - 3.0 * ru2));
        let mut dqx = -r[4] * (qx + rho * ux);
        let mut dqy = -r[6] * (qy + rho * uy);
        let mut dpxx = -r[7] * (pxx - rho * (ux * ux - uy * uy));
        let mut dpxy = -r[8] * (pxy - rho * ux * uy);
        let (mut djx, mut djy) = (0.0, 0.0);
        if FORCED {
            // Guo's source in moment space (Lallemand & Luo basis).
            let uf = ux * fx + uy * fy;
            de += (1.0 - 0.5 * r[1]) * 6.0 * uf;
            deps -= (1.0 - 0.5 * r[2]) * 6.0 * uf;
            dqx -= (1.0 - 0.5 * r[4]) * fx;
            dqy -= (1.0 - 0.5 * r[6]) * fy;
            dpxx += (1.0 - 0.5 * r[7]) * 2.0 * (ux * fx - uy * fy);
            dpxy += (1.0 - 0.5 * r[8]) * (ux * fy + uy * fx);
            djx = fx;
            djy = fy;
        }
        // f += M⁻¹ Δm, M⁻¹ = Mᵀ diag(1/|row|²).
        let b = de * (1.0 / 36.0);
        let c = deps * (1.0 / 36.0);
        let (d, h) = (djx * (1.0 / 6.0), djy * (1.0 / 6.0));
        let (g, k) = (dqx * (1.0 / 12.0), dqy * (1.0 / 12.0));
        let (l, p) = (0.25 * dpxx, 0.25 * dpxy);
        let axis = -b - 2.0 * c;
        let diag = 2.0 * b + c;
        let (xa, ya) = (d - 2.0 * g, h - 2.0 * k);
        let (xd, yd) = (d + g, h + k);
        f[0] += 4.0 * (c - b);
        f[1] += axis + xa + l;
        f[2] += axis + ya - l;
        f[3] += axis - xa + l;
        f[4] += axis - ya - l;
        f[5] += diag + xd + yd + p;
        f[6] += diag - xd + yd - p;
        f[7] += diag - xd - yd + p;
        f[8] += diag + xd - yd - p;
        close_mass(f, rho);
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Bgk, Trt};
    use super::*;
    use approx::assert_abs_diff_eq;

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

    /// The operator as its definition states it, through the full matrices.
    fn by_matrices(rates: [f64; 9], f: &mut [f64; 9], fx: f64, fy: f64) {
        use crate::stencil::{CX, CY, W};
        let rho: f64 = f.iter().sum();
        let jx: f64 = (0..9).map(|q| f[q] * f64::from(CX[q])).sum::<f64>() + 0.5 * fx;
        let jy: f64 = (0..9).map(|q| f[q] * f64::from(CY[q])).sum::<f64>() + 0.5 * fy;
        let (ux, uy) = (jx / rho, jy / rho);
        let feq = crate::stencil::equilibrium_d2q9(rho, ux, uy);
        let src = crate::forcing::guo::source_d2q9(ux, uy, fx, fy, 0.0, 0.0);
        let mut dm = [0.0; 9];
        for k in 0..9 {
            let md: f64 = (0..9).map(|q| M[k][q] * (f[q] - feq[q])).sum();
            let ms: f64 = (0..9).map(|q| M[k][q] * src[q]).sum();
            dm[k] = (-rates[k] * md + (1.0 - 0.5 * rates[k]) * ms) / ROW_NORM2[k];
        }
        let _ = W;
        for q in 0..9 {
            f[q] += (0..9).map(|k| M[k][q] * dm[k]).sum::<f64>();
        }
    }

    #[test]
    fn explicit_form_matches_the_matrices() {
        let f0 = [0.41, 0.12, 0.1, 0.105, 0.11, 0.03, 0.026, 0.028, 0.029];
        let op = Mrt::new(0.53, 4.0, 1.3, 0.7);
        let mut a = f0;
        let mut b = f0;
        op.collide::<true>(&mut a, 2e-3, -1e-3);
        by_matrices(op.rates, &mut b, 2e-3, -1e-3);
        assert_abs_diff_eq!(a[..], b[..], epsilon = 1e-15);
    }

    #[test]
    fn reduces_to_trt_and_bgk() {
        let f0 = [0.41, 0.12, 0.1, 0.105, 0.11, 0.03, 0.026, 0.028, 0.029];
        let (tp, tm) = (0.7, 1.9);
        let mut a = f0;
        let mut b = f0;
        Mrt::new(tp, tm, 1.0 / tp, 1.0 / tp).collide::<true>(&mut a, 1e-3, -2e-3);
        Trt::new(tp, tm).collide::<true>(&mut b, 1e-3, -2e-3);
        assert_abs_diff_eq!(a[..], b[..], epsilon = 1e-15);
        let mut c = f0;
        Mrt::new(tp, tp, 1.0 / tp, 1.0 / tp).collide::<true>(&mut a.clone(), 0.0, 0.0);
        let mut a2 = f0;
        Mrt::new(tp, tp, 1.0 / tp, 1.0 / tp).collide::<true>(&mut a2, 1e-3, 0.0);
        Bgk::new(tp).collide::<true>(&mut c, 1e-3, 0.0);
        assert_abs_diff_eq!(a2[..], c[..], epsilon = 1e-15);
    }
}
