//! LTL to transition-based generalized Buchi automaton, after
//! P. Gastin and D. Oddoux, "Fast LTL to Buchi Automata Translation",
//! CAV 2001, LNCS 2102, pp. 53-65.
//!
//! The formula is put in negation normal form and hash-consed into an arena of
//! nodes. Every node is a state of a very weak alternating automaton (VWAA)
//! whose transitions are obtained by the expansion laws
//! (`a U b = b | (a & X(a U b))`, `a R b = (a & b) | (b & X(a R b))`); the
//! transitions of a node are kept as a set of terms `(cube, obligations)` in
//! disjunctive normal form, from which the terms implied by another term
//! (weaker cube, fewer obligations) are removed (Gastin & Oddoux, section 4).
//! A state of the generalized Buchi automaton is a set of VWAA states (a
//! conjunction of obligations); its edges are the products of the terms of
//! its members. There is one acceptance set per `U`/`F` node: an edge is in
//! the set of `psi = a U b` when `psi` is not an obligation of the target, or
//! when no occurrence of `psi` took its postponing branch on this edge, or
//! (the semantic rule of the paper) when a non-postponing transition of
//! `psi` is implied by the edge. Edges of a state dominated by another edge
//! (weaker-or-equal cube, subset target, superset acceptance) are dropped on
//! the fly, as in the paper.
//!
//! Size bound: with `n` temporal nodes (`X`-arguments, `U`, `R`, `F`, `G`)
//! the automaton has at most `2^n` states (one per set of obligations) plus
//! the initial one. A hard state limit guards against pathological input.
//!
//! With `merge_targets` ([`translate_with_options`]) terms with equal cube and
//! postponed eventualities share one edge to the disjunction of their
//! obligations, and acceptance is Couvreur's (FM 1999): not postponing.
//!
//! Before translation a few equivalences are applied in the node
//! constructors (`F X f = X F f`, `G X f = X G f`, `G(a & b) = G a & G b`,
//! `X a & X b = X(a & b)`, `f | !f = true` structurally, `X s = s` and
//! `G(a & s) = G a & s` for suspendable `s` such as `G F b`, and
//! `G F (a & e) = G F a & G F e` for eventual `e`), after Babiak, Kretinsky,
//! Rehak and Strejcek, "LTL to Buchi Automata Translation: Fast and More
//! Deterministic", TACAS 2012. This module does not know plans or checking.

use crate::automata::tgba::{Cube, Edge, Tgba};
use crate::ltl::Formula;
use std::collections::{BTreeMap, BTreeSet, VecDeque};

/// Why a formula could not be translated.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TranslateError {
    /// More than 64 distinct atomic propositions.
    TooManyPropositions(usize),
    /// More than 64 `U`/`F` subformulas (acceptance sets).
    TooManyAcceptanceSets(usize),
    /// The automaton would exceed [`MAX_STATES`] states.
    TooManyStates(usize),
}

impl std::fmt::Display for TranslateError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TranslateError::TooManyPropositions(n) => {
                write!(f, "formula has {n} atomic propositions, at most 64 are supported")
            }
            TranslateError::TooManyAcceptanceSets(n) => {
                write!(f, "formula has {n} until/eventually subformulas, at most 64 are supported")
            }
            TranslateError::TooManyStates(n) => {
                write!(f, "automaton exceeds {n} states")
            }
        }
    }
}

impl std::error::Error for TranslateError {}

/// Upper bound on the number of automaton states built before giving up.
pub const MAX_STATES: usize = 100_000;

/// Upper bound on the number of terms in one expansion before giving up.
const MAX_TERMS: usize = 200_000;

