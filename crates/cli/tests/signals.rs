//! SIGTERM and SIGHUP checkpoint like SIGINT: the run stops after its current step, writes its
//! checkpoint, and exits with 143 and 129 (SIGINT: 130, in `resume.rs`); the run then resumes.

#![cfg(unix)]

mod common;

use common::{run_until_rows, small_sand, temp_dir};
use ebullition::run::CHECKPOINT_FILE;
use ebullition_coupling::checkpoint::Checkpoint;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn interrupt_with(signal: &str, code: i32) {
    let root = temp_dir(&format!("signal-{signal}"));
    let scene = small_sand(&root, "small", &[0]);
    let out = root.join("out");
    let child = run_until_rows(&scene, &out, 2);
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

/// A long step (silt-fast's packing without a fluid, at a step of 9000 DEM
/// sub-steps): the signal is acknowledged on stderr within a second, before the step ends.
#[test]
fn a_signal_is_acknowledged_within_a_second_during_a_long_step() {
    use std::io::{BufRead, BufReader};
    let root = temp_dir("acknowledge");
    let mut s = ebullition_io::scene::load("silt-fast").unwrap();
    s.lattice = None;
    s.bubble.clear();
    s.run.snapshot_times.clear();
    s.run.dt = Some(1e-6);
    let dem = ebullition_coupling::derived::derived(&s)
        .dem
        .expect("grains");
    s.run.dt = Some(9000.0 * dem.critical_step_s * s.dem.as_ref().unwrap().safety_factor);
    let path = root.join("slow.toml");
    std::fs::write(&path, ebullition_io::scene::to_toml(&s)).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_ebullition"))
        .args([
            "run",
            &path.display().to_string(),
            "--force",
            "--threads",
            "1",
            "--out",
        ])
        .arg(root.join("out"))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    let stderr = child.stderr.take().unwrap();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            let _ = tx.send((Instant::now(), line));
        }
    });
    let wait_for = |what: &str, limit: Duration| -> Instant {
        let t0 = Instant::now();
        loop {
            let left = limit.saturating_sub(t0.elapsed());
            let (at, line) = rx
                .recv_timeout(left)
                .unwrap_or_else(|_| panic!("no `{what}`"));
            if line.contains(what) {
                return at;
            }
        }
    };
    wait_for("writing to", Duration::from_secs(120));
    std::thread::sleep(Duration::from_millis(300));
    let sent_at = Instant::now();
    assert!(
        Command::new("kill")
            .args(["-INT", &child.id().to_string()])
            .status()
            .unwrap()
            .success()
    );
    let acknowledged = wait_for("SIGINT received", Duration::from_secs(5));
    assert!(
        acknowledged.duration_since(sent_at) < Duration::from_secs(1),
        "acknowledged after {:?}",
        acknowledged.duration_since(sent_at)
    );
    // The step in progress ends after the acknowledgement: the steps are long.
    let stopped = wait_for("interrupted at step", Duration::from_secs(60));
    assert!(stopped > acknowledged);
    eprintln!(
        "acknowledged {:?} after the signal, stopped {:?} after it",
        acknowledged.duration_since(sent_at),
        stopped.duration_since(sent_at)
    );
    assert_eq!(child.wait().unwrap().code(), Some(130));
    let _ = std::fs::remove_dir_all(&root);
}
