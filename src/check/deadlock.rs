//! Deadlock search over the composition: a global state in which no group
//! can step (docs/plan-format.md, rule 5: a barrier that can never fill),
//! with a path to it, and the groups that can starve at a barrier.
//!
//! [`find_deadlock`] is reduced. Its breadth-first search expands, from each
//! state, the steps of one group only (the enabled group with the fewest
//! steps, among those whose steps take or give back no resource): a
//! *persistent set*, since no step of another group can enable,
//! disable or fail to commute with them (see `check::product`, "Partial-order
//! reduction" and "Resources"); a state where every group that can step
//! touches a resource is expanded fully.
//!
//! Resources add no deadlock of their own: a group holding one is MOVING,
//! and a MOVING group can always arrive, so in a state where a departure
//! is refused for a lock some group can step. A deadlock is still a state
//! where every group waits at a barrier or has no successor; the locks
//! only change which such states are reachable. Persistent sets preserve every reachable deadlock
//! (Godefroid, *Partial-Order Methods for the Verification of Concurrent
//! Systems*, LNCS 1032, 1996, th. 4.3), so "no deadlock" is exact, and a
//! deadlock found comes with a real path (shortest in the reduced graph).
//! Starvation ("group g waits at a barrier forever on a weakly fair run") is
//! then decided per group as the fair emptiness of the product with
//! `F G (g waits)` (`Product::starvation`, reduced with ample sets, the
//! static cycle proviso and visibility of every step that can change whether g
//! waits), and each witness cycle is re-checked step by step on
//! `Composition::successors` before it is reported. When other groups are
//! interchangeable, the search first runs over their orbit representatives
//! (`check::symmetry`, "Formulas under weak fairness"), whose empty answer
//! is exact: no starvation of that group.
//!
//! `find_deadlock_unreduced` (compiled for tests only) is the full search,
//! kept as the reference the differential tests compare with: full breadth-first reachability with a
//! shortest path, and when the whole reachable space is deadlock-free, the explored graph also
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
    /// (at most one entry per group, ordered by group), `None` when a limit
    /// stopped that analysis.
    Holds { states: usize, transitions: usize, starved: Option<Vec<Starved>> },
    /// A shortest path from the initial state to `deadlock`, where no group
    /// can step.
    Violated { path: Vec<(GlobalState, Step)>, deadlock: GlobalState, states: usize, transitions: usize },
    /// A limit of the budget was hit (states, bytes, time).
    Inconclusive { reason: String, states: usize, transitions: usize },
}

/// The reduced deadlock search and starvation analysis (see the module doc).
pub fn find_deadlock(comp: &Composition<'_>, budget: &Budget) -> DeadlockOutcome {
    match find_deadlock_only(comp, budget) {
        DeadlockOutcome::Holds { states, transitions, .. } => {
            // Starvation per group; `None` as soon as one group's analysis fails.
            let classes = crate::check::symmetry::classes(comp);
            let starved = (0..comp.num_groups()).map(|g| starvation(comp, &classes, g, budget)).collect::<Option<Vec<Option<Starved>>>>();
            DeadlockOutcome::Holds { states, transitions, starved: starved.map(|v| v.into_iter().flatten().collect()) }
        }
        other => other,
    }
}

/// The reduced deadlock search alone: a `Holds` answer has `starved: None`
/// (not analysed).
pub fn find_deadlock_only(comp: &Composition<'_>, budget: &Budget) -> DeadlockOutcome {
    let k = comp.num_groups();
    let mut store = StateStore::new(k);
    let _ = store.intern(&comp.packed_initial());
    let mut parent: Vec<Option<(u32, PackedStep)>> = vec![None];
    let mut transitions = 0usize;
    let (mut cur, mut buf) = (Vec::new(), Vec::new());
    let mut u = 0u32;
    while (u as usize) < store.len() {
        cur.clear();
        cur.extend_from_slice(store.get(u));
        // One group whose steps touch no resource is a persistent set; when
        // every group that can step takes or gives back a resource, all steps.
        let chosen = (0..k)
            .filter(|&g| comp.code_enabled(g, cur[g]) && !comp.code_locks(g, cur[g]))
            .min_by_key(|&g| (comp.code_steps(g, cur[g]), g));
        if chosen.is_none() && !(0..k).any(|g| comp.packed_enabled(&cur, g)) {
            let states = store.len();
            return DeadlockOutcome::Violated { path: path_to(comp, &store, &parent, u), deadlock: comp.decode(&cur), states, transitions };
        }
        let mut full: Option<Limit> = None;
        let mut visit = |step: PackedStep, t: &[u32]| {
            if full.is_some() {
                return;
            }
            transitions += 1;
            if store.find(t).is_some() {
                return;
            }
            if store.len() >= budget.max_states {
                full = Some(Limit::States { limit: budget.max_states });
                return;
            }
            match store.intern(t) {
                Some(_) => parent.push(Some((u, step))),
                None => full = Some(Limit::States { limit: store.len() }),
            }
        };
        match chosen {
            Some(g) => comp.packed_group_successors(&cur, g, &mut buf, &mut visit),
            None => comp.packed_successors(&cur, &mut buf, &mut visit),
        }
        let bytes = store.bytes() + vec_bytes(&parent);
        if let Some(limit) = full.or_else(|| budget.check(store.len(), bytes).err()) {
            return DeadlockOutcome::Inconclusive {
                reason: format!("{limit}, exploring the composition"),
                states: store.len(),
                transitions,
            };
        }
        u += 1;
    }
    DeadlockOutcome::Holds { states: store.len(), transitions, starved: None }
}

