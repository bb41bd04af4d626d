//! The asynchronous composition of group controllers with sync barriers, built
//! on the fly (docs/plan-format.md, "Execution semantics", rules 1 to 5).
//!
//! A global state holds, per group, either AT a controller state (waiting at
//! its barrier, or free) or MOVING along one transition. A step is one group's
//! departure or arrival; an arrival that completes a barrier releases every
//! participant of that label atomically, in the same step. A global state in
//! which no group can step is a deadlock and gets a single self-loop
//! ([`Step::Stutter`]), so that every run is infinite, as in SPIN.
//!
//! This module knows nothing of formulas or automata: it answers
//! "what are the successors", "who is enabled" and "which regions are true".
//! The lasso re-checker (`check::replay`) deliberately does not use it.
//!
//! For the explicit-state searches there is also a packed form, crate
//! internal: one `u32` code per group, successors generated into a reused
//! buffer by table lookups (`packed_successors`, in the same order as
//! [`Composition::successors`]), and a `StateStore` interning packed states
//! to dense ids.

use crate::plan::{Group, Roster, Team};
use std::fmt;

/// What one group is doing in a global state. Indices are controller state
/// indices of that group's [`crate::plan::Lts`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum GroupState {
    /// AT `state`; `waiting` is true while the group waits at the barrier of
    /// the state's sync label (never true for a state without a label).
    At { state: u32, waiting: bool },
    /// MOVING along the transition `from -> to`.
    Moving { from: u32, to: u32 },
}

/// A global state: one [`GroupState`] per group, in composition order.
pub type GlobalState = Vec<GroupState>;

/// One step of the composition.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Step {
    /// Group `group` leaves `from` towards `to`.
    Depart { group: usize, from: usize, to: usize },
    /// Group `group` arrives at `to`; `released` (sorted) are the groups the
    /// arrival released from their barrier (empty when it completed none;
    /// it contains `group` itself when `group` was released at once).
    Arrive { group: usize, from: usize, to: usize, released: Vec<usize> },
    /// The self-loop of a deadlock state: no group steps.
    Stutter,
}

impl Step {
    /// The group that steps, `None` for the deadlock self-loop.
    pub fn group(&self) -> Option<usize> {
        match self {
            Step::Depart { group, .. } | Step::Arrive { group, .. } => Some(*group),
            Step::Stutter => None,
        }
    }
}

/// Whose propositions a formula reads: the whole composition's (team and
/// top-level formulas) or one group's (robot formulas).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Scope {
    Team,
    Group(usize),
    /// The groups `first .. end` of the composition: one team's formulas
    /// when resources couple it with other teams (docs/plan-format.md,
    /// rule 8), composed together.
    Groups(usize, usize),
}

impl Scope {
    /// Whether the scope reads group `g`'s regions.
    pub fn reads(self, g: usize) -> bool {
        match self {
            Scope::Team => true,
            Scope::Group(h) => g == h,
            Scope::Groups(first, end) => (first..end).contains(&g),
        }
    }

    /// The groups read, of a composition of `n` groups.
    pub fn range(self, n: usize) -> std::ops::Range<usize> {
        match self {
            Scope::Team => 0..n,
            Scope::Group(g) => g..g + 1,
            Scope::Groups(first, end) => first..end.min(n),
        }
    }
}

/// A malformed team (only possible for hand-built values: the plan loader
/// validates the same indices).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CompositionError {
    pub group: String,
    pub reason: String,
}

impl fmt::Display for CompositionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "group {}: {}", self.group, self.reason)
    }
}

impl std::error::Error for CompositionError {}

/// The composition of the groups of one or several teams.
///
/// Sync labels are per team: groups of different teams never share a
/// barrier. Groups are numbered in the order of the teams, then of each
/// team's `groups`.
#[derive(Clone, Debug)]
pub struct Composition<'a> {
    groups: Vec<&'a Group>,
    /// Per group: the name its states are listed under: the group's name,
    /// or `team/group` when the composition has several teams (group names
    /// are unique only within a team).
    keys: Vec<String>,
    /// The teams and groups composed, with each global sync label's
    /// participants (a team's name is read for group atoms,
    /// `team.group@region`).
    roster: Roster,
    num_regions: usize,
    /// Per group: the packed coding of its [`GroupState`]s.
    codecs: Vec<Codec>,
    /// Per resource (the teams' `resources`): its capacity.
    capacity: Vec<u32>,
    /// Whether some transition passes through a resource (else the locks
    /// are never consulted).
    locks: bool,
}

impl<'a> Composition<'a> {
    /// The composition of one team's groups.
    pub fn new(team: &'a Team, num_regions: usize) -> Result<Self, CompositionError> {
        Self::from_teams(&[team], num_regions)
    }

