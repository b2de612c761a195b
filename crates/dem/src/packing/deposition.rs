//! Deposition: a packing let fall under gravity in a box until it is at rest.

use crate::contact::ContactLaw;
use crate::error::DemError;
use crate::force::GravityBuoyancy;
use crate::particles::Particles;
use crate::system::{BondCreation, Dem, DemConfig, Domain, TimeStep};
use crate::wall::Wall;
use glam::DVec2;

/// The result of a deposition.
#[derive(Clone, Debug)]
pub struct Deposition {
    /// The settled system.
    pub dem: Dem,
    /// Potential energy released, (m − ρ_f V) g · Δy summed (J).
    pub potential_released_j: f64,
    /// Kinetic energy at the end (J).
    pub kinetic_j: f64,
    /// Simulated time (s).
    pub time_s: f64,
}

/// Lets `particles` fall under `gravity` inside the box [min, max] (its four walls) until the
/// kinetic energy is below `rest_ratio` times the potential energy released (checked every
/// 100 steps), or `max_time_s` has passed. `global_damping_per_s` helps the bed come to rest.
pub fn deposit(
    particles: Particles,
    min: DVec2,
    max: DVec2,
    contact: ContactLaw,
    gravity: GravityBuoyancy,
    global_damping_per_s: f64,
    rest_ratio: f64,
    max_time_s: f64,
) -> Result<Deposition, DemError> {
    let mut config = DemConfig::new(Domain::new(min, max));
    config.contact = contact;
    config.global_damping_per_s = global_damping_per_s;
    config.time_step = TimeStep::FractionOfCritical { fraction: 0.1 };
    let walls = Wall::axis_aligned_box(min, max).to_vec();
    let mut dem = Dem::new(config, particles, walls, BondCreation::None)?;
    let y0: Vec<f64> = dem.particles().position.iter().map(|p| p.y).collect();
    let (g, rho_f, volume) = (gravity.gravity, gravity.fluid_density, gravity.volume);
    let mut gravity = gravity;
    let released = |dem: &Dem| -> f64 {
        let p = dem.particles();
        (0..p.len())
            .map(|i| {
                let w = (p.mass[i] - rho_f * volume.of_radius(p.radius[i])) * g;
                w.dot(p.position[i] - DVec2::new(p.position[i].x, y0[i]))
            })
            .sum()
    };
    loop {
        for _ in 0..100 {
            dem.step(&mut gravity)?;
        }
        let pe = released(&dem);
        let ke = dem.particles().kinetic_energy();
        if (pe > 0.0 && ke < rest_ratio * pe) || dem.time_s() >= max_time_s {
            return Ok(Deposition {
                time_s: dem.time_s(),
                potential_released_j: pe,
                kinetic_j: ke,
                dem,
            });
        }
    }
}
