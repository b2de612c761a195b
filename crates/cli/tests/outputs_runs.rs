//! The outputs a researcher works with, end to end on small scenes: a final frame at the end of
//! every invocation (the run's end, `--steps`, `--until`, a signal), dropped on resume when it
//! was off the schedule; `run.json` at the start and the end; `grains.csv`; the `[output]`
//! section and its command-line overrides (`--frame-every`, `--precision`).

#![cfg(unix)]

mod common;

use common::{binary_in, names, run_options, run_until_rows, small_sand, temp_dir};
use ebullition::run::{CHECKPOINT_FILE, OutputFlags, RunOptions, command, command_with};
use ebullition_coupling::Simulation;
use ebullition_coupling::checkpoint::Checkpoint;
use ebullition_coupling::scene::FramePrecision;
use ebullition_io::output::csv::{BubbleRow, GRAINS_HEADER, GrainRow, read_rows};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The frame files a `.pvd` lists.
fn pvd_files(pvd: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(pvd).unwrap();
    text.lines()
        .filter_map(|l| l.split(" file=\"").nth(1))
        .map(|r| r.split('"').next().unwrap().to_string())
        .collect()
}

/// The steps of the frames of one series in `dir`'s `.pvd`, each of whose files exists.
fn frame_steps(dir: &Path, series: &str) -> Vec<u64> {
    pvd_files(&dir.join(format!("{series}.pvd")))
        .iter()
        .map(|f| {
            assert!(dir.join(f).is_file(), "{f} is listed but missing");
            f[series.len() + 1..series.len() + 9].parse().unwrap()
        })
        .collect()
}

fn run_json(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap()
}

