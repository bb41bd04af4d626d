//! The `barrier/<team>/sampled/...`, `worst-case/...`, `deadlock-precondition`
//! and `roadmap-coverage` obligations of one team, built
//! from `crate::barrier::{campaign, worst_case, deadlock}`, with their
//! counterexample files.
//!
//! Verdicts (a decision, documented here):
//! - `sampled/<property>`: `statistical` with the Clopper-Pearson upper bound
//!   on the failure probability under the sampling distribution (undecided
//!   samples count as failures in the bound); `refuted` when a sampled failure
//!   survives the family's re-check (`barrier_recheck`: the configuration
//!   rounded as its file holds it, re-solved with the other solver);
//!   `inconclusive` when failures were seen but none survived the re-check.
//!   Properties other than `feasible` are checked on feasible samples only
//!   (the bound is conditional on feasibility), `nominal-kept` only where the
//!   nominal input was safe; `fallback` on every sample (it holds where the
//!   fallback does not run, and the evidence counts where it ran).
//! - The worst-case search proves nothing when it finds nothing, so its
//!   results go into the matching sampled obligation's evidence
//!   (`worst_case`), and a `worst-case/<property>` obligation is emitted only
//!   when the search found a violation that survives the re-check (`refuted`).
//!   The sampled obligation keeps its own verdict (its own method); the
//!   overall verdict is refuted either way.
//! - `deadlock-precondition`: `statistical` bound on the probability that a
//!   sampled configuration has a robot stopped by the barrier (input below
//!   1e-3 alpha, nominal not, away from its goal) with a wall between it and
//!   its goal and no roadmap route (the one-robot-one-wall deadlock of
//!   section 3.4 unmitigated); `refuted` when such a configuration is found by
//!   sampling or by the structured `wall-before-goal` cases and re-checked.
//!   Stopped robots in general are reported as counts (a precondition only).
//! - `roadmap-coverage` (plans with a roadmap): `refuted` when a node or edge
//!   is closer than `D_s` to a static obstacle, when some move's goal sees no
//!   usable node, or when a sampled start of the moving group cannot reach the
//!   goal over nodes and edges inside the move's two regions; else `statistical`
//!   over the sampled starts.
//!
//! Budget: decentralized teams get the requested samples; centralized teams
//! at most [`CENTRALIZED_SAMPLE_CAP`] (stated in the evidence and the method).
//! The worst-case search has a fixed budget (3 bases per move, 3 + 3 local
//! search starts of 60 steps per property).
//!
//! Files: `barrier-<team>-sampled-<property>.json`, `barrier-<team>-worst-case-<property>.json`,
//! `barrier-<team>-deadlock-precondition.json`, `barrier-<team>-roadmap-coverage.json`;
//! each holds `configurations` that `swarmcheck recheck` replays.
//! Every float is rounded by `cert::model::round`; margins of magnitude below
//! 1e-12 are reported as 0 (solver rounding noise, not a finding).

use super::barrier_recheck::{deadlocked, recheck, recheck_deadlock, rounded, ConfigurationRecheck};
use super::barrier_view::{config_view, farkas_view, joint_farkas_view, move_ref};
use super::family::{counterexample_path, Context, Draws, Output};
use super::{shard, symbolic, Options};
use crate::barrier::campaign::{self, CampaignResult, CampaignSettings, Stratum};
use crate::barrier::clopper_pearson_upper;
use crate::barrier::configuration::{evaluate, Config, Property, PropertyStatus, TeamModel};
use crate::barrier::controller::{fallback_text, Solver};
use crate::barrier::deadlock::RoadmapModel;
use crate::barrier::worst_case::{self, SearchResult, SearchSettings};
use crate::cert::evidence::{
    BarrierCounterexample, Bound, ClearanceFaultRecord, ConfigurationEntry, DeadlockPreconditionEvidence, EntryRecheck, Evidence,
    FailureFile, RoadmapCoverageEvidence, SampledEvidence, StratumEvidence, WorstCaseEvidence, WorstCaseSearch, WorstMargin,
};
use crate::cert::model::{point, round, Family, Method, Obligation, ObligationId, OutputFile, Status, StopKind, StopReason, Verdict};
use crate::ids::BarrierClaim;
use crate::limits::{Budget, Limit};
use crate::plan::{ControllerMode, Plan, RegionPair};

