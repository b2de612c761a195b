//! Validation cases of the grains' partially saturated cells (`[coupling] grains = "psm"`).

use super::{Case, Check, Mode};
use crate::runs::psm::{
    Release, SANGANI_ACRIVOS_SQUARE, drag_radius_slope, release_start, square_array_drag,
};
use ebullition_coupling::InternalFluidTerm;
use ebullition_lbm::{Collision, SolidWeighting};

/// The hydrodynamic radius of a boundary drawn by cell fractions is known to half a cell: the
/// accuracy of a first-order boundary, the bound the tolerances below scale from.
const RADIUS_UNCERTAINTY_CELLS: f64 = 0.5;

/// The `psm/*` cases.
pub(crate) fn cases() -> Vec<Case> {
    vec![
        Case {
            id: "psm/permeability-square-array",
            summary: "periodic square array of cylinders, c = 0.1–0.7, two resolutions, TRT τ = 1: F/(μU) against Sangani & Acrivos (1982)",
            run: permeability_square_array,
        },
        Case {
            id: "psm/weighting-tau",
            summary: "B = ε against Noble–Torczynski at τ − ½ = 1e-5 … 1e-1: the released disk's internal-fluid mass and start",
            run: weighting_tau,
        },
        Case {
            id: "psm/release-start",
            summary: "quartz disk released from rest: the internal-fluid term adds back ρ_f V (within 0.5/R); the start against a₀ reported",
            run: release,
        },
    ]
}

/// Each solid fraction at two resolutions against Table 1 of Sangani & Acrivos. The tolerance is
/// what half a cell of hydrodynamic radius moves the drag by, |d ln F/d ln a| × 0.5/a, from the
/// table's own slope (2.1 at c = 0.1, about 40 at c = 0.7, where the gaps are a cell or two),
/// so it tightens as the resolution grows.
fn permeability_square_array(mode: Mode) -> anyhow::Result<Vec<Check>> {
    let (sides, fractions): (&[usize], &[f64]) = match mode {
        Mode::Quick => (&[24, 48], &[0.1, 0.4, 0.7]),
        Mode::Full => (&[40, 80], &[0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]),
    };
    let mut checks = Vec::new();
    for &c in fractions {
        let reference = SANGANI_ACRIVOS_SQUARE
            .iter()
            .find(|&&(ck, _)| (ck - c).abs() < 1e-12)
            .map(|&(_, f)| f)
            .expect("a tabulated fraction");
        for &side in sides {
            let r = square_array_drag(side, c, 1.0, Collision::trt(), SolidWeighting::Fraction)?;
            let tolerance = drag_radius_slope(c).abs() * RADIUS_UNCERTAINTY_CELLS / r.radius_cells;
            checks.push(
                Check::relative("drag_over_mu_u", r.drag, reference, tolerance)
                    .param("solid_fraction", c)
                    .param("side_cells", side as u64)
                    .param("radius_cells", r.radius_cells)
                    .param("tau", 1.0)
                    .param("weighting", SolidWeighting::Fraction.name())
                    .param("steps", r.steps)
                    .param("steady_residual", r.residual),
            );
        }
    }
    // The Noble–Torczynski weight at the finer resolution, reported beside.
    let side = *sides.last().expect("a resolution");
    for &c in fractions {
        let r = square_array_drag(
            side,
            c,
            1.0,
            Collision::trt(),
            SolidWeighting::NobleTorczynski,
        )?;
        let reference = SANGANI_ACRIVOS_SQUARE
            .iter()
            .find(|&&(ck, _)| (ck - c).abs() < 1e-12)
            .map(|&(_, f)| f);
        checks.push(
            Check::report("drag_over_mu_u_noble_torczynski", r.drag, reference)
                .param("solid_fraction", c)
                .param("side_cells", side as u64)
                .param("tau", 1.0),
        );
    }
    Ok(checks)
}

