//! The `barrier/<team>/sampled/...`, `worst-case/...`, `deadlock-precondition`
//! and `roadmap-coverage` obligations of one team, built
//! from `crate::barrier::{campaign, worst_case, deadlock}`, with their
//! counterexample files.
//!
//! Verdicts (a decision, documented here):
//! - `sampled/<property>`: `statistical` with the Clopper-Pearson upper bound
//!   on the failure probability under the sampling distribution (undecided
//!   samples count as failures in the bound); `refuted` when a sampled failure
//!   survives the independent re-check ([`recheck_counterexample`]: rounded
//!   configuration read back from the file, re-solved with the other solver);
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
//! each holds `configurations` that [`recheck_counterexample`] can replay.
//! Every float is rounded by `cert::model::round`; margins of magnitude below
//! 1e-12 are reported as 0 (solver rounding noise, not a finding).

use crate::barrier::campaign::{self, CampaignResult, CampaignSettings, Stratum};
use crate::barrier::clopper_pearson_upper;
use crate::barrier::configuration::{evaluate, Config, Draws, Evaluation, Property, PropertyStatus, TeamModel};
use crate::barrier::constraints::{BoxSide, JointKind, RowKind};
use crate::barrier::controller::{fallback_text, Solver};
use crate::barrier::deadlock::RoadmapModel;
use crate::barrier::exact_qp::FarkasCertificate;
use crate::barrier::joint_farkas::JointFarkas;
use crate::barrier::worst_case::{self, SearchResult, SearchSettings};
use crate::cert::evidence::{
    BarrierCounterexample, Bound, BoxSideRecord, ClearanceFaultRecord, Configuration, ConfigurationEntry, DeadlockPreconditionEvidence,
    EntryRecheck, Evidence, FailureFile, FarkasEvidence, FarkasTermRecord, GroupOccupancy, JointFarkasEvidence, JointFarkasTermRecord,
    JointRowSource, MoveRef, PlacedObstacle, PlacedRobot, RoadmapCoverageEvidence, RowSource, SampledEvidence, StratumEvidence,
    WorstCaseEvidence, WorstCaseSearch, WorstMargin,
};
use crate::cert::model::{point, round, Method, Obligation, ObligationId, Status, StopKind, StopReason};
use crate::geom::Vec2;
use crate::ids::BarrierClaim;
use crate::limits::{Budget, Limit};
use crate::plan::{ControllerMode, Plan};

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

fn rounded(c: &Config) -> Config {
    let r = |p: &Vec2| Vec2::new(round(p.x), round(p.y));
    let all = |v: &[Vec2]| v.iter().map(r).collect();
    Config {
        move_index: c.move_index,
        occupancy: c.occupancy.clone(),
        robots: all(&c.robots),
        obstacles: all(&c.obstacles),
        deployed: c.deployed.as_ref().map(|w| Draws {
            errors: all(&w.errors),
            previous: all(&w.previous),
            headings: w.headings.iter().map(|&t| round(t)).collect(),
            obstacle_errors: all(&w.obstacle_errors),
            obstacle_previous: all(&w.obstacle_previous),
        }),
    }
}

/// The certificate's name for a controller row kind, written out variant by
/// variant so that renaming one in the controller changes no certificate byte.
fn row_source(kind: RowKind) -> RowSource {
    match kind {
        RowKind::Robot { j } => RowSource::Robot(j),
        RowKind::Obstacle { j } => RowSource::Obstacle(j),
        RowKind::Wall { segment } => RowSource::Wall(segment),
        RowKind::Disc { k } => RowSource::Disc(k),
        RowKind::RegionBoundary { segment } => RowSource::RegionBoundary(segment),
        RowKind::SpeedBox { side } => RowSource::SpeedBox(match side {
            BoxSide::XMax => BoxSideRecord::XMax,
            BoxSide::XMin => BoxSideRecord::XMin,
            BoxSide::YMax => BoxSideRecord::YMax,
            BoxSide::YMin => BoxSideRecord::YMin,
        }),
    }
}

