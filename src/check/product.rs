//! The synchronous product of the composition (`skeleton::compose`) with a
//! TGBA, built on the fly, with the weak-fairness acceptance sets added.
//!
//! A product state is a composition state and an automaton state. From
//! `(c, a)` there is an edge to `(c', a')` for every composition step
//! `c -> c'` and every automaton edge `a -> a'` whose label holds in the
//! valuation of `c` (the state the edge leaves), so the word read is the
//! sequence of valuations along the run. The automaton's propositions are
//! region names, mapped to region indices once.
//!
//! Acceptance marks: bits `0 .. num_acc` are the automaton's sets; bit
//! `num_acc + g` is group `g`'s fairness set, which holds on an edge where
//! `g` steps or where `g` is disabled in the source state. A run visiting
//! every mark infinitely often is then an accepted run of the automaton that
//! is weakly fair to every group. At most [`MAX_MARKS`] marks in all.
//!
//! Size: at most |composition| x |automaton states| states. States are
//! interned (numbered in the order they are first generated).

use crate::automata::Tgba;
use crate::skeleton::{Composition, GlobalState, GroupState, Scope, Step};
use std::collections::HashMap;
use std::fmt;

/// A set of acceptance marks (automaton sets, then one fairness set per group).
pub type Marks = u128;

/// The most acceptance marks a product can carry (automaton sets plus groups).
pub const MAX_MARKS: usize = 128;

/// Why a product cannot be built.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ProductError {
    /// An automaton proposition that names no region.
    UnknownProposition(String),
    /// More acceptance marks than [`MAX_MARKS`].
    TooManyMarks { automaton: usize, groups: usize },
    /// The scope names a group the composition does not have.
    NoSuchGroup(usize),
    /// An automaton whose initial state or an edge target is out of range.
    MalformedAutomaton,
}

impl fmt::Display for ProductError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ProductError::UnknownProposition(p) => {
                write!(f, "the automaton reads proposition {p:?}, which names no region")
            }
            ProductError::TooManyMarks { automaton, groups } => {
                write!(f, "{automaton} acceptance sets plus {groups} fairness sets exceed {MAX_MARKS}")
            }
            ProductError::NoSuchGroup(g) => write!(f, "no group with index {g}"),
            ProductError::MalformedAutomaton => write!(f, "the automaton has an edge to no state"),
        }
    }
}

impl std::error::Error for ProductError {}

/// A product edge: the composition step taken, the target state id and the
/// acceptance marks of the edge.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ProductEdge {
    pub step: Step,
    pub dst: u32,
    pub marks: Marks,
}

/// The on-the-fly product, with its table of generated states.
pub struct Product<'c, 'a> {
    comp: &'c Composition<'a>,
    tgba: &'c Tgba,
    scope: Scope,
    /// Per region: the automaton propositions naming it.
    ap_of_region: Vec<u64>,
    num_aut_acc: usize,
    comps: Vec<GlobalState>,
    comp_index: HashMap<GlobalState, u32>,
    states: Vec<(u32, u32)>,
    index: HashMap<(u32, u32), u32>,
}

impl<'c, 'a> Product<'c, 'a> {
    pub fn new<S: AsRef<str>>(comp: &'c Composition<'a>, tgba: &'c Tgba, region_names: &[S], scope: Scope) -> Result<Self, ProductError> {
        if let Scope::Group(g) = scope {
            if g >= comp.num_groups() {
                return Err(ProductError::NoSuchGroup(g));
            }
        }
        let num_aut_acc = tgba.num_acc;
        if num_aut_acc + comp.num_groups() > MAX_MARKS || tgba.aps.len() > 64 {
            return Err(ProductError::TooManyMarks { automaton: num_aut_acc, groups: comp.num_groups() });
        }
        let n = tgba.num_states();
        if tgba.initial >= n || tgba.edges.iter().flatten().any(|e| e.dst >= n) {
            return Err(ProductError::MalformedAutomaton);
        }
        let mut ap_of_region = vec![0u64; comp.num_regions()];
        for (i, ap) in tgba.aps.iter().enumerate() {
            let r = region_names
                .iter()
                .position(|n| n.as_ref() == ap)
                .filter(|&r| r < ap_of_region.len())
                .ok_or_else(|| ProductError::UnknownProposition(ap.clone()))?;
            ap_of_region[r] |= 1u64 << i;
        }
        Ok(Product {
            comp,
            tgba,
            scope,
            ap_of_region,
            num_aut_acc,
            comps: Vec::new(),
            comp_index: HashMap::new(),
            states: Vec::new(),
            index: HashMap::new(),
        })
    }

