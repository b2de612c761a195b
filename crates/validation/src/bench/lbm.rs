//! Benchmarks of the `ebullition-lbm` crate: `lbm/trt-f64`, million lattice updates per second
//! of the fused TRT kernel (f64, fully periodic, no force field, no solid cells), the same
//! problem as the plain C yardstick kernel; `lbm/trt-f64-inplace` and `lbm/trt-f32-inplace`,
//! the same on the in-place (AA pattern) kernel with f64 and f32 storage, timed right after it
//! on the same size and threads, each with its speed over the two-lattice kernel's
//! (`over_two_lattice`). Each result names the instruction-set level the kernel ran at
//! (`cpu_level`: `x86-64-v3` or `baseline`, see [`ebullition_lbm::cpu_level`]).
//!
//! `lbm/stream-triad` measures the memory bandwidth first: a[i] = b[i] + s c[i] over three
//! arrays of 2²³ f64 (192 MiB, far beyond any cache), the best of its passes as STREAM takes
//! it. `gb_s` counts STREAM's 24 bytes an element; `gb_s_moved` 32, what the memory moves
//! with the write-allocate read of a. Each kernel record then carries `bytes_per_update`, what
//! a cell update moves the same way (two lattices: nine reads, nine writes and their nine
//! write-allocate reads, 216 bytes; in place, where each write goes to a line just read, 144
//! in f64 and 72 in f32), and `bandwidth_share`: that traffic at the measured speed over
//! `gb_s_moved`, how close the kernel runs to the memory limit on lattices that do not fit in
//! cache.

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

/// Elements per array of the triad (2²³ f64, 64 MiB each).
const TRIAD_LEN: usize = 1 << 23;

/// STREAM's triad a = b + s c on `threads` threads: GB/s at 24 bytes per element, from the
/// best of `reps` passes.
fn triad_gb_s(threads: usize, reps: usize) -> anyhow::Result<f64> {
    use rayon::prelude::*;
    with_threads(threads, || {
        let (mut a, b, c) = (
            vec![0.0f64; TRIAD_LEN],
            vec![1.0f64; TRIAD_LEN],
            vec![2.0f64; TRIAD_LEN],
        );
        let chunk = TRIAD_LEN / (8 * threads.max(1));
        let mut secs = f64::INFINITY;
        for _ in 0..reps.max(1) {
            let t = std::time::Instant::now();
            a.par_chunks_mut(chunk)
                .zip(b.par_chunks(chunk))
                .zip(c.par_chunks(chunk))
                .for_each(|((a, b), c)| {
                    for ((a, &b), &c) in a.iter_mut().zip(b).zip(c) {
                        *a = b + 3.0 * c;
                    }
                });
            secs = secs.min(t.elapsed().as_secs_f64());
        }
        // Keep the result alive.
        anyhow::ensure!(
            a[TRIAD_LEN / 2] == 7.0,
            "the triad computed {}",
            a[TRIAD_LEN / 2]
        );
        Ok(24.0 * TRIAD_LEN as f64 / secs / 1e9)
    })?
}

fn trt_f64(mode: Mode) -> anyhow::Result<Vec<Value>> {
    let sizes: &[(usize, usize)] = mode.pick(
        &[(500, 500), (2000, 2000)],
        &[(150, 300), (500, 500), (2000, 2000)],
    );
    let threads: &[usize] = mode.pick(&[2], &[1, 2]);
    let reps = mode.pick(5, 7);
    let mut out = Vec::new();
    let mut bandwidth = Vec::new();
    for &t in threads {
        let gb_s = triad_gb_s(t, mode.pick(7, 11))?;
        bandwidth.push((t, gb_s));
        out.push(json!({
            "name": "lbm/stream-triad",
            "threads": t,
            "elements": TRIAD_LEN,
            "gb_s": (gb_s * 10.0).round() / 10.0,
            "gb_s_moved": (gb_s * 32.0 / 24.0 * 10.0).round() / 10.0,
        }));
    }
    for &(nx, ny) in sizes {
        for &t in threads {
            let gb_s = bandwidth
                .iter()
                .find(|b| b.0 == t)
                .map_or(f64::NAN, |b| b.1);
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
                let bytes = match (streaming, storage) {
                    (Streaming::TwoLattice, _) => 216,
                    (_, Storage::F32) => 72,
                    _ => 144,
                };
                let share = bytes as f64 * mlups * 1e6 / (gb_s * 32.0 / 24.0 * 1e9);
                let mut record = json!({
                    "name": name,
                    "nx": nx,
                    "ny": ny,
                    "threads": t,
                    "cpu_level": ebullition_lbm::cpu_level(),
                    "mlups": (mlups * 10.0).round() / 10.0,
                    "bytes_per_update": bytes,
                    "bandwidth_share": (share * 1000.0).round() / 1000.0,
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
