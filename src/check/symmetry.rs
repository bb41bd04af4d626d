//! Symmetry reduction for reachability questions (Ip & Dill 1996; Emerson &
//! Sistla 1996): groups of one team with identical controllers (the same
//! states with the same regions and barrier labels, the same initial state
//! and transitions) are interchangeable, because the composition's rules,
//! the barriers' participant sets and the team-level region propositions
//! treat them alike. Exploring one representative per orbit (the groups'
//! states sorted within each class) visits every reachable state up to such
//! a permutation, so a property invariant under the permutations (a
//! propositional team-level formula, "no group can step") holds on every
//! reachable state iff it holds on every representative.
//!
//! A group atom (`group@region`) reads one group, so permuting that group
//! with another changes the formula's valuation: [`classes_for`] leaves the
//! groups a formula names out of every class.
//!
//! Deadlock freedom ([`deadlock_free`]) is a reachability question: exact
//! on representatives.
//!
//! # Formulas under weak fairness
//!
//! [`formula_holds`] decides a team-level formula without X on the product
//! of its negation's automaton with the representatives
//! (`Product::with_symmetry`), partial-order reduced as well. Fairness is
//! where a quotient can mislead: a cycle of representatives may stand for
//! runs on which one member of a class never moves, because the members
//! swap roles along it (Emerson and Sistla, "Utilizing symmetry when
//! model-checking under fairness assumptions", TOPLAS 1997, build an
//! annotated quotient to track them). We use a weaker condition instead and
//! only trust the empty answer. Each class gets one fairness set, holding
//! on an edge where *some* member steps or is disabled. A weakly fair run
//! of the composition satisfies this (each member alone does), and it
//! projects onto a run of the representatives with the same automaton
//! marks (the formula's propositions, the steps and the disabled groups
//! are all invariant under permutations within a class). The reduction is
//! compatible with that projection: choosing, at each state, the ample set
//! of its representative carried back by the permutation gives a reduced
//! graph of the composition that meets the conditions of
//! `check::product` (invisibility, the home codes and their ranks are the
//! same for interchangeable groups), whose runs project onto the reduced
//! representatives. So no accepting cycle here means no fair violating
//! run of the composition: the formula holds. An accepting cycle proves
//! nothing (it may come from an unfair run); the caller then runs the
//! search without symmetry, which gives the verdict and the lasso. For an
//! invariant `G p` the answer is also complete: from any reachable state a
//! round-robin schedule is fair.
//!
//! Cost: at most (number of orbits) states instead of (number of states);
//! for k identical groups each with m local states about m^k / k! fewer.

use std::collections::{HashMap, HashSet, VecDeque};

use crate::check::atoms::{group_props, true_group_props};
use crate::check::lasso::{Lasso, LassoState};
use crate::limits::Budget;
use crate::ltl::Formula;
use crate::skeleton::{Composition, GlobalState, GroupState, Scope, Step};

/// Classes of interchangeable groups (indices in composition order), each of size >= 2.
pub fn classes(comp: &Composition<'_>) -> Vec<Vec<usize>> {
    let n = comp.num_groups();
    let signature = |g: usize| {
        let lts = &comp.group(g).lts;
        let states: Vec<(usize, Option<usize>)> = (0..lts.states.len()).map(|q| (lts.states[q].region, comp.global_label(g, q))).collect();
        (states, lts.initial, lts.succ.clone())
    };
    let mut seen = vec![false; n];
    let mut out = Vec::new();
    for g in 0..n {
        if seen[g] {
            continue;
        }
        let sig = signature(g);
        let class: Vec<usize> = (g..n).filter(|&h| !seen[h] && signature(h) == sig).collect();
        for &h in &class {
            seen[h] = true;
        }
        if class.len() >= 2 {
            out.push(class);
        }
    }
    out
}

/// The classes of interchangeable groups for formula `f`: [`classes`]
/// without the groups a group atom of `f` names (permuting such a group
/// changes what the formula reads), each still of size >= 2; `None` when a
/// group atom resolves to nothing.
pub fn classes_for<S: AsRef<str>>(comp: &Composition<'_>, region_names: &[S], f: &Formula) -> Option<Vec<Vec<usize>>> {
    let named: Vec<usize> = group_props(comp, region_names, f, Scope::Team).ok()?.iter().map(|p| p.group).collect();
    Some(
        classes(comp)
            .into_iter()
            .map(|c| c.into_iter().filter(|g| !named.contains(g)).collect::<Vec<usize>>())
            .filter(|c| c.len() >= 2)
            .collect(),
    )
}

