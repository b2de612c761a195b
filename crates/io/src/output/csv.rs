//! The CSV time series of a run: `bubbles.csv` ([`BubbleRow`]), `grains.csv` ([`GrainRow`])
//! and `bonds_broken.csv` ([`BrokenBondRow`]).
//!
//! Use [`CsvWriter::create`] for a fresh run and [`CsvWriter::resume`] after a checkpoint: it
//! cuts the file back to the rows at or before the checkpoint's step (dropping a torn last
//! line left by a killed process) and appends from there. Each call to
//! [`CsvWriter::write_rows`] writes its rows with one `write` and flushes, so the file on disk
//! is always whole rows plus at most one torn line.
//!
//! Values are in SI units and in shortest round-trip form: parsing a field back with
//! `str::parse::<f64>` gives the same bits. Integers print as integers (`0`, `12`); floats
//! print as Rust's `{}` (`1`, `0.5`, `-0`) when `1e-4 ≤ |v| < 1e16` and as `{:e}` (`1.5e-7`)
//! otherwise, the form Python, NumPy and spreadsheets read. The files hold nothing but the
//! simulated data (no wall-clock, host, path or thread count), so two runs of one scene give
//! byte-identical files.

use super::OutputError;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The header of `bubbles.csv` (more columns may follow these in later versions).
pub const BUBBLES_HEADER: &str = "t,step,id,x,y,vx,vy,radius,fx_hydro,fy_hydro";
/// The header of `grains.csv`.
pub const GRAINS_HEADER: &str = "t,step,id,x,y,vx,vy,omega,radius,fx,fy,torque,contacts";
/// The header of `bonds_broken.csv`.
pub const BONDS_BROKEN_HEADER: &str = "t,step,i,j,x,y,mode";

/// Appends `v` to `out` in shortest round-trip form (see the module docs).
pub fn push_f64(out: &mut String, v: f64) {
    let a = v.abs();
    if a == 0.0 || !a.is_finite() || (1e-4..1e16).contains(&a) {
        let _ = write!(out, "{v}");
    } else {
        let _ = write!(out, "{v:e}");
    }
}

/// One row of a CSV series: its header, how it prints and how it parses back.
pub trait CsvRow: Sized {
    /// The header line, without the newline.
    const HEADER: &'static str;
    /// The time step the row belongs to (the second column of both series).
    fn step(&self) -> u64;
    /// Appends the row's fields, comma-separated, without the newline.
    fn push_fields(&self, out: &mut String);
    /// Parses the fields of one line (without the newline); an error says what is wrong.
    /// Columns after the known ones are ignored, so files from later versions still read.
    fn parse(line: &str) -> Result<Self, String>;
}

/// One bubble at one output step (`bubbles.csv`), SI units, coordinates from the domain's
/// lower-left corner, y up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BubbleRow {
    /// Simulated time (s).
    pub t: f64,
    /// Time step (absolute, from 0 at the start of the run).
    pub step: u64,
    /// The bubble's id (0-based, stable over the run).
    pub id: u64,
    /// Centre x (m).
    pub x: f64,
    /// Centre y (m).
    pub y: f64,
    /// Velocity x (m/s).
    pub vx: f64,
    /// Velocity y (m/s).
    pub vy: f64,
    /// Radius (m).
    pub radius: f64,
    /// Hydrodynamic force on the bubble, x (N).
    pub fx_hydro: f64,
    /// Hydrodynamic force on the bubble, y (N).
    pub fy_hydro: f64,
}

/// One grain at one output step (`grains.csv`), SI units, per disk of thickness b.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GrainRow {
    /// Simulated time (s).
    pub t: f64,
    /// Time step (absolute).
    pub step: u64,
    /// The grain's index (0-based, DEM order: explicit grains, then the packing).
    pub id: u64,
    /// Centre x (m).
    pub x: f64,
    /// Centre y (m).
    pub y: f64,
    /// Velocity x (m/s).
    pub vx: f64,
    /// Velocity y (m/s).
    pub vy: f64,
    /// Angular velocity, counter-clockwise (rad/s).
    pub omega: f64,
    /// Radius (m).
    pub radius: f64,
    /// Total force x (N).
    pub fx: f64,
    /// Total force y (N).
    pub fy: f64,
    /// Total torque (N·m).
    pub torque: f64,
    /// Grains touched or bonded to.
    pub contacts: u64,
}