    /// The composition of the groups of several teams (the top-level spec).
    pub fn from_teams(teams: &[&'a Team], num_regions: usize) -> Result<Self, CompositionError> {
        for team in teams {
            for group in &team.groups {
                validate_group(group, team.sync_labels.len(), num_regions)?;
            }
        }
        let roster = Roster::of_teams(teams);
        let groups: Vec<&'a Group> = teams.iter().flat_map(|t| &t.groups).collect();
        let keys = roster
            .groups()
            .iter()
            .map(|g| if teams.len() > 1 { format!("{}/{}", roster.team(g.team).name, g.name) } else { g.name.clone() })
            .collect();
        let resources: &[crate::plan::Resource] = teams.first().map_or(&[], |t| &t.resources);
        let codecs: Vec<Codec> =
            groups.iter().zip(roster.groups()).map(|(g, e)| Codec::new(g, roster.team(e.team).labels.start, resources)).collect();
        let capacity = resources.iter().map(|r| r.capacity).collect();
        let locks = codecs.iter().any(|c| c.edge_resource.iter().any(|&r| r != NO_LABEL));
        Ok(Composition { groups, keys, roster, num_regions, codecs, capacity, locks })
    }

    /// The teams, groups and sync participants composed, numbered as here.
    pub fn roster(&self) -> &Roster {
        &self.roster
    }

    pub fn num_groups(&self) -> usize {
        self.groups.len()
    }

    /// The name group `g`'s state is listed under in a global state (see `keys`).
    pub fn group_key(&self, g: usize) -> &str {
        &self.keys[g]
    }

    pub fn num_regions(&self) -> usize {
        self.num_regions
    }

    /// The one group called `group` (of team `team` when given) among the
    /// groups `first` (a formula's own team's, when several teams are
    /// composed), else among all; `None` when none or several are.
    pub fn named_group(&self, team: Option<&str>, group: &str, first: std::ops::Range<usize>) -> Option<usize> {
        let named = |g: &usize| self.groups[*g].name == group && team.is_none_or(|t| t == self.roster.team_name_of_group(*g));
        let one = |found: Vec<usize>| (found.len() == 1).then(|| found[0]);
        one(first.filter(named).collect()).or_else(|| one((0..self.groups.len()).filter(named).collect()))
    }

    pub fn group(&self, g: usize) -> &'a Group {
        self.groups[g]
    }

    /// The sync label of controller state `q` of group `g`, if any, numbered
    /// over all teams (team offset plus the team's label index).
    pub fn global_label(&self, g: usize, q: usize) -> Option<usize> {
        self.label_of(g, q)
    }

    fn label_of(&self, g: usize, q: usize) -> Option<usize> {
        self.groups[g].lts.states[q].sync.map(|l| self.roster.global_label(self.roster.group(g).team, l))
    }

    /// The initial global state: every group AT its initial state (waiting
    /// when it carries a sync label), then every barrier that is already
    /// complete released.
    pub fn initial(&self) -> GlobalState {
        let mut s: GlobalState = self
            .groups
            .iter()
            .map(|gr| GroupState::At { state: gr.lts.initial as u32, waiting: gr.lts.states[gr.lts.initial].sync.is_some() })
            .collect();
        for label in 0..self.roster.num_labels() {
            self.release(&mut s, label);
        }
        s
    }

    /// Releases every participant of `label` if all of them wait at an
    /// `label` state; returns the released groups (sorted), or nothing.
    fn release(&self, s: &mut [GroupState], label: usize) -> Vec<usize> {
        let parts = self.roster.label_participants(label);
        let complete = !parts.is_empty()
            && parts.iter().all(|&g| match s[g] {
                GroupState::At { state, waiting: true } => self.label_of(g, state as usize) == Some(label),
                _ => false,
            });
        if !complete {
            return Vec::new();
        }
        for &g in parts {
            if let GroupState::At { waiting, .. } = &mut s[g] {
                *waiting = false;
            }
        }
        parts.to_vec()
    }

    /// Whether group `g` can step in `s`: it is MOVING (it can arrive), or it
    /// is AT a state it may leave (not waiting, with a successor).
    pub fn enabled(&self, s: &[GroupState], g: usize) -> bool {
        match s[g] {
            GroupState::Moving { .. } => true,
            GroupState::At { state, waiting } => {
                !waiting && self.groups[g].lts.succ[state as usize].iter().any(|&to| self.open(s, g, state as usize, to))
            }
        }
    }

    /// The resource group `g`'s transition `from -> to` passes through, if any.
    pub fn resource_of(&self, g: usize, from: usize, to: usize) -> Option<usize> {
        let codec = &self.codecs[g];
        let (lo, hi) = (codec.edge_base[from], codec.edge_base[from + 1]);
        (lo..hi)
            .find(|&e| codec.edge_to[e as usize] as usize == to)
            .map(|e| codec.edge_resource[e as usize])
            .filter(|&r| r != NO_LABEL)
            .map(|r| r as usize)
    }

    /// Whether some transition passes through a resource.
    pub fn has_locks(&self) -> bool {
        self.locks
    }

    /// The capacity of resource `k` (an index into the teams' `resources`).
    pub fn resource_capacity(&self, k: usize) -> u32 {
        self.capacity[k]
    }

    /// Whether group `g` may depart along `from -> to` in `s`: its resource,
    /// if any, is held by fewer groups than its capacity (rule 8).
    fn open(&self, s: &[GroupState], g: usize, from: usize, to: usize) -> bool {
        let Some(k) = self.resource_of(g, from, to).filter(|_| self.locks) else { return true };
        let held = (0..s.len())
            .filter(|&h| match s[h] {
                GroupState::Moving { from, to } => self.resource_of(h, from as usize, to as usize) == Some(k),
                GroupState::At { .. } => false,
            })
            .count();
        held < self.capacity[k] as usize
    }

    /// Whether group `g` is able to step by its own state, for weak
    /// fairness: MOVING, or AT a state with a successor and not waiting. A
    /// group that only a resource holds back (rule 8) is able: locks are
    /// granted fairly.
    pub fn ready(&self, s: &[GroupState], g: usize) -> bool {
        match s[g] {
            GroupState::Moving { .. } => true,
            GroupState::At { state, waiting } => !waiting && !self.groups[g].lts.succ[state as usize].is_empty(),
        }
    }

    /// Whether no group can step in `s`.
    pub fn is_deadlock(&self, s: &[GroupState]) -> bool {
        (0..self.groups.len()).all(|g| !self.enabled(s, g))
    }

