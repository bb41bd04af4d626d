//! Language-preserving rewriting of LTL formulas in negation normal form,
//! applied before translation to keep automata small.
//!
//! Input: a formula in the form [`crate::ltl::nnf`] produces (`true`,
//! `false`, atoms, negated atoms, `& | X F G U R`). Other operators are
//! tolerated (their operands are simplified, the operator is kept) but get no
//! rules of their own. The output is again in that normal form, and is
//! canonical for the commutative operators: `&`/`|` chains are flattened,
//! deduplicated, sorted by the derived `Ord` of [`Formula`], and rebuilt
//! left-nested.
//!
//! Rules (each an equivalence of LTL; the property tests check them against
//! [`crate::ltl::eval`] on random lassos):
//! - constants: `X/F/G true = true` (and `false`), `true U a = F a`,
//!   `false R a = G a`, `a U false = false`, `a R true = true`, ...;
//!   `&`/`|` with `true`/`false`, `a & !a = false`, `a | !a = true` (atoms);
//! - idempotence `a & a = a`, `a U a = a`, `a U (a U b) = a U b`, dually for R;
//! - absorption: `a & (a | b) = a`, `b & (a U b) = b`, `b & F b = b`,
//!   `G b & b = G b`, `(a R b) & b = a R b`, `(a U b) & F b = a U b`, and duals
//!   (`(a U b) | b = a U b`, ...);
//! - merging: `G a & G b = G(a & b)`, `F a | F b = F(a | b)`,
//!   `X a & X b = X(a & b)`, `X a | X b = X(a | b)`, `G F a | G F b = G F(a | b)`,
//!   `F G a & F G b = F G(a & b)`, `X a U X b = X(a U b)`, `X a R X b = X(a R b)`;
//!   `F X a = X F a`, `G X a = X G a`, `F(a U b) = F b`, `G(a R b) = G b`,
//!   `G a | (a U b) = a W b = b R (a | b)`, `F a & (a R b) = a M b = b U (a & b)`
//!   (when the result is not larger),
//!   `F(a | F b) = F(a | b)`, `G(a & G b) = G(a & b)`;
//! - the eventuality/universality rules of Etessami and Holzmann,
//!   "Optimizing Büchi automata" (CONCUR 2000) and Somenzi and Bloem,
//!   "Efficient Büchi automata from LTL formulae" (CAV 2000): for a *pure
//!   eventuality* e (`F e = e`, e.g. `F a`, `G F a`) and a *pure universality*
//!   u (`G u = u`, e.g. `G a`, `F G a`), `F e = e`, `G u = u`, `a U e = e`,
//!   `a R u = u`, `F(a | e) = F a | e`, `G(a & u) = G a & u`; for a formula q
//!   that is both, `X q = q`, `F(a & q) = F a & q`, `G(a | q) = G a | q`.
//!   The two classes are recognised syntactically as in those papers.

use std::collections::BTreeSet;

use crate::ltl::Formula;

/// The simplified form of the NNF formula `f` (see the module comment).
pub fn simplify(f: &Formula) -> Formula {
    use Formula::*;
    match f {
        True | False | Atom(_) => f.clone(),
        Not(a) => match simplify(a) {
            True => False,
            False => True,
            Not(b) => *b,
            s => Not(bx(s)),
        },
        And(..) => {
            let mut ops = Vec::new();
            flatten_and(f, &mut ops);
            mk_and(ops.iter().map(simplify).collect())
        }
        Or(..) => {
            let mut ops = Vec::new();
            flatten_or(f, &mut ops);
            mk_or(ops.iter().map(simplify).collect())
        }
        Next(a) => mk_next(simplify(a)),
        Finally(a) => mk_finally(simplify(a)),
        Globally(a) => mk_globally(simplify(a)),
        Until(a, b) => mk_until(simplify(a), simplify(b)),
        Release(a, b) => mk_release(simplify(a), simplify(b)),
        Implies(a, b) => Implies(bx(simplify(a)), bx(simplify(b))),
        Equiv(a, b) => Equiv(bx(simplify(a)), bx(simplify(b))),
        WeakUntil(a, b) => WeakUntil(bx(simplify(a)), bx(simplify(b))),
        StrongRelease(a, b) => StrongRelease(bx(simplify(a)), bx(simplify(b))),
    }
}

fn bx(f: Formula) -> Box<Formula> {
    Box::new(f)
}

