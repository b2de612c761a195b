//! The moments read on part of the lattice or inside the step equal the whole-lattice ones:
//! `Lattice::macroscopic_rows` equals `Lattice::macroscopic` on the rows asked for, bit for bit,
//! and leaves every other row untouched; `Lattice::step_with_moments` equals a step followed by
//! the moments (with a zero force field), bit for bit, on any number of threads.

use ebullition_lbm::*;

/// A 37 × 29 TRT lattice as [`busy`].
fn busy_lattice(edges: Edges) -> Lattice {
    busy(37, 29, edges, Collision::default())
}

/// A lattice with walls, solid cells, a uniform force and an active force field, stepped a
/// few times from a non-uniform start, so that every kind of cell (interior, edge, next to a
/// solid, solid) has a non-trivial state.
fn busy(nx: usize, ny: usize, edges: Edges, collision: Collision) -> Lattice {
    let mut lattice = Lattice::new(
        LatticeConfig::new(nx, ny, 0.62)
            .with_collision(collision)
            .with_edges(edges)
            .with_force([1e-6, -2e-6]),
    )
    .expect("valid lattice");
    let mut solid = vec![false; nx * ny];
    for j in 10..14 {
        for i in 5..9 {
            solid[i + nx * j] = true;
        }
    }
    solid[20 + nx * 3] = true;
    lattice.set_solid_mask(&solid).expect("valid mask");
    let n = nx * ny;
    let rho: Vec<f64> = (0..n).map(|c| 1.0 + 1e-3 * ((c * 7) % 11) as f64).collect();
    let ux: Vec<f64> = (0..n).map(|c| 1e-3 * ((c * 3) % 5) as f64).collect();
    let uy: Vec<f64> = (0..n).map(|c| -1e-3 * ((c * 5) % 7) as f64).collect();
    lattice
        .initialise(&rho, &ux, &uy, NonEquilibrium::None)
        .expect("valid start");
    for step in 0..5 {
        let (fx, fy) = lattice.force_field_mut();
        for c in 0..n {
            fx[c] = 1e-5 * (((c + step) % 13) as f64 - 6.0);
            fy[c] = 1e-5 * (((c + 2 * step) % 9) as f64 - 4.0);
        }
        lattice.step();
    }
    lattice
}

#[test]
fn row_moments_equal_the_whole_lattice_moments_on_those_rows() {
    for edges in [Edges::closed(), Edges::periodic(), Edges::channel_x()] {
        let lattice = busy_lattice(edges);
        let (nx, ny) = (lattice.nx(), lattice.ny());
        let (rho, ux, uy) = lattice.fields();
        // First and last rows (edges), the solid block's rows, overlapping and unsorted ranges,
        // an empty one.
        let rows = [0..2, 11..13, 9..12, ny - 1..ny, 20..20, 4..5];
        let mut wanted = vec![false; ny];
        for r in &rows {
            wanted[r.clone()].fill(true);
        }
        let sentinel = -7.25;
        let n = nx * ny;
        let (mut r, mut a, mut b) = (vec![sentinel; n], vec![sentinel; n], vec![sentinel; n]);
        lattice.macroscopic_rows(&rows, &mut r, &mut a, &mut b);
        for j in 0..ny {
            for i in 0..nx {
                let c = i + nx * j;
                if wanted[j] {
                    assert_eq!(r[c].to_bits(), rho[c].to_bits(), "rho at ({i}, {j})");
                    assert_eq!(a[c].to_bits(), ux[c].to_bits(), "ux at ({i}, {j})");
                    assert_eq!(b[c].to_bits(), uy[c].to_bits(), "uy at ({i}, {j})");
                } else {
                    assert!(
                        r[c] == sentinel && a[c] == sentinel && b[c] == sentinel,
                        "row {j} was not asked for but was written"
                    );
                }
            }
        }
    }
}

#[test]
fn row_moments_over_every_row_equal_the_whole_lattice_moments() {
    let lattice = busy_lattice(Edges::closed());
    let n = lattice.len();
    let (rho, ux, uy) = lattice.fields();
    let (mut r, mut a, mut b) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let all = 0..lattice.ny();
    lattice.macroscopic_rows(std::slice::from_ref(&all), &mut r, &mut a, &mut b);
    assert!(r == rho && a == ux && b == uy);
}

#[test]
#[should_panic(expected = "reaches beyond")]
fn a_row_range_beyond_the_lattice_is_refused() {
    let lattice = busy_lattice(Edges::closed());
    let n = lattice.len();
    let (mut r, mut a, mut b) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let beyond = 0..lattice.ny() + 1;
    lattice.macroscopic_rows(std::slice::from_ref(&beyond), &mut r, &mut a, &mut b);
}

#[test]
fn fused_moments_equal_a_step_then_the_moments_with_a_zero_force_field() {
    let open = Edges {
        left: EdgeKind::Velocity {
            profile: InflowProfile::Parabolic { u_max: 0.02 },
        },
        right: EdgeKind::Pressure { rho: 1.0 },
        bottom: EdgeKind::Wall,
        top: EdgeKind::MovingWall {
            velocity: [0.01, 0.0],
        },
    };
    // 37 × 29 runs serially (one block); 150 × 131 in blocks of rows, whose seams are
    // filled after the step.
    for (nx, ny) in [(37, 29), (150, 131)] {
        for edges in [Edges::closed(), Edges::periodic(), Edges::channel_x(), open] {
            for collision in [Collision::Bgk, Collision::trt(), Collision::mrt()] {
                for threads in [1, 2, 3] {
                    let pool = rayon::ThreadPoolBuilder::new()
                        .num_threads(threads)
                        .build()
                        .expect("a pool");
                    pool.install(|| {
                        let mut fused = busy(nx, ny, edges, collision);
                        let mut plain = fused.clone();
                        let n = nx * ny;
                        let (mut r, mut a, mut b) = (vec![-7.0; n], vec![-7.0; n], vec![-7.0; n]);
                        fused.step_with_moments(&mut r, &mut a, &mut b);
                        plain.step();
                        let what = format!("{nx}x{ny} {edges:?} {collision:?} {threads} threads");
                        for j in 0..ny {
                            for i in 0..nx {
                                assert_eq!(
                                    fused.populations(i, j),
                                    plain.populations(i, j),
                                    "populations {what}, cell ({i}, {j})"
                                );
                            }
                        }
                        let (fx, fy) = plain.force_field_mut();
                        fx.fill(0.0);
                        fy.fill(0.0);
                        let (rho, ux, uy) = plain.fields();
                        for c in 0..n {
                            assert_eq!(r[c].to_bits(), rho[c].to_bits(), "rho {what}, cell {c}");
                            assert_eq!(a[c].to_bits(), ux[c].to_bits(), "ux {what}, cell {c}");
                            assert_eq!(b[c].to_bits(), uy[c].to_bits(), "uy {what}, cell {c}");
                        }
                    });
                }
            }
        }
    }
}
