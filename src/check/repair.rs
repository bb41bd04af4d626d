//! Repair hints: when a team's spec is refuted (typically a safety conjunct
//! broken because groups leave a synchronization at different times), search
//! for the smallest set of extra sync barriers (the reference's dots) that
//! makes the whole spec hold, and report it with the corrected runs.
//!
//! A barrier is one new sync label put on one controller state without a
//! label in each of at least two groups (all groups first). The search is
//! breadth-first over the number of added barriers (1, 2, .. `max_added`),
//! in a fixed order, so the first repair found is one of the smallest:
//! within a level, barriers over all groups come before barriers over
//! fewer groups, and "aligned" barriers (the same state index in every
//! chosen group, i.e. the same run position for runs of equal shape) before
//! the others. Every candidate is re-verified from scratch with the
//! checker's own entry points (`check::formula`, `check::deadlock`): every
//! formula must hold and no deadlock be reachable. No unverified repair is
//! ever suggested; a search that hits its candidate cap, or in which some
//! candidate's check stopped at the state limit, says so.
//!
//! Cost: at most `max_candidates` candidates, each one model check per
//! formula (robot formulas: one per group) and one deadlock search.
//!
//! This module owns the search and the printing of runs in the plan's run
//! notation (docs/plan-format.md, "`run`"); it knows nothing of plan loading.

use crate::automata::Tgba;
use crate::check::deadlock::{find_deadlock_only, DeadlockOutcome};
use crate::check::formula::{check_formula_with_tgba, check_robot_formula_with_tgba, Outcome, Reduction};
use crate::limits::Budget;
use crate::ltl::Formula;
use crate::plan::run::{auto_label, write_run};
use crate::plan::{Lts, Team};
use crate::skeleton::{Composition, Scope};
use std::collections::{BTreeMap, BTreeSet};
use std::ops::ControlFlow;

/// How many barriers a suggested repair adds at most (the temporal
/// family's repair hint and the one-at-a-time remedy alike).
pub const MAX_ADDED_BARRIERS: usize = 2;

/// Every formula of `team`'s spec as the search reads it: each swarm
/// conjunct, then each robot formula.
pub fn team_spec(team: &Team) -> Vec<(Formula, SpecKind)> {
    let mut formulas: Vec<(Formula, SpecKind)> =
        crate::ltl::conjuncts(&team.swarm.formula).into_iter().map(|f| (f, SpecKind::Swarm)).collect();
    formulas.extend(team.robot.iter().map(|r| (r.formula.clone(), SpecKind::Robot)));
    formulas
}

/// How many candidate repairs [`suggest_repair`] verifies at most.
pub const DEFAULT_MAX_CANDIDATES: usize = 2_000;

/// Which reading a formula of the spec gets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpecKind {
    /// A swarm (team-level) formula, over the whole team's regions.
    Swarm,
    /// A robot formula, checked group by group.
    Robot,
}

/// One controller state that receives a new sync label.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AddedSync {
    pub group: usize,
    pub state: usize,
    /// The label's name in the repaired team.
    pub label: String,
}

/// The checks a repaired team passed: one `Outcome::Holds` per formula (in
/// the order given) and a deadlock search that found none.
#[derive(Clone, Debug)]
pub struct RepairVerification {
    pub formulas: Vec<Outcome>,
    pub deadlock: DeadlockOutcome,
}

// One outcome per search: the size difference between variants is harmless.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub enum RepairOutcome {
    /// The spec already holds and no deadlock is reachable: nothing to repair.
    NotNeeded { checked: RepairVerification },
    /// A smallest verified repair.
    Found {
        added: Vec<AddedSync>,
        /// The repaired copy of the team.
        team: Team,
        /// Per group: its corrected run in the run notation (a group whose
        /// controller is not of run form gets `lts: ...`, see [`describe_group`]).
        runs: Vec<String>,
        /// Indices of the formulas refuted on the original team.
        refuted: Vec<usize>,
        /// Candidates verified before this one was found (itself included).
        tried: usize,
        /// Candidates skipped because their check was inconclusive (if not 0,
        /// a smaller repair may exist among them).
        inconclusive: usize,
        checked: RepairVerification,
    },
    /// Every candidate up to `max_added` barriers was verified and refuted.
    NotFound { tried: usize, reason: String },
    /// No conclusion: the original check, or the search, stopped early.
    Inconclusive { reason: String },
}

/// A barrier: one `(group, state)` per participating group, by group.
type Barrier = Vec<(usize, usize)>;

/// Searches for at most `max_added` extra barriers that make every formula of
/// `formulas` hold on `team` with no reachable deadlock, verifying at most
/// [`DEFAULT_MAX_CANDIDATES`] candidates, each search within `budget`
/// (which also bounds the search as a whole by its deadline).
pub fn suggest_repair<S: AsRef<str>>(
    team: &Team,
    num_regions: usize,
    region_names: &[S],
    formulas: &[(Formula, SpecKind)],
    budget: &Budget,
    max_added: usize,
) -> RepairOutcome {
    suggest_repair_bounded(team, num_regions, region_names, formulas, budget, max_added, DEFAULT_MAX_CANDIDATES)
}

