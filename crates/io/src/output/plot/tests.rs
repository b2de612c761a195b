//! Tests of the plots: ticks and labels, the rendered figures and the bubble plots.

use super::draw::thinned_runs;
use super::marks::legend_corner;
use super::*;
use crate::output::csv::BubbleRow;
use crate::output::raster::{self, Canvas};
use plotters::prelude::SeriesLabelPosition;

fn has(c: &Canvas, colour: Rgb) -> bool {
    c.pixels().chunks(3).any(|p| p == colour)
}

fn count(c: &Canvas, colour: Rgb) -> usize {
    c.pixels().chunks(3).filter(|p| *p == colour).count()
}

fn decoded_size(png: &[u8]) -> (u32, u32) {
    let reader = png::Decoder::new(std::io::Cursor::new(png))
        .read_info()
        .unwrap();
    reader.info().size()
}

#[test]
fn nice_steps_ticks_and_significant_digits() {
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
    assert_eq!(superscript(-6), "⁻⁶");
}

#[test]
fn tick_labels_have_the_digits_the_step_needs_and_the_unit_its_prefix() {
    let time = AxisTicks::new(0.0, 0.3, 6, &Axis::fixed("t", "s"));
    assert_eq!(time.labels[..3], ["0.00", "0.05", "0.10"]);
    assert_eq!(time.title, "t (s)");
    let y = AxisTicks::new(0.0, 0.1, 5, &Axis::new("y", "m"));
    assert_eq!(y.labels, ["0", "20", "40", "60", "80", "100"]);
    assert_eq!(y.title, "y (mm)");
    let force = AxisTicks::new(-1.6e-6, 0.1e-6, 5, &Axis::new("Fy", "N"));
    assert_eq!(force.labels, ["−1.5", "−1.0", "−0.5", "0.0"]);
    assert_eq!(force.title, "Fy (µN)");
    let radius = AxisTicks::new(1e-3, 1.03e-3, 5, &Axis::new("R", "m"));
    assert_eq!(radius.labels[..2], ["1.00", "1.01"]);
    assert_eq!(radius.title, "R (mm)");
    // A radius that changes by 4 nm out of 1 mm: an offset, not "1.000004".
    let tiny = AxisTicks::new(1e-3 - 2e-10, 1e-3 + 4.2e-9, 5, &Axis::new("R", "m"));
    assert_eq!(tiny.labels, ["0", "1", "2", "3", "4"]);
    assert_eq!(tiny.title, "R − 1 mm (nm)");
    // Without a prefix, a power of ten goes into the unit.
    let fast = AxisTicks::new(0.0, 3e-6, 3, &Axis::fixed("t", "s"));
    assert_eq!(fast.labels, ["0", "1", "2", "3"]);
    assert_eq!(fast.title, "t (10⁻⁶ s)");
    assert_eq!(
        AxisTicks::new(-1.0, 1.0, 4, &Axis::fixed("c", "")).title,
        "c"
    );
    let slow = AxisTicks::new(-1e-4, 1e-4, 4, &Axis::fixed("v", "m/s"));
    assert_eq!(
        (slow.label(-1e-20), slow.title.as_str()),
        ("0.0".into(), "v (10⁻⁴ m/s)")
    );
}

fn three_bubbles() -> Plot {
    Plot {
        title: "Bubble position y".into(),
        x: Axis::fixed("t", "s"),
        y: Axis::new("y", "m"),
        series: (0..3)
            .map(|b| Series {
                label: format!("bubble {b}"),
                points: (0..50)
                    .map(|k| (k as f64 * 0.01, 0.01 * b as f64 + 1e-4 * k as f64))
                    .collect(),
            })
            .collect(),
    }
}

#[test]
fn plot_has_its_size_axes_legend_and_distinct_curves() {
    let plot = three_bubbles();
    let c = plot.render();
    assert_eq!((c.width(), c.height()), (PLOT_WIDTH, PLOT_HEIGHT));
    for colour in &PALETTE[..3] {
        assert!(has(&c, *colour), "{colour:?} missing");
    }
    assert!(!has(&c, PALETTE[3]));
    assert!(has(&c, [0, 0, 0]));
    let png = c.encode_png().unwrap();
    assert_eq!(decoded_size(&png), (800, 500));
    // Deterministic: the same plot gives the same bytes.
    assert_eq!(plot.render().encode_png().unwrap(), png);
    let svg = plot.render_svg().unwrap();
    for text in [
        "Bubble position y",
        "t (s)",
        "y (mm)",
        "bubble 2",
        "0.4",
        "20",
    ] {
        assert!(
            svg.contains(&format!(">\n{text}\n</text>")),
            "{text} missing"
        );
    }
    // Many bubbles: the legend is cut short.
    let mut many = plot.clone();
    many.series = (0..40)
        .map(|b| Series {
            label: format!("bubble {b}"),
            points: vec![(0.0, b as f64), (1.0, b as f64 + 1.0)],
        })
        .collect();
    let svg = many.render_svg().unwrap();
    assert!(svg.contains("bubble 0\n") && !svg.contains("bubble 39\n"));
    let more = svg.lines().find(|l| l.starts_with("+ ")).expect("+ N more");
    assert!(more.ends_with(" more"), "{more}");
}

