//! Scene files: a TOML description of one simulation, in SI units.
//!
//! A scene says which phases exist (a `[lattice]` section makes a fluid; `[[grain]]` entries or a
//! `[packing]` make a DEM skeleton; `[[bubble]]` entries make gas bubbles), the domain, the fluid,
//! the collision operator, the immersed-boundary settings, the run length and the outputs.
//! Every table is read with `deny_unknown_fields`: a misspelt key is an error that names the
//! file, the line and the key. Values outside their domain (a non-positive size, τ ≤ ½, NaN) are
//! rejected by [`Scene::validate`], again with the file, line and key. So are TOML errors (a
//! duplicate key, a wrong type, an unknown variant, a missing field: `bubble[1].radius`) and a
//! file that is not UTF-8 (with the column of the first bad byte). A file or text over
//! [`MAX_SCENE_BYTES`] is refused without reading more than that.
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
mod locate;
pub mod presets;
pub mod units;

pub use ebullition_coupling::scene::*;
use locate::{error_key, key_line, line_key, line_of};
use std::io::Read;
use std::path::Path;
pub use units::to_toml_with_units;

/// The largest scene file (or text) read, in bytes: 1 MiB.
///
/// The largest preset is under 4 kB (`silt-bed`, 3 946 B). Grains are the only entries a scene
/// lists by the thousand: a hand-written `[[grain]]` entry (`x = 0.01234` and so on) takes
/// 50–60 B, so 1 MiB holds 17 000–20 000 of them, and about 11 600 as [`to_toml`] writes them
/// (full precision, ~90 B each); a larger bed is a `[packing]`. The limit keeps a wrong path
/// (a log, a device such as `/dev/zero`) from being read into memory without end.
pub const MAX_SCENE_BYTES: u64 = 1 << 20;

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

/// Parses and validates a scene; `file` names it in errors. A text longer than
/// [`MAX_SCENE_BYTES`] is refused.
pub fn parse(text: &str, file: &str) -> Result<Scene, SceneError> {
    let error = |line, key, message| SceneError {
        file: file.into(),
        line,
        key,
        message,
    };
    if text.len() as u64 > MAX_SCENE_BYTES {
        return Err(error(
            None,
            String::new(),
            too_large(Some(text.len() as u64)),
        ));
    }
    let scene: Scene = toml::from_str(text).map_err(|e| {
        let line = e.span().map(|s| line_of(text, s.start));
        error(line, error_key(text, &e), e.message().trim().to_string())
    })?;
    scene
        .validate()
        .map_err(|(key, message)| error(key_line(text, &key), key, message))?;
    Ok(scene)
}

/// Reads a scene from a file, refusing one larger than [`MAX_SCENE_BYTES`] (at most that many
/// bytes and one more are read, from a device or a pipe too) or one that is not UTF-8 text.
pub fn read(path: &Path) -> Result<Scene, SceneError> {
    let file = path.display().to_string();
    let error = |line, key, message| SceneError {
        file: file.clone(),
        line,
        key,
        message,
    };
    let io_error = |e: std::io::Error| {
        error(
            None,
            String::new(),
            format!("cannot read the scene file: {e}"),
        )
    };
    let f = std::fs::File::open(path).map_err(io_error)?;
    let size = f.metadata().ok().filter(|m| m.is_file()).map(|m| m.len());
    if let Some(size) = size.filter(|&s| s > MAX_SCENE_BYTES) {
        return Err(error(None, String::new(), too_large(Some(size))));
    }
    let mut bytes = Vec::new();
    f.take(MAX_SCENE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(io_error)?;
    if bytes.len() as u64 > MAX_SCENE_BYTES {
        return Err(error(None, String::new(), too_large(None)));
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        let bytes = e.as_bytes();
        let at = e.utf8_error().valid_up_to();
        let line_start = bytes[..at]
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |n| n + 1);
        let lossy = String::from_utf8_lossy(bytes);
        error(
            Some(line_of(&lossy, at)),
            line_key(&lossy, at),
            format!(
                "the file is not UTF-8 text: byte 0x{:02x} at column {} is not valid UTF-8",
                bytes[at],
                at - line_start + 1
            ),
        )
    })?;
    parse(&text, &file)
}

