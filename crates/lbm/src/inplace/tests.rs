//! The in-place kernel against the two-lattice one: the same pulled populations and moments
//! to the bit, on every boundary kind, operator and force path, serially and in blocks of
//! rows, across a change of the solid mask and a restore.

use crate::lattice::{PopulationLayout, Storage, Streaming};
use crate::{
    Collision, EdgeKind, Edges, InflowProfile, Lattice, LatticeConfig, LbmError, NonEquilibrium,
    SolidEntry, SolidWeighting,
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

/// Covers the lattice in part: a run of one body's cells that crosses the periodic x edge
/// (dense, up to the end columns), a band of shared cells, and cells next to the walls, the
/// solid block and the open edges (sparse, under link rules).
fn cover(l: &mut Lattice) {
    let (nx, ny) = (l.nx(), l.ny());
    let mut entries = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let cell = i + nx * j;
            let a = ((i * 7 + j * 3) % 10) as f64 / 10.0;
            let dense = j > ny / 2 && j < ny - 3 && (i < 4 || i + 4 > nx || i % 9 < 5);
            let edge = j == 0 || j + 1 == ny || i == 0 || i + 1 == nx || j == ny / 3;
            if dense || edge {
                entries.push(SolidEntry {
                    cell,
                    body: 0,
                    fraction: if i % 11 < 6 { 1.0 } else { a },
                    velocity: [0.01, -0.004],
                });
            }
            if (i + j) % 5 == 0 && (dense || edge) {
                entries.push(SolidEntry {
                    cell,
                    body: 1,
                    fraction: 0.0,
                    velocity: [-0.006, 0.012],
                });
            }
        }
    }
    let weighting = SolidWeighting::NobleTorczynski;
    l.set_solid_cover(weighting, &mut entries).unwrap();
}

/// The bits of the momentum each pair and each dense cell received.
fn exchange(l: &Lattice) -> Vec<u64> {
    let mut out: Vec<u64> = l
        .solid_exchange()
        .flat_map(|e| {
            [
                e.cell as u64,
                e.momentum[0].to_bits(),
                e.momentum[1].to_bits(),
            ]
        })
        .collect();
    assert!(!out.is_empty());
    let cells = l.solid_cells().unwrap();
    for cell in 0..l.len() {
        if let Some((body, b, m)) = cells.sole(cell) {
            out.extend([u64::from(body), b.to_bits(), m[0].to_bits(), m[1].to_bits()]);
        }
    }
    out
}

#[test]
fn a_solid_cover_steps_in_place_as_on_two_lattices() {
    for size in [(27, 20), (160, 120)] {
        for (name, edges) in scenes() {
            for collision in [Collision::Bgk, Collision::trt(), Collision::mrt()] {
                if size.0 > 27 && collision != Collision::mrt() {
                    continue;
                }
                let what = format!("{name}, {}, covered, {size:?}", collision.name());
                let mut two = lattice(size, edges, collision, Streaming::TwoLattice, true);
                let mut one = lattice(size, edges, collision, Streaming::InPlace, true);
                cover(&mut two);
                cover(&mut one);
                for s in 0..3 {
                    compare(&what, &mut two, &mut one, 1 + s);
                    assert!(exchange(&two) == exchange(&one), "{what}: exchange differs");
                }
            }
        }
    }
}

#[test]
fn in_place_keeps_one_array() {
    let config = LatticeConfig::new(8, 6, 0.6).with_streaming(Streaming::InPlace);
    let l = Lattice::new(config).unwrap();
    // One array of 9 values a cell: stepping needs no second one.
    assert_eq!(l.stored_populations().len(), 9 * 48);
    assert_eq!(l.population_bytes(), 9 * 48 * 8);
}

