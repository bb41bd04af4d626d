//! Robots as deployed: the unicycle's motion through its look-ahead point
//! and its limits (`kinematics`), and the `step-safe` claim with estimate
//! errors, latency, turning and acceleration against the robots' bodies
//! (`margin`), with the closed forms of `body-clearance` and
//! `actuator-limits` here. Knows the plan's types, nothing of z3 or the
//! certificate.

pub mod kinematics;
pub mod margin;

use crate::plan::{DynamicObstacle, Plan, RobotModel, Team};

pub use margin::{Case, CaseKind, CaseVerdict, Counterexample, Deployment};

/// The deployment of `team`'s step claim: the plan's numbers, the team's
/// model, its neighbours (its own robots when it has two or more, every
/// other team's) and the obstacles its query keeps.
pub fn deployment(plan: &Plan, team: &Team, obstacles: &[DynamicObstacle]) -> Deployment {
    let own = team.groups.iter().map(|g| g.robots.len()).sum::<usize>() >= 2;
    let mut neighbours: Vec<(f64, RobotModel)> = Vec::new();
    let others = plan.teams.iter().filter(|o| o.name != team.name);
    for (a, m) in own.then_some((team.max_speed, team.model.clone())).into_iter().chain(others.map(|o| (o.max_speed, o.model.clone()))) {
        if !neighbours.iter().any(|(b, n)| b.to_bits() == a.to_bits() && *n == m) {
            neighbours.push((a, m));
        }
    }
    Deployment {
        safety_distance: plan.robots.safety_distance,
        gamma: plan.robots.gamma,
        dt: plan.controller.dt,
        mode: plan.controller.mode,
        sensing_radius: plan.controller.sensing_radius,
        alpha: team.max_speed,
        model: team.model.clone(),
        position_error: plan.robots.position_error,
        latency: plan.controller.latency,
        fallback: plan.controller.fallback,
        neighbours,
        obstacles: obstacles.iter().map(|o| (o.name.clone(), o.max_speed, o.speed_norm)).collect(),
    }
}

/// `body-clearance`: controlled points `D_s` apart keep the bodies apart and
/// off the walls. Bodies are `l_i + l_j` closer than their points at worst
/// (both robots facing away from each other), `l` closer to a wall (facing
/// away from it). Returns the pair's and the wall's slack `D_s - (reach_i +
/// reach_j)` and `D_s - reach` (negative: the shortfall), `None` without a
/// body.
pub fn body_slack(ds: f64, model: &RobotModel, partners: &[RobotModel]) -> Option<(f64, f64)> {
    let r = margin::reach(model)?;
    let pair = partners.iter().filter_map(margin::reach).map(|p| ds - r - p).fold(ds - 2.0 * r, f64::min);
    Some((pair, ds - r))
}

/// `actuator-limits`: the largest ratio of the wheel (or linear and
/// angular) limits any input of the speed box needs at any heading, with
/// that heading and input (`kinematics::box_demand`); `None` for a single
/// integrator.
pub fn actuator_demand(model: &RobotModel, alpha: f64) -> Option<(f64, f64, crate::geom::Vec2)> {
    model.unicycle().map(|u| kinematics::box_demand(alpha, u))
}

#[cfg(test)]
mod tests;
