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

/// The most steps [`deposit`] takes: a `max_time_s` that would need more is refused.
pub const MAX_DEPOSITION_STEPS: u64 = 1_000_000_000;

/// Lets `particles` fall under `gravity` inside the box [min, max] (its four walls) until the
/// kinetic energy is below `rest_ratio` times the potential energy released (checked every
/// 100 steps), or `max_time_s` has passed. `global_damping_per_s` helps the bed come to rest.
///
/// Bounded: `max_time_s` must be positive and finite and `rest_ratio` finite and not
/// negative, and the steps are counted (⌈max_time_s / (100 Δt)⌉ + 1 blocks of 100, at most
/// [`MAX_DEPOSITION_STEPS`]), so the loop ends even where the clock would stall.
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
    crate::contact::linear_spring_dashpot::positive("deposition time limit (s)", max_time_s)?;
    if !(rest_ratio >= 0.0 && rest_ratio.is_finite()) {
        return Err(DemError::OutOfRange {
            what: "rest ratio (kinetic / released potential energy)",
            value: rest_ratio,
            lo: 0.0,
            hi: f64::INFINITY,
            fix: "use a small ratio such as 1e-4",
        });
    }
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
    // One block more than the time needs, for the round-off of the clock.
    let blocks = (max_time_s / (100.0 * dem.dt_s())).ceil().max(1.0) + 1.0;
    if blocks.is_nan() || blocks * 100.0 > MAX_DEPOSITION_STEPS as f64 {
        return Err(DemError::OutOfRange {
            what: "deposition steps (time limit / time step)",
            value: blocks * 100.0,
            lo: 1.0,
            hi: MAX_DEPOSITION_STEPS as f64,
            fix: "shorten the time limit (the step follows from the stiffness and the masses)",
        });
    }
    let blocks = blocks as u64;
    for block in 1..=blocks {
        for _ in 0..100 {
            dem.step(&mut gravity)?;
        }
        let pe = released(&dem);
        let ke = dem.particles().kinetic_energy();
        if (pe > 0.0 && ke < rest_ratio * pe) || dem.time_s() >= max_time_s || block == blocks {
            return Ok(Deposition {
                time_s: dem.time_s(),
                potential_released_j: pe,
                kinetic_j: ke,
                dem,
            });
        }
    }
    unreachable!("the last block returns")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_deposition_loop_is_bounded() {
        let (min, max) = (DVec2::ZERO, DVec2::splat(0.02));
        let one = || {
            let mut p = Particles::new(1.0);
            p.push_disk(DVec2::new(0.01, 0.01), 2e-3, 2650.0);
            p
        };
        let contact = ContactLaw {
            normal_stiffness_n_per_m: 1e6,
            ..ContactLaw::default()
        };
        let run = |max_time_s: f64, rest_ratio: f64| {
            deposit(
                one(),
                min,
                max,
                contact,
                GravityBuoyancy::default(),
                0.0,
                rest_ratio,
                max_time_s,
            )
        };
        // NaN or infinite limits used to loop for ever (a NaN time limit is never reached).
        for t in [f64::NAN, f64::INFINITY, 0.0, -1.0, 1e30] {
            assert!(run(t, 1e-3).is_err(), "time limit {t}");
        }
        assert!(run(1e-3, f64::NAN).is_err());
        // A rest ratio of 0 is never met: the time limit ends the run.
        let d = run(1e-3, 0.0).unwrap();
        assert!(d.time_s >= 1e-3 && d.time_s < 1e-3 + 200.0 * d.dem.dt_s());
    }
}
