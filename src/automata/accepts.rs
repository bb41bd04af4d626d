//! Whether a TGBA accepts an ultimately periodic word `prefix . cycle^omega`:
//! the product of the automaton with the lasso (states `(q, position)`) has an
//! accepting run iff some SCC reachable from `(initial, 0)` contains edges of
//! every acceptance set (the classical emptiness check of Couvreur, FM'99,
//! done here with Tarjan's SCCs since the product is small). Edge labels are
//! matched against the valuation at the current position. This is the
//! reference semantics used to test the translation; it does not know LTL.

use crate::automata::scc::tarjan;
use crate::automata::tgba::{Tgba, Valuation};
use std::collections::{BTreeMap, BTreeSet, VecDeque};

/// The valuation of `aps` where exactly the propositions in `set` hold;
/// names not in `aps` are ignored.
pub fn valuation_of(aps: &[String], set: &BTreeSet<String>) -> Valuation {
    aps.iter().enumerate().take(64).filter(|(_, p)| set.contains(*p)).fold(0, |v, (i, _)| v | (1u64 << i))
}

/// Whether `a` accepts `prefix . cycle^omega`. An empty cycle is not an
/// infinite word: the answer is `false`.
pub fn accepts_lasso(a: &Tgba, prefix: &[Valuation], cycle: &[Valuation]) -> bool {
    if cycle.is_empty() || a.num_states() == 0 || a.initial >= a.num_states() {
        return false;
    }
    let len = prefix.len() + cycle.len();
    let letter = |p: usize| {
        if p < prefix.len() {
            prefix[p]
        } else {
            cycle[p - prefix.len()]
        }
    };
    let next_pos = |p: usize| if p + 1 < len { p + 1 } else { prefix.len() };
    // Explore the reachable product.
    // A product node is (automaton state, position in the word).
    let mut ids: BTreeMap<(usize, usize), usize> = BTreeMap::new();
    let mut nodes: Vec<(usize, usize)> = Vec::new();
    let mut succ: Vec<Vec<usize>> = Vec::new();
    let mut marks: Vec<Vec<u64>> = Vec::new();
    ids.insert((a.initial, 0), 0);
    nodes.push((a.initial, 0));
    let mut queue = VecDeque::from([0usize]);
    while let Some(i) = queue.pop_front() {
        let (q, p) = nodes[i];
        let v = letter(p);
        let np = next_pos(p);
        let mut out = Vec::new();
        let mut out_acc = Vec::new();
        for e in &a.edges[q] {
            if e.dst >= a.num_states() || !e.label.matches(v) {
                continue;
            }
            let key = (e.dst, np);
            let j = match ids.get(&key) {
                Some(&j) => j,
                None => {
                    let j = nodes.len();
                    ids.insert(key, j);
                    nodes.push(key);
                    queue.push_back(j);
                    j
                }
            };
            out.push(j);
            out_acc.push(e.acc);
        }
        if succ.len() <= i {
            succ.resize(i + 1, Vec::new());
            marks.resize(i + 1, Vec::new());
        }
        succ[i] = out;
        marks[i] = out_acc;
    }
    succ.resize(nodes.len(), Vec::new());
    marks.resize(nodes.len(), Vec::new());
    let comp = tarjan(&succ);
    let ncomp = comp.iter().copied().max().map_or(0, |m| m + 1);
    let mut seen = vec![0u64; ncomp];
    let mut cyclic = vec![false; ncomp];
    for i in 0..nodes.len() {
        for (k, &j) in succ[i].iter().enumerate() {
            if comp[i] == comp[j] {
                cyclic[comp[i]] = true;
                seen[comp[i]] |= marks[i][k];
            }
        }
    }
    let all = a.all_acc();
    (0..ncomp).any(|c| cyclic[c] && seen[c] & all == all)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::automata::tgba::{Cube, Edge};

    fn gfa() -> Tgba {
        Tgba {
            aps: vec!["a".into()],
            initial: 0,
            num_acc: 1,
            edges: vec![vec![
                Edge { dst: 0, label: Cube { pos: 1, neg: 0 }, acc: 1 },
                Edge { dst: 0, label: Cube { pos: 0, neg: 1 }, acc: 0 },
            ]],
        }
    }

    #[test]
    fn gfa_on_lassos() {
        let a = gfa();
        assert!(accepts_lasso(&a, &[], &[1]));
        assert!(accepts_lasso(&a, &[0, 0], &[0, 1]));
        assert!(!accepts_lasso(&a, &[1, 1], &[0]));
        assert!(!accepts_lasso(&a, &[1], &[]));
    }

    #[test]
    fn valuation_from_names() {
        let aps = vec!["a".to_string(), "b".to_string(), "c".to_string()];
        let set: BTreeSet<String> = ["c", "a", "zz"].iter().map(|s| s.to_string()).collect();
        assert_eq!(valuation_of(&aps, &set), 0b101);
    }
}
