//! The light-body cases: a released disk of density ratio 1.5 to 0.001 against its added-mass
//! acceleration, the rise velocity's grid convergence and the explicit virtual-mass reports.

use super::rigid::DRAG_RETRACTION;
use super::{Check, ErrorKind, KERNEL, Mode};
use crate::runs::coupled::light_body::{
    AcceleratedCylinder, AcceleratedCylinderResult, AddedMass, LightBody, LightBodyResult,
    SteadyStop, accelerated_cylinder, light_body,
};
use ebullition_coupling::InternalFluidTerm;
use ebullition_ibm::{Forcing, VirtualMass};
use ebullition_lbm::Collision;

const RATIOS: [f64; 6] = [1.5, 1.0, 0.5, 0.1, 0.01, 0.001];

/// The speed (lattice units) that a body falling or rising at g/C_A would reach at the end of
/// the window: it sets g. Potential flow holds while the body has moved little; the wake's
/// drag grows with the displacement s over the window, s/R ≈ 1.2e-4 R/(2 ν) × this speed.
/// At 0.005 the lightest body moves 0.38 R at R = 16 (0.19 R at R = 8), and the prescribed
/// cylinder's marker force lies 0.5 % above its low-speed limit (2.354 against 2.342 at 0.00125,
/// MRT, R = 16); at 0.02 (the earlier setting) it lies 7 % above (docs/journal/2026-12-ibm.md).
const LIGHT_END_SPEED: f64 = 0.005;

/// The collision operator of the light-body cases: MRT with s_e = s_ε = 1 (bulk viscosity
/// 1/6, docs/model.md §1: the rate that damps the acoustics TRT cannot damp at τ → ½). At
/// τ = 0.50003 TRT's bulk viscosity is the shear one, 1e-5: the direct forcing's correction
/// is not solenoidal, its acoustic part is not damped, and the 10-diameter travel runs diverge
/// after 2–5 D with either coupling (TRT with τ⁻ ≤ 1 after 5.3 D; MRT with s_e = 1 and
/// τ⁻ ≤ 10 travels 10 D: the bulk rate decides, not the q rate; docs/journal/2026-12-ibm.md).
fn light_collision() -> Collision {
    Collision::mrt()
}

/// The radius of the light-body cases: the R ≥ 16 cells (full), 8 (quick).
fn light_radius(mode: Mode) -> f64 {
    mode.pick(8.0, 16.0)
}

/// ν_lb of the light-body cases (the issue's ≈ 1e-5: the Basset-like correction √(ν t)/R
/// stays near 1 % over the window).
const LIGHT_NU: f64 = 1e-5;

/// The released disk of the sweeps: markers at R (the simulator's bubbles carry none
/// retracted), the internal-fluid term over the markers' circle, the hydrodynamic radius
/// `effective_radius_offset` beyond it (from [`light_effective_radius`]).
fn light_setup(
    mode: Mode,
    ratio: f64,
    added_mass: AddedMass,
    effective_radius_offset: f64,
) -> LightBody {
    let r = light_radius(mode);
    let t1 = 1.2e-4 * r * r / LIGHT_NU;
    LightBody {
        radius_cells: r,
        width_diameters: 10,
        height_diameters: 10,
        density_ratio: ratio,
        nu_lattice: LIGHT_NU,
        gravity_lattice: LIGHT_END_SPEED / t1,
        added_mass,
        internal_term: InternalFluidTerm::Included,
        kernel: KERNEL,
        forcing: Forcing::Passes { passes: 3 },
        collision: light_collision(),
        travel_diameters: 0.0,
        marker_retraction: 0.0,
        effective_radius_offset,
        steady: None,
        max_steps: 0,
    }
}

/// The hydrodynamic radius of the light bodies' diffuse boundary for the added mass: the
/// same disk, box, lattice, kernel and window with a prescribed acceleration (the cylinder
/// case `accelerated_cylinder`; its marker force is (1 + C_A) ρ_f π R_e² a). The steady drag
/// of `ibm/schafer-turek-2d1` implies a smaller offset, 0.39 cells in radius at D = 20
/// ([`DRAG_RETRACTION`]): the drag and the added mass see the diffuse boundary differently
/// (docs/journal/2026-12-ibm.md), and a₀ needs the added mass's.
fn light_effective_radius(mode: Mode) -> anyhow::Result<AcceleratedCylinderResult> {
    let r = light_radius(mode);
    let t1 = 1.2e-4 * r * r / LIGHT_NU;
    Ok(accelerated_cylinder(&AcceleratedCylinder {
        radius_cells: r,
        width_diameters: 10,
        height_diameters: 10,
        nu_lattice: LIGHT_NU,
        // The end speed LIGHT_END_SPEED: a little above the lightest body's (g/1.27 at R = 16).
        acceleration_lattice: LIGHT_END_SPEED / t1,
        kernel: KERNEL,
        forcing: Forcing::Passes { passes: 3 },
        collision: light_collision(),
        marker_retraction: 0.0,
    })?)
}

