//! Proof obligations about the barrier certificates of the reference
//! (docs/reference.md, section 3.3, equations (5)-(9) and Theorem 3.1),
//! written as stand-alone SMT-LIB2 scripts, decided by z3, and re-checked.
//!
//! Owns: the [`ProofObligation`] data (claim text, script, the numbers needed
//! to re-check a counterexample), the builders in [`obligations`], the z3 call
//! in [`solve`] and the independent numeric re-checker in [`model_check`].
//! Edge: it knows the plan's numbers only (`crate::plan::Robots`,
//! `DynamicObstacle`); it does no file I/O and knows nothing of certificates:
//! the caller turns an [`SmtOutcome`] into an obligation verdict with the id
//! `barrier/<team>/<claim>` ([`crate::ids::BarrierClaim`]).
//!
//! Every script asserts the NEGATION of its claim, so `unsat` means proved and
//! `sat` means refuted. A `sat` answer is only reported as
//! [`SmtOutcome::Refuted`] after [`model_check::check_model`] has re-evaluated the
//! claim at the model values in f64 from the physical formulas (norms,
//! closest points, a 2D linear-programme feasibility test), independently of
//! how the script encodes them; otherwise it is [`SmtOutcome::ModelNotConfirmed`].
//! This is the only module that touches the z3 crate.

pub mod model_check;
pub mod obligations;
pub mod smtlib;
pub mod solve;

#[cfg(test)]
mod joint_map_tests;
#[cfg(test)]
mod step_safe_tests;
#[cfg(test)]
mod tests;

use std::collections::BTreeMap;

pub use obligations::step_safe::StepLimits;
pub use obligations::{
    obligations_for_plan_team, obligations_for_team, reference_findings_for_team, step_limits_for_plan_team, step_obstacles_for_plan_team,
    TeamBarrierContext,
};
pub use solve::{check, z3_version};

use crate::ids::BarrierClaim;
use crate::plan::SpeedNorm;

/// What a `sat` answer means for every obligation here.
pub const EXPECTED: &str = "unsat means proved";

/// One claim, its SMT-LIB2 script (asserting the claim's negation) and the
/// data the re-checker needs.
#[derive(Clone, Debug)]
pub struct ProofObligation {
    /// The claim's id below `barrier/<team>/`, e.g. `feasibility-bound`.
    pub id: BarrierClaim,
    /// The claim in words, with the reference's equation numbers.
    pub claim: String,
    /// A complete SMT-LIB2 script: set-logic, declarations, the negation of the
    /// claim, `(check-sat)`, `(get-model)`.
    pub smtlib: String,
    /// Always [`EXPECTED`].
    pub expected: &'static str,
    /// What the claim takes as given beyond the plan's numbers (printed in
    /// the obligation's method).
    pub assumptions: Vec<String>,
    /// The claim as data, for the numeric re-check of a counterexample.
    pub semantics: Semantics,
}

/// The result of deciding one obligation.
#[derive(Clone, Debug, PartialEq)]
pub enum SmtOutcome {
    /// z3 showed the negation unsatisfiable.
    Proved,
    /// z3 found a model of the negation and the re-checker confirmed it.
    Refuted {
        /// Variable name to value: an exact rational `p/q`, an integer, a
        /// decimal (algebraic numbers, 40 digits) or `true`/`false`.
        model: BTreeMap<String, String>,
        /// What the re-checker found violated, in words.
        explanation: String,
    },
    /// z3 said unknown, timed out, or could not load the script.
    Inconclusive { reason: String },
    /// z3 gave a model that did not survive the numeric re-check.
    ModelNotConfirmed { reason: String },
}

/// The claim of an obligation as data (numbers from the plan).
#[derive(Clone, Debug, PartialEq)]
pub enum Semantics {
    FeasibilityBound {
        safety_distance: f64,
        gamma: f64,
        alpha: f64,
        /// (Bool variable flagging a violation, obstacle name, beta, the
        /// norm of its speed bound); the static obstacles (discs, wall
        /// closest points) are `("static", 0, l2)`.
        obstacles: Vec<(String, String, f64, SpeedNorm)>,
        /// Per entry of `obstacles`: how far below 0 the estimated `h` of
        /// its row may be (robots as deployed; 0 for an ideal plan).
        depths: Vec<f64>,
    },
    DecentralizedSplit {
        gamma: f64,
        safety_distance: f64,
        alpha_i: f64,
        alpha_j: f64,
    },
    WallClosestPoint {
        safety_distance: f64,
        rule: ClosestPointRule,
        cases: Vec<WallCase>,
    },
    ObstacleSoundness {
        safety_distance: f64,
        gamma: f64,
        beta: f64,
        norm: SpeedNorm,
        row: ObstacleRow,
    },
    /// No dynamic obstacle moves: u = 0 satisfies every row (no refutation).
    JointFeasibilityStatic,
    JointFeasibility {
        safety_distance: f64,
        gamma: f64,
        alpha: f64,
        slots: Vec<RowSlot>,
        /// Map-aware claims: per case (the script's `case_<k>`), per slot,
        /// the lower bound on the row's `h`. Empty: every row at `h = 0`.
        cases: Vec<Vec<f64>>,
    },
    /// One control period keeps every h >= 0 (`obligations::step_safe`).
    StepSafe {
        safety_distance: f64,
        gamma: f64,
        dt: f64,
        alpha: f64,
        cases: Vec<obligations::step_safe::StepCase>,
    },
}

/// How the virtual agent of a wall is placed (the plan's controller uses
/// [`ClosestPointRule::Segment`]; the other one is a deliberately wrong
/// variant kept to show the wall query is not vacuous).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClosestPointRule {
    /// The closest point of the segment (projection clamped to its ends).
    Segment,
    /// The foot of the perpendicular on the segment's supporting line.
    SupportingLine,
}

/// The cases of Theorem 3.1 checked by the wall obligation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum WallCase {
    /// Safe from the closest point implies safe from every point of AB.
    Static,
    /// Rate at the boundary, closest point interior (foot of the perpendicular).
    RateInterior,
    /// Rate at the boundary, robot beyond an end: the closest point is A or B.
    RateEndpoint,
}

/// Which right-hand side a dynamic obstacle's row uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ObstacleRow {
    /// (9) as printed: `b - ||dp||_2 beta`.
    Paper,
    /// The bound sound for an infinity-norm speed limit: `b - ||dp||_1 beta`.
    L1Corrected,
}

/// One row of a robot's QP in the joint-feasibility search.
#[derive(Clone, Debug, PartialEq)]
pub struct RowSlot {
    /// Prefix of the slot's variables in the script (`<var>_ex`, `<var>_ey`, `<var>_y`).
    pub var: String,
    pub kind: ClaimRowKind,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ClaimRowKind {
    /// A dynamic obstacle with its deployed row (the dual norm of its bound).
    Obstacle { name: String, beta: f64, norm: SpeedNorm },
    /// A robot of the same team, row (7) (must stay D_s from the other robot slots).
    Robot,
    /// A wall closest point or a disc: a static virtual agent (beta = 0).
    Static,
}

/// The script, exactly as built (for writing `.smt2` files next to a certificate).
pub fn write_smtlib(ob: &ProofObligation) -> String {
    ob.smtlib.clone()
}

/// Input the builders cannot turn into a script.
#[derive(Clone, Debug, PartialEq)]
pub enum SmtInputError {
    /// A plan number that is NaN or infinite.
    NonFinite { what: String },
}

impl std::fmt::Display for SmtInputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SmtInputError::NonFinite { what } => write!(f, "{what} is not a finite number"),
        }
    }
}

impl std::error::Error for SmtInputError {}
