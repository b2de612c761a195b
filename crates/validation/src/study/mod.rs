//! `ebullition study SCENE [--quick] [--out DIR] [--json] [--threads N]`: the speed–accuracy
//! trade of a scene, measured.
//!
//! A study runs one scene over a set of settings, each to the same window end time, and
//! measures the bubbles (and the grains, where there are) against a reference run at the
//! finest settings:
//!
//! - **The base point.** For a paper scene (`tube`, `sand`, `silt`) or its fast variant the
//!   base point is the fast preset (`NAME-fast`) and the paper's own parameters (`NAME`) are
//!   one more setting, `paper` (the tube's base point keeps τ = 0.505, [`TUBE_BASE_TAU`], where
//!   the study was first run; tube-fast itself is its row `tau=0.502`); for a scene file the
//!   base point is the file. Each other setting
//!   changes one thing of the base point ([`Axis`]): τ (with Δt = (τ − ½) h²/(3ν) at fixed h
//!   and ν; the values: [`tau_values`]), the lattice spacing h (×2 and ×½, the domain and the bodies kept in metres, Δt
//!   following from τ, the marker spacing kept in lattice units), the marker count, the IBM
//!   iterations (passes or CG to tolerance), the collision operator, the delta kernel; a few
//!   [`Axis::Combo`] settings change two.
//! - **The reference** is the base point at h/2 (the finest level of the h axis). Its own error is
//!   estimated by Richardson extrapolation from the two finest levels (h and h/2), with the order
//!   observed from the three levels (2h, h, h/2) where they converge monotonically, else (or
//!   when the 2h level diverged) order 1 ([`richardson`]).
//! - **The measures** ([`Samples`], [`Errors`]): each bubble's height and radius at fixed times
//!   inside the window (linear interpolation between the two steps around each time), and its
//!   mean rise velocity between the first and the last of those times. The height error is
//!   relative to the distance the reference bubble has risen (at least its radius), the radius
//!   error relative to the radius, the velocity error relative to the reference's velocity; a
//!   setting's `error` is the largest of the three over all bubbles and times, and of the
//!   measures below where the scene has them.
//! - **Measures of driven bubbles and grains** (`sand`, `silt`: the bubble's vertical velocity
//!   is held, `drive = "vertical-velocity"`, so its height and rise velocity are prescribed and
//!   their errors ≈ 0 say nothing). With t₁ … t_n the sample times, 𝑟 the reference:
//!   - *horizontal position* of each driven bubble: max over k of |x(t_k) − x_r(t_k)| over
//!     max(|x_r(t_k) − x_r(0)|, R_r(0)) (like the height: relative to the reference's
//!     displacement, at least the radius);
//!   - *vertical hydrodynamic force* of each driven bubble (`fy_hydro`, the force the drive
//!     works against): its time mean F̄ and RMS F̃ over [t₁, t_n] (each step's held force
//!     weighted by the step's overlap with the interval: the drive's impulsive start at step 1
//!     lies before t₁); error max(|F̄ − F̄_r|, |F̃ − F̃_r|) / F̃_r;
//!   - *grain displacement field*: max over k of RMS_g |x_g(t_k) − x_{g,r}(t_k)| over
//!     RMS_g |x_{g,r}(t_k) − x_g(0)|, the grains' positions interpolated like the bubbles'.
//!     Only between runs that start from the same grains ([`same_packing`]: same count, centres
//!     within 1 nm); the packing is generated in metres from the scene's seed, domain, bubbles
//!     and radii, not from the lattice, so every setting of a study has the reference's grains;
//!   - *band solid fraction*: the grains' area fraction φ of the band ahead of the first bubble
//!     ([`path_band`]: from the bubble's top at the start to 2 R_max above it, R_b + 2 R_max
//!     either side of its centre line); error max over k of |φ(t_k) − φ_r(t_k)| over the
//!     reference's largest change max_k |φ_r(t_k) − φ(0)|, at least 0.01
//!     ([`SOLID_FRACTION_FLOOR`]);
//!   - *broken bonds*: the count n(t_k) of bonds broken by each time; error max over k of
//!     |n(t_k) − n_r(t_k)| over max(n_r(t_n), 1).
//!
//!   Each is `None` (not part of `error`) where the scene has no driven bubble, no grains or no
//!   bonds, so the tube's measures and errors are those above and nothing else. The Richardson
//!   estimate extrapolates each scalar (x per time, F̄, F̃, φ and n per time) like the heights;
//!   the grain field at each time is one quantity, every grain extrapolated with the order
//!   observed from the RMS differences of the three levels' fields.
//! - **Cost**: the wall time of building and stepping the run, on the threads given, and the
//!   CPU time of all threads; `× cheaper than paper` is the paper setting's time over the
//!   row's (from both).
//!
//! A setting that diverges (or cannot be built) is a result, not a failure of the study: it is
//! reported as `diverged` with its step (or `failed` with the message). Settings run cheapest
//! first, each appended to `runs.jsonl` as it finishes; at the end the study writes
//! `study.csv`, `study.md`, `study.json` and `study.png` (error against wall time, log–log, the
//! Pareto front marked: [`plot`]) into the output folder, with a progress bar over the whole
//! study on stderr (plain lines when stderr is not a terminal).
//!
//! Exit codes: 0 the study ran (whatever its settings did); 1 the reference did not finish (no
//! errors can be measured; the table is still written); 2 the scene or the output folder cannot
//! be used.

pub mod plot;
pub mod report;

use ebullition_coupling::{BubbleRecord, GrainRecord, Simulation, SimulationError, measure};
use ebullition_io::scene::{self, IbmMethod, KernelChoice, Operator, Scene, presets};
use std::f64::consts::PI;
use std::time::Instant;

/// Which setting of the base point a study setting changes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Axis {
    /// The base point itself.
    Base,
    /// The relaxation time τ (Δt follows at fixed h and ν).
    Tau,
    /// The lattice spacing h (Δt follows at fixed τ and ν).
    Spacing,
    /// The number of markers per body.
    Markers,
    /// The IBM iterations: forcing passes or CG to tolerance.
    Ibm,
    /// The collision operator.
    Collision,
    /// The delta kernel.
    Kernel,
    /// Two settings changed together.
    Combo,
    /// The paper's own parameters (the paper preset as it is).
    Paper,
}

impl Axis {
    /// The name used in the table's `axis` column.
    pub fn name(self) -> &'static str {
        match self {
            Axis::Base => "base",
            Axis::Tau => "tau",
            Axis::Spacing => "h",
            Axis::Markers => "markers",
            Axis::Ibm => "ibm",
            Axis::Collision => "collision",
            Axis::Kernel => "kernel",
            Axis::Combo => "combo",
            Axis::Paper => "paper",
        }
    }
}

