//! The font of the figures: DejaVu Sans 2.37, embedded in the binary (`include_bytes!` of
//! `crates/io/fonts/DejaVuSans.ttf`, Bitstream Vera licence beside it), so that snapshots and
//! plots draw Greek letters, super- and subscripts and units (τ, µ, ρ, ², ₓ, Δ, −, …) the same
//! on every machine, with no system font and no font configuration.
//!
//! [`register`] hands the font to plotters (its `ab_glyph` text backend) under the family
//! name [`FAMILY`]; the figure writers call it before they draw. In SVG files the text stays
//! text (`<text font-family="sans-serif">`), drawn by the viewer's own sans-serif font.

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use std::sync::OnceLock;

/// DejaVu Sans (regular), the TrueType file.
pub const DEJAVU_SANS: &[u8] = include_bytes!("../../fonts/DejaVuSans.ttf");

/// The family name the font is registered under, plotters' default family for labels.
pub const FAMILY: &str = "sans-serif";

/// Registers [`DEJAVU_SANS`] with plotters as [`FAMILY`] (bold and italic fall back to it).
/// Idempotent and thread-safe; panics only if the embedded file were not a font (a test reads
/// it).
pub fn register() {
    static DONE: OnceLock<()> = OnceLock::new();
    DONE.get_or_init(|| {
        let ok =
            plotters::style::register_font(FAMILY, plotters::style::FontStyle::Normal, DEJAVU_SANS)
                .is_ok();
        assert!(ok, "the embedded DejaVu Sans does not parse");
    });
}

/// The parsed font, for drawing text into bitmaps ([`raster::Bitmap`](super::raster::Bitmap)).
pub fn face() -> &'static FontRef<'static> {
    static FACE: OnceLock<FontRef<'static>> = OnceLock::new();
    FACE.get_or_init(|| {
        FontRef::try_from_slice(DEJAVU_SANS).expect("the embedded DejaVu Sans parses")
    })
}

/// A line of text laid out at `size` (plotters' size: the font's ascent-to-descent height in
/// pixels): its coverage pixels relative to the top-left corner of its box, the box's width
/// and height, and the baseline's and the capitals' middle's distance from the top.
pub struct Line {
    /// (x, y, coverage in [0, 1]) of each inked pixel.
    pub pixels: Vec<(i32, i32, f32)>,
    /// The advance width (px).
    pub width: i32,
    /// Ascent minus descent (px).
    pub height: i32,
    /// The middle of the capitals and digits, from the top (px).
    pub middle: i32,
}

/// Lays out `text` on one line at `size`, each glyph at its own sub-pixel position with its
/// side bearing and kerning.
pub fn lay_out(text: &str, size: f64) -> Line {
    let font = face();
    let scale = PxScale::from(size as f32);
    let scaled = font.as_scaled(scale);
    let ascent = scaled.ascent();
    let cap = font
        .outline_glyph(scaled.scaled_glyph('H'))
        .map_or(0.7 * ascent, |g| -g.px_bounds().min.y);
    let mut pixels = Vec::new();
    let mut caret = 0.0f32;
    let mut previous = None;
    for c in text.chars() {
        let id = font.glyph_id(c);
        if let Some(p) = previous {
            caret += scaled.kern(p, id);
        }
        let glyph = id.with_scale_and_position(scale, point(caret, ascent));
        if let Some(outline) = font.outline_glyph(glyph) {
            let b = outline.px_bounds();
            let (x0, y0) = (b.min.x as i32, b.min.y as i32);
            outline.draw(|x, y, coverage| {
                if coverage > 0.0 {
                    pixels.push((x0 + x as i32, y0 + y as i32, coverage.min(1.0)));
                }
            });
        }
        caret += scaled.h_advance(id);
        previous = Some(id);
    }
    Line {
        pixels,
        width: caret.round() as i32,
        height: (ascent - scaled.descent()).round() as i32,
        middle: (ascent - 0.5 * cap).round() as i32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_font_parses_and_has_the_symbols_the_figures_use() {
        let font = ab_glyph::FontRef::try_from_slice(DEJAVU_SANS).expect("a TrueType font");
        for c in "τµμρΔν²³ₓ−×≥|u|(m/s) t = 0.667 s".chars() {
            assert_ne!(font.glyph_id(c).0, 0, "no glyph for {c:?}");
        }
        register();
        register();
    }

    #[test]
    fn glyphs_keep_their_side_bearings() {
        // "=" starts well right of the caret: its ink begins at its left side bearing.
        let line = lay_out("=", 40.0);
        let left = line.pixels.iter().map(|p| p.0).min().unwrap();
        assert!(left >= 3, "ink from x = {left}");
        let wide = lay_out("t = 0.667 s", 24.0);
        assert!(wide.width > lay_out("t=0.667s", 24.0).width);
        assert!(wide.height >= 24 && wide.middle > 0 && wide.middle < wide.height);
        assert!(lay_out("", 10.0).pixels.is_empty());
    }
}
