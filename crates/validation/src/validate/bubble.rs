//! Validation cases of the `ebullition-bubble` crate. The set-ups live in
//! `crate::runs::bubble`; this module only compares their results with the references.

use super::{Case, Check, ErrorKind, Mode};
use crate::runs::bubble::{
    DetachmentSetup, capillary_curve, contact_momentum, free_rise, growth_along_path,
};
use ebullition_bubble::{CapillaryConfig, HydrostaticConfig, LinearContact, Volume};

/// A few units in the last place: the bound for a result that takes a handful of rounded
/// operations (a product, a square or cube root, a division).
const FEW_ULPS: f64 = 4.0 * f64::EPSILON;

/// The `bubble/*` cases.
pub(crate) fn cases() -> Vec<Case> {
    vec![
        Case {
            id: "bubble/growth-2d",
            summary: "a disk moved along a path: R = R0 (P0/P)^(1/2) and P V constant",
            run: |mode| growth(mode, Volume::default()),
        },
        Case {
            id: "bubble/growth-3d",
            summary: "a sphere moved along a path: R = R0 (P0/P)^(1/3) and P V constant",
            run: |mode| growth(mode, Volume::Sphere),
        },
        Case {
            id: "bubble/capillary-max",
            summary: "F_C(phi) is zero at 0 and theta, largest at theta/2 with 2 R_p T_s sin^2(theta/2) (x pi in 3D)",
            run: capillary_max,
        },
        Case {
            id: "bubble/detachment",
            summary: "a bubble on a grain (alpha = 0) detaches when the load exceeds the largest capillary force",
            run: |mode| detachment(mode, 0.0),
        },
        Case {
            id: "bubble/detachment-contact",
            summary: "with alpha k_n > 0 the critical load is max over delta of F_C(phi(delta)) - alpha k_n delta",
            run: |mode| detachment(mode, 1.0),
        },
        Case {
            id: "bubble/contact-momentum",
            summary: "a bubble hitting a free grain: total momentum conserved to round-off",
            run: momentum,
        },
        Case {
            id: "bubble/free-rise",
            summary: "without fluid and added mass a bubble accelerates at g (rho_f/rho_b - 1)",
            run: rise,
        },
    ]
}

fn name(volume: Volume) -> &'static str {
    match volume {
        Volume::Disk { .. } => "2d",
        Volume::Sphere => "3d",
    }
}

fn growth(mode: Mode, volume: Volume) -> anyhow::Result<Vec<Check>> {
    let steps = mode.pick(250, 5000);
    // A 10 m column topped by 1e4 Pa: the pressure changes tenfold, so the radius changes by
    // √10 (2D) or ∛10 (3D) and any error in the law would show.
    let column = HydrostaticConfig {
        top_pressure: 1.0e4,
        top_height: 10.0,
        ..Default::default()
    };
    let strong = growth_along_path(volume, &column, 1e-3, steps)?;
    // The paper's tube at ~1000 m depth: the bubble hardly grows (ΔR/R ≈ 3e-5).
    let tube = growth_along_path(volume, &HydrostaticConfig::default(), 1e-3, steps)?;
    let mut checks = Vec::new();
    for (label, o) in [("column", &strong), ("tube", &tube)] {
        // The radius comes from V = P_ref V_ref / P and one root, the reference from one powf:
        // a few ulps apart; 1e-12 is the round-off bound with ample margin.
        checks.push(
            Check::at_most(
                &format!("{label}_radius_error"),
                o.max_radius_error,
                1e-12,
                ErrorKind::Relative,
            )
            .param("samples", o.samples)
            .param("dimension", name(volume)),
        );
        checks.push(Check::at_most(
            &format!("{label}_pv_error"),
            o.max_pv_error,
            1e-12,
            ErrorKind::Relative,
        ));
        // The radius is recomputed from the reference pair, never accumulated: back at the
        // start it must be the starting radius to the last bit.
        checks.push(Check::at_most(
            &format!("{label}_return_error"),
            o.return_error,
            FEW_ULPS,
            ErrorKind::Relative,
        ));
        checks.push(Check::report(
            &format!("{label}_growth_factor"),
            o.radius_range.1 / o.radius_range.0,
            None,
        ));
    }
    Ok(checks)
}

