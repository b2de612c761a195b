//! The validation set-ups as library functions (shared by tests, benches and the CLI).
//!
//! Each function builds a small system, runs it and returns what was measured next to the
//! closed form it is compared with; tolerances are the caller's.

use ebullition_dem::bond::{BondLaw, BreakMode, Softening};
use ebullition_dem::contact::ContactLaw;
use ebullition_dem::contact::linear_spring_dashpot::restitution_from_damping_ratio;
use ebullition_dem::error::DemError;
use ebullition_dem::force::{GravityBuoyancy, Loads};
use ebullition_dem::packing::{PackingSpec, PackingTarget, deposit, generate};
use ebullition_dem::particles::Particles;
use ebullition_dem::system::{BondCreation, Dem, DemConfig, Domain, TimeStep};
use ebullition_dem::wall::Wall;
use glam::DVec2;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use std::f64::consts::PI;

const QUARTZ: f64 = 2650.0;

/// A head-on collision measured against the closed form of the force-zero linear dashpot.
#[derive(Clone, Copy, Debug)]
pub struct Restitution {
    /// Measured restitution.
    pub restitution: f64,
    /// Closed-form restitution (the input e).
    pub restitution_exact: f64,
    /// Contact duration from the interpolated zero crossings of the overlap (s).
    pub duration_s: f64,
    /// Closed-form duration (s).
    pub duration_exact_s: f64,
    /// The step used (s).
    pub dt_s: f64,
}

/// Two equal disks (R = 1 mm, quartz, k_n = 1e6 N/m) meet head-on at 0.1 m/s, touching at
/// t = 0; Δt = t_c / `steps_per_contact`.
pub fn restitution(e: f64, steps_per_contact: f64) -> Result<Restitution, DemError> {
    let r = 1e-3;
    let mut p = Particles::new(1.0);
    p.push_disk(DVec2::new(-r, 0.0), r, QUARTZ);
    p.push_disk(DVec2::new(r, 0.0), r, QUARTZ);
    let v0 = 0.1;
    p.velocity[0] = DVec2::new(0.5 * v0, 0.0);
    p.velocity[1] = DVec2::new(-0.5 * v0, 0.0);
    let contact = ContactLaw {
        normal_stiffness_n_per_m: 1e6,
        tangential_stiffness_n_per_m: 1e5,
        restitution: e,
        friction: 0.5,
        ..ContactLaw::default()
    };
    let m_red = 0.5 * p.mass[0];
    let omega0 = (contact.normal_stiffness_n_per_m / m_red).sqrt();
    let exact = restitution_from_damping_ratio(contact.damping_ratio());
    let tc = exact.overlap_duration / omega0;
    let dt = tc / steps_per_contact;
    let mut config = DemConfig::new(Domain::new(DVec2::splat(-0.05), DVec2::splat(0.05)));
    config.contact = contact;
    config.time_step = TimeStep::Fixed { dt_s: dt };
    let mut dem = Dem::new(config, p, Vec::new(), BondCreation::None)?;
    let overlap = |dem: &Dem| {
        let x = &dem.particles().position;
        2.0 * r - (x[1] - x[0]).length()
    };
    let mut prev = overlap(&dem);
    let mut end = None;
    let max_steps = (10.0 * steps_per_contact) as usize;
    for _ in 0..max_steps {
        let t0 = dem.time_s();
        dem.step(&mut ())?;
        let now = overlap(&dem);
        if now < 0.0 && prev >= 0.0 {
            end = Some(t0 + dt * prev / (prev - now));
            break;
        }
        prev = now;
    }
    let end = end.ok_or(DemError::Packing {
        reason: "the disks never separated".into(),
    })?;
    let v = &dem.particles().velocity;
    Ok(Restitution {
        restitution: (v[1].x - v[0].x) / v0,
        restitution_exact: exact.restitution,
        duration_s: end,
        duration_exact_s: tc,
        dt_s: dt,
    })
}

/// A single undamped contact run at `fraction` × 2/ω₀.
#[derive(Clone, Copy, Debug)]
pub struct SingleContact {
    /// Largest |δ − δ_eq| over the run (m).
    pub max_deviation_m: f64,
    /// The initial amplitude A (m): started at rest at a turning point, the Verlet orbit
    /// x_n = A cos(nφ), cos φ = 1 − (ω₀Δt)²/2, never exceeds it while ω₀Δt < 2.
    pub amplitude_m: f64,
    /// The bound velocity Verlet guarantees for any start while stable,
    /// A / √(1 − (ω₀Δt/2)²) (m).
    pub verlet_bound_m: f64,
    /// 2/ω₀ (s) from the closed form.
    pub two_over_omega_s: f64,
    /// The critical step the system computed (s).
    pub critical_s: f64,
    /// Steps run.
    pub steps: u64,
}

