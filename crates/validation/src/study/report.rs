//! The study's table as CSV and Markdown, its JSON, and [`write_all`], which writes them with
//! the plot.
//!
//! `study.csv` columns (an interface: add, never rename): `setting,axis,tau,dt_s,h_m,collision,
//! tau_minus_max,markers,ibm,kernel,steps,wall_s,status,diverged_step,error_pct,
//! height_error_pct,radius_error_pct,velocity_error_pct,rise_velocity_m_s,cost_vs_paper,pareto,
//! reference,cpu_s`. `status` is `ok`, `diverged` or `failed`; `error_pct` is the largest of the
//! three errors in %, or `diverged` / `failed`; `diverged_step` is the step of the divergence
//! (empty otherwise); `rise_velocity_m_s` the mean over the bubbles; `pareto` and `reference`
//! are `true` or `false`; `cost_vs_paper` is the paper setting's wall time to the window's end
//! (where it diverged: scaled from its steps done to its steps planned) over this row's;
//! `cpu_s` the CPU time of all threads (Linux). Empty fields are values that do not exist for
//! that row.
//!
//! Then the measures of driven bubbles, grains and bonds (empty for a scene without them, the
//! tube): `x_error_pct,force_error_pct,displacement_error_pct,solid_fraction_error_pct,
//! bonds_error_pct` (the [`Errors`](super::Errors) fields in %, each part of `error_pct`);
//! `x_shift_m` (the first driven bubble's horizontal displacement at the last sample time),
//! `fy_mean_n,fy_rms_n` (its vertical hydrodynamic force, mean and RMS over the samples'
//! interval), `grain_rms_displacement_m`, `solid_fraction` and `broken_bonds` (at the last sample
//! time), and `cost_vs_paper_cpu` (as `cost_vs_paper`, from CPU times).

use super::{Outcome, Row, StudyResult};
use ebullition_io::output::plot::format_sig;
use std::fmt::Write as _;
use std::path::Path;

/// The CSV header.
pub const CSV_HEADER: &str = "setting,axis,tau,dt_s,h_m,collision,tau_minus_max,markers,ibm,\
kernel,steps,wall_s,status,diverged_step,error_pct,height_error_pct,radius_error_pct,\
velocity_error_pct,rise_velocity_m_s,cost_vs_paper,pareto,reference,cpu_s,x_error_pct,\
force_error_pct,displacement_error_pct,solid_fraction_error_pct,bonds_error_pct,x_shift_m,\
fy_mean_n,fy_rms_n,grain_rms_displacement_m,solid_fraction,broken_bonds,cost_vs_paper_cpu";

/// The values a row's grain table shows: the first driven bubble's horizontal shift at the
/// last time and its mean and RMS vertical force; the grains' RMS displacement, the band's
/// solid fraction and the broken bonds at the last time (each `None` where it does not exist).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BodyValues {
    /// Horizontal displacement (m) of the first driven bubble at the last sample time.
    pub x_shift: Option<f64>,
    /// Its mean vertical hydrodynamic force (N).
    pub fy_mean: Option<f64>,
    /// Its RMS vertical hydrodynamic force (N).
    pub fy_rms: Option<f64>,
    /// The grains' RMS displacement (m) at the last sample time.
    pub grain_rms_displacement: Option<f64>,
    /// The band's solid fraction at the last sample time.
    pub solid_fraction: Option<f64>,
    /// Broken bonds by the last sample time.
    pub broken_bonds: Option<f64>,
}

/// The [`BodyValues`] of a row (all `None` unless it finished).
pub fn body_values(row: &Row) -> BodyValues {
    let Outcome::Ok { samples: s } = &row.outcome else {
        return BodyValues::default();
    };
    let b = s.driven.iter().position(|&d| d);
    BodyValues {
        x_shift: b.and_then(|b| Some(s.x[b].last()? - s.x0[b])),
        fy_mean: b.map(|b| s.force_mean[b]),
        fy_rms: b.map(|b| s.force_rms[b]),
        grain_rms_displacement: s.grain_rms_displacement.last().copied(),
        solid_fraction: s.solid_fraction.last().copied(),
        broken_bonds: s.broken_bonds.last().copied(),
    }
}

