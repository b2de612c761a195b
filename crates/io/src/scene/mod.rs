//! Scene files: a TOML description of one simulation, in SI units.
//!
//! A scene says which phases exist (a `[lattice]` section makes a fluid; `[[grain]]` entries or a
//! `[packing]` make a DEM skeleton; `[[bubble]]` entries make gas bubbles), the domain, the fluid,
//! the collision operator, the immersed-boundary settings, the run length and the outputs.
//! Every table is read with `deny_unknown_fields`: a misspelt key is an error that names the
//! file, the line and the key. Values outside their domain (a non-positive size, τ ≤ ½, NaN) are
//! rejected by [`Scene::validate`], again with the file, line and key.
//!
//! The paper's scenarios ship as presets ([`presets`]); `ebullition scenes show NAME` prints one.
//!
//! The scene types live in `ebullition_coupling::scene` (re-exported here); this module reads
//! and writes them as TOML and locates errors in the file.
//!
//! ```
//! use ebullition_io::scene::{self, presets};
//! let text = presets::find("tube").unwrap().toml;
//! let scene = scene::parse(text, "tube").unwrap();
//! assert_eq!(scene.lattice.as_ref().unwrap().tau, 0.5001);
//! assert_eq!(scene.bubble.len(), 2);
//! ```

pub mod check;
pub mod presets;

pub use ebullition_coupling::scene::*;
use std::path::Path;

/// Why a scene could not be read: the file, the line (1-based, when known), the key and what
/// was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}{}: {key}{message}", line.map(|l| format!(":{l}")).unwrap_or_default(), key = if key.is_empty() { String::new() } else { format!("`{key}`: ") })]
pub struct SceneError {
    /// The file (or preset name) the scene came from.
    pub file: String,
    /// The 1-based line of the offending key, when it could be located.
    pub line: Option<usize>,
    /// The dotted key path, e.g. `lattice.tau` (empty when the file as a whole is at fault).
    pub key: String,
    /// What is wrong and what is expected.
    pub message: String,
}

/// Parses and validates a scene; `file` names it in errors.
pub fn parse(text: &str, file: &str) -> Result<Scene, SceneError> {
    let scene: Scene = toml::from_str(text).map_err(|e| {
        let line = e.span().map(|s| line_of(text, s.start));
        SceneError {
            file: file.into(),
            line,
            key: String::new(),
            message: e.message().trim().to_string(),
        }
    })?;
    scene.validate().map_err(|(key, message)| SceneError {
        file: file.into(),
        line: key_line(text, &key),
        key,
        message,
    })?;
    Ok(scene)
}

/// Reads a scene from a file.
pub fn read(path: &Path) -> Result<Scene, SceneError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| SceneError {
        file: file.clone(),
        line: None,
        key: String::new(),
        message: format!("cannot read the scene file: {e}"),
    })?;
    parse(&text, &file)
}

/// Resolves a preset name or a path (a name is tried first; a path must exist).
pub fn load(name_or_path: &str) -> Result<Scene, SceneError> {
    match presets::find(name_or_path) {
        Some(p) => parse(p.toml, p.name),
        None => {
            let path = Path::new(name_or_path);
            if !path.exists() && !name_or_path.contains(['/', '.']) {
                return Err(SceneError {
                    file: name_or_path.into(),
                    line: None,
                    key: String::new(),
                    message: format!(
                        "no preset of that name and no such file; presets: {}",
                        presets::PRESETS
                            .iter()
                            .map(|p| p.name)
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                });
            }
            read(path)
        }
    }
}

/// Writes the scene as TOML (`[section]` and `[[array]]` headers, no inline tables).
pub fn to_toml(scene: &Scene) -> String {
    toml::to_string(scene).expect("a scene always serialises")
}

/// 1-based line of a byte offset.
fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())]
        .bytes()
        .filter(|&b| b == b'\n')
        .count()
        + 1
}

