//! Runs on many disks: energy in a closed box, momentum over random bonded clusters and the
//! deposition of a bed under gravity.

use super::QUARTZ;
use ebullition_dem::bond::BondLaw;
use ebullition_dem::contact::ContactLaw;
use ebullition_dem::error::DemError;
use ebullition_dem::force::GravityBuoyancy;
use ebullition_dem::packing::{PackingSpec, PackingTarget, deposit, generate};
use ebullition_dem::system::{BondCreation, Dem, DemConfig, Domain, TimeStep};
use ebullition_dem::wall::Wall;
use glam::DVec2;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use std::f64::consts::PI;

/// Energy conservation of frictionless elastic disks in a box.
#[derive(Clone, Copy, Debug)]
pub struct EnergyRun {
    /// Largest |E(t) − E(0)| / E(0) over the run (kinetic + spring).
    pub max_relative_drift: f64,
    /// Δt / t_c of the lightest pair.
    pub dt_over_tc: f64,
    /// Contacts formed during the run (pair and wall collisions).
    pub collisions: usize,
    /// Steps run.
    pub steps: u64,
}

/// `n` frictionless elastic disks (R 0.8–1.2 mm) with random velocities (seeded) in a box,
/// `steps` steps at Δt = t_c/`steps_per_contact`.
pub fn energy_box(
    n: usize,
    steps: u64,
    steps_per_contact: f64,
    seed: u64,
) -> Result<EnergyRun, DemError> {
    let side = (n as f64 * PI * 1e-6 / 0.3).sqrt();
    let (min, max) = (DVec2::ZERO, DVec2::splat(side));
    let mut p = generate(&PackingSpec {
        target: PackingTarget::Count { count: n },
        gap_fraction: 0.05,
        ..PackingSpec::new(min, max, 0.8e-3, 1.2e-3, QUARTZ, seed)
    })?;
    let mut rng = Pcg64::seed_from_u64(seed ^ 0x5eed);
    for v in p.velocity.iter_mut() {
        *v = DVec2::new(rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1));
    }
    let contact = ContactLaw {
        normal_stiffness_n_per_m: 1e6,
        tangential_stiffness_n_per_m: 1e5,
        restitution: 1.0,
        friction: 0.0,
        ..ContactLaw::default()
    };
    let m_min = p.mass.iter().copied().fold(f64::INFINITY, f64::min);
    let tc = PI / (contact.normal_stiffness_n_per_m / (0.5 * m_min)).sqrt();
    let dt = tc / steps_per_contact;
    let mut config = DemConfig::new(Domain::new(min, max));
    config.contact = contact;
    config.time_step = TimeStep::Fixed { dt_s: dt };
    let walls = Wall::axis_aligned_box(min, max).to_vec();
    let mut dem = Dem::new(config, p, walls, BondCreation::None)?;
    let energy = |d: &Dem| d.particles().kinetic_energy() + d.elastic_energy();
    let e0 = energy(&dem);
    let mut worst = 0.0f64;
    let mut touching = dem.touching_pairs();
    let mut wall_touch = wall_contacts(&dem);
    let mut collisions = 0;
    for _ in 0..steps {
        dem.step(&mut ())?;
        worst = worst.max((energy(&dem) - e0).abs() / e0);
        let now = dem.touching_pairs();
        collisions += now
            .iter()
            .filter(|p| touching.binary_search(p).is_err())
            .count();
        touching = now;
        let wnow = wall_contacts(&dem);
        collisions += wnow
            .iter()
            .filter(|p| wall_touch.binary_search(p).is_err())
            .count();
        wall_touch = wnow;
    }
    Ok(EnergyRun {
        max_relative_drift: worst,
        dt_over_tc: dt / tc,
        collisions,
        steps,
    })
}

fn wall_contacts(dem: &Dem) -> Vec<(usize, usize)> {
    let p = dem.particles();
    let mut out = Vec::new();
    for i in 0..p.len() {
        for (w, wall) in dem.walls().iter().enumerate() {
            if (wall.nearest_point(p.position[i]) - p.position[i]).length() <= p.radius[i] {
                out.push((i, w));
            }
        }
    }
    out
}

/// Momentum conservation over a sweep of random configurations.
#[derive(Clone, Copy, Debug)]
pub struct MomentumSweep {
    /// Largest |ΔP| / Σ m|v| over all configurations and steps.
    pub max_momentum_error: f64,
    /// Largest |Σ F| / Σ |F| (internal forces sum to zero).
    pub max_force_imbalance: f64,
    /// Largest |ΔL| / Σ (|x × m v| + I|ω|) (angular momentum about the origin).
    pub max_angular_momentum_error: f64,
    /// Configurations run.
    pub configurations: usize,
    /// Touching pairs seen over the sweep (to show forces were exercised).
    pub contacts_seen: usize,
}

/// `configurations` seeded random systems (30 disks, overlapping slightly, friction, rolling
/// resistance, dashpots and bonds; no walls, no external force), `steps` steps each.
pub fn momentum_sweep(
    configurations: usize,
    steps: usize,
    seed: u64,
) -> Result<MomentumSweep, DemError> {
    let mut out = MomentumSweep {
        max_momentum_error: 0.0,
        max_force_imbalance: 0.0,
        max_angular_momentum_error: 0.0,
        configurations,
        contacts_seen: 0,
    };
    for c in 0..configurations {
        let dem = random_cluster(seed.wrapping_add(c as u64), 30)?;
        let r = run_momentum(dem, steps)?;
        out.max_momentum_error = out.max_momentum_error.max(r.0);
        out.max_force_imbalance = out.max_force_imbalance.max(r.1);
        out.max_angular_momentum_error = out.max_angular_momentum_error.max(r.2);
        out.contacts_seen += r.3;
    }
    Ok(out)
}