/// One setting of a study: a label (no commas), the axis it varies, and the scene it runs.
#[derive(Clone, Debug)]
pub struct Setting {
    /// Short label, e.g. `tau=0.51` (used in the table and the plot).
    pub label: String,
    /// What it changes relative to the base point.
    pub axis: Axis,
    /// The scene as run (its `run.end_time` is ignored: the plan's window applies).
    pub scene: Scene,
}

/// A study: the settings, the window and the sample times, which setting is the reference and
/// which three form the h levels of the Richardson estimate.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The scene's name as given on the command line.
    pub scene_name: String,
    /// One line on the base point and what is varied.
    pub description: String,
    /// Every run goes to this simulated time (s).
    pub window: f64,
    /// The times (s) at which heights and radii are compared, increasing, inside the window.
    pub times: Vec<f64>,
    /// The settings, in table order.
    pub settings: Vec<Setting>,
    /// Index of the reference setting in `settings`.
    pub reference: usize,
    /// Indices of the h levels (coarse 2h, middle h, fine h/2 = the reference), if present.
    pub levels: Option<[usize; 3]>,
}

/// What one setting's run gave.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(tag = "status", rename_all = "kebab-case")]
pub enum Outcome {
    /// It reached the window's end.
    Ok {
        /// The samples at the plan's times (boxed: with the grains they are the largest
        /// variant by far).
        samples: Box<Samples>,
    },
    /// It diverged at this step and time.
    Diverged {
        /// The fluid step of the divergence.
        step: u64,
        /// Its simulated time (s).
        time_s: f64,
        /// The simulation's message.
        message: String,
    },
    /// It could not be built.
    Failed {
        /// The simulation's message.
        message: String,
    },
}

/// The bodies' state at the plan's times: `height[b][k]` and `radius[b][k]` for bubble `b` at
/// time `k`, each bubble's initial height and radius, and its mean rise velocity between the
/// first and the last time; for driven bubbles their horizontal position and vertical
/// hydrodynamic force; with grains their positions, the solid fraction of the band ahead of the
/// first bubble and the broken bonds (see the module documentation for the exact definitions).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Samples {
    /// Centre height (m) of each bubble at each time.
    pub height: Vec<Vec<f64>>,
    /// Radius (m) of each bubble at each time.
    pub radius: Vec<Vec<f64>>,
    /// Initial height (m) of each bubble.
    pub height0: Vec<f64>,
    /// Initial radius (m) of each bubble.
    pub radius0: Vec<f64>,
    /// Mean rise velocity (m/s) of each bubble between the first and the last time.
    pub rise_velocity: Vec<f64>,
    /// Whether each bubble's vertical velocity is prescribed (`drive = "vertical-velocity"`):
    /// only these take the horizontal-position and force measures.
    pub driven: Vec<bool>,
    /// Centre x (m) of each bubble at each time.
    pub x: Vec<Vec<f64>>,
    /// Initial x (m) of each bubble.
    pub x0: Vec<f64>,
    /// Time mean (N) of each bubble's vertical hydrodynamic force over the steps between the
    /// first and the last time (each step's held force weighted by its overlap with them).
    pub force_mean: Vec<f64>,
    /// Root mean square (N) of the same force over the same interval, the same weights.
    pub force_rms: Vec<f64>,
    /// Grain centres (m) at the start, in DEM order (empty without grains; not serialised).
    #[serde(skip)]
    pub grains0: Vec<[f64; 2]>,
    /// Grain centres (m) at each time (`grains[k][g]`; not serialised).
    #[serde(skip)]
    pub grains: Vec<Vec<[f64; 2]>>,
    /// The grains' RMS displacement from their start (m) at each time (empty without grains).
    pub grain_rms_displacement: Vec<f64>,
    /// Solid fraction of the band ahead of the first bubble ([`path_band`]) at the start.
    pub solid_fraction0: f64,
    /// The same at each time (empty without grains).
    pub solid_fraction: Vec<f64>,
    /// Bonds at the start (0 without bonds).
    pub bonds0: usize,
    /// Bonds broken by each time (a count; a number so that the extrapolated reference of the
    /// Richardson estimate can hold a fraction).
    pub broken_bonds: Vec<f64>,
}

/// Relative errors (fractions, not %) of one setting against the reference. The measures of
/// driven bubbles and of grains and bonds are `None` where the scene has none (the tube), or,
/// for the grains, where the setting's packing is not the reference's.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Errors {
    /// Largest height error over bubbles and times, relative to the distance risen (at least
    /// the radius).
    pub height: f64,
    /// Largest radius error, relative to the radius.
    pub radius: f64,
    /// Largest rise-velocity error, relative to the reference's velocity.
    pub velocity: f64,
    /// Largest horizontal-position error of a driven bubble over the times, relative to the
    /// reference's horizontal displacement (at least the radius).
    pub x_position: Option<f64>,
    /// Largest error of a driven bubble's mean and RMS vertical hydrodynamic force, relative to
    /// the reference's RMS force.
    pub force: Option<f64>,
    /// Largest RMS over the grains of the distance to the reference's grain, relative to the
    /// reference's RMS displacement at that time.
    pub displacement: Option<f64>,
    /// Largest error of the band's solid fraction over the times, relative to the reference's
    /// largest change of it from the start (at least [`SOLID_FRACTION_FLOOR`]).
    pub solid_fraction: Option<f64>,
    /// Largest error of the broken-bond count over the times, relative to the reference's count
    /// at the window's end (at least one bond).
    pub bonds: Option<f64>,
}

impl Errors {
    /// The largest of all measures that exist: the setting's `error`.
    pub fn max(&self) -> f64 {
        [
            self.x_position,
            self.force,
            self.displacement,
            self.solid_fraction,
            self.bonds,
        ]
        .into_iter()
        .flatten()
        .fold(self.height.max(self.radius).max(self.velocity), f64::max)
    }

    /// The largest of the bubble's three tube measures (height, radius, rise velocity).
    pub fn bubble(&self) -> f64 {
        self.height.max(self.radius).max(self.velocity)
    }
}

