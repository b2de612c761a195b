//! The `ebullition` command line, as a library: every command is a function here, so that tests
//! and scripts can call what the binary calls. Each command calls into the libraries and
//! prints; nothing else lives here:
//!
//! - scenes, presets, `check` and every writer: `ebullition_io`;
//! - the stepper: `ebullition_coupling::Simulation`;
//! - the validation suite, the benchmarks and the studies: `ebullition_validation`.
//!
//! [`run`](mod@run) steps a scene with progress and signal handling, writes its outputs and
//! checkpoints, and continues from a checkpoint; [`commands`] holds `scenes` and `check`;
//! [`args`] checks numeric arguments and makes folder names safe; [`signals`] turns SIGINT,
//! SIGTERM and SIGHUP into a flag and an exit code.
//!
//! Exit codes of every command: 0 done; 1 failed or diverged (a file that cannot be written,
//! a full disk included, names its path); 2 refused: bad input or usage; 130, 143, 129
//! interrupted by SIGINT, SIGTERM, SIGHUP.
//!
//! ```
//! use clap::Parser;
//! let cli = ebullition::Cli::parse_from(["ebullition", "check", "tube-fast"]);
//! assert!(matches!(cli.command, ebullition::Command::Check { .. }));
//! ```

pub mod args;
pub mod commands;
pub mod progress;
pub mod run;
pub mod signals;
pub mod stability;
pub mod study;

pub use ebullition_validation::Mode;
use ebullition_validation::{bench, validate};

use clap::{Parser, Subcommand};

/// Command-line arguments of the `ebullition` binary.
#[derive(Debug, Parser)]
#[command(
    name = "ebullition",
    version,
    about = "Gas bubbles migrating through saturated sediment: lattice Boltzmann + immersed boundary + DEM + discrete bubbles."
)]
pub struct Cli {
    /// The command to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run the validation suite: each case, its error, its tolerance, pass/fail.
    Validate {
        /// Print only a JSON array on stdout (progress goes to stderr).
        #[arg(long)]
        json: bool,
        /// Coarser settings (same case ids), finishing within about 3 minutes.
        #[arg(long)]
        quick: bool,
        /// Run only the cases whose id starts with one of these prefixes (e.g. `lbm/`); a
        /// prefix that matches no case is refused (exit 2) with the known ones.
        #[arg(long = "case", value_name = "PREFIX")]
        cases: Vec<String>,
    },
    /// Run the benchmarks: cell updates per second (MLUPS), particle steps per second.
    Bench {
        /// Print `{"machine": {...}, "results": [...]}` on stdout.
        #[arg(long)]
        json: bool,
        /// Fewer sizes, finishing within about 3 minutes.
        #[arg(long)]
        quick: bool,
        /// Run only the benchmarks whose name starts with one of these prefixes; a prefix that
        /// matches no benchmark is refused (exit 2) with the known ones.
        #[arg(long = "case", value_name = "PREFIX")]
        cases: Vec<String>,
    },
    /// List the built-in scenes, or print one as TOML (`scenes show NAME`).
    Scenes {
        /// `show NAME`: print that preset as TOML to start a scene from.
        #[command(subcommand)]
        action: Option<ScenesAction>,
    },
    /// Run a scene, or continue one from its checkpoint: progress on stderr, CSV series, PNG
    /// snapshots and plots, ParaView files, `checkpoint.bin`.
    #[command(group(clap::ArgGroup::new("start").required(true).args(["scene", "resume"])))]
    Run {
        /// A preset name (`ebullition scenes`) or the path of a scene file (or --resume).
        scene: Option<String>,
        /// Continue from this checkpoint (`DIR/checkpoint.bin`) instead of a scene.
        #[arg(long, value_name = "FILE")]
        resume: Option<std::path::PathBuf>,
        /// Output folder, missing or empty unless --overwrite or --resume (default: a new
        /// folder named after the scene, non-`[A-Za-z0-9._-]` characters replaced by `-`; with
        /// --resume, the checkpoint's folder, cut back to the checkpoint's step).
        #[arg(long, value_name = "DIR")]
        out: Option<std::path::PathBuf>,
        /// Run into a non-empty --out: first remove the files a run writes there (scene.toml,
        /// bubbles.csv, grains.csv, bonds_broken.csv, run.json, checkpoint.bin, the .pvd series
        /// and their .vti/.vtp frames, the snapshot and bubble figures); other files stay.
        #[arg(long)]
        overwrite: bool,
        /// Stop at this absolute simulated time (s; positive and finite).
        #[arg(long, value_name = "SECONDS")]
        until: Option<f64>,
        /// Stop after this many steps, at least 1 (counted from the checkpoint's step with
        /// --resume).
        #[arg(long, value_name = "N")]
        steps: Option<u64>,
        /// Worker threads, from 1 to 4 × the logical cores (default: all cores).
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
        /// Also write `checkpoint.bin` at every step that is a multiple of N (it is always
        /// written at the end and on SIGINT, SIGTERM and SIGHUP, which exit with 130, 143, 129).
        #[arg(long, value_name = "N")]
        checkpoint_every: Option<u64>,
        /// Run even if `check` reports errors (never past a resource refusal: memory).
        #[arg(long)]
        force: bool,
        /// Refuse the scene when its memory bound exceeds this cap (bytes, or with a suffix:
        /// 512M, 4G), besides the machine's own limits.
        #[arg(long, value_name = "BYTES", value_parser = args::bytes)]
        max_memory: Option<u64>,
        /// Also write ParaView frames every N steps, at least 1 (overrides the scene's
        /// `output.frame_every_steps`; kept in scene.toml and the checkpoint).
        #[arg(long, value_name = "N")]
        frame_every: Option<u64>,
        /// The binary ParaView frames' precision: f64 (default) or f32, about half the size
        /// (overrides the scene's `output.precision`).
        #[arg(long, value_name = "f32|f64")]
        precision: Option<ebullition_io::scene::FramePrecision>,
    },
    /// Derived lattice quantities and verdicts on a scene, before any cost is paid.
    Check {
        /// A preset name or the path of a scene file.
        scene: String,
        /// Print only JSON on stdout: `{"scene", "derived", "estimate_source", "findings"}`.
        #[arg(long)]
        json: bool,
        /// Build the scene as `run` would and step it this many steps (within 20 s); a build
        /// that fails or a run that diverges is an error finding. 0: no trial.
        #[arg(long, value_name = "N", default_value_t = ebullition_io::scene::check::trial::TRIAL_STEPS)]
        trial_steps: u64,
        /// Judge the memory bound against this cap too (bytes, or with a suffix: 512M, 4G).
        #[arg(long, value_name = "BYTES", value_parser = args::bytes)]
        max_memory: Option<u64>,
    },
    /// Run a scene over a set of settings and measure error against wall time: a table (CSV,
    /// Markdown, JSON) and a plot with the Pareto front.
    Study {
        /// A preset name (`tube`, `sand`, `silt` or their `-fast` variants) or a scene file.
        scene: String,
        /// A much smaller set of settings and a shorter window (a few minutes).
        #[arg(long)]
        quick: bool,
        /// Output folder (default `study-NAME`, or `study-NAME-2`, …).
        #[arg(long, value_name = "DIR")]
        out: Option<std::path::PathBuf>,
        /// Print the result as JSON on stdout instead of the Markdown table.
        #[arg(long)]
        json: bool,
        /// Worker threads, from 1 to 4 × the logical cores (default: all cores).
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
    },
    /// Map stable and unstable runs of a small coupled scene over τ − ½, a body's density and
    /// the fluid steps per contact period, with each failure's cause.
    Stability {
        /// Three values per axis and fewer steps (seconds, not minutes).
        #[arg(long)]
        quick: bool,
        /// Output folder (default `stability-map`, or `stability-map-2`, …).
        #[arg(long, value_name = "DIR")]
        out: Option<std::path::PathBuf>,
        /// Steps per point (default 30 000; 600 with `--quick`; the fixed-viscosity axis runs
        /// each point to the same simulated time instead), at least 1.
        #[arg(long, value_name = "N")]
        steps: Option<u64>,
        /// Print the result as JSON on stdout instead of the Markdown tables.
        #[arg(long)]
        json: bool,
        /// Worker threads, from 1 to 4 × the logical cores (default: all cores).
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
    },
}

