//! Interpolation (grid → markers) and spreading (markers → grid), written as adjoints.
//!
//! Each marker k gets a [`Stencil`]: the cells c it touches and the weights w_kc = D(x_c − X_k)
//! h², clipped to fluid nodes (and to the grid along bounded axes) and renormalised so that
//! Σ_c w_kc = 1. Interpolation is (I u)_k = Σ_c w_kc u_c; spreading is (S F)_c = Σ_k w_kc F_k,
//! with the arc length Δs_k folded into F_k by the caller. With the same weights in both, S is
//! the transpose of I: ⟨I u, F⟩_markers = ⟨u, S F⟩_grid to round-off, near walls too.
//!
//! Spreading runs in parallel over bands of [`BAND_ROWS`] grid rows: each band owns its rows of
//! the output and adds the contributions of the markers that touch them, in marker order. Every
//! cell therefore receives its sum in the same order whatever the number of threads, and the
//! result is bit-for-bit independent of the thread count. Cost scales with the number of markers
//! (and the number of bands), never with the whole lattice.

use crate::DeltaKernel;
use crate::field::Grid;
use rayon::prelude::*;

/// Most nodes one marker can touch (a 4 × 4 Peskin stencil).
pub const MAX_NODES: usize = 16;

/// Rows of the grid per spreading band.
pub const BAND_ROWS: usize = 8;

/// The cells one marker touches and their normalised weights.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stencil {
    /// Flat cell indices (`i + nx j`); only the first `len` are used.
    pub cells: [u32; MAX_NODES],
    /// Weights, summing to one over the first `len` entries (or `len = 0`).
    pub weights: [f64; MAX_NODES],
    /// How many entries are used; 0 when the marker sees no fluid node at all.
    pub len: u8,
}

impl Default for Stencil {
    fn default() -> Self {
        Stencil {
            cells: [0; MAX_NODES],
            weights: [0.0; MAX_NODES],
            len: 0,
        }
    }
}

impl Stencil {
    /// The stencil of a marker at `(x, y)` (lattice units). Nodes outside a bounded axis and
    /// nodes with `fluid[c] == false` are dropped; the rest are renormalised to sum to one.
    pub fn at(kernel: DeltaKernel, grid: &Grid, x: f64, y: f64, fluid: Option<&[bool]>) -> Self {
        let n = kernel.support();
        let (i0, wx) = kernel.axis_weights(x - 0.5);
        let (j0, wy) = kernel.axis_weights(y - 0.5);
        let wrap = |k: i64, len: usize, periodic: bool| -> Option<usize> {
            if periodic {
                Some(k.rem_euclid(len as i64) as usize)
            } else if k >= 0 && (k as usize) < len {
                Some(k as usize)
            } else {
                None
            }
        };
        let mut s = Stencil::default();
        let mut len = 0usize;
        let mut sum = 0.0;
        for b in 0..n {
            let Some(j) = wrap(j0 + b as i64, grid.ny, grid.periodic[1]) else {
                continue;
            };
            for a in 0..n {
                let Some(i) = wrap(i0 + a as i64, grid.nx, grid.periodic[0]) else {
                    continue;
                };
                let c = i + grid.nx * j;
                if fluid.is_some_and(|m| !m[c]) {
                    continue;
                }
                let w = wx[a] * wy[b];
                if w == 0.0 {
                    continue;
                }
                s.cells[len] = c as u32;
                s.weights[len] = w;
                sum += w;
                len += 1;
            }
        }
        if sum > 0.0 {
            let inv = 1.0 / sum;
            for w in &mut s.weights[..len] {
                *w *= inv;
            }
            s.len = len as u8;
        }
        s
    }

    /// The entries in use: `(cell, weight)` pairs.
    #[inline]
    pub fn entries(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.cells
            .iter()
            .zip(self.weights.iter())
            .take(self.len as usize)
            .map(|(&c, &w)| (c as usize, w))
    }

    /// Σ_c w_c `field[c]`.
    #[inline]
    pub fn interpolate(&self, field: &[f64]) -> f64 {
        self.entries().map(|(c, w)| w * field[c]).sum()
    }
}

/// The stencils of a set of markers, with the band lists that make spreading parallel.
///
/// Stored flat, `support²` entries per marker (9 for the Roma kernel, 16 for Peskin's), so that
/// the passes stream through as few bytes as the kernel needs.
#[derive(Clone, Debug)]
pub struct Stencils {
    grid: Grid,
    stride: usize,
    cells: Vec<u32>,
    weights: Vec<f64>,
    lens: Vec<u8>,
    /// For each band of rows, the markers whose stencil reaches into it, in marker order.
    bands: Vec<Vec<u32>>,
}

