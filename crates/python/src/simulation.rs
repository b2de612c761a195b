//! `ebullition.Simulation`: a scene built and stepped, the GIL released while it steps, Ctrl-C
//! between steps, checkpoints bit for bit as the command line writes them.

use crate::data;
use crate::errors::{checkpoint_error, restore_error, resume_error, simulation_error};
use crate::scene::PyScene;
use ebullition_coupling::checkpoint::Checkpoint;
use ebullition_coupling::{Advance, Simulation};
use ebullition_io::scene::{self, Scene, check::Severity};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Set by SIGINT (besides Python's own handler, which still runs: signal-hook chains to it);
/// a stepping call polls it between steps.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);
/// Whether the SIGINT flag is registered (once per process, on the first stepping call).
static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();

/// Registers [`INTERRUPTED`] for SIGINT.
fn register_interrupt() -> Result<(), String> {
    REGISTERED
        .get_or_init(|| {
            signal_hook::flag::register(signal_hook::consts::SIGINT, &INTERRUPTED)
                .map(drop)
                .map_err(|e| format!("cannot watch for Ctrl-C (SIGINT): {e}"))
        })
        .clone()
}

/// How often `run(progress=True)` redraws its line.
const PROGRESS_EVERY: Duration = Duration::from_millis(500);
/// The wall time `run` aims each of its calls into the stepper at, when it reports progress.
const CHUNK_WALL_S: f64 = 0.2;

/// A simulation of a scene: the fluid, the grains, the bubbles, stepped together.
///
/// `Simulation(scene, threads=None, force=False)` builds the scene on `threads` threads (all
/// cores by default). As `ebullition run`, it refuses a scene whose `check` has error findings
/// unless `force=True`, and a scene whose memory would not fit whatever `force` says.
///
/// `step(n)` and `run(until=…)` release the GIL while they step. Ctrl-C (SIGINT) stops them
/// after the step in progress and raises `KeyboardInterrupt`: the state is that of the last
/// finished step, and stepping on continues the run exactly (SIGINT is watched from the first
/// stepping call on; a handler installed after that with `signal.signal` replaces the watch,
/// and Ctrl-C then takes effect when the call returns). A diverging run raises
/// `DivergedError` with the step, time, place and cause.
///
/// The current state reads as numpy arrays in SI units: `density` (ny, nx) kg/m³, `velocity`
/// (ny, nx, 2) m/s, `pressure` (ny, nx) Pa (the lattice's dynamic pressure, as the frames'
/// `pressure`), `solid_fraction` (ny, nx); row `j` is the cell row at height y = (j + ½) h,
/// column `i` at x = (i + ½) h (`x`, `y`). Each field is computed from the populations when
/// read (one moments pass, or use `fields()` for all of them at once) into a new array that
/// numpy owns: nothing is copied after that. The bodies read as dicts of arrays keyed by the
/// CSV files' columns: `bubbles()`, `grains()`, `broken_bonds()`, and `bonds()` for every bond.
#[pyclass(name = "Simulation", module = "ebullition")]
pub struct PySimulation {
    sim: Simulation,
    scene: Scene,
    scene_file: String,
    pool: rayon::ThreadPool,
    threads: usize,
}

impl PySimulation {
    /// A pool of `threads` threads (`None`: all cores) and its size.
    fn pool(threads: Option<usize>) -> PyResult<(rayon::ThreadPool, usize)> {
        ebullition_validation::thread_pool(threads).map_err(pyo3::exceptions::PyValueError::new_err)
    }

    /// Steps to `end` with the GIL released; Ctrl-C raises `KeyboardInterrupt` after a
    /// finished step.
    fn step_to(&mut self, py: Python<'_>, end: u64) -> PyResult<()> {
        register_interrupt().map_err(pyo3::exceptions::PyRuntimeError::new_err)?;
        loop {
            INTERRUPTED.store(false, Ordering::SeqCst);
            let (sim, pool) = (&mut self.sim, &self.pool);
            let outcome = py.detach(|| {
                pool.install(|| sim.advance(end, &INTERRUPTED, |_| ControlFlow::Continue(())))
            });
            match outcome {
                Ok(Advance::Interrupted) => {
                    // Python's handler raises KeyboardInterrupt here; one that does not (a
                    // handler of the user's, or a call off the main thread) lets the run go on.
                    py.check_signals()?;
                }
                Ok(_) => return Ok(()),
                Err(e) => return Err(simulation_error(py, &self.scene_file, &e)),
            }
        }
    }

    /// The cell centres (k + ½) h (m) along the axis whose cell count `axis` picks from
    /// `(nx, ny)`; None without a fluid.
    fn centres<'py>(
        &self,
        py: Python<'py>,
        axis: fn((usize, usize)) -> usize,
    ) -> PyResult<Option<Bound<'py, PyAny>>> {
        let h = self.sim.units().h_si;
        self.sim
            .composition()
            .lattice
            .map(|cells| {
                let n = axis(cells);
                data::grid(py, (0..n).map(|k| (k as f64 + 0.5) * h).collect(), &[n])
            })
            .transpose()
    }

    /// The step `until` (s) ends at, or the scene's last.
    fn end_step(&self, until: Option<f64>, steps: Option<u64>) -> PyResult<u64> {
        let now = self.sim.step_count();
        let mut end = self.scene.steps().max(now);
        if let Some(t) = until {
            if !(t.is_finite() && t >= 0.0) {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "until must be a time in seconds, at least 0; got {t}"
                )));
            }
            end = ((t / self.sim.dt_s()).round() as u64).max(now);
        }
        if let Some(n) = steps {
            end = end.min(now.saturating_add(n));
        }
        Ok(end)
    }
}