    pub fn composition(&self) -> &'c Composition<'a> {
        self.comp
    }

    pub fn scope(&self) -> Scope {
        self.scope
    }

    /// Every mark: the automaton's sets and one fairness set per group.
    pub fn all_marks(&self) -> Marks {
        low_mask(self.num_aut_acc + self.comp.num_groups())
    }

    /// The automaton's part of `marks`.
    pub fn automaton_marks(&self, marks: Marks) -> u64 {
        (marks & low_mask(self.num_aut_acc.min(64))) as u64
    }

    /// Number of product states generated so far.
    pub fn num_states(&self) -> usize {
        self.states.len()
    }

    /// The initial product state's id (generated on first call).
    pub fn initial(&mut self) -> u32 {
        let c = self.comp.initial();
        let a = self.tgba.initial;
        self.intern(c, a)
    }

    pub fn comp_state(&self, id: u32) -> &GlobalState {
        &self.comps[self.states[id as usize].0 as usize]
    }

    pub fn aut_state(&self, id: u32) -> usize {
        self.states[id as usize].1 as usize
    }

    /// The id of an already generated state, if any.
    pub fn find(&self, comp: &GlobalState, aut: usize) -> Option<u32> {
        let c = *self.comp_index.get(comp)?;
        self.index.get(&(c, aut as u32)).copied()
    }

    /// The automaton valuation of a composition state under the scope.
    pub fn valuation(&self, c: &[GroupState]) -> u64 {
        let mut v = 0u64;
        let mut add = |g: usize| {
            for r in self.comp.group_regions(c, g) {
                v |= self.ap_of_region[r];
            }
        };
        match self.scope {
            Scope::Team => (0..self.comp.num_groups()).for_each(&mut add),
            Scope::Group(g) => add(g),
        }
        v
    }

    fn intern(&mut self, c: GlobalState, a: usize) -> u32 {
        let cid = match self.comp_index.get(&c) {
            Some(&cid) => cid,
            None => {
                let cid = self.comps.len() as u32;
                self.comps.push(c.clone());
                self.comp_index.insert(c, cid);
                cid
            }
        };
        let key = (cid, a as u32);
        if let Some(&id) = self.index.get(&key) {
            return id;
        }
        let id = self.states.len() as u32;
        self.states.push(key);
        self.index.insert(key, id);
        id
    }

    /// The edges of `id` as (step, target composition state, target automaton
    /// state, marks), without generating anything.
    fn raw_successors(&self, id: u32) -> Vec<(Step, GlobalState, usize, Marks)> {
        let c = self.comp_state(id);
        let a = self.aut_state(id);
        let val = self.valuation(c);
        let edges: Vec<_> = self.tgba.edges[a].iter().filter(|e| e.label.matches(val)).collect();
        if edges.is_empty() {
            return Vec::new();
        }
        let mut disabled: Marks = 0;
        for g in 0..self.comp.num_groups() {
            if !self.comp.enabled(c, g) {
                disabled |= 1u128 << g;
            }
        }
        let aut_mask = low_mask(self.num_aut_acc);
        let mut out = Vec::new();
        for (step, t) in self.comp.successors(c) {
            let fair = match step.group() {
                Some(g) => disabled | (1u128 << g),
                None => disabled,
            }
            .checked_shl(self.num_aut_acc as u32)
            .unwrap_or(0);
            for e in &edges {
                let marks = (e.acc as u128 & aut_mask) | fair;
                out.push((step.clone(), t.clone(), e.dst, marks));
            }
        }
        out
    }

    /// The edges of `id`, generating their targets.
    pub fn successors(&mut self, id: u32) -> Vec<ProductEdge> {
        self.raw_successors(id).into_iter().map(|(step, c, a, marks)| ProductEdge { step, dst: self.intern(c, a), marks }).collect()
    }

    /// The edges of `id` whose targets were already generated.
    pub fn known_successors(&self, id: u32) -> Vec<ProductEdge> {
        self.raw_successors(id)
            .into_iter()
            .filter_map(|(step, c, a, marks)| self.find(&c, a).map(|dst| ProductEdge { step, dst, marks }))
            .collect()
    }
}

/// The marks `0 .. n` (all 128 when `n >= 128`).
fn low_mask(n: usize) -> Marks {
    if n >= 128 {
        u128::MAX
    } else {
        (1u128 << n) - 1
    }
}
