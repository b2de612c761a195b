//! Times the `lbm/trt-f64` case of `ebullition bench` (500 × 500, TRT, f64, fully periodic, no
//! force field) as a crate that depends on `ebullition-lbm` sees it, and prints the MLUPS and the
//! instruction-set level the kernel runs at.
//!
//! Usage: `lbm-dependent [NX NY [THREADS [REPS]]]` (default 500 500 2 5, the bench's quick mode).
//! `EBULLITION_CPU=baseline` forces the kernel's baseline level; `KERNEL=trt-f64-inplace` or
//! `KERNEL=trt-f32-inplace` times the in-place kernel (f64 or f32 storage, the bench's cases of
//! those names) instead of the two-lattice `lbm/trt-f64`.
//!
//! Prints `mlups=` from the wall time (the bench's figure) and, on Linux, `cpu_mlups=` from the
//! CPU time of the process's threads over the same repetitions (cells per CPU second times the
//! threads: the wall-time figure with every thread busy all the time), which time-sharing with
//! other processes inflates less.

use ebullition_lbm::setup::benchmark_lattice_with;
use ebullition_lbm::{Storage, Streaming};
use std::time::Instant;

/// The median over `reps` timed calls of `f`, after one untimed call (as the bench's
/// `median_seconds`).
fn median_seconds(reps: usize, mut f: impl FnMut()) -> f64 {
    f();
    let mut times: Vec<f64> = (0..reps.max(1))
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

/// CPU time of all threads of this process so far, seconds (Linux: the sum of the first fields
/// of `/proc/self/task/*/schedstat`, nanoseconds), or `None` where it cannot be read.
fn cpu_seconds() -> Option<f64> {
    let mut ns = 0u64;
    for task in std::fs::read_dir("/proc/self/task").ok()? {
        let stat = std::fs::read_to_string(task.ok()?.path().join("schedstat")).ok()?;
        ns += stat.split_whitespace().next()?.parse::<u64>().ok()?;
    }
    Some(ns as f64 * 1e-9)
}

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("arguments: NX NY [THREADS [REPS]]"))
        .collect();
    let arg = |k: usize, default: usize| args.get(k).copied().unwrap_or(default);
    let (nx, ny, threads, reps) = (arg(0, 500), arg(1, 500), arg(2, 2), arg(3, 5));
    let kernel = std::env::var("KERNEL").unwrap_or_else(|_| "trt-f64".into());
    let (streaming, storage) = match kernel.as_str() {
        "trt-f64" => (Streaming::TwoLattice, Storage::F64),
        "trt-f64-inplace" => (Streaming::InPlace, Storage::F64),
        "trt-f32-inplace" => (Streaming::InPlace, Storage::F32),
        other => panic!("KERNEL={other}: trt-f64, trt-f64-inplace or trt-f32-inplace"),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a rayon pool");
    let (mlups, cpu_mlups) = pool.install(|| {
        let mut lattice =
            benchmark_lattice_with(nx, ny, streaming, storage).expect("a valid benchmark lattice");
        // Calibrate: about 0.4 s per repetition, as the bench does.
        let one = median_seconds(1, || lattice.step());
        // An even number of steps: whole pairs of the in-place kernel's two steps.
        let steps = 2 * ((0.2 / one).ceil() as usize).max(1);
        let cpu0 = cpu_seconds();
        let secs = median_seconds(reps, || {
            for _ in 0..steps {
                lattice.step();
            }
        });
        // The untimed call of `median_seconds` included: reps + 1 calls of `steps` steps.
        let cpu = cpu_seconds().zip(cpu0).map(|(b, a)| b - a);
        let cells = (nx * ny * steps) as f64;
        let cpu_mlups = cpu.map(|c| cells * (reps + 1) as f64 / c * threads as f64 / 1e6);
        (cells / secs / 1e6, cpu_mlups)
    });
    let cpu = cpu_mlups.map_or(String::new(), |m| format!(" cpu_mlups={m:.1}"));
    println!(
        "lbm/{kernel} {nx}x{ny} threads={threads} level={}{cpu} mlups={mlups:.1}",
        ebullition_lbm::cpu_level()
    );
}
