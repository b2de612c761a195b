//! Solid fractions of disks on the lattice, for the partially saturated cells of
//! [`ebullition_lbm::solids`].
//!
//! A disk of radius r (lattice units) covers cell (i, j), the square [i, i + 1] × [j, j + 1], by
//! the exact area of their intersection, so the fractions of a disk add up to πr² to round-off.
//! The cover takes it as the cell clipped against the disk, a polygon plus circular segments
//! summed from a power series (`cell_area`, no trigonometry); [`disk_cell_area`] is the same
//! area as the disk's chord length integrated in closed form over the cell's width, the
//! reference it is tested against and its fallback for tiny disks. Only the rows and chords a
//! disk reaches are visited, so a moving disk changes only the cells near it. Where disks overlap a cell their fractions are scaled down to add up
//! to 1. The velocity a covered cell sees is the rigid motion u_s = U + ω × (x − X) of the disk
//! that covers it, at the cell centre.

use ebullition_lbm::{Lattice, LbmError, Overlap, SolidEntry, SolidRows, SolidWeighting};
use rayon::prelude::*;

mod cell_area;

/// A disk on the lattice (lattice units: cells, cells per step, radians per step).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LatticeDisk {
    /// Centre (x, y).
    pub centre: [f64; 2],
    /// Radius (> 0).
    pub radius: f64,
    /// Velocity of the centre.
    pub velocity: [f64; 2],
    /// Angular velocity (counter-clockwise).
    pub spin: f64,
}

impl LatticeDisk {
    /// The (unwrapped) rows `j0..j1` the disk reaches, `None` for a disk with a radius that is
    /// not positive and finite or a centre that is not finite.
    pub(crate) fn rows(&self) -> Option<(i64, i64)> {
        let ok = self.radius > 0.0
            && self.radius.is_finite()
            && self.centre.iter().all(|c| c.is_finite());
        ok.then(|| {
            (
                (self.centre[1] - self.radius).floor() as i64,
                (self.centre[1] + self.radius).ceil() as i64,
            )
        })
    }

    /// The chord's half-widths over (unwrapped) row `j`: cells within `s_in` of the centre's
    /// abscissa are covered whole, cells beyond `s_out` not at all.
    pub(crate) fn chord(&self, j: i64) -> (f64, f64) {
        let (cy, r) = (self.centre[1], self.radius);
        let (y0, y1) = (j as f64 - cy, j as f64 + 1.0 - cy);
        let half = |y: f64| ((r - y) * (r + y)).max(0.0).sqrt();
        let s_in = half(y0.abs().max(y1.abs()).min(r));
        let s_out = if y0 <= 0.0 && y1 >= 0.0 {
            r
        } else {
            half(y0.abs().min(y1.abs()).min(r))
        };
        (s_in, s_out)
    }
}

/// ∫ₚ^q √(r² − s²) ds from the half-widths w_p = √(r² − p²), w_q = √(r² − q²):
/// H(q) − H(p) with H(t) = ½ (t w + r² atan2(t, w)), the difference of the two angles taken as
/// one atan2 of its sine and cosine (one per interval, not two). The half-widths are
/// √((r − t)(r + t)) and the angles atan2, not asin(t/r): asin is ill-conditioned next to ±1,
/// where one rounding of t/r moves it by 1e-8, while this form stays exact to round-off up to the
/// disk's edge.
/// For p ≤ q the angle lies in [0, π]; a −π (the whole chord, from a signed zero) is taken as π.
fn chord_between(p: f64, wp: f64, q: f64, wq: f64, r: f64) -> f64 {
    let mut angle = (q * wp - p * wq).atan2(wq * wp + q * p);
    if angle < 0.0 {
        angle += std::f64::consts::TAU;
    }
    0.5 * (q * wq - p * wp + r * r * angle)
}

