//! The memory bound that `check` reports and `run` refuses by (`memory_bytes`) against the
//! peak that building and stepping each preset allocates, counted by a wrapping allocator: the
//! bound is never below the peak, and at most 20 % above it.

mod common;

use common::counting::{self, Counting};
use ebullition_coupling::Simulation;
use ebullition_coupling::derived::derived;

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Steps after the build: the Verlet lists, the contact histories and the cover reach their
/// size within the first steps of every preset.
const STEPS: usize = 20;

/// The bound's slack that the issue allows: 20 % of the peak.
const SLACK: f64 = 0.20;

#[test]
fn every_preset_stays_within_its_memory_bound() {
    // The global thread pool allocates its queues once, when it starts: not a scene's cost.
    rayon::broadcast(|_| ());
    let mut failures = Vec::new();
    for preset in ebullition_io::scene::presets::PRESETS {
        let scene = ebullition_io::scene::parse(preset.toml, preset.name).unwrap();
        let bound = derived(&scene).memory_bytes;
        let base = counting::reset_peak();
        let mut sim = Simulation::from_scene(&scene).unwrap();
        for _ in 0..STEPS {
            sim.step().unwrap();
        }
        let peak = counting::peak() - base;
        drop(sim);
        let ratio = bound as f64 / peak as f64;
        eprintln!(
            "{:<10} bound {bound:>11} peak {peak:>11} bound/peak {ratio:.3}",
            preset.name
        );
        if !(1.0..=1.0 + SLACK).contains(&ratio) {
            failures.push(format!("{}: bound/peak = {ratio:.3}", preset.name));
        }
    }
    assert!(failures.is_empty(), "outside [1, 1.2]: {failures:?}");
}
