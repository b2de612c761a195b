//! `ebullition study SCENE`: runs a study plan of `ebullition_validation::study` with progress,
//! writes its table, plot and JSON, and prints the result.

use crate::progress::{Progress, STUDY_UNITS};
use ebullition_validation::study::{Outcome, plan_for, run_plan_with};
use std::path::{Path, PathBuf};

/// What `study` was asked to do.
#[derive(Clone, Debug, Default)]
pub struct StudyOptions {
    /// A preset name or a scene file.
    pub scene: String,
    /// The small set and the short window (a few minutes).
    pub quick: bool,
    /// Output folder; `None`: `study-NAME` (or `study-NAME-2`, …) in the working directory.
    pub out: Option<PathBuf>,
    /// Print the result as JSON on stdout.
    pub json: bool,
    /// Worker threads; `None`: all cores.
    pub threads: Option<usize>,
}

/// The `study` command; returns the exit code.
pub fn command(opts: &StudyOptions) -> i32 {
    if let Err(e) = crate::args::threads(opts.threads) {
        eprintln!("error: {e}");
        return 2;
    }
    let plan = match plan_for(&opts.scene, opts.quick) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    let (dir, pool, threads) =
        match folder_and_pool(opts.out.as_deref(), "study", &plan.scene_name, opts.threads) {
            Ok(x) => x,
            Err(code) => return code,
        };
    eprintln!(
        "study of {}: {} settings to t = {} s on {threads} thread(s); writing to {}",
        plan.scene_name,
        plan.settings.len(),
        plan.window,
        dir.display()
    );
    eprintln!("{}", plan.description);
    // Each finished setting is appended to `runs.jsonl` at once, so a study cut short keeps
    // what it measured.
    let log_path = dir.join("runs.jsonl");
    let _ = std::fs::remove_file(&log_path);
    let progress = Progress::new(
        STUDY_UNITS,
        "{bar:40} {percent:>3}%  {msg}  elapsed {elapsed}  ETA {eta}",
    );
    let result = pool.install(|| {
        run_plan_with(&plan, &progress, |_, row| {
            use std::io::Write as _;
            let line = serde_json::to_string(row).expect("a row serialises");
            let written = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(&log_path)
                .and_then(|mut f| writeln!(f, "{line}"));
            if let Err(e) = written {
                eprintln!("warning: cannot append to {}: {e}", log_path.display());
            }
        })
    });
    if let Err(e) = ebullition_validation::study::report::write_all(&dir, &result) {
        eprintln!("error: {e}");
        return 1;
    }
    if opts.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&result).expect("a study result serialises")
        );
    } else {
        print!(
            "{}",
            ebullition_validation::study::report::markdown(&result)
        );
    }
    eprintln!(
        "wrote study.csv, study.md, study.json and study.png to {}",
        dir.display()
    );
    match &result.rows[plan.reference].outcome {
        Outcome::Ok { .. } => 0,
        _ => {
            eprintln!("error: the reference did not finish: no errors could be measured");
            1
        }
    }
}

/// The output folder ([`prepare_folder`]) and a pool of `threads` worker threads with its size;
/// on failure the error is printed and the exit code returned (1 or 2 for the folder, 2 for
/// the pool).
pub(crate) fn folder_and_pool(
    out: Option<&Path>,
    prefix: &str,
    name: &str,
    threads: Option<usize>,
) -> Result<(PathBuf, rayon::ThreadPool, usize), i32> {
    let dir = prepare_folder(out, prefix, name).map_err(|(e, code)| {
        eprintln!("error: {e}");
        code
    })?;
    let (pool, threads) = ebullition_validation::thread_pool(threads).map_err(|e| {
        eprintln!("error: {e}");
        2
    })?;
    Ok((dir, pool, threads))
}

/// Creates the output folder (the given one, or `PREFIX-NAME`, `PREFIX-NAME-2`, …, NAME made
/// safe by [`crate::args::folder_name`]); exit code 2 when it is a file, 1 when it cannot be
/// created.
pub(crate) fn prepare_folder(
    out: Option<&Path>,
    prefix: &str,
    name: &str,
) -> Result<PathBuf, (String, i32)> {
    let stem = crate::args::folder_name(
        Path::new(name)
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("scene"),
    );
    let dir = match out {
        Some(d) => d.to_path_buf(),
        None => (1..)
            .map(|k| {
                if k == 1 {
                    PathBuf::from(format!("{prefix}-{stem}"))
                } else {
                    PathBuf::from(format!("{prefix}-{stem}-{k}"))
                }
            })
            .find(|p| !p.exists())
            .expect("an unused folder name exists"),
    };
    if dir.exists() && !dir.is_dir() {
        return Err((format!("the output folder {} is a file", dir.display()), 2));
    }
    std::fs::create_dir_all(&dir).map_err(|e| {
        (
            format!("cannot create the output folder {}: {e}", dir.display()),
            1,
        )
    })?;
    Ok(dir)
}