/// Whether a study measured driven bubbles or grains (its Markdown then has the grain table).
pub fn has_body_measures(result: &StudyResult) -> bool {
    result.rows.iter().any(|r| match &r.outcome {
        Outcome::Ok { samples } => {
            samples.driven.iter().any(|&d| d) || !samples.grain_rms_displacement.is_empty()
        }
        _ => false,
    })
}

/// The status word of an outcome.
pub fn status(o: &Outcome) -> &'static str {
    match o {
        Outcome::Ok { .. } => "ok",
        Outcome::Diverged { .. } => "diverged",
        Outcome::Failed { .. } => "failed",
    }
}

/// The mean rise velocity over the bubbles of a finished run.
fn mean_rise(row: &Row) -> Option<f64> {
    match &row.outcome {
        Outcome::Ok { samples } if !samples.rise_velocity.is_empty() => {
            Some(samples.rise_velocity.iter().sum::<f64>() / samples.rise_velocity.len() as f64)
        }
        _ => None,
    }
}

/// The `error_pct` field: the error in %, `diverged`, `failed`, or empty (no reference).
fn error_field(row: &Row) -> String {
    match (&row.outcome, row.errors) {
        (Outcome::Diverged { .. }, _) => "diverged".into(),
        (Outcome::Failed { .. }, _) => "failed".into(),
        (_, Some(e)) => format!("{:.4}", 100.0 * e.max()),
        _ => String::new(),
    }
}

/// The study as CSV, one row per setting.
pub fn csv(result: &StudyResult) -> String {
    let mut out = String::from(CSV_HEADER);
    out.push('\n');
    let opt = |v: Option<f64>, f: &dyn Fn(f64) -> String| v.map(f).unwrap_or_default();
    for r in &result.rows {
        let diverged_step = match r.outcome {
            Outcome::Diverged { step, .. } => step.to_string(),
            _ => String::new(),
        };
        let pct = |v: f64| format!("{:.4}", 100.0 * v);
        let v = body_values(r);
        let _ = writeln!(
            out,
            "{},{},{},{:e},{:e},{},{},{},{},{},{},{:.6},{},{},{},{},{},{},{},{},{},{},{},{},{},{},\
             {},{},{},{},{},{},{},{},{}",
            r.label,
            r.axis.name(),
            r.tau,
            r.dt,
            r.spacing,
            r.collision,
            r.tau_minus_max,
            r.markers,
            r.ibm,
            r.kernel,
            r.steps,
            r.wall_s,
            status(&r.outcome),
            diverged_step,
            error_field(r),
            opt(r.errors.map(|e| e.height), &pct),
            opt(r.errors.map(|e| e.radius), &pct),
            opt(r.errors.map(|e| e.velocity), &pct),
            opt(mean_rise(r), &|v| format!("{v:.6}")),
            opt(r.cost_vs_paper, &|v| format!("{v:.2}")),
            r.pareto,
            r.reference,
            opt(r.cpu_s, &|v| format!("{v:.2}")),
            opt(r.errors.and_then(|e| e.x_position), &pct),
            opt(r.errors.and_then(|e| e.force), &pct),
            opt(r.errors.and_then(|e| e.displacement), &pct),
            opt(r.errors.and_then(|e| e.solid_fraction), &pct),
            opt(r.errors.and_then(|e| e.bonds), &pct),
            opt(v.x_shift, &|v| format!("{v:e}")),
            opt(v.fy_mean, &|v| format!("{v:e}")),
            opt(v.fy_rms, &|v| format!("{v:e}")),
            opt(v.grain_rms_displacement, &|v| format!("{v:e}")),
            opt(v.solid_fraction, &|v| format!("{v:.6}")),
            opt(v.broken_bonds, &|v| format!("{v}")),
            opt(r.cost_vs_paper_cpu, &|v| format!("{v:.2}")),
        );
    }
    out
}

