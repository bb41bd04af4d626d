//! Counterexample lassos: extraction from an accepting SCC of the product.
//!
//! The prefix is a shortest path (breadth-first, over the generated part of
//! the product) from the initial state to a state of the SCC; the cycle
//! starts and ends there and is a chain of breadth-first searches inside the
//! SCC, each to the nearest edge carrying a mark not yet visited, closed by a
//! last search back to the start (as in Spot's `couvreur99` counterexample
//! computation). The cycle therefore visits every acceptance set, automaton
//! and fairness sets alike. Each search is linear in the SCC's edges.
//!
//! A lasso is only trusted after `check::replay` has re-checked it.

use crate::check::product::{Marks, Product, ProductEdge};
use crate::skeleton::{GlobalState, Step};
use std::collections::{BTreeSet, HashMap, VecDeque};

/// A product state of a lasso: the composition state and the automaton state.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LassoState {
    pub comp: GlobalState,
    pub aut: usize,
}

/// A lasso: each entry is a state and the step taken from it. The last
/// prefix step leads to `cycle[0]`'s state, the last cycle step back to it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Lasso {
    pub prefix: Vec<(LassoState, Step)>,
    pub cycle: Vec<(LassoState, Step)>,
}

/// The lasso through the accepting SCC `scc` (state ids of `product`), or
/// `None` if the SCC does not carry every mark (an internal error).
pub fn extract(product: &Product<'_, '_>, scc: &[u32]) -> Option<Lasso> {
    let in_scc: BTreeSet<u32> = scc.iter().copied().collect();
    // State 0 is the initial state: it is generated first.
    if product.num_states() == 0 {
        return None;
    }
    let init = 0u32;
    let mut prefix_edges = Vec::new();
    let start = if in_scc.contains(&init) {
        init
    } else {
        prefix_edges = bfs(product, init, |_| true, |e| in_scc.contains(&e.dst))?;
        prefix_edges.last()?.1.dst
    };

    let mut remaining: Marks = product.all_marks();
    let mut cycle_edges: Vec<(u32, ProductEdge)> = Vec::new();
    let mut cur = start;
    while remaining != 0 {
        let want = remaining;
        let path = bfs(product, cur, |s| in_scc.contains(&s), |e| e.marks & want != 0 && in_scc.contains(&e.dst))?;
        for (_, e) in &path {
            remaining &= !e.marks;
        }
        cur = path.last()?.1.dst;
        cycle_edges.extend(path);
    }
    if cur != start || cycle_edges.is_empty() {
        let path = bfs(product, cur, |s| in_scc.contains(&s), |e| e.dst == start)?;
        cycle_edges.extend(path);
    }
    let view = |edges: Vec<(u32, ProductEdge)>| -> Vec<(LassoState, Step)> {
        edges.into_iter().map(|(s, e)| (LassoState { comp: product.comp_state(s), aut: product.aut_state(s) }, e.step)).collect()
    };
    Some(Lasso { prefix: view(prefix_edges), cycle: view(cycle_edges) })
}

/// A shortest path from `from` whose last edge satisfies `goal`, expanding
/// only generated states that satisfy `allowed`. Each entry is a state and
/// the edge taken from it.
fn bfs(
    product: &Product<'_, '_>,
    from: u32,
    allowed: impl Fn(u32) -> bool,
    goal: impl Fn(&ProductEdge) -> bool,
) -> Option<Vec<(u32, ProductEdge)>> {
    let mut parent: HashMap<u32, (u32, ProductEdge)> = HashMap::new();
    let mut seen: BTreeSet<u32> = BTreeSet::from([from]);
    let mut queue = VecDeque::from([from]);
    while let Some(u) = queue.pop_front() {
        for e in product.known_successors(u) {
            if goal(&e) {
                let mut path = vec![(u, e)];
                let mut v = u;
                while v != from {
                    let (p, pe) = parent.remove(&v)?;
                    path.push((p, pe));
                    v = p;
                }
                path.reverse();
                return Some(path);
            }
            if allowed(e.dst) && seen.insert(e.dst) {
                parent.insert(e.dst, (u, e.clone()));
                queue.push_back(e.dst);
            }
        }
    }
    None
}
