//! Benchmarks of the whole coupled step (`ebullition-coupling`): `coupled/sand`, the full
//! three-phase step of the `sand-fast` preset (500 × 500 cells, 527 grains at κR = 0.65 R and
//! the bubble, Roma 3, 3 passes, DEM sub-cycled) on 2 threads. Building the scene (packing,
//! bonds, lattice) and two warm-up steps are not timed. `mlups` counts lattice cells updated
//! per second of the whole coupled step (IBM, internal-fluid term and DEM included). Figures
//! are medians of `reps` timings of a few steps each.

use super::{Bench, Mode, median_seconds, with_threads};
use ebullition_coupling::Simulation;
use serde_json::{Value, json};

/// The `coupled/*` benchmarks.
pub(crate) fn benches() -> Vec<Bench> {
    vec![Bench {
        id: "coupled/",
        run: sand,
    }]
}

fn sand(mode: Mode) -> anyhow::Result<Vec<Value>> {
    let scene = crate::scene::load("sand-fast").map_err(|e| anyhow::anyhow!("{e}"))?;
    let (nx, ny) = scene
        .lattice_size()
        .ok_or_else(|| anyhow::anyhow!("sand-fast has no lattice"))?;
    let threads = 2;
    // At most 2 + 4 × 4 = 18 steps in all: the sand-fast bubble's free horizontal motion
    // diverges at step 21 for now (docs/coupling.md, "Known limits").
    let steps = mode.pick(4, 4);
    let reps = mode.pick(1, 3);
    let (secs, substeps) = with_threads(threads, || -> anyhow::Result<(f64, usize)> {
        let mut sim = Simulation::from_scene(&scene)?;
        for _ in 0..2 {
            sim.step()?;
        }
        let mut failure = None;
        let secs = median_seconds(reps, || {
            for _ in 0..steps {
                if let Err(e) = sim.step() {
                    failure.get_or_insert(e);
                }
            }
        });
        if let Some(e) = failure {
            return Err(e.into());
        }
        Ok((secs / steps as f64, sim.substeps()))
    })??;
    Ok(vec![json!({
        "name": "coupled/sand",
        "nx": nx,
        "ny": ny,
        "threads": threads,
        "mlups": ((nx * ny) as f64 / secs / 1e6 * 100.0).round() / 100.0,
        "ms_per_step": (secs * 1e3 * 100.0).round() / 100.0,
        "dem_substeps": substeps,
    })])
}
