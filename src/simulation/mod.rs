//! The `simulation` family of the certificate: randomized closed-loop
//! executions of the continuous controller (section 3 of
//! docs/reference.md) implementing every group's symbolic
//! plan, judged on seven checks per team (`collision-free`, `wall-clearance`,
//! `region-invariance`, `qp-feasible`, `progress`, and on the run's discrete
//! trace `formulas` and `barriers`).
//!
//! `closed_loop` simulates one run, `judge` judges its discrete trace against
//! the team's formulas (three-valued monitors, cycle witnesses, a replay on
//! the composition), with `route` for the roadmap replanning
//! of section 3.4, `stall` for what jammed when a team stops making progress,
//! and `trace` for a run's trajectory as CSV and SVG; `replay` runs a seeded batch (rayon,
//! results in run order), writes a failure as a counterexample document and
//! re-checks one by replaying its run. The obligations are built in
//! `verify::simulation`.
//!
//! Edge: uses `barrier` (rows, QP solvers), `workspace` (goals, obstacles),
//! `automata` and `ltl` (monitors, the direct semantics), `skeleton` (the
//! composition the trace is replayed on)
//! and the counterexample wire type of `cert::evidence`; does no I/O.

pub mod assign;
pub mod closed_loop;
pub mod judge;
pub mod replay;
pub mod route;
pub mod stall;
pub mod trace;

pub use closed_loop::{simulate_run, simulate_run_traced, BarrierStats, Failure, Phase, RunResult, SimulationCheck, TeamRun, World};
pub use judge::FormulaOutcome;
pub use replay::{
    counterexample, replay_counterexample, simulate, simulate_range, simulate_traced, ReplayOutcome, SimulationReport, DEFAULT_RUNS,
    REPLAY_TOL,
};
