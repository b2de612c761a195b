//! Initial states: uniform, from given fields (with the optional non-equilibrium part), and
//! the hydrostatic state of the gravity-in-fluid mode.

use super::{Lattice, NonEquilibrium};
use crate::boundary::rules::SOLID;
use crate::error::{LbmError, finite};
use crate::inplace;
use crate::stencil::{CX, CY, W, equilibrium_d2q9};

impl Lattice {
    /// The force density acting on a cell: uniform + field.
    #[inline]
    fn force_at(&self, cell: usize) -> (f64, f64) {
        let [gx, gy] = self.config.force;
        if self.force_field_active {
            (gx + self.force_x[cell], gy + self.force_y[cell])
        } else {
            (gx, gy)
        }
    }

    /// Starts from the equilibrium of uniform ρ and u.
    pub fn initialise_uniform(&mut self, rho: f64, u: [f64; 2]) {
        let n = self.len();
        let r = vec![rho; n];
        let a = vec![u[0]; n];
        let b = vec![u[1]; n];
        self.initialise_unchecked(&r, &a, &b, NonEquilibrium::None);
    }

    /// Starts from given fields ρ, u (one value per cell): f = f^eq(ρ, u) − (3/2) w c·F
    /// (so that the half-force-shifted velocity is exactly u), plus the non-equilibrium part if
    /// asked. Resets the step counter. Exact everywhere except in the cells on a pressure edge,
    /// whose anti-bounce-back rule takes the wall velocity from the stored populations (there
    /// the start is correct to O(u²)).
    pub fn initialise(
        &mut self,
        rho: &[f64],
        ux: &[f64],
        uy: &[f64],
        neq: NonEquilibrium,
    ) -> Result<(), LbmError> {
        let n = self.len();
        for (name, v) in [("rho", rho), ("ux", ux), ("uy", uy)] {
            if v.len() != n {
                return Err(LbmError::FieldLength {
                    name,
                    got: v.len(),
                    expected: n,
                });
            }
            if let Some(c) = v
                .iter()
                .position(|x| !x.is_finite() || (name == "rho" && *x <= 0.0))
            {
                return Err(LbmError::BadFieldValue {
                    name,
                    i: c % self.nx(),
                    j: c / self.nx(),
                    value: v[c],
                });
            }
        }
        self.initialise_unchecked(rho, ux, uy, neq);
        Ok(())
    }

    fn initialise_unchecked(&mut self, rho: &[f64], ux: &[f64], uy: &[f64], neq: NonEquilibrium) {
        let (nx, ny) = (self.nx(), self.ny());
        let n = nx * ny;
        let tau = self.relaxation.tau_plus;
        let rho0 = self.config.rho0;
        let mut f = std::mem::take(&mut self.f);
        // f32 storage keeps no f64 array between initialisations.
        f.resize(9 * n, 0.0);
        for j in 0..ny {
            for i in 0..nx {
                let cell = i + nx * j;
                let code = self.links.codes[cell];
                if code & SOLID != 0 {
                    let e = equilibrium_d2q9(rho0, 0.0, 0.0);
                    for q in 0..9 {
                        f[q * n + cell] = e[q];
                    }
                    continue;
                }
                let (r, a, b) = (rho[cell], ux[cell], uy[cell]);
                let (fx, fy) = self.force_at(cell);
                let mut p = equilibrium_d2q9(r, a, b);
                for q in 0..9 {
                    p[q] -= 1.5 * W[q] * (f64::from(CX[q]) * fx + f64::from(CY[q]) * fy);
                }
                if neq == NonEquilibrium::FromVelocityGradient {
                    let g = self.gradient(ux, uy, i, j);
                    for q in 0..9 {
                        let (cx, cy) = (f64::from(CX[q]), f64::from(CY[q]));
                        let qxx = cx * cx - 1.0 / 3.0;
                        let qyy = cy * cy - 1.0 / 3.0;
                        let qxy = cx * cy;
                        let contraction = qxx * g[0][0] + qyy * g[1][1] + qxy * (g[0][1] + g[1][0]);
                        p[q] -= 3.0 * tau * W[q] * r * contraction;
                    }
                }
                self.links.unpull(&mut f, i, j, code, &p, [a, b]);
            }
        }
        self.step = 0;
        if self.narrow() {
            // Built in f64 and narrowed: the f32 array beside the f64 one for this moment.
            inplace::into_in_place(&mut f, &self.links, self.phase());
            inplace::shift(&mut f, n);
            self.f32 = f.iter().map(|&v| v as f32).collect();
        } else if self.in_place() {
            inplace::into_in_place(&mut f, &self.links, self.phase());
            self.f = f;
        } else {
            self.f = f;
            self.f_next.copy_from_slice(&self.f);
        }
    }