/// Writes `line` to Python's `sys.stderr` (where a notebook shows it) and flushes.
fn progress_line(py: Python<'_>, line: &str) -> PyResult<()> {
    let err = py.import("sys")?.getattr("stderr")?;
    err.call_method1("write", (line,))?;
    err.call_method0("flush")?;
    Ok(())
}

#[pymethods]
impl PySimulation {
    #[new]
    #[pyo3(signature = (scene, threads = None, force = false))]
    fn py_new(
        py: Python<'_>,
        scene: PyRef<'_, PyScene>,
        threads: Option<usize>,
        force: bool,
    ) -> PyResult<Self> {
        let (s, file) = (scene.scene.clone(), scene.file.clone());
        drop(scene);
        let report = py.detach(|| ebullition::commands::machine_report(&s, None, 0));
        let errors: Vec<String> = report
            .findings
            .iter()
            .filter(|f| f.severity == Severity::Error)
            .map(|f| format!("[{}] {}", f.code, f.message))
            .collect();
        if report.has("memory-exceeds") || (!errors.is_empty() && !force) {
            let hint = if report.has("memory-exceeds") {
                "force=True does not override a resource refusal"
            } else {
                "fix the scene, or build it anyway with force=True"
            };
            return Err(simulation_error(
                py,
                &file,
                &ebullition_coupling::SimulationError::Setup {
                    what: format!(
                        "`check` of {file} has error findings: {}; {hint}",
                        errors.join("; ")
                    ),
                },
            ));
        }
        let (pool, threads) = Self::pool(threads)?;
        let sim = py
            .detach(|| pool.install(|| Simulation::from_scene(&s)))
            .map_err(|e| simulation_error(py, &file, &e))?;
        Ok(PySimulation {
            sim,
            scene: s,
            scene_file: file,
            pool,
            threads,
        })
    }

