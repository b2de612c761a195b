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

use super::font::FAMILY;
use super::plot::{Axis, AxisTicks};
use super::raster::{self, Canvas, DrawResult, Image, Rgb, Target, colour};
use super::raster::{drawing_error, viridis};
use super::{Bond, Bubble, Grain, OutputError, Region};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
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

/// Font sizes at full scale.
const TITLE_SIZE: f64 = 24.0;
const LABEL_SIZE: f64 = 19.0;
const TICK_SIZE: f64 = 16.0;

/// Where everything sits on the canvas (px).
#[derive(Clone, Debug)]
struct Layout {
    /// Pixels per lattice cell.
    s: f64,
    /// Text and margin scale (smaller for small domains).
    fs: f64,
    /// The domain's left and top edges and its size.
    left: i32,
    top: i32,
    dw: i32,
    dh: i32,
    /// The space for the y axis' labels, left of the domain, and the x axis' below it.
    y_area: i32,
    x_area: i32,
    /// The canvas.
    width: i32,
    height: i32,
    /// The axes' ticks, in mm.
    x_ticks: AxisTicks,
    y_ticks: AxisTicks,
}

/// The pixel width of `text` at `size` (plotters' estimate with the embedded font).
fn text_width(text: &str, size: f64) -> i32 {
    super::font::register();
    (FAMILY, size)
        .into_font()
        .box_size(text)
        .map_or(0, |(w, _)| w as i32)
}

impl Layout {
    fn of(snap: &Snapshot<'_>) -> Self {
        let (nx, ny) = (snap.nx.max(1), snap.ny.max(1));
        let s = pixels_per_cell(nx, ny);
        let dw = ((nx as f64 * s).round() as i32).max(1);
        let dh = ((ny as f64 * s).round() as i32).max(1);
        let fs = if dh >= 300 { 1.0 } else { 0.75 };
        let px = |v: i32| (f64::from(v) * fs).round() as i32;
        let mm = 1e3 * snap.h;
        let x_ticks = AxisTicks::new(
            0.0,
            snap.nx as f64 * mm,
            (dw / 90).max(2) as usize,
            &Axis::fixed("x", "mm"),
        );
        let y_ticks = AxisTicks::new(
            0.0,
            snap.ny as f64 * mm,
            (dh / 90).max(2) as usize,
            &Axis::fixed("y", "mm"),
        );
        let y_label_w = y_ticks
            .labels
            .iter()
            .map(|l| text_width(l, TICK_SIZE * fs))
            .max()
            .unwrap_or(0);
        let y_area = y_label_w + px(48);
        let x_area = px(58);
        let left = px(8) + y_area;
        let top = px(52);
        let width = left + dw + px(16);
        let height = top + dh + x_area;
        Layout {
            s,
            fs,
            left,
            top,
            dw,
            dh,
            y_area,
            x_area,
            width: width.max(left + px(170)),
            height,
            x_ticks,
            y_ticks,
        }
    }

    fn px(&self, v: f64) -> i32 {
        (v * self.fs).round() as i32
    }

    /// World point (x, y) in metres, y up, to canvas pixels, y down.
    fn to_px(&self, h: f64, x: f64, y: f64) -> (f64, f64) {
        let ppm = self.s / h;
        (
            f64::from(self.left) + x * ppm,
            f64::from(self.top + self.dh) - y * ppm,
        )
    }
}

/// The colour bar: its range, ticks and place.
#[derive(Clone, Debug)]
struct Bar {
    lo: f64,
    hi: f64,
    /// The data exceed the range (the bar ends in a triangle).
    saturated: bool,
    ticks: AxisTicks,
    x: i32,
    w: i32,
}

