//! A-priori bounds of a system's size: the heap it holds ([`memory_bound_bytes`]), its Verlet
//! pairs ([`candidate_pairs_bound`]) and the bonds a gap tolerance creates
//! ([`bonded_pairs_bound`]), from the particle count and the radius range alone, so that a
//! caller can refuse a system before building it.

use super::verlet::{GRAIN, PairSlot, RebuildChunk, WallSlot};
#[cfg(doc)]
use super::{BondCreation, Dem, DemConfig};
use crate::bond::{Bond, Breakage};
use crate::contact::linear_spring_dashpot::PairLoad;
use crate::neighbour::CellList;
use crate::wall::Wall;
use glam::DVec2;
use std::mem::size_of;

/// All n(n − 1)/2 pairs of `n` particles, saturating.
fn all_pairs(n: usize) -> usize {
    if n.is_multiple_of(2) {
        (n / 2).saturating_mul(n.saturating_sub(1))
    } else {
        n.saturating_mul((n - 1) / 2)
    }
}

/// ⌊n k / 2⌋ pairs, saturating, at most all of them.
fn half_of(n: usize, k: usize) -> usize {
    let pairs = if n.is_multiple_of(2) {
        (n / 2).saturating_mul(k)
    } else {
        n.saturating_mul(k) / 2
    };
    pairs.min(all_pairs(n))
}

/// An upper bound of the bonds that [`crate::BondCreation::GapTolerance`] creates among
/// `particles` non-overlapping disks with radii in [`r_min`, `r_max`] (m): pairs whose
/// surfaces are closer than `gap_tolerance` × the smaller radius.
///
/// Around a disk i of radius R ≤ r_max, its bonded neighbours j lie at centre distances
/// d_j ∈ [R + r_j, R + r_j (1 + g)] and do not overlap each other. Two of them, j and k, are
/// then seen from i's centre at an angle θ with, by the law of cosines and
/// |x_j − x_k| ≥ r_j + r_k, cos θ ≤ 1 − ((r_j + r_k)² − (d_j − d_k)²) / (2 d_j d_k). The
/// least such angle θ_min, over the radii r_min and r_max of j and k and the distances their
/// intervals allow, with R = r_max (a larger disk sees its neighbours at smaller angles), spaces
/// the neighbours around the circle, so that at most K = ⌊2π / θ_min⌋ of them are bonded to i.
/// Each bond is counted from both ends, hence ⌊n K / 2⌋, and never more than all pairs (the
/// answer also where the radii or the tolerance are not valid). Equal disks touching (g → 0)
/// give θ_min = 60° and K = 6, the hexagonal packing's six neighbours; the small overlaps of
/// a real packing (≪ r_min) change this little.
pub fn bonded_pairs_bound(particles: usize, r_min: f64, r_max: f64, gap_tolerance: f64) -> usize {
    let n = particles;
    if !(r_min > 0.0
        && r_max >= r_min
        && r_max.is_finite()
        && gap_tolerance >= 0.0
        && gap_tolerance.is_finite())
    {
        return all_pairs(n);
    }
    let big = r_max;
    // The largest cos θ for neighbours of radii a and b: the distance difference as large and
    // the distances as large as their intervals allow.
    let cos_max = |a: f64, b: f64| {
        let (near_a, far_a) = (big + a, big + a * (1.0 + gap_tolerance));
        let (near_b, far_b) = (big + b, big + b * (1.0 + gap_tolerance));
        let spread = (far_b - near_a).abs().max((far_a - near_b).abs());
        let spread = spread.min(a + b);
        1.0 - ((a + b).powi(2) - spread * spread) / (2.0 * far_a * far_b)
    };
    let cos = cos_max(r_min, r_min)
        .max(cos_max(r_min, r_max))
        .max(cos_max(r_max, r_max));
    let theta = cos.clamp(-1.0, 1.0).acos();
    // A hexagonal ring's exact 6 must not round down to 5.
    let k = (std::f64::consts::TAU / theta * (1.0 + 1e-12)).floor();
    if !(k.is_finite() && k < usize::MAX as f64) {
        return all_pairs(n);
    }
    half_of(n, k as usize)
}