/// Finds the line of a dotted key (`lattice.tau`, `bubble[1].radius`) in the TOML text, by
/// walking the parsed, span-carrying document.
fn key_line(text: &str, key: &str) -> Option<usize> {
    let doc: toml::Spanned<toml::de::DeTable<'_>> = toml::de::DeTable::parse(text).ok()?;
    let mut table = doc.get_ref();
    let mut last_span = None;
    let parts: Vec<&str> = key.split('.').collect();
    for (n, part) in parts.iter().enumerate() {
        let (name, index) = match part.split_once('[') {
            Some((name, rest)) => (name, rest.trim_end_matches(']').parse::<usize>().ok()),
            None => (*part, None),
        };
        let (k, v) = table.get_key_value(name)?;
        last_span = Some(k.span());
        let mut value = v.get_ref();
        if let Some(i) = index {
            let toml::de::DeValue::Array(items) = value else {
                break;
            };
            let item = items.get(i)?;
            last_span = Some(item.span());
            value = item.get_ref();
        }
        match value {
            toml::de::DeValue::Table(t) if n + 1 < parts.len() => table = t,
            _ => break,
        }
    }
    last_span.map(|s| line_of(text, s.start))
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = r#"name = "box"

[domain]
width = 0.01
height = 0.02

[lattice]
spacing = 1.0e-4
dt = 1.0e-3
tau = 0.8

[run]
end_time = 0.1
"#;

    fn error_of(text: &str) -> SceneError {
        parse(text, "scene.toml").unwrap_err()
    }

    #[test]
    fn a_minimal_scene_fills_in_the_documented_defaults() {
        let s = parse(MINIMAL, "scene.toml").unwrap();
        assert_eq!(s.lattice_size(), Some((100, 200)));
        assert_eq!(s.lattice.as_ref().unwrap().collision, Operator::Trt);
        assert_eq!(s.fluid.density, 1000.0);
        assert_eq!(s.domain.thickness, 1.0);
        assert_eq!(s.steps(), 100);
    }

    #[test]
    fn an_unknown_key_names_file_line_and_key() {
        let text = MINIMAL.replace("tau = 0.8", "tau = 0.8\ntaux = 1.0");
        let e = error_of(&text);
        assert_eq!(e.line, Some(11));
        let msg = e.to_string();
        assert!(msg.starts_with("scene.toml:11:"), "{msg}");
        assert!(msg.contains("taux") && msg.contains("tau"), "{msg}");
    }

    #[test]
    fn a_missing_key_is_named() {
        let e = error_of(&MINIMAL.replace("tau = 0.8\n", ""));
        assert!(e.to_string().contains("missing field `tau`"), "{e}");
        assert!(e.line.is_some());
    }

    #[test]
    fn a_value_outside_its_domain_names_its_line() {
        let e = error_of(&MINIMAL.replace("tau = 0.8", "tau = 0.5"));
        assert_eq!((e.key.as_str(), e.line), ("lattice.tau", Some(10)));
        assert!(e.to_string().contains("must exceed 0.5"), "{e}");
        let e = error_of(&MINIMAL.replace("width = 0.01", "width = -0.01"));
        assert_eq!((e.key.as_str(), e.line), ("domain.width", Some(4)));
        let e = error_of(&MINIMAL.replace("width = 0.01", "width = nan"));
        assert_eq!(e.key, "domain.width");
    }

    #[test]
    fn an_entry_of_an_array_of_tables_is_located() {
        let text = format!(
            "{MINIMAL}\n[[bubble]]\nx = 0.005\ny = 0.005\nradius = 0.001\n\n[[bubble]]\nx = 0.005\ny = 0.01\nradius = -1.0\n"
        );
        let e = error_of(&text);
        assert_eq!(e.key, "bubble[1].radius");
        assert_eq!(e.line, Some(23), "{e}");
    }

    #[test]
    fn a_wrong_type_or_enum_value_says_what_is_expected() {
        let e = error_of(&MINIMAL.replace("tau = 0.8", "tau = 0.8\ncollision = \"lbgk\""));
        assert!(e.to_string().contains("bgk") && e.line == Some(11), "{e}");
        let e = error_of(&MINIMAL.replace("tau = 0.8", "tau = \"big\""));
        assert!(e.line == Some(10), "{e}");
    }

    #[test]
    fn a_width_that_is_not_whole_cells_is_refused() {
        let e = error_of(&MINIMAL.replace("width = 0.01", "width = 0.01005"));
        assert_eq!(e.key, "domain.width");
    }

    #[test]
    fn without_a_lattice_the_body_step_is_required() {
        let text = MINIMAL.replace("[lattice]\nspacing = 1.0e-4\ndt = 1.0e-3\ntau = 0.8\n", "")
            + "\n[[bubble]]\nx = 0.005\ny = 0.005\nradius = 0.001\n";
        assert_eq!(error_of(&text).key, "run.dt");
    }
}

#[cfg(test)]
mod round_trip {
    use super::*;
    use proptest::prelude::*;

    fn edge() -> impl Strategy<Value = EdgePair> {
        prop_oneof![Just(EdgePair::Wall), Just(EdgePair::Periodic)]
    }

    fn operator() -> impl Strategy<Value = Operator> {
        prop_oneof![
            Just(Operator::Bgk),
            Just(Operator::Trt),
            Just(Operator::Mrt)
        ]
    }

    fn kernel() -> impl Strategy<Value = KernelChoice> {
        prop_oneof![
            Just(KernelChoice::Peskin4),
            Just(KernelChoice::Roma3),
            Just(KernelChoice::Hat2)
        ]
    }

    fn drive() -> impl Strategy<Value = DriveKind> {
        prop_oneof![
            Just(DriveKind::None),
            Just(DriveKind::InitialVelocity),
            Just(DriveKind::VerticalVelocity),
            Just(DriveKind::Acceleration)
        ]
    }

