//! A body-force-driven Poiseuille channel: periodic in x, half-way bounce-back walls at y = 0
//! and y = H (half a cell outside the first and last rows of cell centres), run to steady state
//! and compared with the analytic parabola u(y) = g y (H − y) / (2ν).
//!
//! TRT with Λ = 3/16 puts the walls exactly half-way and reproduces the parabola to round-off;
//! BGK's wall slip grows with τ, so at τ = 0.8 its profile is off by a fraction of a percent.
//!
//! Run with `cargo run -p ebullition-lbm --release --example poiseuille`.

use ebullition_lbm::{Collision, Edges, Guard, Lattice, LatticeConfig, LbmError};

/// Channel height H (cells across) and length (cells along x: periodic, so a few suffice).
const NY: usize = 32;
const NX: usize = 4;
/// Relaxation time τ (ν = (τ − ½)/3 = 0.1) and body-force density g (lattice units).
const TAU: f64 = 0.8;
const G: f64 = 1e-6;

fn main() -> Result<(), LbmError> {
    let h = NY as f64;
    for collision in [Collision::trt(), Collision::Bgk] {
        let config = LatticeConfig::new(NX, NY, TAU)
            .with_collision(collision)
            .with_edges(Edges::channel_x())
            .with_force([G, 0.0]);
        let mut lattice = Lattice::new(config)?;
        let nu = lattice.nu_lattice();
        let exact = |j: usize| {
            let y = j as f64 + 0.5; // cell centre; the walls lie at y = 0 and y = H
            G * y * (h - y) / (2.0 * nu)
        };

        // Steady state: step until the profile changes by less than 1e-13 of the centre-line
        // speed over 1000 steps (a few diffusion times H²/ν).
        let u_max = G * h * h / (8.0 * nu);
        let mut previous = vec![0.0; NY];
        let mut steps = 0;
        loop {
            lattice.advance(1000, Guard::default())?;
            steps += 1000;
            let (_rho, ux, _uy) = lattice.fields();
            let profile: Vec<f64> = (0..NY).map(|j| ux[lattice.cell(0, j)]).collect();
            let change = profile
                .iter()
                .zip(&previous)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            previous = profile;
            if change < 1e-13 * u_max || steps >= 200_000 {
                break;
            }
        }

        let error = (0..NY)
            .map(|j| (previous[j] - exact(j)).abs() / exact(j))
            .fold(0.0, f64::max);
        // The centre line y = H/2 falls between rows NY/2 − 1 and NY/2 (cell centres at
        // H/2 ∓ ½); the profile is symmetric, so their mean plus the parabola's curvature
        // correction g/(8ν) gives the centre-line speed.
        let centre = 0.5 * (previous[NY / 2 - 1] + previous[NY / 2]) + G / (8.0 * nu);
        println!(
            "{:>3}: tau = {TAU}, H = {NY}, {steps} steps: u_centre = {centre:.6e} \
             (exact {u_max:.6e}), max relative error of the profile {error:.1e}",
            lattice.config().collision.name(),
        );
    }
    Ok(())
}
