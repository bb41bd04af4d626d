//! The barrier QPs solved by the Clarabel interior-point solver
//! (Goulart and Chen, "Clarabel: An interior-point solver for conic programs
//! with quadratic objectives", 2024): the decentralized 2-variable QP of
//! section 3.3.3 and the centralized 2N-variable QP (6) of section 3.3.2 of
//! docs/reference.md.
//!
//! Form: `min 1/2 x^T P x + q^T x` with `P = 2I`, `q = -2 u_hat` (the QP's
//! `||u - u_hat||^2` up to a constant), rows `A x + s = b`, `s` in the
//! nonnegative cone; the speed box is 4 rows per robot. The centralized matrix
//! is sparse (one or two 2-entry blocks per row).
//!
//! Edge: this is the only file that touches clarabel. Clarabel's status is
//! returned as a value ([`ClarabelStatus`]) and is never taken as proof of
//! anything: after every solve the residuals of every row are recomputed by
//! our own code (`max_relative_violation`), and infeasibility is only ever
//! proved by the Farkas certificates of `exact_qp`.

use super::constraints::{joint_max_relative_violation, max_relative_violation, speed_box_rows, CentralizedProblem, Row};
use super::exact_qp::{with_speed_box, QpInputError};
use crate::geom::Vec2;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

/// Clarabel's termination status, as data.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClarabelStatus {
    Unsolved,
    Solved,
    AlmostSolved,
    PrimalInfeasible,
    AlmostPrimalInfeasible,
    DualInfeasible,
    AlmostDualInfeasible,
    MaxIterations,
    MaxTime,
    NumericalError,
    InsufficientProgress,
    CallbackTerminated,
}

impl ClarabelStatus {
    fn from_solver(s: SolverStatus) -> Self {
        match s {
            SolverStatus::Unsolved => ClarabelStatus::Unsolved,
            SolverStatus::Solved => ClarabelStatus::Solved,
            SolverStatus::AlmostSolved => ClarabelStatus::AlmostSolved,
            SolverStatus::PrimalInfeasible => ClarabelStatus::PrimalInfeasible,
            SolverStatus::AlmostPrimalInfeasible => ClarabelStatus::AlmostPrimalInfeasible,
            SolverStatus::DualInfeasible => ClarabelStatus::DualInfeasible,
            SolverStatus::AlmostDualInfeasible => ClarabelStatus::AlmostDualInfeasible,
            SolverStatus::MaxIterations => ClarabelStatus::MaxIterations,
            SolverStatus::MaxTime => ClarabelStatus::MaxTime,
            SolverStatus::NumericalError => ClarabelStatus::NumericalError,
            SolverStatus::InsufficientProgress => ClarabelStatus::InsufficientProgress,
            SolverStatus::CallbackTerminated => ClarabelStatus::CallbackTerminated,
        }
    }

    /// Solved or almost solved: the solver claims a solution (still to be re-checked).
    pub fn claims_solution(self) -> bool {
        matches!(self, ClarabelStatus::Solved | ClarabelStatus::AlmostSolved)
    }

    /// The solver claims (possibly at reduced accuracy) the rows are infeasible.
    pub fn claims_infeasible(self) -> bool {
        matches!(self, ClarabelStatus::PrimalInfeasible | ClarabelStatus::AlmostPrimalInfeasible)
    }
}

/// Relative violation up to which a clarabel solution is accepted; looser
/// than the exact solver's because clarabel stops at feasibility tolerance 1e-8.
pub const CLARABEL_ACCEPT_TOL: f64 = 1e-7;

/// A 2-variable solve.
#[derive(Clone, Debug, PartialEq)]
pub struct ClarabelOutcome {
    pub status: ClarabelStatus,
    /// The solver's last iterate (meaningful when the status claims a solution).
    pub u: Vec2,
    /// Recomputed by us over every row and the box.
    pub max_relative_violation: f64,
    pub iterations: u32,
}

impl ClarabelOutcome {
    /// The status claims a solution and our residual re-check confirms it.
    pub fn accepted(&self) -> bool {
        self.status.claims_solution() && self.max_relative_violation <= CLARABEL_ACCEPT_TOL
    }
}

/// A centralized solve.
#[derive(Clone, Debug, PartialEq)]
pub struct CentralizedOutcome {
    pub status: ClarabelStatus,
    pub u: Vec<Vec2>,
    /// Recomputed by us over every row and every box.
    pub max_relative_violation: f64,
    pub iterations: u32,
    /// Number of constraint rows passed to the solver (boxes included).
    pub solver_rows: usize,
    /// Clarabel's dual multipliers of `problem.rows` (boxes left out): the
    /// candidate Farkas certificate when it claims infeasibility, which
    /// [`crate::barrier::joint_farkas::JointFarkas`] verifies itself.
    pub dual: Vec<f64>,
}

