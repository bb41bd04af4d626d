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
//! interned (numbered in the order they are first generated): composition
//! states in packed form (`skeleton::compose::StateStore`, one `u32` code per
//! group), a product state as a (composition id, automaton state) pair,
//! indexed directly for small automata. Successors are generated into reused
//! buffers; the search's fast path (`Product::push_successors`) builds no
//! [`Step`].

use crate::automata::tgba::Cube;
use crate::automata::Tgba;
use crate::limits::vec_bytes;
use crate::skeleton::compose::{PackedStep, StateStore};
use crate::skeleton::{Composition, GlobalState, GroupState, Scope, Step};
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
    fixed: Fixed<'c, 'a>,
    table: Table,
    scratch: Scratch,
}

/// What does not change during the search.
struct Fixed<'c, 'a> {
    comp: &'c Composition<'a>,
    scope: Scope,
    num_aut_acc: usize,
    initial_aut: u32,
    /// The groups whose regions the automaton reads.
    scope_groups: std::ops::Range<usize>,
    /// Per region: the automaton propositions naming it.
    ap_of_region: Vec<u64>,
    /// Per group and code: the automaton propositions true there.
    ap_of_code: Vec<Vec<u64>>,
    /// Per automaton state: its edges as (label, target, masked marks).
    aut_edges: Vec<Vec<(Cube, u32, Marks)>>,
}

/// The generated states: composition states are interned in packed form
/// (`skeleton::compose::StateStore`), a product state is a pair of a
/// composition id and an automaton state.
struct Table {
    comps: StateStore,
    /// Per product id: (composition id, automaton state).
    states: Vec<[u32; 2]>,
    /// With few automaton states: per composition id times automaton
    /// states, the product id or `NONE`.
    direct: Vec<u32>,
    /// With many automaton states: the product states keyed by the pair.
    pairs: Option<StateStore>,
    num_aut: usize,
}

const NONE: u32 = u32::MAX;
/// Automata up to this size index product states directly.
const DIRECT_AUT: usize = 8;

/// Reused buffers.
#[derive(Default)]
struct Scratch {
    cur: Vec<u32>,
    buf: Vec<u32>,
    edges: Vec<(u32, Marks)>,
}

impl Table {
    fn find_pair(&self, cid: u32, a: u32) -> Option<u32> {
        match &self.pairs {
            Some(p) => p.find(&[cid, a]),
            None => self.direct.get(cid as usize * self.num_aut + a as usize).copied().filter(|&id| id != NONE),
        }
    }

    /// The id of the product state (c, a), generating it if new.
    fn intern(&mut self, c: &[u32], a: u32) -> u32 {
        let Some((cid, new_comp)) = self.comps.intern(c) else {
            return NONE;
        };
        if new_comp && self.pairs.is_none() {
            self.direct.resize(self.direct.len() + self.num_aut, NONE);
        }
        let next = self.states.len() as u32;
        match &mut self.pairs {
            Some(p) => match p.intern(&[cid, a]) {
                Some((id, true)) => {
                    self.states.push([cid, a]);
                    id
                }
                Some((id, false)) => id,
                None => NONE,
            },
            None => {
                let slot = &mut self.direct[cid as usize * self.num_aut + a as usize];
                if *slot == NONE {
                    *slot = next;
                    self.states.push([cid, a]);
                }
                *slot
            }
        }
    }
}

impl Fixed<'_, '_> {
    /// The automaton valuation of a packed composition state.
    fn valuation(&self, c: &[u32]) -> u64 {
        self.scope_groups.clone().fold(0, |v, g| v | self.ap_of_code[g][c[g] as usize])
    }

    /// Calls `f(step, target composition state, target automaton state,
    /// marks)` for every edge of (c, a), composition steps in their order,
    /// then automaton edges in theirs.
    fn expand(
        &self,
        c: &[u32],
        a: usize,
        buf: &mut Vec<u32>,
        edges: &mut Vec<(u32, Marks)>,
        mut f: impl FnMut(PackedStep, &[u32], u32, Marks),
    ) {
        let val = self.valuation(c);
        edges.clear();
        edges.extend(self.aut_edges[a].iter().filter(|(l, _, _)| l.matches(val)).map(|&(_, d, m)| (d, m)));
        if edges.is_empty() {
            return;
        }
        let mut disabled: Marks = 0;
        for (g, &code) in c.iter().enumerate() {
            if !self.comp.code_enabled(g, code) {
                disabled |= 1u128 << g;
            }
        }
        let shift = self.num_aut_acc as u32;
        self.comp.packed_successors(c, buf, |step, t| {
            let fair = match step.group() {
                Some(g) => disabled | (1u128 << g),
                None => disabled,
            }
            .checked_shl(shift)
            .unwrap_or(0);
            for &(d, m) in edges.iter() {
                f(step, t, d, m | fair);
            }
        });
    }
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
        if tgba.initial >= n || tgba.edges.iter().flatten().any(|e| e.dst >= n) || n >= NONE as usize {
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
        let ap_of_code = (0..comp.num_groups())
            .map(|g| (0..comp.num_codes(g) as u32).map(|c| comp.code_regions(g, c).iter().fold(0, |v, &r| v | ap_of_region[r])).collect())
            .collect();
        let scope_groups = match scope {
            Scope::Team => 0..comp.num_groups(),
            Scope::Group(g) => g..g + 1,
        };
        let aut_mask = low_mask(num_aut_acc);
        let aut_edges =
            tgba.edges.iter().map(|es| es.iter().map(|e| (e.label, e.dst as u32, e.acc as u128 & aut_mask)).collect()).collect();
        let num_aut = n.max(1);
        let table = Table {
            comps: StateStore::new(comp.num_groups()),
            states: Vec::new(),
            direct: Vec::new(),
            pairs: (num_aut > DIRECT_AUT).then(|| StateStore::new(2)),
            num_aut,
        };
        Ok(Product {
            fixed: Fixed { comp, scope, num_aut_acc, initial_aut: tgba.initial as u32, scope_groups, ap_of_region, ap_of_code, aut_edges },
            table,
            scratch: Scratch::default(),
        })
    }

