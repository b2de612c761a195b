//! Neighbour search.
//!
//! [`cell_list`]: a uniform grid of cells at least one interaction range wide, filled by a
//! counting sort (O(N)); the system uses it to build a Verlet list of candidate pairs with a
//! skin, rebuilt only when some particle has moved more than half the skin.

pub mod cell_list;

pub use cell_list::CellList;
