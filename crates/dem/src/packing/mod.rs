//! Seeded packing generation, deposition under gravity, and the paper's skeletons.
//!
//! [`generate`] draws radii uniformly in a range (seeded PCG stream), scatters the centres in a
//! rectangle and then removes every overlap by collective rearrangement: each sweep moves both
//! disks of each overlapping pair apart by half their overlap (radii inflated by the requested
//! gap, applied at once: Gauss–Seidel), pushes disks out of obstacles (e.g. the bubble) and back
//! inside the region, until no inflated overlap is left. The region's edges (on the axes that
//! are not periodic) keep the same gap from the disks as the disks keep from each other: a disk
//! generated in contact with a wall is an artefact of the generator (the fluid between it and
//! the wall would be sealed off from the start). It reaches area fractions up to about
//! 0.8 (2D random close packing of polydisperse disks is ≈ 0.84); beyond that it reports
//! [`DemError::Packing`](crate::DemError::Packing).
//!
//! [`deposit`] lets a packing fall under gravity in a box until it is at rest.
//!
//! ```
//! use ebullition_dem::packing::{generate, PackingSpec, PackingTarget};
//! use glam::DVec2;
//! let spec = PackingSpec {
//!     target: PackingTarget::AreaFraction { fraction: 0.5 },
//!     ..PackingSpec::new(DVec2::ZERO, DVec2::splat(0.02), 1e-3, 1.5e-3, 2650.0, 7)
//! };
//! let disks = generate(&spec)?;
//! assert!(disks.len() > 20);
//! # Ok::<(), ebullition_dem::DemError>(())
//! ```

mod bed;
mod deposition;
mod generator;

pub use bed::{bench_bed, sequential_bed};
pub use deposition::{Deposition, MAX_DEPOSITION_STEPS, deposit};
pub use generator::{MAX_DISKS, drawn_radii, generate};

use glam::DVec2;

/// How many disks a packing has.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub enum PackingTarget {
    /// Disks are added until their area reaches this fraction of the free region.
    AreaFraction {
        /// Solid area / (region area − obstacle area).
        fraction: f64,
    },
    /// Exactly this many disks.
    Count {
        /// The number of disks.
        count: usize,
    },
}

/// A circular region kept free of disks (a bubble), with its own gap.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// Centre (m).
    pub centre: DVec2,
    /// Radius (m), the gap included.
    pub radius_m: f64,
}

/// What to generate.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PackingSpec {
    /// Lower-left corner of the region (m).
    pub region_min: DVec2,
    /// Upper-right corner of the region (m).
    pub region_max: DVec2,
    /// Smallest radius (m).
    pub radius_min_m: f64,
    /// Largest radius (m).
    pub radius_max_m: f64,
    /// Grain density (kg/m³). Default in the presets: `2650.0` (quartz).
    pub density_kg_m3: f64,
    /// How many disks.
    pub target: PackingTarget,
    /// The smallest surface gap left between disks, and between a disk and the region's
    /// edges, as a fraction of the smallest radius of the range (`radius_min_m`).
    /// Default: `1e-3`.
    #[serde(default = "default_gap")]
    pub gap_fraction: f64,
    /// Regions kept free (bubbles). Default: none.
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
    /// Out-of-plane thickness b (m). Default: `1.0`.
    #[serde(default = "default_thickness")]
    pub thickness_m: f64,
    /// Seed of the PCG stream.
    pub seed: u64,
}

fn default_gap() -> f64 {
    1e-3
}
fn default_thickness() -> f64 {
    1.0
}

impl PackingSpec {
    /// A spec with area fraction 0.5, gap 1e-3, no obstacles, b = 1 m.
    pub fn new(min: DVec2, max: DVec2, r_min: f64, r_max: f64, density: f64, seed: u64) -> Self {
        Self {
            region_min: min,
            region_max: max,
            radius_min_m: r_min,
            radius_max_m: r_max,
            density_kg_m3: density,
            target: PackingTarget::AreaFraction { fraction: 0.5 },
            gap_fraction: default_gap(),
            obstacles: Vec::new(),
            thickness_m: default_thickness(),
            seed,
        }
    }
}

/// The paper's sand skeleton (§4.2a): 527 grains, R uniform in 1.5–2.5 mm, in 0.1 × 0.1 m
/// (area fraction ≈ 0.68), quartz.
pub fn sand_skeleton(seed: u64) -> PackingSpec {
    PackingSpec {
        target: PackingTarget::Count { count: 527 },
        ..PackingSpec::new(DVec2::ZERO, DVec2::splat(0.1), 1.5e-3, 2.5e-3, 2650.0, seed)
    }
}

/// The paper's silt skeleton (§4.2b): 823 grains, R uniform in 15–25 µm, in 1 × 2 mm
/// (area fraction ≈ 0.53), quartz.
pub fn silt_skeleton(seed: u64) -> PackingSpec {
    PackingSpec {
        target: PackingTarget::Count { count: 823 },
        ..PackingSpec::new(
            DVec2::ZERO,
            DVec2::new(1e-3, 2e-3),
            15e-6,
            25e-6,
            2650.0,
            seed,
        )
    }
}
