//! Invariant and property tests of the immersed boundary on synthetic fields.

use ebullition_ibm::setup::SyntheticFluid;
use ebullition_ibm::*;
use glam::DVec2;
use proptest::prelude::*;

fn kernel_strategy() -> impl Strategy<Value = DeltaKernel> {
    prop_oneof![
        Just(DeltaKernel::Peskin4),
        Just(DeltaKernel::Roma3),
        Just(DeltaKernel::Hat2)
    ]
}

proptest! {
    /// Σ_j φ(x − j) = 1 and Σ_j (x − j) φ(x − j) = 0 for every x (all three kernels have a zero
    /// first moment). Round-off of a handful of terms: 1e-14.
    #[test]
    fn partition_of_unity_and_zero_first_moment(k in kernel_strategy(), x in -3.0f64..3.0) {
        let (mut sum, mut first) = (0.0, 0.0);
        for j in -6i32..=6 {
            let r = x - j as f64;
            let w = k.weight(r);
            sum += w;
            first += r * w;
        }
        prop_assert!((sum - 1.0).abs() < 1e-14, "sum {sum}");
        prop_assert!(first.abs() < 1e-14, "first moment {first}");
    }

    /// The 2D stencil of a marker away from walls reproduces its position (zero first moment)
    /// and sums to one; near a masked wall it still sums to one after renormalisation.
    #[test]
    fn stencil_moments(k in kernel_strategy(), x in 4.0f64..28.0, y in 1.2f64..6.0) {
        let grid = Grid::new(32, 32, [false, false]);
        let mut mask = vec![true; grid.cells()];
        for i in 0..grid.nx { mask[i] = false; }
        let s = Stencil::at(k, &grid, x, y + 8.0, None);
        let sum: f64 = s.entries().map(|(_, w)| w).sum();
        let centroid: DVec2 = s.entries().map(|(c, w)| w * grid.centre(c)).sum();
        prop_assert!((sum - 1.0).abs() < 1e-14);
        prop_assert!((centroid - DVec2::new(x, y + 8.0)).length() < 1e-12);
        let clipped = Stencil::at(k, &grid, x, y, Some(&mask));
        let sum: f64 = clipped.entries().map(|(_, w)| w).sum();
        prop_assert!(clipped.len > 0 && (sum - 1.0).abs() < 1e-14);
        prop_assert!(clipped.entries().all(|(c, _)| mask[c]));
    }

    /// ⟨I u, v⟩_markers = ⟨u, S v⟩_grid to round-off, with periodic wrap, a wall and a mask.
    #[test]
    fn interpolation_and_spreading_are_adjoint(
        k in kernel_strategy(),
        cx in 0.0f64..40.0, cy in 6.0f64..18.0, r in 2.0f64..5.0, seed in 0u64..1000,
    ) {
        let grid = Grid::new(40, 24, [true, false]);
        let mut mask = vec![true; grid.cells()];
        for i in 0..grid.nx { mask[i] = false; mask[i + grid.nx * (grid.ny - 1)] = false; }
        let n = ((std::f64::consts::TAU * r).ceil() as usize).max(3);
        let xs: Vec<f64> = (0..n).map(|m| cx + r * (std::f64::consts::TAU * m as f64 / n as f64).cos()).collect();
        let ys: Vec<f64> = (0..n).map(|m| cy + 1.5 * r * (std::f64::consts::TAU * m as f64 / n as f64).sin()).collect();
        let mut st = Stencils::new(grid);
        st.build(k, &xs, &ys, Some(&mask));
        // Pseudo-random fields from a simple LCG (deterministic per seed).
        let mut state = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let mut rnd = || { state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407); ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5 };
        let ux: Vec<f64> = (0..grid.cells()).map(|_| rnd()).collect();
        let uy: Vec<f64> = (0..grid.cells()).map(|_| rnd()).collect();
        let vx: Vec<f64> = (0..n).map(|_| rnd()).collect();
        let vy: Vec<f64> = (0..n).map(|_| rnd()).collect();
        let (mut ix, mut iy) = (vec![0.0; n], vec![0.0; n]);
        st.interpolate2(&ux, &uy, &mut ix, &mut iy);
        let (mut sx, mut sy) = (vec![0.0; grid.cells()], vec![0.0; grid.cells()]);
        st.spread2(&vx, &vy, &mut sx, &mut sy);
        let lhs: f64 = (0..n).map(|m| ix[m] * vx[m] + iy[m] * vy[m]).sum();
        let rhs: f64 = (0..grid.cells()).map(|c| ux[c] * sx[c] + uy[c] * sy[c]).sum();
        let scale: f64 = (0..n).map(|m| vx[m].abs() + vy[m].abs()).sum();
        // Both sides are the same Σ_k Σ_c w_kc u_c v_k summed in different orders: round-off
        // of ~16 n terms of size ≤ 0.25, relative 1e-13 of the absolute sum.
        prop_assert!((lhs - rhs).abs() <= 1e-13 * scale, "lhs {lhs} rhs {rhs}");
    }

    /// A body moving with a uniform flow sees no slip and gets no force and no torque.
    #[test]
    fn no_force_in_uniform_comoving_flow(
        k in kernel_strategy(), ux in -0.05f64..0.05, uy in -0.05f64..0.05,
        cx in 10.0f64..30.0, cy in 10.0f64..30.0, r in 3.0f64..8.0, implicit in any::<bool>(),
    ) {
        let grid = Grid::new(40, 40, [true, true]);
        let forcing = if implicit {
            Forcing::Implicit { tolerance: 1e-6, reference_speed: 0.01, max_iterations: 100 }
        } else {
            Forcing::Passes { passes: 3 }
        };
        let mut ibm = ImmersedBoundary::new(IbmConfig { kernel: k, forcing, thickness_lattice: 1.0 }, grid).unwrap();
        let body = BodyKinematics { centre: DVec2::new(cx, cy), radius: r, velocity: DVec2::new(ux, uy), ..Default::default() };
        ibm.add_body(&body, MarkerSpacing::default()).unwrap();
        let n = grid.cells();
        let (rho, mut vx, mut vy, mut fx, mut fy) = (vec![1.0; n], vec![ux; n], vec![uy; n], vec![0.0; n], vec![0.0; n]);
        let mut view = FluidViewMut { grid, density: &rho, ux: &mut vx, uy: &mut vy, fx: &mut fx, fy: &mut fy, fluid: None };
        let report = ibm.step(&mut view, &[body]).unwrap();
        let load = ibm.loads()[0];
        // Interpolating a constant gives it back to round-off (partition of unity): slip and
        // force are round-off, ~1e-17 on velocities of 0.05.
        prop_assert!(report.max_slip < 1e-15);
        prop_assert!(load.force.length() < 1e-13 && load.torque.abs() < 1e-12, "{load:?}");
    }
}

