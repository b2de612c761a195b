//! The bonds' dashpots (`BondLaw::damping_ratio`): a bonded pair set ringing, in its normal
//! mode or counter-rotating, decays by the damped oscillator's logarithmic decrement, and
//! without dashpots it keeps its amplitude.

use approx::{assert_abs_diff_eq, assert_relative_eq, relative_eq};
use ebullition_dem::{
    BondCreation, BondLaw, ConstantForce, Dem, DemConfig, Domain, Particles, TimeStep,
};
use glam::DVec2;

/// How a bonded pair is set ringing.
#[derive(Clone, Copy)]
enum Mode {
    /// Moving apart along the bond at ±v (m/s): the normal spring rings.
    Normal,
    /// Spinning in opposite senses at ±v/R (rad/s) with no slip at the bond: only the
    /// rotational spring k_r rings.
    CounterRotating,
}

/// Two touching disks, bonded, set ringing in `mode` at speed `v`: the extrema of the ringing
/// coordinate (the overlap, or the relative angle) over three periods, and ω of the mode.
fn ringing_in(mode: Mode, zeta: f64, v: f64) -> (Vec<f64>, f64) {
    let r = 1e-3;
    let mut p = Particles::new(1.0);
    p.push_disk(DVec2::new(-r, 0.0), r, 2650.0);
    p.push_disk(DVec2::new(r, 0.0), r, 2650.0);
    match mode {
        Mode::Normal => {
            p.velocity[0] = DVec2::new(-v, 0.0);
            p.velocity[1] = DVec2::new(v, 0.0);
        }
        Mode::CounterRotating => {
            p.angular_velocity[0] = -v / r;
            p.angular_velocity[1] = v / r;
        }
    }
    let law = BondLaw {
        normal_stiffness_n_per_m: 5e6,
        tensile_strength_n: 1e6, // never breaks here
        shear_strength_n: 1e6,
        damping_ratio: zeta,
        ..BondLaw::default()
    };
    let omega = match mode {
        Mode::Normal => (law.normal_stiffness_n_per_m / (0.5 * p.mass[0])).sqrt(),
        Mode::CounterRotating => (law.rotational_stiffness(r, r) / (0.5 * p.inertia[0])).sqrt(),
    };
    let mut config = DemConfig::new(Domain::new(DVec2::splat(-0.01), DVec2::splat(0.01)));
    config.bond = Some(law);
    config.time_step = TimeStep::Fixed { dt_s: 2e-3 / omega };
    let mut dem = Dem::new(
        config,
        p,
        Vec::new(),
        BondCreation::Explicit {
            pairs: vec![(0, 1)],
        },
    )
    .unwrap();
    let mut none = ConstantForce::default();
    let period = std::f64::consts::TAU / omega;
    let steps = (3.0 * period / dem.dt_s()) as usize;
    let (mut extrema, mut last, mut rising) = (Vec::new(), 0.0f64, true);
    for _ in 0..steps {
        dem.step(&mut none).unwrap();
        let q = dem.particles();
        let x = match mode {
            Mode::Normal => q.position[1].x - q.position[0].x - 2.0 * r,
            Mode::CounterRotating => q.angle[1] - q.angle[0],
        };
        if (x > last) != rising {
            extrema.push(last.abs());
            rising = !rising;
        }
        last = x;
    }
    (extrema, omega)
}

fn ringing(zeta: f64, v: f64) -> (Vec<f64>, f64) {
    ringing_in(Mode::Normal, zeta, v)
}

/// Successive extrema (half a damped period apart) fall by exp(−π ζ/√(1 − ζ²)). The step is
/// 1/3000 of a period: the discrete decrement is exact to well below 1 %.
fn assert_decrement(ext: &[f64], zeta: f64) {
    assert!(ext.len() >= 3, "{ext:?}");
    let expected = (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
    for w in ext.windows(2) {
        let ratio = w[1] / w[0];
        assert!(
            relative_eq!(ratio, expected, max_relative = 0.01),
            "{ratio} vs {expected}: {ext:?}"
        );
    }
}

#[test]
fn a_damped_bond_decays_by_the_logarithmic_decrement() {
    let zeta = 0.1;
    let (ext, _) = ringing(zeta, 1e-3);
    assert_decrement(&ext, zeta);
}

#[test]
fn an_elastic_bond_keeps_its_amplitude() {
    let (ext, omega) = ringing(0.0, 1e-3);
    // Amplitude v/ω of the relative motion 2v: x = (2v/ω) sin ωt.
    let amplitude = 2.0 * 1e-3 / omega;
    assert!(ext.len() >= 3, "{ext:?}");
    for a in &ext {
        assert_relative_eq!(*a, amplitude, max_relative = 1e-3);
    }
}

/// A bond's dashpot lowers the explicit step's limit to 2(√(1 + ζ²) − ζ)/ω (here the bond is
/// the stiffest mode: the contact law is made soft).
#[test]
fn bond_damping_lowers_the_critical_step() {
    let mut p = Particles::new(1.0);
    p.push_disk(DVec2::new(-1e-3, 0.0), 1e-3, 2650.0);
    p.push_disk(DVec2::new(1e-3, 0.0), 1e-3, 2650.0);
    let contact = ebullition_dem::ContactLaw {
        normal_stiffness_n_per_m: 1.0,
        tangential_stiffness_n_per_m: 1.0,
        ..ebullition_dem::ContactLaw::default()
    };
    let bonds = [ebullition_dem::Bond::new(0, 1, 2e-3, 0.0)];
    let at = |zeta: f64| {
        let law = BondLaw {
            damping_ratio: zeta,
            ..BondLaw::default()
        };
        ebullition_dem::critical_step(&p, &contact, false, Some(&law), &bonds).dt_s
    };
    let ratio = at(1.0) / at(0.0);
    let expected = 2f64.sqrt() - 1.0;
    assert_abs_diff_eq!(ratio, expected, epsilon = 1e-12);
}

/// The mode the normal and tangential dashpots cannot see: a pair counter-rotating without
/// slip at the bond rings on k_r alone (silt's grains spun up in it until the fluid diverged,
/// docs/scenarios.md). The rotational dashpot damps it by the same decrement as the normal
/// mode; without dashpots its amplitude holds.
#[test]
fn a_counter_rotating_bonded_pair_decays_by_the_same_decrement() {
    let zeta = 0.1;
    let (ext, _) = ringing_in(Mode::CounterRotating, zeta, 1e-3);
    assert_decrement(&ext, zeta);
    let (ext, omega) = ringing_in(Mode::CounterRotating, 0.0, 1e-3);
    // Relative angle φ = θ₁ − θ₀ starts at rate 2v/R: amplitude 2v/(R ω).
    let amplitude = 2.0 * 1e-3 / (1e-3 * omega);
    assert!(ext.len() >= 3, "{ext:?}");
    for a in &ext {
        assert_relative_eq!(*a, amplitude, max_relative = 1e-3);
    }
}
