//! Bubble–grain and bubble–wall interaction: the contact law of eq. 26, the capillary force of
//! eqs. 3–4 and, as an option, the detachment force of eqs. 24–25.
//!
//! Which one should I use? The paper's choice, and the default: [`GrainContact::Linear`]
//! (F = α k_n δ, eq. 26, with α = 0.1 and k_n the grains' normal stiffness) together with the
//! capillary force ([`crate::capillary`]). [`GrainContact::LaplacePressure`] (eqs. 24–25)
//! reproduces the paper's finding that the inner pressure alone is too weak.
//!
//! For a bubble at X_b (radius R_b) and a grain at X_p (radius R_p), d = |X_p − X_b| and the
//! overlap δ = R_b + R_p − d. While δ > 0 (a three-phase contact exists) the bubble feels,
//! along n = (X_p − X_b)/d,
//!
//! F_bubble = (F_C(φ) − F_rep) n,
//!
//! with F_C the capillary force (attractive; zero if the circles do not cross) and F_rep the
//! repulsive contact (α k_n δ) or detachment force; the grain feels exactly −F_bubble (the same
//! numbers, negated, so momentum is conserved to round-off). All forces are central: no torque.
//! Contact forces are per disk of thickness b, like `dem`'s (k_n in N/m per disk); the
//! capillary force is per body and not scaled by b (see [`crate::capillary`]).
//!
//! Bubbles and grains are two sets of bodies, and `dem`'s [`ForceSource`] acts on one set; so a
//! [`GrainInteraction`] offers two sources, [`GrainInteraction::on_bubbles`] (given the grains)
//! and [`GrainInteraction::on_grains`] (given the bubbles), plus
//! [`GrainInteraction::accumulate_both`] that fills both in one pass. Evaluate both from the same
//! state, before either set moves. The pair search is direct (every bubble against every
//! grain): bubbles are few.
//!
//! ```
//! use ebullition_bubble::contact::{GrainInteraction, GrainInteractionConfig};
//! use ebullition_bubble::capillary::CapillaryConfig;
//! use ebullition_dem::force::{BodyView, ForceSource, Loads, Volume};
//! use glam::DVec2;
//!
//! let law = GrainInteraction::new(&GrainInteractionConfig {
//!     capillary: Some(CapillaryConfig::default()),
//!     ..Default::default()
//! }, Volume::default())?;
//! // A bubble of radius 1 mm overlapping a grain of radius 2 mm below it by 1 µm.
//! let (xb, vb, wb, rb, mb) = ([DVec2::new(0.0, 2.999e-3)], [DVec2::ZERO], [0.0], [1e-3], [3e-4]);
//! let (xg, vg, wg, rg, mg) = ([DVec2::ZERO], [DVec2::ZERO], [0.0], [2e-3], [0.03]);
//! let bubbles = BodyView::new(&xb, &vb, &wb, &rb, &mb);
//! let grains = BodyView::new(&xg, &vg, &wg, &rg, &mg);
//! let (mut on_b, mut on_g) = (Loads::new(1), Loads::new(1));
//! law.on_bubbles(grains).accumulate(0.0, &bubbles, &mut on_b);
//! law.on_grains(bubbles).accumulate(0.0, &grains, &mut on_g);
//! assert_eq!(on_b.force[0], -on_g.force[0]);
//! // α k_n δ = 0.1 × 5e7 N/m × 1 µm = 5 N pushes the bubble up; capillarity is far weaker.
//! assert!((on_b.force[0].y - 5.0).abs() < 1e-3);
//! # Ok::<(), ebullition_bubble::BubbleError>(())
//! ```

use crate::capillary::{Capillary, CapillaryConfig, contact_line_angle};
use crate::detachment::laplace_detachment_force;
use crate::error::{BubbleError, non_negative, positive};
use ebullition_dem::force::{BodyView, ForceSource, Loads, Volume};
use glam::DVec2;

