//! The `simulation/<team>/<check>` obligations from a batch of closed-loop
//! runs (`closed_loop`): per check, `refuted` with the first failing run as a
//! counterexample file (confirmed by replaying that run from its seed), else
//! `statistical` with the exact Clopper-Pearson upper bound (Clopper and
//! Pearson, Biometrika 26, 1934; `barrier::clopper_pearson_upper`) on the
//! per-run failure probability; and the re-check of a counterexample file.
//!
//! Edge: renders plain results into certificate types and JSON; no I/O.

// `!(x <= y)` is deliberate: NaN never passes a check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use rayon::prelude::*;
use serde_json::{json, Value};

use super::closed_loop::{simulate_run, Check, Failure, Phase, RunResult, World, CHECKS, TOL};
use crate::barrier::clopper_pearson_upper;
use crate::cert::model::{point, round, Method, Obligation, Verdict};
use crate::geom::Vec2;
use crate::plan::{ControllerMode, Plan};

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
pub fn simulate(plan: &Plan, seed: u64, runs: usize) -> SimulationReport {
    let world = World::new(plan);
    let results: Vec<RunResult> = (0..runs).into_par_iter().map(|k| simulate_run(&world, seed, k)).collect();
    SimulationReport { seed, world, runs: results }
}

/// Outcome of re-checking a counterexample file.
#[derive(Clone, Debug, PartialEq)]
pub enum Recheck {
    /// The replay fails the same check at the same step with the recorded
    /// configuration, and (for the geometric checks) the recorded positions
    /// themselves exhibit the failure.
    Confirmed,
    /// The file does not match the replay, or its positions show no failure.
    NotReproduced { reason: String },
}

fn claim(check: Check, team: &str) -> String {
    match check {
        Check::CollisionFree => format!("in closed-loop runs, no robot of team {team} comes closer than D_s to another robot or a dynamic obstacle"),
        Check::WallClearance => format!("in closed-loop runs, every robot of team {team} stays at least D_s from every wall, boundary edge and disc"),
        Check::RegionInvariance => format!(
            "in closed-loop runs, every robot of team {team} stays in region(q) while its group is AT q and in region(q) or region(q') while MOVING q -> q'"
        ),
        Check::QpFeasible => format!("in closed-loop runs, every barrier QP of team {team}'s robots has a solution at every control period"),
        Check::Progress => format!("in closed-loop runs, every group of team {team} completes its horizon of transitions (no continuous deadlock)"),
    }
}

fn phase_json(world: &World, plan: &Plan, g: usize, phase: Phase) -> Value {
    let info = &world.groups[g];
    let rname = |s: usize| plan.workspace.regions[info.lts.states[s].region].name.clone();
    let sname = |s: usize| info.lts.states[s].name.clone();
    let mut v = match phase {
        Phase::At { state } => json!({ "at": sname(state), "region": rname(state) }),
        Phase::Moving { from, to } => json!({ "moving": [sname(from), sname(to)], "regions": [rname(from), rname(to)] }),
    };
    v["team"] = json!(world.team_names[info.team]);
    v["group"] = json!(info.name);
    v
}

/// The counterexample document of a failure (positions rounded by `cert::round`).
fn counterexample_json(plan: &Plan, report_seed: u64, world: &World, team: usize, check: Check, run: usize, f: &Failure) -> Value {
    let tname = &world.team_names[team];
    let robots: Vec<Value> = world
        .robots
        .iter()
        .zip(&f.robots)
        .map(|(r, &p)| json!({ "name": r.name, "team": world.team_names[r.team], "group": world.groups[r.group].name, "position": point(p) }))
        .collect();
    json!({
        "obligation": format!("simulation/{tname}/{}", check.name()),
        "plan": plan.name,
        "team": tname,
        "check": check.name(),
        "seed": report_seed,
        "run": run,
        "rng": "ChaCha8Rng::seed_from_u64(seed), stream = run",
        "step": f.step,
        "time": round(f.step as f64 * world.dt),
        "detail": f.detail,
        "culprits": f.culprits.iter().map(|&i| world.robots[i].name.clone()).collect::<Vec<_>>(),
        "robots": robots,
        "obstacles": f.obstacles.iter().map(|&p| point(p)).collect::<Vec<_>>(),
        "groups": f.phases.iter().enumerate().map(|(g, &ph)| phase_json(world, plan, g, ph)).collect::<Vec<_>>(),
    })
}

fn file_name(team: &str, check: Check) -> String {
    format!("simulation-{team}-{}.json", check.name())
}

fn points(v: &Value) -> Option<Vec<Vec2>> {
    v.as_array()?.iter().map(|p| Some(Vec2::new(p.get(0)?.as_f64()?, p.get(1)?.as_f64()?))).collect()
}