/// The sampling's settings, from `verify`'s options.
pub struct BarrierSettings {
    pub seed: u64,
    pub samples: u64,
    pub confidence: f64,
    /// Bounds the exploration of the reachable occupancies
    /// (`skeleton::reachable_occupancies`) and, by its deadline, the sampling.
    pub budget: Budget,
    /// The policy's thresholds for a statistical verdict (`nominal-kept` has its own).
    pub max_bound: f64,
    pub max_nominal_bound: f64,
}

const KEEP_WORST: usize = 3;
const KEEP_FAILURES: usize = 3;
const MAX_ATTEMPTS: usize = 200;

/// Samples per team for the centralized mode at most: each centralized
/// sample solves clarabel QPs on the coupled blocks (about 4000 samples per
/// second on 2 cores at opt-level 2), so the requested count is capped to keep
/// the family within its time budget; the evidence states both numbers.
pub const CENTRALIZED_SAMPLE_CAP: u64 = 20_000;

fn effective_samples(mode: ControllerMode, requested: u64) -> u64 {
    match mode {
        ControllerMode::Decentralized => requested,
        ControllerMode::Centralized => requested.min(CENTRALIZED_SAMPLE_CAP),
    }
}

/// The campaign's settings for a team (the bench uses them too).
pub fn campaign_settings(team_index: usize, mode: ControllerMode, s: &BarrierSettings) -> CampaignSettings {
    CampaignSettings {
        seed: s.seed,
        team_index,
        samples: effective_samples(mode, s.samples),
        keep_worst: KEEP_WORST,
        keep_failures: KEEP_FAILURES,
        max_attempts: MAX_ATTEMPTS,
    }
}

fn search_settings(team_index: usize, s: &BarrierSettings) -> SearchSettings {
    SearchSettings { seed: s.seed, team_index, bases_per_move: 3, starts_per_property: 3, iterations: 60, max_attempts: MAX_ATTEMPTS }
}

/// A margin for the evidence: rounded, with rounding noise below 1e-12 reported as 0.
fn margin(m: f64) -> f64 {
    if m.abs() < 1e-12 {
        0.0
    } else {
        round(m)
    }
}

fn file_name(team: &str, what: &str) -> String {
    format!("barrier-{team}-{what}.json")
}

/// The status of a campaign obligation from its counts: no failure is
/// statistical; a failure the re-check confirmed refutes, but only at a
/// configuration shown reachable; otherwise inconclusive with the reason.
fn campaign_status(ctx: &Ctx<'_>, max_bound: f64, failures: u64, confirmed: u64, not_reproduced: &str) -> Status {
    if failures == 0 {
        match ctx.cut {
            Some(limit) => Status::Inconclusive(StopReason::new(
                StopKind::Limit,
                format!("{limit} after {} of the {} samples asked for", ctx.drawn, ctx.cs.samples),
            )),
            None => Status::Statistical { max_bound },
        }
    } else if confirmed == 0 {
        Status::Inconclusive(StopReason::new(StopKind::NotReproduced, not_reproduced))
    } else {
        refuted_if_reachable(ctx)
    }
}

/// Refuted when the sampled configurations are reachable ones; inconclusive when
/// the reachable occupancies were not computed.
fn refuted_if_reachable(ctx: &Ctx<'_>) -> Status {
    if ctx.model.shown_reachable() {
        return Status::Refuted;
    }
    let why = if ctx.model.reachable_given {
        let missing: Vec<&str> =
            ctx.model.guests.iter().filter(|g| g.occupancies.is_none()).map(|g| ctx.model.roster.team(g.team).name.as_str()).collect();
        format!("the reachable occupancies of team {} were not computed", missing.join(", "))
    } else {
        format!("the reachable occupancies were not computed ({})", ctx.why_unreachable)
    };
    Status::Inconclusive(StopReason::new(
        StopKind::NotShownReachable,
        format!("a failure was found, but {why}, so the configuration is not shown reachable"),
    ))
}

fn bound(trials: u64, failures: u64, confidence: f64) -> Bound {
    Bound { trials, failures, confidence: round(confidence), upper_bound: round(clopper_pearson_upper(failures, trials, confidence)) }
}

