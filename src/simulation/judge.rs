//! The discrete trace of a closed-loop run, judged against its team's
//! formulas (item 5 of the closed-loop checks).
//!
//! A run's *discrete trace* is the sequence of the team's global states, one
//! per departure or arrival of one of its groups (an arrival that completes a
//! barrier releases its participants in the same event, as in rule 2 of
//! docs/plan-format.md), starting from the initial state. Two groups that
//! change condition in the same control period give two events, in group
//! order: the trace is one interleaving of the composition's steps.
//!
//! What is judged, per formula (every top-level conjunct of the team's swarm
//! formula over the team's propositions, every robot formula over each
//! group's own propositions; rule 3):
//!
//! - the three-valued verdict of the trace so far (`automata::monitor`,
//!   exact LTL3): a conjunct is **violated** at the first event after which
//!   no continuation could satisfy it, and **satisfied** at the first event
//!   after which every continuation does (`F C` once C held);
//! - for a conjunct still open at the end (a liveness one, `G F C`), whether
//!   the run **witnessed** it on a cycle: two events with the same global
//!   state (the same condition and barrier status for every group) close a
//!   cycle of the composition, and the conjunct holds on the lasso that
//!   repeats it forever (`ltl::eval`, the direct semantics). Two cycles are
//!   tried: the longest one (from the first occurrence of a state to its
//!   last) and the last one closed (the last event that repeats a state,
//!   from that state's previous occurrence). A cycle is one the run went
//!   round once; that it would be gone round again is the assumption of the
//!   word "witnessed", not a proof.
//!
//! Independent re-check: at the end of the run the trace is replayed on
//! `skeleton::Composition` (its own step rule, not this module's): the first
//! state must be the composition's initial state and every event one of the
//! composition's successors. A trace that fails this is reported, never
//! judged as if it were an execution.
//!
//! A formula that cannot be monitored (its automaton cannot be built: more
//! than 64 propositions) is not judged, and says why.

use std::collections::BTreeSet;

use crate::automata::monitor::{Monitor, MonitorState, Verdict3};
use crate::ltl::eval::holds_on_lasso;
use crate::ltl::{conjuncts, Formula};
use crate::plan::{Plan, Team};
use crate::skeleton::{Composition, GroupState};

/// Traces longer than this many events are not searched for cycle witnesses
/// (the direct semantics costs up to the square of the lasso's length).
pub const MAX_WITNESS_EVENTS: usize = 4_000;

/// One formula a team's traces are judged against.
#[derive(Clone, Debug)]
pub struct JudgedFormula {
    /// How the certificate names it: `swarm conjunct 2`, `robot formula 1 (group g)`.
    pub name: String,
    /// The formula as printed.
    pub text: String,
    pub formula: Formula,
    /// For a robot formula, the group (index within the team) whose propositions it reads.
    pub group: Option<usize>,
    /// The monitor, or why there is none.
    pub monitor: Result<Monitor, String>,
}

/// A team's formulas and what the judge needs of the team.
#[derive(Clone, Debug)]
pub struct TeamFormulas {
    pub team: Team,
    pub formulas: Vec<JudgedFormula>,
    pub region_names: Vec<String>,
    /// The formulas' group atoms (`group@region`) as (name, group, region).
    pub group_atoms: Vec<(String, usize, usize)>,
}