/// Pure eventuality (`F f = f`), recognised syntactically.
pub fn is_eventual(f: &Formula) -> bool {
    use Formula::*;
    match f {
        True | False | Finally(_) => true,
        Globally(a) | Next(a) => is_eventual(a),
        And(a, b) | Or(a, b) => is_eventual(a) && is_eventual(b),
        Until(a, b) => **a == True || is_eventual(b),
        Release(a, b) => is_eventual(a) && is_eventual(b),
        _ => false,
    }
}

/// Pure universality (`G f = f`), recognised syntactically.
pub fn is_universal(f: &Formula) -> bool {
    use Formula::*;
    match f {
        True | False | Globally(_) => true,
        Finally(a) | Next(a) => is_universal(a),
        And(a, b) | Or(a, b) => is_universal(a) && is_universal(b),
        Release(a, b) => **a == False || is_universal(b),
        Until(a, b) => is_universal(a) && is_universal(b),
        _ => false,
    }
}

/// Both: its truth value is the same at every position of a word.
fn is_alternating(f: &Formula) -> bool {
    is_eventual(f) && is_universal(f)
}

fn flatten_and(f: &Formula, out: &mut Vec<Formula>) {
    match f {
        Formula::And(a, b) => {
            flatten_and(a, out);
            flatten_and(b, out);
        }
        other => out.push(other.clone()),
    }
}

fn flatten_or(f: &Formula, out: &mut Vec<Formula>) {
    match f {
        Formula::Or(a, b) => {
            flatten_or(a, out);
            flatten_or(b, out);
        }
        other => out.push(other.clone()),
    }
}

/// Left-nested chain of `ops` with `make`; `ops` must be non-empty.
fn chain(ops: Vec<Formula>, unit: Formula, make: fn(Box<Formula>, Box<Formula>) -> Formula) -> Formula {
    let mut it = ops.into_iter();
    let Some(first) = it.next() else {
        return unit;
    };
    it.fold(first, |acc, g| make(bx(acc), bx(g)))
}

fn mk_next(s: Formula) -> Formula {
    if is_alternating(&s) {
        s
    } else {
        Formula::Next(bx(s))
    }
}

fn mk_finally(s: Formula) -> Formula {
    use Formula::*;
    if is_eventual(&s) {
        return s;
    }
    match s {
        Next(a) => mk_next(mk_finally(*a)),
        Until(_, b) => mk_finally(*b),
        Or(..) => {
            let mut ops = Vec::new();
            flatten_or(&s, &mut ops);
            let (mut inner, mut outer) = (Vec::new(), Vec::new());
            let mut stripped = false;
            for op in ops {
                let op = match op {
                    Finally(b) => {
                        stripped = true;
                        *b
                    }
                    other => other,
                };
                if is_eventual(&op) {
                    outer.push(op);
                } else {
                    inner.push(op);
                }
            }
            if !stripped && outer.is_empty() {
                return Finally(bx(s));
            }
            outer.push(mk_finally(mk_or(inner)));
            mk_or(outer)
        }
        And(..) => {
            let mut ops = Vec::new();
            flatten_and(&s, &mut ops);
            let (alt, rest): (Vec<Formula>, Vec<Formula>) = ops.into_iter().partition(is_alternating);
            if alt.is_empty() {
                return Finally(bx(s));
            }
            let mut all = alt;
            all.push(mk_finally(mk_and(rest)));
            mk_and(all)
        }
        other => Finally(bx(other)),
    }
}

fn mk_globally(s: Formula) -> Formula {
    use Formula::*;
    if is_universal(&s) {
        return s;
    }
    match s {
        Next(a) => mk_next(mk_globally(*a)),
        Release(_, b) => mk_globally(*b),
        And(..) => {
            let mut ops = Vec::new();
            flatten_and(&s, &mut ops);
            let (mut inner, mut outer) = (Vec::new(), Vec::new());
            let mut stripped = false;
            for op in ops {
                let op = match op {
                    Globally(b) => {
                        stripped = true;
                        *b
                    }
                    other => other,
                };
                if is_universal(&op) {
                    outer.push(op);
                } else {
                    inner.push(op);
                }
            }
            if !stripped && outer.is_empty() {
                return Globally(bx(s));
            }
            outer.push(mk_globally(mk_and(inner)));
            mk_and(outer)
        }
        Or(..) => {
            let mut ops = Vec::new();
            flatten_or(&s, &mut ops);
            let (alt, rest): (Vec<Formula>, Vec<Formula>) = ops.into_iter().partition(is_alternating);
            if alt.is_empty() {
                return Globally(bx(s));
            }
            let mut all = alt;
            all.push(mk_globally(mk_or(rest)));
            mk_or(all)
        }
        other => Globally(bx(other)),
    }
}