/// Re-checks a counterexample file against the plan: replays its run from
/// its seed and compares (see [`Recheck::Confirmed`]). `Err` for a file that
/// is not a simulation counterexample of this plan.
pub fn recheck_counterexample(plan: &Plan, text: &str) -> Result<Recheck, String> {
    let doc: Value = serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
    let field = |k: &str| doc.get(k).ok_or_else(|| format!("missing field `{k}`"));
    let team_name = field("team")?.as_str().ok_or("`team` is not a string")?;
    let team = plan.teams.iter().position(|t| t.name == team_name).ok_or_else(|| format!("no team `{team_name}` in the plan"))?;
    let check = field("check")?.as_str().and_then(Check::from_name).ok_or("unknown `check`")?;
    let seed = field("seed")?.as_u64().ok_or("`seed` is not an integer")?;
    let run = field("run")?.as_u64().ok_or("`run` is not an integer")? as usize;
    let step = field("step")?.as_u64().ok_or("`step` is not an integer")? as usize;
    let robots: Vec<Vec2> = field("robots")?
        .as_array()
        .ok_or("`robots` is not an array")?
        .iter()
        .map(|r| r.get("position").and_then(|p| Some(Vec2::new(p.get(0)?.as_f64()?, p.get(1)?.as_f64()?))))
        .collect::<Option<Vec<_>>>()
        .ok_or("a robot has no position")?;
    let obstacles = points(field("obstacles")?).ok_or("`obstacles` is not a list of points")?;
    let world = World::new(plan);
    if robots.len() != world.robots.len() || obstacles.len() != world.obstacle_speeds.len() {
        return Ok(Recheck::NotReproduced { reason: "robot or obstacle count differs from the plan".into() });
    }
    let replay = simulate_run(&world, seed, run);
    let Some(f) = replay.teams.get(team).and_then(|t| t.failures[check.index()].as_ref()) else {
        return Ok(Recheck::NotReproduced { reason: "the replayed run does not fail this check".into() });
    };
    if f.step != step {
        return Ok(Recheck::NotReproduced { reason: format!("the replay fails at step {} not {step}", f.step) });
    }
    for (k, (a, b)) in f.robots.iter().zip(&robots).chain(f.obstacles.iter().zip(&obstacles)).enumerate() {
        if !((a - b).norm() <= REPLAY_TOL) {
            return Ok(Recheck::NotReproduced { reason: format!("position {k} differs from the replay by {:.3e} m", (a - b).norm()) });
        }
    }
    let expected = counterexample_json(plan, seed, &world, team, check, run, f);
    if expected.get("groups") != doc.get("groups") {
        return Ok(Recheck::NotReproduced { reason: "group phases differ from the replay".into() });
    }
    // The recorded configuration itself must exhibit a geometric failure.
    let ds = world.params.safety_distance;
    let team_robots: Vec<usize> = (0..robots.len()).filter(|&i| world.robots[i].team == team).collect();
    let shows = match check {
        Check::CollisionFree => team_robots.iter().any(|&i| {
            (0..robots.len()).any(|j| j != i && (robots[i] - robots[j]).norm() < ds - TOL)
                || obstacles.iter().any(|o| (robots[i] - o).norm() < ds - TOL)
        }),
        Check::WallClearance => team_robots.iter().any(|&i| world.wall_distance(robots[i]) < ds - TOL),
        Check::RegionInvariance => team_robots
            .iter()
            .any(|&i| f.phases.get(world.robots[i].group).is_some_and(|&ph| !world.region_ok(world.robots[i].group, ph, robots[i]))),
        Check::QpFeasible | Check::Progress => true,
    };
    if !shows {
        return Ok(Recheck::NotReproduced { reason: "the recorded positions do not exhibit the failure".into() });
    }
    Ok(Recheck::Confirmed)
}

fn opt_round(x: f64) -> Value {
    if x.is_finite() {
        json!(round(x))
    } else {
        Value::Null
    }
}

