//! The typed, validated plan that every stage after loading works on.
//!
//! Built only by [`crate::plan::load`] from the wire types; every index in
//! here is valid (regions, states, sync labels), every polygon is simple and
//! every formula parsed. No serde: serialization stays at the edge.

use crate::geom::{Polygon, Segment, Vec2};
use crate::ltl::Formula;

#[derive(Clone, Debug)]
pub struct Plan {
    pub name: String,
    pub workspace: Workspace,
    pub robots: Robots,
    pub controller: Controller,
    pub dynamic_obstacles: Vec<DynamicObstacle>,
    pub roadmap: Option<Roadmap>,
    pub teams: Vec<Team>,
    /// The top-level formula over every team's region propositions, if any.
    pub spec: Option<Spec>,
    /// The doorways declared as locks, in the plan's order.
    pub resources: Vec<Resource>,
    /// Plausibility warnings found by validation (likely unit mistakes, a
    /// control period too coarse for the barrier condition): the plan is
    /// valid, but probably not meant as written. In the order found.
    pub warnings: Vec<String>,
}

#[derive(Clone, Debug)]
pub struct Workspace {
    pub boundary: Polygon,
    /// Sorted by name; a region index is the position here.
    pub regions: Vec<Region>,
    pub walls: Vec<Wall>,
    pub discs: Vec<Disc>,
    /// Declared adjacency as region index pairs (i < j), sorted, if given:
    /// unordered pairs of neighbours, not a group's [`RegionPair`].
    pub adjacency: Option<Vec<(usize, usize)>>,
}

#[derive(Clone, Debug)]
pub struct Region {
    pub name: String,
    pub polygon: Polygon,
    /// The goal as written in the plan, if any.
    pub declared_goal: Option<Vec2>,
    /// The region's stations as written (empty: none): robots at the region
    /// each drive to their own (docs/plan-format.md, "Stations").
    pub stations: Vec<Vec2>,
}

/// A polyline wall; a closed polygon repeats its first point.
#[derive(Clone, Debug)]
pub struct Wall {
    pub points: Vec<Vec2>,
}

#[derive(Clone, Debug)]
pub struct Disc {
    pub center: Vec2,
    pub radius: f64,
}

#[derive(Clone, Debug)]
pub struct Robots {
    pub safety_distance: f64,
    pub max_speed: f64,
    pub gamma: f64,
    /// The robots' model (`single_integrator` when the plan names none).
    pub model: RobotModel,
    /// m: the bound on every robot's error in every position it uses (0: exact).
    pub position_error: f64,
}

impl Robots {
    /// Ideal robots: exact single integrators without a stated body.
    pub fn ideal(safety_distance: f64, max_speed: f64, gamma: f64) -> Robots {
        Robots { safety_distance, max_speed, gamma, model: RobotModel::default(), position_error: 0.0 }
    }
}

/// How a robot moves and what it is physically (docs/plan-format.md, "Robot models").
#[derive(Clone, Debug, PartialEq)]
pub struct RobotModel {
    pub kind: ModelKind,
    /// m: the radius of the robot's body around the point it is controlled
    /// by (single integrator) or around its axle centre (unicycle).
    pub body_radius: Option<f64>,
    /// m/s^2: the largest change of the commanded velocity per second.
    pub max_acceleration: Option<f64>,
}

