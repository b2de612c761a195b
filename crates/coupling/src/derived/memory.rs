//! The buffers a build allocates, counted item by item ([`Memory`]).

use super::grain_count;
use crate::phases::grains::implicit_grains;
use crate::scene::{GrainCoupling, KernelChoice, Scene, Storage, Streaming};
use std::mem::size_of;

/// The buffers the build allocates (bytes), from the lattice, the fluid phase's buffers, the
/// immersed boundary and the DEM. Counted: every per-cell, per-marker and per-grain buffer;
/// not counted: contact and neighbour lists, whose size depends on the state.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Memory {
    /// The lattice's two population buffers, 2 × 9 f64 per cell.
    pub populations_bytes: usize,
    /// The lattice's force field, 2 f64 per cell.
    pub force_field_bytes: usize,
    /// The lattice's solid mask, 1 byte per cell.
    pub solid_mask_bytes: usize,
    /// The lattice's link rules: a u32 code per cell, the row starts, the boundary cells'
    /// fix-ups and the edge velocities.
    pub links_bytes: usize,
    /// The fluid phase's ρ, u_x, u_y buffers (3 f64 per cell).
    pub moment_buffers_bytes: usize,
    /// The immersed boundaries' per-cell scratch (2 f64 per cell each) and the implicit
    /// correction's fields (4 f64 per cell).
    pub ibm_cells_bytes: usize,
    /// Markers, their stencils and the forcing's per-marker workspace, and each body's state on
    /// the immersed boundary.
    pub ibm_markers_bytes: usize,
    /// The DEM's particle arrays and the grain phase's per-grain state.
    pub grains_bytes: usize,
    /// The grains' partially saturated cells: the lattice's dense cover (per cell), the
    /// sparse pairs of shared cells, and the rows each disk reaches.
    pub psm_cover_bytes: usize,
    /// The phases' small state, not itemised: the divergence guard, the step's bookkeeping,
    /// each bubble's own state (`SMALL_STATE_BYTES` plus `PER_BUBBLE_BYTES` each).
    pub small_state_bytes: usize,
}

/// The small state of every build, not itemised. Measured: 47–63 kB beyond the itemised
/// buffers on `tube` and `tube-fast` (two bubbles); rounded up.
pub const SMALL_STATE_BYTES: usize = 128 << 10;

/// The small state of one bubble, not itemised (its marker ring, stencils and history are
/// itemised; this covers the rest, rounded up from the `tube` measurement).
pub const PER_BUBBLE_BYTES: usize = 16 << 10;

impl Memory {
    /// All buffers together, saturating at `usize::MAX` (which then means: too many to count).
    pub fn total_bytes(&self) -> usize {
        [
            self.populations_bytes,
            self.force_field_bytes,
            self.solid_mask_bytes,
            self.links_bytes,
            self.moment_buffers_bytes,
            self.ibm_cells_bytes,
            self.ibm_markers_bytes,
            self.grains_bytes,
            self.psm_cover_bytes,
            self.small_state_bytes,
        ]
        .into_iter()
        .fold(0, usize::saturating_add)
    }
}

/// f64 values per marker in the forcing's workspace: ρ, u, the strengths, the residuals and
/// the search directions (13, `ebullition_ibm`'s `Workspace`), and the clustered passes' copy
/// in task order of ρ, the first slip, u and the strengths (7).
const WORKSPACE_F64_PER_MARKER: usize = 13 + 7;

/// u32 values per marker: the stencil's first cell, first row and general-table index, the
/// marker's band entry and its place in the clustered passes' task order.
const U32_PER_MARKER: usize = 5;
/// Bytes per body on the immersed boundary, besides its markers: 64 f64 of kinematics, loads,
/// response and history (the paper's `sand`, 20 markers on each of 717 bodies, needs about
/// 400 B per body beyond its markers).
const IBM_BODY_BYTES: usize = 64 * size_of::<f64>();

/// f64 values per marker in `ebullition_ibm::Markers` (x, y, v, ds, n̂).
const MARKER_F64: usize = 7;

