//! The fused moments read against the separate pass.

use super::*;
use crate::scene::*;

/// `sand-fast` shrunk to 80 × 80 cells and 12 grains with the bubble driven up (the
/// values of crates/coupling/tests/common), or the two free bubbles of `tube-fast` in a
/// box of 60 × 90 cells (the implicit added mass and its correction, MRT).
fn scene(sand: bool) -> Scene {
    let h = 2.0e-4;
    let (w, hgt) = if sand { (80.0, 80.0) } else { (60.0, 90.0) };
    let lattice = LatticeSection {
        spacing: h,
        dt: 4.0e-5,
        tau: 0.503,
        collision: if sand { Operator::Trt } else { Operator::Mrt },
        trt_magic: 0.1875,
        tau_minus_max: if sand { 10.0 } else { 1.0 },
        mrt_bulk_rate: 1.0,
        gravity_in_fluid: false,
        mach_limit: 0.3,
        streaming: Default::default(),
        storage: Default::default(),
    };
    let bubble = |x: f64, y: f64, radius: f64, drive: DriveKind, v: f64| BubbleEntry {
        x,
        y,
        radius,
        density: 100.0,
        drive,
        drive_value: v,
        drive_ramp: 0.0,
    };
    let mut s = Scene {
        name: "fused-moments".into(),
        description: String::new(),
        domain: Domain {
            width: w * h,
            height: hgt * h,
            thickness: 1.0,
            x_edges: EdgePair::Wall,
            y_edges: EdgePair::Wall,
            inflow: None,
            outflow: None,
        },
        fluid: Fluid::default(),
        environment: Environment::default(),
        lattice: Some(lattice),
        ibm: Ibm::default(),
        coupling: Coupling::default(),
        dem: None,
        grain: vec![],
        packing: None,
        bonds: None,
        capillary: Capillary::default(),
        bubble: vec![],
        run: Run {
            end_time: 1.0,
            output_interval: 100,
            snapshot_times: vec![],
            dt: None,
        },
        output: Default::default(),
    };
    if sand {
        s.ibm.hydraulic_radius_factor = 0.65;
        s.dem = Some(Dem {
            density: 2650.0,
            normal_stiffness: 5.0e7,
            tangential_stiffness: 2.0e5,
            friction: 0.5,
            restitution: 0.5,
            global_damping: 0.0,
            safety_factor: 0.1,
            substepping: true,
        });
        s.packing = Some(Packing {
            seed: 2023,
            count: 12,
            radius_min: 1.5e-3,
            radius_max: 2.5e-3,
            region: None,
            gap: 0.01,
            settle: Default::default(),
        });
        s.bubble = vec![bubble(
            0.5 * w * h,
            0.25 * hgt * h,
            1.5e-3,
            DriveKind::VerticalVelocity,
            0.05,
        )];
    } else {
        s.capillary.contact_reduction = 0.1;
        s.bubble = vec![
            bubble(w * h / 3.0, 0.006, 0.001, DriveKind::None, 0.0),
            bubble(2.0 * w * h / 3.0, 0.006, 0.001, DriveKind::None, 0.0),
        ];
    }
    s
}

/// The moments read inside the collide-and-stream (`FluidPhase::stream_with_moments`) are
/// those the separate pass reads after clearing the force field: the same states bit for
/// bit, over 60 steps (the 50th reads the whole lattice afresh), and the same moments in the
/// buffers on the rows the bodies read.
#[test]
fn moments_read_inside_the_step_give_the_same_states() {
    for sand in [true, false] {
        let s = scene(sand);
        let mut fused = Simulation::from_scene(&s).unwrap();
        let mut separate = fused.clone();
        for step in 0..60 {
            let a = fused.step();
            separate.moments_ready = false;
            let b = separate.step();
            assert_eq!(
                format!("{a:?}"),
                format!("{b:?}"),
                "sand {sand}, step {step}"
            );
            a.unwrap();
            assert_eq!(
                fused.state_hash(),
                separate.state_hash(),
                "sand {sand}, step {step}"
            );
        }
        // One more force read each way, then the buffers on the rows read.
        let k = fused.kinematics.clone();
        let ready = fused.moments_ready;
        assert!(ready, "the last step read the moments inside the stream");
        let (a, b) = (
            fused.fluid.as_mut().unwrap(),
            separate.fluid.as_mut().unwrap(),
        );
        a.force_with(&k, true).unwrap();
        b.force_with(&k, false).unwrap();
        let rows = a.immersed.as_ref().unwrap().rows.clone();
        let nx = a.lattice.nx();
        for r in rows {
            for c in r.start * nx..r.end * nx {
                let (x, y) = (&a.buffers, &b.buffers);
                assert_eq!(x.rho[c].to_bits(), y.rho[c].to_bits(), "rho {c}");
                assert_eq!(x.ux[c].to_bits(), y.ux[c].to_bits(), "ux {c}");
                assert_eq!(x.uy[c].to_bits(), y.uy[c].to_bits(), "uy {c}");
            }
        }
    }
}
