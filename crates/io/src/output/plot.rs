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

use super::csv::BubbleRow;
use super::font::FAMILY;
use super::raster::{Canvas, DrawResult, Rgb, Target, colour, drawing_error};
use super::{OutputError, raster};
use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::element::{Drawable, PointCollection};
use plotters::prelude::*;
use plotters_backend::{BackendCoord, DrawingErrorKind};
use std::path::{Path, PathBuf};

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

/// A tick step for `span` with about `target` intervals: 1, 2 or 5 × 10^k. A span that is not
/// positive and finite gives 1.
pub fn nice_step(span: f64, target: usize) -> f64 {
    if !(span.is_finite() && span > 0.0) {
        return 1.0;
    }
    let raw = span / target.max(1) as f64;
    let exp = raw.log10().floor() as i32;
    let norm = raw / times_ten_to(1.0, exp);
    let m = if norm <= 1.0 {
        1.0
    } else if norm <= 2.0 {
        2.0
    } else if norm <= 5.0 {
        5.0
    } else {
        10.0
    };
    times_ten_to(m, exp)
}

/// m × 10^exp, rounded once (so 5 × 10⁻³ is the double nearest 0.005).
fn times_ten_to(m: f64, exp: i32) -> f64 {
    if exp >= 0 {
        m * 10f64.powi(exp)
    } else {
        m / 10f64.powi(-exp)
    }
}

/// The tick values k × `step` inside [`lo`, `hi`] (exact 0 included when in range).
pub fn ticks(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last.min(first + 1000))
        .map(|k| k as f64 * step)
        .collect()
}

/// `v` with `digits` significant digits, trailing zeros dropped: `0.667`, `12.3`, `1.5e-6`
/// (scientific below 10⁻³ and from 10⁵ on).
pub fn format_sig(v: f64, digits: usize) -> String {
    if v == 0.0 || !v.is_finite() {
        return if v == 0.0 {
            "0".to_string()
        } else {
            format!("{v}")
        };
    }
    let digits = digits.max(1);
    let e = v.abs().log10().floor() as i32;
    if (-3..5).contains(&e) {
        let decimals = (digits as i32 - 1 - e).max(0) as usize;
        trim_zeros(format!("{v:.decimals$}"))
    } else {
        let s = format!("{:.*e}", digits - 1, v);
        match s.split_once('e') {
            Some((m, exp)) => format!("{}e{exp}", trim_zeros(m.to_string())),
            None => s,
        }
    }
}

/// Drops trailing zeros after a decimal point (and the point itself if nothing is left).
fn trim_zeros(s: String) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The SI prefixes by power of ten.
const PREFIXES: [(i32, &str); 9] = [
    (-12, "p"),
    (-9, "n"),
    (-6, "µ"),
    (-3, "m"),
    (0, ""),
    (3, "k"),
    (6, "M"),
    (9, "G"),
    (12, "T"),
];

