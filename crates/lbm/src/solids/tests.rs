use super::*;
use crate::stencil::{CX, CY};
use crate::{Collision, Edges, Lattice, LatticeConfig, Streaming};

const OPERATORS: [fn() -> Collision; 3] = [|| Collision::Bgk, Collision::trt, Collision::mrt];
const WEIGHTINGS: [SolidWeighting; 2] = [SolidWeighting::Fraction, SolidWeighting::NobleTorczynski];

/// Σ f c over every cell of the stored populations (what the next step's pull sees).
fn raw_momentum(l: &Lattice) -> [f64; 2] {
    let mut p = [0.0; 2];
    for j in 0..l.ny() {
        for i in 0..l.nx() {
            let f = l.populations(i, j);
            for q in 0..9 {
                p[0] += f[q] * f64::from(CX[q]);
                p[1] += f[q] * f64::from(CY[q]);
            }
        }
    }
    p
}

/// A periodic lattice in motion (a shear wave plus a vortex-like field), with a force field.
fn moving_lattice(nx: usize, ny: usize, tau: f64, collision: Collision) -> Lattice {
    let config = LatticeConfig::new(nx, ny, tau)
        .with_collision(collision)
        .with_force([2e-6, -1e-6]);
    let mut l = Lattice::new(config).unwrap();
    let n = nx * ny;
    let (mut rho, mut ux, mut uy) = (vec![1.0; n], vec![0.0; n], vec![0.0; n]);
    for j in 0..ny {
        for i in 0..nx {
            let c = i + nx * j;
            let (x, y) = (i as f64 / nx as f64, j as f64 / ny as f64);
            let tau_pi = std::f64::consts::TAU;
            rho[c] = 1.0 + 1e-3 * (tau_pi * (x + 2.0 * y)).sin();
            ux[c] = 0.02 * (tau_pi * y).sin();
            uy[c] = 0.01 * (tau_pi * x).cos();
        }
    }
    l.initialise(&rho, &ux, &uy, crate::NonEquilibrium::FromVelocityGradient)
        .unwrap();
    let (fx, fy) = l.force_field_mut();
    for c in 0..n {
        fx[c] = 1e-5 * ((c % 7) as f64 - 3.0);
        fy[c] = 1e-5 * ((c % 5) as f64 - 2.0);
    }
    l
}

/// Two bodies on a patch of cells: body 0 fully over some, both sharing others, partial edges.
fn patchy_cover(nx: usize, ny: usize) -> Vec<SolidEntry> {
    let mut entries = Vec::new();
    for j in 2..ny - 2 {
        for i in 3..nx / 2 {
            let cell = i + nx * j;
            let a = ((i * 7 + j * 3) % 10) as f64 / 10.0;
            entries.push(SolidEntry {
                cell,
                body: 0,
                fraction: a,
                velocity: [0.01, -0.004],
            });
            if (i + j) % 3 == 0 {
                entries.push(SolidEntry {
                    cell,
                    body: 1,
                    fraction: (1.0 - a) * 0.8,
                    velocity: [-0.006, 0.012],
                });
            }
        }
    }
    entries
}

#[test]
fn a_fully_covered_box_moves_with_its_body_after_one_step() {
    for op in OPERATORS {
        for tau in [0.50001, 0.6, 1.0] {
            let (nx, ny) = (6, 5);
            let config = LatticeConfig::new(nx, ny, tau).with_collision(op());
            let mut l = Lattice::new(config).unwrap();
            l.initialise_uniform(1.002, [0.02, 0.01]);
            let us = [0.013, -0.007];
            let mut entries: Vec<SolidEntry> = (0..nx * ny)
                .map(|cell| SolidEntry {
                    cell,
                    body: 7,
                    fraction: 1.0,
                    velocity: us,
                })
                .collect();
            l.set_solid_cover(SolidWeighting::NobleTorczynski, &mut entries)
                .unwrap();
            l.step();
            let (_, ux, uy) = l.fields();
            for c in 0..nx * ny {
                assert!(
                    (ux[c] - us[0]).abs() < 1e-15 && (uy[c] - us[1]).abs() < 1e-15,
                    "{} τ = {tau}: cell {c} moves at ({}, {}), not with the body",
                    op().name(),
                    ux[c],
                    uy[c]
                );
            }
        }
    }
}

