//! Serde mirrors (`#[serde(remote = …)]`) of the types a checkpoint holds whose crates do not
//! derive serde for them: the DEM state and its parts, the DEM's [`Loads`], and two of this
//! crate's enums. Each mirror lists its type's fields, so a field added upstream breaks the
//! build here instead of being silently left out of the checkpoint. Once `ebullition-dem`
//! derives serde on [`DemState`] and its parts, the DEM mirrors can go.

use crate::{InternalFluidTerm, LoadFilter};
use ebullition_dem::contact::linear_spring_dashpot::History;
use ebullition_dem::{Bond, Breakage, DemState, Loads, PairEntry, Particles, WallEntry};
use glam::DVec2;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// `#[serde(with = "…")]` for a `Vec` of a mirrored type: a module `$module` that writes and
/// reads the elements through the mirror `$def`.
macro_rules! vec_with {
    ($module:ident, $ty:ty, $def:tt) => {
        pub(super) mod $module {
            use super::*;
            #[derive(Serialize)]
            struct Ref<'a>(#[serde(with = $def)] &'a $ty);
            #[derive(Deserialize)]
            struct Own(#[serde(with = $def)] $ty);
            pub fn serialize<S: Serializer>(v: &[$ty], s: S) -> Result<S::Ok, S::Error> {
                s.collect_seq(v.iter().map(Ref))
            }
            pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<$ty>, D::Error> {
                let v = Vec::<Own>::deserialize(d)?;
                Ok(v.into_iter().map(|Own(x)| x).collect())
            }
        }
    };
}

vec_with!(pair_entries, PairEntry, "PairEntryDef");
vec_with!(wall_entries, WallEntry, "WallEntryDef");
vec_with!(bonds, Bond, "BondDef");

#[derive(Serialize, Deserialize)]
#[serde(remote = "LoadFilter")]
pub(super) enum LoadFilterDef {
    None,
    TwoStepMean,
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "InternalFluidTerm")]
pub(super) enum InternalFluidTermDef {
    Included,
    Omitted,
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "Loads")]
pub(super) struct LoadsDef {
    force: Vec<DVec2>,
    torque: Vec<f64>,
}

/// `#[serde(with = "previous")]` for the last step's loads, `Option<(marker, implicit)>`.
pub(super) mod previous {
    use super::*;
    #[derive(Serialize)]
    struct Ref<'a>(#[serde(with = "LoadsDef")] &'a Loads);
    #[derive(Deserialize)]
    struct Own(#[serde(with = "LoadsDef")] Loads);
    pub fn serialize<S: Serializer>(v: &Option<(Loads, Loads)>, s: S) -> Result<S::Ok, S::Error> {
        v.as_ref().map(|(a, b)| (Ref(a), Ref(b))).serialize(s)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(
        d: D,
    ) -> Result<Option<(Loads, Loads)>, D::Error> {
        let v = Option::<(Own, Own)>::deserialize(d)?;
        Ok(v.map(|(Own(a), Own(b))| (a, b)))
    }
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "History")]
struct HistoryDef {
    tangential_m: f64,
    rolling_rad: f64,
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "PairEntry")]
struct PairEntryDef {
    partner: u32,
    bond: Option<u32>,
    damping: f64,
    #[serde(with = "HistoryDef")]
    history: History,
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "WallEntry")]
struct WallEntryDef {
    wall: u32,
    damping: f64,
    #[serde(with = "HistoryDef")]
    history: History,
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "Bond")]
struct BondDef {
    i: usize,
    j: usize,
    rest_distance_m: f64,
    rest_rotation_rad: f64,
    min_overlap_m: f64,
    tangential_m: f64,
    normal_force_n: f64,
    tangential_force_n: f64,
    broken: bool,
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "Particles")]
struct ParticlesDef {
    thickness_m: f64,
    position: Vec<DVec2>,
    velocity: Vec<DVec2>,
    angle: Vec<f64>,
    angular_velocity: Vec<f64>,
    radius: Vec<f64>,
    mass: Vec<f64>,
    inertia: Vec<f64>,
    material: Vec<u16>,
    added_mass: Vec<f64>,
    added_inertia: Vec<f64>,
    extra_force: Vec<DVec2>,
    extra_torque: Vec<f64>,
    fixed: Vec<bool>,
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "DemState")]
pub(super) struct DemStateDef {
    #[serde(with = "ParticlesDef")]
    particles: Particles,
    time_s: f64,
    steps: u64,
    rebuilds: u64,
    force: Vec<DVec2>,
    torque: Vec<f64>,
    predicted_velocity: Vec<DVec2>,
    predicted_angular_velocity: Vec<f64>,
    reference_positions: Vec<DVec2>,
    pair_start: Vec<u32>,
    #[serde(with = "pair_entries")]
    pairs: Vec<PairEntry>,
    wall_start: Vec<u32>,
    #[serde(with = "wall_entries")]
    wall_contacts: Vec<WallEntry>,
    #[serde(with = "bonds")]
    bonds: Vec<Bond>,
    breakages: Vec<Breakage>,
    #[serde(with = "LoadsDef")]
    external: Loads,
    sources_primed: bool,
    refresh_pending: bool,
}
