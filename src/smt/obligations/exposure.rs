//! Where a team's robots and the plan's moving obstacles can meet: the map
//! facts the map-aware `joint-feasibility` claim rests on, computed from the
//! plan's polygons (its regions, walls, boundary and discs, and the regions
//! each obstacle is stated to stay in).
//!
//! The reach of an obstacle. Divided by `||dp||`, an obstacle's deployed row
//! is `-e^T u <= gamma h^3 - beta ||e||_*` (e the unit direction from the
//! obstacle to the robot, `||e||_*` its dual norm: 1 for l2, at most sqrt 2
//! for linf). Its right-hand side is negative only when
//! `h < (k beta / gamma)^(1/3)` with k = 1 (l2) or sqrt 2 (linf), that is
//! when the robot is closer than `reach = D_s + (k beta / gamma)^(1/3)` to
//! the obstacle. Every other row (robot neighbours (7), walls, region edges,
//! discs, obstacles that stand still) has a right-hand side `>= 0` on the
//! safe set, so where no moving obstacle is within its reach, u = 0
//! satisfies every row.
//!
//! Premise: a robot is in its frame's area, as the execution semantics say
//! (AT: in the state's region; MOVING: in one of the two regions). It is a
//! property of the controller, not an assumption about the floor: every
//! stretch of the area's boundary that is not a wall and not shared by the
//! frame's two regions is a virtual wall of the frame (`Plan::frame_boundary`),
//! whether another region or space in no region lies beyond it, and the
//! closest-point rows against those and the walls keep the robot's `D_s`
//! disc inside the area while the QPs are solved (docs/reference.md,
//! "Region invariance"). The claims' methods print [`FRAME_PREMISE`], which
//! names the obligations the induction rests on; the sampling places robots
//! the same way.
//!
//! Cases. The robot is in one of its team's frames: AT a region, or MOVING
//! between the two regions of a transition (the union of both polygons);
//! the frame's static rows are the boundary's edges, the walls, the discs,
//! and the frame's virtual walls. An obstacle `o`
//! *exposes* a frame when the frame's area comes within `reach_o` of `o`'s
//! area. A configuration whose rows are infeasible has some obstacle within
//! its reach, so it falls in the case of that obstacle and one of the frames
//! it exposes. In that case the robot `p` is within `reach_o` of `o`'s area
//! `O`, so for any object X the robot's distance to X is at least
//! `dist(O, X) - reach_o` (triangle inequality), which bounds its `h` from
//! below: the static rows by `dist(O, S) - reach_o - D_s` over the exposed
//! frames' static segments and discs S, and another obstacle b's row by
//! `dist(O, O_b) - reach_o - D_s`. Robot neighbours may be anywhere, so their
//! rows keep `h = 0`.
//!
//! Numbers are computed in f64 and every lower bound is lowered by
//! [`MARGIN`] times the workspace's scale before it is used (and a frame is
//! counted as exposed when it is within that margin of the reach), so
//! rounding can only make the claim weaker.

use crate::geom::{Polygon, Segment, Vec2};
use crate::plan::{DynamicObstacle, Plan, RegionPair, SpeedNorm, Team};

/// Relative margin on every computed distance.
pub const MARGIN: f64 = 1e-9;

/// One exposure case: obstacle `obstacle` within its reach of a robot in one
/// of `frames`.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    /// Index of the obstacle in the plan.
    pub obstacle: usize,
    /// `D_s + (k beta / gamma)^(1/3)`.
    pub reach: f64,
    /// The exposed frames, as `A` (AT) or `A->B` (MOVING), in plan order.
    pub frames: Vec<String>,
    /// A lower bound on `h` of every static row of a robot in these frames.
    pub static_h: f64,
    /// Per obstacle of the plan, a lower bound on `h` of its row (0 for
    /// `obstacle` itself).
    pub obstacle_h: Vec<f64>,
}

/// What the map says about one team and the plan's moving obstacles.
#[derive(Clone, Debug, PartialEq)]
pub struct Exposure {
    /// The cases that can occur, by obstacle.
    pub cases: Vec<Case>,
    /// The moving obstacles that expose no frame: (index, reach, lower bound
    /// on the distance from any of the team's frames).
    pub far: Vec<(usize, f64, f64)>,
    /// Robots of the plan other than the one whose rows are considered
    /// (every team's robots are neighbours).
    pub robot_neighbours: usize,
}

/// The dual-norm factor `max ||e||_*` over unit e.
pub fn norm_factor(norm: SpeedNorm) -> f64 {
    match norm {
        SpeedNorm::L2 => 1.0,
        SpeedNorm::Linf => std::f64::consts::SQRT_2,
    }
}