impl CentralizedOutcome {
    pub fn accepted(&self) -> bool {
        self.status.claims_solution() && self.max_relative_violation <= CLARABEL_ACCEPT_TOL
    }
}

fn settings() -> DefaultSettings<f64> {
    // The default gap tolerance (1e-8) bounds the objective, and with a
    // quadratic objective the input only to about its square root (1e-4 seen
    // on degenerate cases); tighter gaps give inputs accurate to ~1e-7.
    DefaultSettings { verbose: false, tol_gap_abs: 1e-12, tol_gap_rel: 1e-12, tol_feas: 1e-10, max_iter: 100, ..DefaultSettings::default() }
}

fn finite(v: Vec2) -> bool {
    v.x.is_finite() && v.y.is_finite()
}

/// Builds a CSC matrix from (row, col, value) triplets, dropping zeros.
fn csc(m: usize, n: usize, entries: Vec<(usize, usize, f64)>) -> CscMatrix<f64> {
    let entries: Vec<_> = entries.into_iter().filter(|e| e.2 != 0.0).collect();
    let (mut i, mut j, mut v) = (Vec::new(), Vec::new(), Vec::new());
    for (r, c, x) in entries {
        i.push(r);
        j.push(c);
        v.push(x);
    }
    CscMatrix::new_from_triplets(m, n, i, j, v)
}

/// Status, primal `x`, dual `z` (one multiplier per constraint row; on a
/// primal-infeasibility claim, clarabel's certificate), iterations.
type RunResult = (ClarabelStatus, Vec<f64>, Vec<f64>, u32);

fn run(n: usize, q: Vec<f64>, a: CscMatrix<f64>, b: Vec<f64>) -> Result<RunResult, QpInputError> {
    let p = CscMatrix::new(n, n, (0..=n).collect(), (0..n).collect(), vec![2.0; n]);
    let cones = [SupportedConeT::NonnegativeConeT(b.len())];
    let mut solver =
        DefaultSolver::new(&p, &q, &a, &b, &cones, settings()).map_err(|e| QpInputError::SolverRejected { message: e.to_string() })?;
    solver.solve();
    let s = &solver.solution;
    Ok((ClarabelStatus::from_solver(s.status), s.x.clone(), s.z.clone(), s.iterations))
}

/// The 2-variable QP `min ||u - u_hat||^2` s.t. `rows`, `|u|_inf <= alpha`.
pub fn solve_clarabel(rows: &[Row], alpha: f64, u_hat: Vec2) -> Result<ClarabelOutcome, QpInputError> {
    if !(alpha.is_finite() && alpha >= 0.0) {
        return Err(QpInputError::BadSpeedBound { alpha });
    }
    if !finite(u_hat) {
        return Err(QpInputError::NonFiniteNominal);
    }
    if let Some(index) = rows.iter().position(|r| !(finite(r.a) && r.b.is_finite())) {
        return Err(QpInputError::NonFiniteRow { index });
    }
    let all = with_speed_box(rows, alpha);
    let mut entries = Vec::with_capacity(2 * all.len());
    for (k, r) in all.iter().enumerate() {
        entries.push((k, 0, r.a.x));
        entries.push((k, 1, r.a.y));
    }
    let a = csc(all.len(), 2, entries);
    let b = all.iter().map(|r| r.b).collect();
    let (status, x, _, iterations) = run(2, vec![-2.0 * u_hat.x, -2.0 * u_hat.y], a, b)?;
    let u = match x.as_slice() {
        [ux, uy] => Vec2::new(*ux, *uy),
        _ => Vec2::new(f64::NAN, f64::NAN),
    };
    let v = if finite(u) { max_relative_violation(&all, u) } else { f64::INFINITY };
    Ok(ClarabelOutcome { status, u, max_relative_violation: v, iterations })
}

