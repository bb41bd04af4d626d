//! Capacity: can the robots that may stand in a region at once fit there
//! with pairwise `safety_distance` between centres and the clearance arrival
//! needs: a robot AT a region keeps `safety_distance` from the region's own
//! edges (the virtual walls of its frame, `Plan::frame_boundary`, or walls)
//! and from every static obstacle, so its centre lies in the region's
//! *clear part* `K = { x in P : c(x) >= D_s }`, with `c(x)` the distance to
//! the nearest region edge, wall segment or disc surface.
//!
//! Demand: the most robots of the team that can be in the region at once:
//! the maximum, over the global states the composition reaches, of the robots
//! of the groups AT a state in the region or MOVING from or to it. When the
//! reachable states are not known (too many), the robots of every group with
//! a state in the region, an upper bound; a refutation against that bound is
//! then not shown reachable and the caller reports it as inconclusive. The
//! *settled demand* counts only the groups AT a state in the region (a group
//! MOVING out of or into it may have robots in the other region, so only the
//! settled ones are known to be in `K`).
//!
//! Two answers, each sound on its own side:
//! - Refutation (necessary condition): discs of radius `r = D_s / 2` around
//!   the settled robots' centres are disjoint and lie in `K + B(r)`, every
//!   point of which has `c >= D_s - r = D_s / 2` (c is 1-Lipschitz). Cover
//!   the region's bounding box with square cells of side `s`: a cell meets
//!   that set only if its centre `m` is in `P` and `c(m) >= D_s / 2 - s/sqrt 2`
//!   (a point of the set is within `s / sqrt 2` of `m`, and that far inside
//!   `P`), so `N pi r^2 <= s^2 * #{such cells}`, the *packing bound*. When no
//!   cell centre has `c(m) >= D_s - s/sqrt 2`, `K` is empty and the bound is
//!   0. The cell side is `D_s / 8`, coarsened so that at most
//!   [`MAX_CELLS`] cells are visited (coarser cells only weaken the bound;
//!   the centre is asked to be in `P` only while `s / sqrt 2` is below the
//!   clearance tested, which is what makes a centre near the set inside).
//! - Proof (constructive): a hexagonal lattice of spacing D_s, tried at
//!   several offsets and rotations, keeping lattice points strictly inside the
//!   region with `c >= D_s`; `demand` points found is a placement, re-checked
//!   pairwise before it is reported.
//!
//!   Only the lattice points in the region's bounding box are visited (a
//!   range of the second index per value of the first), and the search
//!   stops at `demand` points, so its work follows the demand, not the
//!   region's size in units of `D_s`; it asks the run's deadline once per
//!   lattice row.
//!
//! Between the two the answer is inconclusive.

use crate::geom::Vec2;
use crate::limits::Budget;
use crate::plan::{Plan, RegionPair, Team};

use super::Obstacles;

