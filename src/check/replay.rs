//! Independent re-check of a counterexample lasso before it is written out.
//!
//! (a) The plan semantics (docs/plan-format.md, "Execution semantics"), re-derived
//! here from the teams' controllers with this file's own small step rule,
//! without `skeleton::compose`: the first state is the initial one (with the
//! barriers complete at the start released), every step is a legal departure
//! or arrival of the group it names (a departure through a resource only
//! while it has room, rule 8), barrier waits and releases are exactly
//! as the rules demand, a stutter happens only where no group can step, the
//! cycle closes on its first state, and the cycle is weakly fair (every group
//! steps in it or is disabled at one of its states).
//!
//! (b) The formula's direct semantics: the word of true-proposition sets
//! along the lasso (regions, and the formula's group atoms, resolved here
//! by name) must falsify the ORIGINAL formula under
//! [`crate::ltl::eval::holds_on_lasso`].
//!
//! The automaton component of the lasso states is not checked: it is only
//! the witness of how the lasso was found.

use crate::check::lasso::Lasso;
use crate::ltl::Formula;
use crate::plan::{Group, Team};
use crate::skeleton::{GlobalState, GroupState, Scope, Step};
use std::collections::BTreeSet;
use std::fmt;

/// Why a lasso was rejected. Positions count lasso states from 0, prefix
/// first, then cycle.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ReplayError {
    EmptyCycle,
    /// The scope names a group that does not exist.
    NoSuchGroup(usize),
    /// A state does not fit the controllers (wrong group count, index out of
    /// range, waiting at a state without a sync label).
    MalformedState {
        position: usize,
        reason: String,
    },
    /// The lasso does not start in the initial state.
    NotInitial,
    /// A step is not allowed by the rules, or leads elsewhere.
    IllegalStep {
        position: usize,
        reason: String,
    },
    /// A group neither steps in the cycle nor is disabled at any cycle state.
    Unfair {
        group: String,
    },
    /// The word along the lasso satisfies the formula: it is no counterexample.
    FormulaHolds,
}

impl fmt::Display for ReplayError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ReplayError::EmptyCycle => write!(f, "the lasso has an empty cycle"),
            ReplayError::NoSuchGroup(g) => write!(f, "no group with index {g}"),
            ReplayError::MalformedState { position, reason } => {
                write!(f, "lasso state {position} is malformed: {reason}")
            }
            ReplayError::NotInitial => write!(f, "the lasso does not start in the initial state"),
            ReplayError::IllegalStep { position, reason } => {
                write!(f, "step from lasso state {position} is illegal: {reason}")
            }
            ReplayError::Unfair { group } => write!(f, "the cycle is unfair to group {group}: it never steps and is always enabled"),
            ReplayError::FormulaHolds => {
                write!(f, "the formula holds on the lasso's word: not a counterexample")
            }
        }
    }
}

impl std::error::Error for ReplayError {}

/// The groups of the teams with their barrier labels qualified by team.
struct Groups<'a> {
    groups: Vec<(usize, &'a Group)>,
    /// The plan's resources as (the two regions, capacity).
    resources: Vec<([usize; 2], usize)>,
}

