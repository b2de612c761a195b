//! The files `ebullition run` writes, as pure writers over plain data (slices and small structs
//! in SI units): nothing here knows the stepper, so each writer is tested on its own.
//!
//! A run writes into its output folder:
//!
//! | file | writer | content |
//! |---|---|---|
//! | `bubbles.csv` | [`csv::CsvWriter`]`<`[`csv::BubbleRow`]`>` | one row per bubble per output step: `t,step,id,x,y,vx,vy,radius,fx_hydro,fy_hydro` |
//! | `grains.csv` | [`csv::CsvWriter`]`<`[`csv::GrainRow`]`>` | one row per grain per grain output step: `t,step,id,x,y,vx,vy,omega,radius,fx,fy,torque,contacts` |
//! | `bonds_broken.csv` | [`csv::CsvWriter`]`<`[`csv::BrokenBondRow`]`>` | one row per bond that broke: `t,step,i,j,x,y,mode` |
//! | `snapshot_STEP.png` | [`snapshot::write_snapshot`] | fluid speed, grains, bonds, bubbles, colour bar, time (paper Figs. 3, 8, 13) |
//! | `bubble_x.png`, `bubble_y.png`, `bubble_vx.png`, `bubble_radius.png`, `bubble_fy_hydro.png` | [`plot::write_bubble_plots`] | bubble quantities against time (paper Figs. 4–7) |
//! | `fluid_STEP.vti`, `grains_STEP.vtp`, `bonds_STEP.vtp`, `bubbles_STEP.vtp` | [`vtk`] | ParaView frames |
//! | `fluid.pvd`, `grains.pvd`, `bonds.pvd`, `bubbles.pvd` | [`vtk::PvdSeries`] | ParaView time series (timestep → frame file) |
//! | `run.json` | [`write_atomically`] (by the command line) | how, where and how far the run went |
//!
//! `STEP` is the absolute time step, zero-padded by [`frame_file_name`] so the names sort in
//! time order.
//!
//! The CSV files are appended one output step at a time and flushed, so a killed run leaves at
//! most one torn last line, which [`csv::CsvWriter::resume`] drops. Files that are rewritten
//! whole (PNG, VTK, `.pvd`) go through [`write_atomically`], so a reader never sees half a file.
//!
//! Coordinates are metres from the domain's lower-left corner, y up, as in the scene file.
//!
//! ```
//! use ebullition_io::output::raster::{Canvas, WHITE};
//! let canvas = Canvas::new(4, 3, WHITE);
//! let png = canvas.encode_png().unwrap();
//! assert_eq!(&png[1..4], b"PNG");
//! ```

pub mod csv;
pub mod font;
pub mod plot;
pub mod raster;
pub mod snapshot;
pub mod vtk;

use std::path::{Path, PathBuf};

/// Which part of the initial packing a grain came from; snapshots colour the two differently.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Region {
    /// The lower half of the initial bed (drawn white).
    Lower,
    /// The upper half of the initial bed (drawn dark grey).
    Upper,
}

/// A grain as the writers see it: a disk in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grain {
    /// Centre x (m).
    pub x: f64,
    /// Centre y (m).
    pub y: f64,
    /// Radius (m).
    pub radius: f64,
    /// The half of the initial bed it started in.
    pub region: Region,
}

/// A bubble as the writers see it: a disk in metres with its id.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bubble {
    /// The bubble's id (as in `bubbles.csv`).
    pub id: u64,
    /// Centre x (m).
    pub x: f64,
    /// Centre y (m).
    pub y: f64,
    /// Radius (m).
    pub radius: f64,
}

/// An intact bond, as the segment between the centres of its two grains (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bond {
    /// First grain's centre (x, y) (m).
    pub a: [f64; 2],
    /// Second grain's centre (x, y) (m).
    pub b: [f64; 2],
}

/// The bodies of `sim` as the outputs draw and write them: the grains (coloured by the half
/// they started in), the intact bonds between grain centres, and the bubbles (SI).
pub fn bodies_of(sim: &ebullition_coupling::Simulation) -> (Vec<Grain>, Vec<Bond>, Vec<Bubble>) {
    use ebullition_coupling::Half;
    let grains: Vec<Grain> = sim
        .grain_records()
        .iter()
        .map(|g| Grain {
            x: g.x,
            y: g.y,
            radius: g.radius,
            region: match g.region {
                Half::Lower => Region::Lower,
                Half::Upper => Region::Upper,
            },
        })
        .collect();
    let bonds = sim
        .intact_bonds()
        .iter()
        .map(|&(i, j)| Bond {
            a: [grains[i].x, grains[i].y],
            b: [grains[j].x, grains[j].y],
        })
        .collect();
    let bubbles = sim
        .bubble_records()
        .iter()
        .map(|b| Bubble {
            id: b.id as u64,
            x: b.x,
            y: b.y,
            radius: b.radius,
        })
        .collect();
    (grains, bonds, bubbles)
}

