//! `step-safe`: the robots do not run the continuous-time controller the
//! other obligations are about. Each robot applies one input, held constant
//! for the control period `dt`; the claim is that one such period, with any
//! input satisfying the deployed rows and the speed box, keeps every barrier
//! `h >= 0` at every instant of the period, for every row kind the
//! controller builds.
//!
//! # Derivation
//!
//! Fix one row, with `dp = p_i - p_j` the offset from the object j to robot
//! i, `n = ||dp||`, `e = dp / n`, `h = n - D` (D is `D_s`, or `r + D_s` for a
//! disc) and `w` the velocity of the object (0 for walls, discs and region
//! edges, `u_j` for a robot, any `v` with `||v|| <= beta` for an obstacle).
//! Over the period, at time `tau` in `[0, dt]`:
//!
//! 1. *A lower bound on the barrier.* For a point object,
//!    `||dp + tau (u_i - w)|| >= e^T (dp + tau (u_i - w)) = n + tau e^T (u_i - w)`
//!    (projection onto `e`). For a wall or region edge the distance to the
//!    segment is convex with gradient `e` (its closest point is `p_i - dp`),
//!    so it lies above its tangent: the same bound. An obstacle that changes
//!    its velocity inside the period has moved by a vector of norm at most
//!    `tau beta` in its norm, so `e^T` of its displacement is at most
//!    `tau beta ||e||_*` (the dual norm: 1 for `l2`, `||e||_1` for `linf`)
//!    whatever it did. Hence `h(tau) >= h - tau c` with `c = e^T (w - u_i)`
//!    the closing speed along `e`. The bound is linear in `tau`, so
//!    `h(dt) >= 0` together with `h(0) >= 0` gives `h >= 0` on the whole
//!    period: no robot passes through an object between two samples.
//! 2. *What the rows allow.* Divided by `n > 0`, every deployed row bounds the
//!    closing speed: a static row `-dp^T u_i <= gamma h^3 n` gives
//!    `c <= gamma h^3`; a robot pair's decentralized rows (7)/(8) give robot i
//!    at most `alpha_i/(alpha_i+alpha_j) gamma h^3` and robot j the rest, and
//!    the centralized row (6) bounds the sum, so `c <= gamma h^3` either way;
//!    an obstacle row `-dp^T u_i <= gamma h^3 n - beta ||dp||_*` leaves
//!    `c <= gamma h^3` for every admissible `v`. The speed boxes bound it
//!    too: `c <= s_e`, with `s_e = ||e||_1 (alpha_i + alpha_j)` for a pair,
//!    `||e||_1 alpha_i` for a static object, `||e||_1 alpha_i + beta ||e||_*`
//!    for an obstacle; its largest value `s` is on a diagonal
//!    (`||e||_1 = sqrt 2`).
//! 3. *The condition.* So `h(dt) >= h - dt min(gamma h^3, s)`, and this is
//!    attained: on a diagonal, with both moving straight at each other at the
//!    largest speed the rows and boxes allow, `c = min(gamma h^3, s)` exactly
//!    and the motion is radial, so the bound is the true distance. The
//!    period is safe for every `h >= 0` iff `h >= dt min(gamma h^3, s)`:
//!    for `h >= h* = (s / gamma)^(1/3)` this is `h >= dt s`, i.e.
//!    `gamma dt^3 s^2 <= 1`; for `h < h*` it is `gamma dt h^2 <= 1`, whose
//!    worst case `h -> h*` gives the same `gamma dt^3 s^2 <= 1`. The
//!    condition is necessary and sufficient row by row; its failure set is
//!    `1 / sqrt(gamma dt) < h < dt s`, which contains `h*`.
//! 4. *Sensing.* A decentralized robot with a sensing radius R has no row
//!    for a robot or obstacle beyond R; one period later the pair is at least
//!    `R - dt s` apart. So `R - dt s >= D` is needed too (the case "unsensed"
//!    below: any inputs in the boxes, `n > R`).
//!
//! # The script
//!
//! It does not assume the closed form: it states step 1's bound for each row
//! kind with its own variables (`<case>_ex`, `_ey` a unit direction in the
//! sector `0 <= e_y <= e_x`, which the square's symmetries allow; `_h`; the
//! robot's input `_ux`, `_uy` in its box; the partner's velocity `_wx`,
//! `_wy`), the deployed row, and the negation `h + dt e^T (u_i - w) < 0`; a
//! Bool per case names the one a model breaks. For an `l2` bound only
//! `e^T w` enters the negation, and a radial `w = w_r e` with `|w_r| <= beta`
//! takes every value the disc allows, so the script uses that form (exact;
//! with the disc itself z3's nlsat did not finish in 30 s on a one-obstacle
//! plan, with the radial form it answers in milliseconds). z3 decides it (unsat: every
//! period is safe). A `sat` model is checked by `model_check`, which rebuilds
//! the worst period of step 3 for that case (or of step 4) in the plan's
//! numbers and replays it with the true distance; only then is it a
//! refutation.

