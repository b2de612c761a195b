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

mod rows;
#[cfg(test)]
mod tests;
mod writer;

pub use rows::{BondMode, BrokenBondRow, BubbleRow, GrainRow};
pub use writer::{CsvWriter, read_rows};

use std::fmt::Write as _;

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
