//! Statistical campaigns across machines. `verify --shard K/N` draws only
//! the K-th of N disjoint ranges of every sampled and simulated check's
//! numbers (barrier samples per team, closed-loop runs) and writes a partial
//! certificate with the raw counts in its `shard` member; `merge` checks that
//! the parts belong together and feeds their counts, added up, into the same
//! obligation builders a single run uses. Sample `k` and run `k` are drawn
//! from their own random streams (`barrier::campaign::rng_for`,
//! `simulation::closed_loop::run_rng`), so the union of the ranges is exactly
//! the single run's draw, and the merged certificate is the single run's,
//! byte for byte (`tests/integration/shard_merge.rs`). Everything that is not drawn
//! (geometry, temporal, sync, the z3 obligations, the worst-case search,
//! which starts from the merged worst samples) is computed again by `merge`.
//!
//! Edge: conversions between the plain results and `cert::shard`'s wire
//! types, and the checks on a set of parts; no I/O.

use std::collections::BTreeMap;
use std::ops::Range;

use super::Options;
use crate::barrier::campaign::{CampaignResult, Count, PropertyTally, Stratum, StratumTally, Tally};
use crate::barrier::configuration::Property;
use crate::cert::model::Certificate;
use crate::cert::model::Family;
use crate::cert::shard::{
    BarrierRecord, CampaignRecord, CountRecord, FormulaOutcomeRecord, PhaseRecord, PropertyTallyRecord, RunBlockRecord, RunFailureRecord,
    RunRecord, RunStallRecord, ShardRecord, SimulationRecord, StratumRecord, TallyRecord, TeamRunRecord, WorstSample,
};
use crate::geom::Vec2;
use crate::simulation::stall::{Block, Blocker, Stall};
use crate::simulation::{BarrierStats, Failure, FormulaOutcome, Phase, RunResult, SimulationCheck};

/// The sample numbers `index` of `count` covers out of `0..total`: the
/// ranges of `1..=count` are disjoint, ascending and cover `0..total`.
pub fn shard_range(index: u64, count: u64, total: u64) -> std::ops::Range<u64> {
    let at = |k: u64| (u128::from(total) * u128::from(k) / u128::from(count.max(1))) as u64;
    at(index.saturating_sub(1))..at(index)
}

/// `--shard K/N`: the K-th (1-based) of N shards.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl Shard {
    /// Reads `K/N` with `1 <= K <= N`.
    pub fn parse(text: &str) -> Result<Shard, String> {
        let bad = || format!("--shard takes K/N with 1 <= K <= N (for example 2/4), found {text:?}");
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let index: u64 = k.trim().parse().map_err(|_| bad())?;
        let count: u64 = n.trim().parse().map_err(|_| bad())?;
        if index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// The numbers this shard covers out of `0..total`.
    pub fn range(&self, total: u64) -> Range<u64> {
        shard_range(self.index, self.count, total)
    }
}

/// The shards' counts, by team (campaign parts in sample order) and the
/// closed-loop runs in run order.
#[derive(Clone, Debug, Default)]
pub struct Given {
    pub campaigns: BTreeMap<String, Vec<CampaignResult>>,
    pub runs: Vec<RunResult>,
}

fn tally_record(t: &Tally) -> TallyRecord {
    TallyRecord { checked: t.checked, failures: t.failures, first_failures: t.first_failures.clone() }
}

fn tally_from(t: &TallyRecord) -> Tally {
    Tally { checked: t.checked, failures: t.failures, first_failures: t.first_failures.clone() }
}

pub fn campaign_record(team: &str, range: Range<u64>, r: &CampaignResult) -> CampaignRecord {
    CampaignRecord {
        team: team.to_string(),
        first: range.start,
        end: range.end,
        samples: r.samples,
        placement_failures: r.placement_failures,
        cut: r.cut.map(|l| l.to_string()),
        properties: r
            .properties
            .iter()
            .map(|p| PropertyTallyRecord {
                checked: p.checked,
                failures: p.failures,
                undecided: p.undecided,
                worst: p.worst.iter().map(|&(margin, sample)| WorstSample { margin, sample }).collect(),
                first_failures: p.first_failures.clone(),
            })
            .collect(),
        strata: Stratum::ALL
            .iter()
            .zip(&r.strata)
            .map(|(st, t)| StratumRecord {
                stratum: st.name().to_string(),
                samples: t.samples,
                placement_failures: t.placement_failures,
                properties: t
                    .properties
                    .iter()
                    .map(|c| CountRecord { checked: c.checked, failures: c.failures, undecided: c.undecided })
                    .collect(),
            })
            .collect(),
        stopped: tally_record(&r.stopped),
        deadlock_faults: tally_record(&r.deadlock_faults),
        coverage: r.coverage.as_ref().map(tally_record),
    }
}