/// The sorted set of atom names of `f`.
pub fn atoms(f: &Formula) -> Vec<String> {
    fn walk(f: &Formula, out: &mut BTreeSet<String>) {
        match f {
            Formula::True | Formula::False => {}
            Formula::Atom(a) => {
                out.insert(a.clone());
            }
            Formula::Not(a) | Formula::Next(a) | Formula::Finally(a) | Formula::Globally(a) => walk(a, out),
            Formula::And(a, b)
            | Formula::Or(a, b)
            | Formula::Implies(a, b)
            | Formula::Equiv(a, b)
            | Formula::Until(a, b)
            | Formula::Release(a, b)
            | Formula::WeakUntil(a, b)
            | Formula::StrongRelease(a, b) => {
                walk(a, out);
                walk(b, out);
            }
        }
    }
    let mut set = BTreeSet::new();
    walk(f, &mut set);
    set.into_iter().collect()
}

/// Translates `f` over the propositions `atoms(f)`.
pub fn translate(f: &Formula) -> Result<Tgba, TranslateError> {
    translate_with_aps(f, &atoms(f))
}

/// Translates `f` over the given propositions, which must contain every atom
/// of `f` (missing atoms are added); the result's `aps` is sorted.
pub fn translate_with_aps(f: &Formula, aps: &[String]) -> Result<Tgba, TranslateError> {
    translate_with_options(f, aps, false)
}

/// Like [`translate_with_aps`]; with `merge_targets`, terms with the same
/// cube and the same postponed eventualities are merged into one edge whose
/// target is the disjunction of their obligations, and an edge is accepting
/// for `psi` exactly when it does not postpone `psi` (the acceptance of
/// J.-M. Couvreur, "On-the-fly verification of linear temporal logic",
/// FM 1999). This is often more deterministic, sometimes larger.
pub fn translate_with_options(f: &Formula, aps: &[String], merge_targets: bool) -> Result<Tgba, TranslateError> {
    let mut set: BTreeSet<String> = aps.iter().cloned().collect();
    set.extend(atoms(f));
    let aps: Vec<String> = set.into_iter().collect();
    if aps.len() > 64 {
        return Err(TranslateError::TooManyPropositions(aps.len()));
    }
    let mut arena = Arena::new(&aps);
    let root = arena.convert(f, false);
    let mut b = Builder::new(arena);
    b.merge = merge_targets;
    b.build(root, aps)
}

/// A node of the hash-consed negation normal form.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Node {
    True,
    False,
    /// Proposition index and polarity (`true` = positive).
    Lit(u32, bool),
    And(Vec<usize>),
    Or(Vec<usize>),
    Next(usize),
    Until(usize, usize),
    Release(usize, usize),
    Fin(usize),
    Glob(usize),
}

const TRUE: usize = 0;
const FALSE: usize = 1;

struct Arena {
    nodes: Vec<Node>,
    index: BTreeMap<Node, usize>,
    ap_index: BTreeMap<String, u32>,
}

impl Arena {
    fn new(aps: &[String]) -> Arena {
        let mut a = Arena {
            nodes: Vec::new(),
            index: BTreeMap::new(),
            ap_index: aps.iter().enumerate().map(|(i, s)| (s.clone(), i as u32)).collect(),
        };
        a.intern(Node::True);
        a.intern(Node::False);
        a
    }

    fn intern(&mut self, n: Node) -> usize {
        if let Some(&id) = self.index.get(&n) {
            return id;
        }
        let id = self.nodes.len();
        self.nodes.push(n.clone());
        self.index.insert(n, id);
        id
    }

    fn node(&self, id: usize) -> &Node {
        &self.nodes[id]
    }