/// The exact area of the disk of radius `r` centred at the origin inside the rectangle
/// [x0, x1] × [y0, y1] (x0 ≤ x1, y0 ≤ y1).
///
/// The vertical chord at abscissa x is [−s(x), s(x)] with s = √(r² − x²); its part inside the
/// rectangle is [max(y0, −s), min(y1, s)]. Between the abscissae where s crosses y1 or −y0 the
/// clipped ends are each either a constant or ±s, so every piece integrates in closed form.
pub fn disk_rectangle_area(r: f64, [x0, x1]: [f64; 2], [y0, y1]: [f64; 2]) -> f64 {
    let (a, b) = (x0.max(-r), x1.min(r));
    if a >= b || y0 >= r || y1 <= -r || y0 >= y1 {
        return 0.0;
    }
    // The abscissae where s(x) = |y| for the rectangle's two heights.
    let mut cuts = [a, b, a, a, a, a];
    let mut m = 2;
    for y in [y0, y1] {
        if y.abs() <= r {
            let x = (r * r - y * y).sqrt();
            for c in [-x, x] {
                if c > a && c < b {
                    cuts[m] = c;
                    m += 1;
                }
            }
        }
    }
    let cuts = &mut cuts[..m];
    cuts.sort_unstable_by(f64::total_cmp);
    // The chord's half-width at each cut.
    let mut w = [0.0; 6];
    for (wk, &c) in w.iter_mut().zip(cuts.iter()) {
        *wk = ((r - c) * (r + c)).max(0.0).sqrt();
    }
    let mut area = 0.0;
    for k in 0..m - 1 {
        let (p, q) = (cuts[k], cuts[k + 1]);
        if q <= p {
            continue;
        }
        let mid = 0.5 * (p + q);
        let s = ((r - mid) * (r + mid)).max(0.0).sqrt();
        // ∫ s over [p, q], needed where an end of the chord is the circle.
        let chord_s = if s < y1 || -s > y0 {
            chord_between(p, w[k], q, w[k + 1], r)
        } else {
            0.0
        };
        // ∫ min(y1, s) and ∫ max(y0, −s) over [p, q], each end as its case at the midpoint.
        let (top, top_int) = if s < y1 {
            (s, chord_s)
        } else {
            (y1, y1 * (q - p))
        };
        let (bottom, bottom_int) = if -s > y0 {
            (-s, -chord_s)
        } else {
            (y0, y0 * (q - p))
        };
        if top > bottom {
            area += top_int - bottom_int;
        }
    }
    area.max(0.0)
}

/// The exact area of a disk (centre `c`, radius `r`) inside the unit cell [i, i + 1] × [j, j + 1].
pub fn disk_cell_area(c: [f64; 2], r: f64, i: i64, j: i64) -> f64 {
    let (x0, y0) = (i as f64 - c[0], j as f64 - c[1]);
    // A cell whose four corners lie inside the disk is covered whole.
    let inside = |x: f64, y: f64| x * x + y * y <= r * r;
    if inside(x0, y0) && inside(x0 + 1.0, y0) && inside(x0, y0 + 1.0) && inside(x0 + 1.0, y0 + 1.0)
    {
        return 1.0;
    }
    disk_rectangle_area(r, [x0, x0 + 1.0], [y0, y0 + 1.0]).min(1.0)
}

/// Builds the cover of `disks` on an `nx` × `ny` lattice into `entries` (cleared first): one
/// entry per (cell, disk) with a non-zero fraction, body tag = the disk's index. Periodic axes
/// wrap (`periodic` = [x, y]); on the others, cells outside the lattice are dropped. Where the
/// fractions of one cell add up to more than 1 they are scaled down to add up to 1. The
/// entries come out in cell order, then disk order. A caller that covers every step keeps a
/// [`DiskCover`] instead, which keeps its memory.
pub fn disk_cover(
    disks: &[LatticeDisk],
    nx: usize,
    ny: usize,
    periodic: [bool; 2],
    entries: &mut Vec<SolidEntry>,
) {
    DiskCover::default().build(disks, nx, ny, periodic, entries);
}

