//! Guo, Zheng & Shi (2002) forcing, *Phys. Rev. E* 65, 046308, split by parity.
//!
//! The source of direction q for a force density F at velocity u (lattice units) is
//!
//! S_q = (1 − ω⁺/2) · w_q [9 (c_q·u)(c_q·F) − 3 u·F]   (even part)
//!     + (1 − ω⁻/2) · w_q 3 (c_q·F)                   (odd part),
//!
//! with ω± = 1/τ±. For BGK both rates are 1/τ and this is the familiar
//! (1 − 1/(2τ)) w_q [3 (c_q − u) + 9 (c_q·u) c_q]·F. The velocity that enters f^eq and S is
//! ρu = Σ f c + F/2 (the half-force shift). Using ω⁺ for the odd part too would inject the
//! wrong momentum ((1 − ω⁺/2) F instead of the (1 − ω⁻/2) F that relaxation leaves out):
//! docs/model.md §1 measures 62 % error on Poiseuille at τ⁺ = 0.6 for that mistake.
//! For MRT the source is transformed as (I − S/2) M S_q (see [`crate::collision::mrt`]).

/// Even (symmetric) part of the Guo source, without its relaxation prefactor:
/// w_q [9 (c·u)(c·F) − 3 u·F].
#[inline(always)]
pub fn even_part(w: f64, cu: f64, cf: f64, uf: f64) -> f64 {
    w * (9.0 * cu * cf - 3.0 * uf)
}

/// Odd (antisymmetric) part of the Guo source, without its prefactor: w_q 3 (c·F).
#[inline(always)]
pub fn odd_part(w: f64, cf: f64) -> f64 {
    3.0 * w * cf
}

/// The full Guo source of all nine D2Q9 directions for rates `omega_plus`, `omega_minus`.
pub fn source_d2q9(
    ux: f64,
    uy: f64,
    fx: f64,
    fy: f64,
    omega_plus: f64,
    omega_minus: f64,
) -> [f64; 9] {
    use crate::stencil::{CX, CY, W};
    let uf = ux * fx + uy * fy;
    let mut s = [0.0; 9];
    for q in 0..9 {
        let cu = f64::from(CX[q]) * ux + f64::from(CY[q]) * uy;
        let cf = f64::from(CX[q]) * fx + f64::from(CY[q]) * fy;
        s[q] = (1.0 - 0.5 * omega_plus) * even_part(W[q], cu, cf, uf)
            + (1.0 - 0.5 * omega_minus) * odd_part(W[q], cf);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stencil::{CX, CY};
    use approx::assert_abs_diff_eq;

    #[test]
    fn moments_of_the_source() {
        // Σ S = 0, Σ S c = (1 − ω⁻/2) F: the odd part alone carries momentum.
        let (om_p, om_m) = (1.3, 0.7);
        let s = source_d2q9(0.02, -0.01, 1e-3, 2e-3, om_p, om_m);
        let m0: f64 = s.iter().sum();
        let mx: f64 = (0..9).map(|q| s[q] * f64::from(CX[q])).sum();
        let my: f64 = (0..9).map(|q| s[q] * f64::from(CY[q])).sum();
        assert_abs_diff_eq!(m0, 0.0, epsilon = 1e-18);
        assert_abs_diff_eq!(mx, (1.0 - 0.5 * om_m) * 1e-3, epsilon = 1e-17);
        assert_abs_diff_eq!(my, (1.0 - 0.5 * om_m) * 2e-3, epsilon = 1e-17);
    }
}
