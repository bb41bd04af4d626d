//! Tests of the whole automata stage: differential property tests of the
//! translation and reductions against the direct LTL semantics
//! (`crate::ltl::eval`), hand cases for sizes, and the size comparison with
//! Spot on the shared pattern benchmark.

use crate::automata::reduce;
use crate::automata::tableau;
use crate::automata::*;
use crate::ltl::Formula;
use proptest::prelude::*;
use std::collections::BTreeSet;

/// Random formulas over `a b c` with every operator, depth at most 4.
fn formula() -> impl Strategy<Value = Formula> {
    crate::ltl::testgen::formula_strategy_sized(4, 24, 6)
}

type Word = Vec<BTreeSet<String>>;

use crate::ltl::testgen::letter;

fn lassos() -> impl Strategy<Value = Vec<(Word, Word)>> {
    prop::collection::vec((prop::collection::vec(letter(), 0..=3), prop::collection::vec(letter(), 1..=4)), 12)
}

fn vals(a: &Tgba, w: &[BTreeSet<String>]) -> Vec<Valuation> {
    w.iter().map(|s| valuation_of(&a.aps, s)).collect()
}

fn accepts(a: &Tgba, prefix: &Word, cycle: &Word) -> bool {
    accepts_lasso(a, &vals(a, prefix), &vals(a, cycle))
}

fn parse(s: &str) -> Formula {
    match crate::ltl::parse(s) {
        Ok(f) => f,
        Err(e) => panic!("test formula {s:?} does not parse: {e:?}"),
    }
}

fn reduced(s: &str) -> Tgba {
    match ltl_to_tgba(&parse(s)) {
        Ok(a) => a,
        Err(e) => panic!("{s}: {e}"),
    }
}

