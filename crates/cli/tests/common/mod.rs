//! Helpers shared by the command line's integration tests: fresh folders, a small fast scene,
//! the options of a short run, and the binary (run to completion, or started and left running).

#![allow(dead_code)]

pub mod counting;

use ebullition::run::RunOptions;
use ebullition_io::output::csv::{BubbleRow, read_rows};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The options of a run of `scene` into `out` for `steps` steps on one thread.
pub fn run_options(scene: &Path, out: &Path, steps: u64) -> RunOptions {
    RunOptions {
        scene: Some(scene.display().to_string()),
        out: Some(out.to_path_buf()),
        steps: Some(steps),
        threads: Some(1),
        ..RunOptions::default()
    }
}

/// Starts the binary on `run SCENE --out OUT --steps 100000 --threads 1` and returns it once
/// `bubbles.csv` holds `rows` rows (within 120 s; the run must still be going).
pub fn run_until_rows(scene: &Path, out: &Path, rows: usize) -> Child {
    let mut child = Command::new(env!("CARGO_BIN_EXE_ebullition"))
        .args(["run", &scene.display().to_string(), "--out"])
        .arg(out)
        .args(["--steps", "100000", "--threads", "1"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while read_rows::<BubbleRow>(&out.join("bubbles.csv")).map_or(true, |r| r.len() < rows) {
        assert!(t0.elapsed() < Duration::from_secs(120), "no rows appeared");
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
        std::thread::sleep(Duration::from_millis(5));
    }
    child
}

/// A fresh folder for one test.
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ebullition-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `sand-fast` at 80 × 80 cells with 12 grains and a bubble of the fluid's density driven up at
/// 0.05 m/s (as in `resume.rs`), named `name`, with snapshots at `snapshot_steps`; written to
/// `dir/small.toml`. Rows every 25 steps (the preset's output interval).
pub fn small_sand(dir: &Path, name: &str, snapshot_steps: &[u64]) -> PathBuf {
    let mut s = ebullition_io::scene::load("sand-fast").unwrap();
    s.name = name.into();
    s.domain.width = 0.016;
    s.domain.height = 0.016;
    s.packing.as_mut().unwrap().count = 12;
    s.bubble[0].x = 0.008;
    s.bubble[0].y = 0.004;
    s.bubble[0].drive_value = 0.05;
    s.bubble[0].density = 1000.0;
    let dt = s.dt();
    s.run.snapshot_times = snapshot_steps.iter().map(|&k| k as f64 * dt).collect();
    let path = dir.join("small.toml");
    std::fs::write(&path, ebullition_io::scene::to_toml(&s)).unwrap();
    path
}

/// Runs the binary in `cwd` and returns (exit code, stderr).
pub fn binary_in(cwd: &Path, args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_ebullition"))
        .args(args)
        .current_dir(cwd)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs the binary in the temporary folder and returns (exit code, stdout).
pub fn binary_stdout(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_ebullition"))
        .args(args)
        .current_dir(std::env::temp_dir())
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
    )
}

/// Runs the binary in the temporary folder and returns (exit code, stderr).
pub fn binary(args: &[&str]) -> (i32, String) {
    binary_in(&std::env::temp_dir(), args)
}

/// The names of the files in `dir`, sorted.
pub fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    v.sort();
    v
}
