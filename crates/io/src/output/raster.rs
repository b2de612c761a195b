//! An RGB canvas to draw the snapshots and plots on, the viridis colour map, and PNG encoding.
//!
//! Pixel coordinates start at the top-left corner, x to the right and y down; positions are
//! `f64` so that shapes can sit between pixels (pixel (i, j) covers [i, i+1) × [j, j+1), its
//! centre is (i + ½, j + ½)). Everything outside the canvas is clipped. Circles have a crisp or
//! an anti-aliased edge ([`Edge`]); lines and rectangles are crisp.

use super::OutputError;
use super::font;
use std::path::Path;

/// An RGB colour, 8 bits per channel.
pub type Rgb = [u8; 3];

/// White.
pub const WHITE: Rgb = [255, 255, 255];
/// Black.
pub const BLACK: Rgb = [0, 0, 0];

/// How a filled circle's edge is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Edge {
    /// Pixels whose centre is inside take the colour, the others keep theirs.
    Crisp,
    /// Edge pixels are blended by the fraction of the pixel inside (approximated by the
    /// distance of its centre to the circle).
    Smooth,
}

/// An image of `width` × `height` RGB pixels.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Canvas {
    width: usize,
    height: usize,
    /// Row-major from the top, 3 bytes per pixel.
    pixels: Vec<u8>,
    /// Drawing is limited to x0 ≤ x < x1, y0 ≤ y < y1: [x0, y0, x1, y1].
    clip: [i64; 4],
}

impl Canvas {
    /// A canvas filled with `background`.
    pub fn new(width: usize, height: usize, background: Rgb) -> Self {
        Canvas {
            width,
            height,
            pixels: background.repeat(width * height),
            clip: [0, 0, width as i64, height as i64],
        }
    }

    /// Limits all drawing to the pixels `x0 ≤ x < x0 + w`, `y0 ≤ y < y0 + h` (within the
    /// canvas), e.g. bodies to the domain of a snapshot.
    pub fn set_clip(&mut self, x0: i64, y0: i64, w: i64, h: i64) {
        let (cw, ch) = (self.width as i64, self.height as i64);
        self.clip = [
            x0.clamp(0, cw),
            y0.clamp(0, ch),
            (x0 + w).clamp(0, cw),
            (y0 + h).clamp(0, ch),
        ];
    }

    /// Lets drawing reach the whole canvas again.
    pub fn reset_clip(&mut self) {
        self.clip = [0, 0, self.width as i64, self.height as i64];
    }

    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The RGB bytes, row-major from the top.
    pub fn pixels(&self) -> &[u8] {
        &self.pixels
    }