/// The window's checks of one released disk: the error against a₀ (the tolerance,
/// `check` false: report only), the distinction from the no-internal-term value, and the
/// error that the drag-implied radius would give (report).
fn light_window_checks(s: &LightBody, r: &LightBodyResult, check: bool, tag: &str) -> Vec<Check> {
    let g = s.gravity_lattice;
    let ratio = s.density_ratio;
    let scale = r.expected.abs().max(0.1 * g);
    let err = (r.acceleration - r.expected).abs() / scale;
    let main = if check {
        // The criterion: |a − a0| < 0.05 max(|a0|, 0.1 g).
        Check::at_most(
            "acceleration_error_over_scale",
            err,
            0.05,
            ErrorKind::Relative,
        )
    } else {
        Check::report("acceleration_error_over_scale", err, None).with_pass(true)
    };
    let drag_expected = s.expected_acceleration(DRAG_RETRACTION, s.internal_term);
    let drag_scale = drag_expected.abs().max(0.1 * g);
    let mut checks = vec![
        main.param("density_ratio", ratio)
            .param("coupling", tag)
            .param("acceleration_over_g", r.acceleration / g)
            .param("expected_over_g", r.expected / g)
            .param(
                "expected_without_internal_term_over_g",
                r.expected_without_internal / g,
            )
            .param(
                "acceleration_halves_over_g",
                format!(
                    "{:.4}, {:.4}",
                    r.acceleration_halves.0 / g,
                    r.acceleration_halves.1 / g
                ),
            )
            .param("added_mass_coefficient", r.added_mass_coefficient)
            .param("effective_radius_cells", r.effective_radius)
            .param("radius_cells", s.radius_cells)
            .param("window_steps", format!("{}..{}", r.window.0, r.window.1))
            .param("window_travel_radii", r.window_travel_radii)
            .param("marker_force_over_rho_v_a", r.marker_force_over_rho_v_a)
            .param("internal_force_over_rho_v_a", r.internal_force_over_rho_v_a)
            .param("implicit_mass_over_rho_v", r.implicit_mass_over_rho_v)
            .param("bounded_over_window", r.bounded)
            .param("failure", r.failure.clone().unwrap_or_default()),
        // Report: with the hydrodynamic radius that the cylinder's steady drag implies.
        Check::report(
            "acceleration_error_over_scale_drag_radius",
            (r.acceleration - drag_expected).abs() / drag_scale,
            None,
        )
        .with_pass(true)
        .param("density_ratio", ratio)
        .param("coupling", tag)
        .param("expected_over_g", drag_expected / g)
        .param("effective_radius_offset_cells", DRAG_RETRACTION),
    ];
    if check {
        let catches =
            (r.acceleration - r.expected_without_internal).abs() / scale > 0.05 || ratio == 1.0;
        checks.push(
            Check::holds("distinct_from_no_internal_term", catches).param("density_ratio", ratio),
        );
    }
    checks
}

/// The travel run: gravity scaled per density ratio so that every body starts with the
/// acceleration of the lightest body under [`TRAVEL_GRAVITY`] × the window's gravity (about
/// the same number of steps to 10 D for all ratios; boundedness, not accuracy, is checked).
fn light_travel(s: &LightBody) -> anyhow::Result<LightBodyResult> {
    let mut t = *s;
    t.gravity_lattice = travel_gravity_ratio(s) * s.gravity_lattice;
    t.travel_diameters = 10.0;
    // 10 D took 23 000–26 000 steps at R = 16 (0.001 and 0.5, the slowest; top speeds 0.027 and
    // 0.030, Mach ≤ 0.05); the cap leaves 50 % margin.
    t.max_steps = 40_000;
    Ok(light_body(&t)?)
}

