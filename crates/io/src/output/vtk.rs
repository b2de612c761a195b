//! VTK XML files for ParaView: the fluid as image data (`.vti`), grains, bubbles and bonds as
//! poly data (`.vtp`), and a `.pvd` collection per series that maps each time to its frame.
//!
//! Open the `.pvd` files in ParaView (File → Open, `fluid.pvd`, `grains.pvd`, …) and play the
//! time series. SI units throughout, coordinates in metres from the domain's lower-left corner
//! (z = 0).
//!
//! Two encodings, chosen by [`VtkOptions`]:
//!
//! - [`Encoding::Ascii`] (the default, and what [`write_fluid_vti`] and the other
//!   option-less writers write): `format="ascii"` arrays, values in shortest round-trip form,
//!   readable and diffable, at the cost of size (about 20 bytes a value).
//! - [`Encoding::Binary`]: every array in one `<AppendedData encoding="raw">` section,
//!   little-endian, zlib-compressed in 32 KiB blocks (`compressor="vtkZLibDataCompressor"`,
//!   `header_type="UInt64"`), the layout VTK's own writers produce (see the block header in
//!   `encode.rs`). A developed 500² sand-fast frame (velocity, density) is 15.6 MB in ASCII,
//!   5.7 MB in binary f64 (2.7× smaller) and 2.8 MB in binary f32 (5.6× smaller).
//!
//! Floating-point arrays are written in the options' [`Precision`] (f64 or f32; integer arrays
//! stay Int64, the time stays Float64). Each floating-point array keeps its plain name
//! (`velocity`, `density`, …, as ParaView state files and scripts refer to them) and carries its
//! unit as the `Units` attribute of its `DataArray` (`Units="m/s"`); VTK's readers ignore
//! attributes they do not know. With [`VtkOptions::time`] set, each file also holds the time
//! (s) as the `TimeValue` field-data array, the one ParaView reads a dataset's time from.
//!
//! - Fluid ([`FluidFrame`], `.vti`): one VTK cell per lattice cell, `Origin` 0 and `Spacing`
//!   h (m), so cell (i, j) covers [i h, (i + 1) h] × [j h, (j + 1) h]; cell data `velocity`
//!   (m/s, 3 components with z = 0), `density` (kg/m³) and, when given, `pressure` (Pa);
//!   [`image_vti_with`] writes any list of [`FrameArray`]s instead (`run`'s `[output] fields`).
//! - Grains and bubbles (`.vtp`): one vertex per body at its centre, point data `radius` (m)
//!   and `region` (grains: 0 lower half, 1 upper half) and `index`, or `id` (bubbles), and
//!   with [`grains_vtp_extra`] more point arrays (velocity, force, …). In ParaView, a Glyph
//!   filter with a sphere source scaled by `radius` draws them as disks.
//! - Bonds (`.vtp`): one line per bond between the two grain centres, with
//!   [`bonds_vtp_extra`] cell arrays per bond (forces, damage).
//!
//! Every file is written with [`write_atomically`](super::write_atomically), and
//! [`PvdSeries::add`] rewrites the whole `.pvd` each time, so a killed run leaves valid files.
//! [`decode`] reads a binary frame back (its head and every array), for Rust code that
//! analyses a run's frames.
//!
//! ```
//! use ebullition_io::output::vtk::{self, FluidFrame, Precision, VtkOptions};
//! let (ux, uy, rho) = (vec![0.1; 6], vec![0.0; 6], vec![1000.0; 6]);
//! let frame = FluidFrame { nx: 3, ny: 2, h: 1e-3, ux: &ux, uy: &uy, density: &rho, pressure: None };
//! let bytes = vtk::fluid_vti_with(&frame, &VtkOptions::binary(Precision::F32).at(0.25));
//! assert!(bytes.starts_with(b"<?xml"));
//! let back = vtk::decode(&bytes).unwrap();
//! assert_eq!(back.array("density").unwrap().values.to_f64(), rho);
//! ```

mod encode;
mod pvd;
mod read;
#[cfg(test)]
mod tests;

pub use encode::BLOCK_SIZE;
use encode::Doc;
pub use pvd::PvdSeries;
pub use read::{DecodeError, Decoded, DecodedArray, DecodedValues, decode};

