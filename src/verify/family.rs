//! The one shape every family has. A family reads a [`Context`] (the plan,
//! the options, the run's budget, the explorations the families share, and
//! which statistical draws to make) and returns an [`Output`]
//! (obligations, findings, files, warnings, and a shard's counts).
//! `verify::FAMILIES` lists the five entry points in the certificate's
//! order; `verify` runs them in one loop and adds up their outputs,
//! untouched.

use super::shard::{Given, Shard};
use super::{Explorations, Options};
use crate::cert::model::{Obligation, OutputFile};
use crate::cert::shard::{CampaignRecord, SimulationRecord};
use crate::limits::Budget;
use crate::plan::Plan;

/// Which numbers of the statistical checks (barrier samples, closed-loop
/// runs) a run draws.
#[derive(Clone, Copy, Debug)]
pub enum Draws<'a> {
    /// All of them: a single `verify`.
    All,
    /// This shard's ranges only, their counts recorded (`verify --shard K/N`).
    Shard(Shard),
    /// None: the shards' counts, merged (`swarmcheck merge`).
    Given(&'a Given),
}

/// What a family reads.
pub struct Context<'a> {
    pub plan: &'a Plan,
    pub opts: &'a Options,
    /// The run's limits (one deadline for every family).
    pub budget: &'a Budget,
    /// Explorations several families read, computed once.
    pub shared: &'a Explorations,
    pub draws: Draws<'a>,
}

/// What a family returns.
#[derive(Default)]
pub struct Output {
    pub obligations: Vec<Obligation>,
    /// Obligations that do not decide the verdict (the certificate's `findings`).
    pub findings: Vec<Obligation>,
    /// The files beside the certificate, with their paths under the output folder.
    pub files: Vec<OutputFile>,
    pub warnings: Vec<String>,
    /// A shard's barrier counts, per team, for its record.
    pub campaigns: Vec<CampaignRecord>,
    /// A shard's closed-loop runs, for its record.
    pub simulation: Option<SimulationRecord>,
}

impl Output {
    /// Appends `other`'s parts after this one's.
    pub fn absorb(&mut self, other: Output) {
        self.obligations.extend(other.obligations);
        self.findings.extend(other.findings);
        self.files.extend(other.files);
        self.warnings.extend(other.warnings);
        self.campaigns.extend(other.campaigns);
        if other.simulation.is_some() {
            self.simulation = other.simulation;
        }
    }
}

/// Where a family's counterexample file `name` goes: `counterexamples/<plan>/<name>`.
pub fn counterexample_path(plan: &str, name: &str) -> String {
    format!("counterexamples/{plan}/{name}")
}

impl Options {
    /// The draws these options ask for: merged counts, a shard's, or all.
    pub fn draws(&self) -> Draws<'_> {
        match (&self.given, self.shard) {
            (Some(g), _) => Draws::Given(g),
            (None, Some(sh)) => Draws::Shard(sh),
            (None, None) => Draws::All,
        }
    }
}