/// The study as Markdown: a header on the plan and the reference's own error, then the table.
pub fn markdown(result: &StudyResult) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "## Study of `{}`\n", result.scene);
    let _ = writeln!(out, "{}.\n", result.description);
    match &result.reference_error {
        Some(re) => {
            let order = match re.observed_order {
                Some((lo, hi)) => format!(
                    "observed order {}–{} on {} of {} quantities, order 1 assumed on the rest",
                    format_sig(lo, 2),
                    format_sig(hi, 2),
                    re.quantities - re.assumed_order_one,
                    re.quantities
                ),
                None => "no quantity converges monotonically: order 1 assumed".into(),
            };
            let mut parts = format!(
                "height {:.2} %, radius {:.2} %, rise velocity {:.2} %",
                100.0 * re.errors.height,
                100.0 * re.errors.radius,
                100.0 * re.errors.velocity
            );
            let e = &re.errors;
            for (name, v) in [
                ("horizontal position", e.x_position),
                ("force", e.force),
                ("grain displacement", e.displacement),
                ("band solid fraction", e.solid_fraction),
                ("broken bonds", e.bonds),
            ] {
                if let Some(v) = v {
                    let _ = write!(parts, ", {name} {:.2} %", 100.0 * v);
                }
            }
            let _ = writeln!(
                out,
                "Reference `{}`: its own error by Richardson extrapolation from the two finest \
                 levels ({order}): {parts}.\n",
                result.reference,
            );
        }
        None => {
            let _ = writeln!(
                out,
                "Reference `{}`: its own error could not be estimated (an h level did not \
                 finish).\n",
                result.reference
            );
        }
    }
    observables_table(&mut out, result);
    seeds_table(&mut out, result);
    if has_body_measures(result) {
        body_table(&mut out, result);
        return out;
    }
    out.push_str(
        "| setting | axis | τ | Δt (s) | h (mm) | collision | markers | IBM | kernel | steps | \
         wall (s) | CPU (s) | error (%) | height (%) | radius (%) | velocity (%) | rise (m/s) | × cheaper \
         than paper | Pareto |\n",
    );
    out.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in &result.rows {
        let _ = writeln!(
            out,
            "{} {} | {} | {} | {} | {} | {} | {} |",
            setting_cells(r),
            error_cell(r),
            percent(r.errors.map(|e| e.height)),
            percent(r.errors.map(|e| e.radius)),
            percent(r.errors.map(|e| e.velocity)),
            mean_rise(r).map_or("–".into(), |v| format!("{v:.4}")),
            r.cost_vs_paper.map_or("–".into(), |v| format!("{v:.1}")),
            if r.pareto { "★" } else { "" },
        );
    }
    out
}

/// A row's first twelve cells (setting, axis, τ, Δt, h, collision, markers, IBM, kernel,
/// steps, wall and CPU time), from the opening `|` to the one before the error cell.
fn setting_cells(r: &Row) -> String {
    let collision = if r.collision == "bgk" {
        r.collision.clone()
    } else {
        format!("{} (τ−max {})", r.collision, r.tau_minus_max)
    };
    format!(
        "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.1} | {} |",
        r.label,
        r.axis.name(),
        r.tau,
        format_sig(r.dt, 3),
        format_sig(r.spacing * 1e3, 3),
        collision,
        r.markers,
        r.ibm,
        r.kernel,
        r.steps,
        r.wall_s,
        r.cpu_s.map_or("–".into(), |v| format!("{v:.1}")),
    )
}

/// A relative error as a percentage with two decimals, or `–`.
fn percent(v: Option<f64>) -> String {
    v.map_or("–".into(), |v| format!("{:.2}", 100.0 * v))
}

/// The `error` cell of a row: `diverged (…)`, `failed`, `reference`, the error in %, or `–`.
fn error_cell(r: &Row) -> String {
    match (&r.outcome, r.errors) {
        (Outcome::Diverged { step, time_s, .. }, _) => {
            format!("diverged (step {step}, t = {} s)", format_sig(*time_s, 3))
        }
        (Outcome::Failed { .. }, _) => "failed".into(),
        _ if r.reference => "reference".into(),
        (_, Some(e)) => format!("{:.2}", 100.0 * e.max()),
        _ => "–".into(),
    }
}

