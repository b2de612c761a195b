//! The f32 collision on deviations against the f64 one.

use super::relax::Relax;
use super::{Bgk, CollisionOperator, Mrt, Trt};
use crate::stencil::W;

/// A cell near equilibrium at velocity (ux, uy), ρ = 1 + drho, with a non-equilibrium part of
/// relative size `neq`: its f64 populations and their f32 deviations (the f64 populations are
/// the deviations' exact widening, so both collisions start from one state).
fn cell(drho: f64, ux: f64, uy: f64, neq: f64) -> ([f64; 9], [f32; 9]) {
    let rho = 1.0 + drho;
    let g: [f32; 9] = std::array::from_fn(|q| {
        let (cx, cy) = (
            f64::from(crate::stencil::CX[q]),
            f64::from(crate::stencil::CY[q]),
        );
        let cu = cx * ux + cy * uy;
        let feq = W[q] * rho * (1.0 + 3.0 * cu + 4.5 * cu * cu - 1.5 * (ux * ux + uy * uy));
        let wiggle = neq * W[q] * ((q as f64 * 1.7).sin());
        (feq + wiggle - W[q]) as f32
    });
    (std::array::from_fn(|q| f64::from(g[q]) + W[q]), g)
}

/// The largest |g| of a cell.
fn largest(g: &[f32; 9]) -> f64 {
    g.iter().map(|v| f64::from(v.abs())).fold(0.0, f64::max)
}

/// Runs both collisions on a set of cells and returns the worst difference of the
/// post-collision deviations in units of 2⁻²⁴ D (D the cell's largest |g| before and after).
fn worst_in_roundings<O: CollisionOperator + Relax>(op: O) -> f64 {
    let mut worst: f64 = 0.0;
    for &(drho, ux, uy, neq) in &[
        (0.0, 0.0, 0.0, 1e-6),
        (1e-4, 0.01, -0.02, 1e-5),
        (-3e-3, 0.05, 0.03, 1e-4),
        (2e-2, -0.1, 0.08, 1e-3),
        (1e-6, 1e-4, 2e-4, 1e-8),
    ] {
        for (fx, fy) in [(0.0, 0.0), (1e-5, -2e-5)] {
            let (mut f, g0) = cell(drho, ux, uy, neq);
            let mut g = g0;
            op.collide::<true>(&mut f, fx, fy);
            op.relax_shifted_f32::<true>(&mut g, fx, fy);
            let scale = largest(&g0).max(largest(&g)) * 2f64.powi(-24);
            for q in 0..9 {
                let d = (f[q] - W[q] - f64::from(g[q])).abs();
                worst = worst.max(d / scale);
            }
        }
    }
    worst
}

/// The f32 collisions stay within a few roundings of the cell's largest deviation of the f64
/// collision: each post-collision deviation is about eight f32 operations on terms no larger
/// than 2D (the budget of `inplace`'s f32 storage test, 16 roundings of D). Relaxation rates
/// from τ − ½ = 1e-5 (ω near 2, where the post-collision deviation is the pre-collision one
/// mirrored) to τ = 1.
#[test]
fn shifted_f32_collisions_stay_within_their_roundings() {
    for tau in [0.5 + 1e-5, 0.503, 0.6, 1.0] {
        let bgk = worst_in_roundings(Bgk::new(tau));
        let trt = worst_in_roundings(Trt::new(tau, 0.5 + 0.1875 / (tau - 0.5)));
        let mrt = worst_in_roundings(Mrt::new(tau, 0.5 + 0.1875 / (tau - 0.5), 1.0, 1.0));
        eprintln!("τ = {tau}: worst |Δg| in 2⁻²⁴ D: BGK {bgk:.2}, TRT {trt:.2}, MRT {mrt:.2}");
        assert!(
            bgk <= 16.0 && trt <= 16.0,
            "BGK {bgk}, TRT {trt} roundings at τ = {tau}"
        );
        // MRT collides in f64 and rounds once.
        assert!(mrt <= 1.0, "MRT {mrt} roundings at τ = {tau}");
    }
}

/// The f32 odd weights carry the momentum exactly: 2 (3 w_1) + 4 (3 w_5) = 1 with no rounding
/// (summed in f64, where every term is exact).
#[test]
fn the_f32_odd_weights_sum_to_one_exactly() {
    let [b1, b5] = super::W3_32;
    assert_eq!(2.0 * f64::from(b1) + 4.0 * f64::from(b5), 1.0);
    // Each within a few ulps of its exact value.
    assert!((f64::from(b1) - 1.0 / 3.0).abs() < 2e-7 / 3.0);
    assert!((f64::from(b5) - 1.0 / 12.0).abs() < 2e-7 / 12.0);
}