/// One setting's result.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Row {
    /// The setting's label.
    pub label: String,
    /// Its axis.
    pub axis: Axis,
    /// τ.
    pub tau: f64,
    /// Δt (s).
    pub dt: f64,
    /// Lattice spacing h (m).
    pub spacing: f64,
    /// Collision operator (`bgk`, `trt`, `mrt`).
    pub collision: String,
    /// τ−_max of TRT and MRT.
    pub tau_minus_max: f64,
    /// Markers: a count, or the spacing in h (`1h`).
    pub markers: String,
    /// IBM iterations: `passes N` or `cg TOL`.
    pub ibm: String,
    /// Delta kernel (`roma3`, `peskin4`, `hat2`).
    pub kernel: String,
    /// Fluid steps to the window's end (planned).
    pub steps: u64,
    /// Wall time (s) of building and stepping (to the divergence, if it diverged).
    pub wall_s: f64,
    /// CPU time (s, all threads) of the same, where the platform tells ([`process_cpu_s`]).
    pub cpu_s: Option<f64>,
    /// What the run gave.
    pub outcome: Outcome,
    /// The errors against the reference (`None` when this run or the reference did not
    /// finish).
    pub errors: Option<Errors>,
    /// The paper setting's wall time to the window's end over this one's; where the paper
    /// setting diverged, its wall time to the divergence scaled by planned over done steps
    /// (`None` without a paper setting).
    pub cost_vs_paper: Option<f64>,
    /// The same ratio of CPU times (all threads), where both are known: the load of other
    /// processes on the machine moves it less than the wall-time ratio.
    pub cost_vs_paper_cpu: Option<f64>,
    /// On the Pareto front of wall time and error (the reference excluded).
    pub pareto: bool,
    /// This is the reference.
    pub reference: bool,
}

/// The reference's own error, estimated by Richardson extrapolation (fractions, like
/// [`Errors`]), and the convergence orders observed for height, radius and velocity (`None`
/// where the three levels do not converge monotonically and order 1 was assumed).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ReferenceError {
    /// The estimated error of the reference against the extrapolated value.
    pub errors: Errors,
    /// The smallest and largest observed orders over the quantities that converge
    /// monotonically (`None` if none does).
    pub observed_order: Option<(f64, f64)>,
    /// How many quantities fell back to order 1.
    pub assumed_order_one: usize,
    /// How many quantities were extrapolated.
    pub quantities: usize,
}

/// The result of a study.
#[derive(Clone, Debug, serde::Serialize)]
pub struct StudyResult {
    /// The scene's name.
    pub scene: String,
    /// The plan's description line.
    pub description: String,
    /// The window (s).
    pub window_s: f64,
    /// The sample times (s).
    pub times_s: Vec<f64>,
    /// The reference's label.
    pub reference: String,
    /// The reference's estimated error, when the three h levels finished.
    pub reference_error: Option<ReferenceError>,
    /// One row per setting, in plan order.
    pub rows: Vec<Row>,
}

/// The τ of the tube study's base point (tube-fast's before the study chose 0.502 for it).
pub const TUBE_BASE_TAU: f64 = 0.505;

/// The paper scenes that have a fast variant.
const PAPER_SCENES: [&str; 3] = ["tube", "sand", "silt"];

/// The study of a preset or a scene file: for `tube`, `sand`, `silt` and their `-fast`
/// variants the base point is the fast preset and `paper` is the paper preset; a scene file is
/// its own base point. Windows: tube 0.5 s (quick 0.2 s), sand and silt 5 ms (quick 1 ms), a
/// file its `run.end_time`.
pub fn plan_for(name: &str, quick: bool) -> Result<Plan, String> {
    let family = PAPER_SCENES
        .iter()
        .find(|&&p| name == p || name.strip_suffix("-fast") == Some(p));
    let load = |n: &str| -> Result<Scene, String> {
        let p = presets::find(n).ok_or_else(|| format!("no preset `{n}`"))?;
        scene::parse(p.toml, p.name).map_err(|e| e.to_string())
    };
    let (base, paper, window, times) = match family {
        Some(&f) => {
            let mut base = load(&format!("{f}-fast"))?;
            if f == "tube" {
                // The tube study is centred where it was first run, so that it reproduces:
                // tube-fast then had τ = 0.505; the study chose its present τ (a row here).
                base = with_tau(&base, TUBE_BASE_TAU);
                base.run.output_interval = 150;
            }
            let paper = load(f)?;
            let (window, times) = match (f, quick) {
                // The tube's bubbles reach the lid from 0.39 s: the samples stay below.
                ("tube", false) => (0.5, vec![0.1, 0.2, 0.3]),
                ("tube", true) => (0.2, vec![0.2 / 3.0, 0.4 / 3.0, 0.2]),
                (_, false) => (5e-3, vec![5e-3 / 3.0, 1e-2 / 3.0, 5e-3]),
                (_, true) => (1e-3, vec![1e-3 / 3.0, 2e-3 / 3.0, 1e-3]),
            };
            (base, Some(paper), window, times)
        }
        None => {
            let base = scene::load(name).map_err(|e| e.to_string())?;
            let w = base.run.end_time;
            (base, None, w, vec![w / 3.0, 2.0 * w / 3.0, w])
        }
    };
    if base.lattice.is_none() || base.bubble.is_empty() {
        return Err(format!(
            "scene `{name}`: a study needs a lattice and at least one bubble (it measures the \
             bubbles)"
        ));
    }
    Ok(standard_plan(name, base, paper, window, times, quick))
}

/// The kinematic viscosity ν (m²/s) of a scene's fluid.
fn viscosity(scene: &Scene) -> f64 {
    scene.fluid.viscosity
}

/// The scene at relaxation time `tau`, Δt = (τ − ½) h²/(3ν) at its h and ν.
pub fn with_tau(scene: &Scene, tau: f64) -> Scene {
    let mut s = scene.clone();
    let nu = viscosity(scene);
    let l = s.lattice.as_mut().expect("a study scene has a lattice");
    l.tau = tau;
    l.dt = (tau - 0.5) * l.spacing * l.spacing / (3.0 * nu);
    s
}

/// The scene at lattice spacing `h` (the domain and the bodies kept in metres), τ kept, Δt
/// following from τ, a marker count scaled so the marker spacing stays the same in h.
pub fn with_spacing(scene: &Scene, h: f64) -> Scene {
    let mut s = scene.clone();
    let old = s
        .lattice
        .as_ref()
        .expect("a study scene has a lattice")
        .spacing;
    if let Some(n) = s.ibm.markers {
        s.ibm.markers = Some(((n as f64) * old / h).round().max(3.0) as u32);
    }
    let l = s.lattice.as_mut().expect("a study scene has a lattice");
    l.spacing = h;
    let tau = l.tau;
    with_tau(&s, tau)
}

