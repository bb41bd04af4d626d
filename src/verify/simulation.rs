//! The `simulation/<team>/<check>` obligations from a batch of closed-loop
//! runs (`simulation::simulate`): per check, `refuted` with the first failing
//! run as a counterexample file (confirmed by replaying that run from its
//! seed), else `statistical` with the exact Clopper-Pearson upper bound
//! (Clopper and Pearson, Biometrika 26, 1934; `barrier::clopper_pearson_upper`)
//! on the per-run failure probability. A stall (`progress`) is a finding of a
//! finite run, never a refutation: inconclusive. Each counterexample's run,
//! and the run with the team's closest approach, is drawn (`draw_runs`).

use std::collections::BTreeMap;

use rayon::prelude::*;

use super::family::{counterexample_path, Context, Draws, Output};
use super::shard;
use crate::barrier::clopper_pearson_upper;
use crate::cert::evidence::{
    BarrierTally, Blocker as WireBlocker, BlockingRow, Bound, Evidence, SimulationEvidence, SimulationFailure, StallRecord, StallTally,
    TraceFormulaTally, TraceMoment,
};
use crate::cert::model::{point, round, Method, Obligation, ObligationId, OutputFile, Status, StopKind, StopReason};
use crate::cert::shard::SimulationRecord;
use crate::limits::Limit;
use crate::plan::{ControllerMode, Plan, SpeedNorm};
use crate::simulation::stall::{Blocker, Stall};
use crate::simulation::{
    counterexample, replay_counterexamples, simulate_run_traced, ReplayOutcome, RunResult, SimulationCheck, SimulationReport, TeamRun,
    World,
};

fn file_name(team: &str, check: SimulationCheck) -> String {
    format!("simulation-{team}-{}.json", check.name())
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then(|| round(x))
}

fn claim(check: SimulationCheck, team: &str) -> String {
    match check {
        SimulationCheck::CollisionFree => format!("in closed-loop runs, no robot of team {team} comes closer than D_s to another robot or a dynamic obstacle"),
        SimulationCheck::WallClearance => format!("in closed-loop runs, every robot of team {team} stays at least D_s from every wall, boundary edge and disc"),
        SimulationCheck::RegionInvariance => format!(
            "in closed-loop runs, every robot of team {team} stays in region(q) while its group is AT q and in region(q) or region(q') while MOVING q -> q'"
        ),
        SimulationCheck::QpFeasible => format!("in closed-loop runs, every barrier QP of team {team}'s robots has a solution at every control period"),
        SimulationCheck::Progress => format!("in closed-loop runs, every group of team {team} completes its horizon of transitions (no continuous deadlock)"),
        SimulationCheck::Formulas => format!(
            "in closed-loop runs, the discrete trace of team {team} (its global state after every departure and arrival) is an execution of the composition, and no prefix of it violates the team's swarm conjuncts or robot formulas (no prefix after which no continuation could satisfy one)"
        ),
        SimulationCheck::Barriers => format!(
            "in closed-loop runs, every barrier round a group of team {team} entered is completed (every participant arrives and all are released), unless the team completed its horizon while the round was filling"
        ),
    }
}

/// The simulation family: one batch of closed-loop runs of every team
/// together (all of them, a shard's range, or the shards' runs merged) and
/// every team's obligations from it.
pub fn run(cx: &Context<'_>) -> Output {
    let (plan, opts) = (cx.plan, cx.opts);
    let mut out = Output::default();
    let report = match cx.draws {
        Draws::Given(g) => SimulationReport { seed: opts.seed, world: World::new(plan), runs: g.runs.clone() },
        Draws::Shard(sh) => {
            let r = sh.range(opts.simulation_runs as u64);
            let report = crate::simulation::simulate_range(plan, opts.seed, r.start as usize..r.end as usize, cx.budget);
            let runs = report.runs.iter().map(shard::run_record).collect();
            out.simulation = Some(SimulationRecord { first: r.start, end: r.end, runs });
            report
        }
        Draws::All => crate::simulation::simulate(plan, opts.seed, opts.simulation_runs, cx.budget),
    };
    // The teams side by side (each replays and draws runs of its own), taken in team order.
    let teams: Vec<(Vec<Obligation>, Vec<OutputFile>)> = (0..plan.teams.len())
        .into_par_iter()
        .map(|ti| team_obligations(plan, &report, ti, opts.confidence, opts.policy.max_simulation_bound))
        .collect();
    for (obligations, files) in teams {
        out.obligations.extend(obligations);
        out.files.extend(files);
    }
    out
}

