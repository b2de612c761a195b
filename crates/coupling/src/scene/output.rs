//! The `[output]` section: what `run` writes besides the CSV rows of `run.output_interval` and
//! the snapshots of `run.snapshot_times`: ParaView frames every N steps or T seconds, the fields
//! of the fluid frame, the precision of the binary frames, and the interval of `grains.csv`.
//!
//! Every key has a default, so a scene without the section (every preset) runs as before, and
//! a scene whose section is all defaults writes no `[output]` table.
//!
//! ```
//! use ebullition_coupling::scene::*;
//! let o = Output { frame_every_steps: Some(100), precision: FramePrecision::F32, ..Output::default() };
//! assert_eq!(o.fields, [FluidField::Density, FluidField::Velocity, FluidField::Pressure]);
//! assert!(o.validate(&Run::new(1.0)).is_ok());
//! let never = Output { frame_every_steps: Some(0), ..Output::default() };
//! assert_eq!(never.validate(&Run::new(1.0)).unwrap_err().0, "output.frame_every_steps");
//! ```

use super::Run;
use serde::{Deserialize, Serialize};

/// The most frames `output.frame_every_s` may ask for over `run.end_time`: a smaller interval
/// is a mistake of units (the key is in seconds, not steps).
pub const MAX_TIMED_FRAMES: f64 = 1e6;

/// A field of the fluid frame (`fluid_STEP.vti`), per lattice cell, SI.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FluidField {
    /// `density`: ρ, kg/m³.
    Density,
    /// `pressure`: the lattice's dynamic pressure (ρ − ρ_f) c_s², Pa (c_s = h/(√3 Δt)): the
    /// lattice carries no gravity, so this is the pressure less the hydrostatic part.
    Pressure,
    /// `pressure_hydrostatic`: the absolute pressure, Pa: the dynamic pressure plus
    /// ρ_f g (H − y) + P_top (`environment.gravity`, `environment.surface_pressure`) at the
    /// cell centre's height y.
    PressureHydrostatic,
    /// `velocity`: u, m/s (3 components, z = 0).
    Velocity,
    /// `vorticity`: ω_z = ∂u_y/∂x − ∂u_x/∂y, 1/s, by central differences (one-sided at walls,
    /// wrapped across periodic edges).
    Vorticity,
    /// `solid_fraction`: the fraction of each cell covered by grains at their hydraulic radius
    /// κR (the cover partially saturated cells use; 0 without grains), in [0, 1].
    SolidFraction,
}

impl FluidField {
    /// The field's name in the scene file and in the frame.
    pub fn name(self) -> &'static str {
        match self {
            FluidField::Density => "density",
            FluidField::Pressure => "pressure",
            FluidField::PressureHydrostatic => "pressure_hydrostatic",
            FluidField::Velocity => "velocity",
            FluidField::Vorticity => "vorticity",
            FluidField::SolidFraction => "solid_fraction",
        }
    }
}

/// The floating-point type of the binary frames' arrays.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FramePrecision {
    /// `"f64"`: the values exactly as computed. Default.
    #[default]
    F64,
    /// `"f32"`: each value rounded to the nearest f32 (relative error ≤ 6e-8), about half the
    /// size.
    F32,
}

impl std::str::FromStr for FramePrecision {
    type Err = String;

    /// `f64` or `f32` (as `--precision` takes it).
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "f64" => Ok(FramePrecision::F64),
            "f32" => Ok(FramePrecision::F32),
            other => Err(format!("{other:?} is neither f64 nor f32")),
        }
    }
}

/// The `[output]` section (see the module docs). Frames are written at `run.snapshot_times`,
/// every `frame_every_steps` steps, every `frame_every_s` seconds, and at the end of every
/// invocation (the end of the run, of `--steps` or `--until`, or a signal).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// ParaView frames also at every step that is a multiple of this (steps, ≥ 1). Default:
    /// none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame_every_steps: Option<u64>,
    /// ParaView frames also at the steps nearest to every multiple of this time (s, > 0).
    /// Default: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame_every_s: Option<f64>,
    /// The fields of the fluid frame, in this order ([`FluidField`]; an empty list writes no
    /// fluid frames). Default `["density", "velocity", "pressure"]`.
    #[serde(default = "default_fields")]
    pub fields: Vec<FluidField>,
    /// The precision of the binary frames' floating-point arrays. Default `"f64"`.
    #[serde(default)]
    pub precision: FramePrecision,
    /// Rows of `grains.csv` at every step that is a multiple of this (steps, ≥ 1), and at the
    /// end. Default: `run.output_interval`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grains_every_steps: Option<u64>,
    /// The top of the snapshots' colour range, |u| in m/s (the bottom is 0), the same for every
    /// frame of the run so that frames compare; faster cells saturate (the bar shows a
    /// triangle). Default: twice the scene's velocity scale (`check`'s `velocity_scale_m_s`),
    /// or each frame's own range where the scene has no velocity scale (no bubbles).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub snapshot_speed_max: Option<f64>,
}

