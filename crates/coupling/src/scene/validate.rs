//! [`Scene::validate`]: every value against its domain, naming the dotted key.

use super::*;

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
                        l.tau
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
        } else if self.run.dt.is_none() && (self.has_grains() || !self.bubble.is_empty()) {
            return Err((
                "run.dt".into(),
                "is required when the scene has no [lattice] (it sets the step of the bodies)"
                    .into(),
            ));
        }
        if let Some(dt) = self.run.dt {
            positive("run.dt", dt)?;
        }
        let ibm = &self.ibm;
        if ibm.passes == 0 {
            return Err(("ibm.passes".into(), "must be at least 1".into()));
        }
        positive("ibm.tolerance", ibm.tolerance)?;
        if let Some(m) = ibm.markers
            && m < 3
        {
            return Err((
                "ibm.markers".into(),
                format!("must be at least 3 (got {m})"),
            ));
        }
        positive("ibm.marker_spacing", ibm.marker_spacing)?;
        if !(ibm.hydraulic_radius_factor > 0.0 && ibm.hydraulic_radius_factor <= 1.0) {
            return Err((
                "ibm.hydraulic_radius_factor".into(),
                "must lie in (0, 1]".into(),
            ));
        }
        non_negative("ibm.virtual_mass", ibm.virtual_mass)?;
        if self.coupling.grains == GrainCoupling::Psm
            && let Some(dem) = &self.dem
            && self.lattice.is_some()
            && dem.density < crate::phases::grains::LIGHT_BODY_RATIO * self.fluid.density
        {
            return Err((
                "coupling.grains".into(),
                format!(
                    "\"psm\" needs grains at least {} times as dense as the fluid (dem.density {} kg/m³ against {} kg/m³): the solid term is explicit, and a light grain answers its own lagged load; use \"ibm\", whose implicit added mass holds light bodies",
                    crate::phases::grains::LIGHT_BODY_RATIO,
                    dem.density,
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
        }
        positive("run.end_time", self.run.end_time)?;
        if self.run.output_interval == 0 {
            return Err((
                "run.output_interval".into(),
                "must be at least 1 step".into(),
            ));
        }
        for (k, t) in self.run.snapshot_times.iter().enumerate() {
            if !(t.is_finite() && *t >= 0.0) {
                return Err((
                    format!("run.snapshot_times[{k}]"),
                    "must be a non-negative time in seconds".into(),
                ));
            }
        }
        Ok(())
    }
}

fn positive(key: &str, v: f64) -> Result<(), (String, String)> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err((key.into(), format!("must be positive and finite (got {v})")))
    }
}

fn non_negative(key: &str, v: f64) -> Result<(), (String, String)> {
    if v >= 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err((
            key.into(),
            format!("must be non-negative and finite (got {v})"),
        ))
    }
}

fn finite(key: &str, v: f64) -> Result<(), (String, String)> {
    if v.is_finite() {
        Ok(())
    } else {
        Err((key.into(), format!("must be finite (got {v})")))
    }
}