/// The small sand scene with `extra` appended (an `[output]` section), at `dir/small.toml`.
fn scene_with(dir: &Path, snapshots: &[u64], extra: &str) -> PathBuf {
    let path = small_sand(dir, "small", snapshots);
    let mut text = std::fs::read_to_string(&path).unwrap();
    text.push_str(extra);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn every_invocation_ends_with_a_frame_tube_fast_3000_steps_included() {
    let root = temp_dir("outputs-final");
    let (code, err) = binary_in(
        &root,
        &["run", "tube-fast", "--steps", "3000", "--out", "tube"],
    );
    assert_eq!(code, 0, "{err}");
    let tube = root.join("tube");
    assert_eq!(frame_steps(&tube, "fluid"), [0, 3000]);
    assert_eq!(frame_steps(&tube, "bubbles"), [0, 3000]);
    // The final frame is ParaView's; the PNG snapshots stay at the scene's times.
    assert!(!tube.join("snapshot_00003000.png").exists());
    // `--until`: the frame of the step it stops at.
    let scene = scene_with(&root, &[0], "");
    let dt = ebullition_io::scene::read(&scene).unwrap().dt();
    let until = RunOptions {
        until: Some(17.0 * dt),
        steps: None,
        ..run_options(&scene, &root.join("until"), 0)
    };
    assert_eq!(command(&until), 0);
    for series in ["fluid", "grains", "bonds", "bubbles"] {
        assert_eq!(
            frame_steps(&root.join("until"), series),
            [0, 17],
            "{series}"
        );
    }
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_signal_leaves_the_final_frame_and_run_json_and_the_resume_drops_that_frame() {
    let root = temp_dir("outputs-signal");
    let scene = scene_with(&root, &[0], "");
    let out = root.join("out");
    let child = run_until_rows(&scene, &out, 2);
    let running = run_json(&out);
    assert_eq!(running["status"], "running");
    assert!(running["end_unix_s"].is_null());
    assert!(
        Command::new("kill")
            .args(["-TERM", &child.id().to_string()])
            .status()
            .unwrap()
            .success()
    );
    let done = child.wait_with_output().unwrap();
    assert_eq!(
        done.status.code(),
        Some(143),
        "{}",
        String::from_utf8_lossy(&done.stderr)
    );
    let at = Checkpoint::read(&out.join(CHECKPOINT_FILE)).unwrap().step;
    assert_eq!(frame_steps(&out, "fluid"), [0, at]);
    assert_eq!(frame_steps(&out, "grains"), [0, at]);
    let json = run_json(&out);
    assert_eq!(json["status"], "interrupted by SIGTERM");
    assert_eq!(json["last_step"], at);
    assert!(json["end_unix_s"].as_f64().unwrap() >= json["start_unix_s"].as_f64().unwrap());
    // The frame at `at` was written only because the invocation ended there.
    let resumed = RunOptions {
        resume: Some(out.join(CHECKPOINT_FILE)),
        steps: Some(5),
        threads: Some(1),
        ..RunOptions::default()
    };
    assert_eq!(command(&resumed), 0);
    assert_eq!(frame_steps(&out, "fluid"), [0, at + 5]);
    assert!(!out.join(format!("fluid_{at:08}.vti")).exists());
    let json = run_json(&out);
    assert_eq!(json["status"], "done");
    assert_eq!(
        (json["first_step"].clone(), json["last_step"].clone()),
        (at.into(), (at + 5).into())
    );
    assert_eq!(json["steps_done"], 5);
    assert!(
        json["resumed_from"]
            .as_str()
            .unwrap()
            .ends_with(CHECKPOINT_FILE)
    );
    let _ = std::fs::remove_dir_all(&root);
}

/// FNV-1a 64.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

#[test]
fn run_json_says_what_ran_where_and_how_it_ended() {
    let root = temp_dir("outputs-json");
    let scene = scene_with(&root, &[0], "");
    let out = root.join("out");
    assert_eq!(command(&run_options(&scene, &out, 20)), 0);
    let j = run_json(&out);
    assert_eq!(j["version"], env!("CARGO_PKG_VERSION"));
    // The build script's commit (git rev-parse HEAD), the same for this test crate.
    assert_eq!(
        j["commit"],
        option_env!("EBULLITION_COMMIT").unwrap_or("unknown")
    );
    let commit = j["commit"].as_str().unwrap();
    assert!(
        commit == "unknown"
            || (commit.len() == 40 && commit.bytes().all(|b| b.is_ascii_hexdigit())),
        "{commit}"
    );
    assert!(!j["command_line"].as_array().unwrap().is_empty());
    assert_eq!(j["threads"], 1);
    assert_eq!(j["machine"]["os"], std::env::consts::OS);
    assert_eq!(j["machine"]["arch"], std::env::consts::ARCH);
    assert!(j["machine"]["logical_cores"].as_u64().unwrap() >= 1);
    assert!(j["machine"].get("hostname").is_some());
    let (start, end) = (
        j["start_unix_s"].as_f64().unwrap(),
        j["end_unix_s"].as_f64().unwrap(),
    );
    assert!(start > 1.6e9 && end >= start && j["wall_s"].as_f64().unwrap() >= 0.0);
    for key in ["start_utc", "end_utc"] {
        let s = j[key].as_str().unwrap();
        assert!(
            s.len() == 24 && s.ends_with('Z') && &s[10..11] == "T",
            "{s}"
        );
    }
    assert_eq!(j["first_step"], 0);
    assert_eq!(j["last_step"], 20);
    assert_eq!(j["steps_done"], 20);
    let dt = ebullition_io::scene::read(&scene).unwrap().dt();
    assert!((j["time_reached_s"].as_f64().unwrap() - 20.0 * dt).abs() < 1e-12);
    assert_eq!(j["status"], "done");
    assert_eq!(j["scene"], "small");
    let toml = std::fs::read(out.join("scene.toml")).unwrap();
    assert_eq!(j["scene_fnv1a64"], format!("{:016x}", fnv1a(&toml)));
    // The findings are `check`'s, with their code, severity and message.
    let findings = j["findings"].as_array().unwrap();
    assert!(!findings.is_empty());
    for f in findings {
        assert!(f["code"].is_string() && f["message"].is_string(), "{f}");
        assert!(["info", "warning", "error"].contains(&f["severity"].as_str().unwrap()));
    }
    // A run that fails says so, with the path.
    std::fs::create_dir_all(root.join("failed").join("snapshot_00000000.png")).unwrap();
    let failed = RunOptions {
        overwrite: true,
        ..run_options(&scene, &root.join("failed"), 5)
    };
    assert_eq!(command(&failed), 1);
    let j = run_json(&root.join("failed"));
    let status = j["status"].as_str().unwrap();
    assert!(
        status.starts_with("failed: ") && status.contains("snapshot_00000000.png"),
        "{status}"
    );
    // A run that diverges (the guard at Mach 1e-6 trips within the first steps) says where.
    let mut s = ebullition_io::scene::load("tube-fast").unwrap();
    s.lattice.as_mut().unwrap().mach_limit = 1e-6;
    let guarded = root.join("guarded.toml");
    std::fs::write(&guarded, ebullition_io::scene::to_toml(&s)).unwrap();
    assert_eq!(
        command(&run_options(&guarded, &root.join("diverged"), 200)),
        1
    );
    let j = run_json(&root.join("diverged"));
    let status = j["status"].as_str().unwrap();
    assert!(
        status.starts_with("diverged: ") && status.contains("step"),
        "{status}"
    );
    assert!(j["last_step"].as_u64().unwrap() < 200);
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn grains_csv_holds_every_grain_at_its_own_interval_and_the_end() {
    let root = temp_dir("outputs-grains");
    let scene = scene_with(&root, &[], "\n[output]\ngrains_every_steps = 10\n");
    let out = root.join("out");
    assert_eq!(command(&run_options(&scene, &out, 25)), 0);
    let text = std::fs::read_to_string(out.join("grains.csv")).unwrap();
    assert_eq!(text.lines().next().unwrap(), GRAINS_HEADER);
    assert_eq!(
        GRAINS_HEADER,
        "t,step,id,x,y,vx,vy,omega,radius,fx,fy,torque,contacts"
    );
    let rows: Vec<GrainRow> = read_rows(&out.join("grains.csv")).unwrap();
    let mut steps: Vec<u64> = rows.iter().map(|r| r.step).collect();
    steps.dedup();
    assert_eq!(steps, [0, 10, 20, 25]);
    // The bubble rows keep the scene's interval (25).
    let bubbles: Vec<BubbleRow> = read_rows(&out.join("bubbles.csv")).unwrap();
    assert_eq!(bubbles.iter().map(|r| r.step).collect::<Vec<_>>(), [0, 25]);
    // The last rows are the simulation's state at step 25, bit for bit.
    let s = ebullition_io::scene::read(&scene).unwrap();
    let mut sim = Simulation::from_scene(&s).unwrap();
    let stop = std::sync::atomic::AtomicBool::new(false);
    sim.advance(25, &stop, |_| std::ops::ControlFlow::Continue(()))
        .unwrap();
    let last: Vec<&GrainRow> = rows.iter().filter(|r| r.step == 25).collect();
    let (records, dynamics) = (sim.grain_records(), sim.grain_dynamics());
    assert_eq!(last.len(), records.len());
    assert_eq!(records.len(), 12);
    for (k, r) in last.iter().enumerate() {
        let (g, d) = (&records[k], &dynamics[k]);
        assert_eq!(r.id, k as u64);
        assert_eq!(r.t, sim.time_s());
        assert_eq!([r.x, r.y, r.radius], [g.x, g.y, g.radius]);
        assert_eq!([r.vx, r.vy, r.omega], [d.vx, d.vy, d.omega]);
        assert_eq!([r.fx, r.fy, r.torque], [d.fx, d.fy, d.torque]);
        assert_eq!(r.contacts, u64::from(d.contacts));
    }
    assert!(last.iter().any(|r| r.contacts > 0 && r.fy != 0.0));
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn the_output_section_is_read_checked_and_overridden_from_the_command_line() {
    let root = temp_dir("outputs-section");
    // Every preset parses, with the default section.
    for p in ebullition_io::scene::presets::PRESETS {
        let s = ebullition_io::scene::load(p.name).unwrap();
        assert!(s.output.is_default(), "{}", p.name);
        assert!(!ebullition_io::scene::to_toml(&s).contains("[output]"));
    }
    // A misspelt key and a value out of range are refused, naming the key.
    for (extra, key) in [
        ("frames_every_steps = 3", "frames_every_steps"),
        ("frame_every_steps = 0", "output.frame_every_steps"),
        ("fields = [\"speed\"]", "output.fields"),
        ("precision = \"f16\"", "output.precision"),
    ] {
        let dir = root.join(format!("bad-{}", key.len()));
        std::fs::create_dir_all(&dir).unwrap();
        scene_with(&dir, &[], &format!("\n[output]\n{extra}\n"));
        let (code, err) = binary_in(&dir, &["run", "small.toml", "--steps", "1", "--out", "o"]);
        assert_eq!(code, 2, "{extra}: {err}");
        assert!(err.contains(key), "{extra}: {err}");
    }
    // Frames every 10 steps in f32; every 4.4 Δt without fluid fields.
    let scene = scene_with(
        &root,
        &[],
        "\n[output]\nframe_every_steps = 10\nprecision = \"f32\"\n",
    );
    let out = root.join("every");
    assert_eq!(command(&run_options(&scene, &out, 25)), 0);
    assert_eq!(frame_steps(&out, "fluid"), [0, 10, 20, 25]);
    let bytes = std::fs::read(out.join("fluid_00000010.vti")).unwrap();
    let text = String::from_utf8_lossy(&bytes);
    let head = text.split("<AppendedData").next().unwrap();
    assert!(head.contains("type=\"Float32\" Name=\"density\""), "{head}");
    let dt = ebullition_io::scene::read(&scene).unwrap().dt();
    let timed_dir = root.join("timed-scene");
    std::fs::create_dir_all(&timed_dir).unwrap();
    let timed = scene_with(
        &timed_dir,
        &[],
        &format!("\n[output]\nframe_every_s = {}\nfields = []\n", 4.4 * dt),
    );
    let out = root.join("timed");
    assert_eq!(command(&run_options(&timed, &out, 20)), 0);
    // The steps nearest 4.4 k: 0, 4, 8.8, 13.2, 17.6, and the end.
    assert_eq!(frame_steps(&out, "grains"), [0, 4, 9, 13, 18, 20]);
    assert!(!out.join("fluid.pvd").exists());
    assert!(!names(&out).iter().any(|n| n.ends_with(".vti")));
    // --frame-every and --precision override the scene's, and stay in scene.toml.
    let out = root.join("flags");
    let flags = OutputFlags {
        frame_every: Some(7),
        precision: Some(FramePrecision::F64),
    };
    assert_eq!(command_with(&run_options(&scene, &out, 15), &flags), 0);
    assert_eq!(frame_steps(&out, "fluid"), [0, 7, 14, 15]);
    let written = ebullition_io::scene::read(&out.join("scene.toml")).unwrap();
    assert_eq!(written.output.frame_every_steps, Some(7));
    assert_eq!(written.output.precision, FramePrecision::F64);
    let zero = OutputFlags {
        frame_every: Some(0),
        ..OutputFlags::default()
    };
    assert_eq!(
        command_with(&run_options(&scene, &root.join("zero"), 1), &zero),
        2
    );
    let _ = std::fs::remove_dir_all(&root);
}
