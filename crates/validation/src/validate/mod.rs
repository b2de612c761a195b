//! The validation suite behind `ebullition validate`.
//!
//! A [`Case`] has an id (`crate/name`, an interface that scripts read) and a function that runs
//! it at a [`Mode`] and returns one [`Check`] per quantity, ratio or resolution. A case passes
//! only if all of its checks do. The runner catches errors and panics, so one broken case
//! never hides the others.
//!
//! The JSON form of one check (`validate --json` prints an array of them):
//! `{"case", "quantity", "value", "reference", "error", "error_kind", "tolerance", "pass", "params"}`.

mod bubble;
mod dem;
mod ibm;
mod lbm;
mod psm;

pub use crate::Mode;
use serde::Serialize;
use serde_json::{Map, Value};
use std::io::Write;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::Instant;

/// How a check's error is measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ErrorKind {
    /// |value − reference| / |reference| (or the value itself when it already is a relative error).
    Relative,
    /// |value − reference| in the quantity's own unit (or the value itself, for a bound).
    Absolute,
}

/// One measured quantity of a case, with its reference and tolerance.
#[derive(Clone, Debug, Serialize)]
pub struct Check {
    /// What was measured, e.g. `"drag_coefficient"` or `"max_velocity_error"`.
    pub quantity: String,
    /// The measured value; `None` (JSON `null`) when it is not finite.
    pub value: Option<f64>,
    /// The value it is compared with, if any.
    pub reference: Option<f64>,
    /// The error that is compared with the tolerance.
    pub error: Option<f64>,
    /// How `error` is measured.
    pub error_kind: ErrorKind,
    /// The largest acceptable error; `None` for a report-only figure.
    pub tolerance: Option<f64>,
    /// Whether the check passed.
    pub pass: bool,
    /// The settings the check ran with (resolution, τ, operator, …).
    pub params: Map<String, Value>,
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

impl Check {
    /// `value` against `reference`, relative error at most `tolerance`.
    pub fn relative(quantity: &str, value: f64, reference: f64, tolerance: f64) -> Self {
        let error = (value - reference).abs() / reference.abs();
        Self::compared(
            quantity,
            value,
            Some(reference),
            error,
            ErrorKind::Relative,
            Some(tolerance),
        )
    }

    /// `value` against `reference`, absolute error at most `tolerance`.
    pub fn absolute(quantity: &str, value: f64, reference: f64, tolerance: f64) -> Self {
        let error = (value - reference).abs();
        Self::compared(
            quantity,
            value,
            Some(reference),
            error,
            ErrorKind::Absolute,
            Some(tolerance),
        )
    }

    /// A value that is itself an error (or any non-negative figure) and must not exceed `tolerance`.
    pub fn at_most(quantity: &str, value: f64, tolerance: f64, kind: ErrorKind) -> Self {
        Self::compared(quantity, value, None, value, kind, Some(tolerance))
    }

    /// A value that must lie in `[lo, hi]`; the error is the distance outside the interval.
    pub fn within(quantity: &str, value: f64, lo: f64, hi: f64) -> Self {
        let error = if value < lo {
            lo - value
        } else if value > hi {
            value - hi
        } else {
            0.0
        };
        let mut c = Self::compared(quantity, value, None, error, ErrorKind::Absolute, Some(0.0));
        c.params.insert("lower".into(), Value::from(lo));
        c.params.insert("upper".into(), Value::from(hi));
        c
    }

    /// A yes/no condition (value 1 or 0).
    pub fn holds(quantity: &str, ok: bool) -> Self {
        let v = if ok { 1.0 } else { 0.0 };
        let mut c = Self::compared(
            quantity,
            v,
            Some(1.0),
            1.0 - v,
            ErrorKind::Absolute,
            Some(0.0),
        );
        c.pass = ok;
        c
    }

    /// A report-only figure: no tolerance; passes when finite, or always if `always` is set.
    pub fn report(quantity: &str, value: f64, reference: Option<f64>) -> Self {
        let error = reference.map(|r| (value - r).abs() / r.abs());
        Check {
            quantity: quantity.into(),
            value: finite(value),
            reference,
            error: error.and_then(finite),
            error_kind: ErrorKind::Relative,
            tolerance: None,
            pass: value.is_finite(),
            params: Map::new(),
        }
    }

    fn compared(
        quantity: &str,
        value: f64,
        reference: Option<f64>,
        error: f64,
        error_kind: ErrorKind,
        tolerance: Option<f64>,
    ) -> Self {
        let pass = value.is_finite() && error.is_finite() && tolerance.is_none_or(|t| error <= t);
        Check {
            quantity: quantity.into(),
            value: finite(value),
            reference,
            error: finite(error),
            error_kind,
            tolerance,
            pass,
            params: Map::new(),
        }
    }

    /// Adds a setting to `params`.
    pub fn param(mut self, key: &str, value: impl Into<Value>) -> Self {
        self.params.insert(key.into(), value.into());
        self
    }