/// The message for a scene of `size` bytes (`None`: not known, but more than the limit).
fn too_large(size: Option<u64>) -> String {
    let size = size.map_or(format!("more than {MAX_SCENE_BYTES}"), |s| s.to_string());
    format!(
        "the scene is {size} bytes, over the limit of {MAX_SCENE_BYTES} bytes (1 MiB); \
         list many grains with a `[packing]` instead"
    )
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
        assert_eq!((e.key.as_str(), e.line), ("lattice.tau", Some(7)));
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
    fn a_flow_pair_parses_round_trips_and_names_its_errors() {
        let flow = MINIMAL.replace(
            "height = 0.02\n",
            "height = 0.02\nx_edges = \"flow\"\n\n[domain.inflow]\nspeed = 0.01\n\n[domain.outflow]\npressure = 1.0\n",
        );
        let s = parse(&flow, "scene.toml").unwrap();
        assert_eq!(s.domain.x_edges, EdgePair::Flow);
        assert_eq!(s.domain.inflow.unwrap().profile, InflowProfile::Parabolic);
        assert_eq!(parse(&to_toml(&s), "again").unwrap(), s);
        // Without its inflow; an inflow without a flow pair; two flow pairs; no lattice.
        let e = error_of(&flow.replace("[domain.inflow]\nspeed = 0.01\n", ""));
        assert_eq!(e.key, "domain.inflow", "{e}");
        let e = error_of(&flow.replace("x_edges = \"flow\"", "x_edges = \"wall\""));
        assert_eq!((e.key.as_str(), e.line), ("domain.inflow", Some(8)), "{e}");
        let e = error_of(&flow.replace(
            "x_edges = \"flow\"",
            "x_edges = \"flow\"\ny_edges = \"flow\"",
        ));
        assert_eq!((e.key.as_str(), e.line), ("domain.y_edges", Some(7)), "{e}");
        // 10 m/s is 100 h/Δt on this lattice, far above its speed of sound.
        let e = error_of(&flow.replace("speed = 0.01", "speed = 10.0"));
        assert_eq!(
            (e.key.as_str(), e.line),
            ("domain.inflow.speed", Some(9)),
            "{e}"
        );
        assert!(e.to_string().contains("speed of sound"), "{e}");
        // ρ₀ c_s² = 1000 kg/m³ × (0.1 m/s)²/3 = 3.33 Pa: 10 Pa is a lattice density of 4.
        let e = error_of(&flow.replace("pressure = 1.0", "pressure = 10.0"));
        assert_eq!(e.key, "domain.outflow.pressure", "{e}");
        let e = error_of(&flow.replace("speed = 0.01", "speed = 0.01\nprofile = \"plug\""));
        assert!(e.to_string().contains("uniform"), "{e}");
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

    /// `MINIMAL` and two `[[bubble]]` entries; the second one's `radius` is on line 23.
    fn two_bubbles(second_radius: &str) -> String {
        format!(
            "{MINIMAL}\n[[bubble]]\nx = 0.005\ny = 0.005\nradius = 0.001\n\n[[bubble]]\nx = 0.005\ny = 0.01\n{second_radius}\n"
        )
    }

    fn key_and_line(e: &SceneError) -> (&str, Option<usize>) {
        (e.key.as_str(), e.line)
    }

    #[test]
    fn a_duplicate_key_names_its_table_and_line() {
        let e = error_of(&MINIMAL.replace("tau = 0.8", "tau = 0.8\ntau = 0.9"));
        assert_eq!(key_and_line(&e), ("lattice.tau", Some(11)), "{e}");
        assert_eq!(e.to_string(), "scene.toml:11: `lattice.tau`: duplicate key");
        let e = error_of(&two_bubbles("radius = 0.001\nx = 0.006"));
        assert_eq!(key_and_line(&e), ("bubble[1].x", Some(24)), "{e}");
        let e = error_of(&format!("{MINIMAL}\n[lattice]\ntau = 0.9\n"));
        assert_eq!(key_and_line(&e), ("lattice", Some(15)), "{e}");
    }

    #[test]
    fn a_wrong_type_names_the_key() {
        let e = error_of(&MINIMAL.replace("tau = 0.8", "tau = \"x\""));
        assert_eq!(key_and_line(&e), ("lattice.tau", Some(10)), "{e}");
        assert!(e.message.contains("expected f64"), "{e}");
        let e = error_of(&two_bubbles("radius = \"big\""));
        assert_eq!(key_and_line(&e), ("bubble[1].radius", Some(23)), "{e}");
        assert_eq!(
            e.to_string(),
            "scene.toml:23: `bubble[1].radius`: invalid type: string \"big\", expected f64"
        );
    }

    #[test]
    fn an_unknown_variant_or_key_names_the_key() {
        let e = error_of(&MINIMAL.replace("tau = 0.8", "tau = 0.8\ncollision = \"xyz\""));
        assert_eq!(key_and_line(&e), ("lattice.collision", Some(11)), "{e}");
        assert!(e.message.contains("unknown variant `xyz`"), "{e}");
        let e = error_of(&MINIMAL.replace("tau = 0.8", "tau = 0.8\ntaux = 1.0"));
        assert_eq!(key_and_line(&e), ("lattice.taux", Some(11)), "{e}");
    }

    #[test]
    fn a_missing_field_names_its_table_and_the_field() {
        let e = error_of(&MINIMAL.replace("tau = 0.8\n", ""));
        assert_eq!(key_and_line(&e), ("lattice.tau", Some(7)), "{e}");
        let e = error_of(&two_bubbles(""));
        assert_eq!(key_and_line(&e), ("bubble[1].radius", Some(20)), "{e}");
        let e = error_of(&MINIMAL.replace("[run]\nend_time = 0.1\n", ""));
        assert_eq!(key_and_line(&e), ("run", Some(1)), "{e}");
    }

    /// A file under the temporary directory, unique to this process and `name`.
    fn temp_file(name: &str, bytes: &[u8]) -> std::path::PathBuf {
        let path = std::env::temp_dir().join(format!(
            "ebullition-scene-{}-{name}.toml",
            std::process::id()
        ));
        std::fs::write(&path, bytes).unwrap();
        path
    }

    #[test]
    fn a_file_that_is_not_utf8_names_line_column_and_key() {
        let mut bytes = MINIMAL.as_bytes().to_vec();
        bytes[9] = 0xff; // `name = "b` then 0xff: line 1, column 10
        let path = temp_file("not-utf8", &bytes);
        let e = read(&path).unwrap_err();
        std::fs::remove_file(&path).unwrap();
        assert_eq!(key_and_line(&e), ("name", Some(1)), "{e}");
        assert_eq!(
            e.message,
            "the file is not UTF-8 text: byte 0xff at column 10 is not valid UTF-8"
        );
        assert!(
            e.to_string()
                .starts_with(&format!("{}:1: `name`: ", path.display()))
        );
    }

    #[test]
    fn an_oversized_file_or_text_is_refused() {
        let big = format!("{MINIMAL}{}", "#".repeat(MAX_SCENE_BYTES as usize));
        let path = temp_file("oversized", big.as_bytes());
        let e = read(&path).unwrap_err();
        std::fs::remove_file(&path).unwrap();
        assert_eq!(key_and_line(&e), ("", None), "{e}");
        assert_eq!(e.file, path.display().to_string());
        let size = big.len();
        assert!(e.message.contains(&format!("is {size} bytes")), "{e}");
        assert!(e.message.contains("limit of 1048576 bytes"), "{e}");
        let e = error_of(&big);
        assert_eq!(key_and_line(&e), ("", None), "{e}");
        assert!(e.message.contains(&format!("is {size} bytes")), "{e}");
        assert!(parse(&MINIMAL.replace("box", &"b".repeat(1 << 19)), "s").is_ok());
    }

    #[cfg(unix)]
    #[test]
    fn a_device_is_read_no_further_than_the_limit() {
        let e = read(Path::new("/dev/zero")).unwrap_err();
        assert_eq!(key_and_line(&e), ("", None), "{e}");
        assert_eq!(e.file, "/dev/zero");
        assert!(
            e.message
                .contains("more than 1048576 bytes, over the limit"),
            "{e}"
        );
    }

    #[test]
    fn the_size_limit_holds_thousands_of_grains() {
        // The largest preset, comments and all, is a small fraction of the limit.
        let largest = presets::PRESETS.iter().map(|p| p.toml.len()).max().unwrap();
        assert!(largest * 100 < MAX_SCENE_BYTES as usize, "{largest}");
        let by_hand = "[[grain]]\nx = 0.01234\ny = 0.00567\nradius = 0.00075\n\n".len();
        let base = parse(MINIMAL, "s").unwrap();
        let grain = Grain::new(0.1 / 3.0, 0.2 / 3.0, 1e-3 / 3.0);
        let bytes = |n| {
            let scene = Scene {
                grain: vec![grain.clone(); n],
                ..base.clone()
            };
            to_toml(&scene).len()
        };
        let written = (bytes(1000) - bytes(0)) / 1000;
        assert!(MAX_SCENE_BYTES as usize / by_hand > 15_000);
        assert!(MAX_SCENE_BYTES as usize / written > 10_000);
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
                     gravity_in_fluid in any::<bool>(), mach_limit in 0.01f64..1.0,
                     in_place in any::<bool>(), narrow in any::<bool>()) -> LatticeSection {
            let streaming = if in_place { Streaming::InPlace } else { Streaming::TwoLattice };
            let storage = if narrow && in_place { Storage::F32 } else { Storage::F64 };
            LatticeSection { spacing, dt, tau, collision, trt_magic, tau_minus_max, mrt_bulk_rate,
                             gravity_in_fluid, mach_limit, streaming, storage }
        }
    }

    prop_compose! {
        fn bubble()(x in 0.0f64..1.0, y in 0.0f64..1.0, radius in 1e-5f64..1e-2,
                    density in 0.1f64..500.0, drive in drive(), drive_value in -1.0f64..1.0) -> BubbleEntry {
            BubbleEntry { x, y, radius, density, drive, drive_value, drive_ramp: 0.0 }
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
                   packing in proptest::option::of((0..=i64::MAX as u64, 1u32..1000, 1e-5f64..1e-3, 0.0f64..0.5)),
                   end_time in 1e-3f64..10.0, output_interval in 1u64..10_000,
                   snapshot_fractions in proptest::collection::vec(0.0f64..=1.0, 0..5),
                   bonds in any::<bool>(), softening in proptest::option::of(1e3f64..1e8)) -> Scene {
            let spacing = lattice.as_ref().map_or(1e-4, |l| l.spacing);
            let has_grains = !grains.is_empty() || packing.is_some();
            Scene {
                name: "random".into(),
                description: "a random scene".into(),
                domain: Domain { width: f64::from(cells_x) * spacing, height: f64::from(cells_y) * spacing,
                                 thickness, x_edges, y_edges, inflow: None, outflow: None },
                fluid: Fluid::default(),
                environment: Environment::default(),
                run: Run { end_time, output_interval,
                           snapshot_times: snapshot_fractions.iter().map(|f| f * end_time).collect(),
                           dt: lattice.is_none().then_some(1e-4) },
                lattice,
                ibm,
                coupling: Coupling::default(),
                dem: has_grains.then_some(Dem { density: 2650.0, normal_stiffness: 5e7,
                    tangential_stiffness: 2e5, friction: 0.5, restitution: 0.5, global_damping: 0.0,
                    safety_factor: 0.1, substepping: true }),
                grain: grains.into_iter().map(|(x, y, radius)| Grain::new(x, y, radius)).collect(),
                packing: packing.map(|(seed, count, radius_min, extra)| Packing { seed, count, radius_min,
                    radius_max: radius_min * (1.0 + extra), region: None, gap: 0.01,
                    settle: Default::default() }),
                bonds: bonds.then(|| Bonds { gap_tolerance: 0.02, tensile_strength: 5.0, shear_strength: 2.5,
                    normal_stiffness: 5e6, tangential_stiffness: 1e5,
                    law: if softening.is_some() { BondLaw::Softening } else { BondLaw::Brittle },
                    softening_stiffness: softening, damping_ratio: 0.0 }),
                capillary: Capillary::default(),
                bubble: bubbles,
                output: Default::default(),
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
