//! The asynchronous composition of group controllers with sync barriers, built
//! on the fly (plan-format.md, "Execution semantics", rules 1 to 5).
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

use crate::plan::{Group, Team};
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
    /// Per group: the offset of its team's labels in the global label space.
    label_base: Vec<usize>,
    /// Per global label: the groups whose controller contains it (sorted).
    participants: Vec<Vec<usize>>,
    num_regions: usize,
}

impl<'a> Composition<'a> {
    /// The composition of one team's groups.
    pub fn new(team: &'a Team, num_regions: usize) -> Result<Self, CompositionError> {
        Self::from_teams(&[team], num_regions)
    }

    /// The composition of the groups of several teams (the top-level spec).
    pub fn from_teams(teams: &[&'a Team], num_regions: usize) -> Result<Self, CompositionError> {
        let mut groups = Vec::new();
        let mut label_base = Vec::new();
        let mut participants: Vec<Vec<usize>> = Vec::new();
        for team in teams {
            let base = participants.len();
            participants.extend((0..team.sync_labels.len()).map(|_| Vec::new()));
            for group in &team.groups {
                validate_group(group, team.sync_labels.len(), num_regions)?;
                let g = groups.len();
                groups.push(group);
                label_base.push(base);
                let mut labels: Vec<usize> = group.lts.states.iter().filter_map(|s| s.sync).collect();
                labels.sort_unstable();
                labels.dedup();
                for l in labels {
                    participants[base + l].push(g);
                }
            }
        }
        Ok(Composition { groups, label_base, participants, num_regions })
    }

    pub fn num_groups(&self) -> usize {
        self.groups.len()
    }

    pub fn num_regions(&self) -> usize {
        self.num_regions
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
        self.groups[g].lts.states[q].sync.map(|l| self.label_base[g] + l)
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
        for label in 0..self.participants.len() {
            self.release(&mut s, label);
        }
        s
    }

    /// Releases every participant of `label` if all of them wait at an
    /// `label` state; returns the released groups (sorted), or nothing.
    fn release(&self, s: &mut [GroupState], label: usize) -> Vec<usize> {
        let parts = &self.participants[label];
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
        parts.clone()
    }

    /// Whether group `g` can step in `s`: it is MOVING (it can arrive), or it
    /// is AT a state it may leave (not waiting, with a successor).
    pub fn enabled(&self, s: &[GroupState], g: usize) -> bool {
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
        let mut out: Vec<usize> = match scope {
            Scope::Team => (0..self.groups.len()).flat_map(|g| self.group_regions(s, g)).collect(),
            Scope::Group(g) => self.group_regions(s, g).to_vec(),
        };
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

    /// The certificate's lasso-state form of `s` (certificate-format.md):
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
                        group: gr.name.clone(),
                        state: st[state as usize].name.clone(),
                        region: name(st[state as usize].region),
                        waiting,
                    },
                    GroupState::Moving { from, to } => GroupView::Moving {
                        group: gr.name.clone(),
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
    use crate::skeleton::testkit::{cycle_group, lts_group, team};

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
}
