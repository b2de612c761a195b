//! `ebullition run SCENE` / `ebullition run --resume DIR/checkpoint.bin`: steps a scene and
//! writes what a researcher looks at.
//!
//! Into the output folder (`--out DIR`, default a new folder named after the scene) it writes
//! `scene.toml` (the scene as run), `bubbles.csv`, `bonds_broken.csv` (where bonds exist), a PNG
//! snapshot and ParaView frames at each of the scene's snapshot times, `checkpoint.bin` every
//! `--checkpoint-every` steps, at the end and on Ctrl-C, and at the end the bubble plots
//! (position, velocity, radius, hydrodynamic force against time). The CSV rows depend only on
//! the state, so two runs of the same scene give byte-identical files whatever the thread
//! count.
//!
//! `--resume FILE` continues from a checkpoint ([`ebullition_coupling::checkpoint`]) bit for
//! bit: into `--out DIR`, or else into the checkpoint's folder, whose CSVs are first cut back
//! to the rows at or before the checkpoint's step and whose frames after it are removed (so a
//! run killed with `kill -9` resumes cleanly); the `.pvd` series keep only frames that exist.
//!
//! A run made in chunks (`--steps 110`, then `--resume … --steps 190`) leaves the same files as
//! one run (`--steps 300`): the bubble rows an invocation writes at its last step only because
//! it ended there (not a multiple of the scene's output interval) are dropped on resume.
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
//! the last finished step is written, and the outputs up to it are kept).

use crate::progress::Progress;
use crate::{args, commands, signals};
use ebullition_coupling::BreakMode;
use ebullition_coupling::checkpoint::Checkpoint;
use ebullition_coupling::{Advance, Simulation, SimulationError};
use ebullition_io::output::csv::{self as csv_out, BondMode, BrokenBondRow, BubbleRow, CsvWriter};
use ebullition_io::output::vtk::{self, FluidFrame, PvdSeries};
use ebullition_io::output::{self, frame_file_name, snapshot};
use ebullition_io::scene::{self, Scene, check};
use ebullition_validation::thread_pool;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

mod files;

pub use files::is_run_file;
use files::{Reuse, checkpoint_folder, prepare_folder, read_checkpoint, remove_frames_after};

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

/// The finding that `run` refuses whatever `--force` says.
const RESOURCE_REFUSAL: &str = "memory-exceeds";

/// The checkpoint's file name in the output folder.
pub const CHECKPOINT_FILE: &str = "checkpoint.bin";

/// Where a run starts: a scene at step 0, or a checkpoint.
enum Start {
    Fresh,
    Resume(Box<Checkpoint>),
}

