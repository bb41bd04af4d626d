//! Language-preserving reductions of a TGBA, each a free function
//! `Tgba -> Tgba`:
//!
//! - [`remove_unreachable`]: keep the states reachable from the initial one,
//!   renumbered in breadth-first order;
//! - [`prune_sccs`]: SCC-based pruning as in Somenzi and Bloem, "Efficient
//!   Buchi Automata from LTL Formulae", CAV 2000: drop the states that cannot
//!   reach an accepting SCC (one whose internal edges meet every acceptance
//!   set), strip acceptance marks from edges that are not inside an accepting
//!   SCC, and drop acceptance sets implied by another one;
//! - [`merge_edges`]: merge edges with the same target and marks whose cubes
//!   differ in one literal (`a&b | a&!b = a`), and drop an edge implied by a
//!   sibling with the same target, a weaker-or-equal cube and superset marks;
//! - [`simulation`]: direct simulation (Etessami and Holzmann, "Optimizing
//!   Buchi Automata", CONCUR 2000; generalized to transition acceptance),
//!   computed by iterative refinement; simulation-equivalent states are
//!   merged and edges to a "little brother" (a target simulated by the target
//!   of a sibling edge with a weaker-or-equal cube and superset marks) are
//!   removed;
//! - [`bisimulation`]: the quotient by the coarsest partition whose states
//!   have the same labels and marks to the same classes, used before the
//!   simulation on automata of more than [`BISIMULATION_EDGES`] edges;
//! - [`absorb_sinks`]: a state alone in its SCC that loops on the letters
//!   `R` and moves on them to a sink accepting `R^w` gets accepting loops
//!   instead of the edges to the sink;
//! - [`reduce`]: all of the above to a fixpoint, with and without sink
//!   absorption (the smaller result).
//!
//! The module only sees automata; it does not know formulas.

use crate::automata::scc::tarjan;
use crate::automata::tgba::{Cube, Edge, Tgba};
use std::collections::VecDeque;

/// The automaton with the empty language over the same propositions.
fn empty(a: &Tgba) -> Tgba {
    Tgba { aps: a.aps.clone(), initial: 0, num_acc: 0, edges: vec![Vec::new()] }
}

/// Keeps only `keep` states (plus the initial one), renumbered in BFS order
/// from the initial state; edges to dropped states are removed.
fn restrict(a: &Tgba, keep: &[bool]) -> Tgba {
    let n = a.num_states();
    let mut map = vec![usize::MAX; n];
    let mut order = Vec::new();
    let mut queue = VecDeque::new();
    map[a.initial] = 0;
    order.push(a.initial);
    queue.push_back(a.initial);
    while let Some(s) = queue.pop_front() {
        for e in &a.edges[s] {
            if keep[e.dst] && map[e.dst] == usize::MAX {
                map[e.dst] = order.len();
                order.push(e.dst);
                queue.push_back(e.dst);
            }
        }
    }
    let edges = order
        .iter()
        .map(|&s| {
            let mut es: Vec<Edge> =
                a.edges[s].iter().filter(|e| keep[e.dst]).map(|e| Edge { dst: map[e.dst], label: e.label, acc: e.acc }).collect();
            es.sort();
            es.dedup();
            es
        })
        .collect();
    Tgba { aps: a.aps.clone(), initial: 0, num_acc: a.num_acc, edges }
}

/// Keeps the states reachable from the initial state.
pub fn remove_unreachable(a: &Tgba) -> Tgba {
    restrict(a, &vec![true; a.num_states()])
}

fn successors(a: &Tgba) -> Vec<Vec<usize>> {
    a.edges.iter().map(|es| es.iter().map(|e| e.dst).collect()).collect()
}

/// SCC-based pruning: useless states, marks outside accepting SCCs,
/// redundant acceptance sets.
pub fn prune_sccs(a: &Tgba) -> Tgba {
    let a = remove_unreachable(a);
    let n = a.num_states();
    let sccs = Sccs::of(&a);
    if !sccs.useful[sccs.comp[a.initial]] {
        return empty(&a);
    }
    // Strip marks not inside an accepting SCC.
    let mut b = a.clone();
    for (s, es) in b.edges.iter_mut().enumerate() {
        for e in es.iter_mut() {
            if !sccs.inside_accepting(s, e.dst) {
                e.acc = 0;
            }
        }
    }
    let alive = sccs.needed_sets(&b);
    for es in b.edges.iter_mut() {
        for e in es.iter_mut() {
            let mut m = 0u64;
            for (new, &old) in alive.iter().enumerate() {
                if e.acc & (1 << old) != 0 {
                    m |= 1 << new;
                }
            }
            e.acc = m;
        }
    }
    b.num_acc = alive.len();
    let keep: Vec<bool> = (0..n).map(|s| sccs.useful[sccs.comp[s]]).collect();
    restrict(&b, &keep)
}

