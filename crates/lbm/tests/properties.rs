//! Invariant and property tests of the D2Q9 solver: equilibrium moments, conservation by every
//! collision operator, Guo forcing, thread-count independence, initialisation round trips,
//! parameter errors and the divergence guard.

use ebullition_lbm::collision::{Bgk, CollisionOperator, Mrt, Trt, density_velocity};
use ebullition_lbm::stencil::{CX, CY, equilibrium_d2q9};
use ebullition_lbm::*;
use proptest::prelude::*;

fn moments(f: &[f64; 9]) -> (f64, f64, f64) {
    let rho: f64 = f.iter().sum();
    let jx: f64 = (0..9).map(|q| f[q] * f64::from(CX[q])).sum();
    let jy: f64 = (0..9).map(|q| f[q] * f64::from(CY[q])).sum();
    (rho, jx, jy)
}

/// A positive, non-equilibrium population set around (ρ, u).
fn perturbed(rho: f64, ux: f64, uy: f64, p: [f64; 9]) -> [f64; 9] {
    let mut f = equilibrium_d2q9(rho, ux, uy);
    for q in 0..9 {
        f[q] *= 1.0 + 0.2 * p[q];
    }
    f
}

fn each_operator(
    tau: f64,
    tau_minus: f64,
    s_bulk: f64,
    f: [f64; 9],
    fx: f64,
    fy: f64,
) -> Vec<[f64; 9]> {
    let mut out = Vec::new();
    let mut a = f;
    Bgk::new(tau).collide::<true>(&mut a, fx, fy);
    out.push(a);
    let mut b = f;
    Trt::new(tau, tau_minus).collide::<true>(&mut b, fx, fy);
    out.push(b);
    let mut c = f;
    Mrt::new(tau, tau_minus, s_bulk, 1.1).collide::<true>(&mut c, fx, fy);
    out.push(c);
    out
}

proptest! {
    #[test]
    fn equilibrium_moments(rho in 0.5f64..2.0, ux in -0.2f64..0.2, uy in -0.2f64..0.2) {
        let f = equilibrium_d2q9(rho, ux, uy);
        let (r, jx, jy) = moments(&f);
        // Sums of nine O(1) terms: round-off is a few ε.
        prop_assert!((r - rho).abs() < 1e-14);
        prop_assert!((jx - rho * ux).abs() < 1e-14);
        prop_assert!((jy - rho * uy).abs() < 1e-14);
        // Second moment: ρ (c_s² δ + u u).
        let pxx: f64 = (0..9).map(|q| f[q] * f64::from(CX[q] * CX[q])).sum();
        let pxy: f64 = (0..9).map(|q| f[q] * f64::from(CX[q] * CY[q])).sum();
        prop_assert!((pxx - rho * (1.0 / 3.0 + ux * ux)).abs() < 1e-14);
        prop_assert!((pxy - rho * ux * uy).abs() < 1e-14);
    }

    #[test]
    fn operators_conserve_mass_and_momentum(
        rho in 0.8f64..1.2, ux in -0.1f64..0.1, uy in -0.1f64..0.1,
        p in prop::array::uniform9(-1.0f64..1.0),
        tau in 0.5001f64..3.0, tau_minus in 0.51f64..20.0, s_bulk in 0.1f64..1.9,
    ) {
        let f = perturbed(rho, ux, uy, p);
        let (r0, jx0, jy0) = moments(&f);
        for g in each_operator(tau, tau_minus, s_bulk, f, 0.0, 0.0) {
            let (r, jx, jy) = moments(&g);
            prop_assert!((r - r0).abs() < 1e-14);
            prop_assert!((jx - jx0).abs() < 1e-14);
            prop_assert!((jy - jy0).abs() < 1e-14);
        }
    }

    #[test]
    fn guo_forcing_adds_exactly_f(
        rho in 0.8f64..1.2, ux in -0.1f64..0.1, uy in -0.1f64..0.1,
        p in prop::array::uniform9(-1.0f64..1.0),
        tau in 0.5001f64..3.0, tau_minus in 0.51f64..20.0, s_bulk in 0.1f64..1.9,
        fx in -1e-3f64..1e-3, fy in -1e-3f64..1e-3,
    ) {
        let f = perturbed(rho, ux, uy, p);
        let (r0, jx0, jy0) = moments(&f);
        for g in each_operator(tau, tau_minus, s_bulk, f, fx, fy) {
            let (r, jx, jy) = moments(&g);
            prop_assert!((r - r0).abs() < 1e-14);
            prop_assert!((jx - jx0 - fx).abs() < 1e-14, "Δjx {} vs F {}", jx - jx0, fx);
            prop_assert!((jy - jy0 - fy).abs() < 1e-14);
        }
    }
}

