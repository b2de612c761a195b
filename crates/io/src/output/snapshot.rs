//! Snapshots like the paper's Figs. 3, 8 and 13: the fluid speed as a viridis colour map with
//! a colour bar (min and max in m/s), grains in two colours by initial region (lower half
//! white, upper half dark grey, thin black outlines), intact bonds as red links between grain
//! centres, bubbles in yellow, and the simulated time above (`t = 0.667 s`).
//!
//! The picture is drawn y up, at a whole number of pixels per lattice cell where the lattice
//! allows it ([`pixels_per_cell`]: a 150 × 300 lattice gets 3 px per cell, 500 × 500 gets 2),
//! so the longest side of the domain is close to 1000 px. Without a fluid (DEM-only scenes)
//! the background is white and there is no colour bar.

use super::raster::{BLACK, Canvas, Edge, Rgb, WHITE, viridis};
use super::{Bond, Bubble, Grain, OutputError, Region, font};
use std::path::Path;

/// Colour of the grains that started in the lower half.
pub const LOWER_GRAIN: Rgb = WHITE;
/// Colour of the grains that started in the upper half.
pub const UPPER_GRAIN: Rgb = [80, 80, 80];
/// Colour of the bonds.
pub const BOND: Rgb = [220, 20, 20];
/// Colour of the bubbles.
pub const BUBBLE: Rgb = [255, 230, 0];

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

/// Where the domain sits on the canvas: the scale and the domain's box in pixels.
#[derive(Clone, Copy, Debug)]
struct Layout {
    /// Pixels per lattice cell.
    s: f64,
    /// Text scale.
    ts: usize,
    /// Margin (px).
    pad: i64,
    /// The domain's left and top edges (px).
    left: i64,
    top: i64,
    /// The domain's width and height (px).
    dw: i64,
    dh: i64,
}

impl Layout {
    fn of(nx: usize, ny: usize) -> Self {
        let (nx, ny) = (nx.max(1), ny.max(1));
        let s = pixels_per_cell(nx, ny);
        let (dw, dh) = (
            (nx as f64 * s).round() as i64,
            (ny as f64 * s).round() as i64,
        );
        let ts: usize = if dh >= 300 { 2 } else { 1 };
        let pad = 8 * ts as i64;
        let top = 2 * pad + (font::LINE_HEIGHT * ts) as i64;
        Layout {
            s,
            ts,
            pad,
            left: pad,
            top,
            dw,
            dh,
        }
    }

    /// World point (x, y) in metres, y up, to canvas pixels, y down.
    fn to_px(self, h: f64, x: f64, y: f64) -> (f64, f64) {
        let ppm = self.s / h;
        (
            self.left as f64 + x * ppm,
            (self.top + self.dh) as f64 - y * ppm,
        )
    }
}

/// Where the world point (`x`, `y`) (m, from the domain's lower-left corner, y up) lands on
/// the canvas that [`render`] draws for `snap` (pixels from the top-left corner, y down).
pub fn world_to_pixel(snap: &Snapshot<'_>, x: f64, y: f64) -> (f64, f64) {
    Layout::of(snap.nx, snap.ny).to_px(snap.h, x, y)
}

