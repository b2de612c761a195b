//! `ebullition run` end to end on a short form of a preset: the files exist and parse, the
//! headers are the documented ones, and the CSVs do not depend on the thread count.

use ebullition::run::{RunOptions, command};
use ebullition_io::output::csv::{BUBBLES_HEADER, BubbleRow, read_rows};
use std::path::{Path, PathBuf};

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ebullition-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn run(scene: &str, out: &Path, steps: u64, threads: usize) -> i32 {
    command(&RunOptions {
        scene: Some(scene.into()),
        out: Some(out.to_path_buf()),
        steps: Some(steps),
        threads: Some(threads),
        ..RunOptions::default()
    })
}

#[test]
fn tube_fast_writes_its_outputs_and_they_do_not_depend_on_threads() {
    let (one, two) = (temp_dir("run-1"), temp_dir("run-2"));
    assert_eq!(run("tube-fast", &one, 30, 1), 0);
    assert_eq!(run("tube-fast", &two, 30, 2), 0);
    let csv = std::fs::read_to_string(one.join("bubbles.csv")).unwrap();
    assert_eq!(csv.lines().next(), Some(BUBBLES_HEADER));
    let rows: Vec<BubbleRow> = read_rows(&one.join("bubbles.csv")).unwrap();
    // Step 0 and the last step of the invocation, two bubbles each.
    let steps: Vec<u64> = rows.iter().map(|r| r.step).collect();
    assert_eq!(steps, [0, 0, 30, 30]);
    assert!(rows[2].y > rows[0].y, "the bubble rises: {rows:?}");
    assert_eq!(
        csv,
        std::fs::read_to_string(two.join("bubbles.csv")).unwrap()
    );
    for f in [
        "scene.toml",
        "snapshot_00000000.png",
        "fluid_00000000.vti",
        "fluid.pvd",
        "bubbles.pvd",
        "bubble_y.png",
    ] {
        assert!(one.join(f).is_file(), "{f} missing");
    }
    // The snapshot decodes, is at least one pixel per cell (150 × 300) and is not blank.
    let (w, h, colours) = png_summary(&one.join("snapshot_00000000.png"));
    assert!(w >= 150 && h >= 300, "snapshot {w} x {h}");
    assert!(colours >= 3, "snapshot has {colours} colours");
    // The ParaView files parse: every data array holds the count its header declares.
    let (cells, arrays) = vtk_arrays(&one.join("fluid_00000000.vti"));
    assert_eq!(cells, 150 * 300);
    for (name, components, values) in &arrays {
        assert_eq!(values.len(), cells * components, "fluid array {name}");
        assert!(values.iter().all(|v| v.is_finite()), "fluid array {name}");
    }
    // At step 0 the water is at rest at its density.
    for (name, _, values) in &arrays {
        match name.as_str() {
            "velocity" => assert!(values.iter().all(|&v| v == 0.0)),
            "density" => assert!(values.iter().all(|&v| approx::abs_diff_eq!(
                v,
                1000.0,
                epsilon = 1e-9
            ))),
            _ => {}
        }
    }
    assert!(
        arrays.iter().any(|(n, _, _)| n == "density"),
        "a density array"
    );
    let (points, arrays) = vtk_arrays(&one.join("bubbles_00000000.vtp"));
    assert_eq!(points, 2);
    for (name, components, values) in &arrays {
        assert_eq!(values.len(), points * components, "bubble array {name}");
    }
    // The scene written beside the outputs reads back as the preset.
    let again = ebullition_io::scene::read(&one.join("scene.toml")).unwrap();
    assert_eq!(again.name, "tube-fast");
    let _ = std::fs::remove_dir_all(&one);
    let _ = std::fs::remove_dir_all(&two);
}

/// Width, height and the number of distinct colours of a PNG.
fn png_summary(path: &Path) -> (u32, u32, usize) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let bytes = info.color_type.samples();
    let mut colours: Vec<&[u8]> = buf[..info.buffer_size()].chunks(bytes).collect();
    colours.sort_unstable();
    colours.dedup();
    (info.width, info.height, colours.len())
}

/// The element count of a binary VTK XML file (cells of an ImageData from its extent, points
/// of a PolyData) and every data array as (name, components, values), decoded by
/// `ebullition_io::output::vtk::decode`; the field data's `TimeValue` is checked to hold one
/// value and left out.
fn vtk_arrays(path: &Path) -> (usize, Vec<(String, usize, Vec<f64>)>) {
    let bytes = std::fs::read(path).unwrap();
    let d = ebullition_io::output::vtk::decode(&bytes).unwrap_or_else(|e| panic!("{e}"));
    let attr = |key: &str| -> Option<String> {
        let rest = d.head.split(&format!(" {key}=\"")).nth(1)?;
        Some(rest.split('"').next()?.to_string())
    };
    let count = if let Some(e) = attr("WholeExtent") {
        let e: Vec<usize> = e.split(' ').map(|v| v.parse().unwrap()).collect();
        (e[1] - e[0]) * (e[3] - e[2])
    } else {
        attr("NumberOfPoints").unwrap().parse().unwrap()
    };
    let mut arrays = Vec::new();
    for a in &d.arrays {
        let values = a.values.to_f64();
        if a.name() == "TimeValue" {
            // The frame's time, in its field data: one value, not one per element.
            assert_eq!(values.len(), 1);
            continue;
        }
        let components = a
            .attr("NumberOfComponents")
            .map_or(1, |c| c.parse().unwrap());
        arrays.push((a.name().to_string(), components, values));
    }
    (count, arrays)
}

#[test]
fn a_scene_with_error_findings_is_refused_without_force() {
    let out = temp_dir("refused");
    assert_eq!(run("silt", &out, 1, 1), 1);
    assert!(!out.join("bubbles.csv").exists());
}

#[test]
fn an_unknown_scene_is_a_usage_error() {
    assert_eq!(run("no-such-preset", &temp_dir("unknown"), 1, 1), 2);
}
