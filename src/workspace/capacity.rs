//! Capacity: can the robots that may stand in a region at once fit there
//! with pairwise `safety_distance` between centres and `safety_distance`
//! from every static obstacle?
//!
//! Demand: the most robots of the team that can be in the region at once:
//! the maximum, over the global states the composition reaches, of the robots
//! of the groups AT a state in the region or MOVING from or to it. When the
//! reachable states are not known (too many), the robots of every group with
//! a state in the region, an upper bound; a refutation against that bound is
//! then not shown reachable and the caller reports it as inconclusive.
//!
//! Two answers, each sound on its own side:
//! - Refutation (necessary condition, disk packing): discs of radius
//!   r = D_s / 2 around the centres are disjoint and lie in the region grown
//!   by r, whose area is at most A + P r + pi r^2 (Steiner's formula, an upper
//!   bound for non-convex polygons), so N pi r^2 <= A + P r + pi r^2.
//! - Proof (constructive): a hexagonal lattice of spacing D_s, tried at
//!   several offsets and rotations, keeping lattice points strictly inside the
//!   region and at least D_s from static obstacles; N points found is a
//!   placement, re-checked pairwise before it is reported.
//!
//! Between the two the answer is inconclusive.

use crate::geom::Vec2;
use crate::plan::{Plan, Team};

use super::Obstacles;

#[derive(Clone, Debug, PartialEq)]
pub enum Fit {
    /// A placement of `demand` centres (re-checked).
    Fits { placement: Vec<Vec2> },
    /// The packing bound shows at most `bound` robots fit.
    TooSmall { bound: usize },
    /// Neither: the lattice placed `placed` and the bound allows `bound`.
    Unknown { placed: usize, bound: usize },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Capacity {
    pub region: usize,
    pub demand: usize,
    /// Groups of the team that are in the region in a state of maximal demand.
    pub groups: Vec<String>,
    pub fit: Fit,
    /// Whether the demand is that of a reachable global state (else the static bound).
    pub reachable: bool,
}

/// The regions with any demand from this team, in region order.
/// `occupancies`: per reachable global state, per group, its (from, to)
/// regions (equal when AT), as `skeleton::reachable_occupancies` gives.
pub fn capacities(plan: &Plan, team: &Team, obstacles: &Obstacles, occupancies: Option<&[Vec<(usize, usize)>]>) -> Vec<Capacity> {
    let ds = plan.robots.safety_distance;
    let mut out = Vec::new();
    for (ri, region) in plan.workspace.regions.iter().enumerate() {
        let groups: Vec<&crate::plan::Group> = team.groups.iter().filter(|g| g.lts.states.iter().any(|s| s.region == ri)).collect();
        if groups.is_empty() {
            continue;
        }
        let (demand, groups): (usize, Vec<&crate::plan::Group>) = match occupancies {
            Some(occ) => {
                let inside = |o: &Vec<(usize, usize)>| -> Vec<&crate::plan::Group> {
                    team.groups.iter().zip(o).filter(|(_, &(a, b))| a == ri || b == ri).map(|(g, _)| g).collect()
                };
                let count = |gs: &[&crate::plan::Group]| gs.iter().map(|g| g.robots.len()).sum::<usize>();
                // The first state of maximal demand (the occupancies are sorted, so this is deterministic).
                let best = occ.iter().map(inside).fold(Vec::new(), |best, gs| if count(&gs) > count(&best) { gs } else { best });
                (count(&best), best)
            }
            None => (groups.iter().map(|g| g.robots.len()).sum(), groups),
        };
        let r = ds / 2.0;
        let poly = &region.polygon;
        let grown = poly.area() + poly.perimeter() * r + std::f64::consts::PI * r * r;
        let bound = (grown / (std::f64::consts::PI * r * r)).floor() as usize;
        let fit = if demand > bound {
            Fit::TooSmall { bound }
        } else {
            let placement = hex_placement(poly, obstacles, ds, demand);
            if placement.len() >= demand && placement_is_valid(&placement[..demand], poly, obstacles, ds) {
                Fit::Fits { placement: placement[..demand].to_vec() }
            } else {
                Fit::Unknown { placed: placement.len(), bound }
            }
        };
        out.push(Capacity {
            region: ri,
            demand,
            groups: groups.iter().map(|g| g.name.clone()).collect(),
            fit,
            reachable: occupancies.is_some(),
        });
    }
    out
}

fn admissible(p: Vec2, poly: &crate::geom::Polygon, obstacles: &Obstacles, ds: f64) -> bool {
    poly.contains_strictly(p) && obstacles.clearance(p) >= ds
}

/// The largest hexagonal-lattice placement found (stops early once `want` are found).
fn hex_placement(poly: &crate::geom::Polygon, obstacles: &Obstacles, ds: f64, want: usize) -> Vec<Vec2> {
    let spacing = ds * (1.0 + 1e-9);
    let (lo, hi) = poly.bbox();
    let centre = (lo + hi) / 2.0;
    let reach = (hi - lo).norm() / 2.0 + spacing;
    let steps = (reach / spacing).ceil() as i64 + 1;
    let mut best: Vec<Vec2> = Vec::new();
    for rot in 0..6 {
        let th = rot as f64 * std::f64::consts::PI / 18.0; // 0..50 degrees (the lattice repeats every 60)
        let (c, s) = (th.cos(), th.sin());
        let e1 = Vec2::new(c, s) * spacing;
        let e2 = Vec2::new(c * 0.5 - s * 0.75f64.sqrt(), s * 0.5 + c * 0.75f64.sqrt()) * spacing;
        for ox in 0..4 {
            for oy in 0..4 {
                let off = e1 * (ox as f64 / 4.0) + e2 * (oy as f64 / 4.0);
                let mut pts = Vec::new();
                for i in -steps..=steps {
                    for j in -steps..=steps {
                        let p = centre + off + e1 * i as f64 + e2 * j as f64;
                        if admissible(p, poly, obstacles, ds) {
                            pts.push(p);
                        }
                    }
                }
                if pts.len() > best.len() {
                    best = pts;
                }
                if best.len() >= want {
                    return best;
                }
            }
        }
    }
    best
}

/// Independent re-check of a placement: every centre admissible, all pairs at least D_s apart.
pub fn placement_is_valid(pts: &[Vec2], poly: &crate::geom::Polygon, obstacles: &Obstacles, ds: f64) -> bool {
    pts.iter().all(|p| admissible(*p, poly, obstacles, ds))
        && (0..pts.len()).all(|i| (i + 1..pts.len()).all(|j| (pts[i] - pts[j]).norm() >= ds))
}