fn campaign_from(r: &CampaignRecord) -> CampaignResult {
    CampaignResult {
        samples: r.samples,
        placement_failures: r.placement_failures,
        properties: r
            .properties
            .iter()
            .map(|p| PropertyTally {
                checked: p.checked,
                failures: p.failures,
                undecided: p.undecided,
                worst: p.worst.iter().map(|w| (w.margin, w.sample)).collect(),
                first_failures: p.first_failures.clone(),
            })
            .collect(),
        strata: r
            .strata
            .iter()
            .map(|t| StratumTally {
                samples: t.samples,
                placement_failures: t.placement_failures,
                properties: t
                    .properties
                    .iter()
                    .map(|c| Count { checked: c.checked, failures: c.failures, undecided: c.undecided })
                    .collect(),
            })
            .collect(),
        stopped: tally_from(&r.stopped),
        deadlock_faults: tally_from(&r.deadlock_faults),
        coverage: r.coverage.as_ref().map(tally_from),
        cut: None,
    }
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

fn xy(p: &Vec2) -> [f64; 2] {
    [p.x, p.y]
}

fn phase_record(p: Phase) -> PhaseRecord {
    match p {
        Phase::At { state } => PhaseRecord::At { state: state as u64 },
        Phase::Moving { from, to } => PhaseRecord::Moving { from: from as u64, to: to as u64 },
    }
}

fn phase_from(p: PhaseRecord) -> Phase {
    match p {
        PhaseRecord::At { state } => Phase::At { state: state as usize },
        PhaseRecord::Moving { from, to } => Phase::Moving { from: from as usize, to: to as usize },
    }
}

pub fn run_record(r: &RunResult) -> RunRecord {
    RunRecord {
        run: r.run as u64,
        cut: r.cut.map(|l| l.to_string()),
        placed: r.placed,
        steps: r.steps as u64,
        qp_solves: r.qp_solves as u64,
        teams: r
            .teams
            .iter()
            .map(|t| TeamRunRecord {
                failures: t
                    .failures
                    .iter()
                    .map(|f| {
                        f.as_ref().map(|f| RunFailureRecord {
                            step: f.step as u64,
                            robots: f.robots.iter().map(xy).collect(),
                            obstacles: f.obstacles.iter().map(xy).collect(),
                            phases: f.phases.iter().map(|&p| phase_record(p)).collect(),
                            culprits: f.culprits.iter().map(|&c| c as u64).collect(),
                            detail: f.detail.clone(),
                            doubt: f.doubt.clone(),
                            stall: f.stall.as_ref().map(stall_record),
                        })
                    })
                    .collect(),
                min_distance: finite(t.min_distance),
                min_wall_distance: finite(t.min_wall_distance),
                transitions: t.transitions as u64,
                done: t.done,
                formulas: t.formulas.iter().map(|&o| outcome_record(o)).collect(),
                events: t.events as u64,
                illegal: t.illegal.clone(),
                barriers: t
                    .barriers
                    .iter()
                    .map(|b| BarrierRecord { rounds: b.rounds as u64, longest_wait: b.longest_wait as u64 })
                    .collect(),
            })
            .collect(),
    }
}

fn stall_record(st: &Stall) -> RunStallRecord {
    let u = |v: &[usize]| v.iter().map(|&x| x as u64).collect();
    RunStallRecord {
        class: st.class,
        robots: u(&st.robots),
        groups: u(&st.groups),
        regions: u(&st.regions),
        doorway: st.doorway.map(|d| [xy(&d.a), xy(&d.b)]),
        rows: st
            .rows
            .iter()
            .map(|b| {
                let (by, index) = match b.by {
                    Blocker::Robot(j) => ("robot", j),
                    Blocker::Obstacle(j) => ("obstacle", j),
                    Blocker::Wall(k) => ("wall", k),
                    Blocker::Disc(k) => ("disc", k),
                    Blocker::RegionEdge => ("region-edge", 0),
                };
                RunBlockRecord { robot: b.robot as u64, by: by.into(), index: index as u64, distance: b.distance }
            })
            .collect(),
    }
}

fn stall_from(r: &RunStallRecord) -> Result<Stall, String> {
    let u = |v: &[u64]| v.iter().map(|&x| x as usize).collect();
    let rows = r
        .rows
        .iter()
        .map(|b| {
            let k = b.index as usize;
            let by = match b.by.as_str() {
                "robot" => Blocker::Robot(k),
                "obstacle" => Blocker::Obstacle(k),
                "wall" => Blocker::Wall(k),
                "disc" => Blocker::Disc(k),
                "region-edge" => Blocker::RegionEdge,
                other => return Err(format!("a blocking row by {other:?}: expected robot, obstacle, wall, disc or region-edge")),
            };
            Ok(Block { robot: b.robot as usize, by, distance: b.distance })
        })
        .collect::<Result<_, String>>()?;
    Ok(Stall {
        class: r.class,
        robots: u(&r.robots),
        groups: u(&r.groups),
        regions: u(&r.regions),
        doorway: r.doorway.map(|[a, b]| crate::geom::Segment::new(Vec2::new(a[0], a[1]), Vec2::new(b[0], b[1]))),
        rows,
    })
}

fn outcome_record(o: FormulaOutcome) -> FormulaOutcomeRecord {
    let u = |x: usize| x as u64;
    match o {
        FormulaOutcome::Violated { step, event } => FormulaOutcomeRecord::Violated { step: u(step), event: u(event) },
        FormulaOutcome::Satisfied { step, event } => FormulaOutcomeRecord::Satisfied { step: u(step), event: u(event) },
        FormulaOutcome::Witnessed { from_step, to_step } => {
            FormulaOutcomeRecord::Witnessed { from_step: u(from_step), to_step: u(to_step) }
        }
        FormulaOutcome::Open => FormulaOutcomeRecord::Open,
        FormulaOutcome::NotJudged => FormulaOutcomeRecord::NotJudged,
    }
}

fn outcome_from(o: FormulaOutcomeRecord) -> FormulaOutcome {
    let u = |x: u64| x as usize;
    match o {
        FormulaOutcomeRecord::Violated { step, event } => FormulaOutcome::Violated { step: u(step), event: u(event) },
        FormulaOutcomeRecord::Satisfied { step, event } => FormulaOutcome::Satisfied { step: u(step), event: u(event) },
        FormulaOutcomeRecord::Witnessed { from_step, to_step } => {
            FormulaOutcome::Witnessed { from_step: u(from_step), to_step: u(to_step) }
        }
        FormulaOutcomeRecord::Open => FormulaOutcome::Open,
        FormulaOutcomeRecord::NotJudged => FormulaOutcome::NotJudged,
    }
}

fn run_from(r: &RunRecord) -> Result<RunResult, String> {
    let teams = r
        .teams
        .iter()
        .map(|t| {
            let failures: Vec<Option<Failure>> = t
                .failures
                .iter()
                .map(|f| {
                    f.as_ref()
                        .map(|f| -> Result<Failure, String> {
                            Ok(Failure {
                                step: f.step as usize,
                                robots: f.robots.iter().map(|p| Vec2::new(p[0], p[1])).collect(),
                                obstacles: f.obstacles.iter().map(|p| Vec2::new(p[0], p[1])).collect(),
                                phases: f.phases.iter().map(|&p| phase_from(p)).collect(),
                                culprits: f.culprits.iter().map(|&c| c as usize).collect(),
                                detail: f.detail.clone(),
                                doubt: f.doubt.clone(),
                                stall: f.stall.as_ref().map(stall_from).transpose()?,
                            })
                        })
                        .transpose()
                })
                .collect::<Result<_, String>>()?;
            let failures: [Option<Failure>; SimulationCheck::COUNT] = failures.try_into().map_err(|v: Vec<_>| {
                format!("run {}: {} simulation checks recorded, expected {}", r.run, v.len(), SimulationCheck::COUNT)
            })?;
            Ok(crate::simulation::TeamRun {
                failures,
                min_distance: t.min_distance.unwrap_or(f64::INFINITY),
                min_wall_distance: t.min_wall_distance.unwrap_or(f64::INFINITY),
                transitions: t.transitions as usize,
                done: t.done,
                formulas: t.formulas.iter().map(|&o| outcome_from(o)).collect(),
                events: t.events as usize,
                illegal: t.illegal.clone(),
                barriers: t
                    .barriers
                    .iter()
                    .map(|b| BarrierStats { rounds: b.rounds as usize, longest_wait: b.longest_wait as usize })
                    .collect(),
            })
        })
        .collect::<Result<Vec<_>, String>>()?;
    Ok(RunResult { run: r.run as usize, cut: None, placed: r.placed, steps: r.steps as usize, qp_solves: r.qp_solves as usize, teams })
}

/// One part given to `merge`: where it came from (for messages) and the certificate.
pub struct Part<'a> {
    pub name: &'a str,
    pub certificate: &'a Certificate,
}

