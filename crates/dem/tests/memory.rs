//! The memory bound [`memory_bound_bytes`] against the heap a DEM system really holds,
//! measured with a counting global allocator: dense random packings from the crate's own
//! generator, bonded, with walls, stepped a few hundred steps.
//!
//! The measured ratios bound / peak are listed in the test.
#![allow(unsafe_code)] // the workspace denies unsafe code; this test-only allocator is the one exception

use ebullition_dem::packing::{PackingSpec, PackingTarget, generate};
use ebullition_dem::{
    BondCreation, BondLaw, Dem, DemConfig, Domain, GravityBuoyancy, Particles, Wall,
    candidate_pairs_bound, memory_bound_bytes,
};
use glam::DVec2;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering::SeqCst};

/// The system allocator, counting the bytes allocated now and the most at any time.
struct Counting;

static NOW: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grew(bytes: usize) {
    let now = NOW.fetch_add(bytes, SeqCst) + bytes;
    PEAK.fetch_max(now, SeqCst);
}

// SAFETY: every method forwards its arguments unchanged to the system allocator, so each
// upholds the `GlobalAlloc` contract exactly as `System` does; the wrapper only updates two
// atomic counters (which never allocate). `realloc` is left to the trait's default (allocate,
// copy, free), so a growing vector's old and new buffers are both counted while it moves.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded; the caller guarantees a non-zero-sized layout.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded; the caller guarantees a non-zero-sized layout.
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded; `ptr` was allocated by `System` (through this wrapper) with `layout`.
        unsafe { System.dealloc(ptr, layout) };
        NOW.fetch_sub(layout.size(), SeqCst);
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// What one measured run found.
struct Run {
    particles: usize,
    bonds: usize,
    walls: usize,
    /// The most Verlet candidate pairs seen (after construction and after every step).
    pairs: usize,
    /// The most heap bytes allocated above the level before the run.
    peak: usize,
    /// Verlet list rebuilds.
    rebuilds: u64,
    /// Bonds broken.
    broken: usize,
}

/// Builds a system from copies of `particles` and `walls` made at their exact length (so
/// that they count as the bound counts them), steps it `steps` times (or advances it by
/// outer steps of 10 Δt), and returns the measured peak above the heap before.
fn run(
    config: &DemConfig,
    particles: &Particles,
    walls: &[Wall],
    bonds: BondCreation,
    steps: usize,
    advance: bool,
) -> Run {
    let base = NOW.load(SeqCst);
    PEAK.store(base, SeqCst);
    let mut dem = Dem::new(config.clone(), particles.clone(), walls.to_vec(), bonds).unwrap();
    let mut pairs = dem.candidate_pairs();
    let mut gravity = GravityBuoyancy::default();
    for _ in 0..steps {
        if advance {
            dem.advance(10.0 * dem.dt_s(), &mut gravity).unwrap();
        } else {
            dem.step(&mut gravity).unwrap();
        }
        pairs = pairs.max(dem.candidate_pairs());
    }
    let peak = PEAK.load(SeqCst) - base;
    let out = Run {
        particles: dem.particles().len(),
        bonds: dem.bonds().len(),
        walls: dem.walls().len(),
        pairs,
        peak,
        rebuilds: dem.rebuilds(),
        broken: dem.breakages().len(),
    };
    drop(dem);
    out
}

/// A dense packing of `count` grains of 1.5–2.5 mm at area fraction ≈ `fraction` in a square.
fn packing(count: usize, fraction: f64, seed: u64) -> (Particles, DVec2) {
    let mean_area =
        std::f64::consts::PI * (1.5e-3f64.powi(2) + 1.5e-3 * 2.5e-3 + 2.5e-3f64.powi(2)) / 3.0;
    let side = (count as f64 * mean_area / fraction).sqrt();
    let spec = PackingSpec {
        target: PackingTarget::Count { count },
        ..PackingSpec::new(
            DVec2::ZERO,
            DVec2::splat(side),
            1.5e-3,
            2.5e-3,
            2650.0,
            seed,
        )
    };
    let mut p = generate(&spec).unwrap();
    // Shaken: 0.2 m/s in scattered directions, so that the list is rebuilt every ~60 steps
    // and some bonds break.
    for (k, v) in p.velocity.iter_mut().enumerate() {
        *v = 0.2 * DVec2::from_angle(k as f64 * 2.399_963);
    }
    (p, DVec2::splat(side))
}

/// Soft contacts and bonds (a step of ≈ 20 µs); bonds strong enough that most hold.
fn config(max: DVec2, periodic_x: bool) -> DemConfig {
    let mut config = DemConfig::new(Domain {
        min: DVec2::ZERO,
        max,
        periodic_x,
        periodic_y: false,
    });
    config.contact.normal_stiffness_n_per_m = 1e6;
    config.contact.tangential_stiffness_n_per_m = 3e5;
    config.bond = Some(BondLaw {
        normal_stiffness_n_per_m: 1e6,
        tangential_stiffness_n_per_m: 3e5,
        tensile_strength_n: 500.0,
        shear_strength_n: 500.0,
        ..BondLaw::default()
    });
    config
}