/// An upper bound of the Verlet list's candidate pairs (i < j) of `particles` non-overlapping
/// disks with radii in [`r_min`, `r_max`] (m) and the skin `skin_fraction` × `r_max` (as
/// [`DemConfig::skin_fraction`]), bonds not included: **add the number of bonds** for a bonded
/// system (a bonded pair is always a candidate, however far apart).
///
/// A pair is a candidate when its centres are closer than ρ = 2 r_max + skin. Shrink every
/// disk to radius r_min (they still do not overlap): those centred within ρ of a disk lie
/// inside the circle of radius ρ + r_min around it, and the density of a packing of equal
/// disks in the plane is at most π/√12 (Thue, Fejes Tóth: the 2D packing density bound), so
/// at most K = ⌊(π/√12)((ρ + r_min)/r_min)²⌋ − 1 centres besides its own are that close.
/// Each pair is counted from both ends, hence ⌊n K / 2⌋, and never more than all
/// n(n − 1)/2 pairs (also the answer when the radii or the skin are not valid: positive,
/// r_min ≤ r_max, finite). The small overlaps of a real packing (≪ r_min) change this little.
pub fn candidate_pairs_bound(
    particles: usize,
    r_min: f64,
    r_max: f64,
    skin_fraction: f64,
) -> usize {
    let n = particles;
    let all = all_pairs(n);
    if !(r_min > 0.0
        && r_max >= r_min
        && r_max.is_finite()
        && skin_fraction >= 0.0
        && skin_fraction.is_finite())
    {
        return all;
    }
    let rho = 2.0 * r_max + skin_fraction * r_max;
    let ratio = (rho + r_min) / r_min;
    let density = std::f64::consts::PI / 12f64.sqrt();
    let k = (density * ratio * ratio).floor() - 1.0;
    if k.is_nan() || k >= usize::MAX as f64 {
        return all;
    }
    half_of(n, k.max(0.0) as usize)
}

