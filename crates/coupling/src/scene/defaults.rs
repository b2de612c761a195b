//! The defaults of the optional scene keys, shared by serde and the constructors.

use super::{BondLaw, IbmMethod, KernelChoice, Operator};

pub(super) fn one() -> f64 {
    1.0
}
pub(super) fn half() -> f64 {
    0.5
}
pub(super) fn yes() -> bool {
    true
}
pub(super) fn default_operator() -> Operator {
    Operator::Trt
}
pub(super) fn default_magic() -> f64 {
    3.0 / 16.0
}
pub(super) fn default_tau_minus_max() -> f64 {
    10.0
}
pub(super) fn default_mach_limit() -> f64 {
    0.3
}
pub(super) fn default_water_density() -> f64 {
    1000.0
}
pub(super) fn default_water_viscosity() -> f64 {
    1e-6
}
pub(super) fn default_gravity() -> f64 {
    9.81
}
pub(super) fn default_surface_pressure() -> f64 {
    1.0e7
}
pub(super) fn default_kernel() -> KernelChoice {
    KernelChoice::Roma3
}
pub(super) fn default_ibm_method() -> IbmMethod {
    IbmMethod::Passes
}
pub(super) fn default_passes() -> u32 {
    3
}
pub(super) fn default_ibm_tolerance() -> f64 {
    1e-6
}
pub(super) fn default_grain_density() -> f64 {
    2650.0
}
pub(super) fn default_safety() -> f64 {
    0.1
}
pub(super) fn default_gap() -> f64 {
    0.01
}
pub(super) fn default_bond_gap() -> f64 {
    0.02
}
pub(super) fn default_bond_law() -> BondLaw {
    BondLaw::Brittle
}
pub(super) fn default_bubble_density() -> f64 {
    100.0
}
pub(super) fn default_surface_tension() -> f64 {
    0.0756
}
pub(super) fn default_contact_angle() -> f64 {
    30.0
}
pub(super) fn default_alpha() -> f64 {
    0.1
}
pub(super) fn default_output_interval() -> u64 {
    1000
}

// What serialisation leaves out: the defaults of the optional per-grain keys.
pub(super) fn is_zero(v: &f64) -> bool {
    *v == 0.0
}
pub(super) fn is_zero_vector(v: &[f64; 2]) -> bool {
    v[0] == 0.0 && v[1] == 0.0
}
pub(super) fn is_false(v: &bool) -> bool {
    !*v
}