/// Two equal disks pressed together by opposite held forces, started 10 % off equilibrium,
/// stepped `steps` times at Δt = `fraction` · 2/ω₀ (no sub-cycling). Above the critical step
/// this returns [`DemError::TimeStepAboveCritical`].
pub fn single_contact(fraction: f64, steps: u64) -> Result<SingleContact, DemError> {
    let r = 1e-3;
    let k = 1e6;
    let push = 1e-2; // N: δ_eq = 1e-8 m
    let mut p = Particles::new(1.0);
    let d_eq = push / k;
    let a = 0.1 * d_eq;
    p.push_disk(DVec2::new(-r + 0.5 * (d_eq - a), 0.0), r, QUARTZ);
    p.push_disk(DVec2::new(r - 0.5 * (d_eq - a), 0.0), r, QUARTZ);
    let contact = ContactLaw {
        normal_stiffness_n_per_m: k,
        tangential_stiffness_n_per_m: 0.1 * k,
        restitution: 1.0,
        friction: 0.0,
        ..ContactLaw::default()
    };
    let omega0 = (k / (0.5 * p.mass[0])).sqrt();
    let dt = fraction * 2.0 / omega0;
    let mut config = DemConfig::new(Domain::new(DVec2::splat(-0.01), DVec2::splat(0.01)));
    config.contact = contact;
    config.time_step = TimeStep::Fixed { dt_s: dt };
    let mut dem = Dem::new(config, p, Vec::new(), BondCreation::None)?;
    let mut held = Loads::new(2);
    held.add(0, DVec2::new(push, 0.0), 0.0);
    held.add(1, DVec2::new(-push, 0.0), 0.0);
    let mut worst = 0.0f64;
    for _ in 0..steps {
        dem.step(&mut held)?;
        let x = &dem.particles().position;
        worst = worst.max((2.0 * r - (x[1] - x[0]).length() - d_eq).abs());
    }
    let h = omega0 * dt;
    Ok(SingleContact {
        max_deviation_m: worst,
        amplitude_m: a,
        verlet_bound_m: a / (1.0 - 0.25 * h * h).sqrt(),
        two_over_omega_s: 2.0 / omega0,
        critical_s: dem.critical_step().dt_s,
        steps,
    })
}

/// The same contact advanced with outer steps of `fraction` · 2/ω₀ through [`Dem::advance`]
/// (sub-cycled at the default 0.1 Δt_crit, the pressing forces held): returns the largest
/// |δ − δ_eq| relative to the initial amplitude and the number of sub-steps per outer step.
pub fn single_contact_subcycled(
    fraction: f64,
    outer_steps: usize,
) -> Result<(f64, usize), DemError> {
    let r = 1e-3;
    let k = 1e6;
    let push = 1e-2;
    let mut p = Particles::new(1.0);
    let d_eq = push / k;
    let a = 0.1 * d_eq;
    p.push_disk(DVec2::new(-r + 0.5 * (d_eq - a), 0.0), r, QUARTZ);
    p.push_disk(DVec2::new(r - 0.5 * (d_eq - a), 0.0), r, QUARTZ);
    let omega0 = (k / (0.5 * p.mass[0])).sqrt();
    let mut config = DemConfig::new(Domain::new(DVec2::splat(-0.01), DVec2::splat(0.01)));
    config.contact = ContactLaw {
        normal_stiffness_n_per_m: k,
        tangential_stiffness_n_per_m: 0.1 * k,
        restitution: 1.0,
        friction: 0.0,
        ..ContactLaw::default()
    };
    let mut dem = Dem::new(config, p, Vec::new(), BondCreation::None)?;
    let mut held = Loads::new(2);
    held.add(0, DVec2::new(push, 0.0), 0.0);
    held.add(1, DVec2::new(-push, 0.0), 0.0);
    let mut worst = 0.0f64;
    let mut n_sub = 0;
    for _ in 0..outer_steps {
        n_sub = dem.advance(fraction * 2.0 / omega0, &mut held)?;
        let x = &dem.particles().position;
        worst = worst.max((2.0 * r - (x[1] - x[0]).length() - d_eq).abs());
    }
    Ok((worst / a, n_sub))
}

