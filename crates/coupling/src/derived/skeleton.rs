//! The grain skeleton's stiffness against the lattice fluid's (`check`'s
//! `fluid-softer-than-skeleton`).
//!
//! Water is far stiffer than a sediment's skeleton: loaded faster than it can drain, the pore
//! water takes nearly all of a change of mean stress, and the skeleton little. Skempton's
//! coefficient says how much, B = 1/(1 + n K_d/K_f) for incompressible grains (porosity n, the
//! skeleton's drained bulk modulus K_d, the fluid's K_f). The lattice fluid's bulk modulus is
//! ρ c_s², with c_s = h/(√3 Δt): at the time steps a lattice can afford it is orders of
//! magnitude below water's 2.2 GPa, and B can fall far below water's ≈ 1. Then the skeleton,
//! not the pore fluid, takes what a bubble or a compacting bed pushes, and the fluid's density
//! swings by the pressure over ρ c_s².

use super::packing_area_fraction;
use crate::scene::Scene;
use std::f64::consts::PI;

/// Contacts per grain in the skeleton's modulus: 4, the isostatic coordination of a 2D
/// frictionless packing (frictional packings hold 3 to 4, so 4 bounds the modulus from above).
pub const COORDINATION: f64 = 4.0;

/// Water's bulk modulus at 20 °C (Pa): the real pore fluid's stiffness, for comparison.
pub const WATER_BULK_MODULUS_PA: f64 = 2.2e9;

/// The skeleton's stiffness against the lattice fluid's.
#[derive(Clone, Debug, PartialEq)]
pub struct Skeleton {
    /// The packing's drained bulk modulus K_d (Pa), its affine estimate Z φ k_n/(2π b): every
    /// contact of stiffness k_n (N/m over the thickness b) compressed as the mean strain says,
    /// Z = [`COORDINATION`] contacts per grain at solid fraction φ. Affine motion bounds the
    /// modulus from above (a real packing also rearranges), so B below bounds from below.
    pub modulus_pa: f64,
    /// The packing's porosity n = 1 − φ.
    pub porosity: f64,
    /// The lattice fluid's bulk modulus ρ c_s² (Pa) it is weighed against.
    pub fluid_modulus_pa: f64,
    /// Skempton's B with the lattice fluid, 1/(1 + n K_d/(ρ c_s²)).
    pub skempton_b: f64,
    /// Skempton's B with water (bulk modulus [`WATER_BULK_MODULUS_PA`]).
    pub skempton_b_water: f64,
}

/// The skeleton of the scene's packing against the lattice fluid's bulk modulus
/// `fluid_modulus_pa` = ρ c_s²; `None` without a packing or a `[dem]` section. Bonded
/// packings take the stiffer of the contact and bond normal stiffnesses.
pub(super) fn skeleton(s: &Scene, fluid_modulus_pa: f64) -> Option<Skeleton> {
    let dem = s.dem.as_ref()?;
    let phi = packing_area_fraction(s).filter(|&p| p > 0.0 && p < 1.0)?;
    let k_n = s.bonds.as_ref().map_or(dem.normal_stiffness, |b| {
        b.normal_stiffness.max(dem.normal_stiffness)
    });
    let modulus_pa = COORDINATION * phi * k_n / (2.0 * PI * s.domain.thickness);
    let porosity = 1.0 - phi;
    let b = |k_f: f64| 1.0 / (1.0 + porosity * modulus_pa / k_f);
    Some(Skeleton {
        modulus_pa,
        porosity,
        fluid_modulus_pa,
        skempton_b: b(fluid_modulus_pa),
        skempton_b_water: b(WATER_BULK_MODULUS_PA),
    })
}
