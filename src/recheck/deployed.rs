//! Re-checks the claims about robots as deployed with code of its own,
//! written from docs/reference.md ("Robots as deployed"), not from
//! `robot::margin`: the row cases' numbers are derived again from the plan
//! and compared with the certificate's; a proved case is proved again by an
//! interval bisection of its own at the stated dip; a refuting period is
//! replayed on fine substeps of the robot's equations of motion; the
//! tolerances are proved again at their printed values; `body-clearance`
//! and `actuator-limits` are recomputed, the latter by a scan over headings.

// `!(x > y)` is deliberate: NaN never passes a check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::{team, RecheckOutcome};
use crate::cert::evidence::{DeployedCase, DeployedEvidence, Evidence, PeriodCounterexample};
use crate::cert::model::{Obligation, Verdict};
use crate::geom::Vec2;
use crate::ids::BarrierClaim;
use crate::plan::{ControllerMode, Plan, RobotModel, SpeedNorm, Team, UnicycleLimits};

const SQRT2: f64 = std::f64::consts::SQRT_2;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

fn look_ahead(m: &RobotModel) -> f64 {
    m.unicycle().map_or(0.0, |u| u.projection_distance)
}

/// Body radius plus look-ahead: how far a body reaches from its controlled point.
pub(super) fn reach(m: &RobotModel) -> Option<f64> {
    Some(m.body_radius? + look_ahead(m))
}

/// The drift of one period: the turning point's `S^2 dt^2 / (2 l)`, plus
/// the lag of an acceleration limit (`lag`).
fn drift(m: &RobotModel, alpha: f64, dt: f64, with_lag: bool) -> f64 {
    let s = SQRT2 * alpha;
    let turn = if m.unicycle().is_some() { s * s * dt * dt / (2.0 * look_ahead(m)) } else { 0.0 };
    turn + if with_lag { lag(m, alpha, dt) } else { 0.0 }
}

/// An acceleration limit `a` turns the velocity by at most `a dt` a
/// period, from one up to `2 S` away: the period misses the input by
/// `(2 S - a dt) dt` at most, nothing once `a dt >= 2 S`.
fn lag(m: &RobotModel, alpha: f64, dt: f64) -> f64 {
    m.max_acceleration.map_or(0.0, |a| (2.0 * SQRT2 * alpha - a * dt).max(0.0) * dt)
}

/// One row case, derived again.
#[derive(Clone, Debug)]
struct Row {
    unsensed: Option<f64>,
    d: f64,
    floor: f64,
    e: f64,
    dev: f64,
    s: f64,
    cap: f64,
    brake: f64,
    least_violation: bool,
    /// The share of the cube that still separates when one robot stops, and
    /// whether something keeps moving towards a stopped robot (an obstacle).
    share: f64,
    moves_on: bool,
    /// An acceleration lag enters the drift (a fallback's stop does not stop the robot).
    lag: bool,
    /// What the row is against: a wall (`None`), a robot with its box and
    /// model, or an obstacle with its bound and norm.
    partner: Partner,
}

#[derive(Clone, Debug)]
enum Partner {
    Wall,
    Robot(f64, RobotModel),
    Obstacle(f64, SpeedNorm),
}

/// The team's row cases for estimate error `delta`, latency `lat`, period
/// `dt` and safety distance `ds`, in the certificate's order.
fn rows(plan: &Plan, t: &Team, delta: f64, lat: f64, dt: f64, ds: f64) -> Vec<Row> {
    let basis = RowBasis {
        m: &t.model,
        a: t.max_speed,
        delta,
        lat,
        dt,
        ds,
        least_violation: plan.controller.fallback == crate::plan::Fallback::LeastViolation,
        decentralized: plan.controller.mode == ControllerMode::Decentralized,
    };
    let partners = partners(plan, t);
    let obstacles = crate::smt::step_obstacles_for_plan_team(plan, t);
    let mut out = vec![basis.wall()];
    out.extend(partners.iter().map(|(aj, pm)| basis.robot(*aj, pm)));
    out.extend(obstacles.iter().map(|o| basis.obstacle(o.max_speed, o.speed_norm)));
    if let (Some(r), ControllerMode::Decentralized) = (plan.controller.sensing_radius, plan.controller.mode) {
        out.extend(partners.iter().map(|(aj, pm)| basis.unsensed(basis.robot(*aj, pm), r, Some((*aj, pm)))));
        out.extend(obstacles.iter().map(|o| basis.unsensed(basis.obstacle(o.max_speed, o.speed_norm), r, None)));
    }
    out
}

