//! Hostile scenes: the fast presets with one value replaced by a hostile one (zero, negative,
//! NaN, ±inf, tiny, huge, a wrong type), as a new user editing `scenes show` output would.
//! For each, parsing, `check` and building and stepping a `Simulation` never panic, never
//! allocate beyond the memory bound that `check` reports, and end in one of: a scene error
//! that names its key or line, a refusal for memory, a build error, a divergence that names
//! its step, or a scene that steps.
//!
//! The suite runs [`SUITE_CASES`] seeded cases; `EBULLITION_HOSTILE_CASES=2000 cargo test
//! --release -p ebullition --test hostile -- --nocapture` runs a longer form (about a second a
//! case on one core).

mod common;

use common::counting::{self, Counting};
use ebullition_coupling::derived::derived;
use ebullition_coupling::{Simulation, SimulationError};
use ebullition_io::scene::check::resources::{MemoryLimit, memory_finding};
use ebullition_io::scene::check::{self, BUILT_IN_THROUGHPUT};
use ebullition_io::scene::{self, presets};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::panic::{AssertUnwindSafe, catch_unwind};

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Cases in the suite.
const SUITE_CASES: u32 = 48;

/// Steps of each scene that builds.
const STEPS: usize = 5;

/// The memory a hostile scene may use in the test: scenes above it are refused, as `run`
/// refuses above the machine's limits.
const TEST_MEMORY_LIMIT: u64 = 2 << 30;

/// The presets the cases start from.
const PRESETS: [&str; 4] = ["tube-fast", "sand-fast", "silt-fast", "sand-psm"];

/// Hostile values, as TOML text.
const HOSTILE: &[&str] = &[
    "0",
    "-1",
    "nan",
    "inf",
    "-inf",
    "1e-300",
    "1e300",
    "1e-9",
    "1e9",
    "4294967296",
    "18446744073709551615",
    "\"x\"",
    "true",
    "[1, 2]",
    "{ a = 1 }",
];

/// The (line index, key) of every `key = value` line of a preset.
fn value_lines(text: &str) -> Vec<(usize, String)> {
    text.lines()
        .enumerate()
        .filter_map(|(i, l)| {
            let (key, _) = l.split_once('=')?;
            let key = key.trim();
            let plain = !key.is_empty()
                && key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                && !l.trim_start().starts_with('#');
            (plain && key != "name" && key != "description").then(|| (i, key.to_string()))
        })
        .collect()
}

/// How a case ended, for the tally.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum End {
    SceneError,
    MemoryRefused,
    BuildError,
    Diverged,
    Stepped,
}

/// One case: `preset` with line `line` set to `value`.
fn one_case(preset: &str, line: usize, value: &str) -> Result<End, String> {
    let text = presets::find(preset).expect("a preset").toml;
    let key = text
        .lines()
        .nth(line)
        .and_then(|l| l.split_once('='))
        .map(|(k, _)| k.trim());
    let mutated: String = text
        .lines()
        .enumerate()
        .map(|(i, l)| match (i == line, key) {
            (true, Some(k)) => format!("{k} = {value}\n"),
            _ => format!("{l}\n"),
        })
        .collect();
    let parsed = catch_unwind(|| scene::parse(&mutated, "hostile.toml"))
        .map_err(|_| "parsing panicked".to_string())?;
    let scene = match parsed {
        Err(e) if e.key.is_empty() && e.line.is_none() => {
            return Err(format!("an error that names neither key nor line: {e}"));
        }
        Err(_) => return Ok(End::SceneError),
        Ok(s) => s,
    };
    let report = catch_unwind(|| check::check(&scene, BUILT_IN_THROUGHPUT, "test"))
        .map_err(|_| "check panicked".to_string())?;
    let d = derived(&scene);
    let limit = MemoryLimit {
        bytes: TEST_MEMORY_LIMIT,
        source: "the test's limit".into(),
    };
    if memory_finding(&d, 0, Some(&limit)).is_some() {
        return Ok(End::MemoryRefused);
    }
    drop(report);
    let base = counting::reset_peak();
    let outcome = catch_unwind(AssertUnwindSafe(|| -> Result<End, String> {
        let mut sim = match Simulation::from_scene(&scene) {
            Ok(sim) => sim,
            Err(SimulationError::Scene { key, .. }) if key.is_empty() => {
                return Err("a scene error without its key".into());
            }
            Err(_) => return Ok(End::BuildError),
        };
        for _ in 0..STEPS {
            match sim.step() {
                Ok(()) => {}
                Err(SimulationError::Diverged { .. }) => return Ok(End::Diverged),
                Err(e) => return Err(format!("a step failed without diverging: {e}")),
            }
        }
        Ok(End::Stepped)
    }))
    .map_err(|_| "building or stepping panicked".to_string())??;
    let peak = counting::peak() - base;
    if peak > d.memory_bytes {
        return Err(format!(
            "allocated {peak} bytes, above the bound of {} bytes",
            d.memory_bytes
        ));
    }
    Ok(outcome)
}

#[test]
fn hostile_scenes_end_in_an_error_or_a_run() {
    let cases = std::env::var("EBULLITION_HOSTILE_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(SUITE_CASES);
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner =
        TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha));
    let value = prop_oneof![
        3 => proptest::sample::select(HOSTILE).prop_map(str::to_string),
        1 => any::<f64>().prop_map(|v| format!("{v:e}")),
    ];
    let case = (0..PRESETS.len(), any::<proptest::sample::Index>(), value);
    let tally = std::cell::RefCell::new(std::collections::BTreeMap::<End, u32>::new());
    let result = runner.run(&case, |(p, line, value)| {
        let preset = PRESETS[p];
        let lines = value_lines(presets::find(preset).expect("a preset").toml);
        let (line, key) = &lines[line.index(lines.len())];
        match one_case(preset, *line, &value) {
            Ok(end) => {
                *tally.borrow_mut().entry(end).or_default() += 1;
                Ok(())
            }
            Err(e) => Err(TestCaseError::fail(format!(
                "{preset}, {key} = {value}: {e}"
            ))),
        }
    });
    eprintln!("{cases} cases: {:?}", tally.borrow());
    result.unwrap();
}
