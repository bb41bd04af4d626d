//! Wire types: the plan file exactly as docs/plan-format.md (version 1) writes it.
//!
//! Only serde shapes live here; every meaning (defaults that depend on other
//! fields, cross references, geometry, the ranges of numbers) is decided in
//! `validate`. Unknown fields are rejected everywhere so that a typo cannot
//! weaken a check. The four fields that take more than one shape (a point,
//! a robot model, an obstacle's motion, a group's robots) are read by hand
//! in `shapes`, so that a wrong shape gets a message naming every valid one.
//!
//! The plan's JSON Schema (`swarmcheck schema plan`) is generated from these
//! types: their doc comments are its descriptions, written for the plan's
//! author, and the `schemars` attributes state the ranges and patterns the
//! Rust types do not (a positive number, an identifier, a non-empty list).

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::Deserialize;

pub mod shapes;

use shapes::{region_map, state_map, DistinctNames, FormatVersion, NonNegative, Positive, PositiveGain, IDENTIFIER, PLAN_NAME, SYNC_LABEL};

/// The plan format's version this swarmcheck reads.
pub const FORMAT_VERSION: u64 = 1;

// The format's limits: the schema states them (`shapes`), `validate` enforces them.
/// The largest absolute value of a coordinate or length, in metres.
pub const MAX_COORDINATE: f64 = 1e6;
/// The largest speed, in m/s, and the longest control period, in s.
pub const MAX_SPEED: f64 = 1e6;
pub const MAX_DT: f64 = 1e6;
/// The largest gain (`gamma`, `nominal_gain`).
pub const MAX_GAIN: f64 = 1e9;
/// The most robots one group may have.
pub const MAX_ROBOTS_PER_GROUP: u64 = 10_000;

/// A point `[x, y]`, in metres; any other length is rejected with a message
/// that says so (read and described in `shapes`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point(pub [f64; 2]);

/// A swarmcheck plan, format version 1 (docs/plan-format.md): the workspace
/// geometry, the robots' physical parameters, the barrier controller, and the
/// specification and controllers of every team. The schema states the shape;
/// swarmcheck itself checks the meaning (region names in formulas and runs,
/// simple polygons, regions that do not overlap, numbers of normal size),
/// with located errors.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WirePlan {
    /// Format version: the integer 1. A missing or other value is rejected
    /// before anything else is read.
    #[schemars(with = "FormatVersion")]
    pub swarmcheck: u64,
    /// Letters, digits, `-` and `_` only: it names the output folders
    /// (`reports/<name>/`, ...).
    #[schemars(regex = "PLAN_NAME")]
    pub name: String,
    /// Free text, such as where the numbers come from; ignored by every
    /// check. An extension of this version.
    #[serde(default)]
    pub notes: Vec<String>,
    /// The workspace geometry.
    pub workspace: WireWorkspace,
    /// Physical parameters shared by all robots.
    pub robots: WireRobots,
    /// The barrier controller's parameters.
    pub controller: WireController,
    /// Moving obstacles. Default none.
    #[serde(default)]
    pub dynamic_obstacles: Vec<WireObstacle>,
    /// A waypoint graph for deadlock mitigation. Default none.
    pub roadmap: Option<WireRoadmap>,
    /// At least one team.
    #[schemars(length(min = 1))]
    pub teams: Vec<WireTeam>,
    /// An LTL formula over the region propositions of all teams' groups
    /// together, and over group atoms (`team.group@region`); one obligation
    /// per top-level conjunct.
    pub spec: Option<String>,
    /// Doorways taken as locks by the groups of every team. An addition.
    #[serde(default)]
    pub resources: Vec<WireResource>,
}

/// A lock on the passage between two regions (docs/plan-format.md, "Resources").
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "Resource")]
pub struct WireResource {
    /// An identifier, unique among resources.
    #[schemars(regex = "IDENTIFIER")]
    pub name: String,
    /// The two different regions the resource joins; every transition
    /// between them, either way, passes through it. A pair is declared at
    /// most once.
    #[schemars(length(equal = 2))]
    pub between: Vec<String>,
    /// How many groups may pass through at once. Default 1.
    #[schemars(range(min = 1, max = 10000))]
    pub capacity: Option<u64>,
}