/// The internal-fluid term's mass, and the start against a₀ = (ρ_b − ρ_f) g/(ρ_b + ρ_f).
///
/// The term's mass is the difference of the effective masses W/a with and without it: ρ_f V
/// exactly in theory. The cut cells (a ring of 2πR cells at mean weight ½, 1/R of the covered
/// area) hold fluid that slips, so it is checked to 0.5/R. The start itself (the slope of U(t)
/// over 4–12 sound crossings of R) is reported against a₀: it also carries the lattice's
/// added mass (its effective radius) and the early viscous layer, whose known bounds are not
/// tight enough here to make it a check (at R = 6 it is 13 % low, at R = 12 9 %).
fn release(mode: Mode) -> anyhow::Result<Vec<Check>> {
    let radii: &[f64] = match mode {
        Mode::Quick => &[6.0],
        Mode::Full => &[8.0, 16.0],
    };
    let mut checks = Vec::new();
    for &radius in radii {
        let with = release_start(&Release::new(radius))?;
        let without = release_start(&Release {
            internal_term: InternalFluidTerm::Omitted,
            ..Release::new(radius)
        })?;
        // W/a in units of ρ_f V.
        let mass = with.weight / without.acceleration - with.weight / with.acceleration;
        checks.push(
            Check::relative(
                "internal_term_mass_over_fluid_mass",
                mass,
                1.0,
                0.5 / radius,
            )
            .param("radius_cells", radius)
            .param("tau", 0.503),
        );
        checks.push(
            Check::report("start_acceleration", with.acceleration, Some(with.physical))
                .param("radius_cells", radius)
                .param("viscous_depth", with.viscous_depth)
                .param(
                    "window_steps",
                    format!("{}-{}", with.window.0, with.window.1),
                )
                .param("uncorrected_reference", with.without_internal),
        );
        checks.push(
            Check::report(
                "start_acceleration_without_internal_term",
                without.acceleration,
                Some(with.without_internal),
            )
            .param("radius_cells", radius),
        );
    }
    Ok(checks)
}

/// The weight of the cut cells as τ → ½, on the released quartz disk (R = 6 cells; 8 in full).
/// With B = ε the internal-fluid term's mass (see [`release`]) must stay ρ_f V within 0.5/R at
/// every τ; the Noble–Torczynski weight, which tends to 0 on the cut cells as τ → ½, is reported
/// beside it (at τ − ½ = 1e-5 only the wholly covered cells act: the disk loses about a cell of
/// radius), with both starts against a₀.
fn weighting_tau(mode: Mode) -> anyhow::Result<Vec<Check>> {
    let (radius, offsets): (f64, &[f64]) = match mode {
        Mode::Quick => (6.0, &[1e-5, 1e-3, 1e-1]),
        Mode::Full => (8.0, &[1e-5, 1e-4, 1e-3, 1e-2, 1e-1]),
    };
    let mut checks = Vec::new();
    for &offset in offsets {
        for weighting in [SolidWeighting::Fraction, SolidWeighting::NobleTorczynski] {
            let settings = Release {
                tau: 0.5 + offset,
                weighting,
                ..Release::new(radius)
            };
            let with = release_start(&settings)?;
            let without = release_start(&Release {
                internal_term: InternalFluidTerm::Omitted,
                ..settings
            })?;
            let mass = with.weight / without.acceleration - with.weight / with.acceleration;
            let quantity = format!("internal_term_mass_over_fluid_mass_{}", weighting.name());
            let check = match weighting {
                SolidWeighting::Fraction => Check::relative(&quantity, mass, 1.0, 0.5 / radius),
                _ => Check::report(&quantity, mass, Some(1.0)),
            };
            checks.push(
                check
                    .param("tau_minus_half", offset)
                    .param("radius_cells", radius),
            );
            checks.push(
                Check::report(
                    &format!("start_acceleration_{}", weighting.name()),
                    with.acceleration,
                    Some(with.physical),
                )
                .param("tau_minus_half", offset)
                .param("radius_cells", radius)
                .param("viscous_depth", with.viscous_depth),
            );
        }
    }
    Ok(checks)
}