/// `n` in superscript digits: `⁻⁶`.
pub fn superscript(n: i32) -> String {
    n.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

/// `s` with a leading hyphen-minus written as the minus sign `−`.
fn minus(s: String) -> String {
    match s.strip_prefix('-') {
        Some(rest) => format!("−{rest}"),
        None => s,
    }
}

/// The ticks of one axis and how they are written: the values, their labels and the axis
/// title with its unit. A label is `(v − offset) / 10^exp` with the decimals the step needs;
/// the offset (when the values share more leading digits than a label can show, like a
/// radius of 1.000004 mm) and the power (an SI prefix, or `10ⁿ` in the unit) are in the title:
/// `R − 1 mm (nm)`.
#[derive(Clone, Debug, PartialEq)]
pub struct AxisTicks {
    /// The tick values, in the data's units.
    pub values: Vec<f64>,
    /// The tick labels.
    pub labels: Vec<String>,
    /// The axis title, e.g. `y (mm)`.
    pub title: String,
    offset: f64,
    exp: i32,
    decimals: usize,
}

impl AxisTicks {
    /// About `target` ticks in [`lo`, `hi`] for `axis`.
    pub fn new(lo: f64, hi: f64, target: usize, axis: &Axis) -> Self {
        let step = nice_step(hi - lo, target);
        let values = ticks(lo, hi, step);
        let largest = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        // A label shows at most 4 significant digits; past that, take a round offset out.
        let digits = |m: f64| (m.log10().floor() - step.log10().floor()) as i32 + 1;
        let offset = if largest > 0.0 && digits(largest) > 4 {
            let q = 10f64.powf(((hi - lo).abs().max(step)).log10().ceil());
            (0.5 * (lo + hi) / q).round() * q
        } else {
            0.0
        };
        let spread = values
            .iter()
            .fold(0.0f64, |m, v| m.max((v - offset).abs()))
            .max(step);
        let magnitude = spread.log10().floor() as i32;
        let exp = if axis.si_prefix {
            (magnitude.div_euclid(3) * 3).clamp(-12, 12)
        } else if step >= 1e-4 && spread < 1e6 {
            0
        } else {
            magnitude
        };
        let decimals = (f64::from(exp) - step.log10() - 1e-9).ceil().max(0.0) as usize;
        let mut t = AxisTicks {
            values,
            labels: Vec::new(),
            title: String::new(),
            offset,
            exp,
            decimals,
        };
        t.labels = t.values.iter().map(|&v| t.label(v)).collect();
        t.title = t.title_of(axis, step);
        t
    }

    /// The coordinate of an axis from `lo` to `hi` with these ticks (and no other grid lines).
    pub fn coord(&self, lo: f64, hi: f64) -> Ticked {
        Ticked {
            lo,
            hi,
            ticks: self.values.clone(),
            log: false,
        }
    }

    /// The label of value `v`.
    pub fn label(&self, v: f64) -> String {
        let m = (v - self.offset) / 10f64.powi(self.exp);
        let decimals = self.decimals;
        let s = format!("{m:.decimals$}");
        // Rounding can leave "-0.0" for a value that is zero at this precision.
        if s.trim_start_matches('-')
            .bytes()
            .all(|b| b == b'0' || b == b'.')
        {
            s.trim_start_matches('-').to_string()
        } else {
            minus(s)
        }
    }

    fn title_of(&self, axis: &Axis, step: f64) -> String {
        let unit = if axis.si_prefix {
            let prefix = PREFIXES
                .iter()
                .find(|(e, _)| *e == self.exp)
                .map_or("", |p| p.1);
            format!("{prefix}{}", axis.unit)
        } else if self.exp != 0 {
            format!("10{} {}", superscript(self.exp), axis.unit)
                .trim_end()
                .to_string()
        } else {
            axis.unit.clone()
        };
        let name = if self.offset == 0.0 {
            axis.name.clone()
        } else {
            format!("{} − {}", axis.name, self.offset_text(axis, step))
        };
        if unit.is_empty() {
            name
        } else {
            format!("{name} ({unit})")
        }
    }

    /// The offset with its unit, to the digits that distinguish it at this step: `1 mm`.
    fn offset_text(&self, axis: &Axis, step: f64) -> String {
        let o = self.offset;
        let digits = ((o.abs().log10().floor() - step.log10().floor()) as i32 + 1).clamp(1, 15);
        let (value, unit) = if axis.si_prefix {
            let e = ((o.abs().log10().floor() as i32).div_euclid(3) * 3).clamp(-12, 12);
            let prefix = PREFIXES.iter().find(|(p, _)| *p == e).map_or("", |p| p.1);
            (o / 10f64.powi(e), format!("{prefix}{}", axis.unit))
        } else {
            (o, axis.unit.clone())
        };
        let text = minus(format_sig(value, digits as usize));
        if unit.is_empty() {
            text
        } else {
            format!("{text} {unit}")
        }
    }
}

/// A plotters axis from `lo` to `hi` whose grid lines and labels are at `ticks` (those of an
/// [`AxisTicks`]), mapped like plotters' own `f64` axis, linearly or (for [`Ticked::log`])
/// by the logarithm.
#[derive(Clone, Debug, PartialEq)]
pub struct Ticked {
    lo: f64,
    hi: f64,
    ticks: Vec<f64>,
    log: bool,
}

impl Ticked {
    /// A logarithmic axis from `lo` to `hi` (both positive) with grid lines at `ticks`; values
    /// that are not positive map below the axis.
    pub fn log(lo: f64, hi: f64, ticks: Vec<f64>) -> Self {
        Ticked {
            lo,
            hi,
            ticks,
            log: true,
        }
    }
}

impl Ranged for Ticked {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        if self.hi == self.lo {
            return (limit.0 + limit.1) / 2;
        }
        let f = if self.log {
            (v.max(1e-300).log10() - self.lo.log10()) / (self.hi.log10() - self.lo.log10())
        } else {
            (v - self.lo) / (self.hi - self.lo)
        };
        let length = f64::from(limit.1 - limit.0);
        if !f.is_finite() {
            return if f > 0.0 { limit.1 } else { limit.0 };
        }
        let d = if length >= 0.0 {
            (length * f + 1e-3).floor()
        } else {
            (length * f - 1e-3).ceil()
        };
        limit.0 + d.clamp(-1e9, 1e9) as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

/// The finite range of `values`, widened when empty or (nearly) constant, then padded by
/// `pad` × span on each side.
fn axis_range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return (0.0, 1.0);
    }
    let scale = lo.abs().max(hi.abs());
    if hi - lo <= 1e-9 * scale || hi == lo {
        let d = if scale == 0.0 { 1.0 } else { 0.1 * scale };
        let mid = 0.5 * (lo + hi);
        return (mid - d, mid + d);
    }
    let p = pad * (hi - lo);
    (lo - p, hi + p)
}

