//! Re-checks geometry obligations: goal distances re-measured (default goals
//! against a grid), capacity demands recomputed from the plan by a fresh
//! exploration, placements re-checked pairwise and against walls, packing
//! bounds recomputed; adjacency and roadmap verdicts must agree with the
//! faults their evidence lists (the passages are not re-measured). Distances
//! are computed here, not with `geom`'s closest-point code.

use super::skeleton_rules::Rules;
use super::{team, RecheckOutcome};
use crate::cert::evidence::{CapacityFit, Evidence};
use crate::cert::model::{Obligation, Verdict};
use crate::geom::{Segment, Vec2};
use crate::plan::Plan;

/// The boundary's edges, then every wall's segments, in plan order.
fn wall_segments(plan: &Plan) -> Vec<Segment> {
    let mut segs: Vec<Segment> = plan.workspace.boundary.edges().collect();
    for w in &plan.workspace.walls {
        segs.extend(w.points.windows(2).map(|q| Segment::new(q[0], q[1])));
    }
    segs
}

pub(super) fn obstacle_distance(plan: &Plan, p: Vec2) -> f64 {
    let segs = wall_segments(plan);
    let d_seg = segs.iter().map(|s| point_segment(p, s.a, s.b)).fold(f64::INFINITY, f64::min);
    let d_disc = plan.workspace.discs.iter().map(|d| (p - d.center).norm() - d.radius).fold(f64::INFINITY, f64::min);
    d_seg.min(d_disc)
}

/// Distance from a point to a segment, computed here rather than with `geom`.
fn point_segment(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    let d = b - a;
    let t = if d.norm_squared() > 0.0 { ((p - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + d * t)).norm()
}

fn region_of<'a>(plan: &'a Plan, name: &str) -> Option<&'a crate::plan::Region> {
    plan.workspace.regions.iter().find(|r| r.name == name)
}

fn vec2(p: &[f64; 2]) -> Vec2 {
    Vec2::new(p[0], p[1])
}

const TOL: f64 = 1e-6;

pub(super) fn goal_clearance(o: &Obligation, plan: &Plan, region: &str) -> RecheckOutcome {
    let Some(r) = region_of(plan, region) else { return RecheckOutcome::Failed(format!("no region {region}")) };
    let Evidence::GoalClearance(ev) = &o.evidence else { return RecheckOutcome::Failed("no goal clearance evidence".into()) };
    let goal = vec2(&ev.goal);
    match r.declared_goal {
        Some(g) if (g - goal).norm() > TOL => return RecheckOutcome::Failed("the goal is not the plan's".into()),
        Some(_) => {}
        None => {
            // The default goal is the point farthest from the region's boundary (within 1 mm):
            // no point of a fine grid may be farther from the boundary by more than the grid's reach.
            let pts = r.polygon.points();
            let bd = |p: Vec2| (0..pts.len()).map(|i| point_segment(p, pts[i], pts[(i + 1) % pts.len()])).fold(f64::INFINITY, f64::min);
            let (mut lo, mut hi) = (pts[0], pts[0]);
            for p in pts {
                lo = lo.inf(p);
                hi = hi.sup(p);
            }
            let n = 60;
            let step = (hi - lo) / n as f64;
            let slack = step.norm() / 2.0 + 1e-3 + TOL;
            let mine = bd(goal);
            for i in 0..=n {
                for j in 0..=n {
                    let p = Vec2::new(lo.x + step.x * i as f64, lo.y + step.y * j as f64);
                    if r.polygon.contains(p) && bd(p) > mine + slack {
                        return RecheckOutcome::Failed(format!(
                            "the default goal is {mine:.4} m from the boundary, but ({:.3}, {:.3}) is {:.4} m from it",
                            p.x,
                            p.y,
                            bd(p)
                        ));
                    }
                }
            }
            if !r.polygon.contains(goal) {
                return RecheckOutcome::Failed("the default goal is outside its region".into());
            }
        }
    }
    let pts = r.polygon.points();
    let edge_of = |p: Vec2| (0..pts.len()).map(|i| point_segment(p, pts[i], pts[(i + 1) % pts.len()])).fold(f64::INFINITY, f64::min);
    let (edge, wall) = (edge_of(goal), obstacle_distance(plan, goal));
    let ds = plan.robots.safety_distance;
    if (ev.wall_distance - wall).abs() > 1e-5 || (ev.edge_distance - edge).abs() > 1e-5 {
        return RecheckOutcome::Failed(format!(
            "re-measured distances: walls {wall:.6}, edges {edge:.6}, which the evidence does not state"
        ));
    }
    if !r.stations.is_empty() {
        return station_clearance(o, r, ev, plan, &edge_of);
    }
    let ok = wall >= ds - TOL && edge >= ds - TOL;
    match (ok, o.verdict) {
        (true, Verdict::Holds) | (false, Verdict::Refuted) => {
            RecheckOutcome::Confirmed(format!("walls {wall:.4} m, edges {edge:.4} m, D_s {ds}"))
        }
        _ => {
            RecheckOutcome::Failed(format!("re-measured walls {wall:.6} m, edges {edge:.6} m against D_s {ds}: the verdict should differ"))
        }
    }
}