/// The robots a team's rows are against, as (speed bound, model), each
/// once: its own kind when it has two robots or more, then every other team's.
fn partners(plan: &Plan, t: &Team) -> Vec<(f64, RobotModel)> {
    let mut partners: Vec<(f64, RobotModel)> = Vec::new();
    let count: usize = t.groups.iter().map(|g| g.robots.len()).sum();
    let mut add = |x: f64, mm: &RobotModel| {
        if !partners.iter().any(|(y, n)| y.to_bits() == x.to_bits() && n == mm) {
            partners.push((x, mm.clone()));
        }
    };
    if count >= 2 {
        add(t.max_speed, &t.model);
    }
    for o in plan.teams.iter().filter(|o| o.name != t.name) {
        add(o.max_speed, &o.model);
    }
    partners
}

/// What braking from the corner of the speed box `x` covers at the model's
/// acceleration limit (nothing without one).
fn brake(m: &RobotModel, x: f64) -> f64 {
    m.max_acceleration.map_or(0.0, |acc| (SQRT2 * x).powi(2) / (2.0 * acc))
}

/// What every row case of one team is derived from: its model `m` and
/// speed bound `a`, the estimate error, latency, period and safety
/// distance, and the controller's fallback and mode.
struct RowBasis<'a> {
    m: &'a RobotModel,
    a: f64,
    delta: f64,
    lat: f64,
    dt: f64,
    ds: f64,
    least_violation: bool,
    decentralized: bool,
}

impl RowBasis<'_> {
    /// The row against a wall.
    fn wall(&self) -> Row {
        let (m, a, dt, ds) = (self.m, self.a, self.dt, self.ds);
        Row {
            unsensed: None,
            d: ds,
            floor: reach(m).map_or(ds, |r| r.min(ds)),
            e: self.delta + self.lat * (SQRT2 * a),
            dev: drift(m, a, dt, true),
            s: SQRT2 * a,
            cap: a,
            brake: 0.0,
            least_violation: self.least_violation,
            share: 1.0,
            moves_on: false,
            lag: lag(m, a, dt) > 0.0,
            partner: Partner::Wall,
        }
    }

    /// The row against a robot of speed bound `aj` and model `pm`.
    fn robot(&self, aj: f64, pm: &RobotModel) -> Row {
        let (m, a, dt, ds) = (self.m, self.a, self.dt, self.ds);
        let floor = match (reach(m), reach(pm)) {
            (Some(x), Some(y)) => (x + y).min(ds),
            _ => ds,
        };
        Row {
            unsensed: None,
            d: ds,
            floor,
            e: 2.0 * self.delta + self.lat * (SQRT2 * a + SQRT2 * aj),
            dev: drift(m, a, dt, true) + drift(pm, aj, dt, true),
            s: SQRT2 * (a + aj),
            cap: a + aj,
            brake: 0.0,
            least_violation: self.least_violation,
            share: if self.decentralized { a.min(aj) / (a + aj) } else { 1.0 },
            moves_on: false,
            lag: lag(m, a, dt) > 0.0 || lag(pm, aj, dt) > 0.0,
            partner: Partner::Robot(aj, pm.clone()),
        }
    }

    /// The row against an obstacle of speed bound `beta` in the norm `norm`.
    fn obstacle(&self, beta: f64, norm: SpeedNorm) -> Row {
        let (m, a, dt, ds) = (self.m, self.a, self.dt, self.ds);
        let (sw, dual) = match norm {
            SpeedNorm::L2 => (beta, 1.0),
            SpeedNorm::Linf => (SQRT2 * beta, SQRT2),
        };
        Row {
            unsensed: None,
            d: ds,
            floor: match (reach(m), m.body_radius) {
                (Some(x), Some(r)) => (x + r).min(ds),
                _ => ds,
            },
            e: 2.0 * self.delta + self.lat * (SQRT2 * a + sw),
            dev: drift(m, a, dt, true),
            s: SQRT2 * a + beta * dual,
            cap: a - beta,
            brake: 0.0,
            least_violation: self.least_violation,
            share: 1.0,
            moves_on: beta > 0.0,
            lag: lag(m, a, dt) > 0.0,
            partner: Partner::Obstacle(beta, norm),
        }
    }

    /// The sensed `row` for a partner beyond the sensing radius `radius`:
    /// the drift without lag, and the braking of both (of the robot alone
    /// against an obstacle, `partner` `None`).
    fn unsensed(&self, mut row: Row, radius: f64, partner: Option<(f64, &RobotModel)>) -> Row {
        let (m, a, dt) = (self.m, self.a, self.dt);
        row.unsensed = Some(radius);
        match partner {
            Some((aj, pm)) => {
                row.dev = drift(m, a, dt, false) + drift(pm, aj, dt, false);
                row.brake = brake(m, a) + brake(pm, aj);
            }
            None => {
                row.dev = drift(m, a, dt, false);
                row.brake = brake(m, a);
            }
        }
        row.lag = false;
        row
    }
}