impl TeamFormulas {
    pub fn new(plan: &Plan, team: usize) -> TeamFormulas {
        let t = &plan.teams[team];
        let monitor = |f: &Formula| Monitor::new(f).map_err(|e| format!("no monitor: {e}"));
        let mut formulas: Vec<JudgedFormula> = conjuncts(&t.swarm.formula)
            .into_iter()
            .enumerate()
            .map(|(k, f)| JudgedFormula {
                name: format!("swarm conjunct {}", k + 1),
                text: f.to_string(),
                monitor: monitor(&f),
                formula: f,
                group: None,
            })
            .collect();
        for (k, r) in t.robot.iter().enumerate() {
            let m = monitor(&r.formula);
            for (g, group) in t.groups.iter().enumerate() {
                formulas.push(JudgedFormula {
                    name: format!("robot formula {} (group {})", k + 1, group.name),
                    text: r.formula.to_string(),
                    formula: r.formula.clone(),
                    group: Some(g),
                    monitor: m.clone(),
                });
            }
        }
        let region_names: Vec<String> = plan.workspace.regions.iter().map(|r| r.name.clone()).collect();
        let mut group_atoms = Vec::new();
        for f in &formulas {
            for name in crate::ltl::atoms(&f.formula) {
                let Some(atom) = crate::ltl::GroupAtom::read(&name) else { continue };
                let group = t.groups.iter().position(|g| atom.names(&t.name, &g.name));
                let region = region_names.iter().position(|r| r == atom.region);
                // The loader accepts only group atoms that name a group of the team and a region.
                if let (Some(g), Some(r)) = (group, region) {
                    if !group_atoms.iter().any(|(n, _, _)| n == &name) {
                        group_atoms.push((name, g, r));
                    }
                }
            }
        }
        TeamFormulas { team: t.clone(), formulas, region_names, group_atoms }
    }

    /// The regions group `g` occupies in `state`.
    fn regions_of(&self, state: &[GroupState], g: usize) -> [usize; 2] {
        let st = &self.team.groups[g].lts.states;
        match state[g] {
            GroupState::At { state, .. } => [st[state as usize].region; 2],
            GroupState::Moving { from, to } => [st[from as usize].region, st[to as usize].region],
        }
    }

    /// The true propositions of `state`, for the whole team or one group
    /// (rule 3), with the group atoms that hold.
    fn letter(&self, state: &[GroupState], group: Option<usize>) -> BTreeSet<String> {
        let mut out = BTreeSet::new();
        for g in (0..state.len()).filter(|g| group.is_none_or(|x| x == *g)) {
            for r in self.regions_of(state, g) {
                out.insert(self.region_names[r].clone());
            }
        }
        for (name, g, r) in &self.group_atoms {
            if self.regions_of(state, *g).contains(r) {
                out.insert(name.clone());
            }
        }
        out
    }
}

/// What one run showed of one formula.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FormulaOutcome {
    /// Bad prefix: violated at control step `step`, trace event `event`.
    Violated {
        step: usize,
        event: usize,
    },
    /// Good prefix from that event on.
    Satisfied {
        step: usize,
        event: usize,
    },
    /// Open, and true on the lasso repeating the cycle between these control steps.
    Witnessed {
        from_step: usize,
        to_step: usize,
    },
    Open,
    /// No monitor (see [`JudgedFormula::monitor`]).
    NotJudged,
}

/// One run's judge of one team.
#[derive(Clone, Debug)]
pub struct TraceJudge {
    /// `(control step, global state)` per event.
    path: Vec<(usize, Vec<GroupState>)>,
    monitors: Vec<Option<MonitorState>>,
    outcomes: Vec<FormulaOutcome>,
}

/// A finished judge: the outcome per formula, the trace's length, and why
/// the trace is not an execution of the composition when it is not.
#[derive(Clone, Debug, PartialEq)]
pub struct Judgement {
    pub outcomes: Vec<FormulaOutcome>,
    pub events: usize,
    pub illegal: Option<String>,
}

impl TraceJudge {
    pub fn new(tf: &TeamFormulas) -> TraceJudge {
        let monitors = tf.formulas.iter().map(|f| f.monitor.as_ref().ok().map(Monitor::start)).collect();
        let outcomes =
            tf.formulas.iter().map(|f| if f.monitor.is_ok() { FormulaOutcome::Open } else { FormulaOutcome::NotJudged }).collect();
        TraceJudge { path: Vec::new(), monitors, outcomes }
    }

