//! `ebullition run SCENE` / `ebullition run --resume DIR/checkpoint.bin`: steps a scene and
//! writes what a researcher looks at.
//!
//! Into the output folder (`--out DIR`, default a new folder named after the scene) it writes
//! `scene.toml` (the scene as run), `run.json` (version, command line, machine, threads, times,
//! steps, status, `check` findings, the scene's hash: at the start and again at the end),
//! `bubbles.csv`, `grains.csv` (where grains exist), `bonds_broken.csv` (where bonds exist), a PNG
//! snapshot at each of the scene's snapshot times, ParaView frames (compressed binary VTK) at the
//! snapshot times, at the `[output]` section's `frame_every_steps` / `frame_every_s` and at the
//! end of every invocation (the run's end, `--steps`, `--until`, or a signal: a final frame is
//! always written), `checkpoint.bin` every `--checkpoint-every` steps, at the end and on Ctrl-C,
//! and at the end the bubble plots (position, velocity, radius, hydrodynamic force against
//! time). The CSV rows depend only on the state, so two runs of the same scene give
//! byte-identical files whatever the thread count.
//!
//! `--resume FILE` continues from a checkpoint ([`ebullition_coupling::checkpoint`]) bit for
//! bit: into `--out DIR`, or else into the checkpoint's folder, whose CSVs are first cut back
//! to the rows at or before the checkpoint's step and whose frames after it are removed (so a
//! run killed with `kill -9` resumes cleanly); the `.pvd` series keep only frames that exist.
//!
//! A run made in chunks (`--steps 110`, then `--resume … --steps 190`) leaves the same files as
//! one run (`--steps 300`), `run.json` aside: the rows an invocation writes at its last step only
//! because it ended there (not a multiple of the interval of `bubbles.csv` or `grains.csv`), and
//! the final frame it writes there off the schedule, are dropped on resume.
//!
//! `--out DIR` must be missing or empty, unless `--overwrite` (which first removes the files a
//! run writes, [`is_run_file`], and leaves the others) or `--resume` is given. Without `--out`
//! the folder is named after the scene's `name`, made safe by [`crate::args::folder_name`].
//!
//! Exit codes: 0 done; 1 the scene has error findings (without `--force`), the run diverged
//! (the message names the step, the time, the place and the likely cause), or a file could not
//! be written (a full disk included; the message names the path); 2 refused: the scene, the
//! checkpoint or an argument cannot be used, `--out` is not empty, or SCENE and `--resume` are
//! both or neither given; 130, 143, 129 interrupted by SIGINT, SIGTERM, SIGHUP (a checkpoint of
//! the last finished step is written, and the outputs up to it are kept, its final frame
//! included).

use crate::progress::Progress;
use crate::{args, commands, signals};
use ebullition_coupling::checkpoint::Checkpoint;
use ebullition_coupling::scene::FramePrecision;
use ebullition_coupling::{Advance, Simulation, SimulationError};
use ebullition_io::output;
use ebullition_io::scene::{self, Scene, check};
use ebullition_validation::thread_pool;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

mod files;
mod frames;
mod manifest;
mod outputs;

pub use files::is_run_file;
use files::{Reuse, checkpoint_folder, prepare_folder};
use frames::Schedule;
use manifest::Manifest;
use outputs::{Due, Outputs};

/// What `run` was asked to do.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// A preset name or a scene file (exactly one of this and `resume`).
    pub scene: Option<String>,
    /// A checkpoint to continue from (exactly one of this and `scene`).
    pub resume: Option<PathBuf>,
    /// Output folder; `None`: a new folder named after the scene, or with `resume` the
    /// checkpoint's folder.
    pub out: Option<PathBuf>,
    /// Stop at this absolute simulated time (s).
    pub until: Option<f64>,
    /// Stop after this many steps from where this invocation starts.
    pub steps: Option<u64>,
    /// Threads; `None`: all cores.
    pub threads: Option<usize>,
    /// Write `checkpoint.bin` at every absolute step that is a multiple of this (besides the
    /// end and Ctrl-C).
    pub checkpoint_every: Option<u64>,
    /// Run a scene with error findings anyway.
    pub force: bool,
    /// Run into a non-empty `out`, removing the files of an earlier run first ([`is_run_file`]).
    pub overwrite: bool,
    /// Refuse a scene whose memory bound exceeds this (bytes), besides the machine's limits.
    pub max_memory: Option<u64>,
}