/// As [`suggest_repair`], with the cap on verified candidates given.
pub fn suggest_repair_bounded<S: AsRef<str>>(
    team: &Team,
    num_regions: usize,
    region_names: &[S],
    formulas: &[(Formula, SpecKind)],
    budget: &Budget,
    max_added: usize,
    max_candidates: usize,
) -> RepairOutcome {
    if let Err(e) = Composition::new(team, num_regions) {
        return RepairOutcome::Inconclusive { reason: format!("malformed team: {e}") };
    }
    let checker = match Checker::new(num_regions, region_names, formulas, budget) {
        Ok(checker) => checker,
        Err(outcome) => return outcome,
    };
    let refuted = match checker.refuted_on(team) {
        ControlFlow::Continue(refuted) => refuted,
        ControlFlow::Break(outcome) => return outcome,
    };
    // Refuted formulas first: a bad candidate usually fails them at once.
    let all: Vec<usize> = (0..formulas.len()).collect();
    let order: Vec<usize> = refuted.iter().copied().chain(all.iter().copied().filter(|k| !refuted.contains(k))).collect();
    let (singles, singles_complete) = single_barriers(team, max_candidates);
    let mut search =
        Search { team, checker: &checker, names: fresh_labels(team, max_added), order, max_candidates, tried: 0, inconclusive: 0 };
    for size in 1..=max_added {
        let mut combo: Vec<usize> = (0..size).collect();
        if size > singles.len() {
            break;
        }
        loop {
            let chosen: Vec<&Barrier> = combo.iter().map(|&i| &singles[i]).collect();
            if disjoint(&chosen) {
                if let Some(outcome) = search.verify(&chosen, &refuted) {
                    return outcome;
                }
            }
            if !next_combination(&mut combo, singles.len()) {
                break;
            }
        }
    }
    let Search { tried, inconclusive, .. } = search;
    if inconclusive > 0 || !singles_complete {
        let why = if singles_complete {
            format!("{inconclusive} candidates had an inconclusive check")
        } else {
            "the candidate list was cut at the cap".to_string()
        };
        return RepairOutcome::Inconclusive { reason: format!("no verified repair among {tried} candidates, but {why}") };
    }
    RepairOutcome::NotFound {
        tried,
        reason: format!(
            "no set of at most {max_added} added barriers makes the spec hold \
             ({tried} candidates verified)"
        ),
    }
}

/// The breadth-first search's state: what every candidate is checked
/// with, and how many were verified and how many were inconclusive.
struct Search<'t, 'c, 'f, 'n, 'b, S> {
    team: &'t Team,
    checker: &'c Checker<'f, 'n, 'b, S>,
    /// The labels of the added barriers, in order.
    names: Vec<String>,
    /// The order in which a candidate's formulas are checked.
    order: Vec<usize>,
    max_candidates: usize,
    tried: usize,
    inconclusive: usize,
}

impl<S: AsRef<str>> Search<'_, '_, '_, '_, '_, S> {
    /// Verifies the team with the barriers `chosen` added: the search's
    /// answer if that candidate is a repair, or the search must stop (out
    /// of time or at the candidate cap); `None` to go on.
    fn verify(&mut self, chosen: &[&Barrier], refuted: &[usize]) -> Option<RepairOutcome> {
        let (tried, inconclusive) = (self.tried, self.inconclusive);
        if let Err(limit) = self.checker.budget.check_time() {
            return Some(RepairOutcome::Inconclusive { reason: format!("{limit} after {tried} candidates verified, none a repair") });
        }
        if tried >= self.max_candidates {
            return Some(RepairOutcome::Inconclusive {
                reason: format!(
                    "candidate cap reached: {tried} candidates verified, none a repair \
                     ({inconclusive} inconclusive)"
                ),
            });
        }
        self.tried += 1;
        let repaired = with_barriers(self.team, chosen, &self.names);
        match self.checker.all(&repaired, &self.order) {
            CandidateVerdict::Holds(checked) => {
                let added = added_syncs(&repaired, chosen);
                let (team, added, checked) = canonical(self.checker, &repaired, added, checked, &self.names, &self.order);
                let runs = team.groups.iter().map(|g| describe_group(&g.lts, &team.sync_labels, self.checker.region_names)).collect();
                let (tried, inconclusive, refuted) = (self.tried, self.inconclusive, refuted.to_vec());
                return Some(RepairOutcome::Found { added, team, runs, refuted, tried, inconclusive, checked });
            }
            CandidateVerdict::Fails => {}
            CandidateVerdict::Unknown => self.inconclusive += 1,
        }
        None
    }
}

struct Checker<'f, 'n, 'b, S> {
    num_regions: usize,
    region_names: &'n [S],
    spec: Vec<(&'f Formula, SpecKind, Tgba)>,
    budget: &'b Budget,
}

enum CandidateVerdict {
    Holds(RepairVerification),
    Fails,
    Unknown,
}