impl Stencils {
    /// Empty stencils for `grid`.
    pub fn new(grid: Grid) -> Self {
        Stencils {
            grid,
            stride: MAX_NODES,
            cells: Vec::new(),
            weights: Vec::new(),
            lens: Vec::new(),
            bands: vec![Vec::new(); grid.ny.div_ceil(BAND_ROWS)],
        }
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The number of markers.
    pub fn len(&self) -> usize {
        self.lens.len()
    }

    /// True when there are no markers.
    pub fn is_empty(&self) -> bool {
        self.lens.is_empty()
    }

    /// How many nodes marker `k` touches (0 when it sees no fluid node).
    pub fn nodes(&self, k: usize) -> usize {
        self.lens[k] as usize
    }

    /// The `(cell, weight)` pairs of marker `k`.
    #[inline]
    pub fn entries(&self, k: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let start = k * self.stride;
        let end = start + self.lens[k] as usize;
        self.cells[start..end]
            .iter()
            .zip(&self.weights[start..end])
            .map(|(&c, &w)| (c as usize, w))
    }

    /// Rebuilds the stencils for markers at `(xs[k], ys[k])`. Reuses its buffers: no allocation
    /// once the marker count and band lists have reached their size.
    pub fn build(&mut self, kernel: DeltaKernel, xs: &[f64], ys: &[f64], fluid: Option<&[bool]>) {
        let grid = self.grid;
        let stride = kernel.support() * kernel.support();
        let n = xs.len();
        self.stride = stride;
        self.cells.resize(n * stride, 0);
        self.weights.resize(n * stride, 0.0);
        self.lens.resize(n, 0);
        self.cells
            .par_chunks_mut(stride)
            .zip(self.weights.par_chunks_mut(stride))
            .zip(self.lens.par_iter_mut())
            .zip(xs.par_iter().zip(ys.par_iter()))
            .with_min_len(256)
            .for_each(|(((cells, weights), len), (&x, &y))| {
                let s = Stencil::at(kernel, &grid, x, y, fluid);
                let l = s.len as usize;
                cells[..l].copy_from_slice(&s.cells[..l]);
                weights[..l].copy_from_slice(&s.weights[..l]);
                *len = s.len;
            });
        for b in &mut self.bands {
            b.clear();
        }
        let chunk = grid.nx * BAND_ROWS;
        for k in 0..n {
            let mut seen = [usize::MAX; 4];
            let mut n_seen = 0;
            let start = k * stride;
            for &c in &self.cells[start..start + self.lens[k] as usize] {
                let band = c as usize / chunk;
                if !seen[..n_seen].contains(&band) {
                    if n_seen < seen.len() {
                        seen[n_seen] = band;
                        n_seen += 1;
                    }
                    self.bands[band].push(k as u32);
                }
            }
        }
    }

    #[inline]
    fn chunks(&self) -> impl IndexedParallelIterator<Item = (&[u32], &[f64], &u8)> {
        self.cells
            .par_chunks(self.stride)
            .zip(self.weights.par_chunks(self.stride))
            .zip(self.lens.par_iter())
            .map(|((c, w), l)| (c, w, l))
    }

    /// Interpolates `field` at every marker into `out` (parallel over markers).
    pub fn interpolate(&self, field: &[f64], out: &mut [f64]) {
        out.par_iter_mut()
            .zip(self.chunks())
            .with_min_len(256)
            .for_each(|(o, (cells, weights, &len))| {
                let len = len as usize;
                *o = cells[..len]
                    .iter()
                    .zip(&weights[..len])
                    .map(|(&c, &w)| w * field[c as usize])
                    .sum();
            });
    }

    /// Interpolates a vector field (two components) at every marker.
    pub fn interpolate2(&self, fx: &[f64], fy: &[f64], outx: &mut [f64], outy: &mut [f64]) {
        outx.par_iter_mut()
            .zip(outy.par_iter_mut())
            .zip(self.chunks())
            .with_min_len(256)
            .for_each(|((ox, oy), (cells, weights, &len))| {
                let len = len as usize;
                let (mut a, mut b) = (0.0, 0.0);
                for (&c, &w) in cells[..len].iter().zip(&weights[..len]) {
                    let c = c as usize;
                    a += w * fx[c];
                    b += w * fy[c];
                }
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
        let [f0, f1, f2] = fields;
        out0.par_iter_mut()
            .zip(out1.par_iter_mut())
            .zip(out2.par_iter_mut())
            .zip(self.chunks())
            .with_min_len(256)
            .for_each(|(((o0, o1), o2), (cells, weights, &len))| {
                let len = len as usize;
                let (mut a, mut b, mut c2) = (0.0, 0.0, 0.0);
                for (&c, &w) in cells[..len].iter().zip(&weights[..len]) {
                    let c = c as usize;
                    a += w * f0[c];
                    b += w * f1[c];
                    c2 += w * f2[c];
                }
                *o0 = a;
                *o1 = b;
                *o2 = c2;
            });
    }

    /// Adds the spread of the marker values `(vx, vy)` to `(outx, outy)`:
    /// out_c += Σ_k w_kc v_k. Fold Δs_k (and any density) into `v` before calling.
    pub fn spread2(&self, vx: &[f64], vy: &[f64], outx: &mut [f64], outy: &mut [f64]) {
        self.for_each_band([outx, outy], |out, local, k, w, _| {
            out[0][local] += w * vx[k];
            out[1][local] += w * vy[k];
        });
    }

    /// Runs `f(band_slices, local_cell, marker, weight, global_cell)` for every stencil entry,
    /// in parallel over bands of rows, each band owning its rows of the `N` target fields. Within
    /// a band the markers come in increasing order, so each cell sees its contributions in the
    /// same order for any thread count.
    pub fn for_each_band<const N: usize, F>(&self, targets: [&mut [f64]; N], f: F)
    where
        F: Fn(&mut [&mut [f64]; N], usize, usize, f64, usize) + Sync,
    {
        let chunk = self.grid.nx * BAND_ROWS;
        let mut iters = targets.map(|t| t.chunks_mut(chunk));
        let mut bands: Vec<[&mut [f64]; N]> = Vec::with_capacity(self.bands.len());
        for _ in 0..self.bands.len() {
            bands.push(std::array::from_fn(|i| {
                iters[i].next().expect("one chunk per band")
            }));
        }
        bands
            .into_par_iter()
            .zip(self.bands.par_iter())
            .enumerate()
            .for_each(|(b, (mut slices, list))| {
                let lo = b * chunk;
                let hi = lo + slices[0].len();
                for &k in list {
                    for (c, w) in self.entries(k as usize) {
                        if c >= lo && c < hi {
                            f(&mut slices, c - lo, k as usize, w, c);
                        }
                    }
                }
            });
    }
}