pub(super) fn light_body_added_mass(mode: Mode) -> anyhow::Result<Vec<Check>> {
    let cylinder = light_effective_radius(mode)?;
    let offset = cylinder.effective_radius_offset;
    let mut checks = vec![
        Check::report("effective_radius_offset_cells", offset, None)
            .with_pass(true)
            .param("from", "accelerated_cylinder (prescribed acceleration)")
            .param(
                "marker_force_over_rho_v_a",
                cylinder.marker_force_over_rho_v_a,
            )
            .param("drag_implied_offset_cells", DRAG_RETRACTION),
    ];
    for ratio in RATIOS {
        let s = light_setup(mode, ratio, AddedMass::Implicit, offset);
        let r = light_body(&s)?;
        checks.extend(light_window_checks(&s, &r, true, "implicit"));
        // Boundedness: over the window (quick); over 10 diameters of travel (full). A
        // neutrally buoyant body does not travel.
        if mode == Mode::Full && ratio != 1.0 {
            let travel = light_travel(&s)?;
            checks.push(
                Check::holds(
                    "travelled_10_diameters_bounded",
                    travel.bounded && travel.travel_diameters >= 10.0,
                )
                .param("density_ratio", ratio)
                .param("radius_cells", s.radius_cells)
                .param("travel_diameters", travel.travel_diameters)
                .param("gravity_over_window_gravity", travel_gravity_ratio(&s))
                .param("max_speed", travel.max_speed)
                .param("steps", travel.steps)
                .param("failure", travel.failure.clone().unwrap_or_default()),
            );
        } else {
            checks.push(
                Check::holds("bounded", r.bounded)
                    .param("density_ratio", ratio)
                    .param("max_speed", r.max_speed)
                    .param("steps", r.steps)
                    .param("failure", r.failure.clone().unwrap_or_default()),
            );
        }
    }
    // The same criterion catches a body equation without the internal-fluid term: the lightest
    // body run without it (its load and its Jacobian the markers' alone) follows
    // (ρ_f − ρ_b) g/(ρ_b + (1 + C_A) ρ_f V_e/V) and misses a₀ by far more than the tolerance.
    let mut s = light_setup(mode, 0.001, AddedMass::Implicit, offset);
    s.internal_term = InternalFluidTerm::Omitted;
    let r = light_body(&s)?;
    let g = s.gravity_lattice;
    let a0 = s.expected_acceleration(offset, InternalFluidTerm::Included);
    let scale = a0.abs().max(0.1 * g);
    let missed = (r.acceleration - a0).abs() / scale;
    checks.push(
        Check::holds("run_without_internal_term_fails_criterion", missed > 0.05)
            .param("density_ratio", 0.001)
            .param("error_over_scale_against_a0", missed)
            .param("acceleration_over_g", r.acceleration / g)
            .param("expected_over_g", a0 / g)
            .param(
                "expected_without_internal_term_over_g",
                r.expected_without_internal / g,
            )
            .param(
                "error_against_no_internal_value",
                (r.acceleration - r.expected_without_internal).abs()
                    / r.expected_without_internal.abs(),
            )
            .param("failure", r.failure.clone().unwrap_or_default()),
    );
    Ok(checks)
}

/// The travel runs' gravity, in units of the window's, for the lightest body: 10 D in about
/// 23 000 steps at R = 16 instead of 29 000 at 4.
const TRAVEL_GRAVITY: f64 = 8.0;

/// The travel run's gravity over the window's ([`light_travel`]).
fn travel_gravity_ratio(s: &LightBody) -> f64 {
    let lightest = LightBody {
        density_ratio: 0.0,
        ..*s
    };
    let a_target =
        TRAVEL_GRAVITY * lightest.expected_acceleration(s.effective_radius_offset, s.internal_term);
    let a = s.expected_acceleration(s.effective_radius_offset, s.internal_term);
    if a == 0.0 {
        f64::NAN
    } else {
        (a_target / a).abs()
    }
}

/// Report: the sweep with an explicit coupling (virtual mass `vm`), otherwise as the
/// added-mass case (window only).
fn light_body_explicit_sweep(mode: Mode, vm: VirtualMass, tag: &str) -> anyhow::Result<Vec<Check>> {
    let offset = light_effective_radius(mode)?.effective_radius_offset;
    let mut checks = Vec::new();
    for ratio in RATIOS {
        let s = light_setup(mode, ratio, AddedMass::Explicit(vm), offset);
        let r = light_body(&s)?;
        checks.extend(light_window_checks(&s, &r, false, tag));
    }
    Ok(checks)
}

pub(super) fn light_body_explicit_virtual_mass(mode: Mode) -> anyhow::Result<Vec<Check>> {
    light_body_explicit_sweep(
        mode,
        VirtualMass {
            coefficient: 2.0,
            extrapolation: ebullition_ibm::Extrapolation::Constant,
        },
        "explicit virtual mass C_V = 2",
    )
}

