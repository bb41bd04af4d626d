//! One randomized closed-loop execution of a plan, from its start to its
//! results: every group of every team follows its symbolic controller (LTS)
//! while its robots drive with the nominal controller of section 3.2 of
//! docs/reference.md, filtered by the plan's safety-barrier QP (section
//! 3.3), integrated by explicit Euler `p += u dt` with the plan's `dt`.
//! Execution semantics are those of docs/plan-format.md (asynchronous
//! groups, sync barriers on arrival).
//!
//! What a run randomizes (all from one `ChaCha8Rng` per run, `run_rng`):
//! the initial positions (uniform, rejection-sampled, pairwise `>= D_s`,
//! `>= D_s` from walls, discs and the virtual walls of the initial state;
//! `placement`), every nondeterministic successor choice (uniform), a speed
//! factor per group and transition (uniform in `[0.5, 1]`, scaling the
//! nominal input), a dwell of 0 to 1 s before each departure (`lts`), and
//! where the dynamic obstacles start (`obstacles`); with faults, estimate
//! errors or unicycles also their directions, errors and headings.
//!
//! This module is the run's driver: it places the robots, starts the run
//! (`Run::start`) and calls the phases of each control period in a fixed
//! order, the order the random numbers are drawn in: departures (`lts`),
//! the nominal inputs, the barrier controller and the Euler step
//! (`motion`), the state checks (`checks`), the trace's rows (`trace`),
//! arrivals (`lts`) and progress (`progress`), until every team is done or
//! failed, the horizon ends or the budget's deadline passes; it then
//! judges what is left open at the end (`progress`) and takes the judges'
//! verdicts on the discrete traces. The run's state is `run::Run`, its
//! world `world::World`, its results `outcome`.
//!
//! Edge: pure computation on the typed plan; rendering is in `obligations`.

use rand_chacha::ChaCha8Rng;

use super::lts::initial_states;
use super::obstacles::place_obstacles;
use super::outcome::{empty_result, RunResult};
use super::placement::place_robots;
use super::run::Run;
use super::trace::Trace;
use super::world::World;
use crate::geom::Vec2;
use crate::limits::Budget;

/// The paths callers name the fault type, the horizon factor and the run's
/// RNG by.
pub use super::faults::Fault;
pub use super::placement::run_rng;
pub use super::world::LOOPS;

/// The run's deadline is looked at every this many steps.
const CLOCK_STEPS: usize = 64;

/// Simulates run `run` of the plan with `seed`; deterministic in `(seed, run)`.
pub fn simulate_run(world: &World, seed: u64, run: usize, budget: &Budget) -> RunResult {
    run_with(world, seed, run, budget, None)
}

/// As [`simulate_run`], also recording the run's trajectory (same run, same results).
pub fn simulate_run_traced(world: &World, seed: u64, run: usize, budget: &Budget) -> (RunResult, Trace) {
    let mut trace = Trace::default();
    let result = run_with(world, seed, run, budget, Some(&mut trace));
    (result, trace)
}

/// As [`simulate_run`], but stopped after the first control period at whose
/// end `done` holds of the results so far. What was recorded by then is what
/// the whole run records (the same periods, the same random numbers); only
/// what the run would have recorded later is missing, so `done` should hold
/// only of results nothing later changes, such as certain failures (a run
/// keeps its first certain failure of each check).
pub fn simulate_run_until(world: &World, seed: u64, run: usize, budget: &Budget, done: &dyn Fn(&RunResult) -> bool) -> RunResult {
    run_periods(world, seed, run, budget, None, done)
}

/// The run, period by period, recording its rows into `trace` when given.
fn run_with(world: &World, seed: u64, run: usize, budget: &Budget, trace: Option<&mut Trace>) -> RunResult {
    run_periods(world, seed, run, budget, trace, &|_| false)
}