use super::csv::push_f64;
use super::{Bond, Bubble, Grain, OutputError, Region, write_file};
use std::fmt::Write as _;
use std::path::Path;

/// How the arrays of a VTK file are stored.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Encoding {
    /// `format="ascii"`: text, shortest round-trip values (about 20 bytes a value in f64).
    #[default]
    Ascii,
    /// Appended raw binary, zlib-compressed in [`BLOCK_SIZE`] blocks with `UInt64` headers
    /// (`compressor="vtkZLibDataCompressor"`).
    Binary,
}

/// The floating-point type of the arrays (velocity, density, pressure, radii, points).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Precision {
    /// `Float64`: the values exactly as computed.
    #[default]
    F64,
    /// `Float32`: each value rounded to the nearest f32 (relative error ≤ 2⁻²⁴ ≈ 6e-8).
    F32,
}

/// How a frame is written: encoding, precision, and the time stamped into the file.
///
/// The default is what the option-less writers ([`write_fluid_vti`], …) write: ASCII, f64, no
/// time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VtkOptions {
    /// Text or compressed binary.
    pub encoding: Encoding,
    /// Float64 or Float32 arrays.
    pub precision: Precision,
    /// The frame's time (s), written as the `TimeValue` field-data array; none when `None`.
    pub time: Option<f64>,
}

impl VtkOptions {
    /// Compressed binary in `precision`, no time.
    pub fn binary(precision: Precision) -> Self {
        VtkOptions {
            encoding: Encoding::Binary,
            precision,
            time: None,
        }
    }

    /// These options with the frame's time `t` (s).
    pub fn at(self, t: f64) -> Self {
        VtkOptions {
            time: Some(t),
            ..self
        }
    }
}

/// One frame of the fluid, SI units, per lattice cell (`nx * ny` values, index `i + nx * j`,
/// `j = 0` at the bottom).
#[derive(Clone, Copy, Debug)]
pub struct FluidFrame<'a> {
    /// Lattice cells along x.
    pub nx: usize,
    /// Lattice cells along y.
    pub ny: usize,
    /// Lattice spacing (m).
    pub h: f64,
    /// Velocity x (m/s).
    pub ux: &'a [f64],
    /// Velocity y (m/s).
    pub uy: &'a [f64],
    /// Density (kg/m³).
    pub density: &'a [f64],
    /// Pressure (Pa), if the caller has it (e.g. c_s² (ρ − ρ₀) converted to SI).
    pub pressure: Option<&'a [f64]>,
}

impl<'a> FluidFrame<'a> {
    /// The frame of a simulation's fluid read-out (no pressure).
    pub fn of(f: &'a ebullition_coupling::FluidFields) -> Self {
        FluidFrame {
            nx: f.nx,
            ny: f.ny,
            h: f.spacing,
            ux: &f.ux,
            uy: &f.uy,
            density: &f.density,
            pressure: None,
        }
    }
}

/// A float in shortest round-trip form.
fn num(v: f64) -> String {
    let mut s = String::new();
    push_f64(&mut s, v);
    s
}

/// The header of a `.pvd` collection.
fn header(kind: &str) -> String {
    format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"{kind}\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
    )
}

/// The ASCII bytes as text (the encoder writes only UTF-8 in ASCII mode).
fn text(bytes: Vec<u8>) -> String {
    String::from_utf8(bytes).expect("ASCII VTK is UTF-8")
}

/// The `.vti` text of a fluid frame (ASCII, f64, no time). Panics when a field does not hold
/// `nx * ny` values.
pub fn fluid_vti(f: &FluidFrame<'_>) -> String {
    text(fluid_vti_with(f, &VtkOptions::default()))
}

/// The `.vti` file of a fluid frame, written as `options` say: `velocity`, `density` and the
/// pressure when given ([`image_vti_with`]). Panics when a field does not hold `nx * ny` values.
pub fn fluid_vti_with(f: &FluidFrame<'_>, options: &VtkOptions) -> Vec<u8> {
    let mut arrays = vec![
        FrameArray::vectors("velocity", "m/s", f.ux, f.uy),
        FrameArray::scalars("density", "kg/m^3", f.density),
    ];
    if let Some(p) = f.pressure {
        arrays.push(FrameArray::scalars("pressure", "Pa", p));
    }
    image_vti_with(f.nx, f.ny, f.h, &arrays, options)
}