/// The pieces of a series between its non-finite points, each thinned to the first, lowest,
/// highest and last point of each of `columns` columns of [`x_lo`, `x_hi`].
fn thinned_runs(
    points: &[(f64, f64)],
    x_lo: f64,
    x_hi: f64,
    columns: usize,
) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    for run in points.split(|p| !(p.0.is_finite() && p.1.is_finite())) {
        if run.is_empty() {
            continue;
        }
        let column = |x: f64| ((x - x_lo) / (x_hi - x_lo) * columns as f64).floor() as i64;
        let mut out: Vec<(f64, f64)> = Vec::new();
        let mut k = 0;
        while k < run.len() {
            let c = column(run[k].0);
            let mut end = k + 1;
            while end < run.len() && column(run[end].0) == c {
                end += 1;
            }
            let bucket = &run[k..end];
            if bucket.len() <= 4 {
                out.extend_from_slice(bucket);
            } else {
                let lowest = (0..bucket.len()).min_by(|&a, &b| bucket[a].1.total_cmp(&bucket[b].1));
                let highest =
                    (0..bucket.len()).max_by(|&a, &b| bucket[a].1.total_cmp(&bucket[b].1));
                let mut keep = vec![
                    0,
                    bucket.len() - 1,
                    lowest.unwrap_or(0),
                    highest.unwrap_or(0),
                ];
                keep.sort_unstable();
                keep.dedup();
                out.extend(keep.into_iter().map(|i| bucket[i]));
            }
            k = end;
        }
        runs.push(out);
    }
    runs
}

/// The marker shapes, in series order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Shape {
    Circle,
    Triangle,
    Square,
    Diamond,
    Cross,
}

const SHAPES: [Shape; 5] = [
    Shape::Circle,
    Shape::Triangle,
    Shape::Square,
    Shape::Diamond,
    Shape::Cross,
];

/// Dash and gap lengths (px) of the line of series k (k mod 4); (0, 0) is a solid line.
const DASHES: [(u32, u32); 4] = [(0, 0), (12, 6), (3, 4), (20, 5)];

/// How series `k` is drawn.
#[derive(Clone, Copy, Debug)]
struct Look {
    colour: RGBColor,
    shape: Shape,
    dash: (u32, u32),
}

impl Look {
    fn of(k: usize) -> Self {
        Look {
            colour: colour(PALETTE[k % PALETTE.len()]),
            shape: SHAPES[k % SHAPES.len()],
            dash: DASHES[k % DASHES.len()],
        }
    }
}

/// A marker at a point, with a stretch of the series' line through it in the legend.
struct Mark<C> {
    at: C,
    look: Look,
    /// Draw the line sample of the legend (24 px to the right of `at`, marker in its middle).
    legend: bool,
}

impl<'a, C> PointCollection<'a, C> for &'a Mark<C> {
    type Point = &'a C;
    type IntoIter = std::iter::Once<&'a C>;
    fn point_iter(self) -> Self::IntoIter {
        std::iter::once(&self.at)
    }
}

impl<C, DB: DrawingBackend> Drawable<DB> for Mark<C> {
    fn draw<I: Iterator<Item = BackendCoord>>(
        &self,
        mut pos: I,
        backend: &mut DB,
        _: (u32, u32),
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        let Some((mut x, y)) = pos.next() else {
            return Ok(());
        };
        let line = self.look.colour.stroke_width(2);
        if self.legend {
            let (dash, gap) = self.look.dash;
            let (dash, gap) = if dash == 0 {
                (24, 0)
            } else {
                (dash as i32, gap as i32)
            };
            let mut s = 0;
            while s < 24 {
                backend.draw_line((x + s, y), (x + (s + dash).min(24), y), &line)?;
                s += dash + gap;
            }
            x += 12;
        }
        let fill = self.look.colour.filled();
        let r = 5;
        match self.look.shape {
            Shape::Circle => backend.draw_circle((x, y), r as u32, &fill, true),
            Shape::Square => backend.fill_polygon(
                [
                    (x - 4, y - 4),
                    (x + 4, y - 4),
                    (x + 4, y + 4),
                    (x - 4, y + 4),
                ],
                &fill,
            ),
            Shape::Triangle => {
                backend.fill_polygon([(x, y - 6), (x + 6, y + 4), (x - 6, y + 4)], &fill)
            }
            Shape::Diamond => {
                backend.fill_polygon([(x, y - 6), (x + 5, y), (x, y + 6), (x - 5, y)], &fill)
            }
            Shape::Cross => {
                backend.draw_line((x - r, y - r), (x + r, y + r), &line)?;
                backend.draw_line((x - r, y + r), (x + r, y - r), &line)
            }
        }
    }
}

