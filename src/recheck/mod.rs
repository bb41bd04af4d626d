//! `swarmcheck recheck CERTIFICATE PLAN`: re-establishes the evidence of a
//! certificate without trusting the code that produced it.
//!
//! Shared with the producers: the plan types and parser, and the claim
//! builders of `smt` (which state the proof obligations; z3's command-line
//! tool decides them here, not the producers' z3 calls). Everything that
//! decides a verdict is re-implemented here: the execution semantics
//! (`skeleton_rules`), the LTL semantics (`ltl_semantics`), distances and
//! placements, the Clopper-Pearson bound. File access and running z3 go
//! through [`Environment`], so this module does no I/O of its own.
//!
//! What is re-established, obligation by obligation:
//! - the plan's SHA-256 and name; the overall verdict from the obligations
//!   and the families run; that the certificate lists exactly the
//!   obligations the plan calls for, in the fixed order (so none can be
//!   dropped);
//! - temporal refutations: the lasso is a legal run of the composition from
//!   its initial state, closes, is weakly fair, its listed propositions are
//!   right, and the claim is false on its word; sync deadlocks: the path is
//!   legal and ends where no group can step; deadlock freedom: a fresh
//!   exploration finds none, with the same state count;
//! - geometry: goal distances re-measured and default goals checked against
//!   a grid, capacity demands recomputed from the plan, placements re-checked,
//!   packing bounds recomputed; adjacency and roadmap verdicts must agree with
//!   the faults their evidence lists (the passages are not re-measured);
//! - SMT: each script is regenerated from the plan and must equal the file,
//!   and `z3 FILE` must answer unsat for proved, sat for refuted;
//! - statistics: every Clopper-Pearson bound recomputed from its counts, and
//!   a sampled check can only be statistical, refuted or inconclusive;
//! - QP infeasibility counterexamples: the rows of each Farkas certificate
//!   re-derived from the recorded positions and the combination verified.
//!
//! Not re-established (and so reported as "not re-checked", never as
//! failed): `holds` verdicts of temporal formulas (that would need a second
//! model checker) and the samples of the statistical campaigns beyond their
//! counts and their first failure, when recorded.

pub mod ltl_semantics;
pub mod skeleton_rules;

use std::collections::BTreeSet;

use serde_json::Value;
use sha2::{Digest, Sha256};

use crate::cert::model::{Certificate, Obligation, Verdict};
use crate::geom::{Segment, Vec2};
use crate::plan::{Plan, Team};
use skeleton_rules::{Rules, G};

/// A lasso state as the re-checker reads it: the groups' states and the listed propositions.
type LassoStep = (Vec<G>, Vec<String>);