impl Bar {
    /// The bar for `speed` in `range` (the data's when `None`), right of the domain; widens
    /// the layout's canvas to hold it.
    fn new(speed: &[f64], range: Option<(f64, f64)>, layout: &mut Layout) -> Bar {
        let (lo, hi) = valid_range(range.unwrap_or_else(|| speed_range(speed)));
        let (_, max) = finite_range(speed);
        let saturated = max > hi + 1e-9 * hi.abs();
        let ticks = AxisTicks::new(lo, hi, 5, &Axis::fixed("|u|", "m/s"));
        let fs = layout.fs;
        let label_w = ticks
            .labels
            .iter()
            .map(|l| text_width(l, TICK_SIZE * fs))
            .max()
            .unwrap_or(0);
        let title_w = text_width(&ticks.title, LABEL_SIZE * fs);
        let x = layout.left + layout.dw + layout.px(24.0);
        let w = layout.px(22.0);
        let right = (w + layout.px(10.0) + label_w).max(title_w) + layout.px(16.0);
        layout.width = layout.width.max(x + right);
        Bar {
            lo,
            hi,
            saturated,
            ticks,
            x,
            w,
        }
    }
}

/// Where the world point (`x`, `y`) (m, from the domain's lower-left corner, y up) lands on
/// the canvas that [`render`] draws for `snap` (pixels from the top-left corner, y down).
pub fn world_to_pixel(snap: &Snapshot<'_>, x: f64, y: f64) -> (f64, f64) {
    Layout::of(snap).to_px(snap.h, x, y)
}

/// The figure: its layout, colour bar and raster images (field, bar gradient).
struct Figure<'s, 'a> {
    snap: &'s Snapshot<'a>,
    layout: Layout,
    bar: Option<Bar>,
    images: Vec<Image>,
}

impl<'s, 'a> Figure<'s, 'a> {
    fn new(snap: &'s Snapshot<'a>, range: Option<(f64, f64)>) -> Self {
        if let Some(speed) = snap.speed {
            assert_eq!(speed.len(), snap.nx * snap.ny, "speed field is not nx * ny");
        }
        let mut layout = Layout::of(snap);
        let bar = snap.speed.map(|speed| Bar::new(speed, range, &mut layout));
        let mut images = Vec::new();
        if let (Some(speed), Some(bar)) = (snap.speed.filter(|v| !v.is_empty()), &bar) {
            let (nx, ny) = (snap.nx, snap.ny);
            let scale = 1.0 / (bar.hi - bar.lo);
            let mut rgb = Vec::with_capacity(3 * nx * ny);
            for j in (0..ny).rev() {
                for i in 0..nx {
                    let v = speed[i + nx * j];
                    rgb.extend_from_slice(&if v.is_finite() {
                        viridis((v - bar.lo) * scale)
                    } else {
                        NOT_FINITE
                    });
                }
            }
            images.push(Image {
                x: layout.left,
                y: layout.top,
                width: layout.dw as u32,
                height: layout.dh as u32,
                src_width: nx as u32,
                src_height: ny as u32,
                rgb,
            });
            let steps = 256;
            images.push(Image {
                x: bar.x,
                y: layout.top,
                width: bar.w as u32,
                height: layout.dh as u32,
                src_width: 1,
                src_height: steps,
                rgb: (0..steps)
                    .flat_map(|k| viridis(1.0 - (f64::from(k) + 0.5) / f64::from(steps)))
                    .collect(),
            });
        }
        Figure {
            snap,
            layout,
            bar,
            images,
        }
    }

