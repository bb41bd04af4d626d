//! The `temporal/...` and `sync/...` obligations: every top-level conjunct of
//! each team's swarm formula, every robot formula, every conjunct of the
//! top-level spec, and each team's barrier deadlock check, over every weakly
//! fair asynchronous execution (plan-format.md, "Execution semantics").
//!
//! Counterexamples have been replayed by `check::replay` (composition rules
//! and the formula's direct semantics) before they reach this module; they
//! are written to `counterexamples/<plan>/`.

use serde_json::{json, Map, Value};

use super::OutputFile;
use crate::cert::model::{Method, Obligation, Verdict};
use crate::check::deadlock::{find_deadlock, DeadlockOutcome};
use crate::check::repair::{suggest_repair, RepairOutcome, SpecKind};
use crate::check::verify::{check_formula, check_robot_formula, Outcome};
use crate::check::{symmetry, Lasso};
use crate::ltl::{self, Formula};
use crate::plan::{Plan, Spec, Team};
use crate::skeleton::{Composition, GlobalState, GroupView, Scope, Step};

const FAIRNESS: &str = "weak fairness per group: a group that stays able to step eventually steps";

fn group_view_json(v: &GroupView) -> (String, Value) {
    match v {
        GroupView::At { group, state, region, waiting } => {
            let mut m = Map::new();
            m.insert("at".into(), json!(state));
            m.insert("region".into(), json!(region));
            if *waiting {
                m.insert("waiting".into(), json!(true));
            }
            (group.clone(), Value::Object(m))
        }
        GroupView::Moving { group, from, to, regions } => (group.clone(), json!({ "moving": [from, to], "regions": regions })),
    }
}

/// A readable description of a step.
pub fn describe_step(comp: &Composition<'_>, step: &Step) -> String {
    let name = |g: usize, q: usize| {
        let gr = comp.group(g);
        let st = &gr.lts.states[q];
        (gr.name.clone(), st.name.clone())
    };
    match step {
        Step::Depart { group, from, to } => {
            let (g, a) = name(*group, *from);
            let (_, b) = name(*group, *to);
            format!("{g} departs {a} towards {b}")
        }
        Step::Arrive { group, to, released, .. } => {
            let (g, b) = name(*group, *to);
            if released.is_empty() {
                let waits = comp.group(*group).lts.states[*to].sync.is_some();
                if waits {
                    format!("{g} arrives at {b} and waits")
                } else {
                    format!("{g} arrives at {b}")
                }
            } else {
                let names: Vec<String> = released.iter().map(|&r| comp.group(r).name.clone()).collect();
                format!("{g} arrives at {b}; barrier released: {}", names.join(", "))
            }
        }
        Step::Stutter => "no group can step (deadlock: the state repeats forever)".into(),
    }
}

fn state_json(comp: &Composition<'_>, s: &GlobalState, moved: Option<&Step>, regions: &[String], scope: Scope) -> Value {
    let view = comp.describe(s, regions, scope);
    let groups: Map<String, Value> = view.groups.iter().map(group_view_json).collect();
    json!({ "moved": moved.map(|m| describe_step(comp, m)), "groups": groups, "true": view.true_props })
}

/// A run as certificate states: each state with the step that led to it
/// (`moved`, null for the first state of the run).
fn path_json(
    comp: &Composition<'_>,
    states: &[(&GlobalState, &Step)],
    before_first: Option<&Step>,
    regions: &[String],
    scope: Scope,
) -> Vec<Value> {
    let mut prev = before_first;
    let mut out = Vec::new();
    for (s, step) in states {
        out.push(state_json(comp, s, prev, regions, scope));
        prev = Some(step);
    }
    out
}

fn lasso_json(comp: &Composition<'_>, lasso: &Lasso, regions: &[String], scope: Scope) -> Value {
    let pre: Vec<(&GlobalState, &Step)> = lasso.prefix.iter().map(|(s, st)| (&s.comp, st)).collect();
    let cyc: Vec<(&GlobalState, &Step)> = lasso.cycle.iter().map(|(s, st)| (&s.comp, st)).collect();
    // The step into the cycle's first state: the prefix's last step, or (no prefix) the cycle's last.
    let into_cycle = pre.last().or(cyc.last()).map(|(_, st)| *st);
    let first_is_initial = pre.is_empty();
    let prefix = path_json(comp, &pre, None, regions, scope);
    let mut cycle = path_json(comp, &cyc, into_cycle, regions, scope);
    if first_is_initial {
        // The run starts at the cycle's first state: nothing moved before it.
        if let Some(first) = cycle.first_mut() {
            first["moved"] = Value::Null;
        }
    }
    json!({ "prefix": prefix, "cycle": cycle, "cycle_closes_with": cyc.last().map(|(_, st)| describe_step(comp, st)) })
}

