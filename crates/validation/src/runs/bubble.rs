//! The set-ups of the crate's validation cases, as library functions that the tests, the
//! `ebullition validate` command and users share. Each returns what it measured; the caller
//! compares it with the reference.
//!
//! | function | case | what it shows |
//! |---|---|---|
//! | [`growth_along_path`] | `bubble/growth-2d`, `bubble/growth-3d` | R = R₀ (P₀/P)^(1/n) and P V = const along a path |
//! | [`capillary_curve`] | `bubble/capillary-max` | F_C(φ): zeros at 0 and θ, maximum at θ/2 |
//! | [`DetachmentSetup::run`] | `bubble/detachment`, `bubble/detachment-contact` | a bubble on a grain detaches at the largest holding force |
//! | [`contact_momentum`] | `bubble/contact-momentum` | bubble–grain contact conserves momentum |
//! | [`free_rise`] | `bubble/free-rise` | without fluid, a = g (ρ_f/ρ_b − 1) |

use ebullition_bubble::bubble::{BubbleSpec, Bubbles};
use ebullition_bubble::capillary::{Capillary, CapillaryConfig, distance_at_angle};
use ebullition_bubble::contact::{
    GrainContact, GrainInteraction, GrainInteractionConfig, LinearContact,
};
use ebullition_bubble::error::BubbleError;
use ebullition_bubble::growth::{Hydrostatic, HydrostaticConfig, dimension};
use ebullition_bubble::integrator::Integrator;
use ebullition_dem::force::{BodyView, ForceSource, Loads, Volume};
use glam::DVec2;

mod detachment;

pub use detachment::{DetachmentOutcome, DetachmentSetup};

// ---------------------------------------------------------------------------------------------
// Growth

/// What [`growth_along_path`] measured.
#[derive(Clone, Debug, PartialEq)]
pub struct GrowthOutcome {
    /// Largest |R − R₀ (P₀/P)^(1/n)| / R over the path.
    pub max_radius_error: f64,
    /// Largest |P V − P₀ V₀| / (P₀ V₀) over the path.
    pub max_pv_error: f64,
    /// |R_end − R_start| / R_start after the path returns to its starting point.
    pub return_error: f64,
    /// Smallest and largest radius met (m).
    pub radius_range: (f64, f64),
    /// Number of positions visited.
    pub samples: usize,
}

/// Moves one bubble (radius `r0` at its start, m) along a prescribed path through the column
/// `hydro` — up from 5 % to 95 % of the height with a horizontal wiggle, back down, and up to
/// the start again, in `steps` steps per leg — growing it at every step, and compares its
/// radius with R₀ (P₀/P)^(1/n), n = 2 (disk) or 3 (sphere), computed independently by `powf`.
pub fn growth_along_path(
    volume: Volume,
    hydro: &HydrostaticConfig,
    r0: f64,
    steps: usize,
) -> Result<GrowthOutcome, BubbleError> {
    let hydro = Hydrostatic::new(hydro)?;
    let h = hydro.config().top_height;
    let (y_lo, y_hi) = (0.05 * h, 0.95 * h);
    let start = DVec2::new(0.5 * h, y_lo);
    let mut bubbles = Bubbles::new(
        volume,
        &hydro,
        &[BubbleSpec::new(start, r0)],
        &mut Vec::new(),
    )?;
    let (p0, v0) = (hydro.pressure(start.y), volume.of_radius(r0));
    let n = dimension(volume);
    let steps = steps.max(1);
    let legs = [(y_lo, y_hi), (y_hi, y_lo), (y_lo, y_hi), (y_hi, y_lo)];
    let mut out = GrowthOutcome {
        max_radius_error: 0.0,
        max_pv_error: 0.0,
        return_error: 0.0,
        radius_range: (r0, r0),
        samples: 0,
    };
    let dt = 1e-3;
    for (a, b) in legs {
        for k in 1..=steps {
            let s = k as f64 / steps as f64;
            let y = a + (b - a) * s;
            let x = start.x + 0.1 * h * (7.0 * s).sin();
            bubbles.set_position(0, DVec2::new(x, y));
            bubbles.grow(&hydro, dt);
            let r = bubbles.radii()[0];
            let exact = r0 * (p0 / hydro.pressure(y)).powf(1.0 / n);
            out.max_radius_error = out.max_radius_error.max((r - exact).abs() / exact);
            let pv = bubbles.pressure_volume(0, &hydro);
            out.max_pv_error = out.max_pv_error.max((pv - p0 * v0).abs() / (p0 * v0));
            out.radius_range = (out.radius_range.0.min(r), out.radius_range.1.max(r));
            out.samples += 1;
        }
    }
    // The path ends where it started: the radius must come back.
    out.return_error = (bubbles.radii()[0] - r0).abs() / r0;
    Ok(out)
}