    fn size(&self) -> (u32, u32) {
        (self.layout.width as u32, self.layout.height as u32)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        target: Target,
    ) -> DrawResult {
        let l = &self.layout;
        let snap = self.snap;
        let (w, h) = (l.width, l.height);
        let d = |r: Result<(), DrawingAreaErrorKind<DB::ErrorType>>| r.map_err(drawing_error);
        if let Some(field) = self.images.first() {
            field.draw(root, target, 0)?;
        }

        // The bodies, in pixels, then white over whatever reaches out of the domain.
        let ppm = l.s / snap.h;
        let at = |x: f64, y: f64| {
            let (px, py) = l.to_px(snap.h, x, y);
            (px.round() as i32, py.round() as i32)
        };
        let radius = |r: f64| (r * ppm).round().max(1.0) as u32;
        for g in snap.grains {
            let (c, r) = (at(g.x, g.y), radius(g.radius));
            let fill = match g.region {
                Region::Lower => LOWER_GRAIN,
                Region::Upper => UPPER_GRAIN,
            };
            d(root.draw(&Circle::new(c, r, colour(fill).filled())))?;
            if r >= 3 {
                d(root.draw(&Circle::new(c, r, colour(GRAIN_EDGE).stroke_width(1))))?;
            }
        }
        let bond_w = l.px(2.0).max(1) as u32;
        for b in snap.bonds {
            let style = colour(BOND).stroke_width(bond_w);
            d(root.draw(&PathElement::new(
                vec![at(b.a[0], b.a[1]), at(b.b[0], b.b[1])],
                style,
            )))?;
        }
        for b in snap.bubbles {
            let (c, r) = (at(b.x, b.y), radius(b.radius));
            let rim = (l.px(3.0) as u32).clamp(1, r.max(1));
            d(root.draw(&Circle::new(c, r, colour(BUBBLE).filled())))?;
            d(root.draw(&Circle::new(c, r, colour(BUBBLE_EDGE).stroke_width(rim))))?;
        }
        let paper = WHITE.filled();
        let (x0, y0, x1, y1) = (l.left, l.top, l.left + l.dw, l.top + l.dh);
        for rect in [
            [(0, 0), (w, y0 - 1)],
            [(0, y1), (w, h)],
            [(0, y0 - 1), (x0 - 1, y1)],
            [(x1, y0 - 1), (w, y1)],
        ] {
            d(root.draw(&Rectangle::new(rect, paper)))?;
        }

        // Axes in mm, the frame, the time.
        let fs = l.fs;
        let tick_style = (FAMILY, TICK_SIZE * fs).into_font().color(&BLACK);
        let label_style = (FAMILY, LABEL_SIZE * fs).into_font().color(&BLACK);
        let area = root.clone().shrink(
            (l.left - l.y_area, l.top),
            ((l.y_area + l.dw) as u32, (l.dh + l.x_area) as u32),
        );
        let x_mm = snap.nx as f64 * snap.h * 1e3;
        let y_mm = snap.ny as f64 * snap.h * 1e3;
        let mut chart = ChartBuilder::on(&area)
            .y_label_area_size(l.y_area)
            .x_label_area_size(l.x_area)
            .build_cartesian_2d(l.x_ticks.coord(0.0, x_mm), l.y_ticks.coord(0.0, y_mm))
            .map_err(drawing_error)?;
        let x_label = |v: &f64| l.x_ticks.label(*v);
        let y_label = |v: &f64| l.y_ticks.label(*v);
        chart
            .configure_mesh()
            .disable_mesh()
            .axis_style(TRANSPARENT)
            .set_all_tick_mark_size(l.px(6.0))
            .x_desc(l.x_ticks.title.as_str())
            .y_desc(l.y_ticks.title.as_str())
            .x_label_formatter(&x_label)
            .y_label_formatter(&y_label)
            .label_style(tick_style.clone())
            .axis_desc_style(label_style.clone())
            .draw()
            .map_err(drawing_error)?;
        let frame = BLACK.stroke_width(1);
        d(root.draw(&Rectangle::new([(x0 - 1, y0 - 1), (x1, y1)], frame)))?;
        let title = (FAMILY, TITLE_SIZE * fs)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Center, VPos::Bottom));
        d(root.draw_text(
            &time_label(snap.t),
            &title,
            ((x0 + x1) / 2, y0 - l.px(14.0)),
        ))?;

        // The colour bar.
        if let Some(bar) = &self.bar {
            if let Some(gradient) = self.images.get(1) {
                gradient.draw(root, target, 1)?;
            }
            let (bx, bw) = (bar.x, bar.w);
            d(root.draw(&Rectangle::new([(bx - 1, y0 - 1), (bx + bw, y1)], frame)))?;
            let tick_at = |v: f64| {
                let f = (v - bar.lo) / (bar.hi - bar.lo);
                y1 - 1 - (f * f64::from(l.dh - 1)).round() as i32
            };
            let label = tick_style.pos(Pos::new(HPos::Left, VPos::Center));
            for (&v, text) in bar.ticks.values.iter().zip(&bar.ticks.labels) {
                let y = tick_at(v);
                d(root.draw(&PathElement::new(
                    vec![(bx + bw, y), (bx + bw + l.px(6.0), y)],
                    frame,
                )))?;
                d(root.draw_text(text, &label, (bx + bw + l.px(10.0), y)))?;
            }
            let mut title_y = y0 - l.px(14.0);
            if bar.saturated {
                let tri = l.px(14.0);
                let top_colour = colour(viridis(1.0));
                let corners = vec![
                    (bx - 1, y0 - 2),
                    (bx + bw, y0 - 2),
                    (bx + bw / 2, y0 - 2 - tri),
                ];
                d(root.draw(&Polygon::new(corners.clone(), top_colour.filled())))?;
                let mut outline = corners.clone();
                outline.push(corners[0]);
                d(root.draw(&PathElement::new(outline, frame)))?;
                title_y -= tri - l.px(4.0);
            }
            let bar_title = label_style.pos(Pos::new(HPos::Left, VPos::Bottom));
            d(root.draw_text(&bar.ticks.title, &bar_title, (bx - 1, title_y)))?;
        }
        Ok(())
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A 150 × 300 column (0.05 m × 0.1 m) with a shear flow, four grains (both regions), a
    /// bond and a bubble.
    fn column() -> (Vec<f64>, Vec<Grain>, Vec<Bond>, Vec<Bubble>) {
        let (nx, ny) = (150, 300);
        let speed = (0..nx * ny).map(|k| (k % nx) as f64 * 1e-4).collect();
        let grain = |x, y, radius, region| Grain {
            x,
            y,
            radius,
            region,
        };
        let grains = vec![
            grain(0.01, 0.02, 0.003, Region::Lower),
            grain(0.025, 0.07, 0.003, Region::Upper),
            grain(0.035, 0.02, 0.004, Region::Lower),
            grain(0.035, 0.03, 0.004, Region::Lower),
        ];
        let bonds = vec![Bond {
            a: [0.035, 0.02],
            b: [0.035, 0.03],
        }];
        let bubbles = vec![Bubble {
            id: 0,
            x: 0.02,
            y: 0.085,
            radius: 0.004,
        }];
        (speed, grains, bonds, bubbles)
    }

    fn snapshot<'a>(
        speed: Option<&'a [f64]>,
        grains: &'a [Grain],
        bonds: &'a [Bond],
        bubbles: &'a [Bubble],
        t: f64,
    ) -> Snapshot<'a> {
        Snapshot {
            nx: 150,
            ny: 300,
            h: 1e-3 / 3.0,
            speed,
            grains,
            bonds,
            bubbles,
            t,
        }
    }

    /// The canvas pixel at world point (x, y).
    fn pixel_at(c: &Canvas, snap: &Snapshot<'_>, x: f64, y: f64) -> Rgb {
        let (px, py) = world_to_pixel(snap, x, y);
        c.pixel(px as usize, py as usize)
    }

    fn texts(svg: &str) -> Vec<String> {
        svg.split("<text")
            .skip(1)
            .filter_map(|t| t.split_once(">\n").map(|(_, rest)| rest))
            .filter_map(|t| t.split_once("\n</text>").map(|(text, _)| text.to_string()))
            .collect()
    }

    #[test]
    fn pixel_scale_is_readable_and_capped() {
        assert_eq!(pixels_per_cell(150, 300), 3.0);
        assert_eq!(pixels_per_cell(500, 500), 2.0);
        assert_eq!(pixels_per_cell(10, 20), 50.0);
        assert_eq!(pixels_per_cell(2000, 100), 0.5);
        assert_eq!(time_label(2.0 / 3.0), "t = 0.667 s");
        assert_eq!(time_label(0.0), "t = 0.000 s");
        assert_eq!(time_label(2.5e-4), "t = 2.5e-4 s");
        assert_eq!(speed_range(&[0.0, 0.0]), (0.0, MIN_SPEED_SPAN));
        assert_eq!(speed_range(&[0.1, f64::NAN, 0.3]), (0.0, 0.3));
        assert_eq!(speed_range(&[]), (0.0, MIN_SPEED_SPAN));
        assert_eq!(valid_range((0.2, 0.2)), (0.2, 0.2 + MIN_SPEED_SPAN));
        assert_eq!(valid_range((0.0, f64::NAN)), (0.0, MIN_SPEED_SPAN));
    }

    #[test]
    fn snapshot_has_its_size_and_the_bodies_in_their_colours() {
        let (speed, grains, bonds, bubbles) = column();
        let snap = snapshot(Some(&speed), &grains, &bonds, &bubbles, 2.0 / 3.0);
        let c = render(&snap);
        // 3 px per cell: a 450 × 900 domain plus axes and colour bar, within about 1000 px.
        assert!(c.width() > 450 && c.width() < 750, "{}", c.width());
        assert!(c.height() > 900 && c.height() < 1050, "{}", c.height());
        assert_eq!(pixel_at(&c, &snap, 0.02, 0.085), BUBBLE);
        let near = |x: f64, y: f64, colour: Rgb| {
            let (px, py) = world_to_pixel(&snap, x, y);
            (-2..=2).any(|d| c.pixel((px as i64 + d) as usize, py as usize) == colour)
        };
        assert!(near(0.02 + 0.004, 0.085, BUBBLE_EDGE), "the bubble's rim");
        assert_eq!(pixel_at(&c, &snap, 0.01, 0.02), LOWER_GRAIN);
        assert_eq!(pixel_at(&c, &snap, 0.025, 0.07), UPPER_GRAIN);
        assert!(near(0.01 + 0.003, 0.02, GRAIN_EDGE), "the grain's outline");
        // The bond's midpoint is red.
        let (bx, by) = world_to_pixel(&snap, 0.035, 0.025);
        assert!(
            (-1..=1).any(|dx| c.pixel((bx as i64 + dx) as usize, by as usize) == BOND),
            "no bond at ({bx}, {by})"
        );
        // The fluid, clear of the bodies: slowest in the first column, fastest in the last.
        assert_eq!(pixel_at(&c, &snap, 0.0001, 0.05), viridis(0.0)); // speed 0
        assert_eq!(pixel_at(&c, &snap, 0.0004, 0.05), viridis(1.0 / 149.0));
        assert_eq!(pixel_at(&c, &snap, 0.0499, 0.05), viridis(1.0));
        // None of the bodies' colours is in the colour map.
        for body in [LOWER_GRAIN, UPPER_GRAIN, BOND, BUBBLE, BUBBLE_EDGE] {
            assert!(
                (0..=1000).all(|k| viridis(k as f64 / 1000.0) != body),
                "{body:?}"
            );
        }
        // The PNG decodes to the same size, and the same snapshot gives the same bytes.
        let png = c.encode_png().unwrap();
        let reader = png::Decoder::new(std::io::Cursor::new(&png))
            .read_info()
            .unwrap();
        assert_eq!(reader.info().size(), (c.width() as u32, c.height() as u32));
        assert_eq!(render(&snap).encode_png().unwrap(), png);
    }

    #[test]
    fn the_svg_has_the_field_as_an_image_and_the_labels_as_text() {
        let (speed, grains, bonds, bubbles) = column();
        let snap = snapshot(Some(&speed), &grains, &bonds, &bubbles, 2.0 / 3.0);
        let svg = render_svg(&snap, None).unwrap();
        assert_eq!(svg.matches("<image ").count(), 2, "field and colour bar");
        assert!(svg.contains("data:image/png;base64,"));
        let texts = texts(&svg);
        for want in [
            "t = 0.667 s",
            "|u| (m/s)",
            "x (mm)",
            "y (mm)",
            "0",
            "50",
            "100",
            "0.010",
        ] {
            assert!(texts.iter().any(|t| t == want), "{want} not in {texts:?}");
        }
        // Grains, bubbles (fill and rim) as circles; the bond as a line.
        assert!(svg.matches("<circle").count() >= 2 * grains.len() + 2);
        assert!(svg.contains("stroke=\"#DC1414\""), "the bond");
        // The file pair, the PNG at the size render gives.
        let dir = crate::output::test_dir("snapshot");
        let path = dir.join("snapshot_00000040.png");
        write_snapshot(&path, &snap).unwrap();
        let reader =
            png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()))
                .read_info()
                .unwrap();
        let c = render(&snap);
        assert_eq!(reader.info().size(), (c.width() as u32, c.height() as u32));
        assert_eq!(
            std::fs::read_to_string(dir.join("snapshot_00000040.svg")).unwrap(),
            svg
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_fixed_range_saturates_and_marks_the_bar() {
        let (speed, grains, bonds, bubbles) = column();
        let snap = snapshot(Some(&speed), &grains, &bonds, &bubbles, 1.0);
        let half = 0.5 * 149e-4;
        let c = render_with_range(&snap, Some((0.0, half)));
        assert_eq!(pixel_at(&c, &snap, 0.0001, 0.05), viridis(0.0));
        assert_eq!(pixel_at(&c, &snap, 0.0499, 0.05), viridis(1.0));
        assert_eq!(pixel_at(&c, &snap, 0.03, 0.05), viridis(1.0), "saturated");
        assert_eq!(pixel_at(&c, &snap, 0.0124, 0.05), viridis(37.0 / 74.5));
        let svg = render_svg(&snap, Some((0.0, half))).unwrap();
        assert!(svg.contains("<polygon"), "the bar ends in a triangle");
        assert!(!render_svg(&snap, None).unwrap().contains("<polygon"));
        // A wider fixed range: the same speed is a darker colour than in its own range.
        let wide = render_with_range(&snap, Some((0.0, 1.0)));
        assert_eq!(pixel_at(&wide, &snap, 0.0499, 0.05), viridis(149e-4));
    }

    #[test]
    fn dem_only_snapshot_has_a_white_background_and_no_colour_bar() {
        let (speed, mut grains, bonds, bubbles) = column();
        // A grain across the top edge is cut at the frame, not drawn over the time label.
        grains.push(Grain {
            x: 0.025,
            y: 0.1,
            radius: 0.01,
            region: Region::Upper,
        });
        let snap = snapshot(None, &grains, &bonds, &bubbles, 0.0);
        let c = render(&snap);
        assert_eq!(pixel_at(&c, &snap, 0.01, 0.05), raster::WHITE);
        assert_eq!(pixel_at(&c, &snap, 0.025, 0.099), UPPER_GRAIN);
        assert_eq!(pixel_at(&c, &snap, 0.017, 0.1015), raster::WHITE);
        assert_eq!(pixel_at(&c, &snap, 0.025, 0.07), UPPER_GRAIN);
        assert_eq!(pixel_at(&c, &snap, 0.02, 0.085), BUBBLE);
        // Narrower than with a colour bar, and some ink (outlines, text) besides the bodies.
        let with_fluid = render(&snapshot(Some(&speed), &grains, &bonds, &bubbles, 0.0));
        assert!(
            c.width() + 60 < with_fluid.width(),
            "{} vs {}",
            c.width(),
            with_fluid.width()
        );
        assert!(c.pixels().chunks(3).any(|p| p == raster::BLACK));
        let svg = render_svg(&snap, None).unwrap();
        assert!(!svg.contains("<image") && !texts(&svg).contains(&"|u| (m/s)".to_string()));
    }

    #[test]
    fn uniform_or_non_finite_speed_does_not_divide_by_zero() {
        let speed = vec![0.0; 20 * 10];
        let mut with_nan = speed.clone();
        with_nan[3 + 20 * 9] = f64::NAN;
        let snap = |field| Snapshot {
            nx: 20,
            ny: 10,
            h: 0.01,
            speed: Some(field),
            grains: &[],
            bonds: &[],
            bubbles: &[],
            t: 0.0,
        };
        for field in [&speed, &with_nan] {
            let c = render(&snap(field));
            assert_eq!(pixel_at(&c, &snap(field), 0.15, 0.05), viridis(0.0));
            // The still fluid's bar runs from 0 to MIN_SPEED_SPAN, not from 0 to 0.
            let texts = texts(&render_svg(&snap(field), None).unwrap());
            assert!(texts.contains(&"0.0010".to_string()), "{texts:?}");
        }
        let c = render(&snap(&with_nan));
        assert_eq!(pixel_at(&c, &snap(&with_nan), 0.035, 0.095), NOT_FINITE);
        // An empty lattice draws an empty frame.
        let empty = Snapshot {
            nx: 0,
            ny: 5,
            h: 0.01,
            speed: Some(&[]),
            grains: &[],
            bonds: &[],
            bubbles: &[],
            t: 0.0,
        };
        assert!(render(&empty).width() > 0);
        assert!(render_svg(&empty, None).is_ok());
    }
}
