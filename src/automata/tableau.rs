//! LTL to TGBA by a tableau whose states are formulas, after J.-M. Couvreur,
//! "On-the-fly verification of linear temporal logic", FM 1999.
//!
//! A state is a formula in negation normal form, kept in a cheap canonical
//! shape by the constructors below: `&`/`|` operands flattened, sorted and
//! deduplicated, constants folded, `p & !p = false`, `p | !p = true`, and an
//! operand dropped when a sibling implies it (`&`) or is implied by it (`|`),
//! by a syntactic implication check (`G a => a`, `a R b => b`, `b => a U b`,
//! `a => F a`, componentwise through `& | X F G U R`), and the pairs
//! `G a | (a U b)` and `F a & (a R b)` replaced by `a W b` and `a M b`
//! (written `b R (a | b)` and `b U (a & b)`). Two states are the same
//! when their formulas are equal, so a state can be a disjunction, which the
//! Gastin-Oddoux states of [`crate::automata::translate`] cannot express.
//!
//! The expansion of a state is a list of terms `(cube, next, promises)` in
//! disjunctive normal form, from the laws `a U b = b | (a & X(a U b))`,
//! `F b = b | X F b`, `a R b = (a & b) | (b & X(a R b))`, `G b = b & X G b`;
//! postponing an eventuality with right operand `b` records the promise `b`
//! (one promise, hence one acceptance set, per distinct right operand). An
//! edge is in acceptance set `k` when it does not carry promise `k`. Terms
//! implied by another (weaker cube, fewer next obligations, fewer promises)
//! are dropped.
//!
//! Edges: for a label `c` and a promise set `P` taken by some term, the edge
//! goes to the disjunction of the next formulas of every term that applies
//! on all of `c` and whose promises are within `P` (a term with fewer
//! promises may be weakened to carry `P`). The labels are either the cubes
//! of the terms ([`Labels::Cubes`]) or, when the state reads few enough
//! propositions, every valuation of them ([`Labels::Valuations`], Spot's
//! "exprop"), which merges more terms into one target. The result is not
//! reduced; see [`crate::automata::reduce`]. This module knows nothing of
//! plans or checking.

use crate::automata::tgba::{Cube, Edge, Tgba};
use crate::automata::translate::{atoms, TranslateError, MAX_STATES};
use crate::ltl::Formula;
use std::collections::{BTreeMap, VecDeque};
use std::rc::Rc;

/// How the edges of a state are labelled (see the module comment).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Labels {
    /// One label per term cube.
    Cubes,
    /// One label per valuation of the propositions the state reads, when
    /// they are at most [`MAX_EXPROP`]; cubes otherwise.
    Valuations,
}

/// Most propositions a state may read for its valuations to be enumerated.
pub const MAX_EXPROP: u32 = 7;

/// Most promise sets per label when their unions are taken.
const MAX_UNIONS: usize = 32;

/// Upper bound on the terms of one expansion before giving up.
const MAX_TERMS: usize = 100_000;

/// A state formula in negation normal form (canonical shape by construction).
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum T {
    True,
    False,
    Lit(u32, bool),
    And(Vec<T>),
    Or(Vec<T>),
    X(Rc<T>),
    F(Rc<T>),
    G(Rc<T>),
    U(Rc<T>, Rc<T>),
    R(Rc<T>, Rc<T>),
}

/// Whether `x` implies `y` by a cheap syntactic argument (false when unsure).
fn implies(x: &T, y: &T) -> bool {
    if x == y || matches!(y, T::True) || matches!(x, T::False) {
        return true;
    }
    match (x, y) {
        (T::X(a), T::X(b)) | (T::F(a), T::F(b)) | (T::G(a), T::G(b)) => return implies(a, b),
        (T::U(a1, b1), T::U(a2, b2)) | (T::R(a1, b1), T::R(a2, b2)) if implies(a1, a2) && implies(b1, b2) => return true,
        (T::G(a), T::R(_, b)) | (T::U(_, a), T::F(b)) if implies(a, b) => return true,
        _ => {}
    }
    let left = match x {
        T::G(a) | T::R(_, a) => implies(a, y),
        T::And(xs) => xs.iter().any(|a| implies(a, y)),
        T::Or(xs) => xs.iter().all(|a| implies(a, y)),
        _ => false,
    };
    left || match y {
        T::F(b) | T::U(_, b) => implies(x, b),
        T::Or(ys) => ys.iter().any(|b| implies(x, b)),
        T::And(ys) => ys.iter().all(|b| implies(x, b)),
        _ => false,
    }
}