/// The orbit representative: the states of each class's groups sorted.
pub fn canonical(s: &mut GlobalState, classes: &[Vec<usize>]) {
    for class in classes {
        let mut v: Vec<_> = class.iter().map(|&g| s[g]).collect();
        v.sort();
        for (&g, x) in class.iter().zip(v) {
            s[g] = x;
        }
    }
}

/// How much a search that answered "holds" explored: representatives and transitions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Explored {
    pub states: usize,
    pub transitions: usize,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Reach {
    /// No reachable state is bad; `states` representatives were explored.
    NoneBad { states: usize, transitions: usize },
    /// Some reachable state is bad (the caller finds the counterexample).
    Bad,
    /// A limit of the budget was hit after `states` representatives.
    Limit { states: usize },
}

/// Breadth-first search over orbit representatives for a state with `bad(state)`.
pub fn reach(comp: &Composition<'_>, classes: &[Vec<usize>], bad: &dyn Fn(&GlobalState) -> bool, budget: &Budget) -> Reach {
    // Each representative is a vector in the set and, until expanded, in the
    // queue: its groups' states, the vector's header and the set's slot.
    let per_state = 2 * (comp.num_groups() * std::mem::size_of::<GroupState>() + 32);
    let mut init = comp.initial();
    canonical(&mut init, classes);
    let mut seen: HashSet<GlobalState> = HashSet::from([init.clone()]);
    let mut queue = VecDeque::from([init]);
    let mut transitions = 0;
    while let Some(s) = queue.pop_front() {
        if bad(&s) {
            return Reach::Bad;
        }
        for (_, mut t) in comp.successors(&s) {
            transitions += 1;
            canonical(&mut t, classes);
            if !seen.contains(&t) {
                if budget.check(seen.len() + 1, (seen.len() + 1) * per_state).is_err() {
                    return Reach::Limit { states: seen.len() };
                }
                seen.insert(t.clone());
                queue.push_back(t);
            }
        }
    }
    Reach::NoneBad { states: seen.len(), transitions }
}

/// Whether a team-level formula without X holds, by the fair emptiness
/// check of its product over orbit representatives, partial-order reduced
/// (see the module doc): `Some(Explored { states, transitions })` when the reduced
/// product has no accepting cycle; `None` when the reduction does not
/// apply (no class of interchangeable groups, a formula with X, a formula
/// that cannot be translated) or gives no "holds" answer (an accepting
/// cycle, which may come from an unfair run, or a limit).
pub fn formula_holds<S: AsRef<str>>(comp: &Composition<'_>, region_names: &[S], f: &Formula, budget: &Budget) -> Option<Explored> {
    use crate::check::couvreur::{couvreur, Emptiness};
    if crate::ltl::uses_next(f) {
        return None;
    }
    let cls = classes_for(comp, region_names, f)?;
    if cls.is_empty() {
        return None;
    }
    let tgba = crate::automata::ltl_to_tgba(&crate::ltl::negate(f)).ok()?;
    let mut product =
        crate::check::product::Product::new(comp, &tgba, region_names, Scope::Team).ok()?.with_partial_order().with_symmetry(&cls);
    let search = couvreur(&mut product, budget);
    match search.result {
        Emptiness::Empty => Some(Explored { states: search.states, transitions: search.transitions }),
        _ => None,
    }
}

/// `p` when `f` is `G p` with `p` free of temporal operators.
pub fn invariant_of(f: &Formula) -> Option<&Formula> {
    match f {
        Formula::Globally(p) if propositional(p) => Some(p),
        _ => None,
    }
}

fn propositional(f: &Formula) -> bool {
    match f {
        Formula::True | Formula::False | Formula::Atom(_) => true,
        Formula::Not(a) => propositional(a),
        Formula::And(a, b) | Formula::Or(a, b) | Formula::Implies(a, b) | Formula::Equiv(a, b) => propositional(a) && propositional(b),
        _ => false,
    }
}