    pub fn composition(&self) -> &'c Composition<'a> {
        self.fixed.comp
    }

    pub fn scope(&self) -> Scope {
        self.fixed.scope
    }

    /// Every mark: the automaton's sets and one fairness set per group.
    pub fn all_marks(&self) -> Marks {
        low_mask(self.fixed.num_aut_acc + self.fixed.comp.num_groups())
    }

    /// The automaton's part of `marks`.
    pub fn automaton_marks(&self, marks: Marks) -> u64 {
        (marks & low_mask(self.fixed.num_aut_acc.min(64))) as u64
    }

    /// Number of product states generated so far.
    pub fn num_states(&self) -> usize {
        self.table.states.len()
    }

    /// Bytes held by the table of generated states.
    pub fn bytes(&self) -> usize {
        let t = &self.table;
        t.comps.bytes() + vec_bytes(&t.states) + vec_bytes(&t.direct) + t.pairs.as_ref().map_or(0, |p| p.bytes())
    }

    /// The initial product state's id (generated on first call).
    pub fn initial(&mut self) -> u32 {
        let c = self.fixed.comp.packed_initial();
        self.table.intern(&c, self.fixed.initial_aut)
    }

    /// The composition state of product state `id`.
    pub fn comp_state(&self, id: u32) -> GlobalState {
        self.fixed.comp.decode(self.table.comps.get(self.table.states[id as usize][0]))
    }

    pub fn aut_state(&self, id: u32) -> usize {
        self.table.states[id as usize][1] as usize
    }

    /// The id of an already generated state, if any.
    pub fn find(&self, comp: &GlobalState, aut: usize) -> Option<u32> {
        let c = self.fixed.comp.encode(comp)?;
        let cid = self.table.comps.find(&c)?;
        self.table.find_pair(cid, u32::try_from(aut).ok().filter(|&a| (a as usize) < self.table.num_aut)?)
    }

    /// The automaton valuation of a composition state under the scope.
    pub fn valuation(&self, c: &[GroupState]) -> u64 {
        let comp = self.fixed.comp;
        self.fixed.scope_groups.clone().flat_map(|g| comp.group_regions(c, g)).fold(0, |v, r| v | self.fixed.ap_of_region[r])
    }

    /// The edges of `id`, generating their targets.
    pub fn successors(&mut self, id: u32) -> Vec<ProductEdge> {
        let mut out = Vec::new();
        let [cid, a] = self.table.states[id as usize];
        let mut sc = std::mem::take(&mut self.scratch);
        sc.cur.clear();
        sc.cur.extend_from_slice(self.table.comps.get(cid));
        let (fixed, table) = (&self.fixed, &mut self.table);
        fixed.expand(&sc.cur, a as usize, &mut sc.buf, &mut sc.edges, |step, t, d, marks| {
            out.push(ProductEdge { step: fixed.comp.unpack_step(step), dst: table.intern(t, d), marks });
        });
        self.scratch = sc;
        out
    }

    /// The edges of `id` as (target id, marks), generating their targets,
    /// appended to `out`; returns how many. As [`Self::successors`] without
    /// the steps.
    pub(crate) fn push_successors(&mut self, id: u32, out: &mut Vec<(u32, Marks)>) -> usize {
        let before = out.len();
        let [cid, a] = self.table.states[id as usize];
        let mut sc = std::mem::take(&mut self.scratch);
        sc.cur.clear();
        sc.cur.extend_from_slice(self.table.comps.get(cid));
        let (fixed, table) = (&self.fixed, &mut self.table);
        fixed.expand(&sc.cur, a as usize, &mut sc.buf, &mut sc.edges, |_, t, d, marks| out.push((table.intern(t, d), marks)));
        self.scratch = sc;
        out.len() - before
    }

    /// The edges of `id` whose targets were already generated.
    pub fn known_successors(&self, id: u32) -> Vec<ProductEdge> {
        let mut out = Vec::new();
        let [cid, a] = self.table.states[id as usize];
        let cur = self.table.comps.get(cid).to_vec();
        let (mut buf, mut edges) = (Vec::new(), Vec::new());
        let (fixed, table) = (&self.fixed, &self.table);
        fixed.expand(&cur, a as usize, &mut buf, &mut edges, |step, t, d, marks| {
            if let Some(dst) = table.comps.find(t).and_then(|c| table.find_pair(c, d)) {
                out.push(ProductEdge { step: fixed.comp.unpack_step(step), dst, marks });
            }
        });
        out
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
