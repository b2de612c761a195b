//! Tests of the snapshots: scale and labels, the bodies' colours, the SVG, fixed colour
//! ranges and degenerate fields.

use super::*;
use crate::output::Region;
use crate::output::raster::viridis;

/// A 150 × 300 column (0.05 m × 0.1 m) with a shear flow, four grains (both regions), a
/// bond and a bubble.
fn column() -> (Vec<f64>, Vec<Grain>, Vec<Bond>, Vec<Bubble>) {
    let (nx, ny) = (150, 300);
    let speed = (0..nx * ny).map(|k| (k % nx) as f64 * 1e-4).collect();
    let grain = |x, y, radius, region| Grain {
        x,
        y,
        radius,
        region,
    };
    let grains = vec![
        grain(0.01, 0.02, 0.003, Region::Lower),
        grain(0.025, 0.07, 0.003, Region::Upper),
        grain(0.035, 0.02, 0.004, Region::Lower),
        grain(0.035, 0.03, 0.004, Region::Lower),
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

fn snapshot<'a>(
    speed: Option<&'a [f64]>,
    grains: &'a [Grain],
    bonds: &'a [Bond],
    bubbles: &'a [Bubble],
    t: f64,
) -> Snapshot<'a> {
    Snapshot {
        nx: 150,
        ny: 300,
        h: 1e-3 / 3.0,
        speed,
        grains,
        bonds,
        bubbles,
        t,
    }
}

/// The canvas pixel at world point (x, y).
fn pixel_at(c: &Canvas, snap: &Snapshot<'_>, x: f64, y: f64) -> Rgb {
    let (px, py) = world_to_pixel(snap, x, y);
    c.pixel(px as usize, py as usize)
}

fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| t.split_once(">\n").map(|(_, rest)| rest))
        .filter_map(|t| t.split_once("\n</text>").map(|(text, _)| text.to_string()))
        .collect()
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
    assert_eq!(speed_range(&[0.0, 0.0]), (0.0, MIN_SPEED_SPAN));
    assert_eq!(speed_range(&[0.1, f64::NAN, 0.3]), (0.0, 0.3));
    assert_eq!(speed_range(&[]), (0.0, MIN_SPEED_SPAN));
    assert_eq!(valid_range((0.2, 0.2)), (0.2, 0.2 + MIN_SPEED_SPAN));
    assert_eq!(valid_range((0.0, f64::NAN)), (0.0, MIN_SPEED_SPAN));
}

#[test]
fn snapshot_has_its_size_and_the_bodies_in_their_colours() {
    let (speed, grains, bonds, bubbles) = column();
    let snap = snapshot(Some(&speed), &grains, &bonds, &bubbles, 2.0 / 3.0);
    let c = render(&snap);
    // 3 px per cell: a 450 × 900 domain plus axes and colour bar, within about 1000 px.
    assert!(c.width() > 450 && c.width() < 750, "{}", c.width());
    assert!(c.height() > 900 && c.height() < 1050, "{}", c.height());
    assert_eq!(pixel_at(&c, &snap, 0.02, 0.085), BUBBLE);
    let near = |x: f64, y: f64, colour: Rgb| {
        let (px, py) = world_to_pixel(&snap, x, y);
        (-2..=2).any(|d| c.pixel((px as i64 + d) as usize, py as usize) == colour)
    };
    assert!(near(0.02 + 0.004, 0.085, BUBBLE_EDGE), "the bubble's rim");
    assert_eq!(pixel_at(&c, &snap, 0.01, 0.02), LOWER_GRAIN);
    assert_eq!(pixel_at(&c, &snap, 0.025, 0.07), UPPER_GRAIN);
    assert!(near(0.01 + 0.003, 0.02, GRAIN_EDGE), "the grain's outline");
    // The bond's midpoint is red.
    let (bx, by) = world_to_pixel(&snap, 0.035, 0.025);
    assert!(
        (-1..=1).any(|dx| c.pixel((bx as i64 + dx) as usize, by as usize) == BOND),
        "no bond at ({bx}, {by})"
    );
    // The fluid, clear of the bodies: slowest in the first column, fastest in the last.
    assert_eq!(pixel_at(&c, &snap, 0.0001, 0.05), viridis(0.0)); // speed 0
    assert_eq!(pixel_at(&c, &snap, 0.0004, 0.05), viridis(1.0 / 149.0));
    assert_eq!(pixel_at(&c, &snap, 0.0499, 0.05), viridis(1.0));
    // None of the bodies' colours is in the colour map.
    for body in [LOWER_GRAIN, UPPER_GRAIN, BOND, BUBBLE, BUBBLE_EDGE] {
        assert!(
            (0..=1000).all(|k| viridis(k as f64 / 1000.0) != body),
            "{body:?}"
        );
    }
    // The PNG decodes to the same size, and the same snapshot gives the same bytes.
    let png = c.encode_png().unwrap();
    let reader = png::Decoder::new(std::io::Cursor::new(&png))
        .read_info()
        .unwrap();
    assert_eq!(reader.info().size(), (c.width() as u32, c.height() as u32));
    assert_eq!(render(&snap).encode_png().unwrap(), png);
}

