//! A block of the centralized QP (6) solved by a dual active-set method:
//! `min ||u - u_hat||^2  s.t.  a_k . u <= b_k` over the block's stacked
//! inputs, speed boxes included as rows. The method is Goldfarb and Idnani's
//! (D. Goldfarb, A. Idnani, "A numerically stable dual method for solving
//! strictly convex quadratic programs", Mathematical Programming 27, 1983)
//! for the identity Hessian, where its step directions are plain projections.
//!
//! Method. Start at `u_hat` (the unconstrained optimum) with no active row.
//! Repeatedly take the most violated row `p` (by its violation over `||a_p||`)
//! and move along `z = a_p - N r`, the part of `a_p` orthogonal to the active
//! normals `N` (`r` solves `N^T N r = N^T a_p`), which keeps every active row
//! active and lowers `a_p . u`; the multipliers move as `mu_N - t r`, `mu_p +
//! t`. The step stops when `p` is met (then `p` joins the active set) or when
//! an active multiplier reaches zero (that row leaves first). If `a_p` lies
//! in the span of the active normals and no multiplier can decrease, the rows
//! are infeasible. Every iterate is the optimum of the QP of the rows made
//! active so far, and the objective grows at each step, so the method ends.
//!
//! Size. Blocks of at most [`MAX_ROBOTS`] robots; larger ones return `None`.
//!
//! Trust. The answer is only returned when our own code re-checks the KKT
//! conditions on it: stationarity `u - u_hat + sum mu_k a_k = 0`, `mu >= 0`,
//! every row met and complementary slackness, each within a relative 1e-9.
//! Anything else (an iteration limit, an infeasible-looking system, a failed
//! check) returns `None`, and the caller falls back to clarabel; infeasibility
//! is never concluded here (the Farkas certificates of `exact_qp` and
//! `joint_farkas` prove it).

use super::constraints::{CentralizedProblem, JointRow};
use crate::geom::Vec2;

/// Relative tolerance of the KKT re-check and of "violated".
const TOL: f64 = 1e-9;

/// The largest block (robots) the method takes: its dense steps cost the
/// cube of the active rows, so larger blocks go to clarabel's sparse solver.
pub const MAX_ROBOTS: usize = 12;

/// One row over the stacked inputs: sparse coefficients and bound.
struct Half {
    coef: Vec<(usize, f64)>,
    b: f64,
    norm: f64,
}

impl Half {
    fn dot(&self, x: &[f64]) -> f64 {
        self.coef.iter().map(|&(k, c)| c * x[k]).sum()
    }
    fn dot_half(&self, other: &Half) -> f64 {
        self.coef.iter().map(|&(k, c)| c * other.coef.iter().filter(|o| o.0 == k).map(|o| o.1).sum::<f64>()).sum()
    }
    /// `1 + |b| + ||a|| ||x||`, with `x_norm = ||x||`.
    fn scale(&self, x_norm: f64) -> f64 {
        1.0 + self.b.abs() + self.norm * x_norm
    }
}