/// The linear contact law of eq. 26, F = α k_n δ (N per disk of thickness b).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearContact {
    /// Reduction factor α (dimensionless, ≥ 0; 0 switches the contact off). Default: `0.1`
    /// (the paper gives none; docs/model.md §5).
    #[serde(default = "default_alpha")]
    pub alpha: f64,
    /// The grains' normal stiffness k_n (N/m per disk, ≥ 0). Default: `5.0e7` (the paper's
    /// sand and unbonded silt).
    #[serde(default = "default_stiffness")]
    pub normal_stiffness: f64,
}

fn default_alpha() -> f64 {
    0.1
}
fn default_stiffness() -> f64 {
    5.0e7
}

impl Default for LinearContact {
    fn default() -> Self {
        Self {
            alpha: default_alpha(),
            normal_stiffness: default_stiffness(),
        }
    }
}

impl LinearContact {
    /// Checks α ≥ 0 and k_n ≥ 0, both finite.
    pub fn validate(&self) -> Result<(), BubbleError> {
        non_negative("alpha", self.alpha)?;
        non_negative("normal_stiffness", self.normal_stiffness)?;
        Ok(())
    }

    /// The effective stiffness α k_n (N/m).
    #[inline]
    pub fn stiffness(&self) -> f64 {
        self.alpha * self.normal_stiffness
    }
}

/// How bubble and grain push each other apart while they overlap.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub enum GrainContact {
    /// No repulsion (only the capillary force, if enabled).
    None,
    /// F = α k_n δ (eq. 26): the paper's choice and the default.
    Linear(LinearContact),
    /// The inner-pressure detachment force of eqs. 24–25 ([`crate::detachment`]).
    LaplacePressure {
        /// Surface tension T (N/m), > 0. The paper's value is 0.0756.
        surface_tension: f64,
    },
}

impl Default for GrainContact {
    /// [`GrainContact::Linear`] with α = 0.1, k_n = 5e7 N/m.
    fn default() -> Self {
        GrainContact::Linear(LinearContact::default())
    }
}

/// Configuration of the bubble–grain interaction.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GrainInteractionConfig {
    /// The repulsive law. Default: [`GrainContact::Linear`] with α = 0.1, k_n = 5e7 N/m.
    #[serde(default)]
    pub contact: GrainContact,
    /// The capillary law; absent (`None`) for no capillary force. Default: `None`.
    #[serde(default)]
    pub capillary: Option<CapillaryConfig>,
}

/// The forces between one bubble and one grain that overlap.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairForce {
    /// Force on the bubble (N); the grain gets its negative.
    pub on_bubble: DVec2,
    /// Overlap δ = R_b + R_p − d (m), > 0.
    pub overlap: f64,
    /// Contact-line angle φ (rad), `None` when the circles do not cross (one inside the other).
    pub contact_line_angle: Option<f64>,
    /// Capillary force F_C (N, positive pulls together).
    pub capillary: f64,
    /// Repulsive force (N, ≥ 0): α k_n δ or the detachment force.
    pub repulsion: f64,
}

/// A checked bubble–grain interaction law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GrainInteraction {
    contact: GrainContact,
    capillary: Option<Capillary>,
    volume: Volume,
}

impl GrainInteraction {
    /// Checks `config` for bubbles whose volume follows from their radius by `volume` (disks:
    /// eqs. 3 and 24; spheres: eqs. 4 and 25).
    pub fn new(config: &GrainInteractionConfig, volume: Volume) -> Result<Self, BubbleError> {
        match config.contact {
            GrainContact::None => {}
            GrainContact::Linear(c) => c.validate()?,
            GrainContact::LaplacePressure { surface_tension } => {
                positive("surface_tension", surface_tension)?;
            }
        }
        let capillary = config
            .capillary
            .map(|c| Capillary::new(&c, volume))
            .transpose()?;
        Ok(Self {
            contact: config.contact,
            capillary,
            volume,
        })
    }