/// The buffers [`crate::Simulation::from_scene`] allocates for `scene` (see [`Memory`]).
pub(super) fn memory(s: &Scene, markers: usize) -> Memory {
    let f64s = size_of::<f64>();
    let grains = grain_count(s);
    // The DEM's own bound (its particles, Verlet list, bonds, walls, cell list), from the
    // counts the 2D packing-density bound allows for the candidate pairs within 2 R_max + skin,
    // and the angular spacing of bonded neighbours for the bonds. The grain phase adds per grain: acceleration history, response
    // mass, start velocity, base added mass, breakage step, initial half, and the bond list it
    // hands over.
    let phase = size_of::<ebullition_ibm::AccelerationHistory>()
        + size_of::<[[f64; 3]; 3]>()
        + size_of::<(glam::DVec2, f64)>()
        + size_of::<(f64, f64)>()
        + size_of::<u64>()
        + size_of::<bool>();
    let mut m = Memory {
        small_state_bytes: SMALL_STATE_BYTES
            .saturating_add(s.bubble.len().saturating_mul(PER_BUBBLE_BYTES)),
        ..Memory::default()
    };
    if s.dem.is_some() && grains > 0 {
        let (r_min, r_max) = super::grain_radius_range(s);
        let skin = ebullition_dem::DemConfig::new(ebullition_dem::Domain::new(
            glam::DVec2::ZERO,
            glam::DVec2::ONE,
        ))
        .skin_fraction;
        let bonds = s.bonds.as_ref().map_or(0, |b| {
            ebullition_dem::bonded_pairs_bound(grains, r_min, r_max, b.gap_tolerance)
        });
        let pairs =
            ebullition_dem::candidate_pairs_bound(grains, r_min, r_max, skin).saturating_add(bonds);
        // The DEM counts `walls` candidates per grain. A grain is a candidate of a wall within
        // 2 R_max + skin of it, so of one wall of each pair where the domain is wider than
        // twice that; of both where it is not.
        let reach = 2.0 * (2.0 + skin) * r_max;
        let per_pair = |walls: bool, length: f64| match (walls, length > reach) {
            (false, _) => 0,
            (true, true) => 1,
            (true, false) => 2,
        };
        let walls = per_pair(!s.domain.x_edges.is_periodic(), s.domain.width)
            + per_pair(!s.domain.y_edges.is_periodic(), s.domain.height);
        m.grains_bytes = ebullition_dem::memory_bound_bytes(grains, pairs, bonds, walls)
            .unwrap_or(usize::MAX)
            .saturating_add(grains.saturating_mul(phase))
            .saturating_add(bonds.saturating_mul(size_of::<(usize, usize)>()));
    }
    let Some((nx, ny)) = s.lattice_size() else {
        return m;
    };
    // At most `scene::MAX_CELLS` cells in a valid scene, so the per-cell products below fit;
    // the counts that scale with bodies saturate.
    let n = nx.saturating_mul(ny);
    // Two f64 arrays, one in place; f32 storage builds its start in f64 and narrows it, so
    // an f64 and an f32 array live together then.
    let per_value = match s.lattice.as_ref().map(|l| (l.streaming, l.storage)) {
        Some((Streaming::TwoLattice, _)) => 2 * f64s,
        Some((_, Storage::F32)) => f64s + size_of::<f32>(),
        _ => f64s,
    };
    m.populations_bytes = 9 * n * per_value;
    m.force_field_bytes = 2 * n * f64s;
    m.solid_mask_bytes = n * size_of::<bool>();
    // Codes (u32 per cell), row starts (ny + 1), one (cell, code) fix-up per cell next to a
    // wall, the edge velocities ([f64; 2] per cell along each of the four edges).
    let walls_x = !s.domain.x_edges.is_periodic();
    let walls_y = !s.domain.y_edges.is_periodic();
    let boundary_cells = match (walls_x, walls_y) {
        (true, true) => 2 * (nx + ny) - 4,
        (true, false) => 2 * ny,
        (false, true) => 2 * nx,
        (false, false) => 0,
    };
    let u32s = size_of::<u32>();
    m.links_bytes = n * u32s
        + (ny + 1) * u32s
        + boundary_cells * 2 * u32s
        + 2 * (nx + ny) * size_of::<[f64; 2]>();
    m.moment_buffers_bytes = 3 * n * f64s;
    if s.coupling.grains == GrainCoupling::Psm && grains > 0 {
        m.psm_cover_bytes = psm_cover_bytes(s);
    }
    if markers > 0 {
        let implicit = implicit_grains(s) || (s.ibm.implicit_added_mass && !s.bubble.is_empty());
        // One immersed boundary (2 f64 scratch per cell); with implicit bodies a second one
        // and the correction's four fields.
        m.ibm_cells_bytes = if implicit { (2 + 2 + 4) * n } else { 2 * n } * f64s;
        let support = match s.ibm.kernel {
            KernelChoice::Peskin4 => 4,
            KernelChoice::Roma3 => 3,
            KernelChoice::Hat2 => 2,
        };
        // Markers (7 f64), the stencil's support weights in x and y, the forcing's workspace
        // and the u32 indices.
        let per_marker =
            (MARKER_F64 + WORKSPACE_F64_PER_MARKER + 2 * support) * f64s + U32_PER_MARKER * u32s;
        // Per body on the immersed boundary: its kinematics, loads, response and history in
        // the boundary and in the coupling.
        let bodies = s
            .bubble
            .len()
            .saturating_add(if s.coupling.grains == GrainCoupling::Psm {
                0
            } else {
                grains
            });
        m.ibm_markers_bytes = markers
            .saturating_mul(per_marker)
            .saturating_add(bodies.saturating_mul(IBM_BODY_BYTES));
    }
    m
}

