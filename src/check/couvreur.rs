//! Fair emptiness of the product by Couvreur's SCC-based algorithm for
//! generalized Buchi acceptance (J.-M. Couvreur, "On-the-fly verification of
//! linear temporal logic", FM 1999; in the shape of Spot's `couvreur99`).
//!
//! One depth-first search, made iterative with an explicit stack so that
//! deep state spaces cannot overflow the call stack. A stack of SCC roots
//! carries the union of the marks seen inside each tentative SCC (and the
//! marks of the edge that entered it); a back edge to a live state merges the
//! roots above it. The search stops at the first SCC whose marks include every
//! acceptance set: that SCC holds an accepting, fair cycle. Every state and
//! edge is handled once: time and space linear in the explored product.
//!
//! The edge of its frontier is the product (`check::product`); the lasso is
//! extracted from the SCC by `check::lasso`.

use crate::check::product::{Marks, Product};
use crate::limits::{vec_bytes, Budget, Limit};

/// The answer of the emptiness check.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Emptiness {
    /// No reachable accepting cycle: every fair run satisfies the formula.
    Empty,
    /// A reachable SCC with every mark: `scc` are its state ids found so far
    /// (strongly connected through generated edges), `root` its first-visited state.
    Accepting { root: u32, scc: Vec<u32> },
    /// A limit of the budget was hit (states, bytes or time).
    LimitReached(Limit),
}

/// The answer with the size of the explored product.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Search {
    pub result: Emptiness,
    /// Product states generated.
    pub states: usize,
    /// Product edges generated.
    pub transitions: usize,
}

const UNVISITED: u32 = 0;
const DEAD: u32 = u32::MAX;

/// A state on the depth-first stack. Its edges are `edges[start..]` of the
/// shared edge stack once the frames above it are gone (theirs come after);
/// `next` is the first one not yet followed.
struct Frame {
    id: u32,
    start: usize,
    next: usize,
}

/// Searches the product for a reachable SCC carrying every mark, within the
/// budget (a state, byte or time limit hit is [`Emptiness::LimitReached`]).
pub fn couvreur(product: &mut Product<'_, '_>, budget: &Budget) -> Search {
    let all: Marks = product.all_marks();
    // Depth-first number per state id; UNVISITED, or DEAD once its SCC is done.
    let mut dfsnum: Vec<u32> = Vec::new();
    let mut count: u32 = 0;
    // (dfs number of the root, marks inside its tentative SCC)
    let mut roots: Vec<(u32, Marks)> = Vec::new();
    // marks of the edge that entered each root
    let mut arcs: Vec<Marks> = Vec::new();
    // visited states whose SCC is not finished, in dfs order
    let mut live: Vec<u32> = Vec::new();
    let mut todo: Vec<Frame> = Vec::new();
    // the pending edges of every frame, as (target, marks)
    let mut edges: Vec<(u32, Marks)> = Vec::new();
    let mut transitions = 0usize;

    let init = product.initial();
    let mut pending: Option<(u32, Marks)> = Some((init, 0));
    loop {
        if let Some((id, marks_in)) = pending.take() {
            if count == DEAD - 1 {
                let limit = Limit::States { limit: budget.max_states.min(DEAD as usize - 2) };
                return Search { result: Emptiness::LimitReached(limit), states: product.num_states(), transitions };
            }
            count += 1;
            grow(&mut dfsnum, id as usize + 1);
            dfsnum[id as usize] = count;
            roots.push((count, 0));
            arcs.push(marks_in);
            live.push(id);
            let start = edges.len();
            transitions += product.push_successors(id, &mut edges);
            let bytes = product.bytes()
                + vec_bytes(&dfsnum)
                + vec_bytes(&roots)
                + vec_bytes(&arcs)
                + vec_bytes(&live)
                + vec_bytes(&todo)
                + vec_bytes(&edges);
            if let Err(limit) = budget.check(product.num_states(), bytes) {
                return Search { result: Emptiness::LimitReached(limit), states: product.num_states(), transitions };
            }
            todo.push(Frame { id, start, next: start });
        }
        let Some(top) = todo.last_mut() else {
            break;
        };
        if top.next < edges.len() {
            let (dst, marks) = edges[top.next];
            top.next += 1;
            grow(&mut dfsnum, dst as usize + 1);
            match dfsnum[dst as usize] {
                UNVISITED => pending = Some((dst, marks)),
                DEAD => {}
                d => {
                    // A cycle back into a live SCC: merge every root above it.
                    let mut acc = marks;
                    while roots.last().is_some_and(|&(r, _)| d < r) {
                        let (_, m) = roots.pop().unwrap_or((0, 0));
                        acc |= m | arcs.pop().unwrap_or(0);
                    }
                    if let Some(last) = roots.last_mut() {
                        last.1 |= acc;
                        if last.1 & all == all {
                            let root_num = last.0;
                            let start = live.partition_point(|&s| dfsnum[s as usize] < root_num);
                            let scc = live[start..].to_vec();
                            return Search {
                                result: Emptiness::Accepting { root: live[start], scc },
                                states: product.num_states(),
                                transitions,
                            };
                        }
                    }
                }
            }
        } else {
            let id = top.id;
            edges.truncate(top.start);
            todo.pop();
            if roots.last().map(|&(r, _)| r) == Some(dfsnum[id as usize]) {
                // `id` is the root of a finished, non-accepting SCC.
                roots.pop();
                arcs.pop();
                while let Some(s) = live.pop() {
                    dfsnum[s as usize] = DEAD;
                    if s == id {
                        break;
                    }
                }
            }
        }
    }
    Search { result: Emptiness::Empty, states: product.num_states(), transitions }
}

fn grow(v: &mut Vec<u32>, len: usize) {
    if v.len() < len {
        v.resize(len, UNVISITED);
    }
}