/// Truth of a propositional formula when exactly the atoms in `true_regions` hold (regions and group atoms).
pub fn prop_holds(f: &Formula, true_regions: &std::collections::BTreeSet<&str>) -> bool {
    match f {
        Formula::True => true,
        Formula::False => false,
        Formula::Atom(a) => true_regions.contains(a.as_str()),
        Formula::Not(a) => !prop_holds(a, true_regions),
        Formula::And(a, b) => prop_holds(a, true_regions) && prop_holds(b, true_regions),
        Formula::Or(a, b) => prop_holds(a, true_regions) || prop_holds(b, true_regions),
        Formula::Implies(a, b) => !prop_holds(a, true_regions) || prop_holds(b, true_regions),
        Formula::Equiv(a, b) => prop_holds(a, true_regions) == prop_holds(b, true_regions),
        _ => false,
    }
}

/// A violated invariant `G p` of a team with interchangeable groups: the
/// shortest path over orbit representatives to a state where `p` fails
/// (breadth-first), re-expanded to the concrete groups (each step of a
/// representative's group is taken by a concrete group in the same state,
/// which the permutation maps it to), then closed by a round-robin
/// schedule from that state until a round ends where an earlier one
/// ended, which is weakly fair (each group steps at its turn or cannot).
/// The caller replays the lasso (`check::replay`). With the lasso, the
/// representatives and transitions the search generated. `None` when `f` is not
/// such an invariant, no class applies, no bad state is reached or the
/// schedule does not close within `budget` (states, bytes and deadline, the
/// schedule's states counted with the search's), or within `max_rounds`.
pub fn invariant_counterexample<S: AsRef<str>>(
    comp: &Composition<'_>,
    region_names: &[S],
    f: &Formula,
    budget: &Budget,
    max_rounds: usize,
) -> Option<(Lasso, usize, usize)> {
    let p = invariant_of(f)?;
    let cls = classes_for(comp, region_names, f)?;
    if cls.is_empty() {
        return None;
    }
    let props = group_props(comp, region_names, f, Scope::Team).ok()?;
    let bad = |s: &GlobalState| {
        let names: std::collections::BTreeSet<&str> = comp
            .true_regions(s, Scope::Team)
            .into_iter()
            .map(|r| region_names[r].as_ref())
            .chain(true_group_props(comp, s, &props))
            .collect();
        !prop_holds(p, &names)
    };
    let per_state = 2 * (comp.num_groups() * std::mem::size_of::<GroupState>() + 32);
    let (quotient, states, transitions) = quotient_path(comp, &cls, &bad, budget, per_state)?;
    let (prefix, s) = reexpand(comp, &cls, &quotient)?;
    if !bad(&s) {
        return None;
    }
    let lasso = round_robin_lasso(comp, prefix, s, budget, per_state, states, max_rounds)?;
    Some((lasso, states, transitions))
}

/// The shortest path over orbit representatives from the initial one to a
/// `bad` one (breadth-first, with parents), each representative with the
/// step taken from it; with the representatives and transitions generated.
/// `None` when no bad state is reached within `budget`.
fn quotient_path(
    comp: &Composition<'_>,
    cls: &[Vec<usize>],
    bad: &dyn Fn(&GlobalState) -> bool,
    budget: &Budget,
    per_state: usize,
) -> Option<(Vec<(GlobalState, Step)>, usize, usize)> {
    let mut init = comp.initial();
    canonical(&mut init, cls);
    let mut parent: HashMap<GlobalState, Option<(GlobalState, Step)>> = HashMap::from([(init.clone(), None)]);
    let mut queue = VecDeque::from([init]);
    let mut transitions = 0;
    let target = loop {
        let r = queue.pop_front()?;
        if bad(&r) {
            break r;
        }
        for (step, mut t) in comp.successors(&r) {
            transitions += 1;
            canonical(&mut t, cls);
            if !parent.contains_key(&t) {
                budget.check(parent.len() + 1, (parent.len() + 1) * per_state).ok()?;
                parent.insert(t.clone(), Some((r.clone(), step)));
                queue.push_back(t);
            }
        }
    };
    let mut quotient: Vec<(GlobalState, Step)> = Vec::new();
    let mut cur = target;
    while let Some(Some((r, step))) = parent.get(&cur) {
        quotient.push((r.clone(), step.clone()));
        cur = r.clone();
    }
    quotient.reverse();
    Some((quotient, parent.len(), transitions))
}

