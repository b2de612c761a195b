//! The Python package `ebullition`: scenes, stepping and the fields as numpy arrays, for the
//! researchers who analyse their runs in Python.
//!
//! This crate is the extension module `ebullition._core`, built with PyO3 for the stable ABI
//! (abi3, CPython 3.9 and later: one wheel serves every version). `pip install ./crates/python`
//! builds and installs it with maturin; the Python files of the package are under
//! `crates/python/python/ebullition/`. The package is a thin front end over the same libraries
//! as the command line: scenes are read and validated by `ebullition_io::scene` (the same
//! file:line:key messages, raised as `ebullition.SceneError`), `Scene.check()` is `ebullition
//! check`'s report, the rows of `bubbles()` and `grains()` are those `ebullition run` writes
//! (`ebullition_io::state`), checkpoints are the command line's, and `read_frame` reads the
//! binary ParaView frames `run` writes with `ebullition_io::output::vtk::decode`.
//!
//! ```python
//! import ebullition as eb
//!
//! scene = eb.Scene.preset("tube-fast")
//! scene["run.snapshot_times"] = []
//! scene["run.end_time"] = 0.01          # validated at once: a bad value raises SceneError
//! sim = eb.Simulation(scene, threads=2)
//! sim.run(until=0.005)                  # the GIL is released; Ctrl-C raises KeyboardInterrupt
//! u = sim.velocity                      # (ny, nx, 2) numpy array, m/s
//! b = sim.bubbles()                     # {"t": …, "step": …, "id": …, "x": …, …} as bubbles.csv
//! sim.checkpoint("tube.ckpt")           # ebullition run --resume tube.ckpt continues it
//! ```
//!
//! The guide's page `docs/python.md` walks through the API; `help(ebullition)` and
//! `help(ebullition.Simulation)` give the reference.

mod data;
mod errors;
mod frames;
mod scene;
mod simulation;
mod tables;

use pyo3::prelude::*;

/// The extension module `ebullition._core` (the package `ebullition` re-exports it).
#[pymodule]
#[pyo3(name = "_core")]
fn core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<scene::PyScene>()?;
    m.add_class::<simulation::PySimulation>()?;
    m.add_function(wrap_pyfunction!(scene::presets_list, m)?)?;
    m.add_function(wrap_pyfunction!(frames::read_frame, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