/// Where the legend goes: the corner of the axes whose box of that size (as fractions of the
/// axes) holds the fewest points.
fn legend_corner(points: &[(f64, f64)], box_w: f64, box_h: f64) -> SeriesLabelPosition {
    let corners = [
        (SeriesLabelPosition::UpperRight, 1.0 - box_w, 1.0 - box_h),
        (SeriesLabelPosition::UpperLeft, 0.0, 1.0 - box_h),
        (SeriesLabelPosition::LowerRight, 1.0 - box_w, 0.0),
        (SeriesLabelPosition::LowerLeft, 0.0, 0.0),
    ];
    let count = |x0: f64, y0: f64| {
        points
            .iter()
            .filter(|p| p.0 >= x0 && p.0 <= x0 + box_w && p.1 >= y0 && p.1 <= y0 + box_h)
            .count()
    };
    let mut best = (usize::MAX, SeriesLabelPosition::UpperRight);
    for (pos, x0, y0) in corners {
        let n = count(x0, y0);
        if n < best.0 {
            best = (n, pos);
        }
    }
    best.1
}

impl Plot {
    /// Draws the plot on a [`PLOT_WIDTH`] × [`PLOT_HEIGHT`] canvas. Panics only if plotters
    /// fails on an in-memory bitmap.
    pub fn render(&self) -> Canvas {
        self.try_render().expect("drawing a plot in memory")
    }

    fn try_render(&self) -> Result<Canvas, String> {
        raster::render_png(PLOT_WIDTH as u32, PLOT_HEIGHT as u32, |root| {
            self.draw(root, Target::Png)
        })
    }