/// An upper bound of the heap bytes a [`Dem`] holds at its peak, in [`Dem::new`] and in every
/// [`Dem::step`] (or [`Dem::advance`]) after, for `particles` particles, at most `pairs`
/// Verlet candidate pairs (i < j, bonded ones included; [`Dem::candidate_pairs`] over the run,
/// or [`candidate_pairs_bound`] plus the bonds in advance), `bonds` bonds (the pairs found by
/// [`BondCreation::GapTolerance`] or the length of [`BondCreation::Explicit`]'s list) and
/// `walls` walls. `None` when the bound overflows `usize`.
///
/// Counted, with [`size_of`] of each element: the particles' arrays and the walls moved in
/// (at their length: build them exactly, e.g. by cloning, or add their spare capacity), the
/// integrator's arrays, the two load arrays, the bonds with their slots, rotational
/// stiffnesses and the breakage record (allocated for every bond, as each breaks at most
/// once), and the Verlet list: reference positions, start arrays, pairs, pair loads, reverse
/// index, wall candidates (at most `particles` × `walls`), the cell list (at most
/// [`CellList::max_cells`] cells) and the rebuild's temporaries. The system allocates these
/// at their exact length; the only vectors that grow by `push` are the rebuild's candidate
/// chunks, counted at 3 × their length (a doubled buffer next to the old one while it
/// grows), and every vector is counted at 4 elements more than its length (the smallest
/// allocation of a growing vector). Time is split into phases — the bond search, then
/// construction and stepping, whose peak is a rebuild of the Verlet list or the index that
/// follows it — and the largest phase is the bound. Not counted: the caller's inputs that
/// the system does not keep (the explicit bond list, whose clone is counted) and the rayon
/// thread pool's own allocations (made once, when it starts).
pub fn memory_bound_bytes(
    particles: usize,
    pairs: usize,
    bonds: usize,
    walls: usize,
) -> Option<usize> {
    let n = particles;
    // Bytes of a vector of `len` elements of `size` bytes, with the smallest allocation's
    // slack (4 elements).
    let v = |len: usize, size: usize| len.checked_add(4)?.checked_mul(size);
    let sum = |parts: &[Option<usize>]| {
        parts
            .iter()
            .try_fold(0usize, |acc, &part| acc.checked_add(part?))
    };
    let (v2, f, u) = (size_of::<DVec2>(), size_of::<f64>(), size_of::<u32>());
    let n1 = n.checked_add(1)?;
    let wall_slots = n.checked_mul(walls)?;
    let chunks = n.div_ceil(GRAIN);
    // Held throughout: the particles' arrays (3 vectors, 8 scalars, the material tag and the
    // fixed flag), the walls, and the bonds with their slots, stiffnesses and breakages.
    let particles_bytes = sum(&[
        v(n, v2)?.checked_mul(3),
        v(n, f)?.checked_mul(8),
        v(n, size_of::<u16>()),
        v(n, size_of::<bool>()),
    ]);
    let bonds_bytes = sum(&[
        v(bonds, size_of::<Bond>()),
        v(bonds, u),
        v(bonds, f),
        v(bonds, size_of::<Breakage>()),
    ]);
    let held = sum(&[particles_bytes, v(walls, size_of::<Wall>()), bonds_bytes])?;
    // A cell list for n particles: starts, cursor, each particle's cell and the sorted items.
    let cells = CellList::max_cells(n);
    let cell_list = sum(&[
        v(cells.checked_add(1)?, u),
        v(cells, u),
        v(n, u)?.checked_mul(2),
    ]);
    // Phase 1, the bond search: its cell list and the bond pairs (i, j).
    let search = sum(&[Some(held), cell_list, v(bonds, size_of::<(usize, usize)>())])?;
    // Phase 2, from construction on: the integrator (3 vectors and 5 scalars a particle), the
    // scratch and included loads (a vector and a scalar each), the reference positions, the
    // three start arrays and the cell list.
    let base = sum(&[
        Some(held),
        v(n, v2)?.checked_mul(3),
        v(n, f)?.checked_mul(5),
        v(n, v2 + f)?.checked_mul(2),
        v(n, v2),
        v(n1, u)?.checked_mul(3),
        cell_list,
    ])?;
    let list = sum(&[
        v(pairs, size_of::<PairSlot>()),
        v(wall_slots, size_of::<WallSlot>()),
    ])?;
    // A rebuild holds the old list throughout (its old starts are the base's); then either
    // its first pass (the bonds' starts, the chunks with candidates still growing) or its
    // second (the new starts and the new list, next to the chunks at their final capacity and
    // each chunk's share of the new list).
    let chunk_list = v(chunks, size_of::<RebuildChunk>());
    let chunk_counts = v(n, u)?
        .checked_add(chunks.checked_mul(4 * u)?)?
        .checked_mul(2);
    let grown = |len: usize, factor: usize, size: usize| {
        len.checked_mul(factor)?
            .checked_add(chunks.checked_mul(4)?)?
            .checked_mul(size)
    };
    let first_pass = sum(&[
        v(n1, u),
        chunk_list,
        chunk_counts,
        grown(pairs, 3, size_of::<(u32, u32)>()),
        grown(wall_slots, 3, u),
    ]);
    let second_pass = sum(&[
        v(n1, u)?.checked_mul(2),
        chunk_list,
        chunk_counts,
        grown(pairs, 2, size_of::<(u32, u32)>()),
        grown(wall_slots, 2, u),
        Some(list),
        v(chunks, size_of::<&mut [PairSlot]>())?.checked_mul(2),
    ]);
    let rebuild = list.checked_add(first_pass?.max(second_pass?))?;
    // After a rebuild: the list, the pair loads, the reverse index and its cursor.
    let indexed = sum(&[
        Some(list),
        v(pairs, size_of::<PairLoad>()),
        v(pairs, u),
        v(n, u),
    ])?;
    let stepping = base.checked_add(rebuild.max(indexed))?;
    Some(search.max(stepping))
}

