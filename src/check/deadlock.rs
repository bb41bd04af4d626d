//! Deadlock search over the composition: full breadth-first reachability
//! for a global state in which no group can step (docs/plan-format.md, rule 5:
//! a barrier that can never fill), with a shortest path to it.
//!
//! When the whole reachable space is deadlock-free, the explored graph also
//! gives the starved groups: a group can wait at its barrier forever while
//! the others go on exactly when some reachable cycle keeps it waiting and is
//! weakly fair to the others. Per group g, take the states where g waits and
//! their SCCs (Tarjan 1972, iterative); an SCC with an edge inside it is
//! such a cycle when every group enabled in all of its states has a move
//! inside it (then the run that goes round all its edges forever is fair:
//! the emptiness condition for weak fairness of Emerson and Lei, 1987).
//! Maximal SCCs suffice: a sub-SCC that is fair makes its maximal SCC fair.
//! This finds starvation in bottom SCCs and also in cycles the run may
//! leave (a barrier that is filled on some runs but not on fair others).
//! Time linear in the reachable composition per group.

use crate::limits::{vec_bytes, Budget, Limit};
use crate::skeleton::compose::{PackedStep, StateStore};
use crate::skeleton::{Composition, GlobalState, GroupState, Step};

/// A group that can wait forever at a barrier while the others go on.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Starved {
    pub group: usize,
    /// A shortest path from the initial state into a fair cycle where the
    /// group waits forever; `state` is the state it reaches.
    pub path: Vec<(GlobalState, Step)>,
    pub state: GlobalState,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DeadlockOutcome {
    /// No reachable deadlock; `starved` lists groups that can wait forever
    /// (at most one entry per group, ordered by group).
    Holds { states: usize, transitions: usize, starved: Vec<Starved> },
    /// A shortest path from the initial state to `deadlock`, where no group
    /// can step.
    Violated { path: Vec<(GlobalState, Step)>, deadlock: GlobalState, states: usize, transitions: usize },
    /// A limit of the budget was hit (states, bytes, time).
    Inconclusive { reason: String, states: usize, transitions: usize },
}

/// Breadth-first search of the reachable composition for a deadlock.
pub fn find_deadlock(comp: &Composition<'_>, budget: &Budget) -> DeadlockOutcome {
    let k = comp.num_groups();
    // Breadth-first numbering: the store's ids are the queue order.
    let mut store = StateStore::new(k);
    let _ = store.intern(&comp.packed_initial());
    let mut parent: Vec<Option<(u32, PackedStep)>> = vec![None];
    // Per state: its successors and the group whose step leads there.
    let mut succ: Vec<Vec<(u32, u32)>> = Vec::new();
    let mut transitions = 0usize;
    // Bytes of the successor lists, kept as they are added.
    let mut succ_bytes = 0usize;
    let (mut cur, mut buf) = (Vec::new(), Vec::new());
    let mut u = 0u32;
    while (u as usize) < store.len() {
        cur.clear();
        cur.extend_from_slice(store.get(u));
        if (0..k).all(|g| !comp.code_enabled(g, cur[g])) {
            let states = store.len();
            return DeadlockOutcome::Violated { path: path_to(comp, &store, &parent, u), deadlock: comp.decode(&cur), states, transitions };
        }
        let mut out = Vec::new();
        let mut full: Option<Limit> = None;
        comp.packed_successors(&cur, &mut buf, |step, t| {
            if full.is_some() {
                return;
            }
            transitions += 1;
            let v = match store.find(t) {
                Some(v) => v,
                None if store.len() >= budget.max_states => {
                    full = Some(Limit::States { limit: budget.max_states });
                    return;
                }
                None => match store.intern(t) {
                    Some((v, _)) => {
                        parent.push(Some((u, step)));
                        v
                    }
                    None => {
                        full = Some(Limit::States { limit: store.len() });
                        return;
                    }
                },
            };
            out.push((v, step.group().map_or(u32::MAX, |g| g as u32)));
        });
        let bytes = store.bytes() + vec_bytes(&parent) + vec_bytes(&succ) + succ_bytes;
        if let Some(limit) = full.or_else(|| budget.check(store.len(), bytes).err()) {
            return DeadlockOutcome::Inconclusive {
                reason: format!("{limit}, exploring the composition"),
                states: store.len(),
                transitions,
            };
        }
        succ_bytes += vec_bytes(&out);
        succ.push(out);
        u += 1;
    }
    let mut starved: Vec<Starved> = Vec::new();
    for g in 0..k {
        let waits = |v: u32| matches!(comp.code_state(g, store.get(v)[g]), GroupState::At { waiting: true, .. });
        let fair = |scc: &[u32], inside: &dyn Fn(u32) -> bool| {
            // Which groups move inside the SCC; none: a single state, no cycle.
            let mut moves = vec![false; k];
            for &v in scc {
                for &(w, h) in &succ[v as usize] {
                    if inside(w) {
                        if let Some(m) = moves.get_mut(h as usize) {
                            *m = true;
                        }
                    }
                }
            }
            moves.iter().any(|&m| m)
                && (0..k).filter(|&h| h != g).all(|h| moves[h] || scc.iter().any(|&v| !comp.code_enabled(h, store.get(v)[h])))
        };
        // The fair cycle nearest the start (BFS numbering), for the evidence.
        let best = sccs_within(&succ, &waits)
            .into_iter()
            .filter(|scc| {
                let set: std::collections::HashSet<u32> = scc.iter().copied().collect();
                fair(scc, &|w| set.contains(&w))
            })
            .filter_map(|scc| scc.into_iter().min())
            .min();
        if let Some(v) = best {
            starved.push(Starved { group: g, path: path_to(comp, &store, &parent, v), state: comp.decode(store.get(v)) });
        }
    }
    starved.sort_by_key(|s| s.group);
    DeadlockOutcome::Holds { states: store.len(), transitions, starved }
}

