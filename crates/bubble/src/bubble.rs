//! The bubbles: their specification, their state, and growth.
//!
//! A bubble is a rigid circle (a disk of thickness b, or a sphere whose centre moves in the
//! plane) with a fixed gas mass m = ρ_b,0 V₀. Its state is what a restart needs: position,
//! velocity, angular velocity, radius, gas mass, the reference pressure–volume pair of the
//! isothermal law, the last growth rate and its drive ([`BubbleState`]). The set is stored as
//! structure of arrays ([`Bubbles`]) and shows itself to force sources as `dem`'s
//! [`BodyView`].
//!
//! **Out-of-plane convention** (the same as `dem`'s): with [`Volume::Disk`] every volume and
//! mass is per disk of thickness b (V = π R² b, default b = 1 m), and so are the forces
//! (N per disk). The capillary force is the one exception (per body, not scaled by b; see
//! [`crate::capillary`]).

use crate::error::{BubbleError, BubbleWarning, positive};
use crate::growth::{Hydrostatic, radius_at_pressure};
use ebullition_dem::force::{BodyView, Volume};
use glam::DVec2;

/// How a bubble is driven, besides the forces on it (the paper drives its sand and silt bubbles
/// with "a relatively large" upward velocity to shorten the runs).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Drive {
    /// Starts at rest and moves under its forces alone. The default.
    #[default]
    Free,
    /// Starts with this velocity (m/s), then moves under its forces.
    InitialVelocity {
        /// Initial velocity (m/s).
        velocity: DVec2,
    },
    /// The vertical velocity is held at this value (m/s, positive up) from the start; the
    /// horizontal motion and the rotation stay free.
    VerticalVelocity {
        /// Prescribed vertical velocity (m/s).
        velocity: f64,
    },
    /// An extra acceleration (m/s²) added to whatever the forces give, every step.
    ExtraAcceleration {
        /// Extra acceleration (m/s²).
        acceleration: DVec2,
    },
}

impl Drive {
    /// The velocity the bubble starts with (m/s).
    pub fn initial_velocity(&self) -> DVec2 {
        match *self {
            Drive::InitialVelocity { velocity } => velocity,
            Drive::VerticalVelocity { velocity } => DVec2::new(0.0, velocity),
            Drive::Free | Drive::ExtraAcceleration { .. } => DVec2::ZERO,
        }
    }

    fn is_finite(&self) -> bool {
        match *self {
            Drive::Free => true,
            Drive::InitialVelocity { velocity } => velocity.is_finite(),
            Drive::VerticalVelocity { velocity } => velocity.is_finite(),
            Drive::ExtraAcceleration { acceleration } => acceleration.is_finite(),
        }
    }
}

/// One bubble as a scene gives it.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BubbleSpec {
    /// Centre at the start (m). Required.
    pub position: DVec2,
    /// Radius at the start (m), > 0. Required.
    pub radius: f64,
    /// Gas density at the start ρ_b,0 (kg/m³), > 0; the gas mass ρ_b,0 V₀ is fixed after.
    /// Default: `100.0` (the paper).
    #[serde(default = "default_density")]
    pub density: f64,
    /// The drive. Default: [`Drive::Free`].
    #[serde(default)]
    pub drive: Drive,
}

fn default_density() -> f64 {
    100.0
}

impl BubbleSpec {
    /// A free bubble at `position` (m) with `radius` (m) and the default gas density.
    pub fn new(position: DVec2, radius: f64) -> Self {
        Self {
            position,
            radius,
            density: default_density(),
            drive: Drive::Free,
        }
    }
}

/// The full state of one bubble: what a restart needs, bit for bit.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BubbleState {
    /// Centre (m).
    pub position: DVec2,
    /// Velocity (m/s).
    pub velocity: DVec2,
    /// Angular velocity, counter-clockwise positive (rad/s).
    pub angular_velocity: f64,
    /// Radius (m).
    pub radius: f64,
    /// Gas mass (kg, per disk of thickness b in 2D).
    pub mass: f64,
    /// Reference pressure P_ref (Pa) of the isothermal law P V = P_ref V_ref.
    pub reference_pressure: f64,
    /// Reference volume V_ref (m³) at P_ref.
    pub reference_volume: f64,
    /// Growth rate Ṙ of the last [`Bubbles::grow`] (m/s).
    pub radius_rate: f64,
    /// The drive.
    pub drive: Drive,
}