/// The standard set of settings around `base` (see the module documentation).
pub fn standard_plan(
    name: &str,
    base: Scene,
    paper: Option<Scene>,
    window: f64,
    times: Vec<f64>,
    quick: bool,
) -> Plan {
    let lat = base.lattice.clone().expect("a study scene has a lattice");
    let (h, tau) = (lat.spacing, lat.tau);
    let r = base.bubble[0].radius;
    let mut settings = Vec::new();
    let mut push = |label: String, axis: Axis, scene: Scene| -> usize {
        settings.push(Setting { label, axis, scene });
        settings.len() - 1
    };
    push("base".into(), Axis::Base, base.clone());

    // τ at fixed h and ν.
    for &t in tau_values(tau, quick)
        .iter()
        .filter(|&&t| (t - tau).abs() > 1e-12)
    {
        push(format!("tau={t}"), Axis::Tau, with_tau(&base, t));
    }

    // h: 2h, (h = base), h/2 = the reference.
    let mm = |h: f64| ebullition_io::output::plot::format_sig(h * 1e3, 3);
    let coarse = push(
        format!("h={}mm", mm(2.0 * h)),
        Axis::Spacing,
        with_spacing(&base, 2.0 * h),
    );
    let reference = push(
        format!("h={}mm", mm(0.5 * h)),
        Axis::Spacing,
        with_spacing(&base, 0.5 * h),
    );

    // Markers: 20, ≈ 2πR/h, ≈ 4πR/h (counts for bubble-only scenes; as spacings in h with
    // grains, so that the grains keep theirs in proportion).
    let circumference = 2.0 * PI * r / h;
    let marker_counts: &[f64] = if quick { &[20.0] } else { &[20.0, 1.0, 0.5] };
    for &m in marker_counts {
        let mut s = base.clone();
        let count = if m >= 2.0 {
            m
        } else {
            (circumference / m).round()
        };
        let label = if base.has_grains() {
            let spacing = circumference / count;
            s.ibm.markers = None;
            s.ibm.marker_spacing = spacing;
            format!(
                "markers={count:.0}(spacing {}h)",
                ebullition_io::output::plot::format_sig(spacing, 3)
            )
        } else {
            s.ibm.markers = Some(count as u32);
            format!("markers={count:.0}")
        };
        push(label, Axis::Markers, s);
    }

    // IBM iterations: 1, 2, 3 passes, CG to tolerance.
    let passes: &[u32] = if quick { &[1] } else { &[1, 2, 3] };
    for &p in passes {
        if base.ibm.method == IbmMethod::Passes && base.ibm.passes == p {
            continue;
        }
        let mut s = base.clone();
        s.ibm.method = IbmMethod::Passes;
        s.ibm.passes = p;
        push(format!("ibm=passes {p}"), Axis::Ibm, s);
    }
    if !quick {
        let mut s = base.clone();
        s.ibm.method = IbmMethod::Cg;
        s.ibm.passes = 100;
        s.ibm.tolerance = 1e-6;
        push("ibm=cg 1e-6".into(), Axis::Ibm, s);
    }

    // Collision operators (TRT also with the paper preset's τ−_max = 10).
    let ops: &[(Operator, Option<f64>)] = if quick {
        &[(Operator::Trt, None)]
    } else {
        &[
            (Operator::Bgk, None),
            (Operator::Trt, None),
            (Operator::Trt, Some(10.0)),
            (Operator::Mrt, None),
        ]
    };
    for &(op, tmax) in ops {
        if op == lat.collision && tmax.is_none_or(|t| t == lat.tau_minus_max) {
            continue;
        }
        let mut s = base.clone();
        let l = s.lattice.as_mut().expect("a lattice");
        l.collision = op;
        if let Some(t) = tmax {
            l.tau_minus_max = t;
        }
        let label = match (op, tmax) {
            (Operator::Bgk, _) => "collision=bgk".to_string(),
            (Operator::Trt, None) => format!("collision=trt(tau-max {})", l.tau_minus_max),
            (Operator::Trt, Some(t)) => format!("collision=trt(tau-max {t})"),
            (Operator::Mrt, _) => format!("collision=mrt(tau-max {})", l.tau_minus_max),
        };
        push(label, Axis::Collision, s);
    }

    // Kernels.
    for k in [KernelChoice::Peskin4, KernelChoice::Roma3] {
        if k == base.ibm.kernel {
            continue;
        }
        let mut s = base.clone();
        s.ibm.kernel = k;
        push(format!("kernel={}", kernel_name(k)), Axis::Kernel, s);
    }

    // Two at a time: the finer markers with CG, and the finer markers with the wider kernel.
    if !quick {
        let fine = (2.0 * circumference).round();
        let mut s = base.clone();
        set_marker_count(&mut s, fine, circumference);
        s.ibm.method = IbmMethod::Cg;
        s.ibm.passes = 100;
        s.ibm.tolerance = 1e-6;
        push(format!("markers={fine:.0}+cg"), Axis::Combo, s);
        let mut s = base.clone();
        set_marker_count(&mut s, fine, circumference);
        s.ibm.kernel = KernelChoice::Peskin4;
        push(format!("markers={fine:.0}+peskin4"), Axis::Combo, s);
    }

    if let Some(p) = paper {
        push("paper".into(), Axis::Paper, p);
    }

    let description = format!(
        "base point: h = {} mm, tau = {tau}, dt = {:.4e} s, {}, {}, {}, {}; one setting changed \
         at a time (two for `combo`); reference: the base point at h = {} mm; window 0..{} s, \
         samples at {} s",
        mm(h),
        lat.dt,
        operator_name(lat.collision),
        markers_text(&base),
        ibm_text(&base),
        kernel_name(base.ibm.kernel),
        mm(0.5 * h),
        window,
        times
            .iter()
            .map(|t| ebullition_io::output::plot::format_sig(*t, 3))
            .collect::<Vec<_>>()
            .join(", ")
    );
    Plan {
        scene_name: name.to_string(),
        description,
        window,
        times,
        settings,
        reference,
        levels: Some([coarse, 0, reference]),
    }
}

/// The τ axis of a study around a base point at `base_tau`. Near ½ (the tube and sand, base
/// τ < 0.55) the set with 0.502 and 0.503 (the τ a fast preset can afford): 0.5001,
/// 0.501, 0.502, 0.503, 0.505, 0.51, 0.52 (quick: 0.503, 0.51). Far from ½ (silt-fast, τ = 1)
/// the set spans both sides of the base: 0.505, 0.51, 0.52, 0.6 (the paper's Δt with water's
/// ν), 0.8, 1.5 (quick: 0.6, 1.5); τ < 0.505 is left out there, for its cost: at silt's
/// h = 10 µm, Δt = (τ − ½) · 3.3e-5 s, so 0.5001 is 1.5 million steps for 5 ms (0.503 already
/// 50 000).
pub fn tau_values(base_tau: f64, quick: bool) -> &'static [f64] {
    match (base_tau < 0.55, quick) {
        (true, true) => &[0.503, 0.51],
        (true, false) => &[0.5001, 0.501, 0.502, 0.503, 0.505, 0.51, 0.52],
        (false, true) => &[0.6, 1.5],
        (false, false) => &[0.505, 0.51, 0.52, 0.6, 0.8, 1.5],
    }
}