use crate::ids::BarrierClaim;
use crate::plan::{ControllerMode, DynamicObstacle, Robots, SpeedNorm};
use crate::smt::smtlib::{comment_text, real, script, symbol};
use crate::smt::{ProofObligation, Semantics, EXPECTED};

/// One row kind of the step-safety claim.
#[derive(Clone, Debug, PartialEq)]
pub enum StepRowKind {
    /// A wall, workspace boundary, region edge or disc (`w = 0`).
    Static,
    /// A robot neighbour whose speed box is `alpha_j`.
    Pair { alpha_j: f64, centralized: bool },
    /// A dynamic obstacle with its deployed row (the dual norm of its bound).
    Obstacle { name: String, beta: f64, norm: SpeedNorm },
    /// A robot or obstacle beyond the sensing radius: no row, only the boxes.
    Unsensed { what: String, speed: f64, norm: SpeedNorm, sensing_radius: f64 },
}

/// One case of the script: its variable prefix and row kind.
#[derive(Clone, Debug, PartialEq)]
pub struct StepCase {
    pub var: String,
    pub kind: StepRowKind,
}

/// What the claim depends on besides the robots' numbers.
#[derive(Clone, Debug, PartialEq)]
pub struct StepContext {
    pub dt: f64,
    pub mode: ControllerMode,
    pub sensing_radius: Option<f64>,
    /// alpha of the team's robots.
    pub alpha: f64,
    /// The speeds of the robots that can be neighbours (the team's own when
    /// it has two robots or more, and every other team's), without repeats.
    pub neighbour_speeds: Vec<f64>,
}

/// The closed-form limits of the claim in the plan's units (the
/// derivation's steps 3 and 4): `s` is the largest closing speed of a row
/// case (`plan::closing_speed`), so the rows allow one period of `dt` iff
/// `gamma dt^3 s^2 <= 1`: `dt <= (gamma s^2)^(-1/3)`, or for the plan's `dt`
/// `gamma <= 1 / (dt^3 s^2)`; a decentralized robot's sensing radius must be
/// at least `D_s + dt s_u`, with `s_u` the largest closing speed of a robot
/// or obstacle beyond it (no row, boxes only). With a sensing radius `R`,
/// the unsensed cases also bound `dt <= (R - D_s) / s_u`. They are reported
/// beside z3's verdict, which does not rest on them; a test compares the two.
#[derive(Clone, Debug, PartialEq)]
pub struct StepLimits {
    /// The largest closing speed of a row, and the case it comes from.
    pub closing_speed: f64,
    pub closing_case: String,
    /// The largest dt with which the claim holds (all cases, the unsensed ones included).
    pub dt_max: f64,
    /// The largest gamma with which the rows' cases hold at the plan's dt.
    pub gamma_max: f64,
    /// Decentralized, with some robot or obstacle to sense: the smallest
    /// sensing radius for the plan's speeds and dt.
    pub sensing_radius_min: Option<f64>,
}

