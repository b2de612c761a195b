//! Schäfer & Turek (1996) benchmark 2D-1: steady flow past a cylinder in a channel at Re = 20.
//! Schäfer, M., Turek, S., "Benchmark computations of laminar flow around a cylinder", Notes on
//! Numerical Fluid Mechanics 52 (1996) 547–566. Reference values (their table 4 bounds, and
//! the precise values of John & Matthies 2001): c_D = 5.5795, c_L = 0.010618, bounds
//! c_D ∈ [5.57, 5.59], c_L ∈ [0.0104, 0.0110].
//!
//! Channel 2.2 × 0.41, cylinder D = 0.1 centred at (0.2, 0.2), parabolic inflow with mean 0.2
//! (centre 0.3), ν = 1e-3, pressure outlet, walls above and below. In lattice units the
//! diameter is `diameter_cells`, the mean inflow 0.05, so ν_lb = 0.05 D / 20.

use super::{ibm, lattice_scene, step_disk};
use ebullition_coupling::scene::{EdgePair, GrainCoupling};
use ebullition_coupling::{Motion, RigidDisk, Simulation, SimulationError};
use ebullition_ibm::{DeltaKernel, Forcing};
use ebullition_lbm::{Collision, EdgeKind, Edges, InflowProfile};
use glam::DVec2;

/// The reference drag coefficient (John & Matthies 2001; Schäfer & Turek bounds 5.57–5.59).
pub const DRAG_REFERENCE: f64 = 5.5795;
/// The reference lift coefficient (bounds 0.0104–0.0110).
pub const LIFT_REFERENCE: f64 = 0.010618;
/// Mean inflow speed in lattice units.
pub const MEAN_INFLOW_LATTICE: f64 = 0.05;

/// Settings of [`schafer_turek_2d1`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SchaferTurek {
    /// Cylinder diameter in cells (the channel is 22 D × 4.1 D; D must be a multiple of 10).
    pub diameter_cells: usize,
    /// Kernel.
    pub kernel: DeltaKernel,
    /// Forcing.
    pub forcing: Forcing,
    /// The marker circle's radius minus D/2, cells (0 for the nominal diameter; used to measure
    /// the drag's sensitivity to the diameter).
    pub marker_radius_shift: f64,
    /// Convective times D/U the run may take at most.
    pub max_convective_times: f64,
    /// Stop when the mean c_D over one acoustic round trip changes by less than this.
    pub steady_tolerance: f64,
    /// The cylinder on the immersed boundary (`kernel`, `forcing`, `marker_radius_shift`) or on
    /// partially saturated cells (a disk of radius D/2 + `marker_radius_shift`, B = ε).
    pub coupling: GrainCoupling,
}

/// The outcome of [`schafer_turek_2d1`].
#[derive(Clone, Debug, PartialEq)]
pub struct SchaferTurekResult {
    /// Drag coefficient 2 F_x / (ρ U² D), averaged over the last window.
    pub drag: f64,
    /// Lift coefficient 2 F_y / (ρ U² D), averaged likewise.
    pub lift: f64,
    /// Steps run.
    pub steps: u64,
    /// Change of the window mean of c_D over the last window.
    pub last_change: f64,
    /// c_D averaged over each window (an acoustic round trip, 2 L √3 steps).
    pub history: Vec<f64>,
    /// Relaxation time used.
    pub tau: f64,
}