/// The SCCs of an automaton, and per SCC whether it has a cycle, whether
/// that cycle meets every acceptance set, and whether it can reach one that
/// does.
struct Sccs {
    /// Per state, its SCC.
    comp: Vec<usize>,
    cyclic: Vec<bool>,
    accepting: Vec<bool>,
    useful: Vec<bool>,
}

impl Sccs {
    /// The SCCs of `a` and their kinds.
    fn of(a: &Tgba) -> Sccs {
        let comp = tarjan(&successors(a));
        let ncomp = comp.iter().copied().max().map_or(0, |m| m + 1);
        let mut marks = vec![0u64; ncomp];
        let mut cyclic = vec![false; ncomp];
        for (s, es) in a.edges.iter().enumerate() {
            for e in es {
                if comp[e.dst] == comp[s] {
                    marks[comp[s]] |= e.acc;
                    cyclic[comp[s]] = true;
                }
            }
        }
        let all = a.all_acc();
        let accepting: Vec<bool> = (0..ncomp).map(|c| cyclic[c] && marks[c] & all == all).collect();
        // Useful: can reach an accepting SCC. Components come in reverse
        // topological order, so process them by increasing index.
        let mut members: Vec<Vec<usize>> = vec![Vec::new(); ncomp];
        for s in 0..a.num_states() {
            members[comp[s]].push(s);
        }
        let mut useful = accepting.clone();
        for c in 0..ncomp {
            if useful[c] {
                continue;
            }
            useful[c] = members[c].iter().any(|&s| a.edges[s].iter().any(|e| comp[e.dst] != c && useful[comp[e.dst]]));
        }
        Sccs { comp, cyclic, accepting, useful }
    }

    /// Whether the edge `s -> dst` lies inside an accepting SCC.
    fn inside_accepting(&self, s: usize, dst: usize) -> bool {
        self.comp[dst] == self.comp[s] && self.accepting[self.comp[s]]
    }

    /// The acceptance sets of `b` (its marks already stripped outside the
    /// accepting SCCs) that are not redundant, in increasing order.
    fn needed_sets(&self, b: &Tgba) -> Vec<usize> {
        // Redundant sets: j is implied by k when every marked edge with k has j.
        let mut alive: Vec<usize> = (0..b.num_acc).collect();
        let edges_acc: Vec<u64> = b.edges.iter().flatten().map(|e| e.acc).collect();
        let mut j_idx = 0;
        while j_idx < alive.len() {
            let j = alive[j_idx];
            let implied = alive.iter().any(|&k| k != j && edges_acc.iter().all(|&m| m & (1 << k) == 0 || m & (1 << j) != 0));
            if implied {
                alive.remove(j_idx);
            } else {
                j_idx += 1;
            }
        }
        // A single remaining set present on every edge of every accepting SCC
        // can be dropped when no non-accepting cycle exists.
        if alive.len() == 1 {
            let k = alive[0];
            let on_all =
                b.edges.iter().enumerate().all(|(s, es)| es.iter().all(|e| !self.inside_accepting(s, e.dst) || e.acc & (1 << k) != 0));
            let bad_cycle = (0..self.cyclic.len()).any(|c| self.cyclic[c] && !self.accepting[c] && self.useful[c]);
            if on_all && !bad_cycle {
                alive.clear();
            }
        }
        alive
    }
}

/// The cube covering exactly `c1 | c2` when they differ in one literal.
fn merge_cubes(c1: &Cube, c2: &Cube) -> Option<Cube> {
    let dp = c1.pos ^ c2.pos;
    let dn = c1.neg ^ c2.neg;
    if dp != dn || dp.count_ones() != 1 {
        return None;
    }
    // The variable must be positive in one cube and negative in the other.
    if (c1.pos & dp != 0) == (c2.pos & dp != 0) {
        return None;
    }
    Some(Cube { pos: c1.pos & !dp, neg: c1.neg & !dn })
}

/// Drops, among `edges` (of one state), those implied by another edge with
/// the same target, a weaker-or-equal cube and superset marks.
fn drop_implied(edges: Vec<Edge>) -> Vec<Edge> {
    let mut es = edges;
    es.sort();
    es.dedup();
    let n = es.len();
    let mut keep = vec![true; n];
    for i in 0..n {
        for j in 0..n {
            if i != j && keep[j] && es[i].dst == es[j].dst && es[i].label.implies(&es[j].label) && es[i].acc & !es[j].acc == 0 {
                keep[i] = false;
                break;
            }
        }
    }
    es.into_iter().zip(keep).filter_map(|(e, k)| k.then_some(e)).collect()
}

