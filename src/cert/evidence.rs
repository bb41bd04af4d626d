//! The evidence of an obligation, typed: one [`Evidence`] variant per kind of
//! finding (lasso, deadlock path, SMT answer, statistical counts, QP
//! infeasibility certificate, geometry measurement, capacity placement,
//! simulation runs, ...), and the counterexample files written beside the
//! certificate.
//!
//! These are wire types (serde, and `schemars` for the JSON Schema that
//! `swarmcheck schema certificate` prints): producers in `verify` build them,
//! renderers (`cert::report`, `cert::junit`, `cert::sarif`) and `recheck` read
//! them by type. No other module reads evidence, and no one reads it by
//! string key. Evidence is internally tagged by `kind`; a lasso sits under
//! the key `lasso` with `prefix` and `cycle` (the certificate format's stable
//! core). Floats are rounded by [`super::model::round`] when the producer
//! builds them, so that snapshots do not depend on a solver's last bits.

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A point in the plan's coordinates (metres), rounded.
pub type Xy = [f64; 2];

/// The evidence of one obligation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Evidence {
    /// Nothing beyond the method (an obligation that could not be decided or stated).
    None,
    /// `geometry/adjacency/<team>/<group>`: the steps between regions that have no passage.
    Adjacency(AdjacencyEvidence),
    /// `geometry/declared-adjacency`: declared edges the geometry does not support.
    DeclaredAdjacency(DeclaredAdjacencyEvidence),
    /// `geometry/goal-clearance/<region>`: the measured distances.
    GoalClearance(GoalClearanceEvidence),
    /// `geometry/capacity/<team>/<region>`: the demand and the placement or packing bound.
    Capacity(CapacityEvidence),
    /// `geometry/roadmap`: the roadmap's faults.
    Roadmap(RoadmapEvidence),
    /// `geometry/coverage` (a finding): the floor in no region. *Addition.*
    Coverage(CoverageEvidence),
    /// `geometry/doorway-clear/<region>` (a finding): standing points near
    /// crossed doorways and barrier states in passages. *Addition.*
    DoorwayClear(DoorwayClearEvidence),
    /// A temporal formula that holds (or could not be decided).
    Formula(FormulaEvidence),
    /// A temporal formula refuted by a replayed lasso.
    Lasso(LassoEvidence),
    /// `sync/<team>/deadlock` holds: the groups that may starve.
    DeadlockFree(DeadlockFreeEvidence),
    /// `sync/<team>/deadlock` refuted: a path to a state where no group can step.
    DeadlockPath(DeadlockPathEvidence),
    /// A symbolic barrier obligation decided by z3.
    Smt(SmtEvidence),
    /// `step-safe` for robots as deployed, `body-clearance`, `actuator-limits`:
    /// closed forms, re-checked by `recheck`. *Addition.*
    Deployed(DeployedEvidence),
    /// `barrier/<team>/sampled/<property>`: sampled configurations.
    Sampled(SampledEvidence),
    /// `barrier/<team>/worst-case/<property>`: a violation the search found.
    WorstCase(WorstCaseEvidence),
    /// `barrier/<team>/deadlock-precondition`.
    DeadlockPrecondition(DeadlockPreconditionEvidence),
    /// `barrier/<team>/roadmap-coverage`.
    RoadmapCoverage(RoadmapCoverageEvidence),
    /// `simulation/<team>/<check>`: closed-loop runs.
    Simulation(SimulationEvidence),
    /// `simulation/<team>/consistency`: the barrier proofs and claims set
    /// beside the closed-loop runs. *Addition.*
    Consistency(ConsistencyEvidence),
}

impl Evidence {
    /// The Clopper-Pearson bound this evidence rests on, for statistical kinds.
    pub fn bound(&self) -> Option<&Bound> {
        match self {
            Evidence::Sampled(e) => Some(&e.bound),
            Evidence::DeadlockPrecondition(e) => Some(&e.bound),
            Evidence::RoadmapCoverage(e) => Some(&e.bound),
            Evidence::Simulation(e) => Some(&e.bound),
            _ => None,
        }
    }

    /// The lasso of a refuted temporal obligation.
    pub fn lasso(&self) -> Option<&LassoEvidence> {
        match self {
            Evidence::Lasso(l) => Some(l),
            _ => None,
        }
    }
}

