//! Independent numeric re-check of a z3 model against the claim it is meant
//! to refute (style rule: every piece of evidence is re-checked).
//!
//! It shares nothing with the script builders but the variable names: it
//! recomputes `||dp||` from the components (it never trusts the script's `n`),
//! uses `crate::geom::Segment` for closest points and distances, takes the
//! wall derivative by a finite difference of the true distance, and decides
//! the joint feasibility of a robot's rows with its own 2D linear-programme
//! test (vertex enumeration) instead of the Farkas certificate z3 found.
//! Values are read in f64 (rationals `p/q`, decimals, 40-digit decimals of
//! algebraic numbers). A hypothesis must hold within a small tolerance and
//! the conclusion must fail by more than it; otherwise the model is not
//! confirmed, and the outcome becomes inconclusive ("numerical doubt").

use std::collections::BTreeMap;

use super::obligations::step_safe::{self, StepCase, StepRowKind};
use super::obligations::wall_closest_point::prefix;
use super::{ClaimRowKind, ClosestPointRule, ObstacleRow, Semantics, WallCase};
use crate::geom::{Segment, Vec2};
use crate::plan::SpeedNorm;

/// The re-checker's verdict on a model.
#[derive(Clone, Debug, PartialEq)]
pub enum ModelCheck {
    /// The claim fails at the model values; what fails, in words.
    Confirmed(String),
    /// The model does not refute the claim numerically (why).
    NotConfirmed(String),
}

const REL: f64 = 1e-9;

/// A model value as f64: `p/q`, `-p/q`, an integer or a decimal.
pub fn parse_value(text: &str) -> Option<f64> {
    let t = text.trim().trim_end_matches('?');
    if let Some((p, q)) = t.split_once('/') {
        let p: f64 = p.trim().parse().ok()?;
        let q: f64 = q.trim().parse().ok()?;
        if q == 0.0 {
            return None;
        }
        return Some(p / q);
    }
    t.parse().ok()
}

fn get(model: &BTreeMap<String, String>, key: &str) -> Result<f64, String> {
    let text = model.get(key).ok_or_else(|| format!("the model has no value for {key}"))?;
    let v = parse_value(text).ok_or_else(|| format!("cannot read {key} = {text}"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("{key} = {text} is not finite in f64"))
    }
}

/// Re-evaluates `semantics` at `model`.
pub fn check_model(semantics: &Semantics, model: &BTreeMap<String, String>) -> ModelCheck {
    let result = match semantics {
        Semantics::FeasibilityBound { safety_distance, gamma, alpha, obstacles, depths } => {
            feasibility_bound(*safety_distance, *gamma, *alpha, obstacles, depths, model)
        }
        Semantics::DecentralizedSplit { gamma, safety_distance, alpha_i, alpha_j } => {
            decentralized_split(*gamma, *safety_distance, *alpha_i, *alpha_j, model)
        }
        Semantics::WallClosestPoint { safety_distance, rule, cases } => wall(*safety_distance, *rule, cases, model),
        Semantics::ObstacleSoundness { safety_distance, gamma, beta, norm, row } => {
            soundness(*safety_distance, *gamma, *beta, *norm, *row, model)
        }
        Semantics::JointFeasibilityStatic => {
            Ok(ModelCheck::NotConfirmed("u = 0 satisfies every row with h >= 0: no model can refute this claim".into()))
        }
        Semantics::JointFeasibility { safety_distance, gamma, alpha, slots, cases } => {
            joint(*safety_distance, *gamma, *alpha, slots, cases, model)
        }
        Semantics::StepSafe { safety_distance, gamma, dt, alpha, cases } => step_safe(*safety_distance, *gamma, *dt, *alpha, cases, model),
    };
    result.unwrap_or_else(ModelCheck::NotConfirmed)
}

fn barrier(gamma: f64, d: f64, n: f64) -> (f64, f64) {
    let h = n - d;
    (h, gamma * h * h * h * n)
}

