//! Line plots like the paper's Figs. 4–7, drawn with plotters as PNG and SVG: one or more
//! series against time in a framed axis box, grid lines at "nice" ticks (1, 2 or 5 × 10^k,
//! [`nice_step`]), tick labels with only the digits the step needs, axis labels with their
//! unit (an SI prefix chosen from the data: `x (mm)`, `Fy (µN)`), a title, and a legend.
//!
//! Curves that lie on top of each other stay visible: each series has its own colour
//! ([`PALETTE`]), dash pattern and marker shape, and the markers of different series sit at
//! different times. The legend goes in the corner of the axes with the fewest points.
//!
//! [`bubble_plots`] makes the set `ebullition run` writes from the rows of `bubbles.csv`:
//! x, y, vx, radius and the vertical hydrodynamic force of each bubble against time, one curve
//! per bubble; [`write_bubble_plots`] writes them as PNG files with an SVG beside each.
//!
//! Degenerate data draws without dividing by zero: a constant series gets a range around its
//! value, a single point is drawn as a marker, non-finite values are left out (breaking the
//! line). Long series are thinned to the first, lowest, highest and last point of each half
//! pixel column, which draws the same picture.

mod bubbles;
mod draw;
mod marks;
mod scale;
#[cfg(test)]
mod tests;

pub use bubbles::{bubble_plots, write_bubble_plots};
pub use scale::{AxisTicks, Ticked, format_sig, nice_step, superscript, ticks};

use super::raster::Rgb;

/// Width of a plot (px).
pub const PLOT_WIDTH: usize = 800;
/// Height of a plot (px).
pub const PLOT_HEIGHT: usize = 500;

/// The series colours, in order (matplotlib's `tab10`, distinct for colour-blind readers too).
pub const PALETTE: [Rgb; 10] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
    [188, 189, 34],
    [23, 190, 207],
];

/// Grid line colour.
const GRID: Rgb = [225, 225, 225];
/// Font sizes (plotters' units, about the pixel height of a capital plus descender).
const TITLE_SIZE: f64 = 22.0;
const LABEL_SIZE: f64 = 18.0;
const TICK_SIZE: f64 = 16.0;
/// Markers per series.
const MARKERS: usize = 10;

/// One curve: its legend label and its points (x, y) in the plot's units, in drawing order.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// The legend label, e.g. `bubble 0`.
    pub label: String,
    /// The points (x, y), e.g. (t in s, y in m).
    pub points: Vec<(f64, f64)>,
}

/// One axis of a plot: the quantity's symbol or name and its unit.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// The quantity, e.g. `y` or `Fy`; any Unicode (`τ`, `ΔR`).
    pub name: String,
    /// Its SI unit as the values are given, e.g. `m`, `m/s`, `N`; empty for a pure number.
    pub unit: String,
    /// Whether the labels may use an SI prefix chosen from the values (`mm`, `µN`); without
    /// it, values far from 1 get a power of ten in the unit (`10⁻⁶ s`).
    pub si_prefix: bool,
}

impl Axis {
    /// An axis of `name` in `unit`, with an SI prefix chosen from the values.
    pub fn new(name: &str, unit: &str) -> Self {
        Axis {
            name: name.to_string(),
            unit: unit.to_string(),
            si_prefix: true,
        }
    }

    /// An axis of `name` in `unit` as given, without an SI prefix (time in s).
    pub fn fixed(name: &str, unit: &str) -> Self {
        Axis {
            si_prefix: false,
            ..Axis::new(name, unit)
        }
    }
}

/// A line plot.
#[derive(Clone, Debug, PartialEq)]
pub struct Plot {
    /// The title, above the axes.
    pub title: String,
    /// The x axis, e.g. `t` in `s`.
    pub x: Axis,
    /// The y axis, e.g. `y` in `m`.
    pub y: Axis,
    /// The curves, coloured in [`PALETTE`] order.
    pub series: Vec<Series>,
}