// ---------------------------------------------------------------------------------------------
// Capillary force

/// What [`capillary_curve`] measured.
#[derive(Clone, Debug, PartialEq)]
pub struct CapillaryCurve {
    /// |F_C(0)| (N).
    pub at_zero: f64,
    /// |F_C(θ)| (N).
    pub at_theta: f64,
    /// F_C(θ/2) (N).
    pub at_half: f64,
    /// 2 R_p T_s sin²(θ/2) (2D) or 2π R_p T_s sin²(θ/2) (3D) (N).
    pub max_formula: f64,
    /// The largest F_C over a uniform grid of φ in [0, θ] (N).
    pub grid_max: f64,
    /// The φ of the largest value found by golden-section search (rad).
    pub argmax: f64,
    /// F_C through the bubble–grain interaction, with the bubble placed at the distance where
    /// φ = θ/2 (N): the same maximum, through the geometry.
    pub through_geometry: f64,
}

/// Samples F_C(φ) of the capillary law `config` for a grain of radius `r_grain` and a bubble of
/// radius `r_bubble` (m) on `n` points of [0, θ] and locates its maximum.
pub fn capillary_curve(
    volume: Volume,
    config: &CapillaryConfig,
    r_grain: f64,
    r_bubble: f64,
    n: usize,
) -> Result<CapillaryCurve, BubbleError> {
    let cap = Capillary::new(config, volume)?;
    let theta = cap.contact_angle();
    let f = |phi: f64| cap.force(r_grain, phi);
    let n = n.max(2);
    let grid_max = (0..=n)
        .map(|k| f(theta * k as f64 / n as f64))
        .fold(f64::NEG_INFINITY, f64::max);
    let argmax = golden_max(f, 0.0, theta, 1e-13 * theta);
    let law = GrainInteraction::new(
        &GrainInteractionConfig {
            contact: GrainContact::None,
            capillary: Some(*config),
        },
        volume,
    )?;
    let d =
        distance_at_angle(r_grain, r_bubble, 0.5 * theta).ok_or(BubbleError::InvalidParameter {
            name: "r_bubble",
            value: r_bubble,
            expected: "at least r_grain sin(θ/2), so that φ = θ/2 can be reached",
        })?;
    let through_geometry = law
        .pair(DVec2::new(0.0, d), r_bubble, DVec2::ZERO, r_grain)
        .map_or(0.0, |p| -p.on_bubble.y);
    Ok(CapillaryCurve {
        at_zero: f(0.0).abs(),
        at_theta: f(theta).abs(),
        at_half: f(0.5 * theta),
        max_formula: cap.max_force(r_grain),
        grid_max,
        argmax,
        through_geometry,
    })
}

