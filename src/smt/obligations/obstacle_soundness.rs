//! `obstacle-soundness/<obstacle>`: the obstacle row the controller deploys,
//! `-dp^T u_i <= b - ||dp||_* beta` with the dual norm of the obstacle's
//! speed bound, guarantees `B_ij >= 0` (5) with `u_j = v_j` for EVERY
//! obstacle velocity the plan allows: `||v_j||_2 <= beta` (`speed_norm: l2`,
//! dual `||dp||_2`: row (9) as printed) or `|v_x|, |v_y| <= beta`
//! (`speed_norm: linf`, dual `||dp||_1`, [`ObstacleRow::L1Corrected`]).
//!
//! `reference-row/<obstacle>` (a finding on the reference, for linf
//! obstacles only, where the two rows differ): the row as printed,
//! `-dp^T u_i <= b - ||dp||_2 beta`, with a linf bound. It does not hold:
//! `max dp^T v_j = ||dp||_1 beta`, up to `sqrt 2 ||dp|| beta` on a diagonal,
//! so the obstacle can close in faster than the printed row allows for.
//!
//! Reduction so that z3 terminates: robot i at the origin, configurations in
//! the safe set (h >= 0), inputs unrestricted (no speed box needed). For l2
//! every ingredient is rotation invariant, so dp is rotated onto the x axis,
//! `dp = (n, 0)`, and no square root is left. For linf the velocity box is
//! only invariant under the eight symmetries of the square, so dp stays
//! general in the sector `0 <= dy <= dx` with `n*n = dx*dx + dy*dy`.

use crate::ids::BarrierClaim;
use crate::plan::{DynamicObstacle, Robots, SpeedNorm};
use crate::smt::smtlib::{comment_text, real, script};
use crate::smt::{ObstacleRow, ProofObligation, Semantics, EXPECTED};

/// The row the controller deploys for an obstacle with this norm (see
/// `crate::barrier::constraints::obstacle_row`).
pub fn deployed_row(norm: SpeedNorm) -> ObstacleRow {
    match norm {
        SpeedNorm::L2 => ObstacleRow::Paper,
        SpeedNorm::Linf => ObstacleRow::L1Corrected,
    }
}

/// `obstacle-soundness/<obstacle>`: the deployed row.
pub fn build(robots: &Robots, obstacle: &DynamicObstacle) -> ProofObligation {
    build_with_row(robots, obstacle, deployed_row(obstacle.speed_norm))
}

/// `reference-row/<obstacle>`: the row as the reference prints it, for an
/// obstacle whose deployed row differs from it (`None` for l2).
pub fn reference_row(robots: &Robots, obstacle: &DynamicObstacle) -> Option<ProofObligation> {
    if deployed_row(obstacle.speed_norm) == ObstacleRow::Paper {
        return None;
    }
    Some(build_with_row(robots, obstacle, ObstacleRow::Paper))
}

/// The claim for `row`: `obstacle-soundness/<obstacle>` when it is the
/// deployed row, `reference-row/<obstacle>` otherwise.
pub fn build_with_row(robots: &Robots, obstacle: &DynamicObstacle, row: ObstacleRow) -> ProofObligation {
    let obstacle_name = obstacle.name.clone();
    let id = if row == deployed_row(obstacle.speed_norm) {
        BarrierClaim::ObstacleSoundness { obstacle: obstacle_name }
    } else {
        BarrierClaim::ReferenceRow { obstacle: obstacle_name }
    };
    let d = real(robots.safety_distance);
    let g = real(robots.gamma);
    let beta = real(obstacle.max_speed);
    let mut body = String::new();
    for name in ["dx", "dy", "n", "ux", "uy", "vx", "vy"] {
        body.push_str(&format!("(declare-fun {name} () Real)\n"));
    }
    match obstacle.speed_norm {
        SpeedNorm::L2 => body.push_str("(assert (= dy 0.0))\n(assert (= dx n))\n"),
        SpeedNorm::Linf => body.push_str("(assert (<= 0.0 dy))\n(assert (<= dy dx))\n"),
    }
    body.push_str("(assert (>= n 0.0))\n(assert (= (* n n) (+ (* dx dx) (* dy dy))))\n");
    body.push_str(&format!("(define-fun h () Real (- n {d}))\n"));
    body.push_str(&format!("(define-fun b () Real (* {g} h h h n))\n"));
    body.push_str("(assert (>= h 0.0))\n");
    let scale = match row {
        ObstacleRow::Paper => "n".to_string(),
        ObstacleRow::L1Corrected => "(+ dx dy)".to_string(),
    };
    body.push_str("; the robot's row\n");
    body.push_str(&format!("(assert (<= (- (+ (* dx ux) (* dy uy))) (- b (* {scale} {beta}))))\n"));
    body.push_str("; the obstacle's velocity bound\n");
    match obstacle.speed_norm {
        SpeedNorm::L2 => body.push_str(&format!("(assert (<= (+ (* vx vx) (* vy vy)) (* {beta} {beta})))\n")),
        SpeedNorm::Linf => body.push_str(&format!("(assert (<= (- {beta}) vx {beta}))\n(assert (<= (- {beta}) vy {beta}))\n")),
    }
    body.push_str("; negation of (5): B = dp^T (u - v)/||dp|| + gamma h^3 < 0\n");
    body.push_str(&format!("(assert (< (+ (/ (+ (* dx (- ux vx)) (* dy (- uy vy))) n) (* {g} h h h)) 0.0))\n"));
    let norm_text = match obstacle.speed_norm {
        SpeedNorm::L2 => "||v||_2 <= beta",
        SpeedNorm::Linf => "|v_x|, |v_y| <= beta",
    };
    let row_text = match row {
        ObstacleRow::Paper => "(9) -dp^T u <= b - ||dp||_2 beta",
        ObstacleRow::L1Corrected => "the corrected row -dp^T u <= b - ||dp||_1 beta",
    };
    let advice = match (obstacle.speed_norm, row) {
        (SpeedNorm::Linf, ObstacleRow::Paper) => {
            " This is the reference's printed row, which the controller does not deploy for an \
             infinity-norm bound: it uses -dp^T u <= b - ||dp||_1 beta, since max over the box of \
             dp^T v is ||dp||_1 beta."
        }
        (SpeedNorm::Linf, ObstacleRow::L1Corrected) => " This is the row the controller deploys for an infinity-norm bound.",
        _ => "",
    };
    let claim = format!(
        "For dynamic obstacle '{}' (beta = {}, {norm_text}): at every configuration with h >= 0, \
         every u satisfying {row_text} gives B = dp^T (u - v)/||dp|| + gamma h^3 >= 0 for every \
         obstacle velocity v with {norm_text} (dp = p_i - p_obstacle, D_s = {}, gamma = {}).{advice}",
        comment_text(&obstacle.name),
        obstacle.max_speed,
        robots.safety_distance,
        robots.gamma
    );
    ProofObligation {
        smtlib: script(&id.to_string(), &claim, "QF_NRA", &body),
        id,
        claim,
        expected: EXPECTED,
        assumptions: Vec::new(),
        semantics: Semantics::ObstacleSoundness {
            safety_distance: robots.safety_distance,
            gamma: robots.gamma,
            beta: obstacle.max_speed,
            norm: obstacle.speed_norm,
            row,
        },
    }
}
