//! Differential tests of the partial-order reduction (`check::product`):
//! on random teams and random formulas without X, the reduced search gives
//! the verdict of the full product, every counterexample it returns has
//! passed its replay, and it never explores more states.

use crate::check::formula::{check_formula, check_formula_with_tgba, check_robot_formula_with_tgba, Outcome, Reduction};
use crate::check::replay::replay;
use crate::limits::Budget;
use crate::ltl::{parse, Formula};
use crate::plan::Team;
use crate::skeleton::testkit::{cycle_group, lts_group, random_team_shaped, team, Rng, Shape};
use crate::skeleton::Scope;

const NAMES: [&str; 4] = ["A", "B", "C", "D"];

/// A random formula without X over A..D, of depth at most `depth`, with
/// the operators a specification uses (F, G, U, R, W and the Boolean ones).
fn random_formula(rng: &mut Rng, depth: u32) -> String {
    if depth == 0 || rng.below(5) == 0 {
        return NAMES[rng.below(4)].to_string();
    }
    let a = random_formula(rng, depth - 1);
    match rng.below(10) {
        0 => format!("!{a}"),
        1 => format!("F {a}"),
        2 => format!("G {a}"),
        3 => format!("G F {a}"),
        4 => format!("F G {a}"),
        5 => format!("({a} U {})", random_formula(rng, depth - 1)),
        6 => format!("({a} R {})", random_formula(rng, depth - 1)),
        7 => format!("({a} & {})", random_formula(rng, depth - 1)),
        8 => format!("({a} | {})", random_formula(rng, depth - 1)),
        _ => format!("G ({a} -> F {})", random_formula(rng, depth - 1)),
    }
}

/// A random team of 2 to 5 groups with 1 to 4 states each over the four
/// regions, some states at one of two barriers, some without a successor.
fn random_team(rng: &mut Rng) -> Team {
    random_team_shaped(rng, Shape { min_groups: 2, max_groups: 5, max_states: 4, num_regions: 4, sync_odds: 4, dead_end_odds: 10 })
}

fn verdict(o: &Outcome) -> &'static str {
    match o {
        Outcome::Holds { .. } => "holds",
        Outcome::Violated { .. } => "violated",
        Outcome::Inconclusive { .. } => "inconclusive",
    }
}

fn both(t: &Team, f: &Formula, scope: Scope, robot: bool) -> (Outcome, Outcome) {
    let negated = crate::automata::ltl_to_tgba(&crate::ltl::negate(f)).unwrap();
    let budget = Budget::states(2_000_000);
    let run = |r: Reduction| {
        if robot {
            check_robot_formula_with_tgba(&[t], 4, &NAMES, f, &negated, &budget, r)
        } else {
            check_formula_with_tgba(&[t], 4, &NAMES, f, &negated, scope, &budget, r)
        }
    };
    (run(Reduction::None), run(Reduction::PartialOrder))
}

#[test]
fn reduced_and_full_searches_agree_on_random_teams_and_formulas() {
    let mut rng = Rng(0x09a2_71a1_0bde_0003);
    let (mut holds, mut violated, mut smaller) = (0, 0, 0);
    for i in 0..1000 {
        let t = random_team(&mut rng);
        let text = random_formula(&mut rng, 3);
        let f = parse(&text).unwrap();
        let (scope, robot) = match rng.below(4) {
            0 => (Scope::Group(0), true),
            _ => (Scope::Team, false),
        };
        let (full, reduced) = both(&t, &f, scope, robot);
        assert_eq!(verdict(&full), verdict(&reduced), "case {i}: {text} on {t:?}:\nfull {full:?}\nreduced {reduced:?}");
        // A search that holds explored its whole graph: the reduced one is
        // a subgraph. (A search that stops at a counterexample may stop
        // earlier or later, as its order differs.)
        if matches!(full, Outcome::Holds { .. }) {
            assert!(reduced.states() <= full.states(), "case {i}: {text}: {} > {}", reduced.states(), full.states());
            smaller += (reduced.states() < full.states()) as usize;
        }
        match &reduced {
            Outcome::Holds { .. } => holds += 1,
            Outcome::Violated { lasso, scope, .. } => {
                // Already replayed inside; replayed here once more against
                // the formula as parsed, by the independent semantics.
                assert_eq!(replay(&[&t], &NAMES, lasso, &f, *scope), Ok(()), "case {i}: {text}");
                violated += 1;
            }
            Outcome::Inconclusive { reason, .. } => panic!("case {i}: {text}: {reason}"),
        }
    }
    assert!(holds > 150 && violated > 150, "holds {holds}, violated {violated}");
    assert!(smaller > 75, "the reduction took effect in only {smaller} of the {holds} cases that hold");
}

