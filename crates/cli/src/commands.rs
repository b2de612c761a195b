//! The scene commands: `scenes`, `scenes show NAME`, `check SCENE`.
//!
//! Exit codes: 0 success; 1 a scene with error findings; 2 a scene that cannot be read (missing
//! file, bad TOML, unknown or missing key, a value outside its domain).

use ebullition_io::scene::check::{self, BUILT_IN_THROUGHPUT, Severity, Throughput};
use ebullition_io::scene::{self, presets};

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

/// `ebullition check SCENE [--json]`.
pub fn check(scene: &str, json: bool) -> i32 {
    let scene = match scene::load(scene) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    let (throughput, source) = throughput();
    let report = check::check(&scene, throughput, &source);
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).expect("a report serialises")
        );
    } else {
        println!("scene {}", report.scene);
        for (k, v) in &report.derived {
            println!("  {k:<28} {v}");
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