/// An exact Clopper-Pearson upper bound on a failure probability: `failures`
/// failures (undecided trials included) in `trials` checked trials.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Bound {
    pub trials: u64,
    pub failures: u64,
    pub confidence: f64,
    pub upper_bound: f64,
}

// ---------------------------------------------------------------------------
// Words the obligation and its evidence share

// An obligation's verdict; `cert::model` re-exports it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, PartialOrd, Ord, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    Holds,
    Proved,
    Statistical,
    Refuted,
    Inconclusive,
}

impl Verdict {
    pub fn as_str(&self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::Proved => "proved",
            Verdict::Statistical => "statistical",
            Verdict::Refuted => "refuted",
            Verdict::Inconclusive => "inconclusive",
        }
    }
}

/// An obligation id as its wire text.
pub(crate) mod id_text {
    use crate::ids::ObligationId;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(id: &ObligationId, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(id)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<ObligationId, D::Error> {
        let text = String::deserialize(d)?;
        text.parse().map_err(serde::de::Error::custom)
    }
}

// ---------------------------------------------------------------------------
// Geometry

/// Why two regions are or are not joined by a passage.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "link", rename_all = "kebab-case")]
pub enum RegionLink {
    /// A passable opening: its best point and that point's clearance.
    Passable { regions: [String; 2], opening: [Xy; 2], passage_point: Xy, clearance: f64 },
    /// The shared boundary is too narrow for the safety distance (best clearance given) or walled (none).
    Blocked { regions: [String; 2], best_clearance: Option<f64>, shared_length: f64 },
    /// No shared boundary stretch of positive length.
    Disjoint { regions: [String; 2] },
}

impl RegionLink {
    pub fn regions(&self) -> &[String; 2] {
        match self {
            RegionLink::Passable { regions, .. } | RegionLink::Blocked { regions, .. } | RegionLink::Disjoint { regions } => regions,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct NonAdjacentStep {
    /// Region names of the step.
    pub from: String,
    pub to: String,
    /// The group's state names of the step (as lassos show them).
    pub states: [String; 2],
    pub link: RegionLink,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct AdjacencyEvidence {
    pub steps: u64,
    pub non_adjacent_steps: Vec<NonAdjacentStep>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct DeclaredAdjacencyEvidence {
    pub declared: u64,
    pub unsupported: Vec<RegionLink>,
    /// The pairs of regions the geometry joins.
    pub derived: Vec<[String; 2]>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct GoalClearanceEvidence {
    pub goal: Xy,
    /// Whether the plan gives the goal (else the point farthest from the region's boundary).
    pub declared: bool,
    pub wall_distance: f64,
    pub edge_distance: f64,
    pub required: f64,
    /// The region's stations with their clearances, when it has them (the
    /// claim is then about them, not the goal). *Addition.*
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub stations: Vec<StationRecord>,
    /// The least distance between two stations. *Addition.*
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub closest_stations: Option<StationPair>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct DoorwayClearEvidence {
    /// `D_s` plus the stopping distance (m): how far a standing point must be from a crossed doorway.
    pub required: f64,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub near: Vec<NearDoorwayRecord>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub waiting: Vec<WaitingRecord>,
}

/// A point robots stand at (a station, or the goal) near a doorway other groups cross.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct NearDoorwayRecord {
    pub point: Xy,
    /// The station's index; absent for the goal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub station: Option<u64>,
    /// The doorway's end points.
    pub doorway: [Xy; 2],
    /// The region on the doorway's other side.
    pub to: String,
    pub distance: f64,
    /// `team.group` names: the groups that stand in the region, and those that cross the doorway.
    pub standing: Vec<String>,
    pub crossing: Vec<String>,
}

/// A group's barrier state in a region other groups pass through.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct WaitingRecord {
    /// `team.group`.
    pub group: String,
    pub passing: Vec<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct StationRecord {
    pub point: Xy,
    pub wall_distance: f64,
    pub edge_distance: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct StationPair {
    /// Indices into the region's `stations`.
    pub first: u64,
    pub second: u64,
    pub distance: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct CapacityEvidence {
    pub demand: u64,
    /// Groups of the team in the region in a state of greatest demand.
    pub groups: Vec<String>,
    /// Stations to paste into `workspace.regions.<R>.stations`, offered when
    /// more than one robot may be in a region that has none (advice, not
    /// part of the verdict; `workspace::stations`). *Addition.*
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub proposed_stations: Vec<Xy>,
    /// Whether the demand is that of a reachable global state (else the static bound).
    pub reachable: bool,
    pub fit: CapacityFit,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "outcome", rename_all = "kebab-case")]
pub enum CapacityFit {
    /// A placement of `demand` robot centres, pairwise at least the safety
    /// distance apart and at least that far from the region's edges, walls and discs.
    Placement { placement: Vec<Xy> },
    /// The disk-packing bound on the region's clear part (the points at least
    /// the safety distance from its edges, walls and discs): at most
    /// `packing_bound` robots fit (0: the clear part is empty), fewer than the
    /// `settled_demand` robots of groups AT the region at once.
    TooSmall { packing_bound: u64, settled_demand: u64 },
    /// Neither: the lattice placed `placed`, the bound allows `packing_bound`.
    Unknown { placed: u64, packing_bound: u64 },
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "fault", rename_all = "kebab-case")]
pub enum RoadmapFaultRecord {
    NodeTooClose { node: String, clearance: f64 },
    EdgeTooClose { from: String, to: String, clearance: f64 },
    Disconnected { nodes: Vec<String> },
    GoalSeesNoNode { region: String },
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RoadmapEvidence {
    pub nodes: u64,
    pub edges: u64,
    pub faults: Vec<RoadmapFaultRecord>,
}

// ---------------------------------------------------------------------------
// Temporal and sync

/// Where one group is in a global state (the certificate format's lasso state).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(untagged)]
pub enum GroupPlace {
    At {
        at: String,
        region: String,
        /// Waiting at a barrier that has not released yet.
        #[serde(default, skip_serializing_if = "std::ops::Not::not")]
        waiting: bool,
    },
    Moving {
        moving: [String; 2],
        regions: [String; 2],
    },
}

/// One global state of a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct StateRecord {
    /// The step that led here, in words (null for a run's first state).
    pub moved: Option<String>,
    /// Every group of the scope, by name.
    pub groups: BTreeMap<String, GroupPlace>,
    /// The sorted propositions that hold.
    #[serde(rename = "true")]
    pub true_props: Vec<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct LassoRecord {
    pub prefix: Vec<StateRecord>,
    pub cycle: Vec<StateRecord>,
    /// The step from the cycle's last state back to its first.
    pub cycle_closes_with: Option<String>,
}

impl LassoRecord {
    pub fn states(&self) -> impl Iterator<Item = &StateRecord> {
        self.prefix.iter().chain(self.cycle.iter())
    }
    pub fn len(&self) -> usize {
        self.prefix.len() + self.cycle.len()
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FormulaEvidence {
    /// The formula as the plan writes it.
    pub formula: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct LassoEvidence {
    pub formula: String,
    /// For robot formulas: the group whose propositions violate it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub group: Option<String>,
    pub lasso: LassoRecord,
    /// Replayed against the composition rules and the formula's direct semantics before it was written.
    pub replayed: bool,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub repair: Option<Repair>,
}

/// A barrier added by a suggested repair.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct AddedSyncPoint {
    pub group: String,
    pub state: String,
    pub region: String,
    pub label: String,
}

/// A repair hint for a team whose spec is refuted.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "outcome", rename_all = "kebab-case")]
pub enum Repair {
    /// Extra barriers with which the whole spec holds, verified by the full checker.
    Found {
        checked: String,
        added_sync_points: Vec<AddedSyncPoint>,
        /// The corrected runs, by group.
        runs: BTreeMap<String, String>,
        /// The runs as the plan writes them, by group.
        original_runs: BTreeMap<String, String>,
        candidates_tried: u64,
    },
    /// No repair within the search's bounds.
    NotFound { reason: String, candidates_tried: Option<u64> },
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct StarvedGroup {
    pub group: String,
    /// A state of the bottom SCC in which the group waits forever.
    pub waits_forever_in: BTreeMap<String, GroupPlace>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct DeadlockFreeEvidence {
    /// Groups that can wait forever in a bottom SCC; `null` when not analysed (symmetry reduction).
    pub starved_groups: Option<Vec<StarvedGroup>>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct DeadlockPathEvidence {
    /// From the initial state to the deadlocked one (its `moved` says it repeats).
    pub path: Vec<StateRecord>,
}

// ---------------------------------------------------------------------------
// Symbolic barrier obligations

/// A closed-form claim about the robots as deployed (docs/reference.md,
/// "Robots as deployed"). *Addition.*
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct DeployedEvidence {
    /// The team's robot model in words.
    pub model: String,
    /// `step-safe`: each row case with its numbers and its answer.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cases: Vec<DeployedCase>,
    /// The tolerances and slacks, with the plan's values.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub measurements: Vec<Measurement>,
    /// `step-safe` refuted: the replayed period.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub period: Option<PeriodCounterexample>,
    /// `actuator-limits` refuted: the heading and input that need more than the limits.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuator: Option<ActuatorWitness>,
}

/// One row case of the as-deployed `step-safe`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct DeployedCase {
    pub case: String,
    /// `D`, the floor (bodies touching), the estimate error bound `E`, the
    /// per-period deviation, the largest closing speed `s`, the largest
    /// separation a single row can demand, what braking adds (m, m/s).
    pub distance: f64,
    pub floor: f64,
    pub error: f64,
    pub deviation: f64,
    pub closing: f64,
    pub cap: f64,
    pub braking: f64,
    /// `holds`, `broken` or `undecided`.
    pub answer: String,
    /// `holds`: the true distance never drops below `distance - dip`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dip: Option<f64>,
    /// `undecided`: why.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

/// A control period that takes a true distance below its floor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PeriodCounterexample {
    pub case: String,
    /// The true offset from the object to robot i at the start (m).
    pub offset: [f64; 2],
    /// The error of the offset the controller used, and its bound.
    pub estimate_error: [f64; 2],
    pub error_bound: f64,
    /// Robot i's input (the point's, m/s) and the object's velocity.
    pub input: [f64; 2],
    pub partner_velocity: [f64; 2],
    /// Unicycles: the headings at the start (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub partner_heading: Option<f64>,
    /// The smallest true distance over the period (after braking, for an
    /// unsensed pair), and the floor it breaks.
    pub min_distance: f64,
    pub floor: f64,
    pub distance: f64,
    pub braking: f64,
    /// How the period was replayed.
    pub substeps: usize,
}

/// A heading and box input whose wheel speeds exceed the limits.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ActuatorWitness {
    pub heading: f64,
    pub input: [f64; 2],
    /// `v` (m/s), `omega` (rad/s) before the limits, and the limit ratio they need (> 1).
    pub v: f64,
    pub omega: f64,
    pub ratio: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SmtEvidence {
    /// The SMT-LIB2 script, relative to the output root.
    pub script: String,
    pub answer: SmtAnswer,
    /// A map-aware refutation (`joint-feasibility`): the counterexample file
    /// of the sampled or worst-case `feasible` obligation whose re-checked
    /// configurations realize the conflict in the plan's map.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub realized: Option<String>,
    /// `step-safe`: the closed-form limits beside z3's verdict (the largest
    /// dt for the plan's gamma, the largest gamma for its dt, the smallest
    /// sensing radius for its speeds), each with the plan's value and the
    /// margin. *Addition.*
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub limits: Vec<Measurement>,
}

/// A closed-form limit in the plan's units, beside a verdict. *Addition.*
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Measurement {
    /// `closing_speed`, `dt_max`, `gamma_max` or `sensing_radius_min`.
    pub name: String,
    pub value: f64,
    /// `m/s`, `s`, `1/(m^2 s)` or `m`.
    pub unit: String,
    /// The plan's own value of the quantity the limit bounds, when it has one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plan_value: Option<f64>,
    /// By how much the plan meets the limit, in `unit` (negative: it misses it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub margin: Option<f64>,
    /// The formula, with the plan's numbers.
    pub formula: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "z3", rename_all = "lowercase")]
pub enum SmtAnswer {
    /// The negated claim is unsatisfiable: proved.
    Unsat,
    /// A model of the negated claim, re-checked numerically.
    Sat { model: BTreeMap<String, String>, explanation: String },
    /// No answer (unknown or limit).
    Unknown,
}

// ---------------------------------------------------------------------------
// Barrier campaigns

/// The move a configuration was sampled for.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct MoveRef {
    pub group: String,
    pub from: String,
    pub to: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct GroupOccupancy {
    pub group: String,
    pub from: String,
    pub to: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PlacedRobot {
    pub name: String,
    pub group: String,
    /// The true position.
    pub position: Xy,
    /// As deployed (plans that are not ideal): the error of the position
    /// every controller reads (m). The controller reads `position -
    /// previous_velocity * latency + estimate_error`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub estimate_error: Option<Xy>,
    /// As deployed: the velocity the robot applied in the period before
    /// (m/s); it moved with it during the latency, and an acceleration limit
    /// starts from it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub previous_velocity: Option<Xy>,
    /// As deployed, a unicycle's heading at the start of the period (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PlacedObstacle {
    pub name: String,
    pub position: Xy,
    /// As deployed: the error of the position the controllers read (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub estimate_error: Option<Xy>,
    /// As deployed: the obstacle's velocity during the latency (m/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub previous_velocity: Option<Xy>,
}

/// A sampled configuration: the move, where the other groups are, positions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename = "BarrierConfiguration")]
pub struct Configuration {
    #[serde(rename = "move")]
    pub mv: MoveRef,
    pub occupancy: Vec<GroupOccupancy>,
    pub robots: Vec<PlacedRobot>,
    pub obstacles: Vec<PlacedObstacle>,
}

/// Where a row of a robot's QP comes from: `{"robot": 1}` is the pair row
/// (7) with robot number 1 of the configuration, `{"obstacle": 0}` the row
/// (9) of dynamic obstacle 0, `{"wall": 4}` and `{"region-boundary": 2}` the
/// closest-point rows of Theorem 3.1 for segment 4 of the walls and segment
/// 2 of the frame's virtual walls (in the order the controller lists them),
/// `{"disc": 0}` a static disc's row, `{"speed-box": "x-max"}` a side of the
/// speed box `|u_x|, |u_y| <= alpha`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum RowSource {
    Robot(usize),
    Obstacle(usize),
    Wall(usize),
    Disc(usize),
    RegionBoundary(usize),
    SpeedBox(BoxSideRecord),
}

/// The side of the speed box a row bounds: `x-max` is `u_x <= alpha`, `x-min` is `-u_x <= alpha`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum BoxSideRecord {
    XMax,
    XMin,
    YMax,
    YMin,
}

impl std::fmt::Display for RowSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RowSource::Robot(j) => write!(f, "robot {j}"),
            RowSource::Obstacle(j) => write!(f, "obstacle {j}"),
            RowSource::Wall(k) => write!(f, "wall segment {k}"),
            RowSource::Disc(k) => write!(f, "disc {k}"),
            RowSource::RegionBoundary(k) => write!(f, "virtual wall {k}"),
            RowSource::SpeedBox(side) => {
                let side = match side {
                    BoxSideRecord::XMax => "u_x <= alpha",
                    BoxSideRecord::XMin => "-u_x <= alpha",
                    BoxSideRecord::YMax => "u_y <= alpha",
                    BoxSideRecord::YMin => "-u_y <= alpha",
                };
                write!(f, "speed box {side}")
            }
        }
    }
}

/// Where a row of a centralized team's joint QP (6) comes from: `"pair"`,
/// the pair row of the term's `robot` and `other`, or `{"own": ...}`, a row
/// of the term's robot alone.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum JointRowSource {
    Pair,
    Own(RowSource),
}

impl std::fmt::Display for JointRowSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            JointRowSource::Pair => f.write_str("pair"),
            JointRowSource::Own(r) => r.fmt(f),
        }
    }
}

/// One row of a Farkas combination: `a . u <= b` with multiplier `y >= 0`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FarkasTermRecord {
    pub row: RowSource,
    pub a: Xy,
    pub b: f64,
    pub y: f64,
}

/// A certificate that one robot's QP is infeasible: no input in the speed
/// box satisfies the rows (`-sum y b - alpha ||sum y a||_1 > 0`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FarkasEvidence {
    pub robot: String,
    pub margin: f64,
    pub terms: Vec<FarkasTermRecord>,
}

/// One row of a centralized team's joint Farkas combination: `a . u_robot
/// (+ a_other . u_other) <= b` with multiplier `y > 0`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct JointFarkasTermRecord {
    pub row: JointRowSource,
    pub robot: String,
    pub a: Xy,
    /// The second robot of a pair row (6) and its coefficient.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub other: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub a_other: Option<Xy>,
    pub b: f64,
    pub y: f64,
}