struct Ctx<'a> {
    plan: &'a Plan,
    regions: Vec<String>,
    max_states: usize,
    obligations: Vec<Obligation>,
    files: Vec<OutputFile>,
    warnings: Vec<String>,
}

impl Ctx<'_> {
    #[allow(clippy::too_many_arguments)]
    fn formula(&mut self, id: String, teams: &[&Team], spec: &Spec, f: &Formula, robot: bool, plan_path: String) {
        if ltl::uses_next(f) {
            self.warnings.push(format!(
                "{id}: the formula uses X (next), which has no physical meaning under asynchronous execution; it is checked as written"
            ));
        }
        // Invariants over interchangeable groups: symmetry-reduced reachability
        // answers "holds"; anything else goes to the full product check.
        let reduced = if robot {
            None
        } else {
            Composition::from_teams(teams, self.regions.len()).ok().and_then(|comp| {
                symmetry::invariant_holds(&comp, &self.regions, f, self.max_states).map(|r| (r, symmetry::classes(&comp), comp))
            })
        };
        let outcome = if let Some(((states, transitions), _, _)) = &reduced {
            Outcome::Holds { states: *states, transitions: *transitions }
        } else if robot {
            check_robot_formula(teams, self.regions.len(), &self.regions, f, self.max_states)
        } else {
            check_formula(teams, self.regions.len(), &self.regions, f, Scope::Team, self.max_states)
        };
        let mut method = match &reduced {
            Some((_, classes, comp)) => {
                let mut m = Method::new("symmetry-reduced breadth-first reachability of the invariant's propositional part (Ip-Dill orbit representatives)");
                m.assumptions.push(format!("interchangeable groups (identical controllers): {}", class_names(comp, classes)));
                m
            }
            None => Method::new(
                "LTL to TGBA (Gastin-Oddoux) of the negation, on-the-fly product with the asynchronous composition, Couvreur's SCC-based fair emptiness check",
            ),
        };
        method.states = Some(outcome.states() as u64);
        method.transitions = Some(outcome.transitions() as u64);
        method.assumptions.push(FAIRNESS.into());
        if robot {
            method.assumptions.push("robots of a group move together: checked once per group, with that group's propositions".into());
        }
        let claim = if robot { format!("for every robot of the team: {f}") } else { f.to_string() };
        let (verdict, reason, evidence, files) = match &outcome {
            Outcome::Holds { .. } => (Verdict::Holds, None, json!({ "formula": spec.text }), Vec::new()),
            Outcome::Inconclusive { reason, .. } => {
                (Verdict::Inconclusive, Some(reason.clone()), json!({ "formula": spec.text }), Vec::new())
            }
            Outcome::Violated { lasso, scope, .. } => {
                let comp = Composition::from_teams(teams, self.regions.len()).expect("checked teams compose");
                let l = lasso_json(&comp, lasso, &self.regions, *scope);
                let group = match scope {
                    Scope::Group(g) => Some(comp.group(*g).name.clone()),
                    Scope::Team => None,
                };
                let file = format!("counterexamples/{}/{}.json", self.plan.name, id.replace('/', "-"));
                let body = json!({ "obligation": id, "claim": claim, "formula": spec.text, "group": group, "lasso": l });
                let mut text = serde_json::to_string_pretty(&body).expect("json");
                text.push('\n');
                self.files.push(OutputFile { path: file.clone(), contents: text });
                let mut ev = json!({ "formula": spec.text, "lasso": l, "replayed": true });
                if let Some(g) = group {
                    ev["group"] = json!(g);
                }
                (Verdict::Refuted, None, ev, vec![file])
            }
        };
        self.obligations.push(Obligation {
            id,
            family: "temporal".into(),
            claim,
            verdict,
            reason,
            method,
            evidence,
            files,
            plan_path: Some(plan_path),
        });
    }
}