/// The workspace: the outer boundary, the regions and the static obstacles,
/// in metres.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "Workspace")]
pub struct WireWorkspace {
    /// The outer polygon: at least 3 vertices in order around it. Each of
    /// its edges is a wall.
    #[schemars(length(min = 3))]
    pub boundary: Vec<Point>,
    /// Map from region name (an identifier) to region; at least one. Region
    /// names are the atoms of every formula and the words of every run.
    #[schemars(schema_with = "region_map")]
    pub regions: BTreeMap<String, WireRegion>,
    /// Polylines of at least 2 points each; every segment is a static wall.
    /// Write a closed obstacle as a polyline that ends at its first point.
    /// Default none.
    #[serde(default)]
    #[schemars(inner(length(min = 2)))]
    pub walls: Vec<Vec<Point>>,
    /// Static circular obstacles. Default none.
    #[serde(default)]
    pub discs: Vec<WireDisc>,
    /// A declared undirected region graph: pairs of two different region
    /// names, each checked against the geometry. Default: not declared.
    pub adjacency: Option<Vec<[String; 2]>>,
}

/// A region: a simple polygon inside the boundary, not overlapping another
/// region (touching edges are fine).
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "Region")]
pub struct WireRegion {
    /// The region's polygon: at least 3 vertices in order around it.
    #[schemars(length(min = 3))]
    pub polygon: Vec<Point>,
    /// The point robots drive to in this region, strictly inside the
    /// polygon. Default: the point farthest from the region's boundary.
    pub goal: Option<Point>,
    /// Distinct points strictly inside the polygon where robots at the
    /// region stand, one robot each, instead of all driving to the goal.
    /// An extension of this version. Default none.
    #[schemars(length(min = 1))]
    pub stations: Option<Vec<Point>>,
}

/// A static circular obstacle.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "Disc")]
pub struct WireDisc {
    /// The disc's centre.
    pub center: Point,
    /// m, > 0: the disc's radius.
    #[schemars(with = "Positive")]
    pub radius: f64,
}

/// The robots' physical parameters.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "Robots")]
pub struct WireRobots {
    /// D_s (m, > 0): the least distance between the centres of two robots,
    /// and between a robot's centre and a wall, a disc's surface or a
    /// dynamic obstacle.
    #[schemars(with = "Positive")]
    pub safety_distance: f64,
    /// alpha (m/s, > 0): the bound on each component of a robot's velocity
    /// (the infinity-norm bound). A team may override it.
    #[schemars(with = "Positive")]
    pub max_speed: f64,
    /// 1/(m^2 s), > 0: the gain of the barrier condition
    /// dh/dt + gamma h^3 >= 0. Larger values let robots approach constraints
    /// faster.
    #[schemars(with = "PositiveGain")]
    pub gamma: f64,
    /// The robots' motion model and body. Default `"single_integrator"`,
    /// with no body stated. A team may override it. An addition.
    pub model: Option<WireModel>,
    /// delta (m, >= 0): each robot's estimate of every position it uses is
    /// off by at most this much. Default 0. An addition.
    #[schemars(with = "Option<NonNegative>")]
    pub position_error: Option<f64>,
}

/// `robots.model` or a team's `model`: `"single_integrator"`, or an object
/// with `type` and the model's numbers (read and described in `shapes`).
#[derive(Debug)]
pub enum WireModel {
    SingleIntegrator,
    Fields(WireModelFields),
}