/// A certificate that a centralized team's joint QP (6) is infeasible
/// although no robot's own rows are: with `g_i = sum y a` per robot and
/// `s = sum y b`, `-s - sum_i alpha_i ||g_i||_1 > 0`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct JointFarkasEvidence {
    pub margin: f64,
    pub terms: Vec<JointFarkasTermRecord>,
}

/// What the independent re-check said of a recorded configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct EntryRecheck {
    pub confirmed: bool,
    /// The re-solved margin, when the violation was reproduced.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub margin: Option<f64>,
    /// Why the violation was not reproduced.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

/// One configuration in a barrier counterexample file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ConfigurationEntry {
    /// The sample index (null for the worst-case search's structured cases).
    pub sample: Option<u64>,
    pub origin: String,
    pub configuration: Configuration,
    /// The property's margin (negative: violated).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub margin: Option<f64>,
    /// The robot the margin is about.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<String>,
    /// The controller's inputs, per robot.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub inputs: Vec<Xy>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub farkas: Vec<FarkasEvidence>,
    /// A centralized team's certificate over all rows (when no robot's own rows are infeasible).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_farkas: Option<JointFarkasEvidence>,
    /// Robots stopped by a wall before their goal (deadlock precondition).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub stopped: Vec<String>,
    /// The robot whose start the roadmap does not cover (roadmap coverage).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<String>,
    pub recheck: EntryRecheck,
}

