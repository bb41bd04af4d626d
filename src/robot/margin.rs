//! `step-safe` for robots as deployed: estimate errors, latency, the
//! unicycle's turning point and the acceleration lag, against the body the
//! robot has.
//!
//! # The claim
//!
//! Once any of these is in the plan, no controller can keep the *true*
//! distance at `D_s`: a robot whose estimate of its neighbour is 2 delta too
//! far lets the pair close to `D_s - 2 delta`. What the certificate claims
//! instead is that the true distance of every row never drops below its
//! *floor*, the distance at which the bodies touch: `r_i + r_j` between the
//! controlled points of two single integrators with bodies, `r_i + r_j +
//! l_i + l_j` between two look-ahead points (the bodies are `l` behind
//! them), `r + l` from a wall; without a body the floor is `D_s` itself and
//! nothing is left for errors. The *margin* of a row is `m = D - floor`.
//!
//! # Derivation (docs/reference.md, "Robots as deployed", states it too)
//!
//! Fix a row with true offset `dp` (norm `n`, `h = n - D`), the estimate
//! `dp^ = dp + eps` the controller used, with `||eps|| <= E`, and the period
//! `[0, dt]` during which its input acts.
//!
//! 1. *The error bound E.* Each position the controller uses is off by at
//!    most `delta` (the plan's `position_error`) and was measured `L` (the
//!    latency) before the input acts, during which the robot moved at most
//!    `L S` (`S = sqrt 2 alpha`, its largest speed). So `E = delta + L S_i`
//!    for a static object, `2 delta + L (S_i + S_j)` for a neighbour or an
//!    obstacle. Hence `h^ <= h + E`.
//! 2. *The closing speed.* The rows bound the closing speed along the
//!    estimated direction: `e^T (w - u) <= gamma h^3 <= gamma (h + E)^3`
//!    (the cube is increasing, for either sign of `h^`). Along the true
//!    direction `e`, `|(e - e^)^T (w - u)| <= ||e - e^|| s` with `s` the
//!    largest relative speed (the box's closing speed of the ideal claim),
//!    and `||e - e^|| <= q(n) = 2 sin(phi / 2)`, `sin phi = E / n` (the disc of
//!    radius E around dp is seen from the origin under the angle `phi`; `q =
//!    2` when `E >= n`). The box alone bounds it by `s`. So the true closing
//!    speed is at most `c(h) = min(s, gamma (h + E)^3 + q(h + D) s)`.
//! 3. *The deviation.* The displacement of a period differs from `dt u` by
//!    at most `dev`: `||u||^2 dt^2 / (2 l)` for a unicycle's look-ahead point
//!    (`kinematics::arc_deviation`), and `(2 S - a dt)^+ dt` with an
//!    acceleration limit `a` (the applied velocity starts from the previous
//!    one, up to `2 S` away, and moves towards the input by at most `a dt`,
//!    once for the period); summed over both robots of a pair. A limit with
//!    `a dt >= 2 S` adds nothing: the robot is then as the ideal one.
//! 4. *The step.* As in the ideal claim (`smt::obligations::step_safe`), the
//!    distance lies above its tangent, so at every instant `tau` of the
//!    period `h(tau) >= h - tau c(h) - dev(tau)`, whose smallest value is at
//!    `tau = 0` or `tau = dt` (`dev` grows at most linearly).
//! 5. *Invariance.* The set `h >= -m` is kept by every period iff
//!    `F(h) = h + m - dev - dt c(h) >= 0` for every `h >= -m`; for `h >= H =
//!    dt s + dev - m` it holds since `c <= s`. `F` is checked on `[-m, H]` by
//!    branch and bound: on `[a, b]`, `F >= a + m - dev - dt min(s, gamma (b +
//!    E)^3 + q(a + D) s)` (`q` decreases with `n`, the cube increases), and an
//!    interval is split until that bound is positive or `F` itself is
//!    negative at a point. Rows with `E = dev = 0` are the ideal claim:
//!    `gamma dt^3 s^2 <= 1`, exact.
//! 6. *Infeasible QPs.* With estimate errors a state in the set may have
//!    `h^ < 0`, where the rows demand separation, and inconsistent estimates
//!    can make a QP infeasible (a robot seen too close on two sides): the
//!    closed loop meets such QPs, and no proof rules them out. The plan's
//!    `stop` fallback is then part of the claim: a stopped robot closes
//!    nothing (and deviates by nothing), so a static row keeps `h`, and of a
//!    pair at least one robot's row still separates, with its share
//!    `alpha_j / (alpha_i + alpha_j)` of `gamma h^3`: below `h + E < 0` the
//!    cube counts only with the smaller share in decentralized mode (a
//!    centralized QP stops all robots at once). An obstacle does not stop
//!    with the robot: its case adds the stopped robot's closing speed, the
//!    obstacle's own. With the `least_violation` fallback an infeasible QP's
//!    input obeys no row, so a non-ideal case is not decided.
//! 7. *Beyond the sensing radius.* A robot or obstacle the robot does not
//!    sense has `n^ > R`, so `n > R - E`, and one period later it is at least
//!    `R - E - dt s - dev` away; with an acceleration limit both must then
//!    still brake from full speed, `S_i^2 / (2 a_i) + S_j^2 / (2 a_j)`. The
//!    case holds iff what is left is at least the floor.
//!
//! The smallest margin `m*` with which 5 holds (bisection, then proved
//! at that value) is the *dip*: the true distance never drops below `D -
//! m*`. The claim holds iff `m* <= m` for every row.
//!
//! # Refutation
//!
//! The bound of 2 takes the worst radial and angular error at once, so its
//! failure is not a counterexample. [`search`] looks for a real one: a true
//! offset at or above the floor that the controller takes as safe (`h^ >=
//! 0`; with a constant error the controller acts as the ideal one on the
//! shifted configuration, so it may reach any such state), an error within
//! E, inputs that satisfy the rows on the estimate and the boxes and close
//! the true distance the most, the unicycle's heading, and the period
//! replayed on substeps with the true distance. `recheck` replays it with
//! its own code. A failure of the bound that the search does not realize is
//! inconclusive, as is anything that rests on the acceleration lag (3: the
//! previous input is not bounded by the previous rows in this argument).