/// A robot model written as an object: its `type` and its numbers. Which
/// numbers each type takes is stated with the robot model.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "RobotModelFields")]
pub struct WireModelFields {
    /// The motion model.
    #[serde(rename = "type")]
    pub kind: WireModelKind,
    /// m, > 0; required for a unicycle: the radius of the robot's body,
    /// around its controlled point (single integrator) or its axle centre
    /// (unicycle).
    #[schemars(with = "Option<Positive>")]
    pub body_radius: Option<f64>,
    /// l (m, > 0); unicycle, required: the barrier controls the point this
    /// far ahead of the robot's axle centre.
    #[schemars(with = "Option<Positive>")]
    pub projection_distance: Option<f64>,
    /// m/s, > 0; unicycle: the limit on the linear speed, with
    /// `max_angular`.
    #[schemars(with = "Option<Positive>")]
    pub max_linear: Option<f64>,
    /// rad/s, > 0; unicycle: the limit on the turning rate, with
    /// `max_linear`.
    #[schemars(with = "Option<PositiveGain>")]
    pub max_angular: Option<f64>,
    /// m, > 0; unicycle, instead of `max_linear` and `max_angular`: the
    /// wheels' radius, with `axle_length` and `max_wheel_speed`.
    #[schemars(with = "Option<Positive>")]
    pub wheel_radius: Option<f64>,
    /// m, > 0; unicycle: the distance between the wheels.
    #[schemars(with = "Option<Positive>")]
    pub axle_length: Option<f64>,
    /// rad/s, > 0; unicycle: the wheels' largest speed.
    #[schemars(with = "Option<PositiveGain>")]
    pub max_wheel_speed: Option<f64>,
    /// m/s^2, > 0: the commanded velocity of the controlled point changes by
    /// at most this much per second.
    #[schemars(with = "Option<PositiveGain>")]
    pub max_acceleration: Option<f64>,
}

/// A robot model's `type`.
#[derive(Debug, Deserialize, JsonSchema, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
#[schemars(rename = "RobotModelType")]
pub enum WireModelKind {
    /// The robot's point moves with its input, p' = u.
    SingleIntegrator,
    /// A differential-drive robot controlled through the point
    /// `projection_distance` ahead of its axle.
    Unicycle,
}

/// The barrier controller's mode.
#[derive(Debug, Deserialize, JsonSchema, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
#[schemars(rename = "Mode")]
pub enum WireMode {
    /// Each robot solves its own 2-variable QP, with the rows (7) for robots
    /// and (9) for obstacles.
    Decentralized,
    /// One QP over all 2N inputs of the team, with the pair rows of (6).
    Centralized,
}

/// The barrier controller's parameters.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "Controller")]
pub struct WireController {
    /// Decentralized (one QP per robot) or centralized (one QP per team).
    pub mode: WireMode,
    /// s, > 0: the control period, the step of the one-period safety checks
    /// and of the simulation.
    #[schemars(with = "Positive")]
    pub dt: f64,
    /// m, > 0; decentralized mode only: a robot's QP has rows only for the
    /// robots and dynamic obstacles within this distance. Default:
    /// unlimited.
    #[schemars(with = "Option<Positive>")]
    pub sensing_radius: Option<f64>,
    /// k (1/s, > 0): the nominal input is k (goal - p), each component then
    /// clipped to the speed bound.
    #[schemars(with = "PositiveGain")]
    pub nominal_gain: f64,
    /// What a robot does when its QP has no solution. Default `"stop"`.
    pub fallback: Option<WireFallback>,
    /// L (s, >= 0): the input a robot applies was computed from positions
    /// this old. Default 0. An addition.
    #[schemars(with = "Option<NonNegative>")]
    pub latency: Option<f64>,
    /// What a robot does when its barrier rows hold it still away from its
    /// goal. Default `"perturbation"`. An addition.
    pub deadlock_resolution: Option<WireResolution>,
}

/// What a stalled robot's nominal input does.
#[derive(Debug, Deserialize, JsonSchema, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
#[schemars(rename = "DeadlockResolution")]
pub enum WireResolution {
    /// The nominal input is left as it is.
    None,
    /// When its last input was nearly zero while its nominal input is not,
    /// the robot adds half its nominal input turned clockwise, so two robots
    /// that meet head-on slide past each other.
    Perturbation,
}

/// What a robot does when its QP has no solution.
#[derive(Debug, Deserialize, JsonSchema, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
#[schemars(rename = "Fallback")]
pub enum WireFallback {
    /// Zero input.
    Stop,
    /// The input in the speed box minimizing the largest row violation (in
    /// centralized mode, all the team's inputs together).
    LeastViolation,
}

/// The norm a dynamic obstacle's speed bound is in.
#[derive(Debug, Deserialize, JsonSchema, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
#[schemars(rename = "SpeedNorm")]
pub enum WireNorm {
    /// The speed `||v||_2` is at most the bound.
    L2,
    /// Each component of the velocity is at most the bound.
    Linf,
}