    /// Negation normal form of `f` (negated when `neg`).
    fn convert(&mut self, f: &Formula, neg: bool) -> usize {
        match f {
            Formula::True | Formula::False => {
                if matches!(f, Formula::True) != neg {
                    TRUE
                } else {
                    FALSE
                }
            }
            Formula::Atom(a) => {
                let i = self.ap_index.get(a).copied().unwrap_or(0);
                self.intern(Node::Lit(i, !neg))
            }
            Formula::Not(a) => self.convert(a, !neg),
            Formula::And(a, b) | Formula::Or(a, b) => {
                let x = self.convert(a, neg);
                let y = self.convert(b, neg);
                if matches!(f, Formula::And(..)) != neg {
                    self.mk_and(vec![x, y])
                } else {
                    self.mk_or(vec![x, y])
                }
            }
            Formula::Implies(a, b) => self.convert_implies(a, b, neg),
            Formula::Equiv(a, b) => self.convert_equiv(a, b, neg),
            Formula::Next(a) => {
                let x = self.convert(a, neg);
                self.mk_next(x)
            }
            Formula::Finally(a) | Formula::Globally(a) => {
                let x = self.convert(a, neg);
                if matches!(f, Formula::Finally(_)) != neg {
                    self.mk_fin(x)
                } else {
                    self.mk_glob(x)
                }
            }
            Formula::Until(a, b) | Formula::Release(a, b) => {
                let x = self.convert(a, neg);
                let y = self.convert(b, neg);
                if matches!(f, Formula::Until(..)) != neg {
                    self.mk_until(x, y)
                } else {
                    self.mk_release(x, y)
                }
            }
            Formula::WeakUntil(a, b) | Formula::StrongRelease(a, b) => self.convert_weak_strong(f, a, b, neg),
        }
    }

    /// Negation normal form of `a -> b` (negated when `neg`).
    fn convert_implies(&mut self, a: &Formula, b: &Formula, neg: bool) -> usize {
        // a -> b = !a | b ; !(a -> b) = a & !b
        let x = self.convert(a, !neg);
        let y = self.convert(b, neg);
        if neg {
            self.mk_and(vec![x, y])
        } else {
            self.mk_or(vec![x, y])
        }
    }

    /// Negation normal form of `a <-> b` (negated when `neg`).
    fn convert_equiv(&mut self, a: &Formula, b: &Formula, neg: bool) -> usize {
        let pa = self.convert(a, false);
        let na = self.convert(a, true);
        let pb = self.convert(b, false);
        let nb = self.convert(b, true);
        let (l, r) = if neg {
            (self.mk_and(vec![pa, nb]), self.mk_and(vec![na, pb]))
        } else {
            (self.mk_and(vec![pa, pb]), self.mk_and(vec![na, nb]))
        };
        self.mk_or(vec![l, r])
    }

    /// Negation normal form of `f`, which is `a W b` or `a M b` (negated
    /// when `neg`).
    fn convert_weak_strong(&mut self, f: &Formula, a: &Formula, b: &Formula, neg: bool) -> usize {
        // a W b = b R (a | b) ; !(a W b) = !b U (!a & !b)
        // a M b = b U (a & b) ; !(a M b) = !b R (!a | !b)
        let x = self.convert(a, neg);
        let y = self.convert(b, neg);
        if matches!(f, Formula::StrongRelease(..)) != neg {
            let both = self.mk_and(vec![x, y]);
            self.mk_until(y, both)
        } else {
            let either = self.mk_or(vec![x, y]);
            self.mk_release(y, either)
        }
    }

    fn mk_and(&mut self, xs: Vec<usize>) -> usize {
        let mut out = Vec::new();
        for x in xs {
            match self.node(x) {
                Node::And(ys) => out.extend(ys.iter().copied()),
                Node::True => {}
                Node::False => return FALSE,
                _ => out.push(x),
            }
        }
        out.sort_unstable();
        out.dedup();
        if self.has_complementary_literals(&out) || self.has_complementary_pair(&out) {
            return FALSE;
        }
        // X a & X b = X(a & b)
        let nexts: Vec<usize> = out.iter().filter_map(|&x| if let Node::Next(y) = self.node(x) { Some(*y) } else { None }).collect();
        if nexts.len() > 1 {
            let inner = self.mk_and(nexts);
            let mut rest: Vec<usize> = out.into_iter().filter(|&x| !matches!(self.node(x), Node::Next(_))).collect();
            rest.push(self.mk_next(inner));
            return self.mk_and(rest);
        }
        match out.len() {
            0 => TRUE,
            1 => out[0],
            _ => self.intern(Node::And(out)),
        }
    }

