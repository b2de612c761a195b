//! `docs/tools/run_checks.py` reads what `run` writes today: the binary frames, and the bonds
//! frame at step 0 for the far-bond count.

use std::path::Path;
use std::process::Command;

#[test]
fn the_run_checks_tool_reads_a_runs_binary_frames() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let scene = std::fs::read_to_string(root.join("crates/validation/scenes/stability.toml"))
        .unwrap()
        .replace(
            "end_time = 0.3",
            "snapshot_times = [0.0, 0.001]\nend_time = 0.002",
        );
    let dir = std::env::temp_dir().join(format!("ebullition-run-checks-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("scene.in.toml");
    std::fs::write(&file, scene).unwrap();
    let out = dir.join("out");
    let run = Command::new(env!("CARGO_BIN_EXE_ebullition"))
        .args([
            "run",
            &file.display().to_string(),
            "--threads",
            "1",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(out.join("bonds_00000000.vtp").exists());
    let tool = Command::new("python3")
        .arg(root.join("docs/tools/run_checks.py"))
        .arg(&out)
        .arg("5e-4")
        .output()
        .expect("python3 runs (the test command needs it for the Python tests too)");
    let text = String::from_utf8_lossy(&tool.stdout);
    assert!(
        tool.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&tool.stderr)
    );
    // Nine grains start above the bubble; none of the 15 bonds breaks in 200 steps.
    assert!(text.contains("grains start in the band"), "{text}");
    let far = text
        .lines()
        .find(|l| l.starts_with("bonds farther than 2 bubble diameters"))
        .unwrap_or_else(|| panic!("no far-bond line in {text}"));
    assert!(far.contains(": 0 of 0"), "{far}");
    let _ = std::fs::remove_dir_all(&dir);
}
