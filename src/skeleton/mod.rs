//! The synchronization skeleton: the asynchronous composition of the groups'
//! controllers with their sync barriers (docs/plan-format.md, "Execution
//! semantics"). Knows nothing of formulas, automata or geometry.

pub mod compose;
pub mod occupancy;
#[cfg(test)]
pub(crate) mod testkit;

pub use compose::{Composition, CompositionError, GlobalState, GlobalStateView, GroupState, GroupView, Scope, Step};
pub use occupancy::reachable_occupancies;
