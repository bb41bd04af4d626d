//! The world of a plan's runs (`World`), built once from the plan: the
//! compiled plan the barrier controller reads, the teams' robots and groups
//! (the plan's `Roster`, with the sync participants, and per group its
//! controller, speed, model and horizon in `GroupInfo`), the horizons
//! (each group's transitions, [`LOOPS`] times its state count; the run's
//! steps; each team's stall limit), the formulas each team's discrete
//! trace is judged against, the roadmap, the stations, the resources and
//! the injected faults; and what a group's phase (`Phase`) allows: its
//! regions, and where its robots count as settled and arrived
//! ([`arrival_radius`]).
//!
//! Edge: reads the typed plan; builds `barrier::controller::CompiledPlan`,
//! `route::RouteMap` and `judge::TeamFormulas`.

use super::faults::Fault;
use super::judge::TeamFormulas;
use super::route::RouteMap;
use crate::barrier::controller::CompiledPlan;
use crate::geom::Vec2;
use crate::plan::{DeadlockResolution, Lts, Plan, RegionPair, RobotModel, Roster};

/// Each group's horizon is this many times its controller's state count:
/// every loop of a run-form controller is gone round at least twice.
pub const LOOPS: usize = 2;
/// A team none of whose groups completed a transition for this many times
/// its longest transition estimate is stalled (the run ends for it).
pub const STALL_FACTOR: f64 = 8.0;
/// Upper bound on the horizon in steps, whatever the plan's `dt`.
const MAX_STEPS_CAP: usize = 200_000;

/// What a group is doing, in LTS state indices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    At { state: usize },
    Moving { from: usize, to: usize },
}

/// What a run needs of a group besides its place in the roster.
#[derive(Clone, Debug)]
pub struct GroupInfo {
    pub lts: Lts,
    /// Its team's speed bound.
    pub alpha: f64,
    /// Its team's model (`robots.model` or the team's own).
    pub model: RobotModel,
    /// Transitions to complete.
    pub horizon: usize,
}

/// Everything a run needs, built once from the plan: the compiled plan the
/// barrier controller reads, and the teams, groups and robots the run drives.
#[derive(Clone, Debug)]
pub struct World {
    pub compiled: CompiledPlan,
    /// The plan's roadmap for the replanning of section 3.4, when it has one.
    pub routes: Option<RouteMap>,
    /// Injected faults (none unless `with_faults` adds them).
    pub faults: Vec<Fault>,
    /// Whether the state checks of 64 robots or more find close pairs by a
    /// grid (the default; the same results as scanning every pair).
    pub pair_grid: bool,
    /// Whether the state checks skip a wall or region measurement that the
    /// last one shows cannot change their outcome (the default; the same
    /// results as measuring every time).
    pub check_memos: bool,
    /// The grid's radius: at least every distance at which two robots can
    /// collide (`D_s`, or two bodies and look-ahead distances), and `4 D_s`,
    /// widened by 1e-6.
    pub pair_reach: f64,
    /// The plan's teams (in plan order), groups and robots, and the sync
    /// labels' participants.
    pub roster: Roster,
    /// Per group of the roster.
    pub groups: Vec<GroupInfo>,
    pub max_steps: usize,
    /// Per team: steps without any of its groups completing a transition
    /// after which the team counts as stalled ([`STALL_FACTOR`] times its
    /// longest transition estimate).
    pub stall_steps: Vec<usize>,
    /// Per team: the formulas its discrete traces are judged against.
    pub judged: Vec<TeamFormulas>,
    /// The plan's `position_error` (m): every position a controller uses is
    /// off by a fresh error within it in every period.
    pub position_error: f64,
    /// The plan's `controller.latency` in control periods.
    pub latency_steps: f64,
    /// True when some robot is not ideal or the plan has estimate errors or
    /// latency: the checks are then on the bodies (the as-deployed claim's
    /// floors) instead of `D_s` between the controlled points.
    pub deployed: bool,
    /// Per region: the plan's stations (empty: its robots share the goal).
    pub stations: Vec<Vec<Vec2>>,
    /// The plan's `controller.deadlock_resolution` is the consistent perturbation.
    pub perturb: bool,
    /// The plan's resources (rule 8).
    pub resources: Vec<crate::plan::Resource>,
}

/// Radius around the goal within which a group of `n` robots counts as arrived.
pub fn arrival_radius(ds: f64, n: usize) -> f64 {
    ds * (1.0 + 1.5 * (n as f64).sqrt())
}

