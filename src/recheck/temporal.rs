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
    // A team's formulas are read over its own groups, composed with the
    // teams its resources couple it with (rule 8); the spec over every team.
    let (teams, reads): (Vec<&Team>, std::ops::Range<usize>) = match team_name {
        Some(t) => match team(plan, t) {
            Ok(t) => coupled(plan, t),
            Err(c) => return c,
        },
        None => (plan.teams.iter().collect(), 0..plan.teams.iter().map(|t| t.groups.len()).sum()),
    };
    let Some(formula) = formula_of(plan, &teams, team_name, kind, k) else {
        return RecheckOutcome::Failed("the plan has no such formula".into());
    };
    match o.verdict {
        Verdict::Refuted => {}
        Verdict::Holds => return RecheckOutcome::NotRechecked("a holding formula would need a second model checker".into()),
        _ => return RecheckOutcome::NotRechecked(format!("verdict {} carries no evidence to re-check", o.verdict.as_str())),
    }
    let Evidence::Lasso(ev) = &o.evidence else { return RecheckOutcome::Failed("a refutation without a lasso".into()) };
    let lasso = &ev.lasso;
    let rules = Rules::new(&teams);
    let only = match lasso_group(&rules, ev.group.as_deref(), kind, &reads) {
        Ok(g) => g,
        Err(e) => return RecheckOutcome::Failed(e),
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
    let replayed =
        LassoReplay { rules: &rules, reads: &reads, only, names: plan.workspace.regions.iter().map(|r| r.name.clone()).collect() };
    if let Err(e) = replayed.run(&formula, &prefix, &cycle).and_then(|()| weakly_fair(&rules, &cycle)) {
        return RecheckOutcome::Failed(e);
    }
    let word = |v: &[(Vec<G>, Vec<String>)]| -> Vec<BTreeSet<String>> { v.iter().map(|(_, t)| t.iter().cloned().collect()).collect() };
    if ltl_semantics::holds(&formula, &word(&prefix), &word(&cycle)) {
        return RecheckOutcome::Failed("the claim holds on the lasso's word: it is no counterexample".into());
    }
    RecheckOutcome::Confirmed(format!("lasso of {} + {} states replayed; fair; the claim is false on it", prefix.len(), cycle.len()))
}

/// The formula the obligation names: the `k`-th (from 1) swarm conjunct or
/// robot formula of the first of `teams`, or the `k`-th conjunct of the spec.
fn formula_of(plan: &Plan, teams: &[&Team], team_name: Option<&str>, kind: Option<FormulaKind>, k: usize) -> Option<crate::ltl::Formula> {
    match (kind, team_name) {
        (Some(FormulaKind::Swarm), Some(_)) => crate::ltl::conjuncts(&teams[0].swarm.formula).get(k.wrapping_sub(1)).cloned(),
        (Some(FormulaKind::Robot), Some(_)) => teams[0].robot.get(k.wrapping_sub(1)).map(|s| s.formula.clone()),
        (None, None) => plan.spec.as_ref().and_then(|s| crate::ltl::conjuncts(&s.formula).get(k.wrapping_sub(1)).cloned()),
        _ => None,
    }
}

/// The group a lasso's propositions are about (`group`, among `reads`): a
/// robot formula's must name one, a swarm or spec formula's none.
fn lasso_group(
    rules: &Rules<'_>,
    group: Option<&str>,
    kind: Option<FormulaKind>,
    reads: &std::ops::Range<usize>,
) -> Result<Option<usize>, String> {
    match group {
        Some(_) if kind != Some(FormulaKind::Robot) => {
            Err("a swarm or spec formula's lasso names a group: its propositions are the whole team's".into())
        }
        Some(g) => match reads.clone().find(|&i| rules.groups[i].1.name == g) {
            Some(i) => Ok(Some(i)),
            None => Err(format!("no group {g}")),
        },
        None if kind == Some(FormulaKind::Robot) => Err("a robot formula's lasso must name its group".into()),
        None => Ok(None),
    }
}

/// A lasso replayed against the composition: the groups read (`reads`),
/// the one its propositions are about (`only`), the plan's region names.
struct LassoReplay<'r> {
    rules: &'r Rules<'r>,
    reads: &'r std::ops::Range<usize>,
    only: Option<usize>,
    names: Vec<String>,
}