/// What the re-checker needs from the outside world.
pub trait Environment {
    /// The text of a file named relative to the certificate's output root.
    fn read(&self, rel: &str) -> Option<String>;
    /// Runs the z3 command-line tool on a script; its first output line.
    fn z3(&self, script: &str) -> Result<String, String>;
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Check {
    Confirmed(String),
    NotRechecked(String),
    Failed(String),
}

#[derive(Clone, Debug)]
pub struct Report {
    /// (what, outcome), certificate-level items first, then one per obligation.
    pub items: Vec<(String, Check)>,
}

impl Report {
    pub fn stands(&self) -> bool {
        !self.items.iter().any(|(_, c)| matches!(c, Check::Failed(_)))
    }
}

pub fn recheck(cert: &Certificate, plan: &Plan, plan_bytes: &[u8], env: &dyn Environment) -> Report {
    let mut items = Vec::new();
    let sha = format!("{:x}", Sha256::digest(plan_bytes));
    items.push((
        "plan hash".to_string(),
        if sha == cert.plan.sha256 && cert.plan.name == plan.name {
            Check::Confirmed(format!("SHA-256 {sha}"))
        } else {
            Check::Failed(format!(
                "the plan's SHA-256 is {sha} and its name {}, the certificate says {} and {}",
                plan.name, cert.plan.sha256, cert.plan.name
            ))
        },
    ));
    let any = |v: Verdict| cert.obligations.iter().any(|o| o.verdict == v);
    let all_families = crate::verify::FAMILIES.iter().all(|f| cert.settings.families.iter().any(|g| g == f));
    let expected = if any(Verdict::Refuted) {
        "refuted"
    } else if any(Verdict::Inconclusive) || !all_families {
        "inconclusive"
    } else {
        "certified"
    };
    let actual = serde_json::to_value(cert.verdict).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default();
    items.push((
        "overall verdict".to_string(),
        if actual == expected {
            Check::Confirmed(format!("{actual}, as the obligations and the families run give"))
        } else {
            Check::Failed(format!("the certificate says {actual}, its obligations and families give {expected}"))
        },
    ));
    // Every obligation the plan calls for, for the families run, in the fixed order.
    let listed: Vec<&str> = cert.obligations.iter().map(|o| o.id.as_str()).filter(|id| !id.contains("/worst-case/")).collect();
    let wanted = expected_ids(plan, &cert.settings.families);
    items.push((
        "obligation list".to_string(),
        if listed == wanted.iter().map(String::as_str).collect::<Vec<_>>() {
            Check::Confirmed(format!("all {} obligations the plan calls for, in the fixed order", wanted.len()))
        } else {
            let missing: Vec<&String> = wanted.iter().filter(|w| !listed.contains(&w.as_str())).collect();
            let extra: Vec<&&str> = listed.iter().filter(|l| !wanted.iter().any(|w| w == *l)).collect();
            Check::Failed(format!(
                "the obligations differ from what the plan calls for (missing {missing:?}, unexpected {extra:?}, or out of order)"
            ))
        },
    ));
    let mut ids = BTreeSet::new();
    for o in &cert.obligations {
        if !ids.insert(o.id.clone()) {
            items.push((o.id.clone(), Check::Failed("the obligation id appears twice".into())));
            continue;
        }
        let c = obligation(o, plan, env);
        items.push((o.id.clone(), c));
    }
    Report { items }
}

/// The obligation ids the plan calls for, in certificate order (the optional
/// `barrier/<team>/worst-case/<property>` ones, emitted only when they refute,
/// left out).
pub fn expected_ids(plan: &Plan, families: &[String]) -> Vec<String> {
    let run = |f: &str| families.iter().any(|g| g == f);
    let mut ids = Vec::new();
    if run("geometry") {
        for t in &plan.teams {
            ids.extend(t.groups.iter().map(|g| format!("geometry/adjacency/{}/{}", t.name, g.name)));
        }
        if plan.workspace.adjacency.is_some() {
            ids.push("geometry/declared-adjacency".into());
        }
        ids.extend(plan.workspace.regions.iter().map(|r| format!("geometry/goal-clearance/{}", r.name)));
        for t in &plan.teams {
            for (ri, r) in plan.workspace.regions.iter().enumerate() {
                if t.groups.iter().any(|g| g.lts.states.iter().any(|s| s.region == ri)) {
                    ids.push(format!("geometry/capacity/{}/{}", t.name, r.name));
                }
            }
        }
        if plan.roadmap.is_some() {
            ids.push("geometry/roadmap".into());
        }
    }
    if run("temporal") {
        for t in &plan.teams {
            let k = crate::ltl::conjuncts(&t.swarm.formula).len();
            ids.extend((1..=k).map(|i| format!("temporal/{}/swarm/{i}", t.name)));
            ids.extend((1..=t.robot.len()).map(|i| format!("temporal/{}/robot/{i}", t.name)));
        }
        if let Some(s) = &plan.spec {
            ids.extend((1..=crate::ltl::conjuncts(&s.formula).len()).map(|i| format!("temporal/spec/{i}")));
        }
    }
    if run("sync") {
        ids.extend(plan.teams.iter().map(|t| format!("sync/{}/deadlock", t.name)));
    }
    if run("barrier") {
        for t in &plan.teams {
            if let Ok(obs) = crate::verify::symbolic::proof_obligations(plan, t) {
                ids.extend(obs.iter().map(|o| format!("barrier/{}/{}", t.name, o.id_suffix)));
            }
            for p in ["feasible", "rows-hold", "step-safe", "region-invariant", "nominal-kept"] {
                ids.push(format!("barrier/{}/sampled/{p}", t.name));
            }
            ids.push(format!("barrier/{}/deadlock-precondition", t.name));
            if plan.roadmap.is_some() {
                ids.push(format!("barrier/{}/roadmap-coverage", t.name));
            }
        }
    }
    if run("simulation") {
        for t in &plan.teams {
            for c in ["collision-free", "wall-clearance", "region-invariance", "qp-feasible", "progress"] {
                ids.push(format!("simulation/{}/{c}", t.name));
            }
        }
    }
    ids
}

fn obligation(o: &Obligation, plan: &Plan, env: &dyn Environment) -> Check {
    let parts: Vec<&str> = o.id.split('/').collect();
    if parts.first().copied() != Some(o.family.as_str()) {
        return Check::Failed(format!("family {} does not match the id", o.family));
    }
    let stats = statistics(o);
    if let Some(c @ Check::Failed(_)) = stats {
        return c;
    }
    let specific = family_check(o, &parts, plan, env);
    match (stats, specific) {
        (_, c @ Check::Failed(_)) => c,
        (Some(Check::Confirmed(a)), Check::Confirmed(b)) => Check::Confirmed(format!("{a}; {b}")),
        (Some(c), Check::NotRechecked(_)) => c,
        (_, c) => c,
    }
}

fn family_check(o: &Obligation, parts: &[&str], plan: &Plan, env: &dyn Environment) -> Check {
    match (o.family.as_str(), &parts[1..]) {
        ("temporal", [team, kind, k]) => temporal(o, plan, Some(team), kind, k),
        ("temporal", ["spec", k]) => temporal(o, plan, None, &"spec", k),
        ("sync", [team, "deadlock"]) => deadlock(o, plan, team),
        ("geometry", ["goal-clearance", region]) => goal_clearance(o, plan, region),
        ("geometry", ["capacity", t, region]) => capacity(o, plan, t, region),
        ("geometry", ["adjacency", ..]) => listed_faults(o, "non_adjacent_steps"),
        ("geometry", ["declared-adjacency"]) => listed_faults(o, "unsupported"),
        ("geometry", ["roadmap"]) => listed_faults(o, "faults"),
        ("barrier", [team, ..]) if o.evidence.get("script").is_some() => smt(o, plan, team, env),
        ("barrier", [team, "sampled" | "worst-case", "feasible"]) if o.verdict == Verdict::Refuted => infeasible_qp(o, plan, team, env),
        _ => Check::NotRechecked("no independent re-check for this obligation's evidence".into()),
    }
}

fn team<'a>(plan: &'a Plan, name: &str) -> Result<&'a Team, Check> {
    plan.teams.iter().find(|t| t.name == name).ok_or_else(|| Check::Failed(format!("the plan has no team {name}")))
}

