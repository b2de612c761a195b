//! The scene commands: `scenes`, `scenes show NAME`, `check SCENE`.
//!
//! Exit codes: 0 success; 1 a scene with error findings; 2 a scene that cannot be read (missing
//! file, bad TOML, unknown or missing key, a value outside its domain).

use ebullition_coupling::derived::derived;
use ebullition_io::scene::check::{self, BUILT_IN_THROUGHPUT, Severity, Throughput};
use ebullition_io::scene::{self, Scene, presets};

/// `ebullition scenes`: one line per preset.
pub fn scenes_list() -> i32 {
    for p in presets::PRESETS {
        let description = scene::parse(p.toml, p.name)
            .map(|s| s.description)
            .unwrap_or_default();
        println!("{:<10} {description}", p.name);
    }
    0
}

/// `ebullition scenes show NAME`: the preset as commented TOML.
pub fn scenes_show(name: &str) -> i32 {
    match presets::find(name) {
        Some(p) => {
            print!("{}", p.toml);
            0
        }
        None => {
            let names: Vec<&str> = presets::PRESETS.iter().map(|p| p.name).collect();
            eprintln!("error: no preset `{name}`; presets: {}", names.join(", "));
            2
        }
    }
}

/// What `check` was asked to do.
#[derive(Clone, Debug)]
pub struct CheckOptions {
    /// A preset name or a scene file.
    pub scene: String,
    /// Print JSON only.
    pub json: bool,
    /// Steps of the trial (0: no trial).
    pub trial_steps: u64,
    /// The user's cap on the memory a run may use (bytes).
    pub max_memory: Option<u64>,
}

/// The report of `scene` on this machine: [`check::check`], the memory bound against this
/// machine's limits ([`check::resources::memory_limit`]), and, unless that memory does not
/// fit (`memory-exceeds`), the trial of `trial_steps` steps on one thread ([`check::trial`]),
/// whose figures go into the
/// derived quantities as `trial_steps`, `trial_wall_s` and `trial_step_s`. Where the trial
/// timed enough steps, its time per step sets `estimated_step_s` and `estimated_wall_s` (the
/// figure from the benchmark throughput stays as `estimated_wall_throughput_s`), and
/// `step-slow` follows it.
pub fn machine_report(scene: &Scene, max_memory: Option<u64>, trial_steps: u64) -> check::Report {
    let (throughput, source) = throughput();
    let mut report = check::check(scene, throughput, &source);
    let limit = check::resources::memory_limit(max_memory);
    if let Some(l) = &limit {
        report
            .derived
            .insert("memory_limit_bytes".into(), l.bytes.into());
    }
    let outputs = check::resources::output_bytes(scene);
    report
        .derived
        .insert("output_memory_bytes".into(), outputs.into());
    let derived = derived(scene);
    if let Some(f) = check::resources::memory_finding(&derived, outputs, limit.as_ref()) {
        report.add(f);
    }
    // The trial runs whatever the findings, but not on a scene whose memory would not fit.
    if trial_steps > 0 && !report.has("memory-exceeds") {
        // On one thread, so that its time per step is one thread's (the CPU time a run takes,
        // and its wall time at --threads 1); the results do not depend on the threads.
        let t = match rayon::ThreadPoolBuilder::new().num_threads(1).build() {
            Ok(pool) => {
                pool.install(|| check::trial::trial(scene, trial_steps, check::trial::TRIAL_BUDGET))
            }
            Err(_) => check::trial::trial(scene, trial_steps, check::trial::TRIAL_BUDGET),
        };
        report.derived.insert("trial_steps".into(), t.steps.into());
        report
            .derived
            .insert("trial_wall_s".into(), t.wall_s.into());
        if let Some(f) = t.finding {
            report.add(f);
        }
        if let Some(step_s) = t.step_s {
            let steps = derived.steps;
            let d = &mut report.derived;
            d.insert("trial_step_s".into(), step_s.into());
            if let Some(previous) = d.get("estimated_wall_s").cloned() {
                d.insert("estimated_wall_throughput_s".into(), previous);
            }
            d.insert("estimated_step_s".into(), step_s.into());
            d.insert("estimated_wall_s".into(), (step_s * steps as f64).into());
            report.estimate_source = format!(
                "this scene's trial: {} steps timed on one thread of this machine; more \
                 threads change a run's time by their speed-up",
                t.steps.saturating_sub(check::trial::WARM_UP_STEPS)
            );
            report.findings.retain(|f| f.code != "step-slow");
            if let Some(f) = check::resources::step_time_finding(step_s) {
                report.add(f);
            }
        }
    }
    report
}