/// A barrier counterexample file (`counterexamples/<plan>/barrier-<team>-<what>.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct BarrierCounterexample {
    pub plan: String,
    pub team: String,
    pub property: String,
    pub configurations: Vec<ConfigurationEntry>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct WorstMargin {
    pub margin: f64,
    pub sample: u64,
}

/// What the worst-case search found for one property.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct WorstCaseSearch {
    pub structured_cases: u64,
    pub evaluations: u64,
    pub worst_margin: Option<f64>,
    pub worst_origin: Option<String>,
    pub violation_found: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SampledEvidence {
    /// Configurations generated (after placement).
    pub samples: u64,
    pub samples_requested: u64,
    pub placement_failures: u64,
    pub moves: u64,
    pub unreachable_moves: u64,
    /// Samples the property was checked on (failures and undecided included).
    pub failures: u64,
    pub undecided: u64,
    pub bound: Bound,
    pub worst_margins: Vec<WorstMargin>,
    pub worst_case: WorstCaseSearch,
    /// The counterexample file of the first failures, and how many of them the re-check confirmed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_failures: Option<FailureFile>,
    /// `fallback` only: the samples on which the fallback ran (some robot's
    /// QP had no accepted solution: `feasible`'s failures and undecided
    /// samples); the property holds on every other sample. *Addition.*
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fallback_ran: Option<u64>,
    /// The sampling strata's own counts and bounds, in the campaign's
    /// stratum order; their counts add up to the ones above. *Addition.*
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub strata: Vec<StratumEvidence>,
}

