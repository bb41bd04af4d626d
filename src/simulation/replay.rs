//! Batches of closed-loop runs and their replay: [`simulate`] runs a seeded
//! batch (rayon, results in run order, run `k` on stream `k` of the seed),
//! [`counterexample`] turns a failure into the file `recheck` and the
//! producer both replay, and [`replay_counterexample`] re-runs the file's run
//! from its seed and compares.
//!
//! Edge: plain results and the counterexample wire type; no obligations
//! (`verify::simulation` builds those), no I/O.

// `!(x <= y)` is deliberate: NaN never passes a check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use rayon::prelude::*;

use super::checks::TOL;
use super::closed_loop::{simulate_run, simulate_run_traced, simulate_run_until};
use super::outcome::{Failure, RunResult, SimulationCheck};
use super::world::{Phase, World};
use crate::cert::evidence::{GroupPlace, SimulatedGroup, SimulatedRobot, SimulationCounterexample};
use crate::cert::model::{point, round};
use crate::geom::Vec2;
use crate::limits::Budget;
use crate::plan::Plan;

/// Runs per plan when the caller has no preference.
pub const DEFAULT_RUNS: usize = 20;

/// Positions in a counterexample file must match the replay this closely (m).
pub const REPLAY_TOL: f64 = 1e-6;

/// The runs of one plan (all teams simulated together), in run order.
#[derive(Clone, Debug)]
pub struct SimulationReport {
    pub seed: u64,
    pub world: World,
    pub runs: Vec<RunResult>,
}

/// Simulates `runs` runs of the whole plan; run `k` uses `ChaCha8Rng(seed)` on stream `k`.
/// A run that the deadline of `budget` stops is marked `cut`.
pub fn simulate(plan: &Plan, seed: u64, runs: usize, budget: &Budget) -> SimulationReport {
    simulate_range(plan, seed, 0..runs, budget)
}

/// As [`simulate`], but run `k` is stopped at the end of the first control
/// period after which `stop` holds of its results so far: what it recorded
/// by then is what the whole run records, later failures and the judgement
/// at the end are missing (see `closed_loop::simulate_run_until`).
pub fn simulate_until(
    plan: &Plan,
    seed: u64,
    runs: usize,
    budget: &Budget,
    stop: &(dyn Fn(&RunResult) -> bool + Sync),
) -> SimulationReport {
    let world = World::new(plan);
    let results: Vec<RunResult> = (0..runs).into_par_iter().map(|k| simulate_run_until(&world, seed, k, budget, stop)).collect();
    SimulationReport { seed, world, runs: results }
}

/// The runs numbered `range` only (a shard of a batch: run `k` is the same
/// whichever batch it is simulated in).
pub fn simulate_range(plan: &Plan, seed: u64, range: std::ops::Range<usize>, budget: &Budget) -> SimulationReport {
    let world = World::new(plan);
    let results: Vec<RunResult> = range.into_par_iter().map(|k| simulate_run(&world, seed, k, budget)).collect();
    SimulationReport { seed, world, runs: results }
}

/// Simulates runs `0..runs` of `world` (a plan's, with any faults injected)
/// as [`simulate`] does, recording each run's
/// trajectory and handing it to `done` as soon as the run ends (from the
/// worker thread that ran it; the traces are not kept). The results, in run
/// order, are those of [`simulate`].
pub fn simulate_traced(
    world: World,
    seed: u64,
    runs: usize,
    budget: &Budget,
    done: &(dyn Fn(&World, &RunResult, &crate::simulation::trace::Trace) + Sync),
) -> SimulationReport {
    let results: Vec<RunResult> = (0..runs)
        .into_par_iter()
        .map(|k| {
            let (r, trace) = simulate_run_traced(&world, seed, k, budget);
            done(&world, &r, &trace);
            r
        })
        .collect();
    SimulationReport { seed, world, runs: results }
}

/// Outcome of re-checking a counterexample file.
#[derive(Clone, Debug, PartialEq)]
pub enum ReplayOutcome {
    /// The replay fails the same check at the same step with the recorded
    /// configuration, and (for the geometric checks) the recorded positions
    /// themselves exhibit the failure.
    Confirmed,
    /// The file does not match the replay, or its positions show no failure.
    NotReproduced { reason: String },
}