fn norm(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

fn halves(problem: &CentralizedProblem) -> Vec<Half> {
    let mut out: Vec<Half> = problem
        .rows
        .iter()
        .map(|r: &JointRow| {
            let mut coef = vec![(2 * r.i, r.a_i.x), (2 * r.i + 1, r.a_i.y)];
            if let Some((j, a)) = r.other {
                coef.extend([(2 * j, a.x), (2 * j + 1, a.y)]);
            }
            let norm = coef.iter().map(|c| c.1 * c.1).sum::<f64>().sqrt();
            Half { coef, b: r.b, norm }
        })
        .collect();
    for (i, &alpha) in problem.alphas.iter().enumerate() {
        for (k, sign) in [(2 * i, 1.0), (2 * i, -1.0), (2 * i + 1, 1.0), (2 * i + 1, -1.0)] {
            out.push(Half { coef: vec![(k, sign)], b: alpha, norm: 1.0 });
        }
    }
    out
}

/// Solves `m r = v` for the small symmetric positive definite `m` (row-major,
/// `q x q`) by Gaussian elimination with partial pivoting; `None` when singular.
fn solve_dense(mut m: Vec<f64>, mut v: Vec<f64>, q: usize) -> Option<Vec<f64>> {
    for c in 0..q {
        let piv = (c..q).max_by(|&a, &b| m[a * q + c].abs().total_cmp(&m[b * q + c].abs()))?;
        if !(m[piv * q + c].abs() > 1e-300) {
            return None;
        }
        if piv != c {
            for k in 0..q {
                m.swap(c * q + k, piv * q + k);
            }
            v.swap(c, piv);
        }
        for r in c + 1..q {
            let f = m[r * q + c] / m[c * q + c];
            for k in c..q {
                m[r * q + k] -= f * m[c * q + k];
            }
            v[r] -= f * v[c];
        }
    }
    for c in (0..q).rev() {
        let s: f64 = (c + 1..q).map(|k| m[c * q + k] * v[k]).sum();
        v[c] = (v[c] - s) / m[c * q + c];
    }
    Some(v)
}

/// The block's optimal inputs, KKT-checked (module comment), or `None`.
pub fn solve_block(problem: &CentralizedProblem) -> Option<Vec<Vec2>> {
    let n = problem.alphas.len();
    if problem.u_hat.len() != n || n == 0 || n > MAX_ROBOTS {
        return None;
    }
    let rows = halves(problem);
    let x0: Vec<f64> = problem.u_hat.iter().flat_map(|u| [u.x, u.y]).collect();
    let mut x = x0.clone();
    // Active rows and their multipliers.
    let mut active: Vec<usize> = Vec::new();
    let mut mu: Vec<f64> = Vec::new();
    let limit = 4 * rows.len() + 16;
    let mut iterations = 0;
    loop {
        let x_norm = norm(&x);
        let p = (0..rows.len())
            .filter(|k| !active.contains(k))
            .map(|k| (k, (rows[k].dot(&x) - rows[k].b) / rows[k].scale(x_norm)))
            .filter(|&(_, v)| v > 0.1 * TOL)
            .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))
            .map(|(k, _)| k);
        let Some(p) = p else { break };
        let mut mu_p = 0.0;
        loop {
            iterations += 1;
            if iterations > limit {
                return None;
            }
            let q = active.len();
            let gram: Vec<f64> = (0..q * q).map(|e| rows[active[e / q]].dot_half(&rows[active[e % q]])).collect();
            let rhs: Vec<f64> = active.iter().map(|&k| rows[k].dot_half(&rows[p])).collect();
            let r = if q == 0 { Vec::new() } else { solve_dense(gram, rhs, q)? };
            // z = a_p - N r, dense.
            let mut z = vec![0.0; x.len()];
            for &(k, c) in &rows[p].coef {
                z[k] += c;
            }
            for (&k, &rk) in active.iter().zip(&r) {
                for &(idx, c) in &rows[k].coef {
                    z[idx] -= rk * c;
                }
            }
            let zz: f64 = z.iter().map(|v| v * v).sum();
            // The first active multiplier to reach zero.
            let block = (0..q).filter(|&k| r[k] > 0.0).map(|k| (k, mu[k] / r[k])).min_by(|a, b| a.1.total_cmp(&b.1));
            let dependent = !(zz > 1e-24 * rows[p].norm * rows[p].norm);
            let t2 = if dependent { f64::INFINITY } else { (rows[p].dot(&x) - rows[p].b) / zz };
            let t1 = block.map_or(f64::INFINITY, |b| b.1);
            if dependent && block.is_none() {
                return None;
            }
            let t = t1.min(t2);
            if !t.is_finite() || t < 0.0 {
                return None;
            }
            if !dependent {
                for (xi, zi) in x.iter_mut().zip(&z) {
                    *xi -= t * zi;
                }
            }
            for (m, rk) in mu.iter_mut().zip(&r) {
                *m -= t * rk;
            }
            mu_p += t;
            if t2 <= t1 {
                active.push(p);
                mu.push(mu_p);
                break;
            }
            let (drop, _) = block?;
            active.remove(drop);
            mu.remove(drop);
        }
    }
    kkt_holds(&rows, &x0, &x, &active, &mu).then(|| (0..n).map(|i| Vec2::new(x[2 * i], x[2 * i + 1])).collect())
}