fn feasibility_bound(
    d: f64,
    gamma: f64,
    alpha: f64,
    obstacles: &[(String, String, f64, SpeedNorm)],
    depths: &[f64],
    model: &BTreeMap<String, String>,
) -> Result<ModelCheck, String> {
    let (dx, dy) = (get(model, "dx")?, get(model, "dy")?);
    let n = dx.hypot(dy);
    let (h, b) = barrier(gamma, d, n);
    let deepest = depths.iter().copied().fold(0.0, f64::max);
    if h < -deepest - REL * (1.0 + d) {
        return Ok(ModelCheck::NotConfirmed(format!("h = {h} < {}: outside every row's domain", -deepest)));
    }
    let tol = REL * (1.0 + n) * (1.0 + alpha + b.abs());
    for (k, (_, name, beta, norm)) in obstacles.iter().enumerate() {
        // Each row is claimed where the controller may read it: h >= -depth.
        if h < -depths.get(k).copied().unwrap_or(0.0) - REL * (1.0 + d) {
            continue;
        }
        let dual = norm.dual_norm(Vec2::new(dx, dy));
        let rhs = b - dual * beta;
        if rhs < -dual * alpha - tol {
            return Ok(ModelCheck::Confirmed(format!(
                "obstacle '{name}' (beta = {beta}, alpha = {alpha}): at dp = ({dx}, {dy}), \
                 h = {h}: b - ||dp||_* beta = {rhs} < -||dp||_* alpha = {}; at contact the bound needs beta <= alpha, \
                 an obstacle no faster than the robots",
                -dual * alpha
            )));
        }
        let best = -alpha * (dx.abs() + dy.abs());
        if best > rhs + tol {
            return Ok(ModelCheck::Confirmed(format!(
                "obstacle '{name}' (beta = {beta}): at dp = ({dx}, {dy}) no u in the box satisfies its row: \
                 min -dp^T u = {best} > {rhs}"
            )));
        }
    }
    Ok(ModelCheck::NotConfirmed(format!("every obstacle's bound holds at dp = ({dx}, {dy})")))
}

fn decentralized_split(gamma: f64, d: f64, ai: f64, aj: f64, model: &BTreeMap<String, String>) -> Result<ModelCheck, String> {
    let (n, uix, ujx) = (get(model, "n")?, get(model, "uix")?, get(model, "ujx")?);
    if n <= 0.0 {
        return Ok(ModelCheck::NotConfirmed("||dp|| <= 0".into()));
    }
    let (h, b) = barrier(gamma, d, n);
    let tol = REL * (1.0 + n) * (1.0 + uix.abs() + ujx.abs() + b.abs());
    let r7 = -n * uix <= ai / (ai + aj) * b + tol;
    let r8 = n * ujx <= aj / (ai + aj) * b + tol;
    let big_b = (n * (uix - ujx)) / n + gamma * h * h * h;
    if r7 && r8 && big_b < -tol {
        Ok(ModelCheck::Confirmed(format!("dp = ({n}, 0), u_i.x = {uix}, u_j.x = {ujx} satisfy (7), (8) but B = {big_b}")))
    } else {
        Ok(ModelCheck::NotConfirmed(format!("(7) holds: {r7}, (8) holds: {r8}, B = {big_b}")))
    }
}

fn closest(rule: ClosestPointRule, seg: &Segment, p: Vec2) -> Vec2 {
    match rule {
        ClosestPointRule::Segment => seg.closest_point(p),
        ClosestPointRule::SupportingLine => Vec2::new(p.x, 0.0),
    }
}