impl<'f, 'n, 'b, S: AsRef<str>> Checker<'f, 'n, 'b, S> {
    /// The checker of `formulas`, each with the automaton of its negation;
    /// the search's answer if one cannot be translated.
    fn new(
        num_regions: usize,
        region_names: &'n [S],
        formulas: &'f [(Formula, SpecKind)],
        budget: &'b Budget,
    ) -> Result<Self, RepairOutcome> {
        let mut spec = Vec::with_capacity(formulas.len());
        for (k, (f, kind)) in formulas.iter().enumerate() {
            match crate::automata::ltl_to_tgba(&crate::ltl::negate(f)) {
                Ok(tgba) => spec.push((f, *kind, tgba)),
                Err(e) => {
                    return Err(RepairOutcome::Inconclusive { reason: format!("formula {k}: the negation could not be translated: {e}") })
                }
            }
        }
        Ok(Checker { num_regions, region_names, spec, budget })
    }

    /// The formulas refuted on the original `team` (all must be known), or
    /// the search's answer already: inconclusive, or nothing to repair.
    fn refuted_on(&self, team: &Team) -> ControlFlow<RepairOutcome, Vec<usize>> {
        let mut refuted = Vec::new();
        let mut outcomes = Vec::new();
        for k in 0..self.spec.len() {
            match self.formula(team, k) {
                out @ Outcome::Holds { .. } => outcomes.push(out),
                Outcome::Violated { .. } => refuted.push(k),
                Outcome::Inconclusive { reason, .. } => {
                    return ControlFlow::Break(RepairOutcome::Inconclusive {
                        reason: format!("formula {k} on the original team: {reason}"),
                    })
                }
            }
        }
        let deadlock = match Composition::new(team, self.num_regions) {
            Ok(comp) => find_deadlock_only(&comp, self.budget),
            Err(e) => return ControlFlow::Break(RepairOutcome::Inconclusive { reason: format!("malformed team: {e}") }),
        };
        match &deadlock {
            DeadlockOutcome::Inconclusive { reason, .. } => {
                return ControlFlow::Break(RepairOutcome::Inconclusive {
                    reason: format!("deadlock search on the original team: {reason}"),
                })
            }
            DeadlockOutcome::Holds { .. } if refuted.is_empty() => {
                return ControlFlow::Break(RepairOutcome::NotNeeded { checked: RepairVerification { formulas: outcomes, deadlock } })
            }
            _ => {}
        }
        ControlFlow::Continue(refuted)
    }

    fn formula(&self, team: &Team, k: usize) -> Outcome {
        let (f, kind, tgba) = &self.spec[k];
        match kind {
            SpecKind::Swarm => check_formula_with_tgba(
                &[team],
                self.num_regions,
                self.region_names,
                f,
                tgba,
                Scope::Team,
                self.budget,
                Reduction::PartialOrder,
            ),
            SpecKind::Robot => {
                check_robot_formula_with_tgba(&[team], self.num_regions, self.region_names, f, tgba, self.budget, Reduction::PartialOrder)
            }
        }
    }

    /// Deadlock first (cheapest, and misplaced barriers often deadlock),
    /// then the formulas in `order`; stops at the first failure.
    fn all(&self, team: &Team, order: &[usize]) -> CandidateVerdict {
        let deadlock = match Composition::new(team, self.num_regions) {
            Ok(comp) => find_deadlock_only(&comp, self.budget),
            Err(_) => return CandidateVerdict::Unknown,
        };
        match deadlock {
            DeadlockOutcome::Holds { .. } => {}
            DeadlockOutcome::Violated { .. } => return CandidateVerdict::Fails,
            DeadlockOutcome::Inconclusive { .. } => return CandidateVerdict::Unknown,
        }
        let mut formulas: Vec<Option<Outcome>> = vec![None; self.spec.len()];
        for &k in order {
            match self.formula(team, k) {
                out @ Outcome::Holds { .. } => formulas[k] = Some(out),
                Outcome::Violated { .. } => return CandidateVerdict::Fails,
                Outcome::Inconclusive { .. } => return CandidateVerdict::Unknown,
            }
        }
        match formulas.into_iter().collect::<Option<Vec<_>>>() {
            Some(formulas) => CandidateVerdict::Holds(RepairVerification { formulas, deadlock }),
            None => CandidateVerdict::Unknown,
        }
    }
}