fn mk_until(a: Formula, b: Formula) -> Formula {
    use Formula::*;
    match (a, b) {
        (_, True) => True,
        (_, False) => False,
        (False, b) => b,
        (True, b) => mk_finally(b),
        (a, b) if a == b || is_eventual(&b) => b,
        (a, Until(a2, c)) if *a2 == a => Until(a2, c),
        (Next(x), Next(y)) => mk_next(mk_until(*x, *y)),
        (a, b) => Until(bx(a), bx(b)),
    }
}

fn mk_release(a: Formula, b: Formula) -> Formula {
    use Formula::*;
    match (a, b) {
        (_, True) => True,
        (_, False) => False,
        (True, b) => b,
        (False, b) => mk_globally(b),
        (a, b) if a == b || is_universal(&b) => b,
        (a, Release(a2, c)) if *a2 == a => Release(a2, c),
        (Next(x), Next(y)) => mk_next(mk_release(*x, *y)),
        (a, b) => Release(bx(a), bx(b)),
    }
}

/// Which connective a list stands for; the rules of `|` are the duals of
/// those of `&`.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Conn {
    And,
    Or,
}

fn mk_and(ops: Vec<Formula>) -> Formula {
    mk_list(Conn::And, ops)
}

fn mk_or(ops: Vec<Formula>) -> Formula {
    mk_list(Conn::Or, ops)
}

/// Whether `e` may be dropped from a conjunction (`conn = And`) or
/// disjunction (`Or`) that also contains `w`, because `w` implies `e` (And)
/// or `e` implies `w` (Or).
fn absorbed(conn: Conn, e: &Formula, w: &Formula) -> bool {
    use Formula::*;
    match conn {
        Conn::And => {
            // w -> e
            let by_or = matches!(e, Or(..)) && {
                let mut ds = Vec::new();
                flatten_or(e, &mut ds);
                ds.contains(w)
            };
            by_or
                || matches!(e, Finally(y) | Until(_, y) if **y == *w)
                || matches!(w, Globally(y) | Release(_, y) if **y == *e)
                || matches!((e, w), (Finally(y), Until(_, z)) if y == z)
                || matches!((e, w), (Finally(y), Globally(z)) if y == z)
        }
        Conn::Or => {
            // e -> w
            let by_and = matches!(e, And(..)) && {
                let mut cs = Vec::new();
                flatten_and(e, &mut cs);
                cs.contains(w)
            };
            by_and
                || matches!(w, Finally(y) | Until(_, y) if **y == *e)
                || matches!(e, Globally(y) | Release(_, y) if **y == *w)
                || matches!((e, w), (Until(_, y), Finally(z)) if y == z)
                || matches!((e, w), (Globally(y), Finally(z)) if y == z)
        }
    }
}

fn mk_list(conn: Conn, ops: Vec<Formula>) -> Formula {
    use Formula::*;
    let (absorbing, unit) = match conn {
        Conn::And => (False, True),
        Conn::Or => (True, False),
    };
    let flatten = |f: &Formula, out: &mut Vec<Formula>| match conn {
        Conn::And => flatten_and(f, out),
        Conn::Or => flatten_or(f, out),
    };
    let mut pending = ops;
    loop {
        // flatten, fold constants, sort and deduplicate
        let mut set = BTreeSet::new();
        for op in &pending {
            let mut flat = Vec::new();
            flatten(op, &mut flat);
            for g in flat {
                if g == absorbing {
                    return absorbing;
                }
                if g != unit {
                    set.insert(g);
                }
            }
        }
        // complementary literals
        for g in &set {
            if let Not(a) = g {
                if matches!(**a, Atom(_)) && set.contains(&**a) {
                    return absorbing;
                }
            }
        }
        let mut ops: Vec<Formula> = set.into_iter().collect();
        if let Some(merged) = merge_once(conn, &mut ops).or_else(|| weak_once(conn, &mut ops)) {
            ops.push(merged);
            pending = ops;
            continue;
        }
        // absorption, one element at a time
        let drop = (0..ops.len()).find(|&i| (0..ops.len()).any(|j| j != i && absorbed(conn, &ops[i], &ops[j])));
        if let Some(i) = drop {
            ops.remove(i);
            pending = ops;
            continue;
        }
        let make = match conn {
            Conn::And => And,
            Conn::Or => Or,
        };
        return chain(ops, unit, make);
    }
}

