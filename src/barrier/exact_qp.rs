//! Exact solver of a robot's 2-variable barrier QP
//! `min ||u - u_hat||^2  s.t.  a_k . u <= b_k,  |u_x|, |u_y| <= alpha`:
//! the Euclidean projection of `u_hat` onto a convex polygon given by
//! half-planes, by active-set enumeration, with a Farkas certificate when the
//! polygon is empty. No iterative solver, no clarabel: this is the independent
//! check of `clarabel_qp` on the decentralized QPs of section 3.3.3 of
//! docs/reference.md.
//!
//! Method. If `u_hat` satisfies every row it is the answer. Otherwise the
//! optimum lies on the boundary and, by the KKT conditions and conic
//! Caratheodory in the plane, `u_hat - u` is a nonnegative combination of at
//! most two linearly independent active normals; so `u` is the projection of
//! `u_hat` onto one row's line or a vertex of two rows, and one of its rows
//! is violated at `u_hat`. On the line of each violated row, the other rows
//! allow an interval; its point nearest `u_hat` is found in O(m), and the
//! nearest over the violated rows is the optimum: O(v m) for `v` violated
//! rows of `m`. That point is accepted only when it checks on its own
//! numbers: feasible within the tolerance, and its KKT multipliers
//! nonnegative up to rounding (see `on_violated_lines`). Otherwise, and
//! for an empty polygon, all `m + m(m-1)/2` candidates are formed and the
//! nearest feasible one is the optimum (O(m^3); the rows are few after
//! pruning).
//!
//! Infeasibility. If no candidate is feasible the half-planes have an empty
//! intersection and, by Helly's theorem in the plane (equivalently: a basic
//! optimal solution of the Farkas dual LP has at most 3 nonzeros), at most 3
//! rows already do: nonnegative `y` with `sum y_k a_k = 0`, `sum y_k b_k < 0`.
//! Supports of size 1 (a zero row with `b < 0`), 2 (antiparallel rows) and 3
//! (normals positively spanning the plane) are enumerated and the most
//! violated combination is kept. The certificate is re-verified from its own
//! numbers: with `r = sum y a` (zero up to rounding) and `s = sum y b`, every
//! feasible `u` lies in the box, so `r . u >= -alpha |r|_1`, and
//! `s + alpha |r|_1 < 0` contradicts `r . u <= s`: that inequality, with a
//! rounding margin, is what [`FarkasCertificate::verifies`] checks.
//!
//! Every returned input is re-checked against all rows (box included) with
//! [`max_relative_violation`]; a check that fails, or an empty-looking polygon
//! without a verifying certificate (a numerically borderline system), is
//! reported as [`ExactOutcome::Inconclusive`], never as a verdict.

use super::constraints::{box_max, max_relative_violation, row_scale, speed_box_rows, Row, REL_TOL};
use crate::geom::Vec2;

/// Bad input: not an outcome of the QP.
#[derive(Clone, Debug, PartialEq)]
pub enum QpInputError {
    /// Row `index` has a NaN or infinite coefficient.
    NonFiniteRow { index: usize },
    /// The nominal input is NaN or infinite.
    NonFiniteNominal,
    /// The speed bound is negative, NaN or infinite.
    BadSpeedBound { alpha: f64 },
    /// The centralized problem's vectors disagree in length.
    DimensionMismatch,
    /// The solver refused the problem at setup (clarabel's message).
    SolverRejected { message: String },
}

/// One term `y_k (a_k . u <= b_k)` of a Farkas combination.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FarkasTerm {
    /// Index into [`with_speed_box`]`(rows, alpha)`: the caller's rows, then the 4 box rows.
    pub index: usize,
    pub row: Row,
    /// Nonnegative multiplier.
    pub y: f64,
}

/// A proof that the rows and the box have no common solution.
#[derive(Clone, Debug, PartialEq)]
pub struct FarkasCertificate {
    pub terms: Vec<FarkasTerm>,
    /// The speed bound of the box the system includes.
    pub alpha: f64,
}

impl FarkasCertificate {
    /// `(sum y_k a_k, sum y_k b_k)`.
    pub fn combination(&self) -> (Vec2, f64) {
        self.terms.iter().fold((Vec2::zeros(), 0.0), |(r, s), t| (r + t.row.a * t.y, s + t.row.b * t.y))
    }

