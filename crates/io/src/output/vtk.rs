//! VTK XML files for ParaView: the fluid as image data (`.vti`), grains, bubbles and bonds as
//! poly data (`.vtp`), and a `.pvd` collection per series that maps each time to its frame.
//!
//! Open the `.pvd` files in ParaView (File → Open, `fluid.pvd`, `grains.pvd`, …) and play the
//! time series. The data are ASCII-encoded (`format="ascii"`), values in shortest round-trip
//! form, SI units throughout, coordinates in metres from the domain's lower-left corner
//! (z = 0): readable and diffable, at the cost of size (about 20 bytes a value).
//!
//! - Fluid ([`FluidFrame`], `.vti`): one VTK cell per lattice cell, `Origin` 0 and `Spacing`
//!   h (m), so cell (i, j) covers [i h, (i + 1) h] × [j h, (j + 1) h]; cell data `velocity`
//!   (m/s, 3 components with z = 0), `density` (kg/m³) and, when given, `pressure` (Pa).
//! - Grains and bubbles (`.vtp`): one vertex per body at its centre, point data `radius` (m)
//!   and `region` (grains: 0 lower half, 1 upper half) or `id` (bubbles). In ParaView, a
//!   Glyph filter with a sphere source scaled by `radius` draws them as disks.
//! - Bonds (`.vtp`): one line per bond between the two grain centres.
//!
//! Every file is written with [`write_atomically`](super::write_atomically), and
//! [`PvdSeries::add`] rewrites the whole `.pvd` each time, so a killed run leaves valid files.

use super::csv::push_f64;
use super::{Bond, Bubble, Grain, OutputError, Region, write_file};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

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

/// Appends `<DataArray …>values</DataArray>` with `components` values per tuple.
fn data_array(
    out: &mut String,
    ty: &str,
    name: Option<&str>,
    components: usize,
    values: impl Iterator<Item = String>,
) {
    let _ = write!(out, "<DataArray type=\"{ty}\"");
    if let Some(name) = name {
        let _ = write!(out, " Name=\"{name}\"");
    }
    if components != 1 {
        let _ = write!(out, " NumberOfComponents=\"{components}\"");
    }
    out.push_str(" format=\"ascii\">\n");
    for (k, v) in values.enumerate() {
        out.push_str(&v);
        out.push(if (k + 1) % (3 * components.max(1)) == 0 {
            '\n'
        } else {
            ' '
        });
    }
    out.push_str("\n</DataArray>\n");
}

/// A float in shortest round-trip form.
fn num(v: f64) -> String {
    let mut s = String::new();
    push_f64(&mut s, v);
    s
}

/// The header of a VTK XML file of `kind` (`ImageData`, `PolyData`, `Collection`).
fn header(kind: &str) -> String {
    format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"{kind}\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
    )
}

/// The `.vti` text of a fluid frame. Panics when a field does not hold `nx * ny` values.
pub fn fluid_vti(f: &FluidFrame<'_>) -> String {
    let n = f.nx * f.ny;
    assert!(
        f.ux.len() == n && f.uy.len() == n && f.density.len() == n,
        "fluid fields must hold nx * ny values"
    );
    if let Some(p) = f.pressure {
        assert_eq!(p.len(), n, "pressure must hold nx * ny values");
    }
    let h = num(f.h);
    let extent = format!("0 {} 0 {} 0 0", f.nx, f.ny);
    let mut out = header("ImageData");
    let _ = writeln!(
        out,
        "<ImageData WholeExtent=\"{extent}\" Origin=\"0 0 0\" Spacing=\"{h} {h} {h}\">"
    );
    let _ = writeln!(out, "<Piece Extent=\"{extent}\">");
    out.push_str("<CellData Vectors=\"velocity\" Scalars=\"density\">\n");
    let velocity = (0..n).flat_map(|k| [num(f.ux[k]), num(f.uy[k]), "0".to_string()]);
    data_array(&mut out, "Float64", Some("velocity"), 3, velocity);
    data_array(
        &mut out,
        "Float64",
        Some("density"),
        1,
        f.density.iter().map(|&v| num(v)),
    );
    if let Some(p) = f.pressure {
        data_array(
            &mut out,
            "Float64",
            Some("pressure"),
            1,
            p.iter().map(|&v| num(v)),
        );
    }
    out.push_str("</CellData>\n</Piece>\n</ImageData>\n</VTKFile>\n");
    out
}

