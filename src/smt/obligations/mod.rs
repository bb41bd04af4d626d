//! Builders of the barrier proof obligations of one team, one file per claim,
//! and [`obligations_for_team`], which lists them in the certificate's fixed
//! order (`feasibility-bound`, `decentralized-split`, `wall-closest-point`,
//! `obstacle-soundness/<obstacle>` in plan order, `joint-feasibility`).
//!
//! Conventions shared by every script: robot i sits at the origin (the claims
//! are invariant under translation), `dp = p_i - p_j` (the sign under which
//! the reference's (5), (7), (8) and (9) agree, see `decentralized_split`),
//! `n = ||dp||_2` is a variable constrained by `n >= 0, n*n = dx*dx + dy*dy`
//! (no square roots), `h = n - D_s`, `b = gamma h^3 n`. Plan numbers are
//! constants printed as decimals, so each script is specific to the plan but
//! the claim is universal over configurations and inputs.

pub mod decentralized_split;
pub mod feasibility_bound;
pub mod joint_feasibility;
pub mod obstacle_soundness;
pub mod wall_closest_point;

use super::smtlib::finite;
use super::{ProofObligation, SmtInputError};
use crate::plan::{DynamicObstacle, Robots};

/// What else of the plan the team-level claims depend on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TeamBarrierContext {
    /// Number of static discs in the workspace.
    pub disc_count: usize,
    /// Number of robots in the team (robot neighbours are the others).
    pub robot_count: usize,
}

/// Every barrier obligation of one team, in the certificate's order.
/// `team_max_speed` is alpha (the infinity-norm bound of every robot of the
/// team); `has_walls` says whether walls or region boundaries give
/// closest-point rows.
pub fn obligations_for_team(
    robots: &Robots,
    team_max_speed: f64,
    obstacles: &[DynamicObstacle],
    has_walls: bool,
    context: &TeamBarrierContext,
) -> Result<Vec<ProofObligation>, SmtInputError> {
    finite(robots.safety_distance, "robots.safety_distance")?;
    finite(robots.gamma, "robots.gamma")?;
    finite(team_max_speed, "team max_speed")?;
    for o in obstacles {
        finite(o.max_speed, &format!("dynamic obstacle '{}' max_speed", o.name))?;
    }
    let mut out = vec![
        feasibility_bound::build(robots, team_max_speed, obstacles),
        decentralized_split::build(robots, team_max_speed, team_max_speed),
    ];
    if has_walls {
        out.push(wall_closest_point::build(robots));
    }
    for o in obstacles {
        out.push(obstacle_soundness::build(robots, o));
    }
    out.push(joint_feasibility::build(robots, team_max_speed, obstacles, has_walls, context));
    Ok(out)
}
