//! What a robot does when its barrier QP has no solution: the plan's
//! `controller.fallback`. `stop` applies zero input; `least_violation`
//! applies the input in the speed box that minimizes the largest violation
//! `a . u - b` of the rows (decentralized: the robot's own rows; centralized:
//! every row of the team's joint problem, all robots together), an LP solved
//! by clarabel. When that LP has no reported solution the robot stops.
//!
//! Neither input is certified safe: the fallback is what runs, and the
//! checks that use it (the simulation) measure what it costs.
//!
//! Edge: pure computation on rows.

use super::clarabel_qp::solve_least_violation;
use super::constraints::{CentralizedProblem, JointKind, JointRow, Row};
use crate::geom::Vec2;
use crate::plan::Fallback;

/// The fallback input of one robot with its own rows (decentralized mode).
pub fn own_input(fallback: Fallback, rows: &[Row], alpha: f64) -> Vec2 {
    match fallback {
        Fallback::Stop => Vec2::zeros(),
        Fallback::LeastViolation => {
            let joint = rows
                .iter()
                .map(|r| JointRow { i: 0, a_i: r.a, other: None, b: r.b, kind: JointKind::Own { i: 0, kind: r.kind } })
                .collect();
            let problem = CentralizedProblem { u_hat: vec![Vec2::zeros()], alphas: vec![alpha], rows: joint };
            solve_least_violation(&problem).and_then(|u| u.first().copied()).unwrap_or_else(Vec2::zeros)
        }
    }
}

/// The fallback inputs of a centralized team, all robots together.
pub fn joint_inputs(fallback: Fallback, problem: &CentralizedProblem) -> Vec<Vec2> {
    let n = problem.alphas.len();
    match fallback {
        Fallback::Stop => vec![Vec2::zeros(); n],
        Fallback::LeastViolation => solve_least_violation(problem).filter(|u| u.len() == n).unwrap_or_else(|| vec![Vec2::zeros(); n]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::barrier::constraints::RowKind;

    fn row(ax: f64, ay: f64, b: f64) -> Row {
        Row { a: Vec2::new(ax, ay), b, kind: RowKind::Disc { k: 0 } }
    }

    #[test]
    fn stop_is_zero_and_least_violation_balances_opposing_rows() {
        // u_x <= -0.3 and -u_x <= -0.1 (u_x >= 0.1) cannot both hold; the
        // largest violation is smallest at u_x = -0.1, where both are off by 0.2.
        let rows = [row(1.0, 0.0, -0.3), row(-1.0, 0.0, -0.1)];
        assert_eq!(own_input(Fallback::Stop, &rows, 0.2), Vec2::zeros());
        let u = own_input(Fallback::LeastViolation, &rows, 0.2);
        assert!((u.x + 0.1).abs() < 1e-6, "{u:?}");
        let worst = rows.iter().map(|r| r.a.dot(&u) - r.b).fold(f64::NEG_INFINITY, f64::max);
        assert!((worst - 0.2).abs() < 1e-6, "{worst}");
    }

    #[test]
    fn least_violation_stays_in_the_speed_box() {
        // One row that only a speed of 1 would satisfy: the box caps it at alpha.
        let u = own_input(Fallback::LeastViolation, &[row(-1.0, 0.0, -1.0)], 0.2);
        assert!((u.x - 0.2).abs() < 1e-7 && u.y.abs() <= 0.2 + 1e-12, "{u:?}");
    }

    #[test]
    fn joint_least_violation_moves_both_robots() {
        // Robots 0 and 1 must separate along x faster than the boxes allow:
        // -u0x + u1x <= -0.5; the best is u0 = (0.2, _), u1 = (-0.2, _).
        let r = JointRow {
            i: 0,
            a_i: Vec2::new(-1.0, 0.0),
            other: Some((1, Vec2::new(1.0, 0.0))),
            b: -0.5,
            kind: JointKind::Pair { i: 0, j: 1 },
        };
        let p = CentralizedProblem { u_hat: vec![Vec2::zeros(); 2], alphas: vec![0.2, 0.2], rows: vec![r] };
        let u = joint_inputs(Fallback::LeastViolation, &p);
        assert!((u[0].x - 0.2).abs() < 1e-6 && (u[1].x + 0.2).abs() < 1e-6, "{u:?}");
        assert_eq!(joint_inputs(Fallback::Stop, &p), vec![Vec2::zeros(); 2]);
    }
}