/// Whether group `g` can wait forever on a weakly fair run, with the
/// witness; `None` when a limit stopped the search or the witness failed
/// its re-check (an internal error). `classes`: the composition's classes
/// of interchangeable groups (`check::symmetry::classes`).
fn starvation(comp: &Composition<'_>, classes: &[Vec<usize>], g: usize, budget: &Budget) -> Option<Option<Starved>> {
    use crate::check::couvreur::{couvreur, Emptiness};
    // The other groups' interchangeable ones, as orbit representatives: an
    // empty answer there is exact (`check::symmetry`), anything else is
    // decided without symmetry.
    let others: Vec<Vec<usize>> =
        classes.iter().map(|c| c.iter().copied().filter(|&h| h != g).collect::<Vec<usize>>()).filter(|c| c.len() >= 2).collect();
    if !others.is_empty() {
        let mut quotient = crate::check::product::Product::starvation(comp, g).ok()?.with_symmetry(&others);
        if couvreur(&mut quotient, budget).result == Emptiness::Empty {
            return Some(None);
        }
    }
    let mut product = crate::check::product::Product::starvation(comp, g).ok()?;
    let search = couvreur(&mut product, budget);
    match search.result {
        Emptiness::Empty => Some(None),
        Emptiness::LimitReached(_) => None,
        Emptiness::Accepting { scc, .. } => {
            let lasso = crate::check::lasso::extract(&product, &scc)?;
            let prefix: Vec<(GlobalState, Step)> = lasso.prefix.into_iter().map(|(s, st)| (s.comp, st)).collect();
            let cycle: Vec<(GlobalState, Step)> = lasso.cycle.into_iter().map(|(s, st)| (s.comp, st)).collect();
            if !starvation_cycle_holds(comp, g, &prefix, &cycle) {
                return None;
            }
            // Enter the cycle at the first prefix state it passes through.
            let cut = prefix.iter().position(|(s, _)| cycle.iter().any(|(c, _)| c == s)).unwrap_or(prefix.len());
            let state = prefix.get(cut).map_or_else(|| cycle[0].0.clone(), |(s, _)| s.clone());
            let mut path = prefix;
            path.truncate(cut);
            Some(Some(Starved { group: g, path, state }))
        }
    }
}

/// The re-check of a starvation witness on the reference successor
/// function: the prefix starts at the initial state, every step is a
/// successor, the cycle closes, `g` waits in every cycle state, and every
/// other group steps in the cycle or cannot step in one of its states.
fn starvation_cycle_holds(comp: &Composition<'_>, g: usize, prefix: &[(GlobalState, Step)], cycle: &[(GlobalState, Step)]) -> bool {
    let Some(first) = cycle.first() else { return false };
    let run: Vec<&(GlobalState, Step)> = prefix.iter().chain(cycle).collect();
    if run[0].0 != comp.initial() {
        return false;
    }
    let steps_ok = run.iter().enumerate().all(|(i, (s, step))| {
        let next = run.get(i + 1).map_or(&first.0, |n| &n.0);
        comp.successors(s).iter().any(|(st, t)| st == step && t == next)
    });
    let waits = cycle.iter().all(|(s, _)| matches!(s[g], GroupState::At { waiting: true, .. }));
    let fair = (0..comp.num_groups()).all(|h| cycle.iter().any(|(s, step)| step.group() == Some(h) || !comp.ready(s, h)));
    steps_ok && waits && fair
}

