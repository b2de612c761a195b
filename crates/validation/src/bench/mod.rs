//! The benchmarks behind `ebullition bench`.
//!
//! A [`Bench`] has a name prefix and a function that measures at a [`Mode`] and returns one JSON
//! object per result. Each result's `name` is an exact id (`lbm/trt-f64`, `dem/step`, …); sizes,
//! threads and counts are integer fields beside it, never part of the name. Figures are medians
//! of repeated timings, so one slow repetition does not move them.

mod coupled;
mod dem;
mod estimate;
mod ibm;
mod lbm;

pub use crate::Mode;
use serde_json::{Value, json};
use std::time::Instant;

/// One benchmark: its name prefix and the function that runs it.
#[derive(Clone, Copy)]
pub struct Bench {
    /// The prefix of the result names it produces, e.g. `lbm/`.
    pub id: &'static str,
    /// Runs the benchmark and returns its results (JSON objects with a `name`).
    pub run: fn(Mode) -> anyhow::Result<Vec<Value>>,
}

/// All benchmarks, in the order they run.
pub fn registry() -> Vec<Bench> {
    [
        lbm::benches(),
        ibm::benches(),
        dem::benches(),
        coupled::benches(),
        estimate::benches(),
    ]
    .concat()
}

/// What the figures were measured on: CPU model, logical cores, OS.
pub fn machine() -> Value {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into());
    json!({
        "cpu": cpu,
        "logical_cores": std::thread::available_parallelism().map_or(1, |n| n.get()),
        "os": std::env::consts::OS,
        "arch": std::env::consts::ARCH,
    })
}

/// Times `f` `reps` times (after one warm-up call) and returns the median in seconds.
pub fn median_seconds(reps: usize, mut f: impl FnMut()) -> f64 {
    f();
    let mut times: Vec<f64> = (0..reps.max(1))
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

/// Runs `f` inside a rayon pool of `threads` threads.
pub fn with_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> anyhow::Result<T> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    Ok(pool.install(f))
}

/// The `bench` command: runs the selected benchmarks, prints a table (or JSON), returns the exit code.
///
/// A `--case` prefix that matches no benchmark (neither a prefix of a benchmark's id nor one
/// that starts with it) is refused with exit code 2, listing the known prefixes; one that
/// selects a benchmark whose results it then matches none of exits 2 as well.
pub fn command(json_out: bool, mode: Mode, prefixes: &[String]) -> i32 {
    let matches = |b: &Bench, p: &str| b.id.starts_with(p) || p.starts_with(b.id);
    let benches = registry();
    let known = || benches.iter().map(|b| b.id).collect::<Vec<_>>().join(", ");
    let unmatched: Vec<&str> = prefixes
        .iter()
        .map(String::as_str)
        .filter(|p| !benches.iter().any(|b| matches(b, p)))
        .collect();
    if !unmatched.is_empty() {
        eprintln!(
            "error: --case {}: matches no benchmark; known prefixes: {}",
            unmatched.join(", --case "),
            known()
        );
        return 2;
    }
    let mut results = Vec::new();
    let mut code = 0;
    for b in benches
        .iter()
        .filter(|b| prefixes.is_empty() || prefixes.iter().any(|p| matches(b, p)))
    {
        eprintln!("bench {} ...", b.id);
        match (b.run)(mode) {
            Ok(rs) => {
                for r in rs {
                    let keep = r["name"]
                        .as_str()
                        .is_some_and(|n| crate::selected(n, prefixes));
                    if keep {
                        if !json_out {
                            println!("{r}");
                        }
                        results.push(r);
                    }
                }
            }
            Err(e) => {
                eprintln!("bench {} failed: {e:#}", b.id);
                code = 1;
            }
        }
    }
    if code == 0 && !prefixes.is_empty() && results.is_empty() {
        eprintln!(
            "error: --case {}: matches no benchmark result; known prefixes: {}",
            prefixes.join(", --case "),
            known()
        );
        return 2;
    }
    let out = json!({ "machine": machine(), "results": results });
    let text = serde_json::to_string_pretty(&out).expect("bench results serialise");
    if json_out {
        println!("{text}");
    }
    if prefixes.is_empty() && mode == Mode::Full {
        // The whole bench: keep it for `check`'s wall-time estimate.
        if let Some(path) = cache_path() {
            match ebullition_io::output::write_atomically(&path, text.as_bytes()) {
                Ok(()) => eprintln!("bench results saved to {}", path.display()),
                Err(e) => eprintln!("could not save bench results to {}: {e}", path.display()),
            }
        }
    }
    code
}

/// Where `bench` keeps its last full results: `$XDG_CACHE_HOME/ebullition/bench.json`, else
/// `$HOME/.cache/ebullition/bench.json`.
pub fn cache_path() -> Option<std::path::PathBuf> {
    let base = std::env::var_os("XDG_CACHE_HOME")
        .filter(|v| !v.is_empty())
        .map(std::path::PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| std::path::Path::new(&h).join(".cache")))?;
    Some(base.join("ebullition").join("bench.json"))
}
