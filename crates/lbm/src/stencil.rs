//! Velocity sets. [`Stencil`] names what a lattice needs of one (velocities, weights,
//! opposites); [`D2Q9`] is the one this crate steps. A D3Q19 would be one more `impl`.

/// A discrete velocity set of the lattice Boltzmann method.
///
/// Velocities are stored as 3-vectors (z = 0 for 2D stencils), so one trait serves D2Q9 and a
/// future D3Q19.
pub trait Stencil {
    /// Spatial dimension.
    const D: usize;
    /// Number of discrete velocities.
    const Q: usize;
    /// The velocities c_q in lattice units (h/Δt).
    const C: &'static [[i32; 3]];
    /// The weights w_q (they sum to 1).
    const W: &'static [f64];
    /// `OPPOSITE[q]` is the direction with c = −c_q.
    const OPPOSITE: &'static [usize];
    /// Squared lattice speed of sound c_s² (lattice units).
    const CS2: f64 = 1.0 / 3.0;
}

/// The D2Q9 stencil. Direction order: 0 rest, 1 E, 2 N, 3 W, 4 S, 5 NE, 6 NW, 7 SW, 8 SE.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct D2Q9;

/// D2Q9 velocities, x components.
pub const CX: [i32; 9] = [0, 1, 0, -1, 0, 1, -1, -1, 1];
/// D2Q9 velocities, y components.
pub const CY: [i32; 9] = [0, 0, 1, 0, -1, 1, 1, -1, -1];
/// D2Q9 weights.
pub const W: [f64; 9] = [
    4.0 / 9.0,
    1.0 / 9.0,
    1.0 / 9.0,
    1.0 / 9.0,
    1.0 / 9.0,
    1.0 / 36.0,
    1.0 / 36.0,
    1.0 / 36.0,
    1.0 / 36.0,
];
/// D2Q9 opposite directions.
pub const OPPOSITE: [usize; 9] = [0, 3, 4, 1, 2, 7, 8, 5, 6];

impl Stencil for D2Q9 {
    const D: usize = 2;
    const Q: usize = 9;
    const C: &'static [[i32; 3]] = &[
        [0, 0, 0],
        [1, 0, 0],
        [0, 1, 0],
        [-1, 0, 0],
        [0, -1, 0],
        [1, 1, 0],
        [-1, 1, 0],
        [-1, -1, 0],
        [1, -1, 0],
    ];
    const W: &'static [f64] = &W;
    const OPPOSITE: &'static [usize] = &OPPOSITE;
}

/// Second-order equilibrium of any stencil: f_q^eq = w_q ρ (1 + c·u/c_s² + (c·u)²/(2c_s⁴) − u²/(2c_s²)),
/// written into `out` (length `S::Q`).
pub fn equilibrium<S: Stencil>(rho: f64, u: [f64; 3], out: &mut [f64]) {
    let usq = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    for ((o, c), w) in out.iter_mut().zip(S::C).zip(S::W) {
        let cu = f64::from(c[0]) * u[0] + f64::from(c[1]) * u[1] + f64::from(c[2]) * u[2];
        *o = w
            * rho
            * (1.0 + cu / S::CS2 + cu * cu / (2.0 * S::CS2 * S::CS2) - usq / (2.0 * S::CS2));
    }
}

/// Zeroth and first moments of any stencil's populations: (Σ f, Σ f c).
pub fn moments<S: Stencil>(f: &[f64]) -> (f64, [f64; 3]) {
    let mut rho = 0.0;
    let mut j = [0.0; 3];
    for (fq, c) in f.iter().zip(S::C) {
        rho += fq;
        for d in 0..3 {
            j[d] += fq * f64::from(c[d]);
        }
    }
    (rho, j)
}

/// D2Q9 equilibrium as a fixed array (the form the kernels use).
#[inline(always)]
pub fn equilibrium_d2q9(rho: f64, ux: f64, uy: f64) -> [f64; 9] {
    let usq = 1.5 * (ux * ux + uy * uy);
    let mut f = [0.0; 9];
    for q in 0..9 {
        let cu = f64::from(CX[q]) * ux + f64::from(CY[q]) * uy;
        f[q] = W[q] * rho * (1.0 + 3.0 * cu + 4.5 * cu * cu - usq);
    }
    f
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn weights_sum_to_one_and_opposites_reverse() {
        let s: f64 = D2Q9::W.iter().sum();
        assert_abs_diff_eq!(s, 1.0, epsilon = 1e-15);
        for q in 0..9 {
            let o = D2Q9::OPPOSITE[q];
            assert_eq!(D2Q9::C[o][0], -D2Q9::C[q][0]);
            assert_eq!(D2Q9::C[o][1], -D2Q9::C[q][1]);
            assert_eq!(CX[q], D2Q9::C[q][0]);
            assert_eq!(CY[q], D2Q9::C[q][1]);
        }
    }

    #[test]
    fn generic_and_fixed_equilibria_agree() {
        let mut g = [0.0; 9];
        equilibrium::<D2Q9>(1.1, [0.03, -0.02, 0.0], &mut g);
        let f = equilibrium_d2q9(1.1, 0.03, -0.02);
        assert_abs_diff_eq!(g[..], f[..], epsilon = 1e-15);
    }
}