/// A set of bubbles (structure of arrays), in SI units.
#[derive(Clone, Debug, PartialEq)]
pub struct Bubbles {
    volume: Volume,
    position: Vec<DVec2>,
    velocity: Vec<DVec2>,
    angular_velocity: Vec<f64>,
    radius: Vec<f64>,
    mass: Vec<f64>,
    reference_pressure: Vec<f64>,
    reference_volume: Vec<f64>,
    radius_rate: Vec<f64>,
    drive: Vec<Drive>,
}

/// I / (m R²): ½ for a disk, ⅖ for a sphere.
pub(crate) fn inertia_factor(volume: Volume) -> f64 {
    match volume {
        Volume::Disk { .. } => 0.5,
        Volume::Sphere => 0.4,
    }
}

fn check_volume(volume: Volume) -> Result<(), BubbleError> {
    if let Volume::Disk { thickness_m } = volume {
        positive("thickness_m", thickness_m)?;
    }
    Ok(())
}

impl Bubbles {
    /// Makes the bubbles of `specs`, with the reference pair taken at their starting depth in
    /// `hydro`. Checks radii and densities (> 0), finiteness, that each starts inside
    /// 0 ≤ y ≤ H, and b > 0; pushes a [`BubbleWarning::DenserThanFluid`] onto `warnings` for each
    /// bubble denser than the fluid (it will sink).
    pub fn new(
        volume: Volume,
        hydro: &Hydrostatic,
        specs: &[BubbleSpec],
        warnings: &mut Vec<BubbleWarning>,
    ) -> Result<Self, BubbleError> {
        check_volume(volume)?;
        let mut states = Vec::with_capacity(specs.len());
        for (index, s) in specs.iter().enumerate() {
            if !(s.radius.is_finite() && s.radius > 0.0) {
                return Err(BubbleError::NonPositiveRadius {
                    index,
                    radius: s.radius,
                });
            }
            if !(s.density.is_finite() && s.density > 0.0) {
                return Err(BubbleError::NonPositiveDensity {
                    index,
                    density: s.density,
                });
            }
            if !s.position.is_finite() {
                return Err(BubbleError::NonFiniteBubble {
                    index,
                    what: "position",
                    value: format!("{:?}", s.position),
                });
            }
            if !s.drive.is_finite() {
                return Err(BubbleError::NonFiniteBubble {
                    index,
                    what: "drive",
                    value: format!("{:?}", s.drive),
                });
            }
            let top = hydro.config().top_height;
            if !(0.0..=top).contains(&s.position.y) {
                return Err(BubbleError::OutsideDomain {
                    index,
                    y: s.position.y,
                    top_height: top,
                });
            }
            if s.density > hydro.fluid_density() {
                warnings.push(BubbleWarning::DenserThanFluid {
                    index,
                    density: s.density,
                    fluid_density: hydro.fluid_density(),
                });
            }
            let v0 = volume.of_radius(s.radius);
            states.push(BubbleState {
                position: s.position,
                velocity: s.drive.initial_velocity(),
                angular_velocity: 0.0,
                radius: s.radius,
                mass: s.density * v0,
                reference_pressure: hydro.pressure(s.position.y),
                reference_volume: v0,
                radius_rate: 0.0,
                drive: s.drive,
            });
        }
        Self::from_states(volume, &states)
    }

    /// Rebuilds a set from saved states (a restart). Checks radius, mass, reference pressure
    /// and volume (> 0) and that everything is finite.
    pub fn from_states(volume: Volume, states: &[BubbleState]) -> Result<Self, BubbleError> {
        check_volume(volume)?;
        for (index, s) in states.iter().enumerate() {
            if !(s.radius.is_finite() && s.radius > 0.0) {
                return Err(BubbleError::NonPositiveRadius {
                    index,
                    radius: s.radius,
                });
            }
            positive("mass", s.mass)?;
            positive("reference_pressure", s.reference_pressure)?;
            positive("reference_volume", s.reference_volume)?;
            let finite = s.position.is_finite()
                && s.velocity.is_finite()
                && s.angular_velocity.is_finite()
                && s.radius_rate.is_finite()
                && s.drive.is_finite();
            if !finite {
                return Err(BubbleError::NonFiniteBubble {
                    index,
                    what: "state",
                    value: format!("{s:?}"),
                });
            }
        }
        Ok(Self {
            volume,
            position: states.iter().map(|s| s.position).collect(),
            velocity: states.iter().map(|s| s.velocity).collect(),
            angular_velocity: states.iter().map(|s| s.angular_velocity).collect(),
            radius: states.iter().map(|s| s.radius).collect(),
            mass: states.iter().map(|s| s.mass).collect(),
            reference_pressure: states.iter().map(|s| s.reference_pressure).collect(),
            reference_volume: states.iter().map(|s| s.reference_volume).collect(),
            radius_rate: states.iter().map(|s| s.radius_rate).collect(),
            drive: states.iter().map(|s| s.drive).collect(),
        })
    }

