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

use super::exposure::Exposure;
use super::TeamBarrierContext;
use crate::ids::BarrierClaim;
use crate::plan::{DynamicObstacle, Plan, Robots, SpeedNorm};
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
    let body = farkas_body(alpha, &slots, &|_| None);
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
    obligation(
        claim,
        &body,
        Vec::new(),
        Semantics::JointFeasibility { safety_distance: robots.safety_distance, gamma: robots.gamma, alpha, slots, cases: Vec::new() },
    )
}

/// The map-aware claim (see `exposure`): for every case in which an obstacle
/// is within its reach of a robot of the team, the rows with their
/// right-hand sides bounded below by the map's distances
/// (`-e^T u <= gamma H^3 - beta ||e||_*` with `H` the case's lower bound on
/// `h`, directions still free) and the speed box have a common solution.
/// Without any case, the script proves that every obstacle's row has a
/// right-hand side `>= 0` at the distances the map keeps it, and every
/// other row's is `>= 0` on the safe set, so u = 0 is a solution.
pub fn build_map(plan: &Plan, alpha: f64, exposure: &Exposure) -> ProofObligation {
    let robots = &plan.robots;
    let gamma = robots.gamma;
    let assumptions = map_assumptions(plan, exposure);
    if exposure.cases.is_empty() {
        return build_far(plan, alpha, exposure, assumptions);
    }
    let (slots, bounds, robot_slots) = map_slots(plan, exposure);
    let mut body = String::new();
    let names: Vec<String> = (0..exposure.cases.len()).map(|c| format!("case_{c}")).collect();
    for (c, name) in names.iter().enumerate() {
        let case = &exposure.cases[c];
        body.push_str(&format!(
            "; {name}: '{}' within its reach of {}\n(declare-fun {name} () Bool)\n",
            comment_text(&plan.dynamic_obstacles[case.obstacle].name),
            comment_text(&case.frames.join(", "))
        ));
    }
    body.push_str(&if names.len() == 1 { format!("(assert {})\n", names[0]) } else { format!("(assert (or {}))\n", names.join(" ")) });
    // g = gamma H^3 per slot, chosen by the case.
    for (s, b) in slots.iter().zip(&bounds) {
        let mut expr = real(gamma * b[b.len() - 1].powi(3));
        for c in (0..b.len() - 1).rev() {
            expr = format!("(ite {} {} {expr})", names[c], real(gamma * b[c].powi(3)));
        }
        body.push_str(&format!("(define-fun {}_g () Real {expr})\n", s.var));
    }
    let has_lower = |k: usize| bounds[k].iter().any(|&h| h > 0.0);
    body.push_str(&farkas_body(alpha, &slots, &|k| has_lower(k).then(|| format!("{}_g", slots[k].var))));
    let claim = map_claim(plan, alpha, exposure.robot_neighbours, robot_slots);
    let cases = (0..exposure.cases.len()).map(|c| bounds.iter().map(|b| b[c]).collect()).collect();
    obligation(
        claim,
        &body,
        assumptions,
        Semantics::JointFeasibility { safety_distance: robots.safety_distance, gamma, alpha, slots, cases },
    )
}

/// The `joint-feasibility` obligation of `claim` with its script's `body`.
fn obligation(claim: String, body: &str, assumptions: Vec<String>, semantics: Semantics) -> ProofObligation {
    ProofObligation {
        id: BarrierClaim::JointFeasibility,
        smtlib: script("joint-feasibility", &claim, "QF_NRA", body),
        claim,
        expected: EXPECTED,
        assumptions,
        semantics,
    }
}

