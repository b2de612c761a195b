//! The stability map (`ebullition stability`): one small coupled scene, a buoyant bubble
//! meeting a sinking cluster of nine bonded grains ([`BASE_SCENE`]), run a fixed number of steps
//! (or to the same simulated time) at every point of four axes, each point changing one thing of
//! the base:
//!
//! - [`MapAxis::TauMinusHalf`]: τ − ½ from 1e-5 to 0.5 at fixed h and Δt (the fluid's viscosity
//!   follows, so the lattice velocities and the Mach number stay those of the base and the grid
//!   Reynolds number u h/ν grows as τ → ½), for BGK, TRT (τ⁻ capped at 1 and at 10) and MRT;
//! - [`MapAxis::TauFixedViscosity`]: τ − ½ from 2.5e-3 to 4e-2 at fixed h and viscosity (that of
//!   τ − ½ = 1e-2 at the base's Δt), Δt ∝ τ − ½, for BGK, TRT (τ⁻ ≤ 1) and MRT: the grid Reynolds
//!   number stays, the Mach number follows Δt; each point runs to the same simulated time as
//!   the base, and its stiffnesses are scaled to keep the base's fluid steps per contact period;
//! - [`MapAxis::DensityRatio`]: a body's density over the fluid's, 0.001 to 2.65, for the bubble
//!   (immersed boundary, implicit added mass) and for the grains on either coupling;
//! - [`MapAxis::ContactPeriod`]: fluid steps per period of the stiffest contact or bond mode
//!   (the added mass included, as `check` derives it), 1 to 100, on either grain coupling: every
//!   stiffness of the grains, the bonds and the bubble's contact scaled by one factor.
//!
//! Each point ends [`Verdict::Stable`], [`Verdict::BondsLost`] (it ran, but more than half the
//! bonds broke, which the base point does not: see the module's test), [`Verdict::Diverged`] (the
//! step, and a [`cause`] code from what the divergence check named), or [`Verdict::Refused`]
//! (the scene cannot be built, e.g. grains on partially saturated cells lighter than 1.2 ρ_f).
//! Along the way it records the largest Mach number and |Δρ/ρ| of the fluid.

mod plot;
pub mod report;

pub use plot::map_plot;

use ebullition_coupling::derived::derived;
use ebullition_coupling::{Simulation, SimulationError};
use ebullition_io::scene::{self, GrainCoupling, Operator, Scene};
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// The base scene's text (`crates/validation/scenes/stability.toml`).
pub const BASE_SCENE: &str = include_str!("../../scenes/stability.toml");

/// Steps every point runs (the base scene's 0.3 s); the quick map runs [`QUICK_STEPS`].
pub const FULL_STEPS: u64 = 30_000;

/// Steps of the quick map (the test suite's).
pub const QUICK_STEPS: u64 = 600;

/// The fraction of the bonds whose breaking makes a run that did not diverge
/// [`Verdict::BondsLost`].
pub const BONDS_LOST_FRACTION: f64 = 0.5;

/// Fluid samples (Mach, |Δρ/ρ|) are taken every this many steps, and at the last.
pub const SAMPLE_EVERY: u64 = 25;

/// The three axes of the map.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum MapAxis {
    /// τ − ½ at fixed h and Δt.
    TauMinusHalf,
    /// τ − ½ at fixed h and viscosity (Δt ∝ τ − ½).
    TauFixedViscosity,
    /// A body's density over the fluid's.
    DensityRatio,
    /// Fluid steps per period of the stiffest contact or bond mode.
    ContactPeriod,
}

impl MapAxis {
    /// The axis's label in tables and on the plot.
    pub fn label(self) -> &'static str {
        match self {
            MapAxis::TauMinusHalf => "τ − ½ (fixed h, Δt)",
            MapAxis::TauFixedViscosity => "τ − ½ (fixed h, ν; Δt ∝ τ − ½)",
            MapAxis::DensityRatio => "ρ_body / ρ_fluid",
            MapAxis::ContactPeriod => "fluid steps per contact period",
        }
    }
}

/// One point of the map: the base scene with one thing changed.
#[derive(Clone, Debug)]
pub struct MapPoint {
    /// Its axis.
    pub axis: MapAxis,
    /// Its row on the axis: the operator, or the body and coupling (e.g. `mrt`, `grains-psm`).
    pub row: &'static str,
    /// The axis's value.
    pub value: f64,
    /// The scene it runs.
    pub scene: Scene,
    /// Its steps over the plan's: 1, or the base's Δt over its own (the same simulated time).
    pub steps_factor: f64,
}

