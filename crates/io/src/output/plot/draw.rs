//! Drawing a [`Plot`]: the axes' ranges, the thinning of long series, and the rendering as a
//! bitmap or SVG document (and the file pair written from them).

use super::marks::{Look, Mark, legend_corner, legend_rows, marker_points};
use super::scale::AxisTicks;
use super::{GRID, LABEL_SIZE, PLOT_HEIGHT, PLOT_WIDTH, Plot, TICK_SIZE, TITLE_SIZE};
use crate::output::OutputError;
use crate::output::font::FAMILY;
use crate::output::raster::{self, Canvas, DrawResult, Target, colour, drawing_error};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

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
pub(super) fn thinned_runs(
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
