//! Spreading (markers → grid): one marker's runs, the parallel traversal by bands of rows, and
//! the run operations (spreading, the last pass's velocity and force, clearing).

use super::{BAND_ROWS, SEPARABLE, Stencils};
use rayon::prelude::*;

impl Stencils {
    /// Runs `op` on marker `k`'s runs of nodes, on targets that start at cell `offset` (a
    /// slice of rows that holds the whole stencil).
    #[inline]
    pub(crate) fn spread_in<const N: usize, O: RunOp<N>>(
        &self,
        k: usize,
        targets: &mut [&mut [f64]; N],
        offset: usize,
        op: &O,
    ) {
        match self.support {
            2 => self.spread_in_s::<N, 2, O>(k, targets, offset, op),
            3 => self.spread_in_s::<N, 3, O>(k, targets, offset, op),
            _ => self.spread_in_s::<N, 4, O>(k, targets, offset, op),
        }
    }

    #[inline(always)]
    fn spread_in_s<const N: usize, const S: usize, O: RunOp<N>>(
        &self,
        k: usize,
        targets: &mut [&mut [f64]; N],
        offset: usize,
        op: &O,
    ) {
        match self.general[k] {
            SEPARABLE => {
                let nx = self.grid.nx;
                let base = self.base[k] as usize;
                let wx: &[f64; S] = self.wx[k * S..k * S + S].try_into().expect("S weights");
                let wy: &[f64; S] = self.wy[k * S..k * S + S].try_into().expect("S weights");
                for (b, &wyb) in wy.iter().enumerate() {
                    let global = base + b * nx;
                    let w: [f64; S] = std::array::from_fn(|a| wx[a] * wyb);
                    op.run(targets, global - offset, global, k, &w);
                }
            }
            g => {
                let start = g as usize * S * S;
                let len = self.g_lens[g as usize] as usize;
                for (&c, &w) in self.g_cells[start..start + len]
                    .iter()
                    .zip(&self.g_weights[start..start + len])
                {
                    let c = c as usize;
                    op.run(targets, c - offset, c, k, &[w]);
                }
            }
        }
    }

    /// Adds the spread of the marker values `(vx, vy)` to `(outx, outy)`:
    /// out_c += Σ_k w_kc v_k. Fold Δs_k (and any density) into `v` before calling.
    pub fn spread2(&self, vx: &[f64], vy: &[f64], outx: &mut [f64], outy: &mut [f64]) {
        self.for_each_run([outx, outy], &Spread2 { vx, vy });
    }

    /// One traversal for the last forcing pass: adds the spread of `(sx, sy)` to the velocity
    /// `(ux, uy)` and 2 ρ_c times the spread of `(gx, gy)` to the force density `(fx, fy)`:
    /// u_c += Σ_k w_kc s_k, f_c += 2 ρ_c Σ_k w_kc g_k.
    #[allow(clippy::too_many_arguments)] // two marker vectors, the density and four outputs
    pub fn spread_velocity_and_force(
        &self,
        (sx, sy): (&[f64], &[f64]),
        (gx, gy): (&[f64], &[f64]),
        rho: &[f64],
        ux: &mut [f64],
        uy: &mut [f64],
        fx: &mut [f64],
        fy: &mut [f64],
    ) {
        self.for_each_run(
            [ux, uy, fx, fy],
            &SpreadVelocityForce {
                sx,
                sy,
                gx,
                gy,
                rho,
            },
        );
    }

    /// Zeroes `(outx, outy)` on every node the stencils touch (a cost that scales with the
    /// markers, not the grid).
    ///
    /// Sequential, marker after marker: zeroing is idempotent, so the order does not matter,
    /// and it needs no band lists.
    pub fn clear2(&self, outx: &mut [f64], outy: &mut [f64]) {
        let mut targets = [outx, outy];
        for k in 0..self.len() {
            self.spread_in(k, &mut targets, 0, &Clear);
        }
    }

    /// Runs `f(band_slices, local_cell, marker, weight, global_cell)` for every stencil entry,
    /// in parallel over bands of rows, each band owning its rows of the `N` target fields. Within
    /// a band the markers come in increasing order, so each cell sees its contributions in the
    /// same order for any thread count.
    pub fn for_each_band<const N: usize, F>(&self, targets: [&mut [f64]; N], f: F)
    where
        F: Fn(&mut [&mut [f64]; N], usize, usize, f64, usize) + Sync,
    {
        self.for_each_run(targets, &PerEntry(f));
    }

    /// Runs `op` on every run of contiguous stencil nodes that falls in a band: a row of a
    /// separable stencil (`support` nodes), or one node of a general stencil. Parallel over
    /// bands, each owning its rows of the `N` targets, markers in increasing order within a band.
    pub fn for_each_run<const N: usize, O: RunOp<N>>(&self, targets: [&mut [f64]; N], op: &O) {
        match self.support {
            2 => self.for_each_run_s::<N, 2, O>(targets, op),
            3 => self.for_each_run_s::<N, 3, O>(targets, op),
            _ => self.for_each_run_s::<N, 4, O>(targets, op),
        }
    }

