//! Interpolation (grid → markers) and spreading (markers → grid), written as adjoints.
//!
//! Each marker k gets a [`Stencil`]: the cells c it touches and the weights w_kc = D(x_c − X_k)
//! h², clipped to fluid nodes (and to the grid along bounded axes) and renormalised so that
//! Σ_c w_kc = 1. Interpolation is (I u)_k = Σ_c w_kc u_c; spreading is (S F)_c = Σ_k w_kc F_k,
//! with the arc length Δs_k folded into F_k by the caller. With the same weights in both, S is
//! the transpose of I: ⟨I u, F⟩_markers = ⟨u, S F⟩_grid to round-off, near walls too.
//!
//! **Storage.** The 2D weight is the product φ(x) φ(y), so a marker whose stencil lies inside the
//! grid and on fluid nodes only (almost every marker) is stored *separably*: its first cell and
//! `support` weights per axis, each axis normalised to sum to one (48 bytes for the Roma kernel
//! instead of 9 indices and 9 weights). The weight of node (a, b) is w_x(a) w_y(b), computed on
//! the fly, the same product in interpolation and spreading. Only markers whose stencil is
//! clipped (a solid node, a bounded edge) or wraps around a periodic axis keep the general form
//! of [`Stencil::at`], in a side table. The stencils are built once per step and serve every pass,
//! the final interpolation and the next step's [`Stencils::clear2`].
//!
//! **Parallel spreading.** Spreading runs in parallel over bands of [`BAND_ROWS`] grid rows: each
//! band owns its rows of the output and adds the contributions of the markers that touch them, in
//! marker order, row by row (a separable marker's row is `support` contiguous cells). Every
//! cell therefore receives its sum in the same order whatever the number of threads, and the
//! result is bit-for-bit independent of the thread count. Cost scales with the number of markers
//! (and the number of bands), never with the whole lattice.

use crate::DeltaKernel;
use crate::field::Grid;
use rayon::prelude::*;
use std::sync::OnceLock;

mod interpolate;
mod spread;
pub use spread::RunOp;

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

/// Marks a separable stencil in `Stencils::general`.
const SEPARABLE: u32 = u32::MAX;

/// The stencils of a set of markers, with the band lists that make spreading parallel.
///
/// Separable markers (stencil inside the grid, all nodes fluid) store their first cell and the
/// per-axis weights; the others index a side table of general stencils (module docs).
#[derive(Clone, Debug)]
pub struct Stencils {
    grid: Grid,
    support: usize,
    /// First cell `i0 + nx j0` of a separable stencil (unused for a general one).
    base: Vec<u32>,
    /// First row j0 of a separable stencil.
    row: Vec<u32>,
    /// `support` weights along x per marker (separable markers).
    wx: Vec<f64>,
    /// `support` weights along y per marker.
    wy: Vec<f64>,
    /// [`SEPARABLE`], or the index of the marker's stencil in the general table.
    general: Vec<u32>,
    /// General stencils: cells and weights, `support²` per entry, and the count used.
    g_cells: Vec<u32>,
    g_weights: Vec<f64>,
    g_lens: Vec<u8>,
    /// Markers per band of rows, built on first use.
    bands: OnceLock<Bands>,
}

/// Markers per band of rows: band b holds `markers[start[b]..start[b + 1]]`, in marker order.
#[derive(Clone, Debug)]
struct Bands {
    start: Vec<u32>,
    markers: Vec<u32>,
}

