//! The shared force vocabulary: a read-only view of a set of bodies, a force/torque
//! accumulator, and the [`ForceSource`] trait.
//!
//! Grains and bubbles are both "bodies": circles (disks of thickness b, or spheres) with a
//! position, velocity, angular velocity, radius and mass, all in SI units. Anything that
//! pushes on them for a step — gravity with buoyancy, the hydrodynamic force handed in by the
//! fluid coupling, a capillary law, contacts, a prescribed drive — is a [`ForceSource`] that
//! *adds* to a [`Loads`] accumulator. The integrator clears the accumulator, asks each source
//! in turn, and then advances the bodies.
//!
//! Which one should I use?
//! - no external force at all: `()` (costs nothing);
//! - gravity and buoyancy, (ρ_b − ρ_f) V g per body: [`GravityBuoyancy`];
//! - the same force and torque on every body (a drive, a test load): [`ConstantForce`];
//! - per-body forces computed elsewhere and held over a step (the hydrodynamic force of the
//!   immersed boundary, held over the DEM sub-steps): a [`Loads`] is itself a source;
//! - several at once: a tuple `(a, b)` or a `Vec<Box<dyn ForceSource + Send>>`.
//!
//! ```
//! use ebullition_dem::force::{BodyView, ConstantForce, ForceSource, GravityBuoyancy, Loads, Volume};
//! use glam::DVec2;
//!
//! // One quartz disk of radius 2 mm, thickness 1 m, at rest, in water.
//! let r = 2e-3;
//! let m = 2650.0 * std::f64::consts::PI * r * r;
//! let (x, v, w, rad, mass) = ([DVec2::ZERO], [DVec2::ZERO], [0.0], [r], [m]);
//! let bodies = BodyView::new(&x, &v, &w, &rad, &mass);
//!
//! let mut gravity = GravityBuoyancy::new(DVec2::new(0.0, -9.81), 1000.0, Volume::Disk { thickness_m: 1.0 });
//! let mut push = ConstantForce { force: DVec2::new(1e-3, 0.0), torque: 0.0 };
//! let mut loads = Loads::new(bodies.len());
//! (&mut gravity, &mut push).accumulate(0.0, &bodies, &mut loads);
//!
//! let expected_fy = -(2650.0 - 1000.0) * std::f64::consts::PI * r * r * 9.81;
//! assert!((loads.force[0].y - expected_fy).abs() < 1e-12);
//! assert_eq!(loads.force[0].x, 1e-3);
//! ```

use glam::DVec2;

/// Sets at least this large are processed in parallel (elementwise, so the result does not
/// depend on the thread count).
const PARALLEL_MIN: usize = 4096;

/// A read-only kinematic view of a set of bodies (grains or bubbles), in SI units.
///
/// All slices have the same length, one entry per body; [`BodyView::new`] checks that.
#[derive(Clone, Copy, Debug)]
pub struct BodyView<'a> {
    /// Centre positions (m).
    pub position: &'a [DVec2],
    /// Centre velocities (m/s).
    pub velocity: &'a [DVec2],
    /// Angular velocities, counter-clockwise positive (rad/s).
    pub angular_velocity: &'a [f64],
    /// Radii (m): the contact radius.
    pub radius: &'a [f64],
    /// Masses (kg): per disk of thickness b (the crate's out-of-plane convention).
    pub mass: &'a [f64],
}

impl<'a> BodyView<'a> {
    /// A view of `position.len()` bodies.
    ///
    /// # Panics
    /// If the slices do not all have the same length (a programming error, not bad input).
    pub fn new(
        position: &'a [DVec2],
        velocity: &'a [DVec2],
        angular_velocity: &'a [f64],
        radius: &'a [f64],
        mass: &'a [f64],
    ) -> Self {
        let n = position.len();
        assert!(
            velocity.len() == n
                && angular_velocity.len() == n
                && radius.len() == n
                && mass.len() == n,
            "BodyView: slices of different lengths (positions {n}, velocities {}, angular velocities {}, radii {}, masses {})",
            velocity.len(),
            angular_velocity.len(),
            radius.len(),
            mass.len()
        );
        Self {
            position,
            velocity,
            angular_velocity,
            radius,
            mass,
        }
    }

    /// The number of bodies.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// True when the view holds no body.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }
}

/// A force and torque accumulator, one entry per body (N and N·m, per disk of thickness b).
///
/// Sources *add* to it; whoever owns the step calls [`Loads::clear`] first.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Loads {
    /// Force on each body (N).
    pub force: Vec<DVec2>,
    /// Torque on each body, counter-clockwise positive (N·m).
    pub torque: Vec<f64>,
}

impl Loads {
    /// Zero loads for `n` bodies.
    pub fn new(n: usize) -> Self {
        Self {
            force: vec![DVec2::ZERO; n],
            torque: vec![0.0; n],
        }
    }

    /// The number of bodies.
    pub fn len(&self) -> usize {
        self.force.len()
    }

    /// True when there are no bodies.
    pub fn is_empty(&self) -> bool {
        self.force.is_empty()
    }

