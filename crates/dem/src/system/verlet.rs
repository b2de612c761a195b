//! The Verlet list: the candidate pairs and wall contacts of every particle, with their
//! contact history, found with a cell list and rebuilt when the particles have moved.
//!
//! # Neighbours and determinism
//!
//! A Verlet list of candidate pairs (i < j, centre distance below R_i + R_j + skin, plus every
//! intact bond) is built from a [`CellList`] and rebuilt once a particle has moved more than half
//! the skin. Pairs are stored per particle, sorted by partner index (the canonical order); pair
//! forces are computed in parallel over particle ranges, each pair once, and each particle then
//! sums its own pairs in partner order and the pairs where it is the partner in index order, so
//! every force is bit-for-bit independent of the number of threads.

use super::{Dem, Domain};
use crate::contact::linear_spring_dashpot::{self as lsd, History, PairLoad};
use crate::error::DemError;
use crate::neighbour::CellList;
use glam::DVec2;
use rayon::prelude::*;

/// The bond index of an unbonded pair.
pub(super) const NO_BOND: u32 = u32::MAX;

/// One chunk of a rebuild: pair counts and slots, wall counts and slots.
type RebuildChunk = (Vec<u32>, Vec<PairSlot>, Vec<u32>, Vec<WallSlot>);
/// Particles per task when rebuilding the neighbour list.
const GRAIN: usize = 1024;

/// A candidate pair, stored with its lower particle `i`.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct PairSlot {
    /// The partner (the higher index).
    pub(super) j: u32,
    /// The intact bond between the two, or [`NO_BOND`].
    pub(super) bond: u32,
    /// Dashpot coefficient c_n = 2ζ√(m* k_n) (N·s/m), fixed between rebuilds.
    pub(super) damp: f64,
    /// The contact's tangential (and rolling) spring history.
    pub(super) hist: History,
}

/// A wall candidate of a particle.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct WallSlot {
    /// The wall's index.
    pub(super) wall: u32,
    /// Dashpot coefficient c_n = 2ζ√(m k_n) (N·s/m), fixed between rebuilds.
    pub(super) damp: f64,
    /// The contact's tangential (and rolling) spring history.
    pub(super) hist: History,
}

/// The periodic axes of the domain and its lengths (m).
#[derive(Clone, Copy, Debug)]
pub(super) struct Periodic {
    pub(super) on: [bool; 2],
    pub(super) len: DVec2,
}

impl Periodic {
    /// The periodic axes of `d`; refused if a periodic axis is shorter than three interaction
    /// ranges `range` (m).
    pub(super) fn new(d: &Domain, range: f64) -> Result<Self, DemError> {
        let size = d.max - d.min;
        for (axis, on, len) in [("x", d.periodic_x, size.x), ("y", d.periodic_y, size.y)] {
            if on && len < 3.0 * range {
                return Err(DemError::BadDomain {
                    reason: format!(
                        "periodic along {axis} with length {len:.3e} m, less than 3 interaction ranges ({:.3e} m): widen the domain",
                        3.0 * range
                    ),
                });
            }
        }
        Ok(Periodic {
            on: [d.periodic_x, d.periodic_y],
            len: size,
        })
    }

    /// The nearest periodic image of the separation `d`.
    #[inline(always)]
    pub(super) fn image(&self, mut d: DVec2) -> DVec2 {
        if self.on[0] {
            d.x -= self.len.x * (d.x / self.len.x).round();
        }
        if self.on[1] {
            d.y -= self.len.y * (d.y / self.len.y).round();
        }
        d
    }
}

/// m* of a pair: m₁m₂/(m₁+m₂), or the free one's mass against a fixed particle.
#[inline]
fn reduced_mass(m1: f64, f1: bool, m2: f64, f2: bool) -> f64 {
    match (f1, f2) {
        (false, true) => m1,
        (true, false) => m2,
        _ => m1 * m2 / (m1 + m2),
    }
}

/// The Verlet list in CSR form: each particle's candidate pairs (sorted by partner) and wall
/// candidates, the pairs' last loads, and the reverse index of the pairs.
#[derive(Clone, Debug)]
pub(super) struct VerletList {
    /// The cell list the candidates are found with.
    pub(super) cells: CellList,
    /// The positions at the last rebuild.
    pub(super) x_ref: Vec<DVec2>,
    /// Where each particle's pairs start in `nb` (n + 1 entries).
    pub(super) nb_start: Vec<u32>,
    /// The candidate pairs.
    pub(super) nb: Vec<PairSlot>,
    /// The last load of each pair (what the partner sums).
    pub(super) pair_load: Vec<PairLoad>,
    /// Where each particle's reverse pairs start in `rev` (n + 1 entries).
    pub(super) rev_start: Vec<u32>,
    /// For each particle, the pairs where it is the partner, in pair order.
    pub(super) rev: Vec<u32>,
    /// Where each particle's wall candidates start in `wl` (n + 1 entries).
    pub(super) wl_start: Vec<u32>,
    /// The wall candidates.
    pub(super) wl: Vec<WallSlot>,
    /// Rebuilds so far.
    pub(super) rebuilds: u64,
}

