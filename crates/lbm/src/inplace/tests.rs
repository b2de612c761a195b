//! The in-place kernel against the two-lattice one: the same pulled populations and moments
//! to the bit, on every boundary kind, operator and force path, serially and in blocks of
//! rows, across a change of the solid mask and a restore.

use crate::lattice::{PopulationLayout, Streaming};
use crate::{
    Collision, EdgeKind, Edges, InflowProfile, Lattice, LatticeConfig, LbmError, NonEquilibrium,
};

/// The scenes compared: every edge kind, a solid obstacle, uniform force and force field.
fn scenes() -> Vec<(&'static str, Edges)> {
    vec![
        ("periodic", Edges::periodic()),
        ("channel", Edges::channel_x()),
        ("closed", Edges::closed()),
        (
            "inflow, outflow, wall and lid",
            Edges {
                left: EdgeKind::Velocity {
                    profile: InflowProfile::Parabolic { u_max: 0.02 },
                },
                right: EdgeKind::Pressure { rho: 1.0 },
                bottom: EdgeKind::Wall,
                top: EdgeKind::MovingWall {
                    velocity: [0.01, 0.0],
                },
            },
        ),
        (
            "outflow at the bottom, inflow at the top",
            Edges {
                left: EdgeKind::Periodic,
                right: EdgeKind::Periodic,
                bottom: EdgeKind::Pressure { rho: 1.0 },
                top: EdgeKind::Velocity {
                    profile: InflowProfile::Uniform {
                        velocity: [0.003, -0.01],
                    },
                },
            },
        ),
    ]
}

/// A lattice of the scene with a wavy start, a solid block and, with `field`, a force field.
fn lattice(
    (nx, ny): (usize, usize),
    edges: Edges,
    collision: Collision,
    streaming: Streaming,
    field: bool,
) -> Lattice {
    let config = LatticeConfig::new(nx, ny, 0.53)
        .with_collision(collision)
        .with_edges(edges)
        .with_force([2e-6, -1e-6])
        .with_streaming(streaming);
    let mut l = Lattice::new(config).unwrap();
    let n = nx * ny;
    let mut mask = vec![false; n];
    for j in ny / 3..ny / 2 {
        for i in nx / 5..nx / 4 + 1 {
            mask[i + nx * j] = true;
        }
    }
    l.set_solid_mask(&mask).unwrap();
    let (mut rho, mut ux, mut uy) = (vec![1.0; n], vec![0.0; n], vec![0.0; n]);
    let t = std::f64::consts::TAU;
    for j in 0..ny {
        for i in 0..nx {
            let c = i + nx * j;
            let (x, y) = (i as f64 / nx as f64, j as f64 / ny as f64);
            rho[c] = 1.0 + 1e-3 * (t * (x + 2.0 * y)).sin();
            ux[c] = 0.02 * (t * y).sin();
            uy[c] = 0.01 * (t * x).cos();
        }
    }
    l.initialise(&rho, &ux, &uy, NonEquilibrium::FromVelocityGradient)
        .unwrap();
    if field {
        let (fx, fy) = l.force_field_mut();
        for c in 0..n {
            fx[c] = 1e-5 * ((c % 7) as f64 - 3.0);
            fy[c] = 1e-5 * ((c % 5) as f64 - 2.0);
        }
    }
    l
}

/// The bits of every cell's pulled populations and of ρ, u.
fn view(l: &Lattice) -> Vec<u64> {
    let mut out = Vec::new();
    for j in 0..l.ny() {
        for i in 0..l.nx() {
            out.extend(l.populations(i, j).map(f64::to_bits));
        }
    }
    let (r, a, b) = l.fields();
    out.extend(r.iter().chain(&a).chain(&b).map(|v| v.to_bits()));
    out
}

/// Steps both lattices and asserts the same bits after each step.
fn compare(what: &str, two: &mut Lattice, one: &mut Lattice, steps: usize) {
    let n = two.len();
    let (mut r2, mut a2, mut b2) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let (mut r1, mut a1, mut b1) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for s in 0..steps {
        if s % 3 == 2 {
            two.step_with_moments(&mut r2, &mut a2, &mut b2);
            one.step_with_moments(&mut r1, &mut a1, &mut b1);
            let same = r1 == r2 && a1 == a2 && b1 == b2;
            assert!(same, "{what}: fused moments differ after step {}", s + 1);
        } else {
            two.step();
            one.step();
        }
        let (v2, v1) = (view(two), view(one));
        let differ = v2.iter().zip(&v1).filter(|(x, y)| x != y).count();
        assert_eq!(
            differ,
            0,
            "{what}: {differ} values differ after step {}",
            s + 1
        );
    }
}