fn claim(model: &TeamModel, p: Property) -> String {
    if model.deployed.is_some() {
        let deployed = match p {
            Property::StepSafe => Some(
                "one control period of the robots as deployed (what the controller reads drawn per sample) under the worst \
                 obstacle motion keeps every true distance at or above its floor (the bodies touching; D_s without a body)",
            ),
            Property::RegionInvariant => Some(
                "one control period of the robots as deployed keeps every robot in its frame's area and its floor (the body's \
                 reach, at most D_s) from its virtual walls (the area's boundary where it is not a wall and not shared by the \
                 frame's two regions)",
            ),
            Property::Fallback => Some(
                "no reachable configuration has a QP without an accepted solution after which one control period of the robots as \
                 deployed under the plan's fallback and the worst obstacle motion leaves some true distance below its floor",
            ),
            _ => None,
        };
        if let Some(text) = deployed {
            return text.to_string();
        }
    }
    ideal_claim(p).to_string()
}

fn ideal_claim(p: Property) -> &'static str {
    match p {
        Property::Feasible => "every robot's barrier QP has a solution in every reachable configuration",
        Property::RowsHold => "the controller's input satisfies every barrier row and the speed box",
        Property::StepSafe => "one control period under the worst obstacle motion keeps every h >= 0",
        Property::RegionInvariant => "one control period keeps every robot in its frame's area and D_s from its virtual walls (the area's boundary where it is not a wall and not shared by the frame's two regions)",
        Property::NominalKept => "a robot whose nominal input is safe gets the nominal input",
        Property::Fallback => {
            "no reachable configuration has a QP without an accepted solution after which one control period under the plan's fallback and the worst obstacle motion leaves some h < 0"
        }
    }
}

fn base_method(model: &TeamModel, samples: Option<u64>) -> Method {
    let mut m = Method::new(match model.compiled.mode {
        ControllerMode::Decentralized => {
            "seeded sampling of reachable configurations; exact 2-variable QP per robot (active-set enumeration, Farkas certificates)"
        }
        ControllerMode::Centralized => "seeded sampling of reachable configurations; centralized 2N QP, accepted after residual re-check",
    });
    m.solver = Some(match model.compiled.mode {
        ControllerMode::Decentralized => "exact active-set (re-check: clarabel)".into(),
        ControllerMode::Centralized => "independent blocks: exact 2-variable solver for single robots, dual active-set with a KKT re-check for coupled blocks, clarabel when those give no checked answer (re-check: clarabel from the rounded configuration, exact Farkas certificates)".into(),
    });
    m.samples = samples;
    if model.reachable_given {
        m.assumptions.push("other groups in occupancies the temporal check found reachable".into());
    } else {
        m.assumptions.push(
            "temporal family not run: other groups AT any region of their states, every combination the controllers allow statically"
                .into(),
        );
    }
    m.assumptions.push("nominal input drives to the region goal (roadmap replanning not modelled in the QPs)".into());
    if model.guests.is_empty() {
        m.assumptions.push("only this team's robots share the workspace".into());
    }
    for g in &model.guests {
        let guest = model.roster.team(g.team);
        let robots = guest.robots.len();
        let alpha = guest.groups.clone().next().map_or(0.0, |k| model.group_alpha[k]);
        m.assumptions.push(format!(
            "the {robots} robots of team {} (alpha = {alpha}) are neighbours in every configuration, {} (teams are independent, \
             so the joint occupancies are the product), with their own rows and the alpha_i/(alpha_i+alpha_j) split",
            guest.name,
            if g.occupancies.is_some() {
                "in one of the occupancies the temporal check found reachable for that team"
            } else {
                "every group AT any region of its states (that team's reachable occupancies were not computed)"
            }
        ));
    }
    for o in &model.compiled.obstacles {
        m.assumptions.push(format!(
            "dynamic obstacle {}: {}, at least D_s from every robot, moving in any direction within its bound",
            o.name, o.area_text
        ));
    }
    if let Some(d) = &model.deployed {
        m.assumptions.push(format!(
            "robots as deployed: each sample draws every robot's estimate error uniformly within {} m, its previous velocity \
             uniformly in its speed box (latency {} s, acceleration limits), a unicycle's heading uniformly, and each obstacle's \
             error and previous velocity; the controller reads p - v_prev latency + error, the period is judged on the true \
             positions; a failure an acceleration limit's cut may have caused is undecided",
            d.position_error, d.latency
        ));
    }
    if samples.is_some() {
        let strata: Vec<String> =
            Stratum::ALL.iter().map(|st| format!("{} % {} ({})", (st.share() * 100.0).round(), st.name(), st.description())).collect();
        m.assumptions.push(format!("sampling strata by sample number: {}", strata.join(", ")));
    }
    m
}