/// Removes from `ops` one group of at least two operands that merge into a
/// single formula under `conn`, and returns that formula.
fn merge_once(conn: Conn, ops: &mut Vec<Formula>) -> Option<Formula> {
    use Formula::*;
    type Body = fn(&Formula) -> Option<&Formula>;
    type Rebuild = fn(Vec<Formula>) -> Formula;
    let next: Body = |f| match f {
        Next(a) => Some(a),
        _ => None,
    };
    let globally: Body = |f| match f {
        Globally(a) => Some(a),
        _ => None,
    };
    let finally: Body = |f| match f {
        Finally(a) => Some(a),
        _ => None,
    };
    let fg: Body = |f| match f {
        Finally(a) => match &**a {
            Globally(b) => Some(b),
            _ => None,
        },
        _ => None,
    };
    let gf: Body = |f| match f {
        Globally(a) => match &**a {
            Finally(b) => Some(b),
            _ => None,
        },
        _ => None,
    };
    let groups: &[(Body, Rebuild)] = match conn {
        Conn::And => {
            &[(globally, |bs| mk_globally(mk_and(bs))), (next, |bs| mk_next(mk_and(bs))), (fg, |bs| mk_finally(mk_globally(mk_and(bs))))]
        }
        Conn::Or => {
            &[(finally, |bs| mk_finally(mk_or(bs))), (next, |bs| mk_next(mk_or(bs))), (gf, |bs| mk_globally(mk_finally(mk_or(bs))))]
        }
    };
    for (body, rebuild) in groups {
        let count = ops.iter().filter(|f| body(f).is_some()).count();
        if count < 2 {
            continue;
        }
        let mut bodies = Vec::new();
        let mut rest = Vec::new();
        for f in ops.drain(..) {
            match body(&f) {
                Some(b) => bodies.push(b.clone()),
                None => rest.push(f),
            }
        }
        *ops = rest;
        return Some(rebuild(bodies));
    }
    None
}

/// Removes from `ops` a pair `G a`, `a U b` (`|`) and returns `a W b`, that
/// is `b R (a | b)`; or a pair `F a`, `a R b` (`&`) and returns `a M b`, that
/// is `b U (a & b)`.
fn weak_once(conn: Conn, ops: &mut Vec<Formula>) -> Option<Formula> {
    use Formula::*;
    let pair = (0..ops.len()).find_map(|i| {
        let a = match (&ops[i], conn) {
            (Globally(a), Conn::Or) | (Finally(a), Conn::And) => a,
            _ => return None,
        };
        (0..ops.len()).find_map(|j| match (&ops[j], conn) {
            (Until(x, b), Conn::Or) | (Release(x, b), Conn::And) if x == a => Some((i, j, (**a).clone(), (**b).clone())),
            _ => None,
        })
    });
    let (i, j, a, b) = pair?;
    let merged = match conn {
        Conn::Or => mk_release(b.clone(), mk_or(vec![a, b])),
        Conn::And => mk_until(b.clone(), mk_and(vec![a, b])),
    };
    if formula_size(&merged) > formula_size(&ops[i]) + formula_size(&ops[j]) {
        return None;
    }
    ops.remove(i.max(j));
    ops.remove(i.min(j));
    Some(merged)
}

