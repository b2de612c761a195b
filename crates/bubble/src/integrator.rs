//! Newton's second law for the bubbles (paper eq. 1), with the virtual-mass terms of the fluid
//! coupling.
//!
//! One step of length Δt, semi-implicit (symplectic) Euler:
//!
//! (m + m_a) (U^{n+1} − U^n) / Δt = F^n + F_extra,   X^{n+1} = X^n + Δt U^{n+1},
//! (I + I_a) (ω^{n+1} − ω^n) / Δt = T^n + T_extra,
//!
//! with F^n, T^n the sum of the force sources at the state of step n, m the gas mass,
//! I = ½ m R² (disk) or ⅖ m R² (sphere), and m_a, I_a, F_extra, T_extra per-bubble terms that
//! the fluid coupling sets to keep bubbles 10 to 1000 times lighter than water stable (the
//! virtual-mass scheme of Schwarz, Kempe & Fröhlich 2015: m_a = C_V ρ_f V and
//! F_extra = C_V ρ_f V (dU/dt)_extrapolated). All four default to zero.
//!
//! Drives ([`crate::Drive`]): [`crate::Drive::ExtraAcceleration`] adds its acceleration to
//! (F + F_extra)/(m + m_a); [`crate::Drive::VerticalVelocity`] overwrites U_y^{n+1} with the
//! prescribed value (the horizontal motion and rotation stay free).
//!
//! Why not `dem`'s velocity Verlet: the bubble's forces are dominated by loads held over a
//! fluid step (hydrodynamic, virtual-mass, buoyancy), for which this update gives exactly the
//! impulse F Δt per step and is the form in which the virtual-mass scheme is written; it needs
//! one force evaluation per step and no state carried between steps, so a restart needs only
//! [`crate::BubbleState`]. It is first order in time for position-dependent forces (contacts,
//! capillarity), which is why a bubble in contact should be stepped with the DEM's sub-step.
//!
//! Under a constant force the scheme is exact for the velocity, U^n = U⁰ + n Δt a, and gives
//! X^n = X⁰ + n Δt U⁰ + a Δt² n (n + 1)/2 for the position (the validation case `bubble/free-rise`
//! checks both to round-off).
//!
//! ```
//! use ebullition_bubble::{Bubbles, BubbleSpec, Hydrostatic, HydrostaticConfig, Integrator, Loads};
//! use ebullition_dem::force::Volume;
//! use glam::DVec2;
//!
//! let water = Hydrostatic::new(&HydrostaticConfig::default())?;
//! let mut warnings = Vec::new();
//! let spec = BubbleSpec::new(DVec2::new(0.015, 0.003), 1e-3); // ρ_b = 100 kg/m³
//! let mut bubbles = Bubbles::new(Volume::default(), &water, &[spec], &mut warnings)?;
//! let mut gravity = water.gravity_buoyancy(bubbles.volume());
//! let mut integrator = Integrator::new(bubbles.len());
//! integrator.step(&mut bubbles, 0.0, 1e-4, &mut gravity);
//! // Without fluid drag: a = g (ρ_f/ρ_b − 1) = 9 g upwards.
//! assert!((bubbles.velocities()[0].y - 9.0 * 9.81 * 1e-4).abs() < 1e-15);
//!
//! // With the fluid: the hydrodynamic force handed in by the immersed boundary is a held
//! // `Loads` (a force source itself), and the virtual-mass terms go to the integrator.
//! let mut hydrodynamic = Loads::new(bubbles.len());
//! hydrodynamic.force[0] = DVec2::new(0.0, -1e-3);
//! let added = 1.0 * water.fluid_density() * bubbles.volume_of(0); // C_V ρ_f V, C_V = 1
//! integrator.set_added_mass(&[added])?;
//! integrator.step(&mut bubbles, 1e-4, 1e-4, &mut (&mut gravity, &mut hydrodynamic));
//! # Ok::<(), ebullition_bubble::BubbleError>(())
//! ```

use crate::bubble::{Bubbles, Drive, inertia_factor};
use crate::error::{BubbleError, non_negative};
use ebullition_dem::force::{ForceSource, Loads};

/// Advances [`Bubbles`] one step at a time; holds the per-bubble added mass, added moment of
/// inertia and extra force/torque (all zero until set), and the loads of the last step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Integrator {
    loads: Loads,
    added_mass: Vec<f64>,
    added_inertia: Vec<f64>,
    extra: Loads,
}

impl Integrator {
    /// An integrator for `n` bubbles, with no added mass and no extra force.
    pub fn new(n: usize) -> Self {
        Self {
            loads: Loads::new(n),
            added_mass: vec![0.0; n],
            added_inertia: vec![0.0; n],
            extra: Loads::new(n),
        }
    }

    /// The number of bubbles it is set up for.
    pub fn len(&self) -> usize {
        self.added_mass.len()
    }

    /// True when set up for no bubble.
    pub fn is_empty(&self) -> bool {
        self.added_mass.is_empty()
    }

    /// Sets the added masses m_a (kg, ≥ 0), one per bubble.
    pub fn set_added_mass(&mut self, added_mass: &[f64]) -> Result<(), BubbleError> {
        self.check_len("added_mass", added_mass.len())?;
        for &m in added_mass {
            non_negative("added_mass", m)?;
        }
        self.added_mass.copy_from_slice(added_mass);
        Ok(())
    }

