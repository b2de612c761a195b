//! What every front end reads off a running simulation in the same way: the rows of the CSV
//! series at the current step, and a checkpoint with the scene inside it. The command line's
//! `run` and the Python package both use these, so their rows are the same bits.
//!
//! ```
//! use ebullition_coupling::Simulation;
//! use ebullition_io::scene::{self, presets};
//! use ebullition_io::state;
//! let mut scene = scene::parse(presets::find("tube-fast").unwrap().toml, "tube-fast").unwrap();
//! scene.domain.width = 0.01; // a small box: the example steps quickly
//! scene.domain.height = 0.02;
//! for (k, b) in scene.bubble.iter_mut().enumerate() {
//!     (b.x, b.y, b.radius) = (0.0025 + 0.005 * k as f64, 0.005, 0.001);
//! }
//! let mut sim = Simulation::from_scene(&scene).unwrap();
//! sim.step().unwrap();
//! let rows = state::bubble_rows(&sim);
//! assert_eq!((rows.len(), rows[0].step), (2, 1));
//! assert_eq!(rows[1].id, 1);
//! ```

use crate::output::csv::{BondMode, BrokenBondRow, BubbleRow, GrainRow};
use crate::scene::{self, Scene, SceneError};
use ebullition_coupling::checkpoint::{Checkpoint, CheckpointError};
use ebullition_coupling::{BreakMode, Simulation};
use std::path::Path;

/// The `bubbles.csv` rows of the current step: one per bubble, in id order.
pub fn bubble_rows(sim: &Simulation) -> Vec<BubbleRow> {
    let (t, step) = (sim.time_s(), sim.step_count());
    sim.bubble_records()
        .iter()
        .map(|b| BubbleRow {
            t,
            step,
            id: b.id as u64,
            x: b.x,
            y: b.y,
            vx: b.vx,
            vy: b.vy,
            radius: b.radius,
            fx_hydro: b.fx_hydro,
            fy_hydro: b.fy_hydro,
        })
        .collect()
}

/// The `grains.csv` rows of the current step: one per grain, in the DEM's order.
pub fn grain_rows(sim: &Simulation) -> Vec<GrainRow> {
    let (t, step) = (sim.time_s(), sim.step_count());
    sim.grain_records()
        .iter()
        .zip(sim.grain_dynamics())
        .enumerate()
        .map(|(id, (g, d))| GrainRow {
            t,
            step,
            id: id as u64,
            x: g.x,
            y: g.y,
            vx: d.vx,
            vy: d.vy,
            omega: d.omega,
            radius: g.radius,
            fx: d.fx,
            fy: d.fy,
            torque: d.torque,
            contacts: u64::from(d.contacts),
        })
        .collect()
}

/// The `bonds_broken.csv` rows of the breakages after the first `from` (all of them with 0),
/// in the order they happened.
pub fn broken_bond_rows(sim: &Simulation, from: usize) -> Vec<BrokenBondRow> {
    let all = sim.breakages();
    all.get(from..)
        .unwrap_or_default()
        .iter()
        .map(|b| BrokenBondRow {
            t: b.time_s,
            step: b.step,
            i: b.i as u64,
            j: b.j as u64,
            x: b.x,
            y: b.y,
            mode: match b.mode {
                BreakMode::Tension => BondMode::Tension,
                BreakMode::Shear => BondMode::Shear,
            },
        })
        .collect()
}

/// Why a checkpoint could not be resumed from.
#[derive(Debug, thiserror::Error)]
pub enum ResumeError {
    /// The file is missing, unreadable, damaged or of another format version.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// The scene inside it does not parse or validate (with its line and key).
    #[error(transparent)]
    Scene(#[from] SceneError),
}

/// Reads a checkpoint and the scene inside it: the header and the scene first, bounded, then
/// the state only up to what that scene can need ([`Checkpoint::state_limit`]). Errors name the
/// file; a scene error names `FILE (its scene)`, the line and the key.
pub fn read_checkpoint(path: &Path) -> Result<(Scene, Checkpoint), ResumeError> {
    let opened = Checkpoint::open(path)?;
    let scene = scene::parse(opened.scene(), &format!("{} (its scene)", path.display()))?;
    let ck = opened.finish(Checkpoint::state_limit(&scene))?;
    Ok((scene, ck))
}