/// A random cluster of `n` disks that touch (some bonded), with random velocities and spins:
/// the configuration of the momentum sweep and the proptests.
pub fn random_cluster(seed: u64, n: usize) -> Result<Dem, DemError> {
    let mut rng = Pcg64::seed_from_u64(seed);
    let side = (n as f64 * PI * 1e-6 / 0.5).sqrt();
    let (min, max) = (DVec2::ZERO, DVec2::splat(side));
    let mut p = generate(&PackingSpec {
        target: PackingTarget::Count { count: n },
        gap_fraction: 1e-4,
        ..PackingSpec::new(min, max, 0.7e-3, 1.3e-3, QUARTZ, seed)
    })?;
    for i in 0..p.len() {
        p.velocity[i] = DVec2::new(rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2));
        p.angular_velocity[i] = rng.random_range(-50.0..50.0);
    }
    let contact = ContactLaw {
        normal_stiffness_n_per_m: 1e6,
        tangential_stiffness_n_per_m: 3e5,
        restitution: rng.random_range(0.3..1.0),
        friction: rng.random_range(0.0..0.8),
        rolling: ebullition_dem::contact::RollingResistance::ElasticPlastic {
            coefficient: rng.random_range(0.0..0.2),
        },
    };
    let mut config = DemConfig::new(Domain::new(
        min - DVec2::splat(0.05),
        max + DVec2::splat(0.05),
    ));
    config.contact = contact;
    config.bond = Some(BondLaw {
        normal_stiffness_n_per_m: 5e5,
        tangential_stiffness_n_per_m: 1e5,
        tensile_strength_n: 2.0,
        shear_strength_n: 1.0,
        ..BondLaw::default()
    });
    Dem::new(
        config,
        p,
        Vec::new(),
        BondCreation::GapTolerance { gap_m: 2e-7 },
    )
}

/// Steps `dem` without external forces and returns (momentum error, force imbalance, angular
/// momentum error, touching pairs seen).
pub fn run_momentum(mut dem: Dem, steps: usize) -> Result<(f64, f64, f64, usize), DemError> {
    let ang = |d: &Dem| {
        let p = d.particles();
        let mut l = 0.0;
        let mut scale = 0.0;
        for i in 0..p.len() {
            let li = p.position[i].perp_dot(p.mass[i] * p.velocity[i]);
            let si = p.inertia[i] * p.angular_velocity[i];
            l += li + si;
            scale += li.abs() + si.abs();
        }
        (l, scale)
    };
    let p0 = dem.particles().momentum();
    let scale: f64 = {
        let p = dem.particles();
        (0..p.len())
            .map(|i| p.mass[i] * p.velocity[i].length())
            .sum()
    };
    let (l0, lscale) = ang(&dem);
    let (mut dp, mut df, mut dl, mut seen) = (0.0f64, 0.0f64, 0.0f64, 0);
    for _ in 0..steps {
        dem.step(&mut ())?;
        dp = dp.max((dem.particles().momentum() - p0).length() / scale);
        let sum: DVec2 = dem.forces().iter().copied().sum();
        let abs: f64 = dem.forces().iter().map(|f| f.length()).sum();
        if abs > 0.0 {
            df = df.max(sum.length() / abs);
        }
        dl = dl.max((ang(&dem).0 - l0).abs() / lscale);
        seen += dem.contact_count();
    }
    Ok((dp, df, dl, seen))
}

/// A deposition run.
#[derive(Clone, Copy, Debug)]
pub struct DepositionRun {
    /// Kinetic energy at the end / potential energy released.
    pub kinetic_ratio: f64,
    /// Largest overlap / smaller radius at the end.
    pub max_overlap_ratio: f64,
    /// Disks.
    pub disks: usize,
    /// Simulated time (s).
    pub time_s: f64,
    /// Steps.
    pub steps: u64,
}

/// `n` sand-like disks (R 1.5–2.5 mm, quartz, k_n = 5e6 N/m, e = 0.5, μ = 0.5) generated loose
/// (area fraction 0.35) in a box 40 mean diameters wide, settled under gravity in water with
/// global damping 10 /s until the kinetic energy is below 1e-6 of the potential energy
/// released.
pub fn deposition(n: usize, seed: u64) -> Result<DepositionRun, DemError> {
    let mean_area = PI * (2.5e-3f64.powi(3) - 1.5e-3f64.powi(3)) / (3.0 * 1e-3);
    let width = 40.0 * 4e-3;
    let height = n as f64 * mean_area / (0.35 * width);
    let (min, max) = (DVec2::ZERO, DVec2::new(width, height));
    let p = generate(&PackingSpec {
        target: PackingTarget::Count { count: n },
        gap_fraction: 1e-2,
        ..PackingSpec::new(min, max, 1.5e-3, 2.5e-3, QUARTZ, seed)
    })?;
    let contact = ContactLaw {
        normal_stiffness_n_per_m: 5e6,
        tangential_stiffness_n_per_m: 5e6 * 2.0 / 7.0,
        restitution: 0.5,
        friction: 0.5,
        ..ContactLaw::default()
    };
    let dep = deposit(
        p,
        min,
        max,
        contact,
        GravityBuoyancy::default(),
        10.0,
        1e-6,
        20.0,
    )?;
    Ok(DepositionRun {
        kinetic_ratio: dep.kinetic_j / dep.potential_released_j,
        max_overlap_ratio: dep.dem.max_overlap_ratio(),
        disks: n,
        time_s: dep.time_s,
        steps: dep.dem.steps(),
    })
}
