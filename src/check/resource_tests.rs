//! Differential tests of resources (docs/plan-format.md, rule 8) in the
//! composition and its reductions: on random teams with random resources,
//! no reachable state has more groups MOVING through a resource than its
//! capacity, the reduced formula search gives the full product's verdict
//! (every counterexample replayed by the independent rules), the reduced
//! deadlock search gives the unreduced one's deadlocks and starved groups,
//! and no deadlock has a group that only a lock stops.

use std::collections::{HashSet, VecDeque};

use crate::check::deadlock::{find_deadlock, find_deadlock_unreduced, DeadlockOutcome};
use crate::check::formula::{check_formula_with_tgba, check_robot_formula_with_tgba, Outcome, Reduction};
use crate::check::replay::replay;
use crate::limits::Budget;
use crate::ltl::parse;
use crate::plan::{Resource, Team};
use crate::skeleton::testkit::{random_team_shaped, Rng, Shape};
use crate::skeleton::{Composition, GroupState, Scope};

const NAMES: [&str; 4] = ["A", "B", "C", "D"];

/// A random team over A..D with one to three resources between random
/// pairs of regions, capacity 1 or 2.
fn team_with_resources(rng: &mut Rng) -> Team {
    let mut t =
        random_team_shaped(rng, Shape { min_groups: 2, max_groups: 4, max_states: 4, num_regions: 4, sync_odds: 5, dead_end_odds: 12 });
    for k in 0..1 + rng.below(3) {
        let a = rng.below(4);
        let b = (a + 1 + rng.below(3)) % 4;
        let regions = [a.min(b), a.max(b)];
        if t.resources.iter().any(|r| r.regions == regions) {
            continue;
        }
        t.resources.push(Resource { name: format!("r{k}"), regions, capacity: 1 + (rng.below(3) == 0) as u32, json_path: String::new() });
    }
    t
}

fn formula(rng: &mut Rng) -> String {
    let mut atom = || NAMES[rng.below(4)];
    let (a, b, c) = (atom(), atom(), atom());
    match rng.below(6) {
        0 => format!("G F {a}"),
        1 => format!("G ({a} -> F {b})"),
        2 => format!("G !({a} & {b})"),
        3 => format!("F G ({a} | {b})"),
        4 => format!("G F {a} & G F ({b} & !{c})"),
        _ => format!("({a} U {b}) | G F {c}"),
    }
}

fn verdict(o: &Outcome) -> &'static str {
    match o {
        Outcome::Holds { .. } => "holds",
        Outcome::Violated { .. } => "violated",
        Outcome::Inconclusive { .. } => "inconclusive",
    }
}

#[test]
fn reachable_states_respect_every_capacity_and_no_deadlock_is_a_lock() {
    let mut rng = Rng(0x7e50_11ce_0001);
    let mut refused = 0;
    for i in 0..300 {
        let t = team_with_resources(&mut rng);
        let comp = Composition::new(&t, 4).unwrap();
        let mut seen = HashSet::from([comp.initial()]);
        let mut queue = VecDeque::from([comp.initial()]);
        while let Some(s) = queue.pop_front() {
            for (k, r) in t.resources.iter().enumerate() {
                let moving = (0..s.len())
                    .filter(
                        |&g| matches!(s[g], GroupState::Moving { from, to } if comp.resource_of(g, from as usize, to as usize) == Some(k)),
                    )
                    .count();
                assert!(moving <= r.capacity as usize, "case {i}: {moving} groups through {} of capacity {}", r.name, r.capacity);
            }
            if comp.is_deadlock(&s) {
                assert!(s.iter().all(|g| matches!(g, GroupState::At { .. })), "case {i}: a deadlock with a group MOVING");
            }
            // A free group with a successor that cannot step is stopped by a lock.
            refused += (0..s.len())
                .filter(|&g| matches!(s[g], GroupState::At { state, waiting: false } if !t.groups[g].lts.succ[state as usize].is_empty()))
                .filter(|&g| !comp.enabled(&s, g))
                .count();
            for (_, next) in comp.successors(&s) {
                if seen.insert(next.clone()) {
                    queue.push_back(next);
                }
            }
        }
    }
    assert!(refused > 15, "a lock stopped a group only {refused} times");
}

#[test]
fn with_resources_the_reduced_searches_agree_with_the_full_ones() {
    let mut rng = Rng(0x7e50_11ce_0002);
    let (mut holds, mut violated, mut deadlocks) = (0, 0, 0);
    for i in 0..300 {
        let t = team_with_resources(&mut rng);
        let text = formula(&mut rng);
        let f = parse(&text).unwrap();
        let negated = crate::automata::ltl_to_tgba(&crate::ltl::negate(&f)).unwrap();
        let budget = Budget::states(2_000_000);
        let robot = i % 4 == 0;
        let run = |r: Reduction| {
            if robot {
                check_robot_formula_with_tgba(&[&t], 4, &NAMES, &f, &negated, &budget, r)
            } else {
                check_formula_with_tgba(&[&t], 4, &NAMES, &f, &negated, Scope::Team, &budget, r)
            }
        };
        let (full, reduced) = (run(Reduction::None), run(Reduction::PartialOrder));
        assert_eq!(verdict(&full), verdict(&reduced), "case {i}: {text} on {t:?}:\nfull {full:?}\nreduced {reduced:?}");
        match &reduced {
            Outcome::Holds { .. } => holds += 1,
            Outcome::Violated { lasso, scope, .. } => {
                assert_eq!(replay(&[&t], &NAMES, lasso, &f, *scope), Ok(()), "case {i}: {text}");
                violated += 1;
            }
            Outcome::Inconclusive { reason, .. } => panic!("case {i}: {reason}"),
        }
        let comp = Composition::new(&t, 4).unwrap();
        match (find_deadlock_unreduced(&comp, &budget), find_deadlock(&comp, &budget)) {
            (DeadlockOutcome::Violated { .. }, DeadlockOutcome::Violated { deadlock, .. }) => {
                assert!(comp.is_deadlock(&deadlock), "case {i}");
                deadlocks += 1;
            }
            (DeadlockOutcome::Holds { starved: Some(a), .. }, DeadlockOutcome::Holds { starved: Some(b), .. }) => {
                let groups = |v: &[crate::check::deadlock::Starved]| v.iter().map(|s| s.group).collect::<Vec<_>>();
                assert_eq!(groups(&a), groups(&b), "case {i}: {t:?}");
            }
            (a, b) => panic!("case {i}: {a:?} vs {b:?} on {t:?}"),
        }
    }
    assert!(holds > 50 && violated > 50 && deadlocks > 5, "holds {holds}, violated {violated}, deadlocks {deadlocks}");
}