use crate::geom::Vec2;
use crate::plan::{ControllerMode, RobotModel, SpeedNorm};

use super::kinematics::{self, Pose};

/// What a team's `step-safe` claim is about, as deployed.
#[derive(Clone, Debug, PartialEq)]
pub struct Deployment {
    pub safety_distance: f64,
    pub gamma: f64,
    pub dt: f64,
    pub mode: ControllerMode,
    pub sensing_radius: Option<f64>,
    /// The team's speed box.
    pub alpha: f64,
    pub model: RobotModel,
    pub position_error: f64,
    pub latency: f64,
    pub fallback: crate::plan::Fallback,
    /// The robots that can be neighbours: speed box and model, without repeats.
    pub neighbours: Vec<(f64, RobotModel)>,
    /// The dynamic obstacles the query keeps: name, speed bound, norm.
    pub obstacles: Vec<(String, f64, SpeedNorm)>,
}

impl Deployment {
    /// True when every term of the derivation is zero for the team and its
    /// neighbours: the ideal claim (z3's script) is the whole claim.
    pub fn is_ideal(&self) -> bool {
        self.position_error == 0.0 && self.latency == 0.0 && self.model.is_ideal() && self.neighbours.iter().all(|(_, m)| m.is_ideal())
    }
}

/// What a row case is.
#[derive(Clone, Debug, PartialEq)]
pub enum CaseKind {
    /// Walls, region edges and discs.
    Static,
    /// A robot neighbour with box `alpha_j`.
    Pair { alpha_j: f64 },
    /// A dynamic obstacle.
    Obstacle { name: String, beta: f64 },
    /// A robot or obstacle beyond the sensing radius.
    Unsensed { what: String, radius: f64 },
}

/// One row case with the numbers of the derivation.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    pub kind: CaseKind,
    /// `D`: the row's distance.
    pub distance: f64,
    /// The true distance that must be kept.
    pub floor: f64,
    /// `E`: the bound on the offset's estimate error when the input acts.
    pub error: f64,
    /// The period's displacement deviation, and whether it rests on an acceleration lag.
    pub deviation: f64,
    pub lag: bool,
    /// `s`: the largest closing (relative) speed.
    pub closing: f64,
    /// The largest separation a single row can demand in the box.
    pub cap: f64,
    /// Step 6: the share of `gamma h^3` that still separates when one robot
    /// of the pair has stopped (1 for one robot or a joint QP), and the
    /// closing speed of what moves on towards a stopped robot (an obstacle).
    pub share_min: f64,
    pub stop_closing: f64,
    /// The plan's fallback is `stop` (step 6).
    pub stops: bool,
    /// Unsensed cases with acceleration limits: what both close while braking.
    pub braking: f64,
    /// Robot i's box and the partner's (a neighbour's box, an obstacle's bound, 0).
    pub alpha: f64,
    pub partner: f64,
    pub partner_norm: SpeedNorm,
    /// The models of robot i and of a robot partner (pairs).
    pub model: RobotModel,
    pub partner_model: Option<RobotModel>,
    pub centralized: bool,
}

