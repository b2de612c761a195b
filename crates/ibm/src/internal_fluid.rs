//! The internal-fluid term of the body equation (Uhlmann 2005; Breugem 2012; Kempe & Fröhlich
//! 2012): ρ_f d/dt Σ_c α_c u_c h² b and ρ_f d/dt Σ_c α_c (x_c − X_c) × u_c h² b, with α_c the
//! fraction of cell c inside the immersed-boundary circle.
//!
//! The markers only impose the boundary velocity; the fluid inside a body still carries
//! momentum, and the force the markers measure includes the work of accelerating it. Leaving
//! the term out gives the wrong added mass (docs/model.md §2). α_c comes from the signed distance
//! φ = |x − X_c| − R at the four corners of the cell (Kempe & Fröhlich 2012, eq. 33):
//! α = Σ −φ_m H(−φ_m) / Σ |φ_m|, second-order accurate for a smooth boundary. d/dt is a backward
//! difference over one fluid step ([`InternalFluid::rate`]).

use crate::body::BodyKinematics;
use crate::field::{FluidView, Grid};
use glam::DVec2;
use rayon::prelude::*;

/// Σ α_c u_c h² b and Σ α_c (x_c − X_c) × u_c h² b over one body (lattice units), and the
/// volume Σ α_c h² b they were taken over.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct InternalMoments {
    /// Σ α u h² b: the volume integral of the velocity.
    pub linear: DVec2,
    /// Σ α r × u h² b: the volume integral of the angular momentum per unit density.
    pub angular: f64,
    /// Σ α h² b: the volume the sums cover (≈ π R² b).
    pub volume: f64,
}

/// The fraction of cell (i, j) (centre (i + ½, j + ½)) inside the circle about `c` with
/// `radius`, from the signed distance at the cell's corners; `d` gives the separation
/// of a point from the centre under the grid's periodicity.
fn cell_fraction(corner_sep: [DVec2; 4], radius: f64) -> f64 {
    let mut neg = 0.0;
    let mut abs = 0.0;
    for s in corner_sep {
        let phi = s.length() - radius;
        if phi < 0.0 {
            neg -= phi;
        }
        abs += phi.abs();
    }
    if abs == 0.0 { 1.0 } else { neg / abs }
}

/// A little more than √2/2, the distance from a cell's centre to its corners.
const CORNER_REACH: f64 = 0.7072;

/// Calls `f(cell, alpha, separation)` for every cell with α > 0 inside the circle of `body`.
/// The separation is x_c − X_c under the grid's periodicity. Cells outside a bounded axis are
/// skipped; if `fluid` is given, so are solid nodes.
pub fn for_each_inside(
    grid: &Grid,
    body: &BodyKinematics,
    fluid: Option<&[bool]>,
    mut f: impl FnMut(usize, f64, DVec2),
) {
    let r = body.radius;
    let c = body.centre;
    let i0 = (c.x - r - 1.0).floor() as i64;
    let i1 = (c.x + r + 1.0).ceil() as i64;
    let j0 = (c.y - r - 1.0).floor() as i64;
    let j1 = (c.y + r + 1.0).ceil() as i64;
    let wrap = |k: i64, n: usize, periodic: bool| -> Option<usize> {
        if periodic {
            Some(k.rem_euclid(n as i64) as usize)
        } else if k >= 0 && (k as usize) < n {
            Some(k as usize)
        } else {
            None
        }
    };
    for j in j0..j1 {
        let Some(jw) = wrap(j, grid.ny, grid.periodic[1]) else {
            continue;
        };
        for i in i0..i1 {
            let Some(iw) = wrap(i, grid.nx, grid.periodic[0]) else {
                continue;
            };
            let cell = iw + grid.nx * jw;
            if fluid.is_some_and(|m| !m[cell]) {
                continue;
            }
            // Unwrapped corner separations (the loop runs over unwrapped indices).
            let x0 = i as f64 - c.x;
            let y0 = j as f64 - c.y;
            // The corners lie within √2/2 of the cell centre: a centre further than R + 0.71
            // from the body's centre has every corner outside (α = 0), one closer than
            // R − 0.71 every corner inside (α = 1 exactly, as `cell_fraction` gives it), so
            // only the cells the circle crosses need the four distances.
            let (xc, yc) = (x0 + 0.5, y0 + 0.5);
            let d2 = xc * xc + yc * yc;
            let (outer, inner) = (r + CORNER_REACH, r - CORNER_REACH);
            if d2 > outer * outer {
                continue;
            }
            if inner > 0.0 && d2 < inner * inner {
                f(cell, 1.0, DVec2::new(xc, yc));
                continue;
            }
            let alpha = cell_fraction(
                [
                    DVec2::new(x0, y0),
                    DVec2::new(x0 + 1.0, y0),
                    DVec2::new(x0, y0 + 1.0),
                    DVec2::new(x0 + 1.0, y0 + 1.0),
                ],
                r,
            );
            if alpha > 0.0 {
                f(cell, alpha, DVec2::new(x0 + 0.5, y0 + 0.5));
            }
        }
    }
}