    prop_compose! {
        fn lattice()(spacing in 1e-5f64..1e-3, dt in 1e-7f64..1e-3, tau in 0.50001f64..2.0,
                     collision in operator(), trt_magic in 0.01f64..1.0,
                     tau_minus_max in 0.6f64..100.0, mrt_bulk_rate in 0.1f64..1.9,
                     gravity_in_fluid in any::<bool>(), mach_limit in 0.01f64..1.0) -> LatticeSection {
            LatticeSection { spacing, dt, tau, collision, trt_magic, tau_minus_max, mrt_bulk_rate,
                             gravity_in_fluid, mach_limit }
        }
    }

    prop_compose! {
        fn bubble()(x in 0.0f64..1.0, y in 0.0f64..1.0, radius in 1e-5f64..1e-2,
                    density in 0.1f64..500.0, drive in drive(), drive_value in -1.0f64..1.0) -> BubbleEntry {
            BubbleEntry { x, y, radius, density, drive, drive_value }
        }
    }

    prop_compose! {
        fn ibm()(kernel in kernel(), cg in any::<bool>(), passes in 1u32..10,
                 tolerance in 1e-9f64..1e-2, markers in proptest::option::of(3u32..100),
                 marker_spacing in 0.2f64..3.0, hydraulic_radius_factor in 0.1f64..=1.0,
                 virtual_mass in 0.0f64..2.0, implicit_added_mass in any::<bool>()) -> Ibm {
            Ibm { kernel, method: if cg { IbmMethod::Cg } else { IbmMethod::Passes }, passes,
                  tolerance, markers, marker_spacing, hydraulic_radius_factor, virtual_mass,
                  implicit_added_mass }
        }
    }

    prop_compose! {
        fn scene()(cells_x in 2u32..400, cells_y in 2u32..400, lattice in proptest::option::of(lattice()),
                   x_edges in edge(), y_edges in edge(), thickness in 1e-3f64..2.0,
                   ibm in ibm(), bubbles in proptest::collection::vec(bubble(), 0..4),
                   grains in proptest::collection::vec((0.0f64..1.0, 0.0f64..1.0, 1e-5f64..1e-2), 0..4),
                   packing in proptest::option::of((any::<u64>(), 1u32..1000, 1e-5f64..1e-3, 0.0f64..0.5)),
                   end_time in 1e-3f64..10.0, output_interval in 1u64..10_000,
                   snapshot_times in proptest::collection::vec(0.0f64..10.0, 0..5),
                   bonds in any::<bool>(), softening in proptest::option::of(1e3f64..1e8)) -> Scene {
            let spacing = lattice.as_ref().map_or(1e-4, |l| l.spacing);
            let has_grains = !grains.is_empty() || packing.is_some();
            Scene {
                name: "random".into(),
                description: "a random scene".into(),
                domain: Domain { width: f64::from(cells_x) * spacing, height: f64::from(cells_y) * spacing,
                                 thickness, x_edges, y_edges },
                fluid: Fluid::default(),
                environment: Environment::default(),
                run: Run { end_time, output_interval, snapshot_times,
                           dt: lattice.is_none().then_some(1e-4) },
                lattice,
                ibm,
                coupling: Coupling::default(),
                dem: has_grains.then_some(Dem { density: 2650.0, normal_stiffness: 5e7,
                    tangential_stiffness: 2e5, friction: 0.5, restitution: 0.5, global_damping: 0.0,
                    safety_factor: 0.1, substepping: true }),
                grain: grains.into_iter().map(|(x, y, radius)| Grain { x, y, radius }).collect(),
                packing: packing.map(|(seed, count, radius_min, extra)| Packing { seed, count, radius_min,
                    radius_max: radius_min * (1.0 + extra), region: None, gap: 0.01 }),
                bonds: bonds.then(|| Bonds { gap_tolerance: 0.02, tensile_strength: 5.0, shear_strength: 2.5,
                    normal_stiffness: 5e6, tangential_stiffness: 1e5,
                    law: if softening.is_some() { BondLaw::Softening } else { BondLaw::Brittle },
                    softening_stiffness: softening, damping_ratio: 0.0 }),
                capillary: Capillary::default(),
                bubble: bubbles,
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        /// Issue 6: a scene survives a round trip (write TOML, read it back) unchanged.
        #[test]
        fn a_scene_survives_a_toml_round_trip(scene in scene()) {
            prop_assume!(scene.validate().is_ok());
            let text = to_toml(&scene);
            let again = parse(&text, "random.toml").map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
            prop_assert_eq!(&scene, &again);
            // No inline tables: every table is a `[section]` or `[[array]]` header.
            prop_assert!(!text.contains("= {"), "{}", text);
        }
    }
}