/// Merges and drops redundant edges of every state.
pub fn merge_edges(a: &Tgba) -> Tgba {
    let mut b = a.clone();
    for es in b.edges.iter_mut() {
        let mut cur = drop_implied(std::mem::take(es));
        loop {
            let mut merged = None;
            'outer: for i in 0..cur.len() {
                for j in i + 1..cur.len() {
                    if cur[i].dst == cur[j].dst && cur[i].acc == cur[j].acc {
                        if let Some(c) = merge_cubes(&cur[i].label, &cur[j].label) {
                            merged = Some((i, j, c));
                            break 'outer;
                        }
                    }
                }
            }
            match merged {
                Some((i, j, c)) => {
                    let e = Edge { dst: cur[i].dst, label: c, acc: cur[i].acc };
                    cur.remove(j);
                    cur.remove(i);
                    cur.push(e);
                    cur = drop_implied(cur);
                }
                None => break,
            }
        }
        *es = cur;
    }
    b
}

/// Whether the union of `cubes` contains every valuation of `c`.
fn covers(c: Cube, cubes: &[Cube]) -> bool {
    let mut buf = cubes.to_vec();
    covers_range(c, &mut buf, 0, cubes.len())
}

/// Whether the union of `buf[lo..hi]` contains every valuation of `c`, by
/// splitting `c` on a literal of a cube that meets it; the cubes that meet
/// `c` are pushed above `buf`'s length for the recursion and removed again,
/// so that a reused `buf` allocates nothing once it has grown.
fn covers_range(c: Cube, buf: &mut Vec<Cube>, lo: usize, hi: usize) -> bool {
    let start = buf.len();
    let fixed = c.pos | c.neg;
    let mut free = 0u64;
    for i in lo..hi {
        let d = buf[i];
        if c.and(&d).is_some() {
            if c.implies(&d) {
                buf.truncate(start);
                return true;
            }
            free |= (d.pos | d.neg) & !fixed;
            buf.push(d);
        }
    }
    let end = buf.len();
    let covered = end > start && free != 0 && {
        let bit = 1u64 << free.trailing_zeros();
        covers_range(Cube { pos: c.pos | bit, neg: c.neg }, buf, start, end)
            && covers_range(Cube { pos: c.pos, neg: c.neg | bit }, buf, start, end)
    };
    buf.truncate(start);
    covered
}

/// The direct simulation preorder: `sim[q][r]` when `r` simulates `q`: for
/// every edge of `q` the edges of `r` with superset marks to states that
/// simulate its target cover its cube. The greatest such relation, by
/// sweeps over the pairs (the states' targets first) until none changes; a
/// pair is checked again only when the row `sim[x]` of one of its first
/// state's targets `x` changed since its last check (its check reads no
/// other row), so later sweeps cost little. The greatest fixpoint does not
/// depend on the order of removals.
pub fn direct_simulation(a: &Tgba) -> Vec<Vec<bool>> {
    let n = a.num_states();
    let mut sim = vec![vec![true; n]; n];
    let targets: Vec<Vec<usize>> = a
        .edges
        .iter()
        .map(|es| {
            let mut t: Vec<usize> = es.iter().map(|e| e.dst).collect();
            t.sort_unstable();
            t.dedup();
            t
        })
        .collect();
    // Targets before sources (SCCs in reverse topological order), so that a
    // removal reaches the pairs it affects within the same sweep.
    let comp = tarjan(&targets);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&q| (comp[q], q));
    // Stamps of a clock that ticks at every removal: when row x last changed,
    // and when the pair (q, r) was last checked.
    let mut clock = 1u64;
    let mut row_changed = vec![0u64; n];
    let mut checked = vec![vec![0u64; n]; n];
    let by_label: Vec<Vec<Matched>> = a
        .edges
        .iter()
        .map(|es| {
            let mut t: Vec<Matched> = es.iter().map(|e| (e.label, e.acc, e.dst)).collect();
            t.sort_unstable();
            t
        })
        .collect();
    let mut buf: Vec<Cube> = Vec::new();
    loop {
        let mut changed = false;
        for &q in &order {
            for r in 0..n {
                if q == r || !sim[q][r] || targets[q].iter().all(|&x| row_changed[x] < checked[q][r]) {
                    continue;
                }
                checked[q][r] = clock;
                if !simulated_by(a, &sim, &by_label, q, r, &mut buf) {
                    sim[q][r] = false;
                    clock += 1;
                    row_changed[q] = clock;
                    changed = true;
                }
            }
        }
        if !changed {
            return sim;
        }
    }
}