/// The keys of the scene's `[output]` section that the command line overrides; `None`: the
/// scene's. The overrides are written into `scene.toml` and the checkpoint, so a resumed run
/// keeps them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OutputFlags {
    /// `--frame-every N`: ParaView frames also every N steps (`output.frame_every_steps`).
    pub frame_every: Option<u64>,
    /// `--precision f32|f64`: the binary frames' precision (`output.precision`).
    pub precision: Option<FramePrecision>,
}

/// The finding that `run` refuses whatever `--force` says.
const RESOURCE_REFUSAL: &str = "memory-exceeds";

/// The checkpoint's file name in the output folder.
pub const CHECKPOINT_FILE: &str = "checkpoint.bin";

/// Where a run starts: a scene at step 0, or a checkpoint.
enum Start {
    Fresh,
    Resume(Box<Checkpoint>),
}

/// The `run` command with the scene's own `[output]` section; returns the exit code.
pub fn command(opts: &RunOptions) -> i32 {
    command_with(opts, &OutputFlags::default())
}

/// Sets the `[output]` keys that `flags` give, and checks the section; the error names the key.
fn apply_flags(scene: &mut Scene, flags: &OutputFlags) -> Result<(), String> {
    if flags.frame_every == Some(0) {
        return Err("--frame-every must be at least 1 (steps)".into());
    }
    if let Some(n) = flags.frame_every {
        scene.output.frame_every_steps = Some(n);
    }
    if let Some(p) = flags.precision {
        scene.output.precision = p;
    }
    scene
        .output
        .validate(&scene.run)
        .map_err(|(key, message)| format!("{}: `{key}`: {message}", scene.name))
}

/// The `run` command, with the `[output]` keys of `flags` overriding the scene's; returns the
/// exit code.
pub fn command_with(opts: &RunOptions, flags: &OutputFlags) -> i32 {
    let checked = args::threads(opts.threads)
        .and(args::until(opts.until))
        .and(args::steps(opts.steps))
        .and(args::checkpoint_every(opts.checkpoint_every));
    if let Err(e) = checked {
        eprintln!("error: {e}");
        return 2;
    }
    let (mut scene, start, label) = match (&opts.scene, &opts.resume) {
        (Some(_), Some(_)) | (None, None) => {
            eprintln!(
                "error: give exactly one of SCENE (a preset or a scene file) and --resume FILE \
                 (a checkpoint.bin); usage: ebullition run [SCENE] [--resume FILE] [--out DIR] \
                 [--until SECONDS] [--steps N] [--threads N] [--checkpoint-every N] [--force] \
                 [--frame-every N] [--precision f32|f64]"
            );
            return 2;
        }
        (Some(name), None) => match scene::load(name) {
            Ok(s) => (s, Start::Fresh, name.clone()),
            Err(e) => {
                eprintln!("error: {e}");
                return 2;
            }
        },
        (None, Some(path)) => match ebullition_io::state::read_checkpoint(path) {
            Ok((s, ck)) => (s, Start::Resume(Box::new(ck)), path.display().to_string()),
            Err(e) => {
                eprintln!("error: {e}");
                return 2;
            }
        },
    };
    if let Err(e) = apply_flags(&mut scene, flags) {
        eprintln!("error: {e}");
        return 2;
    }
    let report = commands::machine_report(&scene, opts.max_memory, 0);
    for f in &report.findings {
        match f.severity {
            check::Severity::Error => eprintln!("  error [{}] {}", f.code, f.message),
            check::Severity::Warning => eprintln!("warning [{}] {}", f.code, f.message),
            check::Severity::Info => {}
        }
    }
    if report.has(RESOURCE_REFUSAL) {
        eprintln!(
            "error: {label} needs more memory than this run may use (above); --force does not \
             override a resource refusal"
        );
        return 2;
    }
    if report.has_errors() && !opts.force {
        eprintln!(
            "error: `check` of {label} has error findings (above); fix the scene, or run it anyway \
             with --force"
        );
        return 1;
    }
    let (pool, _) = match thread_pool(opts.threads) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    let out_dir = match (&start, &opts.out, &opts.resume) {
        (Start::Resume(_), None, Some(path)) => Some(checkpoint_folder(path)),
        _ => opts.out.clone(),
    };
    let reuse = if opts.resume.is_some() {
        Reuse::Resume
    } else if opts.overwrite {
        Reuse::Overwrite
    } else {
        Reuse::Refuse
    };
    let out = match prepare_folder(out_dir.as_deref(), &scene, reuse) {
        Ok(dir) => dir,
        Err((e, code)) => {
            eprintln!("error: {e}");
            return code;
        }
    };
    let interrupted = match signals::install() {
        Ok(flag) => flag,
        Err(e) => {
            eprintln!("error: {e}");
            return 1;
        }
    };
    pool.install(|| run_scene(&scene, start, opts, &out, interrupted, &report.findings))
}

