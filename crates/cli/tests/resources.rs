//! Resource refusals and the trial, through the binary: a scene over the memory cap is refused
//! by `run` even with `--force` (exit 2) and is an error finding of `check` (exit 1); a scene
//! whose bodies would need more sub-steps than a step may take is refused by the build with its
//! key; `check`'s trial finds a scene that diverges at once.

mod common;

use common::{binary, temp_dir};

#[test]
fn memory_over_the_cap_is_refused_even_with_force() {
    let dir = temp_dir("memory-cap");
    let out = dir.join("out");
    let out = out.to_str().unwrap();
    let (code, err) = binary(&[
        "run",
        "tube-fast",
        "--max-memory",
        "1M",
        "--force",
        "--out",
        out,
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("memory-exceeds") && err.contains("lattice.spacing"),
        "{err}"
    );
    assert!(!std::path::Path::new(out).exists(), "nothing is written");
    let (code, err) = binary(&[
        "check",
        "tube-fast",
        "--max-memory",
        "1M",
        "--trial-steps",
        "0",
    ]);
    assert_eq!(code, 1, "{err}");
}

#[test]
fn too_many_substeps_are_refused_with_their_key() {
    let dir = temp_dir("substeps");
    let mut s = ebullition_io::scene::load("tube-fast").unwrap();
    s.capillary.contact_reduction = 1e9;
    let path = dir.join("stiff.toml");
    std::fs::write(&path, ebullition_io::scene::to_toml(&s)).unwrap();
    let path = path.to_str().unwrap();
    let out = dir.join("out");
    let (code, err) = binary(&[
        "run",
        path,
        "--force",
        "--steps",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("lattice.dt") && err.contains("sub-steps"),
        "{err}"
    );
    let (code, out) = common::binary_stdout(&["check", path, "--json"]);
    assert_eq!(code, 1);
    assert!(out.contains("\"build-failed\""), "{out}");
}

#[test]
fn the_trial_finds_an_early_divergence() {
    let dir = temp_dir("diverges");
    let mut s = ebullition_io::scene::load("tube-fast").unwrap();
    // The divergence guard at Mach 1e-6: the rising bubbles trip it within the first steps,
    // and nothing before the trial finds fault with the scene.
    s.lattice.as_mut().unwrap().mach_limit = 1e-6;
    let path = dir.join("guarded.toml");
    std::fs::write(&path, ebullition_io::scene::to_toml(&s)).unwrap();
    let (code, out) = common::binary_stdout(&["check", path.to_str().unwrap(), "--json"]);
    assert_eq!(code, 1, "{out}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let finding = v["findings"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["code"] == "diverges-early")
        .expect("the trial's finding");
    assert_eq!(finding["severity"], "error");
    assert!(
        finding["message"].as_str().unwrap().contains("step"),
        "{finding}"
    );
    assert!(v["derived"]["trial_steps"].as_u64().unwrap() < 50);
    let (code, _) = common::binary_stdout(&["check", path.to_str().unwrap(), "--trial-steps", "0"]);
    assert_eq!(code, 0, "without the trial nothing is found");
}

/// The address-space limit (`ulimit -v`) is one of the limits: sand-fast's bound (about
/// 71 MB) is above 60 MB, and the refusal names the limit's source.
#[cfg(unix)]
#[test]
fn the_address_space_limit_is_one_of_the_limits() {
    let dir = temp_dir("ulimit");
    let out = dir.join("out");
    let run = format!(
        "ulimit -v 60000 && exec '{}' run sand-fast --force --steps 1 --out '{}'",
        env!("CARGO_BIN_EXE_ebullition"),
        out.display()
    );
    let done = std::process::Command::new("bash")
        .args(["-c", &run])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&done.stderr);
    assert_eq!(done.status.code(), Some(2), "{err}");
    assert!(
        err.contains("ulimit -v") && err.contains("memory-exceeds"),
        "{err}"
    );
    assert!(!out.exists());
}
