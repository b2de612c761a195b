//! The passes task by task: the even tasks in parallel, then the odd ones, then the tall
//! clusters (module docs of [`super`]), and the passes of one task with the kernel's support
//! fixed.

use super::{ClusterScratch, TASK_ROWS, cut};
use crate::field::FluidViewMut;
use crate::stencil::RunOp;
use rayon::prelude::*;

/// One task: a range of rows it owns and its markers.
pub(super) struct Task<'a> {
    offset: usize,
    fields: [&'a mut [f64]; 4],
    /// The density from cell `offset` on.
    rho: &'a [f64],
    order: &'a [u32],
    ux: &'a mut [f64],
    uy: &'a mut [f64],
    gx: &'a mut [f64],
    gy: &'a mut [f64],
    /// Outputs of the first interpolation: ρ and the slip U − u* at each marker.
    rho_m: &'a mut [f64],
    s0x: &'a mut [f64],
    s0y: &'a mut [f64],
}

/// Spreads one marker's slip into u (and, in the last pass, 2 ρ times its strength into f).
struct OneMarker<'a> {
    s: [f64; 2],
    g: [f64; 2],
    force: bool,
    rho: &'a [f64],
}

impl RunOp<4> for OneMarker<'_> {
    #[inline(always)]
    fn run<const L: usize>(
        &self,
        out: &mut [&mut [f64]; 4],
        local: usize,
        global: usize,
        _: usize,
        w: &[f64; L],
    ) {
        let [a, b] = self.s;
        let [c, d] = self.g;
        let [ux, uy, fx, fy] = out;
        let ux: &mut [f64; L] = (&mut ux[local..local + L]).try_into().expect("L cells");
        for m in 0..L {
            ux[m] += w[m] * a;
        }
        let uy: &mut [f64; L] = (&mut uy[local..local + L]).try_into().expect("L cells");
        for m in 0..L {
            uy[m] += w[m] * b;
        }
        if self.force {
            let rho: &[f64; L] = self.rho[global..global + L].try_into().expect("L cells");
            let fx: &mut [f64; L] = (&mut fx[local..local + L]).try_into().expect("L cells");
            for m in 0..L {
                fx[m] += 2.0 * rho[m] * (w[m] * c);
            }
            let fy: &mut [f64; L] = (&mut fy[local..local + L]).try_into().expect("L cells");
            for m in 0..L {
                fy[m] += 2.0 * rho[m] * (w[m] * d);
            }
        }
    }
}

/// Runs the passes task by task on the split in `cs` (module docs).
#[allow(clippy::too_many_arguments)] // the split, the markers, the fields and the task layout
pub(super) fn passes_on_split(
    cs: &mut ClusterScratch,
    markers: &crate::markers::Markers,
    stencils: &crate::stencil::Stencils,
    view: &mut FluidViewMut<'_>,
    count: usize,
    (nx, ny): (usize, usize),
    tasks: usize,
    slot: &dyn Fn(usize) -> usize,
) {
    let rho = view.density;
    let support = stencils.support();
    let run_task = |task: Task<'_>| match support {
        2 => run_task_s::<2>(task, markers, stencils, rho, nx, count),
        3 => run_task_s::<3>(task, markers, stencils, rho, nx, count),
        _ => run_task_s::<4>(task, markers, stencils, rho, nx, count),
    };
    // The even tasks, then the odd ones, in parallel; each owns rows [t H, (t + 2) H).
    for phase in 0..2 {
        let mut list: Vec<Task<'_>> = Vec::with_capacity(tasks.div_ceil(2));
        let [mut fux, mut fuy, mut ffx, mut ffy] =
            [&mut *view.ux, &mut *view.uy, &mut *view.fx, &mut *view.fy];
        let first = if phase == 0 { 0 } else { tasks.div_ceil(2) };
        let range_all =
            cs.ranges[first].start..cs.ranges[first + (tasks - phase).div_ceil(2)].start;
        let mut order = &cs.order[range_all.clone()];
        let (mut ux, mut uy, mut gx_o, mut gy_o) = (
            &mut cs.ux[range_all.clone()],
            &mut cs.uy[range_all.clone()],
            &mut cs.gx[range_all.clone()],
            &mut cs.gy[range_all.clone()],
        );
        let (mut rho_o, mut s0x, mut s0y) = (
            &mut cs.rho_m[range_all.clone()],
            &mut cs.s0x[range_all.clone()],
            &mut cs.s0y[range_all.clone()],
        );
        let mut row = 0;
        for t in (phase..tasks).step_by(2) {
            let (r0, r1) = (t * TASK_ROWS, ((t + 2) * TASK_ROWS).min(ny));
            let skip = (r0 - row) * nx;
            let take = (r1 - r0) * nx;
            row = r1;
            let fields = [
                cut(&mut fux, skip, take),
                cut(&mut fuy, skip, take),
                cut(&mut ffx, skip, take),
                cut(&mut ffy, skip, take),
            ];
            let len = cs.ranges[slot(t)].len();
            let (o, orest) = order.split_at(len);
            order = orest;
            list.push(Task {
                offset: r0 * nx,
                fields,
                rho: &rho[r0 * nx..],
                order: o,
                ux: cut(&mut ux, 0, len),
                uy: cut(&mut uy, 0, len),
                gx: cut(&mut gx_o, 0, len),
                gy: cut(&mut gy_o, 0, len),
                rho_m: cut(&mut rho_o, 0, len),
                s0x: cut(&mut s0x, 0, len),
                s0y: cut(&mut s0y, 0, len),
            });
            if r1 == ny {
                break;
            }
        }
        list.into_par_iter().for_each(run_task);
    }
    // The tall clusters, one after the other, on the whole fields.
    let r = cs.ranges[tasks].clone();
    run_task(Task {
        offset: 0,
        fields: [&mut *view.ux, &mut *view.uy, &mut *view.fx, &mut *view.fy],
        rho,
        order: &cs.order[r.clone()],
        ux: &mut cs.ux[r.clone()],
        uy: &mut cs.uy[r.clone()],
        gx: &mut cs.gx[r.clone()],
        gy: &mut cs.gy[r.clone()],
        rho_m: &mut cs.rho_m[r.clone()],
        s0x: &mut cs.s0x[r.clone()],
        s0y: &mut cs.s0y[r],
    });
}