/// The floor of the band solid fraction's error scale: one point of solid fraction (a grain
/// of the largest radius in the band is 0.1–0.2 of it in sand and silt), so that a band whose
/// fraction hardly changes in the window does not divide by almost nothing.
pub const SOLID_FRACTION_FLOOR: f64 = 0.01;

/// Sets the marker count (bubble-only scenes) or the equivalent spacing (scenes with grains).
fn set_marker_count(s: &mut Scene, count: f64, circumference: f64) {
    if s.has_grains() {
        s.ibm.markers = None;
        s.ibm.marker_spacing = circumference / count;
    } else {
        s.ibm.markers = Some(count as u32);
    }
}

/// The scene key value of a kernel.
pub fn kernel_name(k: KernelChoice) -> &'static str {
    match k {
        KernelChoice::Peskin4 => "peskin4",
        KernelChoice::Roma3 => "roma3",
        KernelChoice::Hat2 => "hat2",
    }
}

/// The scene key value of an operator.
pub fn operator_name(o: Operator) -> &'static str {
    match o {
        Operator::Bgk => "bgk",
        Operator::Trt => "trt",
        Operator::Mrt => "mrt",
    }
}

/// The markers of a scene: the count, or the spacing in h.
fn markers_text(s: &Scene) -> String {
    match s.ibm.markers {
        Some(n) => format!("{n} markers"),
        None => format!(
            "markers {}h apart",
            ebullition_io::output::plot::format_sig(s.ibm.marker_spacing, 3)
        ),
    }
}

/// The IBM iterations of a scene.
fn ibm_text(s: &Scene) -> String {
    match s.ibm.method {
        IbmMethod::Passes => format!("passes {}", s.ibm.passes),
        IbmMethod::Cg => format!("cg {:e}", s.ibm.tolerance),
    }
}

/// Runs every setting of `plan` (on the current rayon pool) and measures them, telling
/// `progress` how far it is. The settings run cheapest first (by cell updates
/// to the window's end), so a study cut short has its cheap settings; the rows keep plan order.
pub fn run_plan(plan: &Plan, progress: &dyn StudyObserver) -> StudyResult {
    run_plan_with(plan, progress, |_, _| {})
}

/// [`run_plan`], calling `done(k, row)` with the index and the finished row (without errors
/// and front, which need the other runs) of each setting as soon as it has run.
pub fn run_plan_with(
    plan: &Plan,
    bar: &dyn StudyObserver,
    mut done_one: impl FnMut(usize, &Row),
) -> StudyResult {
    let work: Vec<f64> = plan
        .settings
        .iter()
        .map(|s| work_units(s, plan.window))
        .collect();
    let total: f64 = work.iter().sum();
    let mut order: Vec<usize> = (0..plan.settings.len()).collect();
    order.sort_by(|&a, &b| work[a].total_cmp(&work[b]));
    let mut done = 0.0;
    let mut runs: Vec<Option<Run>> = vec![None; plan.settings.len()];
    for (n, &k) in order.iter().enumerate() {
        let s = &plan.settings[k];
        bar.start(n, plan.settings.len(), &s.label);
        let cpu0 = process_cpu_s();
        let (outcome, wall) = run_setting(s, plan, |fraction| {
            bar.update(done + fraction * work[k], total);
        });
        let cpu = process_cpu_s().zip(cpu0).map(|(b, a)| b - a);
        done += work[k];
        bar.update(done, total);
        bar.finished(n, plan.settings.len(), &s.label, &outcome, wall);
        let run = (outcome, wall, cpu);
        done_one(k, &row(plan, k, &run, None, None));
        runs[k] = Some(run);
    }
    assemble(
        plan,
        runs.into_iter()
            .map(|r| r.expect("every setting ran"))
            .collect(),
    )
}

/// One run: its outcome, wall time and CPU time.
type Run = (Outcome, f64, Option<f64>);

/// The relative cost of a setting, for the progress bar: cell updates to the window's end.
fn work_units(s: &Setting, window: f64) -> f64 {
    let (nx, ny) = s.scene.lattice_size().unwrap_or((1, 1));
    (nx * ny) as f64 * (window / s.scene.dt()).ceil()
}

