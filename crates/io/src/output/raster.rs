//! The figures' pixels and files: an RGB [`Canvas`] with deterministic PNG encoding, the viridis
//! colour map, and the two targets every figure is drawn on with plotters: a bitmap (written as
//! PNG through the `png` crate, so the same figure gives the same bytes) and an SVG document
//! (written beside the PNG, same name with `.svg`; text stays text).
//!
//! Pixel coordinates start at the top-left corner, x to the right and y down. Raster content
//! inside a figure (the fluid field of a snapshot, a colour bar) is an [`Image`]: copied into
//! the bitmap pixel by pixel, and embedded in the SVG as a PNG scaled to its box, so the SVG of
//! a 500 × 500 lattice stays a few hundred kB instead of a quarter of a million rectangles.

mod bitmap;
mod colour_map;
mod image;
#[cfg(test)]
mod tests;

pub use bitmap::Bitmap;
pub use colour_map::viridis;
pub use image::{Image, base64};

use super::{OutputError, font};
use image::placeholder;
use plotters::coord::Shift;
use plotters::prelude::*;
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
