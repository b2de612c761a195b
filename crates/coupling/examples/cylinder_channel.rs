//! A fixed cylinder in a channel (Schäfer & Turek's benchmark 2D-1 at Re = 20, coarsely
//! resolved): a parabolic velocity inflow on the left, a pressure outflow on the right, walls
//! above and below. Everything is in lattice units (h = Δt = ρ = b = 1), so the scene's SI
//! values are lattice values. Prints the drag and lift coefficients c_D = 2 F_x/(ρ Ū² D) and
//! c_L as the wake develops; the accepted values are c_D = 5.58 and c_L = 0.0106 (this
//! project's validation case `ibm/schafer-turek-2d1` refines and averages them).
//!
//! ```sh
//! cargo run --release -p ebullition-coupling --example cylinder_channel
//! ```

use ebullition_coupling::scene::{Domain, EdgePair, LatticeSection, Run, Scene};
use ebullition_coupling::{Motion, RigidDisk, Simulation};
use ebullition_lbm::{EdgeKind, Edges, InflowProfile};
use glam::DVec2;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let d = 20.0; // cylinder diameter, cells
    let (nx, ny) = (22.0 * d, 4.1 * d);
    let u_mean = 0.05; // mean inflow speed, lattice units
    let nu = u_mean * d / 20.0; // Re = Ū D/ν = 20
    let tau = 0.5 + 3.0 * nu;
    let mut scene = Scene::new("channel", Domain::new(nx, ny), Run::new(1e9))
        .with_lattice(LatticeSection::new(1.0, 1.0, tau));
    (scene.fluid.density, scene.fluid.viscosity) = (1.0, nu);
    scene.domain.x_edges = EdgePair::Wall;
    let edges = Edges {
        left: EdgeKind::Velocity {
            profile: InflowProfile::Parabolic {
                u_max: 1.5 * u_mean,
            },
        },
        right: EdgeKind::Pressure { rho: 1.0 },
        bottom: EdgeKind::Wall,
        top: EdgeKind::Wall,
    };
    let cylinder =
        RigidDisk::new(DVec2::new(2.0 * d, 2.0 * d), 0.5 * d, 1.0).with_motion(Motion::FIXED);
    let mut sim = Simulation::builder(&scene)
        .edges(edges)
        .rigid_disks(vec![cylinder])
        .build()?;
    let coefficient = |f: f64| 2.0 * f / (u_mean * u_mean * d);
    println!("{nx} x {ny} cells, D = {d} cells, tau = {tau:.3}");
    println!("  steps   t U/D     c_D      c_L");
    let every = 2000;
    for block in 1..=8 {
        let (mut fx, mut fy) = (0.0, 0.0);
        for _ in 0..every {
            sim.step()?;
            let c = sim.rigid_disk_records()[0];
            (fx, fy) = (fx + c.fx_hydro, fy + c.fy_hydro);
        }
        let steps = block * every;
        println!(
            "{steps:7} {:7.1} {:8.3} {:8.4}",
            steps as f64 * u_mean / d,
            coefficient(fx / every as f64),
            coefficient(fy / every as f64)
        );
    }
    Ok(())
}