#[test]
fn half_force_velocity() {
    let f = equilibrium_d2q9(1.0, 0.01, 0.0);
    let (_, ux, uy) = density_velocity(&f, 2e-3, -2e-3);
    assert!((ux - 0.011).abs() < 1e-15 && (uy + 0.001).abs() < 1e-15);
}

/// A lattice with every feature on: walls, moving lid, solids, uniform force and force field.
fn busy_lattice(collision: Collision) -> Lattice {
    let (nx, ny) = (160, 128);
    let edges = Edges {
        left: EdgeKind::Velocity {
            profile: InflowProfile::Parabolic { u_max: 0.03 },
        },
        right: EdgeKind::Pressure { rho: 1.0 },
        bottom: EdgeKind::Wall,
        top: EdgeKind::MovingWall {
            velocity: [0.01, 0.0],
        },
    };
    let mut l = Lattice::new(
        LatticeConfig::new(nx, ny, 0.6)
            .with_collision(collision)
            .with_edges(edges)
            .with_force([1e-6, -2e-6]),
    )
    .unwrap();
    let mut mask = vec![false; nx * ny];
    for j in 50..70 {
        for i in 40..55 {
            mask[i + nx * j] = true;
        }
    }
    l.set_solid_mask(&mask).unwrap();
    let (fx, fy) = l.force_field_mut();
    for c in 0..nx * ny {
        fx[c] = 1e-5 * ((c % 7) as f64 - 3.0);
        fy[c] = 1e-5 * ((c % 5) as f64 - 2.0);
    }
    l
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    for collision in [Collision::Bgk, Collision::trt(), Collision::mrt()] {
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let mut l = busy_lattice(collision);
                for _ in 0..20 {
                    l.step();
                }
                let (r, a, b) = l.fields();
                (r, a, b, l.total_mass(), l.total_momentum())
            })
        };
        let one = run(1);
        let three = run(3);
        assert!(
            one == three,
            "{}: results differ between 1 and 3 threads",
            collision.name()
        );
    }
}

#[test]
fn initialise_then_macroscopic_round_trips() {
    let mut l = busy_lattice(Collision::trt());
    let n = l.len();
    let nx = l.nx();
    let rho: Vec<f64> = (0..n).map(|c| 1.0 + 1e-3 * ((c % 11) as f64)).collect();
    let ux: Vec<f64> = (0..n)
        .map(|c| 0.01 * ((c / nx) as f64 * 0.1).sin())
        .collect();
    let uy: Vec<f64> = (0..n)
        .map(|c| 0.01 * ((c % nx) as f64 * 0.1).cos())
        .collect();
    l.initialise(&rho, &ux, &uy, NonEquilibrium::FromVelocityGradient)
        .unwrap();
    let (r, a, b) = l.fields();
    let solid = l.solid_mask().to_vec();
    for c in 0..n {
        if solid[c] {
            assert_eq!((r[c], a[c], b[c]), (1.0, 0.0, 0.0));
            continue;
        }
        if c % nx == nx - 1 {
            // Pressure edge: anti-bounce-back takes u_w from the stored populations, which the
            // start only approximates (documented on `Lattice::initialise`).
            continue;
        }
        // The non-equilibrium part has no mass or momentum; what is left is round-off.
        assert!((r[c] - rho[c]).abs() < 1e-14, "rho at {c}");
        assert!(
            (a[c] - ux[c]).abs() < 1e-14 && (b[c] - uy[c]).abs() < 1e-14,
            "u at {c}"
        );
    }
}