/// One sampling stratum's part of a sampled check (see the method's
/// assumptions for the strata). *Addition.*
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct StratumEvidence {
    pub stratum: String,
    /// The stratum's share of the sample numbers.
    pub share: f64,
    /// Sample numbers of the stratum drawn, and how many could not be placed.
    pub samples: u64,
    pub placement_failures: u64,
    pub failures: u64,
    pub undecided: u64,
    /// Clopper-Pearson over the stratum's checked samples (undecided samples count as failures).
    pub bound: Bound,
    /// When none of the stratum's samples could be placed: why. *Addition.*
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub not_placed: Option<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FailureFile {
    /// Relative to the output root.
    pub file: String,
    pub listed: u64,
    pub confirmed: u64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct WorstCaseEvidence {
    pub margin: f64,
    pub origin: String,
    pub structured_cases: u64,
    pub evaluations: u64,
    /// Relative to the output root.
    pub counterexample: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct DeadlockPreconditionEvidence {
    pub samples: u64,
    /// Sampled configurations with a robot stopped by the barrier.
    pub stopped: u64,
    pub stopped_behind_wall_unmitigated: u64,
    pub structured_wall_before_goal_stopped: u64,
    pub structured_unmitigated: u64,
    pub roadmap: bool,
    pub bound: Bound,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_failures: Option<FailureFile>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ClearanceFaultRecord {
    pub what: String,
    pub clearance: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RoadmapCoverageEvidence {
    pub nodes: u64,
    pub edges: u64,
    pub clearance_faults: Vec<ClearanceFaultRecord>,
    pub moves_whose_goal_sees_no_node: Vec<MoveRef>,
    /// Over the sampled starts of the moving group.
    pub bound: Bound,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_failures: Option<FailureFile>,
}

// ---------------------------------------------------------------------------
// Simulation

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SimulationEvidence {
    pub runs: u64,
    pub unplaced_runs: u64,
    /// Over the placed runs.
    pub bound: Bound,
    pub steps_simulated: u64,
    pub qp_solves: u64,
    pub transitions_completed: u64,
    /// Transitions each group must complete, by group.
    pub horizon_transitions: BTreeMap<String, u64>,
    pub max_steps: u64,
    pub dt: f64,
    pub min_distance: Option<f64>,
    pub min_wall_distance: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub counterexample: Option<SimulationFailure>,
    /// `formulas` only: per formula, what the runs' discrete traces showed.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub formulas: Vec<TraceFormulaTally>,
    /// `barriers` only: per sync label of the team.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub barriers: Vec<BarrierTally>,
    /// `progress` only: the failing runs' stalls by class, in class order. *Addition.*
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub stalls: Vec<StallTally>,
}

/// One formula judged on the discrete traces of the runs (counts of runs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct TraceFormulaTally {
    /// `swarm conjunct 1`, `robot formula 1 (group g)`.
    pub name: String,
    pub formula: String,
    /// Runs whose trace has a bad prefix of it (no continuation satisfies it).
    pub violated: u64,
    /// Runs whose trace has a good prefix (every continuation satisfies it).
    pub satisfied: u64,
    /// Runs where it stayed open but holds on a cycle the run went round, repeated forever.
    pub witnessed: u64,
    pub open: u64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_violation: Option<TraceMoment>,
    /// Why it was not judged (no monitor could be built).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub not_judged: Option<String>,
}

/// A moment of one run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct TraceMoment {
    pub run: u64,
    pub step: u64,
    pub time: f64,
}

/// One sync label over the runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct BarrierTally {
    pub label: String,
    pub participants: Vec<String>,
    /// Rounds completed, over all runs.
    pub rounds: u64,
    /// Runs in which no round of it was completed.
    pub runs_without_round: u64,
    /// The longest a group waited at it (s).
    pub longest_wait: f64,
}

/// The first failing run of a simulation check.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SimulationFailure {
    pub run: u64,
    pub step: u64,
    pub detail: String,
    /// Relative to the output root.
    pub file: String,
    /// Whether the replay from the run's seed reproduced it.
    pub replayed: bool,
    /// `progress` only: what jammed at that moment. *Addition.*
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stall: Option<StallRecord>,
}

/// The class of a closed-loop stall (docs/certificate-format.md, "Stall classes").
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum StallKind {
    HeadOnDoorway,
    ResourceWait,
    HeadOn,
    CrowdAtGoal,
    InTheWay,
    BehindWall,
    PinnedByObstacle,
    BarrierWait,
    Other,
}

/// One stall: its class, who and where, and the rows that hold the robots.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct StallRecord {
    pub class: StallKind,
    pub robots: Vec<String>,
    pub groups: Vec<String>,
    pub regions: Vec<String>,
    /// The opening a head-on stall is at (its two end points).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub doorway: Option<[Xy; 2]>,
    pub rows: Vec<BlockingRow>,
}

