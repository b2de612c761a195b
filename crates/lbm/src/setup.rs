//! Set-ups that return a lattice to run: the benchmark problem that `ebullition bench` and the
//! criterion benches time.

use crate::{Lattice, LatticeConfig, LbmError, NonEquilibrium, Storage, Streaming};

/// The benchmark problem of `lbm/trt-f64` (the same as the plain C yardstick kernel): TRT
/// (Λ = 3/16, τ = 0.6), f64, fully periodic, no force field, no solid cells, started from a
/// density perturbation 1 + 0.01 sin(0.1 x + 0.2 y) at rest.
pub fn benchmark_lattice(nx: usize, ny: usize) -> Result<Lattice, LbmError> {
    benchmark_lattice_with(nx, ny, Streaming::TwoLattice, Storage::F64)
}

/// The benchmark problem of [`benchmark_lattice`] with this way of streaming and storage
/// (`lbm/trt-f64`, `lbm/trt-f64-inplace`, `lbm/trt-f32-inplace`).
pub fn benchmark_lattice_with(
    nx: usize,
    ny: usize,
    streaming: Streaming,
    storage: Storage,
) -> Result<Lattice, LbmError> {
    let config = LatticeConfig::new(nx, ny, 0.6)
        .with_streaming(streaming)
        .with_storage(storage);
    let mut lattice = Lattice::new(config)?;
    let n = nx * ny;
    let rho: Vec<f64> = (0..n)
        .map(|c| 1.0 + 0.01 * (0.1 * (c % nx) as f64 + 0.2 * (c / nx) as f64).sin())
        .collect();
    let zero = vec![0.0; n];
    lattice.initialise(&rho, &zero, &zero, NonEquilibrium::None)?;
    Ok(lattice)
}