impl World {
    /// The world of `plan`'s runs.
    pub fn new(plan: &Plan) -> World {
        let compiled = CompiledPlan::new(plan);
        let roster = Roster::of_plan(plan);
        let groups: Vec<GroupInfo> = plan
            .teams
            .iter()
            .flat_map(|t| {
                t.groups.iter().map(|g| GroupInfo {
                    lts: g.lts.clone(),
                    alpha: t.max_speed,
                    model: t.model.clone(),
                    horizon: LOOPS * g.lts.states.len().max(1),
                })
            })
            .collect();
        let dt = plan.controller.dt;
        let (max_steps, stall_steps) = step_limits(&compiled, &roster, &groups, dt);
        let routes = plan.roadmap.as_ref().map(|rm| RouteMap::new(rm, &compiled));
        let ds = compiled.params.safety_distance;
        let reach = |g: &GroupInfo| 2.0 * (g.model.body_radius.unwrap_or(0.0) + g.model.unicycle().map_or(0.0, |u| u.projection_distance));
        let collide = roster.robots().iter().map(|r| reach(&groups[r.group])).fold(ds, f64::max);
        let pair_reach = collide.max(4.0 * ds) * (1.0 + 1e-6);
        World {
            compiled,
            routes,
            faults: Vec::new(),
            pair_grid: true,
            check_memos: true,
            pair_reach,
            roster,
            groups,
            max_steps,
            stall_steps,
            judged: (0..plan.teams.len()).map(|t| TeamFormulas::new(plan, t)).collect(),
            position_error: plan.robots.position_error,
            latency_steps: if dt > 0.0 && dt.is_finite() { plan.controller.latency / dt } else { 0.0 },
            deployed: plan.robots.position_error > 0.0 || plan.controller.latency > 0.0 || plan.teams.iter().any(|t| !t.model.is_ideal()),
            stations: plan.workspace.regions.iter().map(|r| r.stations.clone()).collect(),
            perturb: plan.controller.deadlock_resolution == DeadlockResolution::Perturbation,
            resources: plan.resources.clone(),
        }
    }

    /// The same world with `faults` injected into every run.
    pub fn with_faults(mut self, faults: Vec<Fault>) -> World {
        self.faults = faults;
        self
    }

    /// The number of robots of every team.
    pub fn num_robots(&self) -> usize {
        self.roster.robots().len()
    }

    /// The model of robot `i` (its team's).
    pub fn model(&self, i: usize) -> &RobotModel {
        &self.groups[self.roster.group_of(i)].model
    }

    /// Robot `i`'s unicycle look-ahead distance (0 for a single integrator).
    pub fn projection(&self, i: usize) -> f64 {
        self.model(i).unicycle().map_or(0.0, |u| u.projection_distance)
    }

    /// The region pair of a group's phase.
    pub fn phase_regions(&self, group: usize, phase: Phase) -> RegionPair {
        let s = &self.groups[group].lts.states;
        match phase {
            Phase::At { state } => RegionPair::at(s[state].region),
            Phase::Moving { from, to } => RegionPair::new(s[from].region, s[to].region),
        }
    }

    /// Whether a robot of a group in `phase` at `p` is where region invariance allows.
    pub fn region_ok(&self, group: usize, phase: Phase, p: Vec2) -> bool {
        self.phase_regions(group, phase).regions().iter().any(|&r| self.compiled.regions[r].contains(p))
    }

    /// Inside `region` and `>= D_s` from the virtual walls of a group AT it
    /// (the boundaries of every other region), so its barrier rows start satisfied.
    pub(super) fn settled(&self, region: usize, p: Vec2) -> bool {
        let cp = &self.compiled;
        let ds = cp.params.safety_distance;
        // A wall whose bounding box is certainly farther than `D_s` is not measured.
        cp.regions[region].contains(p)
            && cp.frame(RegionPair::at(region)).virtual_walls.iter().all(|s| s.box_clear_of(p, ds) || s.distance_to_point(p) >= ds)
    }
}

/// The run's horizon in steps and, per team, the steps without a completed
/// transition after which it counts as stalled. In time: per group, each
/// transition at half speed over the longest goal-to-goal distance of its
/// controller plus 5 s to settle; the horizon is 3 times the longest
/// group's plus 20 s, the stall [`STALL_FACTOR`] times the team's longest
/// transition.
fn step_limits(compiled: &CompiledPlan, roster: &Roster, groups: &[GroupInfo], dt: f64) -> (usize, Vec<usize>) {
    let goals = &compiled.goals;
    let mut longest = 0.0f64;
    let mut transition_time = vec![0.0f64; roster.teams().len()];
    for (g, entry) in groups.iter().zip(roster.groups()) {
        let mut d = 0.0f64;
        for (q, succ) in g.lts.succ.iter().enumerate() {
            for &q2 in succ {
                let (a, b) = (g.lts.states[q].region, g.lts.states[q2].region);
                for p in compiled.targets[a].iter().chain([&goals[a]]) {
                    for q in compiled.targets[b].iter().chain([&goals[b]]) {
                        d = d.max((p - q).amax());
                    }
                }
            }
        }
        let speed = (0.5 * g.alpha).max(1e-9);
        longest = longest.max(g.horizon as f64 * (d / speed + 5.0));
        transition_time[entry.team] = transition_time[entry.team].max(d / speed + 5.0);
    }
    let t_max = 3.0 * longest + 20.0;
    let max_steps = if dt > 0.0 && dt.is_finite() { ((t_max / dt).ceil() as usize).clamp(1, MAX_STEPS_CAP) } else { 1 };
    let stall_steps = transition_time
        .iter()
        .map(|t| if dt > 0.0 && dt.is_finite() { ((STALL_FACTOR * t / dt).ceil() as usize).max(1) } else { 1 })
        .collect();
    (max_steps, stall_steps)
}