/// What `ebullition scenes` does besides listing.
#[derive(Debug, Subcommand)]
pub enum ScenesAction {
    /// Print a preset as TOML.
    Show {
        /// The preset's name.
        name: String,
    },
}

/// Runs a parsed command line and returns the process exit code.
pub fn run(cli: Cli) -> i32 {
    match cli.command {
        Command::Validate { json, quick, cases } => {
            validate::command(json, Mode::from_quick(quick), &cases)
        }
        Command::Bench { json, quick, cases } => {
            bench::command(json, Mode::from_quick(quick), &cases)
        }
        Command::Scenes { action: None } => commands::scenes_list(),
        Command::Scenes {
            action: Some(ScenesAction::Show { name }),
        } => commands::scenes_show(&name),
        Command::Check {
            scene,
            json,
            trial_steps,
            max_memory,
        } => commands::check(&commands::CheckOptions {
            scene,
            json,
            trial_steps,
            max_memory,
        }),
        Command::Study {
            scene,
            quick,
            out,
            json,
            threads,
        } => study::command(&study::StudyOptions {
            scene,
            quick,
            out,
            json,
            threads,
        }),
        Command::Stability {
            quick,
            out,
            steps,
            json,
            threads,
        } => stability::command(&stability::StabilityOptions {
            quick,
            out,
            steps,
            json,
            threads,
        }),
        Command::Run {
            scene,
            resume,
            out,
            until,
            steps,
            threads,
            checkpoint_every,
            force,
            overwrite,
            max_memory,
            frame_every,
            precision,
        } => run::command_with(
            &run::RunOptions {
                scene,
                resume,
                out,
                until,
                steps,
                threads,
                checkpoint_every,
                force,
                overwrite,
                max_memory,
            },
            &run::OutputFlags {
                frame_every,
                precision,
            },
        ),
    }
}