/// Runs one setting to the window's end, sampling the bodies ([`Samples`]); returns the outcome
/// and the wall time. `tick` gets the fraction of the steps done, now and then.
pub fn run_setting(s: &Setting, plan: &Plan, mut tick: impl FnMut(f64)) -> (Outcome, f64) {
    let t0 = Instant::now();
    let mut sim = match Simulation::from_scene(&s.scene) {
        Ok(sim) => sim,
        Err(e) => {
            return (
                Outcome::Failed {
                    message: e.to_string(),
                },
                t0.elapsed().as_secs_f64(),
            );
        }
    };
    let dt = sim.dt_s();
    let end = (plan.window / dt - 1e-9).ceil().max(1.0) as u64;
    let nt = plan.times.len();
    let first = sim.bubble_records();
    let nb = first.len();
    let driven: Vec<bool> = (0..nb)
        .map(|b| {
            s.scene
                .bubble
                .get(b)
                .is_some_and(|e| e.drive == scene::DriveKind::VerticalVelocity)
        })
        .collect();
    let any_driven = driven.iter().any(|&d| d);
    let grains_first = sim.grain_records();
    let band = path_band(&s.scene, &grains_first);
    let bonds0 = sim.intact_bonds().len();
    let mut height = vec![Vec::with_capacity(nt); nb];
    let mut radius = vec![Vec::with_capacity(nt); nb];
    let mut xs = vec![Vec::with_capacity(nt); nb];
    let mut grains: Vec<Vec<[f64; 2]>> = Vec::with_capacity(nt);
    let mut prev: Vec<BubbleRecord> = first.clone();
    let mut prev_grains: Vec<GrainRecord> = grains_first.clone();
    let mut prev_t = sim.time_s();
    // ∫ fy dt, ∫ fy² dt and the time they cover, per bubble, over [first time, last time].
    let (f_lo, f_hi) = (plan.times[0], plan.times[nt - 1]);
    let mut f_int = vec![0.0; nb];
    let mut f2_int = vec![0.0; nb];
    let mut f_time = 0.0;
    let mut next = 0;
    while sim.step_count() < end {
        if let Err(e) = sim.step() {
            let wall = t0.elapsed().as_secs_f64();
            return match e {
                SimulationError::Diverged { step, time_s, .. } => (
                    Outcome::Diverged {
                        step,
                        time_s,
                        message: e.to_string(),
                    },
                    wall,
                ),
                other => (
                    Outcome::Failed {
                        message: other.to_string(),
                    },
                    wall,
                ),
            };
        }
        let t = sim.time_s();
        if any_driven {
            // The force held over the step (prev_t, t], weighted by its overlap with the
            // interval.
            let w = (t.min(f_hi) - prev_t.max(f_lo)).max(0.0);
            if w > 0.0 {
                for (b, r) in sim.bubble_records().iter().enumerate() {
                    f_int[b] += w * r.fy_hydro;
                    f2_int[b] += w * r.fy_hydro * r.fy_hydro;
                }
                f_time += w;
            }
        }
        if next < nt && t + dt >= plan.times[next] {
            let cur = sim.bubble_records();
            let cur_grains = sim.grain_records();
            while next < nt && t >= plan.times[next] - 1e-12 * dt {
                let w = ((plan.times[next] - prev_t) / (t - prev_t)).clamp(0.0, 1.0);
                let lerp = |a: f64, b: f64| a + w * (b - a);
                for b in 0..nb {
                    height[b].push(lerp(prev[b].y, cur[b].y));
                    radius[b].push(lerp(prev[b].radius, cur[b].radius));
                    xs[b].push(lerp(prev[b].x, cur[b].x));
                }
                grains.push(
                    prev_grains
                        .iter()
                        .zip(&cur_grains)
                        .map(|(p, c)| [lerp(p.x, c.x), lerp(p.y, c.y)])
                        .collect(),
                );
                next += 1;
            }
            prev = cur;
            prev_grains = cur_grains;
        }
        prev_t = t;
        if sim.step_count().is_multiple_of(64) {
            tick(sim.step_count() as f64 / end as f64);
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    // Times at or past the last step (rounding) take the last state.
    if next < nt {
        let cur = sim.bubble_records();
        for b in 0..nb {
            while height[b].len() < nt {
                height[b].push(cur[b].y);
                radius[b].push(cur[b].radius);
                xs[b].push(cur[b].x);
            }
        }
        let cur_grains: Vec<[f64; 2]> = sim.grain_records().iter().map(|g| [g.x, g.y]).collect();
        while grains.len() < nt {
            grains.push(cur_grains.clone());
        }
    }
    let span = plan.times[nt - 1] - plan.times[0];
    let rise_velocity = (0..nb)
        .map(|b| {
            if span > 0.0 {
                (height[b][nt - 1] - height[b][0]) / span
            } else {
                0.0
            }
        })
        .collect();
    let grains0: Vec<[f64; 2]> = grains_first.iter().map(|g| [g.x, g.y]).collect();
    let has_grains = !grains0.is_empty();
    let at = |pos: &[[f64; 2]]| -> Vec<GrainRecord> {
        grains_first
            .iter()
            .zip(pos)
            .map(|(g, p)| GrainRecord {
                x: p[0],
                y: p[1],
                ..*g
            })
            .collect()
    };
    let breakages = sim.breakages();
    let samples = Samples {
        height,
        radius,
        height0: first.iter().map(|b| b.y).collect(),
        radius0: first.iter().map(|b| b.radius).collect(),
        rise_velocity,
        driven,
        x: xs,
        x0: first.iter().map(|b| b.x).collect(),
        force_mean: f_int
            .iter()
            .map(|f| if f_time > 0.0 { f / f_time } else { 0.0 })
            .collect(),
        force_rms: f2_int
            .iter()
            .map(|f| {
                if f_time > 0.0 {
                    (f / f_time).sqrt()
                } else {
                    0.0
                }
            })
            .collect(),
        grain_rms_displacement: if has_grains {
            grains.iter().map(|g| rms_distance(g, &grains0)).collect()
        } else {
            Vec::new()
        },
        solid_fraction0: band.map_or(0.0, |b| measure::solid_fraction(&grains_first, &b)),
        solid_fraction: match band {
            Some(b) => grains
                .iter()
                .map(|g| measure::solid_fraction(&at(g), &b))
                .collect(),
            None => Vec::new(),
        },
        bonds0,
        broken_bonds: if bonds0 > 0 {
            plan.times
                .iter()
                .map(|&t| breakages.iter().filter(|b| b.time_s <= t).count() as f64)
                .collect()
        } else {
            Vec::new()
        },
        grains: if has_grains { grains } else { Vec::new() },
        grains0,
    };
    (
        Outcome::Ok {
            samples: Box::new(samples),
        },
        wall,
    )
}

/// The band ahead of the scene's first bubble in which the solid fraction is measured: from the
/// bubble's top at the start up to twice the largest grain radius above it, the bubble's
/// radius plus twice the largest grain radius either side of its centre line (the path band of
/// docs/scenarios.md, started at the bubble). `None` without grains or bubbles.
pub fn path_band(scene: &Scene, grains: &[GrainRecord]) -> Option<measure::Band> {
    let b = scene.bubble.first()?;
    let r_max = grains.iter().map(|g| g.radius).fold(0.0, f64::max);
    (r_max > 0.0).then(|| {
        measure::Band::vertical(
            b.x,
            b.radius + 2.0 * r_max,
            b.y + b.radius,
            b.y + b.radius + 2.0 * r_max,
        )
    })
}

/// The RMS over the points of the distance between `a[g]` and `b[g]` (m); 0 for none.
pub fn rms_distance(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    let n = a.len().min(b.len());
    if n == 0 {
        return 0.0;
    }
    let sum: f64 = a
        .iter()
        .zip(b)
        .map(|(p, q)| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2))
        .sum();
    (sum / n as f64).sqrt()
}

/// The CPU time (s, user + system, all threads) this process has used so far, from
/// `/proc/self/stat` (Linux; clock ticks of 10 ms, the kernel's `USER_HZ`); `None` elsewhere.
pub fn process_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The fields after the command name, which is in parentheses and may contain spaces.
    let rest = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    // utime and stime are fields 14 and 15 of the whole line: 12 and 13 after the name.
    let utime: f64 = fields.get(11)?.parse().ok()?;
    let stime: f64 = fields.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

/// The errors of `s` against the reference `r` (the module documentation defines them).
pub fn errors(s: &Samples, r: &Samples) -> Errors {
    let mut e = Errors {
        height: 0.0,
        radius: 0.0,
        velocity: 0.0,
        x_position: None,
        force: None,
        displacement: None,
        solid_fraction: None,
        bonds: None,
    };
    let bigger = |acc: Option<f64>, v: f64| Some(acc.map_or(v, |a: f64| a.max(v)));
    for b in 0..r.height.len().min(s.height.len()) {
        for k in 0..r.height[b].len().min(s.height[b].len()) {
            let risen = (r.height[b][k] - r.height0[b]).abs().max(r.radius0[b]);
            e.height = e
                .height
                .max((s.height[b][k] - r.height[b][k]).abs() / risen);
            e.radius = e
                .radius
                .max((s.radius[b][k] - r.radius[b][k]).abs() / r.radius[b][k]);
        }
        let v = r.rise_velocity[b];
        let scale = v.abs().max(1e-12);
        e.velocity = e.velocity.max((s.rise_velocity[b] - v).abs() / scale);
        // A driven bubble: its horizontal position and its vertical force.
        if !(r.driven.get(b) == Some(&true) && s.driven.get(b) == Some(&true)) {
            continue;
        }
        for k in 0..r.x[b].len().min(s.x[b].len()) {
            let moved = (r.x[b][k] - r.x0[b]).abs().max(r.radius0[b]);
            e.x_position = bigger(e.x_position, (s.x[b][k] - r.x[b][k]).abs() / moved);
        }
        if r.force_rms[b] > 0.0 {
            let d = (s.force_mean[b] - r.force_mean[b])
                .abs()
                .max((s.force_rms[b] - r.force_rms[b]).abs());
            e.force = bigger(e.force, d / r.force_rms[b]);
        }
    }
    if same_packing(s, r) {
        let nt = r.grains.len().min(s.grains.len());
        for k in 0..nt {
            let moved = rms_distance(&r.grains[k], &r.grains0);
            if moved > 0.0 {
                e.displacement = bigger(
                    e.displacement,
                    rms_distance(&s.grains[k], &r.grains[k]) / moved,
                );
            }
        }
        let change = r
            .solid_fraction
            .iter()
            .map(|f| (f - r.solid_fraction0).abs())
            .fold(SOLID_FRACTION_FLOOR, f64::max);
        for k in 0..r.solid_fraction.len().min(s.solid_fraction.len()) {
            e.solid_fraction = bigger(
                e.solid_fraction,
                (s.solid_fraction[k] - r.solid_fraction[k]).abs() / change,
            );
        }
    }
    if r.bonds0 > 0 && s.bonds0 == r.bonds0 {
        let scale = r.broken_bonds.last().copied().unwrap_or(0.0).max(1.0);
        for k in 0..r.broken_bonds.len().min(s.broken_bonds.len()) {
            e.bonds = bigger(
                e.bonds,
                (s.broken_bonds[k] - r.broken_bonds[k]).abs() / scale,
            );
        }
    }
    e
}

/// Whether two runs started from the same grains (same count, centres within 1 nm): only then
/// are their grain measures compared. Runs without grains have none to compare.
pub fn same_packing(a: &Samples, b: &Samples) -> bool {
    !a.grains0.is_empty()
        && a.grains0.len() == b.grains0.len()
        && a.grains0
            .iter()
            .zip(&b.grains0)
            .all(|(p, q)| (p[0] - q[0]).abs() <= 1e-9 && (p[1] - q[1]).abs() <= 1e-9)
}

/// Richardson extrapolation of one quantity from levels at spacings 2h, h, h/2: the
/// extrapolated value and the observed order (`None`: not monotonically converging, order 1
/// assumed).
pub fn richardson(coarse: f64, middle: f64, fine: f64) -> (f64, Option<f64>) {
    let (d1, d2) = (middle - coarse, fine - middle);
    let observed = (d1 * d2 > 0.0 && d2.abs() < d1.abs()).then(|| (d1 / d2).log2().clamp(0.5, 4.0));
    let p = observed.unwrap_or(1.0);
    (fine + d2 / (2f64.powf(p) - 1.0), observed)
}

/// The observed orders and the quantities of a Richardson estimate.
#[derive(Default)]
struct Tally {
    orders: Vec<f64>,
    assumed: usize,
    quantities: usize,
}

impl Tally {
    /// Extrapolates one scalar quantity; without a coarse level, order 1.
    fn take(&mut self, c: Option<f64>, m: f64, f: f64) -> f64 {
        // Without a coarse level, a "coarse" value that gives order 1 exactly.
        let (x, p) = richardson(c.unwrap_or(m - 2.0 * (f - m)), m, f);
        self.count(p.filter(|_| c.is_some()));
        x
    }

    /// Counts one quantity with its observed order (`None`: order 1 assumed).
    fn count(&mut self, p: Option<f64>) {
        self.quantities += 1;
        match p {
            Some(p) => self.orders.push(p),
            None => self.assumed += 1,
        }
    }
}

/// The reference's estimated error from the levels' samples; without the coarse level (it
/// diverged, or there is none) every quantity takes order 1. The grain field at each time is
/// one quantity: every grain is extrapolated with the order observed from the RMS differences
/// of the levels' fields (2h to h against h to h/2).
pub fn reference_error(
    coarse: Option<&Samples>,
    middle: &Samples,
    fine: &Samples,
) -> ReferenceError {
    let mut t = Tally::default();
    let mut extrapolated = fine.clone();
    let pick = |v: &[f64], k: usize| v.get(k).copied();
    for b in 0..fine.height.len() {
        for k in 0..fine.height[b].len() {
            extrapolated.height[b][k] = t.take(
                coarse.map(|c| c.height[b][k]),
                middle.height[b][k],
                fine.height[b][k],
            );
            extrapolated.radius[b][k] = t.take(
                coarse.map(|c| c.radius[b][k]),
                middle.radius[b][k],
                fine.radius[b][k],
            );
        }
        extrapolated.rise_velocity[b] = t.take(
            coarse.map(|c| c.rise_velocity[b]),
            middle.rise_velocity[b],
            fine.rise_velocity[b],
        );
        if fine.driven.get(b) != Some(&true) {
            continue;
        }
        for k in 0..fine.x[b].len() {
            extrapolated.x[b][k] = t.take(
                coarse.and_then(|c| pick(&c.x[b], k)),
                middle.x[b][k],
                fine.x[b][k],
            );
        }
        extrapolated.force_mean[b] = t.take(
            coarse.map(|c| c.force_mean[b]),
            middle.force_mean[b],
            fine.force_mean[b],
        );
        extrapolated.force_rms[b] = t.take(
            coarse.map(|c| c.force_rms[b]),
            middle.force_rms[b],
            fine.force_rms[b],
        );
    }
    if same_packing(middle, fine) {
        let coarse = coarse.filter(|c| same_packing(c, fine));
        for k in 0..fine.grains.len() {
            let d2 = rms_distance(&fine.grains[k], &middle.grains[k]);
            let d1 = coarse.map(|c| rms_distance(&middle.grains[k], &c.grains[k]));
            let p = d1
                .filter(|&d1| d2 > 0.0 && d1 > d2)
                .map(|d1| (d1 / d2).log2().clamp(0.5, 4.0));
            t.count(p);
            let w = 1.0 / (2f64.powf(p.unwrap_or(1.0)) - 1.0);
            for (x, (f, m)) in extrapolated.grains[k]
                .iter_mut()
                .zip(fine.grains[k].iter().zip(&middle.grains[k]))
            {
                *x = [f[0] + w * (f[0] - m[0]), f[1] + w * (f[1] - m[1])];
            }
        }
        for k in 0..fine.solid_fraction.len() {
            extrapolated.solid_fraction[k] = t.take(
                coarse.and_then(|c| pick(&c.solid_fraction, k)),
                middle.solid_fraction[k],
                fine.solid_fraction[k],
            );
        }
    }
    if fine.bonds0 > 0 && middle.bonds0 == fine.bonds0 {
        let coarse = coarse.filter(|c| c.bonds0 == fine.bonds0);
        for k in 0..fine.broken_bonds.len() {
            extrapolated.broken_bonds[k] = t.take(
                coarse.and_then(|c| pick(&c.broken_bonds, k)),
                middle.broken_bonds[k],
                fine.broken_bonds[k],
            );
        }
    }
    let observed_order = (!t.orders.is_empty()).then(|| {
        t.orders
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &p| {
                (lo.min(p), hi.max(p))
            })
    });
    ReferenceError {
        errors: errors(fine, &extrapolated),
        observed_order,
        assumed_order_one: t.assumed,
        quantities: t.quantities,
    }
}

