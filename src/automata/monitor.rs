//! Three-valued monitoring of an LTL formula on a finite prefix (the LTL3
//! semantics of Bauer, Leucker and Schallhart, "Runtime verification for LTL
//! and TLTL", TOSEM 20(4), 2011): a finite word `u` is
//!
//! - *bad* for `f` when no infinite continuation `u w` satisfies `f`: the
//!   verdict is [`Verdict3::Violated`], and it stays so whatever comes next;
//! - *good* for `f` when every infinite continuation satisfies `f`:
//!   [`Verdict3::Satisfied`], final too;
//! - otherwise [`Verdict3::Open`].
//!
//! Construction. Two automata are built, for `f` and for `!f`. In each one a
//! state is *live* when its language is not empty: it can reach a cycle that
//! takes an edge of every acceptance set (a nontrivial strongly connected
//! component whose internal edges carry every mark; computed here with
//! Tarjan's SCCs, not taken from the reductions' pruning). The monitor keeps
//! the set of live states each automaton can be in after the letters read so
//! far (a subset construction done on the fly). The `f` set empty means no
//! continuation is accepted by the automaton of `f`: `u` is bad. The `!f` set
//! empty means `u` is good. A monitor thus reads a letter in time linear in
//! the two automata's edges, and the verdict is exact, not a syntactic
//! approximation: `G !(a & b)` is violated at the first letter with `a` and
//! `b`, `F a` satisfied at the first `a`, and `G F a` stays open forever.

use crate::automata::scc::tarjan;
use crate::automata::tgba::{Tgba, Valuation};
use crate::automata::{ltl_to_tgba, valuation_of, TranslateError};
use crate::ltl::Formula;
use std::collections::BTreeSet;

/// The three-valued verdict on a finite prefix.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Verdict3 {
    Violated,
    Satisfied,
    Open,
}

/// One automaton with its live states.
#[derive(Clone, Debug)]
struct Side {
    tgba: Tgba,
    live: Vec<bool>,
}

impl Side {
    fn new(tgba: Tgba) -> Side {
        let live = live_states(&tgba);
        Side { tgba, live }
    }

    fn initial(&self) -> Vec<usize> {
        let s = self.tgba.initial;
        if s < self.tgba.num_states() && self.live[s] {
            vec![s]
        } else {
            Vec::new()
        }
    }

    fn step(&self, from: &[usize], letter: &BTreeSet<String>) -> Vec<usize> {
        let v: Valuation = valuation_of(&self.tgba.aps, letter);
        let mut next: Vec<usize> = from
            .iter()
            .flat_map(|&s| self.tgba.edges[s].iter())
            .filter(|e| self.live[e.dst] && e.label.matches(v))
            .map(|e| e.dst)
            .collect();
        next.sort_unstable();
        next.dedup();
        next
    }
}

/// States whose language is not empty.
fn live_states(a: &Tgba) -> Vec<bool> {
    let n = a.num_states();
    let succ: Vec<Vec<usize>> = a.edges.iter().map(|es| es.iter().map(|e| e.dst).collect()).collect();
    let comp = tarjan(&succ);
    let ncomp = comp.iter().copied().max().map_or(0, |m| m + 1);
    let mut marks = vec![0u64; ncomp];
    let mut cyclic = vec![false; ncomp];
    for (s, es) in a.edges.iter().enumerate() {
        for e in es.iter().filter(|e| comp[e.dst] == comp[s]) {
            cyclic[comp[s]] = true;
            marks[comp[s]] |= e.acc;
        }
    }
    let all = a.all_acc();
    let mut live_comp: Vec<bool> = (0..ncomp).map(|c| cyclic[c] && marks[c] & all == all).collect();
    // Components are numbered in reverse topological order: an edge between
    // two components goes to a smaller index, already decided.
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); ncomp];
    for s in 0..n {
        members[comp[s]].push(s);
    }
    for c in 0..ncomp {
        if !live_comp[c] {
            live_comp[c] = members[c].iter().any(|&s| a.edges[s].iter().any(|e| comp[e.dst] != c && live_comp[comp[e.dst]]));
        }
    }
    (0..n).map(|s| live_comp[comp[s]]).collect()
}

/// The monitor of one formula: its two automata, built once.
#[derive(Clone, Debug)]
pub struct Monitor {
    positive: Side,
    negative: Side,
}

/// Where a monitor is after a prefix.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MonitorState {
    positive: Vec<usize>,
    negative: Vec<usize>,
}

impl Monitor {
    pub fn new(f: &Formula) -> Result<Monitor, TranslateError> {
        let positive = Side::new(ltl_to_tgba(f)?);
        let negative = Side::new(ltl_to_tgba(&crate::ltl::negate(f))?);
        Ok(Monitor { positive, negative })
    }