/// The points of a map and how long each runs.
#[derive(Clone, Debug)]
pub struct MapPlan {
    /// The points, in axis and row order.
    pub points: Vec<MapPoint>,
    /// Steps per point.
    pub steps: u64,
}

/// The τ − ½ values of the full map, and of the quick one.
const TAU_FULL: [f64; 11] = [
    1e-5, 3e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3, 0.5,
];
const TAU_QUICK: [f64; 3] = [1e-5, 1e-3, 0.5];
/// The τ − ½ values at fixed viscosity, and the τ − ½ whose viscosity at the base's Δt they keep.
const FIXED_NU_FULL: [f64; 5] = [2.5e-3, 5e-3, 1e-2, 2e-2, 4e-2];
const FIXED_NU_QUICK: [f64; 2] = [5e-3, 4e-2];
const FIXED_NU_AT: f64 = 1e-2;
/// The density ratios.
const DENSITY_FULL: [f64; 11] = [0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 0.6, 1.0, 1.5, 2.0, 2.65];
const DENSITY_QUICK: [f64; 3] = [0.001, 0.1, 2.65];
/// The fluid steps per contact period.
const PERIOD_FULL: [f64; 11] = [
    1.0, 2.0, 5.0, 10.0, 20.0, 30.0, 50.0, 70.0, 100.0, 150.0, 200.0,
];
const PERIOD_QUICK: [f64; 3] = [2.0, 10.0, 100.0];

/// The base scene, parsed.
pub fn base_scene() -> Scene {
    scene::parse(BASE_SCENE, "stability.toml").expect("the stability map's base scene parses")
}

