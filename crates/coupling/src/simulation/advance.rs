//! [`Simulation::advance`]: many steps, with an interrupt flag that the front end sets.

use super::Simulation;
use crate::SimulationError;
use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};

/// Why [`Simulation::advance`] returned without an error.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Advance {
    /// The target step was reached.
    Done,
    /// The interrupt flag was set: the state is that of the last finished step, and stepping
    /// on continues the run exactly.
    Interrupted,
    /// The callback asked to stop after the step it saw.
    Stopped,
}

impl Simulation {
    /// Steps until the step count reaches `until_step`, calling `after_step` after each step
    /// (to write outputs, to report progress; [`ControlFlow::Break`] stops there).
    ///
    /// `interrupt` is polled before every step: once set, the call returns
    /// [`Advance::Interrupted`] with the state of the last finished step, so that a front end
    /// can save it or step on. The libraries install no signal handler; a front end sets the
    /// flag from its own (the CLI from SIGINT, SIGTERM and SIGHUP).
    ///
    /// ```
    /// use ebullition_coupling::scene::*;
    /// use ebullition_coupling::{Advance, Simulation};
    /// use std::ops::ControlFlow;
    /// use std::sync::atomic::AtomicBool;
    /// let scene = Scene::new("box", Domain::new(0.01, 0.01), Run::new(1e-3))
    ///     .with_lattice(LatticeSection::new(5e-4, 1e-4, 0.53));
    /// let mut sim = Simulation::from_scene(&scene).unwrap();
    /// let stop = AtomicBool::new(false);
    /// let outcome = sim.advance(5, &stop, |_| ControlFlow::Continue(())).unwrap();
    /// assert_eq!((outcome, sim.step_count()), (Advance::Done, 5));
    /// stop.store(true, std::sync::atomic::Ordering::SeqCst);
    /// let outcome = sim.advance(10, &stop, |_| ControlFlow::Continue(())).unwrap();
    /// assert_eq!((outcome, sim.step_count()), (Advance::Interrupted, 5));
    /// ```
    pub fn advance(
        &mut self,
        until_step: u64,
        interrupt: &AtomicBool,
        mut after_step: impl FnMut(&Simulation) -> ControlFlow<()>,
    ) -> Result<Advance, SimulationError> {
        while self.step_count() < until_step {
            if interrupt.load(Ordering::SeqCst) {
                return Ok(Advance::Interrupted);
            }
            self.step()?;
            if after_step(self).is_break() {
                return Ok(Advance::Stopped);
            }
        }
        Ok(Advance::Done)
    }
}