    /// The state before any letter (the verdict on the empty prefix:
    /// violated only for an unsatisfiable formula, satisfied only for a valid one).
    pub fn start(&self) -> MonitorState {
        MonitorState { positive: self.positive.initial(), negative: self.negative.initial() }
    }

    /// Reads one letter (the set of true propositions).
    pub fn step(&self, state: &mut MonitorState, letter: &BTreeSet<String>) {
        state.positive = self.positive.step(&state.positive, letter);
        state.negative = self.negative.step(&state.negative, letter);
    }

    pub fn verdict(&self, state: &MonitorState) -> Verdict3 {
        match (state.positive.is_empty(), state.negative.is_empty()) {
            (true, _) => Verdict3::Violated,
            (false, true) => Verdict3::Satisfied,
            (false, false) => Verdict3::Open,
        }
    }

    /// The verdict on a whole finite word.
    pub fn judge(&self, word: &[BTreeSet<String>]) -> Verdict3 {
        let mut s = self.start();
        for letter in word {
            if self.verdict(&s) != Verdict3::Open {
                break;
            }
            self.step(&mut s, letter);
        }
        self.verdict(&s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltl::eval::holds_on_lasso;
    use crate::ltl::parse;
    use proptest::prelude::*;

    fn set(names: &[&str]) -> BTreeSet<String> {
        names.iter().map(|s| s.to_string()).collect()
    }

    fn judge(f: &str, word: &[&[&str]]) -> Verdict3 {
        let m = Monitor::new(&parse(f).unwrap()).unwrap();
        let w: Vec<BTreeSet<String>> = word.iter().map(|l| set(l)).collect();
        m.judge(&w)
    }

    #[test]
    fn safety_is_violated_at_the_bad_letter_and_only_then() {
        assert_eq!(judge("G !(a & b)", &[&["a"], &["b"]]), Verdict3::Open);
        assert_eq!(judge("G !(a & b)", &[&["a"], &["a", "b"]]), Verdict3::Violated);
        assert_eq!(judge("G (a -> X b)", &[&["a"], &[]]), Verdict3::Violated);
        assert_eq!(judge("a U b", &[&["a"], &["a"], &[]]), Verdict3::Violated);
    }

    #[test]
    fn co_safety_is_satisfied_and_liveness_stays_open() {
        assert_eq!(judge("F a", &[&[], &["a"]]), Verdict3::Satisfied);
        assert_eq!(judge("F a", &[&[], &[]]), Verdict3::Open);
        assert_eq!(judge("G F a", &[&["a"], &[], &["a"]]), Verdict3::Open);
        assert_eq!(judge("F G a", &[&["a"], &["a"], &["a"]]), Verdict3::Open);
        // Only false and only true formulas are decided before any letter.
        assert_eq!(judge("a & !a", &[]), Verdict3::Violated);
        assert_eq!(judge("G F a | !G F a", &[]), Verdict3::Satisfied);
        assert_eq!(judge("a", &[]), Verdict3::Open);
    }

    fn word_strategy() -> impl Strategy<Value = Vec<BTreeSet<String>>> {
        proptest::collection::vec(crate::ltl::testgen::letter(), 0..6)
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]
        /// Against the direct semantics: a violated prefix has no
        /// continuation satisfying the formula and a satisfied one none
        /// falsifying it, among every continuation `c^ω` with `c` a cycle
        /// of one or two letters over {a, b, c}.
        #[test]
        fn verdicts_agree_with_the_lasso_semantics(f in crate::ltl::testgen::formula_strategy_sized(3, 8, 3), u in word_strategy()) {
            let m = Monitor::new(&f).unwrap();
            let verdict = m.judge(&u);
            let letters: Vec<BTreeSet<String>> = (0..8u8)
                .map(|bits| ["a", "b", "c"].iter().enumerate().filter(|(i, _)| bits & (1 << i) != 0).map(|(_, s)| s.to_string()).collect())
                .collect();
            let mut cycles: Vec<Vec<BTreeSet<String>>> = Vec::new();
            for x in &letters {
                cycles.push(vec![x.clone()]);
                for y in &letters {
                    cycles.push(vec![x.clone(), y.clone()]);
                }
            }
            let values: Vec<bool> = cycles.iter().map(|c| holds_on_lasso(&f, &u, c)).collect();
            match verdict {
                Verdict3::Violated => prop_assert!(values.iter().all(|v| !v), "violated but some continuation satisfies {f}"),
                Verdict3::Satisfied => prop_assert!(values.iter().all(|&v| v), "satisfied but some continuation falsifies {f}"),
                Verdict3::Open => {}
            }
        }
    }
}