/// Every single barrier, in search order, at most `cap` of them; the flag
/// says whether the list is complete.
fn single_barriers(team: &Team, cap: usize) -> (Vec<Barrier>, bool) {
    let free: Vec<Vec<usize>> =
        team.groups.iter().map(|g| (0..g.lts.states.len()).filter(|&q| g.lts.states[q].sync.is_none()).collect()).collect();
    let n = free.len();
    let mut out = Vec::new();
    // Subsets are visited even when they yield nothing (a group without a
    // free state): bound that walk too.
    let mut steps = 0usize;
    // Subsets of at least two groups, largest first, then lexicographic.
    for size in (2..=n).rev() {
        let mut subset: Vec<usize> = (0..size).collect();
        loop {
            steps += 1;
            if steps > cap.saturating_mul(16) {
                return (out, false);
            }
            if subset.iter().all(|&g| !free[g].is_empty()) {
                let lists: Vec<&Vec<usize>> = subset.iter().map(|&g| &free[g]).collect();
                // Aligned first: the same state index in every chosen group.
                let common: Vec<usize> = lists[0].iter().copied().filter(|q| lists.iter().all(|l| l.contains(q))).collect();
                for &q in &common {
                    if out.len() >= cap {
                        return (out, false);
                    }
                    out.push(subset.iter().map(|&g| (g, q)).collect());
                }
                let lens: Vec<usize> = lists.iter().map(|l| l.len()).collect();
                let mut pos = vec![0usize; size];
                loop {
                    let states: Vec<usize> = (0..size).map(|i| lists[i][pos[i]]).collect();
                    if !states.iter().all(|&q| q == states[0]) {
                        if out.len() >= cap {
                            return (out, false);
                        }
                        out.push(subset.iter().copied().zip(states).collect());
                    }
                    if !advance(&mut pos, &lens) {
                        break;
                    }
                }
            }
            if !next_combination(&mut subset, n) {
                break;
            }
        }
    }
    (out, true)
}

/// The next tuple of `pos` (each `pos[i] < lens[i]`) in lexicographic order.
fn advance(pos: &mut [usize], lens: &[usize]) -> bool {
    for i in (0..pos.len()).rev() {
        pos[i] += 1;
        if pos[i] < lens[i] {
            return true;
        }
        pos[i] = 0;
    }
    false
}

/// The next `k`-combination of `0..n` in lexicographic order, in place.
fn next_combination(c: &mut [usize], n: usize) -> bool {
    let k = c.len();
    let mut i = k;
    while i > 0 {
        i -= 1;
        if c[i] < n - k + i {
            c[i] += 1;
            for j in i + 1..k {
                c[j] = c[j - 1] + 1;
            }
            return true;
        }
    }
    false
}

/// Whether no controller state is used by two of the barriers.
fn disjoint(chosen: &[&Barrier]) -> bool {
    let mut seen = BTreeSet::new();
    chosen.iter().flat_map(|b| b.iter()).all(|p| seen.insert(*p))
}

/// `count` label names `r1`, `r2`, ... that the team does not use yet.
fn fresh_labels(team: &Team, count: usize) -> Vec<String> {
    let used: BTreeSet<&str> = team.sync_labels.iter().map(String::as_str).collect();
    (1..).map(|k| format!("r{k}")).filter(|n| !used.contains(n.as_str())).take(count).collect()
}

/// A copy of `team` with barrier `k` of `chosen` labelled `names[k]`; the
/// team's labels stay sorted and every state's index is remapped.
fn with_barriers(team: &Team, chosen: &[&Barrier], names: &[String]) -> Team {
    let mut t = team.clone();
    let mut labels: Vec<Option<String>> = Vec::new();
    for g in &team.groups {
        for st in &g.lts.states {
            labels.push(st.sync.and_then(|l| team.sync_labels.get(l).cloned()));
        }
    }
    let mut offset = Vec::new();
    let mut base = 0;
    for g in &team.groups {
        offset.push(base);
        base += g.lts.states.len();
    }
    for (b, name) in chosen.iter().zip(names) {
        for &(g, q) in b.iter() {
            labels[offset[g] + q] = Some(name.clone());
        }
    }
    relabel(&mut t, &labels, &offset);
    t
}

/// Sets every state's label to `labels[offset[g] + q]` (by name), with the
/// team's label list rebuilt sorted from the names used and the old ones.
fn relabel(t: &mut Team, labels: &[Option<String>], offset: &[usize]) {
    let mut all: BTreeSet<String> = labels.iter().flatten().cloned().collect();
    // Keep labels no state uses (they are part of the team as written).
    let used_before: BTreeSet<usize> = t.groups.iter().flat_map(|g| g.lts.states.iter().filter_map(|s| s.sync)).collect();
    for (i, l) in t.sync_labels.iter().enumerate() {
        if !used_before.contains(&i) {
            all.insert(l.clone());
        }
    }
    let sorted: Vec<String> = all.into_iter().collect();
    let index: BTreeMap<&str, usize> = sorted.iter().enumerate().map(|(i, n)| (n.as_str(), i)).collect();
    for (g, group) in t.groups.iter_mut().enumerate() {
        for (q, st) in group.lts.states.iter_mut().enumerate() {
            st.sync = labels[offset[g] + q].as_deref().and_then(|n| index.get(n).copied());
        }
    }
    t.sync_labels = sorted.clone();
}

fn added_syncs(team: &Team, chosen: &[&Barrier]) -> Vec<AddedSync> {
    let mut out: Vec<AddedSync> = chosen
        .iter()
        .flat_map(|b| b.iter())
        .map(|&(g, q)| AddedSync {
            group: g,
            state: q,
            label: team.groups[g].lts.states[q].sync.and_then(|l| team.sync_labels.get(l).cloned()).unwrap_or_default(),
        })
        .collect();
    out.sort_by_key(|a| (a.group, a.state));
    out
}

