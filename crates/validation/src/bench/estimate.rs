//! `estimate/<scene>`: `check`'s time estimate against the time a run takes. For each preset and
//! each benchmark scene of the guide, the trial that `check` runs (on one thread: its time per
//! step after the warm-up, [`ebullition_io::scene::check::trial`]) is compared with the thread
//! CPU time of the scene's first steps (1 000, or 200 with `--quick`) on one thread, from a
//! fresh build. Nothing is written; the trial's steps are not the measured ones.

use super::{Bench, Mode, with_threads};
use ebullition_coupling::Simulation;
use ebullition_coupling::scene::Scene;
use ebullition_io::scene::check::trial::{TRIAL_BUDGET, TRIAL_STEPS, trial};
use serde_json::{Value, json};

/// The `estimate/*` benchmarks.
pub(crate) fn benches() -> Vec<Bench> {
    vec![Bench {
        id: "estimate/",
        run: estimates,
    }]
}

/// The benchmark scenes of the guide (docs/scenes.md), embedded.
const BENCHMARK_SCENES: &[(&str, &str)] = &[
    (
        "cylinder-channel",
        include_str!("../../../../docs/scenes/benchmarks/cylinder-channel.toml"),
    ),
    (
        "settling-disk",
        include_str!("../../../../docs/scenes/benchmarks/settling-disk.toml"),
    ),
];

fn estimates(mode: Mode) -> anyhow::Result<Vec<Value>> {
    let steps = mode.pick(200u64, 1000);
    let mut scenes: Vec<(String, Scene)> = Vec::new();
    for p in ebullition_io::scene::presets::PRESETS {
        scenes.push((p.name.into(), ebullition_io::scene::parse(p.toml, p.name)?));
    }
    for (name, toml) in BENCHMARK_SCENES {
        scenes.push(((*name).into(), ebullition_io::scene::parse(toml, name)?));
    }
    let mut out = Vec::new();
    for (name, scene) in scenes {
        let (estimate, measured) = with_threads(1, || -> anyhow::Result<(Option<f64>, f64)> {
            let t = trial(&scene, TRIAL_STEPS, TRIAL_BUDGET);
            let mut sim = Simulation::from_scene(&scene)?;
            let cpu = super::ibm::thread_cpu_seconds;
            let t0 = cpu().unwrap_or(f64::NAN);
            for _ in 0..steps {
                sim.step()?;
            }
            let measured = cpu().unwrap_or(f64::NAN) - t0;
            Ok((t.step_s, measured / steps as f64))
        })??;
        let ratio = estimate.map(|e| e / measured);
        out.push(json!({
            "name": format!("estimate/{name}"),
            "threads": 1,
            "steps": steps,
            "estimated_ms_per_step": estimate.map(|e| e * 1e3),
            "measured_ms_per_step_cpu_1thread": measured * 1e3,
            "estimate_over_measured": ratio,
            "note": "check's trial (one thread, after its warm-up) against the thread CPU time of the scene's first steps from a fresh build",
        }));
    }
    Ok(out)
}
