//! Interpolation (grid → markers): the gathers over a marker's stencil, separable or general,
//! and the parallel interpolation of one, two or three fields.

use super::{SEPARABLE, Stencils};
use rayon::prelude::*;

impl Stencils {
    /// Σ over the stencil of marker `k` of w_c `fields[f][c]`, for each field; `general`,
    /// `base`, `wx`, `wy` are the marker's entries of the tables of the same names.
    #[inline(always)]
    fn gather<const S: usize, const N: usize>(
        &self,
        k: usize,
        (general, base, wx, wy): (u32, u32, &[f64], &[f64]),
        fields: &[&[f64]; N],
    ) -> [f64; N] {
        let mut acc = [0.0; N];
        if general == SEPARABLE {
            let nx = self.grid.nx;
            let base = base as usize;
            let wx: &[f64; S] = wx.try_into().expect("S weights");
            let wy: &[f64; S] = wy.try_into().expect("S weights");
            // One bounds check per field for the whole stencil; the rows are then at fixed
            // offsets.
            let len = (S - 1) * nx + S;
            let spans: [&[f64]; N] = std::array::from_fn(|f| &fields[f][base..base + len]);
            for (b, &wyb) in wy.iter().enumerate() {
                let start = b * nx;
                for (f, field) in spans.iter().enumerate() {
                    let row: &[f64; S] = field[start..start + S].try_into().expect("S cells");
                    let mut r = 0.0;
                    for a in 0..S {
                        r += wx[a] * row[a];
                    }
                    acc[f] += wyb * r;
                }
            }
        } else {
            let g = general as usize;
            let start = g * S * S;
            let len = self.g_lens[g] as usize;
            let cells = &self.g_cells[start..start + len];
            let weights = &self.g_weights[start..start + len];
            for (&c, &w) in cells.iter().zip(weights) {
                for (f, field) in fields.iter().enumerate() {
                    acc[f] += w * field[c as usize];
                }
            }
        }
        let _ = k;
        acc
    }

    /// The per-marker entries [`Stencils::gather`] reads, in marker order, in parallel.
    #[inline(always)]
    fn marker_tables<const S: usize>(
        &self,
    ) -> impl IndexedParallelIterator<Item = (u32, u32, &[f64], &[f64])> + '_ {
        self.general
            .par_iter()
            .zip(self.base.par_iter())
            .zip(self.wx.par_chunks_exact(S))
            .zip(self.wy.par_chunks_exact(S))
            .map(|(((&g, &b), wx), wy)| (g, b, wx, wy))
    }

    /// Σ_c w_kc `fields[f][c − offset]` for marker `k`, on fields that start at cell `offset`
    /// (a slice of rows that holds the whole stencil), for an `S`-point kernel.
    #[inline(always)]
    pub(crate) fn gather_in_s<const S: usize, const N: usize>(
        &self,
        k: usize,
        fields: &[&[f64]; N],
        offset: usize,
    ) -> [f64; N] {
        let g = self.general[k];
        let base = self.base[k].wrapping_sub(offset as u32);
        if g != SEPARABLE {
            let start = g as usize * S * S;
            let len = self.g_lens[g as usize] as usize;
            let mut acc = [0.0; N];
            for (&c, &w) in self.g_cells[start..start + len]
                .iter()
                .zip(&self.g_weights[start..start + len])
            {
                for (f, field) in fields.iter().enumerate() {
                    acc[f] += w * field[c as usize - offset];
                }
            }
            return acc;
        }
        self.gather::<S, N>(
            k,
            (
                g,
                base,
                &self.wx[k * S..k * S + S],
                &self.wy[k * S..k * S + S],
            ),
            fields,
        )
    }

    /// Interpolates `field` at every marker into `out` (parallel over markers).
    pub fn interpolate(&self, field: &[f64], out: &mut [f64]) {
        match self.support {
            2 => self.interpolate_s::<2>(field, out),
            3 => self.interpolate_s::<3>(field, out),
            _ => self.interpolate_s::<4>(field, out),
        }
    }

    fn interpolate_s<const S: usize>(&self, field: &[f64], out: &mut [f64]) {
        out[..self.len()]
            .par_iter_mut()
            .zip(self.marker_tables::<S>())
            .enumerate()
            .with_min_len(512)
            .for_each(|(k, (o, t))| *o = self.gather::<S, 1>(k, t, &[field])[0]);
    }

    /// Interpolates a vector field (two components) at every marker.
    pub fn interpolate2(&self, fx: &[f64], fy: &[f64], outx: &mut [f64], outy: &mut [f64]) {
        match self.support {
            2 => self.interpolate2_s::<2>(fx, fy, outx, outy),
            3 => self.interpolate2_s::<3>(fx, fy, outx, outy),
            _ => self.interpolate2_s::<4>(fx, fy, outx, outy),
        }
    }

    fn interpolate2_s<const S: usize>(
        &self,
        fx: &[f64],
        fy: &[f64],
        outx: &mut [f64],
        outy: &mut [f64],
    ) {
        let n = self.len();
        outx[..n]
            .par_iter_mut()
            .zip(outy[..n].par_iter_mut())
            .zip(self.marker_tables::<S>())
            .enumerate()
            .with_min_len(512)
            .for_each(|(k, ((ox, oy), t))| {
                let [a, b] = self.gather::<S, 2>(k, t, &[fx, fy]);
                *ox = a;
                *oy = b;
            });
    }

    /// Interpolates a scalar and a vector field together (one pass over the stencils).
    pub fn interpolate3(
        &self,
        fields: [&[f64]; 3],
        out0: &mut [f64],
        out1: &mut [f64],
        out2: &mut [f64],
    ) {
        match self.support {
            2 => self.interpolate3_s::<2>(fields, out0, out1, out2),
            3 => self.interpolate3_s::<3>(fields, out0, out1, out2),
            _ => self.interpolate3_s::<4>(fields, out0, out1, out2),
        }
    }

    fn interpolate3_s<const S: usize>(
        &self,
        fields: [&[f64]; 3],
        out0: &mut [f64],
        out1: &mut [f64],
        out2: &mut [f64],
    ) {
        let n = self.len();
        out0[..n]
            .par_iter_mut()
            .zip(out1[..n].par_iter_mut())
            .zip(out2[..n].par_iter_mut())
            .zip(self.marker_tables::<S>())
            .enumerate()
            .with_min_len(512)
            .for_each(|(k, (((o0, o1), o2), t))| {
                let [a, b, c] = self.gather::<S, 3>(k, t, &fields);
                *o0 = a;
                *o1 = b;
                *o2 = c;
            });
    }
}