    /// Reads the team's state after an event at control step `step` (the
    /// initial state first); returns the formulas violated by this event,
    /// each with `Some(reason)` when the direct semantics doubts it (the
    /// run stopped here forever would satisfy the formula: the monitor and
    /// the semantics disagree, so it is no refutation).
    pub fn observe(&mut self, tf: &TeamFormulas, step: usize, state: Vec<GroupState>) -> Vec<(usize, Option<String>)> {
        let event = self.path.len();
        let mut violated = Vec::new();
        // The team's letter is the same for every swarm conjunct.
        let team_letter = tf.letter(&state, None);
        for (k, f) in tf.formulas.iter().enumerate() {
            let (Ok(monitor), Some(ms)) = (&f.monitor, self.monitors[k].as_mut()) else { continue };
            if self.outcomes[k] != FormulaOutcome::Open {
                continue;
            }
            match f.group {
                None => monitor.step(ms, &team_letter),
                Some(_) => monitor.step(ms, &tf.letter(&state, f.group)),
            }
            match monitor.verdict(ms) {
                Verdict3::Violated => {
                    self.outcomes[k] = FormulaOutcome::Violated { step, event };
                    violated.push(k);
                }
                Verdict3::Satisfied => self.outcomes[k] = FormulaOutcome::Satisfied { step, event },
                Verdict3::Open => {}
            }
        }
        self.path.push((step, state));
        violated
            .into_iter()
            .map(|k| {
                let f = &tf.formulas[k];
                let word: Vec<BTreeSet<String>> = self.path.iter().map(|(_, s)| tf.letter(s, f.group)).collect();
                let (last, prefix) = word.split_last().expect("the event was just pushed");
                let doubt = holds_on_lasso(&f.formula, prefix, std::slice::from_ref(last)).then(|| {
                    "the monitor says violated, but the trace ending here forever satisfies the formula (direct semantics)".to_string()
                });
                (k, doubt)
            })
            .collect()
    }

    /// The events so far, with their control steps.
    pub fn path(&self) -> &[(usize, Vec<GroupState>)] {
        &self.path
    }

    /// Re-checks the trace on the composition, then looks for cycle
    /// witnesses of the formulas still open.
    pub fn finish(mut self, tf: &TeamFormulas, num_regions: usize) -> Judgement {
        let illegal = legality(&tf.team, num_regions, &self.path);
        if illegal.is_none() && self.path.len() <= MAX_WITNESS_EVENTS {
            let cycles = candidate_cycles(&self.path);
            let word_of = |group: Option<usize>| -> Vec<BTreeSet<String>> { self.path.iter().map(|(_, s)| tf.letter(s, group)).collect() };
            let mut team_word: Option<Vec<BTreeSet<String>>> = None;
            for (k, f) in tf.formulas.iter().enumerate() {
                if self.outcomes[k] != FormulaOutcome::Open {
                    continue;
                }
                let own;
                let word = match f.group {
                    None => team_word.get_or_insert_with(|| word_of(None)),
                    Some(_) => {
                        own = word_of(f.group);
                        &own
                    }
                };
                if let Some(&(i, j)) = cycles.iter().find(|&&(i, j)| holds_on_lasso(&f.formula, &word[..i], &word[i..j])) {
                    self.outcomes[k] = FormulaOutcome::Witnessed { from_step: self.path[i].0, to_step: self.path[j].0 };
                }
            }
        }
        Judgement { outcomes: self.outcomes, events: self.path.len(), illegal }
    }
}

/// Why `path` is not an execution of the team's composition, if it is not.
fn legality(team: &Team, num_regions: usize, path: &[(usize, Vec<GroupState>)]) -> Option<String> {
    let comp = match Composition::new(team, num_regions) {
        Ok(c) => c,
        Err(e) => return Some(format!("the team's composition cannot be built: {e}")),
    };
    let first = path.first()?;
    if first.1 != comp.initial() {
        return Some("the trace does not start in the composition's initial state".into());
    }
    for (k, w) in path.windows(2).enumerate() {
        if !comp.successors(&w[0].1).iter().any(|(_, t)| *t == w[1].1) {
            return Some(format!("event {} (control step {}) is not a step of the composition", k + 1, w[1].0));
        }
    }
    None
}

