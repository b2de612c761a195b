//! Benchmarks of the `ebullition-dem` crate: `dem/step`, particle-steps per second of a full
//! DEM step (neighbour upkeep, contacts with history, integration, gravity) on the settled bed
//! of `ebullition_dem::packing::bench_bed`: periodic in x, a wall below, ≈ 31 diameters deep,
//! radii uniform in [1.5, 2.5], e = 0.5, μ = 0.5, Δt = t_c/50. Building and settling the bed
//! is not timed.

use super::{Bench, Mode, median_seconds, with_threads};
use ebullition_dem::GravityBuoyancy;
use ebullition_dem::packing::bench_bed;
use glam::DVec2;
use serde_json::{Value, json};

/// The `dem/*` benchmarks.
pub(crate) fn benches() -> Vec<Bench> {
    vec![Bench {
        id: "dem/",
        run: step,
    }]
}

fn step(mode: Mode) -> anyhow::Result<Vec<Value>> {
    let sizes = [1_000usize, 10_000, 100_000];
    let threads: &[usize] = mode.pick(&[2], &[1, 2]);
    let reps = mode.pick(5, 7);
    let mut out = Vec::new();
    for &n in &sizes {
        for &t in threads {
            let (rate, coordination, dt_over_tc) =
                with_threads(t, || -> anyhow::Result<(f64, f64, f64)> {
                    // Settle 1000 steps (untimed) so the contacts carry the bed's weight.
                    let mut dem = bench_bed(n, 1, 1000)?;
                    let mut gravity = GravityBuoyancy::dry(DVec2::new(0.0, -1.0));
                    let coordination = 2.0 * dem.contact_count() as f64 / n as f64;
                    // Calibrate: about 0.3 s per repetition.
                    let one =
                        median_seconds(1, || dem.step(&mut gravity).expect("bench bed is stable"));
                    let steps = ((0.3 / one).ceil() as usize).max(2);
                    let secs = median_seconds(reps, || {
                        for _ in 0..steps {
                            dem.step(&mut gravity).expect("bench bed is stable");
                        }
                    });
                    Ok(((n * steps) as f64 / secs, coordination, 0.02))
                })??;
            out.push(json!({
                "name": "dem/step",
                "particles": n,
                "threads": t,
                "particle_steps_per_s": rate.round() as u64,
                "ns_per_particle_step": (1e9 / rate * 100.0).round() / 100.0,
                "coordination": (coordination * 100.0).round() / 100.0,
                "dt_over_tc": dt_over_tc,
            }));
        }
    }
    Ok(out)
}