impl Stencils {
    /// Empty stencils for `grid`.
    pub fn new(grid: Grid) -> Self {
        Stencils {
            grid,
            support: 4,
            base: Vec::new(),
            row: Vec::new(),
            wx: Vec::new(),
            wy: Vec::new(),
            general: Vec::new(),
            g_cells: Vec::new(),
            g_weights: Vec::new(),
            g_lens: Vec::new(),
            bands: OnceLock::new(),
        }
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The number of markers.
    pub fn len(&self) -> usize {
        self.general.len()
    }

    /// True when there are no markers.
    pub fn is_empty(&self) -> bool {
        self.general.is_empty()
    }

    /// How many markers have the general (clipped or wrapped) form; the rest are separable.
    pub fn general_count(&self) -> usize {
        self.g_lens.len()
    }

    /// How many nodes marker `k` touches (0 when it sees no fluid node).
    pub fn nodes(&self, k: usize) -> usize {
        match self.general[k] {
            SEPARABLE => self.support * self.support,
            g => self.g_lens[g as usize] as usize,
        }
    }

    /// The `(cell, weight)` pairs of marker `k` (for tests and diagnostics; the passes use
    /// faster paths with the same weights).
    pub fn entries(&self, k: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let mut cells = [0usize; MAX_NODES];
        let mut weights = [0.0; MAX_NODES];
        let mut len = 0;
        match self.general[k] {
            SEPARABLE => {
                let s = self.support;
                let base = self.base[k] as usize;
                for b in 0..s {
                    for a in 0..s {
                        cells[len] = base + a + b * self.grid.nx;
                        weights[len] = self.wx[k * s + a] * self.wy[k * s + b];
                        len += 1;
                    }
                }
            }
            g => {
                let start = g as usize * self.support * self.support;
                len = self.g_lens[g as usize] as usize;
                for m in 0..len {
                    cells[m] = self.g_cells[start + m] as usize;
                    weights[m] = self.g_weights[start + m];
                }
            }
        }
        (0..len).map(move |m| (cells[m], weights[m]))
    }

    /// Rebuilds the stencils for markers at `(xs[k], ys[k])`. Reuses its buffers: no allocation
    /// once the marker count and the general table have reached their size.
    pub fn build(&mut self, kernel: DeltaKernel, xs: &[f64], ys: &[f64], fluid: Option<&[bool]>) {
        match kernel.support() {
            2 => self.build_s::<2>(kernel, xs, ys, fluid),
            3 => self.build_s::<3>(kernel, xs, ys, fluid),
            _ => self.build_s::<4>(kernel, xs, ys, fluid),
        }
    }

    fn build_s<const S: usize>(
        &mut self,
        kernel: DeltaKernel,
        xs: &[f64],
        ys: &[f64],
        fluid: Option<&[bool]>,
    ) {
        let grid = self.grid;
        let n = xs.len();
        self.support = S;
        self.base.resize(n, 0);
        self.row.resize(n, 0);
        self.wx.resize(n * S, 0.0);
        self.wy.resize(n * S, 0.0);
        self.general.resize(n, SEPARABLE);
        let (nx, ny) = (grid.nx as i64, grid.ny as i64);
        // Pass 1, parallel over markers: the separable form where it applies.
        self.base
            .par_iter_mut()
            .zip(self.row.par_iter_mut())
            .zip(self.wx.par_chunks_exact_mut(S))
            .zip(self.wy.par_chunks_exact_mut(S))
            .zip(self.general.par_iter_mut())
            .zip(xs.par_iter().zip(ys.par_iter()))
            .with_min_len(512)
            .for_each(|(((((base, row), wx), wy), general), (&x, &y))| {
                let (i0, ax) = kernel.axis_weights(x - 0.5);
                let (j0, ay) = kernel.axis_weights(y - 0.5);
                let inside = i0 >= 0 && i0 + S as i64 <= nx && j0 >= 0 && j0 + S as i64 <= ny;
                let c0 = (i0 + nx * j0) as usize;
                let all_fluid = inside
                    && fluid.is_none_or(|m| {
                        (0..S).all(|b| {
                            let start = c0 + b * grid.nx;
                            m[start..start + S].iter().all(|&f| f)
                        })
                    });
                let (sx, sy): (f64, f64) = (ax[..S].iter().sum(), ay[..S].iter().sum());
                if all_fluid && sx > 0.0 && sy > 0.0 {
                    let (ix, iy) = (1.0 / sx, 1.0 / sy);
                    for a in 0..S {
                        wx[a] = ax[a] * ix;
                        wy[a] = ay[a] * iy;
                    }
                    *base = c0 as u32;
                    *row = j0 as u32;
                    *general = SEPARABLE;
                } else {
                    *general = 0;
                }
            });
        // Pass 2, sequential and rare: the general form for the clipped or wrapped markers.
        self.g_cells.clear();
        self.g_weights.clear();
        self.g_lens.clear();
        for k in 0..n {
            if self.general[k] == SEPARABLE {
                continue;
            }
            let s = Stencil::at(kernel, &grid, xs[k], ys[k], fluid);
            let l = s.len as usize;
            self.general[k] = self.g_lens.len() as u32;
            self.g_lens.push(s.len);
            self.g_cells.extend_from_slice(&s.cells[..S * S]);
            self.g_weights.extend_from_slice(&s.weights[..S * S]);
            debug_assert!(l <= S * S);
        }
        // The band lists are built on first use (parallel spreading); the capped passes and
        // clearing do without them.
        self.bands = OnceLock::new();
    }

    /// The band lists, built on first use after [`Stencils::build`].
    fn bands(&self) -> &Bands {
        self.bands.get_or_init(|| match self.support {
            2 => self.build_bands::<2>(),
            3 => self.build_bands::<3>(),
            _ => self.build_bands::<4>(),
        })
    }

    /// Band lists by counting: markers in increasing order within each band.
    fn build_bands<const S: usize>(&self) -> Bands {
        let n = self.len();
        let bands = self.grid.ny.div_ceil(BAND_ROWS);
        let mut start = vec![0u32; bands + 1];
        for k in 0..n {
            self.for_bands::<S>(k, |b| start[b + 1] += 1);
        }
        for b in 0..bands {
            start[b + 1] += start[b];
        }
        let mut markers = vec![0u32; start[bands] as usize];
        let mut fill = start[..bands].to_vec();
        for k in 0..n {
            self.for_bands::<S>(k, |b| {
                markers[fill[b] as usize] = k as u32;
                fill[b] += 1;
            });
        }
        Bands { start, markers }
    }

    /// Calls `f(band)` once for each band of rows that marker `k`'s stencil reaches into.
    #[inline(always)]
    fn for_bands<const S: usize>(&self, k: usize, mut f: impl FnMut(usize)) {
        match self.general[k] {
            SEPARABLE => {
                let j0 = self.row[k] as usize;
                let (lo, hi) = (j0 / BAND_ROWS, (j0 + S - 1) / BAND_ROWS);
                f(lo);
                if hi != lo {
                    f(hi);
                }
            }
            g => {
                let chunk = self.grid.nx * BAND_ROWS;
                let start = g as usize * S * S;
                let len = self.g_lens[g as usize] as usize;
                let mut seen = [usize::MAX; 4];
                let mut n_seen = 0;
                for &c in &self.g_cells[start..start + len] {
                    let band = c as usize / chunk;
                    if !seen[..n_seen].contains(&band) && n_seen < seen.len() {
                        seen[n_seen] = band;
                        n_seen += 1;
                        f(band);
                    }
                }
            }
        }
    }

    /// The kernel's support (nodes per axis) of the stencils built last.
    #[inline]
    pub(crate) fn support(&self) -> usize {
        self.support
    }

    /// Marker `k`'s first node and per-axis weights when its stencil is separable (`S` must be
    /// the support); `None` for a general stencil.
    #[inline(always)]
    pub(crate) fn separable<const S: usize>(
        &self,
        k: usize,
    ) -> Option<(usize, &[f64; S], &[f64; S])> {
        if self.general[k] != SEPARABLE {
            return None;
        }
        let wx: &[f64; S] = self.wx[k * S..k * S + S].try_into().expect("S weights");
        let wy: &[f64; S] = self.wy[k * S..k * S + S].try_into().expect("S weights");
        Some((self.base[k] as usize, wx, wy))
    }

    /// The union of [`Stencils::marker_box`] over the markers in `range` (a body's): the same
    /// box, without a division per separable marker.
    pub(crate) fn range_box(&self, range: std::ops::Range<usize>) -> Option<[usize; 4]> {
        let nx = self.grid.nx;
        let s = self.support;
        let (mut i_lo, mut i_hi, mut j_lo, mut j_hi) = (usize::MAX, 0, usize::MAX, 0);
        let mut any = false;
        for k in range {
            let b = if self.general[k] == SEPARABLE {
                let j0 = self.row[k] as usize;
                let i0 = self.base[k] as usize - j0 * nx;
                [i0, i0 + s - 1, j0, j0 + s - 1]
            } else {
                match self.marker_box(k) {
                    Some(b) => b,
                    None => continue,
                }
            };
            any = true;
            i_lo = i_lo.min(b[0]);
            i_hi = i_hi.max(b[1]);
            j_lo = j_lo.min(b[2]);
            j_hi = j_hi.max(b[3]);
        }
        any.then_some([i_lo, i_hi, j_lo, j_hi])
    }

    /// The rows and columns marker `k`'s stencil touches, inclusive:
    /// `(i_lo, i_hi, j_lo, j_hi)`; `None` when it touches no node.
    pub(crate) fn marker_box(&self, k: usize) -> Option<[usize; 4]> {
        let nx = self.grid.nx;
        match self.general[k] {
            SEPARABLE => {
                let s = self.support;
                let (i0, j0) = (self.base[k] as usize % nx, self.row[k] as usize);
                Some([i0, i0 + s - 1, j0, j0 + s - 1])
            }
            g => {
                let start = g as usize * self.support * self.support;
                let len = self.g_lens[g as usize] as usize;
                let cells = &self.g_cells[start..start + len];
                cells.iter().fold(None, |acc, &c| {
                    let (i, j) = (c as usize % nx, c as usize / nx);
                    Some(match acc {
                        None => [i, i, j, j],
                        Some([a, b, c2, d]) => [a.min(i), b.max(i), c2.min(j), d.max(j)],
                    })
                })
            }
        }
    }
}
