//! A cell list filled by counting sort: O(N) build, O(1) neighbours per particle.

use glam::DVec2;

/// A uniform grid over a rectangle, each cell listing the particles whose centre lies in it.
///
/// Particles outside the rectangle are clamped into the border cells (the search stays
/// correct, only slower, for the few that stray). Periodic axes wrap.
#[derive(Clone, Debug, Default)]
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

impl CellList {
    /// A grid over [min, max] with cells at least `range` wide (m). On a periodic axis the
    /// cell count is at least 3 so that the 3 × 3 search never visits a cell twice.
    pub fn new(min: DVec2, max: DVec2, range: f64, periodic: [bool; 2]) -> Self {
        let size = max - min;
        let nx = ((size.x / range).floor() as usize).max(1);
        let ny = ((size.y / range).floor() as usize).max(1);
        // Use the same cell width on both axes (the larger of the two fits).
        let cell = (size.x / nx as f64).max(size.y / ny as f64).max(range);
        let nx = ((size.x / cell).floor() as usize).max(1);
        let ny = ((size.y / cell).floor() as usize).max(1);
        let cell = (size.x / nx as f64).max(size.y / ny as f64);
        Self {
            origin: min,
            inv_cell: 1.0 / cell,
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

    #[inline]
    fn coord(&self, p: DVec2) -> (usize, usize) {
        let q = (p - self.origin) * self.inv_cell;
        let cx = (q.x.floor().max(0.0) as usize).min(self.nx - 1);
        let cy = (q.y.floor().max(0.0) as usize).min(self.ny - 1);
        (cx, cy)
    }

    /// Sorts `positions` into the cells (counting sort; stable, so indices increase in a cell).
    pub fn build(&mut self, positions: &[DVec2]) {
        let n = positions.len();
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

    #[test]
    fn finds_every_close_pair() {
        let pts: Vec<DVec2> = (0..200)
            .map(|k| {
                let a = k as f64 * 0.618_033_988_75;
                DVec2::new(a.fract() * 10.0, (a * 7.3).fract() * 10.0)
            })
            .collect();
        let mut cl = CellList::new(DVec2::ZERO, DVec2::splat(10.0), 1.0, [false; 2]);
        cl.build(&pts);
        for (i, &p) in pts.iter().enumerate() {
            let mut found = Vec::new();
            cl.for_each_near(p, |j| found.push(j));
            for (j, &q) in pts.iter().enumerate() {
                if (p - q).length() < 1.0 {
                    assert!(found.contains(&j), "pair {i} {j} missed");
                }
            }
            let _ = i;
        }
    }
}
