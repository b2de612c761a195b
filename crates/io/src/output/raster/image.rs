//! Raster content inside a figure ([`Image`]): copied into the bitmap, embedded in the SVG as
//! a base64 PNG in place of a placeholder rectangle.

use super::{Canvas, DrawResult, Rgb, Target, WHITE, colour, drawing_error};
use plotters::coord::Shift;
use plotters::prelude::*;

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
    /// placeholder rectangle that [`render_svg`](super::render_svg) replaces with the embedded PNG.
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
    pub(super) fn svg_element(&self) -> Result<String, String> {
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
pub(super) fn placeholder(index: usize) -> Rgb {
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