/// The premise the map-aware claims print: where the robots are, and which
/// obligations keep them there.
pub const FRAME_PREMISE: &str = "every robot in its frame's area (AT: the state's region; MOVING: either region of the \
     transition), where the frames' distances are measured; the controller keeps it there: its rows against the area's \
     boundary where that is not a wall and not shared by the frame's regions (the virtual walls, whatever lies beyond: \
     another region or space in no region) keep the robot's D_s disc inside the area in every period whose QP is solved \
     (docs/reference.md, Region invariance); by induction over the periods from the initial placement, step-safe bounds \
     one period of dt and joint-feasibility the QP's solution, and sampled/region-invariant samples the step";

/// `D_s + (k beta / gamma)^(1/3)`: beyond it the obstacle's row has a right-hand side `>= 0`.
pub fn reach(plan: &Plan, o: &DynamicObstacle) -> f64 {
    plan.robots.safety_distance + (norm_factor(o.speed_norm) * o.max_speed / plan.robots.gamma).cbrt()
}

struct FrameGeometry {
    name: String,
    area: Vec<Polygon>,
    virtual_walls: Vec<Segment>,
}

/// The team's frames (`Team::frame_pairs`) with their areas and virtual walls.
fn frames(plan: &Plan, team: &Team) -> Vec<FrameGeometry> {
    let regions = &plan.workspace.regions;
    team.frame_pairs()
        .into_iter()
        .map(|RegionPair { from: a, to: b }| {
            let name = if a == b { regions[a].name.clone() } else { format!("{}->{}", regions[a].name, regions[b].name) };
            let mut area = vec![regions[a].polygon.clone()];
            if b != a {
                area.push(regions[b].polygon.clone());
            }
            FrameGeometry { name, area, virtual_walls: plan.frame_boundary(a, b) }
        })
        .collect()
}

fn area_distance(a: &[Polygon], b: &[Polygon]) -> f64 {
    a.iter().flat_map(|p| b.iter().map(move |q| p.distance_to_polygon(q))).fold(f64::INFINITY, f64::min)
}

fn area_segment_distance(a: &[Polygon], s: &Segment) -> f64 {
    a.iter().map(|p| p.distance_to_segment(s)).fold(f64::INFINITY, f64::min)
}

fn area_point_distance(a: &[Polygon], x: Vec2) -> f64 {
    a.iter().map(|p| p.distance_to_point(x)).fold(f64::INFINITY, f64::min)
}