impl Case {
    pub fn margin(&self) -> f64 {
        self.distance - self.floor
    }

    /// The case in words.
    pub fn describe(&self) -> String {
        match &self.kind {
            CaseKind::Static => "walls, region edges and discs".into(),
            CaseKind::Pair { alpha_j } => format!("robot neighbours with alpha_j = {alpha_j}"),
            CaseKind::Obstacle { name, beta } => format!("obstacle '{name}' (beta = {beta})"),
            CaseKind::Unsensed { what, radius } => format!("{what} just beyond the sensing radius {radius}"),
        }
    }
}

/// The largest speed of a point in the box `alpha`.
pub fn point_speed(alpha: f64) -> f64 {
    std::f64::consts::SQRT_2 * alpha
}

/// How far a robot's body reaches from its controlled point towards an
/// object: `r + l` (`None`: no body stated).
pub fn reach(model: &RobotModel) -> Option<f64> {
    let l = model.unicycle().map_or(0.0, |u| u.projection_distance);
    model.body_radius.map(|r| r + l)
}

/// The per-period deviation of a robot's displacement from `dt u` (step 3),
/// and whether it includes an acceleration lag.
pub fn deviation(model: &RobotModel, alpha: f64, dt: f64) -> (f64, bool) {
    let s = point_speed(alpha);
    let arc = model.unicycle().map_or(0.0, |u| kinematics::arc_deviation(s, u.projection_distance, dt));
    match model.max_acceleration {
        Some(a) => {
            let lag = acceleration_lag(s, a, dt);
            (arc + lag, lag > 0.0)
        }
        None => (arc, false),
    }
}

/// What an acceleration limit `a` adds to a period's displacement error
/// for a robot of largest speed `s`: the applied velocity moves from the
/// previous one towards the input by at most `a dt`, and the two differ
/// by at most `2 s`, so it misses the input by at most `(2 s - a dt)^+`
/// for the whole period. Zero when the limit can reverse the input in one
/// period.
pub fn acceleration_lag(s: f64, a: f64, dt: f64) -> f64 {
    (2.0 * s - a * dt).max(0.0) * dt
}

fn arc_only(model: &RobotModel, alpha: f64, dt: f64) -> f64 {
    model.unicycle().map_or(0.0, |u| kinematics::arc_deviation(point_speed(alpha), u.projection_distance, dt))
}

fn braking(model: &RobotModel, alpha: f64) -> f64 {
    model.max_acceleration.map_or(0.0, |a| point_speed(alpha).powi(2) / (2.0 * a))
}

/// The row cases of a deployment, in the ideal claim's order.
pub fn cases(d: &Deployment) -> Vec<Case> {
    let cases = CaseMaker::new(d);
    let mut out = vec![cases.static_rows()];
    for (alpha_j, m) in &d.neighbours {
        out.push(cases.pair(*alpha_j, m, CaseKind::Pair { alpha_j: *alpha_j }));
    }
    for (name, beta, norm) in &d.obstacles {
        out.push(cases.obstacle(*beta, *norm, CaseKind::Obstacle { name: name.clone(), beta: *beta }));
    }
    if let (Some(r), false) = (d.sensing_radius, cases.centralized) {
        let dt = d.dt;
        // One case per neighbour: a slower one may have a larger body, a
        // shorter look-ahead or a longer braking distance.
        for (alpha_j, m) in &d.neighbours {
            let mut c = cases.pair(*alpha_j, m, CaseKind::Unsensed { what: format!("a robot with alpha_j = {alpha_j}"), radius: r });
            c.braking = braking(&d.model, d.alpha) + braking(m, *alpha_j);
            // Applied inputs stay in the boxes (a lag only mixes boxed
            // inputs), so an unsensed pair closes at most s; braking counts the rest.
            c.deviation = arc_only(&d.model, d.alpha, dt) + arc_only(m, *alpha_j, dt);
            c.lag = false;
            out.push(c);
        }
        for (name, beta, norm) in &d.obstacles {
            let mut c = cases.obstacle(*beta, *norm, CaseKind::Unsensed { what: format!("obstacle '{name}'"), radius: r });
            c.braking = braking(&d.model, d.alpha);
            c.deviation = arc_only(&d.model, d.alpha, dt);
            c.lag = false;
            out.push(c);
        }
    }
    out
}

/// Builds the row cases of one deployment from the terms its robot
/// contributes to every case.
struct CaseMaker<'d> {
    d: &'d Deployment,
    /// The robot's largest speed.
    si: f64,
    /// The robot's deviation and whether it includes a lag.
    dev_i: f64,
    lag_i: bool,
    /// The robot's reach (body and look-ahead), if it has a body.
    own: Option<f64>,
    centralized: bool,
}

