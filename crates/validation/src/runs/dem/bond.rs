//! Runs on bonds: one bond opened in tension and one sheared to breakage (displacement
//! control), and a cantilever of bonded disks.

use super::QUARTZ;
use ebullition_dem::bond::{BondLaw, BreakMode, Softening};
use ebullition_dem::error::DemError;
use ebullition_dem::force::Loads;
use ebullition_dem::particles::Particles;
use ebullition_dem::system::{BondCreation, Dem, DemConfig, Domain, TimeStep};
use glam::DVec2;

/// One bond opened under displacement control.
#[derive(Clone, Debug)]
pub struct BondPull {
    /// Largest |F − F_law| / F_bn over the loading–unloading–reloading path.
    pub max_force_error: f64,
    /// Largest tensile force seen (N).
    pub peak_force_n: f64,
    /// Work of a monotonic opening to breakage (J), trapezoidal along the path.
    pub work_j: f64,
    /// ½ F_bn |δ₂| (J).
    pub work_exact_j: f64,
    /// Largest |F| after breakage (N).
    pub force_after_break_n: f64,
    /// The bond broke in tension.
    pub broke_in_tension: bool,
    /// (δ, F) samples of the cyclic path.
    pub samples: Vec<(f64, f64)>,
}

/// The strain-softening law used by the bond cases: the paper's 5 N / 2.5 N, K_n^b = 5e6 N/m,
/// k_sf = 2.5e6 N/m (so δ₂ = 3 δ₁).
pub fn test_bond_law() -> BondLaw {
    BondLaw {
        normal_stiffness_n_per_m: 5e6,
        tangential_stiffness_n_per_m: 1e5,
        tensile_strength_n: 5.0,
        shear_strength_n: 2.5,
        softening: Softening::Linear {
            stiffness_n_per_m: 2.5e6,
        },
        friction: 0.5,
        width_factor: 1.0,
        damping_ratio: 0.0,
    }
}

fn two_fixed_bonded(law: BondLaw) -> Result<Dem, DemError> {
    let r = 1e-3;
    let mut p = Particles::new(1.0);
    p.push_disk(DVec2::new(-r, 0.0), r, QUARTZ);
    p.push_disk(DVec2::new(r, 0.0), r, QUARTZ);
    p.fixed = vec![true, true];
    let mut config = DemConfig::new(Domain::new(DVec2::splat(-0.01), DVec2::splat(0.01)));
    config.bond = Some(law);
    // Displacement control: no dashpot, so forces are pure functions of the positions.
    config.contact.restitution = 1.0;
    config.time_step = TimeStep::Fixed { dt_s: 1e-6 };
    Dem::new(
        config,
        p,
        Vec::new(),
        BondCreation::Explicit {
            pairs: vec![(0, 1)],
        },
    )
}

/// Moves disk 1 (fixed, kinematic) to `target` in one step.
fn move_to(dem: &mut Dem, target: DVec2) -> Result<(), DemError> {
    let dt = dem.dt_s();
    let x = dem.particles().position[1];
    dem.particles_mut().velocity[1] = (target - x) / dt;
    dem.step(&mut ())?;
    dem.particles_mut().velocity[1] = DVec2::ZERO;
    Ok(())
}

/// A piecewise-linear path through `knots`, `per_segment` samples per segment.
fn path(knots: &[f64], per_segment: usize) -> Vec<f64> {
    let mut out = vec![knots[0]];
    for w in knots.windows(2) {
        for k in 1..=per_segment {
            out.push(w[0] + (w[1] - w[0]) * k as f64 / per_segment as f64);
        }
    }
    out
}