fn group_view(world: &World, plan: &Plan, g: usize, phase: Phase) -> SimulatedGroup {
    let info = &world.groups[g];
    let rname = |s: usize| plan.workspace.regions[info.lts.states[s].region].name.clone();
    let sname = |s: usize| info.lts.states[s].name.clone();
    let place = match phase {
        Phase::At { state } => GroupPlace::At { at: sname(state), region: rname(state), waiting: false },
        Phase::Moving { from, to } => GroupPlace::Moving { moving: [sname(from), sname(to)], regions: [rname(from), rname(to)] },
    };
    let entry = world.roster.group(g);
    SimulatedGroup { team: world.roster.team(entry.team).name.clone(), group: entry.name.clone(), place }
}

/// The counterexample document of a failure (positions rounded by `cert::round`).
pub fn counterexample(
    plan: &Plan,
    report_seed: u64,
    world: &World,
    team: usize,
    check: SimulationCheck,
    run: usize,
    f: &Failure,
) -> SimulationCounterexample {
    let tname = &world.roster.team(team).name;
    let robots = world
        .roster
        .robots()
        .iter()
        .zip(&f.robots)
        .map(|(r, &p)| SimulatedRobot {
            name: r.name.clone(),
            team: world.roster.team_name_of_group(r.group).to_string(),
            group: world.roster.group(r.group).name.clone(),
            position: point(p),
        })
        .collect();
    SimulationCounterexample {
        obligation: crate::ids::ObligationId::simulation(tname, check).to_string(),
        plan: plan.name.clone(),
        team: tname.clone(),
        check: check.name().into(),
        seed: report_seed,
        run: run as u64,
        rng: "ChaCha8Rng::seed_from_u64(seed), stream = run".into(),
        step: f.step as u64,
        time: round(f.step as f64 * world.compiled.dt),
        detail: f.detail.clone(),
        culprits: f.culprits.iter().map(|&i| world.roster.robot(i).name.clone()).collect(),
        robots,
        obstacles: f.obstacles.iter().map(|&p| point(p)).collect(),
        groups: f.phases.iter().enumerate().map(|(g, &ph)| group_view(world, plan, g, ph)).collect(),
    }
}

/// Re-checks a counterexample file against the plan: replays its run from
/// its seed and compares (see [`ReplayOutcome::Confirmed`]). `Err` for a file that
/// is not a simulation counterexample of this plan.
pub fn replay_counterexample(plan: &Plan, text: &str) -> Result<ReplayOutcome, String> {
    replay_counterexamples(plan, &[text]).pop().expect("one answer per file")
}

/// [`replay_counterexample`] of every file, in their order. Files of the
/// same run (seed and run number) share one replay, the distinct runs are
/// replayed in parallel, and a replay stops once every failure its files
/// name is recorded as certain (a run keeps its first certain failure of a
/// check, so the rest of the run cannot change what is compared); a check
/// the replay does not fail runs it to its end, as a whole run would.
pub fn replay_counterexamples(plan: &Plan, texts: &[&str]) -> Vec<Result<ReplayOutcome, String>> {
    let claims: Vec<Result<Claim, String>> = texts.iter().map(|t| Claim::parse(plan, t)).collect();
    let world = World::new(plan);
    let mut runs: Vec<(u64, usize)> = claims.iter().flatten().map(|c| (c.seed, c.run)).collect();
    runs.sort();
    runs.dedup();
    let replays: Vec<RunResult> = runs
        .par_iter()
        .map(|&(seed, run)| {
            let wanted: Vec<(usize, SimulationCheck)> =
                claims.iter().flatten().filter(|c| (c.seed, c.run) == (seed, run)).map(|c| (c.team, c.check)).collect();
            let settled = |r: &RunResult| {
                wanted.iter().all(|&(t, c)| r.teams.get(t).and_then(|t| t.failures[c.index()].as_ref()).is_some_and(|f| f.doubt.is_none()))
            };
            simulate_run_until(&world, seed, run, &Budget::unlimited(), &settled)
        })
        .collect();
    claims
        .into_iter()
        .map(|c| {
            let c = c?;
            let k = runs.binary_search(&(c.seed, c.run)).expect("every claim's run was replayed");
            Ok(c.compare(plan, &world, &replays[k]))
        })
        .collect()
}