/// A disk on an incline.
#[derive(Clone, Copy, Debug)]
pub struct Incline {
    /// Measured mean acceleration along the slope (m/s²), least-squares slope of v(t).
    pub acceleration: f64,
    /// The closed form: g sin α/(1 + I/(mR²)) when rolling, g (sin α − μ cos α) when sliding.
    pub acceleration_exact: f64,
    /// Whether the closed form says it rolls (tan α ≤ μ (1 + mR²/I)).
    pub rolls: bool,
    /// Tangential spring periods in the averaging window.
    pub periods: f64,
}

/// A disk (R = 1 mm, quartz) released on a wall inclined at `alpha_deg` with friction `mu`,
/// acceleration averaged over `periods` periods of the tangential spring after the normal
/// oscillation has decayed.
pub fn incline(alpha_deg: f64, mu: f64, periods: f64) -> Result<Incline, DemError> {
    let r = 1e-3;
    let g = 9.81;
    let alpha = alpha_deg.to_radians();
    let down = DVec2::new(alpha.cos(), -alpha.sin());
    let normal = DVec2::new(alpha.sin(), alpha.cos());
    let len = 0.05;
    let wall = Wall::Segment {
        a: DVec2::ZERO,
        b: len * down,
    };
    let mut p = Particles::new(1.0);
    let start = 0.002 * down + r * normal;
    p.push_disk(start, r, QUARTZ);
    let (m, inertia) = (p.mass[0], p.inertia[0]);
    let contact = ContactLaw {
        normal_stiffness_n_per_m: 1e6,
        tangential_stiffness_n_per_m: 2.5e5,
        restitution: 0.5,
        friction: mu,
        ..ContactLaw::default()
    };
    let mut config = DemConfig::new(Domain::new(
        DVec2::new(-0.01, -0.05),
        DVec2::new(0.06, 0.01),
    ));
    config.contact = contact;
    config.time_step = TimeStep::FractionOfCritical { fraction: 0.05 };
    let mut dem = Dem::new(config, p, vec![wall], BondCreation::None)?;
    let mut gravity = GravityBuoyancy::dry(DVec2::new(0.0, -g));
    let ratio = inertia / (m * r * r);
    let rolls = alpha.tan() <= mu * (1.0 + 1.0 / ratio);
    let exact = if rolls {
        g * alpha.sin() / (1.0 + ratio)
    } else {
        g * (alpha.sin() - mu * alpha.cos())
    };
    // Normal oscillation decays as exp(−ζ ω_n t); skip 20 of its e-folding times.
    let omega_n = (contact.normal_stiffness_n_per_m / m).sqrt();
    let skip = 20.0 / (contact.damping_ratio() * omega_n);
    // Tangential mode of a disk on a wall: effective mass 1/(1/m + R²/I).
    let m_t = 1.0 / (1.0 / m + r * r / inertia);
    let omega_t = (contact.tangential_stiffness_n_per_m / m_t).sqrt();
    let window = periods * 2.0 * PI / omega_t;
    let (mut st, mut sv, mut stt, mut stv, mut count) = (0.0, 0.0, 0.0, 0.0, 0.0);
    while dem.time_s() < skip + window {
        dem.step(&mut gravity)?;
        let t = dem.time_s();
        if t >= skip {
            let v = dem.particles().velocity[0].dot(down);
            let tt = t - skip;
            st += tt;
            sv += v;
            stt += tt * tt;
            stv += tt * v;
            count += 1.0;
        }
    }
    let slope = (count * stv - st * sv) / (count * stt - st * st);
    Ok(Incline {
        acceleration: slope,
        acceleration_exact: exact,
        rolls,
        periods,
    })
}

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

/// One bond opened under displacement control.
#[derive(Clone, Debug)]
pub struct BondPull {
    /// Largest |F − F_law| / F_bn over the loading–unloading–reloading path.
    pub max_force_error: f64,
    /// Largest tensile force seen (N).
    pub peak_force_n: f64,
    /// Work of a monotonic opening to breakage (J), trapezoidal along the path.
    pub work_j: f64,
    /// ½ F_bn |δ₂| (J).
    pub work_exact_j: f64,
    /// Largest |F| after breakage (N).
    pub force_after_break_n: f64,
    /// The bond broke in tension.
    pub broke_in_tension: bool,
    /// (δ, F) samples of the cyclic path.
    pub samples: Vec<(f64, f64)>,
}