pub(super) fn light_body_no_virtual_mass(mode: Mode) -> anyhow::Result<Vec<Check>> {
    light_body_explicit_sweep(mode, VirtualMass::off(), "explicit, C_V = 0")
}

/// The quick form's bound. Its triple (R = 4, 6, 8) is the full one (8, 12, 16) halved, so under
/// an error E R^−p its finest change is 2^p times the full form's: a quick change below
/// 2 % · 2^p is a full one below the 2 %. The observed order is 1.34 on the full triple
/// and 1.40 on the quick one (reported, `observed_order`; docs/journal/2026-12-ibm.md); the bound takes p = 1,
/// the diffuse boundary's first order and below both, so 4 % (stricter than the 5.1 % that
/// p = 1.34 would allow).
const CONVERGENCE_QUICK_BOUND: f64 = 0.04;

/// The Galileo number Ga = U_g D/ν of `ibm/light-body-convergence`, U_g = √((1 − ρ_b/ρ_f) g D):
/// a terminal Reynolds number U_T D/ν of about 36 (checked ≤ 50 at every resolution), a steady
/// wake, no shedding (a cylinder sheds from Re ≈ 47 unbounded, later between walls).
const CONVERGENCE_GALILEO: f64 = 40.0;

/// U_g in lattice units at every resolution (the same Mach number): U_T ≈ 0.027.
const CONVERGENCE_U_G: f64 = 0.03;

/// The convergence runs' box height, diameters (periodic along the rise). The 10 D box of the
/// added-mass case is too short for a terminal velocity: the body meets its periodic image's
/// wake after about 9 D of travel and keeps speeding up (1.38 U_g at 40 D/U_g, R = 8, against
/// 0.90 at the steady stop here, after about 14 D of travel).
const CONVERGENCE_HEIGHT_DIAMETERS: usize = 30;

/// When the rise speed counts as steady: the mean velocity over the last 2 D of travel within
/// 0.5 % of the mean over the 2 D before (`SteadyStop`). The terminal velocity enters only
/// through the probe time 3 D/U_T, and the velocity there responds to it as
/// (d ln u/d ln t) δU_T/U_T, with d ln u/d ln t = 0.30–0.38 at the probe (reported): the creep
/// that the stop leaves (the speed 1–1.3 % above U_T at 30 D/U_g in a trial run at R = 8 in a
/// 40 D box) moves the probed velocity by about 0.4 %, alike at every resolution (docs/journal/2026-12-ibm.md).
/// The stop came after 15.7–16.6 D/U_T, 13.9–14.6 D of travel, at every resolution.
const CONVERGENCE_STEADY: SteadyStop = SteadyStop {
    tolerance: 0.005,
    span_diameters: 2.0,
    min_travel_diameters: 3.0,
};

