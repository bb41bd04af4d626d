//! `feasibility-bound`: the claim after (9) of the reference, for the rows
//! the controller deploys: for every obstacle j (dynamic with bound beta_j,
//! or static with beta = 0) and every configuration in the safe set (h >= 0),
//! (a) `b - ||dp||_* beta_j >= -||dp||_* alpha`, and
//! (b) some u in the speed box `|u_x|, |u_y| <= alpha` satisfies the
//! deployed row `-dp^T u <= b - ||dp||_* beta_j`,
//! where `||.||_*` is the dual norm of the obstacle's speed bound (`||dp||_2`
//! for `l2`, which is (9) as printed; `||dp||_1` for `linf`).
//! The reference derives (a) from its assumption `beta_j <= alpha`; here the
//! betas are the plan's numbers, so a plan with `beta_j > alpha` refutes the
//! claim (at h = 0: `b = 0` and `-D_s beta_j < -D_s alpha`).
//!
//! Reduction so that z3 terminates: robot i at the origin; the speed box and
//! both inequalities are invariant under the eight symmetries of the square
//! (acting on dp and u together), so dp is restricted to the sector
//! `0 <= dy <= dx`. "No u in the box satisfies (9)" is a universal over u; a
//! linear function attains its maximum over the box at a vertex, so its
//! negation is exactly "each of the four vertices violates (9)" (quantifier
//! free). What is left is a small QF_NRA problem in dx, dy, n (degree 4 via
//! `h^3 n`). One Bool `violates_<k>_<name>` per obstacle names the one a model
//! breaks.
//!
//! Robots as deployed ([`build_deployed`]): the controller builds its rows
//! from estimated positions, so `dp` is the *estimated* offset and `h` may be
//! below 0 by up to a row's *depth*: its estimate error bound `E` plus the
//! dip its as-deployed `step-safe` case proves (the true distance stays above
//! `D_s - dip`, and the estimate is off by at most `E`; without a proved
//! dip, the case's whole margin `D_s - floor`). Each obstacle's violation is
//! then asserted with its own domain `h >= -depth`; an ideal plan's depths
//! are all 0 and its script is the one above, byte for byte.

use crate::ids::BarrierClaim;
use crate::plan::{DynamicObstacle, Robots, SpeedNorm};
use crate::smt::smtlib::{real, script, symbol};
use crate::smt::{ProofObligation, Semantics, EXPECTED};

/// A depth as the claim prints it (nine significant digits).
fn round9(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let k = 8 - x.abs().log10().floor() as i32;
    let f = 10f64.powi(k);
    (x * f).round() / f
}

pub fn build(robots: &Robots, alpha: f64, obstacles: &[DynamicObstacle]) -> ProofObligation {
    build_deployed(robots, alpha, obstacles, &vec![0.0; obstacles.len() + 1])
}

/// One obstacle of the claim: its violation flag, its name, its speed bound
/// and the bound's norm (the static rows first, with beta = 0).
type ObstacleRow = (String, String, f64, SpeedNorm);

/// As [`build`], with each row's depth (the static rows first, then the
/// obstacles in order): the estimated `h` the controller may see.
pub fn build_deployed(robots: &Robots, alpha: f64, obstacles: &[DynamicObstacle], depths: &[f64]) -> ProofObligation {
    let ideal = depths.iter().all(|&x| x == 0.0);
    let mut list: Vec<ObstacleRow> = vec![(symbol("violates", 0, "static"), "static".into(), 0.0, SpeedNorm::L2)];
    for (k, o) in obstacles.iter().enumerate() {
        list.push((symbol("violates", k + 1, &o.name), o.name.clone(), o.max_speed, o.speed_norm));
    }
    let body = violation_body(robots, alpha, &list, depths, ideal);
    let claim = claim_text(robots, alpha, &list, depths, ideal);
    ProofObligation {
        id: BarrierClaim::FeasibilityBound,
        smtlib: script("feasibility-bound", &claim, "QF_NRA", &body),
        claim,
        expected: EXPECTED,
        assumptions: Vec::new(),
        semantics: Semantics::FeasibilityBound {
            safety_distance: robots.safety_distance,
            gamma: robots.gamma,
            alpha,
            obstacles: list,
            depths: depths.to_vec(),
        },
    }
}

