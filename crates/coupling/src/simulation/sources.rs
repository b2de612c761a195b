//! The force sources of the sub-cycle: what the grains and the bubbles feel over one DEM
//! sub-step besides their contacts.

use ebullition_bubble::GrainInteraction;
use ebullition_dem::{BodyView, ForceSource, GravityBuoyancy, Loads};

/// The grains' force sources over one sub-step: the held fluid load, gravity with buoyancy,
/// and the bubble–grain forces. The bubble side of each evaluation is kept, and the one before
/// it: velocity Verlet gives a grain ½ (F_{k−1} + F_k) Δt over sub-step k, and the bubble gets
/// exactly that too, so the pair's impulses are equal and opposite sub-step by sub-step.
pub(super) struct GrainSources<'a> {
    pub(super) held: &'a Loads,
    pub(super) virtual_load: Option<&'a Loads>,
    /// The implicit response's carried load (`GrainPhase::implicit_carry`).
    pub(super) carry: Option<&'a Loads>,
    pub(super) gravity: GravityBuoyancy,
    pub(super) bubbles: Option<BubbleSide<'a>>,
}

/// The bubbles as the grains' contact partners: the law, their state, the bubble side of the
/// last two evaluations.
pub(super) struct BubbleSide<'a> {
    pub(super) law: &'a GrainInteraction,
    pub(super) view: BodyView<'a>,
    pub(super) now: &'a mut Loads,
    pub(super) before: &'a mut Loads,
    /// The contact's dashpot (`phases::bubbles::GrainDashpot`), when the bubbles are immersed.
    pub(super) dashpot: Option<&'a crate::phases::bubbles::GrainDashpot>,
}

impl ForceSource for GrainSources<'_> {
    fn accumulate(&mut self, t: f64, grains: &BodyView<'_>, loads: &mut Loads) {
        loads.add_all(self.held);
        if let Some(v) = self.virtual_load {
            loads.add_all(v);
        }
        if let Some(c) = self.carry {
            loads.add_all(c);
        }
        self.gravity.accumulate(t, grains, loads);
        if let Some(b) = &mut self.bubbles {
            std::mem::swap(b.now, b.before);
            b.now.clear();
            b.law.accumulate_both(&b.view, grains, b.now, loads);
            if let Some(d) = b.dashpot {
                d.accumulate(&b.view, grains, b.now, loads);
            }
        }
    }
}

/// The bubbles' force sources over one sub-step: held fluid load, the mean of the last two
/// bubble–grain evaluations (see [`GrainSources`]), gravity with buoyancy, walls, each other.
pub(super) struct BubbleSources<'a> {
    pub(super) held: &'a Loads,
    pub(super) contact: Option<(&'a Loads, &'a Loads)>,
    pub(super) phase_gravity: GravityBuoyancy,
    pub(super) walls: &'a mut crate::phases::bubbles::WallContact,
    pub(super) pairs: ebullition_bubble::BubblePairs,
}

impl ForceSource for BubbleSources<'_> {
    fn accumulate(&mut self, t: f64, bubbles: &BodyView<'_>, loads: &mut Loads) {
        loads.add_all(self.held);
        if let Some((now, before)) = self.contact {
            for i in 0..loads.len() {
                loads.force[i] += 0.5 * (now.force[i] + before.force[i]);
            }
        }
        self.phase_gravity.accumulate(t, bubbles, loads);
        self.walls.accumulate(t, bubbles, loads);
        self.pairs.accumulate(t, bubbles, loads);
    }
}
