//! The limits the stability map measured (`ebullition stability`, docs/stability.md): the grid
//! Reynolds number BGK and TRT hold (`grid-reynolds-unstable`) and the lightest grains the
//! immersed boundary holds (`light-body` for grains).

use super::{Checker, GrainCoupling, Severity};
use crate::scene::Operator;

/// The largest grid Reynolds number (`check`'s `grid_reynolds`: the velocity scale times h
/// over ν) at which BGK and TRT (τ⁻ ≤ 1) held the stability map's scene for its 30 000 steps
/// (0.3 s). Along the map's τ axis (fixed h and Δt) both held at τ − ½ ≥ 3e-2, where this
/// figure is 1.6, and diverged at τ − ½ ≤ 1e-2, where it is 4.8 and above: Mach 0.3 in the
/// fluid between the bubble and the floor, where the sinking cluster presses the bubble, from
/// step 7 880 (τ − ½ = 1e-5) to 26 599 (1e-2). TRT with τ⁻ up to 10 held at 1e-2 and diverged
/// at 3e-3. MRT (τ⁻ ≤ 1) held the same scene to τ − ½ = 1e-5 (grid Reynolds 4 785) at a largest
/// Mach number of 0.068. The map has one velocity scale: the limit is read as a grid Reynolds
/// number, the combination of τ and the lattice speed the two operators' stability depends on.
/// Over 10 000 steps the same operators held down to 3e-4 (grid Reynolds 160); over 3 000 every
/// point held: the limit is that of a run long enough to reach the scene's hardest event.
pub const GRID_REYNOLDS_STABLE: f64 = 1.6;

/// The grid Reynolds number at which BGK and TRT first diverged on the map (see
/// [`GRID_REYNOLDS_STABLE`]).
pub const GRID_REYNOLDS_DIVERGED: f64 = 4.8;

/// The lightest grain-to-fluid density ratio at which grains on the immersed boundary ran the
/// stability map's scene its 30 000 steps: at 2.0 they ran but lost 12 of 15 bonds, at 2.65 9
/// (on partially saturated cells 9 and 3); at every ratio from 0.001 to 1.5 they diverged (Mach
/// in the fluid, from step 663 at 0.01 to 14 139 at 1.5), the implicit added mass on. The
/// bubble, on the same immersed boundary, held at every ratio from 0.001 to 2.65.
pub const LIGHT_GRAIN_RATIO_RAN: f64 = 2.0;

impl Checker<'_> {
    /// BGK and TRT past the grid Reynolds number the map found them to hold, in a scene with
    /// bodies that move (the map's divergences came where bodies pressed on each other; a
    /// fluid-only flow is not what it measured).
    pub(super) fn check_grid_reynolds(&mut self) {
        let s = self.scene;
        let (Some(l), Some(re)) = (&s.lattice, self.d.grid_reynolds) else {
            return;
        };
        let moving = !s.bubble.is_empty()
            || s.packing.as_ref().is_some_and(|p| p.count > 0)
            || s.grain.iter().any(|g| !g.fixed);
        if !moving || l.collision == Operator::Mrt || re <= GRID_REYNOLDS_STABLE {
            return;
        }
        let tau_half = (l.tau - 0.5) * re / GRID_REYNOLDS_STABLE;
        self.find(
            Severity::Warning,
            "grid-reynolds-unstable",
            format!(
                "the grid Reynolds number is {re:.3} on {:?}: on the stability map BGK and TRT held to {GRID_REYNOLDS_STABLE} and diverged from {GRID_REYNOLDS_DIVERGED} on over 0.3 s (MRT held to 4 785; docs/stability.md); use collision = \"mrt\" (tau_minus_max = 1), or raise τ − ½ to {tau_half:.3e} at this h and Δt (a larger viscosity), or refine h",
                l.collision
            ),
        );
    }

    /// Grains on the immersed boundary lighter than the map found it to hold.
    pub(super) fn check_light_grains(&mut self) {
        let s = self.scene;
        if self.d.grain_coupling != Some(GrainCoupling::Ibm) {
            return;
        }
        let Some(dem) = &s.dem else { return };
        let packed = s.packing.as_ref().is_some_and(|p| p.count > 0);
        let lightest = s
            .grain
            .iter()
            .filter(|g| !g.fixed)
            .map(|g| g.density.unwrap_or(dem.density))
            .chain(packed.then_some(dem.density))
            .fold(f64::INFINITY, f64::min);
        let ratio = lightest / s.fluid.density;
        if ratio < LIGHT_GRAIN_RATIO_RAN {
            self.find(Severity::Warning, "light-body", format!("the lightest moving grain has ρ_s/ρ_f = {ratio:.3}: on the stability map grains on the immersed boundary diverged at every ratio from 0.001 to 1.5 and ran at 2.0 and 2.65, losing most of their bonds (docs/stability.md); coupling.grains = \"psm\" refuses grains below 1.2"));
        }
    }
}