fn temporal(o: &Obligation, plan: &Plan, team_name: Option<&&str>, kind: &&str, k: &&str) -> Check {
    let teams: Vec<&Team> = match team_name {
        Some(t) => match team(plan, t) {
            Ok(t) => vec![t],
            Err(c) => return c,
        },
        None => plan.teams.iter().collect(),
    };
    let Ok(k) = k.parse::<usize>() else { return Check::Failed("bad conjunct index".into()) };
    let formula = match (*kind, team_name) {
        ("swarm", Some(_)) => crate::ltl::conjuncts(&teams[0].swarm.formula).get(k.wrapping_sub(1)).cloned(),
        ("robot", Some(_)) => teams[0].robot.get(k.wrapping_sub(1)).map(|s| s.formula.clone()),
        ("spec", None) => plan.spec.as_ref().and_then(|s| crate::ltl::conjuncts(&s.formula).get(k.wrapping_sub(1)).cloned()),
        _ => None,
    };
    let Some(formula) = formula else { return Check::Failed("the plan has no such formula".into()) };
    match o.verdict {
        Verdict::Refuted => {}
        Verdict::Holds => return Check::NotRechecked("a holding formula would need a second model checker".into()),
        _ => return Check::NotRechecked(format!("verdict {} carries no evidence to re-check", o.verdict.as_str())),
    }
    let Some(lasso) = o.evidence.get("lasso") else { return Check::Failed("a refutation without a lasso".into()) };
    let rules = Rules::new(&teams);
    let only = match o.evidence.get("group").and_then(Value::as_str) {
        Some(_) if *kind != "robot" => {
            return Check::Failed("a swarm or spec formula's lasso names a group: its propositions are the whole team's".into())
        }
        Some(g) => match rules.groups.iter().position(|(_, gr)| gr.name == g) {
            Some(i) => Some(i),
            None => return Check::Failed(format!("no group {g}")),
        },
        None if *kind == "robot" => return Check::Failed("a robot formula's lasso must name its group".into()),
        None => None,
    };
    let parse = |key: &str| -> Result<Vec<LassoStep>, String> {
        let arr = lasso.get(key).and_then(Value::as_array).ok_or(format!("the lasso has no {key}"))?;
        arr.iter()
            .map(|v| {
                let s = rules.parse_state(v)?;
                let t: Vec<String> = v
                    .get("true")
                    .and_then(Value::as_array)
                    .map(|a| a.iter().filter_map(|x| x.as_str().map(String::from)).collect())
                    .unwrap_or_default();
                Ok((s, t))
            })
            .collect()
    };
    let (prefix, cycle) = match (parse("prefix"), parse("cycle")) {
        (Ok(p), Ok(c)) => (p, c),
        (Err(e), _) | (_, Err(e)) => return Check::Failed(e),
    };
    if cycle.is_empty() {
        return Check::Failed("the lasso's cycle is empty".into());
    }
    let names: Vec<String> = plan.workspace.regions.iter().map(|r| r.name.clone()).collect();
    let run: Vec<&(Vec<G>, Vec<String>)> = prefix.iter().chain(cycle.iter()).collect();
    if run[0].0 != rules.initial() {
        return Check::Failed("the lasso does not start in the initial global state".into());
    }
    for (i, (s, t)) in run.iter().enumerate() {
        let props: Vec<String> = rules.true_regions(s, only, &names).into_iter().collect();
        if props != *t {
            return Check::Failed(format!("state {i} lists true propositions {t:?}, the groups' positions give {props:?}"));
        }
        let next = if i + 1 < run.len() { &run[i + 1].0 } else { &cycle[0].0 };
        if !rules.successors(s).contains(next) {
            return Check::Failed(format!("the step from state {i} to the next is not a step of the composition"));
        }
    }
    // Weak fairness: in the cycle each group steps or is disabled somewhere.
    for g in 0..rules.groups.len() {
        let steps = (0..cycle.len()).any(|i| cycle[i].0[g] != cycle[(i + 1) % cycle.len()].0[g]);
        let disabled = cycle.iter().any(|(s, _)| !rules.enabled(s, g));
        if !steps && !disabled {
            return Check::Failed(format!(
                "the cycle is not weakly fair: group {} stays able to step and never does",
                rules.groups[g].1.name
            ));
        }
    }
    let word = |v: &[(Vec<G>, Vec<String>)]| -> Vec<BTreeSet<String>> { v.iter().map(|(_, t)| t.iter().cloned().collect()).collect() };
    if ltl_semantics::holds(&formula, &word(&prefix), &word(&cycle)) {
        return Check::Failed("the claim holds on the lasso's word: it is no counterexample".into());
    }
    Check::Confirmed(format!("lasso of {} + {} states replayed; fair; the claim is false on it", prefix.len(), cycle.len()))
}