/// What a counterexample file says, read against the plan.
struct Claim {
    doc: SimulationCounterexample,
    team: usize,
    check: SimulationCheck,
    seed: u64,
    run: usize,
    step: usize,
    robots: Vec<Vec2>,
    obstacles: Vec<Vec2>,
}

impl Claim {
    fn parse(plan: &Plan, text: &str) -> Result<Claim, String> {
        let doc: SimulationCounterexample = serde_json::from_str(text).map_err(|e| format!("not a simulation counterexample: {e}"))?;
        let team_name = &doc.team;
        let team = plan.teams.iter().position(|t| t.name == *team_name).ok_or_else(|| format!("no team `{team_name}` in the plan"))?;
        let check = SimulationCheck::from_name(&doc.check).ok_or("unknown `check`")?;
        let (seed, run, step) = (doc.seed, doc.run as usize, doc.step as usize);
        let robots: Vec<Vec2> = doc.robots.iter().map(|r| Vec2::new(r.position[0], r.position[1])).collect();
        let obstacles: Vec<Vec2> = doc.obstacles.iter().map(|p| Vec2::new(p[0], p[1])).collect();
        Ok(Claim { doc, team, check, seed, run, step, robots, obstacles })
    }

    /// The file against the replay of its run.
    fn compare(&self, plan: &Plan, world: &World, replay: &RunResult) -> ReplayOutcome {
        let (team, check, step) = (self.team, self.check, self.step);
        let (robots, obstacles) = (&self.robots, &self.obstacles);
        if robots.len() != world.num_robots() || obstacles.len() != world.compiled.obstacles.len() {
            return ReplayOutcome::NotReproduced { reason: "robot or obstacle count differs from the plan".into() };
        }
        let Some(f) = replay.teams.get(team).and_then(|t| t.failures[check.index()].as_ref()) else {
            return ReplayOutcome::NotReproduced { reason: "the replayed run does not fail this check".into() };
        };
        if f.step != step {
            return ReplayOutcome::NotReproduced { reason: format!("the replay fails at step {} not {step}", f.step) };
        }
        for (k, (a, b)) in f.robots.iter().zip(robots).chain(f.obstacles.iter().zip(obstacles)).enumerate() {
            if !((a - b).norm() <= REPLAY_TOL) {
                return ReplayOutcome::NotReproduced {
                    reason: format!("position {k} differs from the replay by {:.3e} m", (a - b).norm()),
                };
            }
        }
        let expected = counterexample(plan, self.seed, world, team, check, self.run, f);
        if expected.groups != self.doc.groups {
            return ReplayOutcome::NotReproduced { reason: "group phases differ from the replay".into() };
        }
        if !self.shows_failure(world, f) {
            return ReplayOutcome::NotReproduced { reason: "the recorded positions do not exhibit the failure".into() };
        }
        ReplayOutcome::Confirmed
    }

    /// Whether the recorded configuration itself exhibits a geometric failure.
    fn shows_failure(&self, world: &World, f: &Failure) -> bool {
        let (robots, obstacles) = (&self.robots, &self.obstacles);
        let ds = world.compiled.params.safety_distance;
        let team_robots: Vec<usize> = (0..robots.len()).filter(|&i| world.roster.team_of(i) == self.team).collect();
        match self.check {
            SimulationCheck::CollisionFree => team_robots.iter().any(|&i| {
                (0..robots.len()).any(|j| j != i && (robots[i] - robots[j]).norm() < ds - TOL)
                    || obstacles.iter().any(|o| (robots[i] - o).norm() < ds - TOL)
            }),
            SimulationCheck::WallClearance => team_robots.iter().any(|&i| world.compiled.wall_distance(robots[i]) < ds - TOL),
            SimulationCheck::RegionInvariance => team_robots.iter().any(|&i| {
                let g = world.roster.group_of(i);
                f.phases.get(g).is_some_and(|&ph| !world.region_ok(g, ph, robots[i]))
            }),
            // The replay found the same failure at the same step; the formula's
            // verdict was cross-checked with the direct semantics in the run.
            SimulationCheck::QpFeasible | SimulationCheck::Progress | SimulationCheck::Formulas | SimulationCheck::Barriers => true,
        }
    }
}