/// The channel of benchmarks 2D-1 and 2D-2 at Reynolds number `reynolds` (Ū D/ν), started
/// from the Poiseuille flow of the empty channel (only the cylinder's disturbance has to
/// develop), with its width in cells and its τ.
fn channel(s: &SchaferTurek, reynolds: f64) -> Result<(Simulation, usize, f64), SimulationError> {
    let d = s.diameter_cells;
    if d == 0 || !d.is_multiple_of(10) {
        return Err(SimulationError::Setup {
            what: format!("diameter {d} cells: use a positive multiple of 10 so 4.1 D is whole"),
        });
    }
    let (nx, ny) = (22 * d, 41 * d / 10);
    let u_mean = MEAN_INFLOW_LATTICE;
    let nu = u_mean * d as f64 / reynolds;
    let tau = 0.5 + 3.0 * nu;
    let u_max = 1.5 * u_mean;
    let edges = Edges {
        left: EdgeKind::Velocity {
            profile: InflowProfile::Parabolic { u_max },
        },
        right: EdgeKind::Pressure { rho: 1.0 },
        bottom: EdgeKind::Wall,
        top: EdgeKind::Wall,
    };
    let walls = (EdgePair::Wall, EdgePair::Wall);
    let scene = lattice_scene("schafer-turek", (nx, ny), tau, Collision::trt(), walls)?;
    let radius = 0.5 * d as f64;
    let disk = RigidDisk::new(DVec2::new(2.0 * d as f64, 2.0 * d as f64), radius, 1.0)
        .with_motion(Motion::FIXED)
        .with_kappa((radius + s.marker_radius_shift) / radius);
    let config = ibm(s.kernel, s.forcing);
    let mut sim = Simulation::builder(&scene)
        .edges(edges)
        .rigid_disks(vec![disk])
        .rigid_coupling(s.coupling)
        .ibm_config(config)
        .build()?;
    let n = nx * ny;
    let mut ux = vec![0.0; n];
    for j in 0..ny {
        let y = j as f64 + 0.5;
        let u = 4.0 * u_max * y * (ny as f64 - y) / (ny * ny) as f64;
        ux[j * nx..(j + 1) * nx].fill(u);
    }
    sim.initialise_flow(&ux, &vec![0.0; n])?;
    Ok((sim, nx, tau))
}

/// Runs benchmark 2D-1 to a steady state.
pub fn schafer_turek_2d1(s: &SchaferTurek) -> Result<SchaferTurekResult, SimulationError> {
    let d = s.diameter_cells;
    let u_mean = MEAN_INFLOW_LATTICE;
    let (mut sim, nx, tau) = channel(s, 20.0)?;
    // Averaging window: the acoustic round trip 2 L / c_s between the velocity inlet and the
    // pressure outlet, both of which reflect sound. The start-up pulse rings with this period and
    // decays only slowly; its mean over one period is nearly zero.
    let period = (2.0 * nx as f64 * 3f64.sqrt()).round() as u64;
    let convective = d as f64 / u_mean;
    let max_steps = (s.max_convective_times * convective) as u64;
    let coefficient = |f: DVec2| 2.0 * f / (u_mean * u_mean * d as f64);
    let mut previous = f64::NAN;
    let mut steps = 0;
    let mut last_change = f64::INFINITY;
    let mut history = Vec::new();
    let mut final_coefficients = DVec2::ZERO;
    while steps < max_steps {
        let mut mean = DVec2::ZERO;
        for _ in 0..period {
            let disk = step_disk(&mut sim)?;
            mean += coefficient(DVec2::new(disk.fx_hydro, disk.fy_hydro));
        }
        mean /= period as f64;
        steps += period;
        let cd = mean.x;
        final_coefficients = mean;
        history.push(cd);
        last_change = (cd - previous).abs();
        previous = cd;
        if last_change < s.steady_tolerance {
            break;
        }
    }
    let c = final_coefficients;
    Ok(SchaferTurekResult {
        drag: c.x,
        lift: c.y,
        steps,
        last_change,
        history,
        tau,
    })
}

/// The effective-diameter offset (cells) that the drag implies: with c_D measured with the
/// markers at D/2 (`nominal`) and at D/2 + `shift` (`shifted`), the marker radius at which c_D
/// would equal [`DRAG_REFERENCE`] is found by linear interpolation; the hydrodynamic diameter
/// then exceeds the marker diameter by twice the distance from it to D/2.
pub fn effective_diameter_offset(nominal: f64, shifted: f64, shift: f64) -> f64 {
    let slope = (shifted - nominal) / shift;
    // The marker radius shift r* with c_D(r*) = reference; the offset is −2 r*.
    -2.0 * (DRAG_REFERENCE - nominal) / slope
}