    /// Every step from `s`, group by group, departures in successor order;
    /// a deadlock state has exactly the self-loop `(Stutter, s)`.
    pub fn successors(&self, s: &[GroupState]) -> Vec<(Step, GlobalState)> {
        let mut out = Vec::new();
        for g in 0..self.groups.len() {
            match s[g] {
                GroupState::At { state, waiting: false } => {
                    for &to in &self.groups[g].lts.succ[state as usize] {
                        if !self.open(s, g, state as usize, to) {
                            continue;
                        }
                        let mut t = s.to_vec();
                        t[g] = GroupState::Moving { from: state, to: to as u32 };
                        out.push((Step::Depart { group: g, from: state as usize, to }, t));
                    }
                }
                GroupState::At { waiting: true, .. } => {}
                GroupState::Moving { from, to } => {
                    let mut t = s.to_vec();
                    let label = self.label_of(g, to as usize);
                    t[g] = GroupState::At { state: to, waiting: label.is_some() };
                    let released = match label {
                        Some(l) => self.release(&mut t, l),
                        None => Vec::new(),
                    };
                    out.push((Step::Arrive { group: g, from: from as usize, to: to as usize, released }, t));
                }
            }
        }
        if out.is_empty() {
            out.push((Step::Stutter, s.to_vec()));
        }
        out
    }

    /// The regions group `g` occupies in `s`: `[r, r]` when AT, `[from, to]`
    /// when MOVING.
    pub fn group_regions(&self, s: &[GroupState], g: usize) -> [usize; 2] {
        let st = &self.groups[g].lts.states;
        match s[g] {
            GroupState::At { state, .. } => {
                let r = st[state as usize].region;
                [r, r]
            }
            GroupState::Moving { from, to } => [st[from as usize].region, st[to as usize].region],
        }
    }

    /// The true region propositions of `s` under `scope`, sorted, deduplicated.
    pub fn true_regions(&self, s: &[GroupState], scope: Scope) -> Vec<usize> {
        let mut out: Vec<usize> = scope.range(self.groups.len()).flat_map(|g| self.group_regions(s, g)).collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    /// The team-level valuation as a bit set over region indices (regions
    /// with index 64 or more are not represented; use [`Self::true_regions`]).
    pub fn region_valuation(&self, s: &[GroupState]) -> u64 {
        bits(&self.true_regions(s, Scope::Team))
    }

    /// Group `g`'s valuation as a bit set over region indices (see
    /// [`Self::region_valuation`] for regions beyond 63).
    pub fn group_region_valuation(&self, s: &[GroupState], g: usize) -> u64 {
        bits(&self.true_regions(s, Scope::Group(g)))
    }

    /// The certificate's lasso-state form of `s` (docs/certificate-format.md):
    /// every group AT or MOVING with its region(s), and the sorted true
    /// propositions under `scope`. A region index without a name is shown
    /// as `#<index>`.
    pub fn describe<S: AsRef<str>>(&self, s: &[GroupState], region_names: &[S], scope: Scope) -> GlobalStateView {
        let name = |r: usize| region_names.get(r).map(|n| n.as_ref().to_string()).unwrap_or_else(|| format!("#{r}"));
        let groups = (0..self.groups.len())
            .map(|g| {
                let gr = self.groups[g];
                let st = &gr.lts.states;
                match s[g] {
                    GroupState::At { state, waiting } => GroupView::At {
                        group: self.keys[g].clone(),
                        state: st[state as usize].name.clone(),
                        region: name(st[state as usize].region),
                        waiting,
                    },
                    GroupState::Moving { from, to } => GroupView::Moving {
                        group: self.keys[g].clone(),
                        from: st[from as usize].name.clone(),
                        to: st[to as usize].name.clone(),
                        regions: [name(st[from as usize].region), name(st[to as usize].region)],
                    },
                }
            })
            .collect();
        let mut true_props: Vec<String> = self.true_regions(s, scope).into_iter().map(name).collect();
        true_props.sort();
        GlobalStateView { groups, true_props }
    }
}

/// The packed coding of one group's [`GroupState`]s as `u32` codes: `2 q + w`
/// for AT state `q` (`w` = waiting), `2 n + m` for MOVING along the `m`-th
/// distinct transition (`n` controller states). Lookup tables per code and
/// per transition make a step a few array reads.
#[derive(Clone, Debug)]
struct Codec {
    /// Number of controller states.
    n: u32,
    /// Per controller state: the index of its first successor-list entry.
    edge_base: Vec<u32>,
    /// Per successor-list entry: the code of MOVING along it (entries with
    /// the same source and target share their code).
    depart_code: Vec<u32>,
    /// Per successor-list entry: its target.
    edge_to: Vec<u32>,
    /// Per code: the group state it stands for.
    decode: Vec<GroupState>,
    /// Per code: the regions occupied (see [`Composition::group_regions`]).
    regions: Vec<[usize; 2]>,
    /// Per code: whether the group can step (see [`Composition::enabled`]).
    enabled: Vec<bool>,
    /// Per controller state: its global sync label, [`NO_LABEL`] if none.
    label: Vec<u32>,
    /// Per successor-list entry: the resource its transition passes
    /// through, [`NO_LABEL`] if none.
    edge_resource: Vec<u32>,
    /// Per code: the resource a group MOVING with it holds, [`NO_LABEL`] if none.
    holds: Vec<u32>,
}

const NO_LABEL: u32 = u32::MAX;

impl Codec {
    fn new(group: &Group, label_base: usize, resources: &[crate::plan::Resource]) -> Codec {
        let lts = &group.lts;
        let n = lts.states.len();
        let mut edge_base = Vec::with_capacity(n + 1);
        let mut depart_code = Vec::new();
        let mut edge_to = Vec::new();
        let mut moving: Vec<(u32, u32)> = Vec::new();
        for (q, succ) in lts.succ.iter().enumerate() {
            edge_base.push(edge_to.len() as u32);
            let first = moving.len();
            for &to in succ {
                let pair = (q as u32, to as u32);
                let m = match moving[first..].iter().position(|&p| p == pair) {
                    Some(i) => first + i,
                    None => {
                        moving.push(pair);
                        moving.len() - 1
                    }
                };
                depart_code.push((2 * n + m) as u32);
                edge_to.push(to as u32);
            }
        }
        edge_base.push(edge_to.len() as u32);
        let mut decode: Vec<GroupState> = (0..2 * n).map(|c| GroupState::At { state: (c / 2) as u32, waiting: c % 2 == 1 }).collect();
        decode.extend(moving.iter().map(|&(from, to)| GroupState::Moving { from, to }));
        let st = &lts.states;
        let regions = decode
            .iter()
            .map(|d| match *d {
                GroupState::At { state, .. } => [st[state as usize].region; 2],
                GroupState::Moving { from, to } => [st[from as usize].region, st[to as usize].region],
            })
            .collect();
        let enabled = decode
            .iter()
            .map(|d| match *d {
                GroupState::At { state, waiting } => !waiting && !lts.succ[state as usize].is_empty(),
                GroupState::Moving { .. } => true,
            })
            .collect();
        let label = st.iter().map(|s| s.sync.map_or(NO_LABEL, |l| (label_base + l) as u32)).collect();
        let through = |from: u32, to: u32| {
            let (a, b) = (st[from as usize].region, st[to as usize].region);
            resources.iter().position(|r| r.crossed_by(a, b)).map_or(NO_LABEL, |k| k as u32)
        };
        let mut edge_resource = Vec::with_capacity(edge_to.len());
        for q in 0..n {
            for e in edge_base[q]..edge_base[q + 1] {
                edge_resource.push(through(q as u32, edge_to[e as usize]));
            }
        }
        let holds = decode
            .iter()
            .map(|d| match *d {
                GroupState::Moving { from, to } => through(from, to),
                GroupState::At { .. } => NO_LABEL,
            })
            .collect();
        Codec { n: n as u32, edge_base, depart_code, edge_to, decode, regions, enabled, label, edge_resource, holds }
    }