    /// The capillary law, if enabled.
    pub fn capillary(&self) -> Option<&Capillary> {
        self.capillary.as_ref()
    }

    /// The repulsive law.
    pub fn contact(&self) -> GrainContact {
        self.contact
    }

    /// The forces between a bubble at `x_b` of radius `r_b` and a grain at `x_g` of radius
    /// `r_g` (SI), or `None` when they do not overlap. Concentric circles (d = 0) have no line
    /// of centres and get zero force.
    #[inline]
    pub fn pair(&self, x_b: DVec2, r_b: f64, x_g: DVec2, r_g: f64) -> Option<PairForce> {
        let sep = x_g - x_b;
        let reach = r_b + r_g;
        let d2 = sep.length_squared();
        if d2 >= reach * reach {
            return None;
        }
        let d = d2.sqrt();
        let overlap = reach - d;
        let phi = contact_line_angle(r_g, r_b, d);
        let capillary = match (self.capillary, phi) {
            (Some(c), Some(phi)) => c.force(r_g, phi),
            _ => 0.0,
        };
        let repulsion = match self.contact {
            GrainContact::None => 0.0,
            GrainContact::Linear(c) => c.stiffness() * overlap,
            GrainContact::LaplacePressure { surface_tension } => phi.map_or(0.0, |phi| {
                laplace_detachment_force(self.volume, surface_tension, r_b, r_g, phi)
            }),
        };
        let n = if d > 0.0 { sep / d } else { DVec2::ZERO };
        Some(PairForce {
            on_bubble: (capillary - repulsion) * n,
            overlap,
            contact_line_angle: phi,
            capillary,
            repulsion,
        })
    }

    /// Adds the forces of every bubble–grain pair to both accumulators in one pass (bubble `i`
    /// gets `f`, grain `j` gets `−f`).
    ///
    /// # Panics
    /// If an accumulator's length differs from its set's.
    pub fn accumulate_both(
        &self,
        bubbles: &BodyView<'_>,
        grains: &BodyView<'_>,
        bubble_loads: &mut Loads,
        grain_loads: &mut Loads,
    ) {
        assert_eq!(bubble_loads.len(), bubbles.len(), "bubble loads length");
        assert_eq!(grain_loads.len(), grains.len(), "grain loads length");
        for i in 0..bubbles.len() {
            for j in 0..grains.len() {
                if let Some(p) = self.pair(
                    bubbles.position[i],
                    bubbles.radius[i],
                    grains.position[j],
                    grains.radius[j],
                ) {
                    bubble_loads.add(i, p.on_bubble, 0.0);
                    grain_loads.add(j, -p.on_bubble, 0.0);
                }
            }
        }
    }

    /// The force source acting on the bubbles, given the grains.
    pub fn on_bubbles<'a>(&'a self, grains: BodyView<'a>) -> OnBubbles<'a> {
        OnBubbles { law: self, grains }
    }

    /// The force source acting on the grains, given the bubbles (the reaction of
    /// [`GrainInteraction::on_bubbles`]).
    pub fn on_grains<'a>(&'a self, bubbles: BodyView<'a>) -> OnGrains<'a> {
        OnGrains { law: self, bubbles }
    }
}

/// The bubble–grain forces on the bubbles ([`GrainInteraction::on_bubbles`]).
#[derive(Clone, Copy, Debug)]
pub struct OnBubbles<'a> {
    law: &'a GrainInteraction,
    grains: BodyView<'a>,
}

impl ForceSource for OnBubbles<'_> {
    fn accumulate(&mut self, _t: f64, bubbles: &BodyView<'_>, loads: &mut Loads) {
        let g = &self.grains;
        for i in 0..bubbles.len() {
            for j in 0..g.len() {
                if let Some(p) = self.law.pair(
                    bubbles.position[i],
                    bubbles.radius[i],
                    g.position[j],
                    g.radius[j],
                ) {
                    loads.add(i, p.on_bubble, 0.0);
                }
            }
        }
    }
}