    fn mk_or(&mut self, xs: Vec<usize>) -> usize {
        let mut out = Vec::new();
        for x in xs {
            match self.node(x) {
                Node::Or(ys) => out.extend(ys.iter().copied()),
                Node::False => {}
                Node::True => return TRUE,
                _ => out.push(x),
            }
        }
        out.sort_unstable();
        out.dedup();
        if self.has_complementary_literals(&out) || self.has_complementary_pair(&out) {
            return TRUE;
        }
        // X a | X b = X(a | b), used only when it collapses to `true`
        let nexts: Vec<usize> = out.iter().filter_map(|&x| if let Node::Next(y) = self.node(x) { Some(*y) } else { None }).collect();
        if nexts.len() > 1 && self.has_complementary_pair(&nexts) {
            let inner = TRUE;
            let mut rest: Vec<usize> = out.into_iter().filter(|&x| !matches!(self.node(x), Node::Next(_))).collect();
            rest.push(self.mk_next(inner));
            return self.mk_or(rest);
        }
        match out.len() {
            0 => FALSE,
            1 => out[0],
            _ => self.intern(Node::Or(out)),
        }
    }

    fn has_complementary_literals(&self, xs: &[usize]) -> bool {
        let mut pos = 0u64;
        let mut neg = 0u64;
        for &x in xs {
            if let Node::Lit(i, p) = self.node(x) {
                if *p {
                    pos |= 1 << i;
                } else {
                    neg |= 1 << i;
                }
            }
        }
        pos & neg != 0
    }

    fn has_complementary_pair(&self, xs: &[usize]) -> bool {
        xs.iter().enumerate().any(|(i, &a)| xs[i + 1..].iter().any(|&b| self.is_negation(a, b, 0)))
    }

    /// Structural check that `b` is the negation normal form of `!a`
    /// (sound, incomplete).
    fn is_negation(&self, a: usize, b: usize, depth: usize) -> bool {
        if depth > 64 {
            return false;
        }
        let d = depth + 1;
        let all_matched = |xs: &[usize], ys: &[usize]| {
            xs.len() == ys.len()
                && xs.iter().all(|&x| ys.iter().any(|&y| self.is_negation(x, y, d)))
                && ys.iter().all(|&y| xs.iter().any(|&x| self.is_negation(x, y, d)))
        };
        match (self.node(a), self.node(b)) {
            (Node::True, Node::False) | (Node::False, Node::True) => true,
            (Node::Lit(i, p), Node::Lit(j, q)) => i == j && p != q,
            (Node::And(xs), Node::Or(ys)) | (Node::Or(xs), Node::And(ys)) => all_matched(xs, ys),
            (Node::Next(x), Node::Next(y)) => self.is_negation(*x, *y, d),
            (Node::Fin(x), Node::Glob(y)) | (Node::Glob(x), Node::Fin(y)) => self.is_negation(*x, *y, d),
            (Node::Until(x1, x2), Node::Release(y1, y2)) | (Node::Release(x1, x2), Node::Until(y1, y2)) => {
                self.is_negation(*x1, *y1, d) && self.is_negation(*x2, *y2, d)
            }
            _ => false,
        }
    }

    /// `f` is suspendable: `f = X f = G f = F f` (Babiak et al. 2012).
    fn suspendable(&self, x: usize) -> bool {
        match self.node(x) {
            Node::Glob(y) => matches!(self.node(*y), Node::Fin(_)),
            Node::Fin(y) => matches!(self.node(*y), Node::Glob(_)),
            Node::And(ys) | Node::Or(ys) => ys.iter().all(|&y| self.suspendable(y)),
            _ => false,
        }
    }

    /// `G F f` implies `G f`: `f` is eventual (`F g`, `X` of eventual, and/or
    /// of eventuals).
    fn eventual(&self, x: usize) -> bool {
        match self.node(x) {
            Node::Fin(_) => true,
            Node::Next(y) => self.eventual(*y),
            Node::And(ys) | Node::Or(ys) => ys.iter().all(|&y| self.eventual(y)),
            _ => self.suspendable(x),
        }
    }

