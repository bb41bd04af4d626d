//! The roadmap of section 3.4: every node and edge keeps `safety_distance`
//! from static obstacles, the graph is connected, and every region's goal
//! (each of its stations, when it has them) sees some node along a segment
//! that stays in the region with clearance.

use crate::geom::{Segment, Vec2};
use crate::plan::{Plan, Roadmap};

use super::Obstacles;

#[derive(Clone, Debug, PartialEq)]
pub enum RoadmapFault {
    NodeTooClose { node: String, clearance: f64 },
    EdgeTooClose { from: String, to: String, clearance: f64 },
    Disconnected { component: Vec<String> },
    GoalSeesNoNode { region: String },
}

pub fn check_roadmap(plan: &Plan, roadmap: &Roadmap, obstacles: &Obstacles, goals: &[Vec2]) -> Vec<RoadmapFault> {
    let ds = plan.robots.safety_distance;
    let mut faults = Vec::new();
    for (name, p) in &roadmap.nodes {
        let c = obstacles.clearance(*p);
        if c < ds {
            faults.push(RoadmapFault::NodeTooClose { node: name.clone(), clearance: c });
        }
    }
    for &(a, b) in &roadmap.edges {
        let c = obstacles.segment_clearance(&Segment::new(roadmap.nodes[a].1, roadmap.nodes[b].1));
        if c < ds {
            faults.push(RoadmapFault::EdgeTooClose { from: roadmap.nodes[a].0.clone(), to: roadmap.nodes[b].0.clone(), clearance: c });
        }
    }
    // Connectivity: the components of the roadmap graph (petgraph's union-find).
    let n = roadmap.nodes.len();
    let mut components = petgraph::unionfind::UnionFind::<usize>::new(n);
    for &(a, b) in &roadmap.edges {
        components.union(a, b);
    }
    if n > 0 {
        let comp: Vec<String> = (0..n).filter(|&k| !components.equiv(0, k)).map(|k| roadmap.nodes[k].0.clone()).collect();
        if !comp.is_empty() {
            faults.push(RoadmapFault::Disconnected { component: comp });
        }
    }
    let targets = super::targets(plan, goals);
    for (ri, region) in plan.workspace.regions.iter().enumerate() {
        let sees = targets[ri].iter().all(|&t| {
            roadmap.nodes.iter().any(|(_, p)| {
                let s = Segment::new(t, *p);
                region.polygon.contains_segment(&s) && obstacles.segment_clearance(&s) >= ds
            })
        });
        if !sees {
            faults.push(RoadmapFault::GoalSeesNoNode { region: region.name.clone() });
        }
    }
    faults
}