    /// `-(sum y b) - alpha |sum y a|_1`: positive means no input in the box
    /// satisfies all the terms' rows (see the module comment).
    pub fn margin(&self) -> f64 {
        let (r, s) = self.combination();
        -s - box_max(r, self.alpha)
    }

    /// Recomputes the combination and checks it proves infeasibility: at most 3
    /// terms, finite nonnegative multipliers, and a margin beyond rounding error.
    pub fn verifies(&self) -> bool {
        if self.terms.is_empty() || self.terms.len() > 3 {
            return false;
        }
        if self.terms.iter().any(|t| !(t.y.is_finite() && t.y >= 0.0)) {
            return false;
        }
        // Rounding in forming r and s is at most a few ulps of these magnitudes.
        let mag: f64 = self.terms.iter().map(|t| t.y * (t.row.b.abs() + box_max(t.row.a, self.alpha))).sum();
        self.margin() > 16.0 * f64::EPSILON * mag
    }
}

/// Why the exact solver gives no verdict.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum InconclusiveReason {
    /// No candidate is feasible within tolerance, yet no certificate verifies:
    /// the polygon is empty or a point only up to rounding.
    Borderline { best_certificate_margin: f64 },
    /// The chosen input failed the independent residual re-check.
    RecheckFailed { max_relative_violation: f64 },
}

#[derive(Clone, Debug, PartialEq)]
pub enum ExactOutcome {
    /// (The rows tight at `u`: [`tight_rows`].)
    Optimal {
        u: Vec2,
        /// Whether `u` is the nominal input itself (it was feasible).
        nominal_kept: bool,
    },
    Infeasible {
        certificate: FarkasCertificate,
    },
    Inconclusive {
        reason: InconclusiveReason,
    },
}

/// The caller's rows followed by the 4 speed-box rows: the system the QP solves.
pub fn with_speed_box(rows: &[Row], alpha: f64) -> Vec<Row> {
    let mut all = rows.to_vec();
    all.extend_from_slice(&speed_box_rows(alpha));
    all
}

/// The indices into [`with_speed_box`]`(rows, alpha)` of the rows tight at
/// `u`: those with `|a . u - b|` within [`REL_TOL`] of the row's scale.
pub fn tight_rows(rows: &[Row], alpha: f64, u: Vec2) -> Vec<usize> {
    let un = u.norm();
    let tight = |r: &Row| (r.a.dot(&u) - r.b).abs() <= REL_TOL * row_scale(r.a.norm(), r.b, un);
    with_speed_box(rows, alpha).iter().enumerate().filter(|(_, r)| tight(r)).map(|(k, _)| k).collect()
}

/// Candidates are accepted at a tenth of the re-check tolerance.
const ACCEPT_TOL: f64 = 0.1 * REL_TOL;

/// `max_relative_violation(all, u) <= ACCEPT_TOL`, computed row by row and
/// stopped at the first row over the tolerance: a row that holds adds 0 to
/// the maximum and needs no scale, and the scale of a violated row is the
/// same number (`norms` are the rows' `||a||`), so the answer is the same bit
/// for bit (a NaN ratio is passed over, as `f64::max` passes it over).
fn feasible(all: &[Row], norms: &[f64], u: Vec2) -> bool {
    feasible_from(all, norms, u, &mut 0)
}

/// [`feasible`], trying row `*hint` first and leaving in it the row that
/// rejected `u`: the candidates of one QP are mostly rejected by the same
/// few rows. The answer is [`feasible`]'s, since it is whether any row is
/// over the tolerance, whatever the order the rows are tried in.
fn feasible_from(all: &[Row], norms: &[f64], u: Vec2, hint: &mut usize) -> bool {
    let mut un: Option<f64> = None;
    // (`max(0, x) > 0` is `x > 0`, NaN included.)
    let mut over = |k: usize| {
        let r = &all[k];
        let v = r.a.dot(&u) - r.b;
        v > 0.0 && v / row_scale(norms[k], r.b, *un.get_or_insert_with(|| u.norm())) > ACCEPT_TOL
    };
    let tried = *hint;
    if tried < all.len() && over(tried) {
        return false;
    }
    // The hint's row is not over: the others are tried in order.
    match (0..all.len()).filter(|&k| k != tried).find(|&k| over(k)) {
        Some(k) => {
            *hint = k;
            false
        }
        None => true,
    }
}