struct Ctx<'a> {
    model: &'a TeamModel,
    roadmap: Option<&'a RoadmapModel>,
    cs: CampaignSettings,
    requested: u64,
    conf: f64,
    /// Why the reachable occupancies are not known (when they are not).
    why_unreachable: String,
    /// The limit that cut the sampling short, and the samples drawn.
    cut: Option<Limit>,
    drawn: u64,
    max_bound: f64,
    max_nominal_bound: f64,
}

fn failure_file(ctx: &Ctx<'_>, property: &str, entries: Vec<ConfigurationEntry>) -> String {
    let doc = BarrierCounterexample {
        plan: ctx.model.compiled.plan_name.clone(),
        team: ctx.model.team_name().to_string(),
        property: property.into(),
        configurations: entries,
    };
    serde_json::to_string_pretty(&doc).expect("wire types always serialize")
}

/// A configuration entry with only the configuration and its re-check filled in.
fn bare_entry(ctx: &Ctx<'_>, sample: Option<u64>, origin: &str, r: &Config, recheck: EntryRecheck) -> ConfigurationEntry {
    ConfigurationEntry {
        sample,
        origin: origin.into(),
        configuration: config_view(ctx.model, r),
        margin: None,
        robot: None,
        inputs: Vec::new(),
        farkas: Vec::new(),
        joint_farkas: None,
        stopped: Vec::new(),
        start: None,
        recheck,
    }
}

/// Entry for a counterexample file; re-checks from the rounded configuration.
fn entry(ctx: &Ctx<'_>, sample: Option<u64>, origin: &str, c: &Config, property: Property) -> (ConfigurationEntry, bool) {
    let r = rounded(c);
    let primary = evaluate(ctx.model, &r, Solver::Primary);
    let rc = recheck(ctx.model, &r, property);
    let confirmed = matches!(rc, ConfigurationRecheck::Confirmed { .. });
    let ch = primary.checks[property.index()];
    let recheck = match rc {
        ConfigurationRecheck::Confirmed { margin } => EntryRecheck { confirmed: true, margin: Some(round(margin)), reason: None },
        ConfigurationRecheck::NotReproduced { reason } => EntryRecheck { confirmed: false, margin: None, reason: Some(reason) },
    };
    let mut e = bare_entry(ctx, sample, origin, &r, recheck);
    e.margin = Some(round(ch.margin));
    e.robot = ch.robot.map(|i| ctx.model.roster.robot(i).name.clone());
    // A fallback failure shows the inputs that ran; the others, the QPs' solutions.
    let inputs = if property == Property::Fallback { &primary.applied } else { &primary.inputs };
    e.inputs = inputs.iter().map(|u| point(*u)).collect();
    e.farkas = primary.certificates.iter().map(|(i, c)| farkas_view(ctx.model, *i, c)).collect();
    e.joint_farkas = primary.joint_certificate.as_ref().map(|c| joint_farkas_view(ctx.model, c));
    (e, confirmed)
}

fn worst_case_view(search: &SearchResult, k: usize) -> WorstCaseSearch {
    let found = search.worst[k].as_ref();
    WorstCaseSearch {
        structured_cases: search.structured_cases as u64,
        evaluations: search.evaluations as u64,
        worst_margin: found.map(|f| margin(f.margin)),
        worst_origin: found.map(|f| f.origin.clone()),
        violation_found: found.is_some_and(|f| f.status == PropertyStatus::Fails),
    }
}

/// The barrier family: per team, the z3 claims (`verify::symbolic`,
/// settled by the team's sampled evidence), the findings on the reference,
/// and the sampled and worst-case obligations, with a shard's counts.
pub fn run(cx: &Context<'_>) -> Output {
    let (plan, budget) = (cx.plan, cx.budget);
    let settings = BarrierSettings::of(cx.opts, budget);
    let every_team: Vec<Option<&[Vec<RegionPair>]>> =
        (0..plan.teams.len()).map(|k| cx.shared.occupancies(plan, k, budget).as_ref().ok().map(|v| v.as_slice())).collect();
    let mut out = Output::default();
    for (ti, team) in plan.teams.iter().enumerate() {
        if !cx.opts.select.may_select_team(Family::Barrier.name(), &team.name) {
            continue;
        }
        let why = cx.shared.occupancies(plan, ti, budget).as_ref().err().cloned().unwrap_or_default();
        // The z3 queries (serial) beside the sampling campaign (over the threads).
        let (((decided, files), (findings, reference_files)), sampled) = rayon::join(
            || {
                let symbolic = symbolic::obligations(plan, team, budget, cx.opts.solver_timeout_ms);
                (symbolic, symbolic::reference_findings(plan, team, budget, cx.opts.solver_timeout_ms))
            },
            || team_sampling(plan, ti, &every_team, &why, &settings, cx.draws),
        );
        out.files.extend(files);
        out.findings.extend(findings);
        out.files.extend(reference_files);
        out.obligations.extend(symbolic::settle(decided, sampled.realizing.as_deref(), team));
        out.obligations.extend(sampled.obligations);
        out.files.extend(sampled.files);
        if let (Draws::Shard(_), Some((range, result))) = (cx.draws, &sampled.campaign) {
            out.campaigns.push(shard::campaign_record(&team.name, range.clone(), result));
        }
    }
    out
}