/// The grid-convergence order p implied by the changes between three resolutions r0 < r1 < r2
/// under an error E r^(−p): the root of (r0^−p − r1^−p)/(r1^−p − r2^−p) = c01/c12 (signed
/// changes), by bisection on p ∈ [0.05, 8]; NaN when the changes are not monotone.
fn observed_order(r: [f64; 3], u: [f64; 3]) -> f64 {
    let target = (u[1] - u[0]) / (u[2] - u[1]);
    let f = |p: f64| (r[0].powf(-p) - r[1].powf(-p)) / (r[1].powf(-p) - r[2].powf(-p)) - target;
    let (mut lo, mut hi) = (0.05, 8.0);
    if !target.is_finite() || f(lo) * f(hi) > 0.0 {
        return f64::NAN;
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if f(lo) * f(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

pub(super) fn light_body_convergence(mode: Mode) -> anyhow::Result<Vec<Check>> {
    // ρ_b/ρ_f = 0.1, the simulator's method for bubbles (implicit added mass, MRT, markers at
    // R), as `ibm/light-body-added-mass`. Each run goes on until its rise speed is steady
    // (CONVERGENCE_STEADY), its own U_T; the velocity at t = 3 D/U_T is then read from the
    // recorded history (linear between steps).
    let ratio = 0.1;
    let u_g = CONVERGENCE_U_G;
    // The quick triple is the full one halved (the same ratios 2 : 3 : 4, the same observed
    // order).
    let radii: [f64; 3] = mode.pick([4.0, 6.0, 8.0], [8.0, 12.0, 16.0]);
    let mut probes = [0.0; 3];
    let mut terminal = [0.0; 3];
    let mut checks = Vec::new();
    let mut reynolds_max = 0.0f64;
    for (i, r) in radii.into_iter().enumerate() {
        let d = 2.0 * r;
        let nu = u_g * d / CONVERGENCE_GALILEO;
        let s = LightBody {
            radius_cells: r,
            width_diameters: 10,
            height_diameters: CONVERGENCE_HEIGHT_DIAMETERS,
            density_ratio: ratio,
            nu_lattice: nu,
            gravity_lattice: u_g * u_g / ((1.0 - ratio) * d),
            added_mass: AddedMass::Implicit,
            internal_term: InternalFluidTerm::Included,
            kernel: KERNEL,
            forcing: Forcing::Passes { passes: 3 },
            collision: light_collision(),
            travel_diameters: 0.0,
            // The stop came at 17–18 D/U_g (about 16 D/U_T); a run that is not steady by
            // 40 D/U_g fails the case.
            max_steps: (40.0 * d / u_g).round() as u64,
            marker_retraction: 0.0,
            // a₀ (the window's expected value) is not used here.
            effective_radius_offset: 0.0,
            steady: Some(CONVERGENCE_STEADY),
        };
        let res = light_body(&s)?;
        if let Some(f) = &res.failure {
            anyhow::bail!("R = {r} cells: {f}");
        }
        let Some(steady_step) = res.steady_step else {
            anyhow::bail!(
                "R = {r} cells: the rise speed was not steady within {} steps",
                s.max_steps
            );
        };
        let u_t = res.terminal_velocity;
        let t_probe = 3.0 * d / u_t;
        let u_probe = res.velocity_at(t_probe);
        // d ln u/d ln t at the probe, over ± 0.25 D/U_T.
        let dt = 0.25 * d / u_t;
        let log_slope = (res.velocity_at(t_probe + dt) / res.velocity_at(t_probe - dt)).ln()
            / ((t_probe + dt) / (t_probe - dt)).ln();
        let re_t = u_t * d / nu;
        reynolds_max = reynolds_max.max(re_t);
        probes[i] = u_probe;
        terminal[i] = u_t;
        // The history every D/U_T, over U_T (the approach to the terminal velocity).
        let every = (d / u_t).round().max(1.0) as usize;
        let approach: Vec<f64> = res
            .velocity_history
            .iter()
            .skip(every - 1)
            .step_by(every)
            .map(|u| (u / u_t * 1e4).round() / 1e4)
            .collect();
        checks.push(
            Check::report("velocity_at_3d_over_u_t", u_probe / u_t, None)
                .param("radius_cells", r)
                .param("terminal_velocity", u_t)
                .param("terminal_velocity_over_u_g", u_t / u_g)
                .param("terminal_reynolds", re_t)
                .param("velocity_at_probe_over_u_g", u_probe / u_g)
                .param("probe_step", t_probe)
                .param("steady_step", steady_step)
                .param("steady_after_d_over_u_t", steady_step as f64 * u_t / d)
                .param("travel_diameters_at_steady", res.travel_diameters)
                .param("dlnu_dlnt_at_probe", log_slope)
                .param("velocity_over_u_t_every_d_over_u_t", approach)
                .param(
                    "lattice",
                    format!(
                        "{} x {}",
                        (20.0 * r).round(),
                        (d * CONVERGENCE_HEIGHT_DIAMETERS as f64).round()
                    ),
                ),
        );
    }
    let change = (probes[2] - probes[1]).abs() / probes[2].abs();
    let order = observed_order(radii, probes);
    checks.push(
        // The criterion: under 2 % between the two finest of three resolutions (full:
        // R = 8, 12, 16); quick: CONVERGENCE_QUICK_BOUND.
        Check::at_most(
            "rise_velocity_change_finest",
            change,
            mode.pick(CONVERGENCE_QUICK_BOUND, 0.02),
            ErrorKind::Relative,
        )
        .param("radii_cells", format!("{radii:?}"))
        .param("velocities_at_3d_over_u_t_lattice", format!("{probes:?}"))
        .param("terminal_velocities_lattice", format!("{terminal:?}"))
        .param(
            "terminal_velocity_change_finest",
            (terminal[2] - terminal[1]).abs() / terminal[2].abs(),
        )
        .param(
            "coarse_to_middle_change",
            (probes[1] - probes[0]).abs() / probes[1].abs(),
        )
        .param("observed_order", order)
        .param("coupling", "implicit added mass, MRT, markers at R"),
    );
    checks.push(Check::at_most(
        "terminal_reynolds_max",
        reynolds_max,
        50.0,
        ErrorKind::Absolute,
    ));
    checks.push(Check::report("observed_order", order, None).with_pass(true));
    Ok(checks)
}