/// Draws the snapshot. Panics when `speed` does not hold `nx * ny` values.
pub fn render(snap: &Snapshot<'_>) -> Canvas {
    if let Some(speed) = snap.speed {
        assert_eq!(speed.len(), snap.nx * snap.ny, "speed field is not nx * ny");
    }
    let (nx, ny) = (snap.nx, snap.ny);
    let layout = Layout::of(nx, ny);
    let Layout {
        s,
        ts,
        pad,
        left,
        top,
        dw,
        dh,
    } = layout;
    let line = (font::LINE_HEIGHT * ts) as i64;

    // The colour bar's range and labels, when there is a fluid.
    let range = snap.speed.map(|speed| {
        // A speed is not negative: the bar starts at 0 unless the data say otherwise.
        let (lo, hi) = finite_range(speed);
        let lo = lo.min(0.0);
        let labels = [
            super::plot::format_sig(hi, 3),
            super::plot::format_sig(lo, 3),
        ];
        (lo, hi, labels)
    });
    let bar_w = 16 * ts as i64;
    let unit = "|u| (m/s)";
    let right = match &range {
        Some((_, _, labels)) => {
            let label_w = labels
                .iter()
                .map(|l| font::text_width(l, ts))
                .max()
                .unwrap_or(0) as i64;
            let unit_w = font::text_width(unit, ts) as i64;
            2 * pad + (bar_w + pad + label_w).max(unit_w) + pad
        }
        None => pad,
    };
    let width = (left + dw + right).max(font::text_width(&time_label(snap.t), ts) as i64 + 2 * pad);
    let height = top + dh.max(2 * line) + pad;
    let mut canvas = Canvas::new(width as usize, height as usize, WHITE);

    // The fluid, one cell per s × s block (nearest cell for each pixel).
    if let (Some(speed), Some((lo, hi, _))) = (snap.speed.filter(|v| !v.is_empty()), &range) {
        let scale = if hi > lo { 1.0 / (hi - lo) } else { 0.0 };
        for py in 0..dh {
            let j = ny - 1 - (((py as f64 + 0.5) / s) as usize).min(ny - 1);
            for px in 0..dw {
                let i = (((px as f64 + 0.5) / s) as usize).min(nx - 1);
                let v = speed[i + nx * j];
                let c = if v.is_finite() {
                    viridis((v - lo) * scale)
                } else {
                    BLACK
                };
                canvas.set(left + px, top + py, c);
            }
        }
    }

    // World (m) to canvas pixels, y up.
    let ppm = s / snap.h;
    let to_px = |x: f64, y: f64| layout.to_px(snap.h, x, y);
    let outline = |r_px: f64| if r_px >= 3.0 { 1.0 } else { 0.0 };
    canvas.set_clip(left, top, dw, dh);

    for g in snap.grains {
        let (cx, cy) = to_px(g.x, g.y);
        let r = g.radius * ppm;
        let fill = match g.region {
            Region::Lower => LOWER_GRAIN,
            Region::Upper => UPPER_GRAIN,
        };
        canvas.fill_circle(cx, cy, r, fill, Edge::Smooth);
        canvas.ring(cx, cy, r, outline(r), BLACK, Edge::Smooth);
    }
    let bond_w = ts as f64;
    for b in snap.bonds {
        let (x0, y0) = to_px(b.a[0], b.a[1]);
        let (x1, y1) = to_px(b.b[0], b.b[1]);
        canvas.line(x0, y0, x1, y1, bond_w, BOND);
    }
    for b in snap.bubbles {
        let (cx, cy) = to_px(b.x, b.y);
        let r = b.radius * ppm;
        canvas.fill_circle(cx, cy, r, BUBBLE, Edge::Smooth);
        canvas.ring(cx, cy, r, outline(r), BLACK, Edge::Smooth);
    }

    canvas.reset_clip();

    // Frame, time label, colour bar.
    canvas.rect(left - 1, top - 1, dw + 2, dh + 2, BLACK);
    canvas.text(left, pad, &time_label(snap.t), ts, BLACK);
    if let Some((_, _, labels)) = &range {
        let bx = left + dw + 2 * pad;
        for py in 0..dh {
            let c = viridis(1.0 - (py as f64 + 0.5) / dh as f64);
            canvas.fill_rect(bx, top + py, bar_w, 1, c);
        }
        canvas.rect(bx - 1, top - 1, bar_w + 2, dh + 2, BLACK);
        canvas.text(bx, pad, unit, ts, BLACK);
        canvas.text(bx + bar_w + pad, top, &labels[0], ts, BLACK);
        let glyph_h = (font::GLYPH_HEIGHT * ts) as i64;
        canvas.text(bx + bar_w + pad, top + dh - glyph_h, &labels[1], ts, BLACK);
    }
    canvas
}

