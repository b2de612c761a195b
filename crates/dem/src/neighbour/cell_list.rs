//! A cell list filled by counting sort: O(N) build, O(1) neighbours per particle.

use glam::DVec2;

/// The most cells a list has per particle it is made for (see [`CellList::new`]).
pub const CELLS_PER_PARTICLE: usize = 4;

/// A uniform grid over a rectangle, each cell listing the particles whose centre lies in it.
///
/// Particles outside the rectangle are clamped into the border cells (the search stays
/// correct, only slower, for the few that stray); so are non-finite positions (NaN into the
/// first cell, ±∞ into the border), which never panic. Periodic axes wrap.
///
/// The grid never has more than max(1, [`CELLS_PER_PARTICLE`] × n) cells for the n particles
/// it is made for: with a tiny range (or a huge domain) the cells are widened instead, which
/// keeps every search correct (cells only get wider than the range) and the memory O(n).
#[derive(Clone, Debug)]
pub struct CellList {
    origin: DVec2,
    inv_cell: f64,
    nx: usize,
    ny: usize,
    periodic: [bool; 2],
    /// Start of each cell's run in `items` (length nx·ny + 1).
    start: Vec<u32>,
    /// Particle indices, grouped by cell, increasing within a cell.
    items: Vec<u32>,
    cell_of: Vec<u32>,
    next: Vec<u32>,
}

impl Default for CellList {
    /// A single cell (over no area), for no particles.
    fn default() -> Self {
        Self::new(DVec2::ZERO, DVec2::ZERO, 0.0, [false; 2], 0)
    }
}

impl CellList {
    /// The most cells a list made for `particles` particles has: max(1, 4 × particles), and
    /// below 2³² (cell indices are `u32`).
    pub fn max_cells(particles: usize) -> usize {
        particles
            .saturating_mul(CELLS_PER_PARTICLE)
            .clamp(1, u32::MAX as usize)
    }

    /// A grid over [min, max] with square cells at least `range` wide (m), for `particles`
    /// particles (what [`CellList::build`] will usually be given; it only sizes the grid).
    ///
    /// The cells are widened until there are at most [`CellList::max_cells`]`(particles)`
    /// of them. On a periodic axis with fewer than 3 cells the 3 × 3 search does not wrap
    /// (it visits every cell of that axis anyway). Any input is accepted: a NaN or infinite
    /// range, or a degenerate or non-finite rectangle, gives a single cell (every particle a
    /// neighbour of every other), and a zero or negative range the finest grid allowed.
    pub fn new(min: DVec2, max: DVec2, range: f64, periodic: [bool; 2], particles: usize) -> Self {
        let size = max - min;
        let cap = Self::max_cells(particles);
        let usable = |s: f64| s > 0.0 && s.is_finite();
        let (origin, inv_cell, nx, ny) = if usable(size.x) && usable(size.y) && min.is_finite() {
            // The narrowest cell: the range, and wide enough that nx·ny ≤ cap.
            let w_cap = (size.x / cap as f64).sqrt() * size.y.sqrt();
            let w = if range.is_nan() {
                f64::INFINITY
            } else {
                range.max(w_cap)
            };
            // Cells along an axis of length s with cells at least w wide, at most `most`.
            let count = |s: f64, w: f64, most: usize| {
                let c = (s / w).floor();
                if c >= 1.0 { (c as usize).min(most) } else { 1 }
            };
            let nx = count(size.x, w, cap);
            let ny = count(size.y, w, cap / nx);
            // The same cell width on both axes (the larger of the two fits; at least w).
            let cell = (size.x / nx as f64).max(size.y / ny as f64).max(w);
            let nx = count(size.x, cell, nx);
            let ny = count(size.y, cell, ny);
            let cell = (size.x / nx as f64).max(size.y / ny as f64);
            (min, 1.0 / cell, nx, ny)
        } else {
            (DVec2::ZERO, 0.0, 1, 1)
        };
        Self {
            origin,
            inv_cell,
            nx,
            ny,
            periodic,
            start: vec![0; nx * ny + 1],
            items: Vec::new(),
            cell_of: Vec::new(),
            next: Vec::new(),
        }
    }