/// The concrete run the representatives' path `quotient` stands for, and
/// the state it ends in. Re-expansion: the concrete state stays in the
/// orbit of the representative, a representative's group's step taken by
/// the concrete group of its class in the same state.
fn reexpand(
    comp: &Composition<'_>,
    cls: &[Vec<usize>],
    quotient: &[(GlobalState, Step)],
) -> Option<(Vec<(LassoState, Step)>, GlobalState)> {
    let class_of = |g: usize| cls.iter().find(|c| c.contains(&g));
    let mut s = comp.initial();
    let mut prefix: Vec<(LassoState, Step)> = Vec::new();
    for (r, step) in quotient {
        let h = step.group()?;
        let g = match class_of(h) {
            Some(c) => *c.iter().find(|&&m| s[m] == r[h])?,
            None => h,
        };
        let (concrete, next) = comp.successors(&s).into_iter().find(|(st, _)| match (st, step) {
            (Step::Depart { group, from, to }, Step::Depart { from: f2, to: t2, .. }) => *group == g && from == f2 && to == t2,
            (Step::Arrive { group, from, to, .. }, Step::Arrive { from: f2, to: t2, .. }) => *group == g && from == f2 && to == t2,
            _ => false,
        })?;
        prefix.push((LassoState { comp: s, aut: 0 }, concrete));
        s = next;
    }
    Some((prefix, s))
}

/// The lasso of `prefix` (ending in `s`) closed by a round-robin schedule
/// from `s`, round after round until a round ends in a state where an
/// earlier one ended. The schedule's states are counted with the search's
/// `searched` ones against `budget`; `None` past it or past `max_rounds`.
fn round_robin_lasso(
    comp: &Composition<'_>,
    mut prefix: Vec<(LassoState, Step)>,
    mut s: GlobalState,
    budget: &Budget,
    per_state: usize,
    searched: usize,
    max_rounds: usize,
) -> Option<Lasso> {
    let mut trace: Vec<(GlobalState, Step)> = Vec::new();
    let mut ends: HashMap<GlobalState, usize> = HashMap::new();
    for _ in 0..max_rounds {
        // The trace and the round ends, as for the search above.
        budget.check(searched + trace.len(), (searched + trace.len() + ends.len()) * per_state).ok()?;
        if let Some(&k) = ends.get(&s) {
            let cycle: Vec<(LassoState, Step)> =
                trace.split_off(k).into_iter().map(|(c, st)| (LassoState { comp: c, aut: 0 }, st)).collect();
            prefix.extend(trace.into_iter().map(|(c, st)| (LassoState { comp: c, aut: 0 }, st)));
            return Some(Lasso { prefix, cycle });
        }
        ends.insert(s.clone(), trace.len());
        if comp.is_deadlock(&s) {
            trace.push((s.clone(), Step::Stutter));
            continue;
        }
        for g in 0..comp.num_groups() {
            // A disabled group has no step to take (and generating every successor to find none is wasted).
            if !comp.enabled(&s, g) {
                continue;
            }
            if let Some((step, next)) = comp.successors(&s).into_iter().find(|(st, _)| st.group() == Some(g)) {
                trace.push((s, step));
                s = next;
            }
        }
    }
    None
}