/// The solid fraction of every cell of an `nx` × `ny` lattice under `disks` (cell index
/// `i + nx j`): the fractions of [`disk_cover`] added up per cell, at most 1. One value per
/// cell and no list of pairs, for a read-out.
pub fn disk_fractions(
    disks: &[LatticeDisk],
    nx: usize,
    ny: usize,
    periodic: [bool; 2],
) -> Vec<f64> {
    let mut fraction = vec![0.0; nx * ny];
    let nyi = ny as i64;
    for d in disks {
        let Some((j0, j1)) = d.rows() else {
            continue;
        };
        for j in j0..j1 {
            let Some(jj) = wrap_index(j, nyi, periodic[1]) else {
                continue;
            };
            let row = &mut fraction[jj * nx..(jj + 1) * nx];
            let mut sink = |ii: usize, f: f64, _: [f64; 2]| row[ii] += f;
            disk_row(d, j, nx, periodic[0], &mut sink);
        }
    }
    for f in &mut fraction {
        *f = f.min(1.0);
    }
    fraction
}

/// The working memory of [`disk_cover`] and [`DiskCover::cover_lattice`], kept from one cover
/// to the next.
///
/// The disks are bucketed by the rows they reach; blocks of rows are covered in parallel, each
/// row's cells written disk by disk from left to right, so the cover does not depend on the
/// thread count: into a list of entries (sorted only where disks overlap or wrap, the blocks
/// joined in row order), or straight into a lattice's cover. The work is that of the rows and
/// chords the disks reach, with the cells inside a disk's chord taken whole without a test.
#[derive(Clone, Debug, Default)]
pub struct DiskCover {
    row_start: Vec<u32>,
    by_row: Vec<(u32, i64)>,
    blocks: Vec<Block>,
}

/// One parallel task's entries, and its scratch list of the disks that reach a row (disk, and
/// the unwrapped row index it reaches it as).
type Block = (Vec<SolidEntry>, Vec<(u32, i64)>);

impl DiskCover {
    /// [`disk_cover`], with this memory.
    pub fn build(
        &mut self,
        disks: &[LatticeDisk],
        nx: usize,
        ny: usize,
        periodic: [bool; 2],
        entries: &mut Vec<SolidEntry>,
    ) {
        entries.clear();
        self.bucket(disks, ny, periodic);
        let nblocks = ny.div_ceil(ROWS_PER_TASK);
        self.blocks.resize_with(nblocks, Default::default);
        let (row_start, by_row) = (&self.row_start, &self.by_row);
        self.blocks
            .par_iter_mut()
            .enumerate()
            .for_each(|(b, (out, row))| {
                out.clear();
                for jj in b * ROWS_PER_TASK..((b + 1) * ROWS_PER_TASK).min(ny) {
                    row.clear();
                    row.extend_from_slice(
                        &by_row[row_start[jj] as usize..row_start[jj + 1] as usize],
                    );
                    cover_row(disks, row, jj, nx, periodic[0], out);
                }
                // A block's vector grows by doubling; keep it within a quarter of its length
                // so that the cover's memory stays what `derived` bounds.
                if out.capacity() > out.len() + out.len() / 4 + BLOCK_SLACK {
                    out.shrink_to(out.len() + out.len() / 8);
                }
            });
        // Exactly the entries' count: the cover's memory is then what `derived` bounds.
        entries.reserve_exact(self.blocks.iter().map(|(b, _)| b.len()).sum());
        for (b, _) in &self.blocks {
            entries.extend_from_slice(b);
        }
    }

