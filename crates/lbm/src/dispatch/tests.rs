use super::*;
use crate::{
    Collision, EdgeKind, Edges, InflowProfile, Lattice, LatticeConfig, NonEquilibrium, SolidEntry,
    SolidWeighting, Storage, Streaming,
};

#[test]
fn the_level_is_reported_and_the_override_lowers_it() {
    let name = cpu_level();
    assert!(
        ["x86-64-v4", "x86-64-v3", "baseline"].contains(&name),
        "level {name:?}"
    );
    #[cfg(target_arch = "x86_64")]
    if std::env::var_os("EBULLITION_CPU").is_none() {
        let expected = match (has_v3(), has_v4()) {
            (true, true) => "x86-64-v4",
            (true, false) => "x86-64-v3",
            _ => "baseline",
        };
        assert_eq!(name, expected, "level {name:?} against detection");
        with_v3(|| {
            assert_eq!(
                Level::current().name(),
                if has_v3() { "x86-64-v3" } else { "baseline" }
            )
        });
    }
    #[cfg(not(target_arch = "x86_64"))]
    assert_eq!(name, "baseline");
    assert_eq!(Level::current().name(), name);
    with_baseline(|| {
        assert_eq!(Level::current(), Level(Isa::Baseline));
        // Nested: still the baseline, and restored only by the outer one.
        with_baseline(|| assert_eq!(Level::current(), Level(Isa::Baseline)));
        assert_eq!(Level::current(), Level(Isa::Baseline));
    });
    assert_eq!(Level::current().name(), name);
    eprintln!("cpu level: {name}");
}

/// Walls, a moving lid, an inflow and an outflow edge, a solid obstacle, a uniform force, a
/// force field and partially covered cells (runs of single-body cells and shared cells): every
/// path of the kernel.
fn busy_lattice(nx: usize, ny: usize, collision: Collision, kernel: Kernel) -> Lattice {
    let edges = Edges {
        left: EdgeKind::Velocity {
            profile: InflowProfile::Parabolic { u_max: 0.02 },
        },
        right: EdgeKind::Pressure { rho: 1.0 },
        bottom: EdgeKind::Wall,
        top: EdgeKind::MovingWall {
            velocity: [0.01, 0.0],
        },
    };
    let config = LatticeConfig::new(nx, ny, 0.53)
        .with_collision(collision)
        .with_edges(edges)
        .with_force([2e-6, -1e-6])
        .with_streaming(kernel.0)
        .with_storage(kernel.1);
    let mut l = Lattice::new(config).unwrap();
    let n = nx * ny;
    let (mut rho, mut ux, mut uy) = (vec![1.0; n], vec![0.0; n], vec![0.0; n]);
    for j in 0..ny {
        for i in 0..nx {
            let c = i + nx * j;
            let (x, y) = (i as f64 / nx as f64, j as f64 / ny as f64);
            let t = std::f64::consts::TAU;
            rho[c] = 1.0 + 1e-3 * (t * (x + 2.0 * y)).sin();
            ux[c] = 0.02 * (t * y).sin();
            uy[c] = 0.01 * (t * x).cos();
        }
    }
    l.initialise(&rho, &ux, &uy, NonEquilibrium::FromVelocityGradient)
        .unwrap();
    let mut mask = vec![false; n];
    for j in ny / 3..ny / 2 {
        for i in nx / 5..nx / 4 {
            mask[i + nx * j] = true;
        }
    }
    l.set_solid_mask(&mask).unwrap();
    let (fx, fy) = l.force_field_mut();
    for c in 0..n {
        fx[c] = 1e-5 * ((c % 7) as f64 - 3.0);
        fy[c] = 1e-5 * ((c % 5) as f64 - 2.0);
    }
    let mut entries = Vec::new();
    for j in ny / 2..ny - 2 {
        for i in nx / 2..nx - 3 {
            let cell = i + nx * j;
            let a = ((i * 7 + j * 3) % 10) as f64 / 10.0;
            entries.push(SolidEntry {
                cell,
                body: 0,
                fraction: if i % 11 < 6 { 1.0 } else { a },
                velocity: [0.01, -0.004],
            });
            if (i + j) % 5 == 0 {
                entries.push(SolidEntry {
                    cell,
                    body: 1,
                    fraction: 0.0,
                    velocity: [-0.006, 0.012],
                });
            }
        }
    }
    l.set_solid_cover(SolidWeighting::NobleTorczynski, &mut entries)
        .unwrap();
    l
}