impl<'a> Groups<'a> {
    fn new(teams: &[&'a Team]) -> Self {
        let resources = teams.first().map_or(Vec::new(), |t| t.resources.iter().map(|r| (r.regions, r.capacity as usize)).collect());
        Groups { groups: teams.iter().enumerate().flat_map(|(t, team)| team.groups.iter().map(move |g| (t, g))).collect(), resources }
    }

    /// The resource group `g`'s move `from -> to` passes through: the one
    /// joining the two states' regions (rule 8).
    fn resource(&self, g: usize, from: u32, to: u32) -> Option<usize> {
        let st = &self.groups[g].1.lts.states;
        let (a, b) = (st[from as usize].region, st[to as usize].region);
        self.resources.iter().position(|(pair, _)| a != b && (*pair == [a, b] || *pair == [b, a]))
    }

    /// Whether group `g` may leave `from` for `to` in `s`: the resource on
    /// the way, if any, is held by fewer MOVING groups than its capacity.
    fn may_depart(&self, s: &[GroupState], g: usize, from: u32, to: u32) -> bool {
        let Some(k) = self.resource(g, from, to) else { return true };
        let held =
            (0..s.len()).filter(|&h| matches!(s[h], GroupState::Moving { from, to } if self.resource(h, from, to) == Some(k))).count();
        held < self.resources[k].1
    }

    /// The sync label of group `g`'s state `q`, qualified by team: `(team, label)`.
    fn label(&self, g: usize, q: u32) -> Option<(usize, usize)> {
        let (t, gr) = self.groups[g];
        gr.lts.states[q as usize].sync.map(|l| (t, l))
    }

    /// Whether group `g` is able to step by its own state: MOVING, or AT a
    /// state with a successor and not waiting (a lock may still defer it).
    fn ready(&self, s: &[GroupState], g: usize) -> bool {
        match s[g] {
            GroupState::Moving { .. } => true,
            GroupState::At { state, waiting } => !waiting && !self.groups[g].1.lts.succ[state as usize].is_empty(),
        }
    }

    fn can_step(&self, s: &[GroupState], g: usize) -> bool {
        match s[g] {
            GroupState::Moving { .. } => true,
            GroupState::At { state, waiting } => {
                !waiting && self.groups[g].1.lts.succ[state as usize].iter().any(|&to| self.may_depart(s, g, state, to as u32))
            }
        }
    }

    fn well_formed(&self, s: &[GroupState]) -> Result<(), String> {
        if s.len() != self.groups.len() {
            return Err(format!("{} groups instead of {}", s.len(), self.groups.len()));
        }
        for (g, gs) in s.iter().enumerate() {
            let lts = &self.groups[g].1.lts;
            let n = lts.states.len() as u32;
            let name = &self.groups[g].1.name;
            match *gs {
                GroupState::At { state, waiting } => {
                    if state >= n {
                        return Err(format!("group {name} at state {state} of {n}"));
                    }
                    if waiting && self.label(g, state).is_none() {
                        return Err(format!("group {name} waits at a state without sync label"));
                    }
                }
                GroupState::Moving { from, to } => {
                    if from >= n || !lts.succ[from as usize].contains(&(to as usize)) {
                        return Err(format!("group {name} moves along a missing transition"));
                    }
                }
            }
        }
        Ok(())
    }

    /// Group `g` arrives at `q` in `s`: it waits if `q` has a label, and the
    /// label's barrier opens if every group with that label in its controller
    /// now waits at such a state. Returns the released groups.
    fn arrive(&self, s: &mut [GroupState], g: usize, q: u32) -> Vec<usize> {
        let label = self.label(g, q);
        s[g] = GroupState::At { state: q, waiting: label.is_some() };
        match label {
            Some(l) => self.open_barrier(s, l),
            None => Vec::new(),
        }
    }

    fn open_barrier(&self, s: &mut [GroupState], l: (usize, usize)) -> Vec<usize> {
        let members: Vec<usize> = (0..self.groups.len())
            .filter(|&h| {
                let (t, gr) = self.groups[h];
                t == l.0 && gr.lts.states.iter().any(|st| st.sync == Some(l.1))
            })
            .collect();
        let full = members.iter().all(|&h| matches!(s[h], GroupState::At { state, waiting: true } if self.label(h, state) == Some(l)));
        if members.is_empty() || !full {
            return Vec::new();
        }
        for &h in &members {
            if let GroupState::At { state, .. } = s[h] {
                s[h] = GroupState::At { state, waiting: false };
            }
        }
        members
    }

    fn initial(&self) -> GlobalState {
        let mut s: GlobalState = (0..self.groups.len())
            .map(|g| {
                let q = self.groups[g].1.lts.initial as u32;
                GroupState::At { state: q, waiting: self.label(g, q).is_some() }
            })
            .collect();
        let labels: BTreeSet<(usize, usize)> = (0..s.len()).filter_map(|g| self.label(g, self.groups[g].1.lts.initial as u32)).collect();
        for l in labels {
            self.open_barrier(&mut s, l);
        }
        s
    }

    /// The state `step` leads to from `s`, or why it cannot be taken.
    fn apply(&self, s: &[GroupState], step: &Step) -> Result<GlobalState, String> {
        let mut t = s.to_vec();
        match step {
            Step::Stutter => {
                if let Some(g) = (0..s.len()).find(|&g| self.can_step(s, g)) {
                    return Err(format!("stutter while group {} can step", self.groups[g].1.name));
                }
            }
            Step::Depart { group, from, to } => {
                let g = *group;
                if g >= s.len() {
                    return Err(format!("no group {g}"));
                }
                let n = self.groups[g].1.lts.states.len();
                if *from >= n || *to >= n {
                    return Err(format!("state index out of range for {n} states"));
                }
                if s[g] != (GroupState::At { state: *from as u32, waiting: false }) {
                    return Err(format!("group {} is not free at state {from}", self.groups[g].1.name));
                }
                if !self.groups[g].1.lts.succ[*from].contains(to) {
                    return Err(format!("no transition {from} -> {to}"));
                }
                if !self.may_depart(s, g, *from as u32, *to as u32) {
                    return Err(format!("group {} departs through a resource that is full", self.groups[g].1.name));
                }
                t[g] = GroupState::Moving { from: *from as u32, to: *to as u32 };
            }
            Step::Arrive { group, from, to, released } => {
                let g = *group;
                if g >= s.len() {
                    return Err(format!("no group {g}"));
                }
                let n = self.groups[g].1.lts.states.len();
                if *from >= n || *to >= n {
                    return Err(format!("state index out of range for {n} states"));
                }
                if s[g] != (GroupState::Moving { from: *from as u32, to: *to as u32 }) {
                    return Err(format!("group {} is not moving {from} -> {to}", self.groups[g].1.name));
                }
                let opened = self.arrive(&mut t, g, *to as u32);
                if &opened != released {
                    return Err(format!("the arrival releases groups {opened:?}, the lasso says {released:?}"));
                }
            }
        }
        Ok(t)
    }

    /// The regions group `g` occupies in `s`.
    fn regions_of(&self, s: &[GroupState], g: usize) -> [usize; 2] {
        let st = &self.groups[g].1.lts.states;
        match s[g] {
            GroupState::At { state, .. } => [st[state as usize].region; 2],
            GroupState::Moving { from, to } => [st[from as usize].region, st[to as usize].region],
        }
    }

    /// The group atoms of `formula` as (name, group, region), each naming
    /// exactly one group of `teams` and a region of `names`.
    fn group_atoms<S: AsRef<str>>(
        &self,
        teams: &[&Team],
        names: &[S],
        formula: &Formula,
        scope: Scope,
    ) -> Result<Vec<(String, usize, usize)>, String> {
        let mut out = Vec::new();
        for name in crate::ltl::atoms(formula) {
            let Some(atom) = crate::ltl::GroupAtom::read(&name) else { continue };
            let names_it = |g: &usize| atom.names(&teams[self.groups[*g].0].name, &self.groups[*g].1.name);
            // The groups the formula reads first (a team's own, among coupled teams), then all.
            let mut named: Vec<usize> = (0..self.groups.len()).filter(|g| scope.reads(*g)).filter(names_it).collect();
            if named.len() != 1 {
                named = (0..self.groups.len()).filter(names_it).collect();
            }
            let region = names.iter().position(|n| n.as_ref() == atom.region);
            match (named.as_slice(), region) {
                ([g], Some(r)) => out.push((name.clone(), *g, r)),
                _ => return Err(format!("the atom {name} names no single group and region")),
            }
        }
        Ok(out)
    }

    fn true_props<S: AsRef<str>>(
        &self,
        s: &[GroupState],
        names: &[S],
        scope: Scope,
        group_atoms: &[(String, usize, usize)],
    ) -> BTreeSet<String> {
        let mut out = BTreeSet::new();
        for g in 0..s.len() {
            if !scope.reads(g) {
                continue;
            }
            for r in self.regions_of(s, g) {
                out.insert(names.get(r).map(|n| n.as_ref().to_string()).unwrap_or_else(|| format!("#{r}")));
            }
        }
        for (name, g, r) in group_atoms {
            if self.regions_of(s, *g).contains(r) {
                out.insert(name.clone());
            }
        }
        out
    }
}

/// Re-checks `lasso` against the teams' semantics and the original
/// (non-negated) `formula` read under `scope`.
pub fn replay<S: AsRef<str>>(
    teams: &[&Team],
    region_names: &[S],
    lasso: &Lasso,
    formula: &Formula,
    scope: Scope,
) -> Result<(), ReplayError> {
    let gs = Groups::new(teams);
    for (_, gr) in &gs.groups {
        let lts = &gr.lts;
        let n = lts.states.len();
        if lts.initial >= n || lts.succ.len() != n || lts.succ.iter().flatten().any(|&q| q >= n) {
            return Err(ReplayError::MalformedState { position: 0, reason: format!("the controller of group {} is malformed", gr.name) });
        }
    }
    if let Scope::Group(g) = scope {
        if g >= gs.groups.len() {
            return Err(ReplayError::NoSuchGroup(g));
        }
    }
    if lasso.cycle.is_empty() {
        return Err(ReplayError::EmptyCycle);
    }
    let run: Vec<_> = lasso.prefix.iter().chain(lasso.cycle.iter()).collect();
    for (i, (st, _)) in run.iter().enumerate() {
        gs.well_formed(&st.comp).map_err(|reason| ReplayError::MalformedState { position: i, reason })?;
    }
    if run[0].0.comp != gs.initial() {
        return Err(ReplayError::NotInitial);
    }
    let loop_start = lasso.prefix.len();
    for (i, (st, step)) in run.iter().enumerate() {
        let next = if i + 1 < run.len() { &run[i + 1].0.comp } else { &run[loop_start].0.comp };
        let got = gs.apply(&st.comp, step).map_err(|reason| ReplayError::IllegalStep { position: i, reason })?;
        if &got != next {
            return Err(ReplayError::IllegalStep { position: i, reason: "the step leads to another state than the next one".into() });
        }
    }
    for g in 0..gs.groups.len() {
        let steps = lasso.cycle.iter().any(|(_, step)| step.group() == Some(g));
        // Fairness: a group that only a lock holds back is able to step (rule 8).
        let disabled = lasso.cycle.iter().any(|(st, _)| !gs.ready(&st.comp, g));
        if !steps && !disabled {
            return Err(ReplayError::Unfair { group: gs.groups[g].1.name.clone() });
        }
    }
    let group_atoms =
        gs.group_atoms(teams, region_names, formula, scope).map_err(|reason| ReplayError::MalformedState { position: 0, reason })?;
    let word = |part: &[(crate::check::lasso::LassoState, Step)]| -> Vec<BTreeSet<String>> {
        part.iter().map(|(st, _)| gs.true_props(&st.comp, region_names, scope, &group_atoms)).collect()
    };
    if crate::ltl::eval::holds_on_lasso(formula, &word(&lasso.prefix), &word(&lasso.cycle)) {
        return Err(ReplayError::FormulaHolds);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::testkit::{random_team, Rng};
    use crate::skeleton::Composition;
    use std::collections::{HashSet, VecDeque};

    /// The composition's successor relation and this file's step rule agree
    /// on every reachable state of random teams (up to 5 groups, so that
    /// barriers with 3 or more participants occur).
    #[test]
    fn step_rule_agrees_with_the_composition_on_random_teams() {
        let mut rng = Rng(0x7e57_0000_0000_0003);
        let mut releases_of_three = 0;
        for _ in 0..150 {
            let t = random_team(&mut rng, 5, 3);
            let comp = Composition::new(&t, 3).unwrap();
            let gs = Groups::new(&[&t]);
            let init = comp.initial();
            assert_eq!(gs.initial(), init, "{t:?}");
            let mut seen = HashSet::from([init.clone()]);
            let mut queue = VecDeque::from([init]);
            while let Some(s) = queue.pop_front() {
                assert!(gs.well_formed(&s).is_ok());
                let succ = comp.successors(&s);
                for g in 0..s.len() {
                    assert_eq!(gs.can_step(&s, g), comp.enabled(&s, g));
                    assert_eq!(gs.can_step(&s, g), succ.iter().any(|(st, _)| st.group() == Some(g)));
                }
                for (step, next) in succ {
                    assert_eq!(gs.apply(&s, &step).as_ref(), Ok(&next), "{t:?} {s:?} {step:?}");
                    if let Step::Arrive { released, .. } = &step {
                        releases_of_three += usize::from(released.len() >= 3);
                    }
                    if seen.insert(next.clone()) {
                        queue.push_back(next);
                    }
                }
            }
        }
        assert!(releases_of_three > 0, "no barrier with 3 participants was exercised");
    }
}