/// The obligations of `plan.teams[team_index]` from a report, with counterexample files.
pub fn team_obligations(
    plan: &Plan,
    report: &SimulationReport,
    team_index: usize,
    confidence: f64,
) -> (Vec<Obligation>, Vec<(String, String)>) {
    let mut obligations = Vec::new();
    let mut files = Vec::new();
    let world = &report.world;
    let Some(tname) = world.team_names.get(team_index) else { return (obligations, files) };
    let placed: Vec<&RunResult> = report.runs.iter().filter(|r| r.placed).collect();
    let n = placed.len();
    let steps: usize = placed.iter().map(|r| r.steps).sum();
    let qp_solves: usize = placed.iter().map(|r| r.qp_solves).sum();
    let transitions: usize = placed.iter().map(|r| r.teams[team_index].transitions).sum();
    let min_distance = placed.iter().map(|r| r.teams[team_index].min_distance).fold(f64::INFINITY, f64::min);
    let min_wall = placed.iter().map(|r| r.teams[team_index].min_wall_distance).fold(f64::INFINITY, f64::min);
    let horizons: serde_json::Map<String, Value> =
        world.groups.iter().filter(|g| g.team == team_index).map(|g| (g.name.clone(), json!(g.horizon))).collect();
    let (algorithm, solver) = match world.mode {
        ControllerMode::Decentralized => (
            "randomized closed-loop simulation: the groups' LTSs with sync barriers, nominal controller filtered by the decentralized barrier QP (7)-(9) of every robot, explicit Euler with the plan's dt",
            "exact 2-variable QP (active-set enumeration, Farkas certificates)",
        ),
        ControllerMode::Centralized => (
            "randomized closed-loop simulation: the groups' LTSs with sync barriers, nominal controller filtered by the centralized barrier QP (6), explicit Euler with the plan's dt",
            "centralized QP split into independent blocks (exact 2-variable solver for single robots, clarabel for coupled blocks), accepted after a residual re-check",
        ),
    };
    for check in CHECKS {
        let id = format!("simulation/{tname}/{}", check.name());
        let mut method = Method::new(algorithm);
        method.solver = Some(solver.into());
        method.samples = Some(n as u64);
        method.assumptions = vec![
            "runs randomize: initial positions (uniform in the initial states' regions, pairwise >= D_s, >= D_s from walls, discs and virtual walls), nondeterministic successor choices (uniform), per-transition speed factors of the nominal input (uniform in [0.5, 1]), dwell times before departures (0 to 1 s), and dynamic obstacles as cautious random walks at their full speed (they turn rather than come within D_s of a robot)".into(),
            "the bound is on the per-run failure probability over that distribution only; it says nothing about other initial conditions, schedules or obstacle behaviour".into(),
            "all teams run together; robots of other teams are other robots, with (7) split by each robot's own team max_speed".into(),
            format!("a run lasts until every group completed its horizon of transitions (its state count) or {} steps", world.max_steps),
            "stalled robots perturb their nominal input tangentially (consistent perturbation); the roadmap is not used".into(),
            "arrival: every robot inside the target region, >= D_s from every other region's edges, and near the goal or nearly stopped".into(),
        ];
        let failing: Vec<&RunResult> = placed.iter().copied().filter(|r| r.teams[team_index].failures[check.index()].is_some()).collect();
        let failures = failing.len();
        let mut evidence = json!({
            "runs": n,
            "unplaced_runs": report.runs.len() - n,
            "failures": failures,
            "confidence": confidence,
            "upper_bound": round(clopper_pearson_upper(failures as u64, n as u64, confidence)),
            "steps_simulated": steps,
            "qp_solves": qp_solves,
            "transitions_completed": transitions,
            "horizon_transitions": horizons,
            "max_steps": world.max_steps,
            "dt": world.dt,
            "min_distance": opt_round(min_distance),
            "min_wall_distance": opt_round(min_wall),
        });
        let mut verdict = Verdict::Statistical;
        let mut reason = None;
        let mut obligation_files = Vec::new();
        if n == 0 {
            verdict = Verdict::Inconclusive;
            reason = Some("no run could place its robots".to_string());
        } else if let Some(first) = failing.first() {
            let f = first.teams[team_index].failures[check.index()].as_ref().expect("filtered on failure");
            let doc = counterexample_json(plan, report.seed, world, team_index, check, first.run, f);
            let mut text = serde_json::to_string_pretty(&doc).unwrap_or_default();
            text.push('\n');
            let name = file_name(tname, check);
            let replayed = recheck_counterexample(plan, &text);
            evidence["counterexample"] = json!({ "run": first.run, "step": f.step, "detail": f.detail, "file": name });
            match replayed {
                Ok(Recheck::Confirmed) if check == Check::Progress => {
                    // A stall in a finite simulation is not a proof that the robots never
                    // move again (other groups, obstacles or the perturbation may free
                    // them), nor is a missed horizon: a finding, not a refutation.
                    verdict = Verdict::Inconclusive;
                    reason = Some(format!(
                        "{failures} of {n} runs did not complete their transitions (first: run {}, {}); a possible continuous-level deadlock (section 3.4), see the counterexample",
                        first.run, f.detail
                    ));
                    evidence["replayed"] = json!(true);
                }
                Ok(Recheck::Confirmed) => {
                    verdict = Verdict::Refuted;
                    evidence["replayed"] = json!(true);
                }
                Ok(Recheck::NotReproduced { reason: why }) | Err(why) => {
                    verdict = Verdict::Inconclusive;
                    reason = Some(format!("a run failed but its replay did not confirm it: {why}"));
                    evidence["replayed"] = json!(false);
                }
            }
            obligation_files.push(name.clone());
            files.push((name, text));
        }
        obligations.push(Obligation {
            id,
            family: "simulation".into(),
            claim: claim(check, tname),
            verdict,
            reason,
            method,
            evidence,
            files: obligation_files,
            plan_path: Some(format!("teams[{team_index}]")),
        });
    }
    (obligations, files)
}

/// The `simulation/<team>/<check>` obligations of `plan.teams[team_index]`
/// from `runs` randomized runs with `seed` (see the module comment), and the
/// counterexample files as `(file name, JSON)`.
pub fn simulation_obligations(
    plan: &Plan,
    team_index: usize,
    seed: u64,
    runs: usize,
    confidence: f64,
) -> (Vec<Obligation>, Vec<(String, String)>) {
    if team_index >= plan.teams.len() {
        return (Vec::new(), Vec::new());
    }
    let report = simulate(plan, seed, runs);
    team_obligations(plan, &report, team_index, confidence)
}
