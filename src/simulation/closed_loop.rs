//! One randomized closed-loop execution of a plan: every group of every team
//! follows its symbolic controller (LTS) while its robots drive with the
//! nominal controller of section 3.2 of docs/reference.md,
//! filtered by the plan's safety-barrier QP as `barrier::controller` builds
//! and solves it (section 3.3: decentralized (7)-(9) per robot with the exact
//! 2-variable solver, or the centralized QP (6) solved by independent blocks,
//! undivided with clarabel when that fails, and re-checked), integrated by explicit Euler
//! `p += u dt` with the plan's `dt`. Execution semantics are those of
//! docs/plan-format.md (asynchronous groups, sync barriers on arrival).
//!
//! What a run randomizes (all from one `ChaCha8Rng` per run): the initial
//! positions (uniform, rejection-sampled, pairwise `>= D_s`, `>= D_s` from walls,
//! discs and the virtual walls of the initial state), every nondeterministic
//! successor choice (uniform), a speed factor per group and transition
//! (uniform in `[0.5, 1]`, scaling the nominal input), a dwell of 0 to 1 s
//! before each departure, and where the dynamic obstacles start.
//!
//! Dynamic obstacles move by the plan's `motion`: `pursue` (the default)
//! heads for the nearest robot at full speed in its norm (l2: straight at it;
//! linf: each component at full speed, the fastest approach the norm allows),
//! `path` follows its waypoints at full speed, looped, and `random` is a walk
//! at full speed whose heading turns by up to 0.3 rad each step. None yields
//! to a robot, and none leaves its area (its stated `regions`, else the
//! boundary): a move that would is turned by the smallest multiple of 15
//! degrees, up to 90, that stays inside, else the obstacle stands for that
//! step. Walls do not stop an obstacle: the barrier rows assume nothing about
//! where it can go inside its area. A pursuing or random obstacle starts
//! uniformly in its area at least `2 D_s` from every robot; a path obstacle
//! starts at its first waypoint, and the robots are placed at least `2 D_s`
//! from it.
//!
//! Faults (`Fault`, injected by `swarmcheck simulate`; `verify` simulates
//! none): a robot that executes no command for a while although every
//! controller assumes it does, a group that moves at a factor of its
//! commands, a robot whose reported position (to its own controller and to
//! the others') is off by a given size. The checks always use the true
//! positions.
//!
//! Deadlock mitigation (`controller.deadlock_resolution`, `perturbation` by
//! default): the consistent perturbation of [27] (section 3.4): a
//! robot whose last input was nearly zero (`|u|_inf <= 2 % alpha`) while its
//! nominal input is not, away from its goal, adds half its nominal input
//! turned clockwise; `none` leaves the nominal input as it is. Either way
//! only the nominal input changes, which no barrier proof depends on. With a roadmap, a robot whose straight way to its goal
//! is blocked follows the shortest roadmap path instead (section 3.4; see
//! `route`).
//!
//! Arrival. The successor a group takes from `q'` is drawn when it departs
//! towards `q'`. A group MOVING `q -> q'` arrives when every robot is inside
//! `region(q')`, at least `D_s` from the virtual walls of that next transition
//! (so its barrier rows start satisfied; while AT `q'` its robots drive to the
//! goal of `q'` under those same virtual walls), and either within
//! [`arrival_radius`] of the goal or nearly stopped (`|u|_inf <= 2 % alpha`).
//!
//! Checks, per step and per robot of the team (after the Euler step):
//! collision (robot pairs of all teams and dynamic obstacles `>= D_s - TOL`),
//! wall clearance (wall segments, boundary and discs), region invariance (AT
//! `q`: in `region(q)`; MOVING `q -> q'`: in their union; closed containment),
//! QP feasibility (a failed QP is recorded and the robot applies the plan's
//! `controller.fallback`, see `barrier::fallback`: `stop`, zero input, or
//! `least_violation`; a centralized team falls back all together),
//! progress (the team's groups all complete their horizon of transitions,
//! [`LOOPS`] times their state count, so at least two full loops
//! before `T_max`; the team is deadlocked when every group is waiting at a
//! barrier or moving with all robots stopped for 1 s, and stalled when no
//! group of it completed a transition for [`STALL_FACTOR`] times its longest transition
//! estimate, `d / (alpha / 2) + 5 s` with `d` the longest goal-to-goal step;
//! either ends the team's run: `progress` is then inconclusive, never refuted).
//!
//! Edge: pure computation on the typed plan; rendering is in `obligations`.

// `!(x <= y)` is deliberate: NaN never passes a check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::judge::{FormulaOutcome, TeamFormulas, TraceJudge};
use super::route::{RouteMap, Scenery};
use super::stall::{classify, Moment, Stall};
use super::trace::{Subject, Trace, TraceRow};
use crate::barrier::constraints::nominal_input;
use crate::barrier::controller::{CompiledPlan, Detail, ObstacleInfo, QpOutcome, Situation, Solver};
use crate::barrier::sampling::uniform_in_disc;
use crate::geom::{Polygon, Vec2};
use crate::limits::{Budget, Limit};
use crate::plan::{ControllerMode, DeadlockResolution, Lts, ObstacleMotion, Plan, RobotModel, SpeedNorm};

/// Distance tolerance of the geometric checks (m).
pub const TOL: f64 = 1e-6;
/// A robot is stopped when `|u|_inf <= STOP_FRACTION alpha`.
pub const STOP_FRACTION: f64 = 1e-3;
/// A robot is stalled (and perturbs its nominal input) when `|u|_inf <= STALL_FRACTION alpha`.
pub const STALL_FRACTION: f64 = 0.02;
/// Weight of the tangential (clockwise) perturbation added to a stalled robot's nominal input.
pub const PERTURBATION: f64 = 0.5;
/// Time with every robot of a team stopped away from its goals that counts as a deadlock (s).
pub const DEADLOCK_SECONDS: f64 = 1.0;
/// Initial placement attempts per robot before the run is declared unplaceable.
const PLACEMENT_ATTEMPTS: usize = 20_000;
/// Each group's horizon is this many times its controller's state count:
/// every loop of a run-form controller is gone round at least twice.
pub const LOOPS: usize = 2;
/// A team none of whose groups completed a transition for this many times
/// its longest transition estimate is stalled (the run ends for it).
pub const STALL_FACTOR: f64 = 8.0;
/// Upper bound on the horizon in steps, whatever the plan's `dt`.
const MAX_STEPS_CAP: usize = 200_000;

/// The checks, in certificate order.
pub use crate::ids::SimulationCheck;

/// What a group is doing, in LTS state indices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    At { state: usize },
    Moving { from: usize, to: usize },
}

/// The first failure of one check in one run.
#[derive(Clone, Debug, PartialEq)]
pub struct Failure {
    /// Steps completed when the failure was seen (0: the initial configuration).
    pub step: usize,
    /// Every robot's position at that moment (after the step; for `qp-feasible`, before it).
    pub robots: Vec<Vec2>,
    pub obstacles: Vec<Vec2>,
    /// Every group's phase (all teams).
    pub phases: Vec<Phase>,
    /// The robots involved (indices into the world's robot list).
    pub culprits: Vec<usize>,
    pub detail: String,
    /// Set when the failure rests on a numerical doubt, not on a certificate
    /// (a QP solve that failed, or whose result failed its residual check,
    /// without a Farkas certificate of infeasibility): never a refutation.
    pub doubt: Option<String>,
    /// For a `progress` failure: what jammed (`stall`).
    pub stall: Option<Stall>,
}

/// One team's results of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct TeamRun {
    pub failures: [Option<Failure>; SimulationCheck::COUNT],
    pub min_distance: f64,
    pub min_wall_distance: f64,
    pub transitions: usize,
    pub done: bool,
    /// Per formula of the team (`World::judged`), what the run's discrete trace showed.
    pub formulas: Vec<FormulaOutcome>,
    /// Events of the discrete trace (departures and arrivals).
    pub events: usize,
    /// Why the discrete trace is not an execution of the composition, if it is not.
    pub illegal: Option<String>,
    /// Per sync label of the team (in the team's label order).
    pub barriers: Vec<BarrierStats>,
}

/// One sync label in one run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BarrierStats {
    /// Rounds completed (every participant arrived and all were released).
    pub rounds: usize,
    /// The longest a group waited at it, in control steps (a wait still open
    /// at the end of the run counts up to the end).
    pub longest_wait: usize,
}

/// One run's results.
#[derive(Clone, Debug, PartialEq)]
pub struct RunResult {
    pub run: usize,
    /// The limit that stopped the run before its end (its counts are partial;
    /// a failure it found before the cut is still a failure).
    pub cut: Option<Limit>,
    /// False when the initial positions could not be drawn (no checks then).
    pub placed: bool,
    pub steps: usize,
    pub qp_solves: usize,
    pub teams: Vec<TeamRun>,
}

#[derive(Clone, Debug)]
pub struct RobotInfo {
    pub name: String,
    pub team: usize,
    pub group: usize,
    /// Its team's model (`robots.model` or the team's own).
    pub model: RobotModel,
}

impl RobotInfo {
    /// The unicycle's look-ahead distance (0 for a single integrator).
    pub fn projection(&self) -> f64 {
        self.model.unicycle().map_or(0.0, |u| u.projection_distance)
    }
}