    fn for_each_run_s<const N: usize, const S: usize, O: RunOp<N>>(
        &self,
        targets: [&mut [f64]; N],
        op: &O,
    ) {
        let nx = self.grid.nx;
        let chunk = nx * BAND_ROWS;
        let lists = self.bands();
        let bands = lists.start.len() - 1;
        let mut iters = targets.map(|t| t.chunks_mut(chunk));
        let mut slices: Vec<[&mut [f64]; N]> = Vec::with_capacity(bands);
        for _ in 0..bands {
            slices.push(std::array::from_fn(|i| {
                iters[i].next().expect("one chunk per band")
            }));
        }
        slices
            .into_par_iter()
            .enumerate()
            .for_each(|(band, mut out)| {
                let lo = band * chunk;
                let hi = lo + out[0].len();
                let row_lo = band * BAND_ROWS;
                let row_hi = row_lo + (hi - lo) / nx;
                let list =
                    &lists.markers[lists.start[band] as usize..lists.start[band + 1] as usize];
                for &k in list {
                    let k = k as usize;
                    match self.general[k] {
                        SEPARABLE => {
                            let base = self.base[k] as usize;
                            let j0 = self.row[k] as usize;
                            let wx: &[f64; S] =
                                self.wx[k * S..k * S + S].try_into().expect("S weights");
                            let wy: &[f64; S] =
                                self.wy[k * S..k * S + S].try_into().expect("S weights");
                            for (b, &wyb) in wy.iter().enumerate() {
                                let j = j0 + b;
                                if j < row_lo || j >= row_hi {
                                    continue;
                                }
                                let global = base + b * nx;
                                let w: [f64; S] = std::array::from_fn(|a| wx[a] * wyb);
                                op.run(&mut out, global - lo, global, k, &w);
                            }
                        }
                        g => {
                            let start = g as usize * S * S;
                            let len = self.g_lens[g as usize] as usize;
                            let cells = &self.g_cells[start..start + len];
                            let weights = &self.g_weights[start..start + len];
                            for (&c, &w) in cells.iter().zip(weights) {
                                let c = c as usize;
                                if c >= lo && c < hi {
                                    op.run(&mut out, c - lo, c, k, &[w]);
                                }
                            }
                        }
                    }
                }
            });
    }
}

/// An operation on a run of `L` contiguous nodes of `N` band-owned target fields, for
/// [`Stencils::for_each_run`]: `local` is the run's first cell within the band's slices,
/// `global` its flat cell index, `k` the marker and `w` the run's weights. Generic over `L` so
/// that each run length (a stencil row, or one node) gets its own unrolled loop.
pub trait RunOp<const N: usize>: Sync {
    /// Applies the operation to one run.
    fn run<const L: usize>(
        &self,
        out: &mut [&mut [f64]; N],
        local: usize,
        global: usize,
        k: usize,
        w: &[f64; L],
    );
}

/// The run of `L` cells starting at `at`, as a fixed-size array (one bounds check per run).
#[inline(always)]
fn run_of<const L: usize>(field: &mut [f64], at: usize) -> &mut [f64; L] {
    (&mut field[at..at + L]).try_into().expect("L cells")
}

pub(crate) struct Spread2<'a> {
    pub(crate) vx: &'a [f64],
    pub(crate) vy: &'a [f64],
}

impl RunOp<2> for Spread2<'_> {
    #[inline(always)]
    fn run<const L: usize>(
        &self,
        out: &mut [&mut [f64]; 2],
        local: usize,
        _: usize,
        k: usize,
        w: &[f64; L],
    ) {
        let (a, b) = (self.vx[k], self.vy[k]);
        let ox = run_of::<L>(out[0], local);
        for m in 0..L {
            ox[m] += w[m] * a;
        }
        let oy = run_of::<L>(out[1], local);
        for m in 0..L {
            oy[m] += w[m] * b;
        }
    }
}

pub(crate) struct SpreadVelocityForce<'a> {
    pub(crate) sx: &'a [f64],
    pub(crate) sy: &'a [f64],
    pub(crate) gx: &'a [f64],
    pub(crate) gy: &'a [f64],
    pub(crate) rho: &'a [f64],
}

impl RunOp<4> for SpreadVelocityForce<'_> {
    #[inline(always)]
    fn run<const L: usize>(
        &self,
        out: &mut [&mut [f64]; 4],
        local: usize,
        global: usize,
        k: usize,
        w: &[f64; L],
    ) {
        let rho: &[f64; L] = self.rho[global..global + L].try_into().expect("L cells");
        let (a, b) = (self.sx[k], self.sy[k]);
        let (c, d) = (self.gx[k], self.gy[k]);
        let ux = run_of::<L>(out[0], local);
        for m in 0..L {
            ux[m] += w[m] * a;
        }
        let uy = run_of::<L>(out[1], local);
        for m in 0..L {
            uy[m] += w[m] * b;
        }
        let fx = run_of::<L>(out[2], local);
        for m in 0..L {
            fx[m] += 2.0 * rho[m] * (w[m] * c);
        }
        let fy = run_of::<L>(out[3], local);
        for m in 0..L {
            fy[m] += 2.0 * rho[m] * (w[m] * d);
        }
    }
}

struct Clear;

impl RunOp<2> for Clear {
    #[inline(always)]
    fn run<const L: usize>(
        &self,
        out: &mut [&mut [f64]; 2],
        local: usize,
        _: usize,
        _: usize,
        _: &[f64; L],
    ) {
        run_of::<L>(out[0], local).fill(0.0);
        run_of::<L>(out[1], local).fill(0.0);
    }
}

/// Adapts a per-entry closure (the public [`Stencils::for_each_band`]) to [`RunOp`].
struct PerEntry<F>(F);

impl<const N: usize, F> RunOp<N> for PerEntry<F>
where
    F: Fn(&mut [&mut [f64]; N], usize, usize, f64, usize) + Sync,
{
    #[inline(always)]
    fn run<const L: usize>(
        &self,
        out: &mut [&mut [f64]; N],
        local: usize,
        global: usize,
        k: usize,
        w: &[f64; L],
    ) {
        for (m, &wm) in w.iter().enumerate() {
            (self.0)(out, local + m, k, wm, global + m);
        }
    }
}