#[test]
fn implicit_correction_reaches_its_tolerance_and_passes_contract() {
    let grid = Grid::new(64, 64, [true, true]);
    let body = BodyKinematics {
        centre: DVec2::new(31.7, 32.2),
        radius: 10.0,
        velocity: DVec2::new(0.02, 0.01),
        angular_velocity: 5e-4,
        ..Default::default()
    };
    let mut slips = Vec::new();
    for passes in [1, 3, 6] {
        let mut f = SyntheticFluid::new(grid, 0.01, false);
        let mut ibm = ImmersedBoundary::new(
            IbmConfig {
                forcing: Forcing::Passes { passes },
                ..IbmConfig::default()
            },
            grid,
        )
        .unwrap();
        ibm.add_body(&body, MarkerSpacing::default()).unwrap();
        let r = ibm.step(&mut f.view(), &[body]).unwrap();
        slips.push(r.max_slip / r.initial_max_slip);
    }
    assert!(slips[0] > slips[1] && slips[1] > slips[2], "{slips:?}");
    let mut f = SyntheticFluid::new(grid, 0.01, false);
    let tol = 1e-6;
    let mut ibm = ImmersedBoundary::new(
        IbmConfig {
            forcing: Forcing::Implicit {
                tolerance: tol,
                reference_speed: 0.02,
                max_iterations: 1000,
            },
            ..IbmConfig::default()
        },
        grid,
    )
    .unwrap();
    ibm.add_body(&body, MarkerSpacing::default()).unwrap();
    let r = ibm.step(&mut f.view(), &[body]).unwrap();
    let reference = r.initial_max_slip;
    // The fresh interpolation may differ from the CG residual by round-off only.
    assert!(r.max_slip <= tol * reference * 1.001 + 1e-16, "{r:?}");
    assert!(r.cg_iterations > 0 && r.cg_iterations < 1000);
}

#[test]
fn spreading_does_not_depend_on_the_thread_count() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let grid = Grid::new(96, 64, [true, false]);
            let mut f = SyntheticFluid::new(grid, 0.02, true);
            let mut ibm = ImmersedBoundary::new(IbmConfig::default(), grid).unwrap();
            let mut bodies = Vec::new();
            for b in 0..12 {
                let k = BodyKinematics {
                    centre: DVec2::new(6.0 + 8.0 * b as f64, 8.0 + 4.0 * (b % 10) as f64),
                    radius: 3.5,
                    velocity: DVec2::new(0.01, -0.002 * b as f64),
                    ..Default::default()
                };
                ibm.add_body(&k, MarkerSpacing::default()).unwrap();
                bodies.push(k);
            }
            ibm.step(&mut f.view(), &bodies).unwrap();
            (f.fx, f.ux, ibm.loads().to_vec())
        })
    };
    let a = run(1);
    let b = run(2);
    let c = run(3);
    assert!(a.0 == b.0 && a.1 == b.1 && a.2 == b.2);
    assert!(a.0 == c.0 && a.2 == c.2);
}

