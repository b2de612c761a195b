//! The drawing behind a snapshot: where the domain, axes and colour bar sit on the canvas,
//! the field and bar gradient as raster images, and the drawing of bodies, axes and text.

use super::{
    BOND, BUBBLE, BUBBLE_EDGE, GRAIN_EDGE, LOWER_GRAIN, NOT_FINITE, Snapshot, UPPER_GRAIN,
    finite_range, pixels_per_cell, speed_range, time_label, valid_range,
};
use crate::output::Region;
use crate::output::font::{self, FAMILY};
use crate::output::plot::{Axis, AxisTicks};
use crate::output::raster::{DrawResult, Image, Target, colour, drawing_error, viridis};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Font sizes at full scale.
const TITLE_SIZE: f64 = 24.0;
const LABEL_SIZE: f64 = 19.0;
const TICK_SIZE: f64 = 16.0;

/// Where everything sits on the canvas (px).
#[derive(Clone, Debug)]
pub(super) struct Layout {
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
    font::register();
    (FAMILY, size)
        .into_font()
        .box_size(text)
        .map_or(0, |(w, _)| w as i32)
}

impl Layout {
    pub(super) fn of(snap: &Snapshot<'_>) -> Self {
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
    pub(super) fn to_px(&self, h: f64, x: f64, y: f64) -> (f64, f64) {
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

/// The figure: its layout, colour bar and raster images (field, bar gradient).
pub(super) struct Figure<'s, 'a> {
    snap: &'s Snapshot<'a>,
    layout: Layout,
    bar: Option<Bar>,
    pub(super) images: Vec<Image>,
}

impl<'s, 'a> Figure<'s, 'a> {
    pub(super) fn new(snap: &'s Snapshot<'a>, range: Option<(f64, f64)>) -> Self {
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

    pub(super) fn size(&self) -> (u32, u32) {
        (self.layout.width as u32, self.layout.height as u32)
    }

    pub(super) fn draw<DB: DrawingBackend>(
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
