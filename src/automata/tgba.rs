//! Transition-based generalized Buchi automata (TGBA), as plain data.
//!
//! Labels are conjunctions of literals ("cubes") over at most 64 atomic
//! propositions; a valuation is a bit set over the same propositions. An edge
//! whose label is a disjunction is stored as several edges. A run is accepting
//! when it takes, infinitely often, an edge of every acceptance set
//! (`Inf(0) & Inf(1) & ... & Inf(num_acc - 1)`; `num_acc == 0` accepts every
//! infinite run). This module knows nothing of formulas or plans.

/// A valuation of the automaton's propositions: bit `i` is proposition `aps[i]`.
pub type Valuation = u64;

/// A conjunction of literals: every bit of `pos` true, every bit of `neg` false.
/// `Cube { pos: 0, neg: 0 }` is `true`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Cube {
    pub pos: u64,
    pub neg: u64,
}

impl Cube {
    pub const TRUE: Cube = Cube { pos: 0, neg: 0 };

    /// Whether the valuation satisfies every literal.
    pub fn matches(&self, v: Valuation) -> bool {
        v & self.pos == self.pos && v & self.neg == 0
    }

    /// The conjunction of two cubes, or `None` when it is unsatisfiable.
    pub fn and(&self, other: &Cube) -> Option<Cube> {
        let c = Cube { pos: self.pos | other.pos, neg: self.neg | other.neg };
        if c.pos & c.neg != 0 {
            None
        } else {
            Some(c)
        }
    }

    /// Whether every valuation matching `self` matches `other` (self implies other).
    pub fn implies(&self, other: &Cube) -> bool {
        other.pos & !self.pos == 0 && other.neg & !self.neg == 0
    }
}

#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Edge {
    pub dst: usize,
    pub label: Cube,
    /// Bit `k` set: this edge belongs to acceptance set `k`.
    pub acc: u64,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Tgba {
    /// Proposition names; index `i` is bit `i` of a [`Valuation`].
    pub aps: Vec<String>,
    pub initial: usize,
    pub num_acc: usize,
    /// `edges[s]`: the outgoing edges of state `s`; `edges.len()` is the state count.
    pub edges: Vec<Vec<Edge>>,
}

impl Tgba {
    pub fn num_states(&self) -> usize {
        self.edges.len()
    }

    pub fn num_edges(&self) -> usize {
        self.edges.iter().map(Vec::len).sum()
    }

    /// The bit mask with every acceptance set.
    pub fn all_acc(&self) -> u64 {
        if self.num_acc >= 64 {
            u64::MAX
        } else {
            (1u64 << self.num_acc) - 1
        }
    }
}
