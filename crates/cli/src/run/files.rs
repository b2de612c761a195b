//! The output folder: its creation (and refusal, or reuse), and which of its files a run wrote
//! (its frames, series, checkpoint and the temporaries of interrupted atomic writes) with their
//! removal (`--overwrite`, `--resume`).

use super::CHECKPOINT_FILE;
use crate::args;
use ebullition_io::output;
use ebullition_io::scene::{self, Scene};
use std::path::{Path, PathBuf};

/// The series stems and extensions of the frames a run writes ([`frame_file_name`]).
const FRAME_KINDS: [(&str, &str); 6] = [
    ("snapshot", "png"),
    ("snapshot", "svg"),
    ("fluid", "vti"),
    ("grains", "vtp"),
    ("bonds", "vtp"),
    ("bubbles", "vtp"),
];

/// The step of a frame file a run writes ([`FRAME_KINDS`], `STEM_00000040.EXT`).
pub(super) fn frame_step(name: &str) -> Option<u64> {
    FRAME_KINDS.iter().find_map(|(stem, ext)| {
        name.strip_prefix(stem)
            .and_then(|r| r.strip_prefix('_'))
            .and_then(|r| r.strip_suffix(ext))
            .and_then(|r| r.strip_suffix('.'))
            .filter(|digits| digits.len() >= 8 && digits.bytes().all(|b| b.is_ascii_digit()))
            .and_then(|digits| digits.parse::<u64>().ok())
    })
}

/// Whether `name` is the temporary of an atomic write (`.NAME.tmp.PID`) of a file a run writes.
pub(super) fn is_temporary(name: &str) -> bool {
    name.strip_prefix('.')
        .and_then(|r| r.rsplit_once(".tmp."))
        .is_some_and(|(target, pid)| {
            !pid.is_empty()
                && pid.bytes().all(|b| b.is_ascii_digit())
                && (target == CHECKPOINT_FILE
                    || [
                        ".pvd", ".png", ".svg", ".vti", ".vtp", ".toml", ".csv", ".json",
                    ]
                    .iter()
                    .any(|ext| target.ends_with(ext)))
        })
}

/// The series a run writes beside its frames.
const SERIES_FILES: [&str; 9] = [
    "bubbles.csv",
    "grains.csv",
    "bonds_broken.csv",
    "run.json",
    "fluid.pvd",
    "grains.pvd",
    "bonds.pvd",
    "bubbles.pvd",
    "scene.toml",
];

/// Whether a file of this name is one that `run` writes, and so one that `--overwrite` removes:
/// `scene.toml`, `run.json`, `bubbles.csv`, `grains.csv`, `bonds_broken.csv`, `checkpoint.bin`,
/// the `.pvd` series and their frames (`fluid_*.vti`, `grains_*.vtp`, `bonds_*.vtp`,
/// `bubbles_*.vtp`), the snapshots (`snapshot_*.png`, `snapshot_*.svg`), the bubble plots (PNG
/// and SVG), and
/// the temporaries of interrupted writes of these (`.NAME.tmp.PID`).
pub fn is_run_file(name: &str) -> bool {
    name == CHECKPOINT_FILE
        || SERIES_FILES.contains(&name)
        || output::plot::bubble_plots(&[]).iter().any(|(file, _)| {
            *file == name || output::raster::svg_path(Path::new(file)).as_os_str() == name
        })
        || frame_step(name).is_some()
        || is_temporary(name)
}

/// Removes the files of `dir` for which `remove(name)` holds; the error names the path.
fn remove_files(dir: &Path, remove: impl Fn(&str) -> bool) -> Result<(), String> {
    let entries = std::fs::read_dir(dir)
        .map_err(|e| format!("cannot list the output folder {}: {e}", dir.display()))?;
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        if remove(name) && entry.file_type().is_ok_and(|t| t.is_file()) {
            std::fs::remove_file(entry.path())
                .map_err(|e| format!("cannot remove {}: {e}", entry.path().display()))?;
        }
    }
    Ok(())
}

/// Removes the files of an earlier run from `dir` ([`is_run_file`]; `--overwrite`).
fn remove_run_files(dir: &Path) -> Result<(), String> {
    remove_files(dir, is_run_file)
}

/// Removes the frames of steps after `step` from `dir` (those a killed run wrote after its
/// checkpoint: a resumed run writes its own, and the `.pvd` lists only what exists) and the
/// temporary files of interrupted atomic writes.
pub(super) fn remove_frames_after(dir: &Path, step: u64) -> Result<(), String> {
    remove_files(dir, |name| {
        frame_step(name).is_some_and(|s| s > step) || is_temporary(name)
    })
}

/// Removes the ParaView frames of `step` itself (not its PNG snapshot) from `dir`: those an
/// invocation wrote only because it ended there, which an uninterrupted run does not have.
pub(super) fn remove_unscheduled_frames_at(dir: &Path, step: u64) -> Result<(), String> {
    remove_files(dir, |name| {
        frame_step(name) == Some(step) && !name.starts_with("snapshot_")
    })
}

/// What `run` may do with an output folder that holds files.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Reuse {
    /// Refuse it (exit 2).
    Refuse,
    /// Remove the files of an earlier run, then run into it.
    Overwrite,
    /// Continue the run in it (`--resume`).
    Resume,
}

/// The folder a checkpoint file lies in.
pub(super) fn checkpoint_folder(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Creates the output folder (the given one, or `NAME`, `NAME-2`, … in the working directory,
/// NAME the scene's name made safe) and writes the scene into it, which also proves it
/// writable. A given folder that holds anything is refused (exit 2) unless `reuse` allows it;
/// [`Reuse::Overwrite`] removes the files of an earlier run first. A folder that cannot be
/// created or written is exit 1.
pub(super) fn prepare_folder(
    out: Option<&Path>,
    scene: &Scene,
    reuse: Reuse,
) -> Result<PathBuf, (String, i32)> {
    let stem = args::folder_name(&scene.name);
    let dir = match out {
        Some(d) => d.to_path_buf(),
        None => (1..)
            .map(|k| match k {
                1 => PathBuf::from(&stem),
                k => PathBuf::from(format!("{stem}-{k}")),
            })
            .find(|p| !p.exists())
            .expect("an unused folder name exists"),
    };
    if dir.exists() && !dir.is_dir() {
        return Err((format!("the output folder {} is a file", dir.display()), 2));
    }
    let occupied = std::fs::read_dir(&dir).is_ok_and(|mut e| e.next().is_some());
    match reuse {
        Reuse::Refuse if occupied => {
            return Err((
                format!(
                    "the output folder {} is not empty; give another --out, or --overwrite to \
                     replace the files of the earlier run in it (its other files stay)",
                    dir.display()
                ),
                2,
            ));
        }
        Reuse::Overwrite if occupied => remove_run_files(&dir).map_err(|e| (e, 1))?,
        _ => {}
    }
    std::fs::create_dir_all(&dir).map_err(|e| {
        (
            format!("cannot create the output folder {}: {e}", dir.display()),
            1,
        )
    })?;
    let scene_file = dir.join("scene.toml");
    output::write_atomically(&scene_file, scene::to_toml_with_units(scene).as_bytes())
        .map_err(|e| (format!("cannot write {}: {e}", scene_file.display()), 1))?;
    Ok(dir)
}