    /// ∂_α u_β at cell (i, j) as `g[α][β]` (central differences, one-sided at closed edges).
    fn gradient(&self, ux: &[f64], uy: &[f64], i: usize, j: usize) -> [[f64; 2]; 2] {
        let (nx, ny) = (self.nx(), self.ny());
        let px = self.config.edges.left.is_periodic();
        let py = self.config.edges.bottom.is_periodic();
        let diff = |v: &[f64], along_x: bool| -> f64 {
            let (k, len, periodic) = if along_x { (i, nx, px) } else { (j, ny, py) };
            if len == 1 {
                return 0.0;
            }
            let at = |k: usize| {
                if along_x {
                    v[k + nx * j]
                } else {
                    v[i + nx * k]
                }
            };
            let (lo, hi) = if periodic {
                ((k + len - 1) % len, (k + 1) % len)
            } else {
                (k.saturating_sub(1), (k + 1).min(len - 1))
            };
            let span = if periodic { 2.0 } else { (hi - lo) as f64 };
            (at(hi) - at(lo)) / span
        };
        [
            [diff(ux, true), diff(uy, true)],
            [diff(ux, false), diff(uy, false)],
        ]
    }

    /// The exact discrete hydrostatic state of the gravity-in-fluid mode (docs/model.md §1):
    /// uniform force F = ρ₀ g, ρ(x) = ρ₀ + 3 ρ₀ g·(x − x̄) with x̄ the centroid of the fluid cells
    /// (so the total mass is ρ₀ per fluid cell), at rest. With BGK, TRT or MRT, Guo forcing and
    /// half-way bounce-back walls this state is stationary to round-off.
    ///
    /// Allowed only where the density contrast 3 |g| H ≤ 0.01 (H the box extent along g);
    /// otherwise [`LbmError::GravityTooStrong`].
    pub fn initialise_hydrostatic(&mut self, g: [f64; 2]) -> Result<(), LbmError> {
        finite("gravity x", g[0])?;
        finite("gravity y", g[1])?;
        let (nx, ny) = (self.nx() as f64, self.ny() as f64);
        let contrast = 3.0 * (g[0].abs() * nx + g[1].abs() * ny);
        if contrast > 0.01 {
            return Err(LbmError::GravityTooStrong { contrast });
        }
        let rho0 = self.config.rho0;
        self.config.force = [rho0 * g[0], rho0 * g[1]];
        let n = self.len();
        let nx = self.nx();
        let (mut sx, mut sy, mut count) = (0.0, 0.0, 0usize);
        for cell in 0..n {
            if !self.solid[cell] {
                sx += (cell % nx) as f64 + 0.5;
                sy += (cell / nx) as f64 + 0.5;
                count += 1;
            }
        }
        let (cx, cy) = (sx / count.max(1) as f64, sy / count.max(1) as f64);
        let rho: Vec<f64> = (0..n)
            .map(|cell| {
                let x = (cell % nx) as f64 + 0.5 - cx;
                let y = (cell / nx) as f64 + 0.5 - cy;
                rho0 + 3.0 * rho0 * (g[0] * x + g[1] * y)
            })
            .collect();
        let zero = vec![0.0; n];
        self.initialise_unchecked(&rho, &zero, &zero, NonEquilibrium::None);
        Ok(())
    }
}
