//! Re-checks temporal refutations: the lasso is a legal run of the
//! composition from its initial state (`skeleton_rules`), closes, is weakly
//! fair, lists the right propositions (the regions, and the formula's group
//! atoms resolved here by name), and the claim is false on its word
//! (`ltl_semantics`). A holding formula would need a second model checker:
//! not re-checked.

use std::collections::BTreeSet;

use super::skeleton_rules::{Rules, G};
use super::{ltl_semantics, team, RecheckOutcome};
use crate::cert::evidence::{Evidence, StateRecord};
use crate::cert::model::{Obligation, Verdict};
use crate::ids::FormulaKind;
use crate::plan::{Plan, Team};

/// A lasso state as the re-checker reads it: the groups' states and the listed propositions.
type LassoStep = (Vec<G>, Vec<String>);

/// `team_name` and `kind` are `None` for a conjunct of the plan's own `spec`.
pub(super) fn temporal(o: &Obligation, plan: &Plan, team_name: Option<&str>, kind: Option<FormulaKind>, k: usize) -> RecheckOutcome {
    let teams: Vec<&Team> = match team_name {
        Some(t) => match team(plan, t) {
            Ok(t) => vec![t],
            Err(c) => return c,
        },
        None => plan.teams.iter().collect(),
    };
    let formula = match (kind, team_name) {
        (Some(FormulaKind::Swarm), Some(_)) => crate::ltl::conjuncts(&teams[0].swarm.formula).get(k.wrapping_sub(1)).cloned(),
        (Some(FormulaKind::Robot), Some(_)) => teams[0].robot.get(k.wrapping_sub(1)).map(|s| s.formula.clone()),
        (None, None) => plan.spec.as_ref().and_then(|s| crate::ltl::conjuncts(&s.formula).get(k.wrapping_sub(1)).cloned()),
        _ => None,
    };
    let Some(formula) = formula else { return RecheckOutcome::Failed("the plan has no such formula".into()) };
    match o.verdict {
        Verdict::Refuted => {}
        Verdict::Holds => return RecheckOutcome::NotRechecked("a holding formula would need a second model checker".into()),
        _ => return RecheckOutcome::NotRechecked(format!("verdict {} carries no evidence to re-check", o.verdict.as_str())),
    }
    let Evidence::Lasso(ev) = &o.evidence else { return RecheckOutcome::Failed("a refutation without a lasso".into()) };
    let lasso = &ev.lasso;
    let rules = Rules::new(&teams);
    let only = match ev.group.as_deref() {
        Some(_) if kind != Some(FormulaKind::Robot) => {
            return RecheckOutcome::Failed("a swarm or spec formula's lasso names a group: its propositions are the whole team's".into())
        }
        Some(g) => match rules.groups.iter().position(|(_, gr)| gr.name == g) {
            Some(i) => Some(i),
            None => return RecheckOutcome::Failed(format!("no group {g}")),
        },
        None if kind == Some(FormulaKind::Robot) => return RecheckOutcome::Failed("a robot formula's lasso must name its group".into()),
        None => None,
    };
    let parse = |states: &[StateRecord]| -> Result<Vec<LassoStep>, String> {
        states.iter().map(|v| Ok((rules.parse_state(v)?, v.true_props.clone()))).collect()
    };
    let (prefix, cycle) = match (parse(&lasso.prefix), parse(&lasso.cycle)) {
        (Ok(p), Ok(c)) => (p, c),
        (Err(e), _) | (_, Err(e)) => return RecheckOutcome::Failed(e),
    };
    if cycle.is_empty() {
        return RecheckOutcome::Failed("the lasso's cycle is empty".into());
    }
    let names: Vec<String> = plan.workspace.regions.iter().map(|r| r.name.clone()).collect();
    let run: Vec<&(Vec<G>, Vec<String>)> = prefix.iter().chain(cycle.iter()).collect();
    if run[0].0 != rules.initial() {
        return RecheckOutcome::Failed("the lasso does not start in the initial global state".into());
    }
    let group_atoms = match group_atoms(&rules, &formula, &names) {
        Ok(a) => a,
        Err(e) => return RecheckOutcome::Failed(e),
    };
    for (i, (s, t)) in run.iter().enumerate() {
        let mut props = rules.true_regions(s, only, &names);
        for (name, g, r) in &group_atoms {
            if rules.regions_of(s, *g).contains(r) {
                props.insert(name.clone());
            }
        }
        let props: Vec<String> = props.into_iter().collect();
        if props != *t {
            return RecheckOutcome::Failed(format!("state {i} lists true propositions {t:?}, the groups' positions give {props:?}"));
        }
        let next = if i + 1 < run.len() { &run[i + 1].0 } else { &cycle[0].0 };
        if !rules.successors(s).contains(next) {
            return RecheckOutcome::Failed(format!("the step from state {i} to the next is not a step of the composition"));
        }
    }
    // Weak fairness: in the cycle each group steps or is disabled somewhere.
    for g in 0..rules.groups.len() {
        let steps = (0..cycle.len()).any(|i| cycle[i].0[g] != cycle[(i + 1) % cycle.len()].0[g]);
        let disabled = cycle.iter().any(|(s, _)| !rules.enabled(s, g));
        if !steps && !disabled {
            return RecheckOutcome::Failed(format!(
                "the cycle is not weakly fair: group {} stays able to step and never does",
                rules.groups[g].1.name
            ));
        }
    }
    let word = |v: &[(Vec<G>, Vec<String>)]| -> Vec<BTreeSet<String>> { v.iter().map(|(_, t)| t.iter().cloned().collect()).collect() };
    if ltl_semantics::holds(&formula, &word(&prefix), &word(&cycle)) {
        return RecheckOutcome::Failed("the claim holds on the lasso's word: it is no counterexample".into());
    }
    RecheckOutcome::Confirmed(format!("lasso of {} + {} states replayed; fair; the claim is false on it", prefix.len(), cycle.len()))
}

/// The formula's group atoms as (name, group, region): each must name
/// exactly one group of the teams read and a region of the plan.
fn group_atoms(rules: &Rules<'_>, formula: &crate::ltl::Formula, names: &[String]) -> Result<Vec<(String, usize, usize)>, String> {
    let mut out = Vec::new();
    for name in crate::ltl::atoms(formula) {
        let Some(atom) = crate::ltl::GroupAtom::read(&name) else { continue };
        let named: Vec<usize> =
            (0..rules.groups.len()).filter(|&g| atom.names(&rules.teams[rules.groups[g].0].name, &rules.groups[g].1.name)).collect();
        match (named.as_slice(), names.iter().position(|n| n == atom.region)) {
            ([g], Some(r)) => out.push((name.clone(), *g, r)),
            _ => return Err(format!("the formula's atom {name} names no single group and region of the plan")),
        }
    }
    Ok(out)
}