impl BarrierSettings {
    /// The settings `verify`'s options give, with the run's budget.
    pub fn of(opts: &Options, budget: &Budget) -> BarrierSettings {
        BarrierSettings {
            seed: opts.seed,
            samples: opts.samples,
            confidence: opts.confidence,
            budget: *budget,
            max_bound: opts.policy.max_sampled_bound,
            max_nominal_bound: opts.policy.max_nominal_bound,
        }
    }
}

/// One team's sampled and worst-case obligations with their files.
pub struct TeamSampling {
    pub obligations: Vec<Obligation>,
    pub files: Vec<OutputFile>,
    /// The counterexample file (its path) of a refuted sampled, else
    /// worst-case, `feasible` with a re-checked configuration in which one of
    /// the team's robots (or its joint QP) has an infeasibility certificate:
    /// what keeps a map-aware `joint-feasibility` refutation (`symbolic::settle`).
    pub realizing: Option<String>,
    /// The campaign's sample range and counts (`None` when the team has nothing to sample).
    pub campaign: Option<(std::ops::Range<u64>, CampaignResult)>,
}

/// An obligation with its counterexample file, if it has one.
struct Written {
    obligation: Obligation,
    file: Option<OutputFile>,
    /// The file holds a re-checked infeasibility of one of the team's robots or of its joint QP.
    realizes: bool,
}

/// The sampled obligations of `plan.teams[team_index]`, with every team's
/// reachable occupancies given (`reachable[k]` for `plan.teams[k]`; `None`:
/// not known, so that team's other groups may be anywhere their
/// controllers allow and a failure is not shown reachable) and the
/// campaign drawn as `draws` says.
pub fn team_sampling(
    plan: &Plan,
    team_index: usize,
    reachable: &[Option<&[Vec<RegionPair>]>],
    why_unreachable: &str,
    s: &BarrierSettings,
    draws: Draws<'_>,
) -> TeamSampling {
    let none = TeamSampling { obligations: Vec::new(), files: Vec::new(), realizing: None, campaign: None };
    let Some(mut model) = TeamModel::new(plan, team_index, reachable.get(team_index).copied().flatten()) else {
        return none;
    };
    for (k, t) in plan.teams.iter().enumerate() {
        if let (true, Some(Some(occ))) = (k != team_index, reachable.get(k)) {
            model.set_guest_occupancies(&t.name, occ);
        }
    }
    let model = model;
    let roadmap = plan.roadmap.as_ref().map(|r| RoadmapModel::new(&model, r));
    let mut ctx = Ctx {
        model: &model,
        roadmap: roadmap.as_ref(),
        cs: campaign_settings(team_index, model.compiled.mode, s),
        requested: s.samples,
        conf: s.confidence,
        why_unreachable: why_unreachable.to_string(),
        cut: None,
        drawn: 0,
        max_bound: s.max_bound,
        max_nominal_bound: s.max_nominal_bound,
    };
    let (range, result) = draw(&ctx, roadmap.as_ref(), s, draws);
    ctx.cut = result.cut;
    ctx.drawn = result.samples;
    let sampled_worst: Vec<Vec<Config>> =
        result.properties.iter().map(|t| t.worst.iter().filter_map(|&(_, k)| campaign::generate(&model, &ctx.cs, k)).collect()).collect();
    let search = worst_case::search(&model, &search_settings(team_index, s), &sampled_worst);
    let feasible = Property::Feasible.index();
    let sampled: Vec<Written> = Property::ALL.iter().enumerate().map(|(k, &p)| sampled_obligation(&ctx, &result, &search, k, p)).collect();
    let worst: Vec<Option<Written>> = Property::ALL.iter().enumerate().map(|(k, &p)| worst_case_obligation(&ctx, &search, k, p)).collect();
    let realizing = [Some(&sampled[feasible]), worst[feasible].as_ref()]
        .into_iter()
        .flatten()
        .find(|w| w.realizes && w.obligation.verdict == Verdict::Refuted)
        .and_then(|w| w.obligation.files.first().cloned());
    let mut written: Vec<Written> = sampled.into_iter().chain(worst.into_iter().flatten()).collect();
    written.push(deadlock_obligation(&ctx, &result, &search));
    written.extend(roadmap.as_ref().map(|rm| roadmap_obligation(&ctx, rm, &result)));
    let (obligations, files) = written.into_iter().map(|w| (w.obligation, w.file)).unzip::<_, _, Vec<_>, Vec<_>>();
    TeamSampling { obligations, files: files.into_iter().flatten().collect(), realizing, campaign: Some((range, result)) }
}

