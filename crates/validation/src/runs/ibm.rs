//! Set-ups on synthetic fields, shared by the tests, the benchmarks and `ebullition validate`.

use crate::{
    BodyKinematics, DeltaKernel, FluidViewMut, Forcing, ForcingReport, Grid, IbmConfig, IbmError,
    ImmersedBoundary, MarkerSpacing,
};
use glam::DVec2;

/// A smooth, non-uniform synthetic fluid state on `grid`: density 1 ± 2 %, a velocity of
/// amplitude `amplitude` made of a few Fourier modes (periodic on the grid), and a fluid mask
/// with solid rows at y = 0 and y = ny − 1 when `walls` is set.
#[derive(Clone, Debug)]
pub struct SyntheticFluid {
    /// The grid.
    pub grid: Grid,
    /// Density.
    pub density: Vec<f64>,
    /// Velocity x.
    pub ux: Vec<f64>,
    /// Velocity y.
    pub uy: Vec<f64>,
    /// Force density x (zero).
    pub fx: Vec<f64>,
    /// Force density y (zero).
    pub fy: Vec<f64>,
    /// Fluid mask, if any.
    pub fluid: Option<Vec<bool>>,
}

impl SyntheticFluid {
    /// The synthetic state described above.
    pub fn new(grid: Grid, amplitude: f64, walls: bool) -> Self {
        let n = grid.cells();
        let (lx, ly) = (grid.nx as f64, grid.ny as f64);
        let tau = std::f64::consts::TAU;
        let mut s = SyntheticFluid {
            grid,
            density: vec![1.0; n],
            ux: vec![0.0; n],
            uy: vec![0.0; n],
            fx: vec![0.0; n],
            fy: vec![0.0; n],
            fluid: walls.then(|| vec![true; n]),
        };
        for c in 0..n {
            let p = grid.centre(c);
            let (a, b) = (tau * p.x / lx, tau * p.y / ly);
            s.density[c] = 1.0 + 0.02 * (a + 2.0 * b).sin();
            s.ux[c] = amplitude * (0.6 + 0.3 * b.cos() + 0.2 * (2.0 * a - b).sin());
            s.uy[c] = amplitude * (-0.2 + 0.4 * a.sin() * b.cos());
            if let Some(m) = &mut s.fluid {
                let j = c / grid.nx;
                m[c] = j != 0 && j != grid.ny - 1;
            }
        }
        s
    }

    /// The mutable view of these fields.
    pub fn view(&mut self) -> FluidViewMut<'_> {
        FluidViewMut {
            grid: self.grid,
            density: &self.density,
            ux: &mut self.ux,
            uy: &mut self.uy,
            fx: &mut self.fx,
            fy: &mut self.fy,
            fluid: self.fluid.as_deref(),
        }
    }
}

/// The outcome of [`momentum_balance`].
#[derive(Clone, Copy, Debug)]
pub struct MomentumBalance {
    /// Σ_c f_c h² b: the force spread to the fluid.
    pub on_fluid: DVec2,
    /// Σ_b F_b: the force on all bodies from their markers.
    pub on_bodies: DVec2,
    /// Σ_c (x_c − X_0) × f_c h² b about the origin X_0 = 0.
    pub torque_on_fluid: f64,
    /// Σ_b (T_b + (X_b − X_0) × F_b): the torque on all bodies about the origin (no body
    /// straddles the periodic seam).
    pub torque_on_bodies: f64,
    /// |on_fluid + on_bodies| / |on_fluid|.
    pub relative_error: f64,
    /// The same for the torque.
    pub relative_torque_error: f64,
    /// The forcing report.
    pub report: ForcingReport,
}