#[test]
fn the_momentum_the_fluid_loses_is_what_the_bodies_receive() {
    for op in OPERATORS {
        for weighting in WEIGHTINGS {
            for tau in [0.50001, 0.51, 0.8] {
                let (nx, ny) = (24, 20);
                let mut l = moving_lattice(nx, ny, tau, op());
                let mut entries = patchy_cover(nx, ny);
                l.set_solid_cover(weighting, &mut entries).unwrap();
                let g = l.uniform_force();
                let (fx, fy) = l.force_field();
                let force = [
                    fx.iter().map(|f| f + g[0]).sum::<f64>(),
                    fy.iter().map(|f| f + g[1]).sum::<f64>(),
                ];
                for step in 0..5 {
                    let before = raw_momentum(&l);
                    l.step();
                    let after = raw_momentum(&l);
                    let mut received = [0.0; 2];
                    for e in l.solid_exchange() {
                        received[0] += e.momentum[0];
                        received[1] += e.momentum[1];
                    }
                    let scale = received[0].abs().max(received[1].abs());
                    assert!(scale > 1e-6, "the bodies must take a real share: {scale}");
                    for a in 0..2 {
                        let balance = after[a] - before[a] - force[a] + received[a];
                        assert!(
                            balance.abs() < 1e-13,
                            "{} {} τ = {tau}, step {step}, axis {a}: fluid change {} + \
                             received {} − force {} leaves {balance:e}",
                            op().name(),
                            weighting.name(),
                            after[a] - before[a],
                            received[a],
                            force[a],
                        );
                    }
                }
                // Mass stays exact to round-off.
                assert!((l.total_mass() - (nx * ny) as f64).abs() < 1e-10);
            }
        }
    }
}

#[test]
fn a_resting_slab_takes_the_whole_drive_in_steady_flow() {
    // A channel of fluid between slabs of full and half cover, periodic both ways, driven by a
    // uniform force: at steady state the bodies hold what the force puts in, ε = ½ included.
    for op in OPERATORS {
        for weighting in WEIGHTINGS {
            let (nx, ny) = (4, 24);
            let g = 1e-6;
            let config = LatticeConfig::new(nx, ny, 0.8)
                .with_collision(op())
                .with_force([g, 0.0]);
            let mut l = Lattice::new(config).unwrap();
            let mut entries = Vec::new();
            for j in 0..6 {
                for i in 0..nx {
                    let fraction = if j == 0 || j == 5 { 0.5 } else { 1.0 };
                    entries.push(SolidEntry {
                        cell: i + nx * j,
                        body: 0,
                        fraction,
                        velocity: [0.0; 2],
                    });
                }
            }
            l.set_solid_cover(weighting, &mut entries).unwrap();
            for _ in 0..20_000 {
                l.step();
            }
            let received: f64 = l.solid_exchange().map(|e| e.momentum[0]).sum();
            let drive = g * (nx * ny) as f64;
            assert!(
                (received - drive).abs() < 1e-6 * drive,
                "{} {}: the slab holds {received:e} of the drive {drive:e}",
                op().name(),
                weighting.name()
            );
        }
    }
}

#[test]
fn moments_read_in_the_step_see_the_solid_term() {
    for op in OPERATORS {
        let (nx, ny) = (24, 20);
        let mut a = moving_lattice(nx, ny, 0.51, op());
        a.disable_force_field();
        let mut entries = patchy_cover(nx, ny);
        a.set_solid_cover(SolidWeighting::Fraction, &mut entries)
            .unwrap();
        let mut b = a.clone();
        let n = nx * ny;
        let (mut r, mut x, mut y) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        a.step_with_moments(&mut r, &mut x, &mut y);
        b.step();
        let (r2, x2, y2) = b.fields();
        assert!(r == r2 && x == x2 && y == y2, "{}", op().name());
    }
}