/// A barrier row that blocks a robot: it is against the other body and its
/// nominal input points into it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct BlockingRow {
    pub robot: String,
    pub by: Blocker,
    /// Centre to centre, or to the wall's nearest point (m).
    pub distance: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Blocker {
    Robot(String),
    Obstacle(String),
    /// A wall segment: its two end points.
    Wall([Xy; 2]),
    /// A disc: its centre.
    Disc(Xy),
    /// The robot's region edge (a virtual wall of its frame).
    RegionEdge,
}

/// `progress` only: the stalls of the failing runs by class.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct StallTally {
    pub class: StallKind,
    /// Failing runs whose stall is of this class.
    pub runs: u64,
    pub first_run: u64,
    /// True when every failing run stalled in this class with the same robots.
    pub recurrent: bool,
    /// The robots of the first such run.
    pub robots: Vec<String>,
    pub regions: Vec<String>,
}

/// Where a group is at a simulation failure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SimulatedGroup {
    pub team: String,
    pub group: String,
    #[serde(flatten)]
    pub place: GroupPlace,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SimulatedRobot {
    pub name: String,
    pub team: String,
    pub group: String,
    pub position: Xy,
}

/// A simulation counterexample file (`counterexamples/<plan>/simulation-<team>-<check>.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SimulationCounterexample {
    pub obligation: String,
    pub plan: String,
    pub team: String,
    pub check: String,
    pub seed: u64,
    pub run: u64,
    pub rng: String,
    pub step: u64,
    pub time: f64,
    pub detail: String,
    pub culprits: Vec<String>,
    pub robots: Vec<SimulatedRobot>,
    pub obstacles: Vec<Xy>,
    pub groups: Vec<SimulatedGroup>,
}

