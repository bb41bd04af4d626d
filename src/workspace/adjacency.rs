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

use crate::geom::{Segment, Vec2, EPS};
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
                    for opening in cut_walls(s, &obstacles.segments) {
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

fn collinear_overlap(e: &Segment, f: &Segment) -> Option<Segment> {
    let d = e.b - e.a;
    let len2 = d.norm_squared();
    if len2 <= 0.0 {
        return None;
    }
    let len = len2.sqrt();
    let off = |p: Vec2| ((p - e.a).x * d.y - (p - e.a).y * d.x).abs() / len;
    if off(f.a) > EPS || off(f.b) > EPS {
        return None;
    }
    let t = |p: Vec2| (p - e.a).dot(&d) / len2;
    let (t0, t1) = {
        let (u, v) = (t(f.a), t(f.b));
        (u.min(v).max(0.0), u.max(v).min(1.0))
    };
    ((t1 - t0) * len > EPS).then(|| Segment::new(e.a + d * t0, e.a + d * t1))
}

/// The stretches where an edge of one polygon lies on an edge of the other.
pub fn shared_stretches(a: &[Segment], b: &[Segment]) -> Vec<Segment> {
    a.iter().flat_map(|e| b.iter().filter_map(move |f| collinear_overlap(e, f))).collect()
}

/// The parts of `s` not covered by collinear wall pieces.
fn cut_walls(s: &Segment, walls: &[Segment]) -> Vec<Segment> {
    let d = s.b - s.a;
    let len2 = d.norm_squared();
    let mut covered: Vec<(f64, f64)> = walls
        .iter()
        .filter_map(|w| collinear_overlap(s, w))
        .map(|o| {
            let (u, v) = ((o.a - s.a).dot(&d) / len2, (o.b - s.a).dot(&d) / len2);
            (u.min(v), u.max(v))
        })
        .collect();
    covered.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut out = Vec::new();
    let mut t = 0.0;
    for (u, v) in covered {
        if u > t {
            out.push((t, u));
        }
        t = t.max(v);
    }
    if t < 1.0 {
        out.push((t, 1.0));
    }
    out.into_iter().filter(|(u, v)| (v - u) * len2.sqrt() > EPS).map(|(u, v)| Segment::new(s.a + d * u, s.a + d * v)).collect()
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