/// The argument of the maximum of a unimodal `f` on [a, b], by golden-section search to `tol`.
fn golden_max(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64, tol: f64) -> f64 {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    while (b - a).abs() > tol {
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    0.5 * (a + b)
}

// ---------------------------------------------------------------------------------------------
// Contact momentum

/// What [`contact_momentum`] measured.
#[derive(Clone, Debug, PartialEq)]
pub struct MomentumOutcome {
    /// Total momentum before (kg·m/s).
    pub initial: DVec2,
    /// Largest |p(t) − p(0)| / |p(0)| over the run.
    pub max_drift: f64,
    /// Largest |F_on_bubble + F_on_grain| / max |F| over the run (exactly 0 by construction).
    pub max_imbalance: f64,
    /// Largest overlap reached (m): the contact was exercised if > 0.
    pub max_overlap: f64,
    /// Time steps.
    pub steps: usize,
}

/// A bubble (R 1 mm, ρ_b 100) thrown at a free quartz grain (R 1.5 mm) at rest, both disks of
/// thickness 1 m, no gravity, the paper's contact law (α = 0.1, k_n = 5e7 N/m) and capillary
/// force; the bubble goes through the integrator, the grain through the same semi-implicit
/// Euler update with the reaction forces. Runs `steps` steps of a tenth of the contact's
/// critical step.
pub fn contact_momentum(steps: usize) -> Result<MomentumOutcome, BubbleError> {
    let volume = Volume::default();
    let law = GrainInteraction::new(
        &GrainInteractionConfig {
            contact: GrainContact::Linear(LinearContact::default()),
            capillary: Some(CapillaryConfig::default()),
        },
        volume,
    )?;
    let hydro = Hydrostatic::new(&HydrostaticConfig {
        gravity: 0.0,
        top_height: 1.0,
        ..Default::default()
    })?;
    let (rb, rg) = (1.0e-3, 1.5e-3);
    let spec = BubbleSpec {
        drive: ebullition_bubble::Drive::InitialVelocity {
            velocity: DVec2::new(0.1, 0.03),
        },
        ..BubbleSpec::new(DVec2::new(0.5 - rb - rg - 2e-5, 0.5 - 0.6e-3), rb)
    };
    let mut bubbles = Bubbles::new(volume, &hydro, &[spec], &mut Vec::new())?;
    let mg = 2650.0 * volume.of_radius(rg);
    let (mut xg, mut vg, wg, rgs, mgs) = ([DVec2::new(0.5, 0.5)], [DVec2::ZERO], [0.0], [rg], [mg]);
    let mb = bubbles.masses()[0];
    let m_star = mb * mg / (mb + mg);
    let dt = 0.1 * 2.0 / (LinearContact::default().stiffness() / m_star).sqrt();
    let momentum = |b: &Bubbles, vg: DVec2| mb * b.velocities()[0] + mg * vg;
    let initial = momentum(&bubbles, vg[0]);
    let mut integrator = Integrator::new(1);
    let mut out = MomentumOutcome {
        initial,
        max_drift: 0.0,
        max_imbalance: 0.0,
        max_overlap: 0.0,
        steps,
    };
    let mut on_grain = Loads::new(1);
    for n in 0..steps {
        let grains = BodyView::new(&xg, &vg, &wg, &rgs, &mgs);
        on_grain.clear();
        law.on_grains(bubbles.view())
            .accumulate(0.0, &grains, &mut on_grain);
        let mut on_bubbles = law.on_bubbles(grains);
        integrator.step(&mut bubbles, n as f64 * dt, dt, &mut on_bubbles);
        let fb = integrator.loads().force[0];
        let scale = fb.length().max(on_grain.force[0].length());
        if scale > 0.0 {
            out.max_imbalance = out
                .max_imbalance
                .max((fb + on_grain.force[0]).length() / scale);
        }
        let overlap = rb + rg - (bubbles.positions()[0] - xg[0]).length();
        out.max_overlap = out.max_overlap.max(overlap);
        vg[0] += dt * on_grain.force[0] / mg;
        xg[0] += dt * vg[0];
        let drift = (momentum(&bubbles, vg[0]) - initial).length() / initial.length();
        out.max_drift = out.max_drift.max(drift);
    }
    Ok(out)
}

// ---------------------------------------------------------------------------------------------
// Free rise

/// What [`free_rise`] measured.
#[derive(Clone, Debug, PartialEq)]
pub struct FreeRiseOutcome {
    /// The expected acceleration g (ρ_f/ρ_b − 1) (m/s², up).
    pub expected: f64,
    /// (U_N − U_0) / (N Δt) (m/s²).
    pub measured: f64,
    /// Largest |U_n − n Δt a| / (n Δt a) over the run.
    pub max_velocity_error: f64,
    /// Largest |Y_n − Y_0 − a Δt² n (n + 1)/2| / (a Δt² n (n + 1)/2): the exact trajectory of
    /// the semi-implicit Euler step under a constant force.
    pub max_position_error: f64,
}

/// A bubble of gas density `density` (kg/m³) rising in water (ρ_f = 1000 kg/m³, g = 9.81 m/s²)
/// with gravity and buoyancy only — no fluid coupling, no added mass, no growth — for `steps`
/// steps of `dt` (s).
pub fn free_rise(
    volume: Volume,
    density: f64,
    steps: usize,
    dt: f64,
) -> Result<FreeRiseOutcome, BubbleError> {
    let hydro = Hydrostatic::new(&HydrostaticConfig {
        top_height: 1.0e6,
        ..Default::default()
    })?;
    let spec = BubbleSpec {
        density,
        ..BubbleSpec::new(DVec2::ZERO, 1e-3)
    };
    let mut bubbles = Bubbles::new(volume, &hydro, &[spec], &mut Vec::new())?;
    let mut gravity = hydro.gravity_buoyancy(volume);
    let mut integrator = Integrator::new(1);
    let expected = hydro.gravity() * (hydro.fluid_density() / density - 1.0);
    let y0 = bubbles.positions()[0].y;
    let mut out = FreeRiseOutcome {
        expected,
        measured: f64::NAN,
        max_velocity_error: 0.0,
        max_position_error: 0.0,
    };
    for n in 1..=steps {
        integrator.step(&mut bubbles, (n - 1) as f64 * dt, dt, &mut gravity);
        let nf = n as f64;
        let v = bubbles.velocities()[0].y;
        let v_exact = nf * dt * expected;
        out.max_velocity_error = out.max_velocity_error.max((v - v_exact).abs() / v_exact);
        let dy = bubbles.positions()[0].y - y0;
        let dy_exact = expected * dt * dt * nf * (nf + 1.0) / 2.0;
        out.max_position_error = out.max_position_error.max((dy - dy_exact).abs() / dy_exact);
    }
    out.measured = bubbles.velocities()[0].y / (steps as f64 * dt);
    Ok(out)
}