/// f32 storage against f64: ρ and u within the bound of f32 rounding. Each step rounds every
/// stored deviation g = f − w_q to f32 (at most 2⁻²⁴ of the largest |g|, D), and BGK and TRT
/// collide the sweep's cells in f32 on the deviations: about eight roundings per value, of
/// terms no larger than D (the pair sums and ω⁺ σ/2 reach 2D, the rest less), so at most
/// 2⁻²⁴ · 8 · 2 D more. A moment sums nine values, so after `steps` steps ρ is off by at most
/// steps · 9 · 2⁻²⁴ · (1 + 16) · D (and u, divided by ρ ≈ 1, the same), if the errors only
/// added up. MRT collides in f64 (the trait's default) and meets the storage's part alone.
#[test]
fn f32_storage_stays_within_its_rounding_bound() {
    for (name, edges) in scenes() {
        for collision in [Collision::Bgk, Collision::trt(), Collision::mrt()] {
            let size = (40, 30);
            let mut wide = lattice(size, edges, collision, Streaming::InPlace, true);
            let mut narrow =
                Lattice::new(wide.config().clone().with_storage(Storage::F32)).unwrap();
            // The same mask, start and force field as `wide`.
            narrow.set_solid_mask(wide.solid_mask()).unwrap();
            let (fx, fy) = wide.force_field();
            let (fx, fy) = (fx.to_vec(), fy.to_vec());
            let (nfx, nfy) = narrow.force_field_mut();
            nfx.copy_from_slice(&fx);
            nfy.copy_from_slice(&fy);
            let (r, a, b) = wide.fields();
            narrow.initialise(&r, &a, &b, NonEquilibrium::None).unwrap();
            wide.initialise(&r, &a, &b, NonEquilibrium::None).unwrap();
            let mut deviation: f64 = 0.0;
            for j in 0..wide.ny() {
                for i in 0..wide.nx() {
                    let f = wide.populations(i, j);
                    for q in 0..9 {
                        deviation = deviation.max((f[q] - crate::stencil::W[q]).abs());
                    }
                }
            }
            let steps = 60;
            for _ in 0..steps {
                wide.step();
                narrow.step();
            }
            let roundings = if matches!(collision, Collision::Mrt { .. }) {
                1.0
            } else {
                1.0 + 16.0
            };
            let bound = steps as f64 * 9.0 * 2f64.powi(-24) * roundings * deviation;
            let (r64, u64x, u64y) = wide.fields();
            let (r32, u32x, u32y) = narrow.fields();
            let worst = |a: &[f64], b: &[f64]| {
                a.iter()
                    .zip(b)
                    .map(|(x, y)| (x - y).abs())
                    .fold(0.0, f64::max)
            };
            let (er, eu) = (
                worst(&r64, &r32),
                worst(&u64x, &u32x).max(worst(&u64y, &u32y)),
            );
            eprintln!(
                "{name}, {}: f32 against f64 after {steps} steps: |Δρ| ≤ {er:.2e}, |Δu| ≤ {eu:.2e} (bound {bound:.2e})",
                collision.name()
            );
            assert!(er > 0.0, "{name}: f32 storage gave f64's bits");
            assert!(
                er <= bound && eu <= bound,
                "{name}: beyond the rounding bound"
            );
        }
    }
}

#[test]
fn f32_states_restore_and_two_lattices_refuse_f32() {
    let edges = scenes()[3].1;
    let size = (20, 16);
    let config = |l: &Lattice| l.config().clone().with_storage(Storage::F32);
    let base = lattice(size, edges, Collision::trt(), Streaming::InPlace, true);
    let mut a = Lattice::new(config(&base)).unwrap();
    let mut b = Lattice::new(config(&base)).unwrap();
    for _ in 0..5 {
        a.step();
    }
    b.restore_state(a.state()).unwrap();
    for _ in 0..4 {
        a.step();
        b.step();
    }
    assert_eq!(a.state(), b.state());
    assert_eq!(a.population_bytes(), 9 * 20 * 16 * 4);
    // An f64 in-place state is refused by an f32 lattice, a two-lattice one converted.
    let mut wide = lattice(size, edges, Collision::trt(), Streaming::InPlace, true);
    wide.step();
    assert!(b.restore_state(wide.state()).is_err());
    let mut two = lattice(size, edges, Collision::trt(), Streaming::TwoLattice, true);
    two.step();
    b.restore_state(two.state()).unwrap();
    assert_eq!(b.population_layout(), PopulationLayout::InPlaceSwapped);
    let refused = Lattice::new(
        LatticeConfig::new(8, 8, 0.6)
            .with_streaming(Streaming::TwoLattice)
            .with_storage(Storage::F32),
    );
    assert!(matches!(refused, Err(LbmError::Unsupported { .. })));
}

/// A covered lattice with f32 storage: the dense sweep runs on a widened copy of its span, and
/// stays within f32's rounding of the f64 run (the bound of the test above), the momentum the
/// bodies receive too.
#[test]
fn f32_storage_with_a_solid_cover_stays_near_f64() {
    let edges = scenes()[3].1;
    let size = (27, 20);
    let mut wide = lattice(size, edges, Collision::trt(), Streaming::InPlace, false);
    let mut narrow = Lattice::new(wide.config().clone().with_storage(Storage::F32)).unwrap();
    narrow.set_solid_mask(wide.solid_mask()).unwrap();
    let (r, a, b) = wide.fields();
    for l in [&mut wide, &mut narrow] {
        l.initialise(&r, &a, &b, NonEquilibrium::None).unwrap();
        cover(l);
    }
    let steps = 21;
    for _ in 0..steps {
        wide.step();
        narrow.step();
    }
    // |f − w_q| ≤ 0.05 here (|u| ≤ 0.02, |ρ − 1| ≤ 1e-3, the covered cells driven to |u_s| ≤
    // 0.013), doubled as above.
    let bound = steps as f64 * 9.0 * 2f64.powi(-24) * 2.0 * 0.05;
    let worst = |x: &[f64], y: &[f64]| {
        x.iter()
            .zip(y)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max)
    };
    let (w, n) = (wide.fields(), narrow.fields());
    let err = worst(&w.0, &n.0)
        .max(worst(&w.1, &n.1))
        .max(worst(&w.2, &n.2));
    let m = |l: &Lattice| {
        l.solid_exchange()
            .flat_map(|e| e.momentum)
            .collect::<Vec<f64>>()
    };
    let exchange = worst(&m(&wide), &m(&narrow));
    assert!(
        err > 0.0 && err <= bound,
        "fields {err:e} against the bound {bound:e}"
    );
    assert!(
        exchange <= bound,
        "exchange {exchange:e} against the bound {bound:e}"
    );
}
