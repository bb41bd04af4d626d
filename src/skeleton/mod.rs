//! The synchronization skeleton: the asynchronous composition of the groups'
//! controllers with their sync barriers (plan-format.md, "Execution
//! semantics"). Knows nothing of formulas, automata or geometry.

pub mod compose;
#[cfg(test)]
pub(crate) mod testkit;

pub use compose::{Composition, CompositionError, GlobalState, GlobalStateView, GroupState, GroupView, Scope, Step};