fn deadlock(o: &Obligation, plan: &Plan, team_name: &str) -> Check {
    let t = match team(plan, team_name) {
        Ok(t) => t,
        Err(c) => return c,
    };
    let rules = Rules::new(&[t]);
    match o.verdict {
        Verdict::Holds if o.method.algorithm.contains("symmetry") => {
            // The count is of orbit representatives; re-explore the unreduced space instead.
            match rules.explore(5_000_000) {
                Some((n, false)) => Check::Confirmed(format!("re-explored the unreduced {n} states, no deadlock")),
                Some((_, true)) => Check::Failed("re-exploration found a deadlock".into()),
                None => Check::NotRechecked("the unreduced space has more than 5000000 states".into()),
            }
        }
        Verdict::Holds => {
            let Some(states) = o.method.states else { return Check::Failed("no state count".into()) };
            match rules.explore(states as usize + 1) {
                Some((n, false)) if n as u64 == states => Check::Confirmed(format!("re-explored {n} states, no deadlock")),
                Some((n, false)) => Check::Failed(format!("re-exploration found {n} states, the certificate says {states}")),
                Some((_, true)) => Check::Failed("re-exploration found a deadlock".into()),
                None => Check::Failed(format!("more than {states} states are reachable")),
            }
        }
        Verdict::Refuted => {
            let Some(path) = o.evidence.get("path").and_then(Value::as_array) else { return Check::Failed("no path".into()) };
            let states: Result<Vec<Vec<G>>, String> = path.iter().map(|v| rules.parse_state(v)).collect();
            let states = match states {
                Ok(s) if !s.is_empty() => s,
                Ok(_) => return Check::Failed("an empty path".into()),
                Err(e) => return Check::Failed(e),
            };
            if states[0] != rules.initial() {
                return Check::Failed("the path does not start in the initial state".into());
            }
            for w in states.windows(2) {
                if !rules.successors(&w[0]).contains(&w[1]) {
                    return Check::Failed("a step of the path is not a step of the composition".into());
                }
            }
            let last = states.last().expect("non-empty");
            if (0..last.len()).any(|g| rules.enabled(last, g)) {
                return Check::Failed("some group can still step at the end of the path".into());
            }
            Check::Confirmed(format!("path of {} states replayed to a state where no group can step", states.len()))
        }
        _ => Check::NotRechecked("no evidence".into()),
    }
}

fn obstacle_distance(plan: &Plan, p: Vec2) -> f64 {
    let mut segs: Vec<Segment> = plan.workspace.boundary.edges().collect();
    for w in &plan.workspace.walls {
        segs.extend(w.points.windows(2).map(|q| Segment::new(q[0], q[1])));
    }
    let d_seg = segs.iter().map(|s| point_segment(p, s.a, s.b)).fold(f64::INFINITY, f64::min);
    let d_disc = plan.workspace.discs.iter().map(|d| (p - d.center).norm() - d.radius).fold(f64::INFINITY, f64::min);
    d_seg.min(d_disc)
}

