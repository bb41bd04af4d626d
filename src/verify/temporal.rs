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
use crate::check::verify::{check_formula, check_robot_formula, Outcome};
use crate::check::Lasso;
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

fn state_json(comp: &Composition<'_>, s: &GlobalState, step: &Step, regions: &[String], scope: Scope) -> Value {
    let view = comp.describe(s, regions, scope);
    let groups: Map<String, Value> = view.groups.iter().map(group_view_json).collect();
    json!({ "groups": groups, "true": view.true_props, "then": describe_step(comp, step) })
}

fn lasso_json(comp: &Composition<'_>, lasso: &Lasso, regions: &[String], scope: Scope) -> Value {
    let conv = |v: &[(crate::check::LassoState, Step)]| -> Vec<Value> {
        v.iter().map(|(s, step)| state_json(comp, &s.comp, step, regions, scope)).collect()
    };
    json!({ "prefix": conv(&lasso.prefix), "cycle": conv(&lasso.cycle) })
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
        let outcome = if robot {
            check_robot_formula(teams, self.regions.len(), &self.regions, f, self.max_states)
        } else {
            check_formula(teams, self.regions.len(), &self.regions, f, Scope::Team, self.max_states)
        };
        let mut method = Method::new(
            "LTL to TGBA (Gastin-Oddoux) of the negation, on-the-fly product with the asynchronous composition, Couvreur's SCC-based fair emptiness check",
        );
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
            for (k, c) in ltl::conjuncts(&team.swarm.formula).iter().enumerate() {
                cx.formula(format!("temporal/{}/swarm/{}", team.name, k + 1), &[team], &team.swarm, c, false, team.swarm.json_path.clone());
            }
            for (k, r) in team.robot.iter().enumerate() {
                cx.formula(format!("temporal/{}/robot/{}", team.name, k + 1), &[team], r, &r.formula, true, r.json_path.clone());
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
    let outcome = find_deadlock(&comp, cx.max_states);
    let mut method = Method::new("breadth-first reachability of the asynchronous composition; bottom SCCs (Tarjan) for starved groups");
    let path_json = |path: &[(GlobalState, Step)], last: &GlobalState| -> Value {
        let mut v: Vec<Value> = path.iter().map(|(s, st)| state_json(&comp, s, st, &cx.regions, Scope::Team)).collect();
        v.push(state_json(&comp, last, &Step::Stutter, &cx.regions, Scope::Team));
        Value::Array(v)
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
            let p = path_json(path, deadlock);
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