/// `ebullition check SCENE [--json] [--trial-steps N] [--max-memory BYTES]`.
pub fn check(opts: &CheckOptions) -> i32 {
    let scene = match scene::load(&opts.scene) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    let json = opts.json;
    let report = machine_report(&scene, opts.max_memory, opts.trial_steps);
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).expect("a report serialises")
        );
    } else {
        println!("scene {}", report.scene);
        let width = report.derived.keys().map(String::len).max().unwrap_or(0);
        for (k, v) in &report.derived {
            println!("  {k:<width$}  {}", human(k, v));
        }
        println!("  (estimated_wall_s from {})", report.estimate_source);
        if report.findings.is_empty() {
            println!("no findings");
        }
        for f in &report.findings {
            let tag = match f.severity {
                Severity::Error => "error",
                Severity::Warning => "warning",
                Severity::Info => "info",
            };
            println!("{tag:>7} [{}] {}", f.code, f.message);
        }
    }
    i32::from(report.has_errors())
}

/// This machine's throughput from the last `bench` run (cached under the user's cache
/// directory), or the built-in figure; with a description of which.
pub fn throughput() -> (Throughput, String) {
    let Some(path) = ebullition_validation::bench::cache_path() else {
        return (
            BUILT_IN_THROUGHPUT,
            "the built-in figure (no cache directory)".into(),
        );
    };
    let cached = std::fs::read_to_string(&path)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok());
    let Some(results) = cached.as_ref().and_then(|v| v["results"].as_array()) else {
        return (
            BUILT_IN_THROUGHPUT,
            format!(
                "the built-in figure (no bench results at {})",
                path.display()
            ),
        );
    };
    let best = |name: &str, field: &str| {
        results
            .iter()
            .filter(|r| r["name"] == name)
            .filter_map(|r| r[field].as_f64())
            .fold(None, |a: Option<f64>, b| Some(a.map_or(b, |a| a.max(b))))
    };
    let mlups = best("coupled/sand", "mlups").or_else(|| best("lbm/trt-f64", "mlups"));
    let dem = best("dem/step", "particle_steps_per_s");
    let t = Throughput {
        mlups: mlups.unwrap_or(BUILT_IN_THROUGHPUT.mlups),
        particle_steps_per_s: dem.unwrap_or(BUILT_IN_THROUGHPUT.particle_steps_per_s),
    };
    (
        t,
        format!("this machine's bench results at {}", path.display()),
    )
}

/// A derived value for people: its unit from the key's suffix (`_m_s` m/s, `_m2_s` m²/s, `_s`
/// s, `_pa` Pa, `_n` N, `_m` m, `_h` h, `_bytes` in kB/MB/GB), four significant digits,
/// integers whole, `—` for a phase the scene does not have; τ to nine digits.
///
/// ```
/// use ebullition::commands::human;
/// use serde_json::json;
/// assert_eq!(human("grid_reynolds", &json!(26.577013716938954)), "26.58");
/// assert_eq!(human("cell_updates", &json!(5349330000.0)), "5.349e9");
/// assert_eq!(human("dt_s", &json!(2.6667e-5)), "2.667e-5 s");
/// assert_eq!(human("memory_bytes", &json!(71446824)), "71.447 MB");
/// assert_eq!(human("dem_substeps", &json!(null)), "—");
/// assert_eq!(human("nx", &json!(500)), "500");
/// assert_eq!(human("tau_for_fluid", &json!(0.502000025)), "0.502000025");
/// ```
pub fn human(key: &str, v: &serde_json::Value) -> String {
    use serde_json::Value;
    const UNITS: [(&str, &str); 8] = [
        ("_m_s", " m/s"),
        ("_m2_s", " m²/s"),
        ("_pa", " Pa"),
        ("_n", " N"),
        ("_s", " s"),
        ("_m", " m"),
        ("_h", " h"),
        ("_bytes", ""),
    ];
    let unit = UNITS
        .iter()
        .find(|(suffix, _)| key.ends_with(suffix))
        .map_or("", |(_, unit)| unit);
    match v {
        Value::Null => "—".into(),
        Value::String(s) => s.clone(),
        Value::Number(n) if key.ends_with("_bytes") => n.as_u64().map_or_else(
            || n.to_string(),
            |b| check::resources::bytes_text(usize::try_from(b).unwrap_or(usize::MAX)),
        ),
        Value::Number(n) if n.is_u64() || n.is_i64() => format!("{n}{unit}"),
        Value::Number(n) => {
            let x = n.as_f64().unwrap_or(f64::NAN);
            // τ is set to many digits (0.502000025): show them.
            let digits = if key.starts_with("tau") { 9 } else { 4 };
            format!("{}{unit}", significant(x, digits))
        }
        other => other.to_string(),
    }
}

/// `digits` significant digits: plain between 10⁻³ and 10⁵, else in exponent form.
fn significant(x: f64, digits: i32) -> String {
    let a = x.abs();
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    if (1e-3..1e5).contains(&a) {
        let decimals = (digits - 1 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{x:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        let s = format!("{x:.*e}", (digits - 1) as usize);
        // 5.349e9, not 5.349e9 with trailing zeros in the mantissa (1.000e-5 → 1e-5).
        match s.split_once('e') {
            Some((m, e)) if m.contains('.') => {
                format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
            }
            _ => s,
        }
    }
}
