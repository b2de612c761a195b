//! `ebullition.read_frame`: a binary ParaView frame that `ebullition run` wrote, as numpy
//! arrays, without VTK installed.

use crate::data::grid;
use ebullition_io::output::vtk::{self, DecodedValues};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// The cells `(nx, ny)` of an `<ImageData WholeExtent="0 nx 0 ny 0 0">` head, if it is one.
fn image_cells(head: &str) -> Option<(usize, usize)> {
    let tag = head.split("<ImageData ").nth(1)?.split('>').next()?;
    let extent = tag.split("WholeExtent=\"").nth(1)?.split('"').next()?;
    let v: Vec<usize> = extent
        .split_whitespace()
        .map(str::parse)
        .collect::<Result<_, _>>()
        .ok()?;
    match v[..] {
        [0, nx, 0, ny, 0, 0] => Some((nx, ny)),
        _ => None,
    }
}

/// A frame `run` wrote (`fluid_STEP.vti`, `grains_STEP.vtp`, `bonds_STEP.vtp`,
/// `bubbles_STEP.vtp`, binary), as a dict:
///
/// - `arrays`: every named array as numpy (float64, or int64 for integer arrays). On a fluid
///   frame (`.vti`) a cell array has the lattice's shape, (ny, nx) or (ny, nx, 3) for vectors
///   (z = 0), as `Simulation.density` and `Simulation.velocity` have it; on the others,
///   (n,) or (n, components), one entry per grain, bond or bubble, and `points` (n, 3) their
///   coordinates (m).
/// - `units`: each array's unit (`"kg/m^3"`, `"m/s"`, `"Pa"`, …), where the frame names one.
/// - `time`: the frame's simulated time (s), or None.
/// - `kind`: `"ImageData"` or `"PolyData"`.
///
/// Raises `OSError` for a file that cannot be read, `ValueError` for one this package did not
/// write (a text frame included).
#[pyfunction]
pub fn read_frame(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyDict>> {
    let shown = path.display().to_string();
    let bytes = std::fs::read(&path).map_err(|e| PyOSError::new_err(format!("{shown}: {e}")))?;
    let decoded =
        vtk::decode(&bytes).map_err(|e| PyValueError::new_err(format!("{shown}: {e}")))?;
    let cells = image_cells(&decoded.head);
    let (arrays, units) = (PyDict::new(py), PyDict::new(py));
    let mut time = None;
    for a in &decoded.arrays {
        let comps: usize = a
            .attr("NumberOfComponents")
            .and_then(|c| c.parse().ok())
            .unwrap_or(1);
        let name = match a.name() {
            "" => "points",
            n => n,
        };
        if name == "TimeValue" {
            time = a.values.to_f64().first().copied();
            continue;
        }
        let len = match &a.values {
            DecodedValues::F64(v) => v.len(),
            DecodedValues::F32(v) => v.len(),
            DecodedValues::I64(v) => v.len(),
        };
        let shape: Vec<usize> = match cells {
            Some((nx, ny)) if len == nx * ny * comps && name != "points" => {
                if comps == 1 {
                    vec![ny, nx]
                } else {
                    vec![ny, nx, comps]
                }
            }
            _ if comps == 1 => vec![len],
            _ => vec![len / comps.max(1), comps],
        };
        let value = match &a.values {
            DecodedValues::I64(v) => PyArray1::from_vec(py, v.clone()).reshape(shape)?.into_any(),
            other => grid(py, other.to_f64(), &shape)?,
        };
        arrays.set_item(name, value)?;
        if let Some(unit) = a.attr("Units") {
            units.set_item(name, unit)?;
        }
    }
    let out = PyDict::new(py);
    out.set_item("arrays", arrays)?;
    out.set_item("units", units)?;
    out.set_item("time", time)?;
    out.set_item(
        "kind",
        if cells.is_some() {
            "ImageData"
        } else {
            "PolyData"
        },
    )?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::image_cells;

    #[test]
    fn image_cells_come_from_the_whole_extent() {
        let head =
            r#"<VTKFile type="ImageData"><ImageData WholeExtent="0 150 0 300 0 0" Origin="0 0 0">"#;
        assert_eq!(image_cells(head), Some((150, 300)));
        assert_eq!(image_cells(r#"<PolyData><Piece NumberOfPoints="3">"#), None);
        assert_eq!(
            image_cells(r#"<ImageData WholeExtent="0 4 0 3 0 2">"#),
            None
        );
    }
}