fn capillary_max(mode: Mode) -> anyhow::Result<Vec<Check>> {
    let n = mode.pick(1000, 100_000);
    let mut checks = Vec::new();
    for volume in [Volume::default(), Volume::Sphere] {
        let d = name(volume);
        let c = capillary_curve(volume, &CapillaryConfig::default(), 1.5e-3, 1e-3, n)?;
        let scale = c.max_formula;
        // sin 0 = 0 and sin(θ − θ) = 0 exactly: zero to round-off of the maximum's scale.
        checks.push(Check::at_most(
            &format!("{d}_force_at_phi_0"),
            c.at_zero / scale,
            FEW_ULPS,
            ErrorKind::Relative,
        ));
        checks.push(Check::at_most(
            &format!("{d}_force_at_phi_theta"),
            c.at_theta / scale,
            FEW_ULPS,
            ErrorKind::Relative,
        ));
        // θ/2 and θ − θ/2 are exact in binary, so F_C(θ/2) is the formula to a few ulps.
        checks.push(Check::relative(
            &format!("{d}_force_at_half_theta"),
            c.at_half,
            c.max_formula,
            FEW_ULPS,
        ));
        checks.push(
            Check::at_most(
                &format!("{d}_grid_max_excess"),
                (c.grid_max - c.max_formula) / c.max_formula,
                FEW_ULPS,
                ErrorKind::Relative,
            )
            .param("grid_points", n + 1),
        );
        // The maximum is quadratic, so its location is found only to about √ε θ ≈ 1e-8 rad.
        checks.push(Check::absolute(
            &format!("{d}_argmax_rad"),
            c.argmax,
            0.5 * CapillaryConfig::default().contact_angle_rad,
            1e-7,
        ));
        // Through the geometry: the distance where φ = θ/2, then φ back from the two circles'
        // intersection; a few rounded operations on lengths ~1e-3 m.
        checks.push(Check::relative(
            &format!("{d}_max_through_geometry"),
            c.through_geometry,
            c.max_formula,
            1e-12,
        ));
    }
    Ok(checks)
}

fn detachment(mode: Mode, normal_stiffness: f64) -> anyhow::Result<Vec<Check>> {
    // The bisection brackets the critical load to rel_tol, and a trial holds only once its
    // residual is below rel_tol/10: the measured load is within ~rel_tol of the truth, well
    // inside the 1e-6.
    let rel_tol = mode.pick(1e-7, 1e-9);
    // α = 0.1 with a soft k_n = 1 N/m puts the largest holding force well inside the contact
    // (the paper's k_n = 5e7 N/m would put it at δ ≈ 1e-19 m, below double precision).
    let contact = LinearContact {
        alpha: if normal_stiffness > 0.0 { 0.1 } else { 0.0 },
        normal_stiffness,
    };
    let mut checks = Vec::new();
    for volume in [Volume::default(), Volume::Sphere] {
        let d = name(volume);
        let o = DetachmentSetup::new(volume, contact, rel_tol).run()?;
        checks.push(
            Check::relative(
                &format!("{d}_critical_load"),
                o.critical_load,
                o.reference,
                1e-6,
            )
            .param("rel_tol", rel_tol)
            .param("trials", o.trials)
            .param("steps", o.steps)
            .param("alpha_k_n", contact.stiffness()),
        );
        checks.push(Check::holds(
            &format!("{d}_every_trial_decided"),
            o.undecided == 0,
        ));
        // The start must be a stable equilibrium: beyond the maximum, below θ.
        checks.push(Check::within(
            &format!("{d}_initial_phi"),
            o.initial_phi,
            o.phi_at_max,
            o.contact_angle,
        ));
        checks.push(Check::report(
            &format!("{d}_phi_at_max"),
            o.phi_at_max,
            None,
        ));
    }
    Ok(checks)
}

fn momentum(mode: Mode) -> anyhow::Result<Vec<Check>> {
    let o = contact_momentum(mode.pick(3000, 30_000))?;
    Ok(vec![
        // Each step changes the two momenta by +F Δt and −F Δt, each rounded once: the drift
        // stays at a few ulps of |p| per contact step; 1e-12 is the bound.
        Check::at_most("momentum_drift", o.max_drift, 1e-12, ErrorKind::Relative)
            .param("steps", o.steps),
        // The grain's force is the bubble's, negated: exactly zero.
        Check::at_most(
            "action_reaction_imbalance",
            o.max_imbalance,
            0.0,
            ErrorKind::Relative,
        ),
        Check::holds("contact_happened", o.max_overlap > 0.0).param("max_overlap_m", o.max_overlap),
    ])
}

fn rise(mode: Mode) -> anyhow::Result<Vec<Check>> {
    let steps = mode.pick(1000, 20_000);
    // The velocity is a sum of n rounded increments: at most ~n ulps off the exact n Δt a.
    let tol = 10.0 * steps as f64 * f64::EPSILON;
    let mut checks = Vec::new();
    for (volume, density) in [
        (Volume::default(), 100.0),
        (Volume::default(), 10.0),
        (Volume::default(), 1.0),
        (Volume::Sphere, 100.0),
    ] {
        let d = name(volume);
        let o = free_rise(volume, density, steps, 1e-5)?;
        let tag = format!("{d}_rho_{density}");
        checks.push(
            Check::relative(&format!("{tag}_acceleration"), o.measured, o.expected, tol)
                .param("steps", steps)
                .param("density_ratio", density / 1000.0),
        );
        checks.push(Check::at_most(
            &format!("{tag}_velocity_error"),
            o.max_velocity_error,
            tol,
            ErrorKind::Relative,
        ));
        checks.push(Check::at_most(
            &format!("{tag}_position_error"),
            o.max_position_error,
            tol,
            ErrorKind::Relative,
        ));
    }
    Ok(checks)
}
