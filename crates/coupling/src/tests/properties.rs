//! Property tests over random small scenes: fluid mass is conserved and the momentum balance
//! between fluid and bodies holds over a coupled step.

use super::common::*;
use crate::scene::*;
use crate::*;
use glam::DVec2;
use proptest::prelude::*;

/// A random small scene: 24–40 × 24–40 cells of 0.2 mm, walls or periodic edges, τ (hence Δt
/// for water) and the operator drawn, one bubble and up to two grains placed apart, kernel drawn.
fn scene(
    nx: usize,
    ny: usize,
    periodic: bool,
    tau: f64,
    op: u8,
    kernel: u8,
    grains: usize,
    bx: f64,
) -> Scene {
    let h = 2e-4;
    let (w, hh) = (nx as f64 * h, ny as f64 * h);
    let mut s = empty("random", w, hh);
    // A tenth of g keeps every body below the Mach limit over the few steps at the largest Δt.
    s.environment.gravity = 0.981;
    let nu_lb = (tau - 0.5) / 3.0;
    s.lattice = Some(LatticeSection {
        collision: [Operator::Bgk, Operator::Trt, Operator::Mrt][op as usize % 3],
        ..lattice(h, nu_lb * h * h / 1e-6, tau)
    });
    s.ibm.kernel = [
        KernelChoice::Roma3,
        KernelChoice::Peskin4,
        KernelChoice::Hat2,
    ][kernel as usize % 3];
    // The DEM needs a periodic length of three interaction ranges (6.6 mm here): periodic
    // boxes get bubbles only.
    if periodic && grains == 0 {
        s.domain.x_edges = EdgePair::Periodic;
        s.domain.y_edges = EdgePair::Periodic;
    }
    s.bubble = vec![bubble(bx * w, 0.3 * hh, 1e-3)];
    if grains > 0 {
        s.dem = Some(sand_dem());
        s.ibm.hydraulic_radius_factor = 0.8;
        s.grain = (0..grains)
            .map(|k| Grain::new((0.25 + 0.5 * k as f64) * w, 0.75 * hh, 1e-3))
            .collect();
    }
    s
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    /// Bounce-back walls and periodic edges conserve mass exactly (the IBM force changes
    /// momentum, never mass): round-off over ~1000 cells of ρ ≈ 1 is below 1e-12 relative.
    /// In a periodic box the fluid's momentum change equals minus the raw marker reaction on
    /// all bodies, step by step (Newton's third law through the force field).
    #[test]
    fn mass_and_momentum_balance_over_coupled_steps(
        nx in 24usize..40, ny in 24usize..40, periodic in any::<bool>(),
        tau in 0.505f64..0.6, op in 0u8..3, kernel in 0u8..3, grains in 0usize..3,
        bx in 0.35f64..0.65,
    ) {
        let s = scene(nx, ny, periodic, tau, op, kernel, grains, bx);
        let mut sim = Simulation::from_scene(&s).unwrap();
        let mass0 = sim.fluid().unwrap().lattice.total_mass();
        let mut p_prev = sim.fluid_momentum_si().unwrap();
        for _ in 0..6 {
            sim.step().unwrap();
            let mass = sim.fluid().unwrap().lattice.total_mass();
            prop_assert!((mass / mass0 - 1.0).abs() < 1e-12, "mass {mass} vs {mass0}");
            let p = sim.fluid_momentum_si().unwrap();
            let dp = p - p_prev;
            p_prev = p;
            let mut reaction = DVec2::ZERO;
            if let Some(g) = sim.grains() {
                reaction += g.previous.as_ref().unwrap().0.force.iter().sum::<DVec2>();
            }
            if let Some(b) = sim.bubbles() {
                reaction += b.previous.as_ref().unwrap().0.force.iter().sum::<DVec2>();
                // The implicit added mass's correction of the fluid within the step.
                reaction += b.implicit_marker.force.iter().sum::<DVec2>();
            }
            let impulse = reaction * sim.dt_s();
            if s.domain.x_edges == EdgePair::Periodic {
                // Sums of ~1000 O(1e-6) lattice terms: 1e-9 of the impulse (or of a 1e-6
                // lattice momentum) is round-off.
                let scale = sim.units().momentum_si(DVec2::splat(1e-6)).length();
                prop_assert!(
                    (dp + impulse).length() < 1e-9 * scale.max(impulse.length()),
                    "fluid {dp:?} vs bodies {impulse:?}"
                );
            }
        }
    }
}