/// The exposure of `team` (see the module comment).
pub fn exposure(plan: &Plan, team: &Team) -> Exposure {
    let ws = &plan.workspace;
    let (lo, hi) = ws.boundary.bbox();
    let slack = MARGIN * (1.0 + (hi - lo).norm());
    let ds = plan.robots.safety_distance;
    let walls = plan.wall_segments();
    let frames = frames(plan, team);
    let areas: Vec<Vec<Polygon>> = plan.dynamic_obstacles.iter().map(|o| plan.obstacle_area(o)).collect();
    let (mut cases, mut far) = (Vec::new(), Vec::new());
    for (k, o) in plan.dynamic_obstacles.iter().enumerate() {
        if !(o.max_speed > 0.0) {
            continue;
        }
        let r = reach(plan, o);
        let distances: Vec<f64> = frames.iter().map(|f| area_distance(&f.area, &areas[k])).collect();
        let exposed: Vec<&FrameGeometry> = frames.iter().zip(&distances).filter(|(_, &d)| d < r + slack).map(|(f, _)| f).collect();
        if exposed.is_empty() {
            far.push((k, r, distances.iter().copied().fold(f64::INFINITY, f64::min) - slack));
            continue;
        }
        let lower = |d: f64| (d - r - ds - slack).clamp(0.0, 1e3);
        let mut static_d = walls.iter().map(|s| area_segment_distance(&areas[k], s)).fold(f64::INFINITY, f64::min);
        for f in &exposed {
            static_d = f.virtual_walls.iter().map(|s| area_segment_distance(&areas[k], s)).fold(static_d, f64::min);
        }
        for d in &ws.discs {
            static_d = static_d.min((area_point_distance(&areas[k], d.center) - d.radius).max(0.0));
        }
        let obstacle_h =
            (0..plan.dynamic_obstacles.len()).map(|b| if b == k { 0.0 } else { lower(area_distance(&areas[k], &areas[b])) }).collect();
        cases.push(Case {
            obstacle: k,
            reach: r,
            frames: exposed.iter().map(|f| f.name.clone()).collect(),
            // Beyond 1 km no row binds; the cap keeps the script's numbers finite.
            static_h: lower(static_d).min(1e3),
            obstacle_h,
        });
    }
    let robots: usize = plan.teams.iter().flat_map(|t| &t.groups).map(|g| g.robots.len()).sum();
    Exposure { cases, far, robot_neighbours: robots.saturating_sub(1) }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(obstacle_regions: Option<&str>) -> Plan {
        // Two rooms the robot shuttles between (A, B) and a lobby L 1 m
        // away from both, where the person may be told to stay.
        let regions = match obstacle_regions {
            Some(r) => format!(", \"regions\": [\"{r}\"]"),
            None => String::new(),
        };
        let text = format!(
            r#"{{
  "swarmcheck": 1,
  "name": "lobby",
  "workspace": {{
    "boundary": [[0,0],[6,0],[6,3],[0,3]],
    "regions": {{
      "A": {{ "polygon": [[0,0],[1,0],[1,1],[0,1]] }},
      "B": {{ "polygon": [[1,0],[2,0],[2,1],[1,1]] }},
      "L": {{ "polygon": [[3.5,1],[5,1],[5,2.5],[3.5,2.5]] }}
    }}
  }},
  "robots": {{ "safety_distance": 0.15, "max_speed": 0.2, "gamma": 100.0 }},
  "controller": {{ "mode": "decentralized", "dt": 0.02, "nominal_gain": 1.0 }},
  "dynamic_obstacles": [ {{ "name": "person", "max_speed": 0.1 {regions} }} ],
  "teams": [{{ "name": "t", "spec": {{ "swarm": "G F B" }},
    "groups": [{{ "name": "g", "robots": 1, "run": "A B*" }}] }}]
}}"#
        );
        crate::plan::load("lobby.json", &text).unwrap()
    }

    #[test]
    fn an_obstacle_kept_in_a_far_region_exposes_no_frame() {
        let p = plan(Some("L"));
        let e = exposure(&p, &p.teams[0]);
        assert!(e.cases.is_empty(), "{e:?}");
        let (k, reach, d) = e.far[0];
        assert_eq!(k, 0);
        assert!((reach - 0.25).abs() < 1e-12, "reach = 0.15 + (0.1/100)^(1/3) = 0.25: {reach}");
        assert!((d - 1.5).abs() < 1e-6, "B's right edge (x = 2) to L (x = 3.5): {d}");
        assert_eq!(e.robot_neighbours, 0);
    }

    #[test]
    fn an_obstacle_anywhere_exposes_every_frame_and_may_stand_at_a_wall() {
        let p = plan(None);
        let e = exposure(&p, &p.teams[0]);
        assert_eq!(e.cases.len(), 1);
        let c = &e.cases[0];
        assert_eq!(c.frames, ["A", "A->B", "B->A", "B"]);
        assert_eq!(c.static_h, 0.0);
    }

    #[test]
    fn the_edges_of_the_obstacles_region_wall_off_a_robot_next_to_it() {
        // Move B next to L: the frames at B or moving to or from it come
        // within the reach of L; L's edges are virtual walls of those frames,
        // at distance 0 from the person, so the map bounds nothing.
        let mut p = plan(Some("L"));
        p.workspace.regions[1].polygon =
            Polygon::new(vec![Vec2::new(3.0, 1.0), Vec2::new(3.4, 1.0), Vec2::new(3.4, 2.5), Vec2::new(3.0, 2.5)]);
        let e = exposure(&p, &p.teams[0]);
        assert_eq!(e.cases.len(), 1);
        assert_eq!(e.cases[0].frames, ["A->B", "B->A", "B"]);
        assert_eq!(e.cases[0].static_h, 0.0);
    }

    #[test]
    fn a_person_in_the_robots_own_region_meets_its_virtual_walls() {
        let text = r#"{
  "swarmcheck": 1,
  "name": "middle",
  "workspace": {
    "boundary": [[0,0],[10,0],[10,10],[0,10]],
    "regions": { "P": { "polygon": [[4,4],[6,4],[6,6],[4,6]] } },
    "discs": [ { "center": [5, 8], "radius": 0.5 } ]
  },
  "robots": { "safety_distance": 0.15, "max_speed": 0.2, "gamma": 100.0 },
  "controller": { "mode": "decentralized", "dt": 0.02, "nominal_gain": 1.0 },
  "dynamic_obstacles": [ { "name": "person", "max_speed": 0.1, "regions": ["P"] }, { "name": "cart", "max_speed": 0.1, "regions": ["P"] } ],
  "teams": [{ "name": "t", "spec": { "swarm": "G F P" }, "groups": [{ "name": "g", "robots": 1, "run": "P*" }] }]
}"#;
        let p = crate::plan::load("middle.json", text).unwrap();
        let e = exposure(&p, &p.teams[0]);
        assert_eq!(e.cases.len(), 2);
        // The robot's own region's edges are its virtual walls (space in no
        // region lies beyond them), and the person may stand at them: no
        // lower bound on the static rows.
        assert_eq!(e.cases[0].static_h, 0.0, "{:?}", e.cases[0]);
        // Both obstacles share P: either may be at contact in the other's case.
        assert_eq!(e.cases[0].obstacle_h, [0.0, 0.0]);
        assert_eq!(e.cases[1].frames, ["P"]);
    }
}