/// An edge as (label, marks, target), ordered by label first.
type Matched = (Cube, u64, usize);

/// Whether `r` matches every edge of `q` under the relation `sim` (one step
/// of [`direct_simulation`]); `by_label[r]` is `r`'s edges as (label, marks,
/// target) sorted by label, so that an edge of `r` with the same label (the
/// common way to match) is found without a scan; `buf` is scratch space.
fn simulated_by(a: &Tgba, sim: &[Vec<bool>], by_label: &[Vec<Matched>], q: usize, r: usize, buf: &mut Vec<Cube>) -> bool {
    let theirs = &by_label[r];
    a.edges[q].iter().all(|e| {
        let matches = |&(_, acc, dst): &Matched| e.acc & !acc == 0 && sim[e.dst][dst];
        let from = theirs.partition_point(|t| t.0 < e.label);
        if theirs[from..].iter().take_while(|t| t.0 == e.label).any(matches) {
            return true;
        }
        buf.clear();
        buf.extend(theirs.iter().filter(|t| matches(t)).map(|t| t.0));
        let k = buf.len();
        covers_range(e.label, buf, 0, k)
    })
}

/// Direct-simulation quotient and little-brother edge removal.
pub fn simulation(a: &Tgba) -> Tgba {
    let n = a.num_states();
    if n == 0 {
        return a.clone();
    }
    let sim = direct_simulation(a);
    // Little brothers: drop edge i of s when a sibling j (not itself
    // dropped for i, ties broken by index) covers it.
    let mut b = a.clone();
    for es in b.edges.iter_mut() {
        let m = es.len();
        let better = |i: usize, j: usize, es: &Vec<Edge>| {
            es[i].label.implies(&es[j].label) && es[i].acc & !es[j].acc == 0 && sim[es[i].dst][es[j].dst]
        };
        let mut keep = vec![true; m];
        for (i, k) in keep.iter_mut().enumerate() {
            *k = !(0..m).any(|j| i != j && better(i, j, es) && (!better(j, i, es) || j < i));
        }
        let kept: Vec<Edge> = es.iter().zip(&keep).filter(|(_, &k)| k).map(|(e, _)| e.clone()).collect();
        *es = kept;
    }
    // Quotient by simulation equivalence.
    let rep: Vec<usize> = (0..n).map(|q| (0..n).find(|&r| sim[q][r] && sim[r][q]).unwrap_or(q)).collect();
    quotient(&b, &rep)
}

/// The quotient of `a` by the classes `rep` gives (`rep[q]` the smallest
/// state of `q`'s class): every class is its smallest state with that
/// state's own edges, redirected to the classes; then what is reachable.
fn quotient(a: &Tgba, rep: &[usize]) -> Tgba {
    let edges: Vec<Vec<Edge>> = (0..a.num_states())
        .map(|q| {
            if rep[q] != q {
                return Vec::new();
            }
            let mut es: Vec<Edge> = a.edges[q].iter().map(|e| Edge { dst: rep[e.dst], label: e.label, acc: e.acc }).collect();
            es.sort();
            es.dedup();
            es
        })
        .collect();
    remove_unreachable(&Tgba { aps: a.aps.clone(), initial: rep[a.initial], num_acc: a.num_acc, edges })
}

/// Folds a safety sink into a self-loop. When `r` only loops on itself with
/// every mark (it accepts `R^w`, `R` the union of its labels), and a state
/// `q` that is alone in its SCC loops on exactly the letters `R` and moves
/// to `r` on exactly the letters `R`, then staying in `q` forever can be
/// made accepting (every mark on `q`'s loops) and the edges to `r` dropped:
/// a run that settles in `q` reads `R^w`, which `r` accepted, and a run
/// moving to `r` can stay in `q` instead.
pub fn absorb_sinks(a: &Tgba) -> Tgba {
    let n = a.num_states();
    let comp = tarjan(&successors(a));
    let mut comp_size = vec![0usize; n];
    for &c in &comp {
        comp_size[c] += 1;
    }
    let all = a.all_acc();
    let loops = |s: usize| -> Vec<Cube> { a.edges[s].iter().filter(|e| e.dst == s).map(|e| e.label).collect() };
    let same = |x: &[Cube], y: &[Cube]| x.iter().all(|&c| covers(c, y)) && y.iter().all(|&c| covers(c, x));
    let sink: Vec<bool> = (0..n).map(|r| !a.edges[r].is_empty() && a.edges[r].iter().all(|e| e.dst == r && e.acc == all)).collect();
    let mut b = a.clone();
    for q in 0..n {
        let own = loops(q);
        if sink[q] || comp_size[comp[q]] != 1 || own.is_empty() {
            continue;
        }
        let target = (0..n).find(|&r| {
            let to_r: Vec<Cube> = a.edges[q].iter().filter(|e| e.dst == r).map(|e| e.label).collect();
            r != q && sink[r] && !to_r.is_empty() && same(&own, &loops(r)) && same(&to_r, &own)
        });
        if let Some(r) = target {
            b.edges[q].retain(|e| e.dst != r);
            for e in b.edges[q].iter_mut().filter(|e| e.dst == q) {
                e.acc = all;
            }
        }
    }
    remove_unreachable(&b)
}