/// The temporal obligations (`temporal` family) and, when `sync` is asked
/// for, the deadlock obligations, plus counterexample files and warnings.
pub fn obligations(plan: &Plan, temporal: bool, sync: bool, max_states: u64) -> (Vec<Obligation>, Vec<OutputFile>, Vec<String>) {
    let mut cx = Ctx {
        plan,
        regions: plan.workspace.regions.iter().map(|r| r.name.clone()).collect(),
        max_states: max_states.min(usize::MAX as u64) as usize,
        obligations: Vec::new(),
        files: Vec::new(),
        warnings: Vec::new(),
    };
    if temporal {
        for team in &plan.teams {
            let first = cx.obligations.len();
            for (k, c) in ltl::conjuncts(&team.swarm.formula).iter().enumerate() {
                cx.formula(format!("temporal/{}/swarm/{}", team.name, k + 1), &[team], &team.swarm, c, false, team.swarm.json_path.clone());
            }
            for (k, r) in team.robot.iter().enumerate() {
                cx.formula(format!("temporal/{}/robot/{}", team.name, k + 1), &[team], r, &r.formula, true, r.json_path.clone());
            }
            if cx.obligations[first..].iter().any(|o| o.verdict == Verdict::Refuted) {
                let hint = repair_hint(&cx, team);
                for o in cx.obligations[first..].iter_mut().filter(|o| o.verdict == Verdict::Refuted) {
                    o.evidence["repair"] = hint.clone();
                }
            }
        }
        if let Some(spec) = &plan.spec {
            let teams: Vec<&Team> = plan.teams.iter().collect();
            for (k, c) in ltl::conjuncts(&spec.formula).iter().enumerate() {
                cx.formula(format!("temporal/spec/{}", k + 1), &teams, spec, c, false, spec.json_path.clone());
            }
        }
    }
    if sync {
        for team in &plan.teams {
            deadlock(&mut cx, team);
        }
    }
    (cx.obligations, cx.files, cx.warnings)
}

/// The smallest set of extra barriers that makes the team's whole spec hold
/// (every swarm conjunct, every robot formula, no deadlock), verified by the
/// repair search before it is returned; or why none is suggested.
fn repair_hint(cx: &Ctx, team: &Team) -> Value {
    let mut formulas: Vec<(Formula, SpecKind)> = ltl::conjuncts(&team.swarm.formula).into_iter().map(|f| (f, SpecKind::Swarm)).collect();
    formulas.extend(team.robot.iter().map(|r| (r.formula.clone(), SpecKind::Robot)));
    match suggest_repair(team, cx.regions.len(), &cx.regions, &formulas, cx.max_states, MAX_ADDED_BARRIERS) {
        RepairOutcome::Found { added, team: fixed, runs, tried, .. } => {
            let points: Vec<Value> = added
                .iter()
                .map(|a| {
                    let g = &fixed.groups[a.group];
                    let st = &g.lts.states[a.state];
                    json!({ "group": g.name, "state": st.name, "region": cx.regions[st.region], "label": a.label })
                })
                .collect();
            let runs: Map<String, Value> = fixed.groups.iter().zip(runs).map(|(g, r)| (g.name.clone(), json!(r))).collect();
            let original: Map<String, Value> =
                team.groups.iter().map(|g| (g.name.clone(), json!(g.run.clone().unwrap_or_else(|| "(lts)".into())))).collect();
            json!({
                "verified": true,
                "checked": "every swarm conjunct and robot formula holds and no deadlock is reachable on the repaired team (exhaustive, weak fairness)",
                "added_sync_points": points,
                "runs": runs,
                "original_runs": original,
                "candidates_tried": tried
            })
        }
        RepairOutcome::NotFound { tried, reason } => {
            json!({ "verified": false, "suggestion": null, "reason": reason, "candidates_tried": tried })
        }
        RepairOutcome::Inconclusive { reason } => json!({ "verified": false, "suggestion": null, "reason": reason }),
        RepairOutcome::NotNeeded { .. } => {
            json!({ "verified": false, "suggestion": null, "reason": "the repair search found the spec holding (internal disagreement)" })
        }
    }
}

/// How many extra barriers a suggested repair may add.
const MAX_ADDED_BARRIERS: usize = 2;

