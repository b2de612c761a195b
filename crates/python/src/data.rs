//! A simulation's current state as numpy arrays: the fluid's fields on the lattice and the
//! bodies' columns, keyed as the CSV files name them.

use ebullition_coupling::Simulation;
use ebullition_io::state;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// `values` (index `i + nx j`) as a numpy array of shape `shape` (`(ny, nx)` or
/// `(ny, nx, 2)`), owning the vector: no copy.
pub(crate) fn grid<'py>(
    py: Python<'py>,
    values: Vec<f64>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, values).reshape(shape)?.into_any())
}

/// The fluid's fields of `sim` as `(density, velocity, pressure)`: (ny, nx) kg/m³,
/// (ny, nx, 2) m/s and (ny, nx) Pa. One moments pass; `None` without a fluid.
pub(crate) fn fluid<'py>(
    py: Python<'py>,
    sim: &Simulation,
) -> PyResult<Option<[Bound<'py, PyAny>; 3]>> {
    let Some(f) = sim.fluid_fields() else {
        return Ok(None);
    };
    let (nx, ny) = (f.nx, f.ny);
    let pressure = sim.dynamic_pressure(&f);
    let mut velocity = Vec::with_capacity(2 * nx * ny);
    for (a, b) in f.ux.iter().zip(&f.uy) {
        velocity.extend([*a, *b]);
    }
    Ok(Some([
        grid(py, f.density, &[ny, nx])?,
        grid(py, velocity, &[ny, nx, 2])?,
        grid(py, pressure, &[ny, nx])?,
    ]))
}

/// The cover of grains (at κR) and rigid disks on partially saturated cells, (ny, nx) in
/// [0, 1]; `None` without a fluid or without such bodies.
pub(crate) fn solid_fraction<'py>(
    py: Python<'py>,
    sim: &Simulation,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let c = sim.composition();
    let (Some((nx, ny)), true) = (c.lattice, c.grains > 0 || c.rigid_disks > 0) else {
        return Ok(None);
    };
    match sim.solid_fraction_field() {
        Some(v) => Ok(Some(grid(py, v, &[ny, nx])?)),
        None => Ok(None),
    }
}

/// A dict of columns: `(name, values)` as numpy arrays of f64 or i64.
enum Column {
    F(&'static str, Vec<f64>),
    I(&'static str, Vec<i64>),
}

fn columns<'py>(py: Python<'py>, cols: Vec<Column>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for c in cols {
        match c {
            Column::F(name, v) => d.set_item(name, PyArray1::from_vec(py, v))?,
            Column::I(name, v) => d.set_item(name, PyArray1::from_vec(py, v))?,
        }
    }
    Ok(d)
}

/// A column of `rows` as f64 values.
fn f<R>(name: &'static str, rows: &[R], get: impl Fn(&R) -> f64) -> Column {
    Column::F(name, rows.iter().map(get).collect())
}

/// A column of `rows` as i64 values (the CSV's integers: steps, ids, counts).
fn i<R>(name: &'static str, rows: &[R], get: impl Fn(&R) -> u64) -> Column {
    Column::I(name, rows.iter().map(|r| get(r) as i64).collect())
}

/// `bubbles.csv`'s columns at the current step, one entry per bubble.
pub(crate) fn bubbles<'py>(py: Python<'py>, sim: &Simulation) -> PyResult<Bound<'py, PyDict>> {
    let r = state::bubble_rows(sim);
    columns(
        py,
        vec![
            f("t", &r, |b| b.t),
            i("step", &r, |b| b.step),
            i("id", &r, |b| b.id),
            f("x", &r, |b| b.x),
            f("y", &r, |b| b.y),
            f("vx", &r, |b| b.vx),
            f("vy", &r, |b| b.vy),
            f("radius", &r, |b| b.radius),
            f("fx_hydro", &r, |b| b.fx_hydro),
            f("fy_hydro", &r, |b| b.fy_hydro),
        ],
    )
}

/// `grains.csv`'s columns at the current step, one entry per grain.
pub(crate) fn grains<'py>(py: Python<'py>, sim: &Simulation) -> PyResult<Bound<'py, PyDict>> {
    let r = state::grain_rows(sim);
    columns(
        py,
        vec![
            f("t", &r, |g| g.t),
            i("step", &r, |g| g.step),
            i("id", &r, |g| g.id),
            f("x", &r, |g| g.x),
            f("y", &r, |g| g.y),
            f("vx", &r, |g| g.vx),
            f("vy", &r, |g| g.vy),
            f("omega", &r, |g| g.omega),
            f("radius", &r, |g| g.radius),
            f("fx", &r, |g| g.fx),
            f("fy", &r, |g| g.fy),
            f("torque", &r, |g| g.torque),
            i("contacts", &r, |g| g.contacts),
        ],
    )
}

/// Every bond, intact or broken, one entry per bond in canonical order: the columns of the
/// bond frames (`i`, `j`, `normal_force` N, `tangential_force` N, `damage` 0 to 1, `broken` 0
/// or 1) and the bond's midpoint `x`, `y` (m).
pub(crate) fn bonds<'py>(py: Python<'py>, sim: &Simulation) -> PyResult<Bound<'py, PyDict>> {
    let r = sim.bond_records();
    let g = sim.grain_records();
    let mid = |a: usize, b: usize, pick: fn(&ebullition_coupling::GrainRecord) -> f64| {
        0.5 * (pick(&g[a]) + pick(&g[b]))
    };
    columns(
        py,
        vec![
            i("i", &r, |b| b.i as u64),
            i("j", &r, |b| b.j as u64),
            f("x", &r, |b| mid(b.i, b.j, |g| g.x)),
            f("y", &r, |b| mid(b.i, b.j, |g| g.y)),
            f("normal_force", &r, |b| b.normal_force),
            f("tangential_force", &r, |b| b.tangential_force),
            f("damage", &r, |b| b.damage),
            i("broken", &r, |b| u64::from(b.broken)),
        ],
    )
}

/// `bonds_broken.csv`'s columns: every bond broken since the start, in the order they broke
/// (`mode` as an array of the strings `tension` and `shear`).
pub(crate) fn broken_bonds<'py>(py: Python<'py>, sim: &Simulation) -> PyResult<Bound<'py, PyDict>> {
    let r = state::broken_bond_rows(sim, 0);
    let d = columns(
        py,
        vec![
            f("t", &r, |b| b.t),
            i("step", &r, |b| b.step),
            i("i", &r, |b| b.i),
            i("j", &r, |b| b.j),
            f("x", &r, |b| b.x),
            f("y", &r, |b| b.y),
        ],
    )?;
    let modes = PyList::new(py, r.iter().map(|b| b.mode.as_str()))?;
    let numpy = py.import("numpy")?;
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", "U7")?;
    d.set_item(
        "mode",
        numpy.getattr("array")?.call((modes,), Some(&kwargs))?,
    )?;
    Ok(d)
}