fn path_to(comp: &Composition<'_>, store: &StateStore, parent: &[Option<(u32, PackedStep)>], mut v: u32) -> Vec<(GlobalState, Step)> {
    let mut path = Vec::new();
    while let Some((p, step)) = parent[v as usize] {
        path.push((comp.decode(store.get(p)), comp.unpack_step(step)));
        v = p;
    }
    path.reverse();
    path
}

/// The SCCs of the subgraph of `succ` induced by the vertices `keep`
/// accepts, by an iterative Tarjan search.
fn sccs_within(succ: &[Vec<(u32, u32)>], keep: &dyn Fn(u32) -> bool) -> Vec<Vec<u32>> {
    const NONE: u32 = u32::MAX;
    let n = succ.len();
    let mut num = vec![NONE; n];
    let mut low = vec![0u32; n];
    let mut on_stack = vec![false; n];
    let mut stack: Vec<u32> = Vec::new();
    let mut sccs: Vec<Vec<u32>> = Vec::new();
    let mut count = 0u32;
    for start in 0..n as u32 {
        if num[start as usize] != NONE || !keep(start) {
            continue;
        }
        let mut dfs: Vec<(u32, usize)> = vec![(start, 0)];
        num[start as usize] = count;
        low[start as usize] = count;
        count += 1;
        stack.push(start);
        on_stack[start as usize] = true;
        while let Some(top) = dfs.last_mut() {
            let (v, i) = *top;
            if let Some(&(w, _)) = succ[v as usize].get(i) {
                top.1 += 1;
                if !keep(w) {
                    continue;
                }
                if num[w as usize] == NONE {
                    num[w as usize] = count;
                    low[w as usize] = count;
                    count += 1;
                    stack.push(w);
                    on_stack[w as usize] = true;
                    dfs.push((w, 0));
                } else if on_stack[w as usize] {
                    low[v as usize] = low[v as usize].min(num[w as usize]);
                }
            } else {
                dfs.pop();
                if let Some(&(p, _)) = dfs.last() {
                    low[p as usize] = low[p as usize].min(low[v as usize]);
                }
                if low[v as usize] == num[v as usize] {
                    let mut scc = Vec::new();
                    while let Some(w) = stack.pop() {
                        on_stack[w as usize] = false;
                        scc.push(w);
                        if w == v {
                            break;
                        }
                    }
                    sccs.push(scc);
                }
            }
        }
    }
    sccs
}
