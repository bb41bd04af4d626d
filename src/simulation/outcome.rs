//! What one run reports (`RunResult`): per team (`TeamRun`) the first
//! failure of each check (`Failure`; the checks, in certificate order, are
//! `SimulationCheck`), its closest approaches, its transitions, what its
//! discrete trace showed of each formula and its barrier rounds
//! (`BarrierStats`).
//!
//! Edge: plain data.

use super::judge::FormulaOutcome;
use super::stall::Stall;
use super::world::{Phase, World};
use crate::geom::Vec2;
use crate::limits::Limit;

/// The checks, in certificate order.
pub use crate::ids::SimulationCheck;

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

/// A completed barrier round of a run: when, whose, which label.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Release {
    /// The control step of the arrival that completed the round.
    pub step: usize,
    pub team: usize,
    /// The sync label, an index into the team's labels.
    pub label: usize,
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

/// The result of run `run` before it starts: unplaced, no steps, no
/// failures, every formula not judged.
pub(super) fn empty_result(world: &World, run: usize) -> RunResult {
    RunResult {
        run,
        cut: None,
        placed: false,
        steps: 0,
        qp_solves: 0,
        teams: (0..world.roster.teams().len())
            .map(|t| TeamRun {
                failures: Default::default(),
                min_distance: f64::INFINITY,
                min_wall_distance: f64::INFINITY,
                transitions: 0,
                done: false,
                formulas: world.judged[t].formulas.iter().map(|_| FormulaOutcome::NotJudged).collect(),
                events: 0,
                illegal: None,
                barriers: vec![BarrierStats::default(); world.roster.team(t).labels.len()],
            })
            .collect(),
    }
}