    /// Covers `lattice` with `disks` in place ([`Lattice::build_solid_cover`]), body tag = the
    /// disk's index: the cells of [`disk_cover`], shared cells scaled to add up to 1, weights
    /// by `weighting`. Each block of rows the lattice builds in parallel covers its own rows.
    pub fn cover_lattice(
        &mut self,
        disks: &[LatticeDisk],
        lattice: &mut Lattice,
        periodic: [bool; 2],
        weighting: SolidWeighting,
    ) -> Result<(), LbmError> {
        let nx = lattice.nx();
        self.bucket(disks, lattice.ny(), periodic);
        let (row_start, by_row) = (&self.row_start, &self.by_row);
        lattice.build_solid_cover(weighting, Overlap::Scale, &|rows: &mut SolidRows<'_>| {
            for jj in rows.rows() {
                for &(k, j) in &by_row[row_start[jj] as usize..row_start[jj + 1] as usize] {
                    let mut sink = LatticeRow {
                        rows: &mut *rows,
                        j: jj,
                        body: k,
                    };
                    disk_row(&disks[k as usize], j, nx, periodic[0], &mut sink);
                }
            }
        })
    }

    /// Buckets the disks by the rows they reach: per row the disks that reach it, with the
    /// unwrapped row index they reach it as, as a CSR list (`row_start`, `by_row`).
    fn bucket(&mut self, disks: &[LatticeDisk], ny: usize, periodic: [bool; 2]) {
        let nyi = ny as i64;
        let visit = |f: &mut dyn FnMut(usize, usize, i64)| {
            for (k, d) in disks.iter().enumerate() {
                if let Some((j0, j1)) = d.rows() {
                    // A disk taller than the lattice reaches a periodic row once per image.
                    for j in j0..j1 {
                        if let Some(jj) = wrap_index(j, nyi, periodic[1]) {
                            f(jj, k, j);
                        }
                    }
                }
            }
        };
        let row_start = &mut self.row_start;
        row_start.clear();
        row_start.resize(ny + 1, 0);
        visit(&mut |jj, _, _| row_start[jj + 1] += 1);
        for j in 0..ny {
            row_start[j + 1] += row_start[j];
        }
        let mut fill: Vec<u32> = row_start[..ny].to_vec();
        let by_row = &mut self.by_row;
        by_row.clear();
        by_row.resize(row_start[ny] as usize, (0, 0));
        visit(&mut |jj, k, j| {
            by_row[fill[jj] as usize] = (k as u32, j);
            fill[jj] += 1;
        });
    }
}

/// [`disk_row`] into row `j` of a block of a lattice's cover, as body `body`.
struct LatticeRow<'r, 'a> {
    rows: &'r mut SolidRows<'a>,
    j: usize,
    body: u32,
}

impl RowSink for LatticeRow<'_, '_> {
    #[inline]
    fn cell(&mut self, ii: usize, fraction: f64, velocity: [f64; 2]) {
        self.rows.add(ii, self.j, self.body, fraction, velocity);
    }

    #[inline]
    fn full(&mut self, ii: usize, len: usize, vx: f64, vy: impl Fn(usize) -> f64) {
        self.rows.add_whole(ii, len, self.j, self.body, vx, vy);
    }
}

/// Entries a block's vector may hold beyond 1.25 × its length before it is shrunk.
const BLOCK_SLACK: usize = 64;

/// Rows per parallel task of [`disk_cover`].
const ROWS_PER_TASK: usize = 8;

/// Appends the entries of lattice row `jj` to `out`, in cell order then disk order, with shared
/// cells scaled to add up to 1. `row` lists the disks that reach the row, each with the
/// (unwrapped) row index j it reaches it as.
fn cover_row(
    disks: &[LatticeDisk],
    row: &mut [(u32, i64)],
    jj: usize,
    nx: usize,
    periodic_x: bool,
    out: &mut Vec<SolidEntry>,
) {
    let first = out.len();
    // The row's disks from left to right: their entries then come out in cell order unless
    // disks overlap or wrap, and the row needs no sort.
    row.sort_unstable_by(|a, b| {
        let (da, db) = (&disks[a.0 as usize], &disks[b.0 as usize]);
        (da.centre[0] - da.radius)
            .total_cmp(&(db.centre[0] - db.radius))
            .then(a.0.cmp(&b.0))
    });
    for &(k, j) in &*row {
        let mut sink = |ii, fraction, velocity| {
            out.push(SolidEntry {
                cell: ii + nx * jj,
                body: k,
                fraction,
                velocity,
            });
        };
        disk_row(&disks[k as usize], j, nx, periodic_x, &mut sink);
    }
    let written = &mut out[first..];
    if !written.is_sorted_by_key(|e| (e.cell, e.body)) {
        written.sort_unstable_by_key(|e| (e.cell, e.body));
    }
    // Scale down shared cells whose fractions add up to more than 1.
    let mut start = 0;
    while start < written.len() {
        let cell = written[start].cell;
        let mut end = start + 1;
        while end < written.len() && written[end].cell == cell {
            end += 1;
        }
        if end - start > 1 {
            let sum: f64 = written[start..end].iter().map(|e| e.fraction).sum();
            if sum > 1.0 {
                for e in &mut written[start..end] {
                    e.fraction /= sum;
                }
            }
        }
        start = end;
    }
}

