//! Safe paths and the exit codes of writes: a folder named after a scene's `name` stays one
//! plain folder of the working directory; `run` into a non-empty `--out` is refused unless
//! `--overwrite` (which removes the earlier run's files and leaves the others) or `--resume`;
//! a file that cannot be written exits 1 naming its path.

mod common;

use common::{binary_in, names, run_options, small_sand, temp_dir};
use ebullition::run::{CHECKPOINT_FILE, RunOptions, command};
use ebullition_io::output::csv::{BubbleRow, read_rows};
use std::path::Path;

fn steps_of(csv: &Path) -> Vec<u64> {
    let rows: Vec<BubbleRow> = read_rows(csv).unwrap();
    let mut steps: Vec<u64> = rows.iter().map(|r| r.step).collect();
    steps.dedup();
    steps
}

#[test]
fn scene_names_become_one_safe_folder_of_the_working_directory() {
    let root = temp_dir("names");
    let work = root.join("a").join("b");
    std::fs::create_dir_all(&work).unwrap();
    for (name, folder) in [
        ("../../x", "-.-..-x"),
        ("/abs/olute", "-abs-olute"),
        ("", "scene"),
        ("..", "scene"),
        ("a b/c", "a-b-c"),
    ] {
        let scene = small_sand(&root, name, &[]);
        let (code, err) = binary_in(
            &work,
            &["run", &scene.display().to_string(), "--steps", "1"],
        );
        assert_eq!(code, 0, "{name:?}: {err}");
        assert!(
            work.join(folder).join("scene.toml").is_file(),
            "{name:?}: {:?}",
            names(&work)
        );
        std::fs::remove_dir_all(work.join(folder)).unwrap();
        assert!(names(&work).is_empty(), "{name:?}: {:?}", names(&work));
        // Nothing was written beside the working folder or above it.
        assert_eq!(names(&root), ["a", "small.toml"], "{name:?}");
        assert_eq!(names(&root.join("a")), ["b"], "{name:?}");
    }
    assert!(!Path::new("/abs").exists());
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_non_empty_out_is_refused_unless_overwrite_which_clears_the_earlier_run() {
    let root = temp_dir("overwrite");
    let scene = small_sand(&root, "small", &[0, 40, 80]);
    let out = root.join("out");
    assert_eq!(command(&run_options(&scene, &out, 80)), 0);
    std::fs::write(out.join("notes.txt"), b"mine").unwrap();
    std::fs::create_dir(out.join("analysis")).unwrap();
    let before = names(&out);
    assert!(before.contains(&"snapshot_00000080.png".to_string()));
    assert!(before.contains(&"bubble_x.png".to_string()));
    // Refused, and nothing touched.
    let (code, err) = binary_in(
        &root,
        &[
            "run",
            "small.toml",
            "--out",
            "out",
            "--steps",
            "10",
            "--threads",
            "1",
        ],
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--overwrite") && err.contains("out"), "{err}");
    assert_eq!(names(&out), before);
    // --overwrite: a run of 10 steps leaves only its own frames and rows, and the other files.
    let again = RunOptions {
        overwrite: true,
        ..run_options(&scene, &out, 10)
    };
    assert_eq!(command(&again), 0);
    let after = names(&out);
    for gone in [
        "snapshot_00000040.png",
        "snapshot_00000080.png",
        "fluid_00000080.vti",
        "grains_00000040.vtp",
        "bubbles_00000080.vtp",
    ] {
        assert!(
            !after.contains(&gone.to_string()),
            "{gone} stayed: {after:?}"
        );
    }
    for kept in [
        "notes.txt",
        "analysis",
        "snapshot_00000000.png",
        CHECKPOINT_FILE,
    ] {
        assert!(
            after.contains(&kept.to_string()),
            "{kept} missing: {after:?}"
        );
    }
    assert_eq!(std::fs::read(out.join("notes.txt")).unwrap(), b"mine");
    assert_eq!(steps_of(&out.join("bubbles.csv")), [0, 10]);
    let fresh = root.join("fresh");
    assert_eq!(command(&run_options(&scene, &fresh, 10)), 0);
    let mut expected = names(&fresh);
    expected.extend(["analysis".to_string(), "notes.txt".to_string()]);
    expected.sort();
    assert_eq!(after, expected);
    for f in names(&fresh).into_iter().filter(|f| f != "run.json") {
        assert_eq!(
            std::fs::read(fresh.join(&f)).unwrap(),
            std::fs::read(out.join(&f)).unwrap(),
            "{f} differs from a fresh run's"
        );
    }
    // --resume may write into a non-empty folder (here another one).
    let other = root.join("other");
    std::fs::create_dir(&other).unwrap();
    std::fs::write(other.join("notes.txt"), b"mine").unwrap();
    let resumed = RunOptions {
        resume: Some(out.join(CHECKPOINT_FILE)),
        out: Some(other.clone()),
        steps: Some(5),
        threads: Some(1),
        ..RunOptions::default()
    };
    assert_eq!(command(&resumed), 0);
    assert_eq!(steps_of(&other.join("bubbles.csv")), [15]);
    // An empty folder is fine without --overwrite; a file is not a folder.
    let empty = root.join("empty");
    std::fs::create_dir(&empty).unwrap();
    assert_eq!(command(&run_options(&scene, &empty, 1)), 0);
    assert_eq!(
        command(&run_options(&scene, &root.join("small.toml"), 1)),
        2
    );
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_file_that_cannot_be_written_exits_1_naming_its_path() {
    let root = temp_dir("unwritable");
    small_sand(&root, "small", &[0, 40]);
    let run = |out: &str, steps: &str| {
        binary_in(
            &root,
            &[
                "run",
                "small.toml",
                "--out",
                out,
                "--steps",
                steps,
                "--threads",
                "1",
                "--overwrite",
            ],
        )
    };
    // The folder cannot be made: a file is in its way.
    let (code, err) = run("small.toml/sub", "1");
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("small.toml/sub"), "{err}");
    // A series cannot be created: a folder has its name.
    std::fs::create_dir_all(root.join("series").join("bubbles.csv")).unwrap();
    let (code, err) = run("series", "1");
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("bubbles.csv"), "{err}");
    // A frame cannot be written half-way through the run.
    std::fs::create_dir_all(root.join("frame").join("snapshot_00000040.png")).unwrap();
    let (code, err) = run("frame", "60");
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("snapshot_00000040.png"), "{err}");
    assert_eq!(steps_of(&root.join("frame").join("bubbles.csv")), [0, 25]);
    let _ = std::fs::remove_dir_all(&root);
}