    /// Sets every force and torque to zero (keeps the length). Large sets are cleared in
    /// parallel.
    pub fn clear(&mut self) {
        if self.force.len() >= PARALLEL_MIN {
            use rayon::prelude::*;
            self.force
                .par_chunks_mut(PARALLEL_MIN)
                .for_each(|c| c.fill(DVec2::ZERO));
            self.torque
                .par_chunks_mut(PARALLEL_MIN)
                .for_each(|c| c.fill(0.0));
        } else {
            self.force.fill(DVec2::ZERO);
            self.torque.fill(0.0);
        }
    }

    /// Changes the number of bodies to `n` and zeroes everything.
    pub fn reset(&mut self, n: usize) {
        self.force.clear();
        self.force.resize(n, DVec2::ZERO);
        self.torque.clear();
        self.torque.resize(n, 0.0);
    }

    /// Adds `force` and `torque` to body `i`.
    ///
    /// # Panics
    /// If `i` is out of range.
    #[inline]
    pub fn add(&mut self, i: usize, force: DVec2, torque: f64) {
        self.force[i] += force;
        self.torque[i] += torque;
    }

    /// Adds all of `other` to `self`, body by body.
    ///
    /// # Panics
    /// If the lengths differ.
    pub fn add_all(&mut self, other: &Loads) {
        assert_eq!(self.len(), other.len(), "Loads::add_all: lengths differ");
        for (f, g) in self.force.iter_mut().zip(&other.force) {
            *f += *g;
        }
        for (t, u) in self.torque.iter_mut().zip(&other.torque) {
            *t += *u;
        }
    }
}

/// Anything that adds forces and torques to a set of bodies for a step.
///
/// `t` is the time (s) at which the forces are evaluated, `bodies` the current state, and
/// `loads` the accumulator to add to (never to overwrite: other sources have written there).
/// A source that depends only on state is evaluated every DEM sub-step; one that holds values
/// (a [`Loads`] with the hydrodynamic force) simply adds them again.
pub trait ForceSource {
    /// Adds this source's forces and torques at time `t` (s) to `loads`.
    fn accumulate(&mut self, t: f64, bodies: &BodyView<'_>, loads: &mut Loads);
}

/// The null source: adds nothing.
impl ForceSource for () {
    #[inline]
    fn accumulate(&mut self, _t: f64, _bodies: &BodyView<'_>, _loads: &mut Loads) {}
}

impl<S: ForceSource + ?Sized> ForceSource for &mut S {
    #[inline]
    fn accumulate(&mut self, t: f64, bodies: &BodyView<'_>, loads: &mut Loads) {
        (**self).accumulate(t, bodies, loads);
    }
}

impl<S: ForceSource + ?Sized> ForceSource for Box<S> {
    #[inline]
    fn accumulate(&mut self, t: f64, bodies: &BodyView<'_>, loads: &mut Loads) {
        (**self).accumulate(t, bodies, loads);
    }
}

impl<A: ForceSource, B: ForceSource> ForceSource for (A, B) {
    #[inline]
    fn accumulate(&mut self, t: f64, bodies: &BodyView<'_>, loads: &mut Loads) {
        self.0.accumulate(t, bodies, loads);
        self.1.accumulate(t, bodies, loads);
    }
}

impl<A: ForceSource, B: ForceSource, C: ForceSource> ForceSource for (A, B, C) {
    #[inline]
    fn accumulate(&mut self, t: f64, bodies: &BodyView<'_>, loads: &mut Loads) {
        self.0.accumulate(t, bodies, loads);
        self.1.accumulate(t, bodies, loads);
        self.2.accumulate(t, bodies, loads);
    }
}

/// A list of sources, applied in order (the form a scene composes at run time).
impl<S: ForceSource> ForceSource for Vec<S> {
    fn accumulate(&mut self, t: f64, bodies: &BodyView<'_>, loads: &mut Loads) {
        for s in self.iter_mut() {
            s.accumulate(t, bodies, loads);
        }
    }
}

/// Held per-body loads are a source: they add themselves (e.g. the immersed boundary's
/// hydrodynamic force and torque, held constant over the DEM sub-steps of one fluid step).
///
/// # Panics
/// If the number of held loads differs from the number of bodies.
impl ForceSource for Loads {
    fn accumulate(&mut self, _t: f64, bodies: &BodyView<'_>, loads: &mut Loads) {
        assert_eq!(
            self.len(),
            bodies.len(),
            "held Loads: {} entries for {} bodies",
            self.len(),
            bodies.len()
        );
        loads.add_all(self);
    }
}

/// The same force and torque on every body (a drive, a test load).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstantForce {
    /// Force added to each body (N). Default: zero.
    #[serde(default)]
    pub force: DVec2,
    /// Torque added to each body (N·m). Default: `0.0`.
    #[serde(default)]
    pub torque: f64,
}

impl ForceSource for ConstantForce {
    fn accumulate(&mut self, _t: f64, bodies: &BodyView<'_>, loads: &mut Loads) {
        for i in 0..bodies.len() {
            loads.add(i, self.force, self.torque);
        }
    }
}

/// How the volume V of a body follows from its radius R.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Volume {
    /// A disk of thickness b: V = π R² b (the crate's convention; b = 1 m by default).
    Disk {
        /// Out-of-plane thickness b (m).
        thickness_m: f64,
    },
    /// A sphere: V = 4/3 π R³.
    Sphere,
}

