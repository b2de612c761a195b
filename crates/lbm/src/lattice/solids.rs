//! Partially covered cells on the lattice: setting the cover, reading what each body received.

use super::Lattice;
use crate::error::LbmError;
use crate::solids::dense::{NO_BODY, SPARSE};
use crate::solids::{Overlap, SolidCover, SolidEntry, SolidExchange, SolidRows, SolidWeighting};

impl Lattice {
    /// Sets the cells that moving bodies cover in part, for the following steps (see
    /// [`crate::solids`]): `entries` in any order (they are sorted here), weights from
    /// `weighting` at this lattice's τ⁺. Replaces the previous cover, reusing its memory.
    ///
    /// Fails, leaving no cover, on a cell out of range, a fraction outside [0, 1], a velocity
    /// that is not finite, a body tag of `u32::MAX − 1` or more, a (cell, body) pair given
    /// twice, or the fractions of one cell adding up to more than 1. Covered cells that are
    /// lattice solids are left alone.
    pub fn set_solid_cover(
        &mut self,
        weighting: SolidWeighting,
        entries: &mut [SolidEntry],
    ) -> Result<(), LbmError> {
        entries.sort_unstable_by_key(|e| (e.cell, e.body));
        let (nx, n) = (self.nx(), self.len());
        if let Some(e) = entries.last().filter(|e| e.cell >= n) {
            self.clear_solid_cover();
            return Err(LbmError::InvalidParameter {
                name: "solid cell",
                value: e.cell as f64,
                hint: "a solid entry's cell index must be below nx * ny",
            });
        }
        let entries = &*entries;
        self.build_solid_cover(weighting, Overlap::Refuse, &|rows| {
            let range = rows.rows();
            let lo = entries.partition_point(|e| e.cell < range.start * nx);
            let hi = entries.partition_point(|e| e.cell < range.end * nx);
            for e in &entries[lo..hi] {
                rows.add(e.cell % nx, e.cell / nx, e.body, e.fraction, e.velocity);
            }
        })
    }

    /// Builds the cover in place, for a caller that covers every step: `fill` adds the
    /// (cell, body) pairs of one block of rows ([`SolidRows::add`], any order within the
    /// block). It is called once per block, in parallel, so it must add the pairs of the
    /// block's rows alone ([`SolidRows::rows`]). Where bodies share a cell, `overlap` says
    /// whether fractions adding up to more than 1 are refused or scaled down to 1. Weights
    /// from `weighting` at this lattice's τ⁺. Replaces the previous cover; each block first
    /// clears only the cells its rows held in it.
    ///
    /// Fails, leaving no cover, on what [`Lattice::set_solid_cover`] refuses.
    pub fn build_solid_cover(
        &mut self,
        weighting: SolidWeighting,
        overlap: Overlap,
        fill: &(dyn Fn(&mut SolidRows<'_>) + Sync),
    ) -> Result<(), LbmError> {
        let mut cover = self.solids.take().unwrap_or_default();
        let result = cover.build(
            &self.links,
            self.relaxation.tau_plus,
            weighting,
            overlap,
            fill,
        );
        self.solids = Some(cover);
        result
    }

    /// Removes the cover: every cell collides as plain fluid again.
    pub fn clear_solid_cover(&mut self) {
        if let Some(c) = &mut self.solids {
            // An empty cover cannot fail.
            let _ = c.build(
                &self.links,
                self.relaxation.tau_plus,
                SolidWeighting::Fraction,
                Overlap::Refuse,
                &|_| {},
            );
        }
    }

    /// The (cell, body) pairs of the cover, in cell order then body order, each with its weight
    /// and the momentum the body received in the last step (zero before a step with this cover).
    ///
    /// This gathers the pairs into a list; a caller that sums them every step reads them in
    /// place through [`Lattice::solid_cells`].
    pub fn solid_exchange(&self) -> impl ExactSizeIterator<Item = SolidExchange> + '_ {
        let mut out = Vec::new();
        if let Some(cells) = self.solid_cells() {
            let (nx, ny) = (self.nx(), self.ny());
            let c = cells.cover;
            for j in 0..ny {
                let [lo, hi] = c.dense.extent.get(j).copied().unwrap_or([0, 0]);
                let mut dense = (j * nx + lo as usize..j * nx + hi as usize)
                    .filter_map(|cell| cells.sole(cell).map(|p| (cell, p)))
                    .peekable();
                let first = c.first_pair_of_row(j);
                let mut sparse = (first..c.first_pair_of_row(j + 1)).peekable();
                loop {
                    let next_dense = dense.peek().map(|&(cell, _)| cell);
                    let next_sparse = sparse.peek().map(|&p| c.pair_cell[p] as usize);
                    match (next_dense, next_sparse) {
                        (Some(a), b) if b.is_none_or(|b| a < b) => {
                            if let Some((cell, (body, weight, momentum))) = dense.next() {
                                out.push(SolidExchange {
                                    cell,
                                    body,
                                    weight,
                                    momentum,
                                });
                            }
                        }
                        (_, Some(_)) => {
                            if let Some(p) = sparse.next() {
                                out.push(cells.pair(p));
                            }
                        }
                        _ => break,
                    }
                }
            }
        }
        out.into_iter()
    }

    /// What the last step exchanged with the bodies, read in place; `None` without a cover.
    pub fn solid_cells(&self) -> Option<SolidCells<'_>> {
        let nx = self.nx();
        self.solids.as_ref().map(|cover| SolidCells { cover, nx })
    }
}