/// Why a bond broke.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BondMode {
    /// Normal (tensile) failure: written `tension`.
    Tension,
    /// Tangential (shear) failure: written `shear`.
    Shear,
}

impl BondMode {
    /// The word written in the `mode` column.
    pub fn as_str(self) -> &'static str {
        match self {
            BondMode::Tension => "tension",
            BondMode::Shear => "shear",
        }
    }
}

/// One broken bond (`bonds_broken.csv`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BrokenBondRow {
    /// Simulated time when it broke (s).
    pub t: f64,
    /// Time step when it broke.
    pub step: u64,
    /// First grain (0-based index).
    pub i: u64,
    /// Second grain (0-based index).
    pub j: u64,
    /// Bond midpoint x (m).
    pub x: f64,
    /// Bond midpoint y (m).
    pub y: f64,
    /// Tension or shear.
    pub mode: BondMode,
}

/// The fields of a line, with the column name in the error.
struct Fields<'a> {
    parts: std::str::Split<'a, char>,
    names: std::str::Split<'static, char>,
}

impl<'a> Fields<'a> {
    fn new(line: &'a str, header: &'static str) -> Self {
        Fields {
            parts: line.split(','),
            names: header.split(','),
        }
    }

    fn next<T: std::str::FromStr>(&mut self) -> Result<T, String> {
        let name = self.names.next().unwrap_or("?");
        let text = self
            .parts
            .next()
            .ok_or_else(|| format!("missing column {name}"))?;
        text.parse()
            .map_err(|_| format!("column {name}: cannot parse {text:?}"))
    }
}

impl CsvRow for BubbleRow {
    const HEADER: &'static str = BUBBLES_HEADER;

    fn step(&self) -> u64 {
        self.step
    }

    fn push_fields(&self, out: &mut String) {
        push_f64(out, self.t);
        let _ = write!(out, ",{},{}", self.step, self.id);
        for v in [
            self.x,
            self.y,
            self.vx,
            self.vy,
            self.radius,
            self.fx_hydro,
            self.fy_hydro,
        ] {
            out.push(',');
            push_f64(out, v);
        }
    }

    fn parse(line: &str) -> Result<Self, String> {
        let mut f = Fields::new(line, Self::HEADER);
        Ok(BubbleRow {
            t: f.next()?,
            step: f.next()?,
            id: f.next()?,
            x: f.next()?,
            y: f.next()?,
            vx: f.next()?,
            vy: f.next()?,
            radius: f.next()?,
            fx_hydro: f.next()?,
            fy_hydro: f.next()?,
        })
    }
}

impl CsvRow for GrainRow {
    const HEADER: &'static str = GRAINS_HEADER;

    fn step(&self) -> u64 {
        self.step
    }

    fn push_fields(&self, out: &mut String) {
        push_f64(out, self.t);
        let _ = write!(out, ",{},{}", self.step, self.id);
        for v in [
            self.x,
            self.y,
            self.vx,
            self.vy,
            self.omega,
            self.radius,
            self.fx,
            self.fy,
            self.torque,
        ] {
            out.push(',');
            push_f64(out, v);
        }
        let _ = write!(out, ",{}", self.contacts);
    }

    fn parse(line: &str) -> Result<Self, String> {
        let mut f = Fields::new(line, Self::HEADER);
        Ok(GrainRow {
            t: f.next()?,
            step: f.next()?,
            id: f.next()?,
            x: f.next()?,
            y: f.next()?,
            vx: f.next()?,
            vy: f.next()?,
            omega: f.next()?,
            radius: f.next()?,
            fx: f.next()?,
            fy: f.next()?,
            torque: f.next()?,
            contacts: f.next()?,
        })
    }
}

impl CsvRow for BrokenBondRow {
    const HEADER: &'static str = BONDS_BROKEN_HEADER;

    fn step(&self) -> u64 {
        self.step
    }

    fn push_fields(&self, out: &mut String) {
        push_f64(out, self.t);
        let _ = write!(out, ",{},{},{},", self.step, self.i, self.j);
        push_f64(out, self.x);
        out.push(',');
        push_f64(out, self.y);
        out.push(',');
        out.push_str(self.mode.as_str());
    }

