//! Boundaries: what each edge of the box is, and the link rules that replace streaming where a
//! population would come from outside the fluid. Which one should I use?
//!
//! - [`EdgeKind::Periodic`] for an open direction (both opposite edges must be periodic);
//! - [`EdgeKind::Wall`] for a no-slip wall, [`EdgeKind::MovingWall`] for a sliding lid;
//! - [`EdgeKind::Velocity`] for an inflow with a prescribed (e.g. parabolic) profile;
//! - [`EdgeKind::Pressure`] for an outflow at a prescribed density (pressure p = ρ/3).
//!
//! All rules are half-way: an edge lies on the cell faces x = 0, x = nx, y = 0, y = ny (h = 1),
//! half a cell beyond the outermost cell centres, like the bounce-back walls around solid cells.
//!
//! - Walls and solid cells: half-way bounce-back, f_q̄(x, t+1) = f*_q(x, t) (Ladd 1994).
//! - Moving wall and velocity edge: f_q̄(x, t+1) = f*_q(x, t) − 6 w_q ρ₀ c_q·u_w, the moving-wall
//!   bounce-back (Ladd 1994; Bouzidi et al. 2001), which imposes u_w at the face, tangential or
//!   normal. ρ₀ is the lattice's reference density.
//! - Pressure edge: anti-bounce-back (Ginzburg, Verhaeghe & d'Humières 2008; Izquierdo &
//!   Fueyo 2008), f_q̄(x, t+1) = −f*_q(x, t) + 2 w_q ρ_w [1 + 4.5 (c_q·u_w)² − 1.5 u_w²], which imposes
//!   ρ_w at the face; u_w is the cell's own velocity, Σ f* c / Σ f*.
//!
//! These play the role of Zou–He velocity/pressure conditions with the half-way geometry of this
//! crate (Zou–He puts the boundary on a node instead).
//!
//! Where a corner link crosses two edges: velocity > wall > pressure. A velocity edge wins so
//! that every inflow cell injects exactly its prescribed mass flux ρ₀ u_w (with the wall winning,
//! the two corner cells of a parabolic inflow would lose 0.4 % of the flux of a 16-cell channel).

pub(crate) mod rules;

use crate::error::{LbmError, finite};
use serde::{Deserialize, Serialize};

/// One edge of the box.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Edge {
    /// x = 0.
    Left,
    /// x = nx.
    Right,
    /// y = 0.
    Bottom,
    /// y = ny.
    Top,
}

impl Edge {
    /// All four, in the order `Edges` stores them.
    pub const ALL: [Edge; 4] = [Edge::Left, Edge::Right, Edge::Bottom, Edge::Top];

    /// Index 0..4 in [`Edge::ALL`].
    pub fn index(self) -> usize {
        match self {
            Edge::Left => 0,
            Edge::Right => 1,
            Edge::Bottom => 2,
            Edge::Top => 3,
        }
    }
}

/// The velocity prescribed on a [`EdgeKind::Velocity`] edge, lattice units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub enum InflowProfile {
    /// The same velocity (u_x, u_y) all along the edge.
    Uniform {
        /// Velocity, lattice units (h/Δt).
        velocity: [f64; 2],
    },
    /// A parabola normal to the edge, zero at the two ends of the edge (walls there) and
    /// `u_max` in the middle: u(s) = 4 u_max s (L − s)/L², s the distance along the edge to the
    /// cell centre, L the edge length. Positive `u_max` points into the box.
    Parabolic {
        /// Centre-line speed, lattice units (h/Δt).
        u_max: f64,
    },
}

/// What one edge of the box is.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub enum EdgeKind {
    /// Periodic: populations leaving here enter at the opposite edge.
    Periodic,
    /// No-slip wall at rest (half-way bounce-back).
    Wall,
    /// Wall moving with a velocity, lattice units (tangential for a sliding lid).
    MovingWall {
        /// Wall velocity (u_x, u_y), lattice units.
        velocity: [f64; 2],
    },
    /// Prescribed velocity (inflow).
    Velocity {
        /// The profile along the edge.
        profile: InflowProfile,
    },
    /// Prescribed density ρ (pressure p = ρ c_s²), outflow.
    Pressure {
        /// Density at the edge, lattice units (≈ 1).
        rho: f64,
    },
}

impl EdgeKind {
    /// Priority where a corner link crosses two edges.
    pub(crate) fn rank(&self) -> u8 {
        match self {
            EdgeKind::Periodic => 0,
            EdgeKind::Pressure { .. } => 1,
            EdgeKind::Wall | EdgeKind::MovingWall { .. } => 2,
            EdgeKind::Velocity { .. } => 3,
        }
    }

