//! Validation cases of the `ebullition-lbm` crate. The physics lives in
//! `ebullition_lbm::scenarios`; this module turns its results into checks.

use super::{Case, Check, ErrorKind, Mode};
use crate::runs::lbm::{self as scenarios, SteadyMethod, TaylorGreen};
use ebullition_lbm::{Collision, NonEquilibrium, Storage};

/// The `lbm/*` cases.
pub(crate) fn cases() -> Vec<Case> {
    vec![
        Case {
            id: "lbm/couette",
            summary: "moving-wall channel: half-way bounce-back gives the exact linear profile",
            run: couette,
        },
        Case {
            id: "lbm/poiseuille-bgk",
            summary: "force-driven channel, BGK: the discrete solution with slip g(16Λ−3)/(24ν), Λ = (τ−½)²",
            run: poiseuille_bgk,
        },
        Case {
            id: "lbm/poiseuille-trt",
            summary: "force-driven channel, TRT Λ = 3/16: exact; with the τ⁻ cap active, the slip of the effective Λ",
            run: poiseuille_trt,
        },
        Case {
            id: "lbm/taylor-green",
            summary: "Taylor–Green decay rate, BGK, N = 32, τ = 0.8",
            run: taylor_green,
        },
        Case {
            id: "lbm/taylor-green-order",
            summary: "Taylor–Green decay rate, BGK τ = 1: second-order convergence over N = 16, 32, 64",
            run: taylor_green_order,
        },
        Case {
            id: "lbm/conservation",
            summary: "mass conserved with walls and solids; momentum changes by exactly the applied force",
            run: conservation,
        },
        Case {
            id: "lbm/hydrostatic",
            summary: "gravity-in-fluid mode: the exact discrete hydrostatic start stays at rest",
            run: hydrostatic,
        },
        Case {
            id: "lbm/extreme-tau-trt",
            summary: "Taylor–Green at τ = 0.50001, grid Reynolds 30, TRT (τ⁻ capped): bounded, rate within 2 %",
            run: |m| extreme_tau(m, Collision::trt(), false),
        },
        Case {
            id: "lbm/extreme-tau-mrt",
            summary: "Taylor–Green at τ = 0.50001, grid Reynolds 30, MRT: bounded, rate within 2 %",
            run: |m| extreme_tau(m, Collision::mrt(), false),
        },
        Case {
            id: "lbm/extreme-tau-bgk",
            summary: "(report) Taylor–Green at τ = 0.50001, grid Reynolds 30, BGK: bounded or a typed divergence error",
            run: |m| extreme_tau(m, Collision::Bgk, true),
        },
        Case {
            id: "lbm/storage-f32",
            summary: "f32 storage (f − w_q): Taylor–Green at τ = 0.8 and 0.50001 within the f64 cases' bounds, and its distance from f64",
            run: storage_f32,
        },
        Case {
            id: "lbm/shear-layer-bgk",
            summary: "(report) doubly periodic shear layer at τ = 0.50001, BGK: bounded or not",
            run: |m| shear_layer(m, Collision::Bgk),
        },
        Case {
            id: "lbm/shear-layer-trt",
            summary: "(report) doubly periodic shear layer at τ = 0.50001, TRT: bounded or not",
            run: |m| shear_layer(m, Collision::trt()),
        },
        Case {
            id: "lbm/shear-layer-mrt",
            summary: "(report) doubly periodic shear layer at τ = 0.50001, MRT: bounded or not",
            run: |m| shear_layer(m, Collision::mrt()),
        },
    ]
}

/// Steady channel flows are exact solutions of the lattice equations; what is left after 40
/// e-folds of the slowest mode is round-off accumulated over the run (≈ 1e-13 of the scale), so
/// 1e-10 (the bound) has three decades of margin and still catches any O(Ma²) or
/// O(h²) defect.
const EXACT: f64 = 1e-10;

fn couette(_mode: Mode) -> anyhow::Result<Vec<Check>> {
    let (n, tau, u) = (8, 0.8, 0.01);
    let mut checks = Vec::new();
    for c in [Collision::Bgk, Collision::trt()] {
        let r = scenarios::couette(n, tau, c, u)?;
        checks.push(
            Check::at_most(
                "max_error_over_wall_speed",
                r.max_relative_error(),
                EXACT,
                ErrorKind::Relative,
            )
            .param("operator", c.name())
            .param("n", n)
            .param("tau", tau)
            .param("steps", r.steps),
        );
    }
    // MRT with a free bulk rate (s_e = 1 ≠ 1/τ) is exact only up to O(u_wall²): report it.
    let r = scenarios::couette(n, tau, Collision::mrt(), u)?;
    checks.push(
        Check::report(
            "mrt_max_error_over_wall_speed",
            r.max_relative_error(),
            None,
        )
        .param("operator", "mrt")
        .param("n", n)
        .param(
            "note",
            "O(u_wall^2) from s_bulk != 1/tau; not an exactness claim",
        ),
    );
    Ok(checks)
}