impl VerletList {
    /// An empty list for `n` particles in `domain`, with cells of `range` (m).
    pub(super) fn new(domain: &Domain, range: f64, periodic: Periodic, n: usize) -> Self {
        Self {
            cells: CellList::new(domain.min, domain.max, range, periodic.on),
            x_ref: Vec::new(),
            nb_start: vec![0; n + 1],
            nb: Vec::new(),
            pair_load: Vec::new(),
            rev_start: vec![0; n + 1],
            rev: Vec::new(),
            wl_start: vec![0; n + 1],
            wl: Vec::new(),
            rebuilds: 0,
        }
    }
}

impl Dem {
    /// Refuses an initial overlap beyond the tolerance, of a pair or against a wall.
    pub(super) fn check_initial_overlaps(&self) -> Result<(), DemError> {
        let tol = self.settings.config.initial_overlap_tolerance;
        let p = &self.particles;
        for i in 0..p.len() {
            for k in self.verlet.nb_start[i] as usize..self.verlet.nb_start[i + 1] as usize {
                let s = self.verlet.nb[k];
                if s.bond != NO_BOND {
                    continue;
                }
                let j = s.j as usize;
                let dist = self
                    .settings
                    .periodic
                    .image(p.position[j] - p.position[i])
                    .length();
                let depth = p.radius[i] + p.radius[j] - dist;
                let allowed = tol * p.radius[i].min(p.radius[j]);
                if depth > allowed {
                    return Err(DemError::Overlap {
                        a: i,
                        b: j,
                        depth,
                        tolerance: allowed,
                    });
                }
            }
            for k in self.verlet.wl_start[i] as usize..self.verlet.wl_start[i + 1] as usize {
                let w = self.verlet.wl[k].wall as usize;
                let dist =
                    (self.settings.walls[w].nearest_point(p.position[i]) - p.position[i]).length();
                let depth = p.radius[i] - dist;
                let allowed = tol * p.radius[i];
                if depth > allowed {
                    return Err(DemError::WallOverlap {
                        particle: i,
                        wall: w,
                        depth,
                        tolerance: allowed,
                    });
                }
            }
        }
        Ok(())
    }