    /// The dual of [`Arena::eventual`]: `F f` implies `F G f` (`G g`, `X` of
    /// universal, and/or of universals), so `F G (a | f) = F G a | F G f`.
    fn universal(&self, x: usize) -> bool {
        match self.node(x) {
            Node::Glob(_) => true,
            Node::Next(y) => self.universal(*y),
            Node::And(ys) | Node::Or(ys) => ys.iter().all(|&y| self.universal(y)),
            _ => self.suspendable(x),
        }
    }

    fn mk_next(&mut self, x: usize) -> usize {
        if x == TRUE || x == FALSE || self.suspendable(x) {
            return x;
        }
        self.intern(Node::Next(x))
    }

    fn mk_until(&mut self, a: usize, b: usize) -> usize {
        if b == TRUE || b == FALSE || a == FALSE || a == b || self.suspendable(b) {
            return b;
        }
        if a == TRUE {
            return self.mk_fin(b);
        }
        self.intern(Node::Until(a, b))
    }

    fn mk_release(&mut self, a: usize, b: usize) -> usize {
        if b == TRUE || b == FALSE || a == TRUE || a == b || self.suspendable(b) {
            return b;
        }
        if a == FALSE {
            return self.mk_glob(b);
        }
        self.intern(Node::Release(a, b))
    }

    fn mk_fin(&mut self, x: usize) -> usize {
        if x == TRUE || x == FALSE || self.suspendable(x) {
            return x;
        }
        match self.node(x).clone() {
            Node::Fin(_) => x,
            Node::Next(y) => {
                let f = self.mk_fin(y);
                self.mk_next(f)
            }
            Node::Or(ys) if ys.iter().any(|&y| self.suspendable(y)) => {
                let (s, rest): (Vec<usize>, Vec<usize>) = ys.iter().partition(|&&y| self.suspendable(y));
                let r = self.mk_or(rest);
                let fr = self.mk_fin(r);
                let mut all = s;
                all.push(fr);
                self.mk_or(all)
            }
            Node::And(ys) if ys.iter().any(|&y| self.suspendable(y)) => {
                let (s, rest): (Vec<usize>, Vec<usize>) = ys.iter().partition(|&&y| self.suspendable(y));
                let r = self.mk_and(rest);
                let fr = self.mk_fin(r);
                let mut all = s;
                all.push(fr);
                self.mk_and(all)
            }
            Node::Glob(y) => {
                // F G (a | u) = F G a | F G u for universal u
                if let Node::Or(zs) = self.node(y).clone() {
                    if zs.iter().any(|&z| self.universal(z)) {
                        let (u, rest): (Vec<usize>, Vec<usize>) = zs.iter().partition(|&&z| self.universal(z));
                        let mut parts = Vec::new();
                        let r = self.mk_or(rest);
                        let gr = self.mk_glob(r);
                        parts.push(self.mk_fin(gr));
                        for z in u {
                            let gz = self.mk_glob(z);
                            parts.push(self.mk_fin(gz));
                        }
                        return self.mk_or(parts);
                    }
                }
                self.intern(Node::Fin(x))
            }
            _ => self.intern(Node::Fin(x)),
        }
    }

    fn mk_glob(&mut self, x: usize) -> usize {
        if x == TRUE || x == FALSE || self.suspendable(x) {
            return x;
        }
        match self.node(x).clone() {
            Node::Glob(_) => x,
            Node::Next(y) => {
                let g = self.mk_glob(y);
                self.mk_next(g)
            }
            Node::And(ys) => {
                // G(a & b) = G a & G b
                let gs: Vec<usize> = ys.iter().map(|&y| self.mk_glob(y)).collect();
                self.mk_and(gs)
            }
            Node::Or(ys) if ys.iter().any(|&y| self.suspendable(y)) => {
                let (s, rest): (Vec<usize>, Vec<usize>) = ys.iter().partition(|&&y| self.suspendable(y));
                let r = self.mk_or(rest);
                let gr = self.mk_glob(r);
                let mut all = s;
                all.push(gr);
                self.mk_or(all)
            }
            Node::Fin(y) => {
                // G F (a & e) = G F a & G F e for eventual e
                if let Node::And(zs) = self.node(y).clone() {
                    if zs.iter().any(|&z| self.eventual(z)) {
                        let (e, rest): (Vec<usize>, Vec<usize>) = zs.iter().partition(|&&z| self.eventual(z));
                        let mut parts = Vec::new();
                        let r = self.mk_and(rest);
                        let fr = self.mk_fin(r);
                        parts.push(self.mk_glob(fr));
                        for z in e {
                            let fz = self.mk_fin(z);
                            parts.push(self.mk_glob(fz));
                        }
                        return self.mk_and(parts);
                    }
                }
                self.intern(Node::Glob(x))
            }
            _ => self.intern(Node::Glob(x)),
        }
    }
}

