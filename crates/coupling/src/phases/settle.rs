//! Settling a generated packing before the run (`packing.settle = "dry"`).
//!
//! The generator places every grain a gap apart, none touching, so a bed released into the
//! fluid first falls and compacts under its own weight. Bonded where it was generated, it
//! then breaks its bonds in doing so, before any bubble arrives. Settled first, it is bonded
//! where its grains rest.
//!
//! The settling is dry: the DEM alone, with the scene's contact law and walls, each grain under
//! its buoyant weight (ρ_s − ρ_f) V g, and a global damping that bleeds the fall's energy. The
//! bubbles (at their radius times 1 + the packing's gap) and the explicit grains stay fixed in
//! place. It stops once the fastest grain moves slower than [`REST_SPEED_FRACTION`] √(g' R_min)
//! (g' the buoyancy-reduced gravity), or fails at [`MAX_SETTLE_TIME_S`]. The same scene gives
//! the same settled packing: the DEM's step does not depend on the thread count.

use crate::divergence::SimulationError;
use crate::scene::Scene;
use ebullition_dem::{BondCreation, Dem, GravityBuoyancy, Particles, TimeStep, Volume};
use glam::DVec2;

/// The settled state's speed limit, as a fraction of √(g' R_min): 1e-3 (sand: 0.1 mm/s, a
/// grain moving a thousandth of its radius in the time it falls its radius from rest).
pub const REST_SPEED_FRACTION: f64 = 1e-3;

/// The global damping of the settling, in units of √(g'/R_min): 1. The fall's kinetic energy
/// decays over a few free-fall times of a radius, and the speed a falling grain reaches,
/// g'/α = √(g' R_min), is the speed it would gain falling half a radius.
pub const SETTLE_DAMPING: f64 = 1.0;

/// The longest settling, simulated seconds: a packing still moving after it is refused.
pub const MAX_SETTLE_TIME_S: f64 = 10.0;

/// What the settling did.
#[derive(Clone, Debug, PartialEq)]
pub struct SettleReport {
    /// DEM steps taken.
    pub steps: u64,
    /// Simulated time (s).
    pub time_s: f64,
    /// The fastest grain's speed at the end (m/s).
    pub final_speed_m_s: f64,
    /// The speed it had to fall below (m/s).
    pub rest_speed_m_s: f64,
    /// How far the packing's top sank (m): the highest grain top before less after.
    pub top_drop_m: f64,
}

/// Settles grains `first..` of `particles` (the packing's; those before it are the explicit
/// grains) dry, as the module docs say, and writes their settled positions back with zero
/// velocities. Bubbles are obstacles. Fails without gravity, or when the packing does not come
/// to rest within [`MAX_SETTLE_TIME_S`].
pub fn settle_packing(
    scene: &Scene,
    particles: &mut Particles,
    first: usize,
) -> Result<SettleReport, SimulationError> {
    let err = |message: String| SimulationError::Scene {
        key: "packing.settle".into(),
        message,
    };
    let dem = scene
        .dem
        .as_ref()
        .ok_or_else(|| err("needs a [dem] section".into()))?;
    let g = scene.environment.gravity;
    let reduced = g * (1.0 - scene.fluid.density / dem.density);
    if reduced.is_nan() || reduced <= 0.0 {
        return Err(err(format!(
            "needs grains that sink: environment.gravity = {g} m/s² with dem.density = {} kg/m³ in a fluid of {} kg/m³",
            dem.density, scene.fluid.density
        )));
    }
    let n = particles.len();
    if first >= n {
        return Ok(SettleReport {
            steps: 0,
            time_s: 0.0,
            final_speed_m_s: 0.0,
            rest_speed_m_s: 0.0,
            top_drop_m: 0.0,
        });
    }
    let r_min = (first..n)
        .map(|i| particles.radius[i])
        .fold(f64::INFINITY, f64::min);
    let scale = (reduced * r_min).sqrt();
    let rest_speed = REST_SPEED_FRACTION * scale;
    let top = |p: &Particles| {
        (first..n)
            .map(|i| p.position[i].y + p.radius[i])
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let top_before = top(particles);

    // The settling system: the scene's particles (explicit grains fixed), the bubbles as fixed
    // disks, no bonds.
    let mut dry = particles.clone();
    for i in 0..first {
        dry.fixed[i] = true;
    }
    let gap = scene.packing.as_ref().map_or(0.0, |p| p.gap);
    for b in &scene.bubble {
        dry.push_disk(DVec2::new(b.x, b.y), b.radius * (1.0 + gap), dem.density);
        let k = dry.len() - 1;
        dry.fixed[k] = true;
    }
    let mut config = super::grains::dem_config(scene).ok_or_else(|| err("needs [dem]".into()))?;
    config.bond = None;
    let walls = super::grains::domain_walls(scene);
    let critical =
        ebullition_dem::critical_step(&dry, &config.contact, !walls.is_empty(), None, &[]).dt_s;
    config.time_step = TimeStep::Fixed {
        dt_s: dem.safety_factor * critical,
    };
    config.global_damping_per_s = SETTLE_DAMPING * scale / r_min;
    let mut system = Dem::new(config, dry, walls, BondCreation::None)
        .map_err(|e| err(format!("the settling system: {e}")))?;
    let mut gravity = GravityBuoyancy::new(
        DVec2::new(0.0, -g),
        scene.fluid.density,
        Volume::Disk {
            thickness_m: scene.domain.thickness,
        },
    );
    let dt = system.dt_s();
    let max_steps = (MAX_SETTLE_TIME_S / dt).ceil() as u64;
    // Judge the speed every √(R_min/g') (about the time a grain takes to fall its radius from
    // rest), never before the first: the released packing starts at rest.
    let check_every = ((r_min / scale / dt).ceil() as u64).max(1);
    let mut steps = 0u64;
    let mut v;
    let speed = |s: &Dem| {
        let p = s.particles();
        (first..n)
            .map(|i| p.velocity[i].length())
            .fold(0.0, f64::max)
    };
    loop {
        for _ in 0..check_every {
            system
                .step(&mut gravity)
                .map_err(|e| err(format!("the settling diverged: {e}")))?;
        }
        steps += check_every;
        v = speed(&system);
        if v < rest_speed {
            break;
        }
        if steps >= max_steps {
            return Err(err(format!(
                "the packing did not come to rest within {MAX_SETTLE_TIME_S} s of settling ({steps} DEM steps): its fastest grain still moves at {v:.3e} m/s, above {rest_speed:.3e} m/s"
            )));
        }
    }
    let settled = system.particles();
    for i in first..n {
        particles.position[i] = settled.position[i];
        particles.velocity[i] = DVec2::ZERO;
        particles.angular_velocity[i] = 0.0;
    }
    Ok(SettleReport {
        steps,
        time_s: steps as f64 * dt,
        final_speed_m_s: v,
        rest_speed_m_s: rest_speed,
        top_drop_m: top_before - top(particles),
    })
}
