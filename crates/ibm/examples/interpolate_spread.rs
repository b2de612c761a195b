//! Interpolation and spreading on a hand-made field view: no fluid solver, just plain `Vec<f64>`
//! density, velocity and force fields on a small grid.
//!
//! A circle of markers sits in the linear flow u = (U₀ + γ (y − y_c), V₀ − γ (x − x_c)/2). For
//! each kernel the example
//! 1. interpolates the velocity at the markers and compares it with the exact linear field (the
//!    kernels satisfy the partition of unity and the first-moment condition, so interpolation
//!    reproduces linear fields to round-off);
//! 2. runs the implicit multi-direct forcing towards a body at rest and prints the slip left,
//!    the total force spread to the fluid and the body's reaction (they balance to round-off),
//!    and the same for the torque about the centre.
//!
//! Run with `cargo run -p ebullition-ibm --release --example interpolate_spread`.

use ebullition_ibm::{
    BodyKinematics, DeltaKernel, FluidViewMut, Forcing, Grid, IbmConfig, IbmError,
    ImmersedBoundary, MarkerSpacing, Stencils, Vec2,
};

/// Grid size (cells), bounded on every edge; the body stays well inside.
const N: usize = 48;
/// The linear flow: uniform part (U₀, V₀) and shear rate γ (lattice units).
const U0: f64 = 0.01;
const V0: f64 = -0.004;
const SHEAR: f64 = 1e-3;

fn main() -> Result<(), IbmError> {
    let grid = Grid::new(N, N, [false, false]);
    let centre = Vec2::new(23.3, 24.6);
    let radius = 8.0;
    let flow = |p: Vec2| {
        let d = p - centre;
        Vec2::new(U0 + SHEAR * d.y, V0 - 0.5 * SHEAR * d.x)
    };

    // The hand-made fields: cell (i, j) is index i + N j, centred at (i + ½, j + ½).
    let n = grid.cells();
    let density = vec![1.0; n];
    let (mut ux, mut uy) = (vec![0.0; n], vec![0.0; n]);
    for c in 0..n {
        let u = flow(grid.centre(c));
        (ux[c], uy[c]) = (u.x, u.y);
    }

    for kernel in DeltaKernel::ALL {
        // 1. Interpolation at a circle of markers one lattice spacing apart.
        let count = MarkerSpacing::default().count(radius)?;
        let (xs, ys): (Vec<f64>, Vec<f64>) = (0..count)
            .map(|k| {
                let p = centre
                    + radius * Vec2::from_angle(std::f64::consts::TAU * k as f64 / count as f64);
                (p.x, p.y)
            })
            .unzip();
        let mut stencils = Stencils::new(grid);
        stencils.build(kernel, &xs, &ys, None);
        let (mut um, mut vm) = (vec![0.0; count], vec![0.0; count]);
        stencils.interpolate2(&ux, &uy, &mut um, &mut vm);
        let interpolation_error = (0..count)
            .map(|k| (Vec2::new(um[k], vm[k]) - flow(Vec2::new(xs[k], ys[k]))).length())
            .fold(0.0, f64::max);

        // 2. Forcing towards a body at rest, on copies of the fields (force density zero).
        let config = IbmConfig {
            kernel,
            forcing: Forcing::Implicit {
                tolerance: 1e-8,
                reference_speed: U0,
                max_iterations: 500,
            },
            ..IbmConfig::default()
        };
        let mut ibm = ImmersedBoundary::new(config, grid)?;
        let body = BodyKinematics {
            centre,
            radius,
            ..Default::default()
        };
        ibm.add_body(&body, MarkerSpacing::default())?;
        let (mut u, mut v) = (ux.clone(), uy.clone());
        let (mut fx, mut fy) = (vec![0.0; n], vec![0.0; n]);
        let mut view = FluidViewMut {
            grid,
            density: &density,
            ux: &mut u,
            uy: &mut v,
            fx: &mut fx,
            fy: &mut fy,
            fluid: None,
        };
        let report = ibm.step(&mut view, &[body])?;

        // Totals on the fluid side: Σ_c f_c h² b with h = 1 and b = 1.
        let mut spread = Vec2::ZERO;
        let mut spread_torque = 0.0;
        for c in 0..n {
            let f = Vec2::new(fx[c], fy[c]);
            spread += f;
            spread_torque += (grid.centre(c) - centre).perp_dot(f);
        }
        let load = ibm.loads()[0];
        println!(
            "{:>7}: {count} markers, interpolation error {interpolation_error:.1e} \
             (|u| ~ {:.1e}); slip {:.1e} -> {:.1e} in {} CG iterations",
            kernel.name(),
            flow(centre).length(),
            report.initial_max_slip,
            report.max_slip,
            report.cg_iterations,
        );
        println!(
            "         force on the fluid ({:+.6}, {:+.6}), on the body ({:+.6}, {:+.6}), \
             |sum|/|F| = {:.0e}",
            spread.x,
            spread.y,
            load.force.x,
            load.force.y,
            (spread + load.force).length() / spread.length(),
        );
        println!(
            "         torque on the fluid {spread_torque:+.6}, on the body {:+.6}, \
             |sum|/|T| = {:.0e}",
            load.torque,
            (spread_torque + load.torque).abs() / spread_torque.abs(),
        );
    }
    Ok(())
}
