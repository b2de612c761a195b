//! `ebullition.Scene`: a validated scene, read from a preset, a file, TOML text or a dict, and
//! changed key by key with the command line's validation.

use crate::errors::{scene_error, scene_key_error};
use crate::tables;
use ebullition_io::scene::{self, Scene, presets};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;

/// A scene: one simulation's description in SI units, validated as `ebullition check` and
/// `ebullition run` validate it.
///
/// Make one with `Scene.preset(name)`, `Scene.from_file(path)`, `Scene.from_toml(text)` or
/// `Scene.from_dict(d)`. Read and change its keys by their dotted paths, the form scene errors
/// name them in: `scene["lattice.tau"]`, `scene["bubble[1].radius"] = 2e-3`. A change is
/// validated at once: a value out of its domain raises `SceneError` naming the key, and the
/// scene keeps its old value. `scene.to_dict()` gives the whole scene as nested dicts and lists
/// (every key the scene file can hold, defaults included), and `Scene.from_dict` takes it back.
/// `scene.check()` gives `ebullition check`'s derived quantities and findings.
#[pyclass(name = "Scene", module = "ebullition")]
#[derive(Clone)]
pub struct PyScene {
    /// The validated scene.
    pub(crate) scene: Scene,
    /// Where it came from, for messages (a preset's name, a path, `<toml>`, `<dict>`).
    pub(crate) file: String,
}

impl PyScene {
    /// The scene as a TOML table.
    fn table(&self) -> toml::Table {
        scene::to_toml(&self.scene)
            .parse()
            .expect("a scene's own TOML parses")
    }

    /// Parses `table` as the scene from `file`; the error names the key (and a line of the
    /// generated text is meaningless for a dict, so it is dropped).
    fn from_table(py: Python<'_>, table: &toml::Table, file: &str) -> PyResult<Self> {
        let text =
            toml::to_string(table).map_err(|e| scene_key_error(py, file, "", &e.to_string()))?;
        scene::parse(&text, file)
            .map(|scene| PyScene {
                scene,
                file: file.to_string(),
            })
            .map_err(|mut e| {
                e.line = None;
                scene_error(py, &e)
            })
    }
}

#[pymethods]
impl PyScene {
    /// The built-in scene `name` (`ebullition.presets()` lists them).
    ///
    /// Raises `SceneError` for a name that is not a preset.
    #[staticmethod]
    fn preset(py: Python<'_>, name: &str) -> PyResult<Self> {
        let Some(p) = presets::find(name) else {
            let names: Vec<&str> = presets::PRESETS.iter().map(|p| p.name).collect();
            return Err(scene_key_error(
                py,
                name,
                "",
                &format!("no preset of that name; presets: {}", names.join(", ")),
            ));
        };
        scene::parse(p.toml, p.name)
            .map(|scene| PyScene {
                scene,
                file: p.name.to_string(),
            })
            .map_err(|e| scene_error(py, &e))
    }

