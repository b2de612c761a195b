//! The DEM's pair forces on random clusters (Newton's third law, momentum and angular momentum
//! to round-off) and their independence of the thread count, on the clusters of the momentum
//! validation run.

use ebullition_dem::GravityBuoyancy;
use ebullition_validation::runs::dem::{random_cluster, run_momentum};
use glam::DVec2;
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Pair forces are equal and opposite: internal forces sum to zero and momentum is kept,
    /// for random clusters with friction, rolling resistance, dashpots and bonds.
    #[test]
    fn pair_forces_are_equal_and_opposite(seed in 0u64..1_000_000) {
        let dem = random_cluster(seed, 20).unwrap();
        let (dp, df, dl, seen) = run_momentum(dem, 30).unwrap();
        // A few seeds scatter the 20 disks so that none touch within 30 steps (seed 719753):
        // such a cluster tests nothing about pair forces, so it is not counted.
        prop_assume!(seen > 0);
        // Round-off only: ~1e-16 per step.
        prop_assert!(dp < 1e-12, "momentum error {dp}");
        prop_assert!(df < 1e-12, "force imbalance {df}");
        prop_assert!(dl < 1e-12, "angular momentum error {dl}");
    }
}

fn run_with_threads(threads: usize) -> Vec<DVec2> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut dem = random_cluster(77, 2500).unwrap();
        let mut g = GravityBuoyancy::default();
        for _ in 0..60 {
            dem.step(&mut g).unwrap();
        }
        let mut out = dem.particles().position.clone();
        out.extend(dem.forces().iter().copied());
        out
    })
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let one = run_with_threads(1);
    let two = run_with_threads(2);
    let three = run_with_threads(3);
    assert!(
        one == two && two == three,
        "positions or forces differ between 1, 2 and 3 threads"
    );
}