/// The map's plan: every point of the three axes (`quick`: three values per axis and
/// [`QUICK_STEPS`]).
pub fn plan(quick: bool) -> MapPlan {
    let base = base_scene();
    let (taus, fixed_nu, densities, periods): (&[f64], &[f64], &[f64], &[f64]) = if quick {
        (&TAU_QUICK, &FIXED_NU_QUICK, &DENSITY_QUICK, &PERIOD_QUICK)
    } else {
        (&TAU_FULL, &FIXED_NU_FULL, &DENSITY_FULL, &PERIOD_FULL)
    };
    let mut points = Vec::new();
    let operators: [(&'static str, Operator, f64); 4] = [
        ("bgk", Operator::Bgk, 1.0),
        ("trt", Operator::Trt, 1.0),
        ("trt-tau-minus-10", Operator::Trt, 10.0),
        ("mrt", Operator::Mrt, 1.0),
    ];
    for (row, op, cap) in operators {
        for &t in taus {
            points.push(MapPoint {
                axis: MapAxis::TauMinusHalf,
                row,
                value: t,
                scene: with_tau(&base, t, op, cap),
                steps_factor: 1.0,
            });
        }
    }
    for (row, op, cap) in operators
        .into_iter()
        .filter(|(r, ..)| *r != "trt-tau-minus-10")
    {
        for &t in fixed_nu {
            let (scene, steps_factor) = with_tau_fixed_nu(&base, t, op, cap);
            points.push(MapPoint {
                axis: MapAxis::TauFixedViscosity,
                row,
                value: t,
                scene,
                steps_factor,
            });
        }
    }
    for row in ["bubble", "grains-ibm", "grains-psm"] {
        for &r in densities {
            points.push(MapPoint {
                axis: MapAxis::DensityRatio,
                row,
                value: r,
                scene: with_density(&base, row, r),
                steps_factor: 1.0,
            });
        }
    }
    for (row, coupling) in [
        ("grains-ibm", GrainCoupling::Ibm),
        ("grains-psm", GrainCoupling::Psm),
    ] {
        for &n in periods {
            let mut s = with_period(&base, n);
            s.coupling.grains = coupling;
            points.push(MapPoint {
                axis: MapAxis::ContactPeriod,
                row,
                value: n,
                scene: s,
                steps_factor: 1.0,
            });
        }
    }
    MapPlan {
        points,
        steps: if quick { QUICK_STEPS } else { FULL_STEPS },
    }
}

/// The base at τ = ½ + `t` with `op` (τ⁻ capped at `cap`), h and Δt kept: the fluid's
/// viscosity becomes the one they imply.
fn with_tau(base: &Scene, t: f64, op: Operator, cap: f64) -> Scene {
    let mut s = base.clone();
    let l = s.lattice.as_mut().expect("the base has a lattice");
    l.tau = 0.5 + t;
    l.collision = op;
    l.tau_minus_max = cap;
    s.fluid.viscosity = t * l.spacing * l.spacing / (3.0 * l.dt);
    s
}

/// The base at τ = ½ + `t` with `op` (τ⁻ capped at `cap`) at the viscosity of τ − ½ =
/// [`FIXED_NU_AT`] at the base's Δt: Δt = `t` h²/(3ν), the stiffnesses scaled to keep the
/// base's fluid steps per contact period; and the steps that reach the base's simulated time.
fn with_tau_fixed_nu(base: &Scene, t: f64, op: Operator, cap: f64) -> (Scene, f64) {
    let mut s = with_tau(base, FIXED_NU_AT, op, cap);
    let l = s.lattice.as_mut().expect("the base has a lattice");
    l.tau = 0.5 + t;
    l.dt = t * l.spacing * l.spacing / (3.0 * s.fluid.viscosity);
    let factor = base.dt() / l.dt;
    let steps = derived(base)
        .contact_period
        .expect("the base has grains")
        .fluid_steps;
    (with_period(&s, steps), factor)
}

/// The base with the bubble (`row` = `bubble`) or every grain at `ratio` times the fluid's
/// density, on the grain coupling the row names.
fn with_density(base: &Scene, row: &str, ratio: f64) -> Scene {
    let mut s = base.clone();
    let rho = ratio * s.fluid.density;
    match row {
        "bubble" => s.bubble.iter_mut().for_each(|b| b.density = rho),
        _ => {
            s.coupling.grains = if row == "grains-psm" {
                GrainCoupling::Psm
            } else {
                GrainCoupling::Ibm
            };
            s.dem.as_mut().expect("the base has grains").density = rho;
            s.grain.iter_mut().for_each(|g| g.density = None);
        }
    }
    s
}

/// The base with every stiffness (contacts, bonds and, through k_n, the bubble's contact)
/// scaled so that the stiffest mode spans `steps` fluid steps: the period goes as k^(−1/2).
fn with_period(base: &Scene, steps: f64) -> Scene {
    let now = derived(base)
        .contact_period
        .expect("the base has grains")
        .fluid_steps;
    let factor = (now / steps).powi(2);
    let mut s = base.clone();
    let dem = s.dem.as_mut().expect("the base has grains");
    dem.normal_stiffness *= factor;
    dem.tangential_stiffness *= factor;
    if let Some(b) = s.bonds.as_mut() {
        b.normal_stiffness *= factor;
        b.tangential_stiffness *= factor;
    }
    s
}

/// How a point ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// It ran every step, and kept at least half its bonds.
    Stable,
    /// It ran every step, but more than [`BONDS_LOST_FRACTION`] of the bonds broke.
    BondsLost,
    /// The divergence check stopped it.
    Diverged,
    /// The scene could not be built.
    Refused,
}

/// What one point did.
#[derive(Clone, Debug, Serialize)]
pub struct PointResult {
    /// Its axis.
    pub axis: MapAxis,
    /// Its row.
    pub row: &'static str,
    /// The axis's value.
    pub value: f64,
    /// How it ended.
    pub verdict: Verdict,
    /// The cause's code (see [`cause`]); `null` for a point that ran.
    pub cause: Option<&'static str>,
    /// The error's message; `null` for a point that ran.
    pub message: Option<String>,
    /// The steps it ran (to the divergence, or all).
    pub steps: u64,
    /// Bonds at the start, and broken by the end.
    pub bonds: usize,
    /// Bonds broken by the end (or the divergence).
    pub broken_bonds: usize,
    /// The largest lattice Mach number |u|/c_s of any fluid cell at the samples.
    pub max_mach: f64,
    /// The largest |ρ/ρ_f − 1| of any fluid cell at the samples.
    pub max_density_deviation: f64,
    /// The fluid steps per contact period of the scene (`check`'s derivation).
    pub fluid_steps_per_contact_period: Option<f64>,
    /// Wall time (s); the points run in parallel, one per thread.
    pub wall_s: f64,
}

