//! The centralized QP (6) solved by independent blocks: the objective
//! `sum ||u_i - u_hat_i||^2` is separable and a row couples at most the two
//! robots of a pair row, so the QP splits exactly into the connected
//! components of the graph whose edges are the pair rows that can be active
//! (after pruning, see `constraints`). A robot alone in its component is the
//! 2-variable QP of `exact_qp` (exact, with a Farkas certificate when
//! infeasible); a larger component whose nominal inputs satisfy every one of
//! its rows and boxes exactly keeps them (they are its unique optimum); any
//! other component is a smaller centralized QP, solved by the dual
//! active-set method of `dual_qp` (exact up to rounding, KKT re-checked) and
//! by clarabel when that gives no checked answer.
//! The assembled input is accepted only after the residual re-check of the
//! whole problem (`joint_max_relative_violation`).
//!
//! This is how the campaign runs the centralized controller fast; the
//! independent re-check solves the undivided 2N QP with clarabel.

use super::clarabel_qp::{solve_centralized, CLARABEL_ACCEPT_TOL};
use super::constraints::{joint_max_relative_violation, CentralizedProblem, JointKind, JointRow, Row, RowKind};
use super::exact_qp::{solve_exact, ExactOutcome, FarkasCertificate};
use crate::geom::Vec2;

#[derive(Clone, Debug, PartialEq)]
pub enum BlockOutcome {
    /// The assembled input, re-checked on the whole problem.
    Solved { u: Vec<Vec2> },
    /// A single robot's block is infeasible, with its verifying certificate.
    Infeasible { robot: usize, certificate: FarkasCertificate },
    /// Some block failed without a proof, or the re-check rejected the input.
    Failed,
}

fn find(p: &mut [usize], x: usize) -> usize {
    let mut r = x;
    while p[r] != r {
        r = p[r];
    }
    r
}

/// The block of every robot: the smallest robot index of its connected
/// component in the graph of the pair rows of `problem` (see the module comment).
pub fn block_roots(problem: &CentralizedProblem) -> Vec<usize> {
    let n = problem.alphas.len();
    let mut parent: Vec<usize> = (0..n).collect();
    for r in &problem.rows {
        if let Some((j, _)) = r.other {
            if r.i < n && j < n {
                let (a, b) = (find(&mut parent, r.i), find(&mut parent, j));
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    (0..n).map(|i| find(&mut parent, i)).collect()
}

/// Solves `problem` block by block; see the module comment.
pub fn solve_by_blocks(problem: &CentralizedProblem) -> BlockOutcome {
    let n = problem.alphas.len();
    if problem.u_hat.len() != n {
        return BlockOutcome::Failed;
    }
    let roots = block_roots(problem);
    let mut u = vec![Vec2::zeros(); n];
    for root in 0..n {
        let members: Vec<usize> = (0..n).filter(|&i| roots[i] == root).collect();
        if members.is_empty() {
            continue;
        }
        let rows: Vec<&JointRow> = problem.rows.iter().filter(|r| roots.get(r.i) == Some(&root)).collect();
        if let [i] = members[..] {
            let own: Vec<Row> = rows
                .iter()
                .map(|r| Row {
                    a: r.a_i,
                    b: r.b,
                    kind: match r.kind {
                        JointKind::Own { kind, .. } => kind,
                        JointKind::Pair { j, .. } => RowKind::Robot { j },
                    },
                })
                .collect();
            match solve_exact(&own, problem.alphas[i], problem.u_hat[i]) {
                Ok(ExactOutcome::Optimal { u: ui, .. }) => u[i] = ui,
                Ok(ExactOutcome::Infeasible { certificate }) => return BlockOutcome::Infeasible { robot: i, certificate },
                _ => return BlockOutcome::Failed,
            }
        } else if rows.iter().all(|r| r.value(&problem.u_hat) <= r.b)
            && members.iter().all(|&m| problem.u_hat[m].amax() <= problem.alphas[m])
        {
            // The nominal inputs satisfy every row and box of the block
            // exactly: they are the block's unique optimum (objective 0).
            for &m in &members {
                u[m] = problem.u_hat[m];
            }
        } else {
            let index = |k: usize| members.iter().position(|&m| m == k).unwrap_or(0);
            let sub = CentralizedProblem {
                u_hat: members.iter().map(|&m| problem.u_hat[m]).collect(),
                alphas: members.iter().map(|&m| problem.alphas[m]).collect(),
                rows: rows.iter().map(|r| JointRow { i: index(r.i), other: r.other.map(|(j, a)| (index(j), a)), ..**r }).collect(),
            };
            let solved = match super::dual_qp::solve_block(&sub) {
                Some(v) => v,
                None => match solve_centralized(&sub) {
                    Ok(o) if o.accepted() => o.u,
                    _ => return BlockOutcome::Failed,
                },
            };
            for (k, &m) in members.iter().enumerate() {
                u[m] = solved[k];
            }
        }
    }
    if joint_max_relative_violation(problem, &u) <= CLARABEL_ACCEPT_TOL {
        BlockOutcome::Solved { u }
    } else {
        BlockOutcome::Failed
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::barrier::dual_qp::tests::random_problem;
    use rand::SeedableRng;

    #[test]
    fn blocks_agree_with_the_undivided_qp() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut coupled = 0;
        for _ in 0..40 {
            let prob = random_problem(&mut rng, 6, 1.5, 0.15, 0.2);
            coupled += prob.rows.iter().filter(|r| r.other.is_some()).count();
            let whole = solve_centralized(&prob).unwrap();
            assert!(whole.accepted());
            let BlockOutcome::Solved { u } = solve_by_blocks(&prob) else { panic!("blocks failed") };
            for (a, b) in u.iter().zip(&whole.u) {
                assert!((a - b).norm() < 1e-5, "{a} vs {b}");
            }
        }
        assert!(coupled > 0, "the test never coupled two robots");
    }
}
