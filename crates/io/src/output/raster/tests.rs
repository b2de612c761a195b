//! Tests of the canvas, PNG and SVG targets, embedded images and the colour map.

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
    let draw_png = |root: &DrawingArea<Bitmap<'_>, Shift>| draw_images(root, &images, Target::Png);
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