fn det(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Solves the QP exactly; see the module comment.
pub fn solve_exact(rows: &[Row], alpha: f64, u_hat: Vec2) -> Result<ExactOutcome, QpInputError> {
    if !(alpha.is_finite() && alpha >= 0.0) {
        return Err(QpInputError::BadSpeedBound { alpha });
    }
    if !(u_hat.x.is_finite() && u_hat.y.is_finite()) {
        return Err(QpInputError::NonFiniteNominal);
    }
    if let Some(index) = rows.iter().position(|r| !(r.a.x.is_finite() && r.a.y.is_finite() && r.b.is_finite())) {
        return Err(QpInputError::NonFiniteRow { index });
    }
    SCRATCH.with(|cell| match cell.try_borrow_mut() {
        Ok(mut scratch) => {
            let (all, norms) = &mut *scratch;
            fill_system(rows, alpha, all, norms);
            Ok(solve_system(all, norms, alpha, u_hat))
        }
        Err(_) => {
            let (mut all, mut norms) = (Vec::new(), Vec::new());
            fill_system(rows, alpha, &mut all, &mut norms);
            Ok(solve_system(&all, &norms, alpha, u_hat))
        }
    })
}

thread_local! {
    /// The system and its row norms, kept between solves on a thread so
    /// that a solve allocates only for what it returns.
    static SCRATCH: std::cell::RefCell<(Vec<Row>, Vec<f64>)> = const { std::cell::RefCell::new((Vec::new(), Vec::new())) };
}

/// [`with_speed_box`]`(rows, alpha)` into `all`, and every row's `||a||` into `norms`.
fn fill_system(rows: &[Row], alpha: f64, all: &mut Vec<Row>, norms: &mut Vec<f64>) {
    all.clear();
    all.extend_from_slice(rows);
    all.extend_from_slice(&speed_box_rows(alpha));
    norms.clear();
    norms.extend(all.iter().map(|r| r.a.norm()));
}

/// The QP on the checked system `all` (the rows and the box) with its norms.
fn solve_system(all: &[Row], norms: &[f64], alpha: f64, u_hat: Vec2) -> ExactOutcome {
    let (u, nominal_kept) =
        if feasible(all, norms, u_hat) { (Some(u_hat), true) } else { (nearest_feasible_candidate(all, norms, u_hat), false) };
    match u {
        Some(u) => {
            let v = max_relative_violation(all, u);
            if v > REL_TOL {
                return ExactOutcome::Inconclusive { reason: InconclusiveReason::RecheckFailed { max_relative_violation: v } };
            }
            ExactOutcome::Optimal { u, nominal_kept }
        }
        None => match farkas_certificate(all, alpha) {
            (Some(certificate), _) => ExactOutcome::Infeasible { certificate },
            (None, best) => ExactOutcome::Inconclusive { reason: InconclusiveReason::Borderline { best_certificate_margin: best } },
        },
    }
}

/// The optimum when `u_hat` is not feasible: the one found on the lines
/// of the violated rows when it checks ([`on_violated_lines`]), otherwise
/// the nearest feasible candidate ([`nearest_in_order`]).
fn nearest_feasible_candidate(all: &[Row], norms: &[f64], u_hat: Vec2) -> Option<Vec2> {
    on_violated_lines(all, norms, u_hat).or_else(|| nearest_in_order(all, norms, u_hat))
}

/// The optimum found on the lines of the rows `u_hat` violates, when it
/// checks: feasible within the tolerance, with nonnegative multipliers.
///
/// The optimum lies on such a line (were every row tight there satisfied at
/// `u_hat`, `u_hat - u`, a nonnegative combination of their normals, would
/// have a nonpositive square). On the line `p0 + t perp(a_k)` of row `k`,
/// `p0` the projection of `u_hat`, the other rows allow an interval of `t`;
/// its point nearest `u_hat` is the projection (`t = 0` inside) or the
/// vertex with the row that bounds the interval on that side. The nearest
/// of these over the violated rows is formed as the enumeration forms it
/// ([`projection`], [`vertex`]: so it is one of its candidates) and
/// checked: feasible within the tolerance, and, for a vertex,
/// `u_hat - u = y_k a_k + y_l a_l` with both multipliers nonnegative up to
/// rounding (the KKT conditions: with feasibility they make `u` the optimum
/// of the convex QP). A candidate that fails either check gives `None`, and
/// the enumeration decides.
fn on_violated_lines(all: &[Row], norms: &[f64], u_hat: Vec2) -> Option<Vec2> {
    // The best so far: its distance squared, its row and the row of its vertex.
    let mut best: Option<(f64, usize, Option<usize>)> = None;
    for (k, rk) in all.iter().enumerate() {
        let n2 = rk.a.norm_squared();
        let s = rk.a.dot(&u_hat) - rk.b;
        if !(s > 0.0 && n2 > 0.0) {
            continue;
        }
        // No point of the line is nearer than the projection.
        let base = s * s / n2;
        if best.is_some_and(|(bd, _, _)| base >= bd) {
            continue;
        }
        let Some((t, partner)) = nearest_allowed(all, norms, k, u_hat - rk.a * (s / n2)) else { continue };
        let d = base + t * t * n2;
        if best.is_none_or(|(bd, _, _)| d < bd) {
            best = Some((d, k, partner));
        }
    }
    let (_, k, partner) = best?;
    let u = match partner {
        None => projection(&all[k], u_hat)?,
        Some(l) => {
            let (k, l) = (k.min(l), k.max(l));
            let (rk, rl) = (&all[k], &all[l]);
            let u = vertex(rk, rl, 1e-14 * norms[k], norms[l])?;
            let w = u_hat - u;
            // Cramer's rule for w = y_k a_k + y_l a_l; a multiplier below
            // -1e-9 |w| per unit of its normal is not rounding.
            let d = det(rk.a, rl.a);
            let (yk, yl) = (det(w, rl.a) / d, det(rk.a, w) / d);
            let slack = 1e-9 * w.norm();
            if !(yk * norms[k] >= -slack && yl * norms[l] >= -slack) {
                return None;
            }
            u
        }
    };
    (u.x.is_finite() && u.y.is_finite() && feasible(all, norms, u)).then_some(u)
}

/// On the line of row `k` through `p0` (the projection of `u_hat`), the
/// allowed `t` of `p0 + t perp(a_k)` nearest 0 and the row bounding it there
/// (`None` when `t = 0` is allowed); `None` when no `t` is allowed. A row
/// parallel to the line (up to `1e-14` of the norms' product) excludes it
/// only when `p0` violates it beyond the tolerance.
fn nearest_allowed(all: &[Row], norms: &[f64], k: usize, p0: Vec2) -> Option<(f64, Option<usize>)> {
    let ak = all[k].a;
    let dir = Vec2::new(-ak.y, ak.x);
    let (mut lo, mut hi) = ((f64::NEG_INFINITY, None), (f64::INFINITY, None));
    let tol_k = 1e-14 * norms[k];
    for (l, rl) in all.iter().enumerate() {
        if l == k {
            continue;
        }
        let (den, rhs) = (rl.a.dot(&dir), rl.b - rl.a.dot(&p0));
        if den.abs() <= tol_k * norms[l] {
            if -rhs > ACCEPT_TOL * row_scale(norms[l], rl.b, p0.norm()) {
                return None;
            }
        } else if den > 0.0 {
            let t = rhs / den;
            if t < hi.0 {
                hi = (t, Some(l));
            }
        } else {
            let t = rhs / den;
            if t > lo.0 {
                lo = (t, Some(l));
            }
        }
        // The interval only shrinks: once empty, it stays so.
        if lo.0 > hi.0 {
            return None;
        }
    }
    Some(if lo.0 > 0.0 {
        lo
    } else if hi.0 < 0.0 {
        hi
    } else {
        (0.0, None)
    })
}

/// The nearest feasible point among the projections of `u_hat` onto every
/// row's line and every vertex of two rows, found by going through the
/// candidates in the order they are formed and keeping each feasible one
/// nearer than the best so far (so the first formed among equally near
/// ones; a NaN distance is kept while no candidate is, and then for good).
fn nearest_in_order(all: &[Row], norms: &[f64], u_hat: Vec2) -> Option<Vec2> {
    let mut hint = 0;
    // The best so far, when `kept`: its distance and input.
    let (mut kept, mut best_d, mut best_u) = (false, f64::INFINITY, Vec2::zeros());
    candidates_into(all, norms, u_hat, |d, u| {
        if (!kept || d < best_d) && feasible_from(all, norms, u, &mut hint) {
            (kept, best_d, best_u) = (true, d, u);
        }
    });
    kept.then_some(best_u)
}

/// Gives `offer` every candidate with its squared distance to `u_hat`: the
/// projection onto each row's line (rows with a nonzero normal), then each
/// vertex of two rows that are not parallel, in row order.
fn candidates_into(all: &[Row], norms: &[f64], u_hat: Vec2, mut offer: impl FnMut(f64, Vec2)) {
    for r in all {
        if let Some(u) = projection(r, u_hat) {
            offer((u - u_hat).norm_squared(), u);
        }
    }
    let norms = &norms[..all.len()];
    for (k, rk) in all.iter().enumerate() {
        // (`1e-14 * norms[k] * nl` is `(1e-14 * norms[k]) * nl`.)
        let tol_k = 1e-14 * norms[k];
        for (rl, &nl) in all[k + 1..].iter().zip(&norms[k + 1..]) {
            if let Some(u) = vertex(rk, rl, tol_k, nl) {
                offer((u - u_hat).norm_squared(), u);
            }
        }
    }
}

/// The projection of `u_hat` onto the row's line, unless its normal is zero.
fn projection(r: &Row, u_hat: Vec2) -> Option<Vec2> {
    let n2 = r.a.norm_squared();
    (n2 > 0.0).then(|| u_hat - r.a * ((r.a.dot(&u_hat) - r.b) / n2))
}

/// The vertex of rows `k` and `l` (`k` first) by Cramer's rule for
/// `a_k . u = b_k`, `a_l . u = b_l`, unless they are parallel up to
/// `tol_k * n_l` (`tol_k = 1e-14 |a_k|`, `n_l = |a_l|`) or the vertex is not finite.
fn vertex(rk: &Row, rl: &Row, tol_k: f64, nl: f64) -> Option<Vec2> {
    let (ak, bk, al, bl) = (rk.a, rk.b, rl.a, rl.b);
    let d = det(ak, al);
    if d.abs() <= tol_k * nl || d == 0.0 {
        return None;
    }
    let u = Vec2::new((bk * al.y - bl * ak.y) / d, (ak.x * bl - al.x * bk) / d);
    (u.x.is_finite() && u.y.is_finite()).then_some(u)
}

/// The Farkas combination of at most 3 rows with the largest margin, if one
/// verifies; otherwise `None` and the best margin seen.
fn farkas_certificate(all: &[Row], alpha: f64) -> (Option<FarkasCertificate>, f64) {
    let norms: Vec<f64> = all.iter().map(|r| r.a.norm()).collect();
    let unit: Vec<Vec2> = all.iter().zip(&norms).map(|(r, &n)| if n > 0.0 { r.a / n } else { Vec2::zeros() }).collect();
    let mut best: Option<FarkasCertificate> = None;
    let mut best_margin = f64::NEG_INFINITY;
    // Multipliers are given on the unit-normal rows, then rescaled by 1/||a||.
    // The margin is `FarkasCertificate::margin`'s sum in its order, formed
    // before the certificate is (only a better one is built).
    let y = |k: usize, w: f64| if norms[k] > 0.0 { w / norms[k] } else { w };
    let mut offer = |support: &[(usize, f64)], best: &mut Option<FarkasCertificate>| {
        let (r, s) = support.iter().fold((Vec2::zeros(), 0.0), |(r, s), &(k, w)| (r + all[k].a * y(k, w), s + all[k].b * y(k, w)));
        let m = -s - box_max(r, alpha);
        if m > best_margin {
            best_margin = m;
            let terms = support.iter().map(|&(k, w)| FarkasTerm { index: k, row: all[k], y: y(k, w) }).collect();
            *best = Some(FarkasCertificate { terms, alpha });
        }
    };
    let m = all.len();
    // det(unit[k], unit[l]) for every pair, computed once.
    let dets: Vec<f64> = (0..m * m).map(|x| det(unit[x / m], unit[x % m])).collect();
    let dt = |a: usize, b: usize| dets[a * m + b];
    for (k, r) in all.iter().enumerate() {
        if norms[k] == 0.0 && r.b < 0.0 {
            offer(&[(k, 1.0)], &mut best);
        }
    }
    for k in 0..m {
        if norms[k] == 0.0 {
            continue;
        }
        for l in k + 1..m {
            if norms[l] == 0.0 {
                continue;
            }
            let d3 = dt(k, l);
            if unit[k].dot(&unit[l]) < 0.0 && d3.abs() <= 1e-12 {
                offer(&[(k, 0.5), (l, 0.5)], &mut best);
            }
            // A positively spanning triple needs d3 of the sign of d1 and d2.
            if d3 == 0.0 || d3.is_nan() {
                continue;
            }
            for n in l + 1..m {
                if norms[n] == 0.0 {
                    continue;
                }
                let (d1, d2) = (dt(l, n), dt(n, k));
                let sign = if d1 > 0.0 && d2 > 0.0 && d3 > 0.0 {
                    1.0
                } else if d1 < 0.0 && d2 < 0.0 && d3 < 0.0 {
                    -1.0
                } else {
                    continue;
                };
                let total = (d1 + d2 + d3) * sign;
                offer(&[(k, d1 * sign / total), (l, d2 * sign / total), (n, d3 * sign / total)], &mut best);
            }
        }
    }
    match best {
        Some(c) if c.verifies() => (Some(c), best_margin),
        _ => (None, best_margin),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::barrier::constraints::{nominal_input, obstacle_row, segment_row, BarrierParams, BoxSide, ObstacleState, RowKind};
    use crate::geom::Segment;
    use crate::plan::SpeedNorm;

    fn params() -> BarrierParams {
        BarrierParams { safety_distance: 0.15, gamma: 100.0, sensing_radius: None, nominal_gain: 1.0 }
    }

    fn row(ax: f64, ay: f64, b: f64) -> Row {
        Row { a: Vec2::new(ax, ay), b, kind: RowKind::Wall { segment: 0 } }
    }

    #[test]
    fn robot_between_two_closing_obstacles_at_contact_is_infeasible_with_two_rows() {
        let p = params();
        let me = Vec2::new(1.0, 1.0);
        let obstacle = |x: f64| ObstacleState { position: Vec2::new(x, 1.0), max_speed: 0.1, speed_norm: SpeedNorm::L2 };
        let rows = vec![obstacle_row(me, &obstacle(1.15), 0, &p), obstacle_row(me, &obstacle(0.85), 1, &p)];
        let out = solve_exact(&rows, 0.2, Vec2::new(0.1, 0.0)).unwrap();
        let ExactOutcome::Infeasible { certificate } = out else {
            panic!("expected infeasible, got {out:?}");
        };
        assert!(certificate.verifies());
        let mut idx: Vec<usize> = certificate.terms.iter().map(|t| t.index).collect();
        idx.sort();
        assert_eq!(idx, vec![0, 1]);
    }

    #[test]
    fn single_obstacle_with_beta_at_most_alpha_is_feasible() {
        let p = params();
        let me = Vec2::new(0.0, 0.0);
        for beta in [0.0, 0.1, 0.2] {
            for angle in 0..16 {
                let t = angle as f64 * std::f64::consts::PI / 8.0;
                let o = ObstacleState { position: Vec2::new(0.15 * t.cos(), 0.15 * t.sin()), max_speed: beta, speed_norm: SpeedNorm::L2 };
                let rows = vec![obstacle_row(me, &o, 0, &p)];
                let out = solve_exact(&rows, 0.2, -o.position).unwrap();
                assert!(matches!(out, ExactOutcome::Optimal { .. }), "beta {beta} angle {angle}: {out:?}");
            }
        }
    }

    #[test]
    fn corner_between_two_walls_with_goal_beyond_stops_at_the_corner() {
        let p = params();
        // Walls x = 1 and y = 1; robot exactly D_s from both; goal beyond the corner.
        let me = Vec2::new(0.85, 0.85);
        let walls = [Segment::new(Vec2::new(1.0, -1.0), Vec2::new(1.0, 1.0)), Segment::new(Vec2::new(-1.0, 1.0), Vec2::new(1.0, 1.0))];
        let rows: Vec<Row> = walls.iter().enumerate().map(|(s, w)| segment_row(me, w, RowKind::Wall { segment: s }, &p)).collect();
        let u_hat = nominal_input(me, Vec2::new(2.0, 2.0), 1.0, 0.2);
        assert_eq!(u_hat, Vec2::new(0.2, 0.2));
        let out = solve_exact(&rows, 0.2, u_hat).unwrap();
        let ExactOutcome::Optimal { u, nominal_kept } = out else {
            panic!("{out:?}");
        };
        assert!(!nominal_kept);
        assert!(u.norm() <= 1e-12, "u = {u}");
        assert_eq!(tight_rows(&rows, 0.2, u), vec![0, 1]);
        // Goal along the wall: slide along it.
        let u_hat = nominal_input(me, Vec2::new(0.85, -2.0), 1.0, 0.2);
        let out = solve_exact(&rows, 0.2, u_hat).unwrap();
        assert_eq!(out, ExactOutcome::Optimal { u: Vec2::new(0.0, -0.2), nominal_kept: true });
        assert_eq!(tight_rows(&rows, 0.2, Vec2::new(0.0, -0.2)), vec![0, 5]);
    }

    #[test]
    fn nominal_is_kept_when_safe() {
        let p = params();
        let me = Vec2::new(0.0, 0.0);
        let wall = Segment::new(Vec2::new(1.0, -1.0), Vec2::new(1.0, 1.0));
        let rows = vec![segment_row(me, &wall, RowKind::Wall { segment: 0 }, &p)];
        let u_hat = Vec2::new(0.2, 0.13);
        let out = solve_exact(&rows, 0.2, u_hat).unwrap();
        let ExactOutcome::Optimal { u, nominal_kept, .. } = out else { panic!("{out:?}") };
        assert!(nominal_kept);
        assert_eq!(u, u_hat);
    }

    #[test]
    fn projection_onto_a_line_and_onto_the_box() {
        // x + y <= 0 from (1, 1): projection (0, 0).
        let out = solve_exact(&[row(1.0, 1.0, 0.0)], 5.0, Vec2::new(1.0, 1.0)).unwrap();
        let ExactOutcome::Optimal { u, .. } = out else { panic!() };
        assert!(u.norm() < 1e-12);
        assert_eq!(tight_rows(&[row(1.0, 1.0, 0.0)], 5.0, u), vec![0]);
        // Nominal outside the box only: clipped.
        let out = solve_exact(&[], 1.0, Vec2::new(3.0, -0.5)).unwrap();
        let ExactOutcome::Optimal { u, .. } = out else { panic!() };
        assert_eq!(u, Vec2::new(1.0, -0.5));
        assert_eq!(tight_rows(&[], 1.0, u), vec![0]);
    }

    #[test]
    fn a_row_infeasible_with_the_box_gets_a_certificate_that_uses_the_box() {
        // u_x >= 2 with |u_x| <= 1.
        let out = solve_exact(&[row(-1.0, 0.0, -2.0)], 1.0, Vec2::zeros()).unwrap();
        let ExactOutcome::Infeasible { certificate } = out else { panic!("{out:?}") };
        assert!(certificate.verifies());
        assert!(certificate.terms.iter().any(|t| t.row.kind == RowKind::SpeedBox { side: BoxSide::XMax }));
    }

    #[test]
    fn three_rows_witness_a_triangle_that_is_empty() {
        // u_x >= 0.1, u_y >= 0.1, u_x + u_y <= 0.1.
        let rows = [row(-1.0, 0.0, -0.1), row(0.0, -1.0, -0.1), row(1.0, 1.0, 0.1)];
        let out = solve_exact(&rows, 1.0, Vec2::zeros()).unwrap();
        let ExactOutcome::Infeasible { certificate } = out else { panic!("{out:?}") };
        assert!(certificate.verifies());
        assert_eq!(certificate.terms.len(), 3);
        let (r, s) = certificate.combination();
        assert!(r.norm() < 1e-12 && s < 0.0);
    }

    #[test]
    fn zero_row_with_negative_bound_is_infeasible_alone() {
        let out = solve_exact(&[row(0.0, 0.0, -1.0)], 1.0, Vec2::zeros()).unwrap();
        let ExactOutcome::Infeasible { certificate } = out else { panic!("{out:?}") };
        assert_eq!(certificate.terms.len(), 1);
        assert!(certificate.verifies());
    }

    #[test]
    fn forged_certificates_do_not_verify() {
        let c = FarkasCertificate { terms: vec![FarkasTerm { index: 0, row: row(1.0, 0.0, 0.0), y: 1.0 }], alpha: 1.0 };
        assert!(!c.verifies());
        let c = FarkasCertificate {
            terms: vec![
                FarkasTerm { index: 0, row: row(1.0, 0.0, -1.0), y: -1.0 },
                FarkasTerm { index: 1, row: row(-1.0, 0.0, 3.0), y: -1.0 },
            ],
            alpha: 1.0,
        };
        assert!(!c.verifies());
    }

    /// The optimum found on the violated rows' lines is, where it is
    /// given, the enumeration's answer up to rounding: feasible within the
    /// tolerance, as near `u_hat` and at the same point, on random systems with
    /// repeated, antiparallel and zero rows (ties of distance among them),
    /// small integer rows (exact ties), nearly empty and empty ones, with
    /// every `b >= 0` or not; and never given for an empty polygon.
    #[test]
    fn the_optimum_on_the_violated_lines_is_the_nearest_feasible_candidate() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let (mut found, mut given, mut same_bits) = (0, 0, 0);
        for case in 0..8000 {
            let m = rng.gen_range(0..20);
            let nonnegative = case % 3 == 0;
            let b = |x: f64| if nonnegative { x.abs() } else { x };
            let mut rows: Vec<Row> = Vec::new();
            for _ in 0..m {
                let r = match rng.gen_range(0..6) {
                    0 if !rows.is_empty() => rows[rng.gen_range(0..rows.len())],
                    1 if !rows.is_empty() => {
                        let o = rows[rng.gen_range(0..rows.len())];
                        let off = rng.gen_range(-0.01..0.01);
                        row(-o.a.x, -o.a.y, b(-o.b + off))
                    }
                    2 => {
                        let c = rng.gen_range(-0.1..0.1);
                        row(0.0, 0.0, b(c))
                    }
                    3 => {
                        let c = rng.gen_range(-2..=2) as f64 * 0.1;
                        row(rng.gen_range(-2..=2) as f64, rng.gen_range(-2..=2) as f64, b(c))
                    }
                    _ => {
                        let c = rng.gen_range(-0.3..0.3);
                        row(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), b(c))
                    }
                };
                rows.push(r);
            }
            let alpha = [0.2, 1.0][case % 2];
            let u_hat = Vec2::new(rng.gen_range(-1.5..1.5), rng.gen_range(-1.5..1.5));
            let all = with_speed_box(&rows, alpha);
            let norms: Vec<f64> = all.iter().map(|r| r.a.norm()).collect();
            if feasible(&all, &norms, u_hat) {
                continue;
            }
            let in_order = nearest_in_order(&all, &norms, u_hat);
            found += usize::from(in_order.is_some());
            let Some(u) = on_violated_lines(&all, &norms, u_hat) else { continue };
            given += 1;
            let e = in_order.expect("a point that checks is a feasible candidate");
            assert!(max_relative_violation(&all, u) <= ACCEPT_TOL, "case {case}");
            let (d, de) = ((u - u_hat).norm_squared(), (e - u_hat).norm_squared());
            assert!((d - de).abs() <= 1e-9 * de + 1e-15, "case {case}: {d} against {de}");
            assert!((u - e).norm() <= 1e-6, "case {case}: {u:?} against {e:?}");
            same_bits += usize::from(u == e);
        }
        assert!(found > 1000, "feasible systems: {found}");
        assert!(given * 10 > found * 9, "the lines gave {given} of {found}");
        assert!(same_bits * 10 > given * 9, "the same bits in {same_bits} of {given}");
    }

    /// Beyond a corner of the box the optimum is the corner (a vertex of
    /// the two violated sides), beside it the projection onto the side.
    #[test]
    fn the_optimum_beyond_a_corner_is_the_corner_and_beside_it_the_side() {
        let all = with_speed_box(&[], 1.0);
        let norms: Vec<f64> = all.iter().map(|r| r.a.norm()).collect();
        assert_eq!(on_violated_lines(&all, &norms, Vec2::new(3.0, 2.0)), Some(Vec2::new(1.0, 1.0)));
        assert_eq!(on_violated_lines(&all, &norms, Vec2::new(3.0, 0.5)), Some(Vec2::new(1.0, 0.5)));
    }

    #[test]
    fn bad_input_is_an_error() {
        assert_eq!(solve_exact(&[row(f64::NAN, 0.0, 0.0)], 1.0, Vec2::zeros()), Err(QpInputError::NonFiniteRow { index: 0 }));
        assert!(solve_exact(&[], -1.0, Vec2::zeros()).is_err());
        assert!(solve_exact(&[], 1.0, Vec2::new(f64::INFINITY, 0.0)).is_err());
    }
}