/// The internal moments of one body from the fluid velocity in `view`, per thickness
/// `thickness_lattice` (lattice units; cells have area h² = 1).
pub fn internal_moments(
    view: &FluidView<'_>,
    body: &BodyKinematics,
    thickness_lattice: f64,
) -> InternalMoments {
    let mut m = InternalMoments::default();
    for_each_inside(&view.grid, body, view.fluid, |cell, alpha, r| {
        let u = DVec2::new(view.ux[cell], view.uy[cell]);
        m.linear += alpha * u;
        m.angular += alpha * r.perp_dot(u);
        m.volume += alpha;
    });
    m.linear *= thickness_lattice;
    m.angular *= thickness_lattice;
    m.volume *= thickness_lattice;
    m
}

/// [`internal_moments`] of every body at once, in parallel over the bodies: `out[b]` is
/// `internal_moments(view, &bodies[b], thickness_lattice)` bit for bit (each body's sum runs
/// in its own fixed order), whatever the number of threads.
///
/// # Panics
/// If `out` and `bodies` differ in length.
pub fn internal_moments_all(
    view: &FluidView<'_>,
    bodies: &[BodyKinematics],
    thickness_lattice: f64,
    out: &mut [InternalMoments],
) {
    assert_eq!(
        bodies.len(),
        out.len(),
        "internal_moments_all: one output per body"
    );
    out.par_iter_mut()
        .zip(bodies.par_iter())
        .for_each(|(o, b)| *o = internal_moments(view, b, thickness_lattice));
}

/// The backward difference of a body's internal moments over one fluid step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InternalFluid {
    previous: Option<InternalMoments>,
}

impl InternalFluid {
    /// No history yet: the first rate is zero.
    pub fn new() -> Self {
        Self::default()
    }

    /// Records the moments of this step and returns (d/dt Σ α u h² b, d/dt Σ α r × u h² b) as
    /// the backward difference over one step (Δt = 1); zero on the first call. Multiply by
    /// ρ_f to get the force and torque terms of the body equation.
    pub fn rate(&mut self, now: InternalMoments) -> (DVec2, f64) {
        let out = match self.previous {
            Some(p) => (now.linear - p.linear, now.angular - p.angular),
            None => (DVec2::ZERO, 0.0),
        };
        self.previous = Some(now);
        out
    }

    /// Forgets the history (after a body is teleported or re-created).
    pub fn reset(&mut self) {
        self.previous = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_bodies_at_once_equal_one_at_a_time() {
        let grid = Grid::new(64, 48, [true, false]);
        let fluid = crate::setup::SyntheticFluid::new(grid, 0.02, true);
        let view = FluidView {
            grid,
            density: &fluid.density,
            ux: &fluid.ux,
            uy: &fluid.uy,
            fluid: fluid.fluid.as_deref(),
        };
        let bodies: Vec<BodyKinematics> = (0..9)
            .map(|b| BodyKinematics {
                centre: DVec2::new(7.0 * b as f64 + 0.3, 5.0 + 4.5 * b as f64),
                radius: 2.0 + b as f64,
                ..Default::default()
            })
            .collect();
        let mut all = vec![InternalMoments::default(); bodies.len()];
        internal_moments_all(&view, &bodies, 2.0, &mut all);
        for (b, m) in bodies.iter().zip(&all) {
            assert_eq!(*m, internal_moments(&view, b, 2.0));
        }
    }

    #[test]
    fn fractions_sum_to_the_circle_area() {
        let grid = Grid::new(64, 64, [false; 2]);
        for (r, cx) in [(5.0, 30.3), (12.5, 31.71), (16.0, 32.0)] {
            let body = BodyKinematics {
                centre: DVec2::new(cx, 29.9),
                radius: r,
                ..Default::default()
            };
            let mut area = 0.0;
            for_each_inside(&grid, &body, None, |_, a, _| area += a);
            let exact = std::f64::consts::PI * r * r;
            // The corner level-set fraction is second-order: the area error is O(h²) per unit
            // perimeter, a few tenths of a percent at these radii.
            assert!(
                (area - exact).abs() / exact < 4e-3,
                "r={r}: {area} vs {exact}"
            );
        }
    }
}
