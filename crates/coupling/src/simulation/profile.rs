//! Where a simulation's step time goes: [`StepProfile`], the wall time of each stage summed
//! over the steps taken since [`crate::Simulation::set_profiling`] switched it on. Off by
//! default; on, it costs a few clock reads per step.

use std::time::Instant;

/// The wall time of each stage of the coupled step, summed over `steps` steps (seconds).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepProfile {
    /// Steps profiled.
    pub steps: u64,
    /// The whole steps.
    pub total_s: f64,
    /// Stages 1–2: clearing and spreading the force, the forcing passes and the internal-fluid
    /// term, with the separate moments pass where a step needs it (`moments_s`).
    pub forcing_s: f64,
    /// The separate moments pass on the rows near the bodies, over the `moments_reads` steps
    /// that ran it (the first, and the one after each full divergence check); the other steps
    /// take the moments from inside the last collide-and-stream.
    pub moments_s: f64,
    /// Steps that ran the separate moments pass.
    pub moments_reads: u64,
    /// Stage 3: the implicit bodies' response to a unit velocity change.
    pub response_s: f64,
    /// Stages 4–5 less the correction: the sub-cycle of grains and bubbles, the rigid disks,
    /// virtual mass and growth.
    pub bodies_s: f64,
    /// The grains' DEM sub-steps within `bodies_s`.
    pub dem_s: f64,
    /// The implicit bodies' correction of the fluid.
    pub correction_s: f64,
    /// Collide-and-stream with the next step's moments read inside it, over
    /// `stream_moments_steps` steps.
    pub stream_moments_s: f64,
    /// Steps that streamed with the moments.
    pub stream_moments_steps: u64,
    /// Plain collide-and-stream, over `stream_steps` steps (those of a full divergence check
    /// and those without bodies).
    pub stream_s: f64,
    /// Steps that streamed plainly.
    pub stream_steps: u64,
    /// The divergence checks.
    pub checks_s: f64,
    /// The grains' partially saturated cells outside the collision: the cover from the
    /// disks, and each grain's sums of what its cells exchanged.
    pub cover_s: f64,
}

/// A stage's clock: started only while profiling.
pub(super) struct Lap(Option<Instant>);

impl Lap {
    /// Starts a lap when `on`.
    pub fn start(on: bool) -> Self {
        Lap(on.then(Instant::now))
    }

    /// Adds the time since the start to `field` of the profile, if both exist.
    pub fn stop(
        self,
        profile: &mut Option<StepProfile>,
        field: impl FnOnce(&mut StepProfile) -> &mut f64,
    ) {
        if let (Some(t), Some(p)) = (self.0, profile.as_mut()) {
            *field(p) += t.elapsed().as_secs_f64();
        }
    }
}