/// Writes a fluid frame as a `.vti` file, atomically.
pub fn write_fluid_vti(path: &Path, f: &FluidFrame<'_>) -> Result<(), OutputError> {
    write_file(path, fluid_vti(f).as_bytes())
}

/// Poly data: `points` (x, y) in metres; `lines` as pairs of point indices (none: one vertex per
/// point); point data arrays `Float64` and `Int64` by name.
fn poly_data(
    points: &[[f64; 2]],
    lines: bool,
    floats: &[(&str, Vec<f64>)],
    ints: &[(&str, Vec<i64>)],
) -> String {
    let n = points.len();
    let (verts, line_count) = if lines { (0, n / 2) } else { (n, 0) };
    let mut out = header("PolyData");
    out.push_str("<PolyData>\n");
    let _ = writeln!(
        out,
        "<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{verts}\" NumberOfLines=\"{line_count}\" \
         NumberOfStrips=\"0\" NumberOfPolys=\"0\">"
    );
    match floats.first() {
        Some((name, _)) => {
            let _ = writeln!(out, "<PointData Scalars=\"{name}\">");
        }
        None => out.push_str("<PointData>\n"),
    }
    for (name, values) in floats {
        data_array(
            &mut out,
            "Float64",
            Some(name),
            1,
            values.iter().map(|&v| num(v)),
        );
    }
    for (name, values) in ints {
        data_array(
            &mut out,
            "Int64",
            Some(name),
            1,
            values.iter().map(|v| v.to_string()),
        );
    }
    out.push_str("</PointData>\n<Points>\n");
    let coords = points
        .iter()
        .flat_map(|p| [num(p[0]), num(p[1]), "0".to_string()]);
    data_array(&mut out, "Float64", None, 3, coords);
    out.push_str("</Points>\n");
    let (cells, per_cell, count) = if lines {
        ("Lines", 2, line_count)
    } else {
        ("Verts", 1, verts)
    };
    let _ = writeln!(out, "<{cells}>");
    let connectivity = (0..count * per_cell).map(|k| k.to_string());
    data_array(&mut out, "Int64", Some("connectivity"), 1, connectivity);
    let offsets = (1..=count).map(|k| (k * per_cell).to_string());
    data_array(&mut out, "Int64", Some("offsets"), 1, offsets);
    let _ = writeln!(out, "</{cells}>");
    out.push_str("</Piece>\n</PolyData>\n</VTKFile>\n");
    out
}

/// The `.vtp` text of the grains: vertices at the centres, `radius` (m), `region` (0 lower,
/// 1 upper) and `index` (0-based grain index).
pub fn grains_vtp(grains: &[Grain]) -> String {
    let points: Vec<[f64; 2]> = grains.iter().map(|g| [g.x, g.y]).collect();
    let radius = grains.iter().map(|g| g.radius).collect();
    let region = grains
        .iter()
        .map(|g| match g.region {
            Region::Lower => 0,
            Region::Upper => 1,
        })
        .collect();
    let index = (0..grains.len() as i64).collect();
    poly_data(
        &points,
        false,
        &[("radius", radius)],
        &[("region", region), ("index", index)],
    )
}

/// The `.vtp` text of the bubbles: vertices at the centres, `radius` (m) and `id`.
pub fn bubbles_vtp(bubbles: &[Bubble]) -> String {
    let points: Vec<[f64; 2]> = bubbles.iter().map(|b| [b.x, b.y]).collect();
    let radius = bubbles.iter().map(|b| b.radius).collect();
    let id = bubbles.iter().map(|b| b.id as i64).collect();
    poly_data(&points, false, &[("radius", radius)], &[("id", id)])
}

/// The `.vtp` text of the intact bonds: one line per bond between its grain centres.
pub fn bonds_vtp(bonds: &[Bond]) -> String {
    let points: Vec<[f64; 2]> = bonds.iter().flat_map(|b| [b.a, b.b]).collect();
    poly_data(&points, true, &[], &[])
}

