//! Benchmarks of the whole coupled step (`ebullition-coupling`), all on the `sand-fast` preset
//! (500 × 500 cells, 527 grains at κR = 0.65 R and the bubble, MRT, Roma 3, 3 passes, the DEM
//! sub-cycled) on 2 threads. Building the scene (packing, bonds, lattice) and the warm-up steps
//! are not timed; figures are medians of `reps` timings of a few steps each.
//!
//! - `coupled/sand`: the full three-phase step; `mlups` counts lattice cells updated per second
//!   of the whole coupled step (IBM, internal-fluid term, DEM and bubble included).
//! - `coupled/sand-fluid`: the same scene's lattice without any body (same size, operator and
//!   walls): the fluid-only step the coupled one is compared with (target: at most 2× it).
//! - `coupled/sand-split`: where the coupled step's time goes, in ms per fluid step, from the
//!   simulation's own step profile (`Simulation::set_profiling`) over real steps of a clone
//!   of the warmed-up simulation (at least two divergence-check intervals):
//!   `moments_ms` (the separate moments pass on the rows near the bodies, per step that runs
//!   it: the first and the one after each full divergence check), `ibm_ms` (clearing and
//!   spreading the force, the forcing passes, the internal-fluid term), `collide_stream_ms`
//!   (plain collide-and-stream, per step that runs it: the full-check steps),
//!   `collide_stream_moments_ms` (collide-and-stream with the next moments read inside it, the
//!   other steps; `moments_in_step_ms` the difference), `response_ms` and `correction_ms` (the
//!   implicit added mass: each implicit body's response, and the correction of the fluid),
//!   `dem_ms` (the grains' `dem_substeps` sub-steps), `checks_ms` (the divergence checks),
//!   `rest_ms` (the coupled step less those: the bubble sub-cycle and its contact with the
//!   grains, held loads, virtual mass, growth), and `outputs_ms` (what
//!   `run` adds per step at the preset's output interval and snapshot count: the CSV read-outs
//!   every `output_interval` steps, and per snapshot the PNG, the VTK frames written to a
//!   temporary folder, amortised over the run's steps).
//! - `coupled/sand-bubble`: the bubble alone (no grains) on the immersed boundary, and
//!   `coupled/sand-psm`: the grains on partially saturated cells (κ = 0.85, the throat rule)
//!   with the bubble as before. Each carries `coupled_over_fluid` (2-thread wall) and
//!   `coupled_over_fluid_cpu_1thread` against `coupled/sand-fluid`, and `split_ms` from the
//!   step profile (`cover` is the partially saturated cells' cover and sums outside the
//!   collision; their solid term runs inside `collide_stream`); `sand-psm` adds
//!   `grains_over_fluid(_cpu_1thread)`: what the grains add to the bubble-only step, over the
//!   fluid-only step.
//! - `*_cpu_1thread`: the coupled and the fluid-only step on one thread, as the mean thread CPU
//!   time of 40 steps (80 without `--quick`; four times as many for the fluid) after the
//!   warm-up, and their ratio
//!   (`coupled_over_fluid_cpu_1thread`): what the other tenants of a shared machine change
//!   least.

use super::{Bench, Mode, median_seconds, with_threads};
use ebullition_coupling::Simulation;
use ebullition_coupling::scene::Scene;
use ebullition_io::output::vtk::{self, FluidFrame};
use ebullition_io::output::{self, snapshot};
use serde_json::{Value, json};
use std::time::Instant;

/// The `coupled/*` benchmarks.
pub(crate) fn benches() -> Vec<Bench> {
    vec![Bench {
        id: "coupled/",
        run: sand,
    }]
}

fn round2(v: f64) -> f64 {
    (v * 100.0).round() / 100.0
}