/// The bubble–grain forces on the grains ([`GrainInteraction::on_grains`]).
#[derive(Clone, Copy, Debug)]
pub struct OnGrains<'a> {
    law: &'a GrainInteraction,
    bubbles: BodyView<'a>,
}

impl ForceSource for OnGrains<'_> {
    fn accumulate(&mut self, _t: f64, grains: &BodyView<'_>, loads: &mut Loads) {
        let b = &self.bubbles;
        for i in 0..b.len() {
            for j in 0..grains.len() {
                if let Some(p) = self.law.pair(
                    b.position[i],
                    b.radius[i],
                    grains.position[j],
                    grains.radius[j],
                ) {
                    loads.add(j, -p.on_bubble, 0.0);
                }
            }
        }
    }
}

/// Configuration of the walls of a rectangular box, min ≤ x, y ≤ max, that bubbles bounce off
/// with the linear law of eq. 26 (α k_n δ, δ the bubble's overlap with the wall).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallsConfig {
    /// Lower-left corner (m); a component may be `-inf` for no wall on that side. Default:
    /// `[0.0, 0.0]`.
    #[serde(default)]
    pub min: DVec2,
    /// Upper-right corner (m); a component may be `inf` for no wall on that side. Required.
    pub max: DVec2,
    /// The contact law against the walls. Default: α = 0.1, k_n = 5e7 N/m.
    #[serde(default)]
    pub contact: LinearContact,
}

/// Checked box walls: a [`ForceSource`] on the bubbles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Walls {
    min: DVec2,
    max: DVec2,
    stiffness: f64,
}

impl Walls {
    /// Checks `config`: no NaN, min < max on both axes, a valid contact law.
    pub fn new(config: &WallsConfig) -> Result<Self, BubbleError> {
        config.contact.validate()?;
        for (name, lo, hi) in [
            ("walls.min.x", config.min.x, config.max.x),
            ("walls.min.y", config.min.y, config.max.y),
        ] {
            if lo.is_nan() || hi.is_nan() || lo >= hi {
                return Err(BubbleError::InvalidParameter {
                    name,
                    value: lo,
                    expected: "below the matching component of walls.max (and not NaN)",
                });
            }
        }
        Ok(Self {
            min: config.min,
            max: config.max,
            stiffness: config.contact.stiffness(),
        })
    }

    /// The wall force (N) on a bubble at `x` of radius `r`: α k_n δ into the box from each wall
    /// it overlaps.
    #[inline]
    pub fn force(&self, x: DVec2, r: f64) -> DVec2 {
        let k = self.stiffness;
        let push = |gap: f64| if gap < r { k * (r - gap) } else { 0.0 };
        DVec2::new(
            push(x.x - self.min.x) - push(self.max.x - x.x),
            push(x.y - self.min.y) - push(self.max.y - x.y),
        )
    }
}

impl ForceSource for Walls {
    fn accumulate(&mut self, _t: f64, bubbles: &BodyView<'_>, loads: &mut Loads) {
        for i in 0..bubbles.len() {
            loads.add(i, self.force(bubbles.position[i], bubbles.radius[i]), 0.0);
        }
    }
}

/// Bubble–bubble contact within one set: the linear law α k_n δ between every overlapping pair
/// (the paper's F_D also names bubble–bubble collisions; there is no coalescence), equal and
/// opposite, central. A [`ForceSource`] on the bubbles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BubblePairs {
    stiffness: f64,
}

impl BubblePairs {
    /// Checks `contact` (α ≥ 0, k_n ≥ 0).
    pub fn new(contact: &LinearContact) -> Result<Self, BubbleError> {
        contact.validate()?;
        Ok(Self {
            stiffness: contact.stiffness(),
        })
    }
}