/// The closing speed `s` of a case of the claim.
pub fn case_speed(kind: &StepRowKind, alpha: f64) -> f64 {
    match kind {
        StepRowKind::Static => crate::plan::closing_speed(alpha, 0.0, SpeedNorm::Linf),
        StepRowKind::Pair { alpha_j, .. } => crate::plan::closing_speed(alpha, *alpha_j, SpeedNorm::Linf),
        StepRowKind::Obstacle { beta, norm, .. } => crate::plan::closing_speed(alpha, *beta, *norm),
        StepRowKind::Unsensed { speed, norm, .. } => crate::plan::closing_speed(alpha, *speed, *norm),
    }
}

/// The limits of the claim (see [`StepLimits`]).
pub fn limits(robots: &Robots, context: &StepContext, obstacles: &[DynamicObstacle]) -> StepLimits {
    let (gamma, dt, ds, alpha) = (robots.gamma, context.dt, robots.safety_distance, context.alpha);
    let list = cases(context, obstacles);
    let (mut s, mut case) = (0.0, String::new());
    for c in list.iter().filter(|c| !matches!(c.kind, StepRowKind::Unsensed { .. })) {
        let v = case_speed(&c.kind, alpha);
        if v > s {
            (s, case) = (v, describe(&c.kind));
        }
    }
    let mut dt_max = (gamma * s * s).powf(-1.0 / 3.0);
    for c in &list {
        if let StepRowKind::Unsensed { sensing_radius, .. } = c.kind {
            dt_max = dt_max.min((sensing_radius - ds).max(0.0) / case_speed(&c.kind, alpha));
        }
    }
    let unsensed: Vec<f64> = context
        .neighbour_speeds
        .iter()
        .copied()
        .reduce(f64::max)
        .map(|a| crate::plan::closing_speed(alpha, a, SpeedNorm::Linf))
        .into_iter()
        .chain(obstacles.iter().map(|o| crate::plan::closing_speed(alpha, o.max_speed, o.speed_norm)))
        .collect();
    let sensing_radius_min = (context.mode == ControllerMode::Decentralized && !unsensed.is_empty())
        .then(|| ds + dt * unsensed.iter().copied().fold(0.0, f64::max));
    StepLimits { closing_speed: s, closing_case: case, dt_max, gamma_max: 1.0 / (dt.powi(3) * s * s), sensing_radius_min }
}

/// The cases of the claim, in script order.
pub fn cases(context: &StepContext, obstacles: &[DynamicObstacle]) -> Vec<StepCase> {
    let centralized = context.mode == ControllerMode::Centralized;
    let mut out = vec![StepCase { var: "static".into(), kind: StepRowKind::Static }];
    for (k, &alpha_j) in context.neighbour_speeds.iter().enumerate() {
        out.push(StepCase { var: format!("pair_{k}"), kind: StepRowKind::Pair { alpha_j, centralized } });
    }
    for (k, o) in obstacles.iter().enumerate() {
        out.push(StepCase {
            var: symbol("obs", k, &o.name),
            kind: StepRowKind::Obstacle { name: o.name.clone(), beta: o.max_speed, norm: o.speed_norm },
        });
    }
    if let (Some(r), false) = (context.sensing_radius, centralized) {
        if let Some(a) = context.neighbour_speeds.iter().copied().reduce(f64::max) {
            out.push(StepCase {
                var: "unsensed_robot".into(),
                kind: StepRowKind::Unsensed { what: "a robot".into(), speed: a, norm: SpeedNorm::Linf, sensing_radius: r },
            });
        }
        for (k, o) in obstacles.iter().enumerate() {
            out.push(StepCase {
                var: symbol("unsensed", k, &o.name),
                kind: StepRowKind::Unsensed {
                    what: format!("obstacle '{}'", o.name),
                    speed: o.max_speed,
                    norm: o.speed_norm,
                    sensing_radius: r,
                },
            });
        }
    }
    out
}