/// One disjunct of a transition: a cube, the obligations for the next
/// position (sorted node ids, conjunctions flattened) and the `U`/`F` nodes
/// whose postponing branch was taken (acceptance-set bits).
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Term {
    label: Cube,
    dest: Vec<usize>,
    pend: u64,
}

fn is_subset(a: &[usize], b: &[usize]) -> bool {
    // both sorted
    let mut j = 0;
    for &x in a {
        while j < b.len() && b[j] < x {
            j += 1;
        }
        if j == b.len() || b[j] != x {
            return false;
        }
        j += 1;
    }
    true
}

/// `t1` makes `t2` redundant.
fn dominates(t1: &Term, t2: &Term) -> bool {
    t2.label.implies(&t1.label) && t1.pend & !t2.pend == 0 && is_subset(&t1.dest, &t2.dest)
}

/// The edges `cands`, sorted and without repeats, less those dominated by
/// another: a weaker-or-equal cube, a subset target and a superset
/// acceptance.
fn undominated(mut cands: Vec<(Cube, Vec<usize>, u64)>) -> Vec<(Cube, Vec<usize>, u64)> {
    cands.sort();
    cands.dedup();
    let n = cands.len();
    let mut keep = vec![true; n];
    for i in 0..n {
        for j in 0..n {
            if i != j && keep[j] {
                let (li, di, ai) = &cands[i];
                let (lj, dj, aj) = &cands[j];
                if li.implies(lj) && is_subset(dj, di) && ai & !aj == 0 {
                    keep[i] = false;
                    break;
                }
            }
        }
    }
    cands.into_iter().zip(keep).filter_map(|(c, k)| k.then_some(c)).collect()
}

/// Removes duplicate and dominated terms (deterministically).
fn prune(mut terms: Vec<Term>) -> Vec<Term> {
    terms.sort();
    terms.dedup();
    let mut keep = vec![true; terms.len()];
    for i in 0..terms.len() {
        if !keep[i] {
            continue;
        }
        for j in 0..terms.len() {
            if i != j && keep[j] && dominates(&terms[j], &terms[i]) {
                keep[i] = false;
                break;
            }
        }
    }
    terms.into_iter().zip(keep).filter_map(|(t, k)| if k { Some(t) } else { None }).collect()
}

struct Builder {
    arena: Arena,
    delta: BTreeMap<usize, Vec<Term>>,
    /// Acceptance-set index of each `U`/`F` node.
    acc_of: BTreeMap<usize, usize>,
    /// Merge the targets of terms with equal cube and promises.
    merge: bool,
}

impl Builder {
    fn new(arena: Arena) -> Builder {
        Builder { arena, delta: BTreeMap::new(), acc_of: BTreeMap::new(), merge: false }
    }

    fn collect_acc(&mut self, root: usize) {
        let mut seen = BTreeSet::new();
        let mut stack = vec![root];
        while let Some(x) = stack.pop() {
            if !seen.insert(x) {
                continue;
            }
            match self.arena.node(x) {
                Node::True | Node::False | Node::Lit(..) => {}
                Node::And(ys) | Node::Or(ys) => stack.extend(ys.iter().copied()),
                Node::Next(y) | Node::Fin(y) | Node::Glob(y) => stack.push(*y),
                Node::Until(a, b) | Node::Release(a, b) => {
                    stack.push(*a);
                    stack.push(*b);
                }
            }
        }
        for x in seen {
            if matches!(self.arena.node(x), Node::Until(..) | Node::Fin(_)) {
                let k = self.acc_of.len();
                self.acc_of.insert(x, k);
            }
        }
    }