/// Distance from a point to a segment, computed here rather than with `geom`.
fn point_segment(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    let d = b - a;
    let t = if d.norm_squared() > 0.0 { ((p - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + d * t)).norm()
}

fn region_of<'a>(plan: &'a Plan, name: &str) -> Option<&'a crate::plan::Region> {
    plan.workspace.regions.iter().find(|r| r.name == name)
}

fn vec2(v: &Value) -> Option<Vec2> {
    Some(Vec2::new(v.get(0)?.as_f64()?, v.get(1)?.as_f64()?))
}

const TOL: f64 = 1e-6;

fn goal_clearance(o: &Obligation, plan: &Plan, region: &str) -> Check {
    let Some(r) = region_of(plan, region) else { return Check::Failed(format!("no region {region}")) };
    let Some(goal) = o.evidence.get("goal").and_then(vec2) else { return Check::Failed("no goal".into()) };
    match r.declared_goal {
        Some(g) if (g - goal).norm() > TOL => return Check::Failed("the goal is not the plan's".into()),
        Some(_) => {}
        None => {
            // The default goal is the point farthest from the region's boundary (within 1 mm):
            // no point of a fine grid may be farther from the boundary by more than the grid's reach.
            let pts = &r.polygon.points;
            let bd = |p: Vec2| (0..pts.len()).map(|i| point_segment(p, pts[i], pts[(i + 1) % pts.len()])).fold(f64::INFINITY, f64::min);
            let (mut lo, mut hi) = (pts[0], pts[0]);
            for p in pts {
                lo = lo.inf(p);
                hi = hi.sup(p);
            }
            let n = 60;
            let step = (hi - lo) / n as f64;
            let slack = step.norm() / 2.0 + 1e-3 + TOL;
            let mine = bd(goal);
            for i in 0..=n {
                for j in 0..=n {
                    let p = Vec2::new(lo.x + step.x * i as f64, lo.y + step.y * j as f64);
                    if r.polygon.contains(p) && bd(p) > mine + slack {
                        return Check::Failed(format!(
                            "the default goal is {mine:.4} m from the boundary, but ({:.3}, {:.3}) is {:.4} m from it",
                            p.x,
                            p.y,
                            bd(p)
                        ));
                    }
                }
            }
            if !r.polygon.contains(goal) {
                return Check::Failed("the default goal is outside its region".into());
            }
        }
    }
    let pts = &r.polygon.points;
    let edge = (0..pts.len()).map(|i| point_segment(goal, pts[i], pts[(i + 1) % pts.len()])).fold(f64::INFINITY, f64::min);
    let wall = obstacle_distance(plan, goal);
    let ds = plan.robots.safety_distance;
    let ok = wall >= ds - TOL && edge >= ds - TOL;
    let claims = |k: &str| o.evidence.get(k).and_then(Value::as_f64);
    if claims("wall_distance").is_none_or(|w| (w - wall).abs() > 1e-5) || claims("edge_distance").is_none_or(|e| (e - edge).abs() > 1e-5) {
        return Check::Failed(format!("re-measured distances: walls {wall:.6}, edges {edge:.6}, which the evidence does not state"));
    }
    match (ok, o.verdict) {
        (true, Verdict::Holds) | (false, Verdict::Refuted) => Check::Confirmed(format!("walls {wall:.4} m, edges {edge:.4} m, D_s {ds}")),
        _ => Check::Failed(format!("re-measured walls {wall:.6} m, edges {edge:.6} m against D_s {ds}: the verdict should differ")),
    }
}

/// A geometry verdict must agree with the faults its evidence lists (the
/// passages themselves are not re-measured here).
fn listed_faults(o: &Obligation, key: &str) -> Check {
    let n = o.evidence.get(key).and_then(Value::as_array).map(Vec::len);
    match (n, o.verdict) {
        (Some(0), Verdict::Holds) => Check::NotRechecked("no fault listed; the geometry itself is not re-measured".into()),
        (Some(k), Verdict::Refuted) if k > 0 => Check::NotRechecked(format!("{k} fault(s) listed; not re-measured")),
        (Some(k), v) => Check::Failed(format!("{k} fault(s) listed but the verdict is {}", v.as_str())),
        (None, _) => Check::Failed(format!("the evidence has no `{key}`")),
    }
}