/// What a run leaves: the stored populations, the fused and the separate moments, the
/// momentum each body received.
/// A streaming and a storage.
type Kernel = (Streaming, Storage);

fn run(nx: usize, ny: usize, collision: Collision, kernel: Kernel, steps: usize) -> Vec<Vec<u64>> {
    let mut l = busy_lattice(nx, ny, collision, kernel);
    let n = nx * ny;
    let (mut r, mut a, mut b) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for s in 0..steps {
        if s % 2 == 0 {
            l.step();
        } else {
            l.step_with_moments(&mut r, &mut a, &mut b);
        }
    }
    let (mr, ma, mb) = l.fields();
    let exchange: Vec<f64> = l.solid_exchange().flat_map(|e| e.momentum).collect();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
    vec![
        bits(&l.state().populations),
        bits(&r),
        bits(&a),
        bits(&b),
        bits(&mr),
        bits(&ma),
        bits(&mb),
        bits(&exchange),
    ]
}

#[test]
fn every_level_gives_the_same_bits_or_differs_by_fused_roundings() {
    eprintln!("comparing {} with x86-64-v3 and the baseline", cpu_level());
    let names = [
        "populations",
        "fused ρ",
        "fused u_x",
        "fused u_y",
        "ρ",
        "u_x",
        "u_y",
    ];
    // 40 × 30 runs serially; 160 × 120 in blocks of rows on the pool's threads (the level
    // picked on this thread must reach them).
    for (nx, ny) in [(40, 30), (160, 120)] {
        for collision in [Collision::Bgk, Collision::trt(), Collision::mrt()] {
            for kernel in [
                (Streaming::TwoLattice, Storage::F64),
                (Streaming::InPlace, Storage::F64),
                (Streaming::InPlace, Storage::F32),
            ] {
                let detected = run(nx, ny, collision, kernel, 9);
                let lower = [
                    (
                        "baseline",
                        with_baseline(|| run(nx, ny, collision, kernel, 9)),
                    ),
                    ("x86-64-v3", with_v3(|| run(nx, ny, collision, kernel, 9))),
                ];
                for (level, other) in lower {
                    // A build that does not target FMA fuses at v3 and v4 only (the BGK and TRT
                    // collisions' multiply-adds, `collision::relax`): there its baseline may
                    // differ in the last bits, a few roundings a step. After 9 steps of values
                    // of order 1, 1e-12 holds that with a margin of ten.
                    let exact = crate::collision::BUILD_FMA
                        || level != "baseline"
                        || cpu_level() == "baseline"
                        || matches!(collision, Collision::Mrt { .. });
                    for (k, (d, b)) in detected.iter().zip(&other).enumerate() {
                        let what = names.get(k).copied().unwrap_or("exchanged momentum");
                        assert!(!d.is_empty(), "{what}: nothing to compare");
                        let differ = d
                            .iter()
                            .zip(b)
                            .filter(|&(&x, &y)| {
                                let (x, y) = (f64::from_bits(x), f64::from_bits(y));
                                if exact {
                                    x.to_bits() != y.to_bits()
                                } else {
                                    (x - y).abs() > 1e-12 * x.abs().max(1.0)
                                }
                            })
                            .count();
                        assert_eq!(
                            differ,
                            0,
                            "{} {kernel:?} {nx} × {ny}: {differ} values of {what} differ \
                             between {} and {level}",
                            collision.name(),
                            cpu_level()
                        );
                    }
                }
            }
        }
    }
}
