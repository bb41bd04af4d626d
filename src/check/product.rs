//! The synchronous product of the composition (`skeleton::compose`) with a
//! TGBA, built on the fly, with the weak-fairness acceptance sets added.
//!
//! A product state is a composition state and an automaton state. From
//! `(c, a)` there is an edge to `(c', a')` for every composition step
//! `c -> c'` and every automaton edge `a -> a'` whose label holds in the
//! valuation of `c` (the state the edge leaves), so the word read is the
//! sequence of valuations along the run. The automaton's propositions are
//! region names and group atoms (`check::atoms`), mapped to indices once: a
//! group's code carries the bits of the regions it occupies and of the
//! group atoms naming it and one of those regions. A group atom thus makes
//! its group's steps that enter or leave its region visible (C2 below), and
//! no other group's.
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
//!
//! # Partial-order reduction
//!
//! [`Product::with_partial_order`] makes the search expand, where it can, an
//! *ample set* instead of every step: all the steps of one group. This is
//! the ample-set method of Peled ("All from one, one for all: on model
//! checking using representatives", CAV 1993; "Combining partial order
//! reductions with on-the-fly model-checking", CAV 1994), with the
//! conditions C0-C3 of Clarke, Grumberg and Peled's *Model Checking*
//! (ch. 10), applied to the product as SPIN applies it to the product with
//! a never claim (Holzmann and Peled, "An improvement in formal
//! verification", FORTE 1994). It is sound for stutter-invariant
//! properties only; `check::formula` uses it for formulas without X.
//!
//! Why one group's steps form an ample set here. In the composition
//! (docs/plan-format.md, rules 1 to 5) a group's state changes only by its
//! own steps and by a barrier release, and a release only ever *enables*
//! the groups it frees, which had no step before. So no step of another
//! group enables or disables a step of group `g`, and two steps of
//! different groups commute: in either order they reach the same state
//! (two arrivals at one barrier leave it complete or not alike; which one
//! completes it does not change the state). Hence:
//!
//! - C0: the set is empty only when the group cannot step; we only choose
//!   a group that can.
//! - C1: every step dependent on the set is a step of `g`, and `g`'s
//!   enabled steps stay exactly these until `g` steps.
//! - C2 (invisibility), when another group can step too: every step of
//!   `g` from its current code leaves `g`'s own share of the valuation
//!   unchanged (`quiet`), hence the whole valuation whatever the other
//!   groups do (a release changes a waiting flag, never a region). For a
//!   robot formula every group but the one read is invisible.
//! - C3 (cycle proviso), in a static form (the "static" provisos of
//!   Kurshan, Levin, Minea, Peled and Yenigün, "Static partial order
//!   reduction", TACAS 1998, break every local cycle at chosen places; here
//!   with a ranking argument): each group has *home* codes
//!   (`Composition::home_codes`) that meet every cycle of its local moves,
//!   releases included, and none of which is a waiting code; a group at
//!   home is never an ample set. Let the rank of a code be the length of
//!   the longest chain of local moves from it that does not leave a home
//!   code (finite, since homes break every cycle), and the rank of a state
//!   the sum over groups. An ample step moves a group that is away from
//!   home along a local move, and may release waiting groups (a move out of
//!   a waiting code, which is never home): every rank involved drops, so
//!   the state's rank drops. A cycle of the reduced graph cannot drop for
//!   ever, so it has a fully expanded state. Unlike the stack proviso of
//!   Holzmann and Peled, this does not depend on the search order, and it
//!   does not fully expand a state only because the search came back to it
//!   (on 8 independent 6-region loops it explores 10,583 product states
//!   where the stack proviso explored more than 5,000,000). Codes with a
//!   visible step are made homes first: they are never in an ample set
//!   anyway, so they break cycles for free.
//!
//! Resources (docs/plan-format.md, rule 8). A departure through a
//! resource is possible only while fewer groups than its capacity are
//! MOVING through it, so the departures and arrivals through a resource
//! can enable and disable other groups' departures: the independence above
//! fails for them. Such steps (`Composition::code_locks`) are treated as
//! visible, so never in an ample set. Every other step neither takes nor
//! gives back a resource, hence cannot change whether another group may
//! depart, and no other group's step can enable or disable it (its
//! departures pass through no resource, an arrival is always possible):
//! C1 and the rest of the argument hold as stated. The fairness sets ask
//! whether a group is able to step by its own state (`code_enabled`): a
//! group that only a lock holds back is not disabled, so a fair run lets it
//! through eventually (rule 8: locks are granted fairly), and the argument
//! above, which only ever used a group's own state, is unchanged.
//!
//! Weak fairness. Partial-order reduction does not in general preserve
//! fair runs (Peled, "Partial order reduction: linear and branching
//! temporal logics and process algebras", DIMACS 1996, discusses why), so
//! here is the argument for this model. Take a fair accepting run `r` of
//! the full product. Under weak fairness a group that can step does step
//! later in `r` (nobody else can disable it), so from any state the first
//! step of the ample group `g` in `r` is in the ample set: the
//! construction of the book's proof only ever moves a later step of `r`
//! forward and never inserts one, and by C3 every step is moved
//! eventually (a step that stays enabled and is never taken would be
//! postponed along a reduced cycle without a fully expanded state). The reduced run is therefore a reordering of `r` by
//! commuting steps of different groups: every group makes the same steps,
//! the barrier rounds (a round completes when each participant has made
//! its k-th arrival) are the same, so a group steps infinitely often in
//! one run iff in the other, and one that stops waits at the same barrier
//! forever in both. By C2 the two words are stutter equivalent, so the
//! automaton accepts both. The reduced graph is finite, so the reduced run
//! ends in one of its SCCs carrying every mark, which the search finds.
//! Conversely the reduced graph is a subgraph of the full one: a cycle it
//! finds is a real fair accepting cycle, and its lasso is replayed anyway.