/// The run shape of a controller: `Some(np)` when it is the chain
/// `0 -> 1 -> .. -> n-1 -> np` from state 0 (a prefix `0..np`, then the
/// loop `np..n`), as the plan builds a `run`.
pub fn run_shape(lts: &Lts) -> Option<usize> {
    let n = lts.states.len();
    if n == 0 || lts.initial != 0 || lts.succ.len() != n {
        return None;
    }
    for q in 0..n - 1 {
        if lts.succ[q] != [q + 1] {
            return None;
        }
    }
    match lts.succ[n - 1].as_slice() {
        [np] if *np < n => Some(*np),
        _ => None,
    }
}

/// A label name the run notation can produce unnamed (`3`, `p2`).
fn is_auto_style(name: &str) -> bool {
    let digits = name.strip_prefix('p').unwrap_or(name);
    !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit())
}

/// If the team's run-form groups can be relabelled consistently so that
/// every auto-style or added label is the one the run notation gives its
/// position (`G* C G D* G* A*` rather than `G* C G D* G*r1 A*3`), the
/// relabelled team, re-verified; otherwise `repaired` as it is.
fn canonical<S: AsRef<str>>(
    checker: &Checker<'_, '_, '_, S>,
    repaired: &Team,
    added: Vec<AddedSync>,
    checked: RepairVerification,
    new_names: &[String],
    order: &[usize],
) -> (Team, Vec<AddedSync>, RepairVerification) {
    let keep = (repaired.clone(), added.clone(), checked.clone());
    let renamable = |n: &str| is_auto_style(n) || new_names.iter().any(|m| m == n);
    let name_of = |l: usize| repaired.sync_labels.get(l).cloned();
    let mut map: BTreeMap<String, String> = BTreeMap::new();
    for g in &repaired.groups {
        let Some(np) = run_shape(&g.lts) else {
            continue;
        };
        let (mut kp, mut kl) = (0, 0);
        for (q, st) in g.lts.states.iter().enumerate() {
            let Some(name) = st.sync.and_then(name_of) else {
                continue;
            };
            let want = if q < np {
                kp += 1;
                auto_label(true, kp)
            } else {
                kl += 1;
                auto_label(false, kl)
            };
            if !renamable(&name) {
                continue;
            }
            match map.get(&name) {
                Some(w) if *w != want => return keep,
                Some(_) => {}
                None => {
                    map.insert(name, want);
                }
            }
        }
    }
    let rename = |n: &str| map.get(n).cloned().unwrap_or_else(|| n.to_string());
    let images: BTreeSet<String> = repaired.sync_labels.iter().map(|n| rename(n)).collect();
    if images.len() != repaired.sync_labels.len() || map.iter().all(|(a, b)| a == b) {
        return keep;
    }
    let mut labels = Vec::new();
    let mut offset = Vec::new();
    for g in &repaired.groups {
        offset.push(labels.len());
        for st in &g.lts.states {
            labels.push(st.sync.and_then(name_of).map(|n| rename(&n)));
        }
    }
    let mut t = repaired.clone();
    relabel(&mut t, &labels, &offset);
    // The relabelled team is isomorphic, but it is what gets reported:
    // verify it as such.
    match checker.all(&t, order) {
        CandidateVerdict::Holds(checked) => {
            let added = added.into_iter().map(|a| AddedSync { label: rename(&a.label), ..a }).collect();
            (t, added, checked)
        }
        _ => keep,
    }
}