fn wall(d: f64, rule: ClosestPointRule, cases: &[WallCase], model: &BTreeMap<String, String>) -> Result<ModelCheck, String> {
    let mut notes = Vec::new();
    for &case in cases {
        let pre = prefix(case);
        let v = |name: &str| get(model, &format!("{pre}_{name}"));
        let l = v("L")?;
        let p = Vec2::new(v("px")?, v("py")?);
        if l <= 0.0 {
            notes.push(format!("{pre}: L <= 0"));
            continue;
        }
        let seg = Segment::new(Vec2::new(0.0, 0.0), Vec2::new(l, 0.0));
        let c = closest(rule, &seg, p);
        let scale = 1.0 + l + p.norm() + d;
        let tol = REL * scale;
        match case {
            WallCase::Static => {
                let t = v("t")?;
                if (p - c).norm() < d - tol || !(-REL..=1.0 + REL).contains(&t) {
                    notes.push(format!("{pre}: hypotheses fail"));
                    continue;
                }
                let x = Vec2::new(t.clamp(0.0, 1.0) * l, 0.0);
                let dist = (p - x).norm();
                if dist < d - tol {
                    return Ok(ModelCheck::Confirmed(format!(
                        "wall of length {l}, robot at ({}, {}): ||p - C|| = {} >= D_s but the \
                         point X = ({}, 0) of the wall is at {dist} < D_s = {d}",
                        p.x,
                        p.y,
                        (p - c).norm(),
                        x.x
                    )));
                }
                notes.push(format!("{pre}: ||p - X|| = {dist} >= D_s"));
            }
            WallCase::RateInterior | WallCase::RateEndpoint => {
                let u = Vec2::new(v("ux")?, v("uy")?);
                let row = (p - c).dot(&u);
                if ((p - c).norm() - d).abs() > tol || row < -tol * (1.0 + u.norm()) {
                    notes.push(format!("{pre}: hypotheses fail (||p - C|| = {}, row = {row})", (p - c).norm()));
                    continue;
                }
                let un = u.norm();
                if un == 0.0 {
                    notes.push(format!("{pre}: u = 0"));
                    continue;
                }
                let s = 1e-6 * scale / un;
                let rate = (seg.distance_to_point(p + u * s) - seg.distance_to_point(p)) / s;
                if rate < -1e-4 * un {
                    return Ok(ModelCheck::Confirmed(format!(
                        "wall of length {l}, robot at ({}, {}) with u = ({}, {}) satisfying the row \
                         of C = ({}, {}): the distance to the wall changes at rate {rate} < 0",
                        p.x, p.y, u.x, u.y, c.x, c.y
                    )));
                }
                notes.push(format!("{pre}: rate {rate} >= 0"));
            }
        }
    }
    Ok(ModelCheck::NotConfirmed(notes.join("; ")))
}

fn soundness(
    d: f64,
    gamma: f64,
    beta: f64,
    norm: SpeedNorm,
    row: ObstacleRow,
    model: &BTreeMap<String, String>,
) -> Result<ModelCheck, String> {
    let dp = Vec2::new(get(model, "dx")?, get(model, "dy")?);
    let u = Vec2::new(get(model, "ux")?, get(model, "uy")?);
    let vel = Vec2::new(get(model, "vx")?, get(model, "vy")?);
    let n = dp.norm();
    if n <= 0.0 {
        return Ok(ModelCheck::NotConfirmed("||dp|| = 0".into()));
    }
    let (h, b) = barrier(gamma, d, n);
    let mag = 1.0 + u.amax() + vel.amax() + beta;
    let tol = REL * (1.0 + n) * (mag + b.abs());
    let scale = match row {
        ObstacleRow::Paper => n,
        ObstacleRow::L1Corrected => dp.x.abs() + dp.y.abs(),
    };
    let row_ok = -dp.dot(&u) <= b - scale * beta + tol;
    let vel_ok = match norm {
        SpeedNorm::L2 => vel.norm() <= beta + REL * mag,
        SpeedNorm::Linf => vel.amax() <= beta + REL * mag,
    };
    let big_b = dp.dot(&(u - vel)) / n + gamma * h * h * h;
    if h >= -REL * (1.0 + d) && row_ok && vel_ok && big_b < -tol / n.max(REL) {
        Ok(ModelCheck::Confirmed(format!(
            "dp = ({}, {}), u = ({}, {}) satisfies the row, obstacle velocity v = ({}, {}) is \
             allowed, but B = {big_b} < 0",
            dp.x, dp.y, u.x, u.y, vel.x, vel.y
        )))
    } else {
        Ok(ModelCheck::NotConfirmed(format!("h = {h}, row holds: {row_ok}, velocity allowed: {vel_ok}, B = {big_b}")))
    }
}

