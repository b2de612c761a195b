//! Invariants of the coupled step.

use ebullition_coupling::*;
use ebullition_ibm::{DeltaKernel, Forcing, IbmConfig};
use ebullition_lbm::{Lattice, LatticeConfig};
use glam::DVec2;

/// In a periodic box the fluid's momentum changes by exactly minus the impulse the markers give
/// the body, step by step (Newton's third law through the force field).
#[test]
fn impulse_to_the_fluid_is_minus_the_impulse_to_the_body() {
    for forcing in [
        Forcing::Passes { passes: 3 },
        Forcing::Implicit {
            tolerance: 1e-6,
            reference_speed: 0.02,
            max_iterations: 200,
        },
    ] {
        let mut lattice = Lattice::new(LatticeConfig::new(40, 40, 0.7)).unwrap();
        let motion = Motion::Prescribed {
            velocity: DVec2::new(0.02, -0.01),
            angular_velocity: 1e-3,
        };
        let mut bodies = RigidDisks::new(vec![
            RigidDisk::new(DVec2::new(20.3, 19.6), 6.0, 1.0).with_motion(motion),
        ]);
        let config = IbmConfig {
            kernel: DeltaKernel::Roma3,
            forcing,
            thickness_lattice: 1.0,
        };
        let mut coupled =
            ImmersedStep::new(config, InternalFluidTerm::Included, 1.0, &lattice, &bodies).unwrap();
        let p0 = lattice.total_momentum();
        let mut impulse = DVec2::ZERO;
        let mut last = DVec2::ZERO;
        for _ in 0..50 {
            coupled.step(&mut lattice, &mut bodies).unwrap();
            last = bodies.disks[0].last_load.hydro.force;
            impulse += last;
        }
        // total_momentum adds half of the force field still in place (−last / 2).
        let p1 = lattice.total_momentum();
        let fluid = DVec2::new(p1[0] - p0[0], p1[1] - p0[1]) + 0.5 * last;
        // Round-off of 1600 cells × 50 steps on momenta of order 1e-1.
        assert!(
            (fluid + impulse).length() < 1e-10 * impulse.length().max(1e-3),
            "{forcing:?}: fluid {fluid:?} body {impulse:?}"
        );
        assert!(impulse.length() > 0.0);
    }
}

/// A scene without bodies costs nothing but the fluid step: the empty body set is accepted.
#[test]
fn empty_body_set_steps_the_fluid() {
    let mut lattice = Lattice::new(LatticeConfig::new(16, 16, 0.8)).unwrap();
    lattice.initialise_uniform(1.0, [0.01, 0.0]);
    let mut coupled = ImmersedStep::new(
        IbmConfig::default(),
        InternalFluidTerm::Included,
        1.0,
        &lattice,
        &(),
    )
    .unwrap();
    let r = coupled.step(&mut lattice, &mut ()).unwrap();
    assert_eq!(r.max_slip, 0.0);
    assert_eq!(lattice.step_count(), 1);
    let p = lattice.total_momentum();
    assert!((p[0] - 0.01 * 256.0).abs() < 1e-12);
}

/// A disk placed outside the lattice is refused, naming the body.
#[test]
fn body_outside_the_lattice_is_named() {
    let lattice =
        Lattice::new(LatticeConfig::new(16, 16, 0.8).with_edges(ebullition_lbm::Edges::closed()))
            .unwrap();
    let bodies = RigidDisks::new(vec![
        RigidDisk::new(DVec2::new(8.0, 8.0), 3.0, 1.0),
        RigidDisk::new(DVec2::new(30.0, 8.0), 3.0, 1.0),
    ]);
    let err = ImmersedStep::new(
        IbmConfig::default(),
        InternalFluidTerm::Included,
        1.0,
        &lattice,
        &bodies,
    )
    .unwrap_err();
    assert!(err.to_string().contains("body 1"), "{err}");
}