/// True when the team's claim is the ideal one: single integrators without
/// an acceleration limit for it and every neighbour, exact positions, no latency.
pub(super) fn ideal(plan: &Plan, t: &Team) -> bool {
    let count: usize = t.groups.iter().map(|g| g.robots.len()).sum();
    let plain = |m: &RobotModel| m.unicycle().is_none() && m.max_acceleration.is_none();
    plan.robots.position_error == 0.0
        && plan.controller.latency == 0.0
        && plain(&t.model)
        && plan.teams.iter().filter(|o| o.name != t.name || count >= 2).all(|o| plain(&o.model))
}

/// `||e - e^||` for a true distance `n` and an error within `e`.
fn turn(n: f64, e: f64) -> f64 {
    if e <= 0.0 {
        0.0
    } else if n <= e {
        2.0
    } else {
        2.0 * ((e / n).asin() / 2.0).sin()
    }
}

/// Some margin up to the row's own keeps `h >= -m` invariant.
fn kept(r: &Row, gamma: f64, dt: f64) -> bool {
    let most = r.d - r.floor;
    if !invariant(r, gamma, dt, most) {
        return false;
    }
    true
}

/// The row keeps `h >= -m` in every period (own bisection of `[-m, top]`).
fn invariant(r: &Row, gamma: f64, dt: f64, m: f64) -> bool {
    if let Some(radius) = r.unsensed {
        return radius - r.e - dt * r.s - r.dev - r.brake >= r.d - m;
    }
    if r.e == 0.0 && r.dev == 0.0 {
        return gamma * dt.powi(3) * r.s * r.s <= 1.0;
    }
    // Estimate errors make infeasible QPs reachable: the stop fallback holds
    // a robot still, which an obstacle does not respect, and the
    // least-violation input obeys no row.
    if !(m >= 0.0) || r.moves_on || r.least_violation || r.lag {
        return false;
    }
    let top = dt * r.s + r.dev - m;
    let mut todo = vec![(-m, top.max(-m))];
    let mut budget = 400_000;
    while let Some((lo, hi)) = todo.pop() {
        budget -= 1;
        if budget == 0 {
            return false;
        }
        let c = gamma * (hi + r.e).powi(3);
        let c = if c < 0.0 { r.share * c } else { c };
        let worst = r.s.min(c + turn(lo + r.d, r.e) * r.s);
        if lo + m - r.dev - dt * worst > 1e-12 * (1.0 + r.d) {
            continue;
        }
        if hi - lo < 1e-12 {
            return false;
        }
        let mid = 0.5 * (lo + hi);
        todo.push((lo, mid));
        todo.push((mid, hi));
    }
    true
}

/// Every row keeps its floor with these numbers.
fn holds(plan: &Plan, t: &Team, delta: f64, lat: f64, dt: f64, ds: f64) -> bool {
    rows(plan, t, delta, lat, dt, ds).iter().all(|r| kept(r, plan.robots.gamma, dt))
}