#[test]
fn the_svg_has_the_field_as_an_image_and_the_labels_as_text() {
    let (speed, grains, bonds, bubbles) = column();
    let snap = snapshot(Some(&speed), &grains, &bonds, &bubbles, 2.0 / 3.0);
    let svg = render_svg(&snap, None).unwrap();
    assert_eq!(svg.matches("<image ").count(), 2, "field and colour bar");
    assert!(svg.contains("data:image/png;base64,"));
    let texts = texts(&svg);
    for want in [
        "t = 0.667 s",
        "|u| (m/s)",
        "x (mm)",
        "y (mm)",
        "0",
        "50",
        "100",
        "0.010",
    ] {
        assert!(texts.iter().any(|t| t == want), "{want} not in {texts:?}");
    }
    // Grains, bubbles (fill and rim) as circles; the bond as a line.
    assert!(svg.matches("<circle").count() >= 2 * grains.len() + 2);
    assert!(svg.contains("stroke=\"#DC1414\""), "the bond");
    // The file pair, the PNG at the size render gives.
    let dir = crate::output::test_dir("snapshot");
    let path = dir.join("snapshot_00000040.png");
    write_snapshot(&path, &snap).unwrap();
    let reader = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()))
        .read_info()
        .unwrap();
    let c = render(&snap);
    assert_eq!(reader.info().size(), (c.width() as u32, c.height() as u32));
    assert_eq!(
        std::fs::read_to_string(dir.join("snapshot_00000040.svg")).unwrap(),
        svg
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_fixed_range_saturates_and_marks_the_bar() {
    let (speed, grains, bonds, bubbles) = column();
    let snap = snapshot(Some(&speed), &grains, &bonds, &bubbles, 1.0);
    let half = 0.5 * 149e-4;
    let c = render_with_range(&snap, Some((0.0, half)));
    assert_eq!(pixel_at(&c, &snap, 0.0001, 0.05), viridis(0.0));
    assert_eq!(pixel_at(&c, &snap, 0.0499, 0.05), viridis(1.0));
    assert_eq!(pixel_at(&c, &snap, 0.03, 0.05), viridis(1.0), "saturated");
    assert_eq!(pixel_at(&c, &snap, 0.0124, 0.05), viridis(37.0 / 74.5));
    let svg = render_svg(&snap, Some((0.0, half))).unwrap();
    assert!(svg.contains("<polygon"), "the bar ends in a triangle");
    assert!(!render_svg(&snap, None).unwrap().contains("<polygon"));
    // A wider fixed range: the same speed is a darker colour than in its own range.
    let wide = render_with_range(&snap, Some((0.0, 1.0)));
    assert_eq!(pixel_at(&wide, &snap, 0.0499, 0.05), viridis(149e-4));
}

#[test]
fn dem_only_snapshot_has_a_white_background_and_no_colour_bar() {
    let (speed, mut grains, bonds, bubbles) = column();
    // A grain across the top edge is cut at the frame, not drawn over the time label.
    grains.push(Grain {
        x: 0.025,
        y: 0.1,
        radius: 0.01,
        region: Region::Upper,
    });
    let snap = snapshot(None, &grains, &bonds, &bubbles, 0.0);
    let c = render(&snap);
    assert_eq!(pixel_at(&c, &snap, 0.01, 0.05), raster::WHITE);
    assert_eq!(pixel_at(&c, &snap, 0.025, 0.099), UPPER_GRAIN);
    assert_eq!(pixel_at(&c, &snap, 0.017, 0.1015), raster::WHITE);
    assert_eq!(pixel_at(&c, &snap, 0.025, 0.07), UPPER_GRAIN);
    assert_eq!(pixel_at(&c, &snap, 0.02, 0.085), BUBBLE);
    // Narrower than with a colour bar, and some ink (outlines, text) besides the bodies.
    let with_fluid = render(&snapshot(Some(&speed), &grains, &bonds, &bubbles, 0.0));
    assert!(
        c.width() + 60 < with_fluid.width(),
        "{} vs {}",
        c.width(),
        with_fluid.width()
    );
    assert!(c.pixels().chunks(3).any(|p| p == raster::BLACK));
    let svg = render_svg(&snap, None).unwrap();
    assert!(!svg.contains("<image") && !texts(&svg).contains(&"|u| (m/s)".to_string()));
}

#[test]
fn uniform_or_non_finite_speed_does_not_divide_by_zero() {
    let speed = vec![0.0; 20 * 10];
    let mut with_nan = speed.clone();
    with_nan[3 + 20 * 9] = f64::NAN;
    let snap = |field| Snapshot {
        nx: 20,
        ny: 10,
        h: 0.01,
        speed: Some(field),
        grains: &[],
        bonds: &[],
        bubbles: &[],
        t: 0.0,
    };
    for field in [&speed, &with_nan] {
        let c = render(&snap(field));
        assert_eq!(pixel_at(&c, &snap(field), 0.15, 0.05), viridis(0.0));
        // The still fluid's bar runs from 0 to MIN_SPEED_SPAN, not from 0 to 0.
        let texts = texts(&render_svg(&snap(field), None).unwrap());
        assert!(texts.contains(&"0.0010".to_string()), "{texts:?}");
    }
    let c = render(&snap(&with_nan));
    assert_eq!(pixel_at(&c, &snap(&with_nan), 0.035, 0.095), NOT_FINITE);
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
    assert!(render_svg(&empty, None).is_ok());
}
