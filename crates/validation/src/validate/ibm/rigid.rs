//! The rigid-disk benchmarks: a prescribed moving cylinder (no-slip), the Schäfer–Turek
//! cylinder in a channel and a disk settling in a channel.

use super::{Check, ErrorKind, KERNEL, Mode};
use crate::runs::coupled::moving_cylinder::{MovingCylinder, moving_cylinder};
use crate::runs::coupled::schafer_turek::{
    DRAG_REFERENCE, SchaferTurek, effective_diameter_offset, schafer_turek_2d1,
};
use crate::runs::coupled::settling_disk::{
    SettlingDisk, TERMINAL_REYNOLDS_FLUID_REFERENCE, TERMINAL_REYNOLDS_REFERENCE, settling_disk,
};
use ebullition_coupling::scene::GrainCoupling;
use ebullition_ibm::{DeltaKernel, Forcing};

fn cylinder(mode: Mode, kernel: DeltaKernel, forcing: Forcing) -> MovingCylinder {
    MovingCylinder {
        box_cells: mode.pick(64, 128),
        radius: mode.pick(8.0, 16.0),
        speed: 0.02,
        tau: 0.8,
        steps: mode.pick(200, 1000),
        kernel,
        forcing,
    }
}

pub(super) fn no_slip(mode: Mode) -> anyhow::Result<Vec<Check>> {
    let mut checks = Vec::new();
    for kernel in DeltaKernel::ALL {
        // CG runs to 1e-4 of the speed: a tenth of the target, so the fresh interpolation that
        // measures the slip passes with margin; the bound is the 1e-3 of the speed.
        let forcing = Forcing::Implicit {
            tolerance: 1e-4,
            reference_speed: 0.02,
            max_iterations: 500,
        };
        let s = cylinder(mode, kernel, forcing);
        let r = moving_cylinder(&s)?;
        checks.push(
            Check::at_most(
                "max_slip_over_speed",
                r.max_slip_relative,
                1e-3,
                ErrorKind::Relative,
            )
            .param("kernel", kernel.name())
            .param("radius_cells", s.radius)
            .param("steps", s.steps)
            .param("mean_cg_iterations", r.mean_cg_iterations)
            .param("initial_slip_over_speed", r.initial_slip_relative),
        );
    }
    Ok(checks)
}

pub(super) fn no_slip_passes(mode: Mode) -> anyhow::Result<Vec<Check>> {
    let mut checks = Vec::new();
    for kernel in DeltaKernel::ALL {
        let s = cylinder(mode, kernel, Forcing::Passes { passes: 3 });
        let r = moving_cylinder(&s)?;
        checks.push(
            Check::report("max_slip_over_speed", r.max_slip_relative, None)
                .param("kernel", kernel.name())
                .param("passes", 3)
                .param("rms_slip_over_speed", r.rms_slip_relative)
                .param("initial_slip_over_speed", r.initial_slip_relative),
        );
    }
    Ok(checks)
}

fn schafer_turek(
    d: usize,
    shift: f64,
    steady_tolerance: f64,
) -> anyhow::Result<(SchaferTurek, f64, f64, u64)> {
    let s = SchaferTurek {
        diameter_cells: d,
        kernel: KERNEL,
        forcing: Forcing::Implicit {
            tolerance: 1e-4,
            reference_speed: 0.05,
            max_iterations: 300,
        },
        marker_radius_shift: shift,
        max_convective_times: 60.0,
        steady_tolerance,
        coupling: GrainCoupling::Ibm,
    };
    let r = schafer_turek_2d1(&s)?;
    Ok((s, r.drag, r.lift, r.steps))
}

/// The marker shift (cells) used to measure dc_D/dR.
const SHIFT: f64 = -0.5;