    fn encode(&self, s: GroupState) -> Option<u32> {
        match s {
            GroupState::At { state, waiting } => (state < self.n).then_some(2 * state + waiting as u32),
            GroupState::Moving { from, to } => {
                let (lo, hi) = (*self.edge_base.get(from as usize)?, *self.edge_base.get(from as usize + 1)?);
                let i = (lo..hi).find(|&e| self.edge_to[e as usize] == to)?;
                Some(self.depart_code[i as usize])
            }
        }
    }
}

/// A step of the packed composition ([`Composition::packed_successors`]):
/// a [`Step`] without its list of released groups, which is the label's
/// participants when `released` holds a label.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum PackedStep {
    Depart { group: u32, from: u32, to: u32 },
    Arrive { group: u32, from: u32, to: u32, released: u32 },
    Stutter,
}

impl PackedStep {
    /// The group that steps, `None` for the deadlock self-loop.
    pub(crate) fn group(self) -> Option<usize> {
        match self {
            PackedStep::Depart { group, .. } | PackedStep::Arrive { group, .. } => Some(group as usize),
            PackedStep::Stutter => None,
        }
    }
}

impl Composition<'_> {
    /// The packed form of a global state (one code per group), `None` if it
    /// has the wrong length or names a state or transition the controllers
    /// lack.
    pub(crate) fn encode(&self, s: &[GroupState]) -> Option<Vec<u32>> {
        if s.len() != self.codecs.len() {
            return None;
        }
        s.iter().zip(&self.codecs).map(|(&g, c)| c.encode(g)).collect()
    }

    /// The global state a packed state stands for.
    pub(crate) fn decode(&self, s: &[u32]) -> GlobalState {
        s.iter().zip(&self.codecs).map(|(&c, codec)| codec.decode[c as usize]).collect()
    }

    /// The packed initial state.
    pub(crate) fn packed_initial(&self) -> Vec<u32> {
        self.encode(&self.initial()).unwrap_or_default()
    }

    /// [`Self::group_regions`] of the code `code` of group `g`.
    pub(crate) fn code_regions(&self, g: usize, code: u32) -> [usize; 2] {
        self.codecs[g].regions[code as usize]
    }

    /// Whether group `g` can step with code `code` when no resource stops
    /// it (see [`Self::enabled`]; [`Self::packed_enabled`] asks the locks too).
    pub(crate) fn code_enabled(&self, g: usize, code: u32) -> bool {
        self.codecs[g].enabled[code as usize]
    }

    /// Whether group `g` can step in the packed state `s` (see [`Self::enabled`]).
    pub(crate) fn packed_enabled(&self, s: &[u32], g: usize) -> bool {
        let code = s[g];
        let codec = &self.codecs[g];
        if !codec.enabled[code as usize] || !self.locks || code >= 2 * codec.n {
            return codec.enabled[code as usize];
        }
        let q = (code >> 1) as usize;
        (codec.edge_base[q]..codec.edge_base[q + 1]).any(|e| self.packed_open(s, codec.edge_resource[e as usize]))
    }

    /// Whether resource `k` ([`NO_LABEL`]: none) admits one more group in `s`.
    fn packed_open(&self, s: &[u32], k: u32) -> bool {
        if k == NO_LABEL || !self.locks {
            return true;
        }
        let held = s.iter().zip(&self.codecs).filter(|(&c, codec)| codec.holds[c as usize] == k).count();
        held < self.capacity[k as usize] as usize
    }

    /// Whether a step of group `g` from code `code` can take or give back a
    /// resource (a departure through one, or the arrival that ends holding
    /// one): such a step can enable or disable another group's departure.
    pub(crate) fn code_locks(&self, g: usize, code: u32) -> bool {
        let codec = &self.codecs[g];
        if !self.locks {
            return false;
        }
        if code >= 2 * codec.n {
            return codec.holds[code as usize] != NO_LABEL;
        }
        let q = (code >> 1) as usize;
        (codec.edge_base[q]..codec.edge_base[q + 1]).any(|e| codec.edge_resource[e as usize] != NO_LABEL)
    }

    /// The state of group `g` that code `code` stands for.
    pub(crate) fn code_state(&self, g: usize, code: u32) -> GroupState {
        self.codecs[g].decode[code as usize]
    }

    /// The number of codes of group `g`.
    pub(crate) fn num_codes(&self, g: usize) -> usize {
        self.codecs[g].decode.len()
    }

    /// The full [`Step`] of a packed step.
    pub(crate) fn unpack_step(&self, p: PackedStep) -> Step {
        match p {
            PackedStep::Depart { group, from, to } => Step::Depart { group: group as usize, from: from as usize, to: to as usize },
            PackedStep::Arrive { group, from, to, released } => Step::Arrive {
                group: group as usize,
                from: from as usize,
                to: to as usize,
                released: if released == NO_LABEL { Vec::new() } else { self.roster.label_participants(released as usize).to_vec() },
            },
            PackedStep::Stutter => Step::Stutter,
        }
    }

    /// [`Self::successors`] on packed states, in the same order: calls `f`
    /// with each step and target; `buf` is scratch space.
    pub(crate) fn packed_successors(&self, s: &[u32], buf: &mut Vec<u32>, mut f: impl FnMut(PackedStep, &[u32])) {
        buf.clear();
        buf.extend_from_slice(s);
        let mut any = false;
        for g in 0..self.codecs.len() {
            any |= self.group_steps(s, g, buf, &mut f);
        }
        if !any {
            f(PackedStep::Stutter, s);
        }
    }

    /// The steps of group `g` alone from `s` (in [`Self::packed_successors`]
    /// order, no stutter): calls `f` with each step and target.
    pub(crate) fn packed_group_successors(&self, s: &[u32], g: usize, buf: &mut Vec<u32>, mut f: impl FnMut(PackedStep, &[u32])) {
        buf.clear();
        buf.extend_from_slice(s);
        self.group_steps(s, g, buf, &mut f);
    }

    /// The number of steps group `g` can take with code `code` (departures
    /// along its successor list, or the one arrival).
    pub(crate) fn code_steps(&self, g: usize, code: u32) -> u32 {
        let codec = &self.codecs[g];
        if code >= 2 * codec.n {
            1
        } else if code & 1 == 1 {
            0
        } else {
            let q = (code >> 1) as usize;
            codec.edge_base[q + 1] - codec.edge_base[q]
        }
    }

    /// Group `g`'s local moves from code `code`, barrier releases included:
    /// AT free to MOVING along each successor, MOVING to AT its target
    /// (waiting if the target has a label, or already released), AT waiting
    /// to AT free (its release).
    pub(crate) fn local_moves(&self, g: usize, code: u32) -> Vec<u32> {
        let codec = &self.codecs[g];
        if code >= 2 * codec.n {
            match codec.decode[code as usize] {
                GroupState::Moving { to, .. } if codec.label[to as usize] != NO_LABEL => vec![2 * to + 1, 2 * to],
                GroupState::Moving { to, .. } => vec![2 * to],
                GroupState::At { .. } => Vec::new(),
            }
        } else if code & 1 == 1 {
            vec![code & !1]
        } else {
            let q = (code >> 1) as usize;
            (codec.edge_base[q]..codec.edge_base[q + 1]).map(|e| codec.depart_code[e as usize]).collect()
        }
    }

    /// Per code of group `g`, whether it is a *home* code: the codes
    /// `preset` marks that are not waiting codes, and enough others that
    /// every cycle of the group's local moves ([`Self::local_moves`]) among
    /// the codes reachable from its initial code passes through a home
    /// code; a waiting code is never one. The others are the targets of the
    /// back edges of depth-first searches that treat home codes as sinks
    /// (every cycle has a back edge), a waiting target replaced by its free
    /// twin (its only move, so on the same cycle).
    pub(crate) fn home_codes(&self, g: usize, preset: &[bool]) -> Vec<bool> {
        let two_n = 2 * self.codecs[g].n;
        let waiting = |c: u32| c < two_n && c & 1 == 1;
        let n = self.codecs[g].decode.len();
        let mut home: Vec<bool> = (0..n as u32).map(|c| preset.get(c as usize) == Some(&true) && !waiting(c)).collect();
        // The codes the group can reach on its own moves.
        let mut reach = vec![false; n];
        let start = self.packed_initial()[g];
        let mut todo = vec![start];
        reach[start as usize] = true;
        while let Some(c) = todo.pop() {
            for d in self.local_moves(g, c) {
                if !std::mem::replace(&mut reach[d as usize], true) {
                    todo.push(d);
                }
            }
        }
        // 0: unvisited, 1: on the depth-first path, 2: done.
        let mut color = vec![0u8; n];
        for root in (0..n as u32).filter(|&c| reach[c as usize]) {
            if color[root as usize] != 0 {
                continue;
            }
            color[root as usize] = 1;
            let moves = |c: u32, home: &[bool]| if home[c as usize] { Vec::new() } else { self.local_moves(g, c) };
            let mut stack: Vec<(u32, Vec<u32>, usize)> = vec![(root, moves(root, &home), 0)];
            while let Some((c, next, i)) = stack.last_mut() {
                if let Some(&d) = next.get(*i) {
                    *i += 1;
                    match color[d as usize] {
                        0 => {
                            color[d as usize] = 1;
                            let m = moves(d, &home);
                            stack.push((d, m, 0));
                        }
                        1 => home[(if waiting(d) { d & !1 } else { d }) as usize] = true,
                        _ => {}
                    }
                } else {
                    color[*c as usize] = 2;
                    stack.pop();
                }
            }
        }
        home
    }

    /// Group `g`'s steps from `s`, with `buf` equal to `s` on entry and on
    /// return; whether there was any.
    fn group_steps(&self, s: &[u32], g: usize, buf: &mut [u32], f: &mut impl FnMut(PackedStep, &[u32])) -> bool {
        let codec = &self.codecs[g];
        let code = s[g];
        let two_n = 2 * codec.n;
        if code < two_n {
            if code & 1 == 1 {
                return false;
            }
            let q = code >> 1;
            let (lo, hi) = (codec.edge_base[q as usize], codec.edge_base[q as usize + 1]);
            let mut any = false;
            for e in lo..hi {
                if !self.packed_open(s, codec.edge_resource[e as usize]) {
                    continue;
                }
                any = true;
                buf[g] = codec.depart_code[e as usize];
                f(PackedStep::Depart { group: g as u32, from: q, to: codec.edge_to[e as usize] }, buf);
            }
            buf[g] = code;
            any
        } else {
            let GroupState::Moving { from, to } = codec.decode[code as usize] else {
                return true;
            };
            let label = codec.label[to as usize];
            buf[g] = 2 * to + (label != NO_LABEL) as u32;
            let mut released = NO_LABEL;
            if label != NO_LABEL {
                let parts = self.roster.label_participants(label as usize);
                let complete = parts.iter().all(|&p| {
                    let c = buf[p];
                    c < 2 * self.codecs[p].n && c & 1 == 1 && self.codecs[p].label[(c >> 1) as usize] == label
                });
                if complete && !parts.is_empty() {
                    released = label;
                    for &p in parts {
                        buf[p] &= !1;
                    }
                }
            }
            f(PackedStep::Arrive { group: g as u32, from, to, released }, buf);
            if released != NO_LABEL {
                buf.copy_from_slice(s);
            } else {
                buf[g] = code;
            }
            true
        }
    }
}

