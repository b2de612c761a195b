//! [`Scene::validate`]: every value against its domain, naming the dotted key.

use super::*;
use crate::units::CS_LATTICE;

/// The most lattice cells a scene may ask for: cell indices are 32-bit.
pub const MAX_CELLS: u64 = u32::MAX as u64;

/// The most multi-direct forcing passes (or CG iterations) of `ibm.passes`.
pub const MAX_IBM_PASSES: u32 = 100;

/// The most markers per body of `ibm.markers`.
pub const MAX_MARKERS_PER_BODY: u32 = 100_000;

/// The closest marker spacing of `ibm.marker_spacing`, in lattice spacings.
pub const MIN_MARKER_SPACING_H: f64 = 0.1;

/// The most fluid steps a scene may ask for (10¹²): step counts stay exact in f64 and far from
/// u64's end, and no machine finishes more.
pub const MAX_STEPS: u64 = 1_000_000_000_000;

impl Scene {
    /// Checks every value against its type's domain; returns the dotted key and what is expected.
    pub fn validate(&self) -> Result<(), (String, String)> {
        let d = &self.domain;
        positive("domain.width", d.width)?;
        positive("domain.height", d.height)?;
        positive("domain.thickness", d.thickness)?;
        positive("fluid.density", self.fluid.density)?;
        positive("fluid.viscosity", self.fluid.viscosity)?;
        non_negative("environment.gravity", self.environment.gravity)?;
        finite(
            "environment.surface_pressure",
            self.environment.surface_pressure,
        )?;
        let bottom_pressure = self.environment.surface_pressure
            + self.fluid.density * self.environment.gravity * d.height;
        if self.environment.surface_pressure <= 0.0 || bottom_pressure <= 0.0 {
            return Err((
                "environment.surface_pressure".into(),
                "must make the absolute pressure positive everywhere in the domain (P_top > 0)"
                    .into(),
            ));
        }
        if let Some(l) = &self.lattice {
            positive("lattice.spacing", l.spacing)?;
            positive("lattice.dt", l.dt)?;
            finite("lattice.tau", l.tau)?;
            if l.tau <= 0.5 {
                return Err((
                    "lattice.tau".into(),
                    format!(
                        "must exceed 0.5 (got {}): ν = (τ − ½)/3 would not be positive",
                        shown(l.tau)
                    ),
                ));
            }
            positive("lattice.trt_magic", l.trt_magic)?;
            if l.tau_minus_max <= 0.5 || !l.tau_minus_max.is_finite() {
                return Err(("lattice.tau_minus_max".into(), "must exceed 0.5".into()));
            }
            if !(l.mrt_bulk_rate > 0.0 && l.mrt_bulk_rate < 2.0) {
                return Err(("lattice.mrt_bulk_rate".into(), "must lie in (0, 2)".into()));
            }
            positive("lattice.mach_limit", l.mach_limit)?;
            if l.storage == Storage::F32 && l.streaming == Streaming::TwoLattice {
                return Err((
                    "lattice.storage".into(),
                    "\"f32\" needs lattice.streaming = \"in-place\" (the two-lattice kernel is \
                     the f64 yardstick)"
                        .into(),
                ));
            }
            let cells = (d.width / l.spacing).round() * (d.height / l.spacing).round();
            if cells > MAX_CELLS as f64 {
                return Err((
                    "lattice.spacing".into(),
                    format!(
                        "gives {cells:.3e} cells over the {} × {} m domain, more than the \
                         {MAX_CELLS} a lattice can index (32-bit cell indices); raise the spacing",
                        shown(d.width),
                        shown(d.height)
                    ),
                ));
            }
            for (key, len) in [("domain.width", d.width), ("domain.height", d.height)] {
                let n = len / l.spacing;
                if (n - n.round()).abs() > 1e-6 * n.max(1.0) || n.round() < 2.0 {
                    return Err((
                        key.into(),
                        format!(
                            "must be a whole number (≥ 2) of lattice spacings {} m; it is {n:.4} spacings",
                            l.spacing
                        ),
                    ));
                }
            }
            if self.run.dt.is_some() {
                return Err((
                    "run.dt".into(),
                    "must be left out when the scene has a [lattice]: lattice.dt is the step of \
                     every phase"
                        .into(),
                ));
            }
        } else if !self.has_grains() && self.bubble.is_empty() {
            return Err((
                "lattice".into(),
                "the scene has no phase to step: add a [lattice] (a fluid), grains ([[grain]] or \
                 [packing]) or [[bubble]] entries"
                    .into(),
            ));
        } else if self.run.dt.is_none() {
            return Err((
                "run.dt".into(),
                "is required when the scene has no [lattice] (it sets the step of the bodies)"
                    .into(),
            ));
        }
        self.validate_flow()?;
        if let Some(dt) = self.run.dt {
            positive("run.dt", dt)?;
        }
        let ibm = &self.ibm;
        if ibm.passes == 0 || ibm.passes > MAX_IBM_PASSES {
            return Err((
                "ibm.passes".into(),
                format!(
                    "must lie in 1 to {MAX_IBM_PASSES} (got {}): the forcing converges in a few \
                     passes, and CG to its tolerance in tens of iterations",
                    ibm.passes
                ),
            ));
        }
        positive("ibm.tolerance", ibm.tolerance)?;
        if let Some(m) = ibm.markers
            && !(3..=MAX_MARKERS_PER_BODY).contains(&m)
        {
            return Err((
                "ibm.markers".into(),
                format!("must lie in 3 to {MAX_MARKERS_PER_BODY} (got {m})"),
            ));
        }
        if !(ibm.marker_spacing >= MIN_MARKER_SPACING_H && ibm.marker_spacing.is_finite()) {
            return Err((
                "ibm.marker_spacing".into(),
                format!(
                    "must be finite and at least {MIN_MARKER_SPACING_H} lattice spacings (got {}): \
                     it is in lattice spacings h, not metres; the kernel spreads each marker over \
                     2–4 h, so closer markers add cost and no accuracy",
                    shown(ibm.marker_spacing)
                ),
            ));
        }
        if !(ibm.hydraulic_radius_factor > 0.0 && ibm.hydraulic_radius_factor <= 1.0) {
            return Err((
                "ibm.hydraulic_radius_factor".into(),
                "must lie in (0, 1]".into(),
            ));
        }
        non_negative("ibm.virtual_mass", ibm.virtual_mass)?;
        if self.coupling.grains == GrainCoupling::Psm
            && self.dem.is_some()
            && self.lattice.is_some()
            && let Some(lightest) = crate::phases::grains::lightest_grain_density(self)
            && lightest < crate::phases::grains::LIGHT_BODY_RATIO * self.fluid.density
        {
            return Err((
                "coupling.grains".into(),
                format!(
                    "\"psm\" needs grains at least {} times as dense as the fluid (the lightest grain {} kg/m³ against {} kg/m³): the solid term is explicit, and a light grain answers its own lagged load; use \"ibm\", whose implicit added mass holds light bodies",
                    crate::phases::grains::LIGHT_BODY_RATIO,
                    lightest,
                    self.fluid.density
                ),
            ));
        }
        if self.has_grains() && self.dem.is_none() {
            return Err(("dem".into(), "a [dem] section (grain material: normal_stiffness, tangential_stiffness, …) is required when the scene has grains".into()));
        }
        if let Some(dem) = &self.dem {
            positive("dem.density", dem.density)?;
            positive("dem.normal_stiffness", dem.normal_stiffness)?;
            positive("dem.tangential_stiffness", dem.tangential_stiffness)?;
            non_negative("dem.friction", dem.friction)?;
            if !(dem.restitution > 0.0 && dem.restitution <= 1.0) {
                return Err(("dem.restitution".into(), "must lie in (0, 1]".into()));
            }
            non_negative("dem.global_damping", dem.global_damping)?;
            if !(dem.safety_factor > 0.0 && dem.safety_factor <= 1.0) {
                return Err(("dem.safety_factor".into(), "must lie in (0, 1]".into()));
            }
        }
        for (k, g) in self.grain.iter().enumerate() {
            finite(&format!("grain[{k}].x"), g.x)?;
            finite(&format!("grain[{k}].y"), g.y)?;
            positive(&format!("grain[{k}].radius"), g.radius)?;
            if let Some(rho) = g.density {
                positive(&format!("grain[{k}].density"), rho)?;
            }
            finite(&format!("grain[{k}].velocity"), g.velocity[0])?;
            finite(&format!("grain[{k}].velocity"), g.velocity[1])?;
            finite(&format!("grain[{k}].spin"), g.spin)?;
        }
        if let Some(p) = &self.packing {
            positive("packing.radius_min", p.radius_min)?;
            if !(p.radius_max >= p.radius_min && p.radius_max.is_finite()) {
                return Err((
                    "packing.radius_max".into(),
                    "must be finite and at least radius_min".into(),
                ));
            }
            non_negative("packing.gap", p.gap)?;
            if let Some([x0, y0, x1, y1]) = p.region
                && !(x0 < x1 && y0 < y1 && [x0, y0, x1, y1].iter().all(|v| v.is_finite()))
            {
                return Err((
                    "packing.region".into(),
                    "must be [x_min, y_min, x_max, y_max] with x_min < x_max and y_min < y_max"
                        .into(),
                ));
            }
        }
        if let Some(b) = &self.bonds {
            non_negative("bonds.gap_tolerance", b.gap_tolerance)?;
            if b.gap_tolerance > 1.0 {
                return Err((
                    "bonds.gap_tolerance".into(),
                    format!(
                        "must be at most 1 (got {}): it is a fraction of the smaller radius, and a \
                         bond stands for a bridge between grains that touch or nearly touch; \
                         across a gap wider than a radius it would be a beam the law does not \
                         describe (and every grain would bond to most others)",
                        shown(b.gap_tolerance)
                    ),
                ));
            }
            positive("bonds.tensile_strength", b.tensile_strength)?;
            positive("bonds.shear_strength", b.shear_strength)?;
            positive("bonds.normal_stiffness", b.normal_stiffness)?;
            positive("bonds.tangential_stiffness", b.tangential_stiffness)?;
            non_negative("bonds.damping_ratio", b.damping_ratio)?;
            if let Some(k) = b.softening_stiffness {
                positive("bonds.softening_stiffness", k)?;
            }
        }
        let c = &self.capillary;
        non_negative("capillary.surface_tension", c.surface_tension)?;
        if !(c.contact_angle_deg > 0.0 && c.contact_angle_deg < 180.0) {
            return Err((
                "capillary.contact_angle_deg".into(),
                "must lie in (0, 180) degrees".into(),
            ));
        }
        non_negative("capillary.contact_reduction", c.contact_reduction)?;
        for (k, b) in self.bubble.iter().enumerate() {
            finite(&format!("bubble[{k}].x"), b.x)?;
            finite(&format!("bubble[{k}].y"), b.y)?;
            positive(&format!("bubble[{k}].radius"), b.radius)?;
            positive(&format!("bubble[{k}].density"), b.density)?;
            finite(&format!("bubble[{k}].drive_value"), b.drive_value)?;
            non_negative(&format!("bubble[{k}].drive_ramp"), b.drive_ramp)?;
            if b.drive_ramp > 0.0
                && !matches!(
                    b.drive,
                    DriveKind::VerticalVelocity | DriveKind::Acceleration
                )
            {
                return Err((
                    format!("bubble[{k}].drive_ramp"),
                    "ramps only a \"vertical-velocity\" or \"acceleration\" drive".into(),
                ));
            }
        }
        positive("run.end_time", self.run.end_time)?;
        let steps = self.run.end_time / self.dt();
        if steps > MAX_STEPS as f64 {
            return Err((
                "run.end_time".into(),
                format!(
                    "is {steps:.3e} steps of {} s, more than the {MAX_STEPS:.0e} a run can count \
                     (at 10⁸ cell updates per second that is over 3 years on the smallest \
                     lattice); shorten the run or raise the step",
                    self.dt()
                ),
            ));
        }
        if self.run.output_interval == 0 || self.run.output_interval > MAX_STEPS {
            return Err((
                "run.output_interval".into(),
                format!("must lie in 1 to {MAX_STEPS:.0e} steps"),
            ));
        }
        if let Some(p) = &self.packing
            && p.seed > i64::MAX as u64
        {
            // A scene file's integers are 64-bit signed: a larger seed could not be written
            // back into the run's `scene.toml` or its checkpoint.
            return Err((
                "packing.seed".into(),
                format!("must be at most {} (a TOML integer)", i64::MAX),
            ));
        }
        self.output.validate(&self.run)?;
        for (k, t) in self.run.snapshot_times.iter().enumerate() {
            if !(t.is_finite() && *t >= 0.0) {
                return Err((
                    format!("run.snapshot_times[{k}]"),
                    "must be a non-negative time in seconds".into(),
                ));
            }
            if *t > self.run.end_time {
                return Err((
                    format!("run.snapshot_times[{k}]"),
                    format!(
                        "is {t} s, after run.end_time = {} s: no frame would be written there; \
                         drop it or lengthen the run",
                        self.run.end_time
                    ),
                ));
            }
        }
        Ok(())
    }
}

