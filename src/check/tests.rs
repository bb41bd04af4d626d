//! Behaviour tests of the temporal check on hand-built teams and automata,
//! and a differential test of Couvreur's search against a naive one.

use crate::automata::{Cube, Edge, Tgba};
use crate::check::couvreur::{couvreur, Emptiness};
use crate::check::deadlock::{find_deadlock, find_deadlock_unreduced, DeadlockOutcome};
use crate::check::formula::{check_formula_with_tgba, check_robot_formula_with_tgba, Outcome, Reduction};
use crate::check::lasso::Lasso;
use crate::check::product::Product;
use crate::check::replay::{replay, ReplayError};
use crate::ltl::{parse, Formula};
use crate::plan::Team;
use crate::skeleton::testkit::{cycle_group, lts_group, random_team, team, Rng};
use crate::skeleton::{Composition, GroupState, Scope, Step};

const A: usize = 0;
const B: usize = 1;
const C: usize = 2;
const NAMES: [&str; 4] = ["A", "B", "C", "D"];

/// A hand-written automaton edge: (src, dst, positive aps, negative aps, acc).
type HandEdge<'a> = (usize, usize, &'a [&'a str], &'a [&'a str], u64);

/// An automaton over `aps`.
fn tgba(aps: &[&str], num_acc: usize, edges: &[HandEdge<'_>]) -> Tgba {
    let bit = |names: &[&str]| names.iter().fold(0u64, |m, n| m | (1 << aps.iter().position(|a| a == n).expect("ap")));
    let n = edges.iter().map(|e| e.0.max(e.1)).max().unwrap_or(0) + 1;
    let mut out = vec![Vec::new(); n];
    for &(s, d, pos, neg, acc) in edges {
        out[s].push(Edge { dst: d, label: Cube { pos: bit(pos), neg: bit(neg) }, acc });
    }
    Tgba { aps: aps.iter().map(|s| s.to_string()).collect(), initial: 0, num_acc, edges: out }
}

/// A formula with the automaton of its negation.
struct Case {
    formula: Formula,
    negated: Tgba,
}

/// `G !(A & C)`; the automaton reads `F (A & C)`.
fn mutex_a_c() -> Case {
    Case {
        formula: parse("G !(A & C)").unwrap(),
        negated: tgba(&["A", "C"], 1, &[(0, 0, &[], &[], 0), (0, 1, &["A", "C"], &[], 0), (1, 1, &[], &[], 1)]),
    }
}

/// `G F A`; the automaton reads `F G !A`.
fn infinitely_often_a() -> Case {
    Case {
        formula: parse("G F A").unwrap(),
        negated: tgba(&["A"], 1, &[(0, 0, &[], &[], 0), (0, 1, &[], &["A"], 0), (1, 1, &[], &["A"], 1)]),
    }
}

/// `G !C`; the automaton reads `F C`.
fn never_c() -> Case {
    Case { formula: parse("G !C").unwrap(), negated: tgba(&["C"], 1, &[(0, 0, &[], &[], 0), (0, 1, &["C"], &[], 0), (1, 1, &[], &[], 1)]) }
}

/// `F G !A | F G !C`; the automaton reads `G F A & G F C` (two acceptance sets).
fn not_both_infinitely_often() -> Case {
    Case {
        formula: parse("F G !A | F G !C").unwrap(),
        negated: tgba(
            &["A", "C"],
            2,
            &[(0, 0, &["A", "C"], &[], 0b11), (0, 0, &["A"], &["C"], 0b01), (0, 0, &["C"], &["A"], 0b10), (0, 0, &[], &["A", "C"], 0)],
        ),
    }
}

fn check(t: &Team, case: &Case, scope: Scope, max_states: usize) -> Outcome {
    check_formula_with_tgba(
        &[t],
        4,
        &NAMES,
        &case.formula,
        &case.negated,
        scope,
        &crate::limits::Budget::states(max_states),
        Reduction::PartialOrder,
    )
}

fn violated(out: Outcome) -> Lasso {
    match out {
        Outcome::Violated { lasso, .. } => lasso,
        other => panic!("expected a violation, got {other:?}"),
    }
}

/// Phases separated by barriers: g1 visits A between s0 and s1, g2 visits C
/// between s1 and s0, so A and C are never occupied together.
fn phased_team(with_sync: bool) -> Team {
    let l = |k: usize| with_sync.then_some(k);
    team(
        "phased",
        vec![cycle_group("g1", &[(B, l(0)), (A, None), (B, l(1))]), cycle_group("g2", &[(B, l(0)), (B, l(1)), (C, None)])],
        if with_sync { 2 } else { 0 },
    )
}

#[test]
fn mutual_exclusion_holds_only_with_the_sync_barriers() {
    let out = check(&phased_team(true), &mutex_a_c(), Scope::Team, 100_000);
    assert!(matches!(out, Outcome::Holds { .. }), "{out:?}");
    let lasso = violated(check(&phased_team(false), &mutex_a_c(), Scope::Team, 100_000));
    // The counterexample reaches a state where A and C are both true.
    let t = phased_team(false);
    let comp = Composition::new(&t, 4).unwrap();
    let both = lasso.prefix.iter().chain(&lasso.cycle).any(|(s, _)| comp.region_valuation(&s.comp) & 0b101 == 0b101);
    assert!(both);
    assert_eq!(replay(&[&t], &NAMES, &lasso, &mutex_a_c().formula, Scope::Team), Ok(()));
}

/// g1 alternates B and A; g2 loops in C forever, always enabled.
fn lazy_team() -> Team {
    team("lazy", vec![cycle_group("g1", &[(B, None), (A, None)]), cycle_group("g2", &[(C, None)])], 0)
}

#[test]
fn liveness_holds_under_weak_fairness_although_an_unfair_run_violates_it() {
    let t = lazy_team();
    let out = check(&t, &infinitely_often_a(), Scope::Team, 100_000);
    assert!(matches!(out, Outcome::Holds { .. }), "{out:?}");
    // The unfair run: g2 steps forever while g1 stays at B, never seeing A.
    let comp = Composition::new(&t, 4).unwrap();
    let s0 = comp.initial();
    let (d, s1) = comp.successors(&s0).into_iter().find(|(st, _)| st.group() == Some(1)).unwrap();
    let (a, s2) = comp.successors(&s1).into_iter().find(|(st, _)| st.group() == Some(1)).unwrap();
    assert_eq!(s2, s0);
    let unfair = Lasso {
        prefix: vec![],
        cycle: vec![(crate::check::LassoState { comp: s0, aut: 1 }, d), (crate::check::LassoState { comp: s1, aut: 1 }, a)],
    };
    assert_eq!(replay(&[&t], &NAMES, &unfair, &infinitely_often_a().formula, Scope::Team), Err(ReplayError::Unfair { group: "g1".into() }));
}

#[test]
fn liveness_fails_when_a_group_stops_for_good() {
    // g1 goes to A once and then stays in B (no successor): G F A fails even
    // under fairness (g1 is disabled, g2 keeps moving).
    let t = team("t", vec![lts_group("g1", &[(A, None), (B, None)], 0, &[(0, 1)]), cycle_group("g2", &[(C, None)])], 0);
    let lasso = violated(check(&t, &infinitely_often_a(), Scope::Team, 100_000));
    assert!(lasso.cycle.iter().all(|(s, _)| s.comp[0] == GroupState::At { state: 1, waiting: false }));
}

#[test]
fn generalized_acceptance_needs_every_set_on_the_cycle() {
    // g1 visits A and g2 visits C forever: G F A & G F C holds on every fair
    // run, so F G !A | F G !C is violated.
    let t = team("t", vec![cycle_group("g1", &[(A, None), (B, None)]), cycle_group("g2", &[(C, None), (B, None)])], 0);
    let lasso = violated(check(&t, &not_both_infinitely_often(), Scope::Team, 100_000));
    let comp = Composition::new(&t, 4).unwrap();
    let vals: Vec<u64> = lasso.cycle.iter().map(|(s, _)| comp.region_valuation(&s.comp)).collect();
    assert!(vals.iter().any(|v| v & 1 != 0) && vals.iter().any(|v| v & 4 != 0));
    // With C never visited the formula holds.
    let t = team("t", vec![cycle_group("g1", &[(A, None), (B, None)]), cycle_group("g2", &[(B, None), (D_REGION, None)])], 0);
    let out = check(&t, &not_both_infinitely_often(), Scope::Team, 100_000);
    assert!(matches!(out, Outcome::Holds { .. }), "{out:?}");
}

const D_REGION: usize = 3;

/// Crossed barriers: g1 waits at s0 for g2, g2 waits at s1 for g1.
fn crossed_team() -> Team {
    team(
        "crossed",
        vec![cycle_group("g1", &[(A, Some(0)), (B, Some(1))]), cycle_group("g2", &[(D_REGION, None), (C, Some(1)), (B, Some(0))])],
        2,
    )
}

#[test]
fn barrier_that_can_never_fill_is_a_deadlock_with_a_shortest_path() {
    let t = crossed_team();
    let comp = Composition::new(&t, 4).unwrap();
    match find_deadlock(&comp, &crate::limits::Budget::states(1000)) {
        DeadlockOutcome::Violated { path, deadlock, .. } => {
            assert_eq!(path.len(), 2, "g2 departs and arrives at its s1 state");
            assert_eq!(deadlock, vec![GroupState::At { state: 0, waiting: true }, GroupState::At { state: 1, waiting: true }]);
            assert!(comp.is_deadlock(&deadlock));
        }
        other => panic!("expected a deadlock, got {other:?}"),
    }
    // The phased team is deadlock-free and starves nobody.
    let t = phased_team(true);
    let comp = Composition::new(&t, 4).unwrap();
    match find_deadlock(&comp, &crate::limits::Budget::states(1000)) {
        DeadlockOutcome::Holds { starved, states, .. } => {
            assert_eq!(starved, Some(Vec::new()));
            assert!(states > 1);
        }
        other => panic!("expected no deadlock, got {other:?}"),
    }
}

/// The reduced deadlock search against the full one on random teams: the
/// same answer, the same starved groups, every path a real one ending in a
/// deadlock, never more states.
#[test]
fn reduced_deadlock_search_agrees_with_the_full_one_on_random_teams() {
    let mut rng = Rng(0x0dea_d10c_5eed_0004);
    let (mut deadlocks, mut starving) = (0, 0);
    for i in 0..400 {
        let t = random_team(&mut rng, 5, 4);
        let comp = Composition::new(&t, 4).unwrap();
        let budget = crate::limits::Budget::states(1_000_000);
        let full = find_deadlock_unreduced(&comp, &budget);
        let reduced = find_deadlock(&comp, &budget);
        match (&full, &reduced) {
            (DeadlockOutcome::Violated { .. }, DeadlockOutcome::Violated { path, deadlock, .. }) => {
                assert!(comp.is_deadlock(deadlock), "case {i}");
                let mut s = comp.initial();
                for (state, step) in path {
                    assert_eq!(&s, state, "case {i}");
                    s = comp.successors(&s).into_iter().find(|(st, _)| st == step).expect("a real step").1;
                }
                assert_eq!(&s, deadlock, "case {i}");
                deadlocks += 1;
            }
            (
                DeadlockOutcome::Holds { starved: Some(a), states: n_full, .. },
                DeadlockOutcome::Holds { starved: Some(b), states: n_reduced, .. },
            ) => {
                let groups = |v: &[crate::check::deadlock::Starved]| v.iter().map(|s| s.group).collect::<Vec<_>>();
                assert_eq!(groups(a), groups(b), "case {i}: {t:?}");
                assert!(n_reduced <= n_full, "case {i}");
                for s in b {
                    assert!(matches!(s.state[s.group], GroupState::At { waiting: true, .. }), "case {i}");
                }
                starving += (!b.is_empty()) as usize;
            }
            _ => panic!("case {i}: {full:?} vs {reduced:?} on {t:?}"),
        }
    }
    assert!(deadlocks > 20 && starving > 30, "deadlocks {deadlocks}, starving {starving}");
}

#[test]
fn deadlock_repeats_forever_in_formula_checks() {
    // Crossed barriers reached after one move of g2: B is never visited, so
    // G F B fails, and the lasso's cycle is the deadlock's stutter.
    let case = Case {
        formula: parse("G F B").unwrap(),
        negated: tgba(&["B"], 1, &[(0, 0, &[], &[], 0), (0, 1, &[], &["B"], 0), (1, 1, &[], &["B"], 1)]),
    };
    let t = team(
        "crossed",
        vec![cycle_group("g1", &[(A, Some(0)), (B, Some(1))]), cycle_group("g2", &[(D_REGION, None), (C, Some(1)), (A, Some(0))])],
        2,
    );
    let lasso = violated(check(&t, &case, Scope::Team, 1000));
    assert!(lasso.cycle.iter().all(|(_, s)| *s == Step::Stutter));
}

#[test]
fn group_waiting_forever_while_others_move_is_reported_starved() {
    // g2 has an s0 state it can never reach; g1 waits at s0 forever while g2
    // loops: no deadlock, but g1 is starved.
    let t = team("t", vec![cycle_group("g1", &[(A, Some(0)), (B, None)]), lts_group("g2", &[(C, None), (B, Some(0))], 0, &[(0, 0)])], 1);
    let comp = Composition::new(&t, 4).unwrap();
    match find_deadlock(&comp, &crate::limits::Budget::states(1000)) {
        DeadlockOutcome::Holds { starved: Some(starved), .. } => {
            assert_eq!(starved.len(), 1);
            assert_eq!(starved[0].group, 0);
        }
        other => panic!("expected no deadlock, got {other:?}"),
    }
    // A waiting group is disabled, so the run where g1 waits forever at A is
    // fair: G F B fails on it.
    let case = Case {
        formula: parse("G F B").unwrap(),
        negated: tgba(&["B"], 1, &[(0, 0, &[], &[], 0), (0, 1, &[], &["B"], 0), (1, 1, &[], &["B"], 1)]),
    };
    violated(check(&t, &case, Scope::Team, 1000));
}

#[test]
fn a_group_starved_on_a_fair_cycle_the_run_may_leave_is_reported() {
    // g1 waits at A for g2, which may go to B (the barrier: both released)
    // or loop C <-> D forever. The reachable space is one bottom SCC in
    // which g1 also moves, yet the fair run where g2 loops starves g1.
    let g2 = lts_group("g2", &[(C, None), (D_REGION, None), (B, Some(0))], 0, &[(0, 1), (1, 0), (0, 2), (2, 0)]);
    let t = team("t", vec![cycle_group("g1", &[(A, Some(0)), (B, None)]), g2], 1);
    let comp = Composition::new(&t, 4).unwrap();
    match find_deadlock(&comp, &crate::limits::Budget::states(1000)) {
        DeadlockOutcome::Holds { starved: Some(starved), .. } => {
            assert_eq!(starved.iter().map(|s| s.group).collect::<Vec<_>>(), vec![0], "{starved:?}");
            assert!(starved[0].path.is_empty(), "g1 waits from the start");
        }
        other => panic!("expected no deadlock, got {other:?}"),
    }
    // Without the C <-> D loop, g2 must come to the barrier: nobody starves.
    let g2 = lts_group("g2", &[(C, None), (B, Some(0))], 0, &[(0, 1), (1, 0)]);
    let t = team("t", vec![cycle_group("g1", &[(A, Some(0)), (B, None)]), g2], 1);
    let comp = Composition::new(&t, 4).unwrap();
    assert!(
        matches!(find_deadlock(&comp, &crate::limits::Budget::states(1000)), DeadlockOutcome::Holds { starved: Some(s), .. } if s.is_empty())
    );
}

#[test]
fn state_limit_gives_inconclusive_never_holds() {
    let t = phased_team(true);
    let out = check(&t, &mutex_a_c(), Scope::Team, 3);
    assert!(matches!(&out, Outcome::Inconclusive { reason, states, .. } if reason.contains("limit") && *states > 3), "{out:?}");
    let comp = Composition::new(&t, 4).unwrap();
    assert!(matches!(find_deadlock(&comp, &crate::limits::Budget::states(3)), DeadlockOutcome::Inconclusive { .. }));
}

#[test]
fn tampered_lasso_is_rejected_by_replay() {
    let t = phased_team(false);
    let case = mutex_a_c();
    let lasso = violated(check(&t, &case, Scope::Team, 100_000));
    let ok = |l: &Lasso| replay(&[&t], &NAMES, l, &case.formula, Scope::Team);
    assert_eq!(ok(&lasso), Ok(()));

    // A state changed: some group's state replaced by another one.
    let mut bad = lasso.clone();
    let last = bad.cycle.len() - 1;
    bad.cycle[last].0.comp[0] = match bad.cycle[last].0.comp[0] {
        GroupState::At { state, .. } => GroupState::At { state: (state + 1) % 3, waiting: false },
        GroupState::Moving { from, .. } => GroupState::At { state: from, waiting: false },
    };
    assert!(matches!(ok(&bad), Err(ReplayError::IllegalStep { .. })), "{:?}", ok(&bad));

    // A step dropped from the cycle: it no longer closes.
    let mut bad = lasso.clone();
    bad.cycle.pop();
    if !bad.cycle.is_empty() {
        assert!(ok(&bad).is_err());
    }

    // A wrong start.
    let mut bad = lasso.clone();
    let first = if bad.prefix.is_empty() { &mut bad.cycle[0].0 } else { &mut bad.prefix[0].0 };
    first.comp[1] = GroupState::At { state: 2, waiting: false };
    assert!(ok(&bad).is_err());

    // The right run against a formula it satisfies.
    assert_eq!(replay(&[&t], &NAMES, &lasso, &parse("F B").unwrap(), Scope::Team), Err(ReplayError::FormulaHolds));
}

#[test]
fn replay_rejects_a_wrong_release_list() {
    let t = phased_team(true);
    let comp = Composition::new(&t, 4).unwrap();
    // Run until some arrival releases a barrier, then claim it released nobody.
    let mut s = comp.initial();
    let mut prefix = Vec::new();
    for _ in 0..10 {
        let (step, next) = comp.successors(&s).remove(0);
        let releasing = matches!(&step, Step::Arrive { released, .. } if !released.is_empty());
        prefix.push((crate::check::LassoState { comp: s.clone(), aut: 0 }, step));
        s = next;
        if releasing {
            break;
        }
    }
    if let Some((_, Step::Arrive { released, .. })) = prefix.last_mut() {
        released.clear();
    } else {
        panic!("no releasing arrival in 10 steps");
    }
    let lasso = Lasso { cycle: vec![(crate::check::LassoState { comp: s.clone(), aut: 0 }, comp.successors(&s).remove(0).0)], prefix };
    let err = replay(&[&t], &NAMES, &lasso, &parse("false").unwrap(), Scope::Team).unwrap_err();
    assert!(matches!(&err, ReplayError::IllegalStep { reason, .. } if reason.contains("releases")), "{err}");
}

#[test]
fn robot_formula_names_the_violating_group() {
    // Only g2 ever visits C: G !C holds for g1's robots, not for g2's.
    let t = team("t", vec![cycle_group("g1", &[(A, None), (B, None)]), cycle_group("g2", &[(B, None), (C, None)])], 0);
    let case = never_c();
    let g0 = check(&t, &case, Scope::Group(0), 10_000);
    assert!(matches!(g0, Outcome::Holds { .. }), "{g0:?}");
    let out = check_robot_formula_with_tgba(
        &[&t],
        4,
        &NAMES,
        &case.formula,
        &case.negated,
        &crate::limits::Budget::states(10_000),
        Reduction::PartialOrder,
    );
    match out {
        Outcome::Violated { scope, lasso, .. } => {
            assert_eq!(scope, Scope::Group(1));
            assert_eq!(replay(&[&t], &NAMES, &lasso, &case.formula, scope), Ok(()));
            // Under g1's propositions the same run is no counterexample.
            assert_eq!(replay(&[&t], &NAMES, &lasso, &case.formula, Scope::Group(0)), Err(ReplayError::FormulaHolds));
        }
        other => panic!("expected a violation, got {other:?}"),
    }
}

#[test]
fn unknown_proposition_is_inconclusive() {
    let case = Case {
        formula: parse("G !Z").unwrap(),
        negated: tgba(&["Z"], 1, &[(0, 0, &[], &[], 0), (0, 1, &["Z"], &[], 0), (1, 1, &[], &[], 1)]),
    };
    let out = check(&phased_team(true), &case, Scope::Team, 1000);
    assert!(matches!(&out, Outcome::Inconclusive { reason, .. } if reason.contains("Z")), "{out:?}");
}

// ---------------------------------------------------------------------------
// Differential: Couvreur's search against a naive full-product SCC check.

/// Whether the full product has a reachable SCC with an internal edge of
/// every mark (Kosaraju on the explicit graph).
fn naive_nonempty(product: &mut Product<'_, '_>) -> bool {
    let init = product.initial();
    let mut edges: Vec<Vec<(u32, u128)>> = Vec::new();
    let mut todo = vec![init];
    let mut seen = std::collections::BTreeSet::from([init]);
    while let Some(u) = todo.pop() {
        let out: Vec<(u32, u128)> = product.successors(u).into_iter().map(|e| (e.dst, e.marks)).collect();
        for &(v, _) in &out {
            if seen.insert(v) {
                todo.push(v);
            }
        }
        if edges.len() <= u as usize {
            edges.resize(u as usize + 1, Vec::new());
        }
        edges[u as usize] = out;
    }
    let n = product.num_states();
    edges.resize(n, Vec::new());
    // Kosaraju: order by finish time, then components on the reverse graph.
    fn visit(u: usize, g: &[Vec<(u32, u128)>], seen: &mut [bool], order: &mut Vec<usize>) {
        seen[u] = true;
        for &(v, _) in &g[u] {
            if !seen[v as usize] {
                visit(v as usize, g, seen, order);
            }
        }
        order.push(u);
    }
    let mut order = Vec::new();
    let mut vis = vec![false; n];
    visit(init as usize, &edges, &mut vis, &mut order);
    let mut rev = vec![Vec::new(); n];
    for (u, out) in edges.iter().enumerate() {
        for &(v, _) in out {
            rev[v as usize].push(u);
        }
    }
    let mut comp = vec![usize::MAX; n];
    let mut c = 0;
    for &u in order.iter().rev() {
        if comp[u] != usize::MAX {
            continue;
        }
        let mut stack = vec![u];
        comp[u] = c;
        while let Some(x) = stack.pop() {
            for &y in &rev[x] {
                if comp[y] == usize::MAX && vis[y] {
                    comp[y] = c;
                    stack.push(y);
                }
            }
        }
        c += 1;
    }
    let mut marks = vec![0u128; c];
    let mut has_edge = vec![false; c];
    for (u, out) in edges.iter().enumerate() {
        for &(v, m) in out {
            if vis[u] && comp[u] == comp[v as usize] {
                marks[comp[u]] |= m;
                has_edge[comp[u]] = true;
            }
        }
    }
    let all = product.all_marks();
    (0..c).any(|k| has_edge[k] && marks[k] & all == all)
}

#[test]
fn couvreur_agrees_with_naive_scc_check_and_every_lasso_replays() {
    let cases = [mutex_a_c(), infinitely_often_a(), never_c(), not_both_infinitely_often()];
    let mut rng = Rng(0x5eed_1234_abcd_0001);
    let (mut found, mut empty) = (0, 0);
    for _ in 0..200 {
        let t = random_team(&mut rng, 3, 4);
        let case = &cases[rng.below(cases.len())];
        let scope = if rng.below(3) == 0 { Scope::Group(0) } else { Scope::Team };
        let comp = Composition::new(&t, 4).unwrap();
        let mut p1 = Product::new(&comp, &case.negated, &NAMES, scope).unwrap();
        let naive = naive_nonempty(&mut p1);
        let mut p2 = Product::new(&comp, &case.negated, &NAMES, scope).unwrap();
        let search = couvreur(&mut p2, &crate::limits::Budget::states(1_000_000));
        assert_eq!(matches!(search.result, Emptiness::Accepting { .. }), naive, "team {t:?} formula {:?}", case.formula);
        let out = check(&t, case, scope, 1_000_000);
        match out {
            Outcome::Violated { .. } => {
                assert!(naive);
                found += 1;
            }
            Outcome::Holds { .. } => {
                assert!(!naive);
                empty += 1;
            }
            Outcome::Inconclusive { reason, .. } => panic!("{reason}: team {t:?}"),
        }
    }
    assert!(found > 20 && empty > 20, "found {found}, empty {empty}");
}

// ---------------------------------------------------------------------------
// End to end with the real translator (`crate::automata::ltl_to_tgba`).

fn check_text(t: &Team, text: &str, scope: Scope) -> Outcome {
    crate::check::check_formula(&[t], 4, &NAMES, &parse(text).unwrap(), scope, &crate::limits::Budget::states(1_000_000))
}

#[test]
fn translated_formulas_give_the_hand_built_verdicts() {
    let holds = |o: &Outcome| matches!(o, Outcome::Holds { .. });
    assert!(holds(&check_text(&phased_team(true), "G !(A & C)", Scope::Team)));
    violated(check_text(&phased_team(false), "G !(A & C)", Scope::Team));
    assert!(holds(&check_text(&lazy_team(), "G F A", Scope::Team)));
    assert!(holds(&check_text(&lazy_team(), "G F A & G F B & G C", Scope::Team)));
    violated(check_text(&lazy_team(), "F G A", Scope::Team));
    violated(check_text(&lazy_team(), "G F C -> G A", Scope::Team));
    // The phases also order the visits: between two A visits comes a C visit.
    assert!(holds(&check_text(&phased_team(true), "G (A -> (A U (!A U C)))", Scope::Team)));
    violated(check_text(&phased_team(false), "G (A -> (A U (!A U C)))", Scope::Team));
    let out =
        crate::check::check_robot_formula(&[&lazy_team()], 4, &NAMES, &parse("G F A").unwrap(), &crate::limits::Budget::states(10_000));
    // g2 never visits A.
    assert!(matches!(out, Outcome::Violated { scope: Scope::Group(1), .. }), "{out:?}");
}

#[test]
fn translator_and_hand_built_automata_agree_on_random_teams() {
    let cases = [mutex_a_c(), infinitely_often_a(), never_c(), not_both_infinitely_often()];
    let extra = ["G (A -> F C)", "F G B | G F D", "(A U C) | G !A", "G (C -> X !C)", "F (A & B) R !C"];
    let mut rng = Rng(0x0dd_ba11_5eed_0002);
    for _ in 0..120 {
        let t = random_team(&mut rng, 3, 4);
        let scope = if rng.below(3) == 0 { Scope::Group(0) } else { Scope::Team };
        let case = &cases[rng.below(cases.len())];
        let hand = check(&t, case, scope, 1_000_000);
        let auto = crate::check::check_formula(&[&t], 4, &NAMES, &case.formula, scope, &crate::limits::Budget::states(1_000_000));
        assert_eq!(
            matches!(hand, Outcome::Holds { .. }),
            matches!(auto, Outcome::Holds { .. }),
            "{:?} on {t:?}: {hand:?} vs {auto:?}",
            case.formula
        );
        assert!(!matches!(auto, Outcome::Inconclusive { .. }), "{auto:?}");
        // Formulas without a hand-built automaton: every verdict is definite
        // (every lasso passed its replay against the direct semantics).
        let text = extra[rng.below(extra.len())];
        let out = check_text(&t, text, scope);
        assert!(!matches!(out, Outcome::Inconclusive { .. }), "{text}: {out:?}");
    }
}