/// Liveness under weak fairness is where a reduction can go wrong: a group
/// postponed forever must not make a cycle fair, and a fair cycle must not
/// be lost. Loops of different lengths, with and without a barrier.
#[test]
fn fairness_sensitive_formulas_agree_on_loops_with_barriers() {
    const A: usize = 0;
    const B: usize = 1;
    const C: usize = 2;
    const D: usize = 3;
    let teams = [
        team(
            "loops",
            vec![
                cycle_group("g0", &[(A, None), (B, None)]),
                cycle_group("g1", &[(C, None), (D, None), (C, None)]),
                cycle_group("g2", &[(D, None)]),
            ],
            0,
        ),
        team(
            "barrier",
            vec![
                cycle_group("g0", &[(A, Some(0)), (B, None)]),
                cycle_group("g1", &[(C, Some(0)), (D, None), (D, None)]),
                cycle_group("g2", &[(B, None), (D, None)]),
            ],
            1,
        ),
        // g1 never comes back to the barrier: g0 waits there forever.
        team(
            "stuck",
            vec![
                cycle_group("g0", &[(A, Some(0)), (B, None)]),
                lts_group("g1", &[(C, Some(0)), (D, None)], 0, &[(0, 1), (1, 1)]),
                cycle_group("g2", &[(B, None), (C, None)]),
            ],
            1,
        ),
    ];
    let formulas = [
        "G F A",
        "G F C",
        "F G D",
        "G F A & G F C",
        "G (A -> F B)",
        "F G !A",
        "G F B -> G F C",
        "G !(A & C)",
        "(G F A) | (F G D)",
        "G (B -> (B U D))",
    ];
    let mut seen = std::collections::BTreeSet::new();
    for t in &teams {
        for text in formulas {
            let f = parse(text).unwrap();
            for (scope, robot) in [(Scope::Team, false), (Scope::Group(0), true)] {
                let (full, reduced) = both(t, &f, scope, robot);
                assert_eq!(verdict(&full), verdict(&reduced), "{text} on {}: {full:?} vs {reduced:?}", t.name);
                seen.insert(verdict(&full));
            }
        }
    }
    assert!(seen.contains("holds") && seen.contains("violated"), "{seen:?}");
}

/// Six independent loops and a formula about one region: the reduced
/// search explores a small fraction of the product, with the same verdict.
#[test]
fn reduction_takes_effect_on_independent_groups() {
    let loop_group = |g: usize, r: usize| cycle_group(&format!("g{g}"), &[(r, None), (3, None), (r, None), (3, None)]);
    let t = team("six", (0..6).map(|g| loop_group(g, if g == 0 { 0 } else { 1 + g % 2 })).collect(), 0);
    let f = parse("G F A").unwrap();
    let (full, reduced) = both(&t, &f, Scope::Team, false);
    assert_eq!(verdict(&full), "holds");
    assert_eq!(verdict(&reduced), "holds");
    assert!(reduced.states() * 20 < full.states(), "reduced {} vs full {}", reduced.states(), full.states());
    // With X the formula is not stutter-invariant: no reduction.
    let fx = parse("G F (A & X A)").unwrap();
    let (full_x, reduced_x) = both(&t, &fx, Scope::Team, false);
    assert_eq!(full_x.states(), reduced_x.states());
    // The convenience entry point reduces.
    assert_eq!(check_formula(&[&t], 4, &NAMES, &f, Scope::Team, &Budget::states(2_000_000)).states(), reduced.states());
}

/// The cycle proviso rests on the home codes: on random teams, no home code
/// is a waiting code, and once the moves out of home codes are removed, the
/// local moves reachable from the initial code have no cycle.
#[test]
fn home_codes_break_every_local_cycle() {
    use crate::skeleton::{Composition, GroupState};
    let mut rng = Rng(0x4043_c0de_5eed_0005);
    for i in 0..300 {
        let t = random_team(&mut rng);
        let comp = Composition::new(&t, 4).unwrap();
        for g in 0..comp.num_groups() {
            let preset: Vec<bool> = (0..comp.num_codes(g)).map(|_| rng.below(3) == 0).collect();
            let home = comp.home_codes(g, &preset);
            for c in 0..comp.num_codes(g) as u32 {
                if home[c as usize] {
                    assert!(!matches!(comp.code_state(g, c), GroupState::At { waiting: true, .. }), "case {i}: waiting home");
                }
                if preset[c as usize] && !matches!(comp.code_state(g, c), GroupState::At { waiting: true, .. }) {
                    assert!(home[c as usize], "case {i}: a preset code is not home");
                }
            }
            // Kahn's algorithm on the reachable codes, moves out of homes removed.
            let n = comp.num_codes(g);
            let mut reach = vec![false; n];
            let mut todo = vec![comp.packed_initial()[g]];
            while let Some(c) = todo.pop() {
                if !std::mem::replace(&mut reach[c as usize], true) {
                    todo.extend(comp.local_moves(g, c));
                }
            }
            let edges = |c: u32| if home[c as usize] { Vec::new() } else { comp.local_moves(g, c) };
            let mut indeg = vec![0usize; n];
            for c in (0..n as u32).filter(|&c| reach[c as usize]) {
                for d in edges(c) {
                    indeg[d as usize] += 1;
                }
            }
            let mut queue: Vec<u32> = (0..n as u32).filter(|&c| reach[c as usize] && indeg[c as usize] == 0).collect();
            let mut removed = 0;
            while let Some(c) = queue.pop() {
                removed += 1;
                for d in edges(c) {
                    indeg[d as usize] -= 1;
                    if indeg[d as usize] == 0 {
                        queue.push(d);
                    }
                }
            }
            assert_eq!(removed, reach.iter().filter(|&&r| r).count(), "case {i}, group {g}: a local cycle avoids every home code");
        }
    }
}

