//! Set-ups that return something to run: a synthetic fluid state on a hand-made grid, and a
//! sand-like set of bodies. Tests, benchmarks and the validation suite share them.

use crate::{BodyKinematics, FluidViewMut, Grid};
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
