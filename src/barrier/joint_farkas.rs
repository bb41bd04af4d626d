//! Infeasibility of the centralized QP (6) as a whole: an LP Farkas
//! certificate over all its rows and the robots' speed boxes.
//!
//! The system is `sum_t a_t . u_{robot_t} <= b` for every row of the
//! [`CentralizedProblem`] and `|u_i|_inf <= alpha_i` for every robot. For
//! multipliers `y >= 0` on the rows, let `g_i = sum_k y_k a_{k,i}` (row k's
//! coefficient on robot i) and `s = sum_k y_k b_k`. Every feasible input
//! satisfies `sum_i g_i . u_i <= s`, while the boxes give
//! `sum_i g_i . u_i >= -sum_i alpha_i |g_i|_1`. So
//! `margin = -s - sum_i alpha_i |g_i|_1 > 0` proves that no input of the
//! team satisfies every row (the box multipliers are the optimal ones,
//! implicitly). By LP duality such a `y` exists whenever the system is
//! infeasible, and this is what lets a joint conflict be decided when no
//! single robot's own rows are infeasible (a robot pressed by a neighbour
//! against a wall while an obstacle presses the neighbour).
//!
//! The multipliers come from clarabel's dual (an interior-point method, so
//! approximate); the certificate is whatever they prove: the margin is
//! recomputed from the rows' own numbers and must exceed a bound on the
//! rounding of that sum, `4 (m + 2) eps` times the sum of the magnitudes
//! involved, for `m` terms.

use super::constraints::{box_max, CentralizedProblem, JointRow};
use crate::geom::Vec2;

/// Multipliers on rows of a centralized problem.
#[derive(Clone, Debug, PartialEq)]
pub struct JointFarkas {
    /// `(row, y)` with the row copied from the problem (so the certificate
    /// stands on its own) and `y > 0`.
    pub terms: Vec<(JointRow, f64)>,
    /// The speed bound of every robot of the problem.
    pub alphas: Vec<f64>,
}

impl JointFarkas {
    /// The candidate from solver multipliers `dual` (one per row of
    /// `problem`); negative and zero multipliers are dropped. `None` when
    /// nothing is left or the lengths disagree.
    pub fn from_dual(problem: &CentralizedProblem, dual: &[f64]) -> Option<JointFarkas> {
        if dual.len() != problem.rows.len() {
            return None;
        }
        let terms: Vec<(JointRow, f64)> =
            problem.rows.iter().zip(dual).filter(|(_, &y)| y > 0.0 && y.is_finite()).map(|(r, &y)| (*r, y)).collect();
        (!terms.is_empty()).then(|| JointFarkas { terms, alphas: problem.alphas.clone() })
    }

    /// `(g_i for every robot, s)`.
    pub fn combination(&self) -> (Vec<Vec2>, f64) {
        let mut g = vec![Vec2::zeros(); self.alphas.len()];
        let mut s = 0.0;
        for (r, y) in &self.terms {
            if let Some(gi) = g.get_mut(r.i) {
                *gi += r.a_i * *y;
            }
            if let Some((j, a)) = r.other {
                if let Some(gj) = g.get_mut(j) {
                    *gj += a * *y;
                }
            }
            s += r.b * y;
        }
        (g, s)
    }

    /// `-s - sum_i alpha_i |g_i|_1`: positive means no input satisfies the terms' rows.
    pub fn margin(&self) -> f64 {
        let (g, s) = self.combination();
        -s - g.iter().zip(&self.alphas).map(|(gi, a)| box_max(*gi, *a)).sum::<f64>()
    }

    /// Recomputes the combination and checks that it proves infeasibility:
    /// finite positive multipliers, rows naming robots of the problem, and a
    /// margin beyond the rounding bound of the module comment.
    pub fn verifies(&self) -> bool {
        let n = self.alphas.len();
        let valid = |r: &JointRow| r.i < n && r.other.is_none_or(|(j, _)| j < n && j != r.i);
        if self.terms.is_empty() || self.terms.iter().any(|(r, y)| !(y.is_finite() && *y > 0.0 && valid(r))) {
            return false;
        }
        let alpha = |k: usize| self.alphas[k];
        let mag: f64 = self
            .terms
            .iter()
            .map(|(r, y)| y * (r.b.abs() + box_max(r.a_i, alpha(r.i)) + r.other.map_or(0.0, |(j, a)| box_max(a, alpha(j)))))
            .sum();
        let m = self.terms.len() as f64;
        let margin = self.margin();
        margin.is_finite() && margin > 4.0 * (m + 2.0) * f64::EPSILON * mag
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::barrier::clarabel_qp::solve_centralized;
    use crate::barrier::constraints::{centralized_problem, BarrierParams, Environment, ObstacleState};
    use crate::geom::Segment;
    use crate::plan::SpeedNorm;

    /// A pressed against a wall at x = 0, B beside it, an obstacle closing on
    /// B from the right: each robot's own rows are feasible, together they are not.
    fn pressed() -> CentralizedProblem {
        let p = BarrierParams { safety_distance: 0.1, gamma: 50.0, sensing_radius: None, nominal_gain: 1.0 };
        let h = 1e-4;
        let positions = [Vec2::new(0.1 + h, 0.5), Vec2::new(0.2 + 2.0 * h, 0.5)];
        let obstacles = [ObstacleState { position: Vec2::new(0.3 + 3.0 * h, 0.5), max_speed: 0.15, speed_norm: SpeedNorm::L2 }];
        let walls = [Segment::new(Vec2::new(0.0, 0.0), Vec2::new(0.0, 1.0))];
        let env = Environment { obstacles: &obstacles, walls: &walls, discs: &[] };
        centralized_problem(&positions, &[0.2, 0.2], &[Vec2::zeros(); 2], &env, &[], &p)
    }

    #[test]
    fn a_robot_pressed_between_a_wall_and_a_pushed_neighbour_is_certified_infeasible() {
        let problem = pressed();
        let out = solve_centralized(&problem).expect("valid problem");
        assert!(out.status.claims_infeasible(), "{:?}", out.status);
        let cert = JointFarkas::from_dual(&problem, &out.dual).expect("multipliers");
        assert!(cert.verifies(), "margin {}", cert.margin());
        // The certificate needs rows of both robots.
        assert!(cert.terms.iter().any(|(r, _)| r.other.is_some()));
    }

    #[test]
    fn forged_multipliers_do_not_verify() {
        let problem = pressed();
        let out = solve_centralized(&problem).expect("valid problem");
        let cert = JointFarkas::from_dual(&problem, &out.dual).expect("multipliers");
        // Only the pair row: it alone is satisfiable (u = 0).
        let pair_only = JointFarkas { terms: cert.terms.iter().filter(|(r, _)| r.other.is_some()).cloned().collect(), ..cert.clone() };
        assert!(!pair_only.verifies());
        let mut negative = cert.clone();
        negative.terms[0].1 = -1.0;
        assert!(!negative.verifies());
        let mut loosened = cert.clone();
        for t in &mut loosened.terms {
            t.0.b += 1.0;
        }
        assert!(!loosened.verifies());
        assert!(JointFarkas::from_dual(&problem, &[]).is_none());
    }
}
