//! `joint-feasibility`: at every configuration in the safe set, the rows of
//! one robot's QP (robot neighbours via (7), walls via their closest points
//! and discs with beta = 0, each dynamic obstacle via (9)) and its speed box
//! `|u_x|, |u_y| <= alpha` have a common solution u.
//!
//! No moving obstacle (every beta = 0): every row's right-hand side is
//! `c gamma h^3 ||dp||` with `c` in {alpha_i/(alpha_i+alpha_j), 1}, which is
//! nonnegative when h >= 0, and the box contains 0; so u = 0 satisfies every row,
//! however many there are. The script proves exactly these per-row facts
//! generically in `n = ||dp|| >= D_s`; the step "each row holds at u = 0, so
//! all hold" is this comment's, not z3's.
//!
//! Obstacle rows are the deployed ones: `-dp^T u <= b - ||dp||_* beta` with
//! the dual norm of the obstacle's bound (`||dp||_2` for l2, `||dp||_1` for
//! linf).
//!
//! Some beta > 0: the claim is a universal over configurations of an
//! existential over u. Its negation is made quantifier free with Farkas'
//! lemma: the system `a_k^T u <= c_k` is infeasible iff some `y >= 0` has
//! `sum y_k a_k = 0` and `sum y_k c_k < 0` (scaled to `<= -1`); the box gives
//! four more rows with multipliers `z`. Further reductions:
//! - h = 0 for every row without loss: dividing a row by `||dp|| > 0` gives
//!   `-e^T u <= gamma h^3 - beta ||e||_*` (or `c gamma h^3`) with e the unit
//!   direction; moving the object along e to h = 0 only shrinks the half-plane,
//!   so an infeasible configuration stays infeasible. Each row is then
//!   `-e_k^T u <= -beta_k ||e_k||_*` with `e_k` a unit vector (a variable).
//! - Helly in the plane: an infeasible system has an infeasible subsystem of
//!   at most 3 rows, so at most 3 slots per static kind are needed. At h = 0
//!   a robot row (7) and a wall/disc row are the same homogeneous half-plane
//!   `-e^T u <= 0`; wall/disc slots may point anywhere, so when the plan has
//!   walls or discs there are 3 such slots and no robot slot; otherwise up to
//!   3 (at most robot_count - 1) robot slots, each kept `D_s` from the others
//!   (`||e_k - e_l|| >= 1`), so a model is a realizable configuration. At
//!   most 3 obstacle rows take part too, and replacing an obstacle by a
//!   faster one with the same norm only shrinks its half-plane, so one slot
//!   for each of the 3 fastest obstacles of each norm stands for every
//!   choice: the script has at most 9 slots whatever the number of obstacles.
//! - The square's symmetries fix the first slot in `0 <= e_y <= e_x`.
//!
//! A model is a configuration (object k at `-D_s e_k` from the robot) with a
//! Farkas certificate. Unsat is exact: with a moving obstacle and any static
//! slot, the configuration "static object opposite the obstacle" is
//! infeasible and found, so unsat only happens with no static slots, where
//! the h = 0 reduction is exact (obstacles are unconstrained; they may even
//! overlap each other). Walls and discs are treated generically (any direction), not with the
//! plan's map: a refutation says the rows can conflict next to some wall.

use super::TeamBarrierContext;
use crate::plan::{DynamicObstacle, Robots, SpeedNorm};
use crate::smt::smtlib::{comment_text, real, script, symbol};
use crate::smt::{ClaimRowKind, ProofObligation, RowSlot, Semantics, EXPECTED};

