//! Snapshots like the paper's Figs. 3, 8 and 13, drawn with plotters as PNG and SVG: the fluid
//! speed |u| as a viridis colour map with a colour bar `|u| (m/s)`, grains in two greys by
//! initial region (lower half light, upper half dark, black outlines), intact bonds as red
//! links between grain centres, bubbles white with a magenta rim (none of these colours is in
//! viridis), axes in mm with tick labels, and the simulated time as the title (`t = 0.667 s`).
//!
//! The colour range is the frame's own (0 to its largest speed) unless the caller fixes one
//! for a whole run ([`write_snapshot_with_range`]); speeds above a fixed range saturate, and
//! the bar then ends in a triangle. A still fluid (t = 0) gets the range 0 to
//! [`MIN_SPEED_SPAN`], not 0 to 0.
//!
//! The domain is drawn y up, at a whole number of pixels per lattice cell where the lattice
//! allows it ([`pixels_per_cell`]: a 150 × 300 lattice gets 3 px per cell, 500 × 500 gets 2),
//! so the longest side of the domain is close to 1000 px. Without a fluid (DEM-only scenes)
//! the background is white and there is no colour bar. The SVG holds the field as an embedded
//! PNG of one pixel per cell, the bodies as circles and lines, and the text as text.

mod figure;
#[cfg(test)]
mod tests;

use super::raster::{self, Canvas, Rgb, Target};
use super::{Bond, Bubble, Grain, OutputError};
use figure::{Figure, Layout};
use std::path::Path;

/// Colour of the grains that started in the lower half.
pub const LOWER_GRAIN: Rgb = [200, 200, 200];
/// Colour of the grains that started in the upper half.
pub const UPPER_GRAIN: Rgb = [90, 90, 90];
/// Colour of the grains' outlines.
pub const GRAIN_EDGE: Rgb = raster::BLACK;
/// Colour of the bonds.
pub const BOND: Rgb = [220, 20, 20];
/// Colour of the bubbles' inside.
pub const BUBBLE: Rgb = raster::WHITE;
/// Colour of the bubbles' rim.
pub const BUBBLE_EDGE: Rgb = [255, 0, 200];
/// Colour of cells whose speed is not finite.
pub const NOT_FINITE: Rgb = raster::BLACK;
/// The colour range of a still fluid (m/s): 0 to this.
pub const MIN_SPEED_SPAN: f64 = 1e-3;

/// The longest side of the domain in the picture aims at this many pixels.
const TARGET_PX: f64 = 1000.0;

/// What one snapshot shows, in SI units; coordinates from the domain's lower-left corner, y up.
#[derive(Clone, Copy, Debug)]
pub struct Snapshot<'a> {
    /// Lattice cells along x.
    pub nx: usize,
    /// Lattice cells along y.
    pub ny: usize,
    /// Lattice spacing (m): cell (i, j) covers [i h, (i + 1) h] × [j h, (j + 1) h].
    pub h: f64,
    /// Fluid speed |u| (m/s) per cell, `nx * ny` values, index `i + nx * j`, `j = 0` at the
    /// bottom; `None` for a scene without fluid.
    pub speed: Option<&'a [f64]>,
    /// The grains.
    pub grains: &'a [Grain],
    /// The intact bonds.
    pub bonds: &'a [Bond],
    /// The bubbles.
    pub bubbles: &'a [Bubble],
    /// Simulated time (s).
    pub t: f64,
}

/// Pixels per lattice cell for an `nx` × `ny` lattice: the largest whole number that keeps the
/// longest side within about 1000 px (at least 1), or a fraction of a pixel for lattices longer
/// than 1000 cells.
pub fn pixels_per_cell(nx: usize, ny: usize) -> f64 {
    let longest = nx.max(ny).max(1) as f64;
    let s = TARGET_PX / longest;
    if s >= 1.0 { s.floor() } else { s }
}

/// The time label, `t = 0.667 s` (three decimals; three significant digits below 0.01 s).
pub fn time_label(t: f64) -> String {
    if t == 0.0 || t.abs() >= 0.01 {
        format!("t = {t:.3} s")
    } else {
        format!("t = {} s", super::plot::format_sig(t, 3))
    }
}

/// The colour range the frame's own data give (m/s): 0 (or a negative minimum) to the largest
/// finite speed, at least [`MIN_SPEED_SPAN`] wide when the speeds are all equal.
pub fn speed_range(speed: &[f64]) -> (f64, f64) {
    let (lo, hi) = finite_range(speed);
    valid_range((lo.min(0.0), hi))
}

/// `range` made drawable: finite, and at least [`MIN_SPEED_SPAN`] wide when it is empty.
fn valid_range((lo, hi): (f64, f64)) -> (f64, f64) {
    let lo = if lo.is_finite() { lo } else { 0.0 };
    if hi.is_finite() && hi - lo > 1e-12 * lo.abs().max(hi.abs()) && hi > lo {
        (lo, hi)
    } else {
        (lo, lo + MIN_SPEED_SPAN)
    }
}

/// The smallest and largest finite values (0, 0 when there are none).
fn finite_range(values: &[f64]) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for &v in values.iter().filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi { (0.0, 0.0) } else { (lo, hi) }
}

/// Where the world point (`x`, `y`) (m, from the domain's lower-left corner, y up) lands on
/// the canvas that [`render`] draws for `snap` (pixels from the top-left corner, y down).
pub fn world_to_pixel(snap: &Snapshot<'_>, x: f64, y: f64) -> (f64, f64) {
    Layout::of(snap).to_px(snap.h, x, y)
}

/// Draws the snapshot with the colour range of its own data. Panics when `speed` does not
/// hold `nx * ny` values.
pub fn render(snap: &Snapshot<'_>) -> Canvas {
    render_with_range(snap, None)
}

/// Draws the snapshot with the colour range `range` (m/s, lowest and highest; the data's own
/// when `None`). Panics when `speed` does not hold `nx * ny` values.
pub fn render_with_range(snap: &Snapshot<'_>, range: Option<(f64, f64)>) -> Canvas {
    let figure = Figure::new(snap, range);
    let (w, h) = figure.size();
    raster::render_png(w, h, |root| figure.draw(root, Target::Png))
        .expect("drawing a snapshot in memory")
}

/// The snapshot as an SVG document, colour range as in [`render_with_range`].
pub fn render_svg(snap: &Snapshot<'_>, range: Option<(f64, f64)>) -> Result<String, String> {
    let figure = Figure::new(snap, range);
    let (w, h) = figure.size();
    raster::render_svg(w, h, &figure.images, |root| figure.draw(root, Target::Svg))
}

/// Draws the snapshot (colour range from its own data) and writes it as a PNG file, with the
/// SVG beside it (same name, `.svg`), each atomically.
pub fn write_snapshot(path: &Path, snap: &Snapshot<'_>) -> Result<(), OutputError> {
    write_snapshot_with_range(path, snap, None)
}

/// [`write_snapshot`] with the colour range `range` (m/s, lowest and highest), e.g. one fixed
/// for all the frames of a run; `None` takes the frame's own ([`speed_range`]).
pub fn write_snapshot_with_range(
    path: &Path,
    snap: &Snapshot<'_>,
    range: Option<(f64, f64)>,
) -> Result<(), OutputError> {
    let figure = Figure::new(snap, range);
    let (w, h) = figure.size();
    let png = raster::render_png(w, h, |root| figure.draw(root, Target::Png));
    let svg = raster::render_svg(w, h, &figure.images, |root| figure.draw(root, Target::Svg));
    raster::write_figure(path, png, svg)
}
