//! One run in progress (`Run`): the robots' positions, inputs, headings,
//! routes and stations, each group's state in its controller
//! (`GroupRun`), the dynamic obstacles, the teams' trace judges and the
//! results so far; and how a failure is recorded (a snapshot of the run;
//! per team and check the first is kept, a certain one replacing a
//! doubtful one).
//!
//! The phases of a control period are `impl Run` blocks in the rooms that
//! own them (`lts`, `motion`, `checks`, `progress`, with `goals` for where
//! each robot heads and `trace` for the recorded rows); `closed_loop`
//! starts a run and calls them in their fixed order.
//!
//! Edge: plain state; no phase of its own.

use crate::plan::RegionPair;
use rand_chacha::ChaCha8Rng;

use super::faults::position_offsets;
use super::judge::TraceJudge;
use super::obstacles::Obstacle;
use super::outcome::{Failure, Release, RunResult, SimulationCheck};
use super::placement::initial_headings;
use super::world::{Phase, World};
use crate::geom::{Measured, Vec2};

/// A robot is stalled (and perturbs its nominal input) when `|u|_inf <= STALL_FRACTION alpha`.
pub(super) const STALL_FRACTION: f64 = 0.02;
/// Time with every robot of a team stopped away from its goals that counts as a deadlock (s).
pub(super) const DEADLOCK_SECONDS: f64 = 1.0;

/// One group's state in a run.
pub(super) struct GroupRun {
    pub(super) phase: Phase,
    /// Sync label the group waits on (it arrived at a state carrying it).
    pub(super) waiting: Option<usize>,
    /// The control step its current wait began (meaningful while `waiting`).
    pub(super) since: usize,
    pub(super) dwell: usize,
    /// The successor the group will take from the state it is at or moving to
    /// (drawn when it departs towards that state, so arrival can check the next frame).
    pub(super) next: Option<usize>,
    pub(super) factor: f64,
    pub(super) transitions: usize,
    /// The control step since which the group waits before a full
    /// resource on its next move (rule 8), if it does.
    pub(super) lock_wait: Option<usize>,
}

/// A team's last completed transition: its transitions so far, and the
/// step at which the count last changed.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct LastTransition {
    pub(super) count: usize,
    pub(super) step: usize,
}

/// A group waiting AT its state before a full resource (rule 8): the
/// resource, and the control step the wait began.
#[derive(Clone, Copy, Debug)]
pub(super) struct LockWait {
    pub(super) resource: usize,
    pub(super) since: usize,
}

/// One run in progress.
pub(super) struct Run<'w> {
    pub(super) world: &'w World,
    pub(super) rng: ChaCha8Rng,
    pub(super) pos: Vec<Vec2>,
    pub(super) obstacles: Vec<Obstacle>,
    pub(super) states: Vec<GroupRun>,
    pub(super) alphas: Vec<f64>,
    pub(super) u: Vec<Vec2>,
    pub(super) nominal: Vec<Vec2>,
    /// Per robot: the roadmap waypoints it still has to pass, the frame they
    /// were planned for, and the step before which it does not plan again.
    pub(super) route: Vec<Vec<Vec2>>,
    pub(super) route_frame: Vec<Option<RegionPair>>,
    pub(super) replan_at: Vec<usize>,
    /// Per robot, the error of the position it reports (zero without a fault).
    pub(super) offsets: Vec<Vec2>,
    /// Per robot: the unicycle's heading (0 for a single integrator), the
    /// input it applies (the commanded one unless an acceleration limit
    /// lags it), and the unicycle's last (v, omega).
    pub(super) headings: Vec<f64>,
    pub(super) applied: Vec<Vec2>,
    pub(super) commands: Vec<(f64, f64)>,
    /// With a latency: the true positions of the last steps, newest last.
    pub(super) history: std::collections::VecDeque<Vec<Vec2>>,
    /// The same for the dynamic obstacles.
    pub(super) obstacle_history: std::collections::VecDeque<Vec<Vec2>>,
    /// Steps done, for the faults' times.
    pub(super) now: usize,
    pub(super) deadlock_steps: usize,
    pub(super) stopped_for: Vec<usize>,
    /// Per team: its transitions so far and the step of the last one.
    pub(super) last_transition: Vec<LastTransition>,
    pub(super) progress_failed: Vec<bool>,
    /// Per team: the judge of its discrete trace.
    pub(super) judges: Vec<TraceJudge>,
    /// Every completed barrier round.
    pub(super) releases: Vec<Release>,
    /// Per robot: the station it drives to (an index into its goal region's
    /// stations), if it holds one.
    pub(super) station: Vec<Option<usize>>,
    /// Per region, per station: the robot holding it.
    pub(super) holder: Vec<Vec<Option<usize>>>,
    /// Per robot: its last measured wall distance, of its position and of
    /// its body's centre, and how deep inside which region of which phase
    /// pair it last was; they spare the state checks a measurement that
    /// cannot change their outcome (`checks`).
    pub(super) wall_memo: Vec<[Measured; 2]>,
    pub(super) region_memo: Vec<Option<(RegionPair, Measured)>>,
    /// Per robot, its frame's region pair, refilled each period (kept to
    /// spare the period an allocation).
    pub(super) pairs: Vec<RegionPair>,
    pub(super) out: RunResult,
}

