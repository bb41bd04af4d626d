//! Minimal weak deterministic Buchi automata (WDBA) for the formulas whose
//! language one recognises: the obligation properties (boolean combinations
//! of safety and guarantee properties, such as `F a -> (!b U a)`).
//!
//! The construction follows Dax, Eisinger and Klaedtke, "Mechanizing the
//! powerset construction for restricted classes of omega-automata" (ATVA
//! 2007), and Loding, "Efficient minimization of deterministic weak
//! omega-automata" (IPL 79, 2001):
//!
//! 1. the subset construction over the valuations of the propositions gives a
//!    complete deterministic automaton (the empty subset is its sink);
//! 2. each SCC of it with a cycle is called accepting when the TGBA accepts
//!    `u w^omega` for a word `u` to one of its states and a cycle `w` there
//!    (for an obligation language all cycles of an SCC agree);
//! 3. each SCC gets a colour, even when accepting and odd otherwise, never
//!    above the colours of the SCCs it reaches, and as high as that allows;
//! 4. the automaton is minimized as a finite automaton whose final states
//!    are the even ones (Moore's partition refinement), and the SCCs of the
//!    quotient take the parity of their states.
//!
//! The result is **never trusted**: [`minimized`] returns it only when two
//! emptiness checks prove it recognises the language of the formula, its
//! product with an automaton of the negation and the product of its
//! complement (the same deterministic automaton with every other edge
//! inside an SCC accepting) with the automaton of the formula. For a formula that is not an
//! obligation, or when the subset construction grows past [`MAX_STATES`],
//! there is no result. This module sees automata; the formula's negation is
//! given to it as an automaton.

use crate::automata::accepts::accepts_lasso;
use crate::automata::merge::product_empty;
use crate::automata::reduce::prune_sccs;
use crate::automata::scc::tarjan;
use crate::automata::tgba::{Cube, Edge, Tgba, Valuation};
use std::collections::BTreeMap;

/// Most propositions: the construction reads every valuation (`2^k` letters).
pub const MAX_ATOMS: usize = 8;

/// Most states of the subset construction before it gives up.
pub const MAX_STATES: usize = 256;

/// A complete deterministic automaton over valuations: `next[s][v]` is the
/// successor of state `s` on valuation `v`; state 0 is initial.
struct Dfa {
    next: Vec<Vec<usize>>,
}

/// The subset construction of `a` over all valuations of its propositions
/// (acceptance marks ignored), with the subsets of its states; `None` past
/// [`MAX_STATES`] states.
fn subsets(a: &Tgba) -> Option<(Dfa, Vec<Vec<usize>>)> {
    let letters = 1u64 << a.aps.len();
    let mut ids: BTreeMap<Vec<usize>, usize> = BTreeMap::from([(vec![a.initial], 0)]);
    let mut sets = vec![vec![a.initial]];
    let mut next = Vec::new();
    while next.len() < sets.len() {
        let mut row = Vec::with_capacity(letters as usize);
        for v in 0..letters {
            let from = &sets[next.len()];
            let mut to: Vec<usize> = from.iter().flat_map(|&q| a.edges[q].iter().filter(|e| e.label.matches(v)).map(|e| e.dst)).collect();
            to.sort_unstable();
            to.dedup();
            let id = match ids.get(&to) {
                Some(&id) => id,
                None => {
                    if sets.len() >= MAX_STATES {
                        return None;
                    }
                    ids.insert(to.clone(), sets.len());
                    sets.push(to);
                    sets.len() - 1
                }
            };
            row.push(id);
        }
        next.push(row);
    }
    Some((Dfa { next }, sets))
}

/// A cycle through `s` inside its SCC (`comp`), as the valuations read, or
/// `None` when the SCC has no cycle.
fn cycle_through(d: &Dfa, comp: &[usize], s: usize) -> Option<Vec<Valuation>> {
    let mut parent: BTreeMap<usize, (usize, Valuation)> = BTreeMap::new();
    let mut queue = std::collections::VecDeque::from([s]);
    while let Some(x) = queue.pop_front() {
        for (v, &y) in d.next[x].iter().enumerate() {
            if comp[y] != comp[s] {
                continue;
            }
            if y == s {
                let mut word = vec![v as Valuation];
                let mut at = x;
                while at != s {
                    let (p, letter) = parent[&at];
                    word.push(letter);
                    at = p;
                }
                word.reverse();
                return Some(word);
            }
            if let std::collections::btree_map::Entry::Vacant(e) = parent.entry(y) {
                e.insert((x, v as Valuation));
                queue.push_back(y);
            }
        }
    }
    None
}

