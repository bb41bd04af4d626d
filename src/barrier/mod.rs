//! Safety barrier certificates (section 3.3 of the reference): the constraint
//! rows, an exact 2-variable QP solver with Farkas certificates, clarabel
//! wrappers for the 2-variable and the centralized QP, the Clopper-Pearson
//! bound (`clopper_pearson`) and sampling helpers (`sampling`); the deployed
//! controller in one place (`controller`: the compiled plan, frames, rows,
//! the solve's outcome as data, the fallback), which the configurations and
//! the closed-loop simulation both call; for a plan's team: the
//! configuration model and its evaluation (`configuration`), the seeded
//! campaign (`campaign`), the worst-case search (`worst_case`), the roadmap's
//! deadlock mitigation (`deadlock`) and the feasibility margin (`depth`).
//!
//! Edge: knows plan parameters and geometry; does no I/O. `clarabel_qp` is the
//! only file that touches clarabel.

pub mod campaign;
pub mod clarabel_qp;
pub mod clopper_pearson;
pub mod configuration;
pub mod constraints;
pub mod controller;
pub mod deadlock;
pub mod decomposed_qp;
pub mod depth;
pub mod dual_qp;
pub mod exact_qp;
pub mod fallback;
pub mod joint_farkas;
pub mod row_lists;
pub mod sampling;
pub mod worst_case;

pub use clarabel_qp::*;
pub use clopper_pearson::clopper_pearson_upper;
pub use constraints::*;
pub use exact_qp::*;

#[cfg(test)]
mod differential_tests;