impl Default for RobotModel {
    fn default() -> RobotModel {
        RobotModel { kind: ModelKind::SingleIntegrator, body_radius: None, max_acceleration: None }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum ModelKind {
    /// `p' = u`: the barrier's own model.
    SingleIntegrator,
    /// A differential-drive robot controlled through the point
    /// `projection_distance` ahead of its axle.
    Unicycle(Unicycle),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Unicycle {
    /// m: the look-ahead distance l.
    pub projection_distance: f64,
    pub limits: UnicycleLimits,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum UnicycleLimits {
    /// `|v| <= max_linear`, `|omega| <= max_angular`.
    Direct { max_linear: f64, max_angular: f64 },
    /// `|v| + |omega| axle_length / 2 <= wheel_radius max_wheel_speed`.
    Wheels { wheel_radius: f64, axle_length: f64, max_wheel_speed: f64 },
}

impl RobotModel {
    /// The unicycle's parameters, if it is one.
    pub fn unicycle(&self) -> Option<&Unicycle> {
        match &self.kind {
            ModelKind::Unicycle(u) => Some(u),
            ModelKind::SingleIntegrator => None,
        }
    }

    /// The model's name as the plan writes it.
    pub fn name(&self) -> &'static str {
        match self.kind {
            ModelKind::SingleIntegrator => "single_integrator",
            ModelKind::Unicycle(_) => "unicycle",
        }
    }

    /// True for the barrier's own model: an exact single integrator with no
    /// acceleration limit (its proofs need no margin).
    pub fn is_ideal(&self) -> bool {
        self.kind == ModelKind::SingleIntegrator && self.max_acceleration.is_none()
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControllerMode {
    Decentralized,
    Centralized,
}

#[derive(Clone, Debug)]
pub struct Controller {
    pub mode: ControllerMode,
    pub dt: f64,
    /// `None`: unlimited.
    pub sensing_radius: Option<f64>,
    pub nominal_gain: f64,
    pub fallback: Fallback,
    /// s: how old the positions an applied input was computed from are (0: none).
    pub latency: f64,
    /// What a robot held still by its barrier rows does with its nominal input.
    pub deadlock_resolution: DeadlockResolution,
}

/// The deadlock-resolution rule of the closed loop (docs/plan-format.md,
/// `controller.deadlock_resolution`). It changes only the nominal input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DeadlockResolution {
    /// The nominal input is left as it is.
    None,
    /// The consistent perturbation of [27] in the reference (the default).
    Perturbation,
}

impl DeadlockResolution {
    pub fn name(self) -> &'static str {
        match self {
            DeadlockResolution::None => "none",
            DeadlockResolution::Perturbation => "perturbation",
        }
    }
}

/// What a robot does when its barrier QP has no solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fallback {
    /// Zero input (the default).
    Stop,
    /// The input in the speed box that minimizes the largest row violation.
    LeastViolation,
}

impl Fallback {
    pub fn name(self) -> &'static str {
        match self {
            Fallback::Stop => "stop",
            Fallback::LeastViolation => "least_violation",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpeedNorm {
    L2,
    Linf,
}

impl SpeedNorm {
    /// The dual norm of `v`: the largest `v . w` over `||w|| <= 1` in this
    /// norm (`||v||_2` for l2, `||v||_1` for linf).
    pub fn dual_norm(self, v: Vec2) -> f64 {
        match self {
            SpeedNorm::L2 => v.norm(),
            SpeedNorm::Linf => v.x.abs() + v.y.abs(),
        }
    }
}

/// The largest speed at which a robot with speed box `alpha` (per component)
/// and a partner moving at most `partner_speed` in `partner_norm` can close
/// along a row's direction: `||e||_1 alpha + partner_speed ||e||_*`, largest
/// on a diagonal (`||e||_1 = sqrt 2`, and `||e||_* = sqrt 2` for an linf
/// bound, 1 for l2). A wall or disc is a partner of speed 0, a robot
/// neighbour one of its own `alpha` in linf. The `step-safe` derivation
/// (`gamma dt^3 s^2 <= 1` for a row, `R >= D_s + dt s` for the sensing
/// radius) and the plan's dt warning both read it.
pub fn closing_speed(alpha: f64, partner_speed: f64, partner_norm: SpeedNorm) -> f64 {
    let dual = match partner_norm {
        SpeedNorm::L2 => 1.0,
        SpeedNorm::Linf => std::f64::consts::SQRT_2,
    };
    std::f64::consts::SQRT_2 * alpha + partner_speed * dual
}

#[derive(Clone, Debug)]
pub struct DynamicObstacle {
    pub name: String,
    pub max_speed: f64,
    pub speed_norm: SpeedNorm,
    /// The regions the obstacle may be in (indices, sorted), an assumption
    /// the checks rely on; `None`: anywhere inside the boundary.
    pub regions: Option<Vec<usize>>,
    pub motion: ObstacleMotion,
}

/// How the simulation moves an obstacle (the barrier checks assume any
/// motion within the speed bound).
#[derive(Clone, Debug, PartialEq)]
pub enum ObstacleMotion {
    /// Heads for the nearest robot at full speed in its norm, never yielding (the default).
    Pursue,
    /// A random walk at full speed.
    Random,
    /// The waypoints at full speed, looped.
    Path(Vec<Vec2>),
}

impl ObstacleMotion {
    /// How the motion reads in an obligation's method.
    pub fn describe(&self) -> String {
        match self {
            ObstacleMotion::Pursue => "pursues the nearest robot at full speed, never yielding".into(),
            ObstacleMotion::Random => "random walk at full speed, never yielding".into(),
            ObstacleMotion::Path(w) => format!("follows its path of {} waypoints at full speed, looped, never yielding", w.len()),
        }
    }
}

#[derive(Clone, Debug)]
pub struct Roadmap {
    /// Sorted by name.
    pub nodes: Vec<(String, Vec2)>,
    /// Node index pairs (undirected edges of the roadmap).
    pub edges: Vec<(usize, usize)>,
}

/// A formula together with the text it was parsed from.
#[derive(Clone, Debug)]
pub struct Spec {
    pub text: String,
    pub formula: Formula,
    /// JSON path of the string in the plan file (for diagnostics and SARIF).
    pub json_path: String,
}

#[derive(Clone, Debug)]
pub struct Team {
    pub name: String,
    /// The team's `max_speed` if it overrides the robots' one.
    pub max_speed: f64,
    /// The team's robot model (its own `model`, else `robots.model`).
    pub model: RobotModel,
    pub swarm: Spec,
    pub robot: Vec<Spec>,
    pub groups: Vec<Group>,
    /// Sync labels used by this team's groups, sorted; a label index is the position here.
    pub sync_labels: Vec<String>,
    /// The plan's resources (every team carries the same list: a lock is
    /// shared by all teams' groups), so that a composition of teams knows them.
    pub resources: Vec<Resource>,
}

/// A resource (docs/plan-format.md, "Resources"): the passage between two
/// regions, held by every group MOVING along a transition between them
/// (either way); a group may depart along one only while fewer than
/// `capacity` groups, of any team, hold it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Resource {
    pub name: String,
    /// The two regions' indices, the smaller first.
    pub regions: [usize; 2],
    pub capacity: u32,
    pub json_path: String,
}

impl Resource {
    /// Whether a transition between regions `a` and `b` passes through it.
    pub fn crossed_by(&self, a: usize, b: usize) -> bool {
        a != b && self.regions == [a.min(b), a.max(b)]
    }
}

impl Group {
    /// Whether some transition of the group's controller passes through `r`.
    pub fn crosses(&self, r: &Resource) -> bool {
        let st = &self.lts.states;
        self.lts.succ.iter().enumerate().any(|(q, next)| next.iter().any(|&to| r.crossed_by(st[q].region, st[to].region)))
    }
}

#[derive(Clone, Debug)]
pub struct Group {
    pub name: String,
    /// Robot names (generated `<group>.<k>` when the plan gives a count).
    pub robots: Vec<String>,
    pub lts: Lts,
    /// JSON path of the group's `run` or `lts` (for diagnostics and SARIF).
    pub json_path: String,
    /// The `run` string as written, for run-form groups.
    pub run: Option<String>,
}

/// A group's symbolic controller: a labelled transition system.
#[derive(Clone, Debug)]
pub struct Lts {
    pub states: Vec<LtsState>,
    pub initial: usize,
    /// `succ[q]`: successor state indices of `q`, sorted, without duplicates.
    pub succ: Vec<Vec<usize>>,
}

#[derive(Clone, Debug)]
pub struct LtsState {
    /// The state's name (`lts` form) or a generated one (`run` form: `p0`, `l3`, ...).
    pub name: String,
    /// Index into `Workspace::regions`.
    pub region: usize,
    /// Index into the team's `sync_labels`.
    pub sync: Option<usize>,
}

/// Where a group is, as region indices: MOVING along a transition from
/// region `from` to region `to`, or parked AT a region (`from == to`). The
/// frame of its robots (the barrier's region invariance) is this pair, and
/// a team's occupancy is one pair per group. Ordered by `from`, then `to`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct RegionPair {
    pub from: usize,
    pub to: usize,
}

impl RegionPair {
    pub fn new(from: usize, to: usize) -> RegionPair {
        RegionPair { from, to }
    }

    /// Parked AT region `r`.
    pub fn at(r: usize) -> RegionPair {
        RegionPair { from: r, to: r }
    }

    /// Whether the group is parked AT a region (`from == to`).
    pub fn is_parked(self) -> bool {
        self.from == self.to
    }

    /// The same two regions the other way round.
    pub fn reversed(self) -> RegionPair {
        RegionPair { from: self.to, to: self.from }
    }

    /// `[from, to]`.
    pub fn regions(self) -> [usize; 2] {
        [self.from, self.to]
    }
}

impl Team {
    /// The region pairs of the team's frames, in order of first appearance:
    /// for every group state AT its region, and for every transition both
    /// ways (MOVING either way).
    pub fn frame_pairs(&self) -> Vec<RegionPair> {
        let mut pairs: Vec<RegionPair> = Vec::new();
        for g in &self.groups {
            for (q, succ) in g.lts.succ.iter().enumerate() {
                let r = g.lts.states[q].region;
                let mut add = |p: RegionPair| {
                    if !pairs.contains(&p) {
                        pairs.push(p);
                    }
                };
                add(RegionPair::at(r));
                for &q2 in succ {
                    let there = RegionPair::new(r, g.lts.states[q2].region);
                    add(there);
                    add(there.reversed());
                }
            }
        }
        pairs
    }
}

impl Plan {
    /// The teams team `t` is composed with for its own formulas (itself
    /// included, in plan order): those whose groups move through a resource
    /// that a group of `t`, or of a team already coupled with it, moves
    /// through (docs/plan-format.md, rule 8). Just `[t]` without shared
    /// resources.
    pub fn coupled_teams(&self, t: usize) -> Vec<usize> {
        let crossed: Vec<Vec<usize>> = self
            .teams
            .iter()
            .map(|team| (0..self.resources.len()).filter(|&k| team.groups.iter().any(|g| g.crosses(&self.resources[k]))).collect())
            .collect();
        let mut members = vec![t];
        let mut grew = true;
        while grew {
            grew = false;
            for u in 0..self.teams.len() {
                if !members.contains(&u) && members.iter().any(|&m| crossed[m].iter().any(|k| crossed[u].contains(k))) {
                    members.push(u);
                    grew = true;
                }
            }
        }
        members.sort_unstable();
        members
    }

    pub fn region_names(&self) -> Vec<&str> {
        self.workspace.regions.iter().map(|r| r.name.as_str()).collect()
    }

    /// Where an obstacle may be: the polygons of its stated regions, or the boundary.
    pub fn obstacle_area(&self, o: &DynamicObstacle) -> Vec<Polygon> {
        match &o.regions {
            Some(rs) => rs.iter().map(|&r| self.workspace.regions[r].polygon.clone()).collect(),
            None => vec![self.workspace.boundary.clone()],
        }
    }

    /// The static wall segments: the boundary's edges, then every wall's.
    pub fn wall_segments(&self) -> Vec<Segment> {
        let mut segments: Vec<Segment> = self.workspace.boundary.edges().collect();
        for w in &self.workspace.walls {
            segments.extend(w.points.windows(2).map(|p| Segment::new(p[0], p[1])));
        }
        segments
    }

    /// The virtual walls of the frame `(from, to)` (`from == to`: a group AT
    /// `from`; else MOVING between the two): every stretch of the boundary of
    /// the frame's area (region `from`, with region `to`) that does not lie
    /// on the other region of the frame, whatever lies beyond it (another
    /// region, a wall or space in no region). Stretches on a wall segment
    /// ([`Plan::wall_segments`]) are left out: the wall's own row is at least
    /// as strong (a point `D_s` from a segment is `D_s` from every part of
    /// it). A robot that keeps `D_s` from these and from the walls has its
    /// whole safety disc inside the area (docs/reference.md, "Region
    /// invariance"), so it is `D_s` from every region outside its frame.
    pub fn frame_boundary(&self, from: usize, to: usize) -> Vec<Segment> {
        let regions = &self.workspace.regions;
        let other = (to != from).then(|| &regions[to].polygon);
        crate::geom::polygon::union_boundary(&regions[from].polygon, other, &self.wall_segments())
    }

    /// Where an obstacle may be, as a method's assumption reads it.
    pub fn obstacle_area_text(&self, o: &DynamicObstacle) -> String {
        match &o.regions {
            None => "anywhere inside the boundary".into(),
            Some(rs) => {
                let names: Vec<&str> = rs.iter().map(|&r| self.workspace.regions[r].name.as_str()).collect();
                format!("inside regions {} (stated by the plan)", names.join(", "))
            }
        }
    }
}