/// An interning table of packed states of one fixed width: states are
/// numbered `0, 1, ..` in the order they are first added, stored back to
/// back in one arena, and found through an open-addressing hash table
/// (linear probing, at most half full) of `(hash, id)` slots, hashed with a
/// multiply-rotate hash in the style of FxHash.
#[derive(Clone, Debug)]
pub(crate) struct StateStore {
    width: usize,
    arena: Vec<u32>,
    len: u32,
    /// `EMPTY`, or the high 32 bits of the hash above the id.
    slots: Vec<u64>,
}

const EMPTY: u64 = u64::MAX;

impl StateStore {
    pub(crate) fn new(width: usize) -> StateStore {
        StateStore { width, arena: Vec::new(), len: 0, slots: vec![EMPTY; 1024] }
    }

    pub(crate) fn len(&self) -> usize {
        self.len as usize
    }

    /// Bytes held by the arena and the hash slots.
    pub(crate) fn bytes(&self) -> usize {
        crate::limits::vec_bytes(&self.arena) + crate::limits::vec_bytes(&self.slots)
    }

    /// The state numbered `id`.
    pub(crate) fn get(&self, id: u32) -> &[u32] {
        let at = id as usize * self.width;
        &self.arena[at..at + self.width]
    }

    fn hash(s: &[u32]) -> u32 {
        let mut h: u64 = 0;
        for &w in s {
            h = (h.rotate_left(5) ^ w as u64).wrapping_mul(0x517c_c1b7_2722_0a95);
        }
        (h >> 32) as u32
    }

