//! A second, deliberately plain evaluator of LTL on ultimately periodic
//! words, written apart from `ltl::eval` so that the re-checker does not
//! trust the code whose verdicts it re-checks. Each subformula's truth
//! vector over the lasso's positions is computed bottom-up; `U` is the least
//! and `R` the greatest fixpoint of its expansion law, iterated to stability.

use std::collections::BTreeSet;

use crate::ltl::Formula;

/// Truth of `f` at position 0 of `prefix (cycle)^omega`. `cycle` must be non-empty.
pub fn holds(f: &Formula, prefix: &[BTreeSet<String>], cycle: &[BTreeSet<String>]) -> bool {
    if cycle.is_empty() {
        return false;
    }
    let word: Vec<&BTreeSet<String>> = prefix.iter().chain(cycle.iter()).collect();
    let next: Vec<usize> = (0..word.len()).map(|i| if i + 1 < word.len() { i + 1 } else { prefix.len() }).collect();
    vector(f, &word, &next)[0]
}

fn until(a: &[bool], b: &[bool], next: &[usize]) -> Vec<bool> {
    let mut v = vec![false; a.len()];
    loop {
        let w: Vec<bool> = (0..a.len()).map(|i| b[i] || (a[i] && v[next[i]])).collect();
        if w == v {
            return v;
        }
        v = w;
    }
}

fn release(a: &[bool], b: &[bool], next: &[usize]) -> Vec<bool> {
    let mut v = vec![true; a.len()];
    loop {
        let w: Vec<bool> = (0..a.len()).map(|i| b[i] && (a[i] || v[next[i]])).collect();
        if w == v {
            return v;
        }
        v = w;
    }
}

fn vector(f: &Formula, word: &[&BTreeSet<String>], next: &[usize]) -> Vec<bool> {
    let n = word.len();
    let rec = |g: &Formula| vector(g, word, next);
    let zip = |a: Vec<bool>, b: Vec<bool>, op: fn(bool, bool) -> bool| a.iter().zip(&b).map(|(x, y)| op(*x, *y)).collect::<Vec<bool>>();
    match f {
        Formula::True => vec![true; n],
        Formula::False => vec![false; n],
        Formula::Atom(p) => word.iter().map(|s| s.contains(p)).collect(),
        Formula::Not(a) => rec(a).into_iter().map(|x| !x).collect(),
        Formula::And(a, b) => zip(rec(a), rec(b), |x, y| x && y),
        Formula::Or(a, b) => zip(rec(a), rec(b), |x, y| x || y),
        Formula::Implies(a, b) => zip(rec(a), rec(b), |x, y| !x || y),
        Formula::Equiv(a, b) => zip(rec(a), rec(b), |x, y| x == y),
        Formula::Next(a) => {
            let v = rec(a);
            (0..n).map(|i| v[next[i]]).collect()
        }
        Formula::Finally(a) => until(&vec![true; n], &rec(a), next),
        Formula::Globally(a) => release(&vec![false; n], &rec(a), next),
        Formula::Until(a, b) => until(&rec(a), &rec(b), next),
        Formula::Release(a, b) => release(&rec(a), &rec(b), next),
        Formula::WeakUntil(a, b) => {
            let (va, vb) = (rec(a), rec(b));
            let u = until(&va, &vb, next);
            let g = release(&vec![false; n], &va, next);
            zip(u, g, |x, y| x || y)
        }
        Formula::StrongRelease(a, b) => {
            let (va, vb) = (rec(a), rec(b));
            let r = release(&va, &vb, next);
            let fa = until(&vec![true; n], &va, next);
            zip(r, fa, |x, y| x && y)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltl::parse;

    fn w(s: &[&str]) -> Vec<BTreeSet<String>> {
        s.iter().map(|x| x.chars().map(|c| c.to_string()).collect()).collect()
    }

    #[test]
    fn agrees_with_hand_computed_cases() {
        let cases = [
            ("G F a", &[][..], &["a", ""][..], true),
            ("F G a", &["", ""][..], &["a", ""][..], false),
            ("a U b", &["a", "a"][..], &["b"][..], true),
            ("a U b", &["a", ""][..], &["b"][..], false),
            ("X X b", &["a", "a"][..], &["b"][..], true),
            ("a R b", &["b", "ab"][..], &[""][..], true),
            ("G b", &["b"][..], &["b", "ab"][..], true),
            ("a W b", &[][..], &["a"][..], true),
            ("a M b", &[][..], &["b"][..], false),
        ];
        for (f, p, c, expect) in cases {
            assert_eq!(holds(&parse(f).unwrap(), &w(p), &w(c)), expect, "{f}");
        }
    }
}
