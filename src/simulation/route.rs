//! Roadmap replanning (section 3.4 of docs/reference.md): whenever the
//! straight way from a robot to its goal is blocked (it crosses a wall
//! segment or a disc, or leaves the regions the robot may be in, whose other
//! edges are virtual walls), the robot's nominal controller is pointed at the
//! waypoints of the shortest roadmap path to the goal instead (A* over the
//! plan's roadmap with Euclidean lengths, petgraph). The path uses only what
//! region invariance allows: every edge, and the links from the robot to the
//! first node and from the last node to the goal, lie in the union of the
//! frame's two regions and keep `D_s` from every wall segment, disc and
//! virtual wall of the frame (the robot's own link `D_s` less 0.1 %: a robot
//! held at a wall is exactly `D_s` from it). A waypoint is passed when the robot is within `D_s / 2` of it
//! or already sees the next one (or the goal) with that clearance.
//!
//! Edge: geometry and graph search on plain data; `motion` owns when
//! it is asked.

use std::collections::BTreeMap;

use petgraph::algo::astar;
use petgraph::graph::{NodeIndex, UnGraph};

use crate::barrier::controller::CompiledPlan;
use crate::geom::polygon::union_contains_segment;
use crate::geom::{Polygon, Segment, Vec2};
use crate::plan::{Disc, RegionPair, Roadmap};

/// The roadmap as the simulation reads it: per frame (a region pair), the
/// edges usable in that frame and the nodes from which its goal is seen.
#[derive(Clone, Debug)]
pub struct RouteMap {
    nodes: Vec<Vec2>,
    safety_distance: f64,
    pairs: BTreeMap<RegionPair, PairRoutes>,
}

#[derive(Clone, Debug)]
struct PairRoutes {
    /// Usable edges with their lengths.
    edges: Vec<(usize, usize, f64)>,
    /// The goal of the pair's second region.
    goal: Vec2,
    /// Nodes with a usable link to that goal.
    goal_sees: Vec<usize>,
}

/// What a segment is checked against: the frame's regions and the static obstacles.
pub struct Scenery<'a> {
    pub regions: &'a [Polygon],
    pub walls: &'a [Segment],
    pub discs: &'a [Disc],
}

impl<'a> Scenery<'a> {
    /// The compiled plan's regions, walls and discs.
    pub fn of(cp: &'a CompiledPlan) -> Scenery<'a> {
        Scenery { regions: &cp.regions, walls: &cp.walls, discs: &cp.discs }
    }

    fn clearance(&self, s: &Segment, virtual_walls: &[Segment]) -> f64 {
        let w = self.walls.iter().chain(virtual_walls).map(|w| w.distance_to_segment(s));
        let d = self.discs.iter().map(|d| s.distance_to_point(d.center) - d.radius);
        w.chain(d).fold(f64::INFINITY, f64::min)
    }

    fn inside(&self, pair: RegionPair, s: &Segment) -> bool {
        union_contains_segment(&[&self.regions[pair.from], &self.regions[pair.to]], s)
    }

    /// Whether the segment lies in the frame and keeps `clearance` from every
    /// wall, disc and virtual wall of the frame.
    fn usable(&self, pair: RegionPair, virtual_walls: &[Segment], s: &Segment, clearance: f64) -> bool {
        self.inside(pair, s) && self.clearance(s, virtual_walls) >= clearance
    }

    /// Whether the straight way from `p` to `q` crosses a wall or a disc, or leaves the frame.
    pub fn blocked(&self, pair: RegionPair, p: Vec2, q: Vec2) -> bool {
        let s = Segment::new(p, q);
        !self.inside(pair, &s)
            || self.walls.iter().any(|w| w.intersects(&s))
            || self.discs.iter().any(|d| s.distance_to_point(d.center) < d.radius)
    }
}

impl RouteMap {
    /// The roadmap's usable edges for each frame of the compiled plan (a
    /// region pair, its virtual walls and its goal).
    pub fn new(roadmap: &Roadmap, cp: &CompiledPlan) -> RouteMap {
        let scenery = Scenery::of(cp);
        let safety_distance = cp.params.safety_distance;
        let nodes: Vec<Vec2> = roadmap.nodes.iter().map(|n| n.1).collect();
        let mut out = BTreeMap::new();
        for frame in cp.frames() {
            let (pair, vw) = (frame.pair, &frame.virtual_walls);
            let edges = roadmap
                .edges
                .iter()
                .filter(|&&(a, b)| scenery.usable(pair, vw, &Segment::new(nodes[a], nodes[b]), safety_distance))
                .map(|&(a, b)| (a, b, (nodes[a] - nodes[b]).norm()))
                .collect();
            let goal = frame.goal;
            let goal_sees =
                (0..nodes.len()).filter(|&k| scenery.usable(pair, vw, &Segment::new(nodes[k], goal), safety_distance)).collect();
            out.insert(pair, PairRoutes { edges, goal, goal_sees });
        }
        RouteMap { nodes, safety_distance, pairs: out }
    }

    /// Whether the robot at `p` sees `q` with the clearance a route's link needs.
    pub fn sees(&self, scenery: &Scenery<'_>, pair: RegionPair, virtual_walls: &[Segment], p: Vec2, q: Vec2) -> bool {
        scenery.usable(pair, virtual_walls, &Segment::new(p, q), self.safety_distance * 0.999)
    }

    /// The waypoints (roadmap nodes, in order) of the shortest path from `p`
    /// to `goal` in the frame `pair`, or `None` when the roadmap has none.
    pub fn plan(&self, scenery: &Scenery<'_>, pair: RegionPair, virtual_walls: &[Segment], p: Vec2, goal: Vec2) -> Option<Vec<Vec2>> {
        let routes = self.pairs.get(&pair)?;
        let n = self.nodes.len();
        let mut g: UnGraph<Vec2, f64> = UnGraph::with_capacity(n + 2, routes.edges.len() + 2 * n);
        for &q in &self.nodes {
            g.add_node(q);
        }
        let (start, end) = (g.add_node(p), g.add_node(goal));
        for &(a, b, len) in &routes.edges {
            g.add_edge(NodeIndex::new(a), NodeIndex::new(b), len);
        }
        for k in 0..n {
            if self.sees(scenery, pair, virtual_walls, p, self.nodes[k]) {
                g.add_edge(start, NodeIndex::new(k), (p - self.nodes[k]).norm());
            }
        }
        // A station is not the frame's goal: which nodes see it is asked here.
        let seen_by_goal: Vec<usize> = if goal == routes.goal {
            routes.goal_sees.clone()
        } else {
            (0..n).filter(|&k| scenery.usable(pair, virtual_walls, &Segment::new(self.nodes[k], goal), self.safety_distance)).collect()
        };
        for k in seen_by_goal {
            g.add_edge(NodeIndex::new(k), end, (self.nodes[k] - goal).norm());
        }
        let (_, path) = astar(&g, start, |x| x == end, |e| *e.weight(), |x| (g[x] - goal).norm())?;
        Some(path.iter().filter(|&&x| x != start && x != end).map(|&x| g[x]).collect())
    }
}
