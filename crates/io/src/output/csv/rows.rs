//! The rows of the three series and how each prints and parses back.

use super::{BONDS_BROKEN_HEADER, BUBBLES_HEADER, CsvRow, GRAINS_HEADER, push_f64};
use std::fmt::Write as _;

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
