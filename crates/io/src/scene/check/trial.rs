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

/// What the trial did.
#[derive(Clone, Debug, PartialEq)]
pub struct Trial {
    /// Steps taken without an error.
    pub steps: u64,
    /// Wall time of the build and the steps (s).
    pub wall_s: f64,
    /// `build-failed` or `diverges-early` (errors), or `trial-short` (info: the budget ended
    /// the trial early); none when the trial took all its steps.
    pub finding: Option<Finding>,
}

/// Builds `scene` and steps it `steps` times or until `budget` is spent.
pub fn trial(scene: &Scene, steps: u64, budget: Duration) -> Trial {
    let start = Instant::now();
    let wall = || start.elapsed().as_secs_f64();
    let mut sim = match Simulation::from_scene(scene) {
        Ok(sim) => sim,
        Err(e) => {
            return Trial {
                steps: 0,
                wall_s: wall(),
                finding: Some(Finding {
                    severity: Severity::Error,
                    code: "build-failed",
                    message: format!("`run` cannot build this scene: {e}"),
                }),
            };
        }
    };
    let mut done = 0;
    while done < steps {
        if start.elapsed() > budget {
            return Trial {
                steps: done,
                wall_s: wall(),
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
                    format!("the run diverges within the first {steps} steps: {e}")
                }
                _ => format!("step {} fails: {e}", done + 1),
            };
            return Trial {
                steps: done,
                wall_s: wall(),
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
        finding: None,
    }
}
