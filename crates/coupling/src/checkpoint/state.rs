//! The dynamic state of a [`Simulation`] as one serde type: what each phase's next step
//! reads and [`Simulation::from_scene`] does not give back (see the [module docs](super)).
//! [`State::of`] takes it, [`State::restore`] puts it into a simulation built from the same
//! scene, after the checkpoint's sizes were checked against that simulation.

use crate::phases::LatticeLoad;
use crate::simulation::Simulation;
use crate::{InternalFluidTerm, LoadFilter};
use ebullition_bubble::{BubbleState, Bubbles};
use ebullition_dem::{DemState, Loads};
use ebullition_ibm::{AccelerationHistory, BodyKinematics, ForcingReport, InternalMoments};
use ebullition_lbm::lattice::LatticeState;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// Why a decoded state cannot be restored: it contradicts itself (a damaged or foreign
/// payload) or it does not fit the simulation built from the scene.
pub(super) enum Failure {
    Format(String),
    Mismatch(String),
}

/// Everything a checkpoint restores, phase by phase.
#[derive(Serialize, Deserialize)]
pub(super) struct State {
    load_filter: LoadFilter,
    fluid: Option<FluidState>,
    grains: Option<GrainState>,
    bubbles: Option<BubblePhaseState>,
    /// The partially saturated cells' loads and internal-fluid history, if bodies are on them.
    solid: Option<SolidState>,
}

/// The fluid: the lattice, the moment buffers (the divergence check reads all of them, and a
/// step may refresh only the rows its bodies need) and the immersed boundary.
#[derive(Serialize, Deserialize)]
struct FluidState {
    lattice: LatticeState,
    rho: Vec<f64>,
    ux: Vec<f64>,
    uy: Vec<f64>,
    immersed: Option<ImmersedState>,
}

/// The immersed boundary's kinematics of the last step, internal-fluid history, loads and
/// report.
#[derive(Serialize, Deserialize)]
struct ImmersedState {
    kinematics: Vec<BodyKinematics>,
    internal_previous: Vec<Option<InternalMoments>>,
    loads: Vec<LatticeLoad>,
    report: ForcingReport,
    internal_term: InternalFluidTerm,
}

/// The grains: the DEM state, then the coupling's loads and histories per grain.
#[derive(Serialize, Deserialize)]
struct GrainState {
    dem: DemState,
    held: Loads,
    marker: Loads,
    previous: Option<(Loads, Loads)>,
    virtual_mass: bool,
    virtual_load: Loads,
    history: Vec<AccelerationHistory>,
    breakage_steps: Vec<u64>,
    response_mass: Vec<[[f64; 3]; 3]>,
    implicit_carry: Loads,
}

/// What the grains' partially saturated cells carry from one step to the next (the cover itself
/// is rebuilt from the grains before every collision).
#[derive(Serialize, Deserialize)]
struct SolidState {
    internal_previous: Option<Vec<(DVec2, f64)>>,
    loads: Vec<LatticeLoad>,
}

/// The bubbles: their states, the integrator's added masses and extra loads, then the
/// coupling's loads, histories, wall damping and dashpot masses.
#[derive(Serialize, Deserialize)]
struct BubblePhaseState {
    states: Vec<BubbleState>,
    added_mass: Vec<f64>,
    extra: Loads,
    contact: Loads,
    contact_before: Loads,
    held: Loads,
    marker: Loads,
    previous: Option<(Loads, Loads)>,
    history: Vec<AccelerationHistory>,
    wall_damping: Vec<f64>,
    response_mass: Vec<[[f64; 3]; 3]>,
    implicit_load: Loads,
    implicit_marker: Loads,
    dashpot_mass: Vec<f64>,
}

