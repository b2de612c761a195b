//! The buffers a build allocates, counted item by item ([`Memory`]).

use super::grain_count;
use crate::phases::grains::implicit_grains;
use crate::scene::{GrainCoupling, KernelChoice, Scene};
use std::f64::consts::PI;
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
    /// Markers, their stencils and the forcing's per-marker workspace.
    pub ibm_markers_bytes: usize,
    /// The DEM's particle arrays and the grain phase's per-grain state.
    pub grains_bytes: usize,
    /// The grains' partially saturated cells: per covered (cell, grain) pair the coupling's
    /// entry and the lattice's cover (cell, body, weight, velocity, exchange), for the disks'
    /// areas plus their ring of cut cells.
    pub psm_cover_bytes: usize,
}

impl Memory {
    /// All buffers together.
    pub fn total_bytes(&self) -> usize {
        self.populations_bytes
            + self.force_field_bytes
            + self.solid_mask_bytes
            + self.links_bytes
            + self.moment_buffers_bytes
            + self.ibm_cells_bytes
            + self.ibm_markers_bytes
            + self.grains_bytes
            + self.psm_cover_bytes
    }
}

/// f64 values per marker in the forcing's workspace (ρ, u, the strengths, the residuals and
/// the search directions: `ebullition_ibm`'s `Workspace`).
const WORKSPACE_F64_PER_MARKER: usize = 13;
/// f64 values per marker in `ebullition_ibm::Markers` (x, y, v, ds, n̂).
const MARKER_F64: usize = 7;

/// The buffers [`crate::Simulation::from_scene`] allocates for `scene` (see [`Memory`]).
pub(super) fn memory(s: &Scene, markers: usize) -> Memory {
    let f64s = size_of::<f64>();
    let grains = grain_count(s);
    // The DEM's particle arrays (`ebullition_dem::Particles`): position, velocity, extra force
    // (DVec2); angle, ω, R, m, I, added mass and inertia, extra torque (f64); material (u16);
    // fixed (bool). The grain phase: acceleration history, response mass, start velocity,
    // base added mass, breakage step, initial half.
    let particle = 3 * size_of::<glam::DVec2>() + 8 * f64s + size_of::<u16>() + size_of::<bool>();
    let phase = size_of::<ebullition_ibm::AccelerationHistory>()
        + size_of::<[[f64; 3]; 3]>()
        + size_of::<(glam::DVec2, f64)>()
        + size_of::<(f64, f64)>()
        + size_of::<u64>()
        + size_of::<bool>();
    let mut m = Memory {
        grains_bytes: if s.dem.is_some() {
            grains * (particle + phase)
        } else {
            0
        },
        ..Memory::default()
    };
    let Some((nx, ny)) = s.lattice_size() else {
        return m;
    };
    let n = nx * ny;
    m.populations_bytes = 2 * 9 * n * f64s;
    m.force_field_bytes = 2 * n * f64s;
    m.solid_mask_bytes = n * size_of::<bool>();
    // Codes (u32 per cell), row starts (ny + 1), one (cell, code) fix-up per cell next to a
    // wall, the edge velocities ([f64; 2] per cell along each of the four edges).
    let walls_x = s.domain.x_edges == crate::scene::EdgePair::Wall;
    let walls_y = s.domain.y_edges == crate::scene::EdgePair::Wall;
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
        let h = s.lattice.as_ref().map_or(1.0, |l| l.spacing);
        let kappa = s.ibm.hydraulic_radius_factor;
        let pairs_of = |r_m: f64| {
            let r = kappa * r_m / h;
            PI * r * r + 2.0 * PI * r
        };
        let pairs: f64 = s.grain.iter().map(|g| pairs_of(g.radius)).sum::<f64>()
            + s.packing.as_ref().map_or(0.0, |p| {
                p.count as f64 * pairs_of(0.5 * (p.radius_min + p.radius_max))
            });
        // SolidEntry (cell, body, fraction, velocity) and, per pair, the cover's cell, body,
        // weight, velocity and exchange, and per cell its index, code and pair start.
        let per_pair = size_of::<ebullition_lbm::SolidEntry>()
            + 2 * size_of::<u32>()
            + f64s
            + 2 * size_of::<[f64; 2]>()
            + 3 * size_of::<u32>();
        m.psm_cover_bytes = (pairs * per_pair as f64) as usize;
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
        // Markers (7 f64), stencil (base and row u32, support weights in x and y), the
        // forcing's workspace and the marker's band entry (u32).
        let per_marker = (MARKER_F64 + WORKSPACE_F64_PER_MARKER + 2 * support) * f64s + 3 * u32s;
        m.ibm_markers_bytes = markers * per_marker;
    }
    m
}