fn farkas_view(model: &TeamModel, robot: usize, c: &FarkasCertificate) -> FarkasEvidence {
    FarkasEvidence {
        robot: model.robot_names[robot].clone(),
        margin: round(c.margin()),
        terms: c
            .terms
            .iter()
            .map(|t| FarkasTermRecord { row: row_source(t.row.kind), a: point(t.row.a), b: round(t.row.b), y: round(t.y) })
            .collect(),
    }
}

fn joint_farkas_view(model: &TeamModel, c: &JointFarkas) -> JointFarkasEvidence {
    let name = |i: usize| model.robot_names.get(i).cloned().unwrap_or_else(|| format!("robot {i}"));
    JointFarkasEvidence {
        margin: round(c.margin()),
        terms: c
            .terms
            .iter()
            .map(|(r, y)| JointFarkasTermRecord {
                row: match r.kind {
                    JointKind::Pair { .. } => JointRowSource::Pair,
                    JointKind::Own { kind, .. } => JointRowSource::Own(row_source(kind)),
                },
                robot: name(r.i),
                a: point(r.a_i),
                other: r.other.map(|(j, _)| name(j)),
                a_other: r.other.map(|(_, a)| point(a)),
                b: round(r.b),
                y: round(*y),
            })
            .collect(),
    }
}

fn move_ref(model: &TeamModel, move_index: usize) -> MoveRef {
    let mv = &model.moves[move_index];
    MoveRef {
        group: model.group_names[mv.group].clone(),
        from: model.state_names[mv.group][mv.from_state].clone(),
        to: model.state_names[mv.group][mv.to_state].clone(),
    }
}

/// A configuration as the certificate shows it (region and state names, rounded positions).
pub fn config_view(model: &TeamModel, c: &Config) -> Configuration {
    let w = c.deployed.as_ref();
    let region = |r: usize| model.compiled.region_names[r].clone();
    Configuration {
        mv: move_ref(model, c.move_index),
        occupancy: c
            .occupancy
            .iter()
            .enumerate()
            .map(|(g, &(a, b))| GroupOccupancy { group: model.group_names[g].clone(), from: region(a), to: region(b) })
            .collect(),
        robots: c
            .robots
            .iter()
            .enumerate()
            .map(|(i, p)| PlacedRobot {
                name: model.robot_names[i].clone(),
                group: model.group_names[model.group_of[i]].clone(),
                position: point(*p),
                estimate_error: w.map(|w| point(w.errors[i])),
                previous_velocity: w.map(|w| point(w.previous[i])),
                heading: w
                    .zip(model.deployed.as_ref())
                    .filter(|(_, d)| d.models[model.group_of[i]].unicycle().is_some())
                    .map(|(w, _)| round(w.headings[i])),
            })
            .collect(),
        obstacles: c
            .obstacles
            .iter()
            .enumerate()
            .map(|(j, p)| PlacedObstacle {
                name: model.compiled.obstacles[j].name.clone(),
                position: point(*p),
                estimate_error: w.map(|w| point(w.obstacle_errors[j])),
                previous_velocity: w.map(|w| point(w.obstacle_previous[j])),
            })
            .collect(),
    }
}

fn parse_config(model: &TeamModel, v: &Configuration) -> Option<Config> {
    let g = model.group_names.iter().position(|n| *n == v.mv.group)?;
    let state = |name: &str| model.state_names[g].iter().position(|n| n == name);
    let (from, to) = (state(&v.mv.from)?, state(&v.mv.to)?);
    let move_index = model.moves.iter().position(|m| m.group == g && m.from_state == from && m.to_state == to)?;
    let region = |x: &str| model.compiled.region_names.iter().position(|n| n == x);
    let occupancy = v.occupancy.iter().map(|o| Some((region(&o.from)?, region(&o.to)?))).collect::<Option<Vec<_>>>()?;
    let pos = |p: &[f64; 2]| Vec2::new(p[0], p[1]);
    let or_zero = |p: &Option<[f64; 2]>| p.as_ref().map_or(Vec2::zeros(), pos);
    let robots = v.robots.iter().map(|r| pos(&r.position)).collect();
    let obstacles = v.obstacles.iter().map(|o| pos(&o.position)).collect();
    // A plan as deployed reads its draws (absent ones are zero); an ideal plan has none.
    let deployed = model.deployed.as_ref().map(|_| Draws {
        errors: v.robots.iter().map(|r| or_zero(&r.estimate_error)).collect(),
        previous: v.robots.iter().map(|r| or_zero(&r.previous_velocity)).collect(),
        headings: v.robots.iter().map(|r| r.heading.unwrap_or(0.0)).collect(),
        obstacle_errors: v.obstacles.iter().map(|o| or_zero(&o.estimate_error)).collect(),
        obstacle_previous: v.obstacles.iter().map(|o| or_zero(&o.previous_velocity)).collect(),
    });
    Some(Config { move_index, occupancy, robots, obstacles, deployed })
}

