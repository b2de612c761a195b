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
//!   and ν; the values: [`tau_values`]), τ again at one magic parameter Λ for all of them
//!   ([`tau_lambda`]: along the first τ axis the cap on τ⁻ moves Λ with Δt), the lattice spacing h (×2 and ×½, the domain and the bodies kept in metres, Δt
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
//! - **Per observable** ([`observables`]): each scalar measure (a bubble's rise velocity,
//!   height, radius and lateral drift, a driven bubble's mean and RMS force, the band's solid
//!   fraction, the grains' RMS displacement and the broken bonds at each time) at the three h
//!   levels, with its observed order, its Richardson-extrapolated value and Roache's grid
//!   convergence index as its error bar, or, where the levels oscillate, their spread.
//! - **Over packing seeds** ([`observables::seed_statistics`]): a scene with a packing runs
//!   its base point with [`SEEDS`] seeds ([`Axis::Seed`]: the base's and the next ones), and
//!   each observable gets its mean over them and a 95 % confidence interval of that mean.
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

mod errors;
pub mod observables;
mod plan;
pub mod plot;
pub mod report;
mod runner;

pub use errors::{
    Errors, ReferenceError, SOLID_FRACTION_FLOOR, errors, pareto_front, reference_error,
    richardson, same_packing,
};
pub use plan::{
    Axis, Plan, SEEDS, Setting, TUBE_BASE_TAU, kernel_name, operator_name, plan_for, standard_plan,
    tau_lambda, tau_values, with_spacing, with_tau,
};
pub use runner::{
    StudyObserver, path_band, process_cpu_s, rms_distance, run_plan, run_plan_with, run_setting,
};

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
    /// The time (s) each bubble's top first came within one radius of the domain's top (the
    /// lid), `None` if it did not within the window.
    pub lid_arrival_s: Vec<Option<f64>>,
    /// The largest |ρ/ρ_f − 1| of any fluid cell over the window, sampled every
    /// [`DENSITY_SAMPLE_STEPS`] steps and at the end.
    pub max_density_deviation: f64,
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
    /// Each observable at the three h levels, with its observed order, extrapolated value and
    /// error bar ([`observables`]); empty when the finest level did not finish.
    pub observables: Vec<observables::Observable>,
    /// Each observable of the base point over its packing seeds: mean and 95 % confidence
    /// interval ([`observables::seed_statistics`]); empty without a packing.
    pub seed_statistics: Vec<observables::SeedStatistic>,
    /// One row per setting, in plan order.
    pub rows: Vec<Row>,
}

/// Steps between the fluid samples of [`Samples::max_density_deviation`].
pub const DENSITY_SAMPLE_STEPS: u64 = 25;

/// One run: its outcome, wall time and CPU time.
type Run = (Outcome, f64, Option<f64>);