/// Operands of an n-ary `&` (`conj`) or `|`, flattened, folded and reduced;
/// `None` when the whole is the absorbing constant.
fn operands(ops: Vec<T>, conj: bool) -> Option<Vec<T>> {
    let mut flat = Vec::new();
    for o in ops {
        match (o, conj) {
            (T::True, true) | (T::False, false) => {}
            (T::False, true) | (T::True, false) => return None,
            (T::And(xs), true) | (T::Or(xs), false) => flat.extend(xs),
            (o, _) => flat.push(o),
        }
    }
    flat.sort();
    flat.dedup();
    let lits: Vec<(u32, bool)> = flat.iter().filter_map(|o| if let T::Lit(i, p) = o { Some((*i, *p)) } else { None }).collect();
    if lits.iter().any(|&(i, p)| lits.contains(&(i, !p))) {
        return None;
    }
    if let Some(w) = weak_pair(&mut flat, conj) {
        flat.push(w);
        return operands(flat, conj);
    }
    let mut keep = vec![true; flat.len()];
    for i in 0..flat.len() {
        let redundant =
            (0..flat.len()).any(|j| j != i && keep[j] && if conj { implies(&flat[j], &flat[i]) } else { implies(&flat[i], &flat[j]) });
        if redundant {
            keep[i] = false;
        }
    }
    Some(flat.into_iter().zip(keep).filter_map(|(o, k)| k.then_some(o)).collect())
}

/// Removes a pair `G a`, `a U b` from a disjunction and returns `a W b`
/// (`b R (a | b)`), or a pair `F a`, `a R b` from a conjunction and returns
/// `a M b` (`b U (a & b)`).
fn weak_pair(ops: &mut Vec<T>, conj: bool) -> Option<T> {
    let pair = (0..ops.len()).find_map(|i| {
        let a = match (&ops[i], conj) {
            (T::G(a), false) | (T::F(a), true) => a,
            _ => return None,
        };
        (0..ops.len()).find_map(|j| match (&ops[j], conj) {
            (T::U(x, b), false) | (T::R(x, b), true) if x == a => Some((i, j, (**a).clone(), (**b).clone())),
            _ => None,
        })
    });
    let (i, j, a, b) = pair?;
    ops.remove(i.max(j));
    ops.remove(i.min(j));
    Some(match conj {
        false => mk_r(b.clone(), mk_or(vec![a, b])),
        true => mk_u(b.clone(), mk_and(vec![a, b])),
    })
}

fn mk_nary(ops: Vec<T>, conj: bool) -> T {
    let (unit, zero) = if conj { (T::True, T::False) } else { (T::False, T::True) };
    match operands(ops, conj) {
        None => zero,
        Some(mut v) if v.len() <= 1 => v.pop().unwrap_or(unit),
        Some(v) if conj => T::And(v),
        Some(v) => T::Or(v),
    }
}

fn mk_and(ops: Vec<T>) -> T {
    mk_nary(ops, true)
}

fn mk_or(ops: Vec<T>) -> T {
    mk_nary(ops, false)
}

fn mk_x(a: T) -> T {
    match a {
        T::True | T::False => a,
        a => T::X(Rc::new(a)),
    }
}

fn mk_f(a: T) -> T {
    match a {
        T::True | T::False | T::F(_) => a,
        T::U(_, b) => mk_f((*b).clone()),
        a => T::F(Rc::new(a)),
    }
}

fn mk_g(a: T) -> T {
    match a {
        T::True | T::False | T::G(_) => a,
        T::R(_, b) => mk_g((*b).clone()),
        a => T::G(Rc::new(a)),
    }
}

fn mk_u(a: T, b: T) -> T {
    match (a, b) {
        (_, b @ (T::True | T::False)) | (T::False, b) => b,
        (T::True, b) => mk_f(b),
        (a, b) if a == b => b,
        (a, b) => T::U(Rc::new(a), Rc::new(b)),
    }
}

