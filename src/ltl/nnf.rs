//! Negation normal form: negations pushed down to the atoms.
//!
//! Edge: a pure tree rewrite with the textbook dualities (De Morgan,
//! `!X a = X !a`, `!F a = G !a`, `!(a U b) = !a R !b`); no simplification
//! beyond dropping negated constants. The result contains only `true`,
//! `false`, atoms, negated atoms, `&`, `|`, `X`, `F`, `G`, `U` and `R`:
//! `->` and `<->` are expanded (`a <-> b` to `(a & b) | (!a & !b)`, so nested
//! equivalences can grow the formula exponentially), `a W b` becomes
//! `b R (a | b)` and `a M b` becomes `b U (a & b)` (the identities Spot uses).
//! `F` and `G` are kept because the translator treats them specially.

use crate::ltl::Formula;

/// The negation normal form of `f` (see the module comment).
pub fn nnf(f: &Formula) -> Formula {
    pushed(f, false)
}

fn bx(f: Formula) -> Box<Formula> {
    Box::new(f)
}

/// NNF of `f` if `negated` is false, of `!f` otherwise.
fn pushed(f: &Formula, negated: bool) -> Formula {
    use Formula::*;
    let pos = |g: &Formula| pushed(g, false);
    let neg = |g: &Formula| pushed(g, true);
    match (f, negated) {
        (True, false) | (False, true) => True,
        (True, true) | (False, false) => False,
        (Atom(_), false) => f.clone(),
        (Atom(_), true) => Not(bx(f.clone())),
        (Not(a), _) => pushed(a, !negated),
        (And(a, b), false) => And(bx(pos(a)), bx(pos(b))),
        (And(a, b), true) => Or(bx(neg(a)), bx(neg(b))),
        (Or(a, b), false) => Or(bx(pos(a)), bx(pos(b))),
        (Or(a, b), true) => And(bx(neg(a)), bx(neg(b))),
        (Implies(a, b), false) => Or(bx(neg(a)), bx(pos(b))),
        (Implies(a, b), true) => And(bx(pos(a)), bx(neg(b))),
        (Equiv(a, b), false) => Or(bx(And(bx(pos(a)), bx(pos(b)))), bx(And(bx(neg(a)), bx(neg(b))))),
        (Equiv(a, b), true) => Or(bx(And(bx(pos(a)), bx(neg(b)))), bx(And(bx(neg(a)), bx(pos(b))))),
        (Next(a), _) => Next(bx(pushed(a, negated))),
        (Finally(a), false) => Finally(bx(pos(a))),
        (Finally(a), true) => Globally(bx(neg(a))),
        (Globally(a), false) => Globally(bx(pos(a))),
        (Globally(a), true) => Finally(bx(neg(a))),
        (Until(a, b), false) => Until(bx(pos(a)), bx(pos(b))),
        (Until(a, b), true) => Release(bx(neg(a)), bx(neg(b))),
        (Release(a, b), false) => Release(bx(pos(a)), bx(pos(b))),
        (Release(a, b), true) => Until(bx(neg(a)), bx(neg(b))),
        // a W b = b R (a | b);  !(a W b) = !b U (!a & !b)
        (WeakUntil(a, b), false) => Release(bx(pos(b)), bx(Or(bx(pos(a)), bx(pos(b))))),
        (WeakUntil(a, b), true) => Until(bx(neg(b)), bx(And(bx(neg(a)), bx(neg(b))))),
        // a M b = b U (a & b);  !(a M b) = !b R (!a | !b)
        (StrongRelease(a, b), false) => Until(bx(pos(b)), bx(And(bx(pos(a)), bx(pos(b))))),
        (StrongRelease(a, b), true) => Release(bx(neg(b)), bx(Or(bx(neg(a)), bx(neg(b))))),
    }
}

/// Whether `f` is in the normal form [`nnf`] produces.
pub fn is_nnf(f: &Formula) -> bool {
    use Formula::*;
    match f {
        True | False | Atom(_) => true,
        Not(a) => matches!(**a, Atom(_)),
        Next(a) | Finally(a) | Globally(a) => is_nnf(a),
        And(a, b) | Or(a, b) | Until(a, b) | Release(a, b) => is_nnf(a) && is_nnf(b),
        Implies(..) | Equiv(..) | WeakUntil(..) | StrongRelease(..) => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltl::eval::holds_on_lasso;
    use crate::ltl::parse;
    use crate::ltl::testgen::{formula_strategy, lassos_strategy};

    fn check(text: &str, want: &str) {
        assert_eq!(nnf(&parse(text).unwrap()), parse(want).unwrap(), "nnf of {text}");
    }

    #[test]
    fn dualities() {
        check("!(a & !b)", "!a | b");
        check("!G F a", "F G !a");
        check("!X a", "X !a");
        check("!(a U b)", "!a R !b");
        check("!(a R b)", "!a U !b");
        check("a -> b", "!a | b");
        check("!(a -> b)", "a & !b");
        check("a <-> b", "a & b | !a & !b");
        check("!(a <-> b)", "a & !b | !a & b");
        check("a W b", "b R (a | b)");
        check("!(a W b)", "!b U (!a & !b)");
        check("a M b", "b U (a & b)");
        check("!(a M b)", "!b R (!a | !b)");
        check("!true | !!false", "false | false");
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]
        #[test]
        fn nnf_is_nnf_and_equivalent(f in formula_strategy(), words in lassos_strategy()) {
            let g = nnf(&f);
            proptest::prop_assert!(is_nnf(&g), "{} -> {}", f, g);
            for (prefix, cycle) in &words {
                proptest::prop_assert_eq!(
                    holds_on_lasso(&f, prefix, cycle),
                    holds_on_lasso(&g, prefix, cycle),
                    "{} vs {} on {:?} {:?}", f, g, prefix, cycle
                );
            }
        }
    }
}