/// The map-aware claim's assumptions: per obstacle the map keeps beyond its
/// reach, the distance; per case, the frames it comes near and the lower
/// bounds on h there; then the frame premise.
fn map_assumptions(plan: &Plan, exposure: &Exposure) -> Vec<String> {
    let mut assumptions: Vec<String> = Vec::new();
    for &(k, reach, d) in &exposure.far {
        let o = &plan.dynamic_obstacles[k];
        assumptions.push(format!(
            "dynamic obstacle '{}' is {}: at least {} from every frame of the team, beyond its reach {} \
             (D_s + (k beta/gamma)^(1/3)), so its row's right-hand side is >= 0 there",
            o.name,
            plan.obstacle_area_text(o),
            short(d),
            short(reach)
        ));
    }
    for c in &exposure.cases {
        let o = &plan.dynamic_obstacles[c.obstacle];
        let others: Vec<String> = c
            .obstacle_h
            .iter()
            .enumerate()
            .filter(|&(b, _)| b != c.obstacle && plan.dynamic_obstacles[b].max_speed > 0.0)
            .map(|(b, h)| format!("'{}' h >= {}", plan.dynamic_obstacles[b].name, short(*h)))
            .collect();
        assumptions.push(format!(
            "dynamic obstacle '{}' is {}: it comes within its reach {} of the frames {}; a robot there has h >= {} \
             from every wall, boundary edge, region edge and disc{}",
            o.name,
            plan.obstacle_area_text(o),
            short(c.reach),
            c.frames.join(", "),
            short(c.static_h),
            if others.is_empty() { String::new() } else { format!(", and {}", others.join(", ")) }
        ));
    }
    assumptions.push(super::exposure::FRAME_PREMISE.into());
    assumptions
}

/// The map-aware claim's row slots, per slot and case the lower bound on h,
/// and the number of robot slots.
fn map_slots(plan: &Plan, exposure: &Exposure) -> (Vec<RowSlot>, Vec<Vec<f64>>, usize) {
    // Every obstacle has a slot: a moving one with its row (9), a standing
    // one (beta = 0) with a homogeneous row at h = 0, which no other slot
    // stands for when the static rows are kept away.
    let mut slots = Vec::new();
    // Per slot, per case: the lower bound on h.
    let mut bounds: Vec<Vec<f64>> = Vec::new();
    for k in 0..plan.dynamic_obstacles.len() {
        let o = &plan.dynamic_obstacles[k];
        slots.push(RowSlot {
            var: symbol("obs", k, &o.name),
            kind: ClaimRowKind::Obstacle { name: o.name.clone(), beta: o.max_speed, norm: o.speed_norm },
        });
        bounds.push(exposure.cases.iter().map(|c| c.obstacle_h[k]).collect());
    }
    let any_static_clear = exposure.cases.iter().any(|c| c.static_h > 0.0);
    // At h = 0 a robot row is a static row pointing anywhere; robot slots
    // are needed only where the static rows are kept away.
    let robot_slots = if any_static_clear { exposure.robot_neighbours.min(3) } else { 0 };
    for k in 0..robot_slots {
        slots.push(RowSlot { var: format!("robot_{k}"), kind: ClaimRowKind::Robot });
        bounds.push(vec![0.0; exposure.cases.len()]);
    }
    for k in 0..3 {
        slots.push(RowSlot { var: format!("static_{k}"), kind: ClaimRowKind::Static });
        bounds.push(exposure.cases.iter().map(|c| c.static_h).collect());
    }
    (slots, bounds, robot_slots)
}

/// The text of the map-aware claim, with `robot_neighbours` of which
/// `robot_slots` have a slot.
fn map_claim(plan: &Plan, alpha: f64, robot_neighbours: usize, robot_slots: usize) -> String {
    let robots = &plan.robots;
    let gamma = robots.gamma;
    let neighbours = match (robot_neighbours, robot_slots) {
        (0, _) => "no robot neighbours (the plan has one robot)".to_string(),
        (n, 0) => format!("{n} robot neighbours, whose rows (7) at h = 0 are wall rows pointing anywhere"),
        (n, k) => format!("{n} robot neighbours, {k} of them at h = 0 in rows (7) (Helly: at most 3 rows take part)"),
    };
    format!(
        "At every configuration in the safe set that the plan's map allows (the team's frames, each obstacle {}), \
         one robot's rows have a common solution u with ||u||_inf <= alpha = {alpha}: (9) for each dynamic obstacle, \
         walls, region edges and discs (three slots), and {neighbours}; in the case of each obstacle that can come \
         within its reach of the team, every other row's h is bounded below by the map's distances, and the \
         directions are free (D_s = {}, gamma = {gamma}).",
        if plan.dynamic_obstacles.iter().any(|o| o.regions.is_some()) {
            "where the plan states it may be"
        } else {
            "anywhere inside the boundary"
        },
        robots.safety_distance
    )
}