    fn probe(&self, s: &[u32], h: u32) -> Result<u32, usize> {
        let mask = self.slots.len() - 1;
        let mut i = h as usize & mask;
        loop {
            let slot = self.slots[i];
            if slot == EMPTY {
                return Err(i);
            }
            if (slot >> 32) as u32 == h && self.get(slot as u32) == s {
                return Ok(slot as u32);
            }
            i = (i + 1) & mask;
        }
    }

    /// The id of `s` if it was added.
    pub(crate) fn find(&self, s: &[u32]) -> Option<u32> {
        if s.len() != self.width {
            return None;
        }
        self.probe(s, Self::hash(s)).ok()
    }

    /// The id of `s` (of the store's width), adding it if new; `true` when new.
    /// `None` when the store already holds `u32::MAX - 1` states.
    pub(crate) fn intern(&mut self, s: &[u32]) -> Option<(u32, bool)> {
        let h = Self::hash(s);
        match self.probe(s, h) {
            Ok(id) => Some((id, false)),
            Err(mut i) => {
                if self.len >= u32::MAX - 1 {
                    return None;
                }
                if 2 * (self.len as usize + 1) > self.slots.len() {
                    self.grow();
                    i = self.probe(s, h).err()?;
                }
                let id = self.len;
                self.len += 1;
                self.arena.extend_from_slice(s);
                self.slots[i] = (h as u64) << 32 | id as u64;
                Some((id, true))
            }
        }
    }

    fn grow(&mut self) {
        let new_len = self.slots.len() * 2;
        let old = std::mem::replace(&mut self.slots, vec![EMPTY; new_len]);
        let mask = new_len - 1;
        for slot in old.into_iter().filter(|&s| s != EMPTY) {
            let mut i = (slot >> 32) as usize & mask;
            while self.slots[i] != EMPTY {
                i = (i + 1) & mask;
            }
            self.slots[i] = slot;
        }
    }
}

/// A global state as the certificate shows it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GlobalStateView {
    pub groups: Vec<GroupView>,
    /// The sorted true region propositions.
    pub true_props: Vec<String>,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum GroupView {
    /// `{"at": state, "region": region}`; `waiting` is extra information.
    At { group: String, state: String, region: String, waiting: bool },
    /// `{"moving": [from, to], "regions": regions}`.
    Moving { group: String, from: String, to: String, regions: [String; 2] },
}

fn bits(regions: &[usize]) -> u64 {
    regions.iter().filter(|&&r| r < 64).fold(0, |acc, &r| acc | (1u64 << r))
}