/// The indices of the Pareto front of (cost, error) points (both minimised; `None` points are
/// left out): those that no other point matches or beats in both with one strictly better.
pub fn pareto_front(points: &[Option<(f64, f64)>]) -> Vec<usize> {
    (0..points.len())
        .filter(|&i| {
            let Some((c, e)) = points[i] else {
                return false;
            };
            !points.iter().enumerate().any(|(j, p)| {
                j != i && p.is_some_and(|(cj, ej)| cj <= c && ej <= e && (cj < c || ej < e))
            })
        })
        .collect()
}

/// The row of setting `k` from its run, with its errors against the reference's samples and
/// the paper's wall time, where they exist.
fn row(
    plan: &Plan,
    k: usize,
    run: &Run,
    reference: Option<&Samples>,
    paper_cost: Option<(f64, Option<f64>)>,
) -> Row {
    let (outcome, wall, cpu) = run;
    let s = &plan.settings[k];
    let l = s
        .scene
        .lattice
        .as_ref()
        .expect("a study scene has a lattice");
    let errors = match (outcome, reference) {
        (Outcome::Ok { samples }, Some(r)) => Some(errors(samples, r)),
        _ => None,
    };
    Row {
        label: s.label.clone(),
        axis: s.axis,
        tau: l.tau,
        dt: l.dt,
        spacing: l.spacing,
        collision: operator_name(l.collision).into(),
        tau_minus_max: l.tau_minus_max,
        markers: match s.scene.ibm.markers {
            Some(n) => n.to_string(),
            None => format!(
                "{}h",
                ebullition_io::output::plot::format_sig(s.scene.ibm.marker_spacing, 3)
            ),
        },
        ibm: ibm_text(&s.scene),
        kernel: kernel_name(s.scene.ibm.kernel).into(),
        steps: planned_steps(plan, k),
        wall_s: *wall,
        cpu_s: *cpu,
        outcome: outcome.clone(),
        errors,
        cost_vs_paper: match (outcome, paper_cost) {
            (Outcome::Ok { .. }, Some((p, _))) => Some(p / wall.max(1e-9)),
            _ => None,
        },
        cost_vs_paper_cpu: match (outcome, paper_cost.and_then(|(_, c)| c), cpu) {
            (Outcome::Ok { .. }, Some(p), Some(c)) => Some(p / c.max(1e-9)),
            _ => None,
        },
        pareto: false,
        reference: k == plan.reference,
    }
}

