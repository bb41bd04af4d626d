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
    let mut dfs = Dfs::default();
    let init = product.initial();
    let mut pending: Option<(u32, Marks)> = Some((init, 0));
    let result = loop {
        if let Some((id, marks_in)) = pending.take() {
            if let Err(limit) = dfs.visit(product, id, marks_in, budget) {
                break Emptiness::LimitReached(limit);
            }
        }
        let Some(top) = dfs.todo.last_mut() else {
            break Emptiness::Empty;
        };
        if top.next < dfs.edges.len() {
            let (dst, marks) = dfs.edges[top.next];
            top.next += 1;
            grow(&mut dfs.dfsnum, dst as usize + 1);
            match dfs.dfsnum[dst as usize] {
                UNVISITED => pending = Some((dst, marks)),
                DEAD => {}
                d => {
                    if let Some(accepting) = dfs.close_cycle(d, marks, all) {
                        break accepting;
                    }
                }
            }
        } else {
            dfs.backtrack();
        }
    };
    Search { result, states: product.num_states(), transitions: dfs.transitions }
}

/// The depth-first search's stacks and counters.
#[derive(Default)]
struct Dfs {
    /// Depth-first number per state id; UNVISITED, or DEAD once its SCC is done.
    dfsnum: Vec<u32>,
    count: u32,
    /// (dfs number of the root, marks inside its tentative SCC)
    roots: Vec<(u32, Marks)>,
    /// marks of the edge that entered each root
    arcs: Vec<Marks>,
    /// visited states whose SCC is not finished, in dfs order
    live: Vec<u32>,
    todo: Vec<Frame>,
    /// the pending edges of every frame, as (target, marks)
    edges: Vec<(u32, Marks)>,
    transitions: usize,
}

impl Dfs {
    /// Enters state `id` by an edge with `marks_in`: numbers it, makes it a
    /// root, pushes its successors' edges and its frame. The limit of
    /// `budget` (or of the numbering) if one is hit.
    fn visit(&mut self, product: &mut Product<'_, '_>, id: u32, marks_in: Marks, budget: &Budget) -> Result<(), Limit> {
        if self.count == DEAD - 1 {
            return Err(Limit::States { limit: budget.max_states.min(DEAD as usize - 2) });
        }
        self.count += 1;
        grow(&mut self.dfsnum, id as usize + 1);
        self.dfsnum[id as usize] = self.count;
        self.roots.push((self.count, 0));
        self.arcs.push(marks_in);
        self.live.push(id);
        let start = self.edges.len();
        self.transitions += product.push_successors(id, &mut self.edges);
        let bytes = product.bytes()
            + vec_bytes(&self.dfsnum)
            + vec_bytes(&self.roots)
            + vec_bytes(&self.arcs)
            + vec_bytes(&self.live)
            + vec_bytes(&self.todo)
            + vec_bytes(&self.edges);
        budget.check(product.num_states(), bytes)?;
        self.todo.push(Frame { id, start, next: start });
        Ok(())
    }

    /// An edge with `marks` back to the live state numbered `d`: a cycle
    /// back into a live SCC, so every root above it is merged. The accepting
    /// answer when the merged SCC carries every mark of `all`.
    fn close_cycle(&mut self, d: u32, marks: Marks, all: Marks) -> Option<Emptiness> {
        let mut acc = marks;
        while self.roots.last().is_some_and(|&(r, _)| d < r) {
            let (_, m) = self.roots.pop().unwrap_or((0, 0));
            acc |= m | self.arcs.pop().unwrap_or(0);
        }
        let last = self.roots.last_mut()?;
        last.1 |= acc;
        if last.1 & all != all {
            return None;
        }
        let root_num = last.0;
        let start = self.live.partition_point(|&s| self.dfsnum[s as usize] < root_num);
        let scc = self.live[start..].to_vec();
        Some(Emptiness::Accepting { root: self.live[start], scc })
    }

    /// Leaves the top frame, whose edges are all followed; if its state is
    /// the root of a finished, non-accepting SCC, that SCC's states die.
    fn backtrack(&mut self) {
        let Some(top) = self.todo.pop() else {
            return;
        };
        let id = top.id;
        self.edges.truncate(top.start);
        if self.roots.last().map(|&(r, _)| r) == Some(self.dfsnum[id as usize]) {
            self.roots.pop();
            self.arcs.pop();
            while let Some(s) = self.live.pop() {
                self.dfsnum[s as usize] = DEAD;
                if s == id {
                    break;
                }
            }
        }
    }
}

fn grow(v: &mut Vec<u32>, len: usize) {
    if v.len() < len {
        v.resize(len, UNVISITED);
    }
}