/// The tolerances, proved again at their printed values (`dt_max` only
/// for a deployed claim: an ideal one's is the closed form beside z3's).
pub(super) fn tolerances(plan: &Plan, t: &Team, list: &[crate::cert::evidence::Measurement], deployed: bool) -> Result<(), String> {
    let (delta, lat, dt, ds) = (plan.robots.position_error, plan.controller.latency, plan.controller.dt, plan.robots.safety_distance);
    for m in list {
        let ok = match m.name.as_str() {
            "position_error_max" => holds(plan, t, m.value, lat, dt, ds),
            "latency_max" => holds(plan, t, delta, m.value, dt, ds),
            "dt_max" if deployed => holds(plan, t, delta, lat, m.value, ds),
            "safety_distance_min" => holds(plan, t, delta, lat, dt, m.value),
            _ => true,
        };
        if !ok {
            return Err(format!("{} = {} does not hold", m.name, m.value));
        }
    }
    Ok(())
}

fn same_numbers(c: &DeployedCase, r: &Row) -> bool {
    close(c.distance, r.d)
        && close(c.floor, r.floor)
        && close(c.error, r.e)
        && close(c.deviation, r.dev)
        && close(c.closing, r.s)
        && close(c.cap, r.cap)
        && close(c.braking, r.brake)
}

pub(super) fn deployed(o: &Obligation, plan: &Plan, team_name: &str, claim: &BarrierClaim) -> RecheckOutcome {
    let Evidence::Deployed(ev) = &o.evidence else { return RecheckOutcome::Failed("no deployed evidence".into()) };
    let t = match team(plan, team_name) {
        Ok(t) => t,
        Err(c) => return c,
    };
    match claim {
        BarrierClaim::StepSafe => step_safe(o, ev, plan, t),
        BarrierClaim::BodyClearance => body_clearance(o, ev, plan, t),
        BarrierClaim::ActuatorLimits => actuator(o, ev, t),
        _ => RecheckOutcome::NotRechecked("no re-check of deployed evidence for this claim".into()),
    }
}

fn step_safe(o: &Obligation, ev: &DeployedEvidence, plan: &Plan, t: &Team) -> RecheckOutcome {
    let (delta, lat, dt, ds, gamma) =
        (plan.robots.position_error, plan.controller.latency, plan.controller.dt, plan.robots.safety_distance, plan.robots.gamma);
    if ideal(plan, t) {
        return RecheckOutcome::Failed("an as-deployed step-safe for a team whose plan is ideal (z3's claim is the one)".into());
    }
    let own = rows(plan, t, delta, lat, dt, ds);
    if own.len() != ev.cases.len() || ev.cases.iter().zip(&own).any(|(c, r)| !same_numbers(c, r)) {
        return RecheckOutcome::Failed("the row cases' numbers are not the ones the plan gives".into());
    }
    for (c, r) in ev.cases.iter().zip(&own) {
        if let (Some(dip), "holds") = (c.dip, c.answer.as_str()) {
            if !(dip <= r.d - r.floor + 1e-12) || !invariant(r, gamma, dt, dip) {
                return RecheckOutcome::Failed(format!("case {}: h >= -{dip} is not kept", c.case));
            }
        } else if c.answer == "holds" {
            return RecheckOutcome::Failed(format!("case {} holds without a dip", c.case));
        }
    }
    let all_hold = ev.cases.iter().all(|c| c.answer == "holds");
    match o.verdict {
        Verdict::Proved if !all_hold => return RecheckOutcome::Failed("proved with a case that does not hold".into()),
        Verdict::Refuted => {
            let Some(p) = &ev.period else { return RecheckOutcome::Failed("refuted without a period".into()) };
            let Some(k) = ev.cases.iter().position(|c| c.case == p.case) else {
                return RecheckOutcome::Failed(format!("the refuting period's case {:?} is none of the claim's", p.case));
            };
            if let Err(why) = replay(p, plan, t, &own[k]) {
                return RecheckOutcome::Failed(why);
            }
        }
        _ => {}
    }
    if let Err(why) = tolerances(plan, t, &ev.measurements, true) {
        return RecheckOutcome::Failed(why);
    }
    RecheckOutcome::Confirmed(format!(
        "{} row cases derived again and {} by an own bisection; tolerances proved at their values{}",
        own.len(),
        if all_hold { "each kept" } else { "the holding ones kept" },
        if o.verdict == Verdict::Refuted { "; the refuting period replayed" } else { "" }
    ))
}