/// The passes of one task for a `S`-point kernel (the kernel's support fixed once per task).
/// Separable markers take the direct row loops of [`spread_separable`]; the others the general
/// [`OneMarker`] runs. The arithmetic per node is that of the pass-by-pass form, bit for bit
/// (`ρ (w (2 g))` equals `2 ρ (w g)` exactly: doubling is exact).
pub(super) fn run_task_s<const S: usize>(
    task: Task<'_>,
    markers: &crate::markers::Markers,
    stencils: &crate::stencil::Stencils,
    rho: &[f64],
    nx: usize,
    count: usize,
) {
    let Task {
        offset,
        mut fields,
        rho: rho_t,
        order,
        ux,
        uy,
        gx,
        gy,
        rho_m,
        s0x,
        s0y,
    } = task;
    // The first interpolation of ρ and u*: this task's cells are untouched so far (other
    // tasks' clusters touch other cells), so these are the values of a separate interpolation.
    {
        let (fux, fuy) = (&*fields[0], &*fields[1]);
        for (i, &k) in order.iter().enumerate() {
            let k = k as usize;
            let [r, a, b] = match stencils.separable::<S>(k) {
                Some((base, wx, wy)) => {
                    gather_sep::<S, 3>([rho_t, fux, fuy], base - offset, nx, wx, wy)
                }
                None => stencils.gather_in_s::<S, 3>(k, &[rho_t, fux, fuy], offset),
            };
            rho_m[i] = r;
            ux[i] = a;
            uy[i] = b;
            s0x[i] = markers.vx[k] - a;
            s0y[i] = markers.vy[k] - b;
        }
    }
    let gather_all = |fields: &[&mut [f64]; 4], ux: &mut [f64], uy: &mut [f64]| {
        let (fux, fuy) = (&*fields[0], &*fields[1]);
        for ((&k, ux), uy) in order.iter().zip(ux.iter_mut()).zip(uy.iter_mut()) {
            let k = k as usize;
            [*ux, *uy] = match stencils.separable::<S>(k) {
                Some((base, wx, wy)) => gather_sep::<S, 2>([fux, fuy], base - offset, nx, wx, wy),
                None => stencils.gather_in_s::<S, 2>(k, &[fux, fuy], offset),
            };
        }
    };
    for pass in 0..count {
        let last = pass + 1 == count;
        if pass > 0 {
            gather_all(&fields, ux, uy);
        }
        for (i, &k) in order.iter().enumerate() {
            let k = k as usize;
            let ds = markers.ds[k];
            let sx = (markers.vx[k] - ux[i]) * ds;
            let sy = (markers.vy[k] - uy[i]) * ds;
            gx[i] += sx;
            gy[i] += sy;
            match stencils.separable::<S>(k) {
                Some((base, wx, wy)) => {
                    let at = base - offset;
                    if last {
                        let g2 = [2.0 * gx[i], 2.0 * gy[i]];
                        spread_separable::<S, true>(
                            &mut fields,
                            at,
                            base,
                            nx,
                            wx,
                            wy,
                            [sx, sy],
                            g2,
                            rho,
                        );
                    } else {
                        spread_separable::<S, false>(
                            &mut fields,
                            at,
                            base,
                            nx,
                            wx,
                            wy,
                            [sx, sy],
                            [0.0; 2],
                            rho,
                        );
                    }
                }
                None => {
                    let op = OneMarker {
                        s: [sx, sy],
                        g: [gx[i], gy[i]],
                        force: last,
                        rho,
                    };
                    stencils.spread_in(k, &mut fields, offset, &op);
                }
            }
        }
    }
    gather_all(&fields, ux, uy);
}