impl LassoReplay<'_> {
    /// The run starts in the initial state, every state lists the
    /// propositions its groups' positions give, and each step (the last
    /// back to the cycle's start) is one of the composition.
    fn run(&self, formula: &crate::ltl::Formula, prefix: &[LassoStep], cycle: &[LassoStep]) -> Result<(), String> {
        let (rules, names) = (self.rules, &self.names);
        let run: Vec<&(Vec<G>, Vec<String>)> = prefix.iter().chain(cycle.iter()).collect();
        if run[0].0 != rules.initial() {
            return Err("the lasso does not start in the initial global state".into());
        }
        let group_atoms = group_atoms(rules, formula, names, self.reads)?;
        for (i, (s, t)) in run.iter().enumerate() {
            let mut props: BTreeSet<String> = match self.only {
                Some(g) => rules.true_regions(s, Some(g), names),
                None => self.reads.clone().flat_map(|g| rules.regions_of(s, g)).map(|r| names[r].clone()).collect(),
            };
            for (name, g, r) in &group_atoms {
                if rules.regions_of(s, *g).contains(r) {
                    props.insert(name.clone());
                }
            }
            let props: Vec<String> = props.into_iter().collect();
            if props != *t {
                return Err(format!("state {i} lists true propositions {t:?}, the groups' positions give {props:?}"));
            }
            let next = if i + 1 < run.len() { &run[i + 1].0 } else { &cycle[0].0 };
            if !rules.successors(s).contains(next) {
                return Err(format!("the step from state {i} to the next is not a step of the composition"));
            }
        }
        Ok(())
    }
}

/// Weak fairness: in the cycle each group steps or is disabled somewhere.
fn weakly_fair(rules: &Rules<'_>, cycle: &[LassoStep]) -> Result<(), String> {
    for g in 0..rules.groups.len() {
        let steps = (0..cycle.len()).any(|i| cycle[i].0[g] != cycle[(i + 1) % cycle.len()].0[g]);
        // A group that only a lock holds back is able to step (rule 8).
        let disabled = cycle.iter().any(|(s, _)| !rules.ready(s, g));
        if !steps && !disabled {
            return Err(format!("the cycle is not weakly fair: group {} stays able to step and never does", rules.groups[g].1.name));
        }
    }
    Ok(())
}

/// The formula's group atoms as (name, group, region): each must name
/// exactly one group of the teams read and a region of the plan.
fn group_atoms(
    rules: &Rules<'_>,
    formula: &crate::ltl::Formula,
    names: &[String],
    reads: &std::ops::Range<usize>,
) -> Result<Vec<(String, usize, usize)>, String> {
    let mut out = Vec::new();
    for name in crate::ltl::atoms(formula) {
        let Some(atom) = crate::ltl::GroupAtom::read(&name) else { continue };
        let names_it = |g: &usize| atom.names(&rules.teams[rules.groups[*g].0].name, &rules.groups[*g].1.name);
        // The formula's own groups first (a team's, among coupled teams), then all.
        let mut named: Vec<usize> = reads.clone().filter(names_it).collect();
        if named.len() != 1 {
            named = (0..rules.groups.len()).filter(names_it).collect();
        }
        match (named.as_slice(), names.iter().position(|n| n == atom.region)) {
            ([g], Some(r)) => out.push((name.clone(), *g, r)),
            _ => return Err(format!("the formula's atom {name} names no single group and region of the plan")),
        }
    }
    Ok(out)
}

/// Team `t` with the teams its resources couple it with, in plan order, and
/// the range of `t`'s groups among theirs: teams are coupled when groups of
/// both move between the two regions of one resource (rule 8), and
/// coupling is transitive.
fn coupled<'p>(plan: &'p Plan, t: &'p Team) -> (Vec<&'p Team>, std::ops::Range<usize>) {
    let crosses = |team: &Team, pair: [usize; 2]| {
        team.groups.iter().any(|g| {
            let st = &g.lts.states;
            g.lts.succ.iter().enumerate().any(|(q, next)| {
                next.iter().any(|&q2| {
                    let (a, b) = (st[q].region, st[q2].region);
                    a != b && pair.contains(&a) && pair.contains(&b)
                })
            })
        })
    };
    let mut with: Vec<&Team> = vec![t];
    loop {
        let more = plan.teams.iter().find(|u| {
            !with.iter().any(|w| w.name == u.name)
                && plan.resources.iter().any(|r| crosses(u, r.regions) && with.iter().any(|w| crosses(w, r.regions)))
        });
        match more {
            Some(u) => with.push(u),
            None => break,
        }
    }
    let teams: Vec<&Team> = plan.teams.iter().filter(|u| with.iter().any(|w| w.name == u.name)).collect();
    let first: usize = teams.iter().take_while(|u| u.name != t.name).map(|u| u.groups.len()).sum();
    (teams, first..first + t.groups.len())
}