fn validate_group(group: &Group, num_labels: usize, num_regions: usize) -> Result<(), CompositionError> {
    let err = |reason: String| CompositionError { group: group.name.clone(), reason };
    let lts = &group.lts;
    let n = lts.states.len();
    if n == 0 {
        return Err(err("the controller has no state".into()));
    }
    if n > u32::MAX as usize {
        return Err(err("the controller has too many states".into()));
    }
    if lts.initial >= n {
        return Err(err(format!("initial state {} out of range", lts.initial)));
    }
    if lts.succ.len() != n {
        return Err(err(format!("{} successor lists for {} states", lts.succ.len(), n)));
    }
    for (q, st) in lts.states.iter().enumerate() {
        if st.region >= num_regions {
            return Err(err(format!("state {} has region index {} of {}", st.name, st.region, num_regions)));
        }
        if let Some(l) = st.sync {
            if l >= num_labels {
                return Err(err(format!("state {} has sync label index {} of {}", st.name, l, num_labels)));
            }
        }
        if let Some(&bad) = lts.succ[q].iter().find(|&&t| t >= n) {
            return Err(err(format!("state {} has successor {} of {}", st.name, bad, n)));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::testkit::{cycle_group, lts_group, random_team, team, Rng};
    use std::collections::{BTreeMap, VecDeque};

    const A: usize = 0;
    const B: usize = 1;
    const C: usize = 2;

    fn at(state: u32, waiting: bool) -> GroupState {
        GroupState::At { state, waiting }
    }

    #[test]
    fn initial_sync_state_counts_as_arrival_and_releases_a_full_barrier() {
        // Both groups start at an s0 state: the barrier is full at once.
        let t = team("t", vec![cycle_group("g1", &[(A, Some(0)), (B, None)]), cycle_group("g2", &[(C, Some(0)), (B, None)])], 1);
        let comp = Composition::new(&t, 3).unwrap();
        assert_eq!(comp.initial(), vec![at(0, false), at(0, false)]);
        // Only one of them starts at its s0 state: it waits.
        let t = team("t", vec![cycle_group("g1", &[(A, Some(0)), (B, None)]), cycle_group("g2", &[(B, None), (C, Some(0))])], 1);
        let comp = Composition::new(&t, 3).unwrap();
        assert_eq!(comp.initial(), vec![at(0, true), at(0, false)]);
        assert!(!comp.enabled(&comp.initial(), 0));
        assert!(comp.enabled(&comp.initial(), 1));
    }

    #[test]
    fn last_arrival_at_barrier_releases_every_participant_atomically() {
        let t = team("t", vec![cycle_group("g1", &[(A, Some(0)), (B, None)]), cycle_group("g2", &[(B, None), (C, Some(0))])], 1);
        let comp = Composition::new(&t, 3).unwrap();
        let s0 = comp.initial();
        let succ = comp.successors(&s0);
        assert_eq!(succ.len(), 1, "only g2 can step");
        let (step, s1) = &succ[0];
        assert_eq!(step, &Step::Depart { group: 1, from: 0, to: 1 });
        let (step, s2) = comp.successors(s1).remove(0);
        assert_eq!(step, Step::Arrive { group: 1, from: 0, to: 1, released: vec![0, 1] });
        assert_eq!(s2, vec![at(0, false), at(1, false)]);
    }

    #[test]
    fn barrier_waits_count_arrivals_not_presence() {
        // g1 loops on its s0 state; g2 sits (released) at its s0 state.
        let t = team("t", vec![cycle_group("g1", &[(A, Some(0))]), cycle_group("g2", &[(B, Some(0)), (C, None)])], 1);
        let comp = Composition::new(&t, 3).unwrap();
        let s0 = comp.initial();
        assert_eq!(s0, vec![at(0, false), at(0, false)]);
        let s1 = comp.successors(&s0).into_iter().find(|(st, _)| st.group() == Some(0)).unwrap().1;
        let (step, s2) = comp.successors(&s1).remove(0);
        assert_eq!(step, Step::Arrive { group: 0, from: 0, to: 0, released: vec![] });
        assert_eq!(s2, vec![at(0, true), at(0, false)], "g1 waits anew");
    }

    #[test]
    fn deadlock_state_has_only_the_stutter_self_loop() {
        // Crossed barriers: g1 waits at s0, g2 at s1, forever.
        let t = team("t", vec![cycle_group("g1", &[(A, Some(0)), (B, Some(1))]), cycle_group("g2", &[(C, Some(1)), (B, Some(0))])], 2);
        let comp = Composition::new(&t, 3).unwrap();
        let s = comp.initial();
        assert!(comp.is_deadlock(&s));
        assert_eq!(comp.successors(&s), vec![(Step::Stutter, s.clone())]);
    }

    #[test]
    fn moving_group_makes_both_regions_true() {
        let t = team("t", vec![cycle_group("g1", &[(A, None), (B, None)]), cycle_group("g2", &[(C, None)])], 0);
        let comp = Composition::new(&t, 3).unwrap();
        let s0 = comp.initial();
        assert_eq!(comp.region_valuation(&s0), 0b101);
        let s1 = comp.successors(&s0).remove(0).1;
        assert_eq!(s1[0], GroupState::Moving { from: 0, to: 1 });
        assert_eq!(comp.region_valuation(&s1), 0b111);
        assert_eq!(comp.group_region_valuation(&s1, 0), 0b011);
        assert_eq!(comp.group_region_valuation(&s1, 1), 0b100);
        let view = comp.describe(&s1, &["A", "B", "C"], Scope::Team);
        assert_eq!(view.true_props, vec!["A", "B", "C"]);
        assert_eq!(
            view.groups[0],
            GroupView::Moving { group: "g1".into(), from: "q0".into(), to: "q1".into(), regions: ["A".into(), "B".into()] }
        );
        let view = comp.describe(&s1, &["A", "B", "C"], Scope::Group(1));
        assert_eq!(view.true_props, vec!["C"]);
    }

    #[test]
    fn sync_labels_of_different_teams_are_distinct_barriers() {
        // Label 0 of team t1 and label 0 of team t2 are different barriers:
        // each team's single participant is released at once.
        let t1 = team("t1", vec![cycle_group("g1", &[(A, Some(0))])], 1);
        let t2 = team("t2", vec![cycle_group("g2", &[(B, None), (C, Some(0))])], 1);
        let comp = Composition::from_teams(&[&t1, &t2], 3).unwrap();
        assert_eq!(comp.initial(), vec![at(0, false), at(0, false)]);
        let merged = team("t", [t1.groups.clone(), t2.groups.clone()].concat(), 1);
        let comp1 = Composition::new(&merged, 3).unwrap();
        assert_eq!(comp1.initial(), vec![at(0, true), at(0, false)]);
    }

    #[test]
    fn malformed_controller_is_an_error_not_a_panic() {
        let mut g = lts_group("g", &[(A, None)], 0, &[(0, 0)]);
        g.lts.succ[0] = vec![3];
        let t = team("t", vec![g], 0);
        assert!(Composition::new(&t, 3).is_err());
        let t = team("t", vec![lts_group("g", &[(7, None)], 0, &[])], 0);
        assert!(Composition::new(&t, 3).is_err());
        let t = team("t", vec![lts_group("g", &[(A, Some(2))], 0, &[])], 1);
        assert!(Composition::new(&t, 3).is_err());
    }

    #[test]
    fn packed_successors_agree_with_successors_on_random_teams() {
        let mut rng = Rng(0x9ac4_ed5e_ed00_0003);
        let (mut releases, mut stutters) = (0, 0);
        for _ in 0..300 {
            let t = random_team(&mut rng, 4, 4);
            let comp = Composition::new(&t, 4).unwrap();
            let s0 = comp.initial();
            assert_eq!(comp.decode(&comp.packed_initial()), s0);
            let mut seen = std::collections::BTreeSet::from([s0.clone()]);
            let mut queue = VecDeque::from([s0]);
            let mut buf = Vec::new();
            while let Some(s) = queue.pop_front() {
                let p = comp.encode(&s).expect("reachable states encode");
                assert_eq!(comp.decode(&p), s);
                for (g, &code) in p.iter().enumerate() {
                    assert_eq!(comp.code_enabled(g, code), comp.enabled(&s, g));
                    assert_eq!(comp.code_regions(g, code), comp.group_regions(&s, g));
                }
                let mut packed = Vec::new();
                comp.packed_successors(&p, &mut buf, |step, t| packed.push((comp.unpack_step(step), comp.decode(t), t.to_vec())));
                let plain = comp.successors(&s);
                assert_eq!(plain.len(), packed.len(), "{s:?}");
                for ((step, t), (pstep, pt, raw)) in plain.into_iter().zip(packed) {
                    assert_eq!(step, pstep);
                    assert_eq!(t, pt);
                    // One code per state: equal states pack equally.
                    assert_eq!(comp.encode(&t), Some(raw));
                    match &step {
                        Step::Arrive { released, .. } if !released.is_empty() => releases += 1,
                        Step::Stutter => stutters += 1,
                        _ => {}
                    }
                    if seen.insert(t.clone()) {
                        queue.push_back(t);
                    }
                }
            }
        }
        assert!(releases > 50 && stutters > 10, "releases {releases}, stutters {stutters}");
    }

    #[test]
    fn encode_rejects_states_the_controllers_lack() {
        let mut g = lts_group("g", &[(A, None), (B, None)], 0, &[(0, 1)]);
        g.lts.succ[0] = vec![1, 1];
        let t = team("t", vec![g], 0);
        let comp = Composition::new(&t, 3).unwrap();
        assert_eq!(comp.encode(&[GroupState::Moving { from: 1, to: 0 }]), None);
        assert_eq!(comp.encode(&[GroupState::At { state: 2, waiting: false }]), None);
        assert_eq!(comp.encode(&[]), None);
        // The duplicated transition is one MOVING state.
        let mut buf = Vec::new();
        let mut targets = Vec::new();
        comp.packed_successors(&comp.packed_initial(), &mut buf, |_, t| targets.push(t.to_vec()));
        assert_eq!(targets.len(), 2);
        assert_eq!(targets[0], targets[1]);
        let plain = comp.successors(&comp.initial());
        assert_eq!(plain[0], plain[1]);
        assert_eq!(comp.encode(&plain[0].1), Some(targets[0].clone()));
    }

    #[test]
    fn state_store_numbers_states_in_insertion_order() {
        let mut rng = Rng(0x5707_e000_0000_0004);
        for width in [0usize, 1, 3] {
            let mut store = StateStore::new(width);
            let mut reference: BTreeMap<Vec<u32>, u32> = BTreeMap::new();
            for _ in 0..5000 {
                let s: Vec<u32> = (0..width).map(|_| rng.below(20) as u32).collect();
                let expected = reference.get(&s).copied();
                let (id, new) = store.intern(&s).unwrap();
                assert_eq!(new, expected.is_none());
                match expected {
                    Some(e) => assert_eq!(id, e),
                    None => {
                        assert_eq!(id as usize, reference.len());
                        reference.insert(s.clone(), id);
                    }
                }
                assert_eq!(store.get(id), &s[..]);
            }
            assert_eq!(store.len(), reference.len());
            for (s, &id) in &reference {
                assert_eq!(store.find(s), Some(id));
            }
            assert_eq!(store.find(&vec![99; width]), if width == 0 { Some(0) } else { None });
            assert_eq!(store.find(&vec![0; width + 1]), None);
        }
    }
}
