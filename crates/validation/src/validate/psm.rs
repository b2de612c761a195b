//! Validation cases of the grains' partially saturated cells (`[coupling] grains = "psm"`).

use super::{Case, Check, ErrorKind, Mode};
use crate::runs::coupled::schafer_turek::{
    DRAG_MAX_BAND_2D2, DRAG_REFERENCE, LIFT_MAX_BAND_2D2, LIFT_REFERENCE, STROUHAL_BAND_2D2,
    SchaferTurek, schafer_turek_2d1, schafer_turek_2d2,
};
use crate::runs::coupled::settling_disk::{
    SettlingDisk, TERMINAL_REYNOLDS_REFERENCE, settling_disk,
};
use crate::runs::psm::{
    Release, SANGANI_ACRIVOS_SQUARE, drag_radius_slope, lubrication, random_bed, release_start,
    square_array_drag,
};
use ebullition_coupling::InternalFluidTerm;
use ebullition_coupling::scene::GrainCoupling;
use ebullition_ibm::{DeltaKernel, Forcing};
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
            id: "psm/schafer-turek-2d1",
            summary: "Schäfer–Turek 2D-1 (Re = 20) with the cylinder on partially saturated cells: c_D within half a cell of radius of 5.5795",
            run: schafer_turek,
        },
        Case {
            id: "psm/schafer-turek-2d2",
            summary: "Schäfer–Turek 2D-2 (Re = 100, shedding) on partially saturated cells: c_D,max, c_L,max and St against the benchmark's bands, within half a cell of radius",
            run: schafer_turek_2d2_case,
        },
        Case {
            id: "psm/settling-disk",
            summary: "disk settling in a channel on partially saturated cells: ρ_s U d/μ against 17.3, and its observed order over d = 10, 20, 40 (full)",
            run: settling,
        },
        Case {
            id: "psm/lubrication",
            summary: "two disks closing at Re ≪ 1: the force against (3π/2) μU (R/δ)^{3/2} (reported), finite and bounded through contact and overlap",
            run: lubrication_case,
        },
        Case {
            id: "psm/random-bed-permeability",
            summary: "a random bed at κ from the throat rule: K against the same bed at twice the resolution (within half a cell of radius); Kozeny–Carman as a plausibility check",
            run: random_bed_case,
        },
        Case {
            id: "psm/release-start",
            summary: "quartz disk released from rest: the internal-fluid term adds back ρ_f V (within 0.5/R); the start converges to a₀ (within the grid convergence index at R, 2R, 4R)",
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
/// over 4–12 sound crossings of R) also carries the lattice's added mass (its effective radius)
/// and the early viscous layer, whose known bounds are not tight enough to give a tolerance at
/// one radius (at R = 6 it is 13 % low). At three radii R, 2R, 4R it is checked by its own
/// convergence: the errors must fall monotonically, and a₀ must lie within the finest radius's
/// grid convergence index (Roache: 1.25 |a₄ − a₂|/((2^p − 1) |a₄|), p the observed order).
fn release(_mode: Mode) -> anyhow::Result<Vec<Check>> {
    // Both forms: R = 6 is not yet in the asymptotic range (p = 0.84 from 6, 12, 24 against
    // 0.51 from 8, 16, 32, where a₀ then lies 5.6 % from the R = 24 start against an index of
    // 4.6 %), and R = 32 costs about a second.
    let radii = [8.0, 16.0, 32.0];
    let mut checks = Vec::new();
    let mut starts = Vec::new();
    let mut a0 = f64::NAN;
    for radius in radii {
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
        starts.push(with.acceleration);
        a0 = with.physical;
    }
    checks.push(start_convergence(
        radii,
        [starts[0], starts[1], starts[2]],
        a0,
    ));
    Ok(checks)
}

/// The start `a` at radii R, 2R, 4R against `a0`: passes when the changes keep one sign and
/// shrink (a convergent sequence, p > 0) and a₀ lies within the finest radius's grid
/// convergence index (safety factor 1.25). Reports the observed order, the
/// Richardson-extrapolated start and the index.
fn start_convergence(radii: [f64; 3], a: [f64; 3], a0: f64) -> Check {
    let (d1, d2) = (a[1] - a[0], a[2] - a[1]);
    let convergent = d1 * d2 > 0.0 && d2.abs() < d1.abs();
    let order = (d1 / d2).ln() / 2f64.ln();
    let factor = 2f64.powf(order) - 1.0;
    let extrapolated = a[2] + d2 / factor;
    let gci = 1.25 * d2.abs() / (factor * a[2].abs());
    let check = if convergent {
        Check::relative("start_acceleration_within_gci", a[2], a0, gci)
    } else {
        Check::relative("start_acceleration_within_gci", a[2], a0, 0.0).with_pass(false)
    };
    check
        .param(
            "radii_cells",
            format!("{}, {}, {}", radii[0], radii[1], radii[2]),
        )
        .param("observed_order", if convergent { order } else { f64::NAN })
        .param(
            "extrapolated",
            if convergent { extrapolated } else { f64::NAN },
        )
        .param("extrapolated_over_a0", extrapolated / a0)
        .param("gci", gci)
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

/// Schäfer–Turek 2D-1 with the fixed cylinder on partially saturated cells (B = ε, TRT). The
/// tolerance is what half a cell of radius moves c_D by, measured: c_D again with the disk's
/// radius 0.5 cells smaller gives the slope. The lift is checked in the window the immersed
/// boundary's case uses at D = 40 (0.008–0.013, around the benchmark's 0.0104–0.0110), and
/// reported at D = 20.
fn schafer_turek(mode: Mode) -> anyhow::Result<Vec<Check>> {
    let run = |d: usize, shift: f64| {
        schafer_turek_2d1(&SchaferTurek {
            diameter_cells: d,
            // Not used on partially saturated cells.
            kernel: DeltaKernel::Roma3,
            forcing: Forcing::Passes { passes: 3 },
            marker_radius_shift: shift,
            max_convective_times: 60.0,
            steady_tolerance: mode.pick(1e-3, 1e-4),
            coupling: GrainCoupling::Psm,
        })
    };
    let diameters: &[usize] = match mode {
        Mode::Quick => &[20],
        Mode::Full => &[20, 40],
    };
    let mut checks = Vec::new();
    let nominal20 = run(20, 0.0)?;
    let shifted = run(20, -RADIUS_UNCERTAINTY_CELLS)?;
    // dc_D per cell of radius, at D = 20; the slope scales as 1/D.
    let slope20 = (nominal20.drag - shifted.drag) / RADIUS_UNCERTAINTY_CELLS;
    for &d in diameters {
        let r = if d == 20 {
            nominal20.clone()
        } else {
            run(d, 0.0)?
        };
        let slope = slope20 * 20.0 / d as f64;
        let tolerance = (slope * RADIUS_UNCERTAINTY_CELLS / DRAG_REFERENCE).abs();
        checks.push(
            Check::relative("drag_coefficient", r.drag, DRAG_REFERENCE, tolerance)
                .param("diameter_cells", d as u64)
                .param("steps", r.steps)
                .param("tau", r.tau)
                .param("drag_per_cell_of_radius", slope),
        );
        let lift = if d >= 40 {
            Check::within("lift_coefficient", r.lift, 0.008, 0.013)
        } else {
            Check::report("lift_coefficient", r.lift, Some(LIFT_REFERENCE))
        };
        checks.push(lift.param("diameter_cells", d as u64));
    }
    Ok(checks)
}

/// The settling disk of `ibm/settling-disk` (ρ_s/ρ_f = 1.25, Re ≈ 17) with the disk on
/// partially saturated cells at its contact radius (no calibration), over 0.8 s (the speed
/// peaks at 0.51 s). The tolerance on ρ_s U d/μ is the published spread (17.15–17.45, ±0.9 %)
/// plus the first-order δ/d of a boundary known to a cell of diameter. The observed order
/// p = log₂ |Re₁₀ − Re₂₀| / |Re₂₀ − Re₄₀| (full) must be at least 1.
fn settling(mode: Mode) -> anyhow::Result<Vec<Check>> {
    let diameters: &[usize] = match mode {
        Mode::Quick => &[10, 20],
        Mode::Full => &[10, 20, 40],
    };
    let mut checks = Vec::new();
    let mut re = Vec::new();
    for &d in diameters {
        let r = settling_disk(&SettlingDisk {
            diameter_cells: d,
            terminal_speed_lattice: 0.04,
            // Not used on partially saturated cells.
            kernel: DeltaKernel::Roma3,
            forcing: Forcing::Passes { passes: 3 },
            marker_retraction: 0.0,
            coupling: GrainCoupling::Psm,
            duration_s: 0.8,
        })?;
        let tolerance = 0.009 + 1.0 / d as f64;
        checks.push(
            Check::relative(
                "terminal_reynolds_particle",
                r.terminal_reynolds_particle,
                TERMINAL_REYNOLDS_REFERENCE,
                tolerance,
            )
            .param("diameter_cells", d as u64)
            .param("tau", r.tau)
            .param("steps", r.steps)
            .param("time_of_max_s", r.time_of_max_s),
        );
        re.push(r.terminal_reynolds_particle);
    }
    if let [a, b, c] = re[..] {
        let order = ((a - b).abs() / (b - c).abs()).log2();
        checks.push(
            Check::holds("observed_order_at_least_1", order >= 1.0)
                .param("observed_order", order)
                .param("reynolds_10_20_40", format!("{a:.4}, {b:.4}, {c:.4}")),
        );
    }
    Ok(checks)
}

/// Two equal disks closing along their line of centres in Stokes flow (R = 8 cells quick, 16 full),
/// against lubrication theory F = (3π/2) μ U (R/δ)^{3/2} (Jeffrey & Onishi 1981). At these
/// resolutions the gap's lubrication region (√(R δ) long, δ thick) holds a few cells, so the
/// lattice does not resolve the δ^{−3/2} growth: the ratio F/F_lub is reported at gaps of
/// R/2, 4, 2, 1 and ½ cells, with the gap where the force crosses the law (above it the outer
/// drag adds to it, below it the lattice departs from it). Checked: as the gap closes from R/2 to an overlap of a cell the force grows
/// monotonically, and it stays finite and below the law's value at half a cell at every step
/// after the start (no blow-up where contact forces take over).
fn lubrication_case(mode: Mode) -> anyhow::Result<Vec<Check>> {
    let radius = mode.pick(8.0, 16.0);
    let speed = 2e-4;
    let r = lubrication(radius, speed, 1.0)?;
    let law = |gap: f64| 1.5 * std::f64::consts::PI * (radius / gap).powf(1.5);
    let mut checks = Vec::new();
    let closing: Vec<(f64, f64)> = r
        .samples
        .iter()
        .copied()
        .filter(|&(gap, _)| gap <= 0.5 * radius)
        .collect();
    let grows = closing.windows(2).all(|w| w[1].1 >= w[0].1);
    checks.push(
        Check::holds("force_grows_as_the_gap_closes", grows)
            .param("radius_cells", radius)
            .param("samples", closing.len() as u64),
    );
    let bound = law(0.5);
    checks.push(
        Check::at_most(
            "largest_force_over_mu_u_after_the_start",
            r.largest_after_start,
            bound,
            ErrorKind::Absolute,
        )
        .param("radius_cells", radius)
        .param("bound", "the law at a gap of half a cell"),
    );
    let at = |gap: f64| {
        r.samples
            .iter()
            .min_by(|a, b| (a.0 - gap).abs().total_cmp(&(b.0 - gap).abs()))
            .map(|&(g, f)| (g, f / law(g)))
    };
    let mut gaps = vec![0.5 * radius, 4.0, 2.0, 1.0, 0.5];
    gaps.dedup();
    for gap in gaps {
        if let Some((g, ratio)) = at(gap) {
            checks.push(
                Check::report("force_over_lubrication", ratio, Some(1.0))
                    .param("gap_cells", g)
                    .param("radius_cells", radius),
            );
        }
    }
    // Where the force meets the law, closing from R/2: above it the outer Stokes drag adds to the
    // lubrication force, below it the lattice no longer resolves the gap.
    if let Some(w) = closing
        .windows(2)
        .find(|w| w[0].1 >= law(w[0].0) && w[1].1 < law(w[1].0))
    {
        checks.push(
            Check::report("law_crossing_gap_cells", 0.5 * (w[0].0 + w[1].0), None)
                .param("radius_cells", radius),
        );
    }
    Ok(checks)
}

/// The permeability of a random bed of 35 fixed grains (radii 5–8 cells at the coarsest scale,
/// solid fraction 0.29 as the fluid sees it) at κ = 1 − 1/R_min from the throat rule, against
/// the same bed at twice the resolution. The tolerance is what half a cell of hydraulic radius
/// moves K by at the coarser scale, measured (the bed again with every grain 0.5 cells smaller).
/// Kozeny–Carman (ε³/(5 S²)) is only a plausibility check: within a factor of 2 of the finest K
/// (its constant 5 is for granular beds, and fibrous beds across the flow spread by about that).
fn random_bed_case(mode: Mode) -> anyhow::Result<Vec<Check>> {
    let scales: &[usize] = match mode {
        Mode::Quick => &[1, 2],
        Mode::Full => &[1, 2, 4],
    };
    let mut checks = Vec::new();
    let runs = scales
        .iter()
        .map(|&s| random_bed(s, 0.0))
        .collect::<Result<Vec<_>, _>>()?;
    for (k, pair) in runs.windows(2).enumerate() {
        let (coarse, fine) = (&pair[0], &pair[1]);
        let scale = scales[k];
        let shifted = random_bed(scale, -RADIUS_UNCERTAINTY_CELLS)?;
        let tolerance = ((shifted.permeability_over_d2 - coarse.permeability_over_d2)
            / coarse.permeability_over_d2)
            .abs();
        checks.push(
            Check::relative(
                "permeability_over_d2",
                coarse.permeability_over_d2,
                fine.permeability_over_d2,
                tolerance,
            )
            .param("scale", scale as u64)
            .param("reference_scale", scales[k + 1] as u64)
            .param("kappa", coarse.kappa)
            .param("grains", coarse.grains as u64)
            .param("steps", coarse.steps)
            .param(
                "permeability_half_cell_smaller",
                shifted.permeability_over_d2,
            ),
        );
    }
    let finest = runs.last().expect("a run");
    checks.push(
        Check::within(
            "permeability_over_kozeny_carman",
            finest.permeability_over_d2 / finest.kozeny_carman_over_d2,
            0.5,
            2.0,
        )
        .param("porosity", finest.porosity)
        .param("kozeny_carman_over_d2", finest.kozeny_carman_over_d2)
        .param("scale", *scales.last().expect("a scale") as u64),
    );
    Ok(checks)
}

/// The distance of `value` outside the band `(lo, hi)`, relative to the nearer edge (0 inside).
fn outside(value: f64, (lo, hi): (f64, f64)) -> f64 {
    if value < lo {
        (lo - value) / lo
    } else if value > hi {
        (value - hi) / hi
    } else {
        0.0
    }
}

/// Schäfer–Turek 2D-2 (Re = 100) with the cylinder on partially saturated cells at D = 20 and
/// 40, 60 convective times, the extremes over the last third.
/// Each of c_D,max, c_L,max and St at D = 40 is checked against the benchmark's band: its distance
/// outside the band (relative to the nearer edge) at most the Richardson estimate of its own
/// remaining error under the method's first order, |q(40) − q(20)|/q(40). (Half a cell of
/// radius alone moves c_D,max by only 0.4 % at D = 20, c_L,max by 13 %: the wake's resolution
/// and the Mach number, 0.13 at the inflow's peak, weigh as much.) The immersed boundary's
/// figures at the finer D (Roma 3, 3 passes) are reported beside (full only).
fn schafer_turek_2d2_case(mode: Mode) -> anyhow::Result<Vec<Check>> {
    let run = |d: usize, coupling: GrainCoupling| {
        schafer_turek_2d2(&SchaferTurek {
            diameter_cells: d,
            kernel: DeltaKernel::Roma3,
            forcing: Forcing::Passes { passes: 3 },
            marker_radius_shift: 0.0,
            max_convective_times: 60.0,
            steady_tolerance: 0.0,
            coupling,
        })
    };
    // D = 10 is not a coarser level: at its τ = 0.515 the velocity inlet diverges (Mach 0.55 at
    // step 1100), so both forms run D = 20 and 40.
    let (coarse_d, fine_d) = (20, 40);
    let mut checks = Vec::new();
    let coarse = run(coarse_d, GrainCoupling::Psm)?;
    let fine = run(fine_d, GrainCoupling::Psm)?;
    let rows = [
        (
            "drag_max",
            fine.drag_max,
            coarse.drag_max,
            DRAG_MAX_BAND_2D2,
        ),
        (
            "lift_max",
            fine.lift_max,
            coarse.lift_max,
            LIFT_MAX_BAND_2D2,
        ),
        (
            "strouhal",
            fine.strouhal,
            coarse.strouhal,
            STROUHAL_BAND_2D2,
        ),
    ];
    for (quantity, value, at_coarse, band) in rows {
        let tolerance = ((value - at_coarse) / value).abs();
        checks.push(
            Check::at_most(
                &format!("{quantity}_outside_band"),
                outside(value, band),
                tolerance,
                ErrorKind::Relative,
            )
            .param("value", value)
            .param("band", format!("{} – {}", band.0, band.1))
            .param("at_coarse", at_coarse)
            .param("diameter_cells", fine_d as u64)
            .param("coarse_diameter_cells", coarse_d as u64)
            .param("periods", fine.periods as u64)
            .param("tau", fine.tau),
        );
    }
    checks.push(
        Check::at_most(
            "lift_max_change_last_period",
            fine.lift_max_change,
            0.01,
            ErrorKind::Relative,
        )
        .param("diameter_cells", fine_d as u64),
    );
    let diameters = [fine_d];
    if mode == Mode::Full {
        let d = *diameters.last().expect("a diameter");
        let ibm = run(d, GrainCoupling::Ibm)?;
        for (quantity, value) in [
            ("ibm_drag_max", ibm.drag_max),
            ("ibm_lift_max", ibm.lift_max),
            ("ibm_strouhal", ibm.strouhal),
        ] {
            checks.push(
                Check::report(quantity, value, None)
                    .param("diameter_cells", d as u64)
                    .param("kernel", "roma3"),
            );
        }
    }
    Ok(checks)
}