/// The strain-softening law used by the bond cases: the paper's 5 N / 2.5 N, K_n^b = 5e6 N/m,
/// k_sf = 2.5e6 N/m (so δ₂ = 3 δ₁).
pub fn test_bond_law() -> BondLaw {
    BondLaw {
        normal_stiffness_n_per_m: 5e6,
        tangential_stiffness_n_per_m: 1e5,
        tensile_strength_n: 5.0,
        shear_strength_n: 2.5,
        softening: Softening::Linear {
            stiffness_n_per_m: 2.5e6,
        },
        friction: 0.5,
        width_factor: 1.0,
        damping_ratio: 0.0,
    }
}

fn two_fixed_bonded(law: BondLaw) -> Result<Dem, DemError> {
    let r = 1e-3;
    let mut p = Particles::new(1.0);
    p.push_disk(DVec2::new(-r, 0.0), r, QUARTZ);
    p.push_disk(DVec2::new(r, 0.0), r, QUARTZ);
    p.fixed = vec![true, true];
    let mut config = DemConfig::new(Domain::new(DVec2::splat(-0.01), DVec2::splat(0.01)));
    config.bond = Some(law);
    // Displacement control: no dashpot, so forces are pure functions of the positions.
    config.contact.restitution = 1.0;
    config.time_step = TimeStep::Fixed { dt_s: 1e-6 };
    Dem::new(
        config,
        p,
        Vec::new(),
        BondCreation::Explicit {
            pairs: vec![(0, 1)],
        },
    )
}

/// Moves disk 1 (fixed, kinematic) to `target` in one step.
fn move_to(dem: &mut Dem, target: DVec2) -> Result<(), DemError> {
    let dt = dem.dt_s();
    let x = dem.particles().position[1];
    dem.particles_mut().velocity[1] = (target - x) / dt;
    dem.step(&mut ())?;
    dem.particles_mut().velocity[1] = DVec2::ZERO;
    Ok(())
}

/// A piecewise-linear path through `knots`, `per_segment` samples per segment.
fn path(knots: &[f64], per_segment: usize) -> Vec<f64> {
    let mut out = vec![knots[0]];
    for w in knots.windows(2) {
        for k in 1..=per_segment {
            out.push(w[0] + (w[1] - w[0]) * k as f64 / per_segment as f64);
        }
    }
    out
}

/// Runs the bond-pull case: a monotonic opening to past δ₂ (work), and a cyclic path 0 → inside
/// the softening branch → back into compression → past δ₂ (the law, secant unloading, zero
/// after breakage), `per_segment` samples per straight piece.
pub fn bond_pull(per_segment: usize) -> Result<BondPull, DemError> {
    let law = test_bond_law();
    let (d1, d2) = (law.peak_overlap(), law.breaking_overlap());
    let r = 1e-3;
    let place = |delta: f64| DVec2::new(r - delta, 0.0);
    // The reference law written out independently of BondLaw::normal_force.
    let k = law.normal_stiffness_n_per_m;
    let ksf = match law.softening {
        Softening::Linear { stiffness_n_per_m } => stiffness_n_per_m,
        Softening::Brittle => f64::INFINITY,
    };
    let fbn = law.tensile_strength_n;
    let envelope = |d: f64| {
        if d >= d1 {
            k * d
        } else {
            -fbn + ksf * (d1 - d)
        }
    };

    // 1. Monotonic opening: work to break.
    let mut dem = two_fixed_bonded(law)?;
    let mono = path(&[0.0, d1, d2, 1.2 * d2], per_segment);
    let mut work = 0.0;
    let mut prev = (0.0, 0.0);
    let mut after = 0.0f64;
    for &d in &mono[1..] {
        move_to(&mut dem, place(d))?;
        let f = if dem.bonds()[0].broken {
            0.0
        } else {
            dem.bonds()[0].normal_force_n
        };
        let x = &dem.particles().position;
        let delta = 2.0 * r - (x[1] - x[0]).length();
        work += 0.5 * (f + prev.1) * (delta - prev.0);
        if dem.bonds()[0].broken {
            after = after.max(dem.forces()[1].length());
        }
        prev = (delta, f);
    }
    let broke_in_tension =
        dem.breakages().len() == 1 && dem.breakages()[0].mode == BreakMode::Tension;

    // 2. Cyclic path: load into softening, unload past zero into compression, reload to break.
    let mut dem = two_fixed_bonded(law)?;
    let d_mid = 0.5 * (d1 + d2);
    let cyc = path(&[0.0, d_mid, -0.5 * d1, 0.5 * d_mid, 1.1 * d2], per_segment);
    let mut dmin: f64 = 0.0;
    let mut broken_ref = false;
    let mut worst = 0.0f64;
    let mut peak = 0.0f64;
    let mut samples = Vec::with_capacity(cyc.len());
    for &d in &cyc[1..] {
        move_to(&mut dem, place(d))?;
        let x = &dem.particles().position;
        let delta = 2.0 * r - (x[1] - x[0]).length();
        let broken = dem.bonds()[0].broken;
        let f = if broken {
            0.0
        } else {
            dem.bonds()[0].normal_force_n
        };
        let reference = if broken_ref || delta <= d2 {
            broken_ref = true;
            0.0
        } else if delta >= 0.0 {
            k * delta
        } else {
            dmin = dmin.min(delta);
            if dmin >= d1 {
                k * delta
            } else {
                envelope(dmin) * delta / dmin
            }
        };
        worst = worst.max((f - reference).abs() / fbn);
        peak = peak.max(-f);
        samples.push((delta, f));
        if broken {
            after = after.max(dem.forces()[1].length());
        }
    }
    Ok(BondPull {
        max_force_error: worst,
        peak_force_n: peak,
        work_j: work,
        work_exact_j: 0.5 * fbn * d2.abs(),
        force_after_break_n: after,
        broke_in_tension,
        samples,
    })
}

