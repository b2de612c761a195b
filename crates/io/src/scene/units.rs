//! The SI unit of every scene key that has one, for the comments of a written scene
//! ([`to_toml_with_units`]): `ebullition run` writes its `scene.toml` with them, so that the
//! file in an output folder reads like a preset. The table follows docs/scenes.md (a test
//! compares the two).

/// `(table.key, unit)` for every key with a unit; keys of an array of tables (`[[grain]]`,
/// `[[bubble]]`) are named by the table without an index.
pub const KEY_UNITS: &[(&str, &str)] = &[
    ("domain.width", "m"),
    ("domain.height", "m"),
    ("domain.thickness", "m"),
    ("domain.inflow.speed", "m/s"),
    ("domain.outflow.pressure", "Pa"),
    ("fluid.density", "kg/m³"),
    ("fluid.viscosity", "m²/s"),
    ("environment.gravity", "m/s²"),
    ("environment.surface_pressure", "Pa"),
    ("lattice.spacing", "m"),
    ("lattice.dt", "s"),
    ("lattice.tau", "lattice"),
    ("lattice.tau_minus_max", "lattice"),
    ("lattice.mrt_bulk_rate", "lattice"),
    ("ibm.marker_spacing", "h"),
    ("dem.density", "kg/m³"),
    ("dem.normal_stiffness", "N/m"),
    ("dem.tangential_stiffness", "N/m"),
    ("dem.global_damping", "1/s"),
    ("grain.x", "m"),
    ("grain.y", "m"),
    ("grain.radius", "m"),
    ("grain.density", "kg/m³"),
    ("grain.velocity", "m/s"),
    ("grain.spin", "rad/s"),
    ("packing.radius_min", "m"),
    ("packing.radius_max", "m"),
    ("packing.region", "m"),
    ("bonds.tensile_strength", "N"),
    ("bonds.shear_strength", "N"),
    ("bonds.normal_stiffness", "N/m"),
    ("bonds.tangential_stiffness", "N/m"),
    ("bonds.softening_stiffness", "N/m"),
    ("capillary.surface_tension", "N/m"),
    ("capillary.contact_angle_deg", "degrees"),
    ("bubble.x", "m"),
    ("bubble.y", "m"),
    ("bubble.radius", "m"),
    ("bubble.density", "kg/m³"),
    ("bubble.drive_value", "m/s or m/s²"),
    ("bubble.drive_ramp", "s"),
    ("run.end_time", "s"),
    ("run.output_interval", "steps"),
    ("run.snapshot_times", "s"),
    ("run.dt", "s"),
    ("output.frame_every_steps", "steps"),
    ("output.frame_every_s", "s"),
    ("output.grains_every_steps", "steps"),
    ("output.snapshot_speed_max", "m/s"),
];

/// The unit of `key` in `table` (`domain`, `grain`, `domain.inflow`, …), if it has one.
pub fn unit_of(table: &str, key: &str) -> Option<&'static str> {
    KEY_UNITS
        .iter()
        .find(|(k, _)| k.strip_prefix(table).and_then(|r| r.strip_prefix('.')) == Some(key))
        .map(|&(_, unit)| unit)
}

/// `text` (a scene as [`super::to_toml`] writes it) with `# unit` after every value that has
/// a unit. Reading the result gives the same scene.
pub fn annotate(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + text.len() / 4);
    let mut table = String::new();
    for line in text.lines() {
        let trimmed = line.trim();
        if let Some(name) = trimmed
            .strip_prefix("[[")
            .and_then(|r| r.strip_suffix("]]"))
            .or_else(|| trimmed.strip_prefix('[').and_then(|r| r.strip_suffix(']')))
        {
            table = name.trim().to_string();
        }
        out.push_str(line);
        let key = trimmed.split_once(" = ").map(|(k, _)| k.trim());
        // Only single-line values: a string could hold " = " but then its key has no unit.
        if let Some(unit) = key.and_then(|k| unit_of(&table, k))
            && !trimmed.ends_with('[')
        {
            out.push_str("  # ");
            out.push_str(unit);
        }
        out.push('\n');
    }
    out
}

/// The scene as TOML with each value's unit as a comment (see [`annotate`]).
pub fn to_toml_with_units(scene: &super::Scene) -> String {
    annotate(&super::to_toml(scene))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_written_scene_carries_its_units_and_reads_back_the_same() {
        for p in crate::scene::presets::PRESETS {
            let scene = crate::scene::parse(p.toml, p.name).unwrap();
            let text = to_toml_with_units(&scene);
            assert!(
                text.contains("width = ") && text.contains("  # m\n"),
                "{text}"
            );
            assert!(text.contains("dt = ") && text.contains("  # s\n"));
            assert_eq!(
                crate::scene::parse(&text, p.name).unwrap(),
                scene,
                "{}",
                p.name
            );
        }
        let sand = crate::scene::load("sand").unwrap();
        let text = to_toml_with_units(&sand);
        assert!(
            text.contains("normal_stiffness = 50000000.0  # N/m"),
            "{text}"
        );
    }

    /// Every key that docs/scenes.md gives a unit has the same unit here.
    #[test]
    fn the_units_are_those_of_the_scene_reference() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/scenes.md");
        let doc = std::fs::read_to_string(path).unwrap();
        let mut table = None;
        let mut checked = 0;
        for line in doc.lines() {
            if line.starts_with('#') {
                table = line
                    .split('`')
                    .nth(1)
                    .filter(|t| t.starts_with('['))
                    .map(|t| t.trim_matches(['[', ']']).to_string());
                continue;
            }
            let cells: Vec<&str> = line.split('|').map(str::trim).collect();
            let (Some(t), true) = (&table, cells.len() > 3) else {
                continue;
            };
            let unit = cells[2];
            if unit.is_empty() || unit == "—" || unit == "unit" || !cells[1].starts_with('`') {
                continue;
            }
            for key in cells[1].split(", ") {
                let key = key.trim_matches('`');
                // The inflow table documents both edges as `inflow.*` and `outflow.*`.
                let (t, key) = match key.split_once('.') {
                    Some((edge, k)) if t.starts_with("domain.") => (format!("domain.{edge}"), k),
                    _ => (t.clone(), key),
                };
                assert_eq!(unit_of(&t, key), Some(unit), "{t}.{key}");
                checked += 1;
            }
        }
        assert!(checked > 40, "{checked} keys checked");
    }
}