fn poiseuille_bgk(_mode: Mode) -> anyhow::Result<Vec<Check>> {
    let (n, g) = (8, 1e-6);
    let mut checks = Vec::new();
    for tau in [0.6, 0.8, 1.0, 1.5] {
        let r = scenarios::poiseuille(n, tau, Collision::Bgk, g, SteadyMethod::FromRest)?;
        checks.push(
            Check::at_most(
                "max_error_over_centre_speed",
                r.max_relative_error(),
                EXACT,
                ErrorKind::Relative,
            )
            .param("tau", tau)
            .param("n", n)
            .param("magic", r.magic)
            .param("steps", r.steps),
        );
    }
    Ok(checks)
}

fn poiseuille_trt(mode: Mode) -> anyhow::Result<Vec<Check>> {
    let (n, g) = (8, 1e-6);
    let mut checks = Vec::new();
    for tau in [0.52, 0.6, 1.0, 2.0] {
        let r = scenarios::poiseuille(n, tau, Collision::trt(), g, SteadyMethod::FromRest)?;
        checks.push(
            Check::at_most(
                "max_error_over_centre_speed",
                r.max_relative_error(),
                EXACT,
                ErrorKind::Relative,
            )
            .param("tau_plus", tau)
            .param("n", n)
            .param("magic", r.magic)
            .param("steps", r.steps),
        );
    }
    // τ⁺ = 0.50001: the cap τ⁻ = 10 is active, Λ_eff = 1e-5 · 9.5. Stepping from rest would need
    // ~1e7 steps, so the stationary lattice equations are solved directly (Newton on the kernel's
    // own step map). Their condition number (the slowest mode decays by ~2e-6 per step) turns the
    // 1e-16 residual into ~1e-10 of the centre speed, hence the 1e-8.
    let (n, tau) = (4, 0.50001);
    let r = scenarios::poiseuille(n, tau, Collision::trt(), 1e-8, SteadyMethod::Direct)?;
    checks.push(
        Check::at_most(
            "capped_max_error_over_centre_speed",
            r.max_relative_error(),
            1e-8,
            ErrorKind::Relative,
        )
        .param("tau_plus", tau)
        .param("n", n)
        .param("magic_effective", r.magic)
        .param("method", "stationary equations solved directly"),
    );
    checks.push(
        Check::relative("effective_magic", r.magic, 1e-5 * 9.5, 1e-9).param("tau_minus_max", 10.0),
    );
    if mode == Mode::Full {
        // The same, stepped from rest for 2e7 steps (the slowest mode decays by ~2e-6 per step:
        // e^{−41} by then); the 2e7 steps' round-off stays well inside 1e-8 of the centre speed.
        let steps = 20_000_000;
        let r = scenarios::poiseuille(n, tau, Collision::trt(), 1e-8, SteadyMethod::Steps(steps))?;
        checks.push(
            Check::at_most(
                "capped_from_rest_max_error_over_centre_speed",
                r.max_relative_error(),
                1e-8,
                ErrorKind::Relative,
            )
            .param("tau_plus", tau)
            .param("n", n)
            .param("steps", steps),
        );
    }
    Ok(checks)
}

fn tg_settings(n: usize, tau: f64, u0: f64, collision: Collision) -> TaylorGreen {
    let td = TaylorGreen::decay_time(n, tau);
    TaylorGreen {
        n,
        tau,
        collision,
        u0,
        fit_from: (0.1 * td).round() as u64,
        fit_to: (0.6 * td).round() as u64,
        samples: 26,
        neq: NonEquilibrium::FromVelocityGradient,
        storage: Storage::F64,
    }
}

fn taylor_green(_mode: Mode) -> anyhow::Result<Vec<Check>> {
    let (n, tau) = (32, 0.8);
    let r = scenarios::taylor_green(tg_settings(n, tau, 0.01, Collision::Bgk))?;
    // The BGK decay rate carries an O((kh)²) truncation error; at N = 32, τ = 0.8 it is about
    // 0.1 %, and the 0.5 % bound leaves room for the O(Ma²) = 1e-4 compressibility error.
    Ok(vec![
        Check::relative("decay_rate", r.rate, r.rate_exact, 5e-3)
            .param("n", n)
            .param("tau", tau)
            .param("u0", 0.01),
    ])
}