impl<'d> CaseMaker<'d> {
    /// The robot's own terms in deployment `d`.
    fn new(d: &'d Deployment) -> Self {
        let (dev_i, lag_i) = deviation(&d.model, d.alpha, d.dt);
        CaseMaker { d, si: point_speed(d.alpha), dev_i, lag_i, own: reach(&d.model), centralized: d.mode == ControllerMode::Centralized }
    }

    /// A case of `kind` with the robot's own terms only.
    fn base(&self, kind: CaseKind) -> Case {
        let d = self.d;
        let ds = d.safety_distance;
        Case {
            kind,
            distance: ds,
            floor: ds,
            error: 0.0,
            deviation: self.dev_i,
            lag: self.lag_i,
            closing: 0.0,
            cap: d.alpha,
            share_min: 1.0,
            stop_closing: 0.0,
            stops: d.fallback == crate::plan::Fallback::Stop,
            braking: 0.0,
            alpha: d.alpha,
            partner: 0.0,
            partner_norm: SpeedNorm::Linf,
            model: d.model.clone(),
            partner_model: None,
            centralized: self.centralized,
        }
    }

    /// The case of the static rows: walls, region edges and discs.
    fn static_rows(&self) -> Case {
        let d = self.d;
        let ds = d.safety_distance;
        let mut st = self.base(CaseKind::Static);
        st.floor = self.own.map_or(ds, |r| r.min(ds));
        st.error = d.position_error + d.latency * self.si;
        st.closing = crate::plan::closing_speed(d.alpha, 0.0, SpeedNorm::Linf);
        st
    }

    /// A case of `kind` against a robot with speed box `alpha_j` and model `m`.
    fn pair(&self, alpha_j: f64, m: &RobotModel, kind: CaseKind) -> Case {
        let d = self.d;
        let ds = d.safety_distance;
        let mut c = self.base(kind);
        let (dev_j, lag_j) = deviation(m, alpha_j, d.dt);
        c.deviation = self.dev_i + dev_j;
        c.lag = self.lag_i || lag_j;
        c.floor = match (self.own, reach(m)) {
            (Some(a), Some(b)) => (a + b).min(ds),
            _ => ds,
        };
        c.error = 2.0 * d.position_error + d.latency * (self.si + point_speed(alpha_j));
        c.closing = crate::plan::closing_speed(d.alpha, alpha_j, SpeedNorm::Linf);
        c.cap = d.alpha + alpha_j;
        if !self.centralized {
            c.share_min = d.alpha.min(alpha_j) / (d.alpha + alpha_j);
        }
        c.partner = alpha_j;
        c.partner_model = Some(m.clone());
        c
    }

    /// A case of `kind` against an obstacle with speed bound `beta` in
    /// `norm`. An obstacle is taken to have the robots' own body (the plan
    /// keeps the same D_s from it as from a robot).
    fn obstacle(&self, beta: f64, norm: SpeedNorm, kind: CaseKind) -> Case {
        let d = self.d;
        let ds = d.safety_distance;
        let mut c = self.base(kind);
        let sw = match norm {
            SpeedNorm::L2 => beta,
            SpeedNorm::Linf => point_speed(beta),
        };
        c.floor = match (self.own, d.model.body_radius) {
            (Some(a), Some(r)) => (a + r).min(ds),
            _ => ds,
        };
        c.error = 2.0 * d.position_error + d.latency * (self.si + sw);
        c.closing = crate::plan::closing_speed(d.alpha, beta, norm);
        c.cap = d.alpha - beta;
        c.stop_closing = crate::plan::closing_speed(0.0, beta, norm);
        c.partner = beta;
        c.partner_norm = norm;
        c
    }
}

/// `||e - e^||`'s bound at true distance `n` with error `e_bound` (step 2).
pub fn direction_error(n: f64, e_bound: f64) -> f64 {
    if e_bound <= 0.0 {
        return 0.0;
    }
    if n <= e_bound {
        return 2.0;
    }
    let phi = (e_bound / n).asin();
    2.0 * (phi / 2.0).sin()
}

/// The rows' bound on the estimated closing speed at `h` (steps 2 and 6):
/// `gamma (h + E)^3`, with only the smaller share where it separates.
/// Increasing in `h`.
fn cube(c: &Case, gamma: f64, h: f64) -> f64 {
    let x = gamma * (h + c.error).powi(3);
    if x < 0.0 {
        c.share_min * x
    } else {
        x
    }
}