/// One bond sheared to breakage, then pressed back into contact.
#[derive(Clone, Copy, Debug)]
pub struct BondShear {
    /// Largest tangential bond force before breakage (N).
    pub peak_shear_n: f64,
    /// The threshold F_bt + μ max(F_n, 0) at breakage (N).
    pub strength_n: f64,
    /// The step's resolution in force, K_t^b × slip increment (N).
    pub resolution_n: f64,
    /// Breakages recorded (should be 1, in shear).
    pub breakages: usize,
    /// The breakage was in shear.
    pub sheared: bool,
    /// After re-compression: the bond is still broken.
    pub stays_broken: bool,
    /// After re-compression: the normal force equals the unbonded k_n δ (relative error).
    pub contact_normal_error: f64,
    /// After re-compression: |F_t| ≤ μ F_n holds.
    pub coulomb_holds: bool,
    /// After re-compression: samples (of 200) in which the pair touched and pushed.
    pub contact_samples: usize,
}

/// Shears a bond (K_t^b = 1e5 N/m, F_bt = 2.5 N) by moving disk 1 sideways in
/// `steps_to_break`·1.5 steps past the expected breaking slip, then presses the pair back
/// into contact and slides it.
pub fn bond_shear(steps_to_break: usize) -> Result<BondShear, DemError> {
    let law = test_bond_law();
    let r = 1e-3;
    let mut dem = two_fixed_bonded(law)?;
    let slip_break = law.shear_strength_n / law.tangential_stiffness_n_per_m;
    let ds = slip_break / steps_to_break as f64;
    let mut peak = 0.0f64;
    let mut strength = law.shear_strength_n;
    for k in 1..=(steps_to_break * 3 / 2) {
        move_to(&mut dem, DVec2::new(r, k as f64 * ds))?;
        let b = dem.bonds()[0];
        if !b.broken {
            peak = peak.max(b.tangential_force_n.abs());
            strength = law.shear_strength_n + law.friction * b.normal_force_n.max(0.0);
        }
    }
    let n_break = dem.breakages().len();
    let sheared = n_break == 1 && dem.breakages()[0].mode == BreakMode::Shear;
    // Press back into contact (overlap 1e-7 m) and slide along the circle of contact: an
    // ordinary frictional contact.
    let overlap = 1e-7;
    let y_end = 1.5 * steps_to_break as f64 * ds;
    let on_circle = |y: f64| DVec2::new(((2.0 * r - overlap).powi(2) - y * y).sqrt() - r, y);
    move_to(&mut dem, on_circle(y_end))?;
    let mut coulomb = true;
    let mut normal_err = 0.0f64;
    let mut touching = 0;
    let contact = dem.config().contact;
    for k in 1..=200 {
        move_to(&mut dem, on_circle(y_end - k as f64 * 1e-8))?;
        let f = dem.forces()[0];
        let x = &dem.particles().position;
        let n = (x[1] - x[0]).normalize();
        let delta = 2.0 * r - (x[1] - x[0]).length();
        let fn_ = -f.dot(n);
        let ft = f.dot(n.perp()).abs();
        if delta > 0.0 && fn_ > 0.0 {
            touching += 1;
        }
        normal_err = normal_err
            .max((fn_ - contact.normal_stiffness_n_per_m * delta).abs() / fn_.abs().max(1e-300));
        coulomb &= ft <= contact.friction * fn_ * (1.0 + 1e-12);
    }
    Ok(BondShear {
        peak_shear_n: peak,
        strength_n: strength,
        resolution_n: law.tangential_stiffness_n_per_m * ds,
        breakages: n_break,
        sheared,
        stays_broken: dem.bonds()[0].broken && dem.breakages().len() == n_break,
        contact_normal_error: normal_err,
        coulomb_holds: coulomb,
        contact_samples: touching,
    })
}

