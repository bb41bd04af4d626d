//! The record a shard's certificate carries (`verify --shard K/N`): the raw
//! counts of its part of every sampled and simulated check, enough for
//! `swarmcheck merge` to rebuild what one run over all the seed ranges
//! writes. The obligations of a shard's certificate are about its own
//! ranges only.
//!
//! Numbers are written so that they read back exactly (shortest round-trip
//! decimals); an infinite distance (nothing measured) is absent.
//!
//! Edge: wire types only; `crate::verify::shard` converts them.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ShardRecord {
    /// This shard's number, from 1 to `count`.
    pub index: u64,
    pub count: u64,
    /// Closed-loop runs asked for over all shards (`--runs`).
    pub simulation_runs: u64,
    /// One per team whose sampling campaign ran, in team order.
    pub campaigns: Vec<CampaignRecord>,
    /// The shard's closed-loop runs, when the simulation family ran.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub simulation: Option<SimulationRecord>,
}

/// One team's sampling campaign over the sample numbers `first..end`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CampaignRecord {
    pub team: String,
    pub first: u64,
    pub end: u64,
    /// Samples drawn (fewer than `end - first` only when `cut`).
    pub samples: u64,
    pub placement_failures: u64,
    /// The limit that ended the campaign early, if one did.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub cut: Option<String>,
    /// In the order of the sampled properties (feasible, rows-hold, step-safe, region-invariance, nominal-kept, fallback).
    pub properties: Vec<PropertyTallyRecord>,
    /// Per sampling stratum, in the campaign's stratum order (absent in a
    /// shard of an older version, which `merge` then refuses by name).
    #[serde(default)]
    pub strata: Vec<StratumRecord>,
    pub stopped: TallyRecord,
    pub deadlock_faults: TallyRecord,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub coverage: Option<TallyRecord>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PropertyTallyRecord {
    pub checked: u64,
    pub failures: u64,
    pub undecided: u64,
    /// The smallest margins, ascending, with their sample numbers.
    pub worst: Vec<WorstSample>,
    /// The first failing sample numbers.
    pub first_failures: Vec<u64>,
}

/// One sampling stratum's counts in a shard's part of a campaign.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StratumRecord {
    pub stratum: String,
    pub samples: u64,
    pub placement_failures: u64,
    /// In the order of the sampled properties.
    pub properties: Vec<CountRecord>,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CountRecord {
    pub checked: u64,
    pub failures: u64,
    pub undecided: u64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WorstSample {
    pub margin: f64,
    pub sample: u64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TallyRecord {
    pub checked: u64,
    pub failures: u64,
    pub first_failures: Vec<u64>,
}

/// The closed-loop runs numbered `first..end`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SimulationRecord {
    pub first: u64,
    pub end: u64,
    pub runs: Vec<RunRecord>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RunRecord {
    pub run: u64,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub cut: Option<String>,
    pub placed: bool,
    pub steps: u64,
    pub qp_solves: u64,
    /// In team order.
    pub teams: Vec<TeamRunRecord>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TeamRunRecord {
    /// The first failure of each simulation check, in certificate order.
    pub failures: Vec<Option<RunFailureRecord>>,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub min_distance: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub min_wall_distance: Option<f64>,
    pub transitions: u64,
    pub done: bool,
    /// Per formula of the team, what the run's discrete trace showed.
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    pub formulas: Vec<FormulaOutcomeRecord>,
    #[serde(default)]
    pub events: u64,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub illegal: Option<String>,
    /// Per sync label of the team.
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    pub barriers: Vec<BarrierRecord>,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "outcome", rename_all = "snake_case", deny_unknown_fields)]
pub enum FormulaOutcomeRecord {
    Violated { step: u64, event: u64 },
    Satisfied { step: u64, event: u64 },
    Witnessed { from_step: u64, to_step: u64 },
    Open,
    NotJudged,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BarrierRecord {
    pub rounds: u64,
    pub longest_wait: u64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RunFailureRecord {
    pub step: u64,
    pub robots: Vec<[f64; 2]>,
    pub obstacles: Vec<[f64; 2]>,
    /// Every group's phase, as LTS state indices.
    pub phases: Vec<PhaseRecord>,
    pub culprits: Vec<u64>,
    pub detail: String,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub doubt: Option<String>,
    /// For `progress`: what jammed, by world indices.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub stall: Option<RunStallRecord>,
}

/// A stall as the run recorded it (`simulation::stall`), by world indices.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RunStallRecord {
    pub class: crate::cert::evidence::StallKind,
    pub robots: Vec<u64>,
    pub groups: Vec<u64>,
    pub regions: Vec<u64>,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub doorway: Option<[[f64; 2]; 2]>,
    pub rows: Vec<RunBlockRecord>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RunBlockRecord {
    pub robot: u64,
    /// `robot`, `obstacle`, `wall`, `disc` or `region-edge`.
    pub by: String,
    /// The robot, obstacle, wall segment or disc index (0 for a region edge).
    pub index: u64,
    pub distance: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "phase", rename_all = "snake_case", deny_unknown_fields)]
pub enum PhaseRecord {
    At { state: u64 },
    Moving { from: u64, to: u64 },
}
