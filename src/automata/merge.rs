//! Reductions that are proven rather than argued: a candidate automaton is
//! kept only when its product with an automaton of the negated formula is
//! empty. [`merge_states`] merges pairs of states (the merged automaton
//! accepts every word the original did, since each run maps onto it) and
//! keeps a merge when that emptiness check shows it accepts nothing more.
//! [`product_empty`] is the check, also used by the WDBA minimization
//! (`wdba`). This module sees automata only.

use crate::automata::reduce::{prune_sccs, reduce, remove_unreachable};
use crate::automata::tgba::{Edge, Tgba};
use std::collections::BTreeMap;

/// Most emptiness checks [`merge_states`] spends on one automaton.
pub const MAX_CHECKS: usize = 200;

/// Largest automaton [`merge_states`] tries to merge states of, in states
/// and in edges: each try reduces the merged automaton. (On the Spot
/// pattern benchmark the largest automaton that merges shrink has 14
/// states and 121 edges, 78 ms of merging; one of 16 states and 625 edges
/// took 0.4 s for nothing.)
pub const MAX_STATES: usize = 16;
pub const MAX_EDGES: usize = 160;

/// Whether the product of `x` and `y` (same propositions) accepts nothing;
/// `false` when their acceptance sets do not fit in one mask.
pub fn product_empty(x: &Tgba, y: &Tgba) -> bool {
    if x.num_acc + y.num_acc > 64 || x.aps != y.aps {
        return false;
    }
    let mut ids: BTreeMap<(usize, usize), usize> = BTreeMap::from([((x.initial, y.initial), 0)]);
    let mut pairs = vec![(x.initial, y.initial)];
    let mut edges: Vec<Vec<Edge>> = Vec::new();
    while edges.len() < pairs.len() {
        let (p, q) = pairs[edges.len()];
        let mut out = Vec::new();
        for e in &x.edges[p] {
            for f in &y.edges[q] {
                let Some(label) = e.label.and(&f.label) else { continue };
                let fresh = pairs.len();
                let dst = *ids.entry((e.dst, f.dst)).or_insert(fresh);
                if dst == fresh {
                    pairs.push((e.dst, f.dst));
                }
                out.push(Edge { dst, label, acc: e.acc | (f.acc << x.num_acc) });
            }
        }
        edges.push(out);
    }
    let p = Tgba { aps: x.aps.clone(), initial: 0, num_acc: x.num_acc + y.num_acc, edges };
    prune_sccs(&p).num_edges() == 0
}

/// `a` with state `gone` merged into state `keep`: edges to `gone` go to
/// `keep`, which also takes the edges of `gone`.
fn merged(a: &Tgba, keep: usize, gone: usize) -> Tgba {
    let map = |s: usize| if s == gone { keep } else { s };
    let mut edges = a.edges.clone();
    let moved = std::mem::take(&mut edges[gone]);
    edges[keep].extend(moved);
    for es in edges.iter_mut() {
        for e in es.iter_mut() {
            e.dst = map(e.dst);
        }
        es.sort();
        es.dedup();
    }
    remove_unreachable(&Tgba { initial: map(a.initial), edges, ..a.clone() })
}

/// `a` with pairs of its states merged, in order (the first pair of the
/// smallest indices first, again from the start after each merge), each
/// merge reduced and kept when it is smaller and its product with `neg`
/// is empty. `neg` must recognise the complement of the language of `a`;
/// the result then recognises the language of `a`. At most [`MAX_CHECKS`]
/// checks; `a` itself when it has more than [`MAX_STATES`] states or
/// [`MAX_EDGES`] edges.
pub fn merge_states(a: &Tgba, neg: &Tgba) -> Tgba {
    if a.num_states() > MAX_STATES || a.num_edges() > MAX_EDGES {
        return a.clone();
    }
    let size = |b: &Tgba| (b.num_states(), b.num_edges(), b.num_acc);
    let mut cur = a.clone();
    let mut checks = 0;
    'restart: loop {
        let n = cur.num_states();
        for i in 0..n {
            for j in i + 1..n {
                if checks >= MAX_CHECKS {
                    return cur;
                }
                let x = reduce(&merged(&cur, i, j));
                if size(&x) < size(&cur) {
                    checks += 1;
                    if product_empty(&x, neg) {
                        cur = x;
                        continue 'restart;
                    }
                }
            }
        }
        return cur;
    }
}
