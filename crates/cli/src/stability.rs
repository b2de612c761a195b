//! `ebullition stability`: runs the stability map of `ebullition_validation::stability`,
//! writes its table, plot and JSON, and prints the result.

use ebullition_validation::stability::{self, report};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

/// What `stability` was asked to do.
#[derive(Clone, Debug, Default)]
pub struct StabilityOptions {
    /// Three values per axis and fewer steps (seconds, not minutes).
    pub quick: bool,
    /// Output folder; `None`: `stability-map` (or `stability-map-2`, …) in the working
    /// directory.
    pub out: Option<PathBuf>,
    /// Steps per point; `None`: the plan's (30 000, or 600 with `quick`).
    pub steps: Option<u64>,
    /// Print the result as JSON on stdout.
    pub json: bool,
    /// Worker threads; `None`: all cores.
    pub threads: Option<usize>,
}

/// The `stability` command; returns the exit code (0 when the map ran: a diverged point is a
/// result, not a failure).
pub fn command(opts: &StabilityOptions) -> i32 {
    if let Err(e) = crate::args::threads(opts.threads) {
        eprintln!("error: {e}");
        return 2;
    }
    if let Err(e) = crate::args::steps(opts.steps) {
        eprintln!("error: {e}");
        return 2;
    }
    let (dir, pool, threads) = match crate::study::folder_and_pool(
        opts.out.as_deref(),
        "stability",
        "map",
        opts.threads,
    ) {
        Ok(x) => x,
        Err(code) => return code,
    };
    let mut plan = stability::plan(opts.quick);
    plan.steps = opts.steps.unwrap_or(plan.steps);
    let n = plan.points.len();
    eprintln!(
        "stability map: {n} points of {} steps on {threads} thread(s); writing to {}",
        plan.steps,
        dir.display()
    );
    let finished = AtomicUsize::new(0);
    let map = pool.install(|| {
        stability::run_map(&plan, |p| {
            let k = finished.fetch_add(1, Ordering::Relaxed) + 1;
            eprintln!(
                "[{k}/{n}] {} {} = {:e}: {} after {} steps ({:.1} s)",
                p.axis.label(),
                p.row,
                p.value,
                report::outcome(p),
                p.steps,
                p.wall_s
            );
        })
    });
    if let Err(e) = report::write_all(&dir, &map) {
        eprintln!("error: {e}");
        return 1;
    }
    if opts.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&map).expect("a stability map serialises")
        );
    } else {
        print!("{}", report::markdown(&map));
    }
    eprintln!(
        "wrote stability.csv, stability.md, stability.json and stability.png to {}",
        dir.display()
    );
    0
}