#[test]
fn parameter_errors_are_typed() {
    let bad_tau = Lattice::new(LatticeConfig::new(4, 4, 0.5)).unwrap_err();
    assert!(matches!(bad_tau, LbmError::TauTooSmall { name: "tau", .. }));
    assert!(bad_tau.to_string().contains("raise τ"));
    assert!(matches!(
        Lattice::new(LatticeConfig::new(0, 4, 0.8)),
        Err(LbmError::EmptyGrid { .. })
    ));
    assert!(matches!(
        Lattice::new(LatticeConfig::new(4, 4, f64::NAN)),
        Err(LbmError::TauTooSmall { .. })
    ));
    assert!(matches!(
        Lattice::new(LatticeConfig::new(4, 4, 0.8).with_force([f64::NAN, 0.0])),
        Err(LbmError::InvalidParameter { .. })
    ));
    let unpaired = Edges {
        left: EdgeKind::Wall,
        ..Edges::periodic()
    };
    assert!(matches!(
        Lattice::new(LatticeConfig::new(4, 4, 0.8).with_edges(unpaired)),
        Err(LbmError::UnpairedPeriodic { axis: "x" })
    ));
    let trt = Collision::Trt {
        magic: -1.0,
        tau_minus_max: 10.0,
    };
    assert!(matches!(
        Lattice::new(LatticeConfig::new(4, 4, 0.8).with_collision(trt)),
        Err(LbmError::InvalidParameter { name: "magic", .. })
    ));
    let mut l = Lattice::new(LatticeConfig::new(8, 8, 0.8).with_edges(Edges::closed())).unwrap();
    assert!(matches!(
        l.initialise_hydrostatic([0.0, -1.0]),
        Err(LbmError::GravityTooStrong { .. })
    ));
    assert!(matches!(
        l.initialise(&[1.0; 3], &[0.0; 64], &[0.0; 64], NonEquilibrium::None),
        Err(LbmError::FieldLength { .. })
    ));
}

#[test]
fn tau_minus_cap_and_effective_magic() {
    let r = Collision::trt().relaxation(0.50001).unwrap();
    assert_eq!(r.tau_minus, 10.0);
    assert!((r.effective_magic() - 9.5e-5).abs() < 1e-12);
    let r = Collision::trt().relaxation(0.6).unwrap();
    assert!((r.effective_magic() - 3.0 / 16.0).abs() < 1e-15);
}

#[test]
fn divergence_guard_names_step_cell_and_quantity() {
    let mut l = Lattice::new(LatticeConfig::new(8, 6, 0.8)).unwrap();
    let n = l.len();
    let mut ux = vec![0.0; n];
    ux[l.cell(5, 3)] = 0.45; // Mach 0.78
    l.initialise(&vec![1.0; n], &ux, &vec![0.0; n], NonEquilibrium::None)
        .unwrap();
    match l.check_stability(0.5) {
        Err(LbmError::Unstable {
            step: 0,
            i: 5,
            j: 3,
            quantity: Quantity::Mach { .. },
        }) => {}
        other => panic!("expected a Mach error at (5, 3), got {other:?}"),
    }
    // A NaN force poisons the populations; the guard reports it instead of going on.
    let mut l = Lattice::new(LatticeConfig::new(8, 6, 0.8)).unwrap();
    let c = l.cell(2, 1);
    l.force_field_mut().0[c] = f64::NAN;
    let err = l
        .advance(
            10,
            Guard {
                every: 5,
                mach_limit: 0.5,
            },
        )
        .unwrap_err();
    assert!(matches!(
        err,
        LbmError::Unstable {
            step: 5,
            quantity: Quantity::NotFinite,
            ..
        }
    ));
}