#[test]
fn covered_cells_at_walls_stay_bounded_and_the_result_does_not_depend_on_threads() {
    for op in OPERATORS {
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let (nx, ny) = (200, 100);
                let config = LatticeConfig::new(nx, ny, 0.50001)
                    .with_collision(op())
                    .with_edges(Edges::channel_x())
                    .with_force([1e-6, 0.0]);
                let mut l = Lattice::new(config).unwrap();
                // Bodies pressed against both walls and in the middle, moving.
                let mut entries = Vec::new();
                for j in (0..4).chain(48..52).chain(96..100) {
                    for i in 20..60 {
                        entries.push(SolidEntry {
                            cell: i + nx * j,
                            body: (j / 40) as u32,
                            fraction: 0.25 + 0.75 * ((i % 4) as f64 / 3.0),
                            velocity: [0.005, 0.0],
                        });
                    }
                }
                l.set_solid_cover(SolidWeighting::Fraction, &mut entries)
                    .unwrap();
                for _ in 0..200 {
                    l.step();
                }
                let (r, a, b) = l.fields();
                let ex: Vec<_> = l.solid_exchange().map(|e| e.momentum).collect();
                (r, a, b, ex)
            })
        };
        let one = run(1);
        let two = run(2);
        assert!(one == two, "{}: 1 and 2 threads differ", op().name());
        assert!(
            one.0
                .iter()
                .chain(&one.1)
                .chain(&one.2)
                .all(|v| v.is_finite())
        );
        let vmax = one.1.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(vmax < 0.05, "{}: |u| reached {vmax}", op().name());
    }
}

#[test]
fn weights_follow_their_formulas() {
    for eps in [0.0, 0.3, 0.9, 1.0] {
        assert_eq!(SolidWeighting::Fraction.weight(eps, 0.50001), eps);
    }
    let nt = SolidWeighting::NobleTorczynski;
    assert_eq!(nt.weight(1.0, 0.50001), 1.0);
    assert!(nt.weight(0.5, 0.5 + 1e-5) < 3e-5);
    assert!((nt.weight(0.5, 1.0) - 0.25).abs() < 1e-15);
}

#[test]
fn bad_covers_are_refused_with_their_reason() {
    let mut l = Lattice::new(LatticeConfig::new(4, 4, 0.6)).unwrap();
    let e = |cell, body, fraction: f64, v: f64| SolidEntry {
        cell,
        body,
        fraction,
        velocity: [v, 0.0],
    };
    let cases: [(&str, Vec<SolidEntry>); 5] = [
        ("solid cell", vec![e(16, 0, 0.5, 0.0)]),
        ("solid fraction", vec![e(1, 0, 1.5, 0.0)]),
        ("solid velocity", vec![e(1, 0, 0.5, f64::NAN)]),
        ("solid body", vec![e(1, 0, 0.2, 0.0), e(1, 0, 0.2, 0.0)]),
        (
            "solid fraction sum",
            vec![e(1, 0, 0.6, 0.0), e(1, 1, 0.6, 0.0)],
        ),
    ];
    for (name, mut entries) in cases {
        match l.set_solid_cover(SolidWeighting::Fraction, &mut entries) {
            Err(LbmError::InvalidParameter { name: got, .. }) => assert_eq!(got, name),
            other => panic!("{name}: expected a refusal, got {other:?}"),
        }
    }
}