    /// Sets the added moments of inertia I_a (kg·m², ≥ 0), one per bubble.
    pub fn set_added_inertia(&mut self, added_inertia: &[f64]) -> Result<(), BubbleError> {
        self.check_len("added_inertia", added_inertia.len())?;
        for &i in added_inertia {
            non_negative("added_inertia", i)?;
        }
        self.added_inertia.copy_from_slice(added_inertia);
        Ok(())
    }

    /// The extra force and torque (N, N·m) added to every following step until changed; write
    /// into it directly (it has one entry per bubble).
    pub fn extra_mut(&mut self) -> &mut Loads {
        &mut self.extra
    }

    /// The added masses (kg).
    pub fn added_mass(&self) -> &[f64] {
        &self.added_mass
    }

    /// The loads the force sources gave at the start of the last step (N, N·m), without the
    /// extra force.
    pub fn loads(&self) -> &Loads {
        &self.loads
    }

    fn check_len(&self, what: &'static str, got: usize) -> Result<(), BubbleError> {
        if got == self.len() {
            Ok(())
        } else {
            Err(BubbleError::LengthMismatch {
                what,
                got,
                expected: self.len(),
            })
        }
    }

    /// Advances `bubbles` by `dt` (s, > 0) from time `t` (s), with the forces of `sources`
    /// evaluated at the current state. Does not change the radius: call [`Bubbles::grow`]
    /// once per fluid step for that.
    ///
    /// # Panics
    /// If `bubbles` does not have [`Integrator::len`] bubbles, or `dt` is not finite and
    /// positive (programming errors, not bad input).
    pub fn step(&mut self, bubbles: &mut Bubbles, t: f64, dt: f64, sources: &mut impl ForceSource) {
        assert!(
            dt > 0.0 && dt.is_finite(),
            "Integrator::step: dt = {dt} s must be finite and > 0"
        );
        assert_eq!(
            bubbles.len(),
            self.len(),
            "Integrator set up for {} bubbles, stepping {}",
            self.len(),
            bubbles.len()
        );
        self.loads.clear();
        sources.accumulate(t, &bubbles.view(), &mut self.loads);
        let k_inertia = inertia_factor(bubbles.volume());
        let k = bubbles.kinematics_mut();
        let (x, v, w, r, m, drive) = (
            k.position,
            k.velocity,
            k.angular_velocity,
            k.radius,
            k.mass,
            k.drive,
        );
        for i in 0..x.len() {
            let force = self.loads.force[i] + self.extra.force[i];
            let mut a = force / (m[i] + self.added_mass[i]);
            if let Drive::ExtraAcceleration { acceleration } = drive[i] {
                a += acceleration;
            }
            let mut u = v[i] + dt * a;
            if let Drive::VerticalVelocity { velocity } = drive[i] {
                u.y = velocity;
            }
            v[i] = u;
            x[i] += dt * u;
            let torque = self.loads.torque[i] + self.extra.torque[i];
            let inertia = k_inertia * m[i] * r[i] * r[i];
            w[i] += dt * torque / (inertia + self.added_inertia[i]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bubble::BubbleSpec;
    use crate::growth::{Hydrostatic, HydrostaticConfig};
    use ebullition_dem::force::{ConstantForce, Volume};
    use glam::DVec2;

    fn one(drive: Drive) -> Bubbles {
        let h = Hydrostatic::new(&HydrostaticConfig::default()).unwrap();
        let spec = BubbleSpec {
            drive,
            ..BubbleSpec::new(DVec2::new(0.01, 0.01), 1e-3)
        };
        Bubbles::new(Volume::default(), &h, &[spec], &mut Vec::new()).unwrap()
    }

    #[test]
    fn vertical_velocity_is_held_and_horizontal_is_free() {
        let mut b = one(Drive::VerticalVelocity { velocity: 0.2 });
        let mut push = ConstantForce {
            force: DVec2::new(1e-3, -5.0),
            torque: 0.0,
        };
        let mut it = Integrator::new(1);
        for n in 0..10 {
            it.step(&mut b, n as f64 * 1e-3, 1e-3, &mut push);
        }
        assert_eq!(b.velocities()[0].y, 0.2);
        let ax = 1e-3 / b.masses()[0];
        assert!((b.velocities()[0].x - 10.0 * 1e-3 * ax).abs() < 1e-12 * ax);
    }

    #[test]
    fn added_mass_and_extra_force_enter_newtons_law() {
        let mut b = one(Drive::ExtraAcceleration {
            acceleration: DVec2::new(0.0, 1.0),
        });
        let m = b.masses()[0];
        let mut it = Integrator::new(1);
        it.set_added_mass(&[m]).unwrap();
        it.extra_mut().force[0] = DVec2::new(2.0 * m, 0.0);
        it.step(&mut b, 0.0, 0.5, &mut ());
        // a = F_extra / (m + m_a) + a_drive = (1, 1) m/s².
        assert!((b.velocities()[0] - DVec2::new(0.5, 0.5)).length() < 1e-15);
        assert!(matches!(
            it.set_added_mass(&[-1.0]),
            Err(BubbleError::InvalidParameter { .. })
        ));
        assert!(matches!(
            it.set_added_mass(&[]),
            Err(BubbleError::LengthMismatch { .. })
        ));
    }

    #[test]
    fn torque_spins_the_bubble() {
        let mut b = one(Drive::Free);
        let mut spin = ConstantForce {
            force: DVec2::ZERO,
            torque: 1e-9,
        };
        let mut it = Integrator::new(1);
        it.step(&mut b, 0.0, 1.0, &mut spin);
        let i = b.moment_of_inertia(0);
        assert!((b.angular_velocities()[0] - 1e-9 / i).abs() < 1e-12 * 1e-9 / i);
    }
}