/// The values of one [`FrameArray`], one entry per cell or point.
#[derive(Clone, Copy, Debug)]
pub enum ArrayValues<'a> {
    /// A float each, in the options' precision.
    Scalars(&'a [f64]),
    /// A vector each, from its x and y components, written as 3 components with z = 0.
    Vectors(&'a [f64], &'a [f64]),
    /// An integer each (Int64, whatever the precision).
    Ints(&'a [i64]),
}

/// A named array of a frame: per cell of image data, per line of bonds (`CellData`) or per
/// vertex of bodies (`PointData`), with its unit as the `Units` attribute.
#[derive(Clone, Copy, Debug)]
pub struct FrameArray<'a> {
    /// The array's name (`velocity`, `force`, …).
    pub name: &'a str,
    /// Its unit (`m/s`, `N`, …); `None` for counts and flags.
    pub unit: Option<&'a str>,
    /// The values.
    pub values: ArrayValues<'a>,
}

impl<'a> FrameArray<'a> {
    /// A scalar array.
    pub fn scalars(name: &'a str, unit: &'a str, values: &'a [f64]) -> Self {
        let values = ArrayValues::Scalars(values);
        FrameArray {
            name,
            unit: Some(unit),
            values,
        }
    }

    /// A vector array of components `x` and `y` (z = 0).
    pub fn vectors(name: &'a str, unit: &'a str, x: &'a [f64], y: &'a [f64]) -> Self {
        let values = ArrayValues::Vectors(x, y);
        FrameArray {
            name,
            unit: Some(unit),
            values,
        }
    }

    /// An integer array without a unit.
    pub fn ints(name: &'a str, values: &'a [i64]) -> Self {
        let values = ArrayValues::Ints(values);
        FrameArray {
            name,
            unit: None,
            values,
        }
    }

    /// The number of tuples (cells or points).
    pub fn len(&self) -> usize {
        match self.values {
            ArrayValues::Scalars(v) => v.len(),
            ArrayValues::Vectors(x, y) => x.len().min(y.len()),
            ArrayValues::Ints(v) => v.len(),
        }
    }

    /// Whether it has no tuple.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn write(&self, doc: &mut Doc) {
        match self.values {
            ArrayValues::Scalars(v) => doc.floats(Some(self.name), self.unit, 1, v),
            ArrayValues::Vectors(x, y) => {
                let xyz: Vec<f64> = x.iter().zip(y).flat_map(|(&a, &b)| [a, b, 0.0]).collect();
                doc.floats(Some(self.name), self.unit, 3, &xyz);
            }
            ArrayValues::Ints(v) => doc.ints(self.name, v),
        }
    }
}

