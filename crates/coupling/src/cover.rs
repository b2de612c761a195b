//! Solid fractions of disks on the lattice, for the partially saturated cells of
//! [`ebullition_lbm::solids`].
//!
//! A disk of radius r (lattice units) covers cell (i, j), the square [i, i + 1] × [j, j + 1], by
//! the exact area of their intersection ([`disk_cell_area`]: the disk's chord length
//! integrated in closed form over the cell's width, so the fractions of a disk add up to πr² to
//! round-off). Only the cells of a disk's bounding box are visited, so a moving disk changes
//! only the cells near it. Where disks overlap a cell their fractions are scaled down to add up
//! to 1. The velocity a covered cell sees is the rigid motion u_s = U + ω × (x − X) of the disk
//! that covers it, at the cell centre.

use ebullition_lbm::SolidEntry;
use rayon::prelude::*;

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
        if y.abs() < r {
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

/// The working memory of [`disk_cover`], kept from one cover to the next.
///
/// The disks are bucketed by the rows they reach; blocks of rows are covered in parallel, each
/// row's entries written disk by disk from left to right (and sorted only where disks overlap
/// or wrap), and the blocks joined in row order, so the cover does not depend on the thread
/// count. The work is that of the disks' bounding boxes, with the cells inside a disk's chord
/// taken whole without a test.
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
        let nyi = ny as i64;
        // Per disk its (unwrapped) row range; per row the disks that reach it, as a CSR list.
        let rows_of = |d: &LatticeDisk| -> Option<(i64, i64)> {
            let ok =
                d.radius > 0.0 && d.radius.is_finite() && d.centre.iter().all(|c| c.is_finite());
            ok.then(|| {
                (
                    (d.centre[1] - d.radius).floor() as i64,
                    (d.centre[1] + d.radius).ceil() as i64,
                )
            })
        };
        let visit = |f: &mut dyn FnMut(usize, usize, i64)| {
            for (k, d) in disks.iter().enumerate() {
                if let Some((j0, j1)) = rows_of(d) {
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
    let nxi = nx as i64;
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
        let d = &disks[k as usize];
        let [cx, cy] = d.centre;
        let r = d.radius;
        // The chord's half-width over the row: at least `s_in` (cells inside it are covered
        // whole), at most `s_out` (cells beyond it are not covered at all).
        let (y0, y1) = (j as f64 - cy, j as f64 + 1.0 - cy);
        let half = |y: f64| ((r - y) * (r + y)).max(0.0).sqrt();
        let s_in = half(y0.abs().max(y1.abs()).min(r));
        let s_out = if y0 <= 0.0 && y1 >= 0.0 {
            r
        } else {
            half(y0.abs().min(y1.abs()).min(r))
        };
        let (i0, i1) = ((cx - s_out).floor() as i64, (cx + s_out).ceil() as i64);
        let (full0, full1) = ((cx - s_in).ceil() as i64, (cx + s_in).floor() as i64);
        for i in i0..i1 {
            let Some(ii) = wrap_index(i, nxi, periodic_x) else {
                continue;
            };
            let fraction = if i >= full0 && i < full1 {
                1.0
            } else {
                disk_cell_area(d.centre, r, i, j)
            };
            if fraction <= 0.0 {
                continue;
            }
            // The rigid motion at the cell centre, in the disk's own (unwrapped) frame.
            let (rx, ry) = (i as f64 + 0.5 - cx, j as f64 + 0.5 - cy);
            let velocity = [d.velocity[0] - d.spin * ry, d.velocity[1] + d.spin * rx];
            out.push(SolidEntry {
                cell: ii + nx * jj,
                body: k,
                fraction,
                velocity,
            });
        }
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

/// `i` on an axis of `n` cells: wrapped when periodic, `None` outside otherwise.
fn wrap_index(i: i64, n: i64, periodic: bool) -> Option<usize> {
    if periodic {
        Some(i.rem_euclid(n) as usize)
    } else {
        (0..n).contains(&i).then_some(i as usize)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn a_disks_fractions_add_up_to_its_area() {
        for (c, r) in [
            ([10.3, 7.9], 3.7),
            ([5.0, 5.0], 2.0),
            ([8.5, 8.5], 0.3),
            ([9.123, 4.71], 0.5),
            ([20.0, 20.0], 12.25),
        ] {
            let mut total = 0.0;
            for j in -20..60 {
                for i in -20..60 {
                    let a = disk_cell_area(c, r, i, j);
                    assert!((0.0..=1.0).contains(&a));
                    total += a;
                }
            }
            assert!(
                (total - PI * r * r).abs() < 1e-12 * (PI * r * r).max(1.0),
                "r = {r}: {total} against {}",
                PI * r * r
            );
        }
    }

    proptest::proptest! {
        /// Any disk's fractions lie in [0, 1] and add up to its area.
        #[test]
        fn fractions_add_up_for_any_disk(cx in 0.0f64..1.0, cy in 0.0f64..1.0, r in 0.05f64..15.0) {
            let c = [20.0 + cx, 20.0 + cy];
            let mut total = 0.0;
            for j in 0..42 {
                for i in 0..42 {
                    let a = disk_cell_area(c, r, i, j);
                    proptest::prop_assert!((0.0..=1.0).contains(&a));
                    total += a;
                }
            }
            let exact = PI * r * r;
            proptest::prop_assert!((total - exact).abs() < 1e-12 * exact.max(1.0), "{total} against {exact}");
        }
    }

    #[test]
    fn simple_pieces_have_their_known_areas() {
        // A quarter disk in the positive quadrant.
        let r = 1.3;
        let q = disk_rectangle_area(r, [0.0, 5.0], [0.0, 5.0]);
        assert!((q - PI * r * r / 4.0).abs() < 1e-14);
        // A half disk.
        let h = disk_rectangle_area(r, [-5.0, 5.0], [0.0, 5.0]);
        assert!((h - PI * r * r / 2.0).abs() < 1e-14);
        // A circular segment beyond x = d: r² acos(d/r) − d √(r² − d²).
        let d = 0.4;
        let seg = disk_rectangle_area(r, [d, 5.0], [-5.0, 5.0]);
        let exact = r * r * (d / r).acos() - d * (r * r - d * d).sqrt();
        assert!((seg - exact).abs() < 1e-14);
        // A square well inside the disk, and one well outside it.
        assert_eq!(disk_cell_area([0.0, 0.0], 5.0, 1, 1), 1.0);
        assert_eq!(disk_cell_area([0.0, 0.0], 1.0, 3, 3), 0.0);
    }

    #[test]
    fn the_area_converges_to_sub_sampling() {
        // Against a 400 × 400 sub-sampling of a cut cell: error of order 1/400.
        let (c, r) = ([0.3, 0.8], 0.9);
        let exact = disk_cell_area(c, r, 0, 0);
        let m = 400;
        let mut hits = 0;
        for a in 0..m {
            for b in 0..m {
                let x = (a as f64 + 0.5) / m as f64 - c[0];
                let y = (b as f64 + 0.5) / m as f64 - c[1];
                hits += usize::from(x * x + y * y <= r * r);
            }
        }
        let sampled = hits as f64 / (m * m) as f64;
        assert!(exact > 0.1 && exact < 0.99);
        assert!((exact - sampled).abs() < 2.0 / m as f64);
    }

    #[test]
    fn overlapping_disks_share_cells_up_to_one_and_wrap_periodic_edges() {
        let disks = [
            LatticeDisk {
                centre: [1.0, 5.0],
                radius: 3.0,
                velocity: [0.01, 0.0],
                spin: 0.001,
            },
            LatticeDisk {
                centre: [5.5, 5.0],
                radius: 3.0,
                velocity: [0.0, -0.01],
                spin: 0.0,
            },
        ];
        let mut entries = Vec::new();
        disk_cover(&disks, 12, 10, [true, false], &mut entries);
        let mut per_cell = std::collections::BTreeMap::new();
        for e in &entries {
            *per_cell.entry(e.cell).or_insert(0.0) += e.fraction;
            assert!(e.cell < 120);
        }
        assert!(per_cell.values().all(|&s| s <= 1.0 + 1e-15));
        // Disk 0 reaches over the left edge: cells at i = 10, 11 carry it.
        assert!(entries.iter().any(|e| e.body == 0 && e.cell % 12 >= 10));
        // The rigid motion at a cell centre: (i + ½, j + ½) = (1.5, 6.5) of disk 0.
        let e = entries
            .iter()
            .find(|e| e.body == 0 && e.cell == 1 + 12 * 6)
            .unwrap();
        assert!((e.velocity[0] - (0.01 - 0.001 * 1.5)).abs() < 1e-15);
        assert!((e.velocity[1] - 0.001 * 0.5).abs() < 1e-15);
        // Without periodic x, nothing lands outside.
        disk_cover(&disks, 12, 10, [false, false], &mut entries);
        assert!(entries.iter().all(|e| e.cell % 12 <= 8));
    }
}
