//! `ebullition run` checkpoints and `--resume`, end to end on a small form of `sand-fast`
//! (80 × 80 cells, 12 grains with bonds, one driven bubble; a few dozen steps): a resumed run
//! writes the uninterrupted run's CSVs byte for byte, a run killed with SIGKILL resumes
//! cleanly, Ctrl-C leaves a checkpoint and exit code 130, and damaged or foreign checkpoints and
//! bad argument combinations exit with 2.

mod common;

use common::run_until_rows;
use ebullition::run::{CHECKPOINT_FILE, RunOptions, command};
use ebullition_coupling::checkpoint::{Checkpoint, FORMAT_VERSION};
use ebullition_io::output::csv::{BrokenBondRow, BubbleRow, read_rows};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A fresh folder for one test.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ebullition-resume-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `sand-fast` at 80 × 80 cells of 0.2 mm with 12 grains (bonded where they touch; bonds break
/// from about step 50) and the bubble driven up at 0.05 m/s; snapshots at steps 0, 40 and 80. The
/// bubble has the fluid's density here: the preset's light bubble diverges near step 100 at
/// this size (docs/journal/2026-12-coupling.md, "Known limits"), and the killed runs below must outlive
/// their polling. Written to `dir`.
fn small_sand(dir: &Path) -> PathBuf {
    let mut s = ebullition_io::scene::load("sand-fast").unwrap();
    s.name = "sand-small".into();
    s.domain.width = 0.016;
    s.domain.height = 0.016;
    s.packing.as_mut().unwrap().count = 12;
    s.bubble[0].x = 0.008;
    s.bubble[0].y = 0.004;
    s.bubble[0].drive_value = 0.05;
    s.bubble[0].density = 1000.0;
    let dt = s.dt();
    s.run.snapshot_times = vec![0.0, 40.0 * dt, 80.0 * dt];
    let path = dir.join("small.toml");
    std::fs::write(&path, ebullition_io::scene::to_toml(&s)).unwrap();
    path
}

fn fresh(scene: &Path, out: &Path, steps: u64) -> RunOptions {
    RunOptions {
        scene: Some(scene.display().to_string()),
        out: Some(out.to_path_buf()),
        steps: Some(steps),
        threads: Some(1),
        ..RunOptions::default()
    }
}

fn resume(checkpoint: &Path, steps: u64, threads: usize) -> RunOptions {
    RunOptions {
        resume: Some(checkpoint.to_path_buf()),
        steps: Some(steps),
        threads: Some(threads),
        ..RunOptions::default()
    }
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The frame files a `.pvd` lists.
fn pvd_files(pvd: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(pvd).unwrap();
    text.lines()
        .filter_map(|l| l.split(" file=\"").nth(1))
        .map(|r| r.split('"').next().unwrap().to_string())
        .collect()
}

const PVDS: [&str; 4] = ["fluid.pvd", "grains.pvd", "bonds.pvd", "bubbles.pvd"];

/// Every frame a `.pvd` in `dir` lists exists.
fn assert_series_complete(dir: &Path) {
    for pvd in PVDS {
        for f in pvd_files(&dir.join(pvd)) {
            assert!(dir.join(&f).is_file(), "{pvd} lists {f}, which is missing");
        }
    }
}

#[test]
fn resuming_after_n_steps_writes_the_uninterrupted_runs_files() {
    let root = temp_dir("split");
    let scene = small_sand(&root);
    let (whole, split, other) = (root.join("whole"), root.join("split"), root.join("other"));
    assert_eq!(command(&fresh(&scene, &whole, 100)), 0);
    assert_eq!(command(&fresh(&scene, &split, 50)), 0);
    let at_50 = root.join("at-50.bin");
    std::fs::copy(split.join(CHECKPOINT_FILE), &at_50).unwrap();
    assert_eq!(Checkpoint::read(&at_50).unwrap().step, 50);
    // The second half on two threads: the CSVs do not depend on that either.
    assert_eq!(command(&resume(&split.join(CHECKPOINT_FILE), 50, 2)), 0);
    for f in [
        "bubbles.csv",
        "bonds_broken.csv",
        "fluid.pvd",
        "bubbles.pvd",
        "bonds.pvd",
    ] {
        assert_eq!(read(&whole.join(f)), read(&split.join(f)), "{f} differs");
    }
    // Same state at the end: the final checkpoints are the same bytes.
    assert_eq!(
        read(&whole.join(CHECKPOINT_FILE)),
        read(&split.join(CHECKPOINT_FILE))
    );
    let rows: Vec<BubbleRow> = read_rows(&split.join("bubbles.csv")).unwrap();
    assert_eq!(
        rows.iter().map(|r| r.step).collect::<Vec<_>>(),
        [0, 25, 50, 75, 100]
    );
    let broken: Vec<BrokenBondRow> = read_rows(&split.join("bonds_broken.csv")).unwrap();
    assert!(
        broken.iter().any(|b| b.step > 50),
        "the scene must break bonds after the checkpoint: {broken:?}"
    );
    assert!(split.join("snapshot_00000080.png").is_file());
    assert_series_complete(&split);
    // Into another folder: only the rows after the checkpoint, the uninterrupted run's.
    assert_eq!(
        command(&RunOptions {
            out: Some(other.clone()),
            ..resume(&at_50, 50, 1)
        }),
        0
    );
    let after: Vec<BubbleRow> = read_rows(&other.join("bubbles.csv")).unwrap();
    let tail: Vec<BubbleRow> = rows.into_iter().filter(|r| r.step > 50).collect();
    assert_eq!(after, tail);
    assert_eq!(
        pvd_files(&other.join("fluid.pvd")),
        ["fluid_00000080.vti", "fluid_00000100.vti"]
    );
    assert_series_complete(&other);
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_run_killed_with_sigkill_resumes_to_the_uninterrupted_csvs() {
    let root = temp_dir("killed");
    let scene = small_sand(&root);
    let killed = root.join("killed");
    // Checkpoints every 50 steps, rows every 25: kill it while rows after its checkpoint
    // exist, so that the resume has to cut them.
    let mut child = Command::new(env!("CARGO_BIN_EXE_ebullition"))
        .args(["run", &scene.display().to_string(), "--out"])
        .arg(&killed)
        .args([
            "--steps",
            "100000",
            "--threads",
            "1",
            "--checkpoint-every",
            "50",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    let checkpoint = killed.join(CHECKPOINT_FILE);
    loop {
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "no checkpoint with later rows appeared"
        );
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
        if let Ok(ck) = Checkpoint::read(&checkpoint) {
            let rows: Vec<BubbleRow> = read_rows(&killed.join("bubbles.csv")).unwrap();
            if rows.last().is_some_and(|r| r.step > ck.step) {
                break;
            }
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL on Unix: no handler runs
    child.wait().unwrap();
    // As if it died inside an atomic write.
    let stale = killed.join(format!(".{CHECKPOINT_FILE}.tmp.4242"));
    std::fs::write(&stale, b"half a checkpoint").unwrap();
    let at = Checkpoint::read(&checkpoint).unwrap().step;
    let end = at + 30;
    assert_eq!(command(&resume(&checkpoint, 30, 2)), 0);
    let whole = root.join("whole");
    assert_eq!(command(&fresh(&scene, &whole, end)), 0);
    for f in ["bubbles.csv", "bonds_broken.csv"] {
        assert_eq!(read(&whole.join(f)), read(&killed.join(f)), "{f} differs");
    }
    assert_series_complete(&killed);
    assert!(!stale.exists(), "the resume removes stale temporaries");
    let _ = std::fs::remove_dir_all(&root);
}

#[cfg(unix)]
#[test]
fn ctrl_c_writes_a_checkpoint_exits_130_and_the_run_resumes() {
    let root = temp_dir("ctrl-c");
    let scene = small_sand(&root);
    let stopped = root.join("stopped");
    // Interrupt once a few rows are written (no checkpoint exists before: none is asked for).
    let child = run_until_rows(&scene, &stopped, 3);
    assert!(!stopped.join(CHECKPOINT_FILE).exists());
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted at step"), "{err}");
    let at = Checkpoint::read(&stopped.join(CHECKPOINT_FILE))
        .unwrap()
        .step;
    assert!(at >= 50, "interrupted after the rows of step 50, at {at}");
    let end = at + 20;
    assert_eq!(command(&resume(&stopped.join(CHECKPOINT_FILE), 20, 1)), 0);
    let whole = root.join("whole");
    assert_eq!(command(&fresh(&scene, &whole, end)), 0);
    for f in ["bubbles.csv", "bonds_broken.csv"] {
        assert_eq!(read(&whole.join(f)), read(&stopped.join(f)), "{f} differs");
    }
    let _ = std::fs::remove_dir_all(&root);
}

/// Runs the binary and returns (exit code, stderr).
fn binary(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_ebullition"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn foreign_damaged_or_missing_checkpoints_and_bad_arguments_exit_with_2() {
    let root = temp_dir("refused");
    let scene = small_sand(&root);
    let dir = root.join("run");
    assert_eq!(command(&fresh(&scene, &dir, 3)), 0);
    let good = read(&dir.join(CHECKPOINT_FILE));
    let file = |name: &str, bytes: &[u8]| {
        let p = root.join(name);
        std::fs::write(&p, bytes).unwrap();
        p.display().to_string()
    };
    // Another format version: refused, saying so.
    let mut other = good.clone();
    other[8..12].copy_from_slice(&7u32.to_le_bytes());
    let (code, err) = binary(&["run", "--resume", &file("v7.bin", &other)]);
    assert_eq!(code, 2, "{err}");
    let reads = format!("reads version {FORMAT_VERSION}");
    assert!(
        err.contains("format version 7") && err.contains(&reads),
        "{err}"
    );
    // Truncated: refused with the file and the byte offset, no panic.
    let cut = good.len() / 3;
    let truncated = file("cut.bin", &good[..cut]);
    let (code, err) = binary(&["run", "--resume", &truncated]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains(&format!("cut.bin: byte {cut}")) && err.contains("truncated"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    // A flipped byte: refused as corrupt.
    let mut flipped = good.clone();
    flipped[good.len() - 9] ^= 0xff;
    let (code, err) = binary(&["run", "--resume", &file("flip.bin", &flipped)]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("checksum") && err.contains("corrupt"), "{err}");
    let (code, err) = binary(&[
        "run",
        "--resume",
        &root.join("none.bin").display().to_string(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("none.bin"), "{err}");
    // Both or neither of SCENE and --resume; a zero checkpoint interval.
    let ck = dir.join(CHECKPOINT_FILE).display().to_string();
    let s = scene.display().to_string();
    assert_eq!(binary(&["run", &s, "--resume", &ck]).0, 2);
    assert_eq!(binary(&["run"]).0, 2);
    let both = RunOptions {
        resume: Some(dir.join(CHECKPOINT_FILE)),
        ..fresh(&scene, &dir, 1)
    };
    assert_eq!(command(&both), 2);
    assert_eq!(command(&RunOptions::default()), 2);
    let zero = RunOptions {
        checkpoint_every: Some(0),
        ..fresh(&scene, &root.join("zero"), 1)
    };
    assert_eq!(command(&zero), 2);
    // The refusals left the good checkpoint usable.
    assert_eq!(command(&resume(&dir.join(CHECKPOINT_FILE), 2, 1)), 0);
    let _ = std::fs::remove_dir_all(&root);
}