    /// The state of every bubble (for a checkpoint; [`Bubbles::from_states`] restores it).
    pub fn states(&self) -> Vec<BubbleState> {
        (0..self.len()).map(|i| self.state(i)).collect()
    }

    /// The state of bubble `i`.
    ///
    /// # Panics
    /// If `i` is out of range.
    pub fn state(&self, i: usize) -> BubbleState {
        BubbleState {
            position: self.position[i],
            velocity: self.velocity[i],
            angular_velocity: self.angular_velocity[i],
            radius: self.radius[i],
            mass: self.mass[i],
            reference_pressure: self.reference_pressure[i],
            reference_volume: self.reference_volume[i],
            radius_rate: self.radius_rate[i],
            drive: self.drive[i],
        }
    }

    /// The number of bubbles.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// True when there is no bubble.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// How volume follows from radius (disk of thickness b, or sphere).
    pub fn volume(&self) -> Volume {
        self.volume
    }

    /// The bubbles as `dem`'s read-only body view (mass = gas mass).
    pub fn view(&self) -> BodyView<'_> {
        BodyView::new(
            &self.position,
            &self.velocity,
            &self.angular_velocity,
            &self.radius,
            &self.mass,
        )
    }

    /// Centres (m).
    pub fn positions(&self) -> &[DVec2] {
        &self.position
    }

    /// Velocities (m/s).
    pub fn velocities(&self) -> &[DVec2] {
        &self.velocity
    }

    /// Angular velocities (rad/s).
    pub fn angular_velocities(&self) -> &[f64] {
        &self.angular_velocity
    }

    /// Radii (m).
    pub fn radii(&self) -> &[f64] {
        &self.radius
    }

    /// Gas masses (kg).
    pub fn masses(&self) -> &[f64] {
        &self.mass
    }

    /// Growth rates Ṙ of the last [`Bubbles::grow`] (m/s): the normal velocity the immersed
    /// boundary adds to the markers, U + ω × r + Ṙ n̂.
    pub fn radius_rates(&self) -> &[f64] {
        &self.radius_rate
    }

    /// Drives.
    pub fn drives(&self) -> &[Drive] {
        &self.drive
    }

    /// Replaces the drive of bubble `i` from the next step on (a drive that changes in time,
    /// such as a ramp, is set before each step); its velocity is left as it is. Panics if `i`
    /// is out of range or the drive is not finite.
    pub fn set_drive(&mut self, i: usize, drive: Drive) {
        assert!(
            drive.is_finite(),
            "bubble {i}: drive {drive:?} is not finite"
        );
        self.drive[i] = drive;
    }

    /// The current volume V of bubble `i` (m³; per disk of thickness b in 2D): what the
    /// virtual-mass scheme's added mass C_V ρ_f V is made of.
    pub fn volume_of(&self, i: usize) -> f64 {
        self.volume.of_radius(self.radius[i])
    }

    /// The current gas density ρ_b = m / V of bubble `i` (kg/m³).
    pub fn density(&self, i: usize) -> f64 {
        self.mass[i] / self.volume.of_radius(self.radius[i])
    }

    /// The moment of inertia of bubble `i` about its centre (kg·m²): ½ m R² (disk) or
    /// ⅖ m R² (sphere).
    pub fn moment_of_inertia(&self, i: usize) -> f64 {
        inertia_factor(self.volume) * self.mass[i] * self.radius[i] * self.radius[i]
    }

    /// The product P V (Pa·m³) of bubble `i` at its depth in `hydro`; the isothermal law keeps
    /// it at P_ref V_ref.
    pub fn pressure_volume(&self, i: usize, hydro: &Hydrostatic) -> f64 {
        hydro.pressure(self.position[i].y) * self.volume.of_radius(self.radius[i])
    }

    /// Moves bubble `i` to `x` (m) without touching its velocity (prescribed kinematics; call
    /// [`Bubbles::grow`] after to follow the pressure).
    ///
    /// # Panics
    /// If `i` is out of range.
    pub fn set_position(&mut self, i: usize, x: DVec2) {
        self.position[i] = x;
    }

    /// Sets the velocity of bubble `i` (m/s).
    ///
    /// # Panics
    /// If `i` is out of range.
    pub fn set_velocity(&mut self, i: usize, v: DVec2) {
        self.velocity[i] = v;
    }

    /// Sets the angular velocity of bubble `i` (rad/s, counter-clockwise positive).
    ///
    /// # Panics
    /// If `i` is out of range.
    pub fn set_angular_velocity(&mut self, i: usize, w: f64) {
        self.angular_velocity[i] = w;
    }

    /// Sets every radius from the hydrostatic pressure at the bubble's depth (isothermal:
    /// V = P_ref V_ref / P) and records Ṙ = (R_new − R_old) / `dt` (m/s), the rate at which
    /// the markers must move over the last step of length `dt` (s, > 0).
    ///
    /// # Panics
    /// If `dt` is not finite and positive (a programming error).
    pub fn grow(&mut self, hydro: &Hydrostatic, dt: f64) {
        assert!(
            dt > 0.0 && dt.is_finite(),
            "Bubbles::grow: dt = {dt} s must be finite and > 0"
        );
        for i in 0..self.len() {
            let p = hydro.pressure(self.position[i].y);
            let r = radius_at_pressure(
                self.volume,
                self.reference_pressure[i],
                self.reference_volume[i],
                p,
            );
            self.radius_rate[i] = (r - self.radius[i]) / dt;
            self.radius[i] = r;
        }
    }

    /// Mutable access to the kinematic state, for the integrator.
    pub(crate) fn kinematics_mut(&mut self) -> KinematicsMut<'_> {
        KinematicsMut {
            position: &mut self.position,
            velocity: &mut self.velocity,
            angular_velocity: &mut self.angular_velocity,
            radius: &self.radius,
            mass: &self.mass,
            drive: &self.drive,
        }
    }
}

