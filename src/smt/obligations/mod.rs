//! Builders of the barrier proof obligations of one team, one file per claim,
//! and [`obligations_for_team`], which lists them in the certificate's fixed
//! order (`feasibility-bound`, `decentralized-split`, `wall-closest-point`,
//! `obstacle-soundness/<obstacle>` in plan order, `joint-feasibility`), and
//! [`obligations_for_plan_team`], which adds the cross-team splits and
//! `step-safe` (it needs the plan's controller and its other teams).
//!
//! Conventions shared by every script: robot i sits at the origin (the claims
//! are invariant under translation), `dp = p_i - p_j` (the sign under which
//! the reference's (5), (7), (8) and (9) agree, see `decentralized_split`),
//! `n = ||dp||_2` is a variable constrained by `n >= 0, n*n = dx*dx + dy*dy`
//! (no square roots), `h = n - D_s`, `b = gamma h^3 n`. Plan numbers are
//! constants printed as decimals, so each script is specific to the plan but
//! the claim is universal over configurations and inputs.

pub mod decentralized_split;
pub mod exposure;
pub mod feasibility_bound;
pub mod joint_feasibility;
pub mod obstacle_soundness;
pub mod step_safe;
pub mod wall_closest_point;

use super::smtlib::finite;
use super::{ProofObligation, SmtInputError};
use crate::ids::BarrierClaim;
use crate::plan::{DynamicObstacle, Plan, Robots, Team};

/// The proof obligations of one team of a plan, in certificate order: those
/// of [`obligations_for_team`], plus, right after `decentralized-split`, one
/// `decentralized-split/<other team>` per other team of a different speed
/// sharing the workspace (its robots are neighbours that apply their own
/// share of (7)/(8)). The producer decides them with z3; `recheck`
/// regenerates the scripts from here and runs the z3 command-line tool.
pub fn obligations_for_plan_team(plan: &Plan, team: &Team) -> Result<Vec<ProofObligation>, SmtInputError> {
    let has_walls = !plan.workspace.walls.is_empty() || !plan.workspace.boundary.points().is_empty();
    let context = team_context(plan, team);
    let mut obs = obligations_for_team(&plan.robots, team.max_speed, &plan.dynamic_obstacles, has_walls, &context)?;
    let at = obs.iter().position(|o| o.id == BarrierClaim::DecentralizedSplit).map_or(obs.len(), |k| k + 1);
    let cross: Vec<ProofObligation> = plan
        .teams
        .iter()
        .filter(|o| o.name != team.name && o.max_speed != team.max_speed)
        .map(|o| {
            let mut ob = decentralized_split::build(&plan.robots, team.max_speed, o.max_speed);
            ob.id = BarrierClaim::DecentralizedSplitWith { other: o.name.clone() };
            ob
        })
        .collect();
    obs.splice(at..at, cross);
    // With a moving obstacle, the verdict's joint feasibility is the map's
    // (the generic statement is a finding, `generic-joint-feasibility`).
    let moving = plan.dynamic_obstacles.iter().any(|o| o.max_speed > 0.0);
    let exposure = moving.then(|| exposure::exposure(plan, team));
    // The obstacles the map keeps beyond their reach of every frame, and
    // the others (the ones the queries below still need).
    let far: &[(usize, f64, f64)] = exposure.as_ref().map_or(&[], |e| e.far.as_slice());
    let near: Vec<DynamicObstacle> =
        plan.dynamic_obstacles.iter().enumerate().filter(|(k, _)| !far.iter().any(|f| f.0 == *k)).map(|(_, o)| o.clone()).collect();
    let far_text = |why: &str| -> Vec<String> {
        let premise = (!far.is_empty()).then(|| exposure::FRAME_PREMISE.to_string());
        far.iter()
            .map(|&(j, reach, d)| {
                let o = &plan.dynamic_obstacles[j];
                format!(
                    "dynamic obstacle '{}' is {}: at least {d:.3} m from every frame of the team, beyond its reach {reach:.3} m; {why} \
                     (left out of the query)",
                    o.name,
                    plan.obstacle_area_text(o)
                )
            })
            .chain(premise)
            .collect()
    };
    if let Some(e) = &exposure {
        if let Some(k) = obs.iter().position(|o| o.id == BarrierClaim::JointFeasibility) {
            obs[k] = joint_feasibility::build_map(plan, team.max_speed, e);
        }
        // A far obstacle's row has a right-hand side >= 0 wherever the
        // team's robots can be: the bound (a), (b) holds for it.
        if !far.is_empty() {
            if let Some(k) = obs.iter().position(|o| o.id == BarrierClaim::FeasibilityBound) {
                let mut ob = feasibility_bound::build(&plan.robots, team.max_speed, &near);
                ob.assumptions =
                    far_text("so its row's right-hand side is >= 0 wherever the team's robots can be and the bound holds for it");
                obs[k] = ob;
            }
        }
    }
    finite(plan.controller.dt, "controller.dt")?;
    // Robots as deployed: each row of the feasibility bound is claimed down to its depth.
    if let Some(depths) = deployed_depths(plan, team, &near) {
        if let Some(k) = obs.iter().position(|o| o.id == BarrierClaim::FeasibilityBound) {
            let assumptions = std::mem::take(&mut obs[k].assumptions);
            obs[k] = feasibility_bound::build_deployed(&plan.robots, team.max_speed, &near, &depths);
            obs[k].assumptions = assumptions;
        }
    }
    let step = step_context(plan, team, &context);
    let mut step_safe = step_safe::build(&plan.robots, &step, &near);
    // Both the robot and a far obstacle stay in their areas at every instant,
    // so their distance never drops below the map's, which exceeds D_s.
    step_safe.assumptions.extend(far_text("the robots and it stay in their areas, so its h stays above 0 in every period"));
    obs.push(step_safe);
    Ok(obs)
}