impl State {
    /// The state of `sim` (a copy).
    pub(super) fn of(sim: &Simulation) -> Self {
        let fluid = sim.fluid.as_ref().map(|f| FluidState {
            lattice: f.lattice.state(),
            rho: f.buffers.rho.clone(),
            ux: f.buffers.ux.clone(),
            uy: f.buffers.uy.clone(),
            immersed: f.immersed.as_ref().map(|im| ImmersedState {
                kinematics: im.kinematics.clone(),
                internal_previous: im.internal_previous.clone(),
                loads: im.loads.clone(),
                report: im.report,
                internal_term: im.internal_term,
            }),
        });
        let grains = sim.grains.as_ref().map(|g| GrainState {
            dem: g.dem.state(),
            held: g.held.clone(),
            marker: g.marker.clone(),
            previous: g.previous.clone(),
            virtual_mass: g.virtual_mass,
            virtual_load: g.virtual_load.clone(),
            history: g.history.clone(),
            breakage_steps: g.breakage_steps.clone(),
            response_mass: g.response_mass.clone(),
            implicit_carry: g.implicit_carry.clone(),
        });
        let bubbles = sim.bubbles.as_ref().map(|b| BubblePhaseState {
            states: b.bubbles.states(),
            added_mass: b.integrator.added_mass().to_vec(),
            // The integrator has no shared view of its extra load; a clone of a few bubbles'
            // worth.
            extra: b.integrator.clone().extra_mut().clone(),
            contact: b.contact.clone(),
            contact_before: b.contact_before.clone(),
            held: b.held.clone(),
            marker: b.marker.clone(),
            previous: b.previous.clone(),
            history: b.history.clone(),
            wall_damping: b.walls.damping.clone(),
            response_mass: b.response_mass.clone(),
            implicit_load: b.implicit_load.clone(),
            implicit_marker: b.implicit_marker.clone(),
            dashpot_mass: b.dashpot.bubble_mass.clone(),
        });
        State {
            load_filter: sim.load_filter,
            fluid,
            grains,
            bubbles,
            solid: sim.solid.as_ref().map(|s| SolidState {
                internal_previous: s.internal_previous.clone(),
                loads: s.loads.clone(),
            }),
        }
    }