/// A moving point (a person, a robot of another system) that every robot
/// keeps `safety_distance` from; it does not cooperate.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "DynamicObstacle")]
pub struct WireObstacle {
    /// An identifier, unique among obstacles; used in obligation ids.
    #[schemars(regex = "IDENTIFIER")]
    pub name: String,
    /// beta (m/s, >= 0): the bound on the obstacle's speed.
    #[schemars(with = "NonNegative")]
    pub max_speed: f64,
    /// The norm of the bound. Default `"l2"`.
    pub speed_norm: Option<WireNorm>,
    /// The regions the obstacle may be in, at least one, each once: an
    /// assumption the barrier checks rely on. Default: anywhere inside the
    /// boundary.
    #[schemars(with = "Option<DistinctNames>")]
    pub regions: Option<Vec<String>>,
    /// How the simulation moves it. Default `"pursue"`. The barrier checks
    /// assume any motion within the bound, whatever this says.
    pub motion: Option<WireMotion>,
}

/// An obstacle's `motion` (read and described in `shapes`).
#[derive(Debug, Clone, PartialEq)]
pub enum WireMotion {
    Pursue,
    Random,
    /// The waypoints, at least one.
    Path(Vec<Point>),
}

/// A waypoint graph: the remedy of section 3.4 for a robot stuck behind a
/// wall.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "Roadmap")]
pub struct WireRoadmap {
    /// Map from node name to position.
    pub nodes: BTreeMap<String, Point>,
    /// Undirected edges as pairs of two different node names; repeated
    /// edges count once. Default none.
    #[serde(default)]
    pub edges: Vec<[String; 2]>,
}

/// A team: robots that share a specification and a speed.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "Team")]
pub struct WireTeam {
    /// An identifier, unique among teams.
    #[schemars(regex = "IDENTIFIER")]
    pub name: String,
    /// alpha (m/s, > 0) for this team's robots. Default `robots.max_speed`.
    #[schemars(with = "Option<Positive>")]
    pub max_speed: Option<f64>,
    /// This team's robot model. Default `robots.model`. An addition.
    pub model: Option<WireModel>,
    /// The team's formulas.
    pub spec: WireTeamSpec,
    /// At least one group.
    #[schemars(length(min = 1))]
    pub groups: Vec<WireGroup>,
}

/// A team's specification.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "TeamSpec")]
pub struct WireTeamSpec {
    /// The macroscopic LTL formula: a region r holds when some group of
    /// this team occupies r. One obligation per top-level conjunct.
    pub swarm: String,
    /// Microscopic LTL formulas, each read for every robot of the team.
    /// Default none.
    #[serde(default)]
    pub robot: Vec<String>,
}

/// A group of robots that runs one controller, given as exactly one of
/// `run` and `lts`.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "Group")]
pub struct WireGroup {
    /// An identifier, unique within the team.
    #[schemars(regex = "IDENTIFIER")]
    pub name: String,
    /// The group's robots: a count or a list of names.
    pub robots: WireGroupRobots,
    /// The controller in the run notation, `[prefix ;] loop` of region
    /// names, `R*` for a synchronizing state.
    pub run: Option<String>,
    /// The controller as an explicit transition system.
    pub lts: Option<WireLts>,
}

/// A group's `robots`: a count, or the robots' names (read and described in
/// `shapes`).
#[derive(Debug, Clone, PartialEq)]
pub enum WireGroupRobots {
    Count(u64),
    Names(Vec<String>),
}

/// A controller as an explicit transition system.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "Lts")]
pub struct WireLts {
    /// The name of the initial state.
    pub initial: String,
    /// Map from state name to state; at least one.
    #[schemars(schema_with = "state_map")]
    pub states: BTreeMap<String, WireLtsState>,
    /// Pairs `[from, to]` of state names. Default none.
    #[serde(default)]
    pub transitions: Vec<[String; 2]>,
}

/// A state of an explicit transition system.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "LtsState")]
pub struct WireLtsState {
    /// The region the state is located in.
    pub region: String,
    /// A sync label (letters, digits, `_`): arriving at the state makes the
    /// group wait until every group of the team with that label has arrived.
    #[schemars(regex = "SYNC_LABEL")]
    pub sync: Option<String>,
}
