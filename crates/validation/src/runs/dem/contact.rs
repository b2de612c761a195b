//! Runs on one contact: a head-on collision against the closed-form restitution, a single
//! contact stepped near the critical step (with and without sub-cycling) and a disk on an incline.

use super::QUARTZ;
use ebullition_dem::contact::ContactLaw;
use ebullition_dem::contact::linear_spring_dashpot::restitution_from_damping_ratio;
use ebullition_dem::error::DemError;
use ebullition_dem::force::{GravityBuoyancy, Loads};
use ebullition_dem::particles::Particles;
use ebullition_dem::system::{BondCreation, Dem, DemConfig, Domain, TimeStep};
use ebullition_dem::wall::Wall;
use glam::DVec2;
use std::f64::consts::PI;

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