/// The `step-safe` obligation of a team.
pub fn build(robots: &Robots, context: &StepContext, obstacles: &[DynamicObstacle]) -> ProofObligation {
    let list = cases(context, obstacles);
    let mut body = String::new();
    let flags: Vec<String> = list.iter().map(|case| declare_case(robots, context, case, &mut body)).collect();
    body.push_str(&format!("(assert (or {}))\n", flags.join(" ")));
    let kinds: Vec<String> = list.iter().map(|c| describe(&c.kind)).collect();
    let claim = format!(
        "One control period of dt = {} s with the input held constant keeps every barrier h >= 0 \
         at every instant, for any input in the speed box (alpha = {}) that satisfies the deployed \
         rows (gamma = {}, D_s = {}), whatever the neighbours and obstacles do within their own \
         bounds; row kinds: {}.",
        context.dt,
        context.alpha,
        robots.gamma,
        robots.safety_distance,
        kinds.join("; ")
    );
    ProofObligation {
        id: BarrierClaim::StepSafe,
        smtlib: script("step-safe", &claim, "QF_NRA", &body),
        claim,
        expected: EXPECTED,
        assumptions: vec![
            format!("each robot holds its input for the control period dt = {} s", context.dt),
            "neighbours and obstacles move within their speed bounds, in any direction".into(),
            "the QP is feasible (an infeasible one is the sampled feasible check's business, not this claim's)".into(),
        ],
        semantics: Semantics::StepSafe {
            safety_distance: robots.safety_distance,
            gamma: robots.gamma,
            dt: context.dt,
            alpha: context.alpha,
            cases: list,
        },
    }
}

/// Declares `case`'s variables in `body` and asserts its flag equal to "the
/// case's hypotheses hold and h goes negative within the period"; returns
/// the flag's name.
fn declare_case(robots: &Robots, context: &StepContext, case: &StepCase, body: &mut String) -> String {
    let g = real(robots.gamma);
    let dt = real(context.dt);
    let a = real(context.alpha);
    let v = |s: &str| format!("{}_{s}", case.var);
    let (ex, ey, h, ux, uy, wx, wy) = (v("ex"), v("ey"), v("h"), v("ux"), v("uy"), v("wx"), v("wy"));
    for name in [&ex, &ey, &h, &ux, &uy, &wx, &wy] {
        body.push_str(&format!("(declare-fun {name} () Real)\n"));
    }
    let flag = v("violates");
    body.push_str(&format!("(declare-fun {flag} () Bool)\n"));
    let eu = format!("(+ (* {ex} {ux}) (* {ey} {uy}))");
    let h3 = format!("(* {g} {h} {h} {h})");
    let mut hyp = vec![
        format!("(= (+ (* {ex} {ex}) (* {ey} {ey})) 1.0)"),
        format!("(<= 0.0 {ey})"),
        format!("(<= {ey} {ex})"),
        format!("(>= {h} 0.0)"),
        format!("(<= (- {a}) {ux} {a})"),
        format!("(<= (- {a}) {uy} {a})"),
    ];
    let (ew, bound) = match partner(&case.kind) {
        None => (format!("(+ (* {ex} {wx}) (* {ey} {wy}))"), vec![format!("(= {wx} 0.0)"), format!("(= {wy} 0.0)")]),
        Some((speed, norm)) => partner_bound(&case.var, speed, norm, body),
    };
    hyp.extend(bound);
    let row = CaseTerms { a: &a, ex: &ex, ey: &ey, h: &h, eu: &eu, ew: &ew, h3: &h3 };
    hyp.extend(row.hypotheses(&case.kind, robots.safety_distance));
    body.push_str(&format!("; case {}\n", comment_text(&describe(&case.kind))));
    body.push_str(&format!("(assert (= {flag} (and {} (< (+ {h} (* {dt} (- {eu} {ew}))) 0.0))))\n", hyp.join(" ")));
    flag
}

/// The SMT-LIB2 terms of one case that its row is written with: the speed
/// bound `a`, the direction `(ex, ey)`, the barrier `h`, `e^T u`, `e^T w`
/// and `gamma h^3`.
struct CaseTerms<'t> {
    a: &'t str,
    ex: &'t str,
    ey: &'t str,
    h: &'t str,
    eu: &'t str,
    ew: &'t str,
    h3: &'t str,
}

