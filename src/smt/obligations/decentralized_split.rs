//! `decentralized-split`: the decentralized rows (7) for robot i and (8) for
//! robot j together imply the pairwise barrier condition (5), `B_ij >= 0`.
//!
//! Sign convention. (5) is `B_ij = dp^T (u_i - u_j) / ||dp|| + gamma h^3`,
//! the time derivative of `h = ||dp|| - D_s` plus `gamma h^3`, which holds
//! exactly when `dp = p_i - p_j`. Then `B_ij >= 0` is `-dp^T (u_i - u_j) <= b`
//! with `b = gamma h^3 ||dp||`, which is the centralized row
//! `A_ij u <= b_ij` with `-dp^T` at i and `+dp^T` at j as printed, and the sum
//! of (7) `-dp^T u_i <= alpha_i/(alpha_i+alpha_j) b` and (8)
//! `dp^T u_j <= alpha_j/(alpha_i+alpha_j) b` as printed. The reference's signs
//! are therefore consistent with `dp = p_i - p_j` and are encoded as printed;
//! the script states B in the form of (5), with the division, so a sign slip
//! between (5) and (7)/(8) would make it satisfiable.
//!
//! Reduction so that z3 terminates: robot i at the origin; (5), (7) and (8)
//! are invariant under a common rotation of dp, u_i and u_j, and the claim is
//! proved for all inputs in R^2 (the speed boxes, which are not rotation
//! invariant, are not needed), so dp is rotated onto the positive x axis:
//! `dp = (n, 0)`, `n > 0`, and only the x components of the inputs appear.
//! The claim is proved for every `n > 0`, inside and outside the safe set.

use crate::ids::BarrierClaim;
use crate::plan::Robots;
use crate::smt::smtlib::{real, script};
use crate::smt::{ProofObligation, Semantics, EXPECTED};

pub fn build(robots: &Robots, alpha_i: f64, alpha_j: f64) -> ProofObligation {
    let d = real(robots.safety_distance);
    let g = real(robots.gamma);
    let (ai, aj) = (real(alpha_i), real(alpha_j));
    let mut body = String::new();
    body.push_str("(declare-fun n () Real)\n(declare-fun uix () Real)\n(declare-fun ujx () Real)\n");
    body.push_str("(assert (> n 0.0))\n");
    body.push_str(&format!("(define-fun h () Real (- n {d}))\n"));
    body.push_str(&format!("(define-fun b () Real (* {g} h h h n))\n"));
    body.push_str("; (7) for robot i: -dp^T u_i <= alpha_i/(alpha_i+alpha_j) b\n");
    body.push_str(&format!("(assert (<= (- (* n uix)) (* (/ {ai} (+ {ai} {aj})) b)))\n"));
    body.push_str("; (8) for robot j: dp^T u_j <= alpha_j/(alpha_i+alpha_j) b\n");
    body.push_str(&format!("(assert (<= (* n ujx) (* (/ {aj} (+ {ai} {aj})) b)))\n"));
    body.push_str("; negation of (5) B_ij >= 0, B_ij = dp^T (u_i - u_j)/||dp|| + gamma h^3\n");
    body.push_str(&format!("(assert (< (+ (/ (* n (- uix ujx)) n) (* {g} h h h)) 0.0))\n"));
    let claim = format!(
        "With dp = p_i - p_j (the sign under which (5), (7), (8) agree), for every configuration \
         and all inputs u_i, u_j: (7) -dp^T u_i <= alpha_i/(alpha_i+alpha_j) b and \
         (8) dp^T u_j <= alpha_j/(alpha_i+alpha_j) b imply B_ij = dp^T (u_i - u_j)/||dp|| + \
         gamma h^3 >= 0 (alpha_i = {alpha_i}, alpha_j = {alpha_j}, D_s = {}, gamma = {}).",
        robots.safety_distance, robots.gamma
    );
    ProofObligation {
        id: BarrierClaim::DecentralizedSplit,
        smtlib: script("decentralized-split", &claim, "QF_NRA", &body),
        claim,
        expected: EXPECTED,
        assumptions: Vec::new(),
        semantics: Semantics::DecentralizedSplit { gamma: robots.gamma, safety_distance: robots.safety_distance, alpha_i, alpha_j },
    }
}