#[test]
fn overlapping_curves_stay_visible() {
    // Two mirror-image bubbles with the same y: both colours show, with markers of their own.
    let mut plot = three_bubbles();
    plot.series.truncate(2);
    plot.series[1].points = plot.series[0].points.clone();
    let c = plot.render();
    let (first, second) = (count(&c, PALETTE[0]), count(&c, PALETTE[1]));
    assert!(first > 300 && second > 300, "{first} and {second} pixels");
    let svg = plot.render_svg().unwrap();
    // The second series is dashed: many short polylines, the first one long one.
    let polylines = |colour: &str| svg.matches(&format!("stroke=\"{colour}\"")).count();
    assert!(
        polylines("#FF7F0E") > 5 * polylines("#1F77B4").max(1) / 2,
        "{svg}"
    );
}

#[test]
fn the_svg_is_written_beside_the_png_with_greek_text() {
    let plot = Plot {
        title: "Wall stress τ against time, ρ = 1000 kg/m³".into(),
        x: Axis::fixed("t", "s"),
        y: Axis::new("τ", "Pa"),
        series: vec![Series {
            label: "τ_w".into(),
            points: (0..100)
                .map(|k| (k as f64 * 1e-3, 2e-6 * k as f64))
                .collect(),
        }],
    };
    let dir = crate::output::test_dir("plot-svg");
    let path = dir.join("tau.png");
    plot.write(&path).unwrap();
    assert_eq!(decoded_size(&std::fs::read(&path).unwrap()), (800, 500));
    let svg = std::fs::read_to_string(dir.join("tau.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("width=\"800\" height=\"500\""));
    let texts: Vec<&str> = svg.split("<text").skip(1).collect();
    assert!(texts.iter().any(|t| t.contains(">\nτ (µPa)\n")), "{svg}");
    assert!(texts.iter().any(|t| t.contains("ρ = 1000 kg/m³")), "{svg}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn constant_series_single_point_and_empty_plot_draw_without_nan() {
    let one = |points: Vec<(f64, f64)>| Plot {
        title: "t".into(),
        x: Axis::fixed("t", "s"),
        y: Axis::new("R", "m"),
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
    assert!(
        has(&single, PALETTE[0]),
        "a single point is drawn as a marker"
    );
    let broken = one(vec![
        (0.0, 1.0),
        (1.0, f64::NAN),
        (2.0, 2.0),
        (3.0, f64::INFINITY),
    ]);
    assert!(has(&broken.render(), PALETTE[0]));
    assert!(!broken.render_svg().unwrap().contains("NaN"));
    let empty = one(vec![]).render();
    assert!(has(&empty, [0, 0, 0]), "axes and labels are drawn");
}

#[test]
fn long_series_are_thinned_to_their_envelope_and_split_at_gaps() {
    let points: Vec<(f64, f64)> = (0..10_000)
        .map(|k| {
            let t = k as f64 * 1e-4;
            (t, if k == 5000 { f64::NAN } else { (1e3 * t).sin() })
        })
        .collect();
    let runs = thinned_runs(&points, 0.0, 1.0, 100);
    assert_eq!(runs.len(), 2);
    assert!(runs.iter().map(Vec::len).sum::<usize>() <= 4 * 102);
    let high = |r: &[(f64, f64)]| r.iter().fold(f64::MIN, |m, p| m.max(p.1));
    assert!(high(&runs[0]) > 0.999 && high(&runs[1]) > 0.999);
    assert_eq!(runs[0][0], points[0]);
    assert_eq!(*runs[1].last().unwrap(), points[9999]);
    // The legend goes where the curves are not.
    let low_left: Vec<(f64, f64)> = (0..100).map(|k| (k as f64 / 100.0, 0.1)).collect();
    assert_eq!(
        legend_corner(&low_left, 0.3, 0.3),
        SeriesLabelPosition::UpperRight
    );
    let high_right: Vec<(f64, f64)> = (0..100).map(|k| (k as f64 / 100.0, 0.9)).collect();
    assert_eq!(
        legend_corner(&high_right, 0.3, 0.3),
        SeriesLabelPosition::LowerRight
    );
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
        assert_eq!(p.x, Axis::fixed("t", "s"));
    }
    assert_eq!(plots[4].1.y, Axis::new("Fy", "N"));
    assert_eq!(plots[1].1.series[0].points[2], (0.02, 0.005 + 2e-4));
    let dir = crate::output::test_dir("plots");
    let written = write_bubble_plots(&dir, &rows[..4]).unwrap();
    assert_eq!(written.len(), 5);
    for png in &written {
        assert!(
            png.exists() && raster::svg_path(png).exists(),
            "{}",
            png.display()
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
