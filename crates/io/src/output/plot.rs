//! Line plots like the paper's Figs. 4–7: one or more series against time, with a framed axis
//! box, grid lines at "nice" ticks (1, 2 or 5 × 10^k, [`nice_step`]) labelled with their values,
//! axis labels with units, a title, and a legend when there are several series.
//!
//! [`bubble_plots`] makes the set `ebullition run` writes from the rows of `bubbles.csv`:
//! x, y, vx, radius and the vertical hydrodynamic force of each bubble against time, one curve
//! per bubble; [`write_bubble_plots`] writes them as PNG files.
//!
//! Degenerate data draws without dividing by zero: a constant series gets a range around its
//! value, a single point is drawn as a dot, non-finite values are left out (breaking the line).

use super::csv::BubbleRow;
use super::raster::{BLACK, Canvas, Edge, Rgb, WHITE};
use super::{OutputError, font};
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
/// Text scale (font pixels are 2 × 2 canvas pixels).
const TS: usize = 2;

/// One curve: its legend label and its points (x, y) in the plot's units, in drawing order.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// The legend label, e.g. `bubble 0`.
    pub label: String,
    /// The points (x, y), e.g. (t in s, y in m).
    pub points: Vec<(f64, f64)>,
}

/// A line plot.
#[derive(Clone, Debug, PartialEq)]
pub struct Plot {
    /// The title, above the axes.
    pub title: String,
    /// The x axis label with its unit, e.g. `t (s)`.
    pub x_label: String,
    /// The y axis label with its unit, e.g. `y (m)`.
    pub y_label: String,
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
    // 10^exp and m × 10^exp, each rounded once (so 5 × 10⁻³ is the double nearest 0.005).
    let times_ten_to = |m: f64| {
        if exp >= 0 {
            m * 10f64.powi(exp)
        } else {
            m / 10f64.powi(-exp)
        }
    };
    let norm = raw / times_ten_to(1.0);
    let m = if norm <= 1.0 {
        1.0
    } else if norm <= 2.0 {
        2.0
    } else if norm <= 5.0 {
        5.0
    } else {
        10.0
    };
    times_ten_to(m)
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

/// How the tick labels of one axis are written: with `decimals` decimals, after taking the
/// power of ten `exponent` out of all of them (shown once, beside the axis label).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct TickFormat {
    decimals: usize,
    exponent: i32,
}

impl TickFormat {
    /// The format for ticks `step` apart, the largest of magnitude `largest`: plain decimals
    /// when the step is at least 10⁻³ and the values below 10⁵, else a common power of ten.
    fn new(step: f64, largest: f64) -> Self {
        let step_exp = step.log10().floor() as i32;
        if step >= 1e-3 && largest < 1e5 {
            TickFormat {
                decimals: (-step_exp).max(0) as usize,
                exponent: 0,
            }
        } else {
            let exponent = if largest > 0.0 {
                largest.log10().floor() as i32
            } else {
                step_exp
            };
            TickFormat {
                decimals: (exponent - step_exp).max(0) as usize,
                exponent,
            }
        }
    }

    /// The label of tick value `v`.
    fn label(self, v: f64) -> String {
        let m = v / 10f64.powi(self.exponent);
        let decimals = self.decimals;
        let s = format!("{m:.decimals$}");
        // Rounding can leave "-0.0" for a value that is zero at this precision.
        if s.trim_start_matches('-')
            .bytes()
            .all(|b| b == b'0' || b == b'.')
        {
            s.trim_start_matches('-').to_string()
        } else {
            s
        }
    }