/// Runs `f` on a pool of `threads` threads, after a warm-up run there: a parallel loop called
/// from outside a pool queues its jobs in blocks the pool allocates, and each thread's first
/// work allocates its thread-locals (the pool's own memory, which the bound leaves out). With
/// one thread the measurement is deterministic.
fn in_pool<T: Send>(
    threads: usize,
    warm: (&DemConfig, &Particles),
    f: impl FnOnce() -> T + Send,
) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| {
            let _ = run(warm.0, warm.1, &[], BondCreation::None, 200, false);
            f()
        })
}

fn bound(r: &Run) -> usize {
    memory_bound_bytes(r.particles, r.pairs, r.bonds, r.walls).unwrap()
}

/// Checks the measured peak against the bound and returns bound / peak.
fn check(name: &str, r: &Run, r_min: f64, r_max: f64) -> f64 {
    let b = bound(r);
    let ratio = b as f64 / r.peak as f64;
    println!(
        "{name}: {} particles, {} pairs, {} bonds ({} broken), {} walls, {} rebuilds: peak {} B, bound {b} B, bound/peak {ratio:.3}",
        r.particles, r.pairs, r.bonds, r.broken, r.walls, r.rebuilds, r.peak
    );
    assert!(
        r.rebuilds > 1,
        "{name}: the run should rebuild the Verlet list"
    );
    assert!(
        r.peak <= b,
        "{name}: measured {} B above the bound {b} B",
        r.peak
    );
    // The pairs stay below their a-priori bound (bonded pairs added), and so does the memory.
    let a_priori = candidate_pairs_bound(r.particles, r_min, r_max, 0.2) + r.bonds;
    assert!(
        r.pairs <= a_priori,
        "{name}: {} pairs, bound {a_priori}",
        r.pairs
    );
    assert!(memory_bound_bytes(r.particles, a_priori, r.bonds, r.walls).unwrap() >= r.peak);
    ratio
}

#[test]
fn the_bound_holds_and_is_tight_for_dense_bonded_packings() {
    // Measured bound / peak (release; 600 grains, ~1270 pairs, ~1100 bonds, 1 thread):
    //   box (4 walls), gap bonds, 300 steps:                 1.448
    //   periodic strip, floor and lid (2 walls), gap bonds,
    //     advanced by outer steps of 10 Δt:                  1.252
    //   periodic both ways, no walls, gap bonds:             1.055
    //   box, unbonded:                                       1.674
    //   box, explicit chain bonds:                           1.558
    //   2500 grains in a box, gap bonds, 4 threads:          1.441
    // The slack is nearly all wall candidates, counted for every particle and wall (600 × 4
    // slots × 72 B at a rebuild, where the box has a few dozen): without walls the bound is
    // within 6 % (the cells counted at 4 per particle, the growing chunks at 3×).
    let (particles, max) = packing(600, 0.75, 11);
    let (r_min, r_max) = particles
        .radius
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &r| (a.min(r), b.max(r)));
    let gap = BondCreation::GapTolerance { gap_m: 0.1 * r_min };
    let walls = Wall::axis_aligned_box(DVec2::ZERO, max);
    let floor_and_lid = [
        Wall::Segment {
            a: DVec2::new(-1.0, 0.0),
            b: DVec2::new(1.0, 0.0),
        },
        Wall::Segment {
            a: DVec2::new(1.0, max.y),
            b: DVec2::new(-1.0, max.y),
        },
    ];
    let chain: Vec<(usize, usize)> = (0..particles.len() - 1).map(|k| (k, k + 1)).collect();
    let boxed = config(max, false);
    let strip = config(max, true);
    let mut torus = config(max, true);
    torus.domain.periodic_y = true;
    let runs = in_pool(1, (&boxed, &particles), || {
        [
            run(&boxed, &particles, &walls, gap.clone(), 300, false),
            run(&strip, &particles, &floor_and_lid, gap.clone(), 40, true),
            run(&torus, &particles, &[], gap.clone(), 300, false),
            run(&boxed, &particles, &walls, BondCreation::None, 300, false),
            run(
                &boxed,
                &particles,
                &walls,
                BondCreation::Explicit { pairs: chain },
                300,
                false,
            ),
        ]
    });
    let names = [
        "box, gap bonds",
        "periodic strip, floor and lid, gap bonds, advance",
        "periodic both ways, no walls, gap bonds",
        "box, unbonded",
        "box, explicit chain bonds",
    ];
    let ratios: Vec<f64> = names
        .iter()
        .zip(&runs)
        .map(|(name, r)| check(name, r, r_min, r_max))
        .collect();
    assert!(runs[0].bonds > runs[0].particles && runs[0].broken < runs[0].bonds / 10);
    // Tight for the dense bonded packings with few walls; the box's four walls cost more.
    assert!(ratios[1] <= 1.3 && ratios[2] <= 1.3, "{ratios:?}");
    assert!(ratios[0] <= 1.5, "{ratios:?}");
    // Parallel, and with more than one rebuild chunk (1024 particles each).
    let (large, max) = packing(2500, 0.75, 12);
    let walls = Wall::axis_aligned_box(DVec2::ZERO, max);
    let boxed = config(max, false);
    let r = in_pool(4, (&boxed, &large), || {
        run(
            &boxed,
            &large,
            &walls,
            BondCreation::GapTolerance { gap_m: 0.1 * r_min },
            300,
            false,
        )
    });
    let ratio = check(
        "2500 grains in a box, gap bonds, 4 threads",
        &r,
        r_min,
        r_max,
    );
    assert!(ratio <= 1.5, "{ratio}");
}