/// The bound on the true closing speed at `h` (steps 2 and 6).
fn closing_bound(c: &Case, gamma: f64, h: f64) -> f64 {
    c.closing.min(cube(c, gamma, h) + direction_error(h + c.distance, c.error) * c.closing)
}

/// `F(h)` of step 5 for margin `m`.
pub fn f_value(c: &Case, gamma: f64, dt: f64, m: f64, h: f64) -> f64 {
    h + m - c.deviation - dt * closing_bound(c, gamma, h)
}

/// The outcome of the branch and bound.
#[derive(Clone, Debug, PartialEq)]
pub enum Bound {
    Holds,
    /// F is negative at this h.
    Fails {
        h: f64,
    },
    /// Neither shown within the interval budget.
    Undecided,
}

const INTERVALS: usize = 200_000;

/// Steps 5 and 6 for a sensed case at margin `m`.
pub fn invariant(c: &Case, gamma: f64, dt: f64, m: f64) -> Bound {
    if matches!(c.kind, CaseKind::Unsensed { .. }) {
        return if unsensed_left(c, dt) >= c.distance - m { Bound::Holds } else { Bound::Fails { h: -m } };
    }
    if c.error == 0.0 && c.deviation == 0.0 {
        // The ideal claim: gamma dt^3 s^2 <= 1, exact (smt::obligations::step_safe).
        return if gamma * dt.powi(3) * c.closing * c.closing <= 1.0 { Bound::Holds } else { Bound::Fails { h: dt * c.closing } };
    }
    // A robot stopped by its fallback keeps h against a wall or a stopped
    // neighbour, but not against an obstacle, which moves on (step 6).
    // An acceleration lag also moves a robot its fallback stops (step 3),
    // so the stop branch gives no pull-back: nothing rests on it here.
    if m < 0.0 || c.stop_closing > 0.0 || c.lag {
        return Bound::Fails { h: -m };
    }
    let top = dt * c.closing + c.deviation - m;
    if top <= -m {
        return Bound::Holds;
    }
    let tol = 1e-12 * (1.0 + c.distance);
    let mut stack = vec![(-m, top)];
    let mut used = 0;
    while let Some((a, b)) = stack.pop() {
        used += 1;
        if used > INTERVALS {
            return Bound::Undecided;
        }
        let upper = c.closing.min(cube(c, gamma, b) + direction_error(a + c.distance, c.error) * c.closing);
        if a + m - c.deviation - dt * upper > tol {
            continue;
        }
        for h in [a, (a + b) / 2.0, b] {
            if f_value(c, gamma, dt, m, h) < 0.0 {
                return Bound::Fails { h };
            }
        }
        if b - a < 1e-12 {
            return Bound::Undecided;
        }
        let mid = (a + b) / 2.0;
        stack.push((mid, b));
        stack.push((a, mid));
    }
    Bound::Holds
}

/// What is left of an unsensed pair's distance after the period and braking (step 7).
pub fn unsensed_left(c: &Case, dt: f64) -> f64 {
    match c.kind {
        CaseKind::Unsensed { radius, .. } => radius - c.error - dt * c.closing - c.deviation - c.braking,
        _ => f64::INFINITY,
    }
}

/// The case's verdict.
#[derive(Clone, Debug, PartialEq)]
pub enum CaseVerdict {
    /// The true distance never drops below `distance - dip`.
    Holds {
        dip: f64,
    },
    Broken(Box<Counterexample>),
    Undecided(String),
}

