//! Benchmarks of the `ebullition-lbm` crate: `lbm/trt-f64`, million lattice updates per second
//! of the fused TRT kernel (f64, fully periodic, no force field, no solid cells), the same
//! problem as the plain C yardstick kernel; `lbm/trt-f64-inplace` and `lbm/trt-f32-inplace`,
//! the same on the in-place (AA pattern) kernel with f64 and f32 storage, timed right after it
//! on the same size and threads, each with its speed over the two-lattice kernel's
//! (`over_two_lattice`). Each result names the instruction-set level the
//! kernel ran at (`cpu_level`: `x86-64-v3` or `baseline`, see [`ebullition_lbm::cpu_level`]).

use super::{Bench, Mode, median_seconds, with_threads};
use ebullition_lbm::setup::benchmark_lattice_with;
use ebullition_lbm::{Storage, Streaming};
use serde_json::{Value, json};

/// The `lbm/*` benchmarks.
pub(crate) fn benches() -> Vec<Bench> {
    vec![Bench {
        id: "lbm/",
        run: trt_f64,
    }]
}

fn trt_f64(mode: Mode) -> anyhow::Result<Vec<Value>> {
    let sizes: &[(usize, usize)] = mode.pick(
        &[(500, 500), (2000, 2000)],
        &[(150, 300), (500, 500), (2000, 2000)],
    );
    let threads: &[usize] = mode.pick(&[2], &[1, 2]);
    let reps = mode.pick(5, 7);
    let mut out = Vec::new();
    for &(nx, ny) in sizes {
        for &t in threads {
            let mut two_lattice = None;
            for (name, streaming, storage) in [
                ("lbm/trt-f64", Streaming::TwoLattice, Storage::F64),
                ("lbm/trt-f64-inplace", Streaming::InPlace, Storage::F64),
                ("lbm/trt-f32-inplace", Streaming::InPlace, Storage::F32),
            ] {
                let mlups = with_threads(t, || -> anyhow::Result<f64> {
                    let mut lattice = benchmark_lattice_with(nx, ny, streaming, storage)?;
                    // Calibrate: about 0.4 s per repetition, as the C yardstick does; an even
                    // number of steps, so that in place each repetition is whole AA pairs.
                    let one = median_seconds(1, || lattice.step());
                    let steps = 2 * ((0.2 / one).ceil() as usize).max(1);
                    let secs = median_seconds(reps, || {
                        for _ in 0..steps {
                            lattice.step();
                        }
                    });
                    Ok((nx * ny * steps) as f64 / secs / 1e6)
                })??;
                let mut record = json!({
                    "name": name,
                    "nx": nx,
                    "ny": ny,
                    "threads": t,
                    "cpu_level": ebullition_lbm::cpu_level(),
                    "mlups": (mlups * 10.0).round() / 10.0,
                });
                match two_lattice {
                    None => two_lattice = Some(mlups),
                    Some(base) => {
                        record["over_two_lattice"] =
                            json!((mlups / base * 1000.0).round() / 1000.0);
                    }
                }
                out.push(record);
            }
        }
    }
    Ok(out)
}