/// A temporal counterexample file (`counterexamples/<plan>/temporal-....json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct LassoCounterexample {
    pub obligation: String,
    pub claim: String,
    pub formula: String,
    pub group: Option<String>,
    pub lasso: LassoRecord,
}

/// A deadlock counterexample file (`counterexamples/<plan>/sync-<team>-deadlock.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct DeadlockCounterexample {
    pub obligation: String,
    pub path: Vec<StateRecord>,
}

/// Where a region some group uses borders space in no region (neither a
/// wall nor another region's edge). *Addition.*
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct UncoveredStretch {
    pub region: String,
    pub from: Xy,
    pub to: Xy,
}

/// `geometry/coverage`: the workspace's area, the regions', the difference
/// (0 when they cover it), and the stretches where a used region touches
/// the uncovered space. *Addition.*
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct CoverageEvidence {
    pub workspace_area: f64,
    pub region_area: f64,
    pub uncovered_area: f64,
    pub stretches: Vec<UncoveredStretch>,
}

// ---------------------------------------------------------------------------
// Consistency

/// An obligation the consistency rule read, with its verdict and, for a
/// statistical kind, its failures among its trials. *Addition.*
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ComparedObligation {
    #[serde(with = "id_text")]
    #[schemars(with = "String")]
    pub id: crate::ids::ObligationId,
    pub verdict: Verdict,
    /// Failing trials (samples or runs), when the obligation counts them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failures: Option<u64>,
    /// Trials checked, when the obligation counts them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trials: Option<u64>,
}

/// `simulation/<team>/consistency`: what the tool's families say of the
/// same closed loop, side by side. *Addition.*
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ConsistencyEvidence {
    /// `barrier/<team>/joint-feasibility` and `barrier/<team>/step-safe`.
    pub proofs: Vec<ComparedObligation>,
    /// Whether both proofs stand (`proved`): then no run may fail the checks below.
    pub proofs_stand: bool,
    /// The closed-loop checks the proofs speak for: `collision-free`,
    /// `wall-clearance`, `region-invariance`, `qp-feasible`.
    pub runs: Vec<ComparedObligation>,
    /// `barrier/<team>/sampled/region-invariant` beside `simulation/<team>/region-invariance`.
    pub sampled: Vec<ComparedObligation>,
    /// Each contradiction in words (a refuted consistency obligation has at least one).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub contradictions: Vec<String>,
}
