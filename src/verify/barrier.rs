//! The `barrier/<team>/sampled/...`, `worst-case/...`, `deadlock-precondition`
//! and `roadmap-coverage` obligations of one team (issue items 4-6), built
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
//!   nominal input was safe.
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

use serde_json::{json, Value};

use crate::barrier::campaign::{self, CampaignResult, CampaignSettings};
use crate::barrier::configuration::{evaluate, Config, Evaluation, Property, Solver, Status, TeamModel, PROPERTIES};
use crate::barrier::deadlock::RoadmapModel;
use crate::barrier::exact_qp::FarkasCertificate;
use crate::barrier::sampling::clopper_pearson_upper;
use crate::barrier::worst_case::{self, SearchResult, SearchSettings};
use crate::cert::model::{point, round, Method, Obligation, Verdict};
use crate::geom::Vec2;
use crate::plan::{ControllerMode, Plan};

/// For one team: the reachable global occupancies found by the temporal check:
/// each entry has, per group of the team (in team order), (from_region, to_region) indices —
/// equal when the group is AT a state, different when MOVING between them.
pub struct Reachable {
    pub occupancies: Vec<Vec<(usize, usize)>>,
}

pub struct BarrierSettings {
    pub seed: u64,
    pub samples: u64,
    pub confidence: f64,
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

fn campaign_settings(team_index: usize, mode: ControllerMode, s: &BarrierSettings) -> CampaignSettings {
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
    Config {
        move_index: c.move_index,
        occupancy: c.occupancy.clone(),
        robots: c.robots.iter().map(r).collect(),
        obstacles: c.obstacles.iter().map(r).collect(),
    }
}

fn certificate_json(model: &TeamModel, robot: usize, c: &FarkasCertificate) -> Value {
    json!({
        "robot": model.robot_names[robot],
        "margin": round(c.margin()),
        "terms": c.terms.iter().map(|t| json!({
            "row": format!("{:?}", t.row.kind),
            "a": point(t.row.a),
            "b": round(t.row.b),
            "y": round(t.y),
        })).collect::<Vec<_>>(),
    })
}

/// A configuration as JSON (region and state names, rounded positions).
pub fn config_json(model: &TeamModel, c: &Config) -> Value {
    let mv = &model.moves[c.move_index];
    let region = |r: usize| model.region_names[r].clone();
    json!({
        "move": {
            "group": model.group_names[mv.group],
            "from": model.state_names[mv.group][mv.from_state],
            "to": model.state_names[mv.group][mv.to_state],
        },
        "occupancy": c.occupancy.iter().enumerate().map(|(g, &(a, b))| json!({
            "group": model.group_names[g], "from": region(a), "to": region(b)
        })).collect::<Vec<_>>(),
        "robots": c.robots.iter().enumerate().map(|(i, p)| json!({
            "name": model.robot_names[i], "group": model.group_names[model.group_of[i]], "position": point(*p)
        })).collect::<Vec<_>>(),
        "obstacles": c.obstacles.iter().enumerate().map(|(j, p)| json!({
            "name": model.obstacle_names[j], "position": point(*p)
        })).collect::<Vec<_>>(),
    })
}

fn parse_config(model: &TeamModel, v: &Value) -> Option<Config> {
    let mv = v.get("move")?;
    let gname = mv.get("group")?.as_str()?;
    let g = model.group_names.iter().position(|n| n == gname)?;
    let state = |k: &str| model.state_names[g].iter().position(|n| Some(n.as_str()) == mv.get(k).and_then(|x| x.as_str()));
    let (from, to) = (state("from")?, state("to")?);
    let move_index = model.moves.iter().position(|m| m.group == g && m.from_state == from && m.to_state == to)?;
    let region = |x: &Value| model.region_names.iter().position(|n| Some(n.as_str()) == x.as_str());
    let occupancy = v
        .get("occupancy")?
        .as_array()?
        .iter()
        .map(|o| Some((region(o.get("from")?)?, region(o.get("to")?)?)))
        .collect::<Option<Vec<_>>>()?;
    let pos = |x: &Value| -> Option<Vec2> {
        let a = x.get("position")?.as_array()?;
        Some(Vec2::new(a.first()?.as_f64()?, a.get(1)?.as_f64()?))
    };
    let robots = v.get("robots")?.as_array()?.iter().map(pos).collect::<Option<Vec<_>>>()?;
    let obstacles = v.get("obstacles")?.as_array()?.iter().map(pos).collect::<Option<Vec<_>>>()?;
    Some(Config { move_index, occupancy, robots, obstacles })
}

/// What the independent re-check says about one configuration and property.
#[derive(Clone, Debug, PartialEq)]
pub enum Recheck {
    /// The violation is reproduced (feasible: with a verifying Farkas certificate).
    Confirmed { margin: f64 },
    /// The re-solve shows no violation (or the configuration breaks a placement rule).
    NotReproduced { reason: String },
}

/// Re-checks one configuration: placement rules, then the re-check solver
/// ([`Solver::Recheck`]) on the configuration as given (already rounded).
pub fn recheck(model: &TeamModel, c: &Config, property: Property) -> Recheck {
    if !model.valid(c) {
        return Recheck::NotReproduced { reason: "the configuration breaks a placement rule".into() };
    }
    let e = evaluate(model, c, Solver::Recheck);
    let ch = e.checks[property.index()];
    let ok = ch.status == Status::Fails
        && (property != Property::Feasible || (!e.certificates.is_empty() && e.certificates.iter().all(|(_, c)| c.verifies())));
    if ok {
        Recheck::Confirmed { margin: ch.margin }
    } else {
        Recheck::NotReproduced { reason: format!("re-solve gives {:?} with margin {}", ch.status, round(ch.margin)) }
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
/// [`Recheck`] per configuration (`None` if the file or the team does not parse).
pub fn recheck_counterexample(plan: &Plan, team_index: usize, text: &str) -> Option<Vec<Recheck>> {
    let model = TeamModel::new(plan, team_index, None)?;
    let v: Value = serde_json::from_str(text).ok()?;
    let property = Property::from_name(v.get("property")?.as_str()?)?;
    let configs = v.get("configurations")?.as_array()?;
    let mut out = Vec::new();
    for entry in configs {
        // Moves unreachable under `None` do not exist: the static model has every transition.
        let c = parse_config(&model, entry.get("configuration")?)?;
        out.push(recheck(&model, &c, property));
    }
    Some(out)
}

fn file_name(team: &str, what: &str) -> String {
    format!("barrier-{team}-{what}.json")
}

fn ob(id: String, claim: String, verdict: Verdict, method: Method, evidence: Value) -> Obligation {
    Obligation { id, family: "barrier".into(), claim, verdict, reason: None, method, evidence, files: Vec::new(), plan_path: None }
}

fn claim(p: Property) -> &'static str {
    match p {
        Property::Feasible => "every robot's barrier QP has a solution in every reachable configuration",
        Property::RowsHold => "the controller's input satisfies every barrier row and the speed box",
        Property::StepSafe => "one control period under the worst obstacle motion keeps every h >= 0",
        Property::RegionInvariant => "one control period keeps every robot D_s from its virtual walls and out of forbidden regions",
        Property::NominalKept => "a robot whose nominal input is safe gets the nominal input",
    }
}

fn base_method(model: &TeamModel, samples: Option<u64>) -> Method {
    let mut m = Method::new(match model.mode {
        ControllerMode::Decentralized => {
            "seeded sampling of reachable configurations; exact 2-variable QP per robot (active-set enumeration, Farkas certificates)"
        }
        ControllerMode::Centralized => "seeded sampling of reachable configurations; centralized 2N QP, accepted after residual re-check",
    });
    m.solver = Some(match model.mode {
        ControllerMode::Decentralized => "exact active-set (re-check: clarabel)".into(),
        ControllerMode::Centralized => "clarabel (re-check: clarabel from the rounded configuration, exact Farkas certificates)".into(),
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
    m.assumptions
        .push("only this team's robots share the workspace; dynamic obstacles anywhere in the boundary at least D_s from robots".into());
    m
}

struct Ctx<'a> {
    model: &'a TeamModel,
    roadmap: Option<&'a RoadmapModel>,
    cs: CampaignSettings,
    requested: u64,
    conf: f64,
}

fn failure_file(ctx: &Ctx<'_>, property: &str, entries: Vec<Value>) -> String {
    serde_json::to_string_pretty(&json!({
        "plan": ctx.model.plan_name,
        "team": ctx.model.team,
        "property": property,
        "configurations": entries,
    }))
    .unwrap_or_default()
}

/// Entry for a counterexample file; re-checks from the rounded configuration.
fn entry(ctx: &Ctx<'_>, sample: Option<u64>, origin: &str, c: &Config, property: Property) -> (Value, bool) {
    let r = rounded(c);
    let primary = evaluate(ctx.model, &r, Solver::Primary);
    let rc = recheck(ctx.model, &r, property);
    let confirmed = matches!(rc, Recheck::Confirmed { .. });
    let ch = primary.checks[property.index()];
    let v = json!({
        "sample": sample,
        "origin": origin,
        "configuration": config_json(ctx.model, &r),
        "margin": round(ch.margin),
        "robot": ch.robot.map(|i| ctx.model.robot_names[i].clone()),
        "inputs": primary.inputs.iter().map(|u| point(*u)).collect::<Vec<_>>(),
        "farkas": primary.certificates.iter().map(|(i, c)| certificate_json(ctx.model, *i, c)).collect::<Vec<_>>(),
        "recheck": match &rc { Recheck::Confirmed { margin } => json!({"confirmed": true, "margin": round(*margin)}),
                               Recheck::NotReproduced { reason } => json!({"confirmed": false, "reason": reason}) },
    });
    (v, confirmed)
}

fn worst_case_json(search: &SearchResult, k: usize) -> Value {
    match &search.worst[k] {
        Some(f) => json!({
            "structured_cases": search.structured_cases,
            "evaluations": search.evaluations,
            "worst_margin": margin(f.margin),
            "worst_origin": f.origin,
            "violation_found": f.status == Status::Fails,
        }),
        None => {
            json!({ "structured_cases": search.structured_cases, "evaluations": search.evaluations, "worst_margin": null })
        }
    }
}

/// The barrier obligations of `plan.teams[team_index]` and their files; see the module comment.
pub fn barrier_obligations(
    plan: &Plan,
    team_index: usize,
    reachable: Option<&Reachable>,
    s: &BarrierSettings,
) -> (Vec<Obligation>, Vec<(String, String)>) {
    let Some(model) = TeamModel::new(plan, team_index, reachable.map(|r| r.occupancies.as_slice())) else {
        return (Vec::new(), Vec::new());
    };
    let roadmap = plan.roadmap.as_ref().map(|r| RoadmapModel::new(&model, r));
    let ctx = Ctx {
        model: &model,
        roadmap: roadmap.as_ref(),
        cs: campaign_settings(team_index, model.mode, s),
        requested: s.samples,
        conf: s.confidence,
    };
    let team = model.team.clone();
    let result = campaign::run(&model, roadmap.as_ref(), &ctx.cs);
    let sampled_worst: Vec<Vec<Config>> =
        result.properties.iter().map(|t| t.worst.iter().filter_map(|&(_, k)| campaign::generate(&model, &ctx.cs, k)).collect()).collect();
    let search = worst_case::search(&model, &search_settings(team_index, s), &sampled_worst);
    let mut obligations = Vec::new();
    let mut files = Vec::new();
    for (k, &p) in PROPERTIES.iter().enumerate() {
        let (o, f) = sampled_obligation(&ctx, &result, &search, k, p);
        obligations.push(o);
        files.extend(f);
    }
    for (k, &p) in PROPERTIES.iter().enumerate() {
        if let Some(f) = &search.worst[k] {
            if f.status != Status::Fails {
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
            let mut o = ob(
                format!("barrier/{team}/worst-case/{}", p.name()),
                claim(p).into(),
                Verdict::Refuted,
                m,
                json!({
                    "margin": round(f.margin),
                    "origin": f.origin,
                    "structured_cases": search.structured_cases,
                    "evaluations": search.evaluations,
                    "counterexample": name,
                }),
            );
            o.files.push(name);
            obligations.push(o);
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
    (obligations, files)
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
    let bound = clopper_pearson_upper(t.failures + t.undecided, t.checked, ctx.conf);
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
    let mut evidence = json!({
        "samples": result.samples,
        "samples_requested": ctx.requested,
        "placement_failures": result.placement_failures,
        "moves": ctx.model.moves.len(),
        "unreachable_moves": ctx.model.unreachable_moves,
        "checked": t.checked,
        "failures": t.failures,
        "undecided": t.undecided,
        "confidence": round(ctx.conf),
        "upper_bound": round(bound),
        "worst_margins": t.worst.iter().map(|&(m, s)| json!({"margin": margin(m), "sample": s})).collect::<Vec<_>>(),
        "worst_case": worst_case_json(search, k),
    });
    let verdict = if t.failures == 0 {
        Verdict::Statistical
    } else if confirmed > 0 {
        Verdict::Refuted
    } else {
        Verdict::Inconclusive
    };
    let mut o = ob(
        format!("barrier/{team}/sampled/{}", p.name()),
        claim(p).into(),
        verdict,
        base_method(ctx.model, Some(result.samples)),
        Value::Null,
    );
    if result.samples < ctx.requested {
        o.method.assumptions.push(format!(
            "centralized mode: {} of the {} requested samples (cap {CENTRALIZED_SAMPLE_CAP} per team, for time)",
            result.samples, ctx.requested
        ));
    }
    if verdict == Verdict::Inconclusive {
        o.reason = Some("sampled failures were not reproduced by the independent re-check".into());
    }
    let file = if entries.is_empty() {
        None
    } else {
        evidence["first_failures"] = json!(name);
        evidence["confirmed_failures"] = json!(confirmed);
        o.files.push(name.clone());
        Some((name, failure_file(ctx, p.name(), entries)))
    };
    o.evidence = evidence;
    (o, file)
}

fn deadlock_obligation(ctx: &Ctx<'_>, result: &CampaignResult, search: &SearchResult) -> (Obligation, Option<(String, String)>) {
    let team = &ctx.model.team;
    let d = &result.deadlock_faults;
    let mut entries = Vec::new();
    let mut confirmed = 0u64;
    let mut push = |c: &Config, sample: Option<u64>, origin: &str, entries: &mut Vec<Value>| {
        let r = rounded(c);
        let ok = recheck_deadlock(ctx.model, ctx.roadmap, &r);
        confirmed += ok as u64;
        let e = evaluate(ctx.model, &r, Solver::Primary);
        entries.push(json!({
            "sample": sample,
            "origin": origin,
            "configuration": config_json(ctx.model, &r),
            "stopped": e.stopped.iter().filter(|i| e.wall_blocked.contains(i)).map(|&i| ctx.model.robot_names[i].clone()).collect::<Vec<_>>(),
            "recheck": {"confirmed": ok},
        }));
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
    let bound = clopper_pearson_upper(d.failures, d.checked, ctx.conf);
    let name = file_name(team, "deadlock-precondition");
    let mut evidence = json!({
        "samples": result.samples,
        "checked": d.checked,
        "stopped": result.stopped.failures,
        "stopped_behind_wall_unmitigated": d.failures,
        "structured_wall_before_goal_stopped": search.stopped_behind_wall.len(),
        "structured_unmitigated": uncovered.len(),
        "roadmap": ctx.roadmap.is_some(),
        "confidence": round(ctx.conf),
        "upper_bound": round(bound),
    });
    let verdict = if failures == 0 {
        Verdict::Statistical
    } else if confirmed > 0 {
        Verdict::Refuted
    } else {
        Verdict::Inconclusive
    };
    let mut m = base_method(ctx.model, Some(result.samples));
    m.algorithm = "sampled and structured (wall-before-goal) configurations: barrier input ~0 while the nominal is not, away from the goal, wall on the straight way to the goal, no roadmap route".into();
    let mut o = ob(
        format!("barrier/{team}/deadlock-precondition"),
        "no reachable configuration leaves a robot stopped by a wall between it and its goal without a roadmap route (section 3.4)".into(),
        verdict,
        m,
        Value::Null,
    );
    if verdict == Verdict::Inconclusive {
        o.reason = Some("deadlock configurations were not reproduced by the independent re-check".into());
    }
    let file = if entries.is_empty() {
        None
    } else {
        evidence["first_failures"] = json!(name);
        o.files.push(name.clone());
        Some((name, failure_file(ctx, "deadlock-precondition", entries)))
    };
    o.evidence = evidence;
    (o, file)
}

fn roadmap_obligation(ctx: &Ctx<'_>, rm: &RoadmapModel, result: &CampaignResult) -> (Obligation, Option<(String, String)>) {
    let model = ctx.model;
    let team = &model.team;
    let faults = rm.clearance_faults(model);
    let mut blind_moves = Vec::new();
    for mi in 0..model.moves.len() {
        let pair = model.move_pair(mi);
        if rm.pair(pair).is_none_or(|g| g.goal_sees.is_empty()) {
            let mv = &model.moves[mi];
            blind_moves.push(json!({
                "group": model.group_names[mv.group],
                "from": model.state_names[mv.group][mv.from_state],
                "to": model.state_names[mv.group][mv.to_state],
            }));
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
            entries.push(json!({
                "sample": k,
                "configuration": config_json(model, &r),
                "start": model.robot_names[i],
                "recheck": {"confirmed": !covered},
            }));
        }
    }
    let confirmed = entries.iter().filter(|e| e["recheck"]["confirmed"] == json!(true)).count();
    let bound = clopper_pearson_upper(cov.failures, cov.checked, ctx.conf);
    let verdict = if !faults.is_empty() || !blind_moves.is_empty() || confirmed > 0 {
        Verdict::Refuted
    } else if cov.failures > 0 {
        Verdict::Inconclusive
    } else {
        Verdict::Statistical
    };
    let name = file_name(team, "roadmap-coverage");
    let mut evidence = json!({
        "nodes": rm.nodes.len(),
        "edges": rm.edges.len(),
        "clearance_faults": faults.iter().map(|f| json!({"what": f.what, "clearance": round(f.clearance)})).collect::<Vec<_>>(),
        "moves_whose_goal_sees_no_node": blind_moves,
        "sampled_starts": cov.checked,
        "uncovered_starts": cov.failures,
        "confidence": round(ctx.conf),
        "upper_bound": round(bound),
    });
    let mut m = Method::new("roadmap nodes and edges against static clearance; per move, components of the edges inside the move's two regions; sampled starts of the moving group must see a node of a component the goal sees");
    m.samples = Some(result.samples);
    m.assumptions = base_method(model, None).assumptions;
    let mut o = ob(
        format!("barrier/{team}/roadmap-coverage"),
        "the roadmap keeps safety_distance from walls, stays inside each move's two regions and connects every sampled start to the goal"
            .into(),
        verdict,
        m,
        Value::Null,
    );
    if verdict == Verdict::Inconclusive {
        o.reason = Some("uncovered starts were not reproduced by the re-check".into());
    }
    let file = if entries.is_empty() {
        None
    } else {
        evidence["first_failures"] = json!(name);
        o.files.push(name.clone());
        Some((name, failure_file(ctx, "roadmap-coverage", entries)))
    };
    o.evidence = evidence;
    (o, file)
}

/// Samples per second of the campaign alone on `plan.teams[team]` (a measurement, not a test).
pub fn measure_throughput(plan: &Plan, team: usize) -> f64 {
    let Some(model) = TeamModel::new(plan, team, None) else {
        return 0.0;
    };
    let roadmap = plan.roadmap.as_ref().map(|r| RoadmapModel::new(&model, r));
    let s = BarrierSettings { seed: 1, samples: 20_000, confidence: 0.99 };
    let cs = CampaignSettings { samples: 20_000, ..campaign_settings(team, model.mode, &s) };
    let t0 = std::time::Instant::now();
    let r = campaign::run(&model, roadmap.as_ref(), &cs);
    let secs = t0.elapsed().as_secs_f64();
    std::hint::black_box(r);
    s.samples as f64 / secs.max(1e-9)
}