/// A cantilever of bonded disks with a tip load.
#[derive(Clone, Copy, Debug)]
pub struct Cantilever {
    /// Measured tip deflection (m).
    pub deflection_m: f64,
    /// Beam theory: P L³/(3 EI) + P L/(G A) with EI = 2R k_r, GA = 2R K_t^b, L = 2R(N − 1).
    pub beam_theory_m: f64,
    /// The bending part P L³/(3 EI) (m).
    pub bending_m: f64,
    /// The shear part P L/(GA) (m).
    pub shear_m: f64,
    /// Disks in the chain.
    pub disks: usize,
    /// Kinetic energy left at the end relative to the elastic energy.
    pub residual_kinetic_ratio: f64,
}

/// A straight chain of `disks` bonded disks (R = 1 mm), disk 0 clamped (fixed, no rotation),
/// tip load P = 0.02 N on the last disk, settled with global damping; see the crate docs for
/// the equivalent bending stiffness.
pub fn cantilever(disks: usize) -> Result<Cantilever, DemError> {
    let r = 1e-3;
    let mut p = Particles::new(1.0);
    for k in 0..disks {
        p.push_disk(DVec2::new(2.0 * r * k as f64, 0.0), r, QUARTZ);
    }
    p.fixed[0] = true;
    let law = BondLaw {
        normal_stiffness_n_per_m: 5e6,
        tangential_stiffness_n_per_m: 1e6,
        tensile_strength_n: 1e3,
        shear_strength_n: 1e3,
        softening: Softening::Brittle,
        friction: 0.5,
        width_factor: 1.0,
        damping_ratio: 0.0,
    };
    let n_b = (disks - 1) as f64;
    let len = 2.0 * r * n_b;
    let kr = law.rotational_stiffness(r, r);
    let ei = 2.0 * r * kr;
    let ga = 2.0 * r * law.tangential_stiffness_n_per_m;
    let load = 0.02;
    let bending = load * len.powi(3) / (3.0 * ei);
    let shear = load * len / ga;
    // Lowest bending frequency of a clamped–free beam: ω₁ = 1.875² √(EI/(μ L⁴)).
    let mu_line = p.mass[1] / (2.0 * r);
    let omega1 = 1.875f64.powi(2) * (ei / (mu_line * len.powi(4))).sqrt();
    let mut config = DemConfig::new(Domain::new(
        DVec2::new(-0.01, -0.02),
        DVec2::new(len + 0.01, 0.02),
    ));
    config.bond = Some(law);
    config.global_damping_per_s = omega1; // ζ ≈ 0.5 on the first mode
    let pairs = (0..disks - 1).map(|k| (k, k + 1)).collect();
    let mut dem = Dem::new(config, p, Vec::new(), BondCreation::Explicit { pairs })?;
    let mut tip = Loads::new(disks);
    tip.add(disks - 1, DVec2::new(0.0, -load), 0.0);
    // 40 e-folding times of the first mode (ζ ω₁ = ω₁/2).
    let t_end = 80.0 / omega1;
    while dem.time_s() < t_end {
        dem.step(&mut tip)?;
    }
    let ke = dem.particles().kinetic_energy();
    let pe = dem.elastic_energy();
    Ok(Cantilever {
        deflection_m: -dem.particles().position[disks - 1].y,
        beam_theory_m: bending + shear,
        bending_m: bending,
        shear_m: shear,
        disks,
        residual_kinetic_ratio: ke / pe,
    })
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