/// A random formula without X over the regions A..D and the group atoms
/// `g0@A` .. `g1@D` (every random team has groups g0 and g1).
fn random_group_formula(rng: &mut Rng, depth: u32) -> String {
    if depth == 0 || rng.below(4) == 0 {
        return match rng.below(3) {
            0 => NAMES[rng.below(4)].to_string(),
            _ => format!("g{}@{}", rng.below(2), NAMES[rng.below(4)]),
        };
    }
    let a = random_group_formula(rng, depth - 1);
    match rng.below(8) {
        0 => format!("!{a}"),
        1 => format!("F {a}"),
        2 => format!("G {a}"),
        3 => format!("G F {a}"),
        4 => format!("({a} U {})", random_group_formula(rng, depth - 1)),
        5 => format!("({a} & {})", random_group_formula(rng, depth - 1)),
        6 => format!("G !({a} & {})", random_group_formula(rng, depth - 1)),
        _ => format!("G ({a} -> F {})", random_group_formula(rng, depth - 1)),
    }
}

/// A group atom reads one group: its steps into and out of the region are
/// visible (so never in an ample set while they change the atom), and the
/// group is no longer interchangeable with its twins. On random teams, the
/// reduced search gives the full product's verdict; on teams of identical
/// groups, the symmetry-reduced answers (a "holds", or an invariant's
/// re-expanded counterexample) agree with it too.
#[test]
fn group_atoms_keep_the_reductions_sound() {
    use crate::check::symmetry;
    use crate::skeleton::Composition;
    let mut rng = Rng(0x6a70_a7e5_0bde_0007);
    let (mut holds, mut violated) = (0, 0);
    for i in 0..400 {
        let t = random_team(&mut rng);
        let text = random_group_formula(&mut rng, 3);
        let f = parse(&text).unwrap();
        let (full, reduced) = both(&t, &f, Scope::Team, false);
        assert_eq!(verdict(&full), verdict(&reduced), "case {i}: {text} on {t:?}:\nfull {full:?}\nreduced {reduced:?}");
        match &reduced {
            Outcome::Holds { .. } => holds += 1,
            Outcome::Violated { lasso, .. } => {
                assert_eq!(replay(&[&t], &NAMES, lasso, &f, Scope::Team), Ok(()), "case {i}: {text}");
                violated += 1;
            }
            Outcome::Inconclusive { reason, .. } => panic!("case {i}: {text}: {reason}"),
        }
    }
    assert!(holds > 60 && violated > 60, "holds {holds}, violated {violated}");
    // Identical groups: without the named groups left out of the classes,
    // `G !(g0@A & g1@A)` would hold over representatives (sorted codes
    // forget which twin is where) while g0 and g1 meet in A.
    let (mut sym_holds, mut sym_violated) = (0, 0);
    for i in 0..200 {
        let n = 1 + rng.below(3);
        let states: Vec<(usize, Option<usize>)> = (0..n).map(|_| (rng.below(4), None)).collect();
        let k = 3 + rng.below(2);
        let t = team("twins", (0..k).map(|g| cycle_group(&format!("g{g}"), &states)).collect(), 0);
        let text = if i % 2 == 0 {
            format!("G !(g0@{a} & g1@{a})", a = NAMES[rng.below(4)])
        } else {
            format!("G ({} | {})", random_group_formula(&mut rng, 1), random_group_formula(&mut rng, 1))
        };
        let f = parse(&text).unwrap();
        let (full, _) = both(&t, &f, Scope::Team, false);
        let comp = Composition::new(&t, 4).unwrap();
        let budget = Budget::states(2_000_000);
        if symmetry::formula_holds(&comp, &NAMES, &f, &budget).is_some() {
            assert_eq!(verdict(&full), "holds", "case {i}: {text} holds over representatives only");
            sym_holds += 1;
        }
        if let Some((lasso, _, _)) = symmetry::invariant_counterexample(&comp, &NAMES, &f, &budget, 10_000) {
            assert_eq!(verdict(&full), "violated", "case {i}: {text}");
            assert_eq!(replay(&[&t], &NAMES, &lasso, &f, Scope::Team), Ok(()), "case {i}: {text}");
            sym_violated += 1;
        }
    }
    assert!(sym_holds > 10 && sym_violated > 10, "symmetry answered holds {sym_holds}, violated {sym_violated}");
}