    /// Forces the pass flag (for report-only checks whose verdict is a condition, not a bound).
    pub fn with_pass(mut self, pass: bool) -> Self {
        self.pass = pass;
        self
    }
}

/// One validation case: an id and the function that runs it.
#[derive(Clone, Copy)]
pub struct Case {
    /// The case id, `crate/name`: an interface that scripts read.
    pub id: &'static str,
    /// One line on what the case shows.
    pub summary: &'static str,
    /// Runs the case and returns its checks.
    pub run: fn(Mode) -> anyhow::Result<Vec<Check>>,
}

/// One element of `validate --json`: a check with its case id.
#[derive(Clone, Debug, Serialize)]
pub struct Record {
    /// The case id.
    pub case: String,
    /// The check.
    #[serde(flatten)]
    pub check: Check,
}

/// All validation cases, in the order they run.
pub fn registry() -> Vec<Case> {
    [
        lbm::cases(),
        ibm::cases(),
        psm::cases(),
        dem::cases(),
        bubble::cases(),
    ]
    .concat()
}

/// Runs one case, catching errors and panics, and returns its records (at least one).
pub fn run_case(case: &Case, mode: Mode) -> Vec<Record> {
    let outcome = catch_unwind(AssertUnwindSafe(|| (case.run)(mode)));
    let checks = match outcome {
        Ok(Ok(checks)) if !checks.is_empty() => checks,
        Ok(Ok(_)) => vec![Check::holds("produced_checks", false)],
        Ok(Err(e)) => vec![Check::holds("error", false).param("message", format!("{e:#}"))],
        Err(panic) => {
            let msg = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "panic".into());
            vec![Check::holds("panic", false).param("message", msg)]
        }
    };
    checks
        .into_iter()
        .map(|check| Record {
            case: case.id.into(),
            check,
        })
        .collect()
}

/// Finds a case by its exact id.
pub fn find(id: &str) -> Option<Case> {
    registry().into_iter().find(|c| c.id == id)
}

/// Runs the case with this id at `mode` and panics with its records if any check fails: the
/// form the test suite uses, so that tests and `validate` share one code path.
pub fn assert_passes(id: &str, mode: Mode) {
    let case = find(id).unwrap_or_else(|| panic!("no validation case {id}"));
    let records = run_case(&case, mode);
    let failed: Vec<&Record> = records.iter().filter(|r| !r.check.pass).collect();
    assert!(
        failed.is_empty(),
        "{id} failed:\n{}",
        serde_json::to_string_pretty(&records).unwrap()
    );
}

/// The `validate` command: runs the selected cases, prints a table (or JSON), returns the exit code.
///
/// A `--case` prefix that matches no case id is refused with exit code 2, listing the known
/// prefixes (each case group, `lbm/`, …, and each case id), so that a mistyped id fails CI.
pub fn command(json: bool, mode: Mode, prefixes: &[String]) -> i32 {
    let all_cases = registry();
    let unmatched: Vec<&String> = prefixes
        .iter()
        .filter(|p| !all_cases.iter().any(|c| c.id.starts_with(p.as_str())))
        .collect();
    if !unmatched.is_empty() {
        let mut known: Vec<String> = all_cases
            .iter()
            .filter_map(|c| c.id.split_once('/').map(|(group, _)| format!("{group}/")))
            .collect();
        known.dedup();
        known.extend(all_cases.iter().map(|c| c.id.to_string()));
        eprintln!(
            "error: --case {}: matches no validation case; known prefixes: {}",
            unmatched
                .iter()
                .map(|p| p.as_str())
                .collect::<Vec<_>>()
                .join(", --case "),
            known.join(", ")
        );
        return 2;
    }
    let cases: Vec<Case> = all_cases
        .into_iter()
        .filter(|c| crate::selected(c.id, prefixes))
        .collect();
    let mut all = Vec::new();
    let mut failed_cases = 0;
    let stderr = &mut std::io::stderr();
    for (n, case) in cases.iter().enumerate() {
        let _ = write!(stderr, "[{}/{}] {} ... ", n + 1, cases.len(), case.id);
        let _ = stderr.flush();
        let start = Instant::now();
        let records = run_case(case, mode);
        let ok = records.iter().all(|r| r.check.pass);
        failed_cases += usize::from(!ok);
        let _ = writeln!(
            stderr,
            "{} ({:.1} s)",
            if ok { "pass" } else { "FAIL" },
            start.elapsed().as_secs_f64()
        );
        if !json {
            for r in &records {
                println!("{}", format_record(r));
            }
        }
        all.extend(records);
    }
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&all).expect("records serialise")
        );
    } else {
        println!(
            "{} of {} cases passed",
            cases.len() - failed_cases,
            cases.len()
        );
    }
    i32::from(failed_cases > 0)
}

fn format_record(r: &Record) -> String {
    let num = |x: Option<f64>| x.map_or_else(|| "-".to_string(), |v| format!("{v:.6e}"));
    let c = &r.check;
    format!(
        "{:4} {:32} {:28} value {:>13} ref {:>13} err {:>13} tol {:>10}",
        if c.pass { "ok" } else { "FAIL" },
        r.case,
        c.quantity,
        num(c.value),
        num(c.reference),
        num(c.error),
        num(c.tolerance),
    )
}