/// The team's campaign: every sample, a shard's range, or the shards' counts merged.
fn draw(ctx: &Ctx<'_>, roadmap: Option<&RoadmapModel>, s: &BarrierSettings, draws: Draws<'_>) -> (std::ops::Range<u64>, CampaignResult) {
    let samples = ctx.cs.samples;
    match draws {
        Draws::All => (0..samples, campaign::run(ctx.model, roadmap, &ctx.cs, &s.budget)),
        Draws::Shard(sh) => {
            let range = shard::shard_range(sh.index, sh.count, samples);
            (range.clone(), campaign::run_range(ctx.model, roadmap, &ctx.cs, range, &s.budget))
        }
        Draws::Given(g) => (0..samples, campaign::merge(g.campaigns.get(ctx.model.team_name()).map_or(&[], Vec::as_slice), &ctx.cs)),
    }
}

/// `worst-case/<p>`, only when the search found a violation of `p` that survives the re-check.
fn worst_case_obligation(ctx: &Ctx<'_>, search: &SearchResult, k: usize, p: Property) -> Option<Written> {
    let f = search.worst[k].as_ref().filter(|f| f.status == PropertyStatus::Fails)?;
    let (v, confirmed) = entry(ctx, None, &f.origin, &f.config, p);
    if !confirmed {
        return None;
    }
    let name = file_name(ctx.model.team_name(), &format!("worst-case-{}", p.name()));
    let mut m = base_method(ctx.model, None);
    m.algorithm = "structured worst cases and seeded local search minimizing the margin".into();
    let evidence = Evidence::WorstCase(WorstCaseEvidence {
        margin: round(f.margin),
        origin: f.origin.clone(),
        structured_cases: search.structured_cases as u64,
        evaluations: search.evaluations as u64,
        counterexample: name.clone(),
    });
    let o = Obligation::new(
        ObligationId::barrier(ctx.model.team_name(), BarrierClaim::WorstCase(p)),
        claim(ctx.model, p),
        refuted_if_reachable(ctx),
        m,
        evidence,
    )
    .with_plan_path("controller");
    Some(written(ctx, o, name, p.name(), vec![v]))
}

/// The obligation with its counterexample file `name` holding `entries`
/// (none when there are none), under `counterexamples/<plan>/`.
fn written(ctx: &Ctx<'_>, obligation: Obligation, name: String, property: &str, entries: Vec<ConfigurationEntry>) -> Written {
    if entries.is_empty() {
        return Written { obligation, file: None, realizes: false };
    }
    // The team's own robots (the model also holds other teams' as guests).
    let own_robots = &ctx.model.roster.robots()[ctx.model.own().robots.clone()];
    let own = |robot: &str| own_robots.iter().any(|r| r.name == robot);
    let realizes = entries.iter().any(|c| c.recheck.confirmed && (c.farkas.iter().any(|f| own(&f.robot)) || c.joint_farkas.is_some()));
    let path = counterexample_path(&ctx.model.compiled.plan_name, &name);
    let file = OutputFile { path: path.clone(), contents: failure_file(ctx, property, entries) };
    Written { obligation: obligation.with_files(vec![path]), file: Some(file), realizes }
}

