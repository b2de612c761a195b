//! The built-in scenes: the paper's three scenarios as printed (`tube`, `sand`, `silt`) and a
//! fast variant of each with consistent parameters (`tube-fast`, `sand-fast`, `silt-fast`), and
//! `silt-bed`, silt's grains as a dense bonded bed under a stiff lattice fluid, the form in
//! which its cracks appear (docs/scenarios.md), and `sand-psm`, `sand-fast` with the grains on
//! partially saturated cells (docs/model.md §2b).
//!
//! Each preset is a commented TOML file (`crates/io/presets/*.toml`) compiled into the binary;
//! the comments say which values are the paper's and which we chose (docs/model.md §5).

/// A built-in scene.
#[derive(Clone, Copy, Debug)]
pub struct Preset {
    /// The preset's name, as given to `run`, `check` and `scenes show`.
    pub name: &'static str,
    /// The scene, as commented TOML.
    pub toml: &'static str,
}

/// All presets, in the order `ebullition scenes` lists them.
pub const PRESETS: &[Preset] = &[
    Preset {
        name: "tube",
        toml: include_str!("../../presets/tube.toml"),
    },
    Preset {
        name: "tube-fast",
        toml: include_str!("../../presets/tube-fast.toml"),
    },
    Preset {
        name: "sand",
        toml: include_str!("../../presets/sand.toml"),
    },
    Preset {
        name: "sand-fast",
        toml: include_str!("../../presets/sand-fast.toml"),
    },
    Preset {
        name: "sand-psm",
        toml: include_str!("../../presets/sand-psm.toml"),
    },
    Preset {
        name: "silt",
        toml: include_str!("../../presets/silt.toml"),
    },
    Preset {
        name: "silt-fast",
        toml: include_str!("../../presets/silt-fast.toml"),
    },
    Preset {
        name: "silt-bed",
        toml: include_str!("../../presets/silt-bed.toml"),
    },
];

/// The preset of this name.
pub fn find(name: &str) -> Option<&'static Preset> {
    PRESETS.iter().find(|p| p.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene;

    #[test]
    fn every_preset_parses_and_is_named_after_itself() {
        for p in PRESETS {
            let scene = scene::parse(p.toml, p.name).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(scene.name, p.name);
        }
    }

    #[test]
    fn every_preset_survives_a_round_trip() {
        for p in PRESETS {
            let scene = scene::parse(p.toml, p.name).unwrap();
            let again = scene::parse(&scene::to_toml(&scene), p.name).unwrap();
            assert_eq!(scene, again, "{}", p.name);
        }
    }
}