    /// The axis label with the common power of ten, if any: `Fy hydro (N)  x 1e-6`.
    fn axis_label(self, label: &str) -> String {
        if self.exponent == 0 {
            label.to_string()
        } else {
            format!("{label}  x 1e{}", self.exponent)
        }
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

impl Plot {
    /// Draws the plot on a [`PLOT_WIDTH`] × [`PLOT_HEIGHT`] canvas.
    pub fn render(&self) -> Canvas {
        let (w, h) = (PLOT_WIDTH as i64, PLOT_HEIGHT as i64);
        let mut c = Canvas::new(PLOT_WIDTH, PLOT_HEIGHT, WHITE);
        let line = (font::LINE_HEIGHT * TS) as i64;
        let glyph_h = (font::GLYPH_HEIGHT * TS) as i64;
        let pad = 12;

        let points = || self.series.iter().flat_map(|s| s.points.iter().copied());
        let (x_lo, x_hi) = axis_range(points().map(|p| p.0), 0.0);
        let (y_lo, y_hi) = axis_range(points().map(|p| p.1), 0.05);
        let (x_step, y_step) = (nice_step(x_hi - x_lo, 6), nice_step(y_hi - y_lo, 5));
        let (x_ticks, y_ticks) = (ticks(x_lo, x_hi, x_step), ticks(y_lo, y_hi, y_step));
        let largest = |t: &[f64]| t.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let x_format = TickFormat::new(x_step, largest(&x_ticks));
        let y_format = TickFormat::new(y_step, largest(&y_ticks));
        let y_labels: Vec<String> = y_ticks.iter().map(|&v| y_format.label(v)).collect();
        let y_label_w = y_labels
            .iter()
            .map(|l| font::text_width(l, TS))
            .max()
            .unwrap_or(0) as i64;

        // The axis box.
        let left = pad + y_label_w + 10;
        let right = w - 3 * pad;
        let top = pad + 2 * line + 6;
        let bottom = h - (pad + 2 * line + 10);
        let (pw, ph) = (right - left, bottom - top);
        let px = |x: f64| left as f64 + (x - x_lo) / (x_hi - x_lo) * pw as f64;
        let py = |y: f64| bottom as f64 - (y - y_lo) / (y_hi - y_lo) * ph as f64;

        // Grid and ticks.
        for (&v, label) in y_ticks.iter().zip(&y_labels) {
            let y = py(v).round() as i64;
            c.fill_rect(left, y, pw, 1, GRID);
            c.fill_rect(left - 5, y, 5, 1, BLACK);
            let lw = font::text_width(label, TS) as i64;
            c.text(left - 8 - lw, y - glyph_h / 2, label, TS, BLACK);
        }
        for &v in &x_ticks {
            let x = px(v).round() as i64;
            c.fill_rect(x, top, 1, ph, GRID);
            c.fill_rect(x, bottom, 1, 5, BLACK);
            let label = x_format.label(v);
            let lw = font::text_width(&label, TS) as i64;
            c.text(x - lw / 2, bottom + 8, &label, TS, BLACK);
        }

        // The curves.
        for (k, s) in self.series.iter().enumerate() {
            let colour = PALETTE[k % PALETTE.len()];
            let pixels: Vec<(f64, f64)> = s.points.iter().map(|&(x, y)| (px(x), py(y))).collect();
            // A segment with a non-finite end is not drawn ([`Canvas::line`]): the line breaks.
            for pair in pixels.windows(2) {
                let ((x0, y0), (x1, y1)) = (pair[0], pair[1]);
                c.line(x0, y0, x1, y1, 2.0, colour);
            }
            let drawable = s
                .points
                .iter()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .count();
            if drawable == 1 {
                for &(x, y) in pixels.iter().filter(|p| p.0.is_finite() && p.1.is_finite()) {
                    c.fill_circle(x, y, 4.0, colour, Edge::Smooth);
                }
            }
        }
        c.rect(left, top, pw + 1, ph + 1, BLACK);

        // Labels and title.
        let x_label = x_format.axis_label(&self.x_label);
        let x_label_w = font::text_width(&x_label, TS) as i64;
        let x_label_y = bottom + 8 + line + 4;
        c.text(left + (pw - x_label_w) / 2, x_label_y, &x_label, TS, BLACK);
        let y_label = y_format.axis_label(&self.y_label);
        c.text(pad, pad + line + 2, &y_label, TS, BLACK);
        let title_w = font::text_width(&self.title, TS) as i64;
        c.text((w - title_w) / 2, pad, &self.title, TS, BLACK);

        // Legend, top right inside the axes; as many entries as fit, then "+ N more".
        if self.series.len() > 1 {
            let fit = ((ph - 26) / line).max(1) as usize;
            let shown = if self.series.len() <= fit {
                self.series.len()
            } else {
                fit - 1
            };
            let more = (self.series.len() > shown)
                .then(|| format!("+ {} more", self.series.len() - shown));
            let labels = self.series[..shown].iter().map(|s| s.label.as_str());
            let label_w = labels
                .clone()
                .chain(more.as_deref())
                .map(|l| font::text_width(l, TS))
                .max()
                .unwrap_or(0) as i64;
            let rows = (shown + usize::from(more.is_some())) as i64;
            let (lw, lh) = (label_w + 46, rows * line + 10);
            let (lx, ly) = (right - lw - 8, top + 8);
            c.fill_rect(lx, ly, lw, lh, WHITE);
            c.rect(lx, ly, lw, lh, BLACK);
            for (k, label) in labels.enumerate() {
                let y = ly + 6 + k as i64 * line;
                let colour = PALETTE[k % PALETTE.len()];
                let mid = (y + glyph_h / 2) as f64;
                c.line(lx as f64 + 8.0, mid, lx as f64 + 32.0, mid, 3.0, colour);
                c.text(lx + 38, y, label, TS, BLACK);
            }
            if let Some(more) = &more {
                c.text(lx + 38, ly + 6 + shown as i64 * line, more, TS, BLACK);
            }
        }
        c
    }

    /// Draws the plot and writes it as a PNG file, atomically.
    pub fn write_png(&self, path: &Path) -> Result<(), OutputError> {
        self.render().write_png(path)
    }
}

/// The plots of the bubbles' history (paper Figs. 4–7), each with the file name `run` gives
/// it: `bubble_x.png`, `bubble_y.png`, `bubble_vx.png`, `bubble_radius.png`,
/// `bubble_fy_hydro.png`. One curve per bubble id, in id order; rows may come in any order of
/// ids but in time order per bubble (as `bubbles.csv` has them).
pub fn bubble_plots(rows: &[BubbleRow]) -> Vec<(&'static str, Plot)> {
    let mut ids: Vec<u64> = rows.iter().map(|r| r.id).collect();
    ids.sort_unstable();
    ids.dedup();
    quantities_over_time(rows, &ids, &BUBBLE_QUANTITIES)
}

/// One quantity of `bubbles.csv` to plot: file name, title, axis label, and the column.
struct Quantity {
    file: &'static str,
    title: &'static str,
    y_label: &'static str,
    value: fn(&BubbleRow) -> f64,
}

/// The bubble plots of issue 7 (paper Figs. 4–7, 9–12, 14–17).
const BUBBLE_QUANTITIES: [Quantity; 5] = [
    Quantity {
        file: "bubble_x.png",
        title: "Bubble position x",
        y_label: "x (m)",
        value: |r| r.x,
    },
    Quantity {
        file: "bubble_y.png",
        title: "Bubble position y",
        y_label: "y (m)",
        value: |r| r.y,
    },
    Quantity {
        file: "bubble_vx.png",
        title: "Bubble velocity x",
        y_label: "vx (m/s)",
        value: |r| r.vx,
    },
    Quantity {
        file: "bubble_radius.png",
        title: "Bubble radius",
        y_label: "radius (m)",
        value: |r| r.radius,
    },
    Quantity {
        file: "bubble_fy_hydro.png",
        title: "Vertical hydrodynamic force",
        y_label: "Fy hydro (N)",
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
                x_label: "t (s)".to_string(),
                y_label: q.y_label.to_string(),
                series,
            };
            (q.file, plot)
        })
        .collect()
}

