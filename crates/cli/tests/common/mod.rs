//! Helpers shared by the integration tests of `args.rs`, `paths.rs`, `signals.rs` and
//! `chunked.rs`: fresh folders, a small fast scene, and the binary.

#![allow(dead_code)]

pub mod counting;

use std::path::{Path, PathBuf};
use std::process::Command;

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