/// The unreduced search: breadth-first over the whole reachable
/// composition for a deadlock (with a shortest path), then the starved
/// groups from its SCCs. Test-only: the differential tests' reference.
#[cfg(test)]
pub fn find_deadlock_unreduced(comp: &Composition<'_>, budget: &Budget) -> DeadlockOutcome {
    let graph = match Unreduced::explore(comp, budget) {
        Ok(graph) => graph,
        Err(outcome) => return outcome,
    };
    let mut starved: Vec<Starved> = (0..comp.num_groups()).filter_map(|g| graph.starved(comp, g)).collect();
    starved.sort_by_key(|s| s.group);
    DeadlockOutcome::Holds { states: graph.store.len(), transitions: graph.transitions, starved: Some(starved) }
}

/// The whole reachable composition, numbered breadth-first, as the
/// unreduced search explored it.
#[cfg(test)]
struct Unreduced {
    /// Breadth-first numbering: the store's ids are the queue order.
    store: StateStore,
    parent: Vec<Option<(u32, PackedStep)>>,
    /// Per state: its successors and the group whose step leads there.
    succ: Vec<Vec<(u32, u32)>>,
    transitions: usize,
}

#[cfg(test)]
impl Unreduced {
    /// Explores the reachable composition breadth-first within `budget`; the
    /// search's answer instead if a deadlock is reached (with a shortest
    /// path) or a limit hit.
    fn explore(comp: &Composition<'_>, budget: &Budget) -> Result<Self, DeadlockOutcome> {
        let k = comp.num_groups();
        let mut store = StateStore::new(k);
        let _ = store.intern(&comp.packed_initial());
        let mut graph = Unreduced { store, parent: vec![None], succ: Vec::new(), transitions: 0 };
        // Bytes of the successor lists, kept as they are added.
        let mut succ_bytes = 0usize;
        let (mut cur, mut buf) = (Vec::new(), Vec::new());
        let mut u = 0u32;
        while (u as usize) < graph.store.len() {
            cur.clear();
            cur.extend_from_slice(graph.store.get(u));
            if (0..k).all(|g| !comp.code_enabled(g, cur[g])) {
                let (states, transitions) = (graph.store.len(), graph.transitions);
                let path = path_to(comp, &graph.store, &graph.parent, u);
                return Err(DeadlockOutcome::Violated { path, deadlock: comp.decode(&cur), states, transitions });
            }
            let out = match graph.expand(comp, budget, u, &cur, &mut buf) {
                Ok(out) => out,
                Err(limit) => return Err(graph.inconclusive(limit)),
            };
            let bytes = graph.store.bytes() + vec_bytes(&graph.parent) + vec_bytes(&graph.succ) + succ_bytes;
            if let Err(limit) = budget.check(graph.store.len(), bytes) {
                return Err(graph.inconclusive(limit));
            }
            succ_bytes += vec_bytes(&out);
            graph.succ.push(out);
            u += 1;
        }
        Ok(graph)
    }

    /// The successors of state `u` (packed, `cur`), each with the group whose
    /// step leads there, the new ones interned with `u` as their parent; the
    /// limit if the store fills up.
    fn expand(
        &mut self,
        comp: &Composition<'_>,
        budget: &Budget,
        u: u32,
        cur: &[u32],
        buf: &mut Vec<u32>,
    ) -> Result<Vec<(u32, u32)>, Limit> {
        let Unreduced { store, parent, transitions, .. } = self;
        let mut out = Vec::new();
        let mut full: Option<Limit> = None;
        comp.packed_successors(cur, buf, |step, t| {
            if full.is_some() {
                return;
            }
            *transitions += 1;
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
        match full {
            Some(limit) => Err(limit),
            None => Ok(out),
        }
    }

    /// The inconclusive answer for `limit` hit while exploring.
    fn inconclusive(&self, limit: Limit) -> DeadlockOutcome {
        DeadlockOutcome::Inconclusive {
            reason: format!("{limit}, exploring the composition"),
            states: self.store.len(),
            transitions: self.transitions,
        }
    }

    /// Group `g` starved on the explored graph: the fair cycle where `g`
    /// waits nearest the start (BFS numbering), for the evidence.
    fn starved(&self, comp: &Composition<'_>, g: usize) -> Option<Starved> {
        let (store, succ, k) = (&self.store, &self.succ, comp.num_groups());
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
        let v = sccs_within(succ, &waits)
            .into_iter()
            .filter(|scc| {
                let set: std::collections::HashSet<u32> = scc.iter().copied().collect();
                fair(scc, &|w| set.contains(&w))
            })
            .filter_map(|scc| scc.into_iter().min())
            .min()?;
        Some(Starved { group: g, path: path_to(comp, store, &self.parent, v), state: comp.decode(store.get(v)) })
    }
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
#[cfg(test)]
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