pub fn build(robots: &Robots, alpha: f64, obstacles: &[DynamicObstacle], has_walls: bool, context: &TeamBarrierContext) -> ProofObligation {
    let static_count = (if has_walls { 3 } else { 0 } + context.disc_count).min(3);
    // A wall/disc slot may point anywhere, so it subsumes a robot slot.
    let robot_slots = if static_count > 0 { 0 } else { context.robot_count.saturating_sub(1).min(3) };
    if obstacles.iter().all(|o| o.max_speed <= 0.0) {
        return build_static(robots, alpha);
    }
    // Helly: at most 3 obstacle rows take part; of two obstacles with the
    // same norm the faster one's half-plane is smaller, so the 3 fastest of
    // each norm (ties: plan order) stand for all.
    let mut fastest: Vec<(usize, &DynamicObstacle)> = Vec::new();
    for norm in [SpeedNorm::L2, SpeedNorm::Linf] {
        let mut same: Vec<(usize, &DynamicObstacle)> = obstacles.iter().enumerate().filter(|(_, o)| o.speed_norm == norm).collect();
        same.sort_by(|(i, a), (j, b)| b.max_speed.total_cmp(&a.max_speed).then(i.cmp(j)));
        same.truncate(3);
        fastest.extend(same);
    }
    fastest.sort_by_key(|(i, _)| *i);
    let mut slots = Vec::new();
    for (k, o) in fastest {
        slots.push(RowSlot {
            var: symbol("obs", k, &o.name),
            kind: ClaimRowKind::Obstacle { name: o.name.clone(), beta: o.max_speed, norm: o.speed_norm },
        });
    }
    for k in 0..robot_slots {
        slots.push(RowSlot { var: format!("robot_{k}"), kind: ClaimRowKind::Robot });
    }
    for k in 0..static_count {
        slots.push(RowSlot { var: format!("static_{k}"), kind: ClaimRowKind::Static });
    }
    let a = real(alpha);
    let mut body = String::new();
    let mut sum_x = vec!["zxp".to_string(), "(- zxm)".to_string()];
    let mut sum_y = vec!["zyp".to_string(), "(- zym)".to_string()];
    let mut sum_c = vec![format!("(* {a} (+ zxp zxm zyp zym))")];
    for z in ["zxp", "zxm", "zyp", "zym"] {
        body.push_str(&format!("(declare-fun {z} () Real)\n(assert (>= {z} 0.0))\n"));
    }
    for (k, s) in slots.iter().enumerate() {
        let (ex, ey, y) = (format!("{}_ex", s.var), format!("{}_ey", s.var), format!("{}_y", s.var));
        body.push_str(&format!("(declare-fun {ex} () Real)\n(declare-fun {ey} () Real)\n(declare-fun {y} () Real)\n"));
        body.push_str(&format!("(assert (= (+ (* {ex} {ex}) (* {ey} {ey})) 1.0))\n(assert (>= {y} 0.0))\n"));
        if k == 0 {
            body.push_str(&format!("(assert (<= 0.0 {ey}))\n(assert (<= {ey} {ex}))\n"));
        }
        sum_x.push(format!("(- (* {y} {ex}))"));
        sum_y.push(format!("(- (* {y} {ey}))"));
        match &s.kind {
            ClaimRowKind::Obstacle { beta, norm: SpeedNorm::L2, .. } => sum_c.push(format!("(- (* {y} {}))", real(*beta))),
            // The deployed row of a linf obstacle: -e^T u <= -beta ||e||_1 at h = 0.
            ClaimRowKind::Obstacle { beta, norm: SpeedNorm::Linf, .. } => {
                sum_c.push(format!("(- (* {y} {} (+ (ite (>= {ex} 0.0) {ex} (- {ex})) (ite (>= {ey} 0.0) {ey} (- {ey})))))", real(*beta)))
            }
            _ => {}
        }
    }
    let robots_v: Vec<&RowSlot> = slots.iter().filter(|s| s.kind == ClaimRowKind::Robot).collect();
    for (i, p) in robots_v.iter().enumerate() {
        for q in robots_v.iter().skip(i + 1) {
            let (px, py, qx, qy) = (format!("{}_ex", p.var), format!("{}_ey", p.var), format!("{}_ex", q.var), format!("{}_ey", q.var));
            body.push_str(&format!("(assert (>= (+ (* (- {px} {qx}) (- {px} {qx})) (* (- {py} {qy}) (- {py} {qy}))) 1.0))\n"));
        }
    }
    body.push_str("; Farkas certificate of infeasibility of the rows -e_k^T u <= -beta_k and the box\n");
    body.push_str(&format!("(assert (= (+ {}) 0.0))\n", sum_x.join(" ")));
    body.push_str(&format!("(assert (= (+ {}) 0.0))\n", sum_y.join(" ")));
    body.push_str(&format!("(assert (<= (+ {}) (- 1.0)))\n", sum_c.join(" ")));
    let obstacle_text: Vec<String> = obstacles.iter().map(|o| format!("{} (beta = {})", comment_text(&o.name), o.max_speed)).collect();
    let claim = format!(
        "At every configuration in the safe set (every h >= 0), one robot's rows have a common \
         solution u with ||u||_inf <= alpha = {alpha}: (9) for each dynamic obstacle [{}] (the 3 \
         fastest have slots, which covers all by Helly's theorem), (7) for up to {robot_slots} robot neighbours, and beta = 0 rows for up to {} wall closest points or \
         discs placed anywhere (D_s = {}, gamma = {}).",
        obstacle_text.join(", "),
        static_count,
        robots.safety_distance,
        robots.gamma
    );
    ProofObligation {
        id_suffix: "joint-feasibility".into(),
        smtlib: script("joint-feasibility", &claim, "QF_NRA", &body),
        claim,
        expected: EXPECTED,
        assumptions: Vec::new(),
        semantics: Semantics::JointFeasibility { safety_distance: robots.safety_distance, gamma: robots.gamma, alpha, slots },
    }
}

/// The generic proof when nothing moves: every row holds at u = 0.
fn build_static(robots: &Robots, alpha: f64) -> ProofObligation {
    let d = real(robots.safety_distance);
    let g = real(robots.gamma);
    let a = real(alpha);
    let mut body = String::new();
    body.push_str("(declare-fun n () Real)\n");
    body.push_str(&format!("(assert (>= (- n {d}) 0.0))\n"));
    body.push_str(&format!("(define-fun h () Real (- n {d}))\n"));
    body.push_str(&format!("(define-fun b () Real (* {g} h h h n))\n"));
    body.push_str("; u = 0 violates the box, a robot row (7), or a static row (9) with beta = 0\n");
    body.push_str(&format!("(assert (or (< {a} 0.0) (< (* (/ {a} (+ {a} {a})) b) 0.0) (< (- b (* n 0.0)) 0.0)))\n"));
    let claim = format!(
        "No dynamic obstacle moves, so at every configuration in the safe set u = 0 satisfies the \
         speed box (alpha = {alpha}) and every row: robot neighbours (7) and walls, discs and \
         static obstacles (9) with beta = 0, whose right-hand sides are >= 0 when h >= 0 \
         (D_s = {}, gamma = {}); hence all rows are jointly feasible.",
        robots.safety_distance, robots.gamma
    );
    ProofObligation {
        id_suffix: "joint-feasibility".into(),
        smtlib: script("joint-feasibility", &claim, "QF_NRA", &body),
        claim,
        expected: EXPECTED,
        assumptions: Vec::new(),
        semantics: Semantics::JointFeasibilityStatic,
    }
}