    fn product(&self, a: &[Term], b: &[Term]) -> Result<Vec<Term>, TranslateError> {
        if a.len().saturating_mul(b.len()) > MAX_TERMS {
            return Err(TranslateError::TooManyStates(MAX_STATES));
        }
        let mut out = Vec::with_capacity(a.len() * b.len());
        for x in a {
            for y in b {
                if let Some(label) = x.label.and(&y.label) {
                    let mut dest = x.dest.clone();
                    dest.extend(y.dest.iter().copied());
                    dest.sort_unstable();
                    dest.dedup();
                    if self.contradictory(&dest) {
                        continue;
                    }
                    out.push(Term { label, dest, pend: x.pend | y.pend });
                }
            }
        }
        Ok(prune(out))
    }

    fn contradictory(&self, dest: &[usize]) -> bool {
        dest.contains(&FALSE) || self.arena.has_complementary_literals(dest)
    }

    /// The obligations `x` puts on the next position, conjunctions flattened.
    fn obligation(&self, x: usize) -> Vec<usize> {
        match self.arena.node(x) {
            Node::True => Vec::new(),
            Node::And(ys) => ys.clone(),
            _ => vec![x],
        }
    }

    fn term(&self, label: Cube, dest: Vec<usize>, pend: u64) -> Term {
        Term { label, dest, pend }
    }

    fn delta(&mut self, x: usize) -> Result<Vec<Term>, TranslateError> {
        if let Some(t) = self.delta.get(&x) {
            return Ok(t.clone());
        }
        let node = self.arena.node(x).clone();
        let terms = match node {
            Node::True => vec![self.term(Cube::TRUE, Vec::new(), 0)],
            Node::False => Vec::new(),
            Node::Lit(i, p) => {
                let c = if p { Cube { pos: 1 << i, neg: 0 } } else { Cube { pos: 0, neg: 1 << i } };
                vec![self.term(c, Vec::new(), 0)]
            }
            Node::And(ys) => {
                let mut acc = vec![self.term(Cube::TRUE, Vec::new(), 0)];
                for y in ys {
                    let d = self.delta(y)?;
                    acc = self.product(&acc, &d)?;
                }
                acc
            }
            Node::Or(ys) => {
                let mut acc = Vec::new();
                for y in ys {
                    acc.extend(self.delta(y)?);
                }
                prune(acc)
            }
            Node::Next(y) => vec![self.term(Cube::TRUE, self.obligation(y), 0)],
            Node::Until(a, b) => {
                let bit = 1u64 << self.acc_of.get(&x).copied().unwrap_or(0);
                let mut out = self.delta(b)?;
                let da = self.delta(a)?;
                let stay = vec![self.term(Cube::TRUE, vec![x], bit)];
                out.extend(self.product(&da, &stay)?);
                prune(out)
            }
            Node::Fin(b) => {
                let bit = 1u64 << self.acc_of.get(&x).copied().unwrap_or(0);
                let mut out = self.delta(b)?;
                out.push(self.term(Cube::TRUE, vec![x], bit));
                prune(out)
            }
            Node::Release(a, b) => {
                let da = self.delta(a)?;
                let db = self.delta(b)?;
                let mut out = self.product(&da, &db)?;
                let stay = vec![self.term(Cube::TRUE, vec![x], 0)];
                out.extend(self.product(&db, &stay)?);
                prune(out)
            }
            Node::Glob(b) => {
                let db = self.delta(b)?;
                let stay = vec![self.term(Cube::TRUE, vec![x], 0)];
                self.product(&db, &stay)?
            }
        };
        self.delta.insert(x, terms.clone());
        Ok(terms)
    }