fn taylor_green_order(_mode: Mode) -> anyhow::Result<Vec<Check>> {
    let tau = 1.0;
    let mut errors = Vec::new();
    for n in [16, 32, 64] {
        let r = scenarios::taylor_green(tg_settings(n, tau, 0.01, Collision::Bgk))?;
        errors.push((n, r.relative_error()));
    }
    let mut checks: Vec<Check> = errors
        .iter()
        .map(|(n, e)| Check::report("rate_error", *e, None).param("n", *n))
        .collect();
    for w in errors.windows(2) {
        let order = (w[0].1 / w[1].1).log2();
        // A second-order method: the band 1.8–2.2 allows for the O(Ma²) floor.
        checks.push(
            Check::within("observed_order", order, 1.8, 2.2)
                .param("n_coarse", w[0].0)
                .param("n_fine", w[1].0),
        );
    }
    Ok(checks)
}

fn conservation(mode: Mode) -> anyhow::Result<Vec<Check>> {
    let steps = mode.pick(10_000, 10_000);
    let mut checks = Vec::new();
    for c in [Collision::Bgk, Collision::trt(), Collision::mrt()] {
        let r = scenarios::conservation(0.7, c, steps)?;
        // Each collision restores its cell's mass to the last bit of one sum, so the total mass
        // only random-walks at ε/√cells per step: 1e-12 (the bound) is far above it.
        checks.push(
            Check::at_most(
                "mass_relative_change",
                r.mass_relative_change,
                1e-12,
                ErrorKind::Relative,
            )
            .param("operator", c.name())
            .param("steps", steps),
        );
        // Momentum gains exactly ΣF per step in exact arithmetic; in f64 each step's sum over
        // 1024 cells rounds at ~ε |P|, and |P| ≫ |t ΣF| early on, so the error relative to the
        // applied impulse grows to ~1e-13 over 1e4 steps. 1e-11 bounds it with two decades.
        checks.push(
            Check::at_most(
                "momentum_error_over_impulse",
                r.momentum_relative_error,
                1e-11,
                ErrorKind::Relative,
            )
            .param("operator", c.name())
            .param("steps", steps),
        );
    }
    Ok(checks)
}

fn hydrostatic(_mode: Mode) -> anyhow::Result<Vec<Check>> {
    let (n, steps, g) = (32, 10_000, [0.0, -1e-4]);
    let mut checks = Vec::new();
    for c in [Collision::Bgk, Collision::trt(), Collision::mrt()] {
        let u = scenarios::hydrostatic_box(n, n, 0.8, c, g, steps)?;
        // The start is an exact fixed point of the lattice equations; only round-off moves it
        // (≈ 1e-15), and the issue bounds it at 1e-12.
        checks.push(
            Check::at_most("max_speed", u, 1e-12, ErrorKind::Absolute)
                .param("operator", c.name())
                .param("g", g[1])
                .param("density_contrast", 3.0 * 1e-4 * n as f64)
                .param("steps", steps),
        );
    }
    Ok(checks)
}

fn extreme_tau(mode: Mode, collision: Collision, report_only: bool) -> anyhow::Result<Vec<Check>> {
    let (n, tau) = (32, 0.50001);
    let nu = (tau - 0.5) / 3.0;
    let u0 = 30.0 * nu;
    let steps = mode.pick(30_000, 100_000);
    let relax = collision.relaxation(tau)?;
    let settings = TaylorGreen {
        n,
        tau,
        collision,
        u0,
        fit_from: (5.0 * relax.tau_minus).ceil() as u64,
        fit_to: steps,
        samples: 61,
        neq: NonEquilibrium::FromVelocityGradient,
        storage: Storage::F64,
    };
    let r = scenarios::taylor_green(settings)?;
    let bounded = r.diverged.is_none() && r.max_speed_ratio < 1.5;
    let base = |c: Check| {
        c.param("operator", collision.name())
            .param("n", n)
            .param("tau", tau)
            .param("grid_reynolds", u0 / nu)
            .param("steps", steps)
            .param("magic_effective", r.magic)
    };
    if report_only {
        // Passes if bounded, or if it stopped with the typed divergence error (never a NaN).
        let mut b = Check::report("bounded", if bounded { 1.0 } else { 0.0 }, None).with_pass(true);
        let mut out = Vec::new();
        match &r.diverged {
            None => out.push(base(Check::report("rate_error", r.relative_error(), None))),
            Some(e) => {
                let typed = matches!(e, ebullition_lbm::LbmError::Unstable { .. });
                b = b.param("divergence", e.to_string()).with_pass(typed);
            }
        }
        out.push(base(b));
        return Ok(out);
    }
    // At τ = 0.50001 the decay over 1e5 steps is only ~2.6 %, and TRT/MRT with the capped τ⁻
    // carry an O(Λ_eff, Ma²) error in the rate; the issue bounds it at 2 %.
    Ok(vec![
        base(Check::holds("bounded", bounded)),
        base(Check::relative("decay_rate", r.rate, r.rate_exact, 0.02)),
    ])
}

