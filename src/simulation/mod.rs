//! The `simulation` family of the certificate: randomized closed-loop
//! executions of the continuous controller (section 3 of
//! docs/reference.md) implementing every group's symbolic
//! plan, judged on seven checks per team (`collision-free`, `wall-clearance`,
//! `region-invariance`, `qp-feasible`, `progress`, and on the run's discrete
//! trace `formulas` and `barriers`).
//!
//! One run, room by room, lower rooms first (no room names one above it):
//! `world` is what every run of a plan shares (robots, groups, horizons,
//! what a phase allows), `faults` what robots and controllers get wrong,
//! `placement` where a run starts (its RNG, the robots' positions),
//! `obstacles` the dynamic obstacles' start and motion, `outcome` what a
//! run reports; `run` is a run in progress, with `goals` (where each robot
//! heads, stations), `lts` (the groups' discrete steps and the trace's
//! events), `motion` (nominal inputs, the barrier QP, the Euler step),
//! `checks` (the per-step state checks) and `progress` (progress, stalls,
//! what is open at the end) as its phases; `closed_loop` drives a run from
//! start to results. Beside them: `judge` judges a run's discrete trace
//! against the team's formulas (three-valued monitors, cycle witnesses, a
//! replay on the composition), `route` plans the roadmap detours of section
//! 3.4, `assign` assigns stations, `stall` classifies what jammed when a
//! team stops making progress, and `trace` records and draws a run's
//! trajectory (CSV and SVG); `replay` runs a seeded batch (rayon, results
//! in run order), writes a failure as a counterexample document and
//! re-checks one by replaying its run. The obligations are built in
//! `verify::simulation`.
//!
//! Edge: uses `barrier` (rows, QP solvers), `workspace` (goals, obstacles),
//! `automata` and `ltl` (monitors, the direct semantics), `skeleton` (the
//! composition the trace is replayed on)
//! and the counterexample wire type of `cert::evidence`; does no I/O.

pub mod assign;
mod checks;
pub mod closed_loop;
pub mod faults;
mod goals;
pub mod judge;
mod lts;
mod motion;
mod obstacles;
pub mod outcome;
pub mod placement;
mod progress;
pub mod replay;
pub mod route;
mod run;
pub mod stall;
pub mod trace;
pub mod world;

pub use closed_loop::{simulate_run, simulate_run_traced, simulate_run_until};
pub use judge::FormulaOutcome;
pub use outcome::{BarrierStats, Failure, RunResult, SimulationCheck, TeamRun};
pub use replay::{
    counterexample, replay_counterexample, replay_counterexamples, simulate, simulate_range, simulate_traced, simulate_until,
    ReplayOutcome, SimulationReport, DEFAULT_RUNS, REPLAY_TOL,
};
pub use world::{Phase, World};
