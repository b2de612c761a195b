//! Discrete element method for disks (being written; see issue 4).
//!
//! - [`force`]: the shared force vocabulary ([`force::BodyView`], [`force::Loads`],
//!   [`force::ForceSource`]), used by grains here and by bubbles in `ebullition-bubble`.

pub mod force;