pub(super) fn schafer_turek_case(mode: Mode) -> anyhow::Result<Vec<Check>> {
    let mut checks = Vec::new();
    // Steady when the window mean of c_D ≈ 5.6 moves by less than 1e-3 (2e-4 relative, quick)
    // or 1e-4 (2e-5, full): far below the 6 % and 3 % tolerances.
    let tol = mode.pick(1e-3, 1e-4);
    let (_, cd20, cl20, steps20) = schafer_turek(20, 0.0, tol)?;
    let kernel = KERNEL.name();
    if mode == Mode::Quick {
        // Quick: D = 20 only. A diffuse boundary widens the body by about one kernel half-width
        // (an effective-diameter offset δ of order 1–2 cells), and the drag error scales with
        // δ/D: a few percent at D = 20, hence 6 %.
        checks.push(
            Check::relative("drag_coefficient", cd20, DRAG_REFERENCE, 0.06)
                .param("diameter_cells", 20)
                .param("kernel", kernel)
                .param("steps", steps20),
        );
        checks.push(Check::report("lift_coefficient", cl20, None).param("diameter_cells", 20));
        return Ok(checks);
    }
    let (_, cd20s, _, _) = schafer_turek(20, SHIFT, tol)?;
    let offset20 = effective_diameter_offset(cd20, cd20s, SHIFT);
    let (_, cd40, cl40, steps40) = schafer_turek(40, 0.0, tol)?;
    let e20 = (cd20 - DRAG_REFERENCE).abs();
    let e40 = (cd40 - DRAG_REFERENCE).abs();
    // 3 % at D = 40: the first-order δ/D error of the diffuse boundary, halved from D = 20.
    checks.push(
        Check::relative("drag_coefficient", cd40, DRAG_REFERENCE, 0.03)
            .param("diameter_cells", 40)
            .param("kernel", kernel)
            .param("steps", steps40),
    );
    checks.push(
        Check::holds("drag_closer_at_40_than_at_20", e40 < e20)
            .param("drag_20", cd20)
            .param("drag_40", cd40),
    );
    // The lift window around the reference 0.0106 (bounds 0.0104–0.0110 in the
    // benchmark), widened for the diffuse boundary's effect on the asymmetric pressure.
    checks.push(Check::within("lift_coefficient", cl40, 0.008, 0.013).param("diameter_cells", 40));
    checks.push(Check::report("lift_coefficient_d20", cl20, None).param("diameter_cells", 20));
    checks.push(
        Check::report("effective_diameter_offset_cells", offset20, None)
            .param("diameter_cells", 20)
            .param("marker_shift_cells", SHIFT)
            .param("drag_shifted", cd20s),
    );
    Ok(checks)
}

pub(super) fn settling_case(mode: Mode) -> anyhow::Result<Vec<Check>> {
    let d = mode.pick(16, 32);
    let s = SettlingDisk {
        diameter_cells: d,
        terminal_speed_lattice: mode.pick(0.05, 0.04),
        kernel: KERNEL,
        forcing: Forcing::Passes { passes: 3 },
        marker_retraction: DRAG_RETRACTION,
        coupling: GrainCoupling::Ibm,
        duration_s: 0.5,
    };
    let r = settling_disk(&s)?;
    // The published 17.3 is ρ_s U d/μ (crates/coupling/src/scenarios/settling_disk.rs). 3 % at
    // d = 32 cells: the published values spread over 17.15–17.45 (±0.9 %) and the diffuse
    // boundary adds its first-order δ/d error (the retraction removes the drag-implied part of
    // it); the quick form (d = 16) doubles that error, 6 %.
    Ok(vec![
        Check::relative(
            "terminal_reynolds_particle",
            r.terminal_reynolds_particle,
            TERMINAL_REYNOLDS_REFERENCE,
            mode.pick(0.06, 0.03),
        )
        .param("diameter_cells", d)
        .param("kernel", KERNEL.name())
        .param("marker_retraction_cells", DRAG_RETRACTION)
        .param("tau", r.tau)
        .param("steps", r.steps)
        .param("time_of_max_s", r.time_of_max_s),
        Check::report(
            "terminal_reynolds_fluid",
            r.terminal_reynolds,
            Some(TERMINAL_REYNOLDS_FLUID_REFERENCE),
        )
        .param("diameter_cells", d),
        Check::report("drag_coefficient", r.drag_coefficient, None).param("diameter_cells", d),
    ])
}

/// How far inside R the markers of the settling disk sit, cells: half the effective-diameter
/// offset that the steady drag of `ibm/schafer-turek-2d1` implies for Roma 3 (0.78 cells at
/// D = 20, its full form's report), so that the disk's hydrodynamic diameter is its contact
/// diameter. The terminal speed is a balance of steady drag and buoyant weight, so the drag's
/// offset is the one that applies (not the added-mass calibration of a 1-cell retraction); with
/// a 1-cell retraction the disk is 1.2 cells too small in diameter and settles 3 % too fast at d = 32.
pub(super) const DRAG_RETRACTION: f64 = 0.39;