impl Volume {
    /// The volume (m³) of a body of radius `radius` (m).
    #[inline]
    pub fn of_radius(self, radius: f64) -> f64 {
        match self {
            Volume::Disk { thickness_m } => std::f64::consts::PI * radius * radius * thickness_m,
            Volume::Sphere => 4.0 / 3.0 * std::f64::consts::PI * radius * radius * radius,
        }
    }
}

impl Default for Volume {
    /// A disk of thickness 1 m.
    fn default() -> Self {
        Volume::Disk { thickness_m: 1.0 }
    }
}

/// Gravity and buoyancy together: F = (m − ρ_f V) g on each body, i.e. (ρ_b − ρ_f) V g
/// with ρ_b = m / V (docs/model.md: the lattice fluid itself carries no gravity).
///
/// The mass comes from the [`BodyView`], the volume from the radius through [`Volume`], so
/// the same source serves grains (fixed mass and radius) and growing bubbles (fixed gas mass,
/// changing radius).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GravityBuoyancy {
    /// Gravitational acceleration (m/s²). Default: (0, −9.81).
    pub gravity: DVec2,
    /// Density of the surrounding fluid ρ_f (kg/m³); 0 for no buoyancy. Default: `1000.0`.
    pub fluid_density: f64,
    /// How the displaced volume follows from the radius. Default: a disk of thickness 1 m.
    #[serde(default)]
    pub volume: Volume,
}

impl GravityBuoyancy {
    /// Gravity `gravity` (m/s²) with buoyancy in a fluid of density `fluid_density` (kg/m³).
    pub fn new(gravity: DVec2, fluid_density: f64, volume: Volume) -> Self {
        Self {
            gravity,
            fluid_density,
            volume,
        }
    }

    /// Gravity alone (no surrounding fluid: the volume plays no part).
    pub fn dry(gravity: DVec2) -> Self {
        Self::new(gravity, 0.0, Volume::default())
    }
}

impl Default for GravityBuoyancy {
    /// g = (0, −9.81) m/s² in water (1000 kg/m³), disks of thickness 1 m.
    fn default() -> Self {
        Self::new(DVec2::new(0.0, -9.81), 1000.0, Volume::default())
    }
}

impl ForceSource for GravityBuoyancy {
    fn accumulate(&mut self, _t: f64, bodies: &BodyView<'_>, loads: &mut Loads) {
        let (g, rho, volume) = (self.gravity, self.fluid_density, self.volume);
        let add = |(f, (&m, &r)): (&mut DVec2, (&f64, &f64))| {
            *f += (m - rho * volume.of_radius(r)) * g;
        };
        if loads.force.len() >= PARALLEL_MIN {
            use rayon::prelude::*;
            loads
                .force
                .par_iter_mut()
                .zip(bodies.mass.par_iter().zip(bodies.radius.par_iter()))
                .for_each(add);
        } else {
            loads
                .force
                .iter_mut()
                .zip(bodies.mass.iter().zip(bodies.radius.iter()))
                .for_each(add);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn buoyancy_of_a_neutral_body_is_zero() {
        let r = 1e-3;
        let m = 1000.0 * Volume::default().of_radius(r);
        let (x, v, w, rad, mass) = ([DVec2::ZERO], [DVec2::ZERO], [0.0], [r], [m]);
        let b = BodyView::new(&x, &v, &w, &rad, &mass);
        let mut loads = Loads::new(1);
        GravityBuoyancy::default().accumulate(0.0, &b, &mut loads);
        assert_abs_diff_eq!(loads.force[0].length(), 0.0, epsilon = 1e-15);
    }

    #[test]
    fn held_loads_add_themselves() {
        let (x, v, w, rad, mass) = (
            [DVec2::ZERO; 2],
            [DVec2::ZERO; 2],
            [0.0; 2],
            [1.0; 2],
            [1.0; 2],
        );
        let b = BodyView::new(&x, &v, &w, &rad, &mass);
        let mut held = Loads::new(2);
        held.add(1, DVec2::new(2.0, 3.0), 4.0);
        let mut loads = Loads::new(2);
        loads.add(1, DVec2::X, 1.0);
        let mut sources: Vec<Box<dyn ForceSource>> = vec![Box::new(held), Box::new(())];
        sources.accumulate(0.0, &b, &mut loads);
        assert_eq!(loads.force[1], DVec2::new(3.0, 3.0));
        assert_eq!(loads.torque[1], 5.0);
        assert_eq!(loads.force[0], DVec2::ZERO);
        loads.clear();
        assert_eq!(loads.torque[1], 0.0);
    }
}