/// The run's periods until its end (the results judged at the end) or
/// until `stop` holds (the results so far, not judged).
fn run_periods(
    world: &World,
    seed: u64,
    run: usize,
    budget: &Budget,
    mut trace: Option<&mut Trace>,
    stop: &dyn Fn(&RunResult) -> bool,
) -> RunResult {
    let mut rng = run_rng(seed, run);
    let mut out = empty_result(world, run);
    let Some(pos) = place_robots(world, &mut rng) else { return out };
    out.placed = true;
    let mut r = Run::start(world, rng, pos, out);
    if let Some(t) = trace.as_deref_mut() {
        r.trace_rows(0, &r.obstacles.iter().map(|o| o.p).collect::<Vec<_>>(), t);
    }
    let mut frames = Vec::with_capacity(world.num_robots());
    for step in 1..=world.max_steps {
        if step % CLOCK_STEPS == 1 {
            if let Err(limit) = budget.check_time() {
                r.out.cut = Some(limit);
                break;
            }
        }
        r.depart();
        r.frames_into(&mut frames);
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
        if stop(&r.out) {
            return r.out;
        }
    }
    if let Some(t) = trace {
        t.releases = std::mem::take(&mut r.releases);
    }
    r.finish()
}

impl<'w> Run<'w> {
    /// Places the obstacles (away from the robots), starts every group at its
    /// initial state (an initial dotted state counts as an arrival) with the
    /// stations of its region; the initial state is the first event of
    /// every team's discrete trace.
    pub(super) fn start(world: &'w World, mut rng: ChaCha8Rng, pos: Vec<Vec2>, out: RunResult) -> Run<'w> {
        let obstacles = place_obstacles(world, &pos, &mut rng);
        let (states, released) = initial_states(world, &mut rng);
        let mut run = Run::new(world, rng, pos, obstacles, states, out);
        for g in 0..world.groups.len() {
            let init = world.groups[g].lts.initial;
            run.take_stations(g, world.groups[g].lts.states[init].region);
        }
        for (team, completed) in released {
            run.barrier_released(team, completed);
        }
        for t in 0..world.roster.teams().len() {
            run.event(t, None);
        }
        run
    }

    /// The run's results: the horizon and barrier rounds left open
    /// (`progress`), and what the discrete traces showed of the formulas.
    fn finish(mut self) -> RunResult {
        let world = self.world;
        for t in 0..world.roster.teams().len() {
            self.unfinished_horizon(t);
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
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example_1() -> crate::plan::Plan {
        let path = format!("{}/specs/paper-example-1.json", env!("CARGO_MANIFEST_DIR"));
        crate::plan::load(&path, &std::fs::read_to_string(&path).unwrap()).unwrap()
    }

    /// Recording the trajectory changes nothing of the run, and the trace
    /// has a row per robot and obstacle per step.
    #[test]
    fn a_traced_run_is_the_same_run() {
        let plan = example_1();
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

    /// A run stopped at its first certain failure of a check has recorded
    /// that failure as the whole run does, and stopped there; a run whose
    /// stop never holds is the whole run.
    #[test]
    fn a_run_stopped_at_a_certain_failure_recorded_it_as_the_whole_run() {
        let plan = example_1();
        let world = World::new(&plan);
        let budget = Budget::unlimited();
        let whole = simulate_run(&world, 1, 0, &budget);
        assert_eq!(simulate_run_until(&world, 1, 0, &budget, &|_| false), whole);
        let mut stopped_early = 0;
        for (k, f) in whole.teams[0].failures.iter().enumerate() {
            let Some(f) = f.as_ref().filter(|f| f.doubt.is_none()) else { continue };
            let certain = |r: &RunResult| r.teams[0].failures[k].as_ref().is_some_and(|f| f.doubt.is_none());
            let part = simulate_run_until(&world, 1, 0, &budget, &certain);
            assert_eq!(part.teams[0].failures[k].as_ref(), Some(f), "check {k}");
            assert!(part.steps <= whole.steps);
            stopped_early += usize::from(part.steps < whole.steps);
        }
        assert!(stopped_early >= 2, "run 0 of Example 1 collides and has an infeasible QP long before its end");
    }
}