/// A stable code for what a divergence check named: `fluid-nan`, `fluid-negative-density`,
/// `fluid-mach`, `grain-nan`, `grain-mach`, `skeleton-overlap`, `bubble-nan`, `bubble-mach`,
/// `bubble-left-domain`, `disk-nan`, `disk-mach`; `other` for any other error.
pub fn cause(e: &SimulationError) -> &'static str {
    use ebullition_coupling::divergence::Place;
    let SimulationError::Diverged {
        place, quantity, ..
    } = e
    else {
        return "other";
    };
    let nan = quantity.contains("not finite");
    let mach = quantity.contains("Mach");
    match place {
        Place::Cell { .. } if nan => "fluid-nan",
        Place::Cell { .. } if quantity.contains("≤ 0") => "fluid-negative-density",
        Place::Cell { .. } => "fluid-mach",
        Place::Grain { .. } if nan => "grain-nan",
        Place::Grain { .. } if mach => "grain-mach",
        Place::Skeleton => "skeleton-overlap",
        Place::Bubble { .. } if nan => "bubble-nan",
        Place::Bubble { .. } if mach => "bubble-mach",
        Place::Bubble { .. } => "bubble-left-domain",
        Place::Disk { .. } if nan => "disk-nan",
        Place::Disk { .. } => "disk-mach",
        _ => "other",
    }
}

/// Runs one point `steps` steps (times its [`MapPoint::steps_factor`]).
pub fn run_point(p: &MapPoint, steps: u64) -> PointResult {
    let steps = (steps as f64 * p.steps_factor).round().max(1.0) as u64;
    let t0 = Instant::now();
    let period = derived(&p.scene).contact_period.map(|c| c.fluid_steps);
    let mut r = PointResult {
        axis: p.axis,
        row: p.row,
        value: p.value,
        verdict: Verdict::Stable,
        cause: None,
        message: None,
        steps: 0,
        bonds: 0,
        broken_bonds: 0,
        max_mach: 0.0,
        max_density_deviation: 0.0,
        fluid_steps_per_contact_period: period,
        wall_s: 0.0,
    };
    let mut sim = match Simulation::from_scene(&p.scene) {
        Ok(sim) => sim,
        Err(e) => {
            r.verdict = Verdict::Refused;
            r.cause = Some("refused");
            r.message = Some(e.to_string());
            r.wall_s = t0.elapsed().as_secs_f64();
            return r;
        }
    };
    r.bonds = sim.intact_bonds().len();
    let rho_f = p.scene.fluid.density;
    let c_s = sim.units().h_si / sim.dt_s() / 3f64.sqrt();
    while sim.step_count() < steps {
        if let Err(e) = sim.step() {
            r.verdict = Verdict::Diverged;
            r.cause = Some(cause(&e));
            r.message = Some(e.to_string());
            break;
        }
        let n = sim.step_count();
        if (n.is_multiple_of(SAMPLE_EVERY) || n == steps)
            && let Some(f) = sim.fluid_fields()
        {
            r.max_density_deviation = r.max_density_deviation.max(f.max_density_deviation(rho_f));
            for ((&rho, &ux), &uy) in f.density.iter().zip(&f.ux).zip(&f.uy) {
                if rho > 0.0 {
                    r.max_mach = r.max_mach.max(ux.hypot(uy) / c_s);
                }
            }
        }
    }
    r.steps = sim.step_count();
    r.broken_bonds = sim.breakage_count();
    if r.verdict == Verdict::Stable
        && r.bonds > 0
        && r.broken_bonds as f64 > BONDS_LOST_FRACTION * r.bonds as f64
    {
        r.verdict = Verdict::BondsLost;
    }
    r.wall_s = t0.elapsed().as_secs_f64();
    r
}

/// The map's result.
#[derive(Clone, Debug, Serialize)]
pub struct StabilityMap {
    /// The base scene's name.
    pub scene: String,
    /// Steps per point.
    pub steps: u64,
    /// The fluid step (s) every point keeps.
    pub dt_s: f64,
    /// Every point, in plan order.
    pub points: Vec<PointResult>,
    /// Per axis and row, where the stable range begins.
    pub limits: Vec<report::Limit>,
}

/// Runs every point of `plan` on the current rayon pool (one point per thread), calling
/// `done` with each result as it finishes.
pub fn run_map(plan: &MapPlan, done: impl Fn(&PointResult) + Sync) -> StabilityMap {
    let points: Vec<PointResult> = plan
        .points
        .par_iter()
        .map(|p| {
            let r = run_point(p, plan.steps);
            done(&r);
            r
        })
        .collect();
    let base = base_scene();
    StabilityMap {
        scene: base.name.clone(),
        steps: plan.steps,
        dt_s: base.dt(),
        limits: report::limits(&points),
        points,
    }
}

#[cfg(test)]
mod tests;
