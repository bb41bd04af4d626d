//! Rewriting of LTL formulas by language containment, in the spirit of the
//! containment checks of Spot's LTL simplifier: an implication `a => b` is
//! decided by
//! translating `a & !b` (Gastin-Oddoux, [`crate::automata::translate`]) and
//! checking the automaton for emptiness ([`crate::automata::reduce::prune_sccs`]
//! leaves no edge).
//!
//! Rules, applied bottom-up: in a conjunction an operand implied by a
//! sibling is dropped, in a disjunction an operand implying a sibling is
//! dropped; an unsatisfiable conjunction is `false`, a valid disjunction
//! `true`; `a U b = b` when `a => b`, `a U b = F b` when `!a => b`,
//! `a R b = b` when `b => a`, `a R b = G b` when `a => !b`; and the whole
//! formula is `false` or `true` when it is unsatisfiable or valid. Each
//! rule is an equivalence. A check that fails to translate, or that comes
//! after [`MAX_CHECKS`] checks, counts as "does not imply", so the rewrite
//! only ever uses proven containments. Output is in negation normal form
//! when the input is. This module does not know plans.

use crate::automata::reduce::prune_sccs;
use crate::automata::translate::translate_with_aps;
use crate::ltl::Formula;
use std::collections::BTreeMap;

/// Most emptiness checks spent on one formula.
pub const MAX_CHECKS: usize = 48;

struct Checker {
    aps: Vec<String>,
    cache: BTreeMap<Formula, bool>,
    checks: usize,
}

fn bx(f: Formula) -> Box<Formula> {
    Box::new(f)
}

fn not(f: &Formula) -> Formula {
    Formula::Not(bx(f.clone()))
}

fn and(a: &Formula, b: &Formula) -> Formula {
    Formula::And(bx(a.clone()), bx(b.clone()))
}

/// The left-nested chain of `ops` with connective `conj` (`&`) or `|`.
fn chain(ops: Vec<Formula>, conj: bool) -> Formula {
    let mut it = ops.into_iter();
    let first = it.next().unwrap_or(if conj { Formula::True } else { Formula::False });
    it.fold(first, |acc, o| if conj { Formula::And(bx(acc), bx(o)) } else { Formula::Or(bx(acc), bx(o)) })
}

/// The operands of the `&` (`conj`) or `|` chain at the top of `f`.
fn flatten(f: &Formula, conj: bool, out: &mut Vec<Formula>) {
    match (f, conj) {
        (Formula::And(a, b), true) | (Formula::Or(a, b), false) => {
            flatten(a, conj, out);
            flatten(b, conj, out);
        }
        _ => out.push(f.clone()),
    }
}

impl Checker {
    /// Whether `f` has been proven to have an empty language.
    fn empty(&mut self, f: Formula) -> bool {
        if let Some(&e) = self.cache.get(&f) {
            return e;
        }
        if self.checks >= MAX_CHECKS {
            return false;
        }
        self.checks += 1;
        let e = translate_with_aps(&f, &self.aps).is_ok_and(|a| prune_sccs(&a).num_edges() == 0);
        self.cache.insert(f, e);
        e
    }

    fn implies(&mut self, a: &Formula, b: &Formula) -> bool {
        a == b || self.empty(and(a, &not(b)))
    }

    /// The operands of a chain with the redundant ones dropped; `None` when
    /// the chain is the absorbing constant.
    fn reduce_chain(&mut self, ops: Vec<Formula>, conj: bool) -> Option<Vec<Formula>> {
        let mut keep = vec![true; ops.len()];
        for i in 0..ops.len() {
            for j in 0..ops.len() {
                if i == j || !keep[j] {
                    continue;
                }
                let redundant = if conj { self.implies(&ops[j], &ops[i]) } else { self.implies(&ops[i], &ops[j]) };
                if redundant {
                    keep[i] = false;
                    break;
                }
            }
        }
        let kept: Vec<Formula> = ops.into_iter().zip(keep).filter_map(|(o, k)| k.then_some(o)).collect();
        let whole = chain(kept.clone(), conj);
        let absorbing = if conj { self.empty(whole) } else { self.empty(not(&whole)) };
        (!absorbing).then_some(kept)
    }

    fn rewrite(&mut self, f: &Formula) -> Formula {
        use Formula::*;
        match f {
            And(..) | Or(..) => {
                let conj = matches!(f, And(..));
                let mut ops = Vec::new();
                flatten(f, conj, &mut ops);
                let ops: Vec<Formula> = ops.iter().map(|o| self.rewrite(o)).collect();
                match self.reduce_chain(ops, conj) {
                    Some(kept) => chain(kept, conj),
                    None if conj => False,
                    None => True,
                }
            }
            Until(a, b) | Release(a, b) => {
                let (a, b) = (self.rewrite(a), self.rewrite(b));
                let until = matches!(f, Until(..));
                if (until && self.implies(&a, &b)) || (!until && self.implies(&b, &a)) {
                    b
                } else if until && self.empty(and(&not(&a), &not(&b))) {
                    Finally(bx(b))
                } else if !until && self.empty(and(&a, &b)) {
                    Globally(bx(b))
                } else if until {
                    Until(bx(a), bx(b))
                } else {
                    Release(bx(a), bx(b))
                }
            }
            Next(a) => Next(bx(self.rewrite(a))),
            Finally(a) => Finally(bx(self.rewrite(a))),
            Globally(a) => Globally(bx(self.rewrite(a))),
            _ => f.clone(),
        }
    }
}

/// `f` rewritten by the containment rules (see the module comment), over
/// the propositions `aps` (a superset of the atoms of `f`).
pub fn by_containment(f: &Formula, aps: &[String]) -> Formula {
    let mut c = Checker { aps: aps.to_vec(), cache: BTreeMap::new(), checks: 0 };
    let g = c.rewrite(f);
    if matches!(g, Formula::True | Formula::False) {
        g
    } else if c.empty(g.clone()) {
        Formula::False
    } else if c.empty(not(&g)) {
        Formula::True
    } else {
        g
    }
}
