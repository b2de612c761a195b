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

/// Particles per task when rebuilding the neighbour list.
pub(super) const GRAIN: usize = 1024;

/// What the first pass of a rebuild finds for one chunk of [`GRAIN`] particles: each
/// particle's number of candidate pairs and of wall candidates, and the candidates themselves
/// in particle order, (partner, bond or [`NO_BOND`]) sorted by partner, and wall indices.
pub(super) struct RebuildChunk {
    /// Candidate pairs per particle.
    pub(super) counts: Vec<u32>,
    /// The candidate pairs: (partner, bond).
    pub(super) pairs: Vec<(u32, u32)>,
    /// Wall candidates per particle.
    pub(super) wcounts: Vec<u32>,
    /// The wall candidates: wall indices.
    pub(super) walls: Vec<u32>,
}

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
            cells: CellList::new(domain.min, domain.max, range, periodic.on, n),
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
    ///
    /// Two passes, both parallel over chunks of particles: the first finds each chunk's
    /// candidates (8 bytes a pair, 4 a wall candidate), the second writes the new list, of
    /// exactly its final length, with the histories carried from the old one. The pair loads
    /// and the reverse index are freed first and rebuilt exactly after: what this holds at its
    /// peak is what [`memory_bound_bytes`](super::memory_bound_bytes) counts.
    pub(super) fn rebuild(&mut self) {
        let n = self.particles.len();
        self.verlet.rebuilds += 1;
        // Rewritten by `index_pairs` (and the pair loads by the next force evaluation).
        self.verlet.pair_load = Vec::new();
        self.verlet.rev = Vec::new();
        self.verlet.cells.build(&self.particles.position);
        // Bonds per lower particle (bonds are sorted by (i, j)); broken ones are skipped.
        let mut bond_start = vec![0u32; n + 1];
        for b in &self.bonds.list {
            bond_start[b.i + 1] += 1;
        }
        for i in 0..n {
            bond_start[i + 1] += bond_start[i];
        }
        let skin = self.settings.skin;
        let (cells, p, periodic, walls) = (
            &self.verlet.cells,
            &self.particles,
            self.settings.periodic,
            &self.settings.walls,
        );
        let bonds = &self.bonds.list;
        let chunks: Vec<RebuildChunk> = (0..n.div_ceil(GRAIN))
            .into_par_iter()
            .map(|c| {
                let (i0, i1) = (c * GRAIN, ((c + 1) * GRAIN).min(n));
                let mut ch = RebuildChunk {
                    counts: Vec::with_capacity(i1 - i0),
                    pairs: Vec::new(),
                    wcounts: Vec::with_capacity(i1 - i0),
                    walls: Vec::new(),
                };
                for i in i0..i1 {
                    let first = ch.pairs.len();
                    let xi = p.position[i];
                    let ri = p.radius[i];
                    let own = &bonds[bond_start[i] as usize..bond_start[i + 1] as usize];
                    let bond_of = |j: usize| {
                        own.binary_search_by_key(&j, |b| b.j)
                            .ok()
                            .filter(|&k| !own[k].broken)
                            .map(|k| bond_start[i] + k as u32)
                    };
                    // The intact bonds, then the close pairs that are not bonded.
                    for (k, b) in own.iter().enumerate() {
                        if !b.broken {
                            ch.pairs.push((b.j as u32, bond_start[i] + k as u32));
                        }
                    }
                    cells.for_each_near(xi, |j| {
                        if j > i && bond_of(j).is_none() {
                            let cut = ri + p.radius[j] + skin;
                            if periodic.image(p.position[j] - xi).length_squared() < cut * cut {
                                ch.pairs.push((j as u32, NO_BOND));
                            }
                        }
                    });
                    // Canonical order: by partner (each partner once).
                    ch.pairs[first..].sort_unstable_by_key(|&(j, _)| j);
                    ch.counts.push((ch.pairs.len() - first) as u32);
                    let first = ch.walls.len();
                    for (w, wall) in walls.iter().enumerate() {
                        let dist2 = (wall.nearest_point(xi) - xi).length_squared();
                        if dist2 < (ri + skin) * (ri + skin) {
                            ch.walls.push(w as u32);
                        }
                    }
                    ch.wcounts.push((ch.walls.len() - first) as u32);
                }
                ch
            })
            .collect();
        drop(bond_start);
        // The new starts; the old ones locate the histories to carry.
        let old_start = std::mem::replace(&mut self.verlet.nb_start, vec![0; n + 1]);
        let old_wl_start = std::mem::replace(&mut self.verlet.wl_start, vec![0; n + 1]);
        let (nb_start, wl_start) = (&mut self.verlet.nb_start, &mut self.verlet.wl_start);
        let mut i = 0;
        for ch in &chunks {
            for (&c, &w) in ch.counts.iter().zip(&ch.wcounts) {
                nb_start[i + 1] = nb_start[i] + c;
                wl_start[i + 1] = wl_start[i] + w;
                i += 1;
            }
        }
        let mut nb = vec![PairSlot::default(); nb_start[n] as usize];
        let mut wl = vec![WallSlot::default(); wl_start[n] as usize];
        // Each chunk's part of the new lists.
        let mut nb_parts = Vec::with_capacity(chunks.len());
        let mut wl_parts = Vec::with_capacity(chunks.len());
        let (mut nb_rest, mut wl_rest) = (nb.as_mut_slice(), wl.as_mut_slice());
        for ch in &chunks {
            let (a, rest) = nb_rest.split_at_mut(ch.pairs.len());
            nb_parts.push(a);
            nb_rest = rest;
            let (a, rest) = wl_rest.split_at_mut(ch.walls.len());
            wl_parts.push(a);
            wl_rest = rest;
        }
        let (old_nb, old_wl) = (&self.verlet.nb, &self.verlet.wl);
        let zeta = self.settings.prepared.zeta;
        let kn = self.settings.prepared.kn;
        chunks
            .par_iter()
            .zip(nb_parts)
            .zip(wl_parts)
            .enumerate()
            .for_each(|(c, ((ch, out), wout))| {
                let (mut k, mut kw) = (0, 0);
                for (o, (&count, &wcount)) in ch.counts.iter().zip(&ch.wcounts).enumerate() {
                    let i = c * GRAIN + o;
                    // Carry the history of surviving pairs (both lists sorted by partner).
                    let old = &old_nb[old_start[i] as usize..old_start[i + 1] as usize];
                    let mut q = 0;
                    for &(j, b) in &ch.pairs[k..k + count as usize] {
                        while q < old.len() && old[q].j < j {
                            q += 1;
                        }
                        let hist = if q < old.len()
                            && old[q].j == j
                            && old[q].bond == NO_BOND
                            && b == NO_BOND
                        {
                            old[q].hist
                        } else {
                            History::default()
                        };
                        let ju = j as usize;
                        let m_red = reduced_mass(p.mass[i], p.fixed[i], p.mass[ju], p.fixed[ju]);
                        out[k] = PairSlot {
                            j,
                            bond: b,
                            damp: lsd::dashpot(zeta, m_red, kn),
                            hist,
                        };
                        k += 1;
                    }
                    let oldw = &old_wl[old_wl_start[i] as usize..old_wl_start[i + 1] as usize];
                    for &w in &ch.walls[kw..kw + wcount as usize] {
                        let hist = oldw
                            .iter()
                            .find(|s| s.wall == w)
                            .map_or(History::default(), |s| s.hist);
                        wout[kw] = WallSlot {
                            wall: w,
                            damp: lsd::dashpot(zeta, p.mass[i], kn),
                            hist,
                        };
                        kw += 1;
                    }
                }
            });
        drop(chunks);
        drop((old_start, old_wl_start));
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
        let pairs = self.verlet.nb.len();
        exact(&mut self.verlet.pair_load, pairs, PairLoad::default());
        // Reverse index: for each particle, the pairs where it is the partner, in pair order.
        self.verlet.rev_start.fill(0);
        for s in &self.verlet.nb {
            self.verlet.rev_start[s.j as usize + 1] += 1;
        }
        for i in 0..n {
            self.verlet.rev_start[i + 1] += self.verlet.rev_start[i];
        }
        exact(&mut self.verlet.rev, pairs, 0);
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

/// Makes `v` `len` copies of `x` in an allocation of exactly `len` (freeing the old one first
/// when its capacity differs), so that it neither over-allocates nor holds two buffers.
fn exact<T: Clone>(v: &mut Vec<T>, len: usize, x: T) {
    if v.capacity() == len {
        v.clear();
        v.resize(len, x);
    } else {
        *v = Vec::new();
        *v = vec![x; len];
    }
}
