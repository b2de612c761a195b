//! A gas bubble rising from rest in a box of water, from a scene built in code: tube-fast's
//! bubble (R = 1 mm, ρ_b = 100 kg/m³) and lattice (h = 0.2 mm, τ = 0.502, MRT) in a 1 × 2 cm
//! box, 0.1 s of rise. Prints the bubble's height, rise speed and Reynolds number 2R v/ν as it
//! accelerates.
//!
//! ```sh
//! cargo run --release -p ebullition-coupling --example rising_bubble
//! ```

use ebullition_coupling::Simulation;
use ebullition_coupling::scene::{BubbleEntry, Domain, LatticeSection, Operator, Run, Scene};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (h, tau, nu) = (2.0e-4, 0.502, 1.0e-6);
    let dt = (tau - 0.5) * h * h / (3.0 * nu);
    let mut lattice = LatticeSection::new(h, dt, tau).with_collision(Operator::Mrt);
    lattice.tau_minus_max = 1.0; // as every preset: the odd moments relax fast enough
    let radius = 1.0e-3;
    let scene = Scene::new("rising-bubble", Domain::new(0.01, 0.02), Run::new(0.1))
        .with_lattice(lattice)
        .with_bubble(BubbleEntry::new(0.005, 0.003, radius));
    let mut sim = Simulation::from_scene(&scene)?;
    let (nx, ny) = sim.composition().lattice.expect("a lattice");
    println!(
        "{nx} x {ny} cells, dt = {:.3e} s, {} steps",
        sim.dt_s(),
        scene.steps()
    );
    println!("    t (s)     y (mm)   vy (m/s)   Re = 2R vy/nu");
    let every = scene.steps() / 10;
    while sim.step_count() < scene.steps() {
        sim.step()?;
        if sim.step_count().is_multiple_of(every) {
            let b = sim.bubble_records()[0];
            println!(
                "{:9.4} {:10.3} {:10.4} {:12.1}",
                sim.time_s(),
                1e3 * b.y,
                b.vy,
                2.0 * radius * b.vy / nu
            );
        }
    }
    Ok(())
}