/// Writes the grains as a `.vtp` file, atomically.
pub fn write_grains_vtp(path: &Path, grains: &[Grain]) -> Result<(), OutputError> {
    write_file(path, grains_vtp(grains).as_bytes())
}

/// Writes the bubbles as a `.vtp` file, atomically.
pub fn write_bubbles_vtp(path: &Path, bubbles: &[Bubble]) -> Result<(), OutputError> {
    write_file(path, bubbles_vtp(bubbles).as_bytes())
}

/// Writes the bonds as a `.vtp` file, atomically.
pub fn write_bonds_vtp(path: &Path, bonds: &[Bond]) -> Result<(), OutputError> {
    write_file(path, bonds_vtp(bonds).as_bytes())
}

/// A `.pvd` collection: the frames of one series (time in s → file name, relative to the
/// `.pvd`'s folder), rewritten atomically each time a frame is added.
#[derive(Clone, Debug, PartialEq)]
pub struct PvdSeries {
    path: PathBuf,
    frames: Vec<(f64, String)>,
}

impl PvdSeries {
    /// An empty series that will be written at `path` (nothing is written until [`add`](Self::add)).
    pub fn new(path: &Path) -> Self {
        PvdSeries {
            path: path.to_path_buf(),
            frames: Vec::new(),
        }
    }

    /// The series at `path` as this module wrote it, to continue after a checkpoint (a missing
    /// file is an empty series). Lines that are not `DataSet` entries are ignored.
    pub fn load(path: &Path) -> Result<Self, OutputError> {
        let text = match std::fs::read_to_string(path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Self::new(path)),
            Err(e) => return Err(OutputError::io(path)(e)),
        };
        let mut series = Self::new(path);
        for (k, line) in text.lines().enumerate() {
            if !line.trim_start().starts_with("<DataSet") {
                continue;
            }
            let bad = |message: &str| OutputError::BadLine {
                path: path.to_path_buf(),
                line: k + 1,
                message: message.to_string(),
            };
            let t = attribute(line, "timestep")
                .and_then(|v| v.parse().ok())
                .ok_or_else(|| bad("DataSet without a numeric timestep"))?;
            let file = attribute(line, "file").ok_or_else(|| bad("DataSet without a file"))?;
            series.frames.push((t, file.to_string()));
        }
        Ok(series)
    }

    /// Drops the frames after time `t` (s), e.g. those past the checkpoint being resumed.
    /// Does not rewrite the file; the next [`add`](Self::add) does.
    pub fn retain_until(&mut self, t: f64) {
        self.frames.retain(|f| f.0 <= t);
    }

    /// Drops the frames whose file is missing beside the `.pvd` (a run killed between writing
    /// a frame list and its files, or frames removed on resume). Does not rewrite the file;
    /// [`write`](Self::write) or the next [`add`](Self::add) does.
    pub fn retain_existing(&mut self) {
        let dir = self
            .path
            .parent()
            .map_or_else(|| Path::new(".").to_path_buf(), Path::to_path_buf);
        self.frames.retain(|(_, file)| dir.join(file).is_file());
    }

    /// Rewrites the `.pvd` atomically with the frames as they are.
    pub fn write(&self) -> Result<(), OutputError> {
        write_file(&self.path, self.to_xml().as_bytes())
    }

    /// The frames, (time in s, file name), in the order added.
    pub fn frames(&self) -> &[(f64, String)] {
        &self.frames
    }

    /// The `.pvd` text.
    pub fn to_xml(&self) -> String {
        let mut out = header("Collection");
        out.push_str("<Collection>\n");
        for (t, file) in &self.frames {
            let _ = writeln!(
                out,
                "<DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>",
                num(*t),
                escape(file)
            );
        }
        out.push_str("</Collection>\n</VTKFile>\n");
        out
    }

    /// Adds a frame (time in s, file name relative to the `.pvd`) and rewrites the `.pvd`
    /// atomically.
    pub fn add(&mut self, t: f64, file: &str) -> Result<(), OutputError> {
        self.frames.push((t, file.to_string()));
        write_file(&self.path, self.to_xml().as_bytes())
    }
}