/// A geometry verdict must agree with the faults its evidence lists (the
/// passages themselves are not re-measured here).
pub(super) fn listed_faults(o: &Obligation) -> RecheckOutcome {
    let n = match &o.evidence {
        Evidence::Adjacency(a) => a.non_adjacent_steps.len(),
        Evidence::DeclaredAdjacency(a) => a.unsupported.len(),
        Evidence::Roadmap(r) => r.faults.len(),
        _ => return RecheckOutcome::Failed("the evidence is not a list of geometry faults".into()),
    };
    match (n, o.verdict) {
        (0, Verdict::Holds) => RecheckOutcome::NotRechecked("no fault listed; the geometry itself is not re-measured".into()),
        (k, Verdict::Refuted) if k > 0 => RecheckOutcome::NotRechecked(format!("{k} fault(s) listed; not re-measured")),
        (k, v) => RecheckOutcome::Failed(format!("{k} fault(s) listed but the verdict is {}", v.as_str())),
    }
}

pub(super) fn capacity(o: &Obligation, plan: &Plan, team_name: &str, region: &str) -> RecheckOutcome {
    let Some(r) = region_of(plan, region) else { return RecheckOutcome::Failed(format!("no region {region}")) };
    let Some(ri) = plan.workspace.regions.iter().position(|x| x.name == region) else {
        return RecheckOutcome::Failed(format!("no region {region}"));
    };
    let t = match team(plan, team_name) {
        Ok(t) => t,
        Err(c) => return c,
    };
    let ds = plan.robots.safety_distance;
    // The demand: the most robots of the team in the region at once over the
    // reachable states (re-explored here), or the static bound when the
    // certificate says the reachable states were not known.
    let Evidence::Capacity(ev) = &o.evidence else { return RecheckOutcome::Failed("no capacity evidence".into()) };
    let demand: usize = if !ev.reachable {
        t.groups.iter().filter(|g| g.lts.states.iter().any(|s| s.region == ri)).map(|g| g.robots.len()).sum()
    } else {
        match Rules::new(&[t]).max_in_region(ri, false, 5_000_000) {
            Some(d) => d,
            None => return RecheckOutcome::NotRechecked("more than 5000000 reachable states: the demand is not recomputed".into()),
        }
    };
    if ev.demand != demand as u64 {
        return RecheckOutcome::Failed(format!("the demand in {region} is {demand} robots, the evidence says otherwise"));
    }
    match o.verdict {
        Verdict::Holds => {
            let pts: Vec<Vec2> = match &ev.fit {
                CapacityFit::Placement { placement } => placement.iter().map(vec2).collect(),
                _ => return RecheckOutcome::Failed("a holding capacity without a placement".into()),
            };
            if pts.len() != demand {
                return RecheckOutcome::Failed(format!("the placement has {} robots, the demand is {demand}", pts.len()));
            }
            for (i, p) in pts.iter().enumerate() {
                if !r.polygon.contains_strictly(*p) {
                    return RecheckOutcome::Failed(format!("robot {i} of the placement is not inside {region}"));
                }
                if obstacle_distance(plan, *p) < ds - TOL {
                    return RecheckOutcome::Failed(format!("robot {i} of the placement is closer than D_s to a wall"));
                }
                if r.polygon.boundary_distance(*p) < ds - TOL {
                    return RecheckOutcome::Failed(format!("robot {i} of the placement is closer than D_s to an edge of {region}"));
                }
                for q in &pts[i + 1..] {
                    if (p - q).norm() < ds - TOL {
                        return RecheckOutcome::Failed("two robots of the placement are closer than D_s".into());
                    }
                }
            }
            RecheckOutcome::Confirmed(format!("placement of {demand} robots re-checked"))
        }
        Verdict::Refuted => {
            let CapacityFit::TooSmall { settled_demand, .. } = ev.fit else {
                return RecheckOutcome::Failed("a refuted capacity without a packing bound".into());
            };
            let settled = match Rules::new(&[t]).max_in_region(ri, true, 5_000_000) {
                Some(d) => d,
                None => return RecheckOutcome::NotRechecked("more than 5000000 reachable states: the demand is not recomputed".into()),
            };
            if settled_demand != settled as u64 {
                return RecheckOutcome::Failed(format!("{settled} robots are AT {region} at once, the evidence says otherwise"));
            }
            let bound = clear_packing_bound(plan, &r.polygon, ds);
            if settled > bound {
                RecheckOutcome::Confirmed(format!("packing bound {bound} on the clear part < {settled} robots AT {region}"))
            } else {
                RecheckOutcome::Failed(format!("the packing bound {bound} allows the {settled} robots AT {region}"))
            }
        }
        _ => RecheckOutcome::NotRechecked("inconclusive".into()),
    }
}