fn mk_r(a: T, b: T) -> T {
    match (a, b) {
        (_, b @ (T::True | T::False)) | (T::True, b) => b,
        (T::False, b) => mk_g(b),
        (a, b) if a == b => b,
        (a, b) => T::R(Rc::new(a), Rc::new(b)),
    }
}

/// The state formula of `f` (negated when `neg`), in negation normal form.
fn convert(f: &Formula, neg: bool, aps: &BTreeMap<String, u32>) -> T {
    use Formula as L;
    let c = |g: &Formula, n: bool| convert(g, n, aps);
    let bin = |a: &Formula, b: &Formula, n: bool| (c(a, n), c(b, n));
    match f {
        L::True | L::False => match matches!(f, L::True) != neg {
            true => T::True,
            false => T::False,
        },
        L::Atom(a) => T::Lit(aps.get(a).copied().unwrap_or(0), !neg),
        L::Not(a) => c(a, !neg),
        L::And(a, b) | L::Or(a, b) => {
            let (x, y) = bin(a, b, neg);
            if matches!(f, L::And(..)) != neg {
                mk_and(vec![x, y])
            } else {
                mk_or(vec![x, y])
            }
        }
        L::Implies(a, b) if neg => mk_and(vec![c(a, false), c(b, true)]),
        L::Implies(a, b) => mk_or(vec![c(a, true), c(b, false)]),
        L::Equiv(a, b) => {
            let (pa, na, pb, nb) = (c(a, false), c(a, true), c(b, false), c(b, true));
            let (l, r) = if neg { ((pa.clone(), nb.clone()), (na, pb)) } else { ((pa, pb), (na, nb)) };
            mk_or(vec![mk_and(vec![l.0, l.1]), mk_and(vec![r.0, r.1])])
        }
        L::Next(a) => mk_x(c(a, neg)),
        L::Finally(a) | L::Globally(a) => match matches!(f, L::Finally(_)) != neg {
            true => mk_f(c(a, neg)),
            false => mk_g(c(a, neg)),
        },
        L::Until(a, b) | L::Release(a, b) => {
            let (x, y) = bin(a, b, neg);
            match matches!(f, L::Until(..)) != neg {
                true => mk_u(x, y),
                false => mk_r(x, y),
            }
        }
        // a W b = b R (a | b), a M b = b U (a & b); negations dually.
        L::WeakUntil(a, b) | L::StrongRelease(a, b) => {
            let (x, y) = bin(a, b, neg);
            let weak = matches!(f, L::WeakUntil(..)) != neg;
            match weak {
                true => mk_r(y.clone(), mk_or(vec![x, y])),
                false => mk_u(y.clone(), mk_and(vec![x, y])),
            }
        }
    }
}

/// One disjunct of an expansion: the letter read now, the conjunction of
/// obligations from the next letter on, and the promises made.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Term {
    cube: Cube,
    next: Vec<T>,
    promises: u64,
}

impl Term {
    fn letter(cube: Cube) -> Term {
        Term { cube, next: Vec::new(), promises: 0 }
    }

    fn later(next: T, promises: u64) -> Term {
        Term { cube: Cube::TRUE, next: vec![next], promises }
    }

    /// Whether `self` makes `other` redundant in a disjunction.
    fn dominates(&self, other: &Term) -> bool {
        other.cube.implies(&self.cube) && self.promises & !other.promises == 0 && self.next.iter().all(|n| other.next.contains(n))
    }
}

/// Drops the terms dominated by another one (ties keep the first).
fn undominated(mut terms: Vec<Term>) -> Vec<Term> {
    terms.sort();
    terms.dedup();
    let mut keep = vec![true; terms.len()];
    for i in 0..terms.len() {
        if (0..terms.len()).any(|j| j != i && keep[j] && terms[j].dominates(&terms[i])) {
            keep[i] = false;
        }
    }
    terms.into_iter().zip(keep).filter_map(|(t, k)| k.then_some(t)).collect()
}

/// The translation of one formula: promises, states and edges so far.
struct Tableau {
    promises: BTreeMap<T, usize>,
    labels: Labels,
    unions: bool,
}