fn joint(
    d: f64,
    gamma: f64,
    alpha: f64,
    slots: &[super::RowSlot],
    cases: &[Vec<f64>],
    model: &BTreeMap<String, String>,
) -> Result<ModelCheck, String> {
    let lift = case_lift(slots.len(), cases, model)?;
    // Rows a^T u <= c, built from the objects' positions (robot i at the origin).
    let mut rows: Vec<(Vec2, f64)> = Vec::new();
    let mut robot_positions: Vec<Vec2> = Vec::new();
    let mut layout = Vec::new();
    for (s, &lifted) in slots.iter().zip(&lift) {
        let e = Vec2::new(get(model, &format!("{}_ex", s.var))?, get(model, &format!("{}_ey", s.var))?);
        let en = e.norm();
        if (en - 1.0).abs() > 1e-6 {
            return Ok(ModelCheck::NotConfirmed(format!("{}: direction of length {en}", s.var)));
        }
        let object = -(e / en) * (d + lifted);
        let dp = -object;
        let n = dp.norm();
        let (_, b) = barrier(gamma, d, n);
        let c = match &s.kind {
            ClaimRowKind::Obstacle { beta, norm, .. } => b - norm.dual_norm(dp) * beta,
            ClaimRowKind::Robot => alpha / (alpha + alpha) * b,
            ClaimRowKind::Static => b,
        };
        rows.push((-dp, c));
        let what = match &s.kind {
            ClaimRowKind::Obstacle { name, beta, .. } => format!("obstacle '{name}' (beta {beta})"),
            ClaimRowKind::Robot => {
                robot_positions.push(object);
                "robot".to_string()
            }
            ClaimRowKind::Static => "wall/disc point".to_string(),
        };
        layout.push(format!("{what} at ({:.6}, {:.6})", object.x, object.y));
    }
    if !spread_apart(&robot_positions, d) {
        return Ok(ModelCheck::NotConfirmed("two robot neighbours closer than D_s".into()));
    }
    for (a, c) in [(Vec2::new(1.0, 0.0), alpha), (Vec2::new(-1.0, 0.0), alpha), (Vec2::new(0.0, 1.0), alpha), (Vec2::new(0.0, -1.0), alpha)]
    {
        rows.push((a, c));
    }
    let best = least_violation(&rows);
    let tol = REL * (1.0 + alpha + d);
    if best > tol {
        Ok(ModelCheck::Confirmed(format!(
            "robot at (0, 0) with {}: every u with ||u||_inf <= {alpha} violates some row by at \
             least {best}",
            layout.join(", ")
        )))
    } else {
        Ok(ModelCheck::NotConfirmed(format!("the rows have a common solution (worst violation {best}) at this configuration")))
    }
}

/// The lower bounds on h, per slot, of the case the model is in (all 0
/// without cases): each object stands at D_s plus its bound.
fn case_lift(num_slots: usize, cases: &[Vec<f64>], model: &BTreeMap<String, String>) -> Result<Vec<f64>, String> {
    let lift: Vec<f64> = if cases.is_empty() {
        vec![0.0; num_slots]
    } else {
        let k = (0..cases.len())
            .find(|k| model.get(&format!("case_{k}")).map(|v| v.trim()) == Some("true"))
            .ok_or("the model is in no case")?;
        cases[k].clone()
    };
    if lift.len() != num_slots {
        return Err("the case bounds do not match the slots".into());
    }
    Ok(lift)
}

