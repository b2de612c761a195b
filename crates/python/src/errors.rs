//! The Rust errors as the exceptions of `ebullition.errors` (defined in Python, so that they
//! carry their fields as attributes and document themselves with `help()`).

use ebullition_coupling::SimulationError;
use ebullition_coupling::checkpoint::CheckpointError;
use ebullition_io::scene::SceneError;
use ebullition_io::state::ResumeError;
use pyo3::prelude::*;

/// An instance of `ebullition.errors.NAME` made with `args`, as the error to raise.
fn raise<'py>(py: Python<'py>, name: &str, args: impl pyo3::call::PyCallArgs<'py>) -> PyErr {
    let made = py
        .import("ebullition.errors")
        .and_then(|m| m.getattr(name))
        .and_then(|cls| cls.call1(args));
    match made {
        Ok(exc) => PyErr::from_value(exc),
        Err(e) => e,
    }
}

/// `SceneError(message, file, line, key, reason)`.
pub(crate) fn scene_error(py: Python<'_>, e: &SceneError) -> PyErr {
    raise(
        py,
        "SceneError",
        (
            e.to_string(),
            e.file.clone(),
            e.line,
            e.key.clone(),
            e.message.clone(),
        ),
    )
}

/// A scene error at `key` of the scene `file`, without a line.
pub(crate) fn scene_key_error(py: Python<'_>, file: &str, key: &str, reason: &str) -> PyErr {
    scene_error(
        py,
        &SceneError {
            file: file.into(),
            line: None,
            key: key.into(),
            message: reason.into(),
        },
    )
}

/// `CheckpointError(message, file)`.
pub(crate) fn checkpoint_error(py: Python<'_>, file: &str, message: String) -> PyErr {
    raise(py, "CheckpointError", (message, file.to_string()))
}

/// A checkpoint that could not be resumed from: its scene's error as a `SceneError`, the rest
/// as a `CheckpointError`.
pub(crate) fn resume_error(py: Python<'_>, file: &str, e: &ResumeError) -> PyErr {
    match e {
        ResumeError::Scene(s) => scene_error(py, s),
        ResumeError::Checkpoint(c) => checkpoint_error(py, file, c.to_string()),
    }
}

/// A checkpoint's own error.
pub(crate) fn restore_error(py: Python<'_>, file: &str, e: &CheckpointError) -> PyErr {
    checkpoint_error(py, file, e.to_string())
}

/// A simulation's error: `DivergedError` with its step, time, place and cause; `SceneError`
/// for a key of `scene_file` out of its domain; `SimulationError` for the rest.
pub(crate) fn simulation_error(py: Python<'_>, scene_file: &str, e: &SimulationError) -> PyErr {
    match e {
        SimulationError::Scene { key, message } => scene_key_error(py, scene_file, key, message),
        SimulationError::Diverged {
            step,
            time_s,
            place,
            quantity,
            cause,
        } => raise(
            py,
            "DivergedError",
            (
                e.to_string(),
                *step,
                *time_s,
                place.to_string(),
                place.cell(),
                place.position(),
                quantity.clone(),
                cause.clone(),
            ),
        ),
        other => raise(py, "SimulationError", (other.to_string(),)),
    }
}