/// The centralized QP (6) over all robots' inputs, `x = [u_1; ...; u_N]`.
pub fn solve_centralized(problem: &CentralizedProblem) -> Result<CentralizedOutcome, QpInputError> {
    let n = problem.alphas.len();
    if problem.u_hat.len() != n {
        return Err(QpInputError::DimensionMismatch);
    }
    if let Some(&alpha) = problem.alphas.iter().find(|a| !(a.is_finite() && **a >= 0.0)) {
        return Err(QpInputError::BadSpeedBound { alpha });
    }
    if problem.u_hat.iter().any(|u| !finite(*u)) {
        return Err(QpInputError::NonFiniteNominal);
    }
    let mut entries = Vec::with_capacity(4 * problem.rows.len() + 8 * n);
    let mut b = Vec::with_capacity(problem.rows.len() + 4 * n);
    for (k, r) in problem.rows.iter().enumerate() {
        let ok = finite(r.a_i) && r.b.is_finite() && r.other.is_none_or(|(_, a)| finite(a));
        let in_range = r.i < n && r.other.is_none_or(|(j, _)| j < n && j != r.i);
        if !(ok && in_range) {
            return Err(QpInputError::NonFiniteRow { index: k });
        }
        entries.push((k, 2 * r.i, r.a_i.x));
        entries.push((k, 2 * r.i + 1, r.a_i.y));
        if let Some((j, a)) = r.other {
            entries.push((k, 2 * j, a.x));
            entries.push((k, 2 * j + 1, a.y));
        }
        b.push(r.b);
    }
    for (i, &alpha) in problem.alphas.iter().enumerate() {
        for r in speed_box_rows(alpha) {
            let k = b.len();
            entries.push((k, 2 * i, r.a.x));
            entries.push((k, 2 * i + 1, r.a.y));
            b.push(r.b);
        }
    }
    let m = b.len();
    let a = csc(m, 2 * n, entries);
    let q = problem.u_hat.iter().flat_map(|u| [-2.0 * u.x, -2.0 * u.y]).collect();
    let (status, x, z, iterations) = run(2 * n, q, a, b)?;
    let u: Vec<Vec2> = x.chunks_exact(2).map(|c| Vec2::new(c[0], c[1])).collect();
    let v = if u.len() == n && u.iter().all(|v| finite(*v)) { joint_max_relative_violation(problem, &u) } else { f64::INFINITY };
    let dual = z.get(..problem.rows.len()).map(<[f64]>::to_vec).unwrap_or_default();
    Ok(CentralizedOutcome { status, u, max_relative_violation: v, iterations, solver_rows: m, dual })
}

/// The least-violation input of a problem whose rows cannot all hold: the
/// inputs in the speed boxes minimizing `t >= 0` with `row(u) - b <= t` for
/// every row (an LP in `2N + 1` variables; the nominal inputs play no part).
/// `None` when clarabel does not report a solution.
pub fn solve_least_violation(problem: &CentralizedProblem) -> Option<Vec<Vec2>> {
    let n = problem.alphas.len();
    let t = 2 * n;
    let mut entries = Vec::with_capacity(5 * problem.rows.len() + 8 * n + 1);
    let mut b = Vec::with_capacity(problem.rows.len() + 4 * n + 1);
    for r in &problem.rows {
        let ok = finite(r.a_i) && r.b.is_finite() && r.other.is_none_or(|(j, a)| finite(a) && j < n) && r.i < n;
        if !ok {
            return None;
        }
        let k = b.len();
        entries.extend([(k, 2 * r.i, r.a_i.x), (k, 2 * r.i + 1, r.a_i.y), (k, t, -1.0)]);
        if let Some((j, a)) = r.other {
            entries.extend([(k, 2 * j, a.x), (k, 2 * j + 1, a.y)]);
        }
        b.push(r.b);
    }
    for (i, &alpha) in problem.alphas.iter().enumerate() {
        if !(alpha.is_finite() && alpha >= 0.0) {
            return None;
        }
        for r in speed_box_rows(alpha) {
            let k = b.len();
            entries.extend([(k, 2 * i, r.a.x), (k, 2 * i + 1, r.a.y)]);
            b.push(r.b);
        }
    }
    let k = b.len();
    entries.push((k, t, -1.0));
    b.push(0.0);
    let a = csc(b.len(), t + 1, entries);
    let p = CscMatrix::zeros((t + 1, t + 1));
    let mut q = vec![0.0; t + 1];
    q[t] = 1.0;
    let cones = [SupportedConeT::NonnegativeConeT(b.len())];
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings()).ok()?;
    solver.solve();
    let s = &solver.solution;
    if !ClarabelStatus::from_solver(s.status).claims_solution() {
        return None;
    }
    // Clipped into the boxes: the solver's last digits may leave them.
    let u: Vec<Vec2> = (0..n)
        .map(|i| {
            let a = problem.alphas[i];
            Vec2::new(s.x[2 * i].clamp(-a, a), s.x[2 * i + 1].clamp(-a, a))
        })
        .collect();
    u.iter().all(|v| finite(*v)).then_some(u)
}