/// Whether the robot neighbours at `positions` keep `d` (less a relative
/// 1e-9) from each other.
fn spread_apart(positions: &[Vec2], d: f64) -> bool {
    for (i, p) in positions.iter().enumerate() {
        for q in positions.iter().skip(i + 1) {
            if (p - q).norm() < d * (1.0 - 1e-9) {
                return false;
            }
        }
    }
    true
}

/// The least, over the vertices of the arrangement of `rows` (`a^T u <= c`),
/// of the largest normalized violation of a row there: positive when the
/// rows have no common solution. Infinite with no vertex.
fn least_violation(rows: &[(Vec2, f64)]) -> f64 {
    let worst = |u: Vec2| rows.iter().map(|(a, c)| (a.dot(&u) - c) / a.norm().max(f64::MIN_POSITIVE)).fold(f64::NEG_INFINITY, f64::max);
    let mut best = f64::INFINITY;
    for i in 0..rows.len() {
        for j in i + 1..rows.len() {
            let (a1, c1) = rows[i];
            let (a2, c2) = rows[j];
            let det = a1.x * a2.y - a1.y * a2.x;
            if det.abs() <= 1e-12 * a1.norm() * a2.norm() {
                continue;
            }
            let u = Vec2::new((c1 * a2.y - c2 * a1.y) / det, (a1.x * c2 - a2.x * c1) / det);
            best = best.min(worst(u));
        }
    }
    best
}

/// `step-safe`: the case z3's model flags must violate the linear bound at
/// the model values, and the worst period of that case, rebuilt from the
/// plan's numbers (the derivation in `obligations::step_safe`), must bring
/// the true distance below the safe distance while every row and box holds.
fn step_safe(d: f64, gamma: f64, dt: f64, alpha: f64, cases: &[StepCase], model: &BTreeMap<String, String>) -> Result<ModelCheck, String> {
    let Some(case) = cases.iter().find(|c| model.get(&format!("{}_violates", c.var)).map(String::as_str) == Some("true")) else {
        return Ok(ModelCheck::NotConfirmed("no case is flagged in the model".into()));
    };
    let val = |s: &str| get(model, &format!("{}_{s}", case.var));
    let e = Vec2::new(val("ex")?, val("ey")?);
    let (h, u, w) = (val("h")?, Vec2::new(val("ux")?, val("uy")?), Vec2::new(val("wx")?, val("wy")?));
    let linear = h + dt * e.dot(&(u - w));
    let tol = REL * (1.0 + d + h.abs() + dt * (u.norm() + w.norm()));
    if (e.norm() - 1.0).abs() > 1e-6 || h < -tol || u.amax() > alpha * (1.0 + REL) + REL || linear >= -tol {
        return Ok(ModelCheck::NotConfirmed(format!(
            "case {}: the model (h = {h}, e = ({}, {}), u = ({}, {})) does not violate the bound: h + dt e^T (u - w) = {linear}",
            case.var, e.x, e.y, u.x, u.y
        )));
    }
    match worst_period(d, gamma, dt, alpha, &case.kind, h) {
        Ok(text) => Ok(ModelCheck::Confirmed(format!(
            "{}: z3's model gives h + dt e^T (u - w) = {linear:.6e} < 0 at h = {h:.6e}; {text}",
            step_safe::describe(&case.kind)
        ))),
        Err(why) => Ok(ModelCheck::NotConfirmed(format!("the worst period of case {} does not replay: {why}", case.var))),
    }
}