impl ForceSource for BubblePairs {
    fn accumulate(&mut self, _t: f64, bubbles: &BodyView<'_>, loads: &mut Loads) {
        let n = bubbles.len();
        for i in 0..n {
            for j in i + 1..n {
                let sep = bubbles.position[j] - bubbles.position[i];
                let reach = bubbles.radius[i] + bubbles.radius[j];
                let d2 = sep.length_squared();
                if d2 >= reach * reach || d2 == 0.0 {
                    continue;
                }
                let d = d2.sqrt();
                let f = self.stiffness * (reach - d) * (sep / d);
                loads.add(i, -f, 0.0);
                loads.add(j, f, 0.0);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn walls_push_inwards_by_alpha_k_delta() {
        let w = Walls::new(&WallsConfig {
            min: DVec2::ZERO,
            max: DVec2::new(1.0, 2.0),
            contact: LinearContact {
                alpha: 0.5,
                normal_stiffness: 10.0,
            },
        })
        .unwrap();
        assert_eq!(w.force(DVec2::new(0.5, 1.0), 0.1), DVec2::ZERO);
        let f = w.force(DVec2::new(0.05, 1.97), 0.1);
        assert_abs_diff_eq!(f.x, 5.0 * 0.05, epsilon = 1e-15);
        assert_abs_diff_eq!(f.y, -5.0 * 0.07, epsilon = 1e-14);
    }

    #[test]
    fn overlapping_bubbles_repel_equally() {
        let mut pairs = BubblePairs::new(&LinearContact {
            alpha: 1.0,
            normal_stiffness: 2.0,
        })
        .unwrap();
        let x = [DVec2::ZERO, DVec2::new(1.5, 0.0), DVec2::new(10.0, 0.0)];
        let (v, w, r, m) = ([DVec2::ZERO; 3], [0.0; 3], [1.0; 3], [1.0; 3]);
        let view = BodyView::new(&x, &v, &w, &r, &m);
        let mut loads = Loads::new(3);
        pairs.accumulate(0.0, &view, &mut loads);
        assert_eq!(loads.force[0], DVec2::new(-1.0, 0.0));
        assert_eq!(loads.force[1], DVec2::new(1.0, 0.0));
        assert_eq!(loads.force[2], DVec2::ZERO);
    }

    #[test]
    fn inverted_walls_are_an_error() {
        let cfg = WallsConfig {
            min: DVec2::new(1.0, 0.0),
            max: DVec2::new(1.0, 1.0),
            contact: LinearContact::default(),
        };
        assert!(matches!(
            Walls::new(&cfg),
            Err(BubbleError::InvalidParameter { .. })
        ));
    }

    #[test]
    fn laplace_option_repels_and_linear_is_alpha_k_delta() {
        let lap = GrainInteraction::new(
            &GrainInteractionConfig {
                contact: GrainContact::LaplacePressure {
                    surface_tension: 0.0756,
                },
                capillary: None,
            },
            Volume::default(),
        )
        .unwrap();
        let p = lap
            .pair(DVec2::new(0.0, 1.9e-3), 1e-3, DVec2::ZERO, 1e-3)
            .unwrap();
        assert!(p.on_bubble.y > 0.0 && p.on_bubble.x == 0.0);
        let lin =
            GrainInteraction::new(&GrainInteractionConfig::default(), Volume::default()).unwrap();
        let p = lin
            .pair(DVec2::new(1.9e-3, 0.0), 1e-3, DVec2::ZERO, 1e-3)
            .unwrap();
        assert_abs_diff_eq!(p.on_bubble.x, 0.1 * 5e7 * 1e-4, epsilon = 1e-9);
        assert!(
            lin.pair(DVec2::new(2.1e-3, 0.0), 1e-3, DVec2::ZERO, 1e-3)
                .is_none()
        );
    }
}