use crate::automata::tgba::Cube;
use crate::automata::Tgba;
use crate::check::atoms::Prop;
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
    /// An automaton proposition that names no region (or, for a group
    /// atom, no single group or no region).
    UnknownProposition(String),
    /// A group atom of another group than the one a robot formula reads.
    OutOfScope(String),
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
                write!(f, "the automaton reads proposition {p:?}, which names no region or group")
            }
            ProductError::OutOfScope(p) => write!(f, "the proposition {p:?} names a group the formula does not read"),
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
    /// With the partial-order reduction: per group and code, whether the
    /// group's steps from that code may form an ample set: every one of
    /// them is invisible (leaves the propositions the automaton reads
    /// unchanged, whatever the other groups do) and the code is not a home
    /// code (`Composition::home_codes`, the cycle proviso). `None`: every
    /// state is fully expanded.
    ample_ok: Option<Vec<Vec<bool>>>,
    /// With the symmetry reduction: the classes of interchangeable groups
    /// (`check::symmetry::classes`), each with the fairness marks of its
    /// members and the one mark that stands for them all.
    classes: Vec<(Vec<usize>, Marks, Marks)>,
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
    /// A successor's orbit representative, and the codes of one class.
    canon: Vec<u32>,
    sort: Vec<u32>,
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
        if !self.automaton_edges(c, a, edges) {
            return;
        }
        let disabled = self.disabled(c);
        self.comp.packed_successors(c, buf, |step, t| {
            let fair = self.fairness(disabled, step);
            for &(d, m) in edges.iter() {
                f(step, t, d, m | fair);
            }
        });
    }

    /// The automaton edges of `a` whose label holds in `c`, as (target,
    /// marks), into `edges`; whether there is any.
    fn automaton_edges(&self, c: &[u32], a: usize, edges: &mut Vec<(u32, Marks)>) -> bool {
        let val = self.valuation(c);
        edges.clear();
        edges.extend(self.aut_edges[a].iter().filter(|(l, _, _)| l.matches(val)).map(|&(_, d, m)| (d, m)));
        !edges.is_empty()
    }

    /// The groups that cannot step in `c`, one bit each.
    fn disabled(&self, c: &[u32]) -> Marks {
        let mut disabled: Marks = 0;
        // Fairness asks whether a group is able to step as far as its own
        // state goes: a lock only defers it (rule 8), it is not disabled.
        for (g, &code) in c.iter().enumerate() {
            if !self.comp.code_enabled(g, code) {
                disabled |= 1u128 << g;
            }
        }
        disabled
    }

    /// The orbit representative of a packed state: the codes of each class
    /// sorted (no change without the symmetry reduction); `tmp` is scratch.
    fn canonical(&self, c: &mut [u32], tmp: &mut Vec<u32>) {
        for (class, _, _) in &self.classes {
            tmp.clear();
            tmp.extend(class.iter().map(|&g| c[g]));
            tmp.sort_unstable();
            for (&g, &x) in class.iter().zip(tmp.iter()) {
                c[g] = x;
            }
        }
    }

    /// `marks` with each class's fairness marks merged into its one mark.
    fn merge(&self, mut marks: Marks) -> Marks {
        for &(_, members, first) in &self.classes {
            if marks & members != 0 {
                marks = (marks & !members) | first;
            }
        }
        marks
    }

    /// The fairness marks of `step` from a state whose disabled groups are
    /// `disabled`: the stepping group's set and every disabled group's.
    fn fairness(&self, disabled: Marks, step: PackedStep) -> Marks {
        match step.group() {
            Some(g) => disabled | (1u128 << g),
            None => disabled,
        }
        .checked_shl(self.num_aut_acc as u32)
        .unwrap_or(0)
    }
}