/// How an invocation ended.
enum Ending {
    /// It reached its end.
    Done,
    /// A signal stopped it after a finished step.
    Interrupted,
    /// The simulation diverged (the message names the step, the place and the cause).
    Diverged(String),
    /// A file could not be written, or the simulation failed otherwise.
    Failed(String),
}

fn run_scene(
    scene: &Scene,
    start: Start,
    opts: &RunOptions,
    dir: &Path,
    interrupted: &AtomicBool,
    findings: &[check::Finding],
) -> i32 {
    let built = Instant::now();
    let resumed = matches!(start, Start::Resume(_));
    let (first_step, first_time) = match &start {
        Start::Fresh => (0, 0.0),
        Start::Resume(ck) => (ck.step, ck.time_s),
    };
    // The bytes of the folder's scene.toml (files.rs writes the same text).
    let scene_text = scene::to_toml_with_units(scene);
    let manifest = Manifest::new(
        dir,
        &scene.name,
        &scene_text,
        opts.resume.as_deref(),
        first_step,
        findings,
    );
    if let Err(e) = manifest.write("running", first_step, first_time) {
        eprintln!("error: cannot write {e}");
        return 1;
    }
    // A failure before the first step: `run.json` says so too.
    let refuse = |e: String, code: i32| {
        eprintln!("error: {e}");
        let _ = manifest.write(&format!("failed: {e}"), first_step, first_time);
        code
    };
    let sim = match &start {
        Start::Fresh => Simulation::from_scene(scene).map_err(|e| {
            let code = if matches!(e, SimulationError::Scene { .. }) {
                2
            } else {
                1
            };
            (e.to_string(), code)
        }),
        Start::Resume(ck) => ck.restore(scene).map_err(|e| (e.to_string(), 2)),
    };
    let mut sim = match sim {
        Ok(s) => s,
        Err((e, code)) => return refuse(e, code),
    };
    // The checkpoint's bytes (the size of the lattice's populations) are no longer needed.
    drop(start);
    if let Some(s) = sim.settled() {
        eprintln!(
            "settled the packing dry in {} DEM steps ({:.4} s of settling; its top sank {:.3} mm; fastest grain {:.2e} m/s, below {:.2e}); steps and time count from here",
            s.steps,
            s.time_s,
            1e3 * s.top_drop_m,
            s.final_speed_m_s,
            s.rest_speed_m_s
        );
    }
    eprintln!(
        "{}: {} in {:.1} s; writing to {}",
        scene.name,
        if resumed {
            format!(
                "resumed at step {} (t = {:.6} s)",
                sim.step_count(),
                sim.time_s()
            )
        } else {
            "built".to_string()
        },
        built.elapsed().as_secs_f64(),
        dir.display()
    );
    let dt = sim.dt_s();
    let schedule = Schedule::of(scene, dt);
    let mut out = match Outputs::open(dir, &sim, scene, &schedule, resumed) {
        Ok(o) => o,
        Err((e, code)) => return refuse(e, code),
    };
    let start = sim.step_count();
    let mut end = scene.steps().max(start);
    if let Some(n) = opts.steps {
        end = end.min(start + n);
    }
    if let Some(t) = opts.until {
        end = end.min(((t / dt).round() as u64).max(start));
    }
    let cells = sim.composition().lattice.map_or(0, |(nx, ny)| nx * ny) as f64;
    let checkpoint_path = dir.join(CHECKPOINT_FILE);
    let checkpoint = |sim: &Simulation| {
        let bytes = Checkpoint::encode(sim, &scene_text);
        output::write_atomically(&checkpoint_path, &bytes)
            .map_err(|e| format!("{}: {e}", checkpoint_path.display()))
    };

    let ending = (|| -> Ending {
        if !resumed {
            // A resumed run's rows and frames at its first step were written before the
            // checkpoint was taken (or dropped on resume, and then written at the end).
            if let Err(e) = out.record(&sim, Due::at(&schedule, start)) {
                return Ending::Failed(e);
            }
        }
        let progress = Progress::new(
            end.saturating_sub(start) as f64,
            "{bar:40} {pos}/{len} steps  {msg}  elapsed {elapsed}  ETA {eta}",
        );
        let t0 = Instant::now();
        let mut failed = None;
        let outcome = sim.advance(end, interrupted, |sim| {
            let step = sim.step_count();
            let written = out.record(sim, Due::at(&schedule, step)).and_then(|()| {
                if opts
                    .checkpoint_every
                    .is_some_and(|n| step.is_multiple_of(n))
                    && step != end
                {
                    checkpoint(sim)
                } else {
                    Ok(())
                }
            });
            if let Err(e) = written {
                failed = Some(e);
                return ControlFlow::Break(());
            }
            let t = sim.time_s();
            let message = step.is_multiple_of(64).then(|| format!("t = {t:.4} s"));
            progress.update((step - start) as f64, message, step == end, |done, el, eta| {
                format!(
                    "step {step}/{end} ({:.1} %), t = {t:.4} s, elapsed {el:.0} s, ETA {eta:.0} s",
                    100.0 * done
                )
            });
            ControlFlow::Continue(())
        });
        let outcome = match outcome {
            Ok(o) => o,
            Err(e @ SimulationError::Diverged { .. }) => return Ending::Diverged(e.to_string()),
            Err(e) => return Ending::Failed(e.to_string()),
        };
        if let Some(e) = failed {
            return Ending::Failed(e);
        }
        // The rows and the final frame of the last finished step, after a signal too.
        let ended = out.end(&sim);
        if outcome == Advance::Interrupted {
            if let Err(e) = ended {
                eprintln!("warning: the final frame and rows could not be written: {e}");
            }
            return Ending::Interrupted;
        }
        if let Err(e) = ended.and_then(|()| checkpoint(&sim)) {
            return Ending::Failed(e);
        }
        progress.finish();
        let wall = t0.elapsed().as_secs_f64();
        let steps = sim.step_count() - start;
        eprintln!(
            "done: {steps} steps to t = {:.6} s in {wall:.1} s wall ({:.1} steps/s, {:.1} M cell updates/s)",
            sim.time_s(),
            steps as f64 / wall.max(1e-9),
            cells * steps as f64 / wall.max(1e-9) / 1e6
        );
        Ending::Done
    })();
    let plots = out.finish();
    let failure = |kind: &str, e: String| {
        eprintln!("error: {e}");
        eprintln!(
            "outputs up to the last good step are in {}; the last checkpoint (if any) is {}",
            dir.display(),
            checkpoint_path.display()
        );
        (format!("{kind}: {e}"), 1)
    };
    let (status, code) = match (ending, plots) {
        (Ending::Done, Ok(())) => ("done".to_string(), 0),
        (Ending::Interrupted, _) => {
            let signal = signals::name();
            // The state is that of the last finished step, whose outputs are written.
            let saved = match checkpoint(&sim) {
                Ok(()) => format!(", and a checkpoint in {}", checkpoint_path.display()),
                Err(e) => format!("; the checkpoint could not be written: {e}"),
            };
            eprintln!(
                "interrupted at step {} (t = {:.6} s) by {signal}; outputs up to that step are in \
                 {}{saved}",
                sim.step_count(),
                sim.time_s(),
                dir.display()
            );
            (format!("interrupted by {signal}"), signals::exit_code())
        }
        (Ending::Diverged(e), _) => failure("diverged", e),
        (Ending::Failed(e), _) => failure("failed", e),
        (Ending::Done, Err(e)) => {
            eprintln!("error: {e}");
            (format!("failed: {e}"), 1)
        }
    };
    match manifest.write(&status, sim.step_count(), sim.time_s()) {
        Ok(()) => code,
        Err(e) => {
            eprintln!("error: cannot write {e}");
            if code == 0 { 1 } else { code }
        }
    }
}