    /// The plot as an SVG document of [`PLOT_WIDTH`] × [`PLOT_HEIGHT`] px.
    pub fn render_svg(&self) -> Result<String, String> {
        raster::render_svg(PLOT_WIDTH as u32, PLOT_HEIGHT as u32, &[], |root| {
            self.draw(root, Target::Svg)
        })
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, _: Target) -> DrawResult {
        let points = || self.series.iter().flat_map(|s| s.points.iter().copied());
        let (x_lo, x_hi) = axis_range(points().map(|p| p.0), 0.0);
        let (y_lo, y_hi) = axis_range(points().map(|p| p.1), 0.05);
        let x_ticks = AxisTicks::new(x_lo, x_hi, 6, &self.x);
        let y_ticks = AxisTicks::new(y_lo, y_hi, 5, &self.y);
        let tick_style = (FAMILY, TICK_SIZE).into_font().color(&BLACK);
        let label_style = (FAMILY, LABEL_SIZE).into_font().color(&BLACK);
        let y_label_w = y_ticks
            .labels
            .iter()
            .map(|l| root.estimate_text_size(l, &tick_style).map_or(0, |s| s.0))
            .max()
            .unwrap_or(0);

        let mut chart = ChartBuilder::on(root)
            .margin(12)
            .margin_right(24)
            .caption(&self.title, (FAMILY, TITLE_SIZE).into_font().color(&BLACK))
            .x_label_area_size(52)
            .y_label_area_size(y_label_w + 44)
            .build_cartesian_2d(x_ticks.coord(x_lo, x_hi), y_ticks.coord(y_lo, y_hi))
            .map_err(drawing_error)?;
        let x_label = |v: &f64| x_ticks.label(*v);
        let y_label = |v: &f64| y_ticks.label(*v);
        chart
            .configure_mesh()
            .bold_line_style(colour(GRID))
            .light_line_style(TRANSPARENT)
            .axis_style(BLACK)
            .x_desc(x_ticks.title.as_str())
            .y_desc(y_ticks.title.as_str())
            .x_label_formatter(&x_label)
            .y_label_formatter(&y_label)
            .label_style(tick_style.clone())
            .axis_desc_style(label_style.clone())
            .draw()
            .map_err(drawing_error)?;

        // The curves, then their markers (which carry the legend entries).
        let ((px0, px1), (py0, py1)) = {
            let (xr, yr) = chart.plotting_area().get_pixel_range();
            ((xr.start, xr.end), (yr.start, yr.end))
        };
        let columns = 2 * (px1 - px0).max(1) as usize;
        let n = self.series.len();
        let mut thinned_all = Vec::new();
        for (k, s) in self.series.iter().enumerate() {
            let look = Look::of(k);
            let style = look.colour.stroke_width(2);
            let runs = thinned_runs(&s.points, x_lo, x_hi, columns);
            for run in &runs {
                if look.dash.0 == 0 {
                    chart.draw_series(LineSeries::new(run.iter().copied(), style))
                } else {
                    chart.draw_series(DashedLineSeries::new(
                        run.iter().copied(),
                        look.dash.0,
                        look.dash.1,
                        style,
                    ))
                }
                .map_err(drawing_error)?;
            }
            thinned_all.extend(runs.into_iter().flatten());
        }
        let shown = legend_rows(n, py1 - py0);
        for (k, s) in self.series.iter().enumerate() {
            let look = Look::of(k);
            let finite: Vec<(f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .collect();
            let marks: Vec<Mark<(f64, f64)>> = marker_points(&finite, x_lo, x_hi, k, n)
                .into_iter()
                .map(|at| Mark {
                    at,
                    look,
                    legend: false,
                })
                .collect();
            let drawn = chart.draw_series(marks).map_err(drawing_error)?;
            if n > 1 && k < shown {
                drawn.label(s.label.as_str()).legend(move |at| Mark {
                    at,
                    look,
                    legend: true,
                });
            }
        }
        if n > 1 {
            if n > shown {
                chart
                    .draw_series(std::iter::empty::<Mark<(f64, f64)>>())
                    .map_err(drawing_error)?
                    .label(format!("+ {} more", n - shown))
                    .legend(|at| EmptyElement::at(at));
            }
            let rows = shown + usize::from(n > shown);
            let label_w = self
                .series
                .iter()
                .take(shown)
                .map(|s| {
                    root.estimate_text_size(&s.label, &tick_style)
                        .map_or(0, |s| s.0)
                })
                .max()
                .unwrap_or(0);
            let (pw, ph) = ((px1 - px0).max(1) as f64, (py1 - py0).max(1) as f64);
            let box_w = (label_w as f64 + 60.0) / pw;
            let box_h = (rows as f64 * 22.0 + 16.0) / ph;
            let normalised: Vec<(f64, f64)> = thinned_all
                .iter()
                .map(|p| ((p.0 - x_lo) / (x_hi - x_lo), (p.1 - y_lo) / (y_hi - y_lo)))
                .collect();
            chart
                .configure_series_labels()
                .position(legend_corner(&normalised, box_w, box_h))
                .margin(10)
                .legend_area_size(30)
                .background_style(WHITE.mix(0.9))
                .border_style(BLACK)
                .label_font(tick_style.clone())
                .draw()
                .map_err(drawing_error)?;
        }
        // The frame on top of everything.
        root.draw(&Rectangle::new(
            [(px0, py0), (px1, py1)],
            BLACK.stroke_width(1),
        ))
        .map_err(drawing_error)?;
        Ok(())
    }

    /// Draws the plot and writes it as a PNG file, with the SVG beside it (same name, `.svg`),
    /// each atomically.
    pub fn write(&self, path: &Path) -> Result<(), OutputError> {
        raster::write_figure(path, self.try_render(), self.render_svg())
    }
}

/// How many of `n` series get a legend row in axes `height` px tall (the others are summed up
/// as "+ N more" in the last row that fits).
fn legend_rows(n: usize, height: i32) -> usize {
    let fit = (((height - 30) / 22).max(2)) as usize;
    if n <= fit { n } else { fit - 1 }
}

/// Where series `k` of `n` gets its markers: [`MARKERS`] points spread over [`x_lo`, `x_hi`],
/// shifted by k/n of their spacing so that overlapping series show theirs side by side (the
/// point nearest each time); a lone point gets one.
fn marker_points(
    points: &[(f64, f64)],
    x_lo: f64,
    x_hi: f64,
    k: usize,
    n: usize,
) -> Vec<(f64, f64)> {
    if points.len() <= 1 {
        return points.to_vec();
    }
    let spacing = (x_hi - x_lo) / MARKERS as f64;
    let mut out: Vec<(f64, f64)> = Vec::new();
    for j in 0..MARKERS {
        let t = x_lo + (j as f64 + (k as f64 + 0.5) / n.max(1) as f64) * spacing;
        let nearest = points
            .iter()
            .copied()
            .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()));
        if let Some(p) = nearest
            && (p.0 - t).abs() <= 0.5 * spacing
            && out.last() != Some(&p)
        {
            out.push(p);
        }
    }
    out
}

/// The plots of the bubbles' history (paper Figs. 4–7), each with the file name `run` gives
/// its PNG: `bubble_x.png`, `bubble_y.png`, `bubble_vx.png`, `bubble_radius.png`,
/// `bubble_fy_hydro.png` (the SVG beside each has the same stem, [`raster::svg_path`]). One curve
/// per bubble id, in id order; rows may come in any order of ids but in time order per bubble
/// (as `bubbles.csv` has them).
pub fn bubble_plots(rows: &[BubbleRow]) -> Vec<(&'static str, Plot)> {
    let mut ids: Vec<u64> = rows.iter().map(|r| r.id).collect();
    ids.sort_unstable();
    ids.dedup();
    quantities_over_time(rows, &ids, &BUBBLE_QUANTITIES)
}

/// One quantity of `bubbles.csv` to plot: file name, title, axis name and unit, the column.
struct Quantity {
    file: &'static str,
    title: &'static str,
    name: &'static str,
    unit: &'static str,
    value: fn(&BubbleRow) -> f64,
}