/// The packing bound on a region's clear part (the points `D_s` from its
/// edges, walls and discs), recomputed with this module's own distances on
/// the grid docs/reference.md states (cells of side `D_s / 8`, at most
/// 250,000 over the bounding box): a cell whose centre is at least
/// `D_s / 2 - s/sqrt 2` from every edge, wall and disc, and inside the
/// region, may hold part of a robot's `D_s / 2` disc; none at least
/// `D_s - s/sqrt 2` means no robot fits.
fn clear_packing_bound(plan: &Plan, poly: &crate::geom::Polygon, ds: f64) -> usize {
    let (lo, hi) = poly.bbox();
    let side = (ds / 8.0).max(((hi.x - lo.x) * (hi.y - lo.y) / 250_000.0).sqrt());
    if !(side > 0.0 && side.is_finite()) {
        return 0;
    }
    let slack = side / std::f64::consts::SQRT_2;
    let columns = ((hi.x - lo.x) / side).ceil().max(1.0) as usize;
    let rows = ((hi.y - lo.y) / side).ceil().max(1.0) as usize;
    let (mut cells, mut any_clear) = (0usize, false);
    for i in 0..columns {
        for j in 0..rows {
            let m = Vec2::new(lo.x + (i as f64 + 0.5) * side, lo.y + (j as f64 + 0.5) * side);
            let inside = poly.contains(m);
            let c = obstacle_distance(plan, m).min(poly.boundary_distance(m));
            cells += usize::from(c >= ds / 2.0 - slack && (inside || slack >= ds / 2.0));
            any_clear |= c >= ds - slack && (inside || slack >= ds);
        }
    }
    if !any_clear {
        return 0;
    }
    (cells as f64 * side * side / (std::f64::consts::PI * ds * ds / 4.0)).floor() as usize
}

/// The shoelace area of a vertex list, computed here.
fn shoelace(points: &[Vec2]) -> f64 {
    let n = points.len();
    (0..n).map(|i| points[i].x * points[(i + 1) % n].y - points[(i + 1) % n].x * points[i].y).sum::<f64>().abs() / 2.0
}

/// The boundary's area and the regions' total, from the plan's vertices.
fn areas(plan: &Plan) -> (f64, f64) {
    let ws = &plan.workspace;
    (shoelace(ws.boundary.points()), ws.regions.iter().map(|r| shoelace(r.polygon.points())).sum())
}

/// Whether the regions cover the workspace: no area left over, and no edge
/// of a used region away from every wall and every other region's edge
/// (probed at the midpoints of its pieces between the vertices lying on it).
pub(super) fn regions_cover(plan: &Plan) -> bool {
    let (w, r) = areas(plan);
    w - r <= 1e-9 * w.max(1.0) && uncovered_pieces(plan).is_empty()
}

