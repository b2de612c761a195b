//! Partially covered cells on the lattice: setting the cover, reading what each body received.

use super::Lattice;
use crate::error::LbmError;
use crate::solids::{SolidEntry, SolidExchange, SolidWeighting};

impl Lattice {
    /// Sets the cells that moving bodies cover in part, for the following steps (see
    /// [`crate::solids`]): `entries` in any order (they are sorted here), weights from
    /// `weighting` at this lattice's τ⁺. Replaces the previous cover, reusing its memory.
    ///
    /// Fails, leaving no cover, on a cell out of range, a fraction outside [0, 1], a velocity
    /// that is not finite, a (cell, body) pair given twice, or the fractions of one cell adding
    /// up to more than 1. Covered cells that are lattice solids are left alone.
    pub fn set_solid_cover(
        &mut self,
        weighting: SolidWeighting,
        entries: &mut [SolidEntry],
    ) -> Result<(), LbmError> {
        let mut cover = self.solids.take().unwrap_or_default();
        cover.set(&self.links, self.relaxation.tau_plus, weighting, entries)?;
        self.solids = Some(cover);
        Ok(())
    }

    /// Removes the cover: every cell collides as plain fluid again.
    pub fn clear_solid_cover(&mut self) {
        if let Some(c) = &mut self.solids {
            let mut none: [SolidEntry; 0] = [];
            // An empty cover cannot fail.
            let _ = c.set(
                &self.links,
                self.relaxation.tau_plus,
                SolidWeighting::Fraction,
                &mut none,
            );
        }
    }

    /// The (cell, body) pairs of the cover, in cell order then body order, each with its weight
    /// and the momentum the body received in the last step (zero before a step with this cover).
    pub fn solid_exchange(&self) -> impl Iterator<Item = SolidExchange> + '_ {
        self.solids.iter().flat_map(|c| {
            (0..c.cells.len()).flat_map(move |k| {
                let pairs = c.pair_start[k] as usize..c.pair_start[k + 1] as usize;
                pairs.map(move |p| SolidExchange {
                    cell: c.cells[k] as usize,
                    body: c.body[p],
                    weight: c.weight[p],
                    momentum: c.exchanged[p],
                })
            })
        })
    }
}