/// For robots as deployed (`None` when the team's claim is the ideal one),
/// the depth of each row of the feasibility bound, static rows first, then
/// `obstacles` in order: how far below 0 the estimated `h` may be, the
/// row's estimate error bound `E` plus the dip its as-deployed `step-safe`
/// case proves, or the case's whole margin `D_s - floor` when none is proved
/// (`robot::margin`).
pub fn deployed_depths(plan: &Plan, team: &Team, obstacles: &[DynamicObstacle]) -> Option<Vec<f64>> {
    use crate::robot::margin::{cases, dip, CaseKind};
    let d = crate::robot::deployment(plan, team, obstacles);
    if d.is_ideal() {
        return None;
    }
    let all = cases(&d);
    let depth = |c: &crate::robot::Case| c.error + dip(c, d.gamma, d.dt).unwrap_or_else(|| c.margin());
    let of = |pick: &dyn Fn(&CaseKind) -> bool| all.iter().find(|c| pick(&c.kind)).map_or(0.0, depth);
    let mut out = vec![of(&|k| matches!(k, CaseKind::Static))];
    for o in obstacles {
        out.push(of(&|k| matches!(k, CaseKind::Obstacle { name, .. } if *name == o.name)));
    }
    Some(out)
}

/// What `step-safe` is about for `team`: the plan's dt, mode and sensing
/// radius, the team's speed, and the speeds of the robots that can be its
/// neighbours (its own when it has two robots or more, every other team's).
fn step_context(plan: &Plan, team: &Team, context: &TeamBarrierContext) -> step_safe::StepContext {
    let mut neighbour_speeds: Vec<f64> = Vec::new();
    let others = plan.teams.iter().filter(|o| o.name != team.name).map(|o| o.max_speed);
    for a in (context.robot_count >= 2).then_some(team.max_speed).into_iter().chain(others) {
        if !neighbour_speeds.iter().any(|b| b.to_bits() == a.to_bits()) {
            neighbour_speeds.push(a);
        }
    }
    step_safe::StepContext {
        dt: plan.controller.dt,
        mode: plan.controller.mode,
        sensing_radius: plan.controller.sensing_radius,
        alpha: team.max_speed,
        neighbour_speeds,
    }
}

/// The closed-form limits of `team`'s `step-safe` claim
/// (`step_safe::limits`), over the obstacles its query keeps (those the map
/// keeps beyond their reach of every frame are left out, as there).
pub fn step_limits_for_plan_team(plan: &Plan, team: &Team) -> step_safe::StepLimits {
    let context = team_context(plan, team);
    step_safe::limits(&plan.robots, &step_context(plan, team, &context), &step_obstacles_for_plan_team(plan, team))
}

/// The dynamic obstacles `team`'s `step-safe` claim is about: those the map
/// does not keep beyond their reach of every frame of the team.
pub fn step_obstacles_for_plan_team(plan: &Plan, team: &Team) -> Vec<DynamicObstacle> {
    let moving = plan.dynamic_obstacles.iter().any(|o| o.max_speed > 0.0);
    let far: Vec<usize> = if moving { exposure::exposure(plan, team).far.iter().map(|f| f.0).collect() } else { Vec::new() };
    plan.dynamic_obstacles.iter().enumerate().filter(|(k, _)| !far.contains(k)).map(|(_, o)| o.clone()).collect()
}

/// Findings on the reference's method for one team, checked with the plan's
/// numbers but about rows the controller does not deploy: for each
/// obstacle whose deployed row differs from the printed (9) (the `linf`
/// ones), `reference-row/<obstacle>`; and, with a moving obstacle,
/// `generic-joint-feasibility`, the map-free statement of joint feasibility
/// (walls and obstacles anywhere, as section 3.3 states it). They go into the
/// certificate's `findings`, never into its verdict.
pub fn reference_findings_for_team(plan: &Plan, team: &Team) -> Vec<ProofObligation> {
    let mut out: Vec<ProofObligation> =
        plan.dynamic_obstacles.iter().filter_map(|o| obstacle_soundness::reference_row(&plan.robots, o)).collect();
    if plan.dynamic_obstacles.iter().any(|o| o.max_speed > 0.0) {
        let context = team_context(plan, team);
        let mut generic = joint_feasibility::build(&plan.robots, team.max_speed, &plan.dynamic_obstacles, true, &context);
        generic.id = BarrierClaim::GenericJointFeasibility;
        generic.smtlib = generic.smtlib.replacen("joint-feasibility", "generic-joint-feasibility", 1);
        out.push(generic);
    }
    out
}

fn team_context(plan: &Plan, team: &Team) -> TeamBarrierContext {
    TeamBarrierContext { disc_count: plan.workspace.discs.len(), robot_count: team.groups.iter().map(|g| g.robots.len()).sum() }
}

/// What else of the plan the team-level claims depend on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TeamBarrierContext {
    /// Number of static discs in the workspace.
    pub disc_count: usize,
    /// Number of robots in the team (the map-free statements take the
    /// other robots of the team as its neighbours).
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
