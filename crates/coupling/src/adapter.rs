//! The adapter between `lbm`'s fields and `ibm`'s views: the moments go into buffers owned
//! here, the force density is the lattice's own per-cell force field, and the fluid mask is the
//! complement of the lattice's solid mask.

use ebullition_ibm::{FluidView, FluidViewMut, Grid};
use ebullition_lbm::Lattice;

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