impl Tableau {
    fn promise(&mut self, b: &T) -> Result<u64, TranslateError> {
        let n = self.promises.len();
        let k = *self.promises.entry(b.clone()).or_insert(n);
        if k >= 64 {
            return Err(TranslateError::TooManyAcceptanceSets(k + 1));
        }
        Ok(1u64 << k)
    }

    /// The terms of `x & y` for term lists `xs`, `ys`.
    fn product(xs: &[Term], ys: &[Term]) -> Result<Vec<Term>, TranslateError> {
        let mut out = Vec::new();
        for x in xs {
            for y in ys {
                if let Some(cube) = x.cube.and(&y.cube) {
                    let mut next = x.next.clone();
                    next.extend(y.next.iter().cloned());
                    next.sort();
                    next.dedup();
                    out.push(Term { cube, next, promises: x.promises | y.promises });
                }
            }
            if out.len() > MAX_TERMS {
                return Err(TranslateError::TooManyStates(MAX_TERMS));
            }
        }
        Ok(undominated(out))
    }

    /// The expansion of `f` into terms.
    fn expand(&mut self, f: &T) -> Result<Vec<Term>, TranslateError> {
        let rc = |a: &Rc<T>| -> T { (**a).clone() };
        let terms = match f {
            T::True => vec![Term::letter(Cube::TRUE)],
            T::False => Vec::new(),
            T::Lit(i, true) => vec![Term::letter(Cube { pos: 1 << i, neg: 0 })],
            T::Lit(i, false) => vec![Term::letter(Cube { pos: 0, neg: 1 << i })],
            T::And(xs) => {
                let mut acc = vec![Term::letter(Cube::TRUE)];
                for x in xs {
                    acc = Tableau::product(&acc, &self.expand(x)?)?;
                }
                acc
            }
            T::Or(xs) => {
                let mut acc = Vec::new();
                for x in xs {
                    acc.extend(self.expand(x)?);
                }
                acc
            }
            T::X(a) => vec![Term::later(rc(a), 0)],
            T::F(b) => {
                let mut acc = self.expand(b)?;
                acc.push(Term::later(f.clone(), self.promise(b)?));
                acc
            }
            T::G(b) => Tableau::product(&self.expand(b)?, &[Term::later(f.clone(), 0)])?,
            T::U(a, b) => {
                let mut acc = self.expand(b)?;
                let wait = Term::later(f.clone(), self.promise(b)?);
                acc.extend(Tableau::product(&self.expand(a)?, &[wait])?);
                acc
            }
            T::R(a, b) => {
                let eb = self.expand(b)?;
                let mut acc = Tableau::product(&self.expand(a)?, &eb)?;
                acc.extend(Tableau::product(&eb, &[Term::later(f.clone(), 0)])?);
                acc
            }
        };
        Ok(undominated(terms))
    }

    /// The outgoing edges of a state with expansion `terms`, as
    /// `(label, promises, target formula)`.
    fn edges(&self, terms: &[Term]) -> Vec<(Cube, u64, T)> {
        let read = terms.iter().fold(0u64, |m, t| m | t.cube.pos | t.cube.neg);
        let labels: Vec<Cube> = if self.labels == Labels::Valuations && read.count_ones() <= MAX_EXPROP {
            valuations(read)
        } else {
            let mut cs: Vec<Cube> = terms.iter().map(|t| t.cube).collect();
            cs.sort();
            cs.dedup();
            cs
        };
        let mut grouped: BTreeMap<(u64, T), Vec<Cube>> = BTreeMap::new();
        for c in labels {
            let applicable: Vec<&Term> = terms.iter().filter(|t| c.implies(&t.cube)).collect();
            let mut sets: Vec<u64> = applicable.iter().map(|t| t.promises).collect();
            sets.sort();
            sets.dedup();
            if self.unions {
                sets = union_closure(sets);
            }
            for p in sets {
                let targets = applicable.iter().filter(|t| t.promises & !p == 0).map(|t| mk_and(t.next.clone())).collect();
                grouped.entry((p, mk_or(targets))).or_default().push(c);
            }
        }
        grouped.into_iter().flat_map(|((p, t), cs)| compact(cs).into_iter().map(move |c| (c, p, t.clone()))).collect()
    }
}