    /// Cells along x and y.
    pub fn dims(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }

    /// The cell of `p` along each axis, clamped into the grid (NaN into cell 0).
    #[inline]
    fn coord(&self, p: DVec2) -> (usize, usize) {
        let q = (p - self.origin) * self.inv_cell;
        let axis = |q: f64, n: usize| {
            if q >= 0.0 {
                // Saturating: +∞ and huge values land in the last cell.
                (q as usize).min(n - 1)
            } else {
                0
            }
        };
        (axis(q.x, self.nx), axis(q.y, self.ny))
    }

    /// Sorts `positions` into the cells (counting sort; stable, so indices increase in a cell).
    ///
    /// # Panics
    /// With more than `u32::MAX` positions (indices are stored as `u32`).
    pub fn build(&mut self, positions: &[DVec2]) {
        let n = positions.len();
        assert!(
            u32::try_from(n).is_ok(),
            "CellList::build: {n} positions, more than u32::MAX"
        );
        let mut cell_of = std::mem::take(&mut self.cell_of);
        cell_of.clear();
        cell_of.extend(positions.iter().map(|&p| {
            let (cx, cy) = self.coord(p);
            (cy * self.nx + cx) as u32
        }));
        self.cell_of = cell_of;
        self.start.fill(0);
        for &c in &self.cell_of {
            self.start[c as usize + 1] += 1;
        }
        for c in 0..self.nx * self.ny {
            self.start[c + 1] += self.start[c];
        }
        self.items.clear();
        self.items.resize(n, 0);
        // `next` walks a copy of the starts forward.
        self.next.clear();
        self.next
            .extend_from_slice(&self.start[..self.nx * self.ny]);
        for (i, &c) in self.cell_of.iter().enumerate() {
            let slot = &mut self.next[c as usize];
            self.items[*slot as usize] = i as u32;
            *slot += 1;
        }
    }