/// The solid term reads the cell's ρ and u back from the fluid operator's post-collision
/// populations: with a body at rest the momentum a pair receives is B ρ u, which must be the
/// cell's pre-collision ρ u (what [`Lattice::fields`] reads) under every operator and any τ, with
/// a force field on.
#[test]
fn the_solid_term_sees_the_pre_collision_velocity() {
    for make in OPERATORS {
        for tau in [0.50001, 0.51, 0.8, 1.7] {
            let mut l = moving_lattice(12, 10, tau, make());
            let n = 12 * 10;
            let (fx, fy): (Vec<f64>, Vec<f64>) = (0..n)
                .map(|c| (1e-6 * (c as f64).sin(), -2e-6 * (c as f64).cos()))
                .unzip();
            {
                let (ffx, ffy) = l.force_field_mut();
                ffx.copy_from_slice(&fx);
                ffy.copy_from_slice(&fy);
            }
            let mut entries: Vec<SolidEntry> = (0..n)
                .step_by(7)
                .map(|cell| SolidEntry {
                    cell,
                    body: 0,
                    fraction: 0.25,
                    velocity: [0.0, 0.0],
                })
                .collect();
            l.set_solid_cover(SolidWeighting::Fraction, &mut entries)
                .unwrap();
            let (rho, ux, uy) = l.fields();
            l.step();
            for e in l.solid_exchange() {
                let (r, u, v) = (rho[e.cell], ux[e.cell], uy[e.cell]);
                let expect = [e.weight * r * u, e.weight * r * v];
                for a in 0..2 {
                    assert!(
                        (e.momentum[a] - expect[a]).abs() < 1e-14,
                        "{:?} τ = {tau}, cell {}: {:?} against {expect:?}",
                        make(),
                        e.cell,
                        e.momentum
                    );
                }
            }
        }
    }
}

/// The stored (post-collision) populations and the exchanges after one step with `entries`
/// as cover.
fn step_with_cover(
    mut l: Lattice,
    weighting: SolidWeighting,
    entries: &mut [SolidEntry],
) -> (Vec<f64>, Vec<SolidExchange>) {
    l.set_solid_cover(weighting, entries).unwrap();
    l.step();
    (
        l.stored_populations().to_vec(),
        l.solid_exchange().collect(),
    )
}

#[test]
fn every_covered_cell_gets_the_cell_by_cell_solid_term_to_the_bit() {
    // Dense cells (one body, no link rule), cells two bodies share and covered cells next to a
    // wall: each must be what `add_solid_terms` gives the cell's post-collision populations,
    // which the step without a cover leaves in the same place.
    for op in OPERATORS {
        for weighting in WEIGHTINGS {
            let (nx, ny) = (24, 20);
            let build = || {
                let config = LatticeConfig::new(nx, ny, 0.51)
                    .with_collision(op())
                    .with_edges(Edges::channel_x())
                    .with_force([2e-6, -1e-6])
                    // The post-collision buffer is read below; the in-place kernel gives the
                    // same bits (crate::inplace's tests).
                    .with_streaming(Streaming::TwoLattice);
                let mut l = Lattice::new(config).unwrap();
                l.initialise_uniform(1.001, [0.01, -0.004]);
                let (fx, fy) = l.force_field_mut();
                for c in 0..nx * ny {
                    fx[c] = 1e-5 * ((c % 7) as f64 - 3.0);
                    fy[c] = 1e-5 * ((c % 5) as f64 - 2.0);
                }
                l
            };
            let mut entries = patchy_cover(nx, ny);
            // Reach the bottom wall's row too.
            for i in 4..9 {
                entries.push(SolidEntry {
                    cell: i,
                    body: 2,
                    fraction: 0.5,
                    velocity: [0.002, 0.0],
                });
            }
            let (got, exchanged) = step_with_cover(build(), weighting, &mut entries);
            let mut plain = build();
            plain.step();
            let g = plain.uniform_force();
            let (ffx, ffy) = plain.force_field();
            let tau_plus = plain.relaxation().tau_plus;
            entries.sort_by_key(|e| (e.cell, e.body));
            let mut k = 0;
            let mut expected_exchange = Vec::new();
            let n = nx * ny;
            let post = plain.stored_populations();
            for c in 0..n {
                let mut f: [f64; 9] = std::array::from_fn(|q| post[q * n + c]);
                let pairs: Vec<_> = entries[k..].iter().take_while(|e| e.cell == c).collect();
                k += pairs.len();
                if !pairs.is_empty() {
                    let w: Vec<f64> = pairs
                        .iter()
                        .map(|e| weighting.weight(e.fraction, tau_plus))
                        .collect();
                    let v: Vec<[f64; 2]> = pairs.iter().map(|e| e.velocity).collect();
                    let mut out = vec![[0.0; 2]; pairs.len()];
                    add_solid_terms(&mut f, g[0] + ffx[c], g[1] + ffy[c], &w, &v, &mut out);
                    for (p, (e, m)) in pairs.iter().zip(out).enumerate() {
                        expected_exchange.push((c, e.body, w[p], m));
                    }
                }
                let stepped: [f64; 9] = std::array::from_fn(|q| got[q * n + c]);
                assert!(
                    stepped == f,
                    "{} {}: cell {c} ({} pairs) differs from the cell-by-cell term: {stepped:?} against {f:?}",
                    op().name(),
                    weighting.name(),
                    pairs.len()
                );
            }
            let listed: Vec<_> = exchanged
                .iter()
                .map(|e| (e.cell, e.body, e.weight, e.momentum))
                .collect();
            assert_eq!(
                listed,
                expected_exchange,
                "{} {}",
                op().name(),
                weighting.name()
            );
        }
    }
}

