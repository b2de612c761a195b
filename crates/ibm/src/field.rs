//! Plain views of the Eulerian fields that the immersed boundary reads and writes.
//!
//! A grid has `nx × ny` cells; cell (i, j) has the flat index `i + nx j` and is centred at
//! (i + ½, j + ½) in lattice units. Each axis is periodic or bounded. Optionally a fluid mask
//! marks the nodes that are fluid: the kernel is clipped to fluid nodes (and to the grid along a
//! bounded axis) and renormalised so that its weights still sum to one.

use crate::{BodyKinematics, IbmError};
use std::ops::Range;

/// The lattice: its size and which axes wrap around.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Grid {
    /// Cells along x.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
    /// Whether x and y are periodic.
    pub periodic: [bool; 2],
}

impl Grid {
    /// A grid of `nx × ny` cells with the given periodicity per axis.
    pub fn new(nx: usize, ny: usize, periodic: [bool; 2]) -> Self {
        Grid { nx, ny, periodic }
    }

    /// The number of cells.
    pub fn cells(&self) -> usize {
        self.nx * self.ny
    }

    /// The centre of cell `index` (lattice units).
    pub fn centre(&self, index: usize) -> glam::DVec2 {
        glam::DVec2::new(
            (index % self.nx) as f64 + 0.5,
            (index / self.nx) as f64 + 0.5,
        )
    }

    /// The shortest separation `a − b` under the periodicity of the grid.
    pub fn separation(&self, a: glam::DVec2, b: glam::DVec2) -> glam::DVec2 {
        let mut d = a - b;
        if self.periodic[0] {
            let l = self.nx as f64;
            d.x -= l * (d.x / l).round();
        }
        if self.periodic[1] {
            let l = self.ny as f64;
            d.y -= l * (d.y / l).round();
        }
        d
    }

    pub(crate) fn check_len(&self, what: &str, len: usize) -> Result<(), IbmError> {
        if len != self.cells() {
            return Err(IbmError::BadView {
                what: format!("{what} has {len} entries, the grid {}", self.cells()),
            });
        }
        Ok(())
    }
}

/// Read-only fluid fields: density and velocity per cell, and an optional fluid mask.
#[derive(Clone, Copy, Debug)]
pub struct FluidView<'a> {
    /// The lattice.
    pub grid: Grid,
    /// Density per cell (lattice units).
    pub density: &'a [f64],
    /// Velocity x per cell (lattice units).
    pub ux: &'a [f64],
    /// Velocity y per cell (lattice units).
    pub uy: &'a [f64],
    /// `true` for fluid nodes; `None` when every node is fluid.
    pub fluid: Option<&'a [bool]>,
}

impl<'a> FluidView<'a> {
    /// Checks that every slice has one entry per cell.
    pub fn validate(&self) -> Result<(), IbmError> {
        self.grid.check_len("density", self.density.len())?;
        self.grid.check_len("ux", self.ux.len())?;
        self.grid.check_len("uy", self.uy.len())?;
        if let Some(m) = self.fluid {
            self.grid.check_len("fluid mask", m.len())?;
        }
        Ok(())
    }
}

/// Mutable fluid fields for multi-direct forcing: the velocity that the passes correct and the
/// force density they add to. Density and the mask are read only.
#[derive(Debug)]
pub struct FluidViewMut<'a> {
    /// The lattice.
    pub grid: Grid,
    /// Density per cell (lattice units), held fixed over the passes.
    pub density: &'a [f64],
    /// Velocity x per cell (lattice units): u* on entry, u* + Σ δu on return.
    pub ux: &'a mut [f64],
    /// Velocity y per cell (lattice units).
    pub uy: &'a mut [f64],
    /// Force density x per cell (lattice units, per unit volume); the IBM adds to it.
    pub fx: &'a mut [f64],
    /// Force density y per cell.
    pub fy: &'a mut [f64],
    /// `true` for fluid nodes; `None` when every node is fluid.
    pub fluid: Option<&'a [bool]>,
}