impl Scene {
    /// The `"flow"` edges: one pair at most, on a lattice, with its `[domain.inflow]` (and
    /// `[domain.outflow]` only with one), finite values, and an inflow the lattice can carry.
    fn validate_flow(&self) -> Result<(), (String, String)> {
        let d = &self.domain;
        let flow = [("domain.x_edges", d.x_edges), ("domain.y_edges", d.y_edges)]
            .into_iter()
            .filter(|(_, e)| *e == EdgePair::Flow)
            .map(|(key, _)| key)
            .collect::<Vec<_>>();
        let err = |key: &str, message: String| Err((key.to_string(), message));
        match flow.as_slice() {
            [] => {
                if d.inflow.is_some() {
                    return err(
                        "domain.inflow",
                        "needs a \"flow\" edge pair (domain.x_edges or domain.y_edges)".into(),
                    );
                }
                if d.outflow.is_some() {
                    return err(
                        "domain.outflow",
                        "needs a \"flow\" edge pair (domain.x_edges or domain.y_edges)".into(),
                    );
                }
                return Ok(());
            }
            [key] if self.lattice.is_none() => {
                return err(
                    key,
                    "\"flow\" edges need a fluid: add a [lattice] (or use \"wall\")".into(),
                );
            }
            [_] => {}
            _ => {
                return err(
                    "domain.y_edges",
                    "only one pair of edges can be \"flow\" (domain.x_edges already is)".into(),
                );
            }
        }
        let Some(inflow) = d.inflow else {
            return err(
                "domain.inflow",
                "is required with a \"flow\" edge pair: give its speed (m/s) and profile".into(),
            );
        };
        finite("domain.inflow.speed", inflow.speed)?;
        if let Some(o) = d.outflow {
            finite("domain.outflow.pressure", o.pressure)?;
        }
        // The lattice carries speeds well below c_s = 1/√3 (h/Δt); a larger inflow is not a
        // weakly compressible flow at all (check warns well before, at the Mach limit).
        let units = crate::derived::scene_units(self);
        let u = units.speed_lattice(inflow.speed).abs();
        if u >= CS_LATTICE {
            return err(
                "domain.inflow.speed",
                format!(
                    "is {} h/Δt on the lattice, at or above its speed of sound 0.577: lower it, or \
                     refine lattice.dt",
                    shown(u)
                ),
            );
        }
        let rho = self.outflow_density();
        if !(rho > 0.5 && rho < 1.5) {
            return err(
                "domain.outflow.pressure",
                format!(
                    "makes the lattice density {} at the outflow, outside (0.5, 1.5): the \
                     pressure is relative to the reference, not absolute",
                    shown(rho)
                ),
            );
        }
        Ok(())
    }