/// Per SCC of `d`: `None` without a cycle, else whether it is accepting
/// (some state of the subset accepts the SCC's cycle repeated).
fn scc_acceptance(a: &Tgba, d: &Dfa, sets: &[Vec<usize>], comp: &[usize]) -> Vec<Option<bool>> {
    let k = comp.iter().max().map_or(0, |m| m + 1);
    let mut out = vec![None; k];
    let mut done = vec![false; k];
    // `a` from another initial state, reused for every start.
    let mut from = a.clone();
    for s in 0..d.next.len() {
        if std::mem::replace(&mut done[comp[s]], true) {
            continue;
        }
        out[comp[s]] = cycle_through(d, comp, s).map(|w| {
            sets[s].iter().any(|&q| {
                from.initial = q;
                accepts_lasso(&from, &[], &w)
            })
        });
    }
    out
}

/// Loding's colours, per SCC (indices are in reverse topological order, so
/// an SCC's successors come first): the largest number of the SCC's parity
/// (even when accepting) at most every colour it reaches; an SCC without a
/// cycle takes the least colour it reaches.
fn colours(d: &Dfa, comp: &[usize], acc: &[Option<bool>]) -> Vec<usize> {
    let k = acc.len();
    let top = 2 * k + 2;
    let mut reach = vec![top; k];
    let mut colour = vec![top; k];
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); k];
    for (s, &c) in comp.iter().enumerate() {
        members[c].push(s);
    }
    for c in 0..k {
        for &s in &members[c] {
            for &t in &d.next[s] {
                if comp[t] != c {
                    reach[c] = reach[c].min(colour[comp[t]]);
                }
            }
        }
        let m = reach[c];
        colour[c] = match acc[c] {
            None => m,
            Some(true) => m - m % 2,
            Some(false) if m % 2 == 1 => m,
            Some(false) => m.saturating_sub(1),
        };
    }
    colour
}

/// Moore's partition refinement of `d` from the partition `class`: the
/// coarsest refinement in which equal classes have equal successor classes
/// on every letter. Classes are numbered by their first state.
fn refine(d: &Dfa, mut class: Vec<usize>) -> Vec<usize> {
    let mut count = 0;
    loop {
        let mut ids: BTreeMap<(usize, Vec<usize>), usize> = BTreeMap::new();
        let next: Vec<usize> = (0..d.next.len())
            .map(|s| {
                let sig = (class[s], d.next[s].iter().map(|&t| class[t]).collect());
                let fresh = ids.len();
                *ids.entry(sig).or_insert(fresh)
            })
            .collect();
        if ids.len() == count {
            return next;
        }
        count = ids.len();
        class = next;
    }
}

/// The quotient of `d` by `class`: per class its successor classes (from
/// its first state), their SCCs and its parity (`even` of that state).
struct Quotient {
    succ: Vec<Vec<usize>>,
    comp: Vec<usize>,
    even: Vec<bool>,
    initial: usize,
}

impl Quotient {
    fn new(d: &Dfa, class: &[usize], even: &[bool]) -> Quotient {
        let m = class.iter().max().map_or(0, |x| x + 1);
        let mut rep = vec![usize::MAX; m];
        for (s, &c) in class.iter().enumerate() {
            if rep[c] == usize::MAX {
                rep[c] = s;
            }
        }
        let succ: Vec<Vec<usize>> = rep.iter().map(|&r| d.next[r].iter().map(|&t| class[t]).collect()).collect();
        let comp = tarjan(&succ);
        Quotient { succ, comp, even: rep.iter().map(|&r| even[r]).collect(), initial: class[0] }
    }