/// The unicycle's commands for the point input `u` at heading `th`, scaled to the limits.
fn commands(m: &RobotModel, th: f64, u: Vec2) -> (f64, f64) {
    let Some(uni) = m.unicycle() else { return (0.0, 0.0) };
    let l = uni.projection_distance;
    let v = th.cos() * u.x + th.sin() * u.y;
    let w = (th.cos() * u.y - th.sin() * u.x) / l;
    let need = match uni.limits {
        UnicycleLimits::Direct { max_linear, max_angular } => (v.abs() / max_linear).max(w.abs() / max_angular),
        UnicycleLimits::Wheels { wheel_radius, axle_length, max_wheel_speed } => {
            (v.abs() + w.abs() * axle_length / 2.0) / (wheel_radius * max_wheel_speed)
        }
    };
    let k = if need > 1.0 { 1.0 / need } else { 1.0 };
    (v * k, w * k)
}

/// The controlled point's positions over the period, on `n` Euler substeps
/// of the equations of motion (relative to the start).
pub(super) fn motion(m: &RobotModel, heading: Option<f64>, u: Vec2, dt: f64, n: usize) -> Vec<Vec2> {
    let h = dt / n as f64;
    match (m.unicycle(), heading) {
        (Some(uni), Some(th0)) => {
            let l = uni.projection_distance;
            let (v, w) = commands(m, th0, u);
            let (mut c, mut th) = (-Vec2::new(th0.cos(), th0.sin()) * l, th0);
            (0..n)
                .map(|_| {
                    // midpoint rule for the heading over the substep
                    let mid = th + 0.5 * w * h;
                    c += Vec2::new(mid.cos(), mid.sin()) * (v * h);
                    th += w * h;
                    c + Vec2::new(th.cos(), th.sin()) * l
                })
                .collect()
        }
        _ => (1..=n).map(|k| u * (h * k as f64)).collect(),
    }
}

/// What braking from `speed` at `a` covers when the velocity drops by `a dt`
/// at the start of each period (summed period by period).
fn braked(speed: f64, a: f64, dt: f64) -> f64 {
    let mut v = speed;
    let mut d = 0.0;
    for _ in 0..10_000_000 {
        v -= a * dt;
        if v <= 0.0 {
            break;
        }
        d += v * dt;
    }
    d
}

fn in_box(v: Vec2, a: f64) -> bool {
    v.x.abs() <= a * (1.0 + 1e-12) && v.y.abs() <= a * (1.0 + 1e-12)
}

/// Replays a refuting period of the row `r` (the case it names).
fn replay(p: &PeriodCounterexample, plan: &Plan, t: &Team, r: &Row) -> Result<(), String> {
    let period = Period {
        dp: Vec2::new(p.offset[0], p.offset[1]),
        err: Vec2::new(p.estimate_error[0], p.estimate_error[1]),
        u: Vec2::new(p.input[0], p.input[1]),
        w: Vec2::new(p.partner_velocity[0], p.partner_velocity[1]),
    };
    period.within_bounds(p, t, r)?;
    if let Some(radius) = r.unsensed {
        return period.replay_unsensed(plan, t, r, radius);
    }
    period.obeys_row(plan, t, r)?;
    let (dp, n, dt) = (period.dp, 4096, plan.controller.dt);
    let mine = motion(&t.model, p.heading, period.u, dt, n);
    let theirs: Vec<Vec2> = match r.partner_model() {
        Some(m) => motion(m, p.partner_heading, period.w, dt, n),
        None => (1..=n).map(|k| period.w * (dt * k as f64 / n as f64)).collect(),
    };
    let normal = dp / dp.norm();
    let distance = |x: &Vec2, y: &Vec2| match r.partner {
        Partner::Wall => dp.norm() + normal.dot(&(x - y)),
        _ => (dp + x - y).norm(),
    };
    let min = mine.iter().zip(&theirs).map(|(x, y)| distance(x, y)).fold(dp.norm(), f64::min);
    if min < r.floor - 1e-7 {
        Ok(())
    } else {
        Err(format!("replayed on {n} substeps the true distance stays at {min}, not below the floor {}", r.floor))
    }
}

impl Row {
    /// The partner's model when the row is against a robot.
    fn partner_model(&self) -> Option<&RobotModel> {
        match &self.partner {
            Partner::Robot(_, m) => Some(m),
            _ => None,
        }
    }
}

