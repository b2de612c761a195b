//! Partially covered cells on the lattice: setting the cover, reading what each body received.

use super::Lattice;
use crate::error::LbmError;
use crate::solids::{SolidCover, SolidEntry, SolidExchange, SolidWeighting};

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
    pub fn solid_exchange(&self) -> impl ExactSizeIterator<Item = SolidExchange> + '_ {
        static EMPTY: SolidCover = SolidCover::EMPTY;
        let c = self.solids.as_ref().unwrap_or(&EMPTY);
        let n = c.body.len();
        let (cell, body, weight, momentum) = (
            &c.pair_cell[..n],
            &c.body[..n],
            &c.weight[..n],
            &c.exchanged[..n],
        );
        (0..n).map(move |p| SolidExchange {
            cell: cell[p] as usize,
            body: body[p],
            weight: weight[p],
            momentum: momentum[p],
        })
    }
}