/// The sand-like benchmark scene (smaller): the capped passes, run task by task over bands of
/// rows, give the same fields, loads and report for 1, 2 and 3 threads.
#[test]
fn sand_scene_does_not_depend_on_the_thread_count() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let grid = Grid::new(200, 200, [false, false]);
            let mut f = SyntheticFluid::new(grid, 0.01, false);
            let config = IbmConfig {
                kernel: DeltaKernel::Roma3,
                forcing: Forcing::Passes { passes: 3 },
                thickness_lattice: 1.0,
            };
            let mut ibm = ImmersedBoundary::new(config, grid).unwrap();
            let bodies = ebullition_ibm::setup::sand_like_bodies(200, 90, 0.65);
            for b in &bodies {
                ibm.add_body(b, MarkerSpacing::Target { spacing: 0.7 })
                    .unwrap();
            }
            let mut report = None;
            for _ in 0..2 {
                ibm.clear_spread(&mut f.fx, &mut f.fy);
                report = Some(ibm.step(&mut f.view(), &bodies).unwrap());
            }
            (f.ux, f.uy, f.fx, f.fy, ibm.loads().to_vec(), report)
        })
    };
    let a = run(1);
    for threads in [2, 3] {
        let b = run(threads);
        assert!(
            a.0 == b.0 && a.1 == b.1 && a.2 == b.2 && a.3 == b.3,
            "{threads} threads"
        );
        assert!(a.4 == b.4 && a.5 == b.5, "{threads} threads");
    }
}

#[test]
fn bad_input_is_reported_with_the_body() {
    let grid = Grid::new(32, 32, [false, false]);
    let mut ibm = ImmersedBoundary::new(IbmConfig::default(), grid).unwrap();
    let ok = BodyKinematics {
        centre: DVec2::new(16.0, 16.0),
        radius: 4.0,
        ..Default::default()
    };
    assert_eq!(ibm.add_body(&ok, MarkerSpacing::default()), Ok(0));
    let outside = BodyKinematics {
        centre: DVec2::new(40.0, 16.0),
        ..ok
    };
    assert!(matches!(
        ibm.add_body(&outside, MarkerSpacing::default()),
        Err(IbmError::BodyOutsideGrid { body: 1, .. })
    ));
    let flat = BodyKinematics { radius: 0.0, ..ok };
    assert!(matches!(
        ibm.add_body(&flat, MarkerSpacing::default()),
        Err(IbmError::NonPositiveRadius { body: 1, .. })
    ));
    assert!(matches!(
        ibm.add_body(&ok, MarkerSpacing::Count { count: 2 }),
        Err(IbmError::TooFewMarkers { body: 1, count: 2 })
    ));
    // 8 markers on R = 4: spacing 3.14 > the hat's support of 2 cells.
    let mut hat = ImmersedBoundary::new(
        IbmConfig {
            kernel: DeltaKernel::Hat2,
            ..IbmConfig::default()
        },
        grid,
    )
    .unwrap();
    let err = hat
        .add_body(&ok, MarkerSpacing::Count { count: 8 })
        .unwrap_err();
    assert!(matches!(err, IbmError::SpacingAboveSupport { body: 0, .. }));
    assert!(err.to_string().contains("body 0"));
    assert!(
        ImmersedBoundary::new(
            IbmConfig {
                forcing: Forcing::Passes { passes: 0 },
                ..IbmConfig::default()
            },
            grid
        )
        .is_err()
    );
    // A body that drifts out is caught at the step, by index.
    let n = grid.cells();
    let (rho, mut ux, mut uy, mut fx, mut fy) = (
        vec![1.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
    );
    let mut view = FluidViewMut {
        grid,
        density: &rho,
        ux: &mut ux,
        uy: &mut uy,
        fx: &mut fx,
        fy: &mut fy,
        fluid: None,
    };
    assert!(matches!(
        ibm.step(&mut view, &[outside]),
        Err(IbmError::BodyOutsideGrid { body: 0, .. })
    ));
}

#[test]
fn markers_follow_a_growing_radius_with_the_surface_velocity() {
    let grid = Grid::new(40, 40, [true, true]);
    let mut ibm = ImmersedBoundary::new(IbmConfig::default(), grid).unwrap();
    let mut b = BodyKinematics {
        centre: DVec2::new(20.0, 20.0),
        radius: 5.0,
        velocity: DVec2::new(0.01, 0.0),
        angular_velocity: 0.002,
        growth_rate: 0.001,
    };
    ibm.add_body(&b, MarkerSpacing::Count { count: 20 })
        .unwrap();
    b.radius = 6.0;
    let n = grid.cells();
    let (rho, mut ux, mut uy, mut fx, mut fy) = (
        vec![1.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
    );
    let mut view = FluidViewMut {
        grid,
        density: &rho,
        ux: &mut ux,
        uy: &mut uy,
        fx: &mut fx,
        fy: &mut fy,
        fluid: None,
    };
    ibm.step(&mut view, &[b]).unwrap();
    let m = ibm.markers();
    for k in 0..m.len() {
        let r = DVec2::new(m.x[k], m.y[k]) - b.centre;
        assert!((r.length() - 6.0).abs() < 1e-12);
        let expect = b.velocity + b.angular_velocity * r.perp() + b.growth_rate * r / 6.0;
        assert!((DVec2::new(m.vx[k], m.vy[k]) - expect).length() < 1e-15);
        assert!((m.ds[k] - std::f64::consts::TAU * 6.0 / 20.0).abs() < 1e-14);
    }
}