    /// Puts the state into `sim`, built from the checkpoint's scene, whose phases and sizes
    /// were checked against the checkpoint's fixed part; `step` is the saved fluid step.
    pub(super) fn restore(self, sim: &mut Simulation, step: u64) -> Result<(), Failure> {
        sim.load_filter = self.load_filter;
        same("fluid phases", self.fluid.is_some(), sim.fluid.is_some())?;
        if let (Some(s), Some(f)) = (self.fluid, &mut sim.fluid) {
            let n = f.lattice.len();
            f.lattice
                .restore_state(s.lattice)
                .map_err(|e| Failure::Format(format!("the lattice state: {e}")))?;
            for (what, v) in [
                ("density", &s.rho),
                ("velocity x", &s.ux),
                ("velocity y", &s.uy),
            ] {
                sized(&format!("{what} buffer"), v.len(), n)?;
            }
            same(
                "immersed boundaries",
                s.immersed.is_some(),
                f.immersed.is_some(),
            )?;
            if let (Some(si), Some(im)) = (s.immersed, &mut f.immersed) {
                let bodies = im.ibm.bodies();
                sized("body kinematics", si.kinematics.len(), bodies)?;
                sized(
                    "internal-fluid histories",
                    si.internal_previous.len(),
                    bodies,
                )?;
                sized("body loads", si.loads.len(), bodies)?;
                im.kinematics = si.kinematics;
                im.internal_previous = si.internal_previous;
                im.loads = si.loads;
                im.report = si.report;
                im.internal_term = si.internal_term;
                if step > 0 {
                    // The next step clears the cells the last step's stencils spread to:
                    // rebuild those stencils from the last step's kinematics, on scratch
                    // fields.
                    f.buffers.read_moments(&f.lattice);
                    let (mut sx, mut sy) = (vec![0.0; n], vec![0.0; n]);
                    let mut view = f.buffers.view_mut(&mut sx, &mut sy);
                    im.ibm.step(&mut view, &im.kinematics).map_err(|e| {
                        Failure::Mismatch(format!("the saved bodies do not fit the lattice: {e}"))
                    })?;
                }
            }
            (f.buffers.rho, f.buffers.ux, f.buffers.uy) = (s.rho, s.ux, s.uy);
        }
        same("grain phases", self.grains.is_some(), sim.grains.is_some())?;
        if let (Some(s), Some(g)) = (self.grains, &mut sim.grains) {
            let n = g.dem.particles().len();
            sized("grains", s.dem.particles.len(), n)?;
            g.dem
                .restore_state(s.dem)
                .map_err(|e| Failure::Mismatch(e.to_string()))?;
            same("grain virtual-mass flags", s.virtual_mass, g.virtual_mass)?;
            for (what, l) in [
                ("grain held loads", &s.held),
                ("grain marker loads", &s.marker),
                ("grain virtual loads", &s.virtual_load),
                ("grain implicit carry", &s.implicit_carry),
            ] {
                loads(what, l, n)?;
            }
            previous_loads("grain previous loads", &s.previous, n)?;
            sized("grain acceleration histories", s.history.len(), n)?;
            sized("grain response masses", s.response_mass.len(), n)?;
            sized(
                "breakage steps",
                s.breakage_steps.len(),
                g.dem.breakages().len(),
            )?;
            g.held = s.held;
            g.marker = s.marker;
            g.previous = s.previous;
            g.virtual_load = s.virtual_load;
            g.history = s.history;
            g.breakage_steps = s.breakage_steps;
            g.response_mass = s.response_mass;
            g.implicit_carry = s.implicit_carry;
        }
        same(
            "bubble phases",
            self.bubbles.is_some(),
            sim.bubbles.is_some(),
        )?;
        if let (Some(s), Some(b)) = (self.bubbles, &mut sim.bubbles) {
            let n = b.bubbles.len();
            sized("bubbles", s.states.len(), n)?;
            let mut states = s.states;
            for (saved, built) in states.iter_mut().zip(b.bubbles.states()) {
                // The drive is the scene's (fixed for the run); the rest is state.
                saved.drive = built.drive;
            }
            b.bubbles = Bubbles::from_states(b.bubbles.volume(), &states)
                .map_err(|e| Failure::Format(format!("bubble state: {e}")))?;
            sized("bubble added masses", s.added_mass.len(), n)?;
            b.integrator
                .set_added_mass(&s.added_mass)
                .map_err(|e| Failure::Format(format!("bubble added mass: {e}")))?;
            for (what, l) in [
                ("bubble extra loads", &s.extra),
                ("bubble contact loads", &s.contact),
                ("bubble previous contact loads", &s.contact_before),
                ("bubble held loads", &s.held),
                ("bubble marker loads", &s.marker),
                ("bubble implicit loads", &s.implicit_load),
                ("bubble implicit marker loads", &s.implicit_marker),
            ] {
                loads(what, l, n)?;
            }
            previous_loads("bubble previous loads", &s.previous, n)?;
            sized("bubble acceleration histories", s.history.len(), n)?;
            sized("bubble response masses", s.response_mass.len(), n)?;
            *b.integrator.extra_mut() = s.extra;
            b.contact = s.contact;
            b.contact_before = s.contact_before;
            b.held = s.held;
            b.marker = s.marker;
            b.previous = s.previous;
            b.history = s.history;
            b.walls.damping = s.wall_damping;
            b.response_mass = s.response_mass;
            b.implicit_load = s.implicit_load;
            b.implicit_marker = s.implicit_marker;
            b.dashpot.bubble_mass = s.dashpot_mass;
        }
        same(
            "bodies on partially saturated cells",
            self.solid.is_some(),
            sim.solid.is_some(),
        )?;
        if let (Some(saved), Some(solid)) = (self.solid, &mut sim.solid) {
            let n = solid.loads.len();
            sized("partially saturated cells' loads", saved.loads.len(), n)?;
            if let Some(p) = &saved.internal_previous {
                sized(
                    "partially saturated cells' internal-fluid history",
                    p.len(),
                    n,
                )?;
            }
            solid.loads = saved.loads;
            solid.internal_previous = saved.internal_previous;
        }
        sim.step = step;
        Ok(())
    }
}

/// A mismatch unless the checkpoint and the scene agree on `what`.
fn same(what: &str, saved: bool, built: bool) -> Result<(), Failure> {
    if saved == built {
        return Ok(());
    }
    Err(Failure::Mismatch(format!(
        "the checkpoint has {} {what}, the scene {}",
        saved as u8, built as u8
    )))
}

/// A damaged state unless `what` has `n` entries (the sizes were checked already, so a
/// disagreement here is within the payload).
fn sized(what: &str, got: usize, n: usize) -> Result<(), Failure> {
    if got == n {
        return Ok(());
    }
    Err(Failure::Format(format!(
        "the state's {what} have {got} entries, not {n}"
    )))
}

fn loads(what: &str, l: &Loads, n: usize) -> Result<(), Failure> {
    sized(&format!("{what} (forces)"), l.force.len(), n)?;
    sized(&format!("{what} (torques)"), l.torque.len(), n)
}

fn previous_loads(what: &str, p: &Option<(Loads, Loads)>, n: usize) -> Result<(), Failure> {
    p.as_ref().map_or(Ok(()), |(m, i)| {
        loads(what, m, n)?;
        loads(what, i, n)
    })
}