/// What the independent re-check says about one configuration and property.
#[derive(Clone, Debug, PartialEq)]
pub enum ConfigurationRecheck {
    /// The violation is reproduced (feasible: with a verifying Farkas certificate).
    Confirmed { margin: f64 },
    /// The re-solve shows no violation (or the configuration breaks a placement rule).
    NotReproduced { reason: String },
}

/// Re-checks one configuration: placement rules, then the re-check solver
/// ([`Solver::Recheck`]) on the configuration as given (already rounded).
pub fn recheck(model: &TeamModel, c: &Config, property: Property) -> ConfigurationRecheck {
    if !model.valid(c) {
        return ConfigurationRecheck::NotReproduced { reason: "the configuration breaks a placement rule".into() };
    }
    let e = evaluate(model, c, Solver::Recheck);
    let ch = e.checks[property.index()];
    let ok = ch.status == PropertyStatus::Fails
        && (property != Property::Feasible
            || (!e.certificates.is_empty() && e.certificates.iter().all(|(_, c)| c.verifies()))
            || e.joint_certificate.as_ref().is_some_and(JointFarkas::verifies));
    if ok {
        ConfigurationRecheck::Confirmed { margin: ch.margin }
    } else {
        ConfigurationRecheck::NotReproduced { reason: format!("re-solve gives {:?} with margin {}", ch.status, round(ch.margin)) }
    }
}

/// Re-checks a deadlock configuration: a robot stopped with a wall before its goal, uncovered.
fn recheck_deadlock(model: &TeamModel, roadmap: Option<&RoadmapModel>, c: &Config) -> bool {
    if !model.valid(c) {
        return false;
    }
    let e = evaluate(model, c, Solver::Recheck);
    deadlocked(model, roadmap, c, &e)
}

fn deadlocked(model: &TeamModel, roadmap: Option<&RoadmapModel>, c: &Config, e: &Evaluation) -> bool {
    e.stopped
        .iter()
        .any(|i| e.wall_blocked.contains(i) && !roadmap.is_some_and(|r| r.covers(model, c.robots[*i], c.occupancy[model.group_of[*i]])))
}