    /// The lattice density the outflow holds, 1 + p/(ρ₀ c_s²) (1 without a lattice or an
    /// outflow).
    pub fn outflow_density(&self) -> f64 {
        let (Some(o), Some(l)) = (self.domain.outflow, self.lattice.as_ref()) else {
            return 1.0;
        };
        let c_s = l.spacing / l.dt * CS_LATTICE;
        1.0 + o.pressure / (self.fluid.density * c_s * c_s)
    }
}

fn positive(key: &str, v: f64) -> Result<(), (String, String)> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err((
            key.into(),
            format!("must be positive and finite (got {})", shown(v)),
        ))
    }
}

fn non_negative(key: &str, v: f64) -> Result<(), (String, String)> {
    if v >= 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err((
            key.into(),
            format!("must be non-negative and finite (got {})", shown(v)),
        ))
    }
}

fn finite(key: &str, v: f64) -> Result<(), (String, String)> {
    if v.is_finite() {
        Ok(())
    } else {
        Err((key.into(), format!("must be finite (got {})", shown(v))))
    }
}

/// A value as a message shows it: plain where that is short, in exponent form where it is not
/// (1e-300 is not written out in 300 digits).
pub(crate) fn shown(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-4..1e9).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 1 × 1 cm box of water on a 0.5 mm lattice, one bubble, 10 ms.
    fn scene() -> Scene {
        Scene::new("box", Domain::new(0.01, 0.01), Run::new(0.01))
            .with_lattice(LatticeSection::new(5e-4, 1e-4, 0.53))
            .with_bubble(BubbleEntry::new(0.005, 0.005, 1e-3))
    }

    fn key_of(s: &Scene) -> String {
        s.validate().expect_err("refused").0
    }

    #[test]
    fn the_base_scene_is_valid() {
        assert_eq!(scene().validate(), Ok(()));
    }

    #[test]
    fn run_dt_beside_a_lattice_is_refused() {
        let mut s = scene();
        s.run.dt = Some(1e-4);
        assert_eq!(key_of(&s), "run.dt");
    }

    #[test]
    fn a_snapshot_after_the_end_is_refused() {
        let mut s = scene();
        s.run.snapshot_times = vec![0.0, 0.02];
        assert_eq!(key_of(&s), "run.snapshot_times[1]");
    }

    #[test]
    fn an_end_time_past_the_step_count_limit_is_refused() {
        let mut s = scene();
        s.run.end_time = 1e308;
        assert_eq!(key_of(&s), "run.end_time");
        s.run.end_time = 1e-4 * MAX_STEPS as f64;
        assert_eq!(s.validate(), Ok(()), "exactly the limit passes");
    }

    #[test]
    fn a_scene_without_phases_is_refused() {
        let s = Scene::new(
            "empty",
            Domain::new(0.01, 0.01),
            Run::new(1.0).with_dt(1e-3),
        );
        assert_eq!(key_of(&s), "lattice");
    }

    #[test]
    fn lattices_beyond_32_bit_indices_are_refused() {
        let mut s = scene();
        s.domain.width = 40.0;
        s.domain.height = 40.0;
        s.lattice.as_mut().unwrap().spacing = 5e-4;
        assert_eq!(key_of(&s), "lattice.spacing", "80 000² cells");
    }

    #[test]
    fn forcing_and_marker_counts_are_bounded() {
        let mut s = scene();
        s.ibm.passes = MAX_IBM_PASSES + 1;
        assert_eq!(key_of(&s), "ibm.passes");
        let mut s = scene();
        s.ibm.markers = Some(MAX_MARKERS_PER_BODY + 1);
        assert_eq!(key_of(&s), "ibm.markers");
        let mut s = scene();
        s.ibm.marker_spacing = 6.25e-5;
        let (key, message) = s.validate().unwrap_err();
        assert_eq!(key, "ibm.marker_spacing");
        assert!(message.contains("not metres"), "{message}");
    }

    #[test]
    fn messages_write_extreme_values_in_exponent_form() {
        assert_eq!(shown(1e-300), "1e-300");
        assert_eq!(shown(2.5), "2.5");
        assert_eq!(shown(f64::NAN), "NaN");
    }
}