/// The script's body: the configuration in the sector `0 <= dy <= dx`, and
/// per obstacle of `list` a flag for "(a) or (b) fails" (on its own domain
/// `h >= -depth` unless `ideal`), one of which must hold.
fn violation_body(robots: &Robots, alpha: f64, list: &[ObstacleRow], depths: &[f64], ideal: bool) -> String {
    let d = real(robots.safety_distance);
    let g = real(robots.gamma);
    let a = real(alpha);
    let mut body = String::new();
    body.push_str("(declare-fun dx () Real)\n(declare-fun dy () Real)\n(declare-fun n () Real)\n");
    body.push_str("(assert (<= 0.0 dy))\n(assert (<= dy dx))\n");
    body.push_str("(assert (>= n 0.0))\n(assert (= (* n n) (+ (* dx dx) (* dy dy))))\n");
    body.push_str(&format!("(define-fun h () Real (- n {d}))\n"));
    body.push_str(&format!("(define-fun b () Real (* {g} h h h n))\n"));
    if ideal {
        body.push_str("(assert (>= h 0.0))\n");
    }
    for (k, (var, _, beta, norm)) in list.iter().enumerate() {
        // The dual norm of dp in the sector 0 <= dy <= dx.
        let dual = match norm {
            SpeedNorm::L2 => "n",
            SpeedNorm::Linf => "(+ dx dy)",
        };
        let rhs = format!("(- b (* {dual} {}))", real(*beta));
        let mut vertices = Vec::new();
        for sx in [1.0, -1.0] {
            for sy in [1.0, -1.0] {
                vertices.push(format!("(> (- (+ (* dx {}) (* dy {}))) {rhs})", real(sx * alpha), real(sy * alpha)));
            }
        }
        body.push_str(&format!("(declare-fun {var} () Bool)\n"));
        let broken = format!("(or (< {rhs} (- (* {dual} {a}))) (and {}))", vertices.join(" "));
        if ideal {
            body.push_str(&format!("(assert (= {var} {broken}))\n"));
        } else {
            body.push_str(&format!("(assert (= {var} (and (>= h {}) {broken})))\n", real(-depths[k])));
        }
    }
    let vars: Vec<&str> = list.iter().map(|(v, _, _, _)| v.as_str()).collect();
    body.push_str(&format!("(assert (or {}))\n", vars.join(" ")));
    body
}

/// The claim's text, naming the obstacles' bounds and the domain (with the
/// depths unless `ideal`).
fn claim_text(robots: &Robots, alpha: f64, list: &[ObstacleRow], depths: &[f64], ideal: bool) -> String {
    let betas: Vec<String> = list
        .iter()
        .skip(1)
        .map(|(_, name, beta, norm)| {
            let word = match norm {
                SpeedNorm::L2 => "l2",
                SpeedNorm::Linf => "linf",
            };
            format!("{name}: beta = {beta}, {word}")
        })
        .collect();
    let domain = if ideal {
        "every configuration with h = ||dp|| - D_s >= 0".to_string()
    } else {
        let each: Vec<String> = list.iter().zip(depths).map(|((_, name, _, _), x)| format!("{name}: {}", round9(*x))).collect();
        format!(
            "every estimated configuration the controller may read, h = ||dp|| - D_s >= -depth (robots as deployed, the depth \
             being the row's estimate error bound plus the dip its as-deployed step-safe case keeps: {})",
            each.join(", ")
        )
    };
    format!(
        "For every obstacle j (static: beta = 0; dynamic: {}) and {domain} (D_s = {}, gamma = {}, alpha = {alpha}): \
         b - ||dp||_* beta_j >= -||dp||_* alpha, and some u with ||u||_inf <= alpha satisfies the \
         deployed row -dp^T u <= b - ||dp||_* beta_j (b = gamma h^3 ||dp||, dp = p_i - p_j, \
         ||.||_* the dual norm of the obstacle's speed bound: ||dp||_2 for l2, which is (9), \
         ||dp||_1 for linf).",
        if betas.is_empty() { "none".to_string() } else { betas.join(", ") },
        robots.safety_distance,
        robots.gamma
    )
}