/// Schäfer & Turek (1996) benchmark 2D-2, the same channel at Re = 100: periodic vortex shedding.
/// Their bounds: c_D,max ∈ [3.22, 3.24], c_L,max ∈ [0.99, 1.01], St = D f/Ū ∈ [0.295, 0.305].
pub const DRAG_MAX_BAND_2D2: (f64, f64) = (3.22, 3.24);
/// See [`DRAG_MAX_BAND_2D2`].
pub const LIFT_MAX_BAND_2D2: (f64, f64) = (0.99, 1.01);
/// See [`DRAG_MAX_BAND_2D2`].
pub const STROUHAL_BAND_2D2: (f64, f64) = (0.295, 0.305);

/// The outcome of [`schafer_turek_2d2`]: the periodic state's extremes and frequency.
#[derive(Clone, Debug, PartialEq)]
pub struct SheddingResult {
    /// The largest drag coefficient over the measured periods.
    pub drag_max: f64,
    /// The largest lift coefficient over the measured periods.
    pub lift_max: f64,
    /// The Strouhal number D f/Ū from the mean period of the lift's upward zero crossings.
    pub strouhal: f64,
    /// How far the last two periods' lift maxima differ, relative (the shedding's settling).
    pub lift_max_change: f64,
    /// Periods measured, and steps run.
    pub periods: usize,
    /// See `periods`.
    pub steps: u64,
    /// Relaxation time used.
    pub tau: f64,
}

/// Runs benchmark 2D-2 for `s.max_convective_times` convective times D/Ū and measures the
/// extremes over the periods of the last third of the run (the shedding grows out of the
/// channel's asymmetry and saturates in the first part).
pub fn schafer_turek_2d2(s: &SchaferTurek) -> Result<SheddingResult, SimulationError> {
    let d = s.diameter_cells as f64;
    let u_mean = MEAN_INFLOW_LATTICE;
    let (mut sim, _, tau) = channel(s, 100.0)?;
    let steps = (s.max_convective_times * d / u_mean) as u64;
    let start = 2 * steps / 3;
    let coefficient = |f: DVec2| 2.0 * f / (u_mean * u_mean * d);
    // Per period (between upward zero crossings of c_L − its running mean): the maxima.
    let mut crossings = Vec::new();
    let mut maxima: Vec<(f64, f64)> = Vec::new();
    let (mut cd_max, mut cl_max) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    let mut previous_lift = f64::NAN;
    for n in 1..=steps {
        let disk = super::step_disk(&mut sim)?;
        let c = coefficient(DVec2::new(disk.fx_hydro, disk.fy_hydro));
        if n < start {
            continue;
        }
        cd_max = cd_max.max(c.x);
        cl_max = cl_max.max(c.y);
        // The lift's mean is nearly zero at Re = 100 in this channel (its asymmetry gives
        // c_L a small offset): crossings of zero.
        if previous_lift < 0.0 && c.y >= 0.0 {
            // Interpolated crossing time.
            let t = n as f64 - c.y / (c.y - previous_lift);
            crossings.push(t);
            if crossings.len() > 1 {
                maxima.push((cd_max, cl_max));
            }
            (cd_max, cl_max) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        }
        previous_lift = c.y;
    }
    let periods = crossings.len().saturating_sub(1);
    if periods < 2 {
        return Err(SimulationError::Setup {
            what: format!("2D-2: {periods} shedding periods in the measured window; run longer"),
        });
    }
    let period = (crossings[periods] - crossings[0]) / periods as f64;
    let drag_max = maxima.iter().map(|m| m.0).fold(f64::NEG_INFINITY, f64::max);
    let lift_max = maxima.iter().map(|m| m.1).fold(f64::NEG_INFINITY, f64::max);
    let last = maxima[maxima.len() - 1].1;
    let before = maxima[maxima.len() - 2].1;
    Ok(SheddingResult {
        drag_max,
        lift_max,
        strouhal: d / (period * u_mean),
        lift_max_change: ((last - before) / last).abs(),
        periods,
        steps,
        tau,
    })
}