/// A canonical fingerprint used to detect the fixpoint.
fn fingerprint(a: &Tgba) -> (usize, usize, usize) {
    (a.num_states(), a.num_edges(), a.num_acc)
}

/// The automata above this many edges are first divided by their
/// [`bisimulation`] before the direct simulation: its cost grows with the
/// product of the numbers of edges of the two states of a pair, and the
/// translation of a conjunction of `G F` gives hundreds of states, each with
/// an edge to every state, that the bisimulation merges in one linear pass.
/// Below it the simulation alone decides (the shipped plans and the pattern
/// benchmark stay below it).
pub const BISIMULATION_EDGES: usize = 4096;

/// All reductions, repeated until nothing changes (at most a few rounds),
/// once without and once with [`absorb_sinks`] before each simulation; the
/// smaller result is kept (states, then edges, then acceptance sets; ties
/// keep the first). A round of the second whose input the first already
/// reduced reuses its result.
pub fn reduce(a: &Tgba) -> Tgba {
    let size = |b: &Tgba| (b.num_states(), b.num_edges(), b.num_acc);
    let mut memo: Vec<(Tgba, Tgba)> = Vec::new();
    let plain = reduce_with(a, false, &mut memo);
    let absorbed = reduce_with(a, true, &mut memo);
    if size(&absorbed) < size(&plain) {
        absorbed
    } else {
        plain
    }
}

/// The reduction fixpoint, absorbing sinks before each simulation when
/// asked; `memo` holds the rounds already done (input, output).
fn reduce_with(a: &Tgba, absorb: bool, memo: &mut Vec<(Tgba, Tgba)>) -> Tgba {
    let mut cur = prune_sccs(a);
    cur = merge_edges(&cur);
    for _ in 0..8 {
        let before = fingerprint(&cur);
        let input = if absorb { absorb_sinks(&cur) } else { cur };
        let next = match memo.iter().find(|(i, _)| *i == input) {
            Some((_, out)) => out.clone(),
            None => {
                let simulated = if input.num_edges() > BISIMULATION_EDGES { simulation(&bisimulation(&input)) } else { simulation(&input) };
                let out = merge_edges(&prune_sccs(&simulated));
                memo.push((input, out.clone()));
                out
            }
        };
        let after = fingerprint(&next);
        cur = next;
        if after == before {
            break;
        }
    }
    cur
}

/// The quotient by the coarsest partition whose classes' states have the
/// same edges up to classes (the same labels and marks to the same classes):
/// a bisimulation, so the language is the same. By refinement of signatures
/// until the number of classes stops growing; a class keeps the edges of its
/// smallest state ([`quotient`]).
pub fn bisimulation(a: &Tgba) -> Tgba {
    let n = a.num_states();
    if n == 0 {
        return a.clone();
    }
    let mut class = vec![0usize; n];
    let mut classes = 1;
    loop {
        // A state's class and its edges (label, marks, target's class) to a new class.
        let mut ids: std::collections::HashMap<(usize, Vec<Matched>), usize> = std::collections::HashMap::new();
        let next: Vec<usize> = (0..n)
            .map(|q| {
                let mut sig: Vec<Matched> = a.edges[q].iter().map(|e| (e.label, e.acc, class[e.dst])).collect();
                sig.sort_unstable();
                sig.dedup();
                let fresh = ids.len();
                *ids.entry((class[q], sig)).or_insert(fresh)
            })
            .collect();
        let grew = ids.len() > classes;
        classes = ids.len();
        class = next;
        if !grew {
            break;
        }
    }
    // Class ids are given in the order of their smallest states.
    let mut first = vec![usize::MAX; classes];
    for q in (0..n).rev() {
        first[class[q]] = q;
    }
    quotient(a, &class.iter().map(|&c| first[c]).collect::<Vec<usize>>())
}
