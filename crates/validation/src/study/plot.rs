//! The study's plot, drawn with plotters as PNG and SVG (`study.png`, `study.svg`): error (%)
//! against wall time (s), both axes logarithmic, one dot per
//! finished setting coloured by its axis, the Pareto front joined by a line and ringed, the
//! settings that diverged or failed as crosses in a strip above the axes (at their wall time to
//! the divergence), and the reference's own estimated error as a dashed line. The reference
//! itself has no error to plot and is left out.

use super::{Axis, Outcome, StudyResult};
use ebullition_io::output::OutputError;
use ebullition_io::output::font::FAMILY;
use ebullition_io::output::plot::{PALETTE, Ticked, format_sig};
use ebullition_io::output::raster::plotters::coord::Shift;
use ebullition_io::output::raster::plotters::element::DashedPathElement;
use ebullition_io::output::raster::plotters::prelude::*;
use ebullition_io::output::raster::plotters::style::text_anchor::{HPos, Pos, VPos};
use ebullition_io::output::raster::{self, Canvas, DrawResult, Rgb, colour, drawing_error};
use std::path::Path;

/// Width of the plot (px).
pub const WIDTH: usize = 900;
/// Height of the plot (px).
pub const HEIGHT: usize = 600;

/// One setting on the plot.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// The setting's label.
    pub label: String,
    /// Its axis (the colour).
    pub axis: Axis,
    /// Wall time (s).
    pub wall_s: f64,
    /// Error (%); `None` for a setting that diverged or failed.
    pub error_pct: Option<f64>,
    /// On the Pareto front.
    pub pareto: bool,
}

/// The plot's content.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyPlot {
    /// The title.
    pub title: String,
    /// The settings (the reference left out).
    pub points: Vec<Point>,
    /// The reference's own estimated error (%), drawn as a dashed line.
    pub reference_error_pct: Option<f64>,
}

/// The axes in colour order.
const AXES: [Axis; 12] = [
    Axis::Base,
    Axis::Tau,
    Axis::Spacing,
    Axis::Markers,
    Axis::Ibm,
    Axis::Collision,
    Axis::Kernel,
    Axis::Combo,
    Axis::Paper,
    Axis::Storage,
    Axis::TauLambda,
    Axis::Seed,
];

/// The colour of an axis.
fn colour_of(axis: Axis) -> Rgb {
    let k = AXES.iter().position(|&a| a == axis).unwrap_or(0);
    PALETTE[k % PALETTE.len()]
}

/// The plot of a study's result.
pub fn study_plot(result: &StudyResult) -> StudyPlot {
    let points = result
        .rows
        .iter()
        .filter(|r| !r.reference)
        .filter(|r| !matches!(r.outcome, Outcome::Ok { .. }) || r.errors.is_some())
        .map(|r| Point {
            label: r.label.clone(),
            axis: r.axis,
            wall_s: r.wall_s,
            error_pct: r.errors.map(|e| 100.0 * e.max()),
            pareto: r.pareto,
        })
        .collect();
    StudyPlot {
        title: format!(
            "{}: error against wall time to t = {} s",
            result.scene,
            format_sig(result.window_s, 3)
        ),
        points,
        reference_error_pct: result
            .reference_error
            .map(|re| 100.0 * re.errors.max())
            .filter(|e| *e > 0.0),
    }
}

/// Decade range [10^lo, 10^hi] around the positive finite values, at least one decade wide.
fn log_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && *v > 0.0) {
        lo = lo.min(v.log10());
        hi = hi.max(v.log10());
    }
    if lo > hi {
        return (-1.0, 1.0);
    }
    let (lo, mut hi) = ((lo - 0.05).floor(), (hi + 0.05).ceil());
    if hi - lo < 1.0 {
        hi = lo + 1.0;
    }
    (lo, hi)
}

/// Tick values on a log axis from 10^lo to 10^hi: the decades, and 2 and 5 times them when
/// the axis spans at most two decades.
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let mut t = Vec::new();
    let fine = hi - lo <= 2.0;
    for d in (lo as i32)..=(hi as i32) {
        let base = 10f64.powi(d);
        t.push(base);
        if fine && (d as f64) < hi {
            t.push(2.0 * base);
            t.push(5.0 * base);
        }
    }
    t
}

/// Grey of the secondary text and the reference line.
const GREY: Rgb = [90, 90, 90];
/// Grey of the labels of points off the Pareto front.
const LIGHT: Rgb = [110, 110, 110];