impl<'c, 'a> Product<'c, 'a> {
    pub fn new<S: AsRef<str>>(comp: &'c Composition<'a>, tgba: &'c Tgba, region_names: &[S], scope: Scope) -> Result<Self, ProductError> {
        let n = comp.num_groups();
        let missing = match scope {
            Scope::Team => None,
            Scope::Group(g) => (g >= n).then_some(g),
            Scope::Groups(first, end) => (first >= end || end > n).then_some(end),
        };
        if let Some(g) = missing {
            return Err(ProductError::NoSuchGroup(g));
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
        // Per group: the bits of the group atoms naming it, by region.
        let mut ap_of_group_region = vec![Vec::<(usize, u64)>::new(); comp.num_groups()];
        for (i, ap) in tgba.aps.iter().enumerate() {
            match crate::check::atoms::resolve(comp, region_names, ap, scope) {
                Some(Prop::Region(r)) => ap_of_region[r] |= 1u64 << i,
                Some(Prop::Group { group, region }) => {
                    if !scope.reads(group) {
                        return Err(ProductError::OutOfScope(ap.clone()));
                    }
                    ap_of_group_region[group].push((region, 1u64 << i));
                }
                None => return Err(ProductError::UnknownProposition(ap.clone())),
            }
        }
        let ap_of_code = (0..comp.num_groups())
            .map(|g| {
                (0..comp.num_codes(g) as u32)
                    .map(|c| {
                        let regions = comp.code_regions(g, c);
                        let own = ap_of_group_region[g].iter().filter(|(r, _)| regions.contains(r)).fold(0, |v, (_, b)| v | b);
                        regions.iter().fold(own, |v, &r| v | ap_of_region[r])
                    })
                    .collect()
            })
            .collect();
        let scope_groups = scope.range(comp.num_groups());
        Ok(Self::assemble(comp, tgba, scope, scope_groups, ap_of_region, ap_of_code))
    }

    /// The product of the composition with the automaton of `F G w`, where
    /// `w` holds when group `g` waits at a barrier: its fair accepting
    /// cycles are the runs, weakly fair to every group, on which `g` waits
    /// forever from some point on (starvation). With the partial-order
    /// reduction, where a step is visible when it can change whether `g`
    /// waits: `g`'s arrival at a state with a barrier, and any group's
    /// arrival at a state carrying a barrier of `g` (it may release `g`).
    pub fn starvation(comp: &'c Composition<'a>, g: usize) -> Result<Self, ProductError> {
        if g >= comp.num_groups() {
            return Err(ProductError::NoSuchGroup(g));
        }
        if 1 + comp.num_groups() > MAX_MARKS {
            return Err(ProductError::TooManyMarks { automaton: 1, groups: comp.num_groups() });
        }
        let w = Cube { pos: 1, neg: 0 };
        let any = Cube { pos: 0, neg: 0 };
        let edge = |dst, label, acc| crate::automata::Edge { dst, label, acc };
        let tgba = Tgba {
            aps: vec!["waiting".into()],
            initial: 0,
            num_acc: 1,
            edges: vec![vec![edge(0, any, 0), edge(1, w, 0)], vec![edge(1, w, 1)]],
        };
        let waits = |code: u32| matches!(comp.code_state(g, code), GroupState::At { waiting: true, .. });
        let ap_of_code =
            (0..comp.num_groups()).map(|h| (0..comp.num_codes(h) as u32).map(|c| (h == g && waits(c)) as u64).collect()).collect();
        let product = Self::assemble(comp, &tgba, Scope::Group(g), g..g + 1, vec![0; comp.num_regions()], ap_of_code);
        let labels_of_g: Vec<usize> = (0..comp.group(g).lts.states.len()).filter_map(|q| comp.global_label(g, q)).collect();
        let quiet: Vec<Vec<bool>> = (0..comp.num_groups())
            .map(|h| {
                (0..comp.num_codes(h) as u32)
                    .map(|code| match comp.code_state(h, code) {
                        GroupState::At { .. } => true,
                        GroupState::Moving { to, .. } => match comp.global_label(h, to as usize) {
                            None => true,
                            Some(l) => h != g && !labels_of_g.contains(&l),
                        },
                    })
                    .collect()
            })
            .collect();
        Ok(product.reduced_by(quiet))
    }

    fn assemble(
        comp: &'c Composition<'a>,
        tgba: &Tgba,
        scope: Scope,
        scope_groups: std::ops::Range<usize>,
        ap_of_region: Vec<u64>,
        ap_of_code: Vec<Vec<u64>>,
    ) -> Self {
        let num_aut_acc = tgba.num_acc;
        let n = tgba.num_states();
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
        Product {
            fixed: Fixed {
                comp,
                scope,
                num_aut_acc,
                initial_aut: tgba.initial as u32,
                scope_groups,
                ap_of_region,
                ap_of_code,
                aut_edges,
                ample_ok: None,
                classes: Vec::new(),
            },
            table,
            scratch: Scratch::default(),
        }
    }

    /// The same product, explored with the partial-order reduction (see the
    /// module doc): only sound for a stutter-invariant property, such as
    /// any formula without X. Call before the first state is generated.
    pub fn with_partial_order(self) -> Self {
        let f = &self.fixed;
        let comp = f.comp;
        let quiet: Vec<Vec<bool>> = (0..comp.num_groups())
            .map(|g| {
                (0..comp.num_codes(g) as u32)
                    .map(|code| {
                        !f.scope_groups.contains(&g)
                            || comp.local_moves(g, code).iter().all(|&d| f.ap_of_code[g][code as usize] == f.ap_of_code[g][d as usize])
                    })
                    .collect()
            })
            .collect();
        self.reduced_by(quiet)
    }

    /// The partial-order reduction with `quiet` (per group and code: every
    /// step from it is invisible) and the home codes it implies.
    fn reduced_by(mut self, mut quiet: Vec<Vec<bool>>) -> Self {
        // A step that takes or gives back a resource can enable or disable
        // another group's departure: never in an ample set.
        let comp = self.fixed.comp;
        for (g, q) in quiet.iter_mut().enumerate() {
            for (code, quiet) in q.iter_mut().enumerate() {
                *quiet &= !comp.code_locks(g, code as u32);
            }
        }
        let home = homes(self.fixed.comp, &quiet);
        let ample_ok = quiet.iter().zip(&home).map(|(q, h)| q.iter().zip(h).map(|(&q, &h)| q && !h).collect()).collect();
        self.fixed.ample_ok = Some(ample_ok);
        self
    }

    pub fn composition(&self) -> &'c Composition<'a> {
        self.fixed.comp
    }

    pub fn scope(&self) -> Scope {
        self.fixed.scope
    }

    /// The same product over orbit representatives (see `check::symmetry`,
    /// "Formulas under weak fairness"): every state the search generates is
    /// canonical (the codes of each class of interchangeable groups
    /// sorted), and the fairness sets of a class are merged into one that
    /// holds where some member steps or is disabled. The classes must leave
    /// the propositions read unchanged when their members are permuted
    /// (team-level formulas; for `Self::starvation` of g, classes without
    /// g), and only an empty answer is meaningful: a fair
    /// accepting run of the composition projects onto an accepting run here,
    /// not conversely. Call before the first state is generated.
    pub fn with_symmetry(mut self, classes: &[Vec<usize>]) -> Self {
        let shift = self.fixed.num_aut_acc;
        self.fixed.classes = classes
            .iter()
            .filter(|c| c.len() >= 2)
            .map(|c| {
                let members = c.iter().fold(0, |m, &g| m | 1u128 << (g + shift));
                (c.clone(), members, 1u128 << (c[0] + shift))
            })
            .collect();
        self
    }

    /// Every mark: the automaton's sets and one fairness set per group (per
    /// class under the symmetry reduction).
    pub fn all_marks(&self) -> Marks {
        let merged = self.fixed.classes.iter().fold(0, |m, &(_, members, first)| m | (members & !first));
        low_mask(self.fixed.num_aut_acc + self.fixed.comp.num_groups()) & !merged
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
        let mut c = self.fixed.comp.packed_initial();
        self.fixed.canonical(&mut c, &mut Vec::new());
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
    /// the steps. With the partial-order reduction, the edges of an ample
    /// set when there is one.
    pub(crate) fn push_successors(&mut self, id: u32, out: &mut Vec<(u32, Marks)>) -> usize {
        let before = out.len();
        let [cid, a] = self.table.states[id as usize];
        let mut sc = std::mem::take(&mut self.scratch);
        sc.cur.clear();
        sc.cur.extend_from_slice(self.table.comps.get(cid));
        let (fixed, table) = (&self.fixed, &mut self.table);
        if !fixed.automaton_edges(&sc.cur, a as usize, &mut sc.edges) {
            self.scratch = sc;
            return 0;
        }
        let ample = fixed.ample_ok.as_ref().and_then(|ok| ample_group(fixed.comp, ok, &sc.cur));
        let disabled = fixed.disabled(&sc.cur);
        let (canon, sort, edges) = (&mut sc.canon, &mut sc.sort, &sc.edges);
        let mut push = |t: &[u32], d: u32, marks: Marks| {
            if fixed.classes.is_empty() {
                out.push((table.intern(t, d), marks));
            } else {
                canon.clear();
                canon.extend_from_slice(t);
                fixed.canonical(canon, sort);
                out.push((table.intern(canon, d), fixed.merge(marks)));
            }
        };
        // The edges of every step: composition steps in their order, then automaton edges in theirs (as `expand`).
        let each = |step: PackedStep, t: &[u32]| {
            let fair = fixed.fairness(disabled, step);
            for &(d, m) in edges.iter() {
                push(t, d, m | fair);
            }
        };
        match ample {
            Some(g) => fixed.comp.packed_group_successors(&sc.cur, g, &mut sc.buf, each),
            None => fixed.comp.packed_successors(&sc.cur, &mut sc.buf, each),
        }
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

/// The group whose steps form an ample set of the composition state `cur`
/// (which has automaton edges); `None` when it must be fully expanded. An ample set is
/// every step of one group that can step, while another can too, when every
/// such step is invisible and the group is away from home (`ample_ok`; the
/// cycle proviso, see the module doc). Groups with fewer steps are
/// preferred, then the lower index.
fn ample_group(comp: &Composition<'_>, ample_ok: &[Vec<bool>], cur: &[u32]) -> Option<usize> {
    let mut enabled = 0;
    let mut best: Option<(u32, usize)> = None;
    for (g, &code) in cur.iter().enumerate() {
        if comp.packed_enabled(cur, g) {
            enabled += 1;
            if ample_ok[g][code as usize] {
                let key = (comp.code_steps(g, code), g);
                if best.is_none_or(|b| key < b) {
                    best = Some(key);
                }
            }
        }
    }
    best.filter(|_| enabled >= 2).map(|(_, g)| g)
}

/// Per group, its home codes (`Composition::home_codes`), every code with a
/// visible step among them: such a code is never in an ample set anyway.
fn homes(comp: &Composition<'_>, quiet: &[Vec<bool>]) -> Vec<Vec<bool>> {
    (0..comp.num_groups())
        .map(|g| {
            let visible: Vec<bool> = quiet[g].iter().map(|q| !q).collect();
            comp.home_codes(g, &visible)
        })
        .collect()
}

/// The marks `0 .. n` (all 128 when `n >= 128`).
fn low_mask(n: usize) -> Marks {
    if n >= 128 {
        u128::MAX
    } else {
        (1u128 << n) - 1
    }
}