/// A group's controller in the run notation when it has the run shape: each
/// dotted state is `R*` when its label is the one its position gets
/// (k-th dot of the loop `k`, of the prefix `pk`), `R*label` otherwise, so
/// that the plan's run rule reads back exactly these labels. Any other
/// controller is written `lts: q0:A -> q1; q1:G*r1 -> q0 q2; ...` (state,
/// region, label, successors). A region without a name is `#<index>`.
pub fn describe_group<S: AsRef<str>>(lts: &Lts, sync_labels: &[String], region_names: &[S]) -> String {
    let region = |r: usize| region_names.get(r).map(|n| n.as_ref().to_string()).unwrap_or_else(|| format!("#{r}"));
    let label = |l: usize| sync_labels.get(l).cloned().unwrap_or_else(|| format!("#{l}"));
    match run_shape(lts) {
        Some(np) => {
            let named: Vec<(String, Option<String>)> = lts.states.iter().map(|st| (region(st.region), st.sync.map(label))).collect();
            let states: Vec<(&str, Option<&str>)> = named.iter().map(|(r, l)| (r.as_str(), l.as_deref())).collect();
            write_run(&states, np)
        }
        None => {
            let parts: Vec<String> = lts
                .states
                .iter()
                .enumerate()
                .map(|(q, st)| {
                    let mut s = format!("{}:{}", st.name, region(st.region));
                    if let Some(l) = st.sync {
                        s.push('*');
                        s.push_str(&label(l));
                    }
                    let succ: Vec<&str> = lts.succ[q].iter().filter_map(|&t| lts.states.get(t).map(|x| x.name.as_str())).collect();
                    if q == lts.initial {
                        s.insert_str(0, "initial ");
                    }
                    format!("{s} -> {}", succ.join(" "))
                })
                .collect();
            format!("lts: {}", parts.join("; "))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltl::parse;
    use crate::plan::{Group, LtsState, Spec};

    const EX1: [&str; 7] = ["A", "B", "C", "D", "E", "F", "G"];
    const EX2: [&str; 9] = ["A", "B", "C", "D", "E", "F", "G", "H", "I"];

    /// A run read by the plan's rule: `(region, label)` per state, the
    /// number of prefix states. The k-th dotted loop state gets `k`, the
    /// k-th dotted prefix state `pk`, `R*name` gets `name`.
    fn read_run(run: &str) -> (Vec<(String, Option<String>)>, usize) {
        let p = crate::plan::run::parse_run(run).unwrap_or_else(|e| panic!("{run}: {}", e.message));
        (p.prefix.iter().chain(&p.cycle).map(|s| (s.region.clone(), s.sync.clone())).collect(), p.prefix.len())
    }

    /// A team built from runs as the plan loader builds it.
    fn run_team(name: &str, runs: &[(&str, &str)], regions: &[&str]) -> Team {
        let read: Vec<_> = runs.iter().map(|(_, r)| read_run(r)).collect();
        let labels: BTreeSet<String> = read.iter().flat_map(|(s, _)| s.iter().filter_map(|(_, l)| l.clone())).collect();
        let labels: Vec<String> = labels.into_iter().collect();
        let groups = runs
            .iter()
            .zip(&read)
            .map(|((gname, _), (states, np))| {
                let n = states.len();
                Group {
                    name: gname.to_string(),
                    robots: vec![format!("{gname}.1")],
                    lts: Lts {
                        states: states
                            .iter()
                            .enumerate()
                            .map(|(q, (r, l))| LtsState {
                                name: if q < *np { format!("p{q}") } else { format!("l{}", q - np) },
                                region: regions.iter().position(|x| x == r).unwrap(),
                                sync: l.as_ref().map(|l| labels.binary_search(l).unwrap()),
                            })
                            .collect(),
                        initial: 0,
                        succ: (0..n).map(|q| vec![if q + 1 < n { q + 1 } else { *np }]).collect(),
                    },
                    json_path: String::new(),
                    run: None,
                }
            })
            .collect();
        Team {
            name: name.into(),
            max_speed: 1.0,
            model: Default::default(),
            swarm: Spec { text: "true".into(), formula: Formula::True, json_path: String::new() },
            robot: Vec::new(),
            groups,
            sync_labels: labels,
            resources: Vec::new(),
        }
    }

    fn example1() -> Team {
        run_team("ex1", &[("T11", "G* C G D* G A*"), ("T12", "G* C G E* G A*"), ("T13", "G* C G F* G B*")], &EX1)
    }

    fn example2() -> Team {
        run_team("ex2", &[("T21", "A* C E F I* F* E C"), ("T22", "B* C E F G* F* E C"), ("T23", "B* C E F H* F* E C")], &EX2)
    }

    fn swarm(text: &str) -> (Formula, SpecKind) {
        (parse(text).unwrap(), SpecKind::Swarm)
    }

    fn robot(text: &str) -> (Formula, SpecKind) {
        (parse(text).unwrap(), SpecKind::Robot)
    }

    /// Independent re-check of a Found outcome: every formula and the
    /// deadlock search on the returned team; the added states were free
    /// and now carry their label; the runs read back as the team.
    fn assert_sound(original: &Team, out: &RepairOutcome, names: &[&str], formulas: &[(Formula, SpecKind)]) {
        let RepairOutcome::Found { added, team, runs, .. } = out else {
            panic!("expected a repair, got {out:?}");
        };
        for (f, kind) in formulas {
            let o = match kind {
                SpecKind::Swarm => {
                    crate::check::check_formula(&[team], names.len(), names, f, Scope::Team, &crate::limits::Budget::states(1_000_000))
                }
                SpecKind::Robot => {
                    crate::check::check_robot_formula(&[team], names.len(), names, f, &crate::limits::Budget::states(1_000_000))
                }
            };
            assert!(matches!(o, Outcome::Holds { .. }), "{o:?}");
        }
        let comp = Composition::new(team, names.len()).unwrap();
        assert!(matches!(
            crate::check::deadlock::find_deadlock(&comp, &crate::limits::Budget::states(1_000_000)),
            DeadlockOutcome::Holds { .. }
        ));
        for a in added {
            assert!(original.groups[a.group].lts.states[a.state].sync.is_none());
            let l = team.groups[a.group].lts.states[a.state].sync.unwrap();
            assert_eq!(team.sync_labels[l], a.label);
        }
        // Nothing but the added states changed their barrier: the same
        // partition of states into labels, plus the new ones.
        let key = |t: &Team, g: usize, q: usize| t.groups[g].lts.states[q].sync.map(|l| t.sync_labels[l].clone());
        for (g, gr) in original.groups.iter().enumerate() {
            for q in 0..gr.lts.states.len() {
                for (h, hr) in original.groups.iter().enumerate() {
                    for p in 0..hr.lts.states.len() {
                        if key(original, g, q).is_some() && key(original, h, p).is_some() {
                            assert_eq!(key(original, g, q) == key(original, h, p), key(team, g, q) == key(team, h, p));
                        }
                    }
                }
            }
        }
        assert_eq!(runs.len(), team.groups.len());
        for (g, run) in runs.iter().enumerate() {
            let lts = &team.groups[g].lts;
            let Some(np) = run_shape(lts) else {
                assert!(run.starts_with("lts: "));
                continue;
            };
            let (states, rnp) = read_run(run);
            assert_eq!(rnp, np, "{run}");
            let want: Vec<(String, Option<String>)> =
                lts.states.iter().map(|s| (names[s.region].to_string(), s.sync.map(|l| team.sync_labels[l].clone()))).collect();
            assert_eq!(states, want, "{run}");
        }
    }

    #[test]
    fn example1_repair_adds_a_barrier_at_the_g_before_a_and_b() {
        let team = example1();
        let spec = vec![swarm("G !((A | B) & ('D' | 'E' | 'F'))"), swarm("G F (D & E & 'F' & !A & !B & !C & !'G')"), robot("G F C")];
        let out = suggest_repair(&team, 7, &EX1, &spec, &crate::limits::Budget::states(1_000_000), 2);
        assert_sound(&team, &out, &EX1, &spec);
        let RepairOutcome::Found { added, runs, refuted, inconclusive, checked, .. } = &out else { unreachable!() };
        assert_eq!(refuted, &vec![0]);
        assert_eq!(*inconclusive, 0);
        let at: Vec<(usize, usize)> = added.iter().map(|a| (a.group, a.state)).collect();
        assert_eq!(at, vec![(0, 4), (1, 4), (2, 4)]);
        assert!(added.iter().all(|a| a.label == "3"));
        assert_eq!(runs, &vec!["G* C G D* G* A*".to_string(), "G* C G E* G* A*".to_string(), "G* C G F* G* B*".to_string(),]);
        assert_eq!(checked.formulas.len(), 3);
        assert!(checked.formulas.iter().all(|o| matches!(o, Outcome::Holds { .. })));
    }

    #[test]
    fn example2_repair_adds_a_barrier_at_c_after_leaving_a_and_b() {
        let team = example2();
        let spec = vec![swarm("G !(('G' | H | I) & (A | B))")];
        let out = suggest_repair(&team, 9, &EX2, &spec, &crate::limits::Budget::states(1_000_000), 2);
        assert_sound(&team, &out, &EX2, &spec);
        let RepairOutcome::Found { added, runs, .. } = &out else { unreachable!() };
        let at: Vec<(usize, usize)> = added.iter().map(|a| (a.group, a.state)).collect();
        assert_eq!(at, vec![(0, 1), (1, 1), (2, 1)]);
        assert_eq!(runs[0], "A* C* E F I* F* E C");
        assert_eq!(runs[1], "B* C* E F G* F* E C");
        assert_eq!(runs[2], "B* C* E F H* F* E C");
    }

    #[test]
    fn spec_that_holds_needs_no_repair() {
        let team = example1();
        let spec = vec![swarm("G F (D & E & 'F')"), robot("G F C")];
        match suggest_repair(&team, 7, &EX1, &spec, &crate::limits::Budget::states(1_000_000), 2) {
            RepairOutcome::NotNeeded { checked } => {
                assert_eq!(checked.formulas.len(), 2);
                assert!(matches!(checked.deadlock, DeadlockOutcome::Holds { .. }));
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn unreachable_liveness_is_not_found_after_every_candidate() {
        // Nobody ever visits H: no barrier can help.
        let team = example1();
        let spec = vec![swarm("G F A"), swarm("F H")];
        let names: Vec<&str> = EX1.iter().copied().chain(["H"]).collect();
        match suggest_repair(&team, 8, &names, &spec, &crate::limits::Budget::states(1_000_000), 1) {
            RepairOutcome::NotFound { tried, .. } => {
                // 3 groups x 3 free states: 27 team-wide, 3 x 9 pairwise.
                assert_eq!(tried, 27 + 27);
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn liveness_needing_a_meeting_gets_a_verified_barrier() {
        // g1 cycles A B, g2 cycles C D: a fair run can keep A and C apart
        // forever; a barrier at A and C makes them meet.
        let team = run_team("meet", &[("g1", "A B"), ("g2", "C D")], &EX1);
        let spec = vec![swarm("G F (A & C)")];
        let out = suggest_repair(&team, 7, &EX1, &spec, &crate::limits::Budget::states(100_000), 2);
        assert_sound(&team, &out, &EX1, &spec);
        let RepairOutcome::Found { runs, .. } = &out else { unreachable!() };
        assert_eq!(runs, &vec!["A* B".to_string(), "C* D".to_string()]);
    }

    #[test]
    fn candidate_cap_gives_inconclusive_never_a_repair() {
        let team = example1();
        let spec = vec![swarm("G !((A | B) & ('D' | 'E' | 'F'))")];
        // The aligned candidates come first: C (1) and G (2) fail, G (4) works.
        match suggest_repair_bounded(&team, 7, &EX1, &spec, &crate::limits::Budget::states(1_000_000), 1, 2) {
            RepairOutcome::Inconclusive { reason } => assert!(reason.contains("cap"), "{reason}"),
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            suggest_repair_bounded(&team, 7, &EX1, &spec, &crate::limits::Budget::states(1_000_000), 1, 3),
            RepairOutcome::Found { tried: 3, .. }
        ));
    }

    #[test]
    fn state_limit_on_the_original_is_inconclusive() {
        let team = example1();
        let spec = vec![swarm("G !((A | B) & ('D' | 'E' | 'F'))")];
        assert!(matches!(suggest_repair(&team, 7, &EX1, &spec, &crate::limits::Budget::states(10), 1), RepairOutcome::Inconclusive { .. }));
    }

    #[test]
    fn explicit_labels_are_kept_and_printed_when_numbering_cannot_match() {
        // Example 1 with its middle barrier named `meet`: the name stays.
        let team = run_team("named", &[("T11", "G* C G D*meet G A*"), ("T12", "G* C G E*meet G A*"), ("T13", "G* C G F*meet G B*")], &EX1);
        let spec = vec![swarm("G !((A | B) & ('D' | 'E' | 'F'))")];
        let out = suggest_repair(&team, 7, &EX1, &spec, &crate::limits::Budget::states(1_000_000), 1);
        assert_sound(&team, &out, &EX1, &spec);
        let RepairOutcome::Found { runs, .. } = &out else { unreachable!() };
        assert_eq!(runs[0], "G* C G D*meet G* A*");
        // A label that is not its position's number is written out.
        let lts = &run_team("t", &[("g", "A ; B*x C*")], &EX1).groups[0].lts;
        // The loop's dots are `B` (label index 1) and `C` (index 0).
        let labels = vec!["r1".to_string(), "x".to_string()];
        assert_eq!(describe_group(lts, &labels, &EX1), "A ; B*x C*r1");
        let labels = vec!["2".to_string(), "x".to_string()];
        assert_eq!(describe_group(lts, &labels, &EX1), "A ; B*x C*");
        let labels = vec!["p1".to_string(), "1".to_string()];
        assert_eq!(describe_group(lts, &labels, &EX1), "A ; B* C*p1");
    }

    #[test]
    fn relabelling_keeps_the_barrier_partition_for_prefixes_and_lts_groups() {
        use crate::skeleton::testkit::{lts_group, Rng};
        // Random run-form and lts-form teams: every Found repair re-verifies,
        // and its runs read back as the team's labels.
        let mut rng = Rng(0x7e9a_1200_0000_0011);
        let formulas = ["G !(A & C)", "G !(B & D)", "G F (A & C)", "G (A -> F D)"];
        let mut found = 0;
        for _ in 0..24 {
            let runs: Vec<String> = (0..2 + rng.below(2))
                .map(|_| {
                    let n = 2 + rng.below(3);
                    let np = rng.below(2);
                    let mut toks = Vec::new();
                    for q in 0..n {
                        if q == np && np > 0 {
                            toks.push(";".to_string());
                        }
                        let r = ["A", "B", "C", "D"][rng.below(4)];
                        toks.push(match rng.below(4) {
                            0 => format!("{r}*"),
                            _ => r.to_string(),
                        });
                    }
                    toks.join(" ")
                })
                .collect();
            let pairs: Vec<(String, &str)> = runs.iter().enumerate().map(|(g, r)| (format!("g{g}"), r.as_str())).collect();
            let pairs: Vec<(&str, &str)> = pairs.iter().map(|(n, r)| (n.as_str(), *r)).collect();
            let mut team = run_team("rand", &pairs, &EX1);
            if rng.below(3) == 0 {
                // One lts-form group that shares no label.
                team.groups.push(lts_group("x", &[(0, None), (3, None)], 0, &[(0, 1), (1, 0), (0, 0)]));
            }
            let spec = vec![swarm(formulas[rng.below(formulas.len())])];
            let out = suggest_repair(&team, 7, &EX1, &spec, &crate::limits::Budget::states(200_000), 1);
            match &out {
                RepairOutcome::Found { .. } => {
                    found += 1;
                    assert_sound(&team, &out, &EX1, &spec);
                }
                RepairOutcome::NotNeeded { .. } | RepairOutcome::NotFound { .. } => {}
                RepairOutcome::Inconclusive { reason } => panic!("{reason}"),
            }
        }
        assert!(found > 0, "no repair in the sample: the test checks nothing");
    }
}
