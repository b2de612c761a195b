//! The adapter between `lbm`'s fields and `ibm`'s views: the moments go into buffers owned
//! here, the force density is the lattice's own per-cell force field, and the fluid mask is the
//! complement of the lattice's solid mask.

use ebullition_ibm::{FluidView, FluidViewMut, Grid};
use ebullition_lbm::Lattice;
use std::ops::Range;

/// The IBM [`Grid`] of a lattice: its size, periodic where both opposite edges are periodic.
pub fn grid_of(lattice: &Lattice) -> Grid {
    let e = lattice.edges();
    Grid::new(
        lattice.nx(),
        lattice.ny(),
        [
            e.left.is_periodic() && e.right.is_periodic(),
            e.bottom.is_periodic() && e.top.is_periodic(),
        ],
    )
}

/// Density and velocity buffers filled from a lattice, and its fluid mask.
#[derive(Clone, Debug)]
pub struct FluidBuffers {
    /// The grid.
    pub grid: Grid,
    /// Density per cell.
    pub rho: Vec<f64>,
    /// Velocity x (u* before the IBM, u* + Σ δu after).
    pub ux: Vec<f64>,
    /// Velocity y.
    pub uy: Vec<f64>,
    /// `true` for fluid cells; `None` when the lattice has no solid cell.
    pub fluid: Option<Vec<bool>>,
}

impl FluidBuffers {
    /// Buffers sized for `lattice`, with its fluid mask.
    pub fn new(lattice: &Lattice) -> Self {
        let n = lattice.len();
        let mut b = FluidBuffers {
            grid: grid_of(lattice),
            rho: vec![0.0; n],
            ux: vec![0.0; n],
            uy: vec![0.0; n],
            fluid: None,
        };
        b.refresh_mask(lattice);
        b
    }

    /// Re-reads the solid mask (after the lattice's geometry changed).
    pub fn refresh_mask(&mut self, lattice: &Lattice) {
        let solid = lattice.solid_mask();
        self.fluid = solid
            .iter()
            .any(|&s| s)
            .then(|| solid.iter().map(|&s| !s).collect());
    }

    /// Fills ρ and u = (Σ f c + F/2)/ρ from the lattice (F: uniform force + force field).
    pub fn read_moments(&mut self, lattice: &Lattice) {
        lattice.macroscopic(&mut self.rho, &mut self.ux, &mut self.uy);
    }

    /// Fills ρ and u as [`FluidBuffers::read_moments`] does, bit for bit, but only on the rows
    /// in `rows` ([`Lattice::macroscopic_rows`]); the other rows keep what they held. Enough for
    /// the immersed boundary and the internal-fluid term when `rows` covers their cells
    /// ([`ebullition_ibm::rows_near_bodies`]); whatever reads the buffers over the whole lattice afterwards (a
    /// divergence check) must read the moments afresh.
    pub fn read_moments_rows(&mut self, lattice: &Lattice, rows: &[Range<usize>]) {
        lattice.macroscopic_rows(rows, &mut self.rho, &mut self.ux, &mut self.uy);
    }

    /// A read-only view of the buffers.
    pub fn view(&self) -> FluidView<'_> {
        FluidView {
            grid: self.grid,
            density: &self.rho,
            ux: &self.ux,
            uy: &self.uy,
            fluid: self.fluid.as_deref(),
        }
    }

    /// The mutable view the IBM corrects, with the lattice's force field as its force density.
    pub fn view_mut<'a>(&'a mut self, fx: &'a mut [f64], fy: &'a mut [f64]) -> FluidViewMut<'a> {
        FluidViewMut {
            grid: self.grid,
            density: &self.rho,
            ux: &mut self.ux,
            uy: &mut self.uy,
            fx,
            fy,
            fluid: self.fluid.as_deref(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ebullition_ibm::{BodyKinematics, rows_near_bodies};
    use ebullition_lbm::{Edges, LatticeConfig};
    use glam::DVec2;

    fn body(y: f64, radius: f64) -> BodyKinematics {
        BodyKinematics {
            centre: DVec2::new(5.0, y),
            radius,
            ..Default::default()
        }
    }

    #[test]
    fn row_moments_equal_the_full_moments_on_the_rows_near_the_bodies() {
        let mut lattice =
            Lattice::new(LatticeConfig::new(24, 32, 0.7).with_edges(Edges::closed())).unwrap();
        lattice.initialise_uniform(1.0, [0.01, -0.02]);
        {
            let (fx, fy) = lattice.force_field_mut();
            for (c, (x, y)) in fx.iter_mut().zip(fy.iter_mut()).enumerate() {
                *x = 1e-4 * (c % 7) as f64;
                *y = -1e-4 * (c % 5) as f64;
            }
        }
        lattice.step();
        let mut full = FluidBuffers::new(&lattice);
        full.read_moments(&lattice);
        let mut part = FluidBuffers::new(&lattice);
        part.rho.fill(f64::NAN);
        let rows = rows_near_bodies(&part.grid, &[body(9.0, 3.0)], 2.5);
        part.read_moments_rows(&lattice, &rows);
        let nx = lattice.nx();
        for j in 0..lattice.ny() {
            let inside = rows.iter().any(|r| r.contains(&j));
            for c in j * nx..(j + 1) * nx {
                if inside {
                    assert_eq!(part.rho[c].to_bits(), full.rho[c].to_bits());
                    assert_eq!(part.ux[c].to_bits(), full.ux[c].to_bits());
                    assert_eq!(part.uy[c].to_bits(), full.uy[c].to_bits());
                } else {
                    assert!(part.rho[c].is_nan(), "row {j} was written");
                }
            }
        }
    }
}