/// Midpoints of the pieces of used regions' edges that face space in no region.
fn uncovered_pieces(plan: &Plan) -> Vec<(usize, Vec2)> {
    let ws = &plan.workspace;
    let used = |k: usize| plan.teams.iter().flat_map(|t| &t.groups).any(|g| g.lts.states.iter().any(|s| s.region == k));
    let mut walls: Vec<Segment> = ws.boundary.edges().collect();
    for w in &ws.walls {
        walls.extend(w.points.windows(2).map(|q| Segment::new(q[0], q[1])));
    }
    let vertices: Vec<Vec2> =
        ws.regions.iter().flat_map(|r| r.polygon.points().iter().copied()).chain(walls.iter().flat_map(|s| [s.a, s.b])).collect();
    let mut out = Vec::new();
    for (k, region) in ws.regions.iter().enumerate().filter(|(k, _)| used(*k)) {
        for e in region.polygon.edges() {
            let d = e.b - e.a;
            let len2 = d.norm_squared();
            if !(len2 > 0.0) {
                continue;
            }
            let mut ts: Vec<f64> = vec![0.0, 1.0];
            ts.extend(
                vertices
                    .iter()
                    .filter(|q| point_segment(**q, e.a, e.b) <= 1e-9)
                    .map(|q| (q - e.a).dot(&d) / len2)
                    .filter(|t| *t > 0.0 && *t < 1.0),
            );
            ts.sort_by(f64::total_cmp);
            ts.dedup();
            for t in ts.windows(2) {
                let m = e.a + d * ((t[0] + t[1]) / 2.0);
                let on_wall = walls.iter().any(|s| point_segment(m, s.a, s.b) <= 1e-9);
                let on_other =
                    ws.regions.iter().enumerate().any(|(j, o)| j != k && o.polygon.edges().any(|s| point_segment(m, s.a, s.b) <= 1e-9));
                if !on_wall && !on_other {
                    out.push((k, m));
                }
            }
        }
    }
    out
}

/// `geometry/coverage`: the areas re-derived, and every listed stretch on an
/// edge of its region, facing no wall and no other region.
pub(super) fn coverage(o: &Obligation, plan: &Plan) -> RecheckOutcome {
    let Evidence::Coverage(ev) = &o.evidence else { return RecheckOutcome::Failed("no coverage evidence".into()) };
    let (w, r) = areas(plan);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-6 * (1.0 + b.abs());
    if !(close(ev.workspace_area, w) && close(ev.region_area, r) && close(ev.uncovered_area, (w - r).max(0.0))) {
        return RecheckOutcome::Failed(format!("the areas are {w} (workspace) and {r} (regions), the evidence says otherwise"));
    }
    let pieces = uncovered_pieces(plan);
    let walls = plan.wall_segments();
    for s in &ev.stretches {
        let Some(k) = plan.workspace.regions.iter().position(|x| x.name == s.region) else {
            return RecheckOutcome::Failed(format!("no region {}", s.region));
        };
        let m = (vec2(&s.from) + vec2(&s.to)) / 2.0;
        let on_edge = plan.workspace.regions[k].polygon.edges().any(|e| point_segment(m, e.a, e.b) <= 1e-6);
        let facing = pieces.iter().any(|(j, _)| *j == k) && !walls.iter().any(|w| point_segment(m, w.a, w.b) <= 1e-9);
        if !on_edge || !facing {
            return RecheckOutcome::Failed(format!("a stretch of {} does not face space in no region", s.region));
        }
    }
    match (o.verdict, pieces.is_empty() && w - r <= 1e-9 * w.max(1.0)) {
        (Verdict::Refuted, false) => RecheckOutcome::Confirmed(format!("{} m^2 of the floor in no region", (w - r).max(0.0))),
        (Verdict::Holds, true) => RecheckOutcome::Confirmed("the regions cover the workspace".into()),
        _ => RecheckOutcome::Failed("the verdict does not match the re-derived coverage".into()),
    }
}