/// The `run` command; returns the exit code.
pub fn command(opts: &RunOptions) -> i32 {
    let checked = args::threads(opts.threads)
        .and(args::until(opts.until))
        .and(args::steps(opts.steps))
        .and(args::checkpoint_every(opts.checkpoint_every));
    if let Err(e) = checked {
        eprintln!("error: {e}");
        return 2;
    }
    let (scene, start, label) = match (&opts.scene, &opts.resume) {
        (Some(_), Some(_)) | (None, None) => {
            eprintln!(
                "error: give exactly one of SCENE (a preset or a scene file) and --resume FILE \
                 (a checkpoint.bin); usage: ebullition run [SCENE] [--resume FILE] [--out DIR] \
                 [--until SECONDS] [--steps N] [--threads N] [--checkpoint-every N] [--force]"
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
        (None, Some(path)) => match read_checkpoint(path) {
            Ok((s, ck)) => (s, Start::Resume(Box::new(ck)), path.display().to_string()),
            Err(e) => {
                eprintln!("error: {e}");
                return 2;
            }
        },
    };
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
    pool.install(|| run_scene(&scene, start, opts, &out, interrupted))
}

/// The open outputs of one run.
struct Outputs {
    dir: PathBuf,
    /// The domain's width and height (m).
    domain: (f64, f64),
    bubbles: Option<CsvWriter<BubbleRow>>,
    bonds: Option<CsvWriter<BrokenBondRow>>,
    breakages_written: usize,
    series: Vec<(&'static str, PvdSeries)>,
    rows: Vec<BubbleRow>,
}

fn run_scene(
    scene: &Scene,
    start: Start,
    opts: &RunOptions,
    dir: &Path,
    interrupted: &AtomicBool,
) -> i32 {
    let built = Instant::now();
    let resumed = matches!(start, Start::Resume(_));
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
        Err((e, code)) => {
            eprintln!("error: {e}");
            return code;
        }
    };
    // The checkpoint's bytes (the size of the lattice's populations) are no longer needed.
    drop(start);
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
    let mut out = match Outputs::open(dir, &sim, scene, resumed) {
        Ok(o) => o,
        Err((e, code)) => {
            eprintln!("error: {e}");
            return code;
        }
    };
    let dt = sim.dt_s();
    let start = sim.step_count();
    let mut end = scene.steps().max(start);
    if let Some(n) = opts.steps {
        end = end.min(start + n);
    }
    if let Some(t) = opts.until {
        end = end.min(((t / dt).round() as u64).max(start));
    }
    let snapshot_steps: Vec<u64> = scene
        .run
        .snapshot_times
        .iter()
        .map(|t| (t / dt).round() as u64)
        .collect();
    let cells = sim.composition().lattice.map_or(0, |(nx, ny)| nx * ny) as f64;
    let scene_text = scene::to_toml(scene);
    let checkpoint_path = dir.join(CHECKPOINT_FILE);
    let checkpoint = |sim: &Simulation| {
        let bytes = Checkpoint::encode(sim, &scene_text);
        output::write_atomically(&checkpoint_path, &bytes)
            .map_err(|e| format!("{}: {e}", checkpoint_path.display()))
    };

    let result = (|| -> Result<(), String> {
        if !resumed {
            // A resumed run's rows and frames at its first step were written before the
            // checkpoint was taken.
            out.record(&sim, snapshot_steps.contains(&start), true)?;
        } else if start == end && !start.is_multiple_of(scene.run.output_interval) {
            // Nothing to step: the rows of the last step, dropped on resume
            // ([`Outputs::open`]), are written again as the end's.
            out.record(&sim, false, true)?;
        }
        let progress = Progress::new(
            end.saturating_sub(start) as f64,
            "{bar:40} {pos}/{len} steps  {msg}  elapsed {elapsed}  ETA {eta}",
        );
        let t0 = Instant::now();
        let mut failed = None;
        let outcome = sim
            .advance(end, interrupted, |sim| {
                let step = sim.step_count();
                let due = step.is_multiple_of(scene.run.output_interval) || step == end;
                let written = out.record(sim, snapshot_steps.contains(&step), due).and_then(|()| {
                    if opts.checkpoint_every.is_some_and(|n| step.is_multiple_of(n)) && step != end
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
            })
            .map_err(|e| e.to_string())?;
        if let Some(e) = failed {
            return Err(e);
        }
        if outcome == Advance::Interrupted {
            return Err(INTERRUPTED.into());
        }
        checkpoint(&sim)?;
        progress.finish();
        let wall = t0.elapsed().as_secs_f64();
        let steps = sim.step_count() - start;
        eprintln!(
            "done: {steps} steps to t = {:.6} s in {wall:.1} s wall ({:.1} steps/s, {:.1} M cell updates/s)",
            sim.time_s(),
            steps as f64 / wall.max(1e-9),
            cells * steps as f64 / wall.max(1e-9) / 1e6
        );
        Ok(())
    })();
    let plots = out.finish();
    match (result, plots) {
        (Ok(()), Ok(())) => 0,
        (Err(e), _) if e == INTERRUPTED => {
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
            signals::exit_code()
        }
        (Err(e), _) => {
            eprintln!("error: {e}");
            eprintln!(
                "outputs up to the last good step are in {}; the last checkpoint (if any) is \
                 {}",
                dir.display(),
                checkpoint_path.display()
            );
            1
        }
        (Ok(()), Err(e)) => {
            eprintln!("error: {e}");
            1
        }
    }
}

/// The marker of a signal inside the step loop.
const INTERRUPTED: &str = "interrupted";

impl Outputs {
    /// Opens the outputs: fresh files, or (`resume`) the folder's series continued after the
    /// simulation's current step.
    ///
    /// On resume, `bubbles.csv` keeps its rows up to the checkpoint's step, less those of that
    /// step when it is not a multiple of the output interval: they were written only because
    /// the earlier invocation ended there, and an uninterrupted run has none.
    ///
    /// The error comes with its exit code: 1 when a file cannot be written, 2 when a file of
    /// the folder being resumed cannot be read as a run's.
    fn open(
        dir: &Path,
        sim: &Simulation,
        scene: &Scene,
        resume: bool,
    ) -> Result<Self, (String, i32)> {
        let e = |e: output::OutputError| {
            let code = match e {
                output::OutputError::Io { .. } | output::OutputError::Png { .. } => 1,
                _ => 2,
            };
            (e.to_string(), code)
        };
        let step = sim.step_count();
        if resume {
            remove_frames_after(dir, step).map_err(|e| (e, 1))?;
        }
        fn csv<R: csv_out::CsvRow>(
            path: &Path,
            resume_at: Option<u64>,
        ) -> Result<CsvWriter<R>, output::OutputError> {
            match resume_at {
                Some(step) => CsvWriter::resume(path, step),
                None => CsvWriter::create(path),
            }
        }
        let at = resume.then_some(step);
        let rows_at = match at {
            Some(s) if !s.is_multiple_of(scene.run.output_interval) => Some(s - 1),
            other => other,
        };
        let (bubbles, rows) = if sim.composition().bubbles > 0 {
            let w = csv(&dir.join("bubbles.csv"), rows_at).map_err(e)?;
            let rows = if resume {
                csv_out::read_rows(w.path()).map_err(e)?
            } else {
                Vec::new()
            };
            (Some(w), rows)
        } else {
            (None, Vec::new())
        };
        let has_bonds = sim.composition().bonds > 0;
        let bonds = match has_bonds {
            true => Some(csv(&dir.join("bonds_broken.csv"), at).map_err(e)?),
            false => None,
        };
        let mut names = Vec::new();
        if sim.composition().lattice.is_some() {
            names.push("fluid");
        }
        if sim.composition().grains > 0 {
            names.push("grains");
        }
        if has_bonds {
            names.push("bonds");
        }
        if sim.composition().bubbles > 0 {
            names.push("bubbles");
        }
        let mut series = Vec::new();
        for name in names {
            let path = dir.join(format!("{name}.pvd"));
            let s = if resume {
                let mut s = PvdSeries::load(&path).map_err(e)?;
                s.retain_until(sim.time_s());
                s.retain_existing();
                s.write().map_err(e)?;
                s
            } else {
                PvdSeries::new(&path)
            };
            series.push((name, s));
        }
        Ok(Outputs {
            dir: dir.to_path_buf(),
            domain: (scene.domain.width, scene.domain.height),
            bubbles,
            bonds,
            breakages_written: sim.breakage_count(),
            series,
            rows,
        })
    }

    /// Writes what is due after a step: bubble rows (`rows_due`), new bond breakages (always),
    /// and a snapshot with its ParaView frames (`snapshot_due`).
    fn record(
        &mut self,
        sim: &Simulation,
        snapshot_due: bool,
        rows_due: bool,
    ) -> Result<(), String> {
        let e = |e: output::OutputError| e.to_string();
        let (t, step) = (sim.time_s(), sim.step_count());
        if rows_due && let Some(w) = &mut self.bubbles {
            let rows: Vec<BubbleRow> = sim
                .bubble_records()
                .iter()
                .map(|b| BubbleRow {
                    t,
                    step,
                    id: b.id as u64,
                    x: b.x,
                    y: b.y,
                    vx: b.vx,
                    vy: b.vy,
                    radius: b.radius,
                    fx_hydro: b.fx_hydro,
                    fy_hydro: b.fy_hydro,
                })
                .collect();
            w.write_rows(&rows).map_err(e)?;
            self.rows.extend(rows);
        }
        // Breakages are rare: count them (cheap) before building the records (a copy of all).
        let broken = sim.breakage_count();
        if let Some(w) = self
            .bonds
            .as_mut()
            .filter(|_| broken > self.breakages_written)
        {
            let all = sim.breakages();
            let new: Vec<BrokenBondRow> = all[self.breakages_written..]
                .iter()
                .map(|b| BrokenBondRow {
                    t: b.time_s,
                    step: b.step,
                    i: b.i as u64,
                    j: b.j as u64,
                    x: b.x,
                    y: b.y,
                    mode: match b.mode {
                        BreakMode::Tension => BondMode::Tension,
                        BreakMode::Shear => BondMode::Shear,
                    },
                })
                .collect();
            w.write_rows(&new).map_err(e)?;
            self.breakages_written = all.len();
        }
        if snapshot_due {
            self.snapshot(sim).map_err(e)?;
        }
        Ok(())
    }

    fn snapshot(&mut self, sim: &Simulation) -> Result<(), output::OutputError> {
        let (t, step) = (sim.time_s(), sim.step_count());
        let (grains, bonds, bubbles) = output::bodies_of(sim);
        let fluid = sim.fluid_fields();
        let speed = fluid.as_ref().map(|f| f.speed());
        let (nx, ny, h) = match &fluid {
            Some(f) => (f.nx, f.ny, f.spacing),
            None => domain_raster(self.domain),
        };
        let snap = snapshot::Snapshot {
            nx,
            ny,
            h,
            speed: speed.as_deref(),
            grains: &grains,
            bonds: &bonds,
            bubbles: &bubbles,
            t,
        };
        snapshot::write_snapshot(
            &self.dir.join(frame_file_name("snapshot", step, "png")),
            &snap,
        )?;
        for (name, series) in &mut self.series {
            let file = match *name {
                "fluid" => frame_file_name("fluid", step, "vti"),
                other => frame_file_name(other, step, "vtp"),
            };
            let path = self.dir.join(&file);
            match *name {
                "fluid" => {
                    let f = fluid
                        .as_ref()
                        .expect("a fluid series exists only with a fluid");
                    vtk::write_fluid_vti(&path, &FluidFrame::of(f))?
                }
                "grains" => vtk::write_grains_vtp(&path, &grains)?,
                "bonds" => vtk::write_bonds_vtp(&path, &bonds)?,
                _ => vtk::write_bubbles_vtp(&path, &bubbles)?,
            }
            series.add(t, &file)?;
        }
        Ok(())
    }

    /// Writes the plots of the bubble series (when there are bubbles).
    fn finish(&self) -> Result<(), String> {
        if self.bubbles.is_none() || self.rows.is_empty() {
            return Ok(());
        }
        output::plot::write_bubble_plots(&self.dir, &self.rows)
            .map(|_| ())
            .map_err(|e| e.to_string())
    }
}

/// A raster for snapshots of a scene without a lattice: the domain at 500 px on its long side.
fn domain_raster((w, h): (f64, f64)) -> (usize, usize, f64) {
    let cell = w.max(h) / 500.0;
    (
        (w / cell).round() as usize,
        (h / cell).round() as usize,
        cell,
    )
}
