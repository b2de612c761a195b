//! The study's plot: error (%) against wall time (s), both axes logarithmic, one dot per
//! finished setting coloured by its axis, the Pareto front joined by a line and ringed, the
//! settings that diverged or failed as crosses in a strip above the axes (at their wall time to
//! the divergence), and the reference's own estimated error as a dashed line. The reference
//! itself has no error to plot and is left out.

use super::{Axis, Outcome, StudyResult};
use ebullition_io::output::OutputError;
use ebullition_io::output::font;
use ebullition_io::output::plot::{PALETTE, format_sig};
use ebullition_io::output::raster::{BLACK, Canvas, Edge, Rgb, WHITE};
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
const AXES: [Axis; 9] = [
    Axis::Base,
    Axis::Tau,
    Axis::Spacing,
    Axis::Markers,
    Axis::Ibm,
    Axis::Collision,
    Axis::Kernel,
    Axis::Combo,
    Axis::Paper,
];

/// The colour of an axis.
fn colour(axis: Axis) -> Rgb {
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

impl StudyPlot {
    /// Draws the plot on a [`WIDTH`] × [`HEIGHT`] canvas.
    pub fn render(&self) -> Canvas {
        let mut c = Canvas::new(WIDTH, HEIGHT, WHITE);
        let ts = 2;
        let line = (font::LINE_HEIGHT * ts) as i64;
        let glyph_h = (font::GLYPH_HEIGHT * ts) as i64;
        let (w, h) = (WIDTH as i64, HEIGHT as i64);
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

        let left = 110;
        let right = w - 200; // the legend sits to the right of the axes
        let strip = 28; // the "diverged" strip above the axes
        let top = 12 + line + 8 + strip;
        let bottom = h - (2 * line + 24);
        let (pw, ph) = ((right - left) as f64, (bottom - top) as f64);
        let px = |x: f64| left as f64 + (x.max(1e-300).log10() - x_lo) / (x_hi - x_lo) * pw;
        let py = |y: f64| bottom as f64 - (y.max(floor).log10() - y_lo) / (y_hi - y_lo) * ph;

        let grid: Rgb = [225, 225, 225];
        for v in log_ticks(y_lo, y_hi) {
            let y = py(v).round() as i64;
            c.fill_rect(left, y, right - left, 1, grid);
            c.fill_rect(left - 5, y, 5, 1, BLACK);
            let label = format_sig(v, 2);
            let lw = font::text_width(&label, ts) as i64;
            c.text(left - 9 - lw, y - glyph_h / 2, &label, ts, BLACK);
        }
        for v in log_ticks(x_lo, x_hi) {
            let x = px(v).round() as i64;
            c.fill_rect(x, top, 1, bottom - top, grid);
            c.fill_rect(x, bottom, 1, 5, BLACK);
            let label = format_sig(v, 2);
            let lw = font::text_width(&label, ts) as i64;
            c.text(x - lw / 2, bottom + 8, &label, ts, BLACK);
        }

        // The reference's own error, dashed.
        if let Some(e) = self.reference_error_pct {
            let y = py(e);
            let mut x = left as f64;
            while x < right as f64 {
                c.line(x, y, (x + 8.0).min(right as f64), y, 1.5, [90, 90, 90]);
                x += 16.0;
            }
            c.text(
                left + 6,
                y as i64 - font::LINE_HEIGHT as i64 - 2,
                "reference's own error (Richardson)",
                1,
                [90, 90, 90],
            );
        }

        // The Pareto front, in order of cost.
        let mut front: Vec<(f64, f64)> = self
            .points
            .iter()
            .filter(|p| p.pareto)
            .filter_map(|p| p.error_pct.map(|e| (px(p.wall_s), py(e))))
            .collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        for pair in front.windows(2) {
            c.line(pair[0].0, pair[0].1, pair[1].0, pair[1].1, 2.0, BLACK);
        }

        // The points and their labels.
        let strip_y = (top - strip / 2) as f64;
        for p in &self.points {
            let x = px(p.wall_s);
            let col = colour(p.axis);
            match p.error_pct {
                Some(e) => {
                    let y = py(e);
                    if p.pareto {
                        c.ring(x, y, 8.0, 2.0, BLACK, Edge::Smooth);
                    }
                    c.fill_circle(x, y, 5.0, col, Edge::Smooth);
                    let ink = if p.pareto { BLACK } else { [110, 110, 110] };
                    c.text(x as i64 + 9, y as i64 - 4, &p.label, 1, ink);
                }
                None => {
                    c.line(x - 5.0, strip_y - 5.0, x + 5.0, strip_y + 5.0, 2.0, col);
                    c.line(x - 5.0, strip_y + 5.0, x + 5.0, strip_y - 5.0, 2.0, col);
                    c.text(
                        x as i64 + 8,
                        strip_y as i64 - 4,
                        &p.label,
                        1,
                        [110, 110, 110],
                    );
                }
            }
        }
        c.rect(left, top, right - left + 1, bottom - top + 1, BLACK);
        c.text(
            right + 12,
            strip_y as i64 - 4,
            "<- diverged / failed",
            1,
            [110, 110, 110],
        );

        // Axis labels, title, legend.
        let x_label = "wall time (s)";
        let xw = font::text_width(x_label, ts) as i64;
        c.text(
            left + (right - left - xw) / 2,
            bottom + 8 + line + 4,
            x_label,
            ts,
            BLACK,
        );
        c.text(12, 12 + line, "error (%)", ts, BLACK);
        let tw = font::text_width(&self.title, ts) as i64;
        c.text((w - tw) / 2, 8, &self.title, ts, BLACK);

        let present: Vec<Axis> = AXES
            .iter()
            .copied()
            .filter(|a| self.points.iter().any(|p| p.axis == *a))
            .collect();
        let entries: Vec<(String, Option<Rgb>)> = present
            .iter()
            .map(|a| (a.name().to_string(), Some(colour(*a))))
            .chain(std::iter::once(("ringed: Pareto front".to_string(), None)))
            .collect();
        let lw = entries
            .iter()
            .map(|(l, _)| font::text_width(l, 1))
            .max()
            .unwrap_or(0) as i64
            + 30;
        let lh = entries.len() as i64 * (font::LINE_HEIGHT as i64 + 3) + 8;
        let (lx, ly) = (right + 12, top);
        c.fill_rect(lx, ly, lw, lh, WHITE);
        c.rect(lx, ly, lw, lh, BLACK);
        for (k, (label, col)) in entries.iter().enumerate() {
            let y = ly + 5 + k as i64 * (font::LINE_HEIGHT as i64 + 3);
            let mid = (y + font::GLYPH_HEIGHT as i64 / 2) as f64;
            match col {
                Some(col) => c.fill_circle(lx as f64 + 12.0, mid, 4.0, *col, Edge::Smooth),
                None => c.ring(lx as f64 + 12.0, mid, 6.0, 2.0, BLACK, Edge::Smooth),
            }
            c.text(lx + 24, y, label, 1, BLACK);
        }
        c
    }

    /// Draws the plot and writes it as a PNG file, atomically.
    pub fn write_png(&self, path: &Path) -> Result<(), OutputError> {
        self.render().write_png(path)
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
        // Something other than white was drawn inside the axes.
        assert!(c.pixels().iter().any(|&b| b != 255));
    }
}
