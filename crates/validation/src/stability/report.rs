//! The stability map's limits, table and files: `stability.csv`, `stability.md`,
//! `stability.json` and `stability.png`.

use super::{MapAxis, PointResult, StabilityMap, Verdict};
use ebullition_io::output::plot::format_sig;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// Where one row's stable range begins along its axis.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Limit {
    /// The axis.
    pub axis: MapAxis,
    /// The row.
    pub row: &'static str,
    /// The smallest value from which every larger value of the row ran [`Verdict::Stable`];
    /// `null` when the largest did not.
    pub stable_from: Option<f64>,
    /// The smallest value from which every larger value ran to the end (bonds lost allowed);
    /// `null` when the largest did not.
    pub runs_from: Option<f64>,
    /// The largest value that did not run stable, and how it ended (`verdict`, or the cause's
    /// code); `null` when every value did.
    pub last_failure: Option<(f64, String)>,
}

/// The limits of every row, in the order the rows first appear.
pub fn limits(points: &[PointResult]) -> Vec<Limit> {
    let mut rows: Vec<(MapAxis, &'static str)> = Vec::new();
    for p in points {
        if !rows.contains(&(p.axis, p.row)) {
            rows.push((p.axis, p.row));
        }
    }
    rows.into_iter()
        .map(|(axis, row)| {
            let mut pts: Vec<&PointResult> = points
                .iter()
                .filter(|p| p.axis == axis && p.row == row)
                .collect();
            pts.sort_by(|a, b| a.value.total_cmp(&b.value));
            // Walking down from the largest value, the range holds while the verdict does.
            let from = |ok: &dyn Fn(&PointResult) -> bool| {
                let mut v = None;
                for p in pts.iter().rev() {
                    if !ok(p) {
                        break;
                    }
                    v = Some(p.value);
                }
                v
            };
            let last_failure = pts
                .iter()
                .rev()
                .find(|p| p.verdict != Verdict::Stable)
                .map(|p| (p.value, outcome(p)));
            Limit {
                axis,
                row,
                stable_from: from(&|p| p.verdict == Verdict::Stable),
                runs_from: from(&|p| matches!(p.verdict, Verdict::Stable | Verdict::BondsLost)),
                last_failure,
            }
        })
        .collect()
}

/// A point's outcome in one word: `stable`, `bonds-lost`, `refused`, or the divergence's cause.
pub fn outcome(p: &PointResult) -> String {
    match p.verdict {
        Verdict::Stable => "stable".into(),
        Verdict::BondsLost => "bonds-lost".into(),
        Verdict::Refused => "refused".into(),
        Verdict::Diverged => p.cause.unwrap_or("other").into(),
    }
}

/// The CSV: one line per point.
pub fn csv(map: &StabilityMap) -> String {
    let mut s = String::from(
        "axis,row,value,verdict,cause,steps,bonds,broken_bonds,max_mach,max_density_deviation,\
         fluid_steps_per_contact_period,wall_s\n",
    );
    for p in &map.points {
        let axis = serde_json::to_value(p.axis).expect("an axis serialises");
        let verdict = serde_json::to_value(p.verdict).expect("a verdict serialises");
        let _ = writeln!(
            s,
            "{},{},{:e},{},{},{},{},{},{:e},{:e},{},{:.3}",
            axis.as_str().unwrap_or_default(),
            p.row,
            p.value,
            verdict.as_str().unwrap_or_default(),
            p.cause.unwrap_or(""),
            p.steps,
            p.bonds,
            p.broken_bonds,
            p.max_mach,
            p.max_density_deviation,
            p.fluid_steps_per_contact_period
                .map_or(String::new(), |v| format!("{v:e}")),
            p.wall_s
        );
    }
    s
}

/// The Markdown: per axis, one table of rows against values, then the limits.
pub fn markdown(map: &StabilityMap) -> String {
    let mut s = format!(
        "# Stability map of `{}`: {} steps a point, Δt = {} s\n",
        map.scene,
        map.steps,
        format_sig(map.dt_s, 3)
    );
    for axis in [
        MapAxis::TauMinusHalf,
        MapAxis::TauFixedViscosity,
        MapAxis::DensityRatio,
        MapAxis::ContactPeriod,
    ] {
        let pts: Vec<&PointResult> = map.points.iter().filter(|p| p.axis == axis).collect();
        if pts.is_empty() {
            continue;
        }
        let mut values: Vec<f64> = pts.iter().map(|p| p.value).collect();
        values.sort_by(f64::total_cmp);
        values.dedup();
        let _ = write!(s, "\n## {}\n\n| row |", axis.label());
        for v in &values {
            let _ = write!(s, " {} |", format_sig(*v, 3));
        }
        s.push_str("\n|---|");
        s.push_str(&"---|".repeat(values.len()));
        s.push('\n');
        let mut rows: Vec<&str> = Vec::new();
        for p in &pts {
            if !rows.contains(&p.row) {
                rows.push(p.row);
            }
        }
        for row in rows {
            let _ = write!(s, "| {row} |");
            for v in &values {
                let cell = pts
                    .iter()
                    .find(|p| p.row == row && p.value == *v)
                    .map_or(String::new(), |p| cell(p));
                let _ = write!(s, " {cell} |");
            }
            s.push('\n');
        }
    }
    s.push_str("\n## Where each row's stable range begins\n\n| axis | row | stable from | runs from | last failure |\n|---|---|---|---|---|\n");
    for l in &map.limits {
        let v = |x: Option<f64>| x.map_or("—".to_string(), |v| format_sig(v, 3));
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            l.axis.label(),
            l.row,
            v(l.stable_from),
            v(l.runs_from),
            l.last_failure
                .as_ref()
                .map_or("—".to_string(), |(v, o)| format!(
                    "{} at {}",
                    o,
                    format_sig(*v, 3)
                ))
        );
    }
    s
}

/// One table cell: the outcome, with the step of a divergence, the bonds broken of a run with
/// bonds, and the largest Mach number of a stable run.
fn cell(p: &PointResult) -> String {
    match p.verdict {
        Verdict::Diverged => format!("**{}** @{}", outcome(p), p.steps),
        Verdict::Refused => "refused".into(),
        _ if p.bonds > 0 => format!(
            "{} ({}/{}; Ma {})",
            outcome(p),
            p.broken_bonds,
            p.bonds,
            format_sig(p.max_mach, 2)
        ),
        _ => format!("{} (Ma {})", outcome(p), format_sig(p.max_mach, 2)),
    }
}

/// Writes `stability.csv`, `stability.md`, `stability.json` and `stability.png` into `dir`,
/// each atomically.
pub fn write_all(dir: &Path, map: &StabilityMap) -> Result<(), String> {
    let write = |name: &str, bytes: &[u8]| {
        ebullition_io::output::write_atomically(&dir.join(name), bytes)
            .map_err(|e| format!("cannot write {}: {e}", dir.join(name).display()))
    };
    write("stability.csv", csv(map).as_bytes())?;
    write("stability.md", markdown(map).as_bytes())?;
    let json = serde_json::to_string_pretty(map).expect("a stability map serialises");
    write("stability.json", json.as_bytes())?;
    super::map_plot(map)
        .write_png(&dir.join("stability.png"))
        .map_err(|e| format!("cannot write {}: {e}", dir.join("stability.png").display()))
}
