//! The figures' pixels and files: an RGB [`Canvas`] with deterministic PNG encoding, the viridis
//! colour map, and the two targets every figure is drawn on with plotters: a bitmap (written as
//! PNG through the `png` crate, so the same figure gives the same bytes) and an SVG document
//! (written beside the PNG, same name with `.svg`; text stays text).
//!
//! Pixel coordinates start at the top-left corner, x to the right and y down. Raster content
//! inside a figure (the fluid field of a snapshot, a colour bar) is an [`Image`]: copied into
//! the bitmap pixel by pixel, and embedded in the SVG as a PNG scaled to its box, so the SVG of
//! a 500 × 500 lattice stays a few hundred kB instead of a quarter of a million rectangles.

use super::{OutputError, font};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind,
};
use std::path::{Path, PathBuf};

/// The plotting library the figures are drawn with, for figures drawn outside this crate (the
/// speed–accuracy study's plot) with [`render_png`], [`render_svg`] and [`write_figure`].
pub use plotters;

/// An RGB colour, 8 bits per channel.
pub type Rgb = [u8; 3];

/// White.
pub const WHITE: Rgb = [255, 255, 255];
/// Black.
pub const BLACK: Rgb = [0, 0, 0];

/// The plotters colour of `c`.
pub fn colour(c: Rgb) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// An image of `width` × `height` RGB pixels.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Canvas {
    width: usize,
    height: usize,
    /// Row-major from the top, 3 bytes per pixel.
    pixels: Vec<u8>,
}

impl Canvas {
    /// A canvas filled with `background`.
    pub fn new(width: usize, height: usize, background: Rgb) -> Self {
        Canvas {
            width,
            height,
            pixels: background.repeat(width * height),
        }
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

    /// Sets pixel (`x`, `y`) if it is on the canvas.
    pub fn set(&mut self, x: i64, y: i64, colour: Rgb) {
        self.fill_rect(x, y, 1, 1, colour);
    }

    /// Fills the rectangle of pixels `x0 ≤ x < x0 + w`, `y0 ≤ y < y0 + h` (clipped to the
    /// canvas).
    pub fn fill_rect(&mut self, x0: i64, y0: i64, w: i64, h: i64, colour: Rgb) {
        let (cw, ch) = (self.width as i64, self.height as i64);
        let (xa, xb) = (x0.clamp(0, cw), (x0 + w).clamp(0, cw));
        let (ya, yb) = (y0.clamp(0, ch), (y0 + h).clamp(0, ch));
        for y in ya..yb {
            let row = 3 * y as usize * self.width;
            for x in xa..xb {
                let k = row + 3 * x as usize;
                self.pixels[k..k + 3].copy_from_slice(&colour);
            }
        }
    }

    /// The canvas as a PNG file (8-bit RGB), in memory: the same pixels give the same bytes.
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

/// Which of the two files a figure is being drawn for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// The bitmap, written as PNG.
    Png,
    /// The SVG document.
    Svg,
}

/// What drawing a figure returns: plotters' error, as text.
pub type DrawResult = Result<(), String>;

/// Plotters' error (or any other) as the text of a [`DrawResult`].
pub fn drawing_error(e: impl std::fmt::Display) -> String {
    format!("drawing failed: {e}")
}

/// Raster content of a figure: `src_width` × `src_height` RGB pixels (row-major from the top)
/// shown in the box of `width` × `height` pixels at (`x`, `y`), each box pixel taking the
/// source pixel its centre falls in.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// The box's left edge (px).
    pub x: i32,
    /// The box's top edge (px).
    pub y: i32,
    /// The box's width (px).
    pub width: u32,
    /// The box's height (px).
    pub height: u32,
    /// The source's width (px).
    pub src_width: u32,
    /// The source's height (px).
    pub src_height: u32,
    /// The source pixels, 3 bytes each.
    pub rgb: Vec<u8>,
}