/// The table of a study with driven bubbles or grains: the settings, then `bubble` (the
/// largest of the height, radius and rise-velocity errors, ≈ 0 for a prescribed vertical
/// velocity) and the body measures' errors, then their values at the last sample time.
fn body_table(out: &mut String, result: &StudyResult) {
    out.push_str(
        "| setting | axis | τ | Δt (s) | h (mm) | collision | markers | IBM | kernel | steps | \
         wall (s) | CPU (s) | error (%) | bubble (%) | x (%) | force (%) | grains (%) | band φ (%) \
         | bonds (%) | x shift (µm) | Fy mean (N) | Fy RMS (N) | grain RMS disp. (µm) | band φ | \
         broken bonds | × cheaper (wall) | × cheaper (CPU) | Pareto |\n",
    );
    out.push_str(&"|---".repeat(28));
    out.push_str("|\n");
    for r in &result.rows {
        let e = r.errors;
        let v = body_values(r);
        let sig = |v: Option<f64>, scale: f64| v.map_or("–".into(), |v| format_sig(v * scale, 3));
        let _ = writeln!(
            out,
            "{} {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            setting_cells(r),
            error_cell(r),
            percent(e.map(|e| e.bubble())),
            percent(e.and_then(|e| e.x_position)),
            percent(e.and_then(|e| e.force)),
            percent(e.and_then(|e| e.displacement)),
            percent(e.and_then(|e| e.solid_fraction)),
            percent(e.and_then(|e| e.bonds)),
            sig(v.x_shift, 1e6),
            sig(v.fy_mean, 1.0),
            sig(v.fy_rms, 1.0),
            sig(v.grain_rms_displacement, 1e6),
            v.solid_fraction.map_or("–".into(), |v| format!("{v:.4}")),
            v.broken_bonds.map_or("–".into(), |v| format!("{v}")),
            r.cost_vs_paper.map_or("–".into(), |v| format!("{v:.1}")),
            r.cost_vs_paper_cpu
                .map_or("–".into(), |v| format!("{v:.1}")),
            if r.pareto { "★" } else { "" },
        );
    }
}

/// Writes `study.csv`, `study.md`, `study.json` and `study.png` into `dir`.
pub fn write_all(dir: &Path, result: &StudyResult) -> Result<(), String> {
    let write = |name: &str, bytes: &[u8]| {
        ebullition_io::output::write_atomically(&dir.join(name), bytes)
            .map_err(|e| format!("cannot write {}: {e}", dir.join(name).display()))
    };
    write("study.csv", csv(result).as_bytes())?;
    write("study.md", markdown(result).as_bytes())?;
    let json = serde_json::to_string_pretty(result).expect("a study result serialises");
    write("study.json", json.as_bytes())?;
    super::plot::study_plot(result)
        .write_png(&dir.join("study.png"))
        .map_err(|e| format!("cannot write {}: {e}", dir.join("study.png").display()))
}

/// The observables at the three h levels: value, observed order, extrapolated value, error bar.
fn observables_table(out: &mut String, result: &StudyResult) {
    if result.observables.is_empty() {
        return;
    }
    out.push_str(
        "Each observable at the h levels 2h, h, h/2 (the reference): its order, its \
         Richardson extrapolation and its error bar (Roache's GCI, F_s = 1.25; the spread where \
         the levels oscillate or move apart):\n\n| observable | unit | 2h | h | h/2 | convergence | observed order \
         | extrapolated | error bar |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    let v = |x: Option<f64>| x.map_or("—".to_string(), |x| format_sig(x, 4));
    for o in &result.observables {
        let convergence = serde_json::to_value(o.convergence).expect("a convergence serialises");
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            o.name,
            o.unit,
            v(o.levels[0]),
            v(o.levels[1]),
            v(o.levels[2]),
            convergence.as_str().unwrap_or_default(),
            o.observed_order
                .map_or("—".to_string(), |p| format_sig(p, 3)),
            v(o.extrapolated),
            v(o.error_bar)
        );
    }
    out.push('\n');
}

/// The base point's observables over its packing seeds: mean and 95 % confidence interval.
fn seeds_table(out: &mut String, result: &StudyResult) {
    let Some(first) = result.seed_statistics.first() else {
        return;
    };
    let seeds: Vec<String> = first.seeds.iter().map(u64::to_string).collect();
    let _ = write!(
        out,
        "The base point over {} packing seeds ({}): the mean and the half-width of its 95 % \
         confidence interval (Student's t):\n\n| observable | unit | mean | ± 95 % | std | values |\n\
         |---|---|---|---|---|---|\n",
        seeds.len(),
        seeds.join(", ")
    );
    for st in &result.seed_statistics {
        let values: Vec<String> = st.values.iter().map(|v| format_sig(*v, 4)).collect();
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} |",
            st.name,
            st.unit,
            format_sig(st.mean, 4),
            format_sig(st.ci95, 3),
            format_sig(st.std, 3),
            values.join(", ")
        );
    }
    out.push('\n');
}
