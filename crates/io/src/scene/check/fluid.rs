//! The lattice fluid's stiffness against what the solids carry: the bonds' strength
//! (`fluid-softer-than-bonds`) and the skeleton's modulus (`fluid-softer-than-skeleton`).

use super::{Checker, Severity};

/// The largest bond stress over the lattice fluid's pressure scale that `check` accepts without
/// `fluid-softer-than-bonds`. The fluid carries only part of what the bonds carry: over the
/// silt runs of docs/scenarios.md its density swung ±0.9 % at a ratio of 0.14 (`silt-bed`'s
/// bed with 5 N bonds), ±7 % at 0.56 (silt-fast's packing, 0.05 N, τ = 0.6), ±25 % at 2.8
/// (`silt-fast`) and ±40 % at 14 (0.05 N, τ = 1), the last three with their paths refilled or
/// the packing lifted.
pub const BOND_STRESS_LIMIT: f64 = 0.25;

/// The smallest Skempton coefficient B = 1/(1 + n K_d/(ρ c_s²)) (the share of an undrained
/// change of mean stress the pore fluid takes) that `check` accepts without
/// `fluid-softer-than-skeleton`: below ½ the skeleton, not the fluid, takes most of it, where
/// water (B ≈ 1 for these sediments) takes nearly all. The limit is that statement of
/// poroelasticity, not a measured threshold: along a Δt sweep of sand-fast (docs/check.md) the
/// largest density swing of the first 5 ms followed the bubble's impulsive start (about its
/// Mach number) rather than B, so it does not place the limit.
pub const SKEMPTON_B_LIMIT: f64 = 0.5;

impl Checker<'_> {
    /// Judges the stress a bond carries before it fails against the lattice fluid's pressure
    /// scale ρ c_s² = ρ (h/Δt)²/3. The lattice fluid is weakly compressible: a pressure
    /// difference Δp changes its density by Δp/(ρ c_s²). Water holds a pushed, pore-sealed
    /// packing in place (lifting it would need a vacuum under it), so its bonds fail first; a
    /// lattice fluid whose pressure scale is below the bonds' stress thins instead, and a driven
    /// bubble lifts the whole bonded packing as a piston (docs/scenarios.md, Silt).
    pub(super) fn check_bond_stress(&mut self) {
        let d = &self.d;
        let (Some(stress), Some(pressure), Some(c_s), Some(ratio)) = (
            d.bond_stress_pa,
            d.fluid_pressure_pa,
            d.sound_speed_m_s,
            d.bond_stress_over_fluid_pressure,
        ) else {
            return;
        };
        let dt = d.dt_s;
        self.put("bond_stress_over_fluid_pressure", ratio);
        if ratio > BOND_STRESS_LIMIT {
            self.find(Severity::Warning, "fluid-softer-than-bonds", format!("a bond carries up to {stress:.3e} Pa (strength over its width 2 R_min b), {ratio:.3} × the lattice fluid's pressure scale ρ c_s² = {pressure:.3e} Pa (c_s = h/(√3 Δt) = {c_s:.3} m/s): a pressure difference of that size changes this fluid's density by {:.0} %, so where water would hold a pushed packing in place and let its bonds fail, this fluid gives way and a driven bubble lifts the bonded packing as a piston; lower lattice.dt below {:.3e} s (τ closer to ½ at this h)", 100.0 * ratio, dt * (ratio / BOND_STRESS_LIMIT).sqrt().recip()));
        }
    }

    /// Judges the lattice fluid's bulk modulus ρ c_s² against the packing's skeleton through
    /// Skempton's B (`ebullition_coupling::derived::Skeleton`), and names the Δt that reaches
    /// [`SKEMPTON_B_LIMIT`] at this h and viscosity.
    pub(super) fn check_skeleton(&mut self) {
        let (Some(sk), Some(tau), dt_now) = (self.d.skeleton.clone(), self.d.tau, self.d.dt_s)
        else {
            return;
        };
        let fluid = sk.fluid_modulus_pa;
        self.put("skeleton_modulus_pa", sk.modulus_pa);
        self.put("skempton_b", sk.skempton_b);
        self.put("skempton_b_water", sk.skempton_b_water);
        if sk.skempton_b < SKEMPTON_B_LIMIT {
            // ρ c_s² ∝ 1/Δt²: the fluid modulus B = limit needs, over today's.
            let needed = sk.porosity * sk.modulus_pa * SKEMPTON_B_LIMIT / (1.0 - SKEMPTON_B_LIMIT);
            let factor = (needed / fluid).sqrt();
            let dt = dt_now / factor;
            self.find(
                Severity::Warning,
                "fluid-softer-than-skeleton",
                format!(
                    "the lattice fluid's bulk modulus ρ c_s² = {fluid:.3e} Pa is {:.2e} of the grain skeleton's, K_d ≈ {:.3e} Pa (Z φ k_n/(2π b), Z = 4, porosity {:.3}): Skempton's B = {:.3} (water: {:.3}), so the skeleton, not the pore fluid, takes what a bubble or a compacting bed pushes, and the fluid's density swings by that pressure over ρ c_s²; lower lattice.dt to {dt:.3e} s or less ({factor:.1}× smaller; at this h and viscosity τ − ½ becomes {:.2e}) for B = {SKEMPTON_B_LIMIT}",
                    fluid / sk.modulus_pa,
                    sk.modulus_pa,
                    sk.porosity,
                    sk.skempton_b,
                    sk.skempton_b_water,
                    (tau - 0.5) / factor,
                ),
            );
        }
    }
}