fn default_fields() -> Vec<FluidField> {
    vec![
        FluidField::Density,
        FluidField::Velocity,
        FluidField::Pressure,
    ]
}

impl Default for Output {
    fn default() -> Self {
        Output {
            frame_every_steps: None,
            frame_every_s: None,
            fields: default_fields(),
            precision: FramePrecision::F64,
            grains_every_steps: None,
            snapshot_speed_max: None,
        }
    }
}

impl Output {
    /// Whether every key is at its default (the section is then not written).
    pub fn is_default(&self) -> bool {
        *self == Output::default()
    }

    /// The interval of `grains.csv` (steps): `grains_every_steps`, else `run.output_interval`.
    pub fn grains_interval(&self, run: &Run) -> u64 {
        self.grains_every_steps.unwrap_or(run.output_interval)
    }

    /// Checks every key (intervals of at least 1 step, a positive finite time of at most
    /// [`MAX_TIMED_FRAMES`] frames over `run.end_time`, no field twice); returns the dotted key
    /// and what is expected. [`Scene::validate`](super::Scene::validate) calls it.
    pub fn validate(&self, run: &Run) -> Result<(), (String, String)> {
        for (key, v) in [
            ("output.frame_every_steps", self.frame_every_steps),
            ("output.grains_every_steps", self.grains_every_steps),
        ] {
            if v == Some(0) {
                return Err((key.into(), "must be at least 1 (steps)".into()));
            }
        }
        if let Some(u) = self.snapshot_speed_max
            && !(u > 0.0 && u.is_finite())
        {
            return Err((
                "output.snapshot_speed_max".into(),
                format!("must be positive and finite (m/s; got {u})"),
            ));
        }
        if let Some(t) = self.frame_every_s {
            if !(t > 0.0 && t.is_finite()) {
                return Err((
                    "output.frame_every_s".into(),
                    format!("must be positive and finite (s; got {t})"),
                ));
            }
            let frames = run.end_time / t;
            if frames > MAX_TIMED_FRAMES {
                return Err((
                    "output.frame_every_s".into(),
                    format!(
                        "asks for {frames:.3e} frames over run.end_time = {} s, more than \
                         {MAX_TIMED_FRAMES:e}: the key is in seconds (frame_every_steps counts \
                         steps)",
                        run.end_time
                    ),
                ));
            }
        }
        for (k, f) in self.fields.iter().enumerate() {
            if self.fields[..k].contains(f) {
                return Err((
                    format!("output.fields[{k}]"),
                    format!("lists {:?} a second time", f.name()),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_bad_values_name_their_key() {
        let o = Output::default();
        assert!(o.is_default());
        let run = Run::new(1.0);
        assert!(o.validate(&run).is_ok());
        assert_eq!(o.grains_interval(&run), run.output_interval);
        let five = Output {
            grains_every_steps: Some(5),
            frame_every_s: Some(0.01),
            ..Output::default()
        };
        assert!(five.validate(&run).is_ok() && !five.is_default());
        assert_eq!(five.grains_interval(&run), 5);
        let key = |o: Output| o.validate(&run).unwrap_err().0;
        let bad = |f: fn(&mut Output)| {
            let mut o = Output::default();
            f(&mut o);
            key(o)
        };
        assert_eq!(
            bad(|o| o.frame_every_steps = Some(0)),
            "output.frame_every_steps"
        );
        assert_eq!(
            bad(|o| o.grains_every_steps = Some(0)),
            "output.grains_every_steps"
        );
        assert_eq!(
            bad(|o| o.frame_every_s = Some(f64::NAN)),
            "output.frame_every_s"
        );
        assert_eq!(
            bad(|o| o.frame_every_s = Some(-1.0)),
            "output.frame_every_s"
        );
        assert_eq!(
            bad(|o| o.frame_every_s = Some(1e-9)),
            "output.frame_every_s"
        );
        assert_eq!(
            bad(|o| o.fields.push(FluidField::Density)),
            "output.fields[3]"
        );
        assert_eq!("f32".parse(), Ok(FramePrecision::F32));
        assert!("f16".parse::<FramePrecision>().is_err());
    }
}