fn round3(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

/// Seconds per call of `f`, the median of `reps` timings of `calls` calls.
fn per_call(reps: usize, calls: usize, mut f: impl FnMut()) -> f64 {
    median_seconds(reps, || {
        for _ in 0..calls {
            f();
        }
    }) / calls as f64
}

/// The time one snapshot costs `run` (records, PNG, VTK frames), written under a temporary
/// folder that is removed afterwards.
fn snapshot_seconds(sim: &Simulation) -> anyhow::Result<f64> {
    let dir = std::env::temp_dir().join(format!("ebullition-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let t0 = Instant::now();
    let (grains, bonds, bubbles) = output::bodies_of(sim);
    let f = sim
        .fluid_fields()
        .ok_or_else(|| anyhow::anyhow!("sand-fast has a fluid"))?;
    let speed = f.speed();
    let snap = snapshot::Snapshot {
        nx: f.nx,
        ny: f.ny,
        h: f.spacing,
        speed: Some(&speed),
        grains: &grains,
        bonds: &bonds,
        bubbles: &bubbles,
        t: sim.time_s(),
    };
    let result = (|| -> anyhow::Result<()> {
        snapshot::write_snapshot(&dir.join("snapshot.png"), &snap)?;
        vtk::write_fluid_vti(&dir.join("fluid.vti"), &FluidFrame::of(&f))?;
        vtk::write_grains_vtp(&dir.join("grains.vtp"), &grains)?;
        vtk::write_bonds_vtp(&dir.join("bonds.vtp"), &bonds)?;
        vtk::write_bubbles_vtp(&dir.join("bubbles.vtp"), &bubbles)?;
        Ok(())
    })();
    let secs = t0.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&dir);
    result.map(|()| secs)
}

/// The stages of the coupled step, in seconds per fluid step (or per pass that ran them),
/// from [`Simulation::profile`] over real steps of a clone of `sim`.
struct Split {
    moments: f64,
    force: f64,
    stream: f64,
    stream_moments: f64,
    response: f64,
    correction: f64,
    dem: f64,
    checks: f64,
}

/// Profiles `steps` steps (at least two divergence-check intervals, so that the plain
/// collide-and-stream and the separate moments pass are seen) of a clone of `sim`.
fn split(sim: &Simulation, steps: usize) -> anyhow::Result<Split> {
    let mut scratch = sim.clone();
    scratch.set_profiling(true);
    for _ in 0..steps.max(2 * ebullition_coupling::divergence::FLUID_CHECK_INTERVAL as usize) {
        scratch.step()?;
    }
    let p = *scratch
        .profile()
        .ok_or_else(|| anyhow::anyhow!("profiling is on"))?;
    let per = |s: f64, n: u64| if n > 0 { s / n as f64 } else { f64::NAN };
    let n = p.steps;
    Ok(Split {
        moments: per(p.moments_s, p.moments_reads),
        force: per(p.forcing_s - p.moments_s, n),
        stream: per(p.stream_s, p.stream_steps),
        stream_moments: per(p.stream_moments_s, p.stream_moments_steps),
        response: per(p.response_s, n),
        correction: per(p.correction_s, n),
        dem: per(p.dem_s, n),
        checks: per(p.checks_s, n),
    })
}

/// The coupled step of `scene` and the fluid-only step of `fluid_scene` on one thread: the mean
/// thread CPU time per step (seconds) of `steps` and `4 steps` steps after `warm_up` steps
/// (the thread's CPU time moves at scheduler ticks: the totals are long enough for that).
fn one_thread_cpu(
    scene: &Scene,
    fluid_scene: &Scene,
    warm_up: usize,
    steps: usize,
) -> anyhow::Result<(f64, f64)> {
    with_threads(1, || -> anyhow::Result<(f64, f64)> {
        let mut sim = Simulation::from_scene(scene)?;
        for _ in 0..warm_up {
            sim.step()?;
        }
        let mut failure = None;
        let coupled = super::ibm::mean_cpu_seconds(steps, || {
            if let Err(e) = sim.step() {
                failure.get_or_insert(e);
            }
        });
        let mut fluid = Simulation::from_scene(fluid_scene)?;
        let fluid_secs = super::ibm::mean_cpu_seconds(4 * steps, || {
            if let Err(e) = fluid.step() {
                failure.get_or_insert(e);
            }
        });
        match failure {
            Some(e) => Err(e.into()),
            None => Ok((coupled, fluid_secs)),
        }
    })?
}

/// The sand-fast scene with the bubble alone (no grains, no bonds): the bubble on the immersed
/// boundary with its implicit added mass.
fn bubble_only(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    s.grain.clear();
    s.packing = None;
    s.bonds = None;
    s
}

/// The hydraulic radius factor of the grains on partially saturated cells in the benchmark:
/// from the throat rule of docs/model.md §2b, two cells of fluid between touching grains of the
/// smallest radius (sand-fast: 1.5 mm = 7.5 cells, κ ≤ 0.867), rounded down.
const PSM_KAPPA: f64 = 0.85;

/// The sand-fast scene with the grains on partially saturated cells at κ = [`PSM_KAPPA`], the
/// bubble as before.
fn grains_on_psm(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    s.coupling.grains = ebullition_coupling::scene::GrainCoupling::Psm;
    s.ibm.hydraulic_radius_factor = PSM_KAPPA;
    s
}

/// Seconds per step of `sim` after `warm_up` steps: the median of `reps` timings of `steps`
/// steps each (the first error, if any, instead).
fn median_step_seconds(
    sim: &mut Simulation,
    warm_up: usize,
    reps: usize,
    steps: usize,
) -> anyhow::Result<f64> {
    for _ in 0..warm_up {
        sim.step()?;
    }
    let mut failure = None;
    let secs = median_seconds(reps, || {
        for _ in 0..steps {
            if let Err(e) = sim.step() {
                failure.get_or_insert(e);
            }
        }
    }) / steps as f64;
    match failure {
        Some(e) => Err(e.into()),
        None => Ok(secs),
    }
}

/// One variant of the scene: the 2-thread wall time per step (median), the 1-thread CPU time per
/// step, and the profile of its stages.
struct Variant {
    secs: f64,
    cpu: f64,
    profile: ebullition_coupling::StepProfile,
}

fn variant(scene: &Scene, mode: Mode, warm_up: usize) -> anyhow::Result<Variant> {
    let steps = mode.pick(10, 20);
    let reps = mode.pick(5, 7);
    let (secs, profile) = with_threads(2, || -> anyhow::Result<_> {
        let mut sim = Simulation::from_scene(scene)?;
        let secs = median_step_seconds(&mut sim, warm_up, reps, steps)?;
        sim.set_profiling(true);
        for _ in 0..steps {
            sim.step()?;
        }
        let profile = *sim
            .profile()
            .ok_or_else(|| anyhow::anyhow!("profiling is on"))?;
        Ok((secs, profile))
    })??;
    let cpu = with_threads(1, || -> anyhow::Result<f64> {
        let mut sim = Simulation::from_scene(scene)?;
        for _ in 0..warm_up {
            sim.step()?;
        }
        let mut failure = None;
        let cpu = super::ibm::mean_cpu_seconds(4 * steps, || {
            if let Err(e) = sim.step() {
                failure.get_or_insert(e);
            }
        });
        failure.map_or(Ok(cpu), |e| Err(e.into()))
    })??;
    Ok(Variant { secs, cpu, profile })
}

/// The sand-fast scene without bodies: its lattice alone.
fn fluid_only(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    s.grain.clear();
    s.packing = None;
    s.bonds = None;
    s.bubble.clear();
    s
}

fn sand(mode: Mode) -> anyhow::Result<Vec<Value>> {
    let scene = ebullition_io::scene::load("sand-fast").map_err(|e| anyhow::anyhow!("{e}"))?;
    let (nx, ny) = scene
        .lattice_size()
        .ok_or_else(|| anyhow::anyhow!("sand-fast has no lattice"))?;
    let cells = (nx * ny) as f64;
    let threads = 2;
    // Other processes' load moves single timings by ±50 % on a shared machine: medians of
    // several repetitions of 10–20 steps.
    let steps = mode.pick(10, 20);
    let reps = mode.pick(5, 7);
    let warm_up = 5;
    let interval = scene.run.output_interval.max(1) as f64;
    let snapshots = scene.run.snapshot_times.len() as f64;
    let run_steps = (scene.run.end_time / scene.lattice.as_ref().map_or(1.0, |l| l.dt))
        .round()
        .max(1.0);
    let fluid_scene = fluid_only(&scene);
    let (secs, substeps, parts, fluid_secs, records, frame) =
        with_threads(threads, || -> anyhow::Result<_> {
            let mut sim = Simulation::from_scene(&scene)?;
            let secs = median_step_seconds(&mut sim, warm_up, reps, steps)?;
            let parts = split(&sim, reps * steps)?;
            let records = per_call(reps, steps, || {
                std::hint::black_box((sim.bubble_records(), sim.breakages().len()));
            });
            let frame = snapshot_seconds(&sim)?;
            let mut fluid = Simulation::from_scene(&fluid_scene)?;
            let mut failure = None;
            let fluid_secs = median_seconds(reps, || {
                for _ in 0..steps * 4 {
                    if let Err(e) = fluid.step() {
                        failure.get_or_insert(e);
                    }
                }
            }) / (steps * 4) as f64;
            if let Some(e) = failure {
                return Err(e.into());
            }
            Ok((secs, sim.substeps(), parts, fluid_secs, records, frame))
        })??;
    let (cpu, fluid_cpu) = one_thread_cpu(&scene, &fluid_scene, warm_up, 4 * steps)?;
    let ms = |s: f64| round3(s * 1e3);
    let rest = secs
        - parts.force
        - parts.stream_moments
        - parts.response
        - parts.correction
        - parts.dem
        - parts.checks;
    let outputs = records / interval + frame * snapshots / run_steps;
    let bubble = variant(&bubble_only(&scene), mode, warm_up)?;
    let psm = variant(&grains_on_psm(&scene), mode, warm_up)?;
    let variant_record = |name: &str, v: &Variant, with_grains: bool| {
        let p = &v.profile;
        let per = |x: f64| ms(x / p.steps.max(1) as f64);
        let mut r = json!({
            "name": name,
            "nx": nx,
            "ny": ny,
            "threads": threads,
            "mlups": round2(cells / v.secs / 1e6),
            "ms_per_step": round2(v.secs * 1e3),
            "ms_per_step_cpu_1thread": ms(v.cpu),
            "coupled_over_fluid": round2(v.secs / fluid_secs),
            "coupled_over_fluid_cpu_1thread": round2(v.cpu / fluid_cpu),
            "split_ms": {
                "ibm": per(p.forcing_s),
                "response": per(p.response_s),
                "correction": per(p.correction_s),
                "bodies": per(p.bodies_s),
                "dem": per(p.dem_s),
                "cover": per(p.cover_s),
                "collide_stream": per(p.stream_s + p.stream_moments_s),
                "checks": per(p.checks_s),
            },
        });
        if with_grains {
            r["kappa"] = json!(PSM_KAPPA);
            r["grains_over_fluid_cpu_1thread"] = json!(round2((v.cpu - bubble.cpu) / fluid_cpu));
            r["grains_over_fluid"] = json!(round2((v.secs - bubble.secs) / fluid_secs));
        }
        r
    };
    Ok(vec![
        variant_record("coupled/sand-bubble", &bubble, false),
        variant_record("coupled/sand-psm", &psm, true),
        json!({
            "name": "coupled/sand",
            "nx": nx,
            "ny": ny,
            "threads": threads,
            "mlups": round2(cells / secs / 1e6),
            "ms_per_step": round2(secs * 1e3),
            "ms_per_step_cpu_1thread": ms(cpu),
            "dem_substeps": substeps,
        }),
        json!({
            "name": "coupled/sand-fluid",
            "nx": nx,
            "ny": ny,
            "threads": threads,
            "mlups": round2(cells / fluid_secs / 1e6),
            "ms_per_step": round2(fluid_secs * 1e3),
            "coupled_over_fluid": round2(secs / fluid_secs),
            "ms_per_step_cpu_1thread": ms(fluid_cpu),
            "coupled_over_fluid_cpu_1thread": round2(cpu / fluid_cpu),
        }),
        json!({
            "name": "coupled/sand-split",
            "nx": nx,
            "ny": ny,
            "threads": threads,
            "dem_substeps": substeps,
            "step_ms": ms(secs),
            "moments_ms": ms(parts.moments),
            "ibm_ms": ms(parts.force),
            "collide_stream_ms": ms(parts.stream),
            "collide_stream_moments_ms": ms(parts.stream_moments),
            "moments_in_step_ms": ms(parts.stream_moments - parts.stream),
            "response_ms": ms(parts.response),
            "correction_ms": ms(parts.correction),
            "dem_ms": ms(parts.dem),
            "checks_ms": ms(parts.checks),
            "rest_ms": ms(rest),
            "outputs_ms": ms(outputs),
            "snapshot_ms": ms(frame),
        }),
    ])
}