/// A refuting period's vectors: the true offset `dp`, the estimate error,
/// the robot's input `u` and the partner's velocity `w`.
struct Period {
    dp: Vec2,
    err: Vec2,
    u: Vec2,
    w: Vec2,
}

impl Period {
    /// The period is one the case allows: error, input and partner velocity
    /// within their bounds, the case's floor, a start at or above it, and a
    /// heading for each unicycle.
    fn within_bounds(&self, p: &PeriodCounterexample, t: &Team, r: &Row) -> Result<(), String> {
        let (dp, err, u, w) = (self.dp, self.err, self.u, self.w);
        if !(err.norm() <= r.e * (1.0 + 1e-12) + 1e-15) {
            return Err(format!("the estimate error {} exceeds the case's bound {}", err.norm(), r.e));
        }
        if !in_box(u, t.max_speed) {
            return Err("the input is outside the speed box".into());
        }
        let partner_ok = match &r.partner {
            Partner::Wall => w == Vec2::zeros(),
            Partner::Robot(aj, _) => in_box(w, *aj),
            Partner::Obstacle(beta, SpeedNorm::L2) => w.norm() <= beta * (1.0 + 1e-12),
            Partner::Obstacle(beta, SpeedNorm::Linf) => in_box(w, *beta),
        };
        if !partner_ok {
            return Err("the partner's velocity is outside its bound".into());
        }
        if !close(r.floor, p.floor) {
            return Err(format!("the floor {} is not the case's {}", p.floor, r.floor));
        }
        if !(dp.norm() >= r.floor - 1e-12) {
            return Err("the period starts below the floor".into());
        }
        let unicycle = |m: &RobotModel, h: Option<f64>| m.unicycle().is_none() || h.is_some();
        if !unicycle(&t.model, p.heading) || !r.partner_model().is_none_or(|m| unicycle(m, p.partner_heading)) {
            return Err("a unicycle's period without its heading".into());
        }
        Ok(())
    }

    /// A partner beyond the sensing radius `radius`: one straight period,
    /// less both robots' braking, must end below the floor.
    fn replay_unsensed(&self, plan: &Plan, t: &Team, r: &Row, radius: f64) -> Result<(), String> {
        let (dp, est, dt, a) = (self.dp, self.dp + self.err, plan.controller.dt, t.max_speed);
        let partner_model = r.partner_model();
        if !(est.norm() > radius) {
            return Err("the unsensed partner is within the sensing radius".into());
        }
        if t.model.unicycle().is_some() || partner_model.is_some_and(|m| m.unicycle().is_some()) {
            return Err("an unsensed unicycle period is not replayed".into());
        }
        let brake = |m: &RobotModel, x: f64| m.max_acceleration.map_or(0.0, |acc| braked(SQRT2 * x, acc, dt));
        let braking = brake(&t.model, a) + partner_model.map_or(0.0, |m| brake(m, r.cap - a));
        let end = (dp + (self.u - self.w) * dt).norm() - braking;
        if end < r.floor {
            Ok(())
        } else {
            Err(format!("replayed: {end} is not below the floor {}", r.floor))
        }
    }

    /// The controller takes the start as safe and the input satisfies the
    /// deployed row on the estimated offset.
    fn obeys_row(&self, plan: &Plan, t: &Team, r: &Row) -> Result<(), String> {
        let (dp, err, u, w, a) = (self.dp, self.err, self.u, self.w, t.max_speed);
        let est = dp + err;
        let hh = est.norm() - plan.robots.safety_distance;
        if !(hh >= 0.0) {
            return Err("the controller does not take the start as safe".into());
        }
        let b = plan.robots.gamma * hh.powi(3) * est.norm();
        let slack = 1e-9 * (1.0 + b.abs());
        let rows_ok = match &r.partner {
            // A wall face: the estimated offset is its normal, so the error lies along it.
            Partner::Wall => -est.dot(&u) <= b + slack && (err.x * dp.y - err.y * dp.x).abs() <= 1e-9 * (1.0 + dp.norm()),
            Partner::Robot(aj, _) => {
                let k = a / (a + aj);
                match plan.controller.mode {
                    ControllerMode::Centralized => -est.dot(&(u - w)) <= b + slack,
                    ControllerMode::Decentralized => -est.dot(&u) <= k * b + slack && est.dot(&w) <= (1.0 - k) * b + slack,
                }
            }
            Partner::Obstacle(beta, norm) => {
                let dual = match norm {
                    SpeedNorm::L2 => est.norm(),
                    SpeedNorm::Linf => est.x.abs() + est.y.abs(),
                };
                -est.dot(&u) <= b - beta * dual + slack
            }
        };
        if rows_ok {
            Ok(())
        } else {
            Err("the input does not satisfy the deployed row on the estimate".into())
        }
    }
}