impl Image {
    /// The source scaled to the box (nearest source pixel).
    fn scaled(&self) -> Vec<u8> {
        let (w, h) = (self.width as usize, self.height as usize);
        let (sw, sh) = (self.src_width as usize, self.src_height as usize);
        let mut out = Vec::with_capacity(3 * w * h);
        for py in 0..h {
            let sy = (((py as f64 + 0.5) * sh as f64 / h as f64) as usize).min(sh - 1);
            for px in 0..w {
                let sx = (((px as f64 + 0.5) * sw as f64 / w as f64) as usize).min(sw - 1);
                let k = 3 * (sx + sw * sy);
                out.extend_from_slice(&self.rgb[k..k + 3]);
            }
        }
        out
    }

    /// Draws the image, the `index`-th of its figure: its pixels in a bitmap; in an SVG a
    /// placeholder rectangle that [`render_svg`] replaces with the embedded PNG.
    pub fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        target: Target,
        index: usize,
    ) -> DrawResult {
        if self.width == 0 || self.height == 0 || self.src_width == 0 || self.src_height == 0 {
            return Ok(());
        }
        let (x, y) = (self.x, self.y);
        match target {
            Target::Png => {
                let pixels = self.scaled();
                let element: BitMapElement<'_, _> =
                    BitMapElement::with_owned_buffer((x, y), (self.width, self.height), pixels)
                        .ok_or("image buffer of the wrong size")?;
                root.draw(&element).map_err(drawing_error)
            }
            Target::Svg => root
                .draw(&Rectangle::new(
                    [(x, y), (x + self.width as i32, y + self.height as i32)],
                    colour(placeholder(index)).filled(),
                ))
                .map_err(drawing_error),
        }
    }

    /// The SVG element that shows the image.
    fn svg_element(&self) -> Result<String, String> {
        let mut source = Canvas::new(self.src_width as usize, self.src_height as usize, WHITE);
        source.pixels.copy_from_slice(&self.rgb);
        let png = source.encode_png().map_err(drawing_error)?;
        Ok(format!(
            "<image x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" preserveAspectRatio=\"none\" \
             image-rendering=\"pixelated\" style=\"image-rendering:pixelated\" \
             href=\"data:image/png;base64,{}\"/>\n",
            self.x,
            self.y,
            self.width,
            self.height,
            base64(&png)
        ))
    }
}

/// The fill colour of the SVG placeholder of image `index` (colours no figure uses otherwise).
fn placeholder(index: usize) -> Rgb {
    [0xFE, 0x01 + (index % 200) as u8, 0xFD]
}

