//! Bonds between disks (cementation).
//!
//! Which one should I use? There is one: [`strain_softening`], the paper's model (Wang et al.)
//! with the signs and rules of docs/model.md §3. Its brittle limit (`Softening::Brittle`) is the
//! sand preset's bond.

pub mod strain_softening;

pub use strain_softening::{Bond, BondLaw, BreakMode, Breakage, Softening};