impl<'w> Run<'w> {
    /// A run of `world` from the robots at `pos`, the obstacles and the
    /// groups' initial states: it draws each position fault's direction,
    /// then the unicycles' headings.
    pub(super) fn new(
        world: &'w World,
        mut rng: ChaCha8Rng,
        pos: Vec<Vec2>,
        obstacles: Vec<Obstacle>,
        states: Vec<GroupRun>,
        out: RunResult,
    ) -> Run<'w> {
        let n = world.num_robots();
        let teams = world.roster.teams().len();
        let offsets = position_offsets(&world.faults, n, &mut rng);
        let headings = initial_headings(world, &mut rng);
        Run {
            world,
            rng,
            headings,
            applied: vec![Vec2::zeros(); n],
            commands: vec![(0.0, 0.0); n],
            history: std::collections::VecDeque::new(),
            wall_memo: vec![[Measured::NONE; 2]; n],
            region_memo: vec![None; n],
            obstacle_history: std::collections::VecDeque::new(),
            pos,
            obstacles,
            states,
            alphas: world.roster.robots().iter().map(|r| world.groups[r.group].alpha).collect(),
            u: vec![Vec2::zeros(); n],
            nominal: vec![Vec2::zeros(); n],
            route: vec![Vec::new(); n],
            route_frame: vec![None; n],
            replan_at: vec![0; n],
            offsets,
            now: 0,
            deadlock_steps: ((DEADLOCK_SECONDS / world.compiled.dt).ceil() as usize).max(10),
            stopped_for: vec![0; teams],
            last_transition: vec![LastTransition::default(); teams],
            progress_failed: vec![false; teams],
            judges: world.judged.iter().map(TraceJudge::new).collect(),
            releases: Vec::new(),
            station: vec![None; n],
            holder: world.stations.iter().map(|s| vec![None; s.len()]).collect(),
            pairs: Vec::with_capacity(n),
            out,
        }
    }

    /// Records failure `f` of `check` for `team`.
    pub(super) fn record(&mut self, team: usize, check: SimulationCheck, f: Failure) {
        // The first failure is kept, but a certain one replaces a doubtful one.
        let slot = &mut self.out.teams[team].failures[check.index()];
        if slot.as_ref().is_none_or(|old| old.doubt.is_some() && f.doubt.is_none()) {
            *slot = Some(f);
        }
    }

    /// The run's state now, as a failure record.
    pub(super) fn snapshot(&self, step: usize, culprits: Vec<usize>, detail: String) -> Failure {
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
}
