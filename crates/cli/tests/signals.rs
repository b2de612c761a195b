//! SIGTERM and SIGHUP checkpoint like SIGINT: the run stops after its current step, writes its
//! checkpoint, and exits with 143 and 129 (SIGINT: 130, in `resume.rs`); the run then resumes.

#![cfg(unix)]

mod common;

use common::{small_sand, temp_dir};
use ebullition::run::CHECKPOINT_FILE;
use ebullition_coupling::checkpoint::Checkpoint;
use ebullition_io::output::csv::{BubbleRow, read_rows};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn interrupt_with(signal: &str, code: i32) {
    let root = temp_dir(&format!("signal-{signal}"));
    let scene = small_sand(&root, "small", &[0]);
    let out = root.join("out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_ebullition"))
        .args(["run", &scene.display().to_string(), "--out"])
        .arg(&out)
        .args(["--steps", "100000", "--threads", "1"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while read_rows::<BubbleRow>(&out.join("bubbles.csv")).map_or(true, |r| r.len() < 2) {
        assert!(t0.elapsed() < Duration::from_secs(120), "no rows appeared");
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
        std::thread::sleep(Duration::from_millis(5));
    }
    let sent = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let done = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&done.stderr);
    assert_eq!(done.status.code(), Some(code), "{signal}: {err}");
    assert!(
        err.contains("interrupted at step") && err.contains(&format!("by SIG{signal};")),
        "{err}"
    );
    let ck = Checkpoint::read(&out.join(CHECKPOINT_FILE)).unwrap();
    assert!(ck.step >= 25, "{signal}: checkpoint at step {}", ck.step);
    let resumed = ebullition::run::command(&ebullition::run::RunOptions {
        resume: Some(out.join(CHECKPOINT_FILE)),
        steps: Some(3),
        threads: Some(1),
        ..Default::default()
    });
    assert_eq!(resumed, 0);
    assert_eq!(
        Checkpoint::read(&out.join(CHECKPOINT_FILE)).unwrap().step,
        ck.step + 3
    );
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn sigterm_writes_a_checkpoint_and_exits_143() {
    interrupt_with("TERM", 143);
}

#[test]
fn sighup_writes_a_checkpoint_and_exits_129() {
    interrupt_with("HUP", 129);
}