/// The integrator's borrow of a [`Bubbles`]: the kinematics to advance, the rest read-only.
pub(crate) struct KinematicsMut<'a> {
    pub(crate) position: &'a mut [DVec2],
    pub(crate) velocity: &'a mut [DVec2],
    pub(crate) angular_velocity: &'a mut [f64],
    pub(crate) radius: &'a [f64],
    pub(crate) mass: &'a [f64],
    pub(crate) drive: &'a [Drive],
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::growth::HydrostaticConfig;
    use approx::assert_abs_diff_eq;

    fn water() -> Hydrostatic {
        Hydrostatic::new(&HydrostaticConfig::default()).unwrap()
    }

    #[test]
    fn bad_specs_are_typed_errors() {
        let mut w = Vec::new();
        let good = BubbleSpec::new(DVec2::new(0.01, 0.01), 1e-3);
        let cases = [
            (
                BubbleSpec {
                    radius: 0.0,
                    ..good
                },
                "radius",
            ),
            (
                BubbleSpec {
                    density: -1.0,
                    ..good
                },
                "density",
            ),
            (
                BubbleSpec {
                    position: DVec2::new(0.0, 1.0),
                    ..good
                },
                "outside",
            ),
        ];
        for (spec, what) in cases {
            let e = Bubbles::new(Volume::default(), &water(), &[spec], &mut w).unwrap_err();
            assert!(e.to_string().contains(what), "{e}");
        }
        assert!(w.is_empty());
    }

    #[test]
    fn a_bubble_denser_than_water_is_a_warning() {
        let mut w = Vec::new();
        let spec = BubbleSpec {
            density: 1200.0,
            ..BubbleSpec::new(DVec2::new(0.01, 0.01), 1e-3)
        };
        let b = Bubbles::new(Volume::default(), &water(), &[spec], &mut w).unwrap();
        assert_eq!(b.len(), 1);
        assert!(matches!(
            w[..],
            [BubbleWarning::DenserThanFluid { index: 0, .. }]
        ));
        assert!(w[0].to_string().contains("sink"));
    }

    #[test]
    fn states_round_trip() {
        let mut w = Vec::new();
        let spec = BubbleSpec {
            drive: Drive::VerticalVelocity { velocity: 0.2 },
            ..BubbleSpec::new(DVec2::new(0.01, 0.02), 1e-3)
        };
        let b = Bubbles::new(Volume::Sphere, &water(), &[spec], &mut w).unwrap();
        assert_eq!(b.velocities()[0], DVec2::new(0.0, 0.2));
        let back = Bubbles::from_states(Volume::Sphere, &b.states()).unwrap();
        assert_eq!(back, b);
        assert_abs_diff_eq!(b.density(0), 100.0, epsilon = 1e-12);
    }
}