/// The KKT re-check of the module comment.
///
/// Stationarity is measured against the size of the vectors it balances
/// (`u`, `u_hat` and `sum mu_k a_k`, not each term), so large multipliers
/// that cancel cannot loosen it; rounding in forming the sum is allowed for
/// separately at 1e-14 of `sum |mu_k| ||a_k||`.
fn kkt_holds(rows: &[Half], x0: &[f64], x: &[f64], active: &[usize], mu: &[f64]) -> bool {
    let x_norm = norm(x);
    let mut pull = vec![0.0; x.len()];
    let mut spread = 0.0;
    for (&k, &m) in active.iter().zip(mu) {
        if !(m >= -TOL) {
            return false;
        }
        for &(idx, c) in &rows[k].coef {
            pull[idx] += m * c;
        }
        spread += m.abs() * rows[k].norm;
        let slack = rows[k].dot(x) - rows[k].b;
        if !(m.abs() * slack.abs() <= TOL * rows[k].scale(x_norm) * (1.0 + m.abs())) {
            return false;
        }
    }
    let size = x.iter().chain(x0).chain(&pull).map(|v| v.abs()).fold(1.0, f64::max);
    let stationary = x.iter().zip(x0).zip(&pull).all(|((a, b), p)| (a - b + p).abs() <= TOL * size + 1e-14 * spread);
    stationary && rows.iter().all(|r| r.dot(x) - r.b <= TOL * r.scale(x_norm))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::barrier::clarabel_qp::solve_centralized;
    use crate::barrier::constraints::{centralized_problem, BarrierParams, Environment};
    use rand::{Rng, SeedableRng};

    /// A random centralized problem without walls: `n` robots uniform in a
    /// square of side `side`, pairwise `spacing` apart, nominal inputs
    /// uniform in `[-u_max, u_max]^2`, `D_s` 0.15, gamma 50, alpha 0.2.
    pub(crate) fn random_problem(rng: &mut rand_chacha::ChaCha8Rng, n: usize, side: f64, spacing: f64, u_max: f64) -> CentralizedProblem {
        let params = BarrierParams { safety_distance: 0.15, gamma: 50.0, sensing_radius: None, nominal_gain: 1.0 };
        let env = Environment { obstacles: &[], walls: &[], discs: &[] };
        let mut pos: Vec<Vec2> = Vec::new();
        while pos.len() < n {
            let p = Vec2::new(rng.gen_range(0.0..side), rng.gen_range(0.0..side));
            if pos.iter().all(|q| (p - q).norm() >= spacing) {
                pos.push(p);
            }
        }
        let u_hat: Vec<Vec2> = (0..n).map(|_| Vec2::new(rng.gen_range(-u_max..u_max), rng.gen_range(-u_max..u_max))).collect();
        centralized_problem(&pos, &vec![0.2; n], &u_hat, &env, &[], &params)
    }

    /// On random crowded centralized problems (pairs in contact, walls none,
    /// boxes active) the dual method agrees with clarabel's optimum and
    /// never returns an input that breaks a row.
    #[test]
    fn the_dual_method_agrees_with_clarabel_on_random_blocks() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut solved = 0;
        for case in 0..300 {
            let prob = random_problem(&mut rng, 2 + case % 5, 0.6, 0.151, 0.3);
            let Some(u) = solve_block(&prob) else { continue };
            solved += 1;
            assert!(crate::barrier::constraints::joint_max_relative_violation(&prob, &u) <= 1e-9, "case {case}");
            let whole = solve_centralized(&prob).unwrap();
            assert!(whole.accepted(), "case {case}");
            for (a, b) in u.iter().zip(&whole.u) {
                assert!((a - b).norm() < 1e-6, "case {case}: {a} vs {b}");
            }
        }
        assert!(solved >= 290, "the dual method gave up on {} of 300", 300 - solved);
    }

    /// The re-check refuses a point whose stationarity only holds by large
    /// multipliers that cancel: rows (1, 1e-10) u <= 0 and (-1, 1e-10) u <= 0
    /// at multipliers 1e8 each leave a residual of 0.07 in y.
    #[test]
    fn cancelling_multipliers_do_not_pass_the_kkt_check() {
        let half = |a: f64| Half { coef: vec![(0, a), (1, 1e-10)], b: 0.0, norm: (a * a + 1e-20).sqrt() };
        let rows = [half(1.0), half(-1.0)];
        assert!(!kkt_holds(&rows, &[0.0, -0.05], &[0.0, 0.0], &[0, 1], &[1e8, 1e8]));
        // The true optimum (u_hat itself, no row active) passes.
        assert!(kkt_holds(&rows, &[0.0, -0.05], &[0.0, -0.05], &[], &[]));
    }

    /// Two robots driven into each other: the pair row is active and both
    /// slow down symmetrically.
    #[test]
    fn two_robots_driven_together_share_the_pair_row() {
        let params = BarrierParams { safety_distance: 0.15, gamma: 50.0, sensing_radius: None, nominal_gain: 1.0 };
        let env = Environment { obstacles: &[], walls: &[], discs: &[] };
        let pos = [Vec2::new(0.0, 0.0), Vec2::new(0.16, 0.0)];
        let u_hat = [Vec2::new(0.2, 0.0), Vec2::new(-0.2, 0.0)];
        let prob = centralized_problem(&pos, &[0.2, 0.2], &u_hat, &env, &[], &params);
        let u = solve_block(&prob).expect("solved");
        assert!((u[0].x + u[1].x).abs() < 1e-12 && u[0].x > 0.0 && u[0].x < 0.2, "{u:?}");
        let row = &prob.rows[0];
        assert!((row.value(&u) - row.b).abs() <= 1e-12 * (1.0 + row.b.abs()), "the pair row is active");
    }
}