    /// Advances `n` fluid steps (default 1).
    ///
    /// Raises `DivergedError` if the run diverges (its `step` is the one that failed, one past
    /// `step_count`; the state is what that step left), `KeyboardInterrupt` on Ctrl-C (the
    /// state is that of the last finished step, and stepping on continues the run exactly).
    #[pyo3(signature = (n = 1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<()> {
        let end = self.sim.step_count().saturating_add(n);
        self.step_to(py, end)
    }

    /// Steps to the simulated time `until` (s; rounded to the nearest step), or to the scene's
    /// `run.end_time` when `until` is None; `steps` caps the steps this call takes. With
    /// `progress=True`, a line on `sys.stderr` shows the step, the time and the ETA.
    #[pyo3(signature = (until = None, steps = None, progress = false))]
    fn run(
        &mut self,
        py: Python<'_>,
        until: Option<f64>,
        steps: Option<u64>,
        progress: bool,
    ) -> PyResult<()> {
        let end = self.end_step(until, steps)?;
        if !progress {
            return self.step_to(py, end);
        }
        let (start, t0) = (self.sim.step_count(), Instant::now());
        let mut chunk = 1u64;
        let mut shown = t0;
        loop {
            let now = self.sim.step_count();
            let done = now >= end;
            if done || shown.elapsed() >= PROGRESS_EVERY || now == start {
                let (taken, total) = ((now - start) as f64, (end - start) as f64);
                let percent = if total > 0.0 {
                    100.0 * taken / total
                } else {
                    100.0
                };
                let elapsed = t0.elapsed().as_secs_f64();
                let eta = if taken > 0.0 {
                    format!("{:.0} s", elapsed * (total - taken) / taken)
                } else {
                    "—".to_string()
                };
                progress_line(
                    py,
                    &format!(
                        "\rstep {now}/{end} ({percent:.1} %), t = {:.4} s, elapsed {elapsed:.0} s, ETA {eta} ",
                        self.sim.time_s()
                    ),
                )?;
                shown = Instant::now();
            }
            if done {
                return progress_line(py, "\n");
            }
            let n = chunk.min(end - now);
            let c0 = Instant::now();
            self.step_to(py, now + n)?;
            let wall = c0.elapsed().as_secs_f64().max(1e-9);
            chunk = ((n as f64 * CHUNK_WALL_S / wall) as u64).clamp(1, 1 << 20);
        }
    }

    /// Writes a checkpoint of the current state to `path`, atomically: the command line's
    /// format, which `Simulation.resume` and `ebullition run --resume` continue bit for bit.
    fn checkpoint(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let text = scene::to_toml_with_units(&self.scene);
        let bytes = Checkpoint::encode(&self.sim, &text);
        ebullition_io::output::write_atomically(&path, &bytes)
            .map_err(|e| checkpoint_error(py, &path.display().to_string(), e.to_string()))
    }

    /// The simulation saved in the checkpoint at `path` (by `checkpoint` or by `ebullition
    /// run`), on `threads` threads: it steps on exactly as the saved one would have.
    ///
    /// Raises `CheckpointError` for a file that is missing, damaged or of another version,
    /// `SceneError` for a scene inside it that does not validate.
    #[staticmethod]
    #[pyo3(signature = (path, threads = None))]
    fn resume(py: Python<'_>, path: PathBuf, threads: Option<usize>) -> PyResult<Self> {
        let file = path.display().to_string();
        let (scene, ck) = ebullition_io::state::read_checkpoint(&path)
            .map_err(|e| resume_error(py, &file, &e))?;
        let (pool, threads) = Self::pool(threads)?;
        let sim = ck
            .restore(&scene)
            .map_err(|e| restore_error(py, &file, &e))?;
        Ok(PySimulation {
            sim,
            scene,
            scene_file: format!("{file} (its scene)"),
            pool,
            threads,
        })
    }

    /// The fluid steps taken since the start of the run.
    #[getter]
    fn step_count(&self) -> u64 {
        self.sim.step_count()
    }

    /// The simulated time (s).
    #[getter]
    fn time(&self) -> f64 {
        self.sim.time_s()
    }

    /// The fluid time step Δt (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.sim.dt_s()
    }

    /// The threads it steps on.
    #[getter]
    fn threads(&self) -> usize {
        self.threads
    }

    /// A copy of the scene it runs.
    #[getter]
    fn scene(&self) -> PyScene {
        PyScene {
            scene: self.scene.clone(),
            file: self.scene_file.clone(),
        }
    }

    /// The lattice's shape `(ny, nx)`, or None without a fluid.
    #[getter]
    fn shape(&self) -> Option<(usize, usize)> {
        self.sim.composition().lattice.map(|(nx, ny)| (ny, nx))
    }

    /// The lattice spacing h (m).
    #[getter]
    fn spacing(&self) -> f64 {
        self.sim.units().h_si
    }

    /// The cell centres' x, (i + ½) h (m), shape (nx,); None without a fluid.
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.centres(py, |(nx, _)| nx)
    }

    /// The cell centres' y, (j + ½) h (m), shape (ny,); None without a fluid.
    #[getter]
    fn y<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.centres(py, |(_, ny)| ny)
    }

    /// The fluid's density, (ny, nx), kg/m³; None without a fluid.
    #[getter]
    fn density<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        Ok(data::fluid(py, &self.sim)?.map(|[d, _, _]| d))
    }

    /// The fluid's velocity, (ny, nx, 2), m/s: `[..., 0]` is u_x, `[..., 1]` u_y (with the
    /// half-force shift of the forcing). None without a fluid.
    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        Ok(data::fluid(py, &self.sim)?.map(|[_, v, _]| v))
    }

    /// The lattice's dynamic pressure (ρ − ρ_f) c_s², (ny, nx), Pa: the pressure less its
    /// hydrostatic part (the lattice carries no gravity), as the frames' `pressure`. None
    /// without a fluid.
    #[getter]
    fn pressure<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        Ok(data::fluid(py, &self.sim)?.map(|[_, _, p]| p))
    }

    /// The fraction of each cell covered by the grains at their hydraulic radius κR (and rigid
    /// disks on partially saturated cells), (ny, nx), in [0, 1]: with `coupling.grains =
    /// "psm"` the cover the fluid's collision uses, with `"ibm"` the same disks' geometric
    /// cover. None without a fluid or without grains.
    #[getter]
    fn solid_fraction<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        data::solid_fraction(py, &self.sim)
    }

    /// Every fluid field at once (one moments pass): a dict with `density`, `velocity`,
    /// `pressure` and `solid_fraction` (None where `solid_fraction` is), or None without a
    /// fluid.
    fn fields<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some([d, v, p]) = data::fluid(py, &self.sim)? else {
            return Ok(None);
        };
        let out = PyDict::new(py);
        out.set_item("density", d)?;
        out.set_item("velocity", v)?;
        out.set_item("pressure", p)?;
        out.set_item("solid_fraction", data::solid_fraction(py, &self.sim)?)?;
        Ok(Some(out))
    }

    /// The bubbles now, as `bubbles.csv` has them: a dict of arrays keyed `t`, `step`, `id`,
    /// `x`, `y` (m), `vx`, `vy` (m/s), `radius` (m), `fx_hydro`, `fy_hydro` (N per disk of
    /// thickness b), one entry per bubble. The values are the CSV's, bit for bit.
    fn bubbles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        data::bubbles(py, &self.sim)
    }

    /// The grains now, as `grains.csv` has them: `t`, `step`, `id`, `x`, `y` (m), `vx`, `vy`
    /// (m/s), `omega` (rad/s), `radius` (m), `fx`, `fy` (N), `torque` (N·m), `contacts`.
    fn grains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        data::grains(py, &self.sim)
    }

    /// Every bond, intact or broken, as the bond frames have them: `i`, `j` (grain ids), `x`,
    /// `y` (the midpoint, m), `normal_force`, `tangential_force` (N), `damage` (0 to 1),
    /// `broken` (0 or 1).
    fn bonds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        data::bonds(py, &self.sim)
    }

    /// The bonds broken since the start, as `bonds_broken.csv` has them: `t`, `step`, `i`,
    /// `j`, `x`, `y` (m), `mode` (`"tension"` or `"shear"`).
    fn broken_bonds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        data::broken_bonds(py, &self.sim)
    }

    /// A hash of the whole state (populations, bodies, counters): equal hashes mean the same
    /// bits, which is how a resumed run is checked against an uninterrupted one.
    fn state_hash(&self) -> u64 {
        self.sim.state_hash()
    }

    fn __repr__(&self) -> String {
        format!(
            "Simulation({:?}, step {}, t = {:.6e} s, {} threads)",
            self.scene.name,
            self.sim.step_count(),
            self.sim.time_s(),
            self.threads
        )
    }
}
