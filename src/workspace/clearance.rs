//! Goal clearance: a robot parked at a region's goal must keep
//! `safety_distance` from every static obstacle (walls, the boundary, discs)
//! and from the region's own edges (they become virtual walls whenever the
//! robot's group is not crossing them, section 3.3.5 of the reference), or
//! the barrier constraints stop it short of its goal.

use crate::geom::Vec2;
use crate::plan::Plan;

use super::Obstacles;

#[derive(Clone, Debug, PartialEq)]
pub struct GoalClearance {
    pub region: usize,
    pub goal: Vec2,
    /// Whether the goal was written in the plan (else the pole of inaccessibility).
    pub declared: bool,
    pub wall_distance: f64,
    pub edge_distance: f64,
    pub required: f64,
}

impl GoalClearance {
    pub fn holds(&self) -> bool {
        self.wall_distance >= self.required && self.edge_distance >= self.required
    }
}

pub fn goal_clearances(plan: &Plan, obstacles: &Obstacles, goals: &[Vec2]) -> Vec<GoalClearance> {
    plan.workspace
        .regions
        .iter()
        .enumerate()
        .map(|(i, r)| GoalClearance {
            region: i,
            goal: goals[i],
            declared: r.declared_goal.is_some(),
            wall_distance: obstacles.clearance(goals[i]),
            edge_distance: r.polygon.boundary_distance(goals[i]),
            required: plan.robots.safety_distance,
        })
        .collect()
}