/// The sets closed under union (at most [`MAX_UNIONS`] of them; beyond that
/// only the union of all is added).
fn union_closure(mut sets: Vec<u64>) -> Vec<u64> {
    let mut i = 0;
    while i < sets.len() && sets.len() <= MAX_UNIONS {
        for j in 0..i {
            let u = sets[i] | sets[j];
            if !sets.contains(&u) {
                sets.push(u);
            }
        }
        i += 1;
    }
    if sets.len() > MAX_UNIONS {
        sets.truncate(MAX_UNIONS);
        sets.push(sets.iter().fold(0, |m, s| m | s));
    }
    sets.sort();
    sets.dedup();
    sets
}

/// Cubes with the same union as `cubes`, merging pairs that differ in the
/// polarity of one proposition until none do (`a&b | a&!b = a`).
pub(crate) fn compact(cubes: Vec<Cube>) -> Vec<Cube> {
    let mut cur: std::collections::BTreeSet<Cube> = cubes.into_iter().collect();
    loop {
        let mut merged = std::collections::BTreeSet::new();
        let mut used = std::collections::BTreeSet::new();
        for c in &cur {
            let fixed = c.pos | c.neg;
            for bit in (0..64).map(|i| 1u64 << i).filter(|b| fixed & b != 0) {
                let flipped = Cube { pos: c.pos ^ bit, neg: c.neg ^ bit };
                if cur.contains(&flipped) {
                    merged.insert(Cube { pos: c.pos & !bit, neg: c.neg & !bit });
                    used.insert(*c);
                }
            }
        }
        if merged.is_empty() {
            return cur.into_iter().collect();
        }
        cur.retain(|c| !used.contains(c));
        cur.extend(merged);
    }
}

/// Every full assignment of the propositions in the bit set `read`, as cubes.
fn valuations(read: u64) -> Vec<Cube> {
    let bits: Vec<u64> = (0..64).map(|i| 1u64 << i).filter(|b| read & b != 0).collect();
    (0..1u64 << bits.len())
        .map(|m| {
            let pos = bits.iter().enumerate().filter(|(j, _)| m >> j & 1 == 1).fold(0, |acc, (_, b)| acc | b);
            Cube { pos, neg: read & !pos }
        })
        .collect()
}

/// Translates `f` over the propositions `aps` (completed with the atoms of
/// `f`, sorted) by the formula tableau (see the module comment); with
/// `unions`, a label also gets an edge for every union of the promise sets
/// of its terms.
pub fn translate_tableau(f: &Formula, aps: &[String], labels: Labels, unions: bool) -> Result<Tgba, TranslateError> {
    let mut all: Vec<String> = aps.to_vec();
    all.extend(atoms(f));
    all.sort();
    all.dedup();
    if all.len() > 64 {
        return Err(TranslateError::TooManyPropositions(all.len()));
    }
    let index: BTreeMap<String, u32> = all.iter().enumerate().map(|(i, s)| (s.clone(), i as u32)).collect();
    let root = convert(f, false, &index);
    let mut tab = Tableau { promises: BTreeMap::new(), labels, unions };
    let mut ids: BTreeMap<T, usize> = BTreeMap::new();
    ids.insert(root.clone(), 0);
    let mut queue = VecDeque::from([root]);
    let mut raw: Vec<Vec<(Cube, u64, usize)>> = Vec::new();
    while let Some(s) = queue.pop_front() {
        let terms = tab.expand(&s)?;
        let mut out = Vec::new();
        for (label, promises, target) in tab.edges(&terms) {
            if target == T::False {
                continue;
            }
            let n = ids.len();
            let id = *ids.entry(target.clone()).or_insert(n);
            if id == n {
                if n >= MAX_STATES {
                    return Err(TranslateError::TooManyStates(MAX_STATES));
                }
                queue.push_back(target);
            }
            out.push((label, promises, id));
        }
        raw.push(out);
    }
    let num_acc = tab.promises.len();
    let all_acc = if num_acc >= 64 { u64::MAX } else { (1u64 << num_acc) - 1 };
    let edges = raw.into_iter().map(|es| es.into_iter().map(|(label, p, dst)| Edge { dst, label, acc: all_acc & !p }).collect()).collect();
    Ok(Tgba { aps: all, initial: 0, num_acc, edges })
}