/// The cycles tried as witnesses, as event index pairs `(i, j)` with
/// `path[i]` and `path[j]` the same state, `i < j`: the longest, then the
/// last closed.
fn candidate_cycles(path: &[(usize, Vec<GroupState>)]) -> Vec<(usize, usize)> {
    let mut first: std::collections::HashMap<&[GroupState], usize> = std::collections::HashMap::new();
    let mut previous: std::collections::HashMap<&[GroupState], usize> = std::collections::HashMap::new();
    let mut longest: Option<(usize, usize)> = None;
    let mut last: Option<(usize, usize)> = None;
    for (j, (_, s)) in path.iter().enumerate() {
        if let Some(&i) = first.get(s.as_slice()) {
            if longest.is_none_or(|(a, b)| j - i > b - a) {
                longest = Some((i, j));
            }
            last = previous.get(s.as_slice()).map(|&p| (p, j));
        } else {
            first.insert(s, j);
        }
        previous.insert(s, j);
    }
    let mut out: Vec<(usize, usize)> = longest.into_iter().collect();
    if let Some(l) = last.filter(|l| Some(*l) != longest) {
        out.push(l);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan() -> Plan {
        let text = r#"{ "swarmcheck": 1, "name": "two",
  "workspace": { "boundary": [[0,0],[2,0],[2,1],[0,1]],
    "regions": { "A": { "polygon": [[0,0],[1,0],[1,1],[0,1]] }, "B": { "polygon": [[1,0],[2,0],[2,1],[1,1]] } } },
  "robots": { "safety_distance": 0.1, "max_speed": 0.2, "gamma": 50.0 },
  "controller": { "mode": "decentralized", "dt": 0.05, "nominal_gain": 1.0 },
  "teams": [{ "name": "t", "spec": { "swarm": "G F B & F A & G !B" }, "groups": [{ "name": "g", "robots": 1, "run": "A B" }] }] }"#;
        crate::plan::load("two.json", text).unwrap()
    }

    const AT_A: GroupState = GroupState::At { state: 0, waiting: false };
    const AT_B: GroupState = GroupState::At { state: 1, waiting: false };
    const A_TO_B: GroupState = GroupState::Moving { from: 0, to: 1 };
    const B_TO_A: GroupState = GroupState::Moving { from: 1, to: 0 };

    #[test]
    fn a_loop_is_judged_per_conjunct_and_witnessed_on_its_cycle() {
        let plan = plan();
        let tf = TeamFormulas::new(&plan, 0);
        let mut j = TraceJudge::new(&tf);
        let mut violated = Vec::new();
        for (step, s) in [AT_A, A_TO_B, AT_B, B_TO_A, AT_A, A_TO_B].into_iter().enumerate() {
            violated.extend(j.observe(&tf, step, vec![s]));
        }
        // `G !B` breaks at the departure towards B (B holds while moving), with no doubt.
        assert_eq!(violated, vec![(2, None)]);
        let out = j.finish(&tf, 2);
        assert_eq!(out.illegal, None);
        assert_eq!(out.events, 6);
        assert_eq!(
            out.outcomes,
            vec![
                FormulaOutcome::Witnessed { from_step: 0, to_step: 4 },
                FormulaOutcome::Satisfied { step: 0, event: 0 },
                FormulaOutcome::Violated { step: 1, event: 1 },
            ]
        );
    }

    #[test]
    fn a_trace_the_composition_does_not_allow_is_reported_and_not_witnessed() {
        let plan = plan();
        let tf = TeamFormulas::new(&plan, 0);
        let mut j = TraceJudge::new(&tf);
        // AT A straight to AT B skips the MOVING condition.
        for (step, s) in [AT_A, AT_B, B_TO_A, AT_A].into_iter().enumerate() {
            j.observe(&tf, step, vec![s]);
        }
        let out = j.finish(&tf, 2);
        assert!(out.illegal.as_deref().is_some_and(|w| w.contains("event 1")), "{:?}", out.illegal);
        assert_eq!(out.outcomes[0], FormulaOutcome::Open);
        // Nor may a trace start elsewhere than the initial state.
        let mut j = TraceJudge::new(&tf);
        j.observe(&tf, 0, vec![AT_B]);
        assert!(j.finish(&tf, 2).illegal.is_some());
    }
}
