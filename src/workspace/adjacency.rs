//! Derived adjacency: two regions are adjacent when they share a boundary
//! stretch, not covered by walls, on which some point keeps
//! `safety_distance` from every static obstacle (so a robot can pass with
//! that clearance on both sides: a gap of width w between walls has a best
//! point at w / 2, hence passes exactly when w >= 2 D_s).
//!
//! Shared stretches are the overlaps of collinear edges; wall pieces lying
//! on a stretch are cut out, and each remaining opening is scanned for its
//! best point (uniform samples, then a local refinement). The scan can only
//! under-estimate an opening's clearance, so "adjacent" is never claimed
//! wrongly; the witness point is part of the evidence and re-measured.
//! Clearances are compared with the tolerance `geom::EPS` (0.1 micrometre).

use crate::geom::{Polygon, Segment, Vec2, EPS};

use crate::plan::Plan;

use super::Obstacles;

/// Why two regions are or are not adjacent.
#[derive(Clone, Debug, PartialEq)]
pub enum Link {
    /// A passable opening: the best point on it and its clearance.
    Passable { opening: Segment, point: Vec2, clearance: f64 },
    /// Shared boundary exists but every opening is too narrow (best clearance given) or walled.
    Blocked { best_clearance: Option<f64>, shared_length: f64 },
    /// No shared boundary stretch of positive length.
    Disjoint,
}

/// The link between every pair of regions `i < j`, by index pair.
pub fn derive(plan: &Plan, obstacles: &Obstacles) -> Vec<((usize, usize), Link)> {
    let regions = &plan.workspace.regions;
    let ds = plan.robots.safety_distance;
    let mut out = Vec::new();
    for i in 0..regions.len() {
        for j in i + 1..regions.len() {
            let shared = shared_stretches(&regions[i].polygon.edges().collect::<Vec<_>>(), &regions[j].polygon.edges().collect::<Vec<_>>());
            let link = if shared.is_empty() {
                Link::Disjoint
            } else {
                let shared_length = shared.iter().map(|s| s.length()).sum();
                let mut best: Option<(Segment, Vec2, f64)> = None;
                for s in &shared {
                    for opening in s.uncovered_by(&obstacles.segments) {
                        let (p, c) = best_point(&opening, obstacles);
                        if best.as_ref().is_none_or(|b| c > b.2) {
                            best = Some((opening, p, c));
                        }
                    }
                }
                match best {
                    Some((opening, point, clearance)) if clearance >= ds - EPS => Link::Passable { opening, point, clearance },
                    b => Link::Blocked { best_clearance: b.map(|b| b.2), shared_length },
                }
            };
            out.push(((i, j), link));
        }
    }
    out
}

/// The openings of region `r` onto its neighbours: the stretches of its
/// boundary shared with another region, minus the wall pieces on them, each
/// at least `2 D_s` long (narrower ones let no robot through).
pub fn openings(plan: &Plan, obstacles: &Obstacles, r: usize) -> Vec<Segment> {
    (0..plan.workspace.regions.len()).filter(|&j| j != r).flat_map(|j| openings_between(plan, obstacles, r, j)).collect()
}

/// The openings between regions `r` and `s` (as [`openings`]).
pub fn openings_between(plan: &Plan, obstacles: &Obstacles, r: usize, s: usize) -> Vec<Segment> {
    let regions = &plan.workspace.regions;
    openings_of(&regions[r].polygon, &regions[s].polygon, &obstacles.segments, 2.0 * plan.robots.safety_distance)
}

/// The stretches two polygons share, minus the `walls` on them, each at least `min_length` long.
pub fn openings_of(a: &Polygon, b: &Polygon, walls: &[Segment], min_length: f64) -> Vec<Segment> {
    let edges = |p: &Polygon| p.edges().collect::<Vec<_>>();
    shared_stretches(&edges(a), &edges(b)).into_iter().flat_map(|st| st.uncovered_by(walls)).filter(|o| o.length() >= min_length).collect()
}

/// The stretches where an edge of one polygon lies on an edge of the other.
pub fn shared_stretches(a: &[Segment], b: &[Segment]) -> Vec<Segment> {
    a.iter().flat_map(|e| b.iter().filter_map(move |f| e.collinear_overlap(f))).collect()
}

/// The point of an opening farthest from every static obstacle, and that distance.
fn best_point(s: &Segment, obstacles: &Obstacles) -> (Vec2, f64) {
    let n = 400;
    let at = |t: f64| s.a + (s.b - s.a) * t;
    let mut best = (0.0, obstacles.clearance(at(0.0)));
    for k in 1..=n {
        let t = k as f64 / n as f64;
        let c = obstacles.clearance(at(t));
        if c > best.1 {
            best = (t, c);
        }
    }
    // Golden-section refinement around the best sample.
    let (mut lo, mut hi) = ((best.0 - 1.0 / n as f64).max(0.0), (best.0 + 1.0 / n as f64).min(1.0));
    for _ in 0..60 {
        let m1 = lo + (hi - lo) * 0.382;
        let m2 = lo + (hi - lo) * 0.618;
        if obstacles.clearance(at(m1)) < obstacles.clearance(at(m2)) {
            lo = m1;
        } else {
            hi = m2;
        }
    }
    let t = (lo + hi) / 2.0;
    let c = obstacles.clearance(at(t));
    if c > best.1 {
        best = (t, c);
    }
    (at(best.0), best.1)
}
