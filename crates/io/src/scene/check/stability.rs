//! The limits the stability map measured (`ebullition stability`, docs/stability.md): the τ − ½
//! BGK and TRT hold with moving bodies (`collision-unstable`) and the lightest grains the
//! immersed boundary holds (`light-body` for grains).

use super::{Checker, GrainCoupling, Severity};
use crate::scene::Operator;

/// The largest τ − ½ at which BGK and TRT (τ⁻ ≤ 1) diverged on the stability map's scene
/// (docs/stability.md), its bodies moving, over its 0.3 s. Along the map's τ axis at fixed h and
/// Δt both diverged at every τ − ½ ≤ 1e-2 (grid Reynolds number 4.8 and above; Mach 0.3 in the
/// fluid between the bubble and the floor, where the sinking cluster presses the bubble, from
/// step 7 880 at 1e-5 to 26 599 at 1e-2) and held from 3e-2. Along its τ axis at fixed h and
/// viscosity (Δt ∝ τ − ½, so the grid Reynolds number stays and the Mach number follows Δt) they
/// diverged at 5e-3 and 1e-2 and ran from 2e-2: the limit follows τ − ½, not the grid Reynolds
/// number. MRT (τ⁻ ≤ 1) held both axes, to τ − ½ = 1e-5. Over 10 000 steps BGK and TRT held
/// down to 3e-4 and over 3 000 every point held: the limit is that of a run long enough to
/// reach the scene's hardest event.
pub const TAU_HALF_DIVERGED: f64 = 1e-2;

/// The smallest τ − ½ at which BGK and TRT ran the map's scene on both τ axes (see
/// [`TAU_HALF_DIVERGED`]): `check` warns below it.
pub const TAU_HALF_HELD: f64 = 2e-2;

/// The lightest grain-to-fluid density ratio at which grains on the immersed boundary ran the
/// stability map's scene its 30 000 steps: at 2.0 they ran but lost 12 of 15 bonds, at 2.65 9
/// (on partially saturated cells 9 and 3); at every ratio from 0.001 to 1.5 they diverged (Mach
/// in the fluid, from step 663 at 0.01 to 14 139 at 1.5), the implicit added mass on. The
/// bubble, on the same immersed boundary, held at every ratio from 0.001 to 2.65.
pub const LIGHT_GRAIN_RATIO_RAN: f64 = 2.0;

impl Checker<'_> {
    /// BGK and TRT below the τ − ½ the map found them to hold, in a scene with bodies that move
    /// (the map's divergences came where bodies pressed on each other; a fluid-only flow is not
    /// what it measured).
    pub(super) fn check_collision(&mut self) {
        let s = self.scene;
        let Some(l) = &s.lattice else { return };
        let moving = !s.bubble.is_empty() || self.grains_move();
        let tau_half = l.tau - 0.5;
        if !moving || l.collision == Operator::Mrt || tau_half >= TAU_HALF_HELD {
            return;
        }
        self.find(
            Severity::Warning,
            "collision-unstable",
            format!(
                "τ − ½ = {tau_half:.3e} on {:?} with bodies that move: on the stability map BGK and TRT diverged at every τ − ½ ≤ {TAU_HALF_DIVERGED:e}, at one Δt and at one viscosity, and ran from {TAU_HALF_HELD:e}, where MRT (τ⁻ ≤ 1) held to 1e-5 (docs/stability.md); use collision = \"mrt\" with tau_minus_max = 1, or τ − ½ ≥ {TAU_HALF_HELD:e} (at this h and ν, Δt × {:.3})",
                l.collision,
                TAU_HALF_HELD / tau_half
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