#[derive(Clone, Debug, PartialEq)]
pub enum Fit {
    /// A placement of `demand` centres (re-checked).
    Fits { placement: Vec<Vec2> },
    /// The packing bound shows at most `bound` robots fit, fewer than the
    /// `settled` robots AT the region at once (0: no point of the region has
    /// the clearance).
    TooSmall { bound: usize, settled: usize },
    /// Neither: the lattice placed `placed` and the bound allows `bound`.
    Unknown { placed: usize, bound: usize },
    /// The run's deadline passed during the lattice search, after `placed`.
    Stopped { limit: String, placed: usize, bound: usize },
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
pub fn capacities(
    plan: &Plan,
    team: &Team,
    obstacles: &Obstacles,
    occupancies: Option<&[Vec<RegionPair>]>,
    budget: &Budget,
) -> Vec<Capacity> {
    let ds = plan.robots.safety_distance;
    let mut out = Vec::new();
    for (ri, region) in plan.workspace.regions.iter().enumerate() {
        let groups: Vec<&crate::plan::Group> = team.groups.iter().filter(|g| g.lts.states.iter().any(|s| s.region == ri)).collect();
        if groups.is_empty() {
            continue;
        }
        let settled = match occupancies {
            Some(occ) => occ
                .iter()
                .map(|o| team.groups.iter().zip(o).filter(|(_, &p)| p == RegionPair::at(ri)).map(|(g, _)| g.robots.len()).sum::<usize>())
                .max()
                .unwrap_or(0),
            None => groups.iter().map(|g| g.robots.len()).sum(),
        };
        let (demand, groups): (usize, Vec<&crate::plan::Group>) = match occupancies {
            Some(occ) => {
                let inside = |o: &Vec<RegionPair>| -> Vec<&crate::plan::Group> {
                    team.groups.iter().zip(o).filter(|(_, p)| p.regions().contains(&ri)).map(|(g, _)| g).collect()
                };
                let count = |gs: &[&crate::plan::Group]| gs.iter().map(|g| g.robots.len()).sum::<usize>();
                // The first state of maximal demand (the occupancies are sorted, so this is deterministic).
                let best = occ.iter().map(inside).fold(Vec::new(), |best, gs| if count(&gs) > count(&best) { gs } else { best });
                (count(&best), best)
            }
            None => (groups.iter().map(|g| g.robots.len()).sum(), groups),
        };
        let poly = &region.polygon;
        let bound = packing_bound(poly, obstacles, ds);
        let fit = if settled > bound {
            Fit::TooSmall { bound, settled }
        } else {
            match hex_placement(poly, obstacles, ds, demand, budget) {
                Err((limit, placed)) => Fit::Stopped { limit, placed, bound },
                Ok(placement) if placement.len() >= demand && placement_is_valid(&placement[..demand], poly, obstacles, ds) => {
                    Fit::Fits { placement: placement[..demand].to_vec() }
                }
                Ok(placement) => Fit::Unknown { placed: placement.len(), bound },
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

/// The most cells [`packing_bound`] visits.
pub const MAX_CELLS: f64 = 250_000.0;

/// `c(x)`: the distance from `x` to the nearest edge of `poly`, wall segment or disc surface.
fn clearance(p: Vec2, poly: &crate::geom::Polygon, obstacles: &Obstacles) -> f64 {
    poly.boundary_distance(p).min(obstacles.clearance(p))
}

/// The packing bound of the module comment: at most this many robots stand
/// in `poly` with the clearance arrival needs.
pub fn packing_bound(poly: &crate::geom::Polygon, obstacles: &Obstacles, ds: f64) -> usize {
    let (lo, hi) = poly.bbox();
    let size = hi - lo;
    let side = (ds / 8.0).max((size.x * size.y / MAX_CELLS).sqrt());
    if !(side > 0.0 && side.is_finite()) {
        return 0;
    }
    let (nx, ny) = ((size.x / side).ceil().max(1.0) as usize, (size.y / side).ceil().max(1.0) as usize);
    let slack = side * std::f64::consts::FRAC_1_SQRT_2;
    let (mut near, mut clear_part) = (0usize, false);
    for i in 0..nx {
        for j in 0..ny {
            let m = lo + Vec2::new((i as f64 + 0.5) * side, (j as f64 + 0.5) * side);
            // A point with c >= t inside P is that far from every edge, so a
            // centre within slack < t of it is inside P too: the test may ask
            // for it only then.
            let inside = poly.contains(m);
            let c = clearance(m, poly, obstacles);
            if c >= ds / 2.0 - slack && (inside || slack >= ds / 2.0) {
                near += 1;
            }
            clear_part |= c >= ds - slack && (inside || slack >= ds);
        }
    }
    if !clear_part {
        return 0;
    }
    let r = ds / 2.0;
    ((near as f64 * side * side) / (std::f64::consts::PI * r * r)).floor() as usize
}

fn admissible(p: Vec2, poly: &crate::geom::Polygon, obstacles: &Obstacles, ds: f64) -> bool {
    poly.contains_strictly(p) && clearance(p, poly, obstacles) >= ds
}

/// The range of `j` for which `base + e1 i + e2 j` can lie in `[lo, hi]` for
/// this `i`, widened by one step on each side (the admissibility test
/// decides; this only skips points outside the box), or `None` when no `j`
/// does. `e2.y` is never near 0 for the rotations used.
fn row_range(base: Vec2, e1: Vec2, e2: Vec2, i: i64, lo: Vec2, hi: Vec2, steps: i64) -> Option<(i64, i64)> {
    let q = base + e1 * i as f64;
    let mut range = (-steps as f64, steps as f64);
    for (qk, ek, lok, hik) in [(q.x, e2.x, lo.x, hi.x), (q.y, e2.y, lo.y, hi.y)] {
        if ek.abs() < 1e-9 * e2.norm() {
            // The coordinate hardly moves with j: the row is in or out.
            if qk < lok - e2.norm() || qk > hik + e2.norm() {
                return None;
            }
            continue;
        }
        let (a, b) = ((lok - qk) / ek, (hik - qk) / ek);
        range = (range.0.max(a.min(b) - 1.0), range.1.min(a.max(b) + 1.0));
    }
    let (from, to) = (range.0.ceil(), range.1.floor());
    (from <= to).then(|| (from as i64, to as i64))
}

/// The largest hexagonal-lattice placement found, stopping as soon as one
/// offset gives `want` points; `Err` with the limit and the points placed
/// so far when the run's deadline passes.
fn hex_placement(
    poly: &crate::geom::Polygon,
    obstacles: &Obstacles,
    ds: f64,
    want: usize,
    budget: &Budget,
) -> Result<Vec<Vec2>, (String, usize)> {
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
                let base = centre + e1 * (ox as f64 / 4.0) + e2 * (oy as f64 / 4.0);
                let mut pts = Vec::new();
                'rows: for i in -steps..=steps {
                    budget.check_time().map_err(|l| (l.to_string(), best.len().max(pts.len())))?;
                    let Some((from, to)) = row_range(base, e1, e2, i, lo, hi, steps) else { continue };
                    for j in from..=to {
                        let p = base + e1 * i as f64 + e2 * j as f64;
                        if admissible(p, poly, obstacles, ds) {
                            pts.push(p);
                            if pts.len() >= want {
                                break 'rows;
                            }
                        }
                    }
                }
                if pts.len() > best.len() {
                    best = pts;
                }
                if best.len() >= want {
                    return Ok(best);
                }
            }
        }
    }
    Ok(best)
}

/// Independent re-check of a placement: every centre admissible (inside, `D_s`
/// from the region's edges and the static obstacles), all pairs at least D_s apart.
pub fn placement_is_valid(pts: &[Vec2], poly: &crate::geom::Polygon, obstacles: &Obstacles, ds: f64) -> bool {
    pts.iter().all(|p| admissible(*p, poly, obstacles, ds))
        && (0..pts.len()).all(|i| (i + 1..pts.len()).all(|j| (pts[i] - pts[j]).norm() >= ds))
}