    /// Rebuilds the Verlet list (candidate pairs, wall candidates, reverse index), carrying the
    /// contact history of pairs that stay candidates.
    pub(super) fn rebuild(&mut self) {
        let n = self.particles.len();
        self.verlet.rebuilds += 1;
        self.verlet.cells.build(&self.particles.position);
        // Intact bonds per lower particle, sorted by partner (bonds are sorted by (i, j)).
        let mut bond_start = vec![0u32; n + 1];
        for b in self.bonds.list.iter().filter(|b| !b.broken) {
            bond_start[b.i + 1] += 1;
        }
        for i in 0..n {
            bond_start[i + 1] += bond_start[i];
        }
        let intact: Vec<u32> = (0..self.bonds.list.len() as u32)
            .filter(|&b| !self.bonds.list[b as usize].broken)
            .collect();
        let skin = self.settings.skin;
        let (cells, p, periodic, walls) = (
            &self.verlet.cells,
            &self.particles,
            self.settings.periodic,
            &self.settings.walls,
        );
        let (old_start, old_nb, old_wl_start, old_wl) = (
            &self.verlet.nb_start,
            &self.verlet.nb,
            &self.verlet.wl_start,
            &self.verlet.wl,
        );
        let bonds = &self.bonds.list;
        let zeta = self.settings.prepared.zeta;
        let kn = self.settings.prepared.kn;
        let chunks: Vec<RebuildChunk> = (0..n.div_ceil(GRAIN))
            .into_par_iter()
            .map(|c| {
                let (i0, i1) = (c * GRAIN, ((c + 1) * GRAIN).min(n));
                let mut counts = Vec::with_capacity(i1 - i0);
                let mut slots = Vec::new();
                let mut wcounts = Vec::with_capacity(i1 - i0);
                let mut wslots = Vec::new();
                let mut cand: Vec<(u32, u32)> = Vec::new();
                for i in i0..i1 {
                    cand.clear();
                    let xi = p.position[i];
                    let ri = p.radius[i];
                    cells.for_each_near(xi, |j| {
                        if j > i {
                            let cut = ri + p.radius[j] + skin;
                            if periodic.image(p.position[j] - xi).length_squared() < cut * cut {
                                cand.push((j as u32, NO_BOND));
                            }
                        }
                    });
                    for &b in &intact[bond_start[i] as usize..bond_start[i + 1] as usize] {
                        cand.push((bonds[b as usize].j as u32, b));
                    }
                    // Canonical order: by partner; a bonded entry wins over a plain duplicate.
                    cand.sort_unstable_by_key(|&(j, b)| (j, b != NO_BOND));
                    cand.dedup_by(|next, prev| {
                        if next.0 == prev.0 {
                            prev.1 = prev.1.min(next.1);
                            true
                        } else {
                            false
                        }
                    });
                    // Carry the history of surviving pairs (both lists sorted by partner).
                    let old = &old_nb[old_start[i] as usize..old_start[i + 1] as usize];
                    let mut o = 0;
                    for &(j, b) in &cand {
                        while o < old.len() && old[o].j < j {
                            o += 1;
                        }
                        let hist = if o < old.len()
                            && old[o].j == j
                            && old[o].bond == NO_BOND
                            && b == NO_BOND
                        {
                            old[o].hist
                        } else {
                            History::default()
                        };
                        let ju = j as usize;
                        let m_red = reduced_mass(p.mass[i], p.fixed[i], p.mass[ju], p.fixed[ju]);
                        slots.push(PairSlot {
                            j,
                            bond: b,
                            damp: lsd::dashpot(zeta, m_red, kn),
                            hist,
                        });
                    }
                    counts.push(cand.len() as u32);
                    // Walls.
                    let oldw = &old_wl[old_wl_start[i] as usize..old_wl_start[i + 1] as usize];
                    let mut nw = 0;
                    for (w, wall) in walls.iter().enumerate() {
                        let dist2 = (wall.nearest_point(xi) - xi).length_squared();
                        if dist2 < (ri + skin) * (ri + skin) {
                            let hist = oldw
                                .iter()
                                .find(|s| s.wall as usize == w)
                                .map_or(History::default(), |s| s.hist);
                            wslots.push(WallSlot {
                                wall: w as u32,
                                damp: lsd::dashpot(zeta, p.mass[i], kn),
                                hist,
                            });
                            nw += 1;
                        }
                    }
                    wcounts.push(nw);
                }
                (counts, slots, wcounts, wslots)
            })
            .collect();
        let mut nb = Vec::with_capacity(self.verlet.nb.len());
        let mut wl = Vec::with_capacity(self.verlet.wl.len());
        let mut i = 0;
        self.verlet.nb_start[0] = 0;
        self.verlet.wl_start[0] = 0;
        for (counts, slots, wcounts, wslots) in chunks {
            for (c, w) in counts.into_iter().zip(wcounts) {
                self.verlet.nb_start[i + 1] = self.verlet.nb_start[i] + c;
                self.verlet.wl_start[i + 1] = self.verlet.wl_start[i] + w;
                i += 1;
            }
            nb.extend(slots);
            wl.extend(wslots);
        }
        self.verlet.nb = nb;
        self.verlet.wl = wl;
        self.index_pairs();
        self.verlet.x_ref.clone_from(&self.particles.position);
    }

    /// The indices derived from the pair list `nb`: the pair loads' slots, the reverse index
    /// (for each particle, the pairs where it is the partner, in pair order) and each bond's
    /// slot. Called by `rebuild` and when a saved state is restored.
    pub(super) fn index_pairs(&mut self) {
        let n = self.particles.len();
        self.verlet.pair_load.clear();
        self.verlet
            .pair_load
            .resize(self.verlet.nb.len(), PairLoad::default());
        // Reverse index: for each particle, the pairs where it is the partner, in pair order.
        self.verlet.rev_start.fill(0);
        for s in &self.verlet.nb {
            self.verlet.rev_start[s.j as usize + 1] += 1;
        }
        for i in 0..n {
            self.verlet.rev_start[i + 1] += self.verlet.rev_start[i];
        }
        self.verlet.rev.clear();
        self.verlet.rev.resize(self.verlet.nb.len(), 0);
        let mut next: Vec<u32> = self.verlet.rev_start[..n].to_vec();
        for (k, s) in self.verlet.nb.iter().enumerate() {
            let slot = &mut next[s.j as usize];
            self.verlet.rev[*slot as usize] = k as u32;
            *slot += 1;
        }
        self.bonds.slot.fill(NO_BOND);
        for (k, s) in self.verlet.nb.iter().enumerate() {
            if s.bond != NO_BOND {
                self.bonds.slot[s.bond as usize] = k as u32;
            }
        }
    }
}