fn capacity(o: &Obligation, plan: &Plan, team_name: &str, region: &str) -> Check {
    let Some(r) = region_of(plan, region) else { return Check::Failed(format!("no region {region}")) };
    let Some(ri) = plan.workspace.regions.iter().position(|x| x.name == region) else {
        return Check::Failed(format!("no region {region}"));
    };
    let t = match team(plan, team_name) {
        Ok(t) => t,
        Err(c) => return c,
    };
    let ds = plan.robots.safety_distance;
    // The demand: the most robots of the team in the region at once over the
    // reachable states (re-explored here), or the static bound when the
    // certificate says the reachable states were not known.
    let demand: usize = if o.evidence.get("reachable").and_then(Value::as_bool) == Some(false) {
        t.groups.iter().filter(|g| g.lts.states.iter().any(|s| s.region == ri)).map(|g| g.robots.len()).sum()
    } else {
        match Rules::new(&[t]).max_in_region(ri, 5_000_000) {
            Some(d) => d,
            None => return Check::NotRechecked("more than 5000000 reachable states: the demand is not recomputed".into()),
        }
    };
    if o.evidence.get("demand").and_then(Value::as_u64) != Some(demand as u64) {
        return Check::Failed(format!("the demand in {region} is {demand} robots, the evidence says otherwise"));
    }
    match o.verdict {
        Verdict::Holds => {
            let pts: Vec<Vec2> =
                o.evidence.get("placement").and_then(Value::as_array).map(|a| a.iter().filter_map(vec2).collect()).unwrap_or_default();
            if pts.len() != demand {
                return Check::Failed(format!("the placement has {} robots, the demand is {demand}", pts.len()));
            }
            for (i, p) in pts.iter().enumerate() {
                if !r.polygon.contains_strictly(*p) {
                    return Check::Failed(format!("robot {i} of the placement is not inside {region}"));
                }
                if obstacle_distance(plan, *p) < ds - TOL {
                    return Check::Failed(format!("robot {i} of the placement is closer than D_s to a wall"));
                }
                for q in &pts[i + 1..] {
                    if (p - q).norm() < ds - TOL {
                        return Check::Failed("two robots of the placement are closer than D_s".into());
                    }
                }
            }
            Check::Confirmed(format!("placement of {demand} robots re-checked"))
        }
        Verdict::Refuted => {
            let rr = ds / 2.0;
            let bound = ((r.polygon.area() + r.polygon.perimeter() * rr + std::f64::consts::PI * rr * rr)
                / (std::f64::consts::PI * rr * rr))
                .floor() as usize;
            if demand > bound {
                Check::Confirmed(format!("packing bound {bound} < demand {demand}"))
            } else {
                Check::Failed(format!("the packing bound {bound} allows the demand {demand}"))
            }
        }
        _ => Check::NotRechecked("inconclusive".into()),
    }
}

fn smt(o: &Obligation, plan: &Plan, team_name: &str, env: &dyn Environment) -> Check {
    let Some(file) = o.evidence.get("script").and_then(Value::as_str) else { return Check::Failed("no script".into()) };
    let Some(text) = env.read(file) else { return Check::Failed(format!("{file} is missing")) };
    let t = match team(plan, team_name) {
        Ok(t) => t,
        Err(c) => return c,
    };
    let suffix = o.id.split('/').skip(2).collect::<Vec<_>>().join("/");
    let regenerated = crate::verify::symbolic::proof_obligations(plan, t)
        .ok()
        .and_then(|obs| obs.into_iter().find(|ob| ob.id_suffix == suffix))
        .map(|ob| crate::smt::write_smtlib(&ob));
    if regenerated.as_deref() != Some(text.as_str()) {
        return Check::Failed(format!("{file} is not the proof obligation the plan gives"));
    }
    let answer = match env.z3(&text) {
        Ok(a) => a,
        Err(e) => return Check::Failed(format!("z3 could not be run: {e}")),
    };
    match (o.verdict, answer.trim()) {
        (Verdict::Proved, "unsat") | (Verdict::Refuted, "sat") => Check::Confirmed(format!("z3 {file}: {}", answer.trim())),
        (Verdict::Inconclusive, _) => Check::NotRechecked("inconclusive".into()),
        (v, a) => Check::Failed(format!("z3 {file} answers {a}, the certificate says {}", v.as_str())),
    }
}