/// Draws the snapshot and writes it as a PNG file, atomically.
pub fn write_snapshot(path: &Path, snap: &Snapshot<'_>) -> Result<(), OutputError> {
    render(snap).write_png(path)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A 150 × 300 column (0.05 m × 0.1 m) with a shear flow, two grains (one per region), a bond and a bubble.
    fn column() -> (Vec<f64>, Vec<Grain>, Vec<Bond>, Vec<Bubble>) {
        let (nx, ny) = (150, 300);
        let speed = (0..nx * ny).map(|k| (k % nx) as f64 * 1e-4).collect();
        let grains = vec![
            Grain {
                x: 0.01,
                y: 0.02,
                radius: 0.003,
                region: Region::Lower,
            },
            Grain {
                x: 0.025,
                y: 0.07,
                radius: 0.003,
                region: Region::Upper,
            },
            Grain {
                x: 0.035,
                y: 0.02,
                radius: 0.004,
                region: Region::Lower,
            },
            Grain {
                x: 0.035,
                y: 0.03,
                radius: 0.004,
                region: Region::Lower,
            },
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

    /// The canvas pixel at world point (x, y).
    fn pixel_at(c: &Canvas, snap: &Snapshot<'_>, x: f64, y: f64) -> Rgb {
        let (px, py) = world_to_pixel(snap, x, y);
        c.pixel(px as usize, py as usize)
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
    }

    #[test]
    fn snapshot_has_its_size_and_the_bodies_in_their_colours() {
        let (speed, grains, bonds, bubbles) = column();
        let snap = Snapshot {
            nx: 150,
            ny: 300,
            h: 1e-3 / 3.0,
            speed: Some(&speed),
            grains: &grains,
            bonds: &bonds,
            bubbles: &bubbles,
            t: 2.0 / 3.0,
        };
        let c = render(&snap);
        // 3 px per cell: a 450 × 900 domain plus margins, within about 1000 px.
        assert!(c.width() > 450 && c.width() < 700, "{}", c.width());
        assert!(c.height() > 900 && c.height() < 1000, "{}", c.height());
        assert_eq!(pixel_at(&c, &snap, 0.02, 0.085), BUBBLE);
        assert_eq!(pixel_at(&c, &snap, 0.01, 0.02), LOWER_GRAIN);
        assert_eq!(pixel_at(&c, &snap, 0.025, 0.07), UPPER_GRAIN);
        // The bond's midpoint is red.
        assert_eq!(pixel_at(&c, &snap, 0.035, 0.025), BOND);
        // The fluid, clear of the bodies: slowest in the first column, fastest in the last.
        assert_eq!(pixel_at(&c, &snap, 0.0001, 0.05), viridis(0.0)); // speed 0
        assert_eq!(pixel_at(&c, &snap, 0.0004, 0.05), viridis(1.0 / 149.0));
        assert_eq!(pixel_at(&c, &snap, 0.0499, 0.05), viridis(1.0));
        // Not blank, and the PNG decodes to the same size.
        let png = c.encode_png().unwrap();
        let reader = png::Decoder::new(std::io::Cursor::new(png))
            .read_info()
            .unwrap();
        assert_eq!(reader.info().size(), (c.width() as u32, c.height() as u32));
    }

    #[test]
    fn dem_only_snapshot_has_a_white_background_and_no_colour_bar() {
        let (_, mut grains, bonds, bubbles) = column();
        // A grain across the top edge is cut at the frame, not drawn over the time label.
        grains.push(Grain {
            x: 0.025,
            y: 0.1,
            radius: 0.01,
            region: Region::Upper,
        });
        let snap = Snapshot {
            nx: 150,
            ny: 300,
            h: 1e-3 / 3.0,
            speed: None,
            grains: &grains,
            bonds: &bonds,
            bubbles: &bubbles,
            t: 0.0,
        };
        let c = render(&snap);
        assert_eq!(pixel_at(&c, &snap, 0.01, 0.05), WHITE);
        assert_eq!(pixel_at(&c, &snap, 0.025, 0.099), UPPER_GRAIN);
        assert_eq!(pixel_at(&c, &snap, 0.025, 0.104), WHITE);
        assert_eq!(pixel_at(&c, &snap, 0.025, 0.07), UPPER_GRAIN);
        assert_eq!(pixel_at(&c, &snap, 0.02, 0.085), BUBBLE);
        // Narrower than with a colour bar, and some ink (outlines, text) besides the bodies.
        assert!(c.width() < 500, "{}", c.width());
        assert!(c.pixels().chunks(3).any(|p| p == BLACK));
    }

    #[test]
    fn uniform_or_non_finite_speed_does_not_divide_by_zero() {
        let speed = vec![0.0; 20 * 10];
        let mut with_nan = speed.clone();
        with_nan[3] = f64::NAN;
        for field in [&speed, &with_nan] {
            let snap = Snapshot {
                nx: 20,
                ny: 10,
                h: 0.01,
                speed: Some(field),
                grains: &[],
                bonds: &[],
                bubbles: &[],
                t: 1.0,
            };
            let c = render(&snap);
            assert_eq!(pixel_at(&c, &snap, 0.15, 0.05), viridis(0.0));
        }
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
    }
}