/// The number of nodes of `f`.
fn formula_size(f: &Formula) -> usize {
    use Formula::*;
    match f {
        True | False | Atom(_) => 1,
        Not(a) | Next(a) | Finally(a) | Globally(a) => 1 + formula_size(a),
        And(a, b) | Or(a, b) | Implies(a, b) | Equiv(a, b) | Until(a, b) | Release(a, b) | WeakUntil(a, b) | StrongRelease(a, b) => {
            1 + formula_size(a) + formula_size(b)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltl::eval::holds_on_lasso;
    use crate::ltl::nnf::{is_nnf, nnf};
    use crate::ltl::parse;
    use crate::ltl::testgen::{formula_strategy, lassos_strategy, list_strategy};

    fn check(text: &str, want: &str) {
        let got = simplify(&nnf(&parse(text).unwrap()));
        let want_f = simplify(&nnf(&parse(want).unwrap()));
        assert_eq!(got.to_string(), want_f.to_string(), "simplify {text}");
    }

    fn exact(text: &str, want: &str) {
        let got = simplify(&nnf(&parse(text).unwrap()));
        assert_eq!(got.to_string(), want, "simplify {text}");
    }

    #[test]
    fn constants_and_boolean_rules() {
        exact("a & true", "a");
        exact("a & false", "false");
        exact("a | true", "true");
        exact("a & !a", "false");
        exact("a | b | !a", "true");
        exact("b & a & b", "a & b");
        exact("X true", "true");
        exact("F false", "false");
        exact("a & (a | b)", "a");
        exact("a | a & b", "a");
    }

    #[test]
    fn temporal_rules() {
        exact("F F a", "F a");
        exact("G G a", "G a");
        exact("F G F a", "G F a");
        exact("G F G a", "F G a");
        exact("F (a | b)", "F (a | b)");
        exact("G a & G b", "G (a & b)");
        exact("F a | F b", "F (a | b)");
        exact("X a & X b", "X (a & b)");
        exact("X a | X b", "X (a | b)");
        exact("a U (a U b)", "a U b");
        exact("(a U b) | b", "a U b");
        exact("(a R b) & b", "a R b");
        exact("true U a", "F a");
        exact("false R a", "G a");
        exact("F X a", "X F a");
        exact("G F a | G F b", "G F (a | b)");
        exact("F G a & F G b", "F G (a & b)");
        exact("a U F b", "F b");
        exact("a R G b", "G b");
        exact("X G F a", "G F a");
        exact("F (a & G F b)", "F a & G F b");
        exact("G (a | F G b)", "F G b | G a");
        exact("G (a & F G b)", "F G b & G a");
        exact("F (a U b)", "F b");
        exact("G a & a", "G a");
        exact("F a | a", "F a");
        exact("G a & G !a", "false");
        exact("a U a", "a");
        exact("X a U X b", "X (a U b)");
        check("!(G F a -> G F b)", "G F a & F G !b");
    }

    fn size(f: &Formula) -> usize {
        formula_size(f)
    }

    /// On the Spot pattern benchmark: never larger than the NNF, and the
    /// total shrinks (the figure is printed with `--nocapture`).
    #[test]
    fn shrinks_the_spot_patterns() {
        let text = crate::ltl::test_data::spot_patterns();
        let (mut before, mut after) = (0, 0);
        for line in text.lines().skip(1) {
            let Some(formula) = line.split('\t').next() else {
                continue;
            };
            let n = nnf(&parse(formula).unwrap());
            let s = simplify(&n);
            assert!(size(&s) <= size(&n), "{formula}: {n} -> {s}");
            before += size(&n);
            after += size(&s);
        }
        println!("spot patterns: NNF size {before}, simplified {after}");
        assert!(after < before);
    }

    #[test]
    fn output_is_sorted_and_stable() {
        let f = simplify(&nnf(&parse("c & (b & a) & c").unwrap()));
        assert_eq!(f.to_string(), "a & b & c");
        assert_eq!(simplify(&f), f);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]
        #[test]
        fn simplify_preserves_the_language(f in formula_strategy(), words in lassos_strategy()) {
            let g = simplify(&nnf(&f));
            proptest::prop_assert!(is_nnf(&g), "{} -> {}", f, g);
            for (prefix, cycle) in &words {
                proptest::prop_assert_eq!(
                    holds_on_lasso(&f, prefix, cycle),
                    holds_on_lasso(&g, prefix, cycle),
                    "{} vs {} on {:?} {:?}", f, g, prefix, cycle
                );
            }
        }

        #[test]
        fn simplify_preserves_the_language_of_lists(f in list_strategy(), words in lassos_strategy()) {
            let g = simplify(&nnf(&f));
            for (prefix, cycle) in &words {
                proptest::prop_assert_eq!(
                    holds_on_lasso(&f, prefix, cycle),
                    holds_on_lasso(&g, prefix, cycle),
                    "{} vs {} on {:?} {:?}", f, g, prefix, cycle
                );
            }
        }

        #[test]
        fn simplify_never_grows(f in formula_strategy()) {
            let n = nnf(&f);
            let g = simplify(&n);
            proptest::prop_assert!(size(&g) <= size(&n), "{} -> {}", n, g);
        }

        #[test]
        fn simplify_is_idempotent(f in formula_strategy()) {
            let g = simplify(&nnf(&f));
            proptest::prop_assert_eq!(simplify(&g), g.clone(), "{}", g);
        }
    }
}