    /// The quotient as a complete deterministic TGBA over the propositions
    /// of `a` with one acceptance set, marking each edge inside an SCC whose
    /// source is even or, for the `complement`, odd. Every edge inside an
    /// SCC is marked in exactly one of the two, and a run (there is one per
    /// word) ends up taking such edges only, so every word is accepted by
    /// one of the two at least, whatever the colours are: then the
    /// formula's words that the complement rejects are words of the
    /// automaton, which is what the second check of [`minimized`] needs.
    /// (With Loding's colours the SCCs are uniform and the two are
    /// complements.) Labels are one cube per valuation, or with `compact`
    /// merged into fewer.
    fn tgba(&self, a: &Tgba, complement: bool, compact: bool) -> Tgba {
        let mask = if a.aps.len() >= 64 { u64::MAX } else { (1u64 << a.aps.len()) - 1 };
        let edges = (0..self.succ.len())
            .map(|c| {
                let mut by_dst: BTreeMap<usize, Vec<Cube>> = BTreeMap::new();
                for (v, &t) in self.succ[c].iter().enumerate() {
                    by_dst.entry(t).or_default().push(Cube { pos: v as u64, neg: mask & !(v as u64) });
                }
                let marked = |t: usize| self.comp[t] == self.comp[c] && self.even[c] != complement;
                by_dst
                    .into_iter()
                    .flat_map(|(t, cubes)| {
                        let acc = u64::from(marked(t));
                        let cubes = if compact { crate::automata::tableau::compact(cubes) } else { cubes };
                        cubes.into_iter().map(move |label| Edge { dst: t, label, acc })
                    })
                    .collect()
            })
            .collect();
        Tgba { aps: a.aps.clone(), initial: self.initial, num_acc: 1, edges }
    }
}

/// The minimal WDBA of the language of `a`, as a TGBA with at most one
/// acceptance set, when it exists and is proven equal to that language:
/// `neg` must recognise the complement of the language of `a` (the
/// automaton of the negated formula). `None` when `a` has more than
/// [`MAX_ATOMS`] propositions, the subset construction is too large, or
/// the proof fails (the language is not an obligation).
pub fn minimized(a: &Tgba, neg: &Tgba) -> Option<Tgba> {
    minimized_with(a, neg, Some)
}

/// [`minimized`], but the candidate automaton goes through `pick` before
/// the proof, which costs the most (a product with `a`): when `pick` turns
/// it down (a caller that only wants a smaller automaton), nothing is
/// proven and the answer is `None`; otherwise `pick`'s value once proven.
pub fn minimized_with<T>(a: &Tgba, neg: &Tgba, pick: impl FnOnce(Tgba) -> Option<T>) -> Option<T> {
    if a.aps.len() > MAX_ATOMS || a.num_states() == 0 || a.aps != neg.aps {
        return None;
    }
    let (d, sets) = subsets(a)?;
    let comp = tarjan(&d.next);
    let acc = scc_acceptance(a, &d, &sets, &comp);
    let colour = colours(&d, &comp, &acc);
    let even: Vec<bool> = comp.iter().map(|&c| colour[c].is_multiple_of(2)).collect();
    let class = refine(&d, even.iter().map(|&e| usize::from(e)).collect());
    let q = Quotient::new(&d, &class, &even);
    let picked = pick(simplify_acceptance(prune_sccs(&q.tgba(a, false, true))))?;
    let proven = product_empty(&q.tgba(a, false, false), neg) && product_empty(a, &q.tgba(a, true, false));
    proven.then_some(picked)
}

/// `w` without its acceptance set when every cycle meets it (a safety
/// language once the states that accept nothing are gone).
fn simplify_acceptance(w: Tgba) -> Tgba {
    let succ: Vec<Vec<usize>> = w.edges.iter().map(|es| es.iter().map(|e| e.dst).collect()).collect();
    let comp = tarjan(&succ);
    let all_marked = w.edges.iter().enumerate().all(|(s, es)| es.iter().all(|e| comp[e.dst] != comp[s] || e.acc != 0));
    if w.num_acc == 1 && all_marked {
        let edges = w.edges.into_iter().map(|es| es.into_iter().map(|e| Edge { acc: 0, ..e }).collect()).collect();
        Tgba { num_acc: 0, edges, ..w }
    } else {
        w
    }
}