/// What can go wrong while writing or reading back an output file; each variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The file could not be created, written, read or renamed. Fix: check that the output
    /// folder exists or can be created, is writable, and the disk is not full.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// PNG encoding failed (it does not for the canvases built here unless the writer fails).
    #[error("{}: PNG encoding: {source}", path.display())]
    Png {
        /// The file concerned.
        path: PathBuf,
        /// The encoder's error.
        source: png::EncodingError,
    },
    /// An existing CSV file does not start with the header this version writes. Fix: resume
    /// into the folder that run wrote, or start a fresh run.
    #[error("{}: header is {found:?}, expected {expected:?}", path.display())]
    CsvHeader {
        /// The file concerned.
        path: PathBuf,
        /// The header this version writes.
        expected: &'static str,
        /// The first line of the file.
        found: String,
    },
    /// A complete line of a CSV or `.pvd` file being resumed does not parse. Fix: the file
    /// was edited or corrupted; remove it (or the line) and resume again.
    #[error("{}:{line}: {message}", path.display())]
    BadLine {
        /// The file concerned.
        path: PathBuf,
        /// The 1-based line number.
        line: usize,
        /// What is wrong with it.
        message: String,
    },
}

impl OutputError {
    /// Wraps an I/O error with the path it concerns.
    pub(crate) fn io(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
        move |source| OutputError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// The file name of one frame of a series: `STEM_STEP.EXT` with the step zero-padded to eight
/// digits, so that names sort in time order (`frame_file_name("fluid", 1200, "vti")` is
/// `fluid_00001200.vti`).
pub fn frame_file_name(stem: &str, step: u64, ext: &str) -> String {
    format!("{stem}_{step:08}.{ext}")
}

/// Writes a file so that a crash leaves either the old or the new content: write a temporary
/// file beside it (`.NAME.tmp.PID`, in the same folder so the rename stays on one file
/// system), flush it to disk, then rename it over the target. Creates the parent folders.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty());
    if let Some(dir) = dir {
        std::fs::create_dir_all(dir)?;
    }
    let name = path.file_name().ok_or_else(|| {
        std::io::Error::new(std::io::ErrorKind::InvalidInput, "path has no file name")
    })?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp.{}", std::process::id()));
    let tmp = path.with_file_name(tmp_name);
    let mut f = std::fs::File::create(&tmp)?;
    f.write_all(bytes)?;
    f.sync_all()?;
    drop(f);
    std::fs::rename(&tmp, path)
}

/// [`write_atomically`] with the path in the error (for the bytes of the frame writers).
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_atomically(path, bytes).map_err(OutputError::io(path))
}

/// A fresh, empty folder under the system's temporary folder for a test.
#[cfg(test)]
pub(crate) fn test_dir(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("ebullition-output-{}-{}", name, std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn write_atomically_replaces_content_and_leaves_no_temporary() {
        let dir = test_dir("atomic");
        let path = dir.join("sub").join("a.pvd");
        write_atomically(&path, b"first").unwrap();
        write_atomically(&path, b"second").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second");
        let names: Vec<_> = std::fs::read_dir(path.parent().unwrap())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("a.pvd")]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn frame_names_sort_in_step_order() {
        assert_eq!(frame_file_name("fluid", 1200, "vti"), "fluid_00001200.vti");
        let mut names: Vec<String> = [100_000_000, 9, 10]
            .iter()
            .map(|&s| frame_file_name("grains", s, "vtp"))
            .collect();
        names.sort();
        assert_eq!(names[0], "grains_00000009.vtp");
        assert_eq!(names[2], "grains_100000000.vtp");
    }

    #[test]
    fn write_atomically_reports_an_unwritable_target() {
        let dir = test_dir("atomic-err");
        let blocker = dir.join("file");
        std::fs::write(&blocker, b"x").unwrap();
        // A folder cannot be created under a plain file.
        let err = write_file(&blocker.join("a.png"), b"y").unwrap_err();
        assert!(err.to_string().contains("a.png"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