/// No obstacle comes within its reach of the team's frames: each one's row
/// has a right-hand side `>= 0` at every distance the map allows, and so do
/// all other rows on the safe set, so u = 0 satisfies them.
fn build_far(plan: &Plan, alpha: f64, exposure: &Exposure, assumptions: Vec<String>) -> ProofObligation {
    let robots = &plan.robots;
    let (d, g) = (real(robots.safety_distance), real(robots.gamma));
    let mut body = String::new();
    let mut violations = vec![format!("(< {} 0.0)", real(alpha))];
    body.push_str("(declare-fun n () Real)\n");
    body.push_str(&format!("(assert (>= (- n {d}) 0.0))\n"));
    body.push_str(&format!("(define-fun b () Real (* {g} (- n {d}) (- n {d}) (- n {d}) n))\n"));
    violations.push("(< b 0.0)".into());
    for &(k, _, dist) in &exposure.far {
        let o = &plan.dynamic_obstacles[k];
        let v = symbol("obs", k, &o.name);
        body.push_str(&format!(
            "; '{}' at distance {v}_n >= {} from the robot\n(declare-fun {v}_x () Real)\n(declare-fun {v}_y () Real)\n(declare-fun {v}_n () Real)\n",
            comment_text(&o.name),
            real(dist)
        ));
        body.push_str(&format!(
            "(assert (>= {v}_n 0.0))\n(assert (= (* {v}_n {v}_n) (+ (* {v}_x {v}_x) (* {v}_y {v}_y))))\n(assert (>= {v}_n {}))\n",
            real(dist)
        ));
        let dual = match o.speed_norm {
            SpeedNorm::L2 => format!("{v}_n"),
            SpeedNorm::Linf => format!("(+ (ite (>= {v}_x 0.0) {v}_x (- {v}_x)) (ite (>= {v}_y 0.0) {v}_y (- {v}_y)))"),
        };
        violations.push(format!("(< (- (* {g} (- {v}_n {d}) (- {v}_n {d}) (- {v}_n {d}) {v}_n) (* {} {dual})) 0.0)", real(o.max_speed)));
    }
    body.push_str("; u = 0 violates the box, a row with beta = 0 (robots, walls, discs), or an obstacle's row where the map keeps it\n");
    body.push_str(&format!("(assert (or {}))\n", violations.join(" ")));
    let claim = format!(
        "No moving obstacle comes within its reach of the team's frames (the map and the obstacles' stated regions keep \
         it at least that far), so at every configuration in the safe set every row's right-hand side is >= 0: u = 0 \
         satisfies the speed box (alpha = {alpha}) and every row, and the rows are jointly feasible (D_s = {}, gamma = {}).",
        robots.safety_distance, robots.gamma
    );
    obligation(claim, &body, assumptions, Semantics::JointFeasibilityStatic)
}

/// A distance as the assumptions print it (text only; the script has the exact bound).
fn short(x: f64) -> String {
    if x.is_infinite() {
        "unbounded".into()
    } else {
        format!("{:.3} m", x)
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
    obligation(claim, &body, Vec::new(), Semantics::JointFeasibilityStatic)
}

/// The negated claim for `slots` and the speed box: unit directions `e_k`
/// (the first in `0 <= e_y <= e_x`), robot slots `D_s` apart, and a Farkas
/// certificate `y, z >= 0` of infeasibility of the rows
/// `-e_k^T u <= g_k - beta_k ||e_k||_*` and `|u_x|, |u_y| <= alpha`, where
/// `lower(k)` is the script expression of `g_k` (`None`: 0).
fn farkas_body(alpha: f64, slots: &[RowSlot], lower: &dyn Fn(usize) -> Option<String>) -> String {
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
        if let Some(g) = lower(k) {
            sum_c.push(format!("(* {y} {g})"));
        }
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
    if (0..slots.len()).any(|k| lower(k).is_some()) {
        body.push_str("; Farkas certificate of infeasibility of the rows -e_k^T u <= g_k - beta_k ||e_k||_* and the box\n");
    } else {
        body.push_str("; Farkas certificate of infeasibility of the rows -e_k^T u <= -beta_k and the box\n");
    }
    body.push_str(&format!("(assert (= (+ {}) 0.0))\n", sum_x.join(" ")));
    body.push_str(&format!("(assert (= (+ {}) 0.0))\n", sum_y.join(" ")));
    body.push_str(&format!("(assert (<= (+ {}) (- 1.0)))\n", sum_c.join(" ")));
    body
}
