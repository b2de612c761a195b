//! Channel runs of the lattice: an inflow–outflow channel's flux and profile, and solid rows
//! against wall edges.

use ebullition_lbm::{Collision, Guard, Lattice, LatticeConfig};
use ebullition_validation::runs::lbm as scenarios;

#[test]
fn parabolic_inflow_pressure_outflow_channel() {
    // Walls at y = 0, 16. At steady state the mass flux through every column equals the
    // inflow's (the velocity rule injects ρ₀ u_w per cell, corners included): exact up to
    // round-off. The developed profile mid-channel is the inflow parabola scaled by ρ₀/ρ: the
    // pressure drop (12 ν ū/H² per cell) leaves ρ ≈ 1.006 there, so u is 0.6 % low; 1 % bounds it.
    let r = scenarios::inflow_outflow_channel(64, 16, 0.8, Collision::trt(), 0.02, 20_000).unwrap();
    let err = r
        .measured
        .iter()
        .zip(&r.reference)
        .map(|(m, e)| (m - e).abs())
        .fold(0.0, f64::max)
        / r.u_max;
    assert!(err < 0.01, "profile error {err}");
    assert!(
        (r.flux_ratio - 1.0).abs() < 1e-9,
        "flux ratio {}",
        r.flux_ratio
    );
}

#[test]
fn solid_rows_act_like_walls() {
    // A channel bounded by solid rows in a periodic box is the same lattice problem as one
    // bounded by wall edges: half-way bounce-back either way, so the profiles agree to round-off.
    let (n, g) = (8, 1e-6);
    let walls = scenarios::poiseuille(
        n,
        0.7,
        Collision::trt(),
        g,
        scenarios::SteadyMethod::FromRest,
    )
    .unwrap();
    let mut l = Lattice::new(LatticeConfig::new(1, n + 2, 0.7).with_force([g, 0.0])).unwrap();
    let mut mask = vec![false; n + 2];
    mask[0] = true;
    mask[n + 1] = true;
    l.set_solid_mask(&mask).unwrap();
    l.advance(walls.steps, Guard::default()).unwrap();
    let (_, ux, _) = l.fields();
    for j in 0..n {
        assert!(
            (ux[j + 1] - walls.measured[j]).abs() < 1e-12 * walls.scale,
            "row {j}: {} vs {}",
            ux[j + 1],
            walls.measured[j]
        );
    }
    assert_eq!(ux[0], 0.0);
}
