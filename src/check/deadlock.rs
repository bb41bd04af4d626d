//! Deadlock search over the composition: full breadth-first reachability
//! for a global state in which no group can step (docs/plan-format.md, rule 5:
//! a barrier that can never fill), with a shortest path to it.
//!
//! When the whole reachable space is deadlock-free, the bottom SCCs of the
//! explored graph (Tarjan 1972, iterative) also give the starved groups:
//! a group that waits at its barrier in every state of a reachable bottom
//! SCC is never released once the run enters that SCC, although other groups
//! keep moving. Time and space linear in the reachable composition.

use crate::skeleton::compose::{PackedStep, StateStore};
use crate::skeleton::{Composition, GlobalState, GroupState, Step};

/// A group that can wait forever at a barrier while the others go on.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Starved {
    pub group: usize,
    /// A shortest path from the initial state into the bottom SCC where the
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
    /// More than `max_states` states are reachable.
    Inconclusive { reason: String, states: usize, transitions: usize },
}

/// Breadth-first search of the reachable composition for a deadlock.
pub fn find_deadlock(comp: &Composition<'_>, max_states: usize) -> DeadlockOutcome {
    let k = comp.num_groups();
    // Breadth-first numbering: the store's ids are the queue order.
    let mut store = StateStore::new(k);
    let _ = store.intern(&comp.packed_initial());
    let mut parent: Vec<Option<(u32, PackedStep)>> = vec![None];
    let mut succ: Vec<Vec<u32>> = Vec::new();
    let mut transitions = 0usize;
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
        let mut full = false;
        comp.packed_successors(&cur, &mut buf, |step, t| {
            if full {
                return;
            }
            transitions += 1;
            let v = match store.find(t) {
                Some(v) => v,
                None if store.len() >= max_states => {
                    full = true;
                    return;
                }
                None => match store.intern(t) {
                    Some((v, _)) => {
                        parent.push(Some((u, step)));
                        v
                    }
                    None => {
                        full = true;
                        return;
                    }
                },
            };
            out.push(v);
        });
        if full {
            return DeadlockOutcome::Inconclusive {
                reason: format!("more than {max_states} reachable global states"),
                states: store.len(),
                transitions,
            };
        }
        succ.push(out);
        u += 1;
    }
    let mut starved: Vec<Starved> = Vec::new();
    for scc in bottom_sccs(&succ) {
        for g in 0..k {
            if starved.iter().any(|s| s.group == g) {
                continue;
            }
            let waits = scc.iter().all(|&v| matches!(comp.code_state(g, store.get(v)[g]), GroupState::At { waiting: true, .. }));
            if waits {
                // BFS numbering: the smallest id is the nearest to the start.
                let v = scc.iter().copied().min().unwrap_or(0);
                starved.push(Starved { group: g, path: path_to(comp, &store, &parent, v), state: comp.decode(store.get(v)) });
            }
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

/// The bottom SCCs (no edge leaving them) of the graph `succ`, by an
/// iterative Tarjan search from vertex 0.
fn bottom_sccs(succ: &[Vec<u32>]) -> Vec<Vec<u32>> {
    const NONE: u32 = u32::MAX;
    let n = succ.len();
    let mut num = vec![NONE; n];
    let mut low = vec![0u32; n];
    let mut on_stack = vec![false; n];
    let mut comp_of = vec![NONE; n];
    let mut stack: Vec<u32> = Vec::new();
    let mut sccs: Vec<Vec<u32>> = Vec::new();
    let mut count = 0u32;
    for start in 0..n as u32 {
        if num[start as usize] != NONE {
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
            if let Some(&w) = succ[v as usize].get(i) {
                top.1 += 1;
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
                    let id = sccs.len() as u32;
                    let mut scc = Vec::new();
                    while let Some(w) = stack.pop() {
                        on_stack[w as usize] = false;
                        comp_of[w as usize] = id;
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
    sccs.into_iter()
        .enumerate()
        .filter(|(id, scc)| scc.iter().all(|&v| succ[v as usize].iter().all(|&w| comp_of[w as usize] == *id as u32)))
        .map(|(_, mut scc)| {
            scc.sort_unstable();
            scc
        })
        .collect()
}