/// A region with stations: each station's distances re-measured, every pair
/// of stations compared, and the verdict judged on the stations alone.
fn station_clearance(
    o: &Obligation,
    r: &crate::plan::Region,
    ev: &crate::cert::evidence::GoalClearanceEvidence,
    plan: &Plan,
    edge_of: &dyn Fn(Vec2) -> f64,
) -> RecheckOutcome {
    let ds = plan.robots.safety_distance;
    if ev.stations.len() != r.stations.len() {
        return RecheckOutcome::Failed(format!("the plan gives {} stations, the evidence {}", r.stations.len(), ev.stations.len()));
    }
    let mut ok = true;
    for (k, (st, rec)) in r.stations.iter().zip(&ev.stations).enumerate() {
        let (edge, wall) = (edge_of(*st), obstacle_distance(plan, *st));
        if (vec2(&rec.point) - st).norm() > TOL || (rec.wall_distance - wall).abs() > 1e-5 || (rec.edge_distance - edge).abs() > 1e-5 {
            return RecheckOutcome::Failed(format!(
                "station {k}: re-measured walls {wall:.6}, edges {edge:.6}, which the evidence does not state"
            ));
        }
        ok &= wall >= ds - TOL && edge >= ds - TOL;
    }
    let mut least = f64::INFINITY;
    for (i, a) in r.stations.iter().enumerate() {
        for b in &r.stations[i + 1..] {
            least = least.min((a - b).norm());
        }
    }
    let stated = ev.closest_stations.as_ref().map_or(f64::INFINITY, |p| p.distance);
    if (least.is_finite() || stated.is_finite()) && !((least - stated).abs() <= 1e-5) {
        return RecheckOutcome::Failed(format!("the closest stations are {least:.6} m apart, the evidence says {stated}"));
    }
    ok &= !(least < ds - TOL);
    match (ok, o.verdict) {
        (true, Verdict::Holds) | (false, Verdict::Refuted) => {
            RecheckOutcome::Confirmed(format!("{} stations re-measured, closest pair {least:.4} m, D_s {ds}", r.stations.len()))
        }
        _ => RecheckOutcome::Failed(format!("re-measured {} stations against D_s {ds}: the verdict should differ", r.stations.len())),
    }
}

/// Own derivation of the `geometry/doorway-clear` items, region by region
/// (the region, its standing points near a crossed doorway as (point, the
/// doorway's other region, distance), and the waiting groups), for the
/// regions that have any.
pub(super) fn doorway_items(plan: &Plan) -> Vec<(usize, Vec<(Vec2, usize, f64)>, Vec<String>)> {
    let doorways = Doorways::of(plan);
    let mut out = Vec::new();
    for r in 0..plan.workspace.regions.len() {
        let near = doorways.near(r);
        let waiting = doorways.waiting(r);
        if !near.is_empty() || !waiting.is_empty() {
            out.push((r, near, waiting));
        }
    }
    out
}

/// The region of group `g`'s state `q`.
fn region_of_state(g: &crate::plan::Group, q: usize) -> usize {
    g.lts.states[q].region
}

/// What the doorway items are derived from: the safety distance `ds`, the
/// largest stopping distance of any team (one period at full speed plus
/// braking), the walls and boundary, and every group with its full name.
struct Doorways<'p> {
    plan: &'p Plan,
    ds: f64,
    stop: f64,
    walls: Vec<Segment>,
    all: Vec<(String, &'p crate::plan::Group)>,
}