impl StudyPlot {
    /// Draws the plot on a [`WIDTH`] × [`HEIGHT`] canvas. Panics only if plotters fails on an
    /// in-memory bitmap.
    pub fn render(&self) -> Canvas {
        raster::render_png(WIDTH as u32, HEIGHT as u32, |root| self.draw(root))
            .expect("drawing the study plot in memory")
    }

    /// The plot as an SVG document of [`WIDTH`] × [`HEIGHT`] px.
    pub fn render_svg(&self) -> Result<String, String> {
        raster::render_svg(WIDTH as u32, HEIGHT as u32, &[], |root| self.draw(root))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let d = |r: Result<(), DrawingAreaErrorKind<DB::ErrorType>>| r.map_err(drawing_error);
        let errors: Vec<f64> = self
            .points
            .iter()
            .filter_map(|p| p.error_pct)
            .filter(|e| *e > 0.0)
            .chain(self.reference_error_pct)
            .collect();
        let (x_lo, x_hi) = log_range(self.points.iter().map(|p| p.wall_s));
        let (y_lo, y_hi) = log_range(errors.iter().copied());
        let floor = 10f64.powf(y_lo);
        let tick_style = (FAMILY, 15.0).into_font().color(&BLACK);
        let small = (FAMILY, 12.0).into_font();

        // The axes: the left part of the canvas, the legend to the right of them, the
        // "diverged" strip between the title and the axes.
        let strip = 30;
        let (axes_area, _) = root.split_horizontally(WIDTH as i32 - 200);
        let title = (FAMILY, 19.0)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Center, VPos::Top));
        d(root.draw_text(&self.title, &title, (WIDTH as i32 / 2, 10)))?;
        let mut chart = ChartBuilder::on(&axes_area)
            .margin(10)
            .margin_top(40 + strip)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(
                Ticked::log(10f64.powf(x_lo), 10f64.powf(x_hi), log_ticks(x_lo, x_hi)),
                Ticked::log(floor, 10f64.powf(y_hi), log_ticks(y_lo, y_hi)),
            )
            .map_err(drawing_error)?;
        let label = |v: &f64| format_sig(*v, 2);
        chart
            .configure_mesh()
            .bold_line_style(colour([225, 225, 225]))
            .light_line_style(TRANSPARENT)
            .axis_style(BLACK)
            .x_desc("wall time (s)")
            .y_desc("error (%)")
            .x_label_formatter(&label)
            .y_label_formatter(&label)
            .label_style(tick_style.clone())
            .axis_desc_style((FAMILY, 17.0).into_font().color(&BLACK))
            .draw()
            .map_err(drawing_error)?;
        let (xr, yr) = chart.plotting_area().get_pixel_range();
        let (left, right, top, bottom) = (xr.start, xr.end, yr.start, yr.end);
        let at = |x: f64, y: f64| chart.backend_coord(&(x, y.max(floor)));

        // The reference's own error, dashed.
        if let Some(e) = self.reference_error_pct {
            let (_, y) = at(1.0, e);
            let grey = colour(GREY).stroke_width(2);
            d(root.draw(&DashedPathElement::new(
                vec![(left, y), (right, y)],
                8,
                8,
                grey,
            )))?;
            let text = small
                .color(&colour(GREY))
                .pos(Pos::new(HPos::Left, VPos::Bottom));
            d(root.draw_text(
                "reference's own error (Richardson)",
                &text,
                (left + 6, y - 3),
            ))?;
        }

        // The Pareto front, in order of cost.
        let mut front: Vec<(i32, i32)> = self
            .points
            .iter()
            .filter(|p| p.pareto)
            .filter_map(|p| p.error_pct.map(|e| at(p.wall_s, e)))
            .collect();
        front.sort_by_key(|p| p.0);
        if front.len() > 1 {
            d(root.draw(&PathElement::new(front, BLACK.stroke_width(2))))?;
        }

        // The points and their labels; the settings that did not finish in the strip.
        let strip_y = top - strip / 2;
        let label_at = |ink: Rgb| {
            small
                .color(&colour(ink))
                .pos(Pos::new(HPos::Left, VPos::Center))
        };
        for p in &self.points {
            let col = colour(colour_of(p.axis));
            match p.error_pct {
                Some(e) => {
                    let (x, y) = at(p.wall_s, e);
                    if p.pareto {
                        d(root.draw(&Circle::new((x, y), 8, BLACK.stroke_width(2))))?;
                    }
                    d(root.draw(&Circle::new((x, y), 5, col.filled())))?;
                    let ink = if p.pareto { [0, 0, 0] } else { LIGHT };
                    d(root.draw_text(&p.label, &label_at(ink), (x + 11, y)))?;
                }
                None => {
                    let (x, _) = at(p.wall_s, floor);
                    let y = strip_y;
                    let pen = col.stroke_width(2);
                    d(root.draw(&PathElement::new(vec![(x - 5, y - 5), (x + 5, y + 5)], pen)))?;
                    d(root.draw(&PathElement::new(vec![(x - 5, y + 5), (x + 5, y - 5)], pen)))?;
                    d(root.draw_text(&p.label, &label_at(LIGHT), (x + 9, y)))?;
                }
            }
        }
        d(root.draw(&Rectangle::new(
            [(left, top), (right, bottom)],
            BLACK.stroke_width(1),
        )))?;
        d(root.draw_text(
            "← diverged / failed",
            &label_at(LIGHT),
            (right + 14, strip_y),
        ))?;

        // The legend, right of the axes.
        let present: Vec<Axis> = AXES
            .iter()
            .copied()
            .filter(|a| self.points.iter().any(|p| p.axis == *a))
            .collect();
        let entries: Vec<(String, Option<Rgb>)> = present
            .iter()
            .map(|a| (a.name().to_string(), Some(colour_of(*a))))
            .chain(std::iter::once(("ringed: Pareto front".to_string(), None)))
            .collect();
        let row = 20;
        let (lx, ly) = (right + 14, top);
        let lw = 172;
        let lh = entries.len() as i32 * row + 10;
        d(root.draw(&Rectangle::new(
            [(lx, ly), (lx + lw, ly + lh)],
            WHITE.filled(),
        )))?;
        d(root.draw(&Rectangle::new(
            [(lx, ly), (lx + lw, ly + lh)],
            BLACK.stroke_width(1),
        )))?;
        for (k, (name, col)) in entries.iter().enumerate() {
            let y = ly + 5 + row / 2 + k as i32 * row;
            match col {
                Some(col) => d(root.draw(&Circle::new((lx + 14, y), 5, colour(*col).filled())))?,
                None => d(root.draw(&Circle::new((lx + 14, y), 7, BLACK.stroke_width(2))))?,
            }
            d(root.draw_text(name, &label_at([0, 0, 0]), (lx + 28, y)))?;
        }
        Ok(())
    }

    /// Draws the plot and writes it as a PNG file, with the SVG beside it (same name, `.svg`),
    /// each atomically.
    pub fn write_png(&self, path: &Path) -> Result<(), OutputError> {
        let png = raster::render_png(WIDTH as u32, HEIGHT as u32, |root| self.draw(root));
        raster::write_figure(path, png, self.render_svg())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_ticks_cover_the_range() {
        let t = log_ticks(-1.0, 1.0);
        assert_eq!(t.first().copied(), Some(0.1));
        assert_eq!(t.last().copied(), Some(10.0));
        assert!(t.contains(&0.5) && t.contains(&2.0));
        let wide = log_ticks(-2.0, 2.0);
        assert_eq!(wide.len(), 5);
    }

    #[test]
    fn log_range_is_at_least_a_decade() {
        let (lo, hi) = log_range([3.0, 4.0].into_iter());
        assert!(hi - lo >= 1.0);
        assert!(10f64.powf(lo) <= 3.0 && 10f64.powf(hi) >= 4.0);
        assert_eq!(log_range(std::iter::empty()), (-1.0, 1.0));
    }

    #[test]
    fn a_plot_with_a_diverged_point_renders() {
        let p = StudyPlot {
            title: "t".into(),
            points: vec![
                Point {
                    label: "a".into(),
                    axis: Axis::Tau,
                    wall_s: 2.0,
                    error_pct: Some(1.0),
                    pareto: true,
                },
                Point {
                    label: "b".into(),
                    axis: Axis::Kernel,
                    wall_s: 3.0,
                    error_pct: None,
                    pareto: false,
                },
            ],
            reference_error_pct: Some(0.1),
        };
        let c = p.render();
        assert_eq!((c.width(), c.height()), (WIDTH, HEIGHT));
        // Something other than white was drawn inside the axes, the axes' colours among it.
        assert!(c.pixels().iter().any(|&b| b != 255));
        let has = |rgb: Rgb| c.pixels().chunks(3).any(|px| px == rgb);
        assert!(has(colour_of(Axis::Tau)) && has(colour_of(Axis::Kernel)));
        let svg = p.render_svg().unwrap();
        for text in [
            "wall time (s)",
            "error (%)",
            "a",
            "b",
            "ringed: Pareto front",
        ] {
            assert!(
                svg.contains(&format!(">\n{text}\n</text>")),
                "{text} missing"
            );
        }
    }
}