/// The cover of a lattice and what its bodies received in the last step, cell by cell
/// ([`Lattice::solid_cells`]): the cells one body covers alone through [`SolidCells::sole`],
/// the others (cells bodies share, covered cells next to walls, lattice solids and open
/// edges) as a list of pairs through [`SolidCells::shared`].
#[derive(Clone, Copy)]
pub struct SolidCells<'a> {
    cover: &'a SolidCover,
    nx: usize,
}

impl SolidCells<'_> {
    /// The body that covers `cell` alone, with its weight B and the momentum it received in
    /// the last step (lattice units); `None` where no body or several do, or where the cell's
    /// pairs are in [`SolidCells::shared`].
    #[inline]
    pub fn sole(&self, cell: usize) -> Option<(u32, f64, [f64; 2])> {
        let d = &self.cover.dense;
        match d.body.get(cell).copied() {
            None | Some(NO_BODY) | Some(SPARSE) => None,
            Some(b) => Some((b, d.weight[cell], [d.mx[cell], d.my[cell]])),
        }
    }

    /// Row `j`'s cells from column `i0` on, `len` of them (`i0 + len` ≤ nx), for
    /// [`SolidCells::sole`] in bulk: per cell the covering body (a tag, or a value of
    /// `u32::MAX − 1` or more where no body covers the cell alone), its weight B and the
    /// momentum it received (x, y; lattice units).
    #[inline]
    pub fn row_span(&self, j: usize, i0: usize, len: usize) -> SoleSpan<'_> {
        let d = &self.cover.dense;
        let nx = self.nx;
        let span = j * nx + i0..j * nx + i0 + len;
        if d.body.is_empty() {
            return SoleSpan {
                body: &[],
                weight: &[],
                mx: &[],
                my: &[],
            };
        }
        SoleSpan {
            body: &d.body[span.clone()],
            weight: &d.weight[span.clone()],
            mx: &d.mx[span.clone()],
            my: &d.my[span],
        }
    }

    /// The pairs that [`SolidCells::sole`] does not give, in cell order then body order.
    pub fn shared(&self) -> impl ExactSizeIterator<Item = SolidExchange> + '_ {
        (0..self.cover.body.len()).map(|p| self.pair(p))
    }

    /// Sparse pair `p`.
    fn pair(&self, p: usize) -> SolidExchange {
        let c = self.cover;
        SolidExchange {
            cell: c.pair_cell[p] as usize,
            body: c.body[p],
            weight: c.weight[p],
            momentum: c.exchanged[p],
        }
    }
}

/// A span of one row of the cells bodies cover alone ([`SolidCells::row_span`]); all four
/// slices have the span's length (0 without a dense cover).
#[derive(Clone, Copy, Debug)]
pub struct SoleSpan<'a> {
    /// The covering body per cell (`u32::MAX − 1` or more: none alone).
    pub body: &'a [u32],
    /// The weight B per cell (0 where `body` is not a tag).
    pub weight: &'a [f64],
    /// The momentum the body received from the cell in the last step, x (lattice units).
    pub mx: &'a [f64],
    /// See `mx`, y.
    pub my: &'a [f64],
}
