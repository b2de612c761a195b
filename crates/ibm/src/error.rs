//! The crate's error type.

use thiserror::Error;

/// What can go wrong when immersed-boundary bodies, markers or field views are set up or
/// stepped. Each variant names the body (its index in the order the bodies were added) and
/// says how to fix the input.
#[derive(Clone, Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum IbmError {
    /// A body's radius is zero, negative or not finite.
    #[error(
        "body {body}: radius {radius} (lattice units) is not positive; give every body a radius > 0"
    )]
    NonPositiveRadius {
        /// The body's index.
        body: usize,
        /// The radius it had.
        radius: f64,
    },
    /// A body's centre lies outside the grid along an axis that is not periodic.
    #[error(
        "body {body}: centre ({x}, {y}) lies outside the {nx} x {ny} grid along a non-periodic axis; \
         move it inside [0, nx] x [0, ny] (lattice units) or make that axis periodic"
    )]
    BodyOutsideGrid {
        /// The body's index.
        body: usize,
        /// Centre, x (lattice units).
        x: f64,
        /// Centre, y (lattice units).
        y: f64,
        /// Grid size along x.
        nx: usize,
        /// Grid size along y.
        ny: usize,
    },
    /// A body would carry fewer than three markers.
    #[error(
        "body {body}: {count} markers are too few to describe a circle; ask for at least 3 \
         (or a marker spacing of at most a third of the circumference)"
    )]
    TooFewMarkers {
        /// The body's index.
        body: usize,
        /// The number of markers asked for.
        count: usize,
    },
    /// The markers of a body are further apart than the kernel reaches, so fluid passes between
    /// them unseen.
    #[error(
        "body {body}: marker spacing {spacing:.3} exceeds the {kernel} kernel's support of {support} \
         cells; use more markers (a spacing of at most 1 cell is recommended) or a wider kernel"
    )]
    SpacingAboveSupport {
        /// The body's index.
        body: usize,
        /// The arc length between markers (lattice units).
        spacing: f64,
        /// The kernel's name.
        kernel: &'static str,
        /// The kernel's support width (lattice units).
        support: f64,
    },
    /// A target marker spacing that is not positive and finite.
    #[error("marker spacing {spacing} is not positive; give a spacing in (0, 1] lattice units")]
    BadSpacing {
        /// The spacing asked for.
        spacing: f64,
    },
    /// The grid is smaller than the kernel's support along an axis, or the slices handed in do
    /// not match it.
    #[error(
        "field view does not fit: {what}; pass slices of length nx*ny with nx, ny at least the \
         kernel support"
    )]
    BadView {
        /// What did not match.
        what: String,
    },
    /// The bodies handed to a step are not the ones the markers were built for.
    #[error(
        "{given} bodies given to the step, but markers were built for {expected}; add or remove \
         bodies with `add_body` / `clear` before stepping"
    )]
    BodyCountChanged {
        /// Bodies the markers were built for.
        expected: usize,
        /// Bodies given.
        given: usize,
    },
    /// A parameter of the configuration is out of range.
    #[error("IBM configuration: {what}")]
    BadConfig {
        /// What is wrong and how to fix it.
        what: String,
    },
}