impl<'p> Doorways<'p> {
    fn of(plan: &'p Plan) -> Doorways<'p> {
        let stop = plan.teams.iter().fold(0.0f64, |m, t| {
            let brake = match t.model.max_acceleration {
                Some(a) => t.max_speed * t.max_speed / (2.0 * a),
                None => 0.0,
            };
            m.max(t.max_speed * plan.controller.dt + brake)
        });
        let all = plan.teams.iter().flat_map(|t| t.groups.iter().map(move |g| (format!("{}.{}", t.name, g.name), g))).collect();
        Doorways { plan, ds: plan.robots.safety_distance, stop, walls: wall_segments(plan), all }
    }

    /// Region `r`'s standing points (its stations, else its goal) closer
    /// than `ds + stop` to a doorway into a region `s` that a group crosses
    /// while another stands in `r`, as (point, s, distance).
    fn near(&self, r: usize) -> Vec<(Vec2, usize, f64)> {
        let ws = &self.plan.workspace;
        let points: Vec<Vec2> = if ws.regions[r].stations.is_empty() {
            vec![ws.regions[r].declared_goal.unwrap_or_else(|| ws.regions[r].polygon.pole_of_inaccessibility(1e-3))]
        } else {
            ws.regions[r].stations.clone()
        };
        let standing: Vec<&str> =
            self.all.iter().filter(|(_, g)| g.lts.states.iter().any(|st| st.region == r)).map(|(n, _)| n.as_str()).collect();
        let mut near = Vec::new();
        for s in (0..ws.regions.len()).filter(|&s| s != r) {
            let crossing = self.crossing(r, s);
            if !crossing.iter().any(|c| standing.iter().any(|h| h != c)) {
                continue;
            }
            for d in &self.doors(r, s) {
                for &p in &points {
                    let dist = point_segment(p, d.a, d.b);
                    if dist < self.ds + self.stop {
                        near.push((p, s, dist));
                    }
                }
            }
        }
        near
    }

    /// The groups with a step between regions `r` and `s` (either way).
    fn crossing(&self, r: usize, s: usize) -> Vec<&str> {
        self.all
            .iter()
            .filter(|(_, g)| {
                (0..g.lts.states.len()).any(|q| {
                    g.lts.succ[q].iter().any(|&q2| {
                        let pair = (region_of_state(g, q), region_of_state(g, q2));
                        pair == (r, s) || pair == (s, r)
                    })
                })
            })
            .map(|(n, _)| n.as_str())
            .collect()
    }

    /// The doorways between regions `r` and `s`: the stretches of their
    /// shared edges no wall covers, at least `2 ds` long.
    fn doors(&self, r: usize, s: usize) -> Vec<Segment> {
        let ws = &self.plan.workspace;
        let mut doors = Vec::new();
        for e in ws.regions[r].polygon.edges() {
            for f in ws.regions[s].polygon.edges() {
                if let Some(shared) = e.collinear_overlap(&f) {
                    doors.extend(shared.uncovered_by(&self.walls).into_iter().filter(|d| (d.b - d.a).norm() >= 2.0 * self.ds));
                }
            }
        }
        doors
    }

    /// The groups with a barrier state in region `r` while another group
    /// passes through `r` (enters from one region and leaves to another).
    fn waiting(&self, r: usize) -> Vec<String> {
        let passes = |g: &crate::plan::Group| {
            (0..g.lts.states.len()).filter(|&q| region_of_state(g, q) == r).any(|q| {
                let into: Vec<usize> = (0..g.lts.states.len())
                    .filter(|&p| g.lts.succ[p].contains(&q) && region_of_state(g, p) != r)
                    .map(|p| region_of_state(g, p))
                    .collect();
                g.lts.succ[q].iter().map(|&p| region_of_state(g, p)).filter(|&x| x != r).any(|x| into.iter().any(|&y| y != x))
            })
        };
        self.all
            .iter()
            .filter(|(n, g)| {
                g.lts.states.iter().any(|st| st.region == r && st.sync.is_some()) && self.all.iter().any(|(m, h)| m != n && passes(h))
            })
            .map(|(n, _)| n.clone())
            .collect()
    }
}

/// `geometry/doorway-clear/<region>`: the items derived again and compared with the evidence.
pub(super) fn doorway_clear(o: &Obligation, plan: &Plan, region: &str) -> RecheckOutcome {
    let Evidence::DoorwayClear(ev) = &o.evidence else { return RecheckOutcome::Failed("no doorway-clear evidence".into()) };
    let Some(r) = plan.workspace.regions.iter().position(|x| x.name == region) else {
        return RecheckOutcome::Failed(format!("no region {region}"));
    };
    let items = doorway_items(plan);
    let Some((_, near, waiting)) = items.iter().find(|(k, _, _)| *k == r) else {
        return RecheckOutcome::Failed(format!("the plan gives {region} no doorway item"));
    };
    let names = &plan.workspace.regions;
    let mut stated: Vec<(Vec2, String, f64)> = ev.near.iter().map(|n| (vec2(&n.point), n.to.clone(), n.distance)).collect();
    let mut mine: Vec<(Vec2, String, f64)> = near.iter().map(|(p, s, d)| (*p, names[*s].name.clone(), *d)).collect();
    let key = |a: &(Vec2, String, f64), b: &(Vec2, String, f64)| {
        a.1.cmp(&b.1).then(a.2.total_cmp(&b.2)).then(a.0.x.total_cmp(&b.0.x)).then(a.0.y.total_cmp(&b.0.y))
    };
    stated.sort_by(key);
    mine.sort_by(key);
    let same = stated.len() == mine.len()
        && stated.iter().zip(&mine).all(|(a, b)| a.1 == b.1 && (a.0 - b.0).norm() <= 1e-6 && (a.2 - b.2).abs() <= 1e-6);
    let groups: Vec<&String> = ev.waiting.iter().map(|w| &w.group).collect();
    if !same {
        return RecheckOutcome::Failed(format!(
            "re-derived {} standing points near crossed doorways, the evidence lists {}",
            mine.len(),
            stated.len()
        ));
    }
    if groups.len() != waiting.len() || groups.iter().zip(waiting).any(|(a, b)| *a != b) {
        return RecheckOutcome::Failed(format!("re-derived waiting groups {waiting:?}, the evidence lists {groups:?}"));
    }
    RecheckOutcome::Confirmed(format!("{} standing points near crossed doorways, {} barrier states in passages", mine.len(), waiting.len()))
}