/// Runs the bond-pull case: a monotonic opening to past δ₂ (work), and a cyclic path 0 → inside
/// the softening branch → back into compression → past δ₂ (the law, secant unloading, zero
/// after breakage), `per_segment` samples per straight piece.
pub fn bond_pull(per_segment: usize) -> Result<BondPull, DemError> {
    let law = test_bond_law();
    let (d1, d2) = (law.peak_overlap(), law.breaking_overlap());
    let r = 1e-3;
    let place = |delta: f64| DVec2::new(r - delta, 0.0);
    // The reference law written out independently of BondLaw::normal_force.
    let k = law.normal_stiffness_n_per_m;
    let ksf = match law.softening {
        Softening::Linear { stiffness_n_per_m } => stiffness_n_per_m,
        Softening::Brittle => f64::INFINITY,
    };
    let fbn = law.tensile_strength_n;
    let envelope = |d: f64| {
        if d >= d1 {
            k * d
        } else {
            -fbn + ksf * (d1 - d)
        }
    };

    // 1. Monotonic opening: work to break.
    let mut dem = two_fixed_bonded(law)?;
    let mono = path(&[0.0, d1, d2, 1.2 * d2], per_segment);
    let mut work = 0.0;
    let mut prev = (0.0, 0.0);
    let mut after = 0.0f64;
    for &d in &mono[1..] {
        move_to(&mut dem, place(d))?;
        let f = if dem.bonds()[0].broken {
            0.0
        } else {
            dem.bonds()[0].normal_force_n
        };
        let x = &dem.particles().position;
        let delta = 2.0 * r - (x[1] - x[0]).length();
        work += 0.5 * (f + prev.1) * (delta - prev.0);
        if dem.bonds()[0].broken {
            after = after.max(dem.forces()[1].length());
        }
        prev = (delta, f);
    }
    let broke_in_tension =
        dem.breakages().len() == 1 && dem.breakages()[0].mode == BreakMode::Tension;

    // 2. Cyclic path: load into softening, unload past zero into compression, reload to break.
    let mut dem = two_fixed_bonded(law)?;
    let d_mid = 0.5 * (d1 + d2);
    let cyc = path(&[0.0, d_mid, -0.5 * d1, 0.5 * d_mid, 1.1 * d2], per_segment);
    let mut dmin: f64 = 0.0;
    let mut broken_ref = false;
    let mut worst = 0.0f64;
    let mut peak = 0.0f64;
    let mut samples = Vec::with_capacity(cyc.len());
    for &d in &cyc[1..] {
        move_to(&mut dem, place(d))?;
        let x = &dem.particles().position;
        let delta = 2.0 * r - (x[1] - x[0]).length();
        let broken = dem.bonds()[0].broken;
        let f = if broken {
            0.0
        } else {
            dem.bonds()[0].normal_force_n
        };
        let reference = if broken_ref || delta <= d2 {
            broken_ref = true;
            0.0
        } else if delta >= 0.0 {
            k * delta
        } else {
            dmin = dmin.min(delta);
            if dmin >= d1 {
                k * delta
            } else {
                envelope(dmin) * delta / dmin
            }
        };
        worst = worst.max((f - reference).abs() / fbn);
        peak = peak.max(-f);
        samples.push((delta, f));
        if broken {
            after = after.max(dem.forces()[1].length());
        }
    }
    Ok(BondPull {
        max_force_error: worst,
        peak_force_n: peak,
        work_j: work,
        work_exact_j: 0.5 * fbn * d2.abs(),
        force_after_break_n: after,
        broke_in_tension,
        samples,
    })
}

/// One bond sheared to breakage, then pressed back into contact.
#[derive(Clone, Copy, Debug)]
pub struct BondShear {
    /// Largest tangential bond force before breakage (N).
    pub peak_shear_n: f64,
    /// The threshold F_bt + μ max(F_n, 0) at breakage (N).
    pub strength_n: f64,
    /// The step's resolution in force, K_t^b × slip increment (N).
    pub resolution_n: f64,
    /// Breakages recorded (should be 1, in shear).
    pub breakages: usize,
    /// The breakage was in shear.
    pub sheared: bool,
    /// After re-compression: the bond is still broken.
    pub stays_broken: bool,
    /// After re-compression: the normal force equals the unbonded k_n δ (relative error).
    pub contact_normal_error: f64,
    /// After re-compression: |F_t| ≤ μ F_n holds.
    pub coulomb_holds: bool,
    /// After re-compression: samples (of 200) in which the pair touched and pushed.
    pub contact_samples: usize,
}

/// Shears a bond (K_t^b = 1e5 N/m, F_bt = 2.5 N) by moving disk 1 sideways in
/// `steps_to_break`·1.5 steps past the expected breaking slip, then presses the pair back
/// into contact and slides it.
pub fn bond_shear(steps_to_break: usize) -> Result<BondShear, DemError> {
    let law = test_bond_law();
    let r = 1e-3;
    let mut dem = two_fixed_bonded(law)?;
    let slip_break = law.shear_strength_n / law.tangential_stiffness_n_per_m;
    let ds = slip_break / steps_to_break as f64;
    let mut peak = 0.0f64;
    let mut strength = law.shear_strength_n;
    for k in 1..=(steps_to_break * 3 / 2) {
        move_to(&mut dem, DVec2::new(r, k as f64 * ds))?;
        let b = dem.bonds()[0];
        if !b.broken {
            peak = peak.max(b.tangential_force_n.abs());
            strength = law.shear_strength_n + law.friction * b.normal_force_n.max(0.0);
        }
    }
    let n_break = dem.breakages().len();
    let sheared = n_break == 1 && dem.breakages()[0].mode == BreakMode::Shear;
    // Press back into contact (overlap 1e-7 m) and slide along the circle of contact: an
    // ordinary frictional contact.
    let overlap = 1e-7;
    let y_end = 1.5 * steps_to_break as f64 * ds;
    let on_circle = |y: f64| DVec2::new(((2.0 * r - overlap).powi(2) - y * y).sqrt() - r, y);
    move_to(&mut dem, on_circle(y_end))?;
    let mut coulomb = true;
    let mut normal_err = 0.0f64;
    let mut touching = 0;
    let contact = dem.config().contact;
    for k in 1..=200 {
        move_to(&mut dem, on_circle(y_end - k as f64 * 1e-8))?;
        let f = dem.forces()[0];
        let x = &dem.particles().position;
        let n = (x[1] - x[0]).normalize();
        let delta = 2.0 * r - (x[1] - x[0]).length();
        let fn_ = -f.dot(n);
        let ft = f.dot(n.perp()).abs();
        if delta > 0.0 && fn_ > 0.0 {
            touching += 1;
        }
        normal_err = normal_err
            .max((fn_ - contact.normal_stiffness_n_per_m * delta).abs() / fn_.abs().max(1e-300));
        coulomb &= ft <= contact.friction * fn_ * (1.0 + 1e-12);
    }
    Ok(BondShear {
        peak_shear_n: peak,
        strength_n: strength,
        resolution_n: law.tangential_stiffness_n_per_m * ds,
        breakages: n_break,
        sheared,
        stays_broken: dem.bonds()[0].broken && dem.breakages().len() == n_break,
        contact_normal_error: normal_err,
        coulomb_holds: coulomb,
        contact_samples: touching,
    })
}