fn body_clearance(o: &Obligation, ev: &DeployedEvidence, plan: &Plan, t: &Team) -> RecheckOutcome {
    let ds = plan.robots.safety_distance;
    let Some(mine) = reach(&t.model) else { return RecheckOutcome::Failed("body-clearance for robots without a body".into()) };
    let count: usize = t.groups.iter().map(|g| g.robots.len()).sum();
    let mut pair = ds - 2.0 * mine;
    for other in plan.teams.iter().filter(|x| x.name != t.name || count >= 2) {
        if let Some(r) = reach(&other.model) {
            pair = pair.min(ds - mine - r);
        }
    }
    let wall = ds - mine;
    let stated = |name: &str| ev.measurements.iter().find(|m| m.name == name).map(|m| m.value);
    let rounded = |x: f64| crate::cert::model::round(x);
    if stated("pair_slack") != Some(rounded(pair)) || stated("wall_slack") != Some(rounded(wall)) {
        return RecheckOutcome::Failed(format!("the slacks are {pair} and {wall} m"));
    }
    let proved = pair >= 0.0 && wall >= 0.0;
    if proved != (o.verdict == Verdict::Proved) {
        return RecheckOutcome::Failed(format!("slacks {pair} and {wall} m, but the verdict is {:?}", o.verdict));
    }
    RecheckOutcome::Confirmed(format!("slacks recomputed: {pair} m between bodies, {wall} m to walls"))
}

fn actuator(o: &Obligation, ev: &DeployedEvidence, t: &Team) -> RecheckOutcome {
    let a = t.max_speed;
    let mut worst: f64 = 0.0;
    let Some(uni) = t.model.unicycle() else { return RecheckOutcome::Failed("actuator-limits for a single integrator".into()) };
    let l = uni.projection_distance;
    // The share of the limits the unlimited commands of (th, u) need.
    let need = |th: f64, u: Vec2| {
        let v = th.cos() * u.x + th.sin() * u.y;
        let w = (th.cos() * u.y - th.sin() * u.x) / l;
        match uni.limits {
            UnicycleLimits::Direct { max_linear, max_angular } => (v.abs() / max_linear).max(w.abs() / max_angular),
            UnicycleLimits::Wheels { wheel_radius, axle_length, max_wheel_speed } => {
                (v.abs() + w.abs() * axle_length / 2.0) / (wheel_radius * max_wheel_speed)
            }
        }
    };
    for k in 0..7200 {
        let th = k as f64 * std::f64::consts::TAU / 7200.0;
        for u in [Vec2::new(a, a), Vec2::new(a, -a), Vec2::new(-a, a), Vec2::new(-a, -a)] {
            worst = worst.max(need(th, u));
        }
    }
    let stated = ev.measurements.iter().find(|m| m.name == "limit_ratio").map_or(f64::NAN, |m| m.value);
    if !(worst <= stated * (1.0 + 1e-6)) || !(worst >= stated * (1.0 - 1e-3)) {
        return RecheckOutcome::Failed(format!("a scan over headings needs {worst} of the limits, the certificate says {stated}"));
    }
    match (o.verdict, &ev.actuator) {
        (Verdict::Proved, None) if worst <= 1.0 => {
            RecheckOutcome::Confirmed(format!("a scan over 7200 headings and the box's corners needs at most {worst:.6} of the limits"))
        }
        (Verdict::Refuted, Some(w)) => {
            let r = need(w.heading, Vec2::new(w.input[0], w.input[1]));
            if r > 1.0 && close(r, w.ratio) {
                RecheckOutcome::Confirmed(format!("at heading {} the box input needs {r:.6} times the limits", w.heading))
            } else {
                RecheckOutcome::Failed(format!("the witness needs {r} of the limits"))
            }
        }
        _ => RecheckOutcome::Failed(format!("verdict {:?} with a scan needing {worst} of the limits", o.verdict)),
    }
}
