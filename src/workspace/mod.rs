//! The plan's geometry findings (the `geometry/...` obligations): derived
//! adjacency and every controller step against it, declared adjacency, goal
//! clearance, capacity of regions, the roadmap; and the finding on the floor
//! no region covers (`coverage`).
//!
//! Bad-input geometry (polygons that are not simple, overlapping regions) is
//! rejected earlier by `plan::validate`; everything here is a verdict about
//! a well-formed plan. Each check returns plain data; `cert` renders it.

pub mod adjacency;
pub mod capacity;
pub mod clearance;
pub mod coverage;
pub mod doorways;
pub mod roadmap;
pub mod stations;

use crate::geom::{Segment, Vec2};
use crate::plan::Plan;

/// The static obstacles a robot centre must keep `safety_distance` from:
/// wall segments (the boundary's edges included) and discs.
#[derive(Clone, Debug)]
pub struct Obstacles {
    pub segments: Vec<Segment>,
    /// Centre and radius.
    pub discs: Vec<(Vec2, f64)>,
}

impl Obstacles {
    pub fn of(plan: &Plan) -> Self {
        let segments = plan.wall_segments();
        let discs = plan.workspace.discs.iter().map(|d| (d.center, d.radius)).collect();
        Obstacles { segments, discs }
    }

    /// Distance from a point to the nearest static obstacle (a disc's surface).
    pub fn clearance(&self, p: Vec2) -> f64 {
        let s = self.segments.iter().map(|s| s.distance_to_point(p)).fold(f64::INFINITY, f64::min);
        let d = self.discs.iter().map(|(c, r)| (p - c).norm() - r).fold(f64::INFINITY, f64::min);
        s.min(d)
    }

    /// Distance from a segment to the nearest static obstacle.
    pub fn segment_clearance(&self, seg: &Segment) -> f64 {
        let s = self.segments.iter().map(|s| s.distance_to_segment(seg)).fold(f64::INFINITY, f64::min);
        let d = self.discs.iter().map(|(c, r)| seg.distance_to_point(*c) - r).fold(f64::INFINITY, f64::min);
        s.min(d)
    }
}

/// The goal of every region: the declared one, or the pole of inaccessibility within 1 mm.
pub fn goals(plan: &Plan) -> Vec<Vec2> {
    plan.workspace.regions.iter().map(|r| r.declared_goal.unwrap_or_else(|| r.polygon.pole_of_inaccessibility(1e-3))).collect()
}

/// The points robots at each region drive to: its stations, or its goal
/// alone when it has none (`goals` gives the goals).
pub fn targets(plan: &Plan, goals: &[Vec2]) -> Vec<Vec<Vec2>> {
    plan.workspace.regions.iter().zip(goals).map(|(r, g)| if r.stations.is_empty() { vec![*g] } else { r.stations.clone() }).collect()
}

/// The point of `targets` nearest `p` (the first of equally near ones).
pub fn nearest(targets: &[Vec2], p: Vec2) -> Vec2 {
    targets[nearest_index(targets, p)]
}

/// The index of the point of `targets` nearest `p` (the first of equally near ones).
pub fn nearest_index(targets: &[Vec2], p: Vec2) -> usize {
    (1..targets.len()).fold(0, |best, k| if (targets[k] - p).norm_squared() < (targets[best] - p).norm_squared() { k } else { best })
}