#[derive(Clone, Debug)]
pub struct GroupInfo {
    pub name: String,
    pub team: usize,
    pub lts: Lts,
    /// First robot index and count.
    pub first: usize,
    pub count: usize,
    pub alpha: f64,
    /// Transitions to complete.
    pub horizon: usize,
}

impl GroupInfo {
    /// The group's robots, as indices into the world's robot list.
    pub fn robots(&self) -> std::ops::Range<usize> {
        self.first..self.first + self.count
    }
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
    /// The grid's radius: at least every distance at which two robots can
    /// collide (`D_s`, or two bodies and look-ahead distances), and `4 D_s`,
    /// widened by 1e-6.
    pub pair_reach: f64,
    pub team_names: Vec<String>,
    pub robots: Vec<RobotInfo>,
    pub groups: Vec<GroupInfo>,
    /// Per team, per sync label index: the groups whose controller has the label.
    pub participants: Vec<Vec<Vec<usize>>>,
    pub max_steps: usize,
    /// Per team: steps without any of its groups completing a transition
    /// after which the team counts as stalled ([`STALL_FACTOR`] times its
    /// longest transition estimate).
    pub stall_steps: Vec<usize>,
    /// Per team: the formulas its discrete traces are judged against.
    pub judged: Vec<TeamFormulas>,
    /// Per team: the index of its first group.
    pub first_group: Vec<usize>,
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

/// A fault injected into a simulated run (`swarmcheck simulate --stop`,
/// `--slow`, `--position-error`); `verify` simulates none.
#[derive(Clone, Debug, PartialEq)]
pub enum Fault {
    /// The robot executes no command from `from` until `until` (s): it
    /// stands, while its controller and every other robot's assume it moves
    /// as commanded (the reference's Robotarium failure, Example 2).
    Stop { robot: usize, from: f64, until: f64 },
    /// The group's robots move at `factor` times their commanded input.
    Slow { group: usize, factor: f64 },
    /// The position the robot reports (to its own controller and to the
    /// others') is off by `size` metres, in a direction drawn once per run.
    PositionError { robot: usize, size: f64 },
}

/// Radius around the goal within which a group of `n` robots counts as arrived.
pub fn arrival_radius(ds: f64, n: usize) -> f64 {
    ds * (1.0 + 1.5 * (n as f64).sqrt())
}

impl World {
    pub fn new(plan: &Plan) -> World {
        let compiled = CompiledPlan::new(plan);
        let goals = &compiled.goals;
        let mut robots = Vec::new();
        let mut groups = Vec::new();
        let mut participants = Vec::new();
        let mut first_group = Vec::new();
        for (t, team) in plan.teams.iter().enumerate() {
            first_group.push(groups.len());
            let mut labels = vec![Vec::new(); team.sync_labels.len()];
            for g in &team.groups {
                let gi = groups.len();
                let mut ls: Vec<usize> = g.lts.states.iter().filter_map(|s| s.sync).collect();
                ls.sort_unstable();
                ls.dedup();
                for l in ls {
                    if let Some(v) = labels.get_mut(l) {
                        v.push(gi);
                    }
                }
                let first = robots.len();
                for r in &g.robots {
                    robots.push(RobotInfo { name: r.clone(), team: t, group: gi, model: team.model.clone() });
                }
                groups.push(GroupInfo {
                    name: g.name.clone(),
                    team: t,
                    lts: g.lts.clone(),
                    first,
                    count: g.robots.len(),
                    alpha: team.max_speed,
                    horizon: LOOPS * g.lts.states.len().max(1),
                });
            }
            participants.push(labels);
        }
        let dt = plan.controller.dt;
        // Horizon in time: per group, each transition at half speed over the
        // longest goal-to-goal distance of its controller plus 5 s to settle; 3x slack.
        let mut longest = 0.0f64;
        let mut transition_time = vec![0.0f64; plan.teams.len()];
        for g in &groups {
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
            transition_time[g.team] = transition_time[g.team].max(d / speed + 5.0);
        }
        let t_max = 3.0 * longest + 20.0;
        let max_steps = if dt > 0.0 && dt.is_finite() { ((t_max / dt).ceil() as usize).clamp(1, MAX_STEPS_CAP) } else { 1 };
        let stall_steps = transition_time
            .iter()
            .map(|t| if dt > 0.0 && dt.is_finite() { ((STALL_FACTOR * t / dt).ceil() as usize).max(1) } else { 1 })
            .collect();
        let routes = plan.roadmap.as_ref().map(|rm| RouteMap::new(rm, &compiled));
        let ds = compiled.params.safety_distance;
        let collide = robots.iter().map(|r| 2.0 * (r.model.body_radius.unwrap_or(0.0) + r.projection())).fold(ds, f64::max);
        let pair_reach = collide.max(4.0 * ds) * (1.0 + 1e-6);
        World {
            compiled,
            routes,
            faults: Vec::new(),
            pair_grid: true,
            pair_reach,
            team_names: plan.teams.iter().map(|t| t.name.clone()).collect(),
            robots,
            groups,
            participants,
            max_steps,
            stall_steps,
            judged: (0..plan.teams.len()).map(|t| TeamFormulas::new(plan, t)).collect(),
            first_group,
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

    /// The robot named `name`, for fault flags.
    pub fn robot_index(&self, name: &str) -> Option<usize> {
        self.robots.iter().position(|r| r.name == name)
    }

    /// The group named `name`, for fault flags.
    pub fn group_index(&self, name: &str) -> Option<usize> {
        self.groups.iter().position(|g| g.name == name)
    }

    /// The region pair `(from, to)` of a group's phase.
    pub fn phase_regions(&self, group: usize, phase: Phase) -> (usize, usize) {
        let s = &self.groups[group].lts.states;
        match phase {
            Phase::At { state } => (s[state].region, s[state].region),
            Phase::Moving { from, to } => (s[from].region, s[to].region),
        }
    }

    /// Whether a robot of a group in `phase` at `p` is where region invariance allows.
    pub fn region_ok(&self, group: usize, phase: Phase, p: Vec2) -> bool {
        let (a, b) = self.phase_regions(group, phase);
        self.compiled.regions[a].contains(p) || self.compiled.regions[b].contains(p)
    }

    /// Inside `region` and `>= D_s` from the virtual walls of a group AT it
    /// (the boundaries of every other region), so its barrier rows start satisfied.
    fn settled(&self, region: usize, p: Vec2) -> bool {
        let cp = &self.compiled;
        let ds = cp.params.safety_distance;
        cp.regions[region].contains(p) && cp.frame((region, region)).virtual_walls.iter().all(|s| s.distance_to_point(p) >= ds)
    }
}

struct GroupState {
    phase: Phase,
    /// Sync label the group waits on (it arrived at a state carrying it).
    waiting: Option<usize>,
    /// The control step its current wait began (meaningful while `waiting`).
    since: usize,
    dwell: usize,
    /// The successor the group will take from the state it is at or moving to
    /// (drawn when it departs towards that state, so arrival can check the next frame).
    next: Option<usize>,
    factor: f64,
    transitions: usize,
    /// The control step since which the group waits before a full
    /// resource on its next move (rule 8), if it does.
    lock_wait: Option<usize>,
}

struct Obstacle {
    p: Vec2,
    heading: f64,
    /// The waypoint a `path` obstacle heads for.
    waypoint: usize,
}

/// One step of at most `beta dt` in the norm towards `target` (it lands on
/// the target when that is closer).
fn step_towards(p: Vec2, target: Vec2, beta: f64, dt: f64, norm: SpeedNorm) -> Vec2 {
    let d = target - p;
    let reach = beta * dt;
    match norm {
        SpeedNorm::L2 => {
            let len = d.norm();
            if len <= reach {
                d
            } else {
                d * (reach / len)
            }
        }
        // Each component at full speed: the fastest approach the norm allows.
        SpeedNorm::Linf => Vec2::new(d.x.clamp(-reach, reach), d.y.clamp(-reach, reach)),
    }
}

fn rotate(v: Vec2, degrees: f64) -> Vec2 {
    let (s, c) = degrees.to_radians().sin_cos();
    Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// The obstacle's move `step` from `p`, turned by the smallest multiple of
/// 15 degrees (up to 90) that keeps it in its area; it stands when none does.
fn towards_inside(info: &ObstacleInfo, p: Vec2, step: Vec2) -> Vec2 {
    for k in 0..=6 {
        for sign in [1.0, -1.0] {
            let next = p + rotate(step, sign * 15.0 * k as f64);
            if info.inside(next) {
                return next;
            }
            if k == 0 {
                break;
            }
        }
    }
    p
}

/// The positions the controllers see: the true ones, with each reported
/// position's error (borrowed when there is none, as in every `verify` run:
/// no copy on the hot path).
fn measured<'a>(pos: &'a [Vec2], offsets: &[Vec2]) -> std::borrow::Cow<'a, [Vec2]> {
    if offsets.iter().all(|e| *e == Vec2::zeros()) {
        std::borrow::Cow::Borrowed(pos)
    } else {
        std::borrow::Cow::Owned(pos.iter().zip(offsets).map(|(p, e)| p + e).collect())
    }
}

/// With a latency of `lag` periods, the positions read now: where the
/// points `now` (with `history`, newest last) were `lag` periods ago,
/// linear between two steps (exact for straight motion), the oldest known
/// before that; `None` without a latency.
fn stale(lag: f64, now: &[Vec2], history: &std::collections::VecDeque<Vec<Vec2>>) -> Option<Vec<Vec2>> {
    if lag <= 0.0 {
        return None;
    }
    let k = lag.floor() as usize;
    let frac = lag - k as f64;
    let back = |j: usize| -> &[Vec2] {
        let len = history.len();
        match j {
            0 => now,
            j if j <= len => &history[len - j],
            _ => history.front().map_or(now, |v| v.as_slice()),
        }
    };
    let (a, b) = (back(k), back(k + 1));
    Some(a.iter().zip(b).map(|(p, q)| p + (q - p) * frac).collect())
}

/// The run's RNG: `seed` on stream `run`.
pub fn run_rng(seed: u64, run: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(run as u64);
    rng
}

/// A point of the union of `area`, the polygon drawn by area (one polygon:
/// no draw, so a plan without stated regions sees the same stream).
fn sample_in_area(area: &[Polygon], rng: &mut ChaCha8Rng) -> Vec2 {
    if let [one] = area {
        return sample_in(one, rng);
    }
    let total: f64 = area.iter().map(Polygon::area).sum();
    let mut x = rng.gen_range(0.0..total.max(f64::MIN_POSITIVE));
    for poly in area {
        if x < poly.area() {
            return sample_in(poly, rng);
        }
        x -= poly.area();
    }
    sample_in(&area[area.len() - 1], rng)
}

fn sample_in(poly: &Polygon, rng: &mut ChaCha8Rng) -> Vec2 {
    let (lo, hi) = poly.bbox();
    for _ in 0..1000 {
        let p = Vec2::new(rng.gen_range(lo.x..=hi.x), rng.gen_range(lo.y..=hi.y));
        if poly.contains(p) {
            return p;
        }
    }
    lo
}

fn pick(lts: &Lts, state: usize, rng: &mut ChaCha8Rng) -> Option<usize> {
    let succ = lts.succ.get(state).filter(|s| !s.is_empty())?;
    Some(succ[rng.gen_range(0..succ.len())])
}

/// A barrier round completed: its label and the longest wait of its participants (control steps).
#[derive(Clone, Copy)]
struct Completed {
    label: usize,
    longest_wait: usize,
}

/// Releases every participant of `label` at step `now` when all of them wait at it.
fn release(world: &World, states: &mut [GroupState], team: usize, label: usize, now: usize) -> Option<Completed> {
    let parts = world.participants.get(team).and_then(|l| l.get(label))?;
    if !parts.iter().all(|&g| states[g].waiting == Some(label)) {
        return None;
    }
    let mut longest_wait = 0;
    for &g in parts {
        states[g].waiting = None;
        longest_wait = longest_wait.max(now - states[g].since);
    }
    Some(Completed { label, longest_wait })
}

/// Group `g` arrives at `state` at step `now`; the barrier round the arrival completed, if any.
fn arrive(world: &World, states: &mut [GroupState], g: usize, state: usize, now: usize, rng: &mut ChaCha8Rng) -> Option<Completed> {
    let dwell_max = (1.0 / world.compiled.dt).ceil().clamp(0.0, 1e6) as usize;
    states[g].phase = Phase::At { state };
    states[g].dwell = rng.gen_range(0..=dwell_max);
    let label = world.groups[g].lts.states[state].sync?;
    states[g].waiting = Some(label);
    states[g].since = now;
    release(world, states, world.groups[g].team, label, now)
}

/// Simulates run `run` of the plan with `seed`; deterministic in `(seed, run)`.
/// The phases of one control period are the methods of [`Run`], called in a
/// fixed order (the order the random numbers are drawn in).
/// The run's deadline is looked at every this many steps.
const CLOCK_STEPS: usize = 64;

fn empty_result(world: &World, run: usize) -> RunResult {
    RunResult {
        run,
        cut: None,
        placed: false,
        steps: 0,
        qp_solves: 0,
        teams: (0..world.team_names.len())
            .map(|t| TeamRun {
                failures: Default::default(),
                min_distance: f64::INFINITY,
                min_wall_distance: f64::INFINITY,
                transitions: 0,
                done: false,
                formulas: world.judged[t].formulas.iter().map(|_| FormulaOutcome::NotJudged).collect(),
                events: 0,
                illegal: None,
                barriers: vec![BarrierStats::default(); world.participants[t].len()],
            })
            .collect(),
    }
}

pub fn simulate_run(world: &World, seed: u64, run: usize, budget: &Budget) -> RunResult {
    run_with(world, seed, run, budget, None)
}

/// As [`simulate_run`], also recording the run's trajectory (same run, same results).
pub fn simulate_run_traced(world: &World, seed: u64, run: usize, budget: &Budget) -> (RunResult, Trace) {
    let mut trace = Trace::default();
    let result = run_with(world, seed, run, budget, Some(&mut trace));
    (result, trace)
}

fn run_with(world: &World, seed: u64, run: usize, budget: &Budget, mut trace: Option<&mut Trace>) -> RunResult {
    let mut rng = run_rng(seed, run);
    let mut out = empty_result(world, run);
    let Some(pos) = place_robots(world, &mut rng) else { return out };
    out.placed = true;
    let mut r = Run::start(world, rng, pos, out);
    if let Some(t) = trace.as_deref_mut() {
        r.trace_rows(0, &r.obstacles.iter().map(|o| o.p).collect::<Vec<_>>(), t);
    }
    for step in 1..=world.max_steps {
        if step % CLOCK_STEPS == 1 {
            if let Err(limit) = budget.check_time() {
                r.out.cut = Some(limit);
                break;
            }
        }
        r.depart();
        let frames = r.frames();
        r.nominal_inputs(step, &frames);
        r.control(step, &frames);
        let before: Vec<Vec2> = if trace.is_some() { r.obstacles.iter().map(|o| o.p).collect() } else { Vec::new() };
        r.euler_step();
        r.out.steps = step;
        r.check_state(step);
        if let Some(t) = trace.as_deref_mut() {
            r.trace_rows(step, &before, t);
        }
        r.arrivals();
        if r.progress(step) {
            break;
        }
    }
    if let Some(t) = trace {
        t.releases = std::mem::take(&mut r.releases);
    }
    r.finish()
}

/// Initial positions, group by group: uniform in the initial state's region,
/// pairwise and from walls, discs and virtual walls at least D_s; `None`
/// when some robot cannot be placed.
fn place_robots(world: &World, rng: &mut ChaCha8Rng) -> Option<Vec<Vec2>> {
    let ds = world.compiled.params.safety_distance;
    let mut pos: Vec<Vec2> = Vec::with_capacity(world.robots.len());
    let path_starts: Vec<Vec2> = world
        .compiled
        .obstacles
        .iter()
        .filter_map(|o| match &o.motion {
            ObstacleMotion::Path(points) => Some(points[0]),
            _ => None,
        })
        .collect();
    for g in &world.groups {
        let r = g.lts.states.get(g.lts.initial).map_or(0, |s| s.region);
        let frame = world.compiled.frame((r, r));
        let walls = &frame.virtual_walls;
        for _ in 0..g.count {
            let placed = (0..PLACEMENT_ATTEMPTS).map(|_| sample_in(&world.compiled.regions[r], rng)).find(|&p| {
                world.compiled.regions[r].contains(p)
                    && world.compiled.wall_distance(p) >= ds
                    && walls.iter().all(|s| s.distance_to_point(p) >= ds)
                    && pos.iter().all(|q| (p - q).norm() >= ds)
                    && path_starts.iter().all(|q| (p - q).norm() >= 2.0 * ds)
            });
            pos.push(placed?);
        }
    }
    Some(pos)
}

/// One run in progress.
struct Run<'w> {
    world: &'w World,
    rng: ChaCha8Rng,
    pos: Vec<Vec2>,
    obstacles: Vec<Obstacle>,
    states: Vec<GroupState>,
    alphas: Vec<f64>,
    u: Vec<Vec2>,
    nominal: Vec<Vec2>,
    /// Per robot: the roadmap waypoints it still has to pass, the frame they
    /// were planned for, and the step before which it does not plan again.
    route: Vec<Vec<Vec2>>,
    route_frame: Vec<Option<(usize, usize)>>,
    replan_at: Vec<usize>,
    /// Per robot, the error of the position it reports (zero without a fault).
    offsets: Vec<Vec2>,
    /// Per robot: the unicycle's heading (0 for a single integrator), the
    /// input it applies (the commanded one unless an acceleration limit
    /// lags it), and the unicycle's last (v, omega).
    headings: Vec<f64>,
    applied: Vec<Vec2>,
    commands: Vec<(f64, f64)>,
    /// With a latency: the true positions of the last steps, newest last.
    history: std::collections::VecDeque<Vec<Vec2>>,
    /// The same for the dynamic obstacles.
    obstacle_history: std::collections::VecDeque<Vec<Vec2>>,
    /// Steps done, for the faults' times.
    now: usize,
    deadlock_steps: usize,
    stopped_for: Vec<usize>,
    /// Per team: its transitions so far and the step of the last one.
    last_transition: Vec<(usize, usize)>,
    progress_failed: Vec<bool>,
    /// Per team: the judge of its discrete trace.
    judges: Vec<TraceJudge>,
    /// Every completed barrier round: (control step, team, label).
    releases: Vec<(usize, usize, usize)>,
    /// Per robot: the station it drives to (an index into its goal region's
    /// stations), if it holds one.
    station: Vec<Option<usize>>,
    /// Per region, per station: the robot holding it.
    holder: Vec<Vec<Option<usize>>>,
    out: RunResult,
}

impl<'w> Run<'w> {
    /// Places the obstacles (away from the robots), starts every group at its
    /// initial state (an initial dotted state counts as an arrival).
    fn start(world: &'w World, mut rng: ChaCha8Rng, pos: Vec<Vec2>, out: RunResult) -> Run<'w> {
        let ds = world.compiled.params.safety_distance;
        let mut obstacles: Vec<Obstacle> = Vec::new();
        for o in &world.compiled.obstacles {
            if let ObstacleMotion::Path(points) = &o.motion {
                obstacles.push(Obstacle { p: points[0], heading: 0.0, waypoint: 1 % points.len() });
                continue;
            }
            let mut p = sample_in_area(&o.area, &mut rng);
            for _ in 0..PLACEMENT_ATTEMPTS {
                if pos.iter().all(|q| (p - q).norm() >= 2.0 * ds) {
                    break;
                }
                p = sample_in_area(&o.area, &mut rng);
            }
            obstacles.push(Obstacle { p, heading: rng.gen_range(0.0..std::f64::consts::TAU), waypoint: 0 });
        }
        let mut states: Vec<GroupState> = world
            .groups
            .iter()
            .map(|g| GroupState {
                phase: Phase::At { state: g.lts.initial },
                waiting: None,
                since: 0,
                dwell: 0,
                next: None,
                factor: 1.0,
                transitions: 0,
                lock_wait: None,
            })
            .collect();
        let mut released = Vec::new();
        for g in 0..states.len() {
            let init = world.groups[g].lts.initial;
            states[g].next = pick(&world.groups[g].lts, init, &mut rng);
            released.extend(arrive(world, &mut states, g, init, 0, &mut rng).map(|c| (world.groups[g].team, c)));
        }
        let n = world.robots.len();
        let teams = world.team_names.len();
        let mut offsets = vec![Vec2::zeros(); n];
        for f in &world.faults {
            if let Fault::PositionError { robot, size } = *f {
                let th = rng.gen_range(0.0..std::f64::consts::TAU);
                if let Some(o) = offsets.get_mut(robot) {
                    *o = Vec2::new(th.cos(), th.sin()) * size;
                }
            }
        }
        // Headings only for unicycles, so that an ideal plan's runs draw
        // the same random numbers as before.
        let headings: Vec<f64> = world
            .robots
            .iter()
            .map(|r| if r.model.unicycle().is_some() { rng.gen_range(0.0..std::f64::consts::TAU) } else { 0.0 })
            .collect();
        let mut run = Run {
            world,
            rng,
            headings,
            applied: vec![Vec2::zeros(); n],
            commands: vec![(0.0, 0.0); n],
            history: std::collections::VecDeque::new(),
            obstacle_history: std::collections::VecDeque::new(),
            pos,
            obstacles,
            states,
            alphas: world.robots.iter().map(|r| world.groups[r.group].alpha).collect(),
            u: vec![Vec2::zeros(); n],
            nominal: vec![Vec2::zeros(); n],
            route: vec![Vec::new(); n],
            route_frame: vec![None; n],
            replan_at: vec![0; n],
            offsets,
            now: 0,
            deadlock_steps: ((DEADLOCK_SECONDS / world.compiled.dt).ceil() as usize).max(10),
            stopped_for: vec![0; teams],
            last_transition: vec![(0, 0); teams],
            progress_failed: vec![false; teams],
            judges: world.judged.iter().map(TraceJudge::new).collect(),
            releases: Vec::new(),
            station: vec![None; n],
            holder: world.stations.iter().map(|s| vec![None; s.len()]).collect(),
            out,
        };
        for g in 0..world.groups.len() {
            let init = world.groups[g].lts.initial;
            run.take_stations(g, world.groups[g].lts.states[init].region);
        }
        for (team, completed) in released {
            run.barrier_released(team, completed);
        }
        for t in 0..teams {
            run.event(t, None);
        }
        run
    }

    /// The team's global state in the composition's terms.
    fn team_state(&self, team: usize) -> Vec<crate::skeleton::GroupState> {
        let first = self.world.first_group[team];
        let count = self.world.judged[team].team.groups.len();
        self.states[first..first + count]
            .iter()
            .map(|s| match s.phase {
                Phase::At { state } => crate::skeleton::GroupState::At { state: state as u32, waiting: s.waiting.is_some() },
                Phase::Moving { from, to } => crate::skeleton::GroupState::Moving { from: from as u32, to: to as u32 },
            })
            .collect()
    }

    /// One event of `team`'s discrete trace (the departure or arrival of
    /// `group`, `None` for the initial state): the judge reads it, and a
    /// formula it violates is a `formulas` failure.
    fn event(&mut self, team: usize, group: Option<usize>) {
        let state = self.team_state(team);
        let step = self.now;
        let violated = self.judges[team].observe(&self.world.judged[team], step, state);
        for (k, doubt) in violated {
            let world = self.world;
            let f = &world.judged[team].formulas[k];
            let what = match group {
                Some(g) => {
                    let info = &world.groups[g];
                    let regions = &world.judged[team].region_names;
                    let name = |q: usize| format!("{} ({})", info.lts.states[q].name, regions[info.lts.states[q].region]);
                    match self.states[g].phase {
                        Phase::At { state } => format!("group {} arrived at {}", info.name, name(state)),
                        Phase::Moving { from, to } => format!("group {} left {} for {}", info.name, name(from), name(to)),
                    }
                }
                None => "the initial state".into(),
            };
            let detail = format!(
                "{} `{}` is violated by event {} of the discrete trace at t = {:.3} s ({what}): no continuation of the run can satisfy it",
                f.name,
                f.text,
                self.judges[team].path().len() - 1,
                step as f64 * world.compiled.dt
            );
            let culprits = group.map(|g| world.groups[g].robots().collect()).unwrap_or_default();
            let mut failure = self.snapshot(step, culprits, detail);
            failure.doubt = doubt;
            self.record(team, SimulationCheck::Formulas, failure);
        }
    }

    /// Barrier bookkeeping after an arrival completed a round of `team`.
    fn barrier_released(&mut self, team: usize, c: Completed) {
        self.releases.push((self.now, team, c.label));
        if let Some(stats) = self.out.teams[team].barriers.get_mut(c.label) {
            stats.rounds += 1;
            stats.longest_wait = stats.longest_wait.max(c.longest_wait);
        }
    }

    fn record(&mut self, team: usize, check: SimulationCheck, f: Failure) {
        // The first failure is kept, but a certain one replaces a doubtful one.
        let slot = &mut self.out.teams[team].failures[check.index()];
        if slot.as_ref().is_none_or(|old| old.doubt.is_some() && f.doubt.is_none()) {
            *slot = Some(f);
        }
    }

    /// The run's state now, as a failure record.
    fn snapshot(&self, step: usize, culprits: Vec<usize>, detail: String) -> Failure {
        Failure {
            step,
            robots: self.pos.clone(),
            obstacles: self.obstacles.iter().map(|o| o.p).collect(),
            phases: self.states.iter().map(|s| s.phase).collect(),
            culprits,
            detail,
            doubt: None,
            stall: None,
        }
    }

    /// What holds team `t` now (`stall::classify` on the current moment).
    fn stall(&self, t: usize) -> Stall {
        let world = self.world;
        let cp = &world.compiled;
        let frames = self.frames();
        let n = world.robots.len();
        let goals: Vec<(Vec2, bool, f64)> =
            (0..n).map(|i| (self.goal_of(i, frames[i].2), self.station[i].is_none(), self.arrival_radius_of(i))).collect();
        let group_regions: Vec<(usize, usize)> = (0..world.groups.len()).map(|g| world.phase_regions(g, self.states[g].phase)).collect();
        let settled: Vec<bool> = (0..n).map(|i| world.settled(group_regions[world.robots[i].group].1, self.pos[i])).collect();
        let frame_walls: Vec<_> = frames.iter().map(|f| cp.frame((f.0, f.1))).collect();
        let virtual_walls: Vec<&[crate::geom::Segment]> = frame_walls.iter().map(|f| f.virtual_walls.as_slice()).collect();
        let obstacles: Vec<Vec2> = self.obstacles.iter().map(|o| o.p).collect();
        let discs: Vec<(Vec2, f64)> = cp.discs.iter().map(|d| (d.center, d.radius)).collect();
        let opening = |a: usize, b: usize| {
            let all = crate::workspace::adjacency::openings_of(&cp.regions[a], &cp.regions[b], &cp.walls, 0.0);
            all.into_iter().max_by(|x, y| x.length().total_cmp(&y.length()))
        };
        let speeds: Vec<f64> = cp.obstacles.iter().map(|o| o.max_speed).collect();
        let holds: Vec<Option<usize>> = (0..world.groups.len()).map(|g| self.holding(g)).collect();
        let waits_for: Vec<Option<usize>> = (0..world.groups.len()).map(|g| self.awaiting(g).map(|(r, _)| r)).collect();
        let resource_regions: Vec<[usize; 2]> = world.resources.iter().map(|r| r.regions).collect();
        let moment = Moment {
            team: t,
            ds: cp.params.safety_distance,
            gamma: cp.params.gamma,
            obstacle_speeds: &speeds,
            positions: &self.pos,
            obstacles: &obstacles,
            inputs: &self.u,
            nominal: &self.nominal,
            goals: &goals,
            settled: &settled,
            robot_team: &world.robots.iter().map(|r| r.team).collect::<Vec<_>>(),
            robot_group: &world.robots.iter().map(|r| r.group).collect::<Vec<_>>(),
            alphas: &self.alphas,
            group_regions: &group_regions,
            moving: &self.states.iter().map(|s| matches!(s.phase, Phase::Moving { .. })).collect::<Vec<_>>(),
            waiting: &self.states.iter().map(|s| s.waiting.is_some()).collect::<Vec<_>>(),
            holds: &holds,
            waits_for: &waits_for,
            resource_regions: &resource_regions,
            virtual_walls: &virtual_walls,
            walls: &cp.walls,
            discs: &discs,
            opening: &opening,
            region_contains: &|r, p| cp.regions[r].contains(p),
        };
        classify(&moment)
    }

    /// Groups AT a state, released and done dwelling, depart towards their
    /// chosen successor; one whose move passes through a full resource
    /// waits where it stands, and resources are granted first come, first
    /// served (rule 8).
    fn depart(&mut self) {
        for (g, info) in self.world.groups.iter().enumerate() {
            let st = &mut self.states[g];
            if let Phase::At { state } = st.phase {
                if st.waiting.is_none() {
                    if st.dwell > 0 {
                        st.dwell -= 1;
                    } else if let Some(to) = st.next {
                        if !self.lock_free(g, state, to) {
                            let now = self.now;
                            self.states[g].lock_wait.get_or_insert(now);
                            continue;
                        }
                        let st = &mut self.states[g];
                        st.lock_wait = None;
                        st.phase = Phase::Moving { from: state, to };
                        st.next = pick(&info.lts, to, &mut self.rng);
                        st.factor = self.rng.gen_range(0.5..=1.0);
                        self.take_stations(g, info.lts.states[to].region);
                        self.event(info.team, Some(g));
                    }
                }
            }
        }
    }

    /// The resource group `g`'s move `from -> to` passes through, if any.
    fn resource(&self, g: usize, from: usize, to: usize) -> Option<usize> {
        let st = &self.world.groups[g].lts.states;
        let (a, b) = (st[from].region, st[to].region);
        self.world.resources.iter().position(|r| r.crossed_by(a, b))
    }

    /// Whether group `g` may leave `from` for `to` now: the resource on the
    /// way, if any, holds fewer groups (of any team) MOVING through it, plus
    /// those that began waiting for it before `g` (or at the same step with
    /// a lower index), than its capacity (rule 8).
    fn lock_free(&self, g: usize, from: usize, to: usize) -> bool {
        let Some(k) = self.resource(g, from, to) else { return true };
        let mine = (self.states[g].lock_wait.unwrap_or(self.now), g);
        let ahead = (0..self.states.len())
            .filter(|&h| self.holding(h) == Some(k) || self.awaiting(h).is_some_and(|(r, since)| r == k && h != g && (since, h) < mine))
            .count();
        ahead < self.world.resources[k].capacity as usize
    }

    /// The resource group `g` holds: the one its move passes through.
    fn holding(&self, g: usize) -> Option<usize> {
        match self.states[g].phase {
            Phase::Moving { from, to } => self.resource(g, from, to),
            Phase::At { .. } => None,
        }
    }

    /// The resource group `g` waits for AT its state, and since when.
    fn awaiting(&self, g: usize) -> Option<(usize, usize)> {
        match (self.states[g].phase, self.states[g].next, self.states[g].lock_wait) {
            (Phase::At { state }, Some(next), Some(since)) => Some((self.resource(g, state, next)?, since)),
            _ => None,
        }
    }

    /// Group `g` heads for `region`: its robots give up the stations they
    /// hold and take free stations of `region` by the assignment of least
    /// total distance (`assign`); a robot left without one drives to the
    /// region's goal (docs/plan-format.md, "Stations").
    fn take_stations(&mut self, g: usize, region: usize) {
        let world = self.world;
        let robots: Vec<usize> = world.groups[g].robots().collect();
        for h in self.holder.iter_mut().flatten() {
            if h.is_some_and(|i| robots.contains(&i)) {
                *h = None;
            }
        }
        let stations = &world.stations[region];
        let free: Vec<usize> = (0..stations.len()).filter(|&k| self.holder[region][k].is_none()).collect();
        let from: Vec<Vec2> = robots.iter().map(|&i| self.pos[i]).collect();
        let to: Vec<Vec2> = free.iter().map(|&k| stations[k]).collect();
        for (&i, pick) in robots.iter().zip(super::assign::least_total_distance(&from, &to)) {
            let k = pick.map(|j| free[j]);
            if let Some(k) = k {
                self.holder[region][k] = Some(i);
            }
            self.station[i] = k;
        }
    }

    /// How near its goal robot `i` counts as arrived: [`arrival_radius`] of
    /// its group at a shared goal, of a single robot at its own station.
    fn arrival_radius_of(&self, i: usize) -> f64 {
        let world = self.world;
        let n = if self.station[i].is_some() { 1 } else { world.groups[world.robots[i].group].count };
        arrival_radius(world.compiled.params.safety_distance, n)
    }

    /// Where robot `i` stands when it has arrived at `region`: its station, or the region's goal.
    fn goal_of(&self, i: usize, region: usize) -> Vec2 {
        match self.station[i] {
            Some(k) => self.world.stations[region][k],
            None => self.world.compiled.goals[region],
        }
    }

    /// Per robot `(virtual walls from, to, goal region)`: a group AT q may only
    /// be in region(q) (docs/plan-format.md, rule 1), so every other region is
    /// walled off; a group MOVING q -> q' may be in either region.
    fn frames(&self) -> Vec<(usize, usize, usize)> {
        self.world
            .robots
            .iter()
            .map(|r| {
                let lts = &self.world.groups[r.group].lts;
                match self.states[r.group].phase {
                    Phase::At { state } => {
                        let a = lts.states[state].region;
                        (a, a, a)
                    }
                    Phase::Moving { from, to } => (lts.states[from].region, lts.states[to].region, lts.states[to].region),
                }
            })
            .collect()
    }

    /// Where robot `i`'s nominal controller heads: its goal, or the next
    /// waypoint of its roadmap route when the straight way is blocked
    /// (`route`; a failed plan is tried again after 1 s).
    fn target(&mut self, i: usize, step: usize, frame: (usize, usize, usize)) -> Vec2 {
        let world = self.world;
        let goal = self.goal_of(i, frame.2);
        let Some(routes) = &world.routes else { return goal };
        let pair = (frame.0, frame.1);
        let scenery = Scenery::of(&world.compiled);
        let frame = world.compiled.frame(pair);
        let vw = frame.virtual_walls.as_slice();
        let p = self.pos[i];
        if self.route_frame[i] != Some(pair) {
            self.route[i].clear();
            self.route_frame[i] = Some(pair);
            self.replan_at[i] = 0;
        }
        if self.route[i].is_empty() && step >= self.replan_at[i] && scenery.blocked(pair, p, goal) {
            match routes.plan(&scenery, pair, vw, p, goal) {
                Some(w) => self.route[i] = w,
                None => self.replan_at[i] = step + ((1.0 / world.compiled.dt).ceil() as usize).max(1),
            }
        }
        let ds = world.compiled.params.safety_distance;
        while let Some(&w) = self.route[i].first() {
            let next = self.route[i].get(1).copied().unwrap_or(goal);
            if (p - w).norm() <= 0.5 * ds || routes.sees(&scenery, pair, vw, p, next) {
                self.route[i].remove(0);
            } else {
                break;
            }
        }
        self.route[i].first().copied().unwrap_or(goal)
    }

    /// The nominal inputs towards the goals, with the consistent perturbation
    /// (section 3.4, after [27]): a robot held still by its barrier rows away
    /// from its goal turns its nominal input to the right.
    fn nominal_inputs(&mut self, step: usize, frames: &[(usize, usize, usize)]) {
        let world = self.world;
        for (i, r) in world.robots.iter().enumerate() {
            let goal = self.target(i, step, frames[i]);
            let f = self.states[r.group].factor;
            let alpha = self.alphas[i];
            let mut v = nominal_input(self.pos[i] + self.offsets[i], goal, world.compiled.params.nominal_gain, alpha) * f;
            let far = (self.pos[i] - self.goal_of(i, frames[i].2)).norm() > self.arrival_radius_of(i);
            if world.perturb && step > 1 && far && self.u[i].amax() <= STALL_FRACTION * alpha && v.amax() >= 0.1 * alpha * f {
                let t = v + Vec2::new(v.y, -v.x) * PERTURBATION;
                let a = alpha * f;
                v = Vec2::new(t.x.clamp(-a, a), t.y.clamp(-a, a));
            }
            self.nominal[i] = v;
        }
    }

    /// The barrier controller (`barrier::controller`) gives the inputs. A QP
    /// without an accepted solution gives the plan's fallback input and a
    /// `qp-feasible` failure: certain when a certificate proves the QP
    /// infeasible, a doubt otherwise.
    fn control(&mut self, step: usize, frames: &[(usize, usize, usize)]) {
        let world = self.world;
        let cp = &world.compiled;
        let read = self.stale_positions();
        let delta = world.position_error;
        // Fresh estimate errors only when the plan has them (an ideal plan's
        // runs neither allocate nor draw here).
        let fresh: Option<Vec<Vec2>> = (delta > 0.0).then(|| {
            self.offsets
                .clone()
                .into_iter()
                .map(|o| {
                    let fresh = o + uniform_in_disc(&mut self.rng, delta);
                    // A fault's offset and the fresh error together stay within the larger bound.
                    let bound = delta.max(o.norm());
                    if fresh.norm() > bound {
                        fresh * (bound / fresh.norm())
                    } else {
                        fresh
                    }
                })
                .collect()
        });
        let seen = measured(read.as_deref().unwrap_or(&self.pos), fresh.as_deref().unwrap_or(&self.offsets));
        let now: Vec<Vec2> = self.obstacles.iter().map(|o| o.p).collect();
        // The obstacles' positions are as old, and estimates too.
        let mut obstacles = stale(self.world.latency_steps, &now, &self.obstacle_history).unwrap_or(now);
        if delta > 0.0 {
            for o in obstacles.iter_mut() {
                *o += uniform_in_disc(&mut self.rng, delta);
            }
        }
        let pairs: Vec<(usize, usize)> = frames.iter().map(|&(a, b, _)| (a, b)).collect();
        let s = Situation { positions: &seen, alphas: &self.alphas, nominal: &self.nominal, frames: &pairs, obstacles: &obstacles };
        let rows = cp.rows(&s, Detail::Active);
        let decision = cp.decide(&s, &rows, Solver::Primary);
        self.out.qp_solves += match cp.mode {
            ControllerMode::Decentralized => world.robots.len(),
            ControllerMode::Centralized => 1,
        };
        if decision.solved() {
            self.u = decision.inputs;
            return;
        }
        self.u = cp.applied_inputs(&s, &rows, &decision);
        let own = match cp.mode {
            ControllerMode::Decentralized => "infeasible (Farkas certificate)",
            ControllerMode::Centralized => "infeasible (Farkas certificate of the robot's own rows)",
        };
        // (robot, what happened, whether it is only a numerical doubt)
        let qp_failed: Vec<(usize, String, bool)> = decision
            .outcomes
            .iter()
            .enumerate()
            .filter_map(|(i, o)| match o {
                QpOutcome::Solved | QpOutcome::Unsolved => None,
                QpOutcome::Infeasible(_) => Some((i, own.to_string(), false)),
                QpOutcome::JointlyInfeasible => {
                    Some((i, "infeasible jointly (Farkas certificate over every row of the joint QP)".into(), false))
                }
                QpOutcome::Doubt(why) => Some((i, why.clone(), true)),
            })
            .collect();
        for (i, why, doubt) in qp_failed {
            let team = world.robots[i].team;
            let mut f = self.snapshot(step - 1, vec![i], format!("QP of robot {} at step {}: {why}", world.robots[i].name, step - 1));
            f.doubt = doubt.then(|| why.clone());
            self.record(team, SimulationCheck::QpFeasible, f);
        }
    }

    /// With a latency, the positions the controller reads: where the robots
    /// were `latency` ago (linear between two steps, exact for straight
    /// motion), the initial ones before that; `None` without a latency.
    fn stale_positions(&self) -> Option<Vec<Vec2>> {
        stale(self.world.latency_steps, &self.pos, &self.history)
    }

    /// One period for the robots (a single integrator's straight step, a
    /// unicycle's exact arc with its limits, an acceleration limit on the
    /// commanded velocity first); each obstacle takes one step of its
    /// motion, never yielding to a robot and never leaving its area.
    fn euler_step(&mut self) {
        let world = self.world;
        let t = self.now as f64 * world.compiled.dt;
        let dt = world.compiled.dt;
        if world.latency_steps > 0.0 {
            let keep = world.latency_steps.ceil() as usize + 1;
            self.history.push_back(self.pos.clone());
            self.obstacle_history.push_back(self.obstacles.iter().map(|o| o.p).collect());
            while self.history.len() > keep {
                self.history.pop_front();
                self.obstacle_history.pop_front();
            }
        }
        for i in 0..self.pos.len() {
            let mut applied = self.u[i];
            let info = &world.robots[i];
            if let Some(a) = info.model.max_acceleration {
                let change = applied - self.applied[i];
                let most = a * dt;
                if change.norm() > most {
                    applied = self.applied[i] + change * (most / change.norm());
                }
            }
            self.applied[i] = applied;
            for f in &world.faults {
                match *f {
                    Fault::Stop { robot, from, until } if robot == i && t >= from && t < until => applied = Vec2::zeros(),
                    Fault::Slow { group, factor } if group == info.group => applied *= factor,
                    _ => {}
                }
            }
            match info.model.unicycle() {
                None => self.pos[i] += applied * dt,
                Some(uni) => {
                    let l = uni.projection_distance;
                    let pose = crate::robot::kinematics::Pose::from_point(self.pos[i], self.headings[i], l);
                    let (v, w, end) = crate::robot::kinematics::unicycle_period(pose, applied, uni, dt);
                    self.commands[i] = (v, w);
                    self.pos[i] = end.point(l);
                    self.headings[i] = end.heading;
                }
            }
        }
        self.now += 1;
        for (o, info) in self.obstacles.iter_mut().zip(&world.compiled.obstacles) {
            let (beta, norm, dt) = (info.max_speed, info.norm, world.compiled.dt);
            match &info.motion {
                ObstacleMotion::Pursue => {
                    let nearest = self.pos.iter().min_by(|a, b| (*a - o.p).norm().total_cmp(&(*b - o.p).norm()));
                    if let Some(&target) = nearest {
                        o.p = towards_inside(info, o.p, step_towards(o.p, target, beta, dt, norm));
                    }
                }
                ObstacleMotion::Path(points) => {
                    let target = points[o.waypoint];
                    o.p = towards_inside(info, o.p, step_towards(o.p, target, beta, dt, norm));
                    if (o.p - target).norm() <= 1e-12 {
                        o.waypoint = (o.waypoint + 1) % points.len();
                    }
                }
                ObstacleMotion::Random => {
                    o.heading += self.rng.gen_range(-0.3..=0.3);
                    for _ in 0..16 {
                        let dir = match norm {
                            SpeedNorm::L2 => Vec2::new(o.heading.cos(), o.heading.sin()),
                            SpeedNorm::Linf => {
                                let d = Vec2::new(o.heading.cos(), o.heading.sin());
                                d / d.amax().max(1e-12)
                            }
                        };
                        let next = o.p + dir * (beta * dt);
                        if info.inside(next) {
                            o.p = next;
                            break;
                        }
                        o.heading = self.rng.gen_range(0.0..std::f64::consts::TAU);
                    }
                }
            }
        }
    }

    /// The trace's rows of `step` (`before`: the obstacles' positions a step
    /// earlier, for their velocity).
    fn trace_rows(&self, step: usize, before: &[Vec2], trace: &mut Trace) {
        let world = self.world;
        let ds = world.compiled.params.safety_distance;
        let region = |p: Vec2| world.compiled.regions.iter().position(|r| r.contains(p));
        let frames = self.frames();
        for (i, &p) in self.pos.iter().enumerate() {
            let frame = world.compiled.frame((frames[i].0, frames[i].1));
            let vw = &frame.virtual_walls;
            let others = self.pos.iter().enumerate().filter(|&(j, _)| j != i).map(|(_, q)| (p - q).norm());
            let obstacles = self.obstacles.iter().map(|o| (p - o.p).norm());
            let virtual_walls = vw.iter().map(|s| s.distance_to_point(p));
            let d = others.chain(obstacles).chain(virtual_walls).fold(world.compiled.wall_distance(p), f64::min);
            let input = if step == 0 { Vec2::zeros() } else { self.u[i] };
            let unicycle = world.robots[i].model.unicycle().map(|_| (self.headings[i], self.commands[i].0, self.commands[i].1));
            trace.rows.push(TraceRow { step, subject: Subject::Robot(i), position: p, input, region: region(p), h_min: d - ds, unicycle });
        }
        for (j, o) in self.obstacles.iter().enumerate() {
            let d = self.pos.iter().map(|q| (o.p - q).norm()).fold(f64::INFINITY, f64::min);
            let v = before.get(j).map_or(Vec2::zeros(), |b| (o.p - b) / world.compiled.dt);
            trace.rows.push(TraceRow {
                step,
                subject: Subject::Obstacle(j),
                position: o.p,
                input: v,
                region: region(o.p),
                h_min: d - ds,
                unicycle: None,
            });
        }
    }

    /// After the step: distances between robots and to obstacles, walls and
    /// discs, region invariance.
    /// Where robot `i`'s body is centred (its axle centre for a unicycle).
    fn centre(&self, i: usize) -> Vec2 {
        let l = self.world.robots[i].projection();
        self.pos[i] - Vec2::new(self.headings[i].cos(), self.headings[i].sin()) * l
    }

    /// After the step: distances between robots and to obstacles, walls and
    /// discs, region invariance. An ideal plan's checks are `D_s` between
    /// the controlled points; a deployed one's are its bodies (the floors of
    /// the as-deployed `step-safe`; `D_s` between points without a body).
    fn check_state(&mut self, step: usize) {
        let world = self.world;
        let ds = world.compiled.params.safety_distance;
        let n = world.robots.len();
        let body = |i: usize| if world.deployed { world.robots[i].model.body_radius } else { None };
        // Many robots: the pairs closer than `reach` from a grid (see
        // `World::pair_reach`). A robot whose team already came closer than `reach` needs no pair
        // beyond it, for a collision or for the team's closest approach; the
        // others scan every robot.
        let reach = world.pair_reach;
        let near = (world.pair_grid && n >= crate::barrier::constraints::NEIGHBOUR_GRID_MIN && reach.is_finite())
            .then(|| crate::barrier::constraints::near_lists(&self.pos, reach));
        let everyone: Vec<usize> = (0..n).collect();
        for i in 0..n {
            let team = world.robots[i].team;
            let mut worst: Option<(f64, String, Vec<usize>)> = None;
            let others = match &near {
                Some(lists) if self.out.teams[team].min_distance < reach => &lists[i],
                _ => &everyone,
            };
            for &j in others.iter().filter(|&&j| j != i) {
                let d = (self.pos[i] - self.pos[j]).norm();
                let tr = &mut self.out.teams[team];
                tr.min_distance = tr.min_distance.min(d);
                let (d, need, what) = match (body(i), body(j)) {
                    (Some(a), Some(b)) => ((self.centre(i) - self.centre(j)).norm(), a + b, Some("the bodies touch")),
                    _ => (d, ds, None),
                };
                if d < need - TOL && worst.as_ref().is_none_or(|w| d < w.0) {
                    worst = Some((
                        d,
                        match what {
                            None => format!("robots {} and {} at distance {d:.6} < D_s", world.robots[i].name, world.robots[j].name),
                            Some(w) => {
                                format!("robots {} and {} at distance {d:.6} < {need:.6} ({w})", world.robots[i].name, world.robots[j].name)
                            }
                        },
                        vec![i, j],
                    ));
                }
            }
            for (k, o) in self.obstacles.iter().enumerate() {
                let d = (self.pos[i] - o.p).norm();
                let tr = &mut self.out.teams[team];
                tr.min_distance = tr.min_distance.min(d);
                // An obstacle counts as a body of the robot's own radius.
                let (d, need, bound) = match body(i) {
                    Some(r) => ((self.centre(i) - o.p).norm(), 2.0 * r, format!("{:.6} (the bodies touch)", 2.0 * r)),
                    None => (d, ds, "D_s".to_string()),
                };
                if d < need - TOL && worst.as_ref().is_none_or(|w| d < w.0) {
                    let what = format!(
                        "robot {} and dynamic obstacle {} at distance {d:.6} < {bound}",
                        world.robots[i].name, world.compiled.obstacles[k].name
                    );
                    worst = Some((d, what, vec![i]));
                }
            }
            if let Some((_, detail, culprits)) = worst {
                let f = self.snapshot(step, culprits, detail);
                self.record(team, SimulationCheck::CollisionFree, f);
            }
            let w = world.compiled.wall_distance(self.pos[i]);
            self.out.teams[team].min_wall_distance = self.out.teams[team].min_wall_distance.min(w);
            let (w, need, bound) = match body(i) {
                Some(r) => (world.compiled.wall_distance(self.centre(i)), r, format!("{r:.6} (its body touches)")),
                None => (w, ds, "D_s".to_string()),
            };
            if !(w >= need - TOL) {
                let f = self.snapshot(
                    step,
                    vec![i],
                    format!("robot {} at distance {w:.6} < {bound} from a wall or disc", world.robots[i].name),
                );
                self.record(team, SimulationCheck::WallClearance, f);
            }
            let g = world.robots[i].group;
            if !world.region_ok(g, self.states[g].phase, self.pos[i]) {
                let (a, b) = world.phase_regions(g, self.states[g].phase);
                let detail =
                    format!("robot {} of group {} left its regions (indices {a}, {b})", world.robots[i].name, world.groups[g].name);
                let f = self.snapshot(step, vec![i], detail);
                self.record(team, SimulationCheck::RegionInvariance, f);
            }
        }
    }

    /// A moving group arrives when every robot of it is settled in the target
    /// region and near the goal or nearly stopped.
    fn arrivals(&mut self) {
        let world = self.world;
        for g in 0..world.groups.len() {
            if let Phase::Moving { to, .. } = self.states[g].phase {
                let info = &world.groups[g];
                let region = info.lts.states[to].region;
                let all = info.robots().all(|i| {
                    world.settled(region, self.pos[i])
                        && ((self.pos[i] - self.goal_of(i, region)).norm() <= self.arrival_radius_of(i)
                            || self.u[i].amax() <= STALL_FRACTION * info.alpha)
                });
                if all {
                    self.states[g].transitions += 1;
                    if let Some(c) = arrive(world, &mut self.states, g, to, self.now, &mut self.rng) {
                        self.barrier_released(info.team, c);
                    }
                    self.event(info.team, Some(g));
                }
            }
        }
    }

    /// Progress and deadlock, per team; true when every team is done or failed.
    fn progress(&mut self, step: usize) -> bool {
        let world = self.world;
        let n = world.robots.len();
        let teams = world.team_names.len();
        for t in 0..teams {
            let team_groups: Vec<usize> = (0..world.groups.len()).filter(|&g| world.groups[g].team == t).collect();
            let states = &self.states;
            let tr = &mut self.out.teams[t];
            tr.transitions = team_groups.iter().map(|&g| states[g].transitions).sum();
            let finished = |g: usize| {
                let s = &states[g];
                let terminal = match s.phase {
                    Phase::At { state } => s.waiting.is_none() && world.groups[g].lts.succ.get(state).is_none_or(|v| v.is_empty()),
                    Phase::Moving { .. } => false,
                };
                s.transitions >= world.groups[g].horizon || terminal
            };
            if !tr.done && team_groups.iter().all(|&g| finished(g)) {
                tr.done = true;
            }
            if tr.done || self.progress_failed[t] {
                continue;
            }
            let all_waiting = team_groups.iter().all(|&g| states[g].waiting.is_some());
            let stuck = team_groups.iter().all(|&g| {
                let s = &states[g];
                let info = &world.groups[g];
                s.waiting.is_some()
                    || matches!(s.phase, Phase::Moving { .. }) && info.robots().all(|i| self.u[i].amax() <= STOP_FRACTION * info.alpha)
            });
            self.stopped_for[t] = if stuck { self.stopped_for[t] + 1 } else { 0 };
            if tr.transitions != self.last_transition[t].0 {
                self.last_transition[t] = (tr.transitions, step);
            }
            let since = step - self.last_transition[t].1;
            let reason = if all_waiting && !team_groups.is_empty() {
                Some(format!("deadlock at step {step}: every group waits at a sync barrier that cannot fill"))
            } else if self.stopped_for[t] >= self.deadlock_steps {
                Some(format!(
                    "deadlock at step {step}: every robot of the team's moving groups stopped for {DEADLOCK_SECONDS} s away from its goal"
                ))
            } else if since >= world.stall_steps[t] {
                Some(format!(
                    "stall at step {step}: no group of the team completed a transition for {:.1} s ({STALL_FACTOR} times its longest transition estimate), {} of its transitions done",
                    since as f64 * world.compiled.dt,
                    tr.transitions
                ))
            } else {
                None
            };
            if let Some(reason) = reason {
                self.progress_failed[t] = true;
                let culprits: Vec<usize> = (0..n).filter(|&i| world.robots[i].team == t).collect();
                let mut f = self.snapshot(step, culprits, reason);
                f.stall = Some(self.stall(t));
                self.record(t, SimulationCheck::Progress, f);
            }
        }
        (0..teams).all(|t| self.out.teams[t].done || self.progress_failed[t])
    }

    /// A team that neither finished nor failed within the horizon fails `progress`.
    fn finish(mut self) -> RunResult {
        let world = self.world;
        for t in 0..world.team_names.len() {
            // A run a limit stopped has not had its steps: no horizon is judged.
            if self.out.cut.is_none() && !self.out.teams[t].done && !self.progress_failed[t] {
                let culprits: Vec<usize> = (0..world.robots.len()).filter(|&i| world.robots[i].team == t).collect();
                let detail = format!(
                    "horizon not completed within {} steps ({} of the team's transitions done)",
                    world.max_steps, self.out.teams[t].transitions
                );
                let mut f = self.snapshot(self.out.steps, culprits, detail);
                f.stall = Some(self.stall(t));
                self.record(t, SimulationCheck::Progress, f);
            }
            self.unfinished_barriers(t);
        }
        let judges = std::mem::take(&mut self.judges);
        for (t, judge) in judges.into_iter().enumerate() {
            let j = judge.finish(&world.judged[t], world.compiled.regions.len());
            let tr = &mut self.out.teams[t];
            tr.formulas = j.outcomes;
            tr.events = j.events;
            tr.illegal = j.illegal;
        }
        self.out
    }

    /// Waits still open at the end count towards the longest wait; when the
    /// team did not complete its run (not cut by a limit), an open round is
    /// a `barriers` failure naming who waits and who never came.
    fn unfinished_barriers(&mut self, t: usize) {
        let world = self.world;
        let now = self.now;
        for (label, parts) in world.participants[t].iter().enumerate() {
            let waiting: Vec<usize> = parts.iter().copied().filter(|&g| self.states[g].waiting == Some(label)).collect();
            for &g in &waiting {
                if let Some(stats) = self.out.teams[t].barriers.get_mut(label) {
                    stats.longest_wait = stats.longest_wait.max(now - self.states[g].since);
                }
            }
            if waiting.is_empty() || self.out.cut.is_some() || self.out.teams[t].done {
                continue;
            }
            let name = &world.judged[t].team.sync_labels[label];
            let since = |g: usize| format!(" since t = {:.3} s", self.states[g].since as f64 * world.compiled.dt);
            let waits: Vec<String> = waiting.iter().map(|&g| format!("{}{}", world.groups[g].name, since(g))).collect();
            let absent: Vec<usize> = parts.iter().copied().filter(|g| !waiting.contains(g)).collect();
            let where_: Vec<String> = absent
                .iter()
                .map(|&g| {
                    let info = &world.groups[g];
                    // Regions first, as every other message says it; the LTS states after.
                    let name = |q: usize| &info.lts.states[q].name;
                    let region = |q: usize| &world.compiled.region_names[info.lts.states[q].region];
                    match self.states[g].phase {
                        Phase::At { state } => format!("{} AT {} (state {})", info.name, region(state), name(state)),
                        Phase::Moving { from, to } => {
                            format!("{} MOVING {} -> {} (states {} -> {})", info.name, region(from), region(to), name(from), name(to))
                        }
                    }
                })
                .collect();
            let detail = format!(
                "barrier {name} not completed by the end of the run (step {}): {} waiting; not arrived: {}",
                self.out.steps,
                waits.join(", "),
                if where_.is_empty() { "none".to_string() } else { where_.join(", ") }
            );
            let culprits: Vec<usize> = absent.iter().flat_map(|&g| world.groups[g].robots()).collect();
            let f = self.snapshot(self.out.steps, culprits, detail);
            self.record(t, SimulationCheck::Barriers, f);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each motion, confined to region B, stays in B for a whole run while it
    /// chases or wanders (the robot shuttles between A and B).
    /// A resource of capacity 1 between the hospital's ward A and hall: in
    /// every control period at most one group (of either team) is MOVING
    /// through it, a group that finds it held waits, and both teams still
    /// complete their transitions.
    #[test]
    fn a_resource_admits_one_group_at_a_time_across_teams() {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/resources/hospital.json")).unwrap();
        let plan = crate::plan::load("hospital.json", &text).unwrap();
        let world = World::new(&plan);
        let mut rng = run_rng(7, 0);
        let pos = place_robots(&world, &mut rng).unwrap();
        let mut r = Run::start(&world, rng, pos, empty_result(&world, 0));
        let (mut waited, mut max_held) = (0, [0usize; 2]);
        for step in 1..=6000 {
            r.depart();
            for (k, max) in max_held.iter_mut().enumerate() {
                let held = (0..r.states.len())
                    .filter(|&g| matches!(r.states[g].phase, Phase::Moving { from, to } if r.resource(g, from, to) == Some(k)))
                    .count();
                *max = (*max).max(held);
            }
            waited += r.states.iter().filter(|s| s.lock_wait.is_some()).count();
            let frames = r.frames();
            r.nominal_inputs(step, &frames);
            r.control(step, &frames);
            r.euler_step();
            r.arrivals();
        }
        assert_eq!(max_held, [1, 1], "at most one group through each doorway, and each was used");
        assert!(waited > 0, "a group found a doorway held and waited");
        assert!(
            r.states.iter().all(|s| s.transitions >= 4),
            "both teams kept moving: {:?}",
            r.states.iter().map(|s| s.transitions).collect::<Vec<_>>()
        );
    }

    #[test]
    fn obstacles_never_leave_their_area() {
        let text = r#"{
  "swarmcheck": 1, "name": "confined",
  "workspace": { "boundary": [[0,0],[2,0],[2,1],[0,1]],
    "regions": { "A": { "polygon": [[0,0],[1,0],[1,1],[0,1]] }, "B": { "polygon": [[1,0],[2,0],[2,1],[1,1]] } } },
  "robots": { "safety_distance": 0.1, "max_speed": 0.2, "gamma": 50.0 },
  "controller": { "mode": "decentralized", "dt": 0.05, "nominal_gain": 1.0 },
  "dynamic_obstacles": [
    { "name": "pursuer", "max_speed": 0.3, "regions": ["B"] },
    { "name": "walker", "max_speed": 0.3, "speed_norm": "linf", "regions": ["B"], "motion": "random" },
    { "name": "cart", "max_speed": 0.3, "regions": ["B"], "motion": { "path": [[1.2, 0.2], [1.8, 0.2], [1.8, 0.8]] } }
  ],
  "teams": [{ "name": "t", "spec": { "swarm": "G F B" }, "groups": [{ "name": "g", "robots": 1, "run": "A B*" }] }]
}"#;
        let plan = crate::plan::load("confined.json", text).unwrap();
        let world = World::new(&plan);
        let b = &world.compiled.regions[1];
        let mut rng = run_rng(4, 0);
        let pos = place_robots(&world, &mut rng).unwrap();
        let mut r = Run::start(&world, rng, pos, empty_result(&world, 0));
        let mut pursuer_gap = f64::INFINITY;
        let mut cart_visits = [false; 3];
        for step in 1..=2000 {
            r.depart();
            let frames = r.frames();
            r.nominal_inputs(step, &frames);
            r.control(step, &frames);
            r.euler_step();
            for (k, o) in r.obstacles.iter().enumerate() {
                assert!(b.contains(o.p), "step {step}: obstacle {k} at {:?} left B", o.p);
            }
            pursuer_gap = pursuer_gap.min((r.obstacles[0].p - r.pos[0]).norm());
            if let ObstacleMotion::Path(points) = &world.compiled.obstacles[2].motion {
                for (k, p) in points.iter().enumerate() {
                    cart_visits[k] |= (r.obstacles[2].p - p).norm() < 1e-9;
                }
            }
            r.arrivals();
        }
        // It closes in (the robot may keep out of B, where the pursuer must stay).
        assert!(pursuer_gap <= 0.3, "the pursuer did not close in: {pursuer_gap}");
        assert_eq!(cart_visits, [true; 3], "the cart did not go round its path");
    }

    /// Recording the trajectory changes nothing of the run, and the trace
    /// has a row per robot and obstacle per step.
    #[test]
    fn a_traced_run_is_the_same_run() {
        let path = format!("{}/specs/paper-example-1.json", env!("CARGO_MANIFEST_DIR"));
        let plan = crate::plan::load(&path, &std::fs::read_to_string(&path).unwrap()).unwrap();
        let world = World::new(&plan);
        let budget = Budget::unlimited();
        let plain = simulate_run(&world, 3, 1, &budget);
        let (traced, trace) = simulate_run_traced(&world, 3, 1, &budget);
        assert_eq!(plain, traced);
        assert_eq!(trace.rows.len(), (plain.steps + 1) * 13);
        let last = &trace.rows[trace.rows.len() - 13..];
        assert!(last.iter().all(|r| r.step == plain.steps));
        // h_min of a robot row is never above its distance to the nearest other robot minus D_s.
        let ds = plan.robots.safety_distance;
        let row0: Vec<_> = trace.rows.iter().filter(|r| r.step == 0).collect();
        let d01 = (row0[0].position - row0[1].position).norm() - ds;
        assert!(row0[0].h_min <= d01 + 1e-12);
    }

    /// Seventy robots shuttling between two rooms: the run with the state
    /// checks' pair grid is the run that scans every pair, result for result.
    #[test]
    fn the_pair_grid_gives_the_run_of_the_full_scan() {
        let groups: Vec<String> = (0..7).map(|g| format!(r#"{{ "name": "g{g}", "robots": 10, "run": "A B*" }}"#)).collect();
        let text = format!(
            r#"{{ "swarmcheck": 1, "name": "crowd70",
  "workspace": {{ "boundary": [[0,0],[5,0],[5,2.5],[0,2.5]],
    "regions": {{ "A": {{ "polygon": [[0,0],[2.5,0],[2.5,2.5],[0,2.5]] }}, "B": {{ "polygon": [[2.5,0],[5,0],[5,2.5],[2.5,2.5]] }} }} }},
  "robots": {{ "safety_distance": 0.1, "max_speed": 0.2, "gamma": 50.0 }},
  "controller": {{ "mode": "decentralized", "dt": 0.05, "nominal_gain": 1.0 }},
  "teams": [{{ "name": "t", "spec": {{ "swarm": "G F B" }}, "groups": [{}] }}] }}"#,
            groups.join(",")
        );
        let plan = crate::plan::load("crowd70.json", &text).unwrap();
        let grid = World::new(&plan);
        let mut scan = World::new(&plan);
        scan.pair_grid = false;
        let budget = Budget::unlimited();
        let (a, b) = (simulate_run(&grid, 2, 0, &budget), simulate_run(&scan, 2, 0, &budget));
        assert!(a.placed && a.steps > 100, "{} steps", a.steps);
        assert!(a.teams[0].min_distance < 0.4, "the grid was used: the team came within 4 D_s");
        assert_eq!(a, b);
    }

    #[test]
    fn a_pursuing_step_is_full_speed_in_its_norm() {
        let p = Vec2::new(0.0, 0.0);
        let l2 = step_towards(p, Vec2::new(3.0, 4.0), 1.0, 0.5, SpeedNorm::L2);
        assert!((l2 - Vec2::new(0.3, 0.4)).norm() < 1e-12);
        let linf = step_towards(p, Vec2::new(3.0, 4.0), 1.0, 0.5, SpeedNorm::Linf);
        assert_eq!(linf, Vec2::new(0.5, 0.5));
        // Close to the target, it lands on it.
        assert_eq!(step_towards(p, Vec2::new(0.1, 0.0), 1.0, 0.5, SpeedNorm::L2), Vec2::new(0.1, 0.0));
    }
}