/// The fluid steps of setting `k` to the window's end.
fn planned_steps(plan: &Plan, k: usize) -> u64 {
    (plan.window / plan.settings[k].scene.dt() - 1e-9)
        .ceil()
        .max(1.0) as u64
}

/// Builds the result rows from the runs (in plan order).
fn assemble(plan: &Plan, runs: Vec<Run>) -> StudyResult {
    let samples = |k: usize| match &runs[k].0 {
        Outcome::Ok { samples } => Some(&**samples),
        _ => None,
    };
    let reference = samples(plan.reference);
    // The paper's cost to the window's end (wall and CPU time): its times, or where it
    // diverged its rate up to the divergence times the planned steps.
    let paper_cost = plan
        .settings
        .iter()
        .position(|s| s.axis == Axis::Paper)
        .and_then(|k| {
            let planned = planned_steps(plan, k) as f64;
            let scale = match &runs[k].0 {
                Outcome::Ok { .. } => 1.0,
                Outcome::Diverged { step, .. } if *step > 0 => planned / *step as f64,
                _ => return None,
            };
            Some((runs[k].1 * scale, runs[k].2.map(|c| c * scale)))
        });
    let reference_error = plan
        .levels
        .and_then(|[c, m, f]| Some(reference_error(samples(c), samples(m)?, samples(f)?)));
    let mut rows: Vec<Row> = (0..runs.len())
        .map(|k| row(plan, k, &runs[k], reference, paper_cost))
        .collect();
    let points: Vec<Option<(f64, f64)>> = rows
        .iter()
        .map(|r| {
            r.errors
                .filter(|_| !r.reference)
                .map(|e| (r.wall_s, e.max()))
        })
        .collect();
    for i in pareto_front(&points) {
        rows[i].pareto = true;
    }
    StudyResult {
        scene: plan.scene_name.clone(),
        description: plan.description.clone(),
        window_s: plan.window,
        times_s: plan.times.clone(),
        reference: plan.settings[plan.reference].label.clone(),
        reference_error,
        rows,
    }
}

/// What a study reports while it runs: a front end's progress display (`()` shows nothing).
pub trait StudyObserver {
    /// Setting `k` of `n` (counted in run order) starts.
    fn start(&self, _k: usize, _n: usize, _label: &str) {}
    /// `done` of `total` work units (cell updates to the window's end) are done.
    fn update(&self, _done: f64, _total: f64) {}
    /// Setting `k` of `n` finished with `outcome` after `wall_s` seconds.
    fn finished(&self, _k: usize, _n: usize, _label: &str, _outcome: &Outcome, _wall_s: f64) {}
}

impl StudyObserver for () {}