/// The partially saturated cells' memory, bounded. Per cell of the lattice, the dense cover
/// (body, weight, velocity, received momentum: a u32 and five f64) and per row its span.
/// Per pair of the sparse list (cells two disks share, covered cells under a link rule), its
/// block's entry, the joined copy and the lattice's pair (cell, code, pair start, body,
/// weight, velocity, exchange). A shared cell lies in the ring of cut cells of at least one
/// of its disks unless two disks overlap by more than a cell, so the shared cells' pairs are
/// at most twice the ring's cells: a disk of radius r cells spans ⌊2r⌋ + 1 grid lines of
/// either direction at most, and crosses each at most twice, so it cuts at most
/// 4 (⌊2r⌋ + 1) cells. The cells
/// under a link rule add at most one pair each (the fix-up cells of two walls: 2 nx). Per disk
/// and row it reaches, its row entry.
fn psm_cover_bytes(s: &Scene) -> usize {
    let h = s.lattice.as_ref().map_or(1.0, |l| l.spacing);
    let (nx, ny) = s.lattice_size().unwrap_or((0, 0));
    let kappa = s.ibm.hydraulic_radius_factor;
    let disk = |r_m: f64| {
        let r = kappa * r_m / h;
        let ring = 4.0 * ((2.0 * r).floor() + 1.0);
        let rows = (2.0 * r).floor() + 2.0;
        (ring, rows)
    };
    let (mut ring, mut rows) = (0.0, 0.0);
    for g in &s.grain {
        let (p, r) = disk(g.radius);
        ring += p;
        rows += r;
    }
    let [packed_ring, packed_rows] = super::packed_sum(s, |r| {
        let (p, r) = disk(r);
        [p, r]
    });
    ring += packed_ring;
    rows += packed_rows;
    let sparse_pairs = 2.0 * ring + 2.0 * nx as f64;
    let entry = size_of::<ebullition_lbm::SolidEntry>();
    let u32s = size_of::<u32>();
    let f64s = size_of::<f64>();
    let per_cell = u32s + 5 * f64s;
    let per_row = 2 * u32s;
    let per_pair = 2 * entry + 5 * u32s + f64s + 2 * size_of::<[f64; 2]>();
    let per_disk_row = 2 * size_of::<(u32, i64)>();
    let dense = (nx * ny * per_cell + ny * per_row) as f64;
    // f64 to usize saturates: an absurd count reads as usize::MAX.
    (dense + sparse_pairs * per_pair as f64 + rows * per_disk_row as f64) as usize
}
