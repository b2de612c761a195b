//! A run made in chunks leaves the same files as one run: `run --steps 110`, then `run --resume
//! DIR/checkpoint.bin --steps 190` into the same folder, writes every file of `run --steps 300`
//! byte for byte (CSVs, `.pvd` series, frames, plots, checkpoint; `run.json` aside), though 110 is
//! not a multiple of the output interval (25) and the first invocation wrote a row and a final
//! frame there as its end. So does a scene with an `[output]` section of its own intervals.

mod common;

use common::{names, run_options, small_sand, temp_dir};
use ebullition::run::{CHECKPOINT_FILE, RunOptions, command};
use ebullition_io::output::csv::{BubbleRow, GrainRow, read_rows};
use std::path::Path;

fn resume(dir: &Path, steps: Option<u64>, until: Option<f64>) -> RunOptions {
    RunOptions {
        resume: Some(dir.join(CHECKPOINT_FILE)),
        steps,
        until,
        threads: Some(1),
        ..RunOptions::default()
    }
}

/// The same files with the same bytes, `run.json` aside (it holds times and the command line).
fn assert_same_files(a: &Path, b: &Path) {
    assert_eq!(names(a), names(b));
    for f in names(a).into_iter().filter(|f| f != "run.json") {
        let (x, y) = (
            std::fs::read(a.join(&f)).unwrap(),
            std::fs::read(b.join(&f)).unwrap(),
        );
        assert!(
            x == y,
            "{f} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

#[test]
fn a_run_in_two_chunks_writes_the_files_of_one_run() {
    let root = temp_dir("chunked");
    let scene = small_sand(&root, "small", &[0, 40, 150, 290]);
    let (whole, chunked) = (root.join("whole"), root.join("chunked"));
    assert_eq!(command(&run_options(&scene, &whole, 300)), 0);
    assert_eq!(command(&run_options(&scene, &chunked, 110)), 0);
    let rows: Vec<BubbleRow> = read_rows(&chunked.join("bubbles.csv")).unwrap();
    assert_eq!(
        rows.last().unwrap().step,
        110,
        "the first chunk ends with its row"
    );
    // Resuming at the checkpoint with nothing left to step keeps that row.
    let before = std::fs::read(chunked.join("bubbles.csv")).unwrap();
    let dt = ebullition_io::scene::load(&scene.display().to_string())
        .unwrap()
        .dt();
    assert_eq!(command(&resume(&chunked, None, Some(50.0 * dt))), 0);
    assert_eq!(std::fs::read(chunked.join("bubbles.csv")).unwrap(), before);
    assert_eq!(command(&resume(&chunked, Some(190), None)), 0);
    let rows: Vec<BubbleRow> = read_rows(&chunked.join("bubbles.csv")).unwrap();
    let mut steps: Vec<u64> = rows.iter().map(|r| r.step).collect();
    steps.dedup();
    assert_eq!(
        steps,
        [0, 25, 50, 75, 100, 125, 150, 175, 200, 225, 250, 275, 300]
    );
    assert!(chunked.join("snapshot_00000290.png").is_file());
    assert_same_files(&whole, &chunked);
    // The final frames: the end's, not the first chunk's.
    assert!(chunked.join("fluid_00000300.vti").is_file());
    assert!(!chunked.join("fluid_00000110.vti").exists());
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(chunked.join("run.json")).unwrap()).unwrap();
    assert_eq!(
        (&json["first_step"], &json["last_step"], &json["status"]),
        (&110.into(), &300.into(), &"done".into())
    );
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_run_in_chunks_with_its_own_frame_and_grain_intervals_writes_the_files_of_one_run() {
    let root = temp_dir("chunked-output");
    let scene = small_sand(&root, "small", &[0]);
    let mut text = std::fs::read_to_string(&scene).unwrap();
    text.push_str("\n[output]\nframe_every_steps = 100\ngrains_every_steps = 40\n");
    std::fs::write(&scene, text).unwrap();
    let (whole, chunked) = (root.join("whole"), root.join("chunked"));
    assert_eq!(command(&run_options(&scene, &whole, 230)), 0);
    // Ends at 100 (a frame step) and at 150 (neither a frame nor a grain step).
    assert_eq!(command(&run_options(&scene, &chunked, 100)), 0);
    assert_eq!(command(&resume(&chunked, Some(50), None)), 0);
    assert!(chunked.join("fluid_00000150.vti").is_file());
    assert_eq!(command(&resume(&chunked, Some(80), None)), 0);
    assert_same_files(&whole, &chunked);
    assert!(chunked.join("fluid_00000100.vti").is_file());
    assert!(!chunked.join("fluid_00000150.vti").exists());
    let rows: Vec<GrainRow> = read_rows(&chunked.join("grains.csv")).unwrap();
    let mut steps: Vec<u64> = rows.iter().map(|r| r.step).collect();
    steps.dedup();
    assert_eq!(steps, [0, 40, 80, 120, 160, 200, 230]);
    let _ = std::fs::remove_dir_all(&root);
}