fn sampled_obligation(ctx: &Ctx<'_>, result: &CampaignResult, search: &SearchResult, k: usize, p: Property) -> Written {
    let team = ctx.model.team_name();
    let t = &result.properties[k];
    let mut entries = Vec::new();
    let mut confirmed = 0;
    for &sample in &t.first_failures {
        if let Some(c) = campaign::generate(ctx.model, &ctx.cs, sample) {
            let (v, ok) = entry(ctx, Some(sample), "sampled", &c, p);
            confirmed += ok as u64;
            entries.push(v);
        }
    }
    let name = file_name(team, &format!("sampled-{}", p.name()));
    let first_failures = (!entries.is_empty()).then(|| FailureFile { file: name.clone(), listed: entries.len() as u64, confirmed });
    let evidence = Evidence::Sampled(SampledEvidence {
        samples: result.samples,
        samples_requested: ctx.requested,
        placement_failures: result.placement_failures,
        moves: ctx.model.moves.len() as u64,
        unreachable_moves: ctx.model.unreachable_moves as u64,
        failures: t.failures,
        undecided: t.undecided,
        bound: bound(t.checked, t.failures + t.undecided, ctx.conf),
        worst_margins: t.worst.iter().map(|&(m, s)| WorstMargin { margin: margin(m), sample: s }).collect(),
        worst_case: worst_case_view(search, k),
        first_failures,
        fallback_ran: (p == Property::Fallback).then(|| {
            let f = &result.properties[Property::Feasible.index()];
            f.failures + f.undecided
        }),
        strata: Stratum::ALL
            .iter()
            .zip(&result.strata)
            .map(|(st, t)| {
                let c = t.properties[k];
                StratumEvidence {
                    stratum: st.name().into(),
                    share: st.share(),
                    samples: t.samples,
                    placement_failures: t.placement_failures,
                    failures: c.failures,
                    undecided: c.undecided,
                    bound: bound(c.checked, c.failures + c.undecided, ctx.conf),
                    not_placed: (t.samples > 0 && t.placement_failures == t.samples).then(|| st.why_not_placed(ctx.model)),
                }
            })
            .collect(),
    });
    let mut method = base_method(ctx.model, Some(result.samples));
    if result.samples < ctx.requested && result.cut.is_none() {
        method.assumptions.push(format!(
            "centralized mode: {} of the {} requested samples (cap {CENTRALIZED_SAMPLE_CAP} per team, for time)",
            result.samples, ctx.requested
        ));
    }
    if p == Property::Fallback {
        method.assumptions.push(fallback_text(ctx.model.compiled.fallback, ctx.model.compiled.mode).into());
    }
    let gate = if p == Property::NominalKept { ctx.max_nominal_bound } else { ctx.max_bound };
    let status = campaign_status(ctx, gate, t.failures, confirmed, "sampled failures were not reproduced by the independent re-check");
    let o = Obligation::new(ObligationId::barrier(team, BarrierClaim::Sampled(p)), claim(ctx.model, p), status, method, evidence)
        .with_plan_path("controller");
    written(ctx, o, name, p.name(), entries)
}

fn deadlock_obligation(ctx: &Ctx<'_>, result: &CampaignResult, search: &SearchResult) -> Written {
    let team = ctx.model.team_name();
    let d = &result.deadlock_faults;
    let mut entries = Vec::new();
    let mut confirmed = 0u64;
    let mut push = |c: &Config, sample: Option<u64>, origin: &str, entries: &mut Vec<ConfigurationEntry>| {
        let r = rounded(c);
        let ok = recheck_deadlock(ctx.model, ctx.roadmap, &r);
        confirmed += ok as u64;
        let e = evaluate(ctx.model, &r, Solver::Primary);
        let mut entry = bare_entry(ctx, sample, origin, &r, EntryRecheck { confirmed: ok, margin: None, reason: None });
        entry.stopped = e.stopped.iter().filter(|i| e.wall_blocked.contains(i)).map(|&i| ctx.model.roster.robot(i).name.clone()).collect();
        entries.push(entry);
    };
    for &k in &d.first_failures {
        if let Some(c) = campaign::generate(ctx.model, &ctx.cs, k) {
            push(&c, Some(k), "sampled", &mut entries);
        }
    }
    let uncovered: Vec<&Config> = search
        .stopped_behind_wall
        .iter()
        .filter(|c| {
            let e = evaluate(ctx.model, c, Solver::Primary);
            deadlocked(ctx.model, ctx.roadmap, c, &e)
        })
        .collect();
    for c in uncovered.iter().take(KEEP_FAILURES) {
        push(c, None, "wall-before-goal", &mut entries);
    }
    let failures = d.failures + uncovered.len() as u64;
    let name = file_name(team, "deadlock-precondition");
    let first_failures = (!entries.is_empty()).then(|| FailureFile { file: name.clone(), listed: entries.len() as u64, confirmed });
    let evidence = Evidence::DeadlockPrecondition(DeadlockPreconditionEvidence {
        samples: result.samples,
        stopped: result.stopped.failures,
        stopped_behind_wall_unmitigated: d.failures,
        structured_wall_before_goal_stopped: search.stopped_behind_wall.len() as u64,
        structured_unmitigated: uncovered.len() as u64,
        roadmap: ctx.roadmap.is_some(),
        bound: bound(d.checked, d.failures, ctx.conf),
        first_failures,
    });
    let status =
        campaign_status(ctx, ctx.max_bound, failures, confirmed, "deadlock configurations were not reproduced by the independent re-check");
    let mut m = base_method(ctx.model, Some(result.samples));
    m.algorithm = "sampled and structured (wall-before-goal) configurations: barrier input ~0 while the nominal is not, away from the goal, wall on the straight way to the goal, no roadmap route".into();
    let o = Obligation::new(
        ObligationId::barrier(team, BarrierClaim::DeadlockPrecondition),
        "no reachable configuration leaves a robot stopped by a wall between it and its goal without a roadmap route (section 3.4)".into(),
        status,
        m,
        evidence,
    )
    .with_plan_path("controller");
    written(ctx, o, name, "deadlock-precondition", entries)
}