/// The bubble plots of issue 7 (paper Figs. 4–7, 9–12, 14–17).
const BUBBLE_QUANTITIES: [Quantity; 5] = [
    Quantity {
        file: "bubble_x.png",
        title: "Bubble position x",
        name: "x",
        unit: "m",
        value: |r| r.x,
    },
    Quantity {
        file: "bubble_y.png",
        title: "Bubble position y",
        name: "y",
        unit: "m",
        value: |r| r.y,
    },
    Quantity {
        file: "bubble_vx.png",
        title: "Bubble velocity vₓ",
        name: "vₓ",
        unit: "m/s",
        value: |r| r.vx,
    },
    Quantity {
        file: "bubble_radius.png",
        title: "Bubble radius R",
        name: "R",
        unit: "m",
        value: |r| r.radius,
    },
    Quantity {
        file: "bubble_fy_hydro.png",
        title: "Vertical hydrodynamic force on the bubble",
        name: "Fy",
        unit: "N",
        value: |r| r.fy_hydro,
    },
];

/// One plot per quantity, one series per id.
fn quantities_over_time(
    rows: &[BubbleRow],
    ids: &[u64],
    quantities: &[Quantity],
) -> Vec<(&'static str, Plot)> {
    quantities
        .iter()
        .map(|q| {
            let series = ids
                .iter()
                .map(|&id| Series {
                    label: format!("bubble {id}"),
                    points: rows
                        .iter()
                        .filter(|r| r.id == id)
                        .map(|r| (r.t, (q.value)(r)))
                        .collect(),
                })
                .collect();
            let plot = Plot {
                title: q.title.to_string(),
                x: Axis::fixed("t", "s"),
                y: Axis::new(q.name, q.unit),
                series,
            };
            (q.file, plot)
        })
        .collect()
}