/// All words over the automaton's propositions up to the given lasso sizes
/// would be too many; this checks the hand cases on a few fixed lassos.
fn agree_on(f: &Formula, a: &Tgba, words: &[(Word, Word)]) {
    for (p, c) in words {
        assert_eq!(accepts(a, p, c), crate::ltl::eval::holds_on_lasso(f, p, c), "formula {f:?} word {p:?} ({c:?})^w automaton {a:?}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, .. ProptestConfig::default() })]

    #[test]
    fn reduced_translation_agrees_with_semantics(f in formula(), words in lassos()) {
        let a = ltl_to_tgba(&f).expect("small formula translates");
        for (p, c) in &words {
            prop_assert_eq!(
                accepts(&a, p, c),
                crate::ltl::eval::holds_on_lasso(&f, p, c),
                "word {:?} ({:?})^w\n{}", p, c, to_hoa(&a, "a")
            );
        }
    }

    #[test]
    fn raw_translation_agrees_with_semantics(f in formula(), words in lassos()) {
        let a = translate(&f).expect("small formula translates");
        for (p, c) in &words {
            prop_assert_eq!(
                accepts(&a, p, c),
                crate::ltl::eval::holds_on_lasso(&f, p, c),
                "word {:?} ({:?})^w\n{}", p, c, to_hoa(&a, "a")
            );
        }
    }

    #[test]
    fn merged_translation_agrees_with_semantics(f in formula(), words in lassos()) {
        let a = translate_with_options(&f, &atoms(&f), true).expect("small formula translates");
        for (p, c) in &words {
            prop_assert_eq!(
                accepts(&a, p, c),
                crate::ltl::eval::holds_on_lasso(&f, p, c),
                "word {:?} ({:?})^w\n{}", p, c, to_hoa(&a, "a")
            );
        }
    }

    #[test]
    fn tableau_translation_agrees_with_semantics(f in formula(), words in lassos()) {
        for (labels, unions) in [(tableau::Labels::Cubes, false), (tableau::Labels::Valuations, false), (tableau::Labels::Cubes, true), (tableau::Labels::Valuations, true)] {
            let raw = tableau::translate_tableau(&f, &atoms(&f), labels, unions).expect("small formula translates");
            let reduced = reduce::reduce(&raw);
            for (p, c) in &words {
                let want = crate::ltl::eval::holds_on_lasso(&f, p, c);
                prop_assert_eq!(accepts(&raw, p, c), want, "raw {:?} {} word {:?} ({:?})^w\n{}", labels, unions, p, c, to_hoa(&raw, "a"));
                prop_assert_eq!(accepts(&reduced, p, c), want, "reduced {:?} {} word {:?} ({:?})^w\n{}", labels, unions, p, c, to_hoa(&reduced, "a"));
            }
        }
    }

    #[test]
    fn each_reduction_preserves_language(f in formula(), words in lassos()) {
        let raw = translate(&f).expect("small formula translates");
        let steps = [
            reduce::remove_unreachable(&raw),
            reduce::prune_sccs(&raw),
            reduce::merge_edges(&raw),
            reduce::simulation(&raw),
            reduce::bisimulation(&raw),
            reduce::absorb_sinks(&raw),
            reduce::absorb_sinks(&reduce::prune_sccs(&raw)),
            merge::merge_states(&raw, &negation(&f)),
        ];
        let steps: Vec<Tgba> = steps.into_iter().chain(wdba::minimized(&raw, &negation(&f))).collect();
        for (p, c) in &words {
            let want = accepts(&raw, p, c);
            for (i, b) in steps.iter().enumerate() {
                prop_assert_eq!(accepts(b, p, c), want, "reduction {} on {:?} ({:?})^w", i, p, c);
            }
        }
    }
}

/// The reduced Gastin-Oddoux automaton of `!f`, over the atoms of `f`.
fn negation(f: &Formula) -> Tgba {
    let n = translate_with_aps(&crate::ltl::negate(f), &atoms(f)).expect("small formula translates");
    reduce::reduce(&n)
}

/// Whether `a` has at most one edge for every state and valuation.
fn deterministic(a: &Tgba) -> bool {
    (0..a.num_states()).all(|s| (0..1u64 << a.aps.len()).all(|v| a.edges[s].iter().filter(|e| e.label.matches(v)).count() <= 1))
}

/// The minimal WDBA of an obligation formula is deterministic, of the
/// minimal size, and agrees with the formula; a formula that is not an
/// obligation has none, and a wrong complement is caught.
#[test]
fn wdba_of_obligations_and_of_others() {
    let cases = [("a U b", 2), ("F a -> (!b U a)", 3), ("G (a -> X b)", 2), ("F a & F b", 4), ("G a | F b", 3), ("!(F a -> (!b U a))", 3)];
    for (s, states) in cases {
        let f = parse(s);
        let raw = translate(&f).expect("translates");
        let Some(w) = wdba::minimized(&raw, &negation(&f)) else { panic!("{s}: no WDBA") };
        assert_eq!(w.num_states(), states, "{s}: {}", to_hoa(&w, s));
        assert!(w.num_acc <= 1 && deterministic(&w), "{s}: {}", to_hoa(&w, s));
        agree_on(&f, &w, &some_words());
    }
    for s in ["G F a", "F G a", "G (a -> F b)"] {
        let f = parse(s);
        assert_eq!(wdba::minimized(&translate(&f).expect("translates"), &negation(&f)), None, "{s}");
    }
    // Given the automaton of `true` as the complement, the proof fails.
    let f = parse("a U b");
    let all = translate_with_aps(&Formula::True, &atoms(&f)).expect("translates");
    assert_eq!(wdba::minimized(&translate(&f).expect("translates"), &all), None);
}

/// Merging proven by the negation shrinks a redundant automaton to the
/// states the language needs, and refuses every merge when the complement
/// given is wrong.
#[test]
fn state_merging_is_proven_by_the_negation() {
    let f = parse("F a -> (b -> !a U (!a & c)) U a");
    let raw = reduce::reduce(&translate(&f).expect("translates"));
    let merged = merge::merge_states(&raw, &negation(&f));
    assert!(merged.num_states() < raw.num_states(), "{} -> {}", raw.num_states(), merged.num_states());
    agree_on(&f, &merged, &some_words());
    let all = translate_with_aps(&Formula::True, &atoms(&f)).expect("translates");
    assert_eq!(merge::merge_states(&raw, &all), raw);
}

/// The bisimulation quotient merges the states whose edges agree up to
/// classes (every state of the Gastin-Oddoux automaton of a conjunction of
/// recurrences) and no others; a conjunction of recurrences large enough to
/// be divided by it before the simulation still reduces to one state.
#[test]
fn bisimulation_merges_states_with_the_same_edges() {
    let f = parse("G F a & G F b & G F c");
    let raw = translate(&f).expect("translates");
    let quotient = reduce::bisimulation(&raw);
    assert!(raw.num_states() > 1 && quotient.num_states() == 1, "{} -> {}", raw.num_states(), quotient.num_states());
    assert_eq!(quotient.num_acc, raw.num_acc);
    agree_on(&f, &quotient, &some_words());
    let g = parse("F a & F b");
    let raw = translate(&g).expect("translates");
    assert_eq!(reduce::bisimulation(&raw).num_states(), raw.num_states());
    let big = parse("G F a & G F b & G F c & G F d & G F e & G F f & G F g");
    let raw = translate(&big).expect("translates");
    assert!(raw.num_edges() > reduce::BISIMULATION_EDGES);
    let a = ltl_to_tgba(&big).expect("translates");
    assert_eq!((a.num_states(), a.num_acc), (1, 7));
}

fn set(xs: &[&str]) -> BTreeSet<String> {
    xs.iter().map(|s| s.to_string()).collect()
}

fn some_words() -> Vec<(Word, Word)> {
    let e = set(&[]);
    let a = set(&["a"]);
    let b = set(&["b"]);
    let ab = set(&["a", "b"]);
    vec![
        (vec![], vec![a.clone()]),
        (vec![], vec![e.clone()]),
        (vec![a.clone()], vec![e.clone()]),
        (vec![e.clone()], vec![a.clone()]),
        (vec![a.clone(), a.clone()], vec![b.clone()]),
        (vec![], vec![a.clone(), e.clone()]),
        (vec![ab.clone()], vec![b.clone(), a.clone()]),
        (vec![a.clone(), e.clone()], vec![ab]),
    ]
}

#[test]
fn hand_sizes() {
    let cases = [("G a", 1, 0), ("F a", 2, 1), ("G F a", 1, 1), ("a U b", 2, 1), ("F G a", 2, 1), ("G F a & G F b", 1, 2), ("true", 1, 0)];
    for (s, states, acc) in cases {
        let a = reduced(s);
        assert_eq!(a.num_states(), states, "{s}:\n{}", to_hoa(&a, s));
        assert_eq!(a.num_acc, acc, "{s}:\n{}", to_hoa(&a, s));
        agree_on(&parse(s), &a, &some_words());
    }
    let f = reduced("false");
    assert_eq!(f.num_states(), 1);
    assert_eq!(f.num_edges(), 0);
}

#[test]
fn aps_are_the_sorted_atoms() {
    let a = reduced("G (zeta -> F alpha) & (a | !a)");
    assert_eq!(a.aps, vec!["a".to_string(), "alpha".to_string(), "zeta".to_string()]);
}

#[test]
fn too_many_propositions_is_an_error() {
    let mut f = Formula::True;
    for i in 0..65 {
        f = Formula::And(Box::new(f), Box::new(Formula::Atom(format!("p{i}"))));
    }
    assert_eq!(translate(&f), Err(TranslateError::TooManyPropositions(65)));
}

/// A remembered translation is the one a fresh translation gives, for
/// every formula asked, in any order.
#[test]
fn remembered_translations_are_the_fresh_ones() {
    let fs = ["G (a -> F b)", "F a & G !b", "G (a -> F b)", "a U (b & X c)", "F a & G !b"].map(parse);
    for f in &fs {
        assert_eq!(ltl_to_tgba(f), translate_and_reduce(f), "{f:?}");
    }
    assert_ne!(ltl_to_tgba(&fs[0]), ltl_to_tgba(&fs[1]));
}

#[test]
fn hoa_output_is_deterministic() {
    let f = parse("G (a -> F b) & (c U a)");
    let h1 = to_hoa(&translate_and_reduce(&f).expect("translates"), "f");
    let h2 = to_hoa(&translate_and_reduce(&f).expect("translates"), "f");
    assert_eq!(h1, h2);
    assert!(h1.starts_with("HOA: v1\n"));
    assert!(h1.ends_with("--END--\n"));
}

/// Our automata's states beside Spot's `ltl2tgba` on a pattern list:
/// `(ours, Spot's, formulas)`, each row printed (with `--nocapture`).
fn state_counts(text: &str) -> (usize, usize, usize) {
    let mut ours_total = 0usize;
    let mut spot_total = 0usize;
    let mut rows = Vec::new();
    for line in text.lines().skip(1) {
        let cols: Vec<&str> = line.split('\t').collect();
        if cols.len() < 2 {
            continue;
        }
        let f = parse(cols[0]);
        let spot: usize = cols[1].trim().parse().expect("spot column is a number");
        let a = ltl_to_tgba(&f).expect("benchmark formula translates");
        let plain = reduce::reduce(&translate(&f).expect("benchmark formula translates"));
        ours_total += a.num_states();
        spot_total += spot;
        rows.push((a.num_states() as i64 - spot as i64, a.num_states(), plain.num_states(), spot, a.num_acc, cols[0].to_string()));
    }
    rows.sort_by(|x, y| y.0.cmp(&x.0).then(x.5.cmp(&y.5)));
    eprintln!("{:>5} {:>5} {:>5} {:>4}  formula", "ours", "plain", "spot", "acc");
    for r in &rows {
        eprintln!("{:>5} {:>5} {:>5} {:>4}  {}", r.1, r.2, r.3, r.4, r.5);
    }
    eprintln!(
        "TOTAL ours {} spot {} ratio {:.3} over {} formulas",
        ours_total,
        spot_total,
        ours_total as f64 / spot_total as f64,
        rows.len()
    );
    (ours_total, spot_total, rows.len())
}

/// States of our automata vs Spot's `ltl2tgba` on the shared benchmark.
#[test]
fn spot_benchmark_state_counts() {
    let (ours, spot, n) = state_counts(crate::ltl::test_data::spot_patterns());
    assert_eq!(n, 178, "the pattern list changed");
    // The figure reached with the formula tableau; a regression fails here.
    assert!(ours <= 614, "ours {ours} states, more than the 614 reached (spot {spot})");
}

/// The same on the patterns no reduction was tuned on: no more states
/// than Spot's 507 in total.
#[test]
fn hkrss_p_state_counts() {
    let (ours, spot, n) = state_counts(crate::ltl::test_data::spot_hkrss_p_patterns());
    assert_eq!((n, spot), (142, 507), "the pattern list changed");
    assert!(ours <= 506, "ours {ours} states, more than the 506 reached (spot {spot})");
}

/// A random lasso word over `aps`: a prefix of 0 to 3 letters and a cycle
/// of 1 to 4, each proposition in a letter with probability 1/2, from a
/// splitmix64 stream (so the words are the same on every run).
fn random_lasso(aps: &[String], seed: &mut u64) -> (Word, Word) {
    fn next(seed: &mut u64) -> u64 {
        *seed = seed.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = *seed;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    let word = |len: u64, seed: &mut u64| -> Word {
        (0..len)
            .map(|_| {
                let bits = next(seed);
                aps.iter().enumerate().filter(|(i, _)| bits >> i & 1 == 1).map(|(_, p)| p.clone()).collect()
            })
            .collect()
    };
    let prefix_len = next(seed) % 4;
    let prefix = word(prefix_len, seed);
    let cycle_len = 1 + next(seed) % 4;
    (prefix, word(cycle_len, seed))
}

/// Every pattern's automaton (both lists, the translation the families
/// use) accepts exactly the words the direct semantics says satisfy the
/// formula, on 200 random lassos each.
#[test]
fn every_pattern_translation_agrees_with_semantics() {
    let mut seed = 27u64;
    let (mut words, mut satisfying) = (0, 0);
    for text in [crate::ltl::test_data::spot_patterns(), crate::ltl::test_data::spot_hkrss_p_patterns()] {
        for line in text.lines().skip(1) {
            let Some(f) = line.split('\t').next().filter(|f| !f.is_empty()) else { continue };
            let f = parse(f);
            let a = ltl_to_tgba(&f).expect("pattern translates");
            for _ in 0..200 {
                let (p, c) = random_lasso(&a.aps, &mut seed);
                let want = crate::ltl::eval::holds_on_lasso(&f, &p, &c);
                assert_eq!(accepts(&a, &p, &c), want, "{f} on {p:?} ({c:?})^w\n{}", to_hoa(&a, "a"));
                words += 1;
                satisfying += usize::from(want);
            }
        }
    }
    // The words tell the formulas apart: both answers come often.
    assert_eq!(words, 320 * 200);
    assert!(satisfying > words / 5 && satisfying < words * 4 / 5, "{satisfying} of {words} words satisfy their formula");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, .. ProptestConfig::default() })]

    #[test]
    fn containment_rewrite_preserves_language(f in formula(), words in lassos()) {
        let g = crate::automata::contain::by_containment(&crate::ltl::nnf(&f), &atoms(&f));
        for (p, c) in &words {
            prop_assert_eq!(
                crate::ltl::eval::holds_on_lasso(&g, p, c),
                crate::ltl::eval::holds_on_lasso(&f, p, c),
                "{} rewritten {} on {:?} ({:?})^w", f, g, p, c
            );
        }
    }
}