    fn parse(line: &str) -> Result<Self, String> {
        let mut f = Fields::new(line, Self::HEADER);
        let (t, step, i, j, x, y) = (
            f.next()?,
            f.next()?,
            f.next()?,
            f.next()?,
            f.next()?,
            f.next()?,
        );
        let mode = match f.next::<String>()?.as_str() {
            "tension" => BondMode::Tension,
            "shear" => BondMode::Shear,
            other => {
                return Err(format!(
                    "column mode: {other:?} is neither tension nor shear"
                ));
            }
        };
        Ok(BrokenBondRow {
            t,
            step,
            i,
            j,
            x,
            y,
            mode,
        })
    }
}

/// An open CSV series that rows are appended to.
#[derive(Debug)]
pub struct CsvWriter<R: CsvRow> {
    path: PathBuf,
    file: std::fs::File,
    line: String,
    _row: std::marker::PhantomData<R>,
}

impl<R: CsvRow> CsvWriter<R> {
    /// Creates (or empties) the file and writes the header. Creates the parent folders.
    pub fn create(path: &Path) -> Result<Self, OutputError> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(OutputError::io(dir))?;
        }
        let mut file = std::fs::File::create(path).map_err(OutputError::io(path))?;
        file.write_all(format!("{}\n", R::HEADER).as_bytes())
            .and_then(|()| file.flush())
            .map_err(OutputError::io(path))?;
        Ok(Self::over(path, file))
    }

    /// Opens an existing series to continue after a checkpoint at step `last_step`: keeps the
    /// header and the leading rows with `step ≤ last_step`, drops the rest (including a torn
    /// last line without its newline), and appends after them. A missing file, or one torn
    /// inside its header, is started afresh. A header other than [`CsvRow::HEADER`] or a
    /// complete line that does not parse is an error, and the file is left as it was.
    pub fn resume(path: &Path, last_step: u64) -> Result<Self, OutputError> {
        let text = match std::fs::read(path) {
            Ok(bytes) => bytes,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Self::create(path),
            Err(e) => return Err(OutputError::io(path)(e)),
        };
        let Some(keep) = kept_length::<R>(path, &text, last_step)? else {
            return Self::create(path);
        };
        let file = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(OutputError::io(path))?;
        file.set_len(keep as u64)
            .and_then(|()| file.sync_all())
            .map_err(OutputError::io(path))?;
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(OutputError::io(path))?;
        Ok(Self::over(path, file))
    }

    fn over(path: &Path, file: std::fs::File) -> Self {
        CsvWriter {
            path: path.to_path_buf(),
            file,
            line: String::new(),
            _row: std::marker::PhantomData,
        }
    }

    /// The file written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends the rows of one output step with a single write, then flushes.
    pub fn write_rows(&mut self, rows: &[R]) -> Result<(), OutputError> {
        if rows.is_empty() {
            return Ok(());
        }
        self.line.clear();
        for row in rows {
            row.push_fields(&mut self.line);
            self.line.push('\n');
        }
        self.file
            .write_all(self.line.as_bytes())
            .and_then(|()| self.file.flush())
            .map_err(OutputError::io(&self.path))
    }

    /// Appends one row and flushes.
    pub fn write_row(&mut self, row: &R) -> Result<(), OutputError> {
        self.write_rows(std::slice::from_ref(row))
    }
}

/// How many leading bytes of `text` to keep when resuming at `last_step`, or `None` when the
/// file has no complete header line (start afresh).
fn kept_length<R: CsvRow>(
    path: &Path,
    text: &[u8],
    last_step: u64,
) -> Result<Option<usize>, OutputError> {
    let Some(header_end) = text.iter().position(|&b| b == b'\n') else {
        return Ok(None);
    };
    let header = String::from_utf8_lossy(&text[..header_end]);
    let known = header.strip_prefix(R::HEADER);
    if !matches!(known, Some(rest) if rest.is_empty() || rest.starts_with(',')) {
        return Err(OutputError::CsvHeader {
            path: path.to_path_buf(),
            expected: R::HEADER,
            found: header.into_owned(),
        });
    }
    let mut keep = header_end + 1;
    let mut line_no = 1;
    while let Some(len) = text[keep..].iter().position(|&b| b == b'\n') {
        line_no += 1;
        let bad = |message: String| OutputError::BadLine {
            path: path.to_path_buf(),
            line: line_no,
            message,
        };
        let line = std::str::from_utf8(&text[keep..keep + len])
            .map_err(|_| bad("not UTF-8".to_string()))?;
        let row = R::parse(line).map_err(bad)?;
        if row.step() > last_step {
            break;
        }
        keep += len + 1;
    }
    Ok(Some(keep))
}