/// Where [`disk_row`] puts a row's cells.
trait RowSink {
    /// Column `ii` (wrapped) is covered by `fraction`, moving at `velocity` there.
    fn cell(&mut self, ii: usize, fraction: f64, velocity: [f64; 2]);

    /// Columns `ii..ii + len` (wrapped, not across the lattice's edge) are covered whole; the
    /// velocity of the t-th is (`vx`, `vy(t)`).
    #[inline]
    fn full(&mut self, ii: usize, len: usize, vx: f64, vy: impl Fn(usize) -> f64) {
        for t in 0..len {
            self.cell(ii + t, 1.0, [vx, vy(t)]);
        }
    }
}

impl<F: FnMut(usize, f64, [f64; 2])> RowSink for F {
    #[inline]
    fn cell(&mut self, ii: usize, fraction: f64, velocity: [f64; 2]) {
        self(ii, fraction, velocity);
    }
}

/// The cells of (unwrapped) row `j` that disk `d` covers, left to right, into `sink`: with i
/// the unwrapped column, the wrapped one (periodic in x when `periodic_x`; columns outside the
/// lattice are dropped otherwise), the exact fraction and the rigid motion at the cell centre.
/// The cells inside the chord go as one run ([`RowSink::full`]).
#[inline]
fn disk_row(d: &LatticeDisk, j: i64, nx: usize, periodic_x: bool, sink: &mut impl RowSink) {
    let [cx, cy] = d.centre;
    let r = d.radius;
    let (s_in, s_out) = d.chord(j);
    let (i0, i1) = ((cx - s_out).floor() as i64, (cx + s_out).ceil() as i64);
    let full0 = ((cx - s_in).ceil() as i64).clamp(i0, i1);
    let full1 = ((cx + s_in).floor() as i64).clamp(full0, i1);
    // The rigid motion at the cell centre, in the disk's own (unwrapped) frame.
    let ry = j as f64 + 0.5 - cy;
    let vx = d.velocity[0] - d.spin * ry;
    let vy = |i: i64| d.velocity[1] + d.spin * (i as f64 + 0.5 - cx);
    let cut = |a: i64, b: i64, sink: &mut _| {
        for_runs(a, b, nx, periodic_x, |i, ii, len| {
            for t in 0..len {
                let i = i + t as i64;
                let fraction = cell_area::cell_area(d.centre, r, i, j);
                if fraction > 0.0 {
                    RowSink::cell(sink, ii + t, fraction, [vx, vy(i)]);
                }
            }
        });
    };
    cut(i0, full0, sink);
    for_runs(full0, full1, nx, periodic_x, |i, ii, len| {
        sink.full(ii, len, vx, |t| vy(i + t as i64));
    });
    cut(full1, i1, sink);
}

/// The indices `a..b` on an axis of `n` cells as runs that do not cross the axis's ends:
/// `f(first unwrapped index, its wrapped index, length)`, left to right. Periodic: every
/// index, wrapped (a range longer than the axis reaches some cells once per image); otherwise
/// only the part inside `0..n`.
#[inline]
pub(crate) fn for_runs(
    a: i64,
    b: i64,
    n: usize,
    periodic: bool,
    mut f: impl FnMut(i64, usize, usize),
) {
    let ni = n as i64;
    if !periodic {
        let (a, b) = (a.max(0), b.min(ni));
        if a < b {
            f(a, a as usize, (b - a) as usize);
        }
        return;
    }
    let mut i = a;
    while i < b {
        let ii = i.rem_euclid(ni);
        let len = (b - i).min(ni - ii);
        f(i, ii as usize, len as usize);
        i += len;
    }
}

/// `i` on an axis of `n` cells: wrapped when periodic, `None` outside otherwise.
pub(crate) fn wrap_index(i: i64, n: i64, periodic: bool) -> Option<usize> {
    if periodic {
        Some(i.rem_euclid(n) as usize)
    } else {
        (0..n).contains(&i).then_some(i as usize)
    }
}

#[cfg(test)]
mod tests;
