//! `wall-closest-point`: Theorem 3.1 of the reference for one straight wall
//! AB and one robot at p, with C(p) the closest point of AB to p (the virtual
//! agent of the wall's row), in three cases:
//!
//! - static: `||p - C(p)|| >= D_s` implies `||p - X|| >= D_s` for every X on AB;
//! - rate, interior: p at the boundary `||p - C|| = D_s` with C the foot of the
//!   perpendicular (`0 <= p_x <= L`), and u satisfying C's row (9) with
//!   beta = 0, which at h = 0 reads `(p - C)^T u >= 0`: then the one-sided
//!   derivative of the distance from p to AB along u is >= 0;
//! - rate, endpoint: the same with p beyond an end (C = A).
//!
//! The closest point moves with p, and near an end it switches between the
//! foot of the perpendicular and the endpoint; so the derivative is not taken
//! from the row's C but from the formula of the squared distance in the
//! region (beyond A, beside AB, beyond B) that `p + s u` enters for small
//! `s > 0` (the region of p, or when p is on a region border the one u points
//! into). Squared distance has the sign of the distance's derivative since
//! the distance is `D_s > 0`.
//!
//! Reduction so that z3 terminates: a rigid motion puts A = (0, 0),
//! B = (L, 0) with L > 0 a variable (so the result holds for every wall
//! length); the reflection `y -> -y` fixes `p_y >= 0`; the reflection
//! `x -> L - x` (swapping A and B) reduces the endpoint case to p beyond A
//! (`p_x < 0`). "Every X on AB" becomes a variable `t` in [0, 1] in the
//! negation; the clamp of the closest point is an `ite`. Each case has its own
//! variables (prefixes `s_`, `ri_`, `re_`) and a Bool `violates_<case>`.

use crate::ids::BarrierClaim;
use crate::plan::Robots;
use crate::smt::smtlib::{real, script};
use crate::smt::{ClosestPointRule, ProofObligation, Semantics, WallCase, EXPECTED};

/// The obligation as the controller uses it: all three cases, segment rule.
pub fn build(robots: &Robots) -> ProofObligation {
    build_cases(robots, ClosestPointRule::Segment, &[WallCase::Static, WallCase::RateInterior, WallCase::RateEndpoint])
}

/// The variable prefix of a case.
pub fn prefix(case: WallCase) -> &'static str {
    match case {
        WallCase::Static => "s",
        WallCase::RateInterior => "ri",
        WallCase::RateEndpoint => "re",
    }
}

/// The Bool flagging a violated case.
pub fn flag(case: WallCase) -> String {
    format!("violates_{}", prefix(case))
}

/// Some cases, with a chosen closest-point rule (the `SupportingLine` rule is
/// wrong near the ends and exists to show the query can fail).
pub fn build_cases(robots: &Robots, rule: ClosestPointRule, cases: &[WallCase]) -> ProofObligation {
    let d = real(robots.safety_distance);
    let mut body = String::new();
    let mut flags = Vec::new();
    for &case in cases {
        let p = prefix(case);
        let v = |name: &str| format!("{p}_{name}");
        let (l, px, py) = (v("L"), v("px"), v("py"));
        for name in ["L", "px", "py"] {
            body.push_str(&format!("(declare-fun {} () Real)\n", v(name)));
        }
        body.push_str(&format!("(assert (> {l} 0.0))\n(assert (>= {py} 0.0))\n"));
        let cx = match rule {
            ClosestPointRule::Segment => {
                format!("(ite (< {px} 0.0) 0.0 (ite (> {px} {l}) {l} {px}))")
            }
            ClosestPointRule::SupportingLine => px.clone(),
        };
        body.push_str(&format!("(define-fun {} () Real {cx})\n", v("cx")));
        let cx = v("cx");
        let dist2_c = format!("(+ (* (- {px} {cx}) (- {px} {cx})) (* {py} {py}))");
        let f = flag(case);
        body.push_str(&format!("(declare-fun {f} () Bool)\n"));
        let violation = match case {
            WallCase::Static => {
                let t = v("t");
                body.push_str(&format!("(declare-fun {t} () Real)\n"));
                let xx = format!("(* {t} {l})");
                format!(
                    "(and (<= 0.0 {t}) (<= {t} 1.0) (>= {dist2_c} (* {d} {d})) \
                     (< (+ (* (- {px} {xx}) (- {px} {xx})) (* {py} {py})) (* {d} {d})))"
                )
            }
            WallCase::RateInterior | WallCase::RateEndpoint => {
                let (ux, uy) = (v("ux"), v("uy"));
                body.push_str(&format!("(declare-fun {ux} () Real)\n(declare-fun {uy} () Real)\n"));
                let where_p = if case == WallCase::RateInterior { format!("(<= 0.0 {px}) (<= {px} {l})") } else { format!("(< {px} 0.0)") };
                let left = format!("(or (< {px} 0.0) (and (= {px} 0.0) (< {ux} 0.0)))");
                let right = format!("(or (> {px} {l}) (and (= {px} {l}) (> {ux} 0.0)))");
                let dd = format!(
                    "(ite {left} (* 2.0 (+ (* {px} {ux}) (* {py} {uy}))) \
                     (ite {right} (* 2.0 (+ (* (- {px} {l}) {ux}) (* {py} {uy}))) \
                     (* 2.0 (* {py} {uy}))))"
                );
                format!(
                    "(and {where_p} (= {dist2_c} (* {d} {d})) \
                     (>= (+ (* (- {px} {cx}) {ux}) (* {py} {uy})) 0.0) (< {dd} 0.0))"
                )
            }
        };
        body.push_str(&format!("(assert (= {f} {violation}))\n"));
        flags.push(f);
    }
    body.push_str(&format!("(assert (or {}))\n", flags.join(" ")));
    let rule_text = match rule {
        ClosestPointRule::Segment => "C = the closest point of the segment",
        ClosestPointRule::SupportingLine => "C = the foot of the perpendicular on the line AB",
    };
    let claim = format!(
        "Theorem 3.1 for every straight wall AB and robot position p ({rule_text}, D_s = {}): \
         ||p - C|| >= D_s implies ||p - X|| >= D_s for every X on AB; and at ||p - C|| = D_s, \
         every u with (p - C)^T u >= 0 (the row of the virtual agent C at h = 0) does not \
         decrease the distance to AB, whether C is interior to AB or an endpoint.",
        robots.safety_distance
    );
    ProofObligation {
        id: BarrierClaim::WallClosestPoint,
        smtlib: script("wall-closest-point", &claim, "QF_NRA", &body),
        claim,
        expected: EXPECTED,
        assumptions: Vec::new(),
        semantics: Semantics::WallClosestPoint { safety_distance: robots.safety_distance, rule, cases: cases.to_vec() },
    }
}