fn deadlock(cx: &mut Ctx, team: &Team) {
    let id = format!("sync/{}/deadlock", team.name);
    let comp = match Composition::new(team, cx.regions.len()) {
        Ok(c) => c,
        Err(e) => {
            cx.obligations.push(Obligation {
                id,
                family: "sync".into(),
                claim: "no reachable global state in which no group can ever step again".into(),
                verdict: Verdict::Inconclusive,
                reason: Some(format!("the composition could not be built: {e}")),
                method: Method::new("breadth-first reachability"),
                evidence: json!({}),
                files: Vec::new(),
                plan_path: None,
            });
            return;
        }
    };
    if let Some((states, transitions)) = symmetry::deadlock_free(&comp, cx.max_states) {
        let classes = symmetry::classes(&comp);
        let mut method =
            Method::new("symmetry-reduced breadth-first reachability of the asynchronous composition (Ip-Dill orbit representatives)");
        method.states = Some(states as u64);
        method.transitions = Some(transitions as u64);
        method.assumptions.push(format!("interchangeable groups (identical controllers): {}", class_names(&comp, &classes)));
        cx.obligations.push(Obligation {
            id,
            family: "sync".into(),
            claim: "no reachable global state in which no group can ever step again (a barrier that can never fill)".into(),
            verdict: Verdict::Holds,
            reason: None,
            method,
            evidence: json!({ "starved_groups": "not analysed under the symmetry reduction" }),
            files: Vec::new(),
            plan_path: None,
        });
        return;
    }
    let outcome = find_deadlock(&comp, cx.max_states);
    let mut method = Method::new("breadth-first reachability of the asynchronous composition; bottom SCCs (Tarjan) for starved groups");
    let deadlock_path = |path: &[(GlobalState, Step)], last: &GlobalState| -> Value {
        let mut states: Vec<(&GlobalState, &Step)> = path.iter().map(|(s, st)| (s, st)).collect();
        states.push((last, &Step::Stutter));
        Value::Array(path_json(&comp, &states, None, &cx.regions, Scope::Team))
    };
    let (verdict, reason, evidence, files) = match &outcome {
        DeadlockOutcome::Holds { states, transitions, starved } => {
            method.states = Some(*states as u64);
            method.transitions = Some(*transitions as u64);
            let st: Vec<Value> = starved
                .iter()
                .map(|s| json!({ "group": comp.group(s.group).name, "waits_forever_in": comp.describe(&s.state, &cx.regions, Scope::Team).groups.iter().map(group_view_json).collect::<Map<String, Value>>() }))
                .collect();
            (Verdict::Holds, None, json!({ "starved_groups": st }), Vec::new())
        }
        DeadlockOutcome::Violated { path, deadlock, states, transitions } => {
            method.states = Some(*states as u64);
            method.transitions = Some(*transitions as u64);
            let p = deadlock_path(path, deadlock);
            let file = format!("counterexamples/{}/sync-{}-deadlock.json", cx.plan.name, team.name);
            let mut text = serde_json::to_string_pretty(&json!({ "obligation": id, "path": p })).expect("json");
            text.push('\n');
            cx.files.push(OutputFile { path: file.clone(), contents: text });
            (Verdict::Refuted, None, json!({ "path": p }), vec![file])
        }
        DeadlockOutcome::Inconclusive { reason, states, transitions } => {
            method.states = Some(*states as u64);
            method.transitions = Some(*transitions as u64);
            (Verdict::Inconclusive, Some(reason.clone()), json!({}), Vec::new())
        }
    };
    cx.obligations.push(Obligation {
        id,
        family: "sync".into(),
        claim: "no reachable global state in which no group can ever step again (a barrier that can never fill)".into(),
        verdict,
        reason,
        method,
        evidence,
        files,
        plan_path: None,
    });
}

fn class_names(comp: &Composition<'_>, classes: &[Vec<usize>]) -> String {
    let names: Vec<String> =
        classes.iter().map(|c| c.iter().map(|&g| comp.group(g).name.clone()).collect::<Vec<_>>().join(" ~ ")).collect();
    names.join("; ")
}

/// The reachable global occupancies of a team, for the barrier sampling:
/// per reachable state, per group, (from_region, to_region) (equal when AT).
/// `None` when more than `max_states` states are reachable.
pub fn reachable_occupancies(plan: &Plan, team: &Team, max_states: usize) -> Option<Vec<Vec<(usize, usize)>>> {
    let comp = Composition::new(team, plan.workspace.regions.len()).ok()?;
    let mut seen = std::collections::HashSet::new();
    let mut queue = std::collections::VecDeque::new();
    let init = comp.initial();
    seen.insert(init.clone());
    queue.push_back(init);
    let mut occ = std::collections::BTreeSet::new();
    while let Some(s) = queue.pop_front() {
        occ.insert(
            (0..comp.num_groups())
                .map(|g| {
                    let [a, b] = comp.group_regions(&s, g);
                    (a, b)
                })
                .collect::<Vec<_>>(),
        );
        for (_, t) in comp.successors(&s) {
            if seen.insert(t.clone()) {
                if seen.len() > max_states {
                    return None;
                }
                queue.push_back(t);
            }
        }
    }
    Some(occ.into_iter().collect())
}