/// A cantilever of bonded disks with a tip load.
#[derive(Clone, Copy, Debug)]
pub struct Cantilever {
    /// Measured tip deflection (m).
    pub deflection_m: f64,
    /// Beam theory: P L³/(3 EI) + P L/(G A) with EI = 2R k_r, GA = 2R K_t^b, L = 2R(N − 1).
    pub beam_theory_m: f64,
    /// The bending part P L³/(3 EI) (m).
    pub bending_m: f64,
    /// The shear part P L/(GA) (m).
    pub shear_m: f64,
    /// Disks in the chain.
    pub disks: usize,
    /// Kinetic energy left at the end relative to the elastic energy.
    pub residual_kinetic_ratio: f64,
}

/// A straight chain of `disks` bonded disks (R = 1 mm), disk 0 clamped (fixed, no rotation),
/// tip load P = 0.02 N on the last disk, settled with global damping; see the crate docs for
/// the equivalent bending stiffness.
pub fn cantilever(disks: usize) -> Result<Cantilever, DemError> {
    let r = 1e-3;
    let mut p = Particles::new(1.0);
    for k in 0..disks {
        p.push_disk(DVec2::new(2.0 * r * k as f64, 0.0), r, QUARTZ);
    }
    p.fixed[0] = true;
    let law = BondLaw {
        normal_stiffness_n_per_m: 5e6,
        tangential_stiffness_n_per_m: 1e6,
        tensile_strength_n: 1e3,
        shear_strength_n: 1e3,
        softening: Softening::Brittle,
        friction: 0.5,
        width_factor: 1.0,
        damping_ratio: 0.0,
    };
    let n_b = (disks - 1) as f64;
    let len = 2.0 * r * n_b;
    let kr = law.rotational_stiffness(r, r);
    let ei = 2.0 * r * kr;
    let ga = 2.0 * r * law.tangential_stiffness_n_per_m;
    let load = 0.02;
    let bending = load * len.powi(3) / (3.0 * ei);
    let shear = load * len / ga;
    // Lowest bending frequency of a clamped–free beam: ω₁ = 1.875² √(EI/(μ L⁴)).
    let mu_line = p.mass[1] / (2.0 * r);
    let omega1 = 1.875f64.powi(2) * (ei / (mu_line * len.powi(4))).sqrt();
    let mut config = DemConfig::new(Domain::new(
        DVec2::new(-0.01, -0.02),
        DVec2::new(len + 0.01, 0.02),
    ));
    config.bond = Some(law);
    config.global_damping_per_s = omega1; // ζ ≈ 0.5 on the first mode
    let pairs = (0..disks - 1).map(|k| (k, k + 1)).collect();
    let mut dem = Dem::new(config, p, Vec::new(), BondCreation::Explicit { pairs })?;
    let mut tip = Loads::new(disks);
    tip.add(disks - 1, DVec2::new(0.0, -load), 0.0);
    // 40 e-folding times of the first mode (ζ ω₁ = ω₁/2).
    let t_end = 80.0 / omega1;
    while dem.time_s() < t_end {
        dem.step(&mut tip)?;
    }
    let ke = dem.particles().kinetic_energy();
    let pe = dem.elastic_energy();
    Ok(Cantilever {
        deflection_m: -dem.particles().position[disks - 1].y,
        beam_theory_m: bending + shear,
        bending_m: bending,
        shear_m: shear,
        disks,
        residual_kinetic_ratio: ke / pe,
    })
}