fn roadmap_obligation(ctx: &Ctx<'_>, rm: &RoadmapModel, result: &CampaignResult) -> Written {
    let model = ctx.model;
    let team = model.team_name();
    let faults = rm.clearance_faults(model);
    let mut blind_moves = Vec::new();
    for mi in 0..model.moves.len() {
        let pair = model.move_pair(mi);
        if rm.pair(pair).is_none_or(|gs| gs.iter().any(|g| g.goal_sees.is_empty())) {
            blind_moves.push(move_ref(model, mi));
        }
    }
    let cov = result.coverage.clone().unwrap_or_default();
    let mut entries = Vec::new();
    for &k in &cov.first_failures {
        if let Some(c) = campaign::generate(model, &ctx.cs, k) {
            let r = rounded(&c);
            let g = model.moves[r.move_index].group;
            let i = model.roster.first_robot(g).unwrap_or(0);
            let covered = rm.covers(model, r.robots[i], r.occupancy[g]);
            let mut entry = bare_entry(ctx, Some(k), "sampled", &r, EntryRecheck { confirmed: !covered, margin: None, reason: None });
            entry.start = Some(model.roster.robot(i).name.clone());
            entries.push(entry);
        }
    }
    let confirmed = entries.iter().filter(|e| e.recheck.confirmed).count() as u64;
    // Static faults refute on their own: they need no reachable configuration.
    let status = if !faults.is_empty() || !blind_moves.is_empty() {
        Status::Refuted
    } else {
        campaign_status(ctx, ctx.max_bound, cov.failures, confirmed, "uncovered starts were not reproduced by the re-check")
    };
    let name = file_name(team, "roadmap-coverage");
    let first_failures = (!entries.is_empty()).then(|| FailureFile { file: name.clone(), listed: entries.len() as u64, confirmed });
    let evidence = Evidence::RoadmapCoverage(RoadmapCoverageEvidence {
        nodes: rm.nodes.len() as u64,
        edges: rm.edges.len() as u64,
        clearance_faults: faults.iter().map(|f| ClearanceFaultRecord { what: f.what.clone(), clearance: round(f.clearance) }).collect(),
        moves_whose_goal_sees_no_node: blind_moves,
        bound: bound(cov.checked, cov.failures, ctx.conf),
        first_failures,
    });
    let mut m = Method::new("roadmap nodes and edges against static clearance; per move, components of the edges inside the move's two regions; sampled starts of the moving group must see a node of a component the goal sees");
    m.samples = Some(result.samples);
    m.assumptions = base_method(model, None).assumptions;
    let o = Obligation::new(
        ObligationId::barrier(team, BarrierClaim::RoadmapCoverage),
        "the roadmap keeps safety_distance from walls, stays inside each move's two regions and connects every sampled start to the goal"
            .into(),
        status,
        m,
        evidence,
    )
    .with_plan_path("roadmap");
    written(ctx, o, name, "roadmap-coverage", entries)
}