    /// True for [`EdgeKind::Periodic`].
    pub fn is_periodic(&self) -> bool {
        matches!(self, EdgeKind::Periodic)
    }
}

/// The four edges of the box. Default: all periodic.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Edges {
    /// The edge x = 0. Default periodic.
    pub left: EdgeKind,
    /// The edge x = nx. Default periodic.
    pub right: EdgeKind,
    /// The edge y = 0. Default periodic.
    pub bottom: EdgeKind,
    /// The edge y = ny. Default periodic.
    pub top: EdgeKind,
}

impl Default for Edges {
    fn default() -> Self {
        Self::periodic()
    }
}

impl Edges {
    /// Fully periodic box.
    pub fn periodic() -> Self {
        Self {
            left: EdgeKind::Periodic,
            right: EdgeKind::Periodic,
            bottom: EdgeKind::Periodic,
            top: EdgeKind::Periodic,
        }
    }

    /// Closed box, no-slip walls all round.
    pub fn closed() -> Self {
        Self {
            left: EdgeKind::Wall,
            right: EdgeKind::Wall,
            bottom: EdgeKind::Wall,
            top: EdgeKind::Wall,
        }
    }

    /// Channel along x: periodic left/right, walls at the bottom and top.
    pub fn channel_x() -> Self {
        Self {
            left: EdgeKind::Periodic,
            right: EdgeKind::Periodic,
            bottom: EdgeKind::Wall,
            top: EdgeKind::Wall,
        }
    }

    /// The kind of one edge.
    pub fn get(&self, edge: Edge) -> &EdgeKind {
        match edge {
            Edge::Left => &self.left,
            Edge::Right => &self.right,
            Edge::Bottom => &self.bottom,
            Edge::Top => &self.top,
        }
    }

    /// True when every edge is periodic.
    pub fn all_periodic(&self) -> bool {
        Edge::ALL.iter().all(|e| self.get(*e).is_periodic())
    }

    /// Checks pairing of periodic edges and the values of the edge parameters.
    pub fn validate(&self) -> Result<(), LbmError> {
        if self.left.is_periodic() != self.right.is_periodic() {
            return Err(LbmError::UnpairedPeriodic { axis: "x" });
        }
        if self.bottom.is_periodic() != self.top.is_periodic() {
            return Err(LbmError::UnpairedPeriodic { axis: "y" });
        }
        for e in Edge::ALL {
            match *self.get(e) {
                EdgeKind::Periodic | EdgeKind::Wall => {}
                EdgeKind::MovingWall { velocity } => {
                    finite("wall velocity x", velocity[0])?;
                    finite("wall velocity y", velocity[1])?;
                }
                EdgeKind::Velocity { profile } => match profile {
                    InflowProfile::Uniform { velocity } => {
                        finite("inflow velocity x", velocity[0])?;
                        finite("inflow velocity y", velocity[1])?;
                    }
                    InflowProfile::Parabolic { u_max } => {
                        finite("inflow u_max", u_max)?;
                    }
                },
                EdgeKind::Pressure { rho } => {
                    if !(rho.is_finite() && rho > 0.0) {
                        return Err(LbmError::InvalidParameter {
                            name: "pressure edge rho",
                            value: rho,
                            hint: "the outflow density must be finite and > 0 (≈ 1)",
                        });
                    }
                }
            }
        }
        Ok(())
    }

    /// The velocity imposed by `edge` at position `s` (cell index along the edge, of `len`
    /// cells), for moving-wall and velocity edges; zero otherwise.
    pub fn velocity_at(&self, edge: Edge, s: usize, len: usize) -> [f64; 2] {
        match *self.get(edge) {
            EdgeKind::MovingWall { velocity } => velocity,
            EdgeKind::Velocity { profile } => match profile {
                InflowProfile::Uniform { velocity } => velocity,
                InflowProfile::Parabolic { u_max } => {
                    let l = len as f64;
                    let x = s as f64 + 0.5;
                    let u = 4.0 * u_max * x * (l - x) / (l * l);
                    match edge {
                        Edge::Left => [u, 0.0],
                        Edge::Right => [-u, 0.0],
                        Edge::Bottom => [0.0, u],
                        Edge::Top => [0.0, -u],
                    }
                }
            },
            _ => [0.0, 0.0],
        }
    }
}
