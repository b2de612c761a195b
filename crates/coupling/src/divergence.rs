//! The errors of a [`crate::Simulation`], and the divergence check that names step, time,
//! place and likely cause.
//!
//! After every fluid step the simulation checks, at a cost that scales with what was already
//! computed: the density and velocity the collision used (every cell, from the buffers the
//! immersed boundary filled anyway; without bodies every [`FLUID_CHECK_INTERVAL`] steps), each
//! grain's and bubble's state, and the DEM's largest overlap.

use ebullition_bubble::BubbleError;
use ebullition_dem::DemError;
use ebullition_ibm::IbmError;
use ebullition_lbm::LbmError;
use thiserror::Error;

/// Steps between fluid checks when the scene has no immersed bodies (the check then needs its
/// own moments pass, about half a fluid step).
pub const FLUID_CHECK_INTERVAL: u64 = 50;

/// The largest grain overlap, as a fraction of the smaller radius, before the run is stopped:
/// the linear contact law is meant for overlaps of a few per cent.
pub const OVERLAP_LIMIT: f64 = 0.5;

/// Where a divergence was found.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Place {
    /// A lattice cell: indices and centre (m).
    Cell {
        /// Column.
        i: usize,
        /// Row.
        j: usize,
        /// Centre x (m).
        x: f64,
        /// Centre y (m).
        y: f64,
    },
    /// A grain, by index, at its centre (m).
    Grain {
        /// Index in the grain list.
        index: usize,
        /// Centre x (m).
        x: f64,
        /// Centre y (m).
        y: f64,
    },
    /// The grain skeleton as a whole (a contact somewhere overlaps too much).
    Skeleton,
    /// A bubble, by index, at its centre (m).
    Bubble {
        /// Index in the scene's bubble list.
        index: usize,
        /// Centre x (m).
        x: f64,
        /// Centre y (m).
        y: f64,
    },
    /// A rigid disk, by index, at its centre (m).
    Disk {
        /// Index in the order the disks were added.
        index: usize,
        /// Centre x (m).
        x: f64,
        /// Centre y (m).
        y: f64,
    },
}

impl Place {
    /// The lattice cell `(i, j)` of a fluid cell; `None` for a body or the skeleton.
    pub fn cell(&self) -> Option<(usize, usize)> {
        match *self {
            Place::Cell { i, j, .. } => Some((i, j)),
            _ => None,
        }
    }

    /// The centre `(x, y)` (m) of the cell or body; `None` for the skeleton as a whole.
    pub fn position(&self) -> Option<(f64, f64)> {
        match *self {
            Place::Cell { x, y, .. }
            | Place::Grain { x, y, .. }
            | Place::Bubble { x, y, .. }
            | Place::Disk { x, y, .. } => Some((x, y)),
            Place::Skeleton => None,
        }
    }
}

impl std::fmt::Display for Place {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Place::Cell { i, j, x, y } => write!(f, "cell ({i}, {j}) at ({x:.4e}, {y:.4e}) m"),
            Place::Grain { index, x, y } => write!(f, "grain {index} at ({x:.4e}, {y:.4e}) m"),
            Place::Skeleton => write!(f, "the grain skeleton"),
            Place::Bubble { index, x, y } => write!(f, "bubble {index} at ({x:.4e}, {y:.4e}) m"),
            Place::Disk { index, x, y } => write!(f, "rigid disk {index} at ({x:.4e}, {y:.4e}) m"),
        }
    }
}

