//! Lagrangian markers in structure-of-arrays form, placed on the circles of the bodies.
//!
//! A body of radius R carries n markers at X_k = X_c + R n̂_k, n̂_k = (cos θ_k, sin θ_k),
//! θ_k = 2π k / n, each with the arc length Δs = 2πR / n as its quadrature weight. The count
//! is fixed when the body is added (from a target spacing, default one lattice spacing, or
//! given explicitly, as the paper's 20); when the radius changes the markers move with it and
//! Δs grows or shrinks. Marker velocity: U + ω × r + Ṙ n̂.

use crate::IbmError;
use crate::body::BodyKinematics;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// How many markers a body carries.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum MarkerSpacing {
    /// As many markers as make the arc length at most `spacing` lattice units (default 1.0).
    Target {
        /// The largest arc length between neighbouring markers (lattice units).
        spacing: f64,
    },
    /// Exactly `count` markers (the paper uses 20).
    Count {
        /// The number of markers on the circle (at least 3).
        count: usize,
    },
}

impl Default for MarkerSpacing {
    fn default() -> Self {
        MarkerSpacing::Target { spacing: 1.0 }
    }
}

impl MarkerSpacing {
    /// The marker count for a circle of `radius` (lattice units).
    pub fn count(self, radius: f64) -> Result<usize, IbmError> {
        match self {
            MarkerSpacing::Target { spacing } => {
                if !(spacing.is_finite() && spacing > 0.0) {
                    return Err(IbmError::BadSpacing { spacing });
                }
                Ok(((TAU * radius / spacing).ceil() as usize).max(3))
            }
            MarkerSpacing::Count { count } => Ok(count),
        }
    }
}

/// The markers of all bodies, structure of arrays, body after body.
#[derive(Clone, Debug, Default)]
pub struct Markers {
    /// Position x (lattice units).
    pub x: Vec<f64>,
    /// Position y.
    pub y: Vec<f64>,
    /// Prescribed velocity x: U + ω × r + Ṙ n̂.
    pub vx: Vec<f64>,
    /// Prescribed velocity y.
    pub vy: Vec<f64>,
    /// Arc length Δs (lattice units).
    pub ds: Vec<f64>,
    /// Outward unit normal x, cos θ_k (fixed per marker).
    pub normal_x: Vec<f64>,
    /// Outward unit normal y, sin θ_k.
    pub normal_y: Vec<f64>,
    /// For each body, the range of its markers.
    pub ranges: Vec<std::ops::Range<usize>>,
}

impl Markers {
    /// The number of markers.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True when there are no markers.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// The number of bodies.
    pub fn bodies(&self) -> usize {
        self.ranges.len()
    }

    /// Reserves room for exactly `bodies` more bodies with `markers` more markers in all, so
    /// that adding them allocates each vector once, at its final length.
    pub(crate) fn reserve_exact(&mut self, bodies: usize, markers: usize) {
        for v in self.columns() {
            v.reserve_exact(markers);
        }
        self.ranges.reserve_exact(bodies);
    }

    /// The seven per-marker vectors.
    fn columns(&mut self) -> [&mut Vec<f64>; 7] {
        [
            &mut self.x,
            &mut self.y,
            &mut self.vx,
            &mut self.vy,
            &mut self.ds,
            &mut self.normal_x,
            &mut self.normal_y,
        ]
    }

    /// Adds a body with `count` markers (placed by the next [`Markers::place`]).
    pub(crate) fn push_body(&mut self, count: usize) {
        let start = self.x.len();
        let end = start + count;
        for v in self.columns() {
            v.resize(end, 0.0);
        }
        for m in 0..count {
            let (sin, cos) = (TAU * m as f64 / count as f64).sin_cos();
            self.normal_x[start + m] = cos;
            self.normal_y[start + m] = sin;
        }
        self.ranges.push(start..end);
    }

    /// Removes every body.
    pub(crate) fn clear(&mut self) {
        for v in self.columns() {
            v.clear();
        }
        self.ranges.clear();
    }

    /// Places the markers of body `b` on its circle with its surface velocity.
    pub(crate) fn place(&mut self, b: usize, body: &BodyKinematics) {
        let range = self.ranges[b].clone();
        let n = range.len();
        let r = body.radius;
        let ds = TAU * r / n as f64;
        for k in range {
            let (c, s) = (self.normal_x[k], self.normal_y[k]);
            let (rx, ry) = (r * c, r * s);
            self.x[k] = body.centre.x + rx;
            self.y[k] = body.centre.y + ry;
            self.vx[k] = body.velocity.x - body.angular_velocity * ry + body.growth_rate * c;
            self.vy[k] = body.velocity.y + body.angular_velocity * rx + body.growth_rate * s;
            self.ds[k] = ds;
        }
    }
}