#[cfg(test)]
mod tests {
    use super::{bonded_pairs_bound, candidate_pairs_bound, memory_bound_bytes};

    #[test]
    fn the_bounds_saturate_instead_of_overflowing() {
        assert_eq!(memory_bound_bytes(usize::MAX, 0, 0, 0), None);
        assert_eq!(memory_bound_bytes(1000, usize::MAX / 8, 0, 0), None);
        assert_eq!(memory_bound_bytes(1 << 40, 0, 0, 1 << 40), None);
        assert!(memory_bound_bytes(0, 0, 0, 0).is_some());
        // All pairs, when the radii give no better bound.
        assert_eq!(candidate_pairs_bound(5, 0.0, 1.0, 0.2), 10);
        assert_eq!(candidate_pairs_bound(5, f64::NAN, 1.0, 0.2), 10);
        assert_eq!(
            candidate_pairs_bound(usize::MAX, 1e-300, 1.0, 0.2),
            usize::MAX
        );
        // Equal disks, skin 0.2 R: ρ = 2.2 R, K = ⌊0.9069 · 3.2²⌋ − 1 = 8 partners, 4 pairs each.
        assert_eq!(candidate_pairs_bound(1000, 1.0, 1.0, 0.2), 4000);
    }

    #[test]
    fn equal_touching_disks_have_six_bonded_neighbours() {
        // The hexagonal packing's six, three bonds per disk.
        assert_eq!(bonded_pairs_bound(1000, 1.0, 1.0, 0.0), 3000);
        assert_eq!(bonded_pairs_bound(1000, 1.0, 1.0, 0.02), 3000);
        // A gap tolerance of a whole radius lets a second shell in: θ_min = 33.6°, K = 10.
        assert_eq!(bonded_pairs_bound(1000, 1.0, 1.0, 1.0), 5000);
        // Invalid radii: all pairs.
        assert_eq!(bonded_pairs_bound(5, 0.0, 1.0, 0.02), 10);
        assert_eq!(bonded_pairs_bound(3, 1.0, 1.0, f64::INFINITY), 3);
    }

    /// The bonds that the gap test finds (the coupling's rule), counted by brute force.
    fn gap_bonds(position: &[glam::DVec2], radius: &[f64], gap: f64) -> usize {
        let mut bonds = 0;
        for i in 0..position.len() {
            for j in i + 1..position.len() {
                let d = (position[j] - position[i]).length();
                if d - radius[i] - radius[j] < gap * radius[i].min(radius[j]) {
                    bonds += 1;
                }
            }
        }
        bonds
    }

    #[test]
    fn the_bonded_bound_holds_on_packed_disks() {
        use crate::packing::{generate, sand_skeleton, silt_skeleton};
        // The paper's dense skeletons, radii 1.5–2.5 (a factor 5/3), gap tolerance 2 % and 10 %.
        for (spec, gap) in [(sand_skeleton(7), 0.02), (silt_skeleton(7), 0.1)] {
            let p = generate(&spec).unwrap();
            let bonds = gap_bonds(&p.position, &p.radius, gap);
            let bound = bonded_pairs_bound(p.len(), spec.radius_min_m, spec.radius_max_m, gap);
            assert!(bonds <= bound, "{bonds} bonds above the bound {bound}");
        }
        // A hexagonal packing of touching equal disks: six neighbours inside, the bound's own
        // count, at most 3 n bonds.
        let (mut position, mut radius) = (Vec::new(), Vec::new());
        for row in 0..20 {
            for col in 0..20 {
                let x = 2.0 * col as f64 + if row % 2 == 1 { 1.0 } else { 0.0 };
                position.push(glam::DVec2::new(x, row as f64 * 3f64.sqrt()));
                radius.push(1.0);
            }
        }
        let bonds = gap_bonds(&position, &radius, 0.02);
        assert_eq!(bonds, 3 * 400 - 2 * 20 - 2 * 20 + 1);
        assert!(bonds <= bonded_pairs_bound(400, 1.0, 1.0, 0.02));
    }
}