impl<'a> FluidViewMut<'a> {
    /// Checks that every slice has one entry per cell.
    pub fn validate(&self) -> Result<(), IbmError> {
        self.grid.check_len("density", self.density.len())?;
        self.grid.check_len("ux", self.ux.len())?;
        self.grid.check_len("uy", self.uy.len())?;
        self.grid.check_len("fx", self.fx.len())?;
        self.grid.check_len("fy", self.fy.len())?;
        if let Some(m) = self.fluid {
            self.grid.check_len("fluid mask", m.len())?;
        }
        Ok(())
    }

    /// The read-only view of the same fields.
    pub fn as_view(&self) -> FluidView<'_> {
        FluidView {
            grid: self.grid,
            density: self.density,
            ux: self.ux,
            uy: self.uy,
            fluid: self.fluid,
        }
    }
}

/// The rows of `grid` within `reach` cells of the bodies' circles (centre y ± (radius +
/// `reach`)), as sorted, disjoint, half-open ranges: wrapped around a periodic y axis, clipped
/// to the grid along a bounded one. With `reach` ≥ the kernel's half-width + 1 these hold
/// every row a marker's stencil touches; a body whose internal-fluid circle is larger than its
/// marker circle (a grain: markers at κR, internal term over R) needs its larger radius in
/// `bodies` (or the difference added to `reach`). The rows a coupling reads the fluid's moments on.
pub fn rows_near_bodies(grid: &Grid, bodies: &[BodyKinematics], reach: f64) -> Vec<Range<usize>> {
    let ny = grid.ny as i64;
    let mut rows: Vec<Range<usize>> = Vec::with_capacity(bodies.len() + 1);
    for b in bodies {
        let half = b.radius.abs() + reach.max(0.0);
        let (lo, hi) = (
            (b.centre.y - half).floor() as i64,
            (b.centre.y + half).ceil() as i64 + 1,
        );
        if hi - lo >= ny {
            rows.push(0..grid.ny);
        } else if grid.periodic[1] {
            let (a, z) = (lo.rem_euclid(ny), hi.rem_euclid(ny));
            if a < z {
                rows.push(a as usize..z as usize);
            } else {
                rows.push(a as usize..grid.ny);
                rows.push(0..z as usize);
            }
        } else {
            let (a, z) = (lo.clamp(0, ny), hi.clamp(0, ny));
            if a < z {
                rows.push(a as usize..z as usize);
            }
        }
    }
    rows.sort_unstable_by_key(|r| (r.start, r.end));
    let mut merged: Vec<Range<usize>> = Vec::with_capacity(rows.len());
    for r in rows {
        match merged.last_mut() {
            Some(last) if r.start <= last.end => last.end = last.end.max(r.end),
            _ => merged.push(r),
        }
    }
    merged
}

#[cfg(test)]
mod rows_tests {
    use super::*;
    use glam::DVec2;

    fn body(y: f64, radius: f64) -> BodyKinematics {
        BodyKinematics {
            centre: DVec2::new(5.0, y),
            radius,
            ..Default::default()
        }
    }

    #[test]
    fn rows_near_bodies_merge_clip_and_wrap() {
        let bounded = Grid::new(20, 40, [false, false]);
        // Two overlapping bodies, one apart, one clipped at the bottom.
        let rows = rows_near_bodies(
            &bounded,
            &[
                body(10.0, 2.0),
                body(13.0, 1.0),
                body(30.0, 1.5),
                body(0.5, 2.0),
            ],
            2.5,
        );
        assert_eq!(rows, vec![0..18, 26..35]);
        let periodic = Grid::new(20, 40, [false, true]);
        let rows = rows_near_bodies(&periodic, &[body(1.0, 2.0), body(20.0, 1.0)], 1.5);
        assert_eq!(rows, vec![0..6, 17..24, 37..40]);
        let whole = rows_near_bodies(&periodic, &[body(20.0, 30.0)], 1.0);
        assert_eq!(whole, vec![0..40]);
    }
}