/// Replays a counterexample file written by [`barrier_obligations`]: one
/// [`ConfigurationRecheck`] per configuration (`None` if the file or the team does not parse).
pub fn recheck_counterexample(plan: &Plan, team_index: usize, text: &str) -> Option<Vec<ConfigurationRecheck>> {
    let model = TeamModel::new(plan, team_index, None)?;
    let doc: BarrierCounterexample = serde_json::from_str(text).ok()?;
    let property = Property::from_name(&doc.property)?;
    let mut out = Vec::new();
    for entry in &doc.configurations {
        // Moves unreachable under `None` do not exist: the static model has every transition.
        let c = parse_config(&model, &entry.configuration)?;
        out.push(recheck(&model, &c, property));
    }
    Some(out)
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
        let missing: Vec<&str> = ctx.model.guests.iter().filter(|g| g.occupancies.is_none()).map(|g| g.team.as_str()).collect();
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
        let robots = (model.own_robots..model.robots()).filter(|&i| g.groups.contains(&model.group_of[i])).count();
        let alpha = g.groups.clone().next().map_or(0.0, |k| model.group_alpha[k]);
        m.assumptions.push(format!(
            "the {robots} robots of team {} (alpha = {alpha}) are neighbours in every configuration, {} (teams are independent, \
             so the joint occupancies are the product), with their own rows and the alpha_i/(alpha_i+alpha_j) split",
            g.team,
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
        team: ctx.model.team.clone(),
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
    e.robot = ch.robot.map(|i| ctx.model.robot_names[i].clone());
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

/// The barrier obligations of `plan.teams[team_index]` and their files; see the module comment.
pub fn barrier_obligations(plan: &Plan, team_index: usize, s: &BarrierSettings) -> (Vec<Obligation>, Vec<(String, String)>) {
    if team_index >= plan.teams.len() {
        return (Vec::new(), Vec::new());
    }
    let all: Vec<_> =
        plan.teams.iter().map(|t| crate::skeleton::reachable_occupancies(t, plan.workspace.regions.len(), &s.budget)).collect();
    let why = all[team_index].as_ref().err().cloned().unwrap_or_default();
    let of: Vec<Option<&[Vec<(usize, usize)>]>> = all.iter().map(|r| r.as_ref().ok().map(|v| v.as_slice())).collect();
    let (o, f, _) = barrier_obligations_from(plan, team_index, &of, &why, s, CampaignSource::All);
    (o, f)
}

/// Where a team's sampling campaign comes from.
#[derive(Clone, Debug)]
pub enum CampaignSource {
    /// Every sample number the settings ask for.
    All,
    /// The `index`-th of `count` disjoint ranges of them (1-based; `verify --shard`).
    Shard { index: u64, count: u64 },
    /// Counts already drawn: the shards' campaigns, in sample order, merged here.
    Given(Vec<CampaignResult>),
}

/// The sample numbers `index` of `count` covers out of `0..total`: the
/// ranges of `1..=count` are disjoint, ascending and cover `0..total`.
pub fn shard_range(index: u64, count: u64, total: u64) -> std::ops::Range<u64> {
    let at = |k: u64| (u128::from(total) * u128::from(k) / u128::from(count.max(1))) as u64;
    at(index.saturating_sub(1))..at(index)
}

/// As [`barrier_obligations`], with every team's reachable occupancies
/// given (`reachable[k]` for `plan.teams[k]`; `None`: not known, so that
/// team's other groups may be anywhere their controllers allow and a
/// failure is not shown reachable) and the campaign from `source`; also
/// returns the campaign's range and counts (`None` when the team has nothing to sample).
pub fn barrier_obligations_from(
    plan: &Plan,
    team_index: usize,
    reachable: &[Option<&[Vec<(usize, usize)>]>],
    why_unreachable: &str,
    s: &BarrierSettings,
    source: CampaignSource,
) -> (Vec<Obligation>, Vec<(String, String)>, Option<(std::ops::Range<u64>, CampaignResult)>) {
    let Some(mut model) = TeamModel::new(plan, team_index, reachable.get(team_index).copied().flatten()) else {
        return (Vec::new(), Vec::new(), None);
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
    let team = model.team.clone();
    let (range, result) = match source {
        CampaignSource::All => (0..ctx.cs.samples, campaign::run(&model, roadmap.as_ref(), &ctx.cs, &s.budget)),
        CampaignSource::Shard { index, count } => {
            let range = shard_range(index, count, ctx.cs.samples);
            (range.clone(), campaign::run_range(&model, roadmap.as_ref(), &ctx.cs, range, &s.budget))
        }
        CampaignSource::Given(parts) => (0..ctx.cs.samples, campaign::merge(&parts, &ctx.cs)),
    };
    ctx.cut = result.cut;
    ctx.drawn = result.samples;
    let sampled_worst: Vec<Vec<Config>> =
        result.properties.iter().map(|t| t.worst.iter().filter_map(|&(_, k)| campaign::generate(&model, &ctx.cs, k)).collect()).collect();
    let search = worst_case::search(&model, &search_settings(team_index, s), &sampled_worst);
    let mut obligations = Vec::new();
    let mut files = Vec::new();
    for (k, &p) in Property::ALL.iter().enumerate() {
        let (o, f) = sampled_obligation(&ctx, &result, &search, k, p);
        obligations.push(o);
        files.extend(f);
    }
    for (k, &p) in Property::ALL.iter().enumerate() {
        if let Some(f) = &search.worst[k] {
            if f.status != PropertyStatus::Fails {
                continue;
            }
            let (v, confirmed) = entry(&ctx, None, &f.origin, &f.config, p);
            if !confirmed {
                continue;
            }
            let name = file_name(&team, &format!("worst-case-{}", p.name()));
            files.push((name.clone(), failure_file(&ctx, p.name(), vec![v])));
            let mut m = base_method(&model, None);
            m.algorithm = "structured worst cases and seeded local search minimizing the margin".into();
            let evidence = Evidence::WorstCase(WorstCaseEvidence {
                margin: round(f.margin),
                origin: f.origin.clone(),
                structured_cases: search.structured_cases as u64,
                evaluations: search.evaluations as u64,
                counterexample: name.clone(),
            });
            let o = Obligation::new(
                ObligationId::barrier(&team, BarrierClaim::WorstCase(p)),
                claim(ctx.model, p),
                refuted_if_reachable(&ctx),
                m,
                evidence,
            );
            obligations.push(o.with_files(vec![name]).with_plan_path("controller"));
        }
    }
    let (o, f) = deadlock_obligation(&ctx, &result, &search);
    obligations.push(o);
    files.extend(f);
    if let Some(rm) = roadmap.as_ref() {
        let (o, f) = roadmap_obligation(&ctx, rm, &result);
        obligations.push(o);
        files.extend(f);
    }
    (obligations, files, Some((range, result)))
}

fn sampled_obligation(
    ctx: &Ctx<'_>,
    result: &CampaignResult,
    search: &SearchResult,
    k: usize,
    p: Property,
) -> (Obligation, Option<(String, String)>) {
    let team = &ctx.model.team;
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
                    not_placed: (t.samples > 0 && t.placement_failures == t.samples).then(|| ctx.model.why_not_placed(*st)),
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
    if entries.is_empty() {
        (o, None)
    } else {
        (o.with_files(vec![name.clone()]), Some((name, failure_file(ctx, p.name(), entries))))
    }
}

fn deadlock_obligation(ctx: &Ctx<'_>, result: &CampaignResult, search: &SearchResult) -> (Obligation, Option<(String, String)>) {
    let team = &ctx.model.team;
    let d = &result.deadlock_faults;
    let mut entries = Vec::new();
    let mut confirmed = 0u64;
    let mut push = |c: &Config, sample: Option<u64>, origin: &str, entries: &mut Vec<ConfigurationEntry>| {
        let r = rounded(c);
        let ok = recheck_deadlock(ctx.model, ctx.roadmap, &r);
        confirmed += ok as u64;
        let e = evaluate(ctx.model, &r, Solver::Primary);
        let mut entry = bare_entry(ctx, sample, origin, &r, EntryRecheck { confirmed: ok, margin: None, reason: None });
        entry.stopped = e.stopped.iter().filter(|i| e.wall_blocked.contains(i)).map(|&i| ctx.model.robot_names[i].clone()).collect();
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
    if entries.is_empty() {
        (o, None)
    } else {
        (o.with_files(vec![name.clone()]), Some((name, failure_file(ctx, "deadlock-precondition", entries))))
    }
}

fn roadmap_obligation(ctx: &Ctx<'_>, rm: &RoadmapModel, result: &CampaignResult) -> (Obligation, Option<(String, String)>) {
    let model = ctx.model;
    let team = &model.team;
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
            let i = model.group_of.iter().position(|&x| x == g).unwrap_or(0);
            let covered = rm.covers(model, r.robots[i], r.occupancy[g]);
            let mut entry = bare_entry(ctx, Some(k), "sampled", &r, EntryRecheck { confirmed: !covered, margin: None, reason: None });
            entry.start = Some(model.robot_names[i].clone());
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
    if entries.is_empty() {
        (o, None)
    } else {
        (o.with_files(vec![name.clone()]), Some((name, failure_file(ctx, "roadmap-coverage", entries))))
    }
}