    /// The scene in the TOML file at `path` (str or path-like).
    ///
    /// Raises `SceneError` with the file, the line and the key: a misspelt or unknown key, a
    /// wrong type, a missing key, a value outside its domain, a TOML syntax error, a file that
    /// is missing, not UTF-8 or over 1 MiB.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let file = path.display().to_string();
        scene::read(&path)
            .map(|scene| PyScene { scene, file })
            .map_err(|e| scene_error(py, &e))
    }

    /// The scene in the TOML `text`; `name` names it in errors (default `<toml>`).
    ///
    /// Raises `SceneError` with the line and the key, as `from_file`.
    #[staticmethod]
    #[pyo3(signature = (text, name = "<toml>"))]
    fn from_toml(py: Python<'_>, text: &str, name: &str) -> PyResult<Self> {
        scene::parse(text, name)
            .map(|scene| PyScene {
                scene,
                file: name.to_string(),
            })
            .map_err(|e| scene_error(py, &e))
    }

    /// The scene in the nested dict `d` (as `to_dict` gives it; `None` values are left out, so
    /// they take the key's default); `name` names it in errors (default `<dict>`).
    ///
    /// Raises `SceneError` with the key (no line: a dict has none).
    #[staticmethod]
    #[pyo3(signature = (d, name = "<dict>"))]
    fn from_dict(py: Python<'_>, d: &Bound<'_, PyDict>, name: &str) -> PyResult<Self> {
        match tables::from_py(d.as_any(), "") {
            Ok(Some(toml::Value::Table(t))) => Self::from_table(py, &t, name),
            Ok(_) => Err(scene_key_error(py, name, "", "a scene is a dict")),
            Err(reason) => Err(scene_key_error(py, name, "", &reason)),
        }
    }

    /// The scene as nested dicts and lists: every key a scene file can hold, defaults
    /// included, in SI units (the units are in `ebullition scenes show` and the guide's scene
    /// reference).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        tables::table_to_py(py, &self.table())
    }

    /// The scene as TOML text, each value commented with its unit (as `run` writes
    /// `scene.toml`).
    fn to_toml(&self) -> String {
        scene::to_toml_with_units(&self.scene)
    }

    /// The value at the dotted key path `key` (`"lattice.tau"`, `"bubble[0].radius"`), or
    /// `default` where the scene does not hold it.
    #[pyo3(signature = (key, default = None))]
    fn get<'py>(
        &self,
        py: Python<'py>,
        key: &str,
        default: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        match tables::get(&self.table(), key) {
            Ok(Some(v)) => tables::to_py(py, v),
            Ok(None) => Ok(default.unwrap_or_else(|| py.None().into_bound(py))),
            Err(reason) => Err(scene_key_error(py, &self.file, key, &reason)),
        }
    }

    /// `scene[key]`: the value at the dotted key path; `KeyError` where the scene does not
    /// hold it.
    fn __getitem__<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        match tables::get(&self.table(), key) {
            Ok(Some(v)) => tables::to_py(py, v),
            Ok(None) => Err(pyo3::exceptions::PyKeyError::new_err(key.to_string())),
            Err(reason) => Err(scene_key_error(py, &self.file, key, &reason)),
        }
    }

    /// `scene[key] = value`: sets the dotted key path and validates the scene; on
    /// `SceneError` the scene is unchanged. `None` removes the key (its default applies).
    fn __setitem__(&mut self, py: Python<'_>, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let v =
            tables::from_py(value, key).map_err(|r| scene_key_error(py, &self.file, key, &r))?;
        let mut t = self.table();
        tables::set(&mut t, key, v).map_err(|r| scene_key_error(py, &self.file, key, &r))?;
        *self = Self::from_table(py, &t, &self.file)?;
        Ok(())
    }

    /// `del scene[key]`: removes the key (its default applies), validated as `__setitem__`.
    fn __delitem__(&mut self, py: Python<'_>, key: &str) -> PyResult<()> {
        let mut t = self.table();
        tables::set(&mut t, key, None).map_err(|r| scene_key_error(py, &self.file, key, &r))?;
        *self = Self::from_table(py, &t, &self.file)?;
        Ok(())
    }

    /// A copy that changes independently of this scene.
    fn copy(&self) -> Self {
        self.clone()
    }

    /// `ebullition check`'s report as a dict, the same as `check --json`: `scene`, `derived`
    /// (τ, Mach, memory, time estimates, …), `findings` (a list of dicts with `code`,
    /// `severity` and `message`) and `estimate_source`.
    ///
    /// `trial_steps` steps of the scene are timed on one thread first when above 0 (the
    /// command line's default is 1000; a trial takes up to about a second). `max_memory`
    /// (bytes) caps the memory a run may use, as `--max-memory` does.
    #[pyo3(signature = (trial_steps = 0, max_memory = None))]
    fn check<'py>(
        &self,
        py: Python<'py>,
        trial_steps: u64,
        max_memory: Option<u64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let scene = &self.scene;
        let report =
            py.detach(|| ebullition::commands::machine_report(scene, max_memory, trial_steps));
        let json = serde_json::to_string(&report).expect("a report serialises");
        py.import("json")?.call_method1("loads", (json,))
    }

    /// The scene's name (`name` key).
    #[getter]
    fn name(&self) -> String {
        self.scene.name.clone()
    }

    /// The scene's one-line description (`description` key).
    #[getter]
    fn description(&self) -> String {
        self.scene.description.clone()
    }

    /// Where the scene came from: a preset's name, a path, `<toml>` or `<dict>`.
    #[getter]
    fn source(&self) -> String {
        self.file.clone()
    }

    /// The fluid time step Δt (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.scene.dt()
    }

    /// The fluid steps to `run.end_time`.
    #[getter]
    fn steps(&self) -> u64 {
        self.scene.steps()
    }

    /// The simulated time the scene runs to, `run.end_time` (s).
    #[getter]
    fn end_time(&self) -> f64 {
        self.scene.run.end_time
    }

    fn __repr__(&self) -> String {
        format!(
            "Scene({:?}, from {:?}: {} steps of {:.4e} s)",
            self.scene.name,
            self.file,
            self.scene.steps(),
            self.scene.dt()
        )
    }

    fn __eq__(&self, other: &Self) -> bool {
        scene::to_toml(&self.scene) == scene::to_toml(&other.scene)
    }
}

/// The built-in scenes: a list of dicts with `name` and `description`, in the order
/// `ebullition scenes` lists them.
#[pyfunction]
pub fn presets_list(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    let items = presets::PRESETS
        .iter()
        .map(|p| {
            let d = PyDict::new(py);
            d.set_item("name", p.name)?;
            let description = scene::parse(p.toml, p.name)
                .map(|s| s.description)
                .unwrap_or_default();
            d.set_item("description", description)?;
            Ok(d)
        })
        .collect::<PyResult<Vec<_>>>()?;
    PyList::new(py, items)
}