/// A refuted QP feasibility: for the first recorded configurations, each
/// Farkas term's row is recomputed from the positions with the reference's
/// formulas ((7) for robot neighbours, (9) for dynamic obstacles, the speed
/// box), and the combination must prove that no input in the speed box
/// satisfies the rows: -sum y b - alpha ||sum y a||_1 > 0.
fn infeasible_qp(o: &Obligation, plan: &Plan, team_name: &str, env: &dyn Environment) -> Check {
    let t = match team(plan, team_name) {
        Ok(t) => t,
        Err(c) => return c,
    };
    let file = o
        .files
        .first()
        .cloned()
        .or_else(|| o.evidence.get("first_failures").and_then(Value::as_str).map(|f| format!("counterexamples/{}/{f}", plan.name)));
    let Some(file) = file else { return Check::Failed("a refutation without its configurations".into()) };
    let Some(text) = env.read(&file) else { return Check::Failed(format!("{file} is missing")) };
    let Ok(doc) = serde_json::from_str::<Value>(&text) else { return Check::Failed(format!("{file} is not JSON")) };
    let mut segments: Vec<Segment> = plan.workspace.boundary.edges().collect();
    for w in &plan.workspace.walls {
        segments.extend(w.points.windows(2).map(|q| Segment::new(q[0], q[1])));
    }
    for r in &plan.workspace.regions {
        segments.extend(r.polygon.edges());
    }
    let geo = QpGeometry { ds: plan.robots.safety_distance, gamma: plan.robots.gamma, alpha: t.max_speed, segments, plan };
    let (mut confirmed, mut skipped) = (0, Vec::new());
    for c in doc.get("configurations").and_then(Value::as_array).into_iter().flatten() {
        for f in c.get("farkas").and_then(Value::as_array).into_iter().flatten() {
            match geo.certificate(&c["configuration"], f) {
                Err(e) => return Check::Failed(format!("{file}: {e}")),
                Ok(None) => skipped.push(()),
                Ok(Some(())) => confirmed += 1,
            }
        }
    }
    match confirmed {
        0 if skipped.is_empty() => Check::Failed(format!("{file}: no infeasibility certificate to re-check")),
        0 => Check::NotRechecked(format!("{file}: the certificates use rows this re-checker does not re-derive")),
        n => Check::Confirmed(format!("{n} infeasibility certificate(s) re-derived from the positions and verified")),
    }
}

struct QpGeometry<'a> {
    ds: f64,
    gamma: f64,
    alpha: f64,
    /// Every wall, boundary edge and region edge: candidates for closest-point rows.
    segments: Vec<Segment>,
    plan: &'a Plan,
}

impl QpGeometry<'_> {
    /// The row of a static or moving point q for the robot at p: -dp^T u <= share b - ||dp|| beta.
    fn pair(&self, p: Vec2, q: Vec2, safe: f64, share: f64, beta: f64) -> (Vec2, f64) {
        let dp = p - q;
        let n = dp.norm();
        let h = n - safe;
        (-dp, share * self.gamma * h.powi(3) * n - n * beta)
    }

    /// Ok(Some) when the certificate is re-derived and proves infeasibility,
    /// Ok(None) when it uses a row kind not re-derived here, Err when it is wrong.
    fn certificate(&self, conf: &Value, f: &Value) -> Result<Option<()>, String> {
        let robots: Vec<(String, Vec2)> = conf["robots"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|r| Some((r.get("name")?.as_str()?.to_string(), vec2(r.get("position")?)?)))
            .collect();
        let obstacles: Vec<Vec2> = conf["obstacles"].as_array().into_iter().flatten().filter_map(|r| vec2(r.get("position")?)).collect();
        let me = f
            .get("robot")
            .and_then(Value::as_str)
            .and_then(|n| robots.iter().position(|(m, _)| m == n))
            .ok_or("a certificate for an unknown robot")?;
        let p = robots[me].1;
        let (mut sa, mut sb) = (Vec2::zeros(), 0.0);
        for term in f.get("terms").and_then(Value::as_array).into_iter().flatten() {
            let kind = term.get("row").and_then(Value::as_str).unwrap_or_default();
            let y = term.get("y").and_then(Value::as_f64).ok_or("a term without a multiplier")?;
            if y < 0.0 {
                return Err("a negative Farkas multiplier".into());
            }
            let index = || kind.split(|ch: char| !ch.is_ascii_digit()).find(|w| !w.is_empty()).and_then(|w| w.parse::<usize>().ok());
            let recorded = (term.get("a").and_then(vec2), term.get("b").and_then(Value::as_f64));
            let (a, b) = if kind.starts_with("Robot") {
                let (_, q) = index().and_then(|j| robots.get(j)).ok_or(format!("row {kind} names no robot"))?;
                self.pair(p, *q, self.ds, 0.5, 0.0)
            } else if kind.starts_with("Obstacle") {
                let j = index().ok_or(format!("bad row {kind}"))?;
                let (Some(q), Some(ob)) = (obstacles.get(j), self.plan.dynamic_obstacles.get(j)) else {
                    return Err(format!("row {kind} names no obstacle"));
                };
                if ob.speed_norm != crate::plan::SpeedNorm::L2 {
                    return Ok(None);
                }
                self.pair(p, *q, self.ds, 1.0, ob.max_speed)
            } else if kind.starts_with("Wall") || kind.starts_with("RegionBoundary") {
                // The row of the closest point of some real segment, matching the recorded one.
                let (Some(ra), Some(rb)) = recorded else { return Err(format!("row {kind} without its coefficients")) };
                let found = self
                    .segments
                    .iter()
                    .map(|s| self.pair(p, closest(p, s), self.ds, 1.0, 0.0))
                    .find(|(a, b)| (a - ra).norm() <= 1e-6 && (b - rb).abs() <= 1e-6 * (1.0 + rb.abs()));
                found.ok_or(format!("row {kind} is not the closest-point row of any wall or region edge"))?
            } else if kind.starts_with("Disc") {
                let d = index().and_then(|k| self.plan.workspace.discs.get(k)).ok_or(format!("row {kind} names no disc"))?;
                self.pair(p, d.center, d.radius + self.ds, 1.0, 0.0)
            } else if kind.contains("XMax") {
                (Vec2::new(1.0, 0.0), self.alpha)
            } else if kind.contains("XMin") {
                (Vec2::new(-1.0, 0.0), self.alpha)
            } else if kind.contains("YMax") {
                (Vec2::new(0.0, 1.0), self.alpha)
            } else if kind.contains("YMin") {
                (Vec2::new(0.0, -1.0), self.alpha)
            } else {
                return Ok(None);
            };
            sa += a * y;
            sb += b * y;
        }
        let margin = -sb - self.alpha * (sa.x.abs() + sa.y.abs());
        if margin <= 1e-9 {
            return Err(format!("the Farkas combination for {} does not prove infeasibility (margin {margin:e})", robots[me].0));
        }
        Ok(Some(()))
    }
}

