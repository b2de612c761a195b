//! How each series is told apart and where its marks go: colour, dash pattern and marker
//! shape per series, the marker and legend sample element, the markers' times, and the
//! legend's corner and row count.

use super::{MARKERS, PALETTE};
use crate::output::raster::colour;
use plotters::element::{Drawable, PointCollection};
use plotters::prelude::*;
use plotters_backend::{BackendCoord, DrawingErrorKind};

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
pub(super) struct Look {
    pub(super) colour: RGBColor,
    shape: Shape,
    pub(super) dash: (u32, u32),
}

impl Look {
    pub(super) fn of(k: usize) -> Self {
        Look {
            colour: colour(PALETTE[k % PALETTE.len()]),
            shape: SHAPES[k % SHAPES.len()],
            dash: DASHES[k % DASHES.len()],
        }
    }
}

/// A marker at a point, with a stretch of the series' line through it in the legend.
pub(super) struct Mark<C> {
    pub(super) at: C,
    pub(super) look: Look,
    /// Draw the line sample of the legend (24 px to the right of `at`, marker in its middle).
    pub(super) legend: bool,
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
pub(super) fn legend_corner(points: &[(f64, f64)], box_w: f64, box_h: f64) -> SeriesLabelPosition {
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

/// How many of `n` series get a legend row in axes `height` px tall (the others are summed up
/// as "+ N more" in the last row that fits).
pub(super) fn legend_rows(n: usize, height: i32) -> usize {
    let fit = (((height - 30) / 22).max(2)) as usize;
    if n <= fit { n } else { fit - 1 }
}

/// Where series `k` of `n` gets its markers: [`MARKERS`] points spread over [`x_lo`, `x_hi`],
/// shifted by k/n of their spacing so that overlapping series show theirs side by side (the
/// point nearest each time); a lone point gets one.
pub(super) fn marker_points(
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
