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
//! Used for the two questions where this is exact and needs no fairness:
//! `G p` with `p` propositional over team-level propositions (every
//! reachable state lies on a weakly fair run, since from any state a
//! round-robin schedule is fair, so `G p` fails iff a `!p` state is
//! reachable) and deadlock freedom. When the reduced search finds a bad
//! state the caller re-runs the unreduced check, which produces the
//! counterexample; the reduction itself only ever answers "holds".
//!
//! Cost: at most (number of orbits) states instead of (number of states);
//! for k identical groups each with m local states about m^k / k! fewer.

use std::collections::{BTreeSet, HashSet, VecDeque};

use crate::limits::Budget;
use crate::ltl::Formula;
use crate::skeleton::{Composition, GlobalState, GroupState, Scope};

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

/// Truth of a propositional formula when exactly the regions in `true_regions` hold.
pub fn prop_holds(f: &Formula, true_regions: &BTreeSet<&str>) -> bool {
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

/// Whether `G p` holds over the team-level propositions, by symmetry-reduced
/// reachability; `None` when the reduction does not apply (no class, not an
/// invariant) or gives no "holds" answer.
pub fn invariant_holds<S: AsRef<str>>(comp: &Composition<'_>, region_names: &[S], f: &Formula, budget: &Budget) -> Option<(usize, usize)> {
    let p = invariant_of(f)?;
    let cls = classes(comp);
    if cls.is_empty() {
        return None;
    }
    let bad = |s: &GlobalState| {
        let names: BTreeSet<&str> = comp.true_regions(s, Scope::Team).into_iter().map(|r| region_names[r].as_ref()).collect();
        !prop_holds(p, &names)
    };
    match reach(comp, &cls, &bad, budget) {
        Reach::NoneBad { states, transitions } => Some((states, transitions)),
        _ => None,
    }
}

/// Deadlock freedom by symmetry-reduced reachability; `None` when it does not apply or finds one.
pub fn deadlock_free(comp: &Composition<'_>, budget: &Budget) -> Option<(usize, usize)> {
    let cls = classes(comp);
    if cls.is_empty() {
        return None;
    }
    match reach(comp, &cls, &|s: &GlobalState| comp.is_deadlock(s), budget) {
        Reach::NoneBad { states, transitions } => Some((states, transitions)),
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
        let (states, _) = invariant_holds(&comp, &NAMES, &f, &crate::limits::Budget::states(1_000_000)).expect("holds");
        // 6 local states (3 AT, 3 MOVING) for 4 groups: 6^4 = 1296 states, C(9, 4) = 126 orbits.
        assert_eq!(states, 126);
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
        let mut agreed = 0;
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
                match invariant_holds(&comp, &NAMES, &f, &crate::limits::Budget::states(1_000_000)) {
                    Some(_) => assert!(matches!(full, Outcome::Holds { .. }), "reduced says holds, full says {full:?}"),
                    None => assert!(matches!(full, Outcome::Violated { .. }), "reduced found a bad state, full says {full:?}"),
                }
                agreed += 1;
            }
            let dl = matches!(find_deadlock(&comp, &crate::limits::Budget::states(1_000_000)), DeadlockOutcome::Holds { .. });
            assert_eq!(deadlock_free(&comp, &crate::limits::Budget::states(1_000_000)).is_some(), dl);
        }
        assert_eq!(agreed, 240);
    }
}