fn closest(p: Vec2, s: &Segment) -> Vec2 {
    let d = s.b - s.a;
    let t = if d.norm_squared() > 0.0 { ((p - s.a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
    s.a + d * t
}

/// Clopper-Pearson upper bound, re-implemented: the p with
/// P[Binomial(n, p) <= k] = 1 - confidence, by bisection on the binomial tail.
pub fn clopper_pearson_upper(k: u64, n: u64, confidence: f64) -> f64 {
    if n == 0 {
        return 1.0;
    }
    if k >= n {
        return 1.0;
    }
    let alpha = 1.0 - confidence;
    let cdf = |p: f64| -> f64 {
        // sum_{i<=k} C(n,i) p^i (1-p)^(n-i), in logs
        let ln = |x: f64| x.ln();
        let mut total = 0.0;
        let mut log_c = 0.0; // ln C(n, 0)
        for i in 0..=k {
            if i > 0 {
                log_c += ln((n - i + 1) as f64) - ln(i as f64);
            }
            total += (log_c + i as f64 * ln(p) + (n - i) as f64 * (1.0 - p).ln()).exp();
        }
        total
    };
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..200 {
        let mid = (lo + hi) / 2.0;
        if cdf(mid) > alpha {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

fn statistics(o: &Obligation) -> Option<Check> {
    let e = &o.evidence;
    // The bound is over the samples actually checked when the evidence says how many were.
    let n = e.get("checked").or_else(|| e.get("samples")).or_else(|| e.get("runs")).and_then(Value::as_u64)?;
    let k = e.get("failures").and_then(Value::as_u64)?;
    let conf = e.get("confidence").and_then(Value::as_f64)?;
    let ub = e.get("upper_bound").and_then(Value::as_f64)?;
    let mine = clopper_pearson_upper(k, n, conf);
    if (mine - ub).abs() > 1e-6 * mine.max(1e-3) {
        return Some(Check::Failed(format!(
            "the Clopper-Pearson bound for {k} failures in {n} at {conf} is {mine:.9}, the certificate says {ub}"
        )));
    }
    if !matches!(o.verdict, Verdict::Statistical | Verdict::Refuted | Verdict::Inconclusive) {
        return Some(Check::Failed(format!(
            "a sampled check cannot be {}: samples bound a probability, they prove nothing",
            o.verdict.as_str()
        )));
    }
    if (k > 0) != (o.verdict == Verdict::Refuted) && o.verdict != Verdict::Inconclusive {
        return Some(Check::Failed(format!("{k} failures but verdict {}", o.verdict.as_str())));
    }
    Some(Check::Confirmed(format!("bound {mine:.6} for {k} failures in {n} samples recomputed")))
}