/// Deadlock freedom by symmetry-reduced reachability; `None` when it does not apply or finds one.
pub fn deadlock_free(comp: &Composition<'_>, budget: &Budget) -> Option<Explored> {
    let cls = classes(comp);
    if cls.is_empty() {
        return None;
    }
    match reach(comp, &cls, &|s: &GlobalState| comp.is_deadlock(s), budget) {
        Reach::NoneBad { states, transitions } => Some(Explored { states, transitions }),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::deadlock::{find_deadlock, find_deadlock_unreduced, DeadlockOutcome};
    use crate::check::formula::{check_formula, Outcome};
    use crate::skeleton::testkit::{cycle_group, random_team, team, Rng};

    const NAMES: [&str; 4] = ["A", "B", "C", "D"];

    #[test]
    fn identical_groups_form_a_class_and_the_quotient_is_smaller() {
        let t = team("sym", (0..4).map(|g| cycle_group(&format!("g{g}"), &[(0, None), (1, None), (2, None)])).collect(), 0);
        let comp = Composition::new(&t, 4).unwrap();
        assert_eq!(classes(&comp), vec![vec![0, 1, 2, 3]]);
        let f = crate::ltl::parse("G !D").unwrap();
        let states = formula_holds(&comp, &NAMES, &f, &crate::limits::Budget::states(1_000_000)).expect("holds").states;
        // 6 local states (3 AT, 3 MOVING) for 4 groups: 6^4 = 1296 states,
        // C(9, 4) = 126 orbits; the partial-order reduction keeps fewer.
        assert!(states < 126, "{states}");
        let live = crate::ltl::parse("G F A").unwrap();
        assert!(formula_holds(&comp, &NAMES, &live, &crate::limits::Budget::states(1_000_000)).is_some());
        assert!(matches!(
            find_deadlock_unreduced(&comp, &crate::limits::Budget::states(1_000_000)),
            DeadlockOutcome::Holds { states: 1296, .. }
        ));
    }

    /// The reduced answer agrees with the unreduced checks on random teams
    /// in which some groups are copies of others.
    #[test]
    fn reduction_agrees_with_the_full_search_on_random_symmetric_teams() {
        let mut rng = Rng(0x51_7e77);
        let formulas = ["G !(A & C)", "G (A | B | C | D)", "G !(B & D)", "G (A -> !C)"];
        let liveness = ["G F A", "G (A -> F C)", "F G !B", "G F B -> G F C", "(A U C) | G !A"];
        let (mut agreed, mut live_holds, mut expanded) = (0, 0, 0);
        for _ in 0..60 {
            let mut t = random_team(&mut rng, 2, 4);
            let copy = t.groups[0].clone();
            for k in 0..1 + rng.below(2) {
                let mut c = copy.clone();
                c.name = format!("copy{k}");
                t.groups.push(c);
            }
            let comp = Composition::new(&t, 4).unwrap();
            for f in formulas {
                let f = crate::ltl::parse(f).unwrap();
                let full = check_formula(&[&t], 4, &NAMES, &f, Scope::Team, &crate::limits::Budget::states(1_000_000));
                match formula_holds(&comp, &NAMES, &f, &crate::limits::Budget::states(1_000_000)) {
                    Some(_) => assert!(matches!(full, Outcome::Holds { .. }), "reduced says holds, full says {full:?}"),
                    None => {
                        assert!(matches!(full, Outcome::Violated { .. }), "reduced found a bad state, full says {full:?}");
                        // The re-expanded counterexample replays.
                        let (lasso, _, _) = invariant_counterexample(&comp, &NAMES, &f, &crate::limits::Budget::states(1_000_000), 10_000)
                            .expect("a re-expanded lasso");
                        assert_eq!(crate::check::replay::replay(&[&t], &NAMES, &lasso, &f, Scope::Team), Ok(()), "{f} on {t:?}");
                        expanded += 1;
                    }
                }
                agreed += 1;
            }
            // Liveness: only "holds" is ever answered, and it is never wrong.
            for f in liveness {
                let f = crate::ltl::parse(f).unwrap();
                let full = crate::check::formula::check_formula_with_tgba(
                    &[&t],
                    4,
                    &NAMES,
                    &f,
                    &crate::automata::ltl_to_tgba(&crate::ltl::negate(&f)).unwrap(),
                    Scope::Team,
                    &crate::limits::Budget::states(1_000_000),
                    crate::check::formula::Reduction::None,
                );
                if formula_holds(&comp, &NAMES, &f, &crate::limits::Budget::states(1_000_000)).is_some() {
                    assert!(matches!(full, Outcome::Holds { .. }), "{f}: reduced says holds, full says {full:?} on {t:?}");
                    live_holds += 1;
                }
            }
            let dl = matches!(find_deadlock(&comp, &crate::limits::Budget::states(1_000_000)), DeadlockOutcome::Holds { .. });
            assert_eq!(deadlock_free(&comp, &crate::limits::Budget::states(1_000_000)).is_some(), dl);
        }
        assert_eq!(agreed, 240);
        assert!(live_holds > 40, "{live_holds}");
        assert!(expanded > 20, "{expanded}");
    }
}
