//! The trial: `check` builds the scene as `run` would and steps it, so that whatever `check`
//! accepts, `run` can build and step. A scene that cannot be built, or that diverges within the
//! trial, is an error finding.

use super::{Finding, Severity};
use crate::scene::Scene;
use ebullition_coupling::{Simulation, SimulationError};
use std::time::{Duration, Instant};

/// Steps of the trial by default: the early transients where a scene that cannot run shows it
/// (a start-up pressure wave, a body released into a wall, a bond that is stretched at once).
pub const TRIAL_STEPS: u64 = 50;

/// The wall-clock budget of the trial by default: a scene whose steps take longer is stepped
/// only as far as the budget goes (and says so).
pub const TRIAL_BUDGET: Duration = Duration::from_secs(20);

/// Steps the trial leaves out of its time per step: the first steps build the Verlet list, the
/// stencils' bands and the first moments, which the later steps reuse.
pub const WARM_UP_STEPS: u64 = 5;

/// The fewest timed steps (after the warm-up) that give a time per step.
pub const MIN_TIMED_STEPS: u64 = 10;

/// The trial steps on past its steps until it has timed this long (or reached
/// [`MAX_TIMING_STEPS`]), so that the time per step of a cheap scene is not a few milliseconds'
/// worth of noise.
pub const TIMED_AT_LEAST: Duration = Duration::from_millis(500);

/// The most steps the trial takes for its timing (it takes its own steps in any case).
pub const MAX_TIMING_STEPS: u64 = 1000;

/// What the trial did.
#[derive(Clone, Debug, PartialEq)]
pub struct Trial {
    /// Steps taken without an error.
    pub steps: u64,
    /// Wall time of the build and the steps (s).
    pub wall_s: f64,
    /// The mean wall time of one step after the first [`WARM_UP_STEPS`] (s), on the threads of
    /// the current pool: what a run of this scene takes per step on this machine. `None` when
    /// fewer than [`MIN_TIMED_STEPS`] steps followed the warm-up.
    pub step_s: Option<f64>,
    /// `build-failed` or `diverges-early` (errors), or `trial-short` (info: the budget ended
    /// the trial early); none when the trial took all its steps.
    pub finding: Option<Finding>,
}

/// Builds `scene` and steps it `steps` times or until `budget` is spent, then on (for the time
/// per step) until it has timed [`TIMED_AT_LEAST`] or taken [`MAX_TIMING_STEPS`] steps.
pub fn trial(scene: &Scene, steps: u64, budget: Duration) -> Trial {
    let start = Instant::now();
    let wall = || start.elapsed().as_secs_f64();
    let mut sim = match Simulation::from_scene(scene) {
        Ok(sim) => sim,
        Err(e) => {
            return Trial {
                steps: 0,
                wall_s: wall(),
                step_s: None,
                finding: Some(Finding {
                    severity: Severity::Error,
                    code: "build-failed",
                    message: format!("`run` cannot build this scene: {e}"),
                }),
            };
        }
    };
    let mut done = 0;
    let mut timed_from: Option<Instant> = None;
    let step_s = |done: u64, from: Option<Instant>| {
        let timed = done.saturating_sub(WARM_UP_STEPS);
        from.filter(|_| timed >= MIN_TIMED_STEPS)
            .map(|t| t.elapsed().as_secs_f64() / timed as f64)
    };
    let timing = |done: u64, from: Option<Instant>| {
        done < MAX_TIMING_STEPS && from.is_none_or(|t| t.elapsed() < TIMED_AT_LEAST)
    };
    while done < steps || (steps > 0 && timing(done, timed_from)) {
        if done == WARM_UP_STEPS {
            timed_from = Some(Instant::now());
        }
        if start.elapsed() > budget {
            if done >= steps {
                // Only the timing's extra steps were left.
                break;
            }
            return Trial {
                steps: done,
                wall_s: wall(),
                step_s: step_s(done, timed_from),
                finding: Some(Finding {
                    severity: Severity::Info,
                    code: "trial-short",
                    message: format!(
                        "the trial stepped {done} of {steps} steps in its {} s budget: the \
                         steps after it are not checked",
                        budget.as_secs_f64()
                    ),
                }),
            };
        }
        if let Err(e) = sim.step() {
            let message = match &e {
                SimulationError::Diverged { .. } => {
                    format!("the run diverges within the first {} steps: {e}", done + 1)
                }
                _ => format!("step {} fails: {e}", done + 1),
            };
            return Trial {
                steps: done,
                wall_s: wall(),
                step_s: None,
                finding: Some(Finding {
                    severity: Severity::Error,
                    code: "diverges-early",
                    message,
                }),
            };
        }
        done += 1;
    }
    Trial {
        steps: done,
        wall_s: wall(),
        step_s: step_s(done, timed_from),
        finding: None,
    }
}
