//! Temporal checking of the synchronization skeleton: the product with a
//! TGBA, fair emptiness, lasso extraction and independent replay, and the
//! deadlock search.

pub mod atoms;
pub mod couvreur;
pub mod deadlock;
pub mod formula;
pub mod lasso;
pub mod product;
pub mod promela;
pub mod repair;
pub mod replay;
pub mod symmetry;

pub use crate::skeleton::Scope;
pub use formula::{check_formula, check_formula_with_tgba, check_robot_formula, check_robot_formula_with_tgba, Outcome, Reduction};
pub use lasso::{Lasso, LassoState};

#[cfg(test)]
mod por_tests;
#[cfg(test)]
mod resource_tests;
#[cfg(test)]
mod tests;
