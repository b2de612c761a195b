//! The scene's `"flow"` edge pairs: a plane Poiseuille channel set up from the scene alone, in
//! lattice units (h = Δt = ρ₀ = 1, so SI and lattice values coincide).

use ebullition_coupling::scene::*;
use ebullition_coupling::*;
use ebullition_lbm::{EdgeKind, Edges};

/// Channel length and height (cells), relaxation time, centre-line inflow speed (h/Δt).
const L: usize = 40;
const H: usize = 20;
const TAU: f64 = 0.8;
const U: f64 = 0.01;

/// A channel along x: walls below and above, a parabolic inflow on the left, the outflow at the
/// reference pressure on the right.
fn channel() -> Scene {
    let mut scene = Scene::new("channel", Domain::new(L as f64, H as f64), Run::new(1e9))
        .with_lattice(LatticeSection::new(1.0, 1.0, TAU));
    scene.fluid.density = 1.0;
    scene.fluid.viscosity = (TAU - 0.5) / 3.0;
    scene.environment.gravity = 0.0;
    scene.domain.x_edges = EdgePair::Flow;
    scene.domain.inflow = Some(Inflow {
        profile: InflowProfile::Parabolic,
        speed: U,
    });
    scene.domain.outflow = Some(Outflow { pressure: 0.0 });
    scene
}

/// The scene's flow pair is the lattice's velocity and pressure edges, bit for bit.
#[test]
fn a_flow_pair_is_the_lattice_velocity_and_pressure_edges() {
    let mut from_scene = Simulation::from_scene(&channel()).unwrap();
    let mut walls = channel();
    walls.domain.x_edges = EdgePair::Wall;
    (walls.domain.inflow, walls.domain.outflow) = (None, None);
    let edges = Edges {
        left: EdgeKind::Velocity {
            profile: ebullition_lbm::InflowProfile::Parabolic { u_max: U },
        },
        right: EdgeKind::Pressure { rho: 1.0 },
        bottom: EdgeKind::Wall,
        top: EdgeKind::Wall,
    };
    let mut by_hand = Simulation::builder(&walls).edges(edges).build().unwrap();
    for _ in 0..200 {
        from_scene.step().unwrap();
        by_hand.step().unwrap();
    }
    let (a, b) = (
        from_scene.fluid_fields().unwrap(),
        by_hand.fluid_fields().unwrap(),
    );
    assert_eq!(a.ux, b.ux);
    assert_eq!(a.density, b.density);
}

/// Developed plane Poiseuille flow: u(y) = 4 U y (H − y)/H² with the walls half a cell outside
/// the fluid cells, and a pressure gradient dp/dx = −8 μ U/H². The tolerances are the method's:
/// the bounce-back walls and the edges are second order (H = 20: 0.25 %), and the pressure drop
/// compresses the lattice fluid along the channel by 3 Δp/ρ₀ = 0.24 %, which the mass flux
/// turns into as large a change of speed. Measured: the profile 0.10 % of U off, dp/dx −0.24 %,
/// the mass flux +0.000 %.
#[test]
fn a_channel_from_the_scene_develops_poiseuille_flow() {
    let mut sim = Simulation::from_scene(&channel()).unwrap();
    // Several viscous times H²/ν = 1 333 steps.
    for _ in 0..8000 {
        sim.step().unwrap();
    }
    let f = sim.fluid_fields().unwrap();
    let at = |i: usize, j: usize| i + L * j;
    let parabola = |j: usize| {
        let y = j as f64 + 0.5;
        4.0 * U * y * (H as f64 - y) / (H * H) as f64
    };
    // The profile half-way along, against the parabola: within 1 % of U. (Within about H/2 of
    // the inflow and the outflow the edges bend it: by up to 14 % of the local parabola in the
    // cells next to the walls, 2.6 % on the centre line five cells from the outflow.)
    let i = L / 2;
    let worst = (0..H)
        .map(|j| (f.ux[at(i, j)] - parabola(j)).abs() / U)
        .fold(0.0, f64::max);
    eprintln!("profile: worst {:.3} % of U", 100.0 * worst);
    assert!(worst < 0.01, "profile off the parabola by {worst:.2e} U");
    // The pressure gradient between two interior columns (p = ρ c_s², lattice), against
    // 8 μ U/H²: within 2 %.
    let (i0, i1) = (L / 4, 3 * L / 4);
    let mean_rho = |i: usize| (0..H).map(|j| f.density[at(i, j)]).sum::<f64>() / H as f64;
    let gradient = (mean_rho(i0) - mean_rho(i1)) / 3.0 / (i1 - i0) as f64;
    let expected = 8.0 * (TAU - 0.5) / 3.0 * U / (H * H) as f64;
    let error = gradient / expected - 1.0;
    eprintln!("dp/dx: {:+.3} %", 100.0 * error);
    assert!(error.abs() < 0.02, "dp/dx off by {:.2} %", 100.0 * error);
    // The mass flux through the last column, against the inflow's ⅔ U H at ρ₀ = 1: within 0.5 %.
    let flux: f64 = (0..H)
        .map(|j| f.density[at(L - 1, j)] * f.ux[at(L - 1, j)])
        .sum();
    let inflow: f64 = (0..H).map(parabola).sum();
    let error = flux / inflow - 1.0;
    eprintln!("mass flux: {:+.3} %", 100.0 * error);
    assert!(
        error.abs() < 0.005,
        "mass flux off by {:.2} %",
        100.0 * error
    );
}

/// The flow pair's inflow speed enters the velocity scale, so that `check` estimates the Mach
/// number of a channel with no bubble.
#[test]
fn the_inflow_sets_the_velocity_scale() {
    let d = derived(&channel());
    assert_eq!(ebullition_coupling::derived::velocity_scale(&channel()), U);
    assert!(d.mach.is_some_and(|m| (m - U * 3f64.sqrt()).abs() < 1e-12));
}
