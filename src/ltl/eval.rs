//! The direct semantics of LTL on ultimately periodic words `prefix·cycle^ω`,
//! independent of any automaton: the re-check a counterexample lasso must pass
//! before it is reported.
//!
//! Edge: every operator of the AST is evaluated as defined (no call to
//! [`crate::ltl::nnf`] or any other rewrite), so that this stays an
//! independent witness against the translator.
//!
//! Algorithm: the word has `n = prefix.len() + cycle.len()` distinct positions;
//! the successor of position `n - 1` is `prefix.len()`. Bottom-up over the
//! subformulas, the truth value at every position is computed; the temporal
//! operators are the fixpoints of their one-step unfoldings on this finite
//! successor graph (the standard lasso model-checking argument, e.g. Clarke,
//! Grumberg, Peled, *Model Checking*, ch. 3): `U`, `F`, `M` least fixpoints
//! (start all-false, iterate to stability), `R`, `G`, `W` greatest fixpoints
//! (start all-true). Time O(|f| · n²) at worst.

use std::collections::BTreeSet;

use crate::ltl::Formula;

/// Whether `prefix·cycle^ω` satisfies `f` at its first position; an atom
/// holds at a position iff its name is in that position's set. An empty
/// `cycle` is not a word: every formula is reported false on it.
pub fn holds_on_lasso(f: &Formula, prefix: &[BTreeSet<String>], cycle: &[BTreeSet<String>]) -> bool {
    if cycle.is_empty() {
        return false;
    }
    let letters: Vec<&BTreeSet<String>> = prefix.iter().chain(cycle.iter()).collect();
    let word = Word { letters, loop_start: prefix.len() };
    word.values(f)[0]
}

struct Word<'a> {
    letters: Vec<&'a BTreeSet<String>>,
    loop_start: usize,
}

impl Word<'_> {
    fn len(&self) -> usize {
        self.letters.len()
    }

    fn succ(&self, i: usize) -> usize {
        if i + 1 < self.len() {
            i + 1
        } else {
            self.loop_start
        }
    }

    /// Truth value of `f` at every position.
    fn values(&self, f: &Formula) -> Vec<bool> {
        use Formula::*;
        let n = self.len();
        let map2 = |a: &Formula, b: &Formula, op: fn(bool, bool) -> bool| {
            let (va, vb) = (self.values(a), self.values(b));
            va.iter().zip(&vb).map(|(&x, &y)| op(x, y)).collect::<Vec<bool>>()
        };
        match f {
            True => vec![true; n],
            False => vec![false; n],
            Atom(name) => self.letters.iter().map(|s| s.contains(name)).collect(),
            Not(a) => self.values(a).into_iter().map(|x| !x).collect(),
            And(a, b) => map2(a, b, |x, y| x && y),
            Or(a, b) => map2(a, b, |x, y| x || y),
            Implies(a, b) => map2(a, b, |x, y| !x || y),
            Equiv(a, b) => map2(a, b, |x, y| x == y),
            Next(a) => {
                let va = self.values(a);
                (0..n).map(|i| va[self.succ(i)]).collect()
            }
            // F a = least v with v = a | X v
            Finally(a) => {
                let va = self.values(a);
                self.fixpoint(false, |i, next| va[i] || next)
            }
            // G a = greatest v with v = a & X v
            Globally(a) => {
                let va = self.values(a);
                self.fixpoint(true, |i, next| va[i] && next)
            }
            // a U b = least v with v = b | (a & X v)
            Until(a, b) => {
                let (va, vb) = (self.values(a), self.values(b));
                self.fixpoint(false, |i, next| vb[i] || (va[i] && next))
            }
            // a R b = greatest v with v = b & (a | X v)
            Release(a, b) => {
                let (va, vb) = (self.values(a), self.values(b));
                self.fixpoint(true, |i, next| vb[i] && (va[i] || next))
            }
            // a W b = greatest v with v = b | (a & X v)
            WeakUntil(a, b) => {
                let (va, vb) = (self.values(a), self.values(b));
                self.fixpoint(true, |i, next| vb[i] || (va[i] && next))
            }
            // a M b = least v with v = b & (a | X v)
            StrongRelease(a, b) => {
                let (va, vb) = (self.values(a), self.values(b));
                self.fixpoint(false, |i, next| vb[i] && (va[i] || next))
            }
        }
    }

    /// Iterates `v[i] = step(i, v[succ(i)])` from all-`start` until stable.
    /// The step is monotone in `next`, so from all-false this reaches the
    /// least fixpoint and from all-true the greatest, within `n + 1` sweeps.
    fn fixpoint(&self, start: bool, step: impl Fn(usize, bool) -> bool) -> Vec<bool> {
        let n = self.len();
        let mut v = vec![start; n];
        loop {
            let mut changed = false;
            for i in (0..n).rev() {
                let new = step(i, v[self.succ(i)]);
                if new != v[i] {
                    v[i] = new;
                    changed = true;
                }
            }
            if !changed {
                return v;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltl::parse;

    /// A word from strings like `"a b"` (the atoms true at that position).
    fn letters(spec: &[&str]) -> Vec<BTreeSet<String>> {
        spec.iter().map(|s| s.split_whitespace().map(str::to_string).collect()).collect()
    }

    fn check(formula: &str, prefix: &[&str], cycle: &[&str], want: bool) {
        let f = parse(formula).unwrap();
        assert_eq!(holds_on_lasso(&f, &letters(prefix), &letters(cycle)), want, "{formula} on {prefix:?} ({cycle:?})^w");
    }

    #[test]
    fn hand_checked() {
        check("G F a", &[], &["a", ""], true);
        check("G F a", &["a"], &["", "b"], false);
        check("F G a", &["", "b"], &["a"], true);
        check("F G a", &[], &["a", ""], false);
        check("a U b", &["a", "a"], &["b"], true);
        check("a U b", &["a", ""], &["b"], false);
        check("a U b", &[], &["a"], false);
        check("a U b", &["b"], &[""], true);
        check("X a", &[""], &["a"], true);
        check("X a", &["a"], &[""], false);
        check("X X a", &["", ""], &["a", ""], true);
        check("X X X a", &["", ""], &["a", ""], false);
        // the successor of the last position is the cycle's first
        check("X X X a", &[""], &["", "a", ""], false);
        check("X X X a", &[""], &["a", ""], true);
        check("a R b", &[], &["b"], true);
        check("a R b", &["b", "a b"], &[""], true);
        check("a R b", &["b", "a"], &["b"], false);
        check("a W b", &[], &["a"], true);
        check("a W b", &["a"], &["b"], true);
        check("a W b", &["a", ""], &["b"], false);
        check("a M b", &[], &["b"], false);
        check("a M b", &["b"], &["a b"], true);
        check("a -> X b", &["a"], &["b"], true);
        check("a <-> b", &["a"], &["b"], false);
        check("!a <-> b", &["b"], &[""], true);
        check("G (a -> F b)", &["a"], &["", "b"], true);
        check("G (a -> F b)", &["b"], &["a", ""], false);
        check("true", &[], &[""], true);
        check("false | 'F'", &[], &["F"], true);
    }

    #[test]
    fn empty_cycle_is_rejected_softly() {
        assert!(!holds_on_lasso(&Formula::True, &[], &[]));
    }
}