/// One team's view of a batch of runs, counted once for its checks.
struct Batch<'r> {
    report: &'r SimulationReport,
    team: usize,
    /// Every run that placed its robots (a limit may have cut some short).
    placed_any: Vec<&'r RunResult>,
    /// The placed runs no limit cut short: the trials. Runs a limit cut
    /// short count as trials only for their failures.
    placed: Vec<&'r RunResult>,
    /// The limit that cut a run short, if one did.
    cut: Option<Limit>,
}

impl<'r> Batch<'r> {
    fn of(report: &'r SimulationReport, team: usize) -> Batch<'r> {
        let placed_any: Vec<&RunResult> = report.runs.iter().filter(|r| r.placed).collect();
        let placed = placed_any.iter().copied().filter(|r| r.cut.is_none()).collect();
        Batch { report, team, placed_any, placed, cut: report.runs.iter().find_map(|r| r.cut) }
    }

    fn trials(&self) -> usize {
        self.placed.len()
    }

    /// The failing run of `check` its obligation shows (of `failing`, the
    /// runs that failed it): the first with a certain failure, else the
    /// first with a doubtful one.
    fn shown(&self, check: SimulationCheck, failing: &[&'r RunResult]) -> Option<&'r RunResult> {
        let certain = |r: &&&RunResult| r.teams[self.team].failures[check.index()].as_ref().is_some_and(|f| f.doubt.is_none());
        failing.iter().find(certain).or(failing.first()).copied()
    }

    /// The runs that failed `check` (cut short or not).
    fn failing(&self, check: SimulationCheck) -> Vec<&'r RunResult> {
        self.placed_any.iter().copied().filter(|r| r.teams[self.team].failures[check.index()].is_some()).collect()
    }

    /// The evidence of `check`, without its counterexample.
    fn evidence(&self, check: SimulationCheck, failing: &[&RunResult], confidence: f64) -> SimulationEvidence {
        let (world, team, placed) = (&self.report.world, self.team, &self.placed);
        let n = placed.len() as u64;
        let failures = failing.iter().filter(|r| r.cut.is_none()).count() as u64;
        let min = |d: fn(&TeamRun) -> f64| placed.iter().map(|r| d(&r.teams[team])).fold(f64::INFINITY, f64::min);
        SimulationEvidence {
            runs: n,
            unplaced_runs: (self.report.runs.len() - self.placed_any.len()) as u64,
            bound: Bound {
                trials: n,
                failures,
                confidence: round(confidence),
                upper_bound: round(clopper_pearson_upper(failures, n, confidence)),
            },
            steps_simulated: placed.iter().map(|r| r.steps).sum::<usize>() as u64,
            qp_solves: placed.iter().map(|r| r.qp_solves).sum::<usize>() as u64,
            transitions_completed: placed.iter().map(|r| r.teams[team].transitions).sum::<usize>() as u64,
            horizon_transitions: world
                .roster
                .team(team)
                .groups
                .clone()
                .map(|g| (world.roster.group(g).name.clone(), world.groups[g].horizon as u64))
                .collect(),
            max_steps: world.max_steps as u64,
            dt: world.compiled.dt,
            min_distance: finite(min(|t| t.min_distance)),
            min_wall_distance: finite(min(|t| t.min_wall_distance)),
            counterexample: None,
            formulas: if check == SimulationCheck::Formulas { formula_tallies(world, team, &self.placed_any) } else { Vec::new() },
            barriers: if check == SimulationCheck::Barriers { barrier_tallies(world, team, placed) } else { Vec::new() },
            stalls: if check == SimulationCheck::Progress { stall_tallies(world, team, failing) } else { Vec::new() },
        }
    }
}

/// The method every check of the team shares: the algorithm, the solver and
/// what the runs randomize and assume.
fn shared_method(world: &World, trials: usize) -> Method {
    let (algorithm, solver) = match world.compiled.mode {
        ControllerMode::Decentralized => (
            "randomized closed-loop simulation: the groups' LTSs with sync barriers, nominal controller filtered by the decentralized barrier QP (7)-(9) of every robot, explicit Euler with the plan's dt",
            "exact 2-variable QP (active-set enumeration, Farkas certificates)",
        ),
        ControllerMode::Centralized => (
            "randomized closed-loop simulation: the groups' LTSs with sync barriers, nominal controller filtered by the centralized barrier QP (6), explicit Euler with the plan's dt",
            "centralized QP split into independent blocks (exact 2-variable solver for single robots, a dual active-set method with a KKT re-check for coupled blocks, clarabel when it gives no checked answer), undivided with clarabel when the blocks fail, accepted after a residual re-check; infeasible only with a verifying Farkas certificate",
        ),
    };
    let mut method = Method::new(algorithm);
    method.solver = Some(solver.into());
    method.samples = Some(trials as u64);
    method.assumptions = vec![
        "runs randomize: initial positions (uniform in the initial states' regions, pairwise >= D_s, >= D_s from walls, discs and virtual walls), nondeterministic successor choices (uniform), per-transition speed factors of the nominal input (uniform in [0.5, 1]), dwell times before departures (0 to 1 s), and where each pursuing or random dynamic obstacle starts (uniform in its area, >= 2 D_s from every robot)".into(),
        "the bound is on the per-run failure probability over that distribution only; it says nothing about other initial conditions, schedules or obstacle behaviour".into(),
        "all teams run together; robots of other teams are other robots, with (7) split by each robot's own team max_speed".into(),
        format!("a run lasts until every group completed its horizon of transitions ({} times its state count: every loop gone round at least {} times) or {} steps", crate::simulation::closed_loop::LOOPS, crate::simulation::closed_loop::LOOPS, world.max_steps),
        format!(
            "{}; {}",
            if world.perturb {
                "stalled robots perturb their nominal input tangentially (controller.deadlock_resolution `perturbation`, the consistent perturbation of [27]: it changes only the nominal input, so the barrier proofs hold with it)"
            } else {
                "stalled robots keep their nominal input (controller.deadlock_resolution `none`)"
            },
            if world.routes.is_some() {
                "a robot whose straight way to its goal crosses a wall, a disc or a region edge it may not cross follows the shortest roadmap path (section 3.4)"
            } else {
                "the plan has no roadmap"
            }
        ),
        "arrival: every robot inside the target region, >= D_s from every other region's edges, and near the goal or nearly stopped".into(),
        crate::barrier::controller::fallback_text(world.compiled.fallback, world.compiled.mode).into(),
    ];
    for o in &world.compiled.obstacles {
        let norm = match o.norm {
            SpeedNorm::L2 => "l2",
            SpeedNorm::Linf => "linf",
        };
        method.assumptions.push(format!(
            "dynamic obstacle {} (beta {} m/s, {norm}): {}; {}; walls do not stop it",
            o.name,
            o.max_speed,
            o.motion.describe(),
            o.area_text
        ));
    }
    method
}

/// What `check`'s verdict adds to the shared assumptions.
fn check_assumption(check: SimulationCheck) -> Option<String> {
    match check {
        SimulationCheck::Formulas => Some(format!(
            "the discrete trace has one global state per departure or arrival (simultaneous ones in group order); verdicts are three-valued on the finite trace (exact monitors of the formula and its negation); a conjunct still open at the end is witnessed when it holds on a cycle the run went round (the longest one, or the last one closed), repeated forever; liveness is never refuted by a finite run; traces longer than {} events are not searched for witnesses",
            crate::simulation::judge::MAX_WITNESS_EVENTS
        )),
        SimulationCheck::Barriers => Some(
            "a round still filling when the team completed its horizon is not a failure; an open round at the end of a run that did not complete is a finding of a finite run (inconclusive), never a refutation".into(),
        ),
        _ => None,
    }
}

/// The obligations of `plan.teams[team_index]` from a report, with their
/// counterexample files and drawings under `counterexamples/<plan>/`.
pub fn team_obligations(
    plan: &Plan,
    report: &SimulationReport,
    team_index: usize,
    confidence: f64,
    max_bound: f64,
) -> (Vec<Obligation>, Vec<OutputFile>) {
    let mut obligations = Vec::new();
    let mut files = Vec::new();
    let Some(tname) = report.world.roster.teams().get(team_index).map(|t| &t.name) else { return (obligations, files) };
    let batch = Batch::of(report, team_index);
    let shared = shared_method(&report.world, batch.trials());
    // Each check's failure shown, as its counterexample file, and the files'
    // replays, all of them together (one replay per run).
    let failing: Vec<Vec<&RunResult>> = SimulationCheck::ALL.iter().map(|&check| batch.failing(check)).collect();
    let shown: Vec<Option<(&RunResult, String)>> = SimulationCheck::ALL
        .iter()
        .zip(&failing)
        .map(|(&check, failing)| batch.shown(check, failing).map(|first| (first, failure_text(plan, &batch, check, first))))
        .collect();
    let texts: Vec<&str> = shown.iter().flatten().map(|(_, text)| text.as_str()).collect();
    // The counterexamples' replays and the drawn runs' re-simulations side by side.
    let worst = worst_run(&batch.placed, team_index);
    let drawn = drawn_runs(report, worst, &shown);
    let (replays, pictures) = rayon::join(|| replay_counterexamples(plan, &texts), || draw_runs(plan, report, team_index, worst, &drawn));
    let mut replays = replays.into_iter();
    for ((&check, shown), failing) in SimulationCheck::ALL.iter().zip(shown).zip(failing) {
        let mut method = shared.clone();
        method.assumptions.extend(check_assumption(check));
        let mut evidence = batch.evidence(check, &failing, confidence);
        let mut status = Status::Statistical { max_bound };
        let mut obligation_files = Vec::new();
        if let Some((first, text)) = shown {
            let replayed = replays.next().expect("one replay per file");
            let shown = show_failure(plan, &batch, check, first, text, replayed, &evidence);
            status = shown.status;
            evidence.counterexample = Some(shown.record);
            obligation_files.extend(shown.files.iter().map(|f| f.path.clone()));
            files.extend(shown.files);
        } else if let Some(limit) = batch.cut {
            let stopped = batch.placed_any.len() - batch.trials();
            status = Status::Inconclusive(StopReason::new(
                StopKind::Limit,
                format!("{limit}: {stopped} of the {} runs were stopped before their end", report.runs.len()),
            ));
        } else if batch.trials() == 0 {
            status = Status::Inconclusive(StopReason::new(StopKind::NoSamples, "no run could place its robots"));
        }
        if check == SimulationCheck::Formulas {
            status = judged_formulas(&batch, &evidence, status);
        }
        obligations.push(
            Obligation::new(ObligationId::simulation(tname, check), claim(check, tname), status, method, Evidence::Simulation(evidence))
                .with_files(obligation_files)
                .with_plan_path(format!("teams[{team_index}]")),
        );
    }
    list_drawings(drawn, pictures, &mut obligations, &mut files);
    (obligations, files)
}

/// The drawings of the `drawn` runs ([`draw_runs`]) into `files`, each
/// named in the files of the obligations that show the run.
fn list_drawings(
    drawn: Vec<(usize, Vec<usize>)>,
    pictures: Vec<Vec<OutputFile>>,
    obligations: &mut [Obligation],
    files: &mut Vec<OutputFile>,
) {
    for ((_, users), pictures) in drawn.into_iter().zip(pictures) {
        let names: Vec<String> = pictures.iter().map(|f| f.path.clone()).collect();
        files.extend(pictures);
        for k in users {
            if let Some(o) = obligations.get_mut(k) {
                for name in &names {
                    if !o.files.contains(name) {
                        o.files.push(name.clone());
                    }
                }
            }
        }
    }
}

/// A failing run shown: the status it gives, its record in the evidence,
/// and its files (the counterexample, and the stall's picture).
struct Shown {
    status: Status,
    record: SimulationFailure,
    files: Vec<OutputFile>,
}

/// `first`'s failure of `check` as the text of its counterexample file.
fn failure_text(plan: &Plan, batch: &Batch<'_>, check: SimulationCheck, first: &RunResult) -> String {
    let (report, team) = (batch.report, batch.team);
    let f = first.teams[team].failures[check.index()].as_ref().expect("filtered on failure");
    let doc = counterexample(plan, report.seed, &report.world, team, check, first.run, f);
    let mut text = serde_json::to_string_pretty(&doc).expect("wire types always serialize");
    text.push('\n');
    text
}

/// Writes `first`'s failure of `check` as a counterexample (its file's
/// `text`) and says what it establishes, given the file's replay from its
/// seed: a refutation only when the replay confirms it and the check can
/// be refuted by a finite run.
fn show_failure(
    plan: &Plan,
    batch: &Batch<'_>,
    check: SimulationCheck,
    first: &RunResult,
    text: String,
    replayed: Result<ReplayOutcome, String>,
    evidence: &SimulationEvidence,
) -> Shown {
    let (report, team) = (batch.report, batch.team);
    let world = &report.world;
    let tname = &world.roster.team(team).name;
    let f = first.teams[team].failures[check.index()].as_ref().expect("filtered on failure");
    let name = file_name(tname, check);
    let confirmed = matches!(replayed, Ok(ReplayOutcome::Confirmed));
    let failures = evidence.bound.failures;
    let n = evidence.runs;
    let status = match replayed {
        // Numerical doubt is never a refutation: no certificate says the QP has no solution.
        _ if f.doubt.is_some() => Status::Inconclusive(StopReason::new(
            StopKind::NumericalDoubt,
            format!(
                "run {} step {}: {} (the robot applied zero input); without an infeasibility certificate this is not a refutation",
                first.run,
                f.step,
                f.doubt.as_deref().unwrap_or_default()
            ),
        )),
        Ok(ReplayOutcome::Confirmed) if check == SimulationCheck::Barriers => Status::Inconclusive(StopReason::new(
            StopKind::Finding,
            format!(
                "{failures} of {n} runs ended with a barrier round not completed (first: run {}, {}); see `progress` for why the run did not complete",
                first.run, f.detail
            ),
        )),
        // A stall in a finite simulation is not a proof that the robots never
        // move again (other groups, obstacles or the perturbation may free
        // them), nor is a missed horizon: a finding, not a refutation.
        Ok(ReplayOutcome::Confirmed) if check == SimulationCheck::Progress => Status::Inconclusive(StopReason::new(
            StopKind::Finding,
            format!(
                "{failures} of {n} runs did not complete their transitions (first: run {}, {}); {}, see the counterexample",
                first.run,
                f.detail,
                stall_summary(&evidence.stalls, failures as usize)
            ),
        )),
        Ok(ReplayOutcome::Confirmed) => Status::Refuted,
        Ok(ReplayOutcome::NotReproduced { reason: why }) | Err(why) => {
            Status::Inconclusive(StopReason::new(StopKind::NotReproduced, format!("a run failed but its replay did not confirm it: {why}")))
        }
    };
    let record = SimulationFailure {
        run: first.run as u64,
        step: f.step as u64,
        detail: f.detail.clone(),
        file: name.clone(),
        replayed: confirmed,
        stall: f.stall.as_ref().map(|st| stall_record(world, st)),
    };
    let mut files = vec![OutputFile { path: counterexample_path(&plan.name, &name), contents: text }];
    let title = format!("{}: team {tname}'s robots when run {} was given up at step {}", plan.name, first.run, f.step);
    if let Some(svg) = crate::simulation::trace::stall_picture(world, plan, f, &title) {
        let picture = format!("simulation-{tname}-{}-stall.svg", check.name());
        files.push(OutputFile { path: counterexample_path(&plan.name, &picture), contents: svg });
    }
    Shown { status, record, files }
}

/// `formulas` is inconclusive when a run's trace is not an execution of the
/// composition (whatever it showed), or, unless refuted, when a formula could not be judged.
fn judged_formulas(batch: &Batch<'_>, evidence: &SimulationEvidence, status: Status) -> Status {
    let illegal = batch.placed_any.iter().find_map(|r| r.teams[batch.team].illegal.as_ref().map(|w| (r.run, w)));
    let unjudged = evidence.formulas.iter().find_map(|t| t.not_judged.as_ref().map(|w| format!("{} `{}`: {w}", t.name, t.formula)));
    if let Some((run, why)) = illegal {
        Status::Inconclusive(StopReason::new(
            StopKind::NotReproduced,
            format!("the discrete trace of run {run} is not an execution of the composition ({why}): the simulation and the composition disagree"),
        ))
    } else if let Some(why) = unjudged.filter(|_| status != Status::Refuted) {
        Status::Inconclusive(StopReason::new(StopKind::NotStated, format!("not every formula could be judged: {why}")))
    } else {
        status
    }
}

/// A stall in the certificate's words: names for indices.
pub fn stall_record(world: &crate::simulation::World, st: &Stall) -> StallRecord {
    let cp = &world.compiled;
    let robot = |i: usize| world.roster.robot(i).name.clone();
    StallRecord {
        class: st.class,
        robots: st.robots.iter().map(|&i| robot(i)).collect(),
        groups: st.groups.iter().map(|&g| world.roster.group(g).name.clone()).collect(),
        regions: st.regions.iter().map(|&r| cp.region_names[r].clone()).collect(),
        doorway: st.doorway.map(|d| [point(d.a), point(d.b)]),
        rows: st
            .rows
            .iter()
            .map(|b| BlockingRow {
                robot: robot(b.robot),
                by: match b.by {
                    Blocker::Robot(j) => WireBlocker::Robot(robot(j)),
                    Blocker::Obstacle(j) => WireBlocker::Obstacle(cp.obstacles[j].name.clone()),
                    Blocker::Wall(k) => WireBlocker::Wall([point(cp.walls[k].a), point(cp.walls[k].b)]),
                    Blocker::Disc(k) => WireBlocker::Disc(point(cp.discs[k].center)),
                    Blocker::RegionEdge => WireBlocker::RegionEdge,
                },
                distance: round(b.distance),
            })
            .collect(),
    }
}

/// The stall classes in words, for the `progress` reason.
fn stall_summary(tallies: &[StallTally], failing: usize) -> String {
    if tallies.is_empty() {
        return "a possible continuous-level deadlock (section 3.4)".into();
    }
    let parts: Vec<String> = tallies
        .iter()
        .map(|t| {
            let name = crate::simulation::stall::class_name(t.class);
            let place = if t.regions.is_empty() { String::new() } else { format!(" in {}", t.regions.join("/")) };
            if t.recurrent && t.robots.is_empty() {
                format!("{name}{place} in every failing run, no robot held by a barrier row")
            } else if t.recurrent {
                format!("{name}{place} in every failing run, robots {} each time", t.robots.join(", "))
            } else {
                let who = if t.robots.is_empty() {
                    "no robot held by a barrier row".to_string()
                } else {
                    format!("robots {}", t.robots.join(", "))
                };
                format!("{name}{place} in {} of {failing} (first run {}: {who})", t.runs, t.first_run)
            }
        })
        .collect();
    format!("stalled: {}", parts.join("; "))
}

/// The failing runs' stalls by class (class order): how many, the first,
/// and whether every failing run stalled in that class with the same robots.
fn stall_tallies(world: &crate::simulation::World, team: usize, failing: &[&RunResult]) -> Vec<StallTally> {
    let stalls: Vec<(usize, &Stall)> = failing
        .iter()
        .filter_map(|r| {
            r.teams[team].failures[SimulationCheck::Progress.index()].as_ref().and_then(|f| f.stall.as_ref()).map(|s| (r.run, s))
        })
        .collect();
    let mut by_class: BTreeMap<crate::cert::evidence::StallKind, Vec<(usize, &Stall)>> = BTreeMap::new();
    for &(run, st) in &stalls {
        by_class.entry(st.class).or_default().push((run, st));
    }
    by_class
        .into_values()
        .map(|v| {
            let (first_run, first) = v[0];
            let record = stall_record(world, first);
            StallTally {
                class: first.class,
                runs: v.len() as u64,
                first_run: first_run as u64,
                recurrent: v.len() == failing.len() && v.iter().all(|(_, s)| s.robots == first.robots),
                robots: record.robots,
                regions: record.regions,
            }
        })
        .collect()
}

/// Per formula of the team: how many runs violated, satisfied, witnessed it
/// or left it open (runs cut by a limit count only when they violated it).
fn formula_tallies(world: &crate::simulation::World, team: usize, runs: &[&RunResult]) -> Vec<TraceFormulaTally> {
    use crate::simulation::FormulaOutcome as O;
    world.judged[team]
        .formulas
        .iter()
        .enumerate()
        .map(|(k, f)| {
            let mut t = TraceFormulaTally {
                name: f.name.clone(),
                formula: f.text.clone(),
                violated: 0,
                satisfied: 0,
                witnessed: 0,
                open: 0,
                first_violation: None,
                not_judged: f.monitor.as_ref().err().cloned(),
            };
            for r in runs {
                let outcome = r.teams[team].formulas.get(k).copied().unwrap_or(O::NotJudged);
                if r.cut.is_some() && !matches!(outcome, O::Violated { .. }) {
                    continue;
                }
                match outcome {
                    O::Violated { step, .. } => {
                        t.violated += 1;
                        if t.first_violation.is_none() {
                            t.first_violation =
                                Some(TraceMoment { run: r.run as u64, step: step as u64, time: round(step as f64 * world.compiled.dt) });
                        }
                    }
                    O::Satisfied { .. } => t.satisfied += 1,
                    O::Witnessed { .. } => t.witnessed += 1,
                    O::Open | O::NotJudged => t.open += 1,
                }
            }
            t
        })
        .collect()
}

/// Per sync label of the team: rounds completed and longest wait over the complete runs.
fn barrier_tallies(world: &crate::simulation::World, team: usize, runs: &[&RunResult]) -> Vec<BarrierTally> {
    let labels = &world.judged[team].team.sync_labels;
    labels
        .iter()
        .enumerate()
        .map(|(l, label)| {
            let stats: Vec<crate::simulation::BarrierStats> =
                runs.iter().map(|r| r.teams[team].barriers.get(l).copied().unwrap_or_default()).collect();
            BarrierTally {
                label: label.clone(),
                participants: world.roster.team_participants(team)[l].iter().map(|&g| world.roster.group(g).name.clone()).collect(),
                rounds: stats.iter().map(|s| s.rounds as u64).sum(),
                runs_without_round: stats.iter().filter(|s| s.rounds == 0).count() as u64,
                longest_wait: round(stats.iter().map(|s| s.longest_wait).max().unwrap_or(0) as f64 * world.compiled.dt),
            }
        })
        .collect()
}

/// The runs a reader should see, with the obligations (by index, one per
/// check in `SimulationCheck::ALL` order) that list their drawings: the run
/// of each check's counterexample (`shown`), and for `collision-free` also
/// `worst`, the run with the team's closest approach; in run order, without
/// the runs a limit cut short (they cannot be re-simulated as they were).
fn drawn_runs(report: &SimulationReport, worst: Option<usize>, shown: &[Option<(&RunResult, String)>]) -> Vec<(usize, Vec<usize>)> {
    let mut drawn: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    if let Some(w) = worst {
        drawn.entry(w).or_default().push(SimulationCheck::CollisionFree.index());
    }
    for (k, first) in shown.iter().enumerate() {
        if let Some((first, _)) = first {
            drawn.entry(first.run).or_default().push(k);
        }
    }
    drawn.retain(|run, _| report.runs.iter().find(|r| r.run == *run).is_some_and(|r| r.cut.is_none()));
    drawn.into_iter().collect()
}

/// The placed run with the team's closest approach (the first among equals), when finite.
fn worst_run(placed: &[&RunResult], team_index: usize) -> Option<usize> {
    let worst =
        placed.iter().min_by(|a, b| a.teams[team_index].min_distance.total_cmp(&b.teams[team_index].min_distance).then(a.run.cmp(&b.run)));
    worst.filter(|w| w.teams[team_index].min_distance.is_finite()).map(|w| w.run)
}

/// The drawings of the `drawn` runs ([`drawn_runs`]), each re-simulated from
/// its seed with its trajectory recorded, in parallel and kept in run
/// order: the paths, and for `worst` (the run with the closest approach)
/// and for a `barriers` finding also the barrier moments. The drawings are
/// files beside the counterexamples, listed by the obligations.
fn draw_runs(
    plan: &Plan,
    report: &SimulationReport,
    team_index: usize,
    worst: Option<usize>,
    drawn: &[(usize, Vec<usize>)],
) -> Vec<Vec<OutputFile>> {
    let world = &report.world;
    let tname = &plan.teams[team_index].name;
    drawn
        .par_iter()
        .map(|(run, users)| {
            let run = *run;
            let (_, trace) = simulate_run_traced(world, report.seed, run, &crate::limits::Budget::unlimited());
            let title = format!("{}: simulation run {run} (seed {})", plan.name, report.seed);
            let name = counterexample_path(&plan.name, &format!("simulation-{tname}-run-{run}.svg"));
            let mut pictures = vec![OutputFile { path: name, contents: crate::simulation::trace::svg(world, plan, &trace, &title) }];
            // The barrier moments of the run: for the run with the closest approach, and for a `barriers` finding.
            let strip = Some(run) == worst || users.contains(&SimulationCheck::Barriers.index());
            if let Some(svg) = strip.then(|| crate::simulation::trace::barrier_strip(world, plan, &trace, team_index, &title)).flatten() {
                let strip_name = counterexample_path(&plan.name, &format!("simulation-{tname}-run-{run}-barriers.svg"));
                pictures.push(OutputFile { path: strip_name, contents: svg });
            }
            pictures
        })
        .collect()
}