    /// Calls `f(j)` for every particle in the 3 × 3 cells around `p` (including, possibly,
    /// the particle at `p` itself).
    #[inline]
    pub fn for_each_near(&self, p: DVec2, mut f: impl FnMut(usize)) {
        let (cx, cy) = self.coord(p);
        let (nx, ny) = (self.nx as isize, self.ny as isize);
        for dy in -1isize..=1 {
            let mut y = cy as isize + dy;
            if y < 0 || y >= ny {
                if self.periodic[1] && ny >= 3 {
                    y = y.rem_euclid(ny);
                } else {
                    continue;
                }
            }
            for dx in -1isize..=1 {
                let mut x = cx as isize + dx;
                if x < 0 || x >= nx {
                    if self.periodic[0] && nx >= 3 {
                        x = x.rem_euclid(nx);
                    } else {
                        continue;
                    }
                }
                let c = (y * nx + x) as usize;
                let (s, e) = (self.start[c] as usize, self.start[c + 1] as usize);
                for &j in &self.items[s..e] {
                    f(j as usize);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `count` scattered points in [0, side]² (a golden-ratio sequence).
    fn points(count: usize, side: f64) -> Vec<DVec2> {
        (0..count)
            .map(|k| {
                let a = k as f64 * 0.618_033_988_75;
                DVec2::new(a.fract() * side, (a * 7.3).fract() * side)
            })
            .collect()
    }

    /// Every pair closer than `range` (through the periodic images) is found, and the grid
    /// has at most `max_cells` cells.
    fn check(pts: &[DVec2], side: f64, range: f64, periodic: [bool; 2]) {
        let mut cl = CellList::new(DVec2::ZERO, DVec2::splat(side), range, periodic, pts.len());
        let (nx, ny) = cl.dims();
        assert!(
            nx * ny <= CellList::max_cells(pts.len()),
            "{nx} × {ny} cells"
        );
        cl.build(pts);
        let image = |mut d: DVec2| {
            for axis in 0..2 {
                if periodic[axis] {
                    d[axis] -= side * (d[axis] / side).round();
                }
            }
            d
        };
        for (i, &p) in pts.iter().enumerate() {
            let mut found = Vec::new();
            cl.for_each_near(p, |j| found.push(j));
            for (j, &q) in pts.iter().enumerate() {
                if image(q - p).length() < range {
                    assert!(found.contains(&j), "pair {i} {j} missed (range {range:e})");
                }
            }
        }
    }

    #[test]
    fn finds_every_close_pair() {
        let pts = points(200, 10.0);
        check(&pts, 10.0, 1.0, [false; 2]);
        check(&pts, 10.0, 1.0, [true, true]);
        check(&pts, 10.0, 2.9, [true, false]);
    }

    #[test]
    fn a_tiny_range_is_capped_by_the_particle_count() {
        // 1e-9 m and 1e-300 m in a 1 m domain asked for 1e18 (or, overflowing, "usize::MAX²")
        // cells; the grid now has at most 4 n and every close pair is still found.
        let pts = points(300, 1.0);
        for range in [1e-9, 1e-300, 0.0, -1.0, f64::MIN_POSITIVE, 0.02] {
            for periodic in [[false; 2], [true; 2]] {
                check(&pts, 1.0, range, periodic);
            }
            let cl = CellList::new(DVec2::ZERO, DVec2::ONE, range, [false; 2], 300);
            let (nx, ny) = cl.dims();
            assert!(
                nx * ny <= 1200 && nx * ny >= 600,
                "{nx} × {ny} cells for {range:e}"
            );
        }
        // No particles: a single cell.
        assert_eq!(
            CellList::new(DVec2::ZERO, DVec2::ONE, 1e-300, [false; 2], 0).dims(),
            (1, 1)
        );
        // A long thin domain keeps its cells below the cap too.
        let cl = CellList::new(DVec2::ZERO, DVec2::new(1e6, 1.0), 1e-3, [true, false], 100);
        let (nx, ny) = cl.dims();
        assert!(nx * ny <= 400, "{nx} × {ny}");
    }

    #[test]
    fn non_finite_input_never_panics() {
        let pts = points(50, 1.0);
        // A non-finite or huge range, or a degenerate domain: one cell, all neighbours.
        for range in [f64::NAN, f64::INFINITY, f64::MAX, 10.0] {
            check(&pts, 1.0, range, [false; 2]);
        }
        let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.0, -1.0];
        for &x in &bad {
            // A minimum of 0 or -1 is a valid corner.
            let low = if x.is_finite() { f64::NAN } else { x };
            for (min, max) in [
                (DVec2::ZERO, DVec2::new(x, 1.0)),
                (DVec2::new(low, 0.0), DVec2::ONE),
                (DVec2::ZERO, DVec2::splat(x)),
            ] {
                let mut cl = CellList::new(min, max, 0.1, [true, false], pts.len());
                assert_eq!(cl.dims(), (1, 1), "{min:?} {max:?}");
                cl.build(&pts);
                let mut count = 0;
                cl.for_each_near(DVec2::splat(0.5), |_| count += 1);
                assert_eq!(count, pts.len());
            }
        }
        // Non-finite and far positions are clamped into the cells.
        let mut odd = pts.clone();
        odd.extend([
            DVec2::NAN,
            DVec2::INFINITY,
            DVec2::NEG_INFINITY,
            DVec2::new(f64::NAN, 0.5),
            DVec2::new(0.5, f64::INFINITY),
            DVec2::splat(1e300),
            DVec2::splat(-1e300),
        ]);
        for periodic in [[false; 2], [true; 2]] {
            let mut cl = CellList::new(DVec2::ZERO, DVec2::ONE, 0.1, periodic, odd.len());
            cl.build(&odd);
            let mut seen = vec![0; odd.len()];
            for &p in &odd {
                cl.for_each_near(p, |j| seen[j] += 1);
            }
            // Each particle is at least its own neighbour.
            assert!(seen.iter().all(|&c| c >= 1), "{seen:?}");
        }
        // The default list is a valid empty one.
        let mut cl = CellList::default();
        cl.build(&pts);
        let mut count = 0;
        cl.for_each_near(DVec2::ZERO, |_| count += 1);
        assert_eq!(count, pts.len());
    }
}