/// Interpolates `N` fields at one separable marker whose first node is `at` in the fields'
/// slices: the sums of [`crate::stencil::Stencils`]' gather, in the same order (row by row,
/// Σ_a w_x(a) f(a, b), then w_y(b) times that), bit for bit.
#[inline(always)]
fn gather_sep<const S: usize, const N: usize>(
    fields: [&[f64]; N],
    at: usize,
    nx: usize,
    wx: &[f64; S],
    wy: &[f64; S],
) -> [f64; N] {
    let mut acc = [0.0; N];
    // One bounds check per field for the whole stencil; the rows are then at fixed offsets.
    let len = (S - 1) * nx + S;
    let spans: [&[f64]; N] = std::array::from_fn(|f| &fields[f][at..at + len]);
    for (r, &wyr) in wy.iter().enumerate() {
        let o = r * nx;
        for (f, span) in spans.iter().enumerate() {
            let row: &[f64; S] = span[o..o + S].try_into().expect("S cells");
            let mut sum = 0.0;
            for c in 0..S {
                sum += wx[c] * row[c];
            }
            acc[f] += wyr * sum;
        }
    }
    acc
}

/// Spreads one separable marker: u += w s on its `S` × `S` nodes and, with `FORCE`, f += ρ w g2
/// (g2 = 2 g). `at` is its first node in the task's slices, `global` the same in the grid.
#[allow(clippy::too_many_arguments)] // the fields, the stencil's place and weights, the values
#[inline(always)]
fn spread_separable<const S: usize, const FORCE: bool>(
    fields: &mut [&mut [f64]; 4],
    at: usize,
    global: usize,
    nx: usize,
    wx: &[f64; S],
    wy: &[f64; S],
    s: [f64; 2],
    g2: [f64; 2],
    rho: &[f64],
) {
    let [fux, fuy, ffx, ffy] = fields;
    // One bounds check per field for the whole stencil; the rows are then at fixed offsets.
    let len = (S - 1) * nx + S;
    let (ux, uy) = (&mut fux[at..at + len], &mut fuy[at..at + len]);
    for (b, &wyb) in wy.iter().enumerate() {
        let w: [f64; S] = std::array::from_fn(|a| wx[a] * wyb);
        let o = b * nx;
        let uxr: &mut [f64; S] = (&mut ux[o..o + S]).try_into().expect("S cells");
        for a in 0..S {
            uxr[a] += w[a] * s[0];
        }
        let uyr: &mut [f64; S] = (&mut uy[o..o + S]).try_into().expect("S cells");
        for a in 0..S {
            uyr[a] += w[a] * s[1];
        }
    }
    if FORCE {
        let rho = &rho[global..global + len];
        let (fx, fy) = (&mut ffx[at..at + len], &mut ffy[at..at + len]);
        for (b, &wyb) in wy.iter().enumerate() {
            let w: [f64; S] = std::array::from_fn(|a| wx[a] * wyb);
            let o = b * nx;
            let rho: &[f64; S] = rho[o..o + S].try_into().expect("S cells");
            let fxr: &mut [f64; S] = (&mut fx[o..o + S]).try_into().expect("S cells");
            for a in 0..S {
                fxr[a] += rho[a] * (w[a] * g2[0]);
            }
            let fyr: &mut [f64; S] = (&mut fy[o..o + S]).try_into().expect("S cells");
            for a in 0..S {
                fyr[a] += rho[a] * (w[a] * g2[1]);
            }
        }
    }
}