/// What can go wrong when a simulation is built from a scene or stepped.
#[derive(Clone, Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum SimulationError {
    /// The scene has a value outside its domain (the dotted key names it).
    #[error("scene key `{key}` {message}")]
    Scene {
        /// The dotted key, e.g. `lattice.tau`.
        key: String,
        /// What is expected.
        message: String,
    },
    /// The scene is valid value by value but cannot be built; the message says how to fix it.
    #[error("cannot build the scene: {what}")]
    Setup {
        /// What is wrong and how to fix it.
        what: String,
    },
    /// The fluid rejected its configuration.
    #[error("fluid (lbm): {0}")]
    Lbm(#[from] LbmError),
    /// The immersed boundary rejected a body or a setting (the body index is the IBM's order:
    /// grains first, then bubbles).
    #[error("immersed boundary: {0}")]
    Ibm(#[from] IbmError),
    /// The grains could not be built or stepped.
    #[error("grains (dem): {0}")]
    Dem(#[from] DemError),
    /// The bubbles could not be built.
    #[error("bubbles: {0}")]
    Bubble(#[from] BubbleError),
    /// The run diverged.
    #[error(
        "diverged at step {step} (t = {time_s:.6e} s) in {place}: {quantity}; likely cause: {cause}"
    )]
    Diverged {
        /// The fluid step at which it was found.
        step: u64,
        /// The simulated time (s).
        time_s: f64,
        /// Where.
        place: Place,
        /// What was found (with its value).
        quantity: String,
        /// The likely cause and what to change.
        cause: String,
    },
}

/// What a divergence message may name as a remedy: only what the scene has.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct CauseHints {
    /// A bubble has a drive (its velocity or acceleration is held).
    pub driven: bool,
    /// TRT or MRT with the odd rates' τ⁻ allowed above 1 and bodies that meet: the setting
    /// under which bodies in contact were seen to diverge (MRT at τ ≈ 0.51, τ⁻ up to 10),
    /// where τ⁻ ≤ 1, the presets' value, held.
    pub loose_odd_rates: bool,
}

impl CauseHints {
    /// The hints of `scene`.
    pub(crate) fn of(scene: &crate::scene::Scene) -> Self {
        use crate::scene::{DriveKind, Operator};
        let bodies = scene.has_grains() || scene.bubble.len() > 1;
        CauseHints {
            driven: scene.bubble.iter().any(|b| b.drive != DriveKind::None),
            loose_odd_rates: scene
                .lattice
                .as_ref()
                .is_some_and(|l| l.collision != Operator::Bgk && l.tau_minus_max > 1.0 && bodies),
        }
    }
}

/// Causes for a fluid cell that failed the check, as the message the error carries.
pub(crate) fn fluid_cause(
    rho: f64,
    speed: f64,
    mach_limit: f64,
    hints: CauseHints,
) -> (String, String) {
    let mach = speed / CS;
    let odd = if hints.loose_odd_rates {
        "; with bodies in contact, also set lattice.tau_minus_max = 1 (the presets' value)"
    } else {
        ""
    };
    let drive = if hints.driven { " or the drive" } else { "" };
    if !(rho.is_finite() && speed.is_finite()) {
        (
            format!("density {rho:e} or velocity {speed:e} not finite"),
            format!(
                "NaN in the fluid: τ too close to ½ for the forcing (raise lattice.tau with a \
                 smaller lattice.dt, or use collision = \"mrt\"){odd}"
            ),
        )
    } else if rho <= 0.0 {
        (
            format!("density {rho:e} ≤ 0"),
            format!("negative density: pressure waves too strong (lower lattice.dt{drive}){odd}"),
        )
    } else {
        (
            format!("Mach {mach:.3} > limit {mach_limit}"),
            format!(
                "Mach {mach:.2} > limit {mach_limit}: lower lattice.dt (the lattice speed scales \
                 with it){}{odd}",
                if hints.driven {
                    " or the drive velocity"
                } else {
                    ""
                }
            ),
        )
    }
}

const CS: f64 = crate::units::CS_LATTICE;

#[cfg(test)]
mod hint_tests {
    use super::*;

    /// A hint names only what the scene has: no drive in a scene without one, τ⁻ where the
    /// odd rates are loose and bodies meet.
    #[test]
    fn hints_name_only_what_the_scene_has() {
        let plain = CauseHints::default();
        let (_, cause) = fluid_cause(1.0, 0.5, 0.3, plain);
        assert!(
            !cause.contains("drive") && !cause.contains("tau_minus_max"),
            "{cause}"
        );
        let driven = CauseHints {
            driven: true,
            loose_odd_rates: true,
        };
        let (_, cause) = fluid_cause(1.0, 0.5, 0.3, driven);
        assert!(cause.contains("drive velocity") && cause.contains("tau_minus_max = 1"));
        let (_, cause) = fluid_cause(f64::NAN, 0.5, 0.3, driven);
        assert!(cause.contains("tau_minus_max = 1"), "{cause}");
    }
}