/// Writes [`bubble_plots`] into `dir` (created if needed), each as PNG with the SVG beside it,
/// and returns the paths of the PNG files.
pub fn write_bubble_plots(dir: &Path, rows: &[BubbleRow]) -> Result<Vec<PathBuf>, OutputError> {
    bubble_plots(rows)
        .into_iter()
        .map(|(file, plot)| {
            let path = dir.join(file);
            plot.write(&path).map(|()| path)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn has(c: &Canvas, colour: Rgb) -> bool {
        c.pixels().chunks(3).any(|p| p == colour)
    }

    fn count(c: &Canvas, colour: Rgb) -> usize {
        c.pixels().chunks(3).filter(|p| *p == colour).count()
    }

    fn decoded_size(png: &[u8]) -> (u32, u32) {
        let reader = png::Decoder::new(std::io::Cursor::new(png))
            .read_info()
            .unwrap();
        reader.info().size()
    }

    #[test]
    fn nice_steps_ticks_and_significant_digits() {
        assert_eq!(nice_step(1.0, 5), 0.2);
        assert_eq!(nice_step(7.0, 6), 2.0);
        assert_eq!(nice_step(0.03, 6), 0.005);
        assert_eq!(nice_step(0.0, 6), 1.0);
        assert_eq!(nice_step(f64::NAN, 6), 1.0);
        assert_eq!(ticks(-0.1, 0.45, 0.2), vec![0.0, 0.2, 0.4]);
        assert_eq!(ticks(-1.0, 1.0, 1.0), vec![-1.0, 0.0, 1.0]);
        assert_eq!(format_sig(2.0 / 3.0, 3), "0.667");
        assert_eq!(format_sig(12.345, 3), "12.3");
        assert_eq!(format_sig(1.5e-6, 3), "1.5e-6");
        assert_eq!(format_sig(-250000.0, 2), "-2.5e5");
        assert_eq!(format_sig(0.5, 3), "0.5");
        assert_eq!(superscript(-6), "⁻⁶");
    }

    #[test]
    fn tick_labels_have_the_digits_the_step_needs_and_the_unit_its_prefix() {
        let time = AxisTicks::new(0.0, 0.3, 6, &Axis::fixed("t", "s"));
        assert_eq!(time.labels[..3], ["0.00", "0.05", "0.10"]);
        assert_eq!(time.title, "t (s)");
        let y = AxisTicks::new(0.0, 0.1, 5, &Axis::new("y", "m"));
        assert_eq!(y.labels, ["0", "20", "40", "60", "80", "100"]);
        assert_eq!(y.title, "y (mm)");
        let force = AxisTicks::new(-1.6e-6, 0.1e-6, 5, &Axis::new("Fy", "N"));
        assert_eq!(force.labels, ["−1.5", "−1.0", "−0.5", "0.0"]);
        assert_eq!(force.title, "Fy (µN)");
        let radius = AxisTicks::new(1e-3, 1.03e-3, 5, &Axis::new("R", "m"));
        assert_eq!(radius.labels[..2], ["1.00", "1.01"]);
        assert_eq!(radius.title, "R (mm)");
        // A radius that changes by 4 nm out of 1 mm: an offset, not "1.000004".
        let tiny = AxisTicks::new(1e-3 - 2e-10, 1e-3 + 4.2e-9, 5, &Axis::new("R", "m"));
        assert_eq!(tiny.labels, ["0", "1", "2", "3", "4"]);
        assert_eq!(tiny.title, "R − 1 mm (nm)");
        // Without a prefix, a power of ten goes into the unit.
        let fast = AxisTicks::new(0.0, 3e-6, 3, &Axis::fixed("t", "s"));
        assert_eq!(fast.labels, ["0", "1", "2", "3"]);
        assert_eq!(fast.title, "t (10⁻⁶ s)");
        assert_eq!(
            AxisTicks::new(-1.0, 1.0, 4, &Axis::fixed("c", "")).title,
            "c"
        );
        let slow = AxisTicks::new(-1e-4, 1e-4, 4, &Axis::fixed("v", "m/s"));
        assert_eq!(
            (slow.label(-1e-20), slow.title.as_str()),
            ("0.0".into(), "v (10⁻⁴ m/s)")
        );
    }

    fn three_bubbles() -> Plot {
        Plot {
            title: "Bubble position y".into(),
            x: Axis::fixed("t", "s"),
            y: Axis::new("y", "m"),
            series: (0..3)
                .map(|b| Series {
                    label: format!("bubble {b}"),
                    points: (0..50)
                        .map(|k| (k as f64 * 0.01, 0.01 * b as f64 + 1e-4 * k as f64))
                        .collect(),
                })
                .collect(),
        }
    }

    #[test]
    fn plot_has_its_size_axes_legend_and_distinct_curves() {
        let plot = three_bubbles();
        let c = plot.render();
        assert_eq!((c.width(), c.height()), (PLOT_WIDTH, PLOT_HEIGHT));
        for colour in &PALETTE[..3] {
            assert!(has(&c, *colour), "{colour:?} missing");
        }
        assert!(!has(&c, PALETTE[3]));
        assert!(has(&c, [0, 0, 0]));
        let png = c.encode_png().unwrap();
        assert_eq!(decoded_size(&png), (800, 500));
        // Deterministic: the same plot gives the same bytes.
        assert_eq!(plot.render().encode_png().unwrap(), png);
        let svg = plot.render_svg().unwrap();
        for text in [
            "Bubble position y",
            "t (s)",
            "y (mm)",
            "bubble 2",
            "0.4",
            "20",
        ] {
            assert!(
                svg.contains(&format!(">\n{text}\n</text>")),
                "{text} missing"
            );
        }
        // Many bubbles: the legend is cut short.
        let mut many = plot.clone();
        many.series = (0..40)
            .map(|b| Series {
                label: format!("bubble {b}"),
                points: vec![(0.0, b as f64), (1.0, b as f64 + 1.0)],
            })
            .collect();
        let svg = many.render_svg().unwrap();
        assert!(svg.contains("bubble 0\n") && !svg.contains("bubble 39\n"));
        let more = svg.lines().find(|l| l.starts_with("+ ")).expect("+ N more");
        assert!(more.ends_with(" more"), "{more}");
    }

    #[test]
    fn overlapping_curves_stay_visible() {
        // Two mirror-image bubbles with the same y: both colours show, with markers of their own.
        let mut plot = three_bubbles();
        plot.series.truncate(2);
        plot.series[1].points = plot.series[0].points.clone();
        let c = plot.render();
        let (first, second) = (count(&c, PALETTE[0]), count(&c, PALETTE[1]));
        assert!(first > 300 && second > 300, "{first} and {second} pixels");
        let svg = plot.render_svg().unwrap();
        // The second series is dashed: many short polylines, the first one long one.
        let polylines = |colour: &str| svg.matches(&format!("stroke=\"{colour}\"")).count();
        assert!(
            polylines("#FF7F0E") > 5 * polylines("#1F77B4").max(1) / 2,
            "{svg}"
        );
    }

    #[test]
    fn the_svg_is_written_beside_the_png_with_greek_text() {
        let plot = Plot {
            title: "Wall stress τ against time, ρ = 1000 kg/m³".into(),
            x: Axis::fixed("t", "s"),
            y: Axis::new("τ", "Pa"),
            series: vec![Series {
                label: "τ_w".into(),
                points: (0..100)
                    .map(|k| (k as f64 * 1e-3, 2e-6 * k as f64))
                    .collect(),
            }],
        };
        let dir = crate::output::test_dir("plot-svg");
        let path = dir.join("tau.png");
        plot.write(&path).unwrap();
        assert_eq!(decoded_size(&std::fs::read(&path).unwrap()), (800, 500));
        let svg = std::fs::read_to_string(dir.join("tau.svg")).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("width=\"800\" height=\"500\""));
        let texts: Vec<&str> = svg.split("<text").skip(1).collect();
        assert!(texts.iter().any(|t| t.contains(">\nτ (µPa)\n")), "{svg}");
        assert!(texts.iter().any(|t| t.contains("ρ = 1000 kg/m³")), "{svg}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn constant_series_single_point_and_empty_plot_draw_without_nan() {
        let one = |points: Vec<(f64, f64)>| Plot {
            title: "t".into(),
            x: Axis::fixed("t", "s"),
            y: Axis::new("R", "m"),
            series: vec![Series {
                label: "bubble 0".into(),
                points,
            }],
        };
        let constant = one((0..20).map(|k| (k as f64, 2.5e-3)).collect()).render();
        assert!(has(&constant, PALETTE[0]));
        let zero = one((0..20).map(|k| (k as f64, 0.0)).collect()).render();
        assert!(has(&zero, PALETTE[0]));
        let single = one(vec![(0.0, 1e-3)]).render();
        assert!(
            has(&single, PALETTE[0]),
            "a single point is drawn as a marker"
        );
        let broken = one(vec![
            (0.0, 1.0),
            (1.0, f64::NAN),
            (2.0, 2.0),
            (3.0, f64::INFINITY),
        ]);
        assert!(has(&broken.render(), PALETTE[0]));
        assert!(!broken.render_svg().unwrap().contains("NaN"));
        let empty = one(vec![]).render();
        assert!(has(&empty, [0, 0, 0]), "axes and labels are drawn");
    }

    #[test]
    fn long_series_are_thinned_to_their_envelope_and_split_at_gaps() {
        let points: Vec<(f64, f64)> = (0..10_000)
            .map(|k| {
                let t = k as f64 * 1e-4;
                (t, if k == 5000 { f64::NAN } else { (1e3 * t).sin() })
            })
            .collect();
        let runs = thinned_runs(&points, 0.0, 1.0, 100);
        assert_eq!(runs.len(), 2);
        assert!(runs.iter().map(Vec::len).sum::<usize>() <= 4 * 102);
        let high = |r: &[(f64, f64)]| r.iter().fold(f64::MIN, |m, p| m.max(p.1));
        assert!(high(&runs[0]) > 0.999 && high(&runs[1]) > 0.999);
        assert_eq!(runs[0][0], points[0]);
        assert_eq!(*runs[1].last().unwrap(), points[9999]);
        // The legend goes where the curves are not.
        let low_left: Vec<(f64, f64)> = (0..100).map(|k| (k as f64 / 100.0, 0.1)).collect();
        assert_eq!(
            legend_corner(&low_left, 0.3, 0.3),
            SeriesLabelPosition::UpperRight
        );
        let high_right: Vec<(f64, f64)> = (0..100).map(|k| (k as f64 / 100.0, 0.9)).collect();
        assert_eq!(
            legend_corner(&high_right, 0.3, 0.3),
            SeriesLabelPosition::LowerRight
        );
    }

    #[test]
    fn bubble_plots_are_the_five_quantities_one_curve_per_bubble() {
        let rows: Vec<BubbleRow> = (0..30)
            .flat_map(|step| {
                (0..2).map(move |id| BubbleRow {
                    t: step as f64 * 1e-2,
                    step,
                    id,
                    x: 0.01 + id as f64 * 0.01,
                    y: 0.005 + step as f64 * 1e-4,
                    vx: 0.0,
                    vy: 1e-2,
                    radius: 1e-3 * (1.0 + step as f64 * 1e-3),
                    fx_hydro: 0.0,
                    fy_hydro: -1e-6 * step as f64,
                })
            })
            .collect();
        let plots = bubble_plots(&rows);
        let names: Vec<&str> = plots.iter().map(|p| p.0).collect();
        assert_eq!(
            names,
            [
                "bubble_x.png",
                "bubble_y.png",
                "bubble_vx.png",
                "bubble_radius.png",
                "bubble_fy_hydro.png"
            ]
        );
        for (_, p) in &plots {
            assert_eq!(p.series.len(), 2);
            assert_eq!(p.series[1].label, "bubble 1");
            assert_eq!(p.series[1].points.len(), 30);
            assert_eq!(p.x, Axis::fixed("t", "s"));
        }
        assert_eq!(plots[4].1.y, Axis::new("Fy", "N"));
        assert_eq!(plots[1].1.series[0].points[2], (0.02, 0.005 + 2e-4));
        let dir = crate::output::test_dir("plots");
        let written = write_bubble_plots(&dir, &rows[..4]).unwrap();
        assert_eq!(written.len(), 5);
        for png in &written {
            assert!(
                png.exists() && raster::svg_path(png).exists(),
                "{}",
                png.display()
            );
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