impl CaseTerms<'_> {
    /// The hypotheses of the deployed row(s) of `kind` (for an unsensed
    /// partner: that it is beyond the sensing radius).
    fn hypotheses(&self, kind: &StepRowKind, safety_distance: f64) -> Vec<String> {
        let CaseTerms { a, ex, ey, h, eu, ew, h3 } = *self;
        match kind {
            StepRowKind::Static => vec![format!("(<= (- {eu}) {h3})")],
            StepRowKind::Pair { alpha_j, centralized } => {
                let aj = real(*alpha_j);
                if *centralized {
                    vec![format!("(<= (- {ew} {eu}) {h3})")]
                } else {
                    vec![format!("(<= (- {eu}) (* (/ {a} (+ {a} {aj})) {h3}))"), format!("(<= {ew} (* (/ {aj} (+ {a} {aj})) {h3}))")]
                }
            }
            StepRowKind::Obstacle { beta, norm, .. } => {
                let dual = match norm {
                    SpeedNorm::L2 => "1.0".to_string(),
                    SpeedNorm::Linf => format!("(+ {ex} {ey})"),
                };
                vec![format!("(<= (- {eu}) (- {h3} (* {} {dual})))", real(*beta))]
            }
            StepRowKind::Unsensed { sensing_radius, .. } => {
                vec![format!("(> (+ {h} {}) {})", real(safety_distance), real(*sensing_radius))]
            }
        }
    }
}

/// The speed bound of the case's moving partner (`None`: a static object).
fn partner(kind: &StepRowKind) -> Option<(f64, SpeedNorm)> {
    match kind {
        StepRowKind::Static => None,
        StepRowKind::Pair { alpha_j, .. } => Some((*alpha_j, SpeedNorm::Linf)),
        StepRowKind::Obstacle { beta, norm, .. } => Some((*beta, *norm)),
        StepRowKind::Unsensed { speed, norm, .. } => Some((*speed, *norm)),
    }
}

/// `e^T w` and the partner's velocity bound: a box (robots, linf
/// obstacles), or for an l2 bound `w = w_r e` with `|w_r| <= speed`, so that
/// `e^T w` is `w_r` (see the module comment).
fn partner_bound(var: &str, speed: f64, norm: SpeedNorm, body: &mut String) -> (String, Vec<String>) {
    let s = real(speed);
    let (ex, ey, wx, wy, wr) = (format!("{var}_ex"), format!("{var}_ey"), format!("{var}_wx"), format!("{var}_wy"), format!("{var}_wr"));
    match norm {
        SpeedNorm::L2 => {
            body.push_str(&format!("(declare-fun {wr} () Real)\n"));
            let bound = vec![format!("(<= (- {s}) {wr} {s})"), format!("(= {wx} (* {wr} {ex}))"), format!("(= {wy} (* {wr} {ey}))")];
            (wr, bound)
        }
        SpeedNorm::Linf => {
            (format!("(+ (* {ex} {wx}) (* {ey} {wy}))"), vec![format!("(<= (- {s}) {wx} {s})"), format!("(<= (- {s}) {wy} {s})")])
        }
    }
}

/// A row kind in words.
pub fn describe(kind: &StepRowKind) -> String {
    match kind {
        StepRowKind::Static => "walls, region edges and discs (beta = 0)".into(),
        StepRowKind::Pair { alpha_j, centralized: true } => format!("robot neighbours with alpha_j = {alpha_j}, joint row (6)"),
        StepRowKind::Pair { alpha_j, centralized: false } => {
            format!("robot neighbours with alpha_j = {alpha_j}, rows (7)/(8) with the alpha_i/(alpha_i+alpha_j) split")
        }
        StepRowKind::Obstacle { name, beta, norm } => {
            let row = match norm {
                SpeedNorm::L2 => "-dp^T u <= b - ||dp||_2 beta",
                SpeedNorm::Linf => "-dp^T u <= b - ||dp||_1 beta",
            };
            format!("obstacle '{}' (beta = {beta}, {}) with the row {row}", comment_text(name), norm_word(*norm))
        }
        StepRowKind::Unsensed { what, speed, sensing_radius, .. } => {
            format!("{what} (speed {speed}) just beyond the sensing radius {sensing_radius}, with no row")
        }
    }
}

fn norm_word(norm: SpeedNorm) -> &'static str {
    match norm {
        SpeedNorm::L2 => "l2",
        SpeedNorm::Linf => "linf",
    }
}