/// Reads a whole series back (for the plots at the end of a resumed run, and for tests). A
/// torn last line (no newline) is skipped; any other line that does not parse is an error.
pub fn read_rows<R: CsvRow>(path: &Path) -> Result<Vec<R>, OutputError> {
    let text = std::fs::read(path).map_err(OutputError::io(path))?;
    let Some(end) = kept_length::<R>(path, &text, u64::MAX)? else {
        return Ok(Vec::new());
    };
    let text = std::str::from_utf8(&text[..end]).expect("kept_length checked UTF-8");
    Ok(text
        .lines()
        .skip(1)
        .map(|line| R::parse(line).expect("kept_length parsed every line"))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::test_dir;

    fn bubble(step: u64, id: u64, v: f64) -> BubbleRow {
        BubbleRow {
            t: step as f64 * 1e-3,
            step,
            id,
            x: v,
            y: 1.0,
            vx: -0.0,
            vy: 0.1 + 0.2,
            radius: 1.0 / 3.0,
            fx_hydro: 1.5e-9,
            fy_hydro: -2.5e300,
        }
    }

    fn line_of<R: CsvRow>(row: &R) -> String {
        let mut s = String::new();
        row.push_fields(&mut s);
        s
    }

    #[test]
    fn floats_print_short_and_parse_back_to_the_same_bits() {
        let values = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            0.1 + 0.2,
            1.0 / 3.0,
            1e-4,
            9.999e-5,
            1e16,
            123456.789,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            -f64::EPSILON,
            std::f64::consts::PI,
            f64::INFINITY,
        ];
        for v in values {
            let mut s = String::new();
            push_f64(&mut s, v);
            let back: f64 = s.parse().unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{v:?} printed as {s}");
            assert!(s.len() <= 24, "{v:?} printed as {s}");
        }
        let mut s = String::new();
        for v in [1.0, 0.5, 1.5e-7, 2.0e20] {
            push_f64(&mut s, v);
            s.push(' ');
        }
        assert_eq!(s, "1 0.5 1.5e-7 2e20 ");
    }

    #[test]
    fn rows_round_trip_bitwise_and_integers_print_as_integers() {
        let row = bubble(0, 3, 0.1 + 0.7);
        let line = line_of(&row);
        assert!(line.starts_with("0,0,3,"), "{line}");
        let back = BubbleRow::parse(&line).unwrap();
        assert_eq!(back, row);
        assert_eq!(back.vx.to_bits(), (-0.0f64).to_bits());
        let bond = BrokenBondRow {
            t: 0.25,
            step: 250,
            i: 0,
            j: 17,
            x: 2e-3,
            y: 1e-5,
            mode: BondMode::Shear,
        };
        let line = line_of(&bond);
        assert_eq!(line, "0.25,250,0,17,0.002,1e-5,shear");
        assert_eq!(BrokenBondRow::parse(&line).unwrap(), bond);
        assert!(BrokenBondRow::parse("0.25,250,0,17,0.002,1e-5,bent").is_err());
        // Extra columns from a later version are ignored.
        assert_eq!(
            BubbleRow::parse(&format!("{},9", line_of(&row))).unwrap(),
            row
        );
    }

    #[test]
    fn grain_rows_round_trip_bitwise() {
        let row = GrainRow {
            t: 0.5,
            step: 7,
            id: 526,
            x: 0.1 + 0.2,
            y: 1e-5,
            vx: -0.0,
            vy: 2.5e-9,
            omega: -3.25,
            radius: 1.5e-3,
            fx: 1e20,
            fy: -0.125,
            torque: 4e-12,
            contacts: 5,
        };
        let line = line_of(&row);
        assert_eq!(line.split(',').count(), GRAINS_HEADER.split(',').count());
        assert!(
            line.starts_with("0.5,7,526,") && line.ends_with(",5"),
            "{line}"
        );
        assert_eq!(GrainRow::parse(&line).unwrap(), row);
        assert!(GrainRow::parse("0.5,7,526,0,0").is_err());
    }

    #[test]
    fn writer_writes_header_and_rows_that_read_back() {
        let dir = test_dir("csv-write");
        let path = dir.join("bubbles.csv");
        let rows = [bubble(0, 0, 0.5), bubble(0, 1, 0.75), bubble(10, 0, 0.5)];
        let mut w = CsvWriter::<BubbleRow>::create(&path).unwrap();
        w.write_rows(&rows[..2]).unwrap();
        w.write_row(&rows[2]).unwrap();
        drop(w);
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text.lines().next().unwrap(), BUBBLES_HEADER);
        assert_eq!(text.lines().count(), 4);
        assert_eq!(read_rows::<BubbleRow>(&path).unwrap(), rows);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn resume_truncates_to_the_checkpoint_step_and_drops_a_torn_line() {
        let dir = test_dir("csv-resume");
        let path = dir.join("bubbles.csv");
        let mut w = CsvWriter::<BubbleRow>::create(&path).unwrap();
        for step in [0, 10, 20, 30] {
            w.write_rows(&[bubble(step, 0, 0.5), bubble(step, 1, 0.25)])
                .unwrap();
        }
        drop(w);
        let uninterrupted = std::fs::read(&path).unwrap();
        // A killed process: half a row at the end.
        let mut f = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .unwrap();
        f.write_all(b"0.04,40,0,0.5,1,-0,0.3000").unwrap();
        drop(f);

        let mut w = CsvWriter::<BubbleRow>::resume(&path, 10).unwrap();
        let after = read_rows::<BubbleRow>(&path).unwrap();
        assert_eq!(after.len(), 4);
        assert!(after.iter().all(|r| r.step <= 10));
        // Writing the same rows again gives the uninterrupted file, byte for byte.
        for step in [20, 30] {
            w.write_rows(&[bubble(step, 0, 0.5), bubble(step, 1, 0.25)])
                .unwrap();
        }
        drop(w);
        assert_eq!(std::fs::read(&path).unwrap(), uninterrupted);

        // Resuming past the end keeps everything; a torn line alone is dropped.
        std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .unwrap()
            .write_all(b"0.0")
            .unwrap();
        drop(CsvWriter::<BubbleRow>::resume(&path, 1000).unwrap());
        assert_eq!(std::fs::read(&path).unwrap(), uninterrupted);

        // Resuming at step 0 of a file torn in its header starts it afresh.
        std::fs::write(&path, "t,step,i").unwrap();
        drop(CsvWriter::<BubbleRow>::resume(&path, 0).unwrap());
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            format!("{BUBBLES_HEADER}\n")
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn resume_refuses_another_header_or_a_corrupt_row_and_leaves_the_file() {
        let dir = test_dir("csv-refuse");
        let path = dir.join("bonds_broken.csv");
        std::fs::write(&path, "a,b\n1,2\n").unwrap();
        let err = CsvWriter::<BrokenBondRow>::resume(&path, 5).unwrap_err();
        assert!(matches!(err, OutputError::CsvHeader { .. }), "{err}");
        let corrupt = format!("{BONDS_BROKEN_HEADER}\n0,1,2,3,0,0,tension\n0,x,2,3,0,0,shear\n");
        std::fs::write(&path, &corrupt).unwrap();
        let err = CsvWriter::<BrokenBondRow>::resume(&path, 5).unwrap_err();
        assert!(matches!(err, OutputError::BadLine { line: 3, .. }), "{err}");
        assert_eq!(std::fs::read_to_string(&path).unwrap(), corrupt);
        // A missing file is created with its header.
        let fresh = dir.join("new.csv");
        drop(CsvWriter::<BrokenBondRow>::resume(&fresh, 5).unwrap());
        assert_eq!(
            std::fs::read_to_string(&fresh).unwrap(),
            format!("{BONDS_BROKEN_HEADER}\n")
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