#[test]
fn in_place_steps_as_two_lattices_to_the_bit() {
    // 24 × 18 runs serially; 160 × 120 in blocks of rows (the seams and the wrap).
    for size in [(24, 18), (160, 120)] {
        for (name, edges) in scenes() {
            for collision in [Collision::Bgk, Collision::trt(), Collision::mrt()] {
                for field in [false, true] {
                    if size.0 > 24 && (field || collision != Collision::trt()) {
                        continue;
                    }
                    let what = format!("{name}, {}, field {field}, {size:?}", collision.name());
                    let mut two = lattice(size, edges, collision, Streaming::TwoLattice, field);
                    let mut one = lattice(size, edges, collision, Streaming::InPlace, field);
                    assert!(one.stored_populations().len() == two.stored_populations().len());
                    compare(&what, &mut two, &mut one, 7);
                }
            }
        }
    }
}

#[test]
fn the_result_does_not_depend_on_the_thread_count() {
    let edges = scenes()[3].1;
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut l = lattice(
                (150, 130),
                edges,
                Collision::mrt(),
                Streaming::InPlace,
                true,
            );
            for _ in 0..9 {
                l.step();
            }
            l.stored_populations().to_vec()
        })
    };
    let serial = run(1);
    for threads in [2, 3, 5] {
        assert!(serial == run(threads), "{threads} threads differ from one");
    }
}

#[test]
fn a_changed_solid_mask_steps_on_as_two_lattices() {
    for (name, edges) in scenes() {
        for first in [4, 5] {
            let size = (30, 22);
            let mut two = lattice(size, edges, Collision::trt(), Streaming::TwoLattice, true);
            let mut one = lattice(size, edges, Collision::trt(), Streaming::InPlace, true);
            compare(name, &mut two, &mut one, first);
            // Move the block: cells turn solid and fluid, links change on both sides.
            let (nx, ny) = size;
            let mut mask = vec![false; nx * ny];
            for j in ny / 3 + 1..ny / 2 + 2 {
                for i in nx / 5 + 1..nx / 4 + 3 {
                    mask[i + nx * j] = true;
                }
            }
            two.set_solid_mask(&mask).unwrap();
            one.set_solid_mask(&mask).unwrap();
            compare(
                &format!("{name}, moved after {first}"),
                &mut two,
                &mut one,
                5,
            );
        }
    }
}

#[test]
fn states_restore_in_place_and_from_two_lattices() {
    let edges = scenes()[3].1;
    let size = (20, 16);
    for steps in [4u32, 5] {
        let mut two = lattice(size, edges, Collision::trt(), Streaming::TwoLattice, true);
        let mut one = lattice(size, edges, Collision::trt(), Streaming::InPlace, true);
        for _ in 0..steps {
            two.step();
            one.step();
        }
        let layout = one.population_layout();
        let expected = if steps.is_multiple_of(2) {
            PopulationLayout::InPlaceLocal
        } else {
            PopulationLayout::InPlaceSwapped
        };
        assert_eq!(layout, expected);
        // An in-place state into a fresh in-place lattice; a two-lattice state converted.
        let mut again = lattice(size, edges, Collision::trt(), Streaming::InPlace, false);
        again.restore_state(one.state()).unwrap();
        let mut converted = lattice(size, edges, Collision::trt(), Streaming::InPlace, false);
        converted.restore_state(two.state()).unwrap();
        assert_eq!(converted.population_layout(), layout);
        let mut two_b = two.clone();
        compare("restored", &mut two, &mut again, 3);
        compare("converted", &mut two_b, &mut converted, 3);
        // Refused, changing nothing: an in-place state on two lattices, a wrong phase.
        let mut plain = lattice(size, edges, Collision::trt(), Streaming::TwoLattice, false);
        let before = plain.state();
        let err = plain.restore_state(one.state()).unwrap_err();
        assert!(matches!(err, LbmError::Unsupported { .. }), "{err}");
        assert_eq!(plain.state(), before);
        let mut odd = one.state();
        odd.step += 1;
        assert!(again.restore_state(odd).is_err());
    }
}

#[test]
fn in_place_refuses_a_solid_cover_and_keeps_one_array() {
    let config = LatticeConfig::new(8, 6, 0.6).with_streaming(Streaming::InPlace);
    let mut l = Lattice::new(config).unwrap();
    let err = l
        .set_solid_cover(crate::SolidWeighting::NobleTorczynski, &mut [])
        .unwrap_err();
    assert!(err.to_string().contains("two-lattice"), "{err}");
    // One array of 9 values a cell: stepping needs no second one.
    assert_eq!(l.stored_populations().len(), 9 * 48);
    assert_eq!(l.population_bytes(), 9 * 48 * 8);
}
