//! The `simulation` family of the certificate: randomized closed-loop
//! executions of the continuous controller (section 3 of
//! reference/verifiable-swarm-control.txt) implementing every group's symbolic
//! plan, judged on five checks per team (`collision-free`, `wall-clearance`,
//! `region-invariance`, `qp-feasible`, `progress`).
//!
//! `closed_loop` simulates one run; `obligations` runs a seeded batch (rayon,
//! results in run order), renders the obligations and counterexample files,
//! and re-checks a counterexample by replaying its run.
//!
//! Edge: uses `barrier` (rows, QP solvers, the Clopper-Pearson bound),
//! `workspace` (goals, obstacles) and `cert::model`; does no I/O.

pub mod closed_loop;
pub mod obligations;

pub use closed_loop::{simulate_run, Check, Failure, Phase, RunResult, World, CHECKS};
pub use obligations::{
    recheck_counterexample, simulate, simulation_obligations, team_obligations, Recheck, SimulationReport, DEFAULT_RUNS,
};

#[cfg(test)]
mod tests;
