//! The benchmark scenes of docs/scenes/benchmarks, each run from its file alone: a fixed
//! cylinder in a channel with a parabolic inflow and a pressure outflow (Schäfer & Turek's 2D-1,
//! Re = 20), and a disk settling in a closed channel (Glowinski et al. 2001).

use ebullition_coupling::Simulation;
use ebullition_coupling::scene::Scene;

/// The scene file `name` of docs/scenes/benchmarks.
fn benchmark(name: &str) -> Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("docs/scenes/benchmarks")
        .join(name);
    ebullition_io::scene::read(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// Its drag coefficient c_D = 2 F_x/(ρ Ū² D b), averaged over the last 2 000 steps of the
/// file's 30 s, against the accepted 5.58 (Schäfer & Turek 1996; 5.57–5.59). The tolerance is
/// the partially saturated cells' at D = 20 cells, as `psm/schafer-turek-2d1` sets it: half a
/// cell of radius through the measured dc_D/dR, 3.5 % (docs/validation.md). Measured: 5.590,
/// +0.18 %, c_L 0.0119.
#[test]
fn the_cylinder_channel_scene_gives_the_benchmark_drag() {
    let scene = benchmark("cylinder-channel.toml");
    let mut sim = Simulation::from_scene(&scene).unwrap();
    let steps = scene.steps();
    let window = 2000;
    let (mut fx, mut fy) = (0.0, 0.0);
    for n in 0..steps {
        sim.step().unwrap();
        if n + window >= steps {
            let g = sim.grain_dynamics()[0];
            (fx, fy) = (fx + g.fx, fy + g.fy);
        }
    }
    let (u_mean, d) = (0.2, 0.1);
    let scale = 0.5 * scene.fluid.density * u_mean * u_mean * d * scene.domain.thickness;
    let (c_d, c_l) = (fx / window as f64 / scale, fy / window as f64 / scale);
    eprintln!(
        "c_D = {c_d:.4} ({:+.2} %), c_L = {c_l:.4}",
        100.0 * (c_d / 5.58 - 1.0)
    );
    assert!((c_d / 5.58 - 1.0).abs() < 0.035, "c_D = {c_d}");
    // The lift is small against the drag (0.0106 accepted; at D = 20 its size is resolved to
    // tens of percent only).
    assert!(c_l.abs() < 0.05 * c_d, "c_L = {c_l}");
}

/// The settling disk's peak particle Reynolds number ρ_s U d/μ over the file's 0.8 s, against
/// the published 17.3 (Glowinski et al. 2001: 17.27; Wan & Turek 2006: 17.15–17.45). The
/// tolerance is `psm/settling-disk`'s at d = 20 cells: the published spread, 0.9 %, plus a cell
/// of diameter, 1/d (docs/validation.md): 5.9 %.
#[test]
fn the_settling_disk_scene_reaches_the_published_reynolds_number() {
    let scene = benchmark("settling-disk.toml");
    let mut sim = Simulation::from_scene(&scene).unwrap();
    let mut peak: f64 = 0.0;
    for _ in 0..scene.steps() {
        sim.step().unwrap();
        peak = peak.max(-sim.grain_dynamics()[0].vy);
    }
    let d = 2.0 * scene.grain[0].radius;
    let rho_s = scene.dem.as_ref().unwrap().density;
    let re = rho_s * peak * d / (scene.fluid.density * scene.fluid.viscosity);
    eprintln!("peak Re_p = {re:.3} ({:+.2} %)", 100.0 * (re / 17.3 - 1.0));
    assert!((re / 17.3 - 1.0).abs() < 0.059, "Re_p = {re}");
}