/// Checks that `parts` are the N shards of one run of this plan (same plan
/// bytes, tool, settings and shard count; every index once; nothing cut by
/// a limit; ranges that tile every campaign and the runs) and returns the
/// options of that run with the shards' counts as its draws.
pub fn merge(plan_sha256: &str, parts: &[Part<'_>]) -> Result<Options, String> {
    let Some(first) = parts.first() else { return Err("merge needs at least one shard's certificate".into()) };
    let mut records: Vec<(&str, &ShardRecord)> = Vec::new();
    for p in parts {
        let rec = belongs(plan_sha256, first, p, &records)?;
        records.push((p.name, rec));
    }
    let count = records[0].1.count;
    let missing: Vec<String> =
        (1..=count).filter(|k| !records.iter().any(|(_, r)| r.index == *k)).map(|k| format!("{k}/{count}")).collect();
    if !missing.is_empty() {
        return Err(format!("shards missing: {} (merge needs all {count})", missing.join(", ")));
    }
    records.sort_by_key(|(_, r)| r.index);
    let mut given = Given { campaigns: merged_campaigns(&records)?, runs: Vec::new() };
    let settings = &first.certificate.settings;
    let runs = records[0].1.simulation_runs;
    if settings.families.contains(&Family::Simulation) {
        given.runs = merged_runs(&records, runs)?;
    }
    Ok(Options {
        families: settings.families.clone(),
        select: crate::ids::Selection::new(settings.select.clone()),
        seed: settings.seed,
        samples: settings.samples,
        confidence: settings.confidence,
        max_states: settings.max_states,
        max_memory_mb: settings.max_memory_mb,
        solver_timeout_ms: (settings.solver_timeout_seconds * 1000.0).round() as u64,
        timeout: settings.timeout_seconds.map(std::time::Duration::from_secs_f64),
        simulation_runs: runs as usize,
        policy: settings.policy,
        shard: None,
        given: Some(std::sync::Arc::new(given)),
    })
}

/// `p`'s shard record, when `p` is a shard of the same run as `first` (same
/// plan bytes, tool, settings and shard count), not one of `records` again,
/// and not cut by a limit.
fn belongs<'a>(plan_sha256: &str, first: &Part<'_>, p: &Part<'a>, records: &[(&str, &ShardRecord)]) -> Result<&'a ShardRecord, String> {
    let c = p.certificate;
    let Some(rec) = &c.shard else {
        return Err(format!("{} is not a shard's certificate (it has no `shard` member; write shards with `verify --shard K/N`)", p.name));
    };
    if c.plan.sha256 != plan_sha256 {
        return Err(format!(
            "{} is a shard of another plan: its plan {} has sha256 {}, the plan given has {plan_sha256}",
            p.name, c.plan.name, c.plan.sha256
        ));
    }
    if c.tool != first.certificate.tool {
        return Err(format!(
            "{} was written by {} {}, {} by {} {}",
            p.name, c.tool.name, c.tool.version, first.name, first.certificate.tool.name, first.certificate.tool.version
        ));
    }
    if c.settings != first.certificate.settings {
        return Err(format!("{} and {} were run with different settings (seed, samples, limits, families or policy)", p.name, first.name));
    }
    let r0 = first.certificate.shard.as_ref().expect("checked first");
    if rec.count != r0.count || rec.simulation_runs != r0.simulation_runs {
        return Err(format!(
            "{} is shard {}/{} with {} runs, {} is shard {}/{} with {} runs: not parts of one run",
            p.name, rec.index, rec.count, rec.simulation_runs, first.name, r0.index, r0.count, r0.simulation_runs
        ));
    }
    if let Some((other, _)) = records.iter().find(|(_, r)| r.index == rec.index) {
        return Err(format!("shard {}/{} is given twice ({other} and {}): their seed ranges overlap", rec.index, rec.count, p.name));
    }
    if let Some(cut) =
        rec.campaigns.iter().find_map(|c| c.cut.as_ref()).or(rec.simulation.iter().flat_map(|s| &s.runs).find_map(|r| r.cut.as_ref()))
    {
        return Err(format!(
            "{} (shard {}/{}) was cut by a limit ({cut}): its counts cover only part of its range; run that shard again",
            p.name, rec.index, rec.count
        ));
    }
    Ok(rec)
}

/// Every team's campaigns, in shard order, after checking that every shard
/// sampled the same teams with this version's strata and properties and
/// that each team's ranges tile its samples.
fn merged_campaigns(records: &[(&str, &ShardRecord)]) -> Result<BTreeMap<String, Vec<CampaignResult>>, String> {
    let teams: Vec<&str> = records[0].1.campaigns.iter().map(|c| c.team.as_str()).collect();
    let mut campaigns: BTreeMap<String, Vec<CampaignResult>> = BTreeMap::new();
    for (name, rec) in records {
        let these: Vec<&str> = rec.campaigns.iter().map(|c| c.team.as_str()).collect();
        if these != teams {
            return Err(format!("{name} sampled the teams [{}], shard 1 [{}]", these.join(", "), teams.join(", ")));
        }
        for c in &rec.campaigns {
            let strata: Vec<&str> = c.strata.iter().map(|s| s.stratum.as_str()).collect();
            let ours: Vec<&str> = Stratum::ALL.iter().map(|s| s.name()).collect();
            let shapes = c.properties.len() == Property::COUNT && c.strata.iter().all(|s| s.properties.len() == Property::COUNT);
            if strata != ours || !shapes {
                return Err(format!(
                    "{name}: team {}'s campaign has the strata [{}] and {} properties; this version samples the strata [{}] and {} properties",
                    c.team,
                    strata.join(", "),
                    c.properties.len(),
                    ours.join(", "),
                    Property::COUNT
                ));
            }
            let parts = campaigns.entry(c.team.clone()).or_default();
            parts.push(campaign_from(c));
        }
    }
    for team in &teams {
        let ranges: Vec<(u64, u64)> =
            records.iter().flat_map(|(_, r)| r.campaigns.iter().filter(|c| c.team == *team).map(|c| (c.first, c.end))).collect();
        tiles(&ranges).map_err(|e| format!("team {team}'s sample ranges: {e}"))?;
    }
    Ok(campaigns)
}

/// The shards' closed-loop runs in run order, after checking that their
/// ranges tile the `runs` asked for.
fn merged_runs(records: &[(&str, &ShardRecord)], runs: u64) -> Result<Vec<RunResult>, String> {
    let mut ranges = Vec::new();
    let mut out = Vec::new();
    for (name, rec) in records {
        let Some(sim) = &rec.simulation else { return Err(format!("{name} has no simulation runs, but the simulation family ran")) };
        ranges.push((sim.first, sim.end));
        for r in &sim.runs {
            out.push(run_from(r).map_err(|e| format!("{name}: {e}"))?);
        }
    }
    tiles(&ranges).map_err(|e| format!("the simulation runs: {e}"))?;
    if ranges.last().map(|r| r.1) != Some(runs) || out.len() as u64 != runs {
        return Err(format!("the shards' simulation runs do not add up to the {runs} asked for"));
    }
    out.sort_by_key(|r| r.run);
    Ok(out)
}

/// Whether the ranges, in shard order, are contiguous from 0.
fn tiles(ranges: &[(u64, u64)]) -> Result<(), String> {
    let mut at = 0;
    for &(a, b) in ranges {
        if a != at || b < a {
            return Err(format!("a shard covers {a}..{b} where {at}.. was expected"));
        }
        at = b;
    }
    Ok(())
}

/// The record a shard's certificate carries.
pub fn record(shard: Shard, runs: u64, campaigns: Vec<CampaignRecord>, simulation: Option<SimulationRecord>) -> ShardRecord {
    ShardRecord { index: shard.index, count: shard.count, simulation_runs: runs, campaigns, simulation }
}