/// The smallest margin with which the case holds (step 5, proved at that
/// value), if it is at most the case's margin.
pub fn dip(c: &Case, gamma: f64, dt: f64) -> Option<f64> {
    let m = c.margin();
    if !settles(c) || invariant(c, gamma, dt, m) != Bound::Holds {
        return None;
    }
    if matches!(c.kind, CaseKind::Unsensed { .. }) {
        return Some((c.distance - unsensed_left(c, dt)).max(0.0));
    }
    if c.error == 0.0 && c.deviation == 0.0 {
        return Some(0.0);
    }
    let (mut lo, mut hi) = (0.0, m);
    for _ in 0..40 {
        let mid = (lo + hi) / 2.0;
        if invariant(c, gamma, dt, mid) == Bound::Holds {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    (invariant(c, gamma, dt, hi) == Bound::Holds).then_some(hi)
}

/// False for a non-ideal sensed case under the `least_violation` fallback (step 6).
fn settles(c: &Case) -> bool {
    c.stops || matches!(c.kind, CaseKind::Unsensed { .. }) || (c.error == 0.0 && c.deviation == 0.0)
}

/// Decides one case: a proof, else a realized counterexample, else undecided.
pub fn decide(c: &Case, gamma: f64, dt: f64) -> CaseVerdict {
    if let Some(d) = dip(c, gamma, dt) {
        return CaseVerdict::Holds { dip: d };
    }
    match search(c, gamma, dt) {
        Some(x) => CaseVerdict::Broken(Box::new(x)),
        None if !settles(c) => CaseVerdict::Undecided(
            "with the least_violation fallback an infeasible QP's input obeys no row, and estimate errors make infeasible QPs \
             reachable (step 6): use the stop fallback"
                .into(),
        ),
        None if c.stop_closing > 0.0 => CaseVerdict::Undecided(format!(
            "estimate errors make infeasible QPs reachable, and the obstacle moves on (at a closing speed up to {} m/s) towards a \
             robot its stop fallback holds still (step 6)",
            c.stop_closing
        )),
        None => {
            let why = match invariant(c, gamma, dt, c.margin()) {
                Bound::Undecided => "the branch and bound did not settle the bound within its interval budget".to_string(),
                _ if c.lag => "the one-period bound with the acceleration lag (the previous input kept for up to a period) \
                                does not hold, and this argument does not bound the previous input by the previous rows"
                    .to_string(),
                Bound::Fails { h } => format!(
                    "the bound of the derivation (worst radial and angular error at once) fails at h = {h:.6} m, and no \
                     period from a state the controller takes as safe realized it"
                ),
                Bound::Holds => "the branch and bound holds at the margin but not at its own dip".to_string(),
            };
            CaseVerdict::Undecided(why)
        }
    }
}

/// A period that takes a true distance below its floor (see the module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct Counterexample {
    pub case: String,
    /// The true offset `p_i - p_j` at the start of the period.
    pub offset: Vec2,
    /// The error of the offset the controller used (`||.|| <= error`).
    pub estimate_error: Vec2,
    pub error_bound: f64,
    /// Robot i's input and the partner's velocity (0 for a static object).
    pub input: Vec2,
    pub partner_velocity: Vec2,
    /// Unicycle headings at the start of the period (robot i, a robot partner).
    pub heading: Option<f64>,
    pub partner_heading: Option<f64>,
    /// The smallest true distance over the period's substeps, and the floor.
    pub min_distance: f64,
    pub floor: f64,
    pub distance: f64,
    /// For an unsensed pair: what braking from full speed adds (0 otherwise).
    pub braking: f64,
}

/// Substeps of a replayed period.
pub const SUBSTEPS: usize = 64;

/// The input in the box `alpha` that maximizes `g^T u` subject to `a^T u <= b`
/// (a 2-variable LP: the best vertex of the box or of the row's chord).
pub fn best_input(g: Vec2, a: Vec2, b: f64, alpha: f64) -> Option<Vec2> {
    let mut cands: Vec<Vec2> = Vec::new();
    for sx in [-1.0, 1.0] {
        for sy in [-1.0, 1.0] {
            cands.push(Vec2::new(sx * alpha, sy * alpha));
        }
    }
    for s in [-alpha, alpha] {
        if a.y.abs() > 1e-15 {
            cands.push(Vec2::new(s, (b - a.x * s) / a.y));
        }
        if a.x.abs() > 1e-15 {
            cands.push(Vec2::new((b - a.y * s) / a.x, s));
        }
    }
    cands
        .into_iter()
        .filter(|u| u.x.abs() <= alpha * (1.0 + 1e-12) && u.y.abs() <= alpha * (1.0 + 1e-12) && a.dot(u) <= b + 1e-12 * (1.0 + b.abs()))
        .map(|u| Vec2::new(u.x.clamp(-alpha, alpha), u.y.clamp(-alpha, alpha)))
        .filter(|u| a.dot(u) <= b + 1e-12 * (1.0 + b.abs()))
        .max_by(|u, v| g.dot(u).total_cmp(&g.dot(v)))
}

/// The displacement of a controlled point over the period on `SUBSTEPS`
/// substeps: positions at each substep end, relative to the start.
pub fn path(model: &RobotModel, heading: f64, u: Vec2, dt: f64) -> Vec<Vec2> {
    let h = dt / SUBSTEPS as f64;
    match model.unicycle() {
        None => (1..=SUBSTEPS).map(|k| u * (h * k as f64)).collect(),
        Some(uni) => {
            let l = uni.projection_distance;
            let start = Pose::from_point(Vec2::zeros(), heading, l);
            let (v, w) = kinematics::commands(u, heading, l);
            let k = kinematics::limit_scale(v, w, &uni.limits);
            (1..=SUBSTEPS).map(|s| kinematics::advance(start, v * k, w * k, h * s as f64).point(l)).collect()
        }
    }
}

/// The realized counterexample search of a case (module doc, "Refutation").
pub fn search(c: &Case, gamma: f64, dt: f64) -> Option<Counterexample> {
    if let CaseKind::Unsensed { radius, .. } = c.kind {
        return unsensed_counterexample(c, radius, dt);
    }
    // With an acceleration lag the previous velocity is not the input: a
    // replayed period would assume what the limit may forbid.
    if c.lag {
        return None;
    }
    // Against a wall face the estimated offset stays its normal: only the
    // error along it counts, and the distance is the line's.
    let wall = c.kind == CaseKind::Static;
    let m = c.margin();
    let top = (dt * c.closing + c.deviation).max(0.0);
    let headings: Vec<f64> = if c.model.unicycle().is_some() || c.partner_model.as_ref().is_some_and(|p| p.unicycle().is_some()) {
        (0..16).map(|k| k as f64 * std::f64::consts::TAU / 16.0).collect()
    } else {
        vec![0.0]
    };
    let mut best: Option<Counterexample> = None;
    for k in 0..=160 {
        let h = -m + (top + m) * k as f64 / 160.0;
        let n = h + c.distance;
        if n <= 0.0 {
            continue;
        }
        for dir in [std::f64::consts::FRAC_PI_4, 0.0, std::f64::consts::FRAC_PI_8] {
            let e = Vec2::new(dir.cos(), dir.sin());
            let t = Vec2::new(-e.y, e.x);
            let dp = e * n;
            for scale in [1.0, 0.5] {
                for j in (0..48).filter(|j| !wall || j % 24 == 0) {
                    let psi = j as f64 * std::f64::consts::TAU / 48.0;
                    let eps = (e * psi.cos() + t * psi.sin()) * (c.error * scale);
                    let est = dp + eps;
                    let nh = est.norm();
                    let hh = nh - c.distance;
                    if hh < 0.0 || nh <= 0.0 {
                        continue;
                    }
                    let Some((u, w)) = inputs(c, gamma, e, est, hh) else { continue };
                    for &th in &headings {
                        let mine = path(&c.model, th, u, dt);
                        let theirs: Vec<Vec2> = match &c.partner_model {
                            Some(pm) => path(pm, th + std::f64::consts::PI, w, dt),
                            None => (1..=SUBSTEPS).map(|s| w * (dt * s as f64 / SUBSTEPS as f64)).collect(),
                        };
                        let distance = |a: &Vec2, b: &Vec2| if wall { n + e.dot(&(a - b)) } else { (dp + a - b).norm() };
                        let min = mine.iter().zip(&theirs).map(|(a, b)| distance(a, b)).fold(n, f64::min);
                        if min < c.floor - 1e-9 && best.as_ref().is_none_or(|b| min < b.min_distance) {
                            let uni = |m: &RobotModel| m.unicycle().map(|_| th);
                            best = Some(Counterexample {
                                case: c.describe(),
                                offset: dp,
                                estimate_error: eps,
                                error_bound: c.error,
                                input: u,
                                partner_velocity: w,
                                heading: uni(&c.model),
                                partner_heading: c.partner_model.as_ref().and_then(|p| p.unicycle().map(|_| th + std::f64::consts::PI)),
                                min_distance: min,
                                floor: c.floor,
                                distance: c.distance,
                                braking: 0.0,
                            });
                        }
                    }
                }
            }
        }
        if best.is_some() {
            break;
        }
    }
    best
}

/// Robot i's input and the partner's velocity that close the true distance
/// the most (along `e`) under the rows on the estimate `est` (`hh` its h).
fn inputs(c: &Case, gamma: f64, e: Vec2, est: Vec2, hh: f64) -> Option<(Vec2, Vec2)> {
    let b = gamma * hh.powi(3) * est.norm();
    match &c.kind {
        CaseKind::Static => best_input(-e, -est, b, c.alpha).map(|u| (u, Vec2::zeros())),
        CaseKind::Pair { alpha_j } => {
            if c.centralized {
                // The joint row bounds the relative velocity; split it over both boxes.
                let r = best_input(-e, -est, b, c.alpha + alpha_j)?;
                let k = c.alpha / (c.alpha + alpha_j);
                Some((r * k, -r * (1.0 - k)))
            } else {
                let share_i = c.alpha / (c.alpha + alpha_j);
                let u = best_input(-e, -est, share_i * b, c.alpha)?;
                let w = best_input(e, est, (1.0 - share_i) * b, *alpha_j)?;
                Some((u, w))
            }
        }
        CaseKind::Obstacle { beta, .. } => {
            let (w, dual) = match c.partner_norm {
                SpeedNorm::L2 => (e * *beta, est.norm()),
                SpeedNorm::Linf => (Vec2::new(e.x.signum(), e.y.signum()) * *beta, est.x.abs() + est.y.abs()),
            };
            best_input(-e, -est, b - beta * dual, c.alpha).map(|u| (u, w))
        }
        CaseKind::Unsensed { .. } => None,
    }
}

fn unsensed_counterexample(c: &Case, radius: f64, dt: f64) -> Option<Counterexample> {
    let e = Vec2::new(1.0, 1.0) / std::f64::consts::SQRT_2;
    let n = radius - c.error + 1e-9;
    let dp = e * n;
    let u = -Vec2::new(c.alpha, c.alpha);
    let w = match c.partner_norm {
        SpeedNorm::L2 if c.partner_model.is_none() => e * c.partner,
        _ => Vec2::new(c.partner, c.partner),
    };
    // Straight motion only: the unicycles' arcs are not replayed here.
    if c.model.unicycle().is_some() || c.partner_model.as_ref().is_some_and(|p| p.unicycle().is_some()) {
        return None;
    }
    let end = (dp + (u - w) * dt).norm();
    // What they close while braking in the closed loop's periods (less than
    // the continuous S^2 / (2 a) the claim uses).
    let stepped = |alpha: f64, m: &RobotModel| m.max_acceleration.map_or(0.0, |a| stepped_braking(point_speed(alpha), a, dt));
    let braking = stepped(c.alpha, &c.model) + c.partner_model.as_ref().map_or(0.0, |m| stepped(c.partner, m));
    let min = end - braking;
    (min < c.floor - 1e-9).then(|| Counterexample {
        case: c.describe(),
        offset: dp,
        estimate_error: e * c.error,
        error_bound: c.error,
        input: u,
        partner_velocity: w,
        heading: None,
        partner_heading: None,
        min_distance: min,
        floor: c.floor,
        distance: c.distance,
        braking,
    })
}

/// The distance a robot covers braking from `speed` at `a`, its velocity
/// lowered by `a dt` at the start of each period: `sum_k max(speed - k a
/// dt, 0) dt`.
pub fn stepped_braking(speed: f64, a: f64, dt: f64) -> f64 {
    let step = a * dt;
    let k = (speed / step).floor();
    (dt * (k * speed - step * k * (k + 1.0) / 2.0)).max(0.0)
}

/// Every case of the deployment with its verdict, in order.
pub fn decide_all(d: &Deployment) -> Vec<(Case, CaseVerdict)> {
    cases(d)
        .into_iter()
        .map(|c| {
            let v = decide(&c, d.gamma, d.dt);
            (c, v)
        })
        .collect()
}

/// True when every case holds.
pub fn holds(d: &Deployment) -> bool {
    cases(d).iter().all(|c| dip(c, d.gamma, d.dt).is_some())
}

/// The claim with one parameter of the deployment set to `v` (`set` writes it into a copy).
fn holds_with(d: &Deployment, set: &dyn Fn(&mut Deployment, f64), v: f64) -> bool {
    let mut x = d.clone();
    set(&mut x, v);
    holds(&x)
}

/// Bisection between a value `good` at which the claim holds and one `bad`
/// at which it does not: the last value found to hold.
fn bisect(d: &Deployment, set: &dyn Fn(&mut Deployment, f64), mut good: f64, mut bad: f64) -> f64 {
    for _ in 0..40 {
        let mid = (good + bad) / 2.0;
        if holds_with(d, set, mid) {
            good = mid;
        } else {
            bad = mid;
        }
    }
    good
}

/// The largest value of a parameter in `[0, hi]` with which the claim holds
/// (`set` writes it into a copy of the deployment), by bisection, the
/// result proved on the way; `None` when it does not hold at 0.
pub fn largest(d: &Deployment, hi: f64, set: &dyn Fn(&mut Deployment, f64)) -> Option<f64> {
    if !holds_with(d, set, 0.0) {
        return None;
    }
    Some(if holds_with(d, set, hi) { hi } else { bisect(d, set, 0.0, hi) })
}

/// The smallest value in `[lo, hi]` with which the claim holds, by bisection
/// (`None`: not even at `hi`).
pub fn smallest(d: &Deployment, lo: f64, hi: f64, set: &dyn Fn(&mut Deployment, f64)) -> Option<f64> {
    if !holds_with(d, set, hi) {
        return None;
    }
    Some(if holds_with(d, set, lo) { lo } else { bisect(d, set, hi, lo) })
}