/// `<TAG Vectors="…" Scalars="…">` naming the first vector and scalar arrays, then the arrays
/// and `</TAG>`.
fn data_section(doc: &mut Doc, tag: &str, arrays: &[FrameArray<'_>]) {
    let mut open = format!("<{tag}");
    let first = |vector: bool| {
        arrays.iter().find(|a| match a.values {
            ArrayValues::Vectors(..) => vector,
            ArrayValues::Scalars(_) => !vector,
            ArrayValues::Ints(_) => false,
        })
    };
    for (key, found) in [("Vectors", first(true)), ("Scalars", first(false))] {
        if let Some(a) = found {
            let _ = write!(open, " {key}=\"{}\"", a.name);
        }
    }
    doc.push(&format!("{open}>\n"));
    arrays.iter().for_each(|a| a.write(doc));
    doc.push(&format!("</{tag}>\n"));
}

/// The `.vti` file of image data on `nx` × `ny` cells of spacing `h` (m) with these cell
/// arrays, written as `options` say. Panics when an array does not hold `nx * ny` tuples.
pub fn image_vti_with(
    nx: usize,
    ny: usize,
    h: f64,
    arrays: &[FrameArray<'_>],
    options: &VtkOptions,
) -> Vec<u8> {
    for a in arrays {
        assert_eq!(a.len(), nx * ny, "{} must hold nx * ny values", a.name);
    }
    let h = num(h);
    let extent = format!("0 {nx} 0 {ny} 0 0");
    let mut doc = Doc::new("ImageData", options);
    doc.push(&format!(
        "<ImageData WholeExtent=\"{extent}\" Origin=\"0 0 0\" Spacing=\"{h} {h} {h}\">\n"
    ));
    doc.time_field();
    doc.push(&format!("<Piece Extent=\"{extent}\">\n"));
    data_section(&mut doc, "CellData", arrays);
    doc.push("</Piece>\n</ImageData>\n");
    doc.finish()
}

/// Writes a fluid frame as an ASCII `.vti` file, atomically.
pub fn write_fluid_vti(path: &Path, f: &FluidFrame<'_>) -> Result<(), OutputError> {
    write_fluid_vti_with(path, f, &VtkOptions::default())
}

/// Writes a fluid frame as a `.vti` file as `options` say, atomically.
pub fn write_fluid_vti_with(
    path: &Path,
    f: &FluidFrame<'_>,
    options: &VtkOptions,
) -> Result<(), OutputError> {
    write_file(path, &fluid_vti_with(f, options))
}

/// Poly data: `points` (x, y) in metres; `lines` as pairs of point indices (none: one vertex per
/// point); point data arrays and (when any) cell data arrays, one tuple per vertex or line.
fn poly_data(
    points: &[[f64; 2]],
    lines: bool,
    point_arrays: &[FrameArray<'_>],
    cell_arrays: &[FrameArray<'_>],
    options: &VtkOptions,
) -> Vec<u8> {
    let n = points.len();
    let (verts, line_count) = if lines { (0, n / 2) } else { (n, 0) };
    let mut doc = Doc::new("PolyData", options);
    doc.push("<PolyData>\n");
    doc.time_field();
    doc.push(&format!(
        "<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{verts}\" NumberOfLines=\"{line_count}\" \
         NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
    ));
    data_section(&mut doc, "PointData", point_arrays);
    if !cell_arrays.is_empty() {
        data_section(&mut doc, "CellData", cell_arrays);
    }
    doc.push("<Points>\n");
    let coords: Vec<f64> = points.iter().flat_map(|p| [p[0], p[1], 0.0]).collect();
    doc.floats(None, Some("m"), 3, &coords);
    doc.push("</Points>\n");
    let (cells, per_cell, count) = if lines {
        ("Lines", 2, line_count)
    } else {
        ("Verts", 1, verts)
    };
    doc.push(&format!("<{cells}>\n"));
    let connectivity: Vec<i64> = (0..(count * per_cell) as i64).collect();
    doc.ints("connectivity", &connectivity);
    let offsets: Vec<i64> = (1..=count as i64).map(|k| k * per_cell as i64).collect();
    doc.ints("offsets", &offsets);
    doc.push(&format!("</{cells}>\n"));
    doc.push("</Piece>\n</PolyData>\n");
    doc.finish()
}

/// The `.vtp` text of the grains (ASCII, f64, no time): vertices at the centres, `radius` (m),
/// `region` (0 lower, 1 upper) and `index` (0-based grain index).
pub fn grains_vtp(grains: &[Grain]) -> String {
    text(grains_vtp_with(grains, &VtkOptions::default()))
}

/// The `.vtp` file of the grains, as [`grains_vtp`] but written as `options` say.
pub fn grains_vtp_with(grains: &[Grain], options: &VtkOptions) -> Vec<u8> {
    grains_vtp_extra(grains, &[], options)
}

/// The `.vtp` file of the grains with more point arrays after `radius`, `region` and `index`
/// (velocity, force, …, one tuple per grain). Panics when an array has another length.
pub fn grains_vtp_extra(
    grains: &[Grain],
    extra: &[FrameArray<'_>],
    options: &VtkOptions,
) -> Vec<u8> {
    let points: Vec<[f64; 2]> = grains.iter().map(|g| [g.x, g.y]).collect();
    let radius: Vec<f64> = grains.iter().map(|g| g.radius).collect();
    let region: Vec<i64> = grains
        .iter()
        .map(|g| match g.region {
            Region::Lower => 0,
            Region::Upper => 1,
        })
        .collect();
    let index: Vec<i64> = (0..grains.len() as i64).collect();
    let mut arrays = vec![
        FrameArray::scalars("radius", "m", &radius),
        FrameArray::ints("region", &region),
        FrameArray::ints("index", &index),
    ];
    arrays.extend_from_slice(extra);
    for a in &arrays {
        assert_eq!(
            a.len(),
            grains.len(),
            "{} must hold a value per grain",
            a.name
        );
    }
    poly_data(&points, false, &arrays, &[], options)
}

/// The `.vtp` text of the bubbles (ASCII, f64, no time): vertices at the centres, `radius` (m)
/// and `id`.
pub fn bubbles_vtp(bubbles: &[Bubble]) -> String {
    text(bubbles_vtp_with(bubbles, &VtkOptions::default()))
}

/// The `.vtp` file of the bubbles, as [`bubbles_vtp`] but written as `options` say.
pub fn bubbles_vtp_with(bubbles: &[Bubble], options: &VtkOptions) -> Vec<u8> {
    let points: Vec<[f64; 2]> = bubbles.iter().map(|b| [b.x, b.y]).collect();
    let radius: Vec<f64> = bubbles.iter().map(|b| b.radius).collect();
    let id: Vec<i64> = bubbles.iter().map(|b| b.id as i64).collect();
    let arrays = [
        FrameArray::scalars("radius", "m", &radius),
        FrameArray::ints("id", &id),
    ];
    poly_data(&points, false, &arrays, &[], options)
}

/// The `.vtp` text of the intact bonds (ASCII, f64, no time): one line per bond between its
/// grain centres.
pub fn bonds_vtp(bonds: &[Bond]) -> String {
    text(bonds_vtp_with(bonds, &VtkOptions::default()))
}

/// The `.vtp` file of the bonds, as [`bonds_vtp`] but written as `options` say.
pub fn bonds_vtp_with(bonds: &[Bond], options: &VtkOptions) -> Vec<u8> {
    bonds_vtp_extra(bonds, &[], options)
}

/// The `.vtp` file of the bonds with cell arrays, one tuple per bond (forces, damage, …).
/// Panics when an array has another length.
pub fn bonds_vtp_extra(bonds: &[Bond], extra: &[FrameArray<'_>], options: &VtkOptions) -> Vec<u8> {
    for a in extra {
        assert_eq!(
            a.len(),
            bonds.len(),
            "{} must hold a value per bond",
            a.name
        );
    }
    let points: Vec<[f64; 2]> = bonds.iter().flat_map(|b| [b.a, b.b]).collect();
    poly_data(&points, true, &[], extra, options)
}

/// Writes the grains as an ASCII `.vtp` file, atomically.
pub fn write_grains_vtp(path: &Path, grains: &[Grain]) -> Result<(), OutputError> {
    write_grains_vtp_with(path, grains, &VtkOptions::default())
}

/// Writes the grains as a `.vtp` file as `options` say, atomically.
pub fn write_grains_vtp_with(
    path: &Path,
    grains: &[Grain],
    options: &VtkOptions,
) -> Result<(), OutputError> {
    write_file(path, &grains_vtp_with(grains, options))
}

/// Writes the bubbles as an ASCII `.vtp` file, atomically.
pub fn write_bubbles_vtp(path: &Path, bubbles: &[Bubble]) -> Result<(), OutputError> {
    write_bubbles_vtp_with(path, bubbles, &VtkOptions::default())
}

/// Writes the bubbles as a `.vtp` file as `options` say, atomically.
pub fn write_bubbles_vtp_with(
    path: &Path,
    bubbles: &[Bubble],
    options: &VtkOptions,
) -> Result<(), OutputError> {
    write_file(path, &bubbles_vtp_with(bubbles, options))
}

/// Writes the bonds as an ASCII `.vtp` file, atomically.
pub fn write_bonds_vtp(path: &Path, bonds: &[Bond]) -> Result<(), OutputError> {
    write_bonds_vtp_with(path, bonds, &VtkOptions::default())
}

/// Writes the bonds as a `.vtp` file as `options` say, atomically.
pub fn write_bonds_vtp_with(
    path: &Path,
    bonds: &[Bond],
    options: &VtkOptions,
) -> Result<(), OutputError> {
    write_file(path, &bonds_vtp_with(bonds, options))
}