/// Writes [`bubble_plots`] into `dir` (created if needed) and returns the paths written.
pub fn write_bubble_plots(dir: &Path, rows: &[BubbleRow]) -> Result<Vec<PathBuf>, OutputError> {
    bubble_plots(rows)
        .into_iter()
        .map(|(file, plot)| {
            let path = dir.join(file);
            plot.write_png(&path).map(|()| path)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn distinct_colours(c: &Canvas) -> usize {
        let mut seen: Vec<[u8; 3]> = c.pixels().chunks(3).map(|p| [p[0], p[1], p[2]]).collect();
        seen.sort_unstable();
        seen.dedup();
        seen.len()
    }

    fn has(c: &Canvas, colour: Rgb) -> bool {
        c.pixels().chunks(3).any(|p| p == colour)
    }

    #[test]
    fn nice_steps_and_ticks() {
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
        let plain = TickFormat::new(0.2, 0.4);
        assert_eq!(
            (plain.label(0.4), plain.label(3.0 * 0.2)),
            ("0.4".into(), "0.6".into())
        );
        assert_eq!(plain.axis_label("y (m)"), "y (m)");
        assert_eq!(TickFormat::new(0.005, 0.03).label(0.005), "0.005");
        assert_eq!(TickFormat::new(10.0, 20.0).label(20.0), "20");
        // Small values share one power of ten, shown beside the axis label.
        let small = TickFormat::new(5e-7, 2e-6);
        let labels: Vec<String> = [0.0, -5e-7, -1.5e-6]
            .iter()
            .map(|&v| small.label(v))
            .collect();
        assert_eq!(labels, ["0.0", "-0.5", "-1.5"]);
        assert_eq!(small.axis_label("Fy hydro (N)"), "Fy hydro (N)  x 1e-6");
        assert_eq!(TickFormat::new(1e-4, 0.0).label(-1e-20), "0");
    }

    #[test]
    fn plot_has_its_size_axes_legend_and_distinct_curves() {
        let plot = Plot {
            title: "Bubble position y".into(),
            x_label: "t (s)".into(),
            y_label: "y (m)".into(),
            series: (0..3)
                .map(|b| Series {
                    label: format!("bubble {b}"),
                    points: (0..50)
                        .map(|k| (k as f64 * 0.01, 0.01 * b as f64 + 1e-4 * k as f64))
                        .collect(),
                })
                .collect(),
        };
        let c = plot.render();
        assert_eq!((c.width(), c.height()), (PLOT_WIDTH, PLOT_HEIGHT));
        for colour in &PALETTE[..3] {
            assert!(has(&c, *colour), "{colour:?} missing");
        }
        assert!(!has(&c, PALETTE[3]));
        assert!(has(&c, BLACK));
        // Many bubbles: the legend is cut short ("+ N more") and stays inside the axes, so no
        // black (legend text or frame) reaches the row just above the axes' bottom line.
        let mut many = plot.clone();
        many.series = (0..40)
            .map(|b| Series {
                label: format!("bubble {b}"),
                points: vec![(0.0, b as f64), (1.0, b as f64 + 1.0)],
            })
            .collect();
        let c = many.render();
        let axes_bottom = (0..PLOT_HEIGHT)
            .rev()
            .find(|&y| (500..700).all(|x| c.pixel(x, y) == BLACK))
            .unwrap();
        assert!((500..760).all(|x| c.pixel(x, axes_bottom - 3) != BLACK));
        let legend_ink = (500..760)
            .filter(|&x| c.pixel(x, axes_bottom - 40) == BLACK)
            .count();
        assert!(legend_ink > 0, "the legend reaches down the axes");
        let png = c.encode_png().unwrap();
        let reader = png::Decoder::new(std::io::Cursor::new(png))
            .read_info()
            .unwrap();
        assert_eq!(reader.info().size(), (800, 500));
    }

    #[test]
    fn constant_series_single_point_and_empty_plot_draw_without_nan() {
        let one = |points: Vec<(f64, f64)>| Plot {
            title: "t".into(),
            x_label: "t (s)".into(),
            y_label: "radius (m)".into(),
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
        assert!(has(&single, PALETTE[0]), "a single point is drawn as a dot");
        let broken = one(vec![
            (0.0, 1.0),
            (1.0, f64::NAN),
            (2.0, 2.0),
            (3.0, f64::INFINITY),
        ]);
        let broken = broken.render();
        assert!(has(&broken, BLACK));
        let empty = one(vec![]).render();
        assert!(distinct_colours(&empty) > 2, "axes and labels are drawn");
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
            assert_eq!(p.x_label, "t (s)");
        }
        assert_eq!(plots[4].1.y_label, "Fy hydro (N)");
        assert_eq!(plots[1].1.series[0].points[2], (0.02, 0.005 + 2e-4));
        let dir = crate::output::test_dir("plots");
        let written = write_bubble_plots(&dir, &rows[..4]).unwrap();
        assert_eq!(written.len(), 5);
        assert!(written.iter().all(|p| p.exists()));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