    /// The colour of pixel (`x`, `y`). Panics outside the canvas.
    pub fn pixel(&self, x: usize, y: usize) -> Rgb {
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) outside"
        );
        let k = 3 * (y * self.width + x);
        [self.pixels[k], self.pixels[k + 1], self.pixels[k + 2]]
    }

    /// Sets pixel (`x`, `y`) if it is on the canvas (and inside the clip rectangle).
    pub fn set(&mut self, x: i64, y: i64, colour: Rgb) {
        self.blend(x, y, colour, 1.0);
    }

    /// Mixes `colour` into pixel (`x`, `y`) with weight `alpha` in [0, 1] (1: replace), if the
    /// pixel is on the canvas (and inside the clip rectangle).
    pub fn blend(&mut self, x: i64, y: i64, colour: Rgb, alpha: f64) {
        let [x0, y0, x1, y1] = self.clip;
        if x < x0 || y < y0 || x >= x1 || y >= y1 {
            return;
        }
        let k = 3 * (y as usize * self.width + x as usize);
        let a = alpha.clamp(0.0, 1.0);
        for (p, c) in self.pixels[k..k + 3].iter_mut().zip(colour) {
            *p = (f64::from(*p) * (1.0 - a) + f64::from(c) * a).round() as u8;
        }
    }

    /// Fills the whole canvas (ignoring the clip rectangle).
    pub fn fill(&mut self, colour: Rgb) {
        for p in self.pixels.chunks_exact_mut(3) {
            p.copy_from_slice(&colour);
        }
    }

    /// Fills the rectangle of pixels `x0 ≤ x < x0 + w`, `y0 ≤ y < y0 + h`.
    pub fn fill_rect(&mut self, x0: i64, y0: i64, w: i64, h: i64, colour: Rgb) {
        let [cx0, cy0, cx1, cy1] = self.clip;
        let (xa, xb) = (x0.clamp(cx0, cx1), (x0 + w).clamp(cx0, cx1));
        let (ya, yb) = (y0.clamp(cy0, cy1), (y0 + h).clamp(cy0, cy1));
        for y in ya..yb {
            let row = 3 * y as usize * self.width;
            for x in xa..xb {
                let k = row + 3 * x as usize;
                self.pixels[k..k + 3].copy_from_slice(&colour);
            }
        }
    }

    /// The one-pixel outline of the rectangle `x0 ≤ x < x0 + w`, `y0 ≤ y < y0 + h`.
    pub fn rect(&mut self, x0: i64, y0: i64, w: i64, h: i64, colour: Rgb) {
        if w <= 0 || h <= 0 {
            return;
        }
        self.fill_rect(x0, y0, w, 1, colour);
        self.fill_rect(x0, y0 + h - 1, w, 1, colour);
        self.fill_rect(x0, y0, 1, h, colour);
        self.fill_rect(x0 + w - 1, y0, 1, h, colour);
    }

    /// A straight line from (`x0`, `y0`) to (`x1`, `y1`), `width` pixels wide: the pixels
    /// whose centre lies within `width / 2` of the segment (at least the pixels the segment
    /// passes through, so a thin line has no gaps).
    pub fn line(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, width: f64, colour: Rgb) {
        if ![x0, y0, x1, y1, width].iter().all(|v| v.is_finite()) {
            return;
        }
        // Half the width, but at least half a pixel diagonal so that steps connect.
        let half = (0.5 * width).max(std::f64::consts::FRAC_1_SQRT_2 * 0.75);
        let (dx, dy) = (x1 - x0, y1 - y0);
        let len2 = dx * dx + dy * dy;
        let xa = (x0.min(x1) - half).floor().max(0.0) as i64;
        let xb = (x0.max(x1) + half).ceil().min(self.width as f64) as i64;
        let ya = (y0.min(y1) - half).floor().max(0.0) as i64;
        let yb = (y0.max(y1) + half).ceil().min(self.height as f64) as i64;
        for py in ya..yb {
            for px in xa..xb {
                let (cx, cy) = (px as f64 + 0.5, py as f64 + 0.5);
                let s = if len2 > 0.0 {
                    (((cx - x0) * dx + (cy - y0) * dy) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let (ex, ey) = (cx - (x0 + s * dx), cy - (y0 + s * dy));
                if ex * ex + ey * ey <= half * half {
                    self.set(px, py, colour);
                }
            }
        }
    }

    /// A filled circle of centre (`cx`, `cy`) and radius `r` (pixels).
    pub fn fill_circle(&mut self, cx: f64, cy: f64, r: f64, colour: Rgb, edge: Edge) {
        self.ring(cx, cy, r, f64::INFINITY, colour, edge);
    }

    /// The band of a circle between radius `r − thickness` and `r` (pixels); an infinite
    /// thickness fills the disk.
    pub fn ring(&mut self, cx: f64, cy: f64, r: f64, thickness: f64, colour: Rgb, edge: Edge) {
        if !(cx.is_finite() && cy.is_finite() && r.is_finite()) || r <= 0.0 {
            return;
        }
        let inner = r - thickness;
        let xa = (cx - r - 1.0).floor().max(0.0) as i64;
        let xb = (cx + r + 1.0).ceil().min(self.width as f64) as i64;
        let ya = (cy - r - 1.0).floor().max(0.0) as i64;
        let yb = (cy + r + 1.0).ceil().min(self.height as f64) as i64;
        for py in ya..yb {
            for px in xa..xb {
                let d = (px as f64 + 0.5 - cx).hypot(py as f64 + 0.5 - cy);
                let coverage = match edge {
                    Edge::Crisp => f64::from(u8::from(d <= r && d >= inner)),
                    // The fraction of a unit pixel inside, by its centre's distance.
                    Edge::Smooth => (r + 0.5 - d)
                        .clamp(0.0, 1.0)
                        .min((d - inner + 0.5).clamp(0.0, 1.0)),
                };
                if coverage > 0.0 {
                    self.blend(px, py, colour, coverage);
                }
            }
        }
    }

    /// Draws `text` with its top-left corner at pixel (`x`, `y`), each font pixel a
    /// `scale` × `scale` square (see [`font`]). Returns the width drawn, in pixels.
    pub fn text(&mut self, x: i64, y: i64, text: &str, scale: usize, colour: Rgb) -> usize {
        let s = scale.max(1) as i64;
        for (k, c) in text.chars().enumerate() {
            let left = x + (k * font::ADVANCE) as i64 * s;
            for row in 0..font::GLYPH_HEIGHT {
                for col in 0..font::GLYPH_WIDTH {
                    if font::ink(c, col, row) {
                        self.fill_rect(left + col as i64 * s, y + row as i64 * s, s, s, colour);
                    }
                }
            }
        }
        font::text_width(text, scale.max(1))
    }

    /// The canvas as a PNG file (8-bit RGB), in memory.
    pub fn encode_png(&self) -> Result<Vec<u8>, png::EncodingError> {
        let mut bytes = Vec::new();
        let mut encoder = png::Encoder::new(&mut bytes, self.width as u32, self.height as u32);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header()?;
        writer.write_image_data(&self.pixels)?;
        writer.finish()?;
        Ok(bytes)
    }

    /// Writes the canvas as a PNG file, atomically (see [`write_atomically`](super::write_atomically)).
    pub fn write_png(&self, path: &Path) -> Result<(), OutputError> {
        let bytes = self.encode_png().map_err(|source| OutputError::Png {
            path: path.to_path_buf(),
            source,
        })?;
        super::write_file(path, &bytes)
    }
}

/// The viridis colour map (van der Walt and Smith, matplotlib 1.5+; perceptually uniform,
/// readable in grey and by colour-blind readers): `t` = 0 is dark purple, 1 is yellow, linear
/// between the entries of the published 256-entry table. `t` is clamped to [0, 1]; NaN maps to 0.
pub fn viridis(t: f64) -> Rgb {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * 255.0;
    let k = (x.floor() as usize).min(254);
    let w = x - k as f64;
    let mut out = [0; 3];
    for (c, o) in out.iter_mut().enumerate() {
        let a = f64::from(VIRIDIS[3 * k + c]);
        let b = f64::from(VIRIDIS[3 * (k + 1) + c]);
        *o = (a + (b - a) * w).round() as u8;
    }
    out
}

/// Viridis, 256 RGB entries (matplotlib's `_viridis_data`, CC0, rounded to 8 bits).
const VIRIDIS: [u8; 768] = [
    68, 1, 84, 68, 2, 86, 69, 4, 87, 69, 5, 89, 70, 7, 90, 70, 8, 92, 70, 10, 93, 70, 11, 94, 71,
    13, 96, 71, 14, 97, 71, 16, 99, 71, 17, 100, 71, 19, 101, 72, 20, 103, 72, 22, 104, 72, 23,
    105, 72, 24, 106, 72, 26, 108, 72, 27, 109, 72, 28, 110, 72, 29, 111, 72, 31, 112, 72, 32, 113,
    72, 33, 115, 72, 35, 116, 72, 36, 117, 72, 37, 118, 72, 38, 119, 72, 40, 120, 72, 41, 121, 71,
    42, 122, 71, 44, 122, 71, 45, 123, 71, 46, 124, 71, 47, 125, 70, 48, 126, 70, 50, 126, 70, 51,
    127, 70, 52, 128, 69, 53, 129, 69, 55, 129, 69, 56, 130, 68, 57, 131, 68, 58, 131, 68, 59, 132,
    67, 61, 132, 67, 62, 133, 66, 63, 133, 66, 64, 134, 66, 65, 134, 65, 66, 135, 65, 68, 135, 64,
    69, 136, 64, 70, 136, 63, 71, 136, 63, 72, 137, 62, 73, 137, 62, 74, 137, 62, 76, 138, 61, 77,
    138, 61, 78, 138, 60, 79, 138, 60, 80, 139, 59, 81, 139, 59, 82, 139, 58, 83, 139, 58, 84, 140,
    57, 85, 140, 57, 86, 140, 56, 88, 140, 56, 89, 140, 55, 90, 140, 55, 91, 141, 54, 92, 141, 54,
    93, 141, 53, 94, 141, 53, 95, 141, 52, 96, 141, 52, 97, 141, 51, 98, 141, 51, 99, 141, 50, 100,
    142, 50, 101, 142, 49, 102, 142, 49, 103, 142, 49, 104, 142, 48, 105, 142, 48, 106, 142, 47,
    107, 142, 47, 108, 142, 46, 109, 142, 46, 110, 142, 46, 111, 142, 45, 112, 142, 45, 113, 142,
    44, 113, 142, 44, 114, 142, 44, 115, 142, 43, 116, 142, 43, 117, 142, 42, 118, 142, 42, 119,
    142, 42, 120, 142, 41, 121, 142, 41, 122, 142, 41, 123, 142, 40, 124, 142, 40, 125, 142, 39,
    126, 142, 39, 127, 142, 39, 128, 142, 38, 129, 142, 38, 130, 142, 38, 130, 142, 37, 131, 142,
    37, 132, 142, 37, 133, 142, 36, 134, 142, 36, 135, 142, 35, 136, 142, 35, 137, 142, 35, 138,
    141, 34, 139, 141, 34, 140, 141, 34, 141, 141, 33, 142, 141, 33, 143, 141, 33, 144, 141, 33,
    145, 140, 32, 146, 140, 32, 146, 140, 32, 147, 140, 31, 148, 140, 31, 149, 139, 31, 150, 139,
    31, 151, 139, 31, 152, 139, 31, 153, 138, 31, 154, 138, 30, 155, 138, 30, 156, 137, 30, 157,
    137, 31, 158, 137, 31, 159, 136, 31, 160, 136, 31, 161, 136, 31, 161, 135, 31, 162, 135, 32,
    163, 134, 32, 164, 134, 33, 165, 133, 33, 166, 133, 34, 167, 133, 34, 168, 132, 35, 169, 131,
    36, 170, 131, 37, 171, 130, 37, 172, 130, 38, 173, 129, 39, 173, 129, 40, 174, 128, 41, 175,
    127, 42, 176, 127, 44, 177, 126, 45, 178, 125, 46, 179, 124, 47, 180, 124, 49, 181, 123, 50,
    182, 122, 52, 182, 121, 53, 183, 121, 55, 184, 120, 56, 185, 119, 58, 186, 118, 59, 187, 117,
    61, 188, 116, 63, 188, 115, 64, 189, 114, 66, 190, 113, 68, 191, 112, 70, 192, 111, 72, 193,
    110, 74, 193, 109, 76, 194, 108, 78, 195, 107, 80, 196, 106, 82, 197, 105, 84, 197, 104, 86,
    198, 103, 88, 199, 101, 90, 200, 100, 92, 200, 99, 94, 201, 98, 96, 202, 96, 99, 203, 95, 101,
    203, 94, 103, 204, 92, 105, 205, 91, 108, 205, 90, 110, 206, 88, 112, 207, 87, 115, 208, 86,
    117, 208, 84, 119, 209, 83, 122, 209, 81, 124, 210, 80, 127, 211, 78, 129, 211, 77, 132, 212,
    75, 134, 213, 73, 137, 213, 72, 139, 214, 70, 142, 214, 69, 144, 215, 67, 147, 215, 65, 149,
    216, 64, 152, 216, 62, 155, 217, 60, 157, 217, 59, 160, 218, 57, 162, 218, 55, 165, 219, 54,
    168, 219, 52, 170, 220, 50, 173, 220, 48, 176, 221, 47, 178, 221, 45, 181, 222, 43, 184, 222,
    41, 186, 222, 40, 189, 223, 38, 192, 223, 37, 194, 223, 35, 197, 224, 33, 200, 224, 32, 202,
    225, 31, 205, 225, 29, 208, 225, 28, 210, 226, 27, 213, 226, 26, 216, 226, 25, 218, 227, 25,
    221, 227, 24, 223, 227, 24, 226, 228, 24, 229, 228, 25, 231, 228, 25, 234, 229, 26, 236, 229,
    27, 239, 229, 28, 241, 229, 29, 244, 230, 30, 246, 230, 32, 248, 230, 33, 251, 231, 35, 253,
    231, 37,
];

#[cfg(test)]
mod tests {
    use super::*;

    fn decode(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!(info.color_type, png::ColorType::Rgb);
        buf.truncate(info.buffer_size());
        (info.width, info.height, buf)
    }

    #[test]
    fn png_decodes_to_the_same_size_and_pixels() {
        let mut c = Canvas::new(37, 21, WHITE);
        c.fill_rect(3, 4, 5, 6, [10, 20, 30]);
        c.set(36, 20, [1, 2, 3]);
        let (w, h, pixels) = decode(&c.encode_png().unwrap());
        assert_eq!((w, h), (37, 21));
        assert_eq!(pixels, c.pixels());
        assert_eq!(c.pixel(3, 4), [10, 20, 30]);
        assert_eq!(c.pixel(8, 4), WHITE);
        assert_eq!(c.pixel(36, 20), [1, 2, 3]);
    }

    #[test]
    fn drawing_clips_at_the_edges_and_a_glyph_changes_pixels() {
        let mut c = Canvas::new(20, 20, WHITE);
        c.fill_rect(-5, -5, 100, 3, BLACK);
        c.line(-10.0, 30.0, 30.0, -10.0, 1.0, BLACK);
        c.fill_circle(19.0, 19.0, 50.0, BLACK, Edge::Smooth);
        c.set(-1, 0, WHITE);
        // Clipped drawing stays inside its rectangle.
        let mut c = Canvas::new(20, 20, WHITE);
        c.set_clip(5, 5, 10, 10);
        c.fill_circle(10.0, 10.0, 30.0, BLACK, Edge::Crisp);
        c.fill_rect(0, 0, 20, 20, BLACK);
        assert_eq!(c.pixel(4, 10), WHITE);
        assert_eq!(c.pixel(15, 10), WHITE);
        assert_eq!(c.pixel(5, 14), BLACK);
        c.reset_clip();
        c.set(0, 0, BLACK);
        assert_eq!(c.pixel(0, 0), BLACK);
        let mut c = Canvas::new(20, 20, WHITE);
        let w = c.text(2, 2, "A", 2, BLACK);
        assert_eq!(w, 10);
        let inked = c.pixels().chunks(3).filter(|p| p == &BLACK).count();
        // `A` has 18 ink pixels, each 2×2 at scale 2.
        assert_eq!(inked, 18 * 4);
        // Its top-left pixel is paper, the one below is ink.
        assert_eq!(c.pixel(2, 2), WHITE);
        assert_eq!(c.pixel(2, 4), BLACK);
    }

    #[test]
    fn lines_connect_their_ends_and_circles_cover_their_area() {
        let mut c = Canvas::new(50, 50, WHITE);
        c.line(5.5, 5.5, 44.5, 30.5, 1.0, BLACK);
        assert_eq!(c.pixel(5, 5), BLACK);
        assert_eq!(c.pixel(44, 30), BLACK);
        // Every column between the ends has ink (no gaps).
        for x in 5..=44 {
            assert!((0..50).any(|y| c.pixel(x, y) == BLACK), "gap at x = {x}");
        }
        for edge in [Edge::Crisp, Edge::Smooth] {
            let mut c = Canvas::new(50, 50, WHITE);
            c.fill_circle(25.0, 25.0, 10.0, BLACK, edge);
            let ink: f64 = c
                .pixels()
                .chunks(3)
                .map(|p| 1.0 - f64::from(p[0]) / 255.0)
                .sum();
            let area = std::f64::consts::PI * 100.0;
            assert!(
                (ink - area).abs() < 0.03 * area,
                "{edge:?}: {ink} vs {area}"
            );
            assert_eq!(c.pixel(25, 25), BLACK);
            assert_eq!(c.pixel(25, 36), WHITE);
        }
        // Smooth edges have intermediate shades, crisp ones do not.
        let mut c = Canvas::new(50, 50, WHITE);
        c.fill_circle(25.0, 25.0, 10.3, BLACK, Edge::Smooth);
        assert!(c.pixels().iter().any(|&v| v > 0 && v < 255));
        let mut c = Canvas::new(50, 50, WHITE);
        c.ring(25.0, 25.0, 10.0, 2.0, BLACK, Edge::Crisp);
        assert_eq!(c.pixel(25, 25), WHITE);
        assert_eq!(c.pixel(25, 34), BLACK);
        assert!(c.pixels().iter().all(|&v| v == 0 || v == 255));
    }

    #[test]
    fn viridis_endpoints_and_middle_match_the_published_table() {
        assert_eq!(viridis(0.0), [68, 1, 84]); // #440154
        assert_eq!(viridis(1.0), [253, 231, 37]); // #fde725
        assert_eq!(viridis(128.0 / 255.0), [33, 145, 140]); // #21918c
        assert_eq!(viridis(-1.0), viridis(0.0));
        assert_eq!(viridis(2.0), viridis(1.0));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        // Perceptually ordered: luminance grows along the map.
        let lum =
            |c: Rgb| 0.2126 * f64::from(c[0]) + 0.7152 * f64::from(c[1]) + 0.0722 * f64::from(c[2]);
        for k in 0..100 {
            assert!(lum(viridis((k + 1) as f64 / 100.0)) > lum(viridis(k as f64 / 100.0)));
        }
    }
}