#[test]
fn a_rebuilt_cover_forgets_the_cells_it_left_and_scaling_merges_overlaps() {
    // Two disks' worth of cells, moved between builds: the second build must give what a
    // fresh lattice with only the second cover gives. With `Overlap::Scale` the shared cells
    // are scaled down as a caller would have scaled them.
    let (nx, ny) = (40, 30);
    let blob = |cx: usize, cy: usize, body: u32, fraction: f64| {
        let mut e = Vec::new();
        for j in cy - 5..cy + 5 {
            for i in cx - 5..cx + 5 {
                e.push(SolidEntry {
                    cell: i + nx * j,
                    body,
                    fraction,
                    velocity: [0.003 * f64::from(body), -0.002],
                });
            }
        }
        e
    };
    let first: Vec<_> = [blob(8, 8, 0, 0.7), blob(12, 10, 1, 0.6)].concat();
    let second: Vec<_> = [blob(25, 18, 0, 0.7), blob(29, 20, 1, 0.6)].concat();
    let build = |entries: &[SolidEntry], l: &mut Lattice| {
        l.build_solid_cover(SolidWeighting::Fraction, Overlap::Scale, &|rows| {
            let range = rows.rows();
            for e in entries.iter().filter(|e| range.contains(&(e.cell / nx))) {
                rows.add(e.cell % nx, e.cell / nx, e.body, e.fraction, e.velocity);
            }
        })
        .unwrap();
    };
    let fresh = || moving_lattice(nx, ny, 0.6, Collision::trt());
    let mut moved = fresh();
    build(&first, &mut moved);
    build(&second, &mut moved);
    moved.step();
    let mut scaled = second.clone();
    for e in &mut scaled {
        let sum: f64 = second
            .iter()
            .filter(|o| o.cell == e.cell)
            .map(|o| o.fraction)
            .sum();
        if sum > 1.0 {
            e.fraction /= sum;
        }
    }
    let (expected, expected_exchange) =
        step_with_cover(fresh(), SolidWeighting::Fraction, &mut scaled);
    assert!(
        moved.stored_populations() == expected.as_slice(),
        "the moved cover differs from a fresh one"
    );
    let listed: Vec<_> = moved.solid_exchange().collect();
    assert_eq!(listed, expected_exchange);
    // A cover rebuilt after a step has received nothing yet.
    let mut stepped = fresh();
    build(&first, &mut stepped);
    stepped.step();
    assert!(stepped.solid_exchange().any(|e| e.momentum != [0.0; 2]));
    build(&first, &mut stepped);
    assert!(stepped.solid_exchange().all(|e| e.momentum == [0.0; 2]));
    // And a refused overlap leaves no cover.
    let mut l = fresh();
    let err = l.build_solid_cover(SolidWeighting::Fraction, Overlap::Refuse, &|rows| {
        let range = rows.rows();
        for e in second.iter().filter(|e| range.contains(&(e.cell / nx))) {
            rows.add(e.cell % nx, e.cell / nx, e.body, e.fraction, e.velocity);
        }
    });
    assert!(err.is_err());
    assert_eq!(l.solid_exchange().len(), 0);
}