/// Several moving, rotating and growing bodies (one touching the bottom wall, so its kernel is
/// clipped) in a synthetic flow on a 96 × 64 grid, periodic in x, walls at the bottom and top
/// rows. One forcing step; returns the force and torque balance between fluid and bodies.
///
/// The force balances to round-off by construction (ρ_k is the interpolated density). The
/// torque does not quite: the fluid feels each marker's force at the kernel's ρ-weighted
/// centroid, which departs from X_k where the density varies or the kernel is clipped, so its
/// error is O(|∇ρ| w²) plus the clipped share, a report-only figure.
pub fn momentum_balance(
    kernel: DeltaKernel,
    forcing: Forcing,
) -> Result<MomentumBalance, IbmError> {
    let grid = Grid::new(96, 64, [true, false]);
    let mut fluid = SyntheticFluid::new(grid, 0.02, true);
    let config = IbmConfig {
        kernel,
        forcing,
        thickness_lattice: 1.0,
    };
    let mut ibm = ImmersedBoundary::new(config, grid)?;
    let bodies = [
        BodyKinematics {
            centre: DVec2::new(20.3, 30.7),
            radius: 8.0,
            velocity: DVec2::new(0.01, -0.004),
            angular_velocity: 1e-3,
            growth_rate: 0.0,
        },
        BodyKinematics {
            centre: DVec2::new(60.1, 6.2),
            radius: 6.5,
            velocity: DVec2::new(-0.003, 0.0),
            angular_velocity: -2e-3,
            growth_rate: 1e-4,
        },
        BodyKinematics {
            centre: DVec2::new(80.0, 45.5),
            radius: 5.0,
            velocity: DVec2::ZERO,
            angular_velocity: 0.0,
            growth_rate: 0.0,
        },
    ];
    for b in &bodies {
        ibm.add_body(b, MarkerSpacing::default())?;
    }
    let report = ibm.step(&mut fluid.view(), &bodies)?;
    // Sums in a fixed order (cell order, body order).
    let mut on_fluid = DVec2::ZERO;
    let mut torque_on_fluid = 0.0;
    for c in 0..grid.cells() {
        let f = DVec2::new(fluid.fx[c], fluid.fy[c]);
        on_fluid += f;
        torque_on_fluid += grid.centre(c).perp_dot(f);
    }
    let mut on_bodies = DVec2::ZERO;
    let mut torque_on_bodies = 0.0;
    for (b, l) in bodies.iter().zip(ibm.loads()) {
        on_bodies += l.force;
        torque_on_bodies += l.torque + b.centre.perp_dot(l.force);
    }
    let relative_error = (on_fluid + on_bodies).length() / on_fluid.length();
    let relative_torque_error = (torque_on_fluid + torque_on_bodies).abs() / torque_on_fluid.abs();
    Ok(MomentumBalance {
        on_fluid,
        on_bodies,
        torque_on_fluid,
        torque_on_bodies,
        relative_error,
        relative_torque_error,
        report,
    })
}

/// A scene like the paper's sand (§4.2a): `count` grains with contact radii uniform in
/// [7.5, 12.5] cells (1.5–2.5 mm at h = 0.2 mm) on a jittered square arrangement filling an
/// `n × n` grid, each seen by the fluid at κR, moving slowly in varied directions. The positions
/// come from a fixed 64-bit linear congruential stream (Knuth's MMIX constants), so the scene is
/// the same on every machine.
pub fn sand_like_bodies(n: usize, count: usize, kappa: f64) -> Vec<BodyKinematics> {
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut uniform = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let per_row = (count as f64).sqrt().ceil() as usize;
    let pitch = n as f64 / per_row as f64;
    (0..count)
        .map(|b| {
            let (i, j) = (b % per_row, b / per_row);
            let jitter = DVec2::new(uniform() - 0.5, uniform() - 0.5) * 0.3 * pitch;
            let radius = 7.5 + 5.0 * uniform();
            let angle = std::f64::consts::TAU * uniform();
            BodyKinematics {
                centre: DVec2::new((i as f64 + 0.5) * pitch, (j as f64 + 0.5) * pitch) + jitter,
                radius: kappa * radius,
                velocity: 1e-3 * DVec2::new(angle.cos(), angle.sin()),
                angular_velocity: 1e-4 * (uniform() - 0.5),
                growth_rate: 0.0,
            }
        })
        .collect()
}
