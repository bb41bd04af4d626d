//! Test-only generators shared by the ltl property tests: random formulas
//! over every operator of the AST and random lasso words over atoms a, b, c.

use std::collections::BTreeSet;

use proptest::prelude::*;

use crate::ltl::Formula;

fn bx(f: Formula) -> Box<Formula> {
    Box::new(f)
}

/// Random formulas over atoms `a`, `b`, `c` using every operator.
pub fn formula_strategy() -> impl Strategy<Value = Formula> {
    formula_strategy_sized(5, 40, 1)
}

/// As [`formula_strategy`], with the recursion depth, the node budget and the
/// weight of atoms against the constants `true` and `false` (1 each).
pub fn formula_strategy_sized(depth: u32, size: u32, atom_weight: u32) -> impl Strategy<Value = Formula> {
    let leaf = prop_oneof![
        1 => Just(Formula::True),
        1 => Just(Formula::False),
        atom_weight => prop::sample::select(vec!["a", "b", "c"]).prop_map(|s| Formula::Atom(s.to_string())),
    ];
    leaf.prop_recursive(depth, size, 2, |inner| {
        prop_oneof![
            inner.clone().prop_map(|a| Formula::Not(bx(a))),
            inner.clone().prop_map(|a| Formula::Next(bx(a))),
            inner.clone().prop_map(|a| Formula::Finally(bx(a))),
            inner.clone().prop_map(|a| Formula::Globally(bx(a))),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Formula::And(bx(a), bx(b))),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Formula::Or(bx(a), bx(b))),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Formula::Implies(bx(a), bx(b))),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Formula::Equiv(bx(a), bx(b))),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Formula::Until(bx(a), bx(b))),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Formula::Release(bx(a), bx(b))),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Formula::WeakUntil(bx(a), bx(b))),
            (inner.clone(), inner).prop_map(|(a, b)| Formula::StrongRelease(bx(a), bx(b))),
        ]
    })
}

/// A random letter: a subset of the atoms a, b, c.
pub fn letter() -> impl Strategy<Value = BTreeSet<String>> {
    prop::collection::btree_set(prop::sample::select(vec!["a", "b", "c"]).prop_map(str::to_string), 0..=3)
}

/// One lasso: prefix of 0..3 letters, cycle of 1..4 letters.
pub type LassoWord = (Vec<BTreeSet<String>>, Vec<BTreeSet<String>>);

/// Eight random lassos, to test one formula on several words.
pub fn lassos_strategy() -> impl Strategy<Value = Vec<LassoWord>> {
    prop::collection::vec((prop::collection::vec(letter(), 0..=3), prop::collection::vec(letter(), 1..=4)), 8)
}

/// Conjunctions and disjunctions of 2..5 variants of two small formulas
/// (`y`, `F y`, `G y`, `X y`, `z U y`, `z R y`, `G F y`, `F G y`, `!y`, ...), to
/// exercise the merging and absorption rules that random trees rarely hit.
pub fn list_strategy() -> impl Strategy<Value = Formula> {
    let small = prop_oneof![
        prop::sample::select(vec!["a", "b", "c"]).prop_map(|s| Formula::Atom(s.to_string())),
        prop::sample::select(vec!["a", "b"]).prop_map(|s| Formula::Not(bx(Formula::Atom(s.to_string())))),
        prop::sample::select(vec!["a", "b"]).prop_map(|s| Formula::Finally(bx(Formula::Atom(s.to_string())))),
    ];
    let variant = (small.clone(), small, 0..12usize).prop_map(|(y, z, k)| match k {
        0 => y,
        1 => Formula::Finally(bx(y)),
        2 => Formula::Globally(bx(y)),
        3 => Formula::Next(bx(y)),
        4 => Formula::Until(bx(z), bx(y)),
        5 => Formula::Release(bx(z), bx(y)),
        6 => Formula::Globally(bx(Formula::Finally(bx(y)))),
        7 => Formula::Finally(bx(Formula::Globally(bx(y)))),
        8 => Formula::Not(bx(y)),
        9 => Formula::Or(bx(y), bx(z)),
        10 => Formula::And(bx(y), bx(z)),
        _ => Formula::Next(bx(Formula::Finally(bx(y)))),
    });
    (prop::collection::vec(variant, 2..=5), any::<bool>(), 0..4usize).prop_map(|(ops, conj, wrap)| {
        let mut it = ops.into_iter();
        let first = it.next().unwrap_or(Formula::True);
        let f = it.fold(first, |acc, g| if conj { Formula::And(bx(acc), bx(g)) } else { Formula::Or(bx(acc), bx(g)) });
        match wrap {
            0 => Formula::Finally(bx(f)),
            1 => Formula::Globally(bx(f)),
            _ => f,
        }
    })
}