    /// Acceptance bits of a final term (see the module comment).
    fn acceptance(&mut self, t: &Term) -> Result<u64, TranslateError> {
        let mut acc = 0u64;
        let entries: Vec<(usize, usize)> = self.acc_of.iter().map(|(&n, &k)| (n, k)).collect();
        for (node, k) in entries {
            let bit = 1u64 << k;
            if t.dest.binary_search(&node).is_err() || t.pend & bit == 0 {
                acc |= bit;
                continue;
            }
            let d = self.delta(node)?;
            let witnessed =
                d.iter().any(|w| w.dest.binary_search(&node).is_err() && t.label.implies(&w.label) && is_subset(&w.dest, &t.dest));
            if witnessed {
                acc |= bit;
            }
        }
        Ok(acc)
    }

    fn build(mut self, root: usize, aps: Vec<String>) -> Result<Tgba, TranslateError> {
        self.collect_acc(root);
        if self.acc_of.len() > 64 {
            return Err(TranslateError::TooManyAcceptanceSets(self.acc_of.len()));
        }
        let num_acc = self.acc_of.len();
        let all_acc = if num_acc >= 64 { u64::MAX } else { (1u64 << num_acc) - 1 };
        let mut ids: BTreeMap<Vec<usize>, usize> = BTreeMap::new();
        let mut states: Vec<Vec<usize>> = Vec::new();
        let mut edges: Vec<Vec<Edge>> = Vec::new();
        let init = self.obligation(root);
        let init = if root == FALSE { vec![FALSE] } else { init };
        ids.insert(init.clone(), 0);
        states.push(init);
        let mut queue = VecDeque::from([0usize]);
        while let Some(s) = queue.pop_front() {
            let members = states[s].clone();
            let mut terms = vec![self.term(Cube::TRUE, Vec::new(), 0)];
            for m in members {
                let d = self.delta(m)?;
                terms = self.product(&terms, &d)?;
            }
            // Final edges with acceptance, then domination among them.
            let cands = undominated(self.final_edges(terms, all_acc)?);
            let mut out = Vec::new();
            for (label, dest, acc) in cands {
                let dst = match ids.get(&dest) {
                    Some(&d) => d,
                    None => {
                        let d = states.len();
                        if d >= MAX_STATES {
                            return Err(TranslateError::TooManyStates(MAX_STATES));
                        }
                        ids.insert(dest.clone(), d);
                        states.push(dest);
                        queue.push_back(d);
                        d
                    }
                };
                out.push(Edge { dst, label, acc });
            }
            out.sort();
            out.dedup();
            if edges.len() <= s {
                edges.resize(s + 1, Vec::new());
            }
            edges[s] = out;
        }
        edges.resize(states.len(), Vec::new());
        Ok(Tgba { aps, initial: 0, num_acc, edges })
    }

    /// A state's final edges, as (cube, target obligations, acceptance), from
    /// its `terms`: one per term with its acceptance, or with `merge` one per
    /// cube and promises.
    fn final_edges(&mut self, terms: Vec<Term>, all_acc: u64) -> Result<Vec<(Cube, Vec<usize>, u64)>, TranslateError> {
        let mut cands: Vec<(Cube, Vec<usize>, u64)> = Vec::new();
        if self.merge {
            // Terms with the same cube and promises share one target: the
            // disjunction of their obligations (Couvreur's acceptance).
            let mut groups: BTreeMap<(Cube, u64), Vec<Vec<usize>>> = BTreeMap::new();
            for t in terms {
                groups.entry((t.label, t.pend)).or_default().push(t.dest);
            }
            for ((label, pend), dests) in groups {
                let dest = if dests.len() == 1 {
                    dests.into_iter().next().unwrap_or_default()
                } else {
                    let alts: Vec<usize> = dests.into_iter().map(|d| self.arena.mk_and(d)).collect();
                    let or = self.arena.mk_or(alts);
                    self.obligation(or)
                };
                cands.push((label, dest, all_acc & !pend));
            }
        } else {
            for t in terms {
                let acc = self.acceptance(&t)?;
                cands.push((t.label, t.dest, acc));
            }
        }
        Ok(cands)
    }
}