/// The Taylor–Green cases of `lbm/taylor-green` and `lbm/extreme-tau-*` with f32 storage:
/// each must meet the bound of its f64 case (the method's accuracy, which f32 rounding must
/// not spend), and the distance of its rate from the f64 rate is reported. A stored
/// deviation f − w_q is rounded to 2⁻²⁴ of itself per step; the rate error this adds is
/// what the report shows.
fn storage_f32(mode: Mode) -> anyhow::Result<Vec<Check>> {
    let mut checks = Vec::new();
    let (n, tau, u0) = (32, 0.8, 0.01);
    let wide = scenarios::taylor_green(tg_settings(n, tau, u0, Collision::Bgk))?;
    let narrow = scenarios::taylor_green(TaylorGreen {
        storage: Storage::F32,
        ..tg_settings(n, tau, u0, Collision::Bgk)
    })?;
    let base = |c: Check| c.param("operator", "bgk").param("n", n).param("tau", tau);
    checks.push(base(Check::relative(
        "decay_rate",
        narrow.rate,
        narrow.rate_exact,
        5e-3,
    )));
    checks.push(base(Check::report(
        "rate_change_from_f64",
        (narrow.rate - wide.rate).abs() / wide.rate,
        None,
    )));
    let (tau, steps) = (0.50001, mode.pick(30_000, 100_000));
    let nu = (tau - 0.5) / 3.0;
    for collision in [Collision::trt(), Collision::mrt()] {
        let relax = collision.relaxation(tau)?;
        let settings = |storage| TaylorGreen {
            n,
            tau,
            collision,
            u0: 30.0 * nu,
            fit_from: (5.0 * relax.tau_minus).ceil() as u64,
            fit_to: steps,
            samples: 61,
            neq: NonEquilibrium::FromVelocityGradient,
            storage,
        };
        let wide = scenarios::taylor_green(settings(Storage::F64))?;
        let narrow = scenarios::taylor_green(settings(Storage::F32))?;
        let bounded = narrow.diverged.is_none() && narrow.max_speed_ratio < 1.5;
        let base = |c: Check| {
            c.param("operator", collision.name())
                .param("n", n)
                .param("tau", tau)
                .param("grid_reynolds", 30)
                .param("steps", steps)
        };
        checks.push(base(Check::holds("bounded", bounded)));
        checks.push(base(Check::relative(
            "decay_rate",
            narrow.rate,
            narrow.rate_exact,
            0.02,
        )));
        checks.push(base(Check::report(
            "rate_change_from_f64",
            (narrow.rate - wide.rate).abs() / wide.rate,
            None,
        )));
    }
    Ok(checks)
}

fn shear_layer(mode: Mode, collision: Collision) -> anyhow::Result<Vec<Check>> {
    let n = mode.pick(64, 128);
    let (kappa, delta, u, tau) = (80.0, 0.05, 0.04, 0.50001);
    let r = scenarios::shear_layer(n, tau, collision, kappa, delta, u, 1.0)?;
    let bounded = r.diverged.is_none();
    // Report-only: bounded or not is the finding. It passes unless the run produced a NaN
    // without the typed divergence error.
    let mut b = Check::report("bounded", if bounded { 1.0 } else { 0.0 }, None)
        .param("operator", collision.name())
        .param("n", n)
        .param("tau", tau)
        .param("turnovers", 1.0);
    let mut out = Vec::new();
    match &r.diverged {
        None => out.push(
            Check::report("max_speed_over_u", r.max_speed_ratio, None)
                .param("operator", collision.name())
                .param("n", n),
        ),
        Some(e) => {
            let typed = matches!(e, ebullition_lbm::LbmError::Unstable { .. });
            b = b.param("divergence", e.to_string()).with_pass(typed);
            out.push(
                Check::report("steps_before_divergence", r.steps as f64, None)
                    .param("operator", collision.name())
                    .param("n", n),
            );
        }
    }
    out.insert(0, b);
    Ok(out)
}