/// Standard base64 (RFC 4648, with padding).
pub fn base64(bytes: &[u8]) -> String {
    const DIGITS: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(DIGITS[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// Plotters' bitmap backend with the text drawn by [`font::lay_out`]: plotters' own bitmap
/// text (its `ab_glyph` backend, 0.3.7) places each glyph at the caret without its left side
/// bearing, so "t = 1" reads "t= 1". Everything else goes to [`BitMapBackend`] unchanged.
pub struct Bitmap<'a> {
    inner: BitMapBackend<'a>,
}

impl<'a> Bitmap<'a> {
    /// Draws into `buffer`, `width` × `height` RGB pixels.
    pub fn with_buffer(buffer: &'a mut [u8], (width, height): (u32, u32)) -> Self {
        Bitmap {
            inner: BitMapBackend::with_buffer(buffer, (width, height)),
        }
    }
}

type BitmapError = <BitMapBackend<'static> as DrawingBackend>::ErrorType;

impl DrawingBackend for Bitmap<'_> {
    type ErrorType = BitmapError;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<BitmapError>> {
        self.inner.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<BitmapError>> {
        self.inner.present()
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        colour: BackendColor,
    ) -> Result<(), DrawingErrorKind<BitmapError>> {
        self.inner.draw_pixel(point, colour)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<BitmapError>> {
        self.inner.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<BitmapError>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<BitmapError>> {
        self.inner.draw_path(path, style)
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<BitmapError>> {
        self.inner.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vertices: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<BitmapError>> {
        self.inner.fill_polygon(vertices, style)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<BitmapError>> {
        self.inner.blit_bitmap(pos, size, src)
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<BitmapError>> {
        let line = font::lay_out(text, style.size());
        Ok((line.width.max(0) as u32, line.height.max(0) as u32))
    }

    /// The text with its anchor: left, centre or right of its advance width; top of its box,
    /// middle of its capitals (so numbers sit centred on a tick), or bottom of its box.
    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<BitmapError>> {
        let colour = style.color();
        if colour.alpha == 0.0 {
            return Ok(());
        }
        let line = font::lay_out(text, style.size());
        let anchor = style.anchor();
        let dx = match anchor.h_pos {
            HPos::Left => 0,
            HPos::Center => -line.width / 2,
            HPos::Right => -line.width,
        };
        let dy = match anchor.v_pos {
            VPos::Top => 0,
            VPos::Center => -line.middle,
            VPos::Bottom => -line.height,
        };
        let transform = style.transform();
        let (w, h) = self.get_size();
        for (x, y, coverage) in line.pixels {
            let (x, y) = transform.transform(x + dx, y + dy);
            let (x, y) = (pos.0 + x, pos.1 + y);
            if x >= 0 && y >= 0 && (x as u32) < w && (y as u32) < h {
                let ink = BackendColor {
                    alpha: colour.alpha * f64::from(coverage),
                    rgb: colour.rgb,
                };
                self.inner.draw_pixel((x, y), ink)?;
            }
        }
        Ok(())
    }
}

/// Draws a figure of `width` × `height` pixels on a white bitmap.
pub fn render_png(
    width: u32,
    height: u32,
    draw: impl FnOnce(&DrawingArea<Bitmap<'_>, Shift>) -> DrawResult,
) -> Result<Canvas, String> {
    font::register();
    let mut canvas = Canvas::new(width as usize, height as usize, WHITE);
    {
        let root = Bitmap::with_buffer(&mut canvas.pixels, (width, height)).into_drawing_area();
        draw(&root)?;
        root.present().map_err(drawing_error)?;
    }
    Ok(canvas)
}

/// Draws a figure of `width` × `height` pixels as an SVG document (white background), with
/// `images` (drawn by the figure with [`Image::draw`] at their index) embedded as PNG.
pub fn render_svg(
    width: u32,
    height: u32,
    images: &[Image],
    draw: impl FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> DrawResult,
) -> Result<String, String> {
    font::register();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&colour(WHITE)).map_err(drawing_error)?;
        draw(&root)?;
        root.present().map_err(drawing_error)?;
    }
    for (k, image) in images.iter().enumerate() {
        let [r, g, b] = placeholder(k);
        let marker = format!("fill=\"#{r:02X}{g:02X}{b:02X}\"");
        let Some(at) = svg.find(&marker) else {
            continue; // an empty image draws no placeholder
        };
        let start = svg[..at].rfind('<').unwrap_or(at);
        let end = svg[at..].find('\n').map_or(svg.len(), |e| at + e + 1);
        svg.replace_range(start..end, &image.svg_element()?);
    }
    Ok(svg)
}

/// The SVG file written beside the PNG file `png`: the same name with `.svg`.
pub fn svg_path(png: &Path) -> PathBuf {
    png.with_extension("svg")
}

/// Writes a figure drawn both ways: the PNG at `path` and the SVG beside it ([`svg_path`]),
/// each atomically. A drawing error is reported as an I/O error of the file.
pub fn write_figure(
    path: &Path,
    png: Result<Canvas, String>,
    svg: Result<String, String>,
) -> Result<(), OutputError> {
    let failed = |path: &Path, e: String| OutputError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e),
    };
    png.map_err(|e| failed(path, e))?.write_png(path)?;
    let svg_file = svg_path(path);
    let svg = svg.map_err(|e| failed(&svg_file, e))?;
    super::write_file(&svg_file, svg.as_bytes())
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
        c.set(-1, 0, BLACK);
        c.fill_rect(30, 15, 3, 3, [4, 5, 6]);
        c.fill_rect(35, 19, 100, 100, [7, 8, 9]);
        let (w, h, pixels) = decode(&c.encode_png().unwrap());
        assert_eq!((w, h), (37, 21));
        assert_eq!(pixels, c.pixels());
        assert_eq!(c.pixel(3, 4), [10, 20, 30]);
        assert_eq!(c.pixel(8, 4), WHITE);
        assert_eq!(c.pixel(36, 20), [7, 8, 9]);
        assert_eq!(c.pixel(31, 16), [4, 5, 6]);
        assert_eq!(c.pixel(33, 16), WHITE);
        assert_eq!(c.encode_png().unwrap(), c.clone().encode_png().unwrap());
    }

    #[test]
    fn base64_matches_rfc_4648() {
        assert_eq!(base64(b""), "");
        assert_eq!(base64(b"f"), "Zg==");
        assert_eq!(base64(b"fo"), "Zm8=");
        assert_eq!(base64(b"foo"), "Zm9v");
        assert_eq!(base64(b"foobar"), "Zm9vYmFy");
        assert_eq!(base64(&[0xFF, 0xEF]), "/+8=");
    }

    fn two_images() -> Vec<Image> {
        vec![
            Image {
                x: 2,
                y: 3,
                width: 6,
                height: 4,
                src_width: 2,
                src_height: 1,
                rgb: vec![10, 20, 30, 40, 50, 60],
            },
            Image {
                x: 12,
                y: 1,
                width: 2,
                height: 8,
                src_width: 1,
                src_height: 2,
                rgb: vec![1, 1, 1, 2, 2, 2],
            },
        ]
    }

    fn draw_images<DB: DrawingBackend>(
        root: &DrawingArea<DB, Shift>,
        images: &[Image],
        target: Target,
    ) -> DrawResult {
        for (k, image) in images.iter().enumerate() {
            image.draw(root, target, k)?;
        }
        let style = (font::FAMILY, 8).into_font().color(&plotters::style::BLACK);
        root.draw_text("τ", &style, (0, 10)).map_err(drawing_error)
    }

    #[test]
    fn images_are_copied_into_the_bitmap_and_embedded_in_the_svg() {
        let images = two_images();
        let draw_png =
            |root: &DrawingArea<Bitmap<'_>, Shift>| draw_images(root, &images, Target::Png);
        let png = render_png(20, 20, draw_png).unwrap();
        // Each box pixel takes the source pixel its centre is in.
        assert_eq!(png.pixel(2, 3), [10, 20, 30]);
        assert_eq!(png.pixel(4, 6), [10, 20, 30]);
        assert_eq!(png.pixel(5, 3), [40, 50, 60]);
        assert_eq!(png.pixel(7, 6), [40, 50, 60]);
        assert_eq!(png.pixel(8, 3), WHITE);
        assert_eq!(png.pixel(13, 4), [1, 1, 1]);
        assert_eq!(png.pixel(12, 5), [2, 2, 2]);
        let svg = render_svg(20, 20, &images, |root| {
            draw_images(root, &images, Target::Svg)
        })
        .unwrap();
        assert_eq!(svg.matches("<image ").count(), 2, "{svg}");
        assert!(
            !svg.contains("#FE01FD") && !svg.contains("#FE02FD"),
            "{svg}"
        );
        assert!(
            svg.contains("x=\"2\" y=\"3\" width=\"6\" height=\"4\""),
            "{svg}"
        );
        assert!(svg.contains("data:image/png;base64,iVBORw0KGgo"), "{svg}");
        assert!(svg.contains(">\nτ\n</text>"), "{svg}");
        // The same figure gives the same bytes.
        let again = render_png(20, 20, draw_png).unwrap();
        assert_eq!(again.encode_png().unwrap(), png.encode_png().unwrap());
    }

    #[test]
    fn a_figure_writes_its_png_and_the_svg_beside_it() {
        let dir = crate::output::test_dir("figure");
        let path = dir.join("f.png");
        let png = render_png(30, 10, |_| Ok(()));
        let svg = render_svg(30, 10, &[], |_| Ok(()));
        write_figure(&path, png, svg).unwrap();
        let (w, h, _) = decode(&std::fs::read(&path).unwrap());
        assert_eq!((w, h), (30, 10));
        let svg = std::fs::read_to_string(dir.join("f.svg")).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{svg}"
        );
        let err = write_figure(&path, Err("no".into()), Ok(String::new())).unwrap_err();
        assert!(err.to_string().contains("f.png") && err.to_string().contains("no"));
        std::fs::remove_dir_all(&dir).unwrap();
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
