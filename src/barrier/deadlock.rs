//! Deadlock mitigation by the roadmap (section 3.4 of
//! docs/reference.md): the one-robot-one-wall deadlock
//! happens when a wall lies between a robot and its goal; the plan's roadmap
//! mitigates it only if, for the move the robot is making, some node visible
//! from the robot leads through roadmap edges to a node visible from the goal,
//! all without leaving the move's two regions (region invariance) and with
//! `safety_distance` clearance from every static obstacle.
//!
//! Visibility: a segment is usable when it lies in the closed union of the
//! move's two regions (cut at every crossing with either polygon's boundary,
//! each piece's midpoint tested: `geom::polygon::union_contains_segment`) and
//! keeps `D_s` from every wall segment and disc.
//!
//! Per region pair the usable edges' components are computed once; a start is
//! covered when it sees a node whose component holds a node the goal sees.

use std::collections::BTreeMap;

use super::configuration::TeamModel;
use crate::geom::polygon::union_contains_segment;
use crate::geom::{Segment, Vec2};
use crate::plan::{RegionPair, Roadmap};

#[derive(Clone, Debug)]
pub struct PairGraph {
    /// Nodes from which the goal of the pair's `to` region can be reached.
    pub good: Vec<bool>,
    /// Nodes the goal sees.
    pub goal_sees: Vec<usize>,
    /// Usable edges.
    pub usable_edges: usize,
}

#[derive(Clone, Debug)]
pub struct RoadmapModel {
    pub nodes: Vec<(String, Vec2)>,
    /// The roadmap's edges, as node index pairs.
    pub edges: Vec<(usize, usize)>,
    /// Per region pair, one graph per target of the pair's `to` region
    /// (its stations, or its goal), in the targets' order.
    pairs: BTreeMap<RegionPair, Vec<PairGraph>>,
}

/// A static-clearance fault of a node or edge.
#[derive(Clone, Debug, PartialEq)]
pub struct ClearanceFault {
    pub what: String,
    pub clearance: f64,
}

/// Distance from a segment to the nearest wall segment or disc surface.
pub fn static_segment_clearance(model: &TeamModel, s: &Segment) -> f64 {
    let w = model.compiled.walls.iter().map(|w| w.distance_to_segment(s));
    let d = model.compiled.discs.iter().map(|d| s.distance_to_point(d.center) - d.radius);
    w.chain(d).fold(f64::INFINITY, f64::min)
}

/// `static_segment_clearance(model, s) >= d`, without measuring the walls
/// whose bounding box is certainly farther than `d` from the segment's
/// (`Segment::box_clear_of_segment`), and stopping at the first that is
/// nearer. (A NaN distance, which the minimum passes over, is passed over
/// here too.)
pub fn statically_clear(model: &TeamModel, s: &Segment, d: f64) -> bool {
    let cp = &model.compiled;
    let not_below = |x: f64| x >= d || x.is_nan();
    cp.walls.iter().all(|w| w.box_clear_of_segment(s, d) || not_below(w.distance_to_segment(s)))
        && cp.discs.iter().all(|c| not_below(s.distance_to_point(c.center) - c.radius))
}

impl RoadmapModel {
    /// The roadmap's graphs for every region pair the team's moves and occupancies use.
    pub fn new(model: &TeamModel, roadmap: &Roadmap) -> Self {
        let mut r = RoadmapModel { nodes: roadmap.nodes.clone(), edges: roadmap.edges.clone(), pairs: BTreeMap::new() };
        let mut pairs: Vec<RegionPair> = (0..model.moves.len()).map(|m| model.move_pair(m)).collect();
        for m in &model.moves {
            if let Some(occ) = &m.occupancies {
                pairs.extend(occ.iter().flatten().copied());
            }
        }
        for rs in &model.group_regions {
            pairs.extend(rs.iter().map(|&x| RegionPair::at(x)));
        }
        pairs.sort_unstable();
        pairs.dedup();
        for p in pairs {
            let g = r.pair_graphs(model, p);
            r.pairs.insert(p, g);
        }
        r
    }

    fn usable(&self, model: &TeamModel, pair: RegionPair, s: &Segment) -> bool {
        let polys = [&model.compiled.regions[pair.from], &model.compiled.regions[pair.to]];
        union_contains_segment(&polys, s) && statically_clear(model, s, model.compiled.params.safety_distance)
    }

    fn pair_graphs(&self, model: &TeamModel, pair: RegionPair) -> Vec<PairGraph> {
        model.compiled.frame(pair).targets.iter().map(|&t| self.pair_graph(model, pair, t)).collect()
    }

    fn pair_graph(&self, model: &TeamModel, pair: RegionPair, goal: Vec2) -> PairGraph {
        let n = self.nodes.len();
        let mut parent: Vec<usize> = (0..n).collect();
        fn find(p: &mut [usize], x: usize) -> usize {
            let mut r = x;
            while p[r] != r {
                r = p[r];
            }
            let mut y = x;
            while p[y] != r {
                let next = p[y];
                p[y] = r;
                y = next;
            }
            r
        }
        let mut usable_edges = 0;
        for &(a, b) in &self.edges {
            if self.usable(model, pair, &Segment::new(self.nodes[a].1, self.nodes[b].1)) {
                usable_edges += 1;
                let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
                parent[ra] = rb;
            }
        }
        let goal_sees: Vec<usize> = (0..n).filter(|&k| self.usable(model, pair, &Segment::new(goal, self.nodes[k].1))).collect();
        let good_roots: Vec<usize> = goal_sees.iter().map(|&k| find(&mut parent, k)).collect();
        let good = (0..n).map(|k| good_roots.contains(&find(&mut parent, k))).collect();
        PairGraph { good, goal_sees, usable_edges }
    }

    /// The pair's graphs, one per target of its `to` region.
    pub fn pair(&self, pair: RegionPair) -> Option<&[PairGraph]> {
        self.pairs.get(&pair).map(Vec::as_slice)
    }

    /// Whether a robot at `p` in the frame `pair` can reach the target it
    /// drives to (the nearest, as in the sampled configurations) over the roadmap.
    pub fn covers(&self, model: &TeamModel, p: Vec2, pair: RegionPair) -> bool {
        let frame = model.compiled.frame(pair);
        let k = crate::workspace::nearest_index(&frame.targets, p);
        let owned;
        let g = match self.pairs.get(&pair) {
            Some(gs) => &gs[k],
            None => {
                owned = self.pair_graph(model, pair, frame.targets[k]);
                &owned
            }
        };
        (0..self.nodes.len()).any(|k| g.good[k] && self.usable(model, pair, &Segment::new(p, self.nodes[k].1)))
    }

    /// Nodes and edges closer than `D_s` to a static obstacle.
    pub fn clearance_faults(&self, model: &TeamModel) -> Vec<ClearanceFault> {
        let ds = model.compiled.params.safety_distance;
        let mut out = Vec::new();
        for (name, p) in &self.nodes {
            let c = static_segment_clearance(model, &Segment::new(*p, *p));
            if c < ds {
                out.push(ClearanceFault { what: format!("node {name}"), clearance: c });
            }
        }
        for &(a, b) in &self.edges {
            let c = static_segment_clearance(model, &Segment::new(self.nodes[a].1, self.nodes[b].1));
            if c < ds {
                out.push(ClearanceFault { what: format!("edge {}-{}", self.nodes[a].0, self.nodes[b].0), clearance: c });
            }
        }
        out
    }
}
