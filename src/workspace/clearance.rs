//! Goal clearance: a robot parked at a region's goal must keep
//! `safety_distance` from every static obstacle (walls, the boundary, discs)
//! and from the region's own edges (they become virtual walls whenever the
//! robot's group is not crossing them, section 3.3.5 of the reference), or
//! the barrier constraints stop it short of its goal.
//!
//! A region with stations is judged on them instead: robots drive to its
//! stations, not to its goal, so each station keeps that clearance and every
//! two stations are `safety_distance` apart (robots standing at them are).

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
    /// The region's stations, in the plan's order (empty: none).
    pub stations: Vec<StationClearance>,
    /// The least distance between two stations, and which (none for fewer than two).
    pub closest_stations: Option<(usize, usize, f64)>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct StationClearance {
    pub point: Vec2,
    pub wall_distance: f64,
    pub edge_distance: f64,
}

impl GoalClearance {
    pub fn holds(&self) -> bool {
        let r = self.required;
        if self.stations.is_empty() {
            return self.wall_distance >= r && self.edge_distance >= r;
        }
        self.stations.iter().all(|s| s.wall_distance >= r && s.edge_distance >= r) && self.closest_stations.is_none_or(|(_, _, d)| d >= r)
    }
}

/// The closest two of `points` (the first such pair in index order), if there are two.
pub fn closest_pair(points: &[Vec2]) -> Option<(usize, usize, f64)> {
    let mut best: Option<(usize, usize, f64)> = None;
    for i in 0..points.len() {
        for j in i + 1..points.len() {
            let d = (points[i] - points[j]).norm();
            if best.is_none_or(|(_, _, b)| d < b) {
                best = Some((i, j, d));
            }
        }
    }
    best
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
            stations: r
                .stations
                .iter()
                .map(|&p| StationClearance {
                    point: p,
                    wall_distance: obstacles.clearance(p),
                    edge_distance: r.polygon.boundary_distance(p),
                })
                .collect(),
            closest_stations: closest_pair(&r.stations),
        })
        .collect()
}