/// The value of `name="…"` in an XML tag written by this module (unescaped).
fn attribute<'a>(tag: &'a str, name: &str) -> Option<std::borrow::Cow<'a, str>> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let len = tag[start..].find('"')?;
    Some(unescape(&tag[start..start + len]))
}

/// XML attribute escaping for file names.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The inverse of [`escape`].
fn unescape(s: &str) -> std::borrow::Cow<'_, str> {
    if s.contains('&') {
        s.replace("&quot;", "\"")
            .replace("&lt;", "<")
            .replace("&gt;", ">")
            .replace("&amp;", "&")
            .into()
    } else {
        s.into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An XML element as the test reader sees it.
    #[derive(Debug)]
    struct Element {
        name: String,
        attrs: Vec<(String, String)>,
        text: String,
        children: Vec<Element>,
    }

    impl Element {
        fn attr(&self, name: &str) -> Option<&str> {
            self.attrs
                .iter()
                .find(|a| a.0 == name)
                .map(|a| a.1.as_str())
        }

        fn find_all<'a>(&'a self, name: &str, out: &mut Vec<&'a Element>) {
            if self.name == name {
                out.push(self);
            }
            for c in &self.children {
                c.find_all(name, out);
            }
        }

        fn all(&self, name: &str) -> Vec<&Element> {
            let mut out = Vec::new();
            self.find_all(name, &mut out);
            out
        }

        fn child(&self, name: &str) -> &Element {
            self.children
                .iter()
                .find(|c| c.name == name)
                .unwrap_or_else(|| panic!("<{}> has no <{name}>", self.name))
        }
    }

    /// A small XML reader: checks that tags balance and that there is one root, parses
    /// attributes (`name="value"`), and keeps each element's text.
    fn parse_xml(text: &str) -> Element {
        let mut stack = vec![Element {
            name: String::new(),
            attrs: vec![],
            text: String::new(),
            children: vec![],
        }];
        let mut rest = text;
        while let Some(open) = rest.find('<') {
            stack.last_mut().unwrap().text.push_str(&rest[..open]);
            let close = rest[open..].find('>').expect("unclosed tag") + open;
            let tag = &rest[open + 1..close];
            rest = &rest[close + 1..];
            if tag.starts_with('?') {
                assert!(tag.ends_with('?'), "bad declaration {tag}");
                continue;
            }
            if let Some(name) = tag.strip_prefix('/') {
                let done = stack.pop().unwrap();
                assert_eq!(done.name, name, "</{name}> closes <{}>", done.name);
                stack
                    .last_mut()
                    .expect("extra closing tag")
                    .children
                    .push(done);
                continue;
            }
            let self_closing = tag.ends_with('/');
            let tag = tag.trim_end_matches('/');
            let (name, mut attrs_text) = tag.split_once(' ').unwrap_or((tag, ""));
            let mut attrs = vec![];
            loop {
                attrs_text = attrs_text.trim_start();
                if attrs_text.is_empty() {
                    break;
                }
                let (key, after) = attrs_text
                    .split_once("=\"")
                    .expect("attribute without value");
                let (value, after) = after.split_once('"').expect("unterminated attribute");
                assert!(
                    !key.contains(' ') && !key.is_empty(),
                    "bad attribute {key:?}"
                );
                attrs.push((key.to_string(), value.to_string()));
                attrs_text = after;
            }
            let element = Element {
                name: name.to_string(),
                attrs,
                text: String::new(),
                children: vec![],
            };
            if self_closing {
                stack.last_mut().unwrap().children.push(element);
            } else {
                stack.push(element);
            }
        }
        assert!(rest.trim().is_empty(), "text after the root");
        assert_eq!(stack.len(), 1, "unclosed <{}>", stack.last().unwrap().name);
        let mut doc = stack.pop().unwrap();
        assert_eq!(doc.children.len(), 1, "one root element");
        assert!(doc.text.trim().is_empty());
        doc.children.pop().unwrap()
    }

    /// The numbers of a DataArray, checked to be as many as `tuples` × its components.
    fn values(array: &Element, tuples: usize) -> Vec<f64> {
        assert_eq!(array.attr("format"), Some("ascii"));
        let components: usize = array
            .attr("NumberOfComponents")
            .map_or(1, |c| c.parse().unwrap());
        let v: Vec<f64> = array
            .text
            .split_whitespace()
            .map(|s| s.parse().unwrap())
            .collect();
        assert_eq!(v.len(), tuples * components, "{:?}", array.attr("Name"));
        v
    }

    fn named<'a>(parent: &'a Element, name: &str) -> &'a Element {
        parent
            .children
            .iter()
            .find(|c| c.attr("Name") == Some(name))
            .unwrap_or_else(|| panic!("no DataArray {name}"))
    }

    #[test]
    fn fluid_vti_parses_with_declared_counts_and_values() {
        let (nx, ny) = (4, 3);
        let ux: Vec<f64> = (0..12).map(|k| k as f64 * 0.1).collect();
        let uy: Vec<f64> = (0..12).map(|k| -(k as f64) * 1e-7).collect();
        let rho = vec![1000.0; 12];
        let p = vec![1.5; 12];
        let frame = FluidFrame {
            nx,
            ny,
            h: 2.5e-4,
            ux: &ux,
            uy: &uy,
            density: &rho,
            pressure: Some(&p),
        };
        let doc = parse_xml(&fluid_vti(&frame));
        assert_eq!(doc.name, "VTKFile");
        assert_eq!(doc.attr("type"), Some("ImageData"));
        let image = doc.child("ImageData");
        assert_eq!(image.attr("WholeExtent"), Some("0 4 0 3 0 0"));
        assert_eq!(image.attr("Spacing"), Some("0.00025 0.00025 0.00025"));
        assert_eq!(image.attr("Origin"), Some("0 0 0"));
        let extent: Vec<usize> = image
            .child("Piece")
            .attr("Extent")
            .unwrap()
            .split(' ')
            .map(|v| v.parse().unwrap())
            .collect();
        let cells = (extent[1] - extent[0]) * (extent[3] - extent[2]);
        let cell_data = image.child("Piece").child("CellData");
        let v = values(named(cell_data, "velocity"), cells);
        assert_eq!(v[3 * 5], ux[5]);
        assert_eq!(v[3 * 5 + 1].to_bits(), uy[5].to_bits());
        assert_eq!(v[3 * 5 + 2], 0.0);
        assert_eq!(values(named(cell_data, "density"), cells), rho);
        assert_eq!(values(named(cell_data, "pressure"), cells), p);
        let dir = crate::output::test_dir("vti");
        let path = dir.join("fluid_000000.vti");
        write_fluid_vti(&path, &frame).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), fluid_vti(&frame));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn particle_and_bond_vtp_parse_with_declared_counts() {
        let grains = [
            Grain {
                x: 0.01,
                y: 0.02,
                radius: 1e-3,
                region: Region::Lower,
            },
            Grain {
                x: 0.03,
                y: 0.04,
                radius: 2e-3,
                region: Region::Upper,
            },
            Grain {
                x: 0.05,
                y: 0.06,
                radius: 3e-3,
                region: Region::Upper,
            },
        ];
        let doc = parse_xml(&grains_vtp(&grains));
        let piece = doc.child("PolyData").child("Piece");
        let n: usize = piece.attr("NumberOfPoints").unwrap().parse().unwrap();
        assert_eq!(n, 3);
        let points = values(&piece.child("Points").children[0], n);
        assert_eq!(&points[3..6], &[0.03, 0.04, 0.0]);
        let data = piece.child("PointData");
        assert_eq!(values(named(data, "radius"), n), [1e-3, 2e-3, 3e-3]);
        assert_eq!(values(named(data, "region"), n), [0.0, 1.0, 1.0]);
        let verts: usize = piece.attr("NumberOfVerts").unwrap().parse().unwrap();
        assert_eq!(verts, n);
        assert_eq!(
            values(named(piece.child("Verts"), "offsets"), verts),
            [1.0, 2.0, 3.0]
        );

        let bubbles = [Bubble {
            id: 7,
            x: 0.5,
            y: 0.25,
            radius: 4e-3,
        }];
        let doc = parse_xml(&bubbles_vtp(&bubbles));
        let piece = doc.child("PolyData").child("Piece");
        assert_eq!(values(named(piece.child("PointData"), "id"), 1), [7.0]);

        let bonds = [
            Bond {
                a: [0.01, 0.02],
                b: [0.03, 0.04],
            },
            Bond {
                a: [0.03, 0.04],
                b: [0.05, 0.06],
            },
        ];
        let doc = parse_xml(&bonds_vtp(&bonds));
        let piece = doc.child("PolyData").child("Piece");
        assert_eq!(piece.attr("NumberOfPoints"), Some("4"));
        assert_eq!(piece.attr("NumberOfLines"), Some("2"));
        let lines = piece.child("Lines");
        assert_eq!(
            values(named(lines, "connectivity"), 4),
            [0.0, 1.0, 2.0, 3.0]
        );
        assert_eq!(values(named(lines, "offsets"), 2), [2.0, 4.0]);
        assert_eq!(values(&piece.child("Points").children[0], 4)[9], 0.05);

        // No bodies at all is still a valid file.
        let doc = parse_xml(&grains_vtp(&[]));
        assert_eq!(doc.all("DataArray").len(), 6);
        for empty in doc.all("DataArray") {
            values(empty, 0);
        }
    }

    #[test]
    fn pvd_lists_the_frames_and_reloads_for_resume() {
        let dir = crate::output::test_dir("pvd");
        let path = dir.join("fluid.pvd");
        let mut series = PvdSeries::new(&path);
        assert!(!path.exists());
        for (k, t) in [0.0, 0.1, 0.2].into_iter().enumerate() {
            series.add(t, &format!("fluid_{:06}.vti", k * 100)).unwrap();
            let doc = parse_xml(&std::fs::read_to_string(&path).unwrap());
            assert_eq!(doc.attr("type"), Some("Collection"));
            let sets = doc.all("DataSet");
            assert_eq!(sets.len(), k + 1);
            assert_eq!(sets[k].attr("timestep").unwrap().parse::<f64>().unwrap(), t);
            assert_eq!(
                sets[k].attr("file"),
                Some(format!("fluid_{:06}.vti", k * 100).as_str())
            );
        }
        let mut again = PvdSeries::load(&path).unwrap();
        assert_eq!(again, series);
        again.retain_until(0.1);
        again.add(0.15, "fluid_000150.vti").unwrap();
        let reloaded = PvdSeries::load(&path).unwrap();
        let times: Vec<f64> = reloaded.frames().iter().map(|f| f.0).collect();
        assert_eq!(times, [0.0, 0.1, 0.15]);
        assert_eq!(
            PvdSeries::load(&dir.join("none.pvd")).unwrap().frames(),
            &[]
        );
        // File names with XML's special characters survive the round trip.
        let mut odd = PvdSeries::new(&dir.join("odd.pvd"));
        odd.add(1.0, "a&b\"<c>.vtp").unwrap();
        parse_xml(&odd.to_xml());
        assert_eq!(PvdSeries::load(&dir.join("odd.pvd")).unwrap(), odd);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn pvd_keeps_only_frames_whose_file_exists() {
        let dir = crate::output::test_dir("pvd-existing");
        let path = dir.join("grains.pvd");
        let mut series = PvdSeries::new(&path);
        for (t, f) in [
            (0.0, "grains_a.vtp"),
            (0.1, "grains_b.vtp"),
            (0.2, "grains_c.vtp"),
        ] {
            series.add(t, f).unwrap();
        }
        std::fs::write(dir.join("grains_a.vtp"), "x").unwrap();
        std::fs::write(dir.join("grains_c.vtp"), "x").unwrap();
        series.retain_existing();
        series.write().unwrap();
        let names: Vec<String> = PvdSeries::load(&path)
            .unwrap()
            .frames()
            .iter()
            .map(|f| f.1.clone())
            .collect();
        assert_eq!(names, ["grains_a.vtp", "grains_c.vtp"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