/// The worst period of one case (derivation steps 3 and 4): the robot at the
/// origin, the object on the diagonal, both moving straight at each other at
/// the largest speed the boxes and rows allow. It is replayed at z3's own
/// `h` (`model_h`) when the box-corner inputs fail there (so the explanation
/// has one `h` for one configuration), else in the middle of the failing
/// range, and says which. Returns the replay in words, or why it does not
/// leave the safe set.
fn worst_period(d: f64, gamma: f64, dt: f64, alpha: f64, kind: &StepRowKind, model_h: f64) -> Result<String, String> {
    let e = Vec2::new(1.0, 1.0) / std::f64::consts::SQRT_2;
    let u = Vec2::new(-alpha, -alpha);
    let obstacle_velocity = |speed: f64, norm: SpeedNorm| match norm {
        SpeedNorm::L2 => e * speed,
        SpeedNorm::Linf => Vec2::new(speed, speed),
    };
    let w = match kind {
        StepRowKind::Static => Vec2::zeros(),
        StepRowKind::Pair { alpha_j, .. } => Vec2::new(*alpha_j, *alpha_j),
        StepRowKind::Obstacle { beta, norm, .. } => obstacle_velocity(*beta, *norm),
        StepRowKind::Unsensed { speed, norm, .. } => obstacle_velocity(*speed, *norm),
    };
    let s = e.dot(&(w - u));
    // The failing range of n = ||dp|| with box-corner inputs, open at both ends.
    let (lo, hi) = match kind {
        StepRowKind::Unsensed { sensing_radius, .. } => {
            if *sensing_radius >= d + dt * s {
                return Err(format!("R = {sensing_radius} >= D_s + dt s = {}", d + dt * s));
            }
            (*sensing_radius, d + dt * s)
        }
        _ => {
            let h_star = (s / gamma).cbrt();
            if h_star >= dt * s {
                return Err(format!("h* = {h_star} >= dt s = {}: gamma dt^3 s^2 <= 1", dt * s));
            }
            (d + h_star, d + dt * s)
        }
    };
    let at_model = d + model_h;
    let inner = |x: f64| x > lo + REL * (1.0 + lo.abs()) && x < hi - REL * (1.0 + hi.abs());
    let (n, where_) = if inner(at_model) {
        (at_model, "at z3's h".to_string())
    } else {
        ((lo + hi) / 2.0, format!("z3's h = {model_h:.6e} has the rows cap the closing speed below the boxes, so at the middle of the range where the boxes' inputs fail"))
    };
    let dp = e * n;
    let (h, b) = barrier(gamma, d, n);
    let slack = |lhs: f64, rhs: f64| rhs - lhs >= -REL * (1.0 + rhs.abs() + lhs.abs());
    let rows_hold = match kind {
        StepRowKind::Static => slack(-dp.dot(&u), b),
        StepRowKind::Pair { centralized: true, .. } => slack(-dp.dot(&u) + dp.dot(&w), b),
        StepRowKind::Pair { alpha_j, centralized: false } => {
            slack(-dp.dot(&u), alpha / (alpha + alpha_j) * b) && slack(dp.dot(&w), alpha_j / (alpha + alpha_j) * b)
        }
        StepRowKind::Obstacle { beta, norm, .. } => slack(-dp.dot(&u), b - norm.dual_norm(dp) * beta),
        StepRowKind::Unsensed { sensing_radius, .. } => n > *sensing_radius,
    };
    if !rows_hold {
        return Err(format!("a row fails at h = {h}"));
    }
    let rel = u - w;
    let tau = (-dp.dot(&rel) / rel.norm_squared().max(f64::MIN_POSITIVE)).clamp(0.0, dt);
    let closest = (dp + rel * tau).norm();
    if closest >= d * (1.0 - 1e-9) {
        return Err(format!("the distance stays {closest} >= D_s"));
    }
    Ok(format!(
        "replayed {where_}: robot at (0, 0) with input ({:.6}, {:.6}), the object at ({:.9}, {:.9}) (h = {h:.6e}) \
         with velocity ({:.6}, {:.6}); the rows and boxes hold, and after {tau:.6} s of the {dt} s period the \
         distance is {closest:.9} < D_s = {d}",
        u.x, u.y, -dp.x, -dp.y, w.x, w.y
    ))
}
