//! The `temporal/...` and `sync/...` obligations: every top-level conjunct of
//! each team's swarm formula, every robot formula, every conjunct of the
//! top-level spec, and each team's barrier deadlock check, over every weakly
//! fair asynchronous execution (docs/plan-format.md, "Execution semantics").
//!
//! Counterexamples have been replayed by `check::replay` (composition rules
//! and the formula's direct semantics) before they reach this module; they
//! are written to `counterexamples/<plan>/`.

use std::collections::BTreeMap;

use crate::cert::evidence::{
    AddedSyncPoint, DeadlockCounterexample, DeadlockFreeEvidence, DeadlockPathEvidence, Evidence, FormulaEvidence, GroupPlace,
    LassoCounterexample, LassoEvidence, LassoRecord, Repair, StarvedGroup, StateRecord,
};
use crate::cert::model::{Method, Obligation, ObligationId, OutputFile, Status, StopKind, StopReason, Verdict};
use crate::check::atoms::{true_group_props, GroupProp};
use crate::check::deadlock::{find_deadlock, DeadlockOutcome};
use crate::check::formula::{check_formula, check_robot_formula, check_robot_formula_over, Doubt, Outcome, Reduction};
use crate::check::repair::{suggest_repair, RepairOutcome};
use crate::check::{symmetry, Lasso};
use crate::ids::FormulaKind;
use crate::limits::Budget;
use crate::ltl::{self, Formula};
use crate::plan::{Plan, Spec, Team};
use crate::skeleton::{Composition, GlobalState, GroupView, Scope, Step};

const FAIRNESS: &str = "weak fairness per group: a group that stays able to step eventually steps";

fn group_place(v: &GroupView) -> (String, GroupPlace) {
    match v {
        GroupView::At { group, state, region, waiting } => {
            (group.clone(), GroupPlace::At { at: state.clone(), region: region.clone(), waiting: *waiting })
        }
        GroupView::Moving { group, from, to, regions } => {
            (group.clone(), GroupPlace::Moving { moving: [from.clone(), to.clone()], regions: regions.clone() })
        }
    }
}

/// A readable description of a step, in the plan's words: the group (as
/// the state lists it) and the regions, never the controller's state names.
pub fn describe_step(comp: &Composition<'_>, step: &Step, regions: &[String]) -> String {
    let region = |g: usize, q: usize| {
        let r = comp.group(g).lts.states[q].region;
        regions.get(r).cloned().unwrap_or_else(|| format!("#{r}"))
    };
    match step {
        Step::Depart { group, from, to } => {
            format!("{} leaves {} for {}", comp.group_key(*group), region(*group, *from), region(*group, *to))
        }
        Step::Arrive { group, to, released, .. } => {
            let (g, b) = (comp.group_key(*group), region(*group, *to));
            if released.is_empty() {
                if comp.group(*group).lts.states[*to].sync.is_some() {
                    format!("{g} arrives in {b} and waits at its barrier")
                } else {
                    format!("{g} arrives in {b}")
                }
            } else {
                let names: Vec<&str> = released.iter().map(|&r| comp.group_key(r)).collect();
                format!("{g} arrives in {b}; the barrier releases {}", names.join(", "))
            }
        }
        Step::Stutter => "no group can step (deadlock: the state repeats forever)".into(),
    }
}

/// How a run's states are shown: the plan's region names, whose
/// propositions are read, and the formula's group atoms (their true ones
/// are listed with the regions).
struct Shown<'r> {
    regions: &'r [String],
    scope: Scope,
    group_props: &'r [GroupProp],
}

fn state_view(comp: &Composition<'_>, s: &GlobalState, moved: Option<&Step>, shown: &Shown<'_>) -> StateRecord {
    let view = comp.describe(s, shown.regions, shown.scope);
    let groups: BTreeMap<String, GroupPlace> = view.groups.iter().map(group_place).collect();
    let mut true_props = view.true_props;
    true_props.extend(true_group_props(comp, s, shown.group_props).map(String::from));
    true_props.sort();
    StateRecord { moved: moved.map(|m| describe_step(comp, m, shown.regions)), groups, true_props }
}

/// A run as certificate states: each state with the step that led to it
/// (`moved`, null for the first state of the run).
fn path_views(
    comp: &Composition<'_>,
    states: &[(&GlobalState, &Step)],
    before_first: Option<&Step>,
    shown: &Shown<'_>,
) -> Vec<StateRecord> {
    let mut prev = before_first;
    let mut out = Vec::new();
    for (s, step) in states {
        out.push(state_view(comp, s, prev, shown));
        prev = Some(step);
    }
    out
}

fn lasso_view(comp: &Composition<'_>, lasso: &Lasso, shown: &Shown<'_>) -> LassoRecord {
    let pre: Vec<(&GlobalState, &Step)> = lasso.prefix.iter().map(|(s, st)| (&s.comp, st)).collect();
    let cyc: Vec<(&GlobalState, &Step)> = lasso.cycle.iter().map(|(s, st)| (&s.comp, st)).collect();
    // The step into the cycle's first state: the prefix's last step, or (no prefix) the cycle's last.
    let into_cycle = pre.last().or(cyc.last()).map(|(_, st)| *st);
    let first_is_initial = pre.is_empty();
    let prefix = path_views(comp, &pre, None, shown);
    let mut cycle = path_views(comp, &cyc, into_cycle, shown);
    if first_is_initial {
        // The run starts at the cycle's first state: nothing moved before it.
        if let Some(first) = cycle.first_mut() {
            first.moved = None;
        }
    }
    LassoRecord { prefix, cycle, cycle_closes_with: cyc.last().map(|(_, st)| describe_step(comp, st, shown.regions)) }
}

/// The teams a formula is checked over, and whose groups' regions it reads:
/// a team alone, every team (the plan's `spec`), or a team with the teams
/// its resources couple it with (`Plan::coupled_teams`), reading its own
/// groups only.
struct Composed<'t> {
    teams: Vec<&'t Team>,
    reads: Scope,
    /// For coupled teams: the method's assumption that says so.
    note: Option<String>,
}

impl<'t> Composed<'t> {
    fn team(plan: &'t Plan, t: usize) -> Composed<'t> {
        let coupled = plan.coupled_teams(t);
        if coupled.len() == 1 {
            return Composed { teams: vec![&plan.teams[t]], reads: Scope::Team, note: None };
        }
        let teams: Vec<&Team> = coupled.iter().map(|&u| &plan.teams[u]).collect();
        // `coupled` holds `t` (it starts from it): its groups in the composition's numbering.
        let own = crate::plan::Roster::of_teams(&teams).team(coupled.iter().position(|&u| u == t).unwrap_or(0)).groups.clone();
        let others: Vec<&str> = coupled.iter().filter(|&&u| u != t).map(|&u| plan.teams[u].name.as_str()).collect();
        let note = format!(
            "composed with team(s) {} (they share resources, docs/plan-format.md rule 8): their groups move and hold the locks, the formula reads team {}'s groups only",
            others.join(", "),
            plan.teams[t].name
        );
        Composed { teams, reads: Scope::Groups(own.start, own.end), note: Some(note) }
    }
}

struct Ctx<'a> {
    plan: &'a Plan,
    regions: Vec<String>,
    budget: &'a Budget,
    obligations: Vec<Obligation>,
    files: Vec<OutputFile>,
    warnings: Vec<String>,
}

/// How a formula was decided: the outcome, and whether the symmetry
/// reduction answered it (proved over orbit representatives, or a violated
/// invariant re-expanded), with the interchangeable groups' names then.
struct Decision {
    outcome: Outcome,
    /// Proved over the orbit representatives.
    reduced: bool,
    /// A violated invariant found over the representatives, re-expanded and replayed.
    expanded: bool,
    symmetric: Option<String>,
}

impl Ctx<'_> {
    #[allow(clippy::too_many_arguments)]
    fn formula(&mut self, id: ObligationId, on: &Composed<'_>, spec: &Spec, f: &Formula, robot: bool, plan_path: String) {
        if ltl::uses_next(f) {
            self.warnings.push(format!(
                "{id}: the formula uses X (next), which has no physical meaning under asynchronous execution; it is checked as written"
            ));
        }
        let d = self.decide(on, f, robot);
        let mut method = formula_method(&d, f);
        if let Some(names) = &d.symmetric {
            method.assumptions.push(format!("interchangeable groups (identical controllers): {names}"));
        }
        let outcome = d.outcome;
        method.states = Some(outcome.states() as u64);
        method.transitions = Some(outcome.transitions() as u64);
        if let Some(note) = &on.note {
            method.assumptions.push(note.clone());
        }
        method.assumptions.push(FAIRNESS.into());
        if robot {
            method.assumptions.push("robots of a group move together: checked once per group, with that group's propositions".into());
        }
        let claim = if robot { format!("for every robot of the team: {f}") } else { f.to_string() };
        let formula = || Evidence::Formula(FormulaEvidence { formula: spec.text.clone() });
        let (status, evidence, files) = match &outcome {
            Outcome::Holds { .. } => (Status::Holds, formula(), Vec::new()),
            Outcome::Inconclusive { reason, cause, .. } => {
                let kind = match cause {
                    Doubt::Limit => StopKind::Limit,
                    Doubt::Internal => StopKind::NotReproduced,
                };
                (Status::Inconclusive(StopReason::new(kind, reason.clone())), formula(), Vec::new())
            }
            Outcome::Violated { lasso, scope, .. } => {
                let (evidence, file) = self.violation(&id, &on.teams, spec, f, &claim, lasso, *scope);
                (Status::Refuted, evidence, vec![file])
            }
        };
        self.obligations.push(Obligation::new(id, claim, status, method, evidence).with_files(files).with_plan_path(plan_path));
    }

    /// Decides `f` on the composition of `on`'s teams: by the symmetry
    /// reduction when the groups are interchangeable and it answers, else on
    /// the product without it (per group for a robot formula).
    fn decide(&self, on: &Composed<'_>, f: &Formula, robot: bool) -> Decision {
        let teams = &on.teams[..];
        // Interchangeable groups: the product over orbit representatives
        // answers "holds"; anything else goes to the product without symmetry.
        let comp = if robot || on.reads != Scope::Team { None } else { Composition::from_teams(teams, self.regions.len()).ok() };
        let reduced = comp.as_ref().and_then(|comp| symmetry::formula_holds(comp, &self.regions, f, self.budget));
        // A violated invariant of interchangeable groups: the counterexample
        // found over representatives and re-expanded, if it replays.
        let expanded = comp.as_ref().filter(|_| reduced.is_none()).and_then(|comp| {
            let found = symmetry::invariant_counterexample(comp, &self.regions, f, self.budget, 100_000)?;
            crate::check::replay::replay(teams, &self.regions, &found.0, f, Scope::Team).ok()?;
            Some(found)
        });
        // The interchangeable groups, when either answer used them.
        let symmetric = comp
            .as_ref()
            .filter(|_| reduced.is_some() || expanded.is_some())
            .map(|c| class_names(c, &symmetry::classes_for(c, &self.regions, f).unwrap_or_default()));
        let outcome = if let Some(symmetry::Explored { states, transitions }) = reduced {
            Outcome::Holds { states, transitions }
        } else if let Some((lasso, states, transitions)) = &expanded {
            Outcome::Violated { lasso: lasso.clone(), scope: Scope::Team, states: *states, transitions: *transitions }
        } else if robot {
            let n: usize = teams.iter().map(|t| t.groups.len()).sum();
            match crate::automata::ltl_to_tgba(&ltl::negate(f)) {
                Ok(negated) => check_robot_formula_over(
                    teams,
                    self.regions.len(),
                    &self.regions,
                    f,
                    &negated,
                    self.budget,
                    Reduction::PartialOrder,
                    on.reads.range(n),
                ),
                Err(_) => check_robot_formula(teams, self.regions.len(), &self.regions, f, self.budget),
            }
        } else {
            check_formula(teams, self.regions.len(), &self.regions, f, on.reads, self.budget)
        };
        Decision { outcome, reduced: reduced.is_some(), expanded: expanded.is_some(), symmetric }
    }

    /// The lasso of a violation as evidence, written as a counterexample file (its path returned).
    #[allow(clippy::too_many_arguments)]
    fn violation(
        &mut self,
        id: &ObligationId,
        teams: &[&Team],
        spec: &Spec,
        f: &Formula,
        claim: &str,
        lasso: &Lasso,
        scope: Scope,
    ) -> (Evidence, String) {
        let comp = Composition::from_teams(teams, self.regions.len()).expect("checked teams compose");
        let group_props = crate::check::atoms::group_props(&comp, &self.regions, f, scope).unwrap_or_default();
        let l = lasso_view(&comp, lasso, &Shown { regions: &self.regions, scope, group_props: &group_props });
        let group = match scope {
            Scope::Group(g) => Some(comp.group(g).name.clone()),
            Scope::Team | Scope::Groups(..) => None,
        };
        let file = super::family::counterexample_path(&self.plan.name, &format!("{}.json", id.file_stem()));
        let body = LassoCounterexample {
            obligation: id.to_string(),
            claim: claim.to_string(),
            formula: spec.text.clone(),
            group: group.clone(),
            lasso: l.clone(),
        };
        self.files.push(OutputFile::json(file.clone(), &body));
        let ev = LassoEvidence { formula: spec.text.clone(), group, lasso: l, replayed: true, repair: None };
        (Evidence::Lasso(ev), file)
    }
}

/// The method text: which algorithm decided the formula.
fn formula_method(d: &Decision, f: &Formula) -> Method {
    match (d.reduced, d.expanded) {
        (false, true) => Method::new(
            "breadth-first search over the orbit representatives of the asynchronous composition (symmetry reduction) for a state violating the invariant, the path re-expanded to concrete groups and closed by a round-robin (weakly fair) schedule, then replayed",
        ),
        (true, _) => Method::new(
            "LTL to TGBA (Gastin-Oddoux) of the negation, on-the-fly product with the orbit representatives of the asynchronous composition (symmetry reduction, one fairness set per class of interchangeable groups), partial-order reduction, Couvreur's SCC-based fair emptiness check",
        ),
        _ if Reduction::PartialOrder.applies(f) => Method::new(
            "LTL to TGBA (Gastin-Oddoux) of the negation, on-the-fly product with the asynchronous composition, partial-order reduction (one group's invisible steps as the ample set, static cycle proviso), Couvreur's SCC-based fair emptiness check",
        ),
        _ => Method::new(
            "LTL to TGBA (Gastin-Oddoux) of the negation, on-the-fly product with the asynchronous composition, Couvreur's SCC-based fair emptiness check (full product: the formula uses X)",
        ),
    }
}

/// The temporal family: every team's formulas and the plan's spec.
pub fn run_temporal(cx: &super::family::Context<'_>) -> super::family::Output {
    let (obligations, files, warnings) = obligations(cx.plan, true, false, cx.budget);
    super::family::Output { obligations, files, warnings, ..Default::default() }
}

/// The sync family: every team's barrier deadlock check.
pub fn run_sync(cx: &super::family::Context<'_>) -> super::family::Output {
    let (obligations, files, warnings) = obligations(cx.plan, false, true, cx.budget);
    super::family::Output { obligations, files, warnings, ..Default::default() }
}

/// The temporal obligations (`temporal` family) and, when `sync` is asked
/// for, the deadlock obligations, plus counterexample files and warnings.
pub fn obligations(plan: &Plan, temporal: bool, sync: bool, budget: &Budget) -> (Vec<Obligation>, Vec<OutputFile>, Vec<String>) {
    let mut cx = Ctx {
        plan,
        regions: plan.workspace.regions.iter().map(|r| r.name.clone()).collect(),
        budget,
        obligations: Vec::new(),
        files: Vec::new(),
        warnings: Vec::new(),
    };
    if temporal {
        for (ti, team) in plan.teams.iter().enumerate() {
            let first = cx.obligations.len();
            let on = Composed::team(plan, ti);
            for (k, c) in ltl::conjuncts(&team.swarm.formula).iter().enumerate() {
                cx.formula(
                    ObligationId::Formula { team: team.name.clone(), kind: FormulaKind::Swarm, index: k + 1 },
                    &on,
                    &team.swarm,
                    c,
                    false,
                    team.swarm.json_path.clone(),
                );
            }
            for (k, r) in team.robot.iter().enumerate() {
                cx.formula(
                    ObligationId::Formula { team: team.name.clone(), kind: FormulaKind::Robot, index: k + 1 },
                    &on,
                    r,
                    &r.formula,
                    true,
                    r.json_path.clone(),
                );
            }
            if cx.obligations[first..].iter().any(|o| o.verdict == Verdict::Refuted) {
                let hint = match on.reads {
                    Scope::Team => repair_hint(&cx, team),
                    _ => Repair::NotFound {
                        reason: "the team shares resources with other teams, and the repair search composes one team alone".into(),
                        candidates_tried: None,
                    },
                };
                for o in cx.obligations[first..].iter_mut() {
                    if let Evidence::Lasso(l) = &mut o.evidence {
                        l.repair = Some(hint.clone());
                    }
                }
            }
        }
        if let Some(spec) = &plan.spec {
            let on = Composed { teams: plan.teams.iter().collect(), reads: Scope::Team, note: None };
            for (k, c) in ltl::conjuncts(&spec.formula).iter().enumerate() {
                cx.formula(ObligationId::PlanSpec { index: k + 1 }, &on, spec, c, false, spec.json_path.clone());
            }
        }
    }
    if sync {
        for team in &plan.teams {
            deadlock(&mut cx, team);
        }
    }
    (cx.obligations, cx.files, cx.warnings)
}

/// The smallest set of extra barriers that makes the team's whole spec hold
/// (every swarm conjunct, every robot formula, no deadlock), verified by the
/// repair search before it is returned; or why none is suggested.
fn repair_hint(cx: &Ctx, team: &Team) -> Repair {
    let formulas = crate::check::repair::team_spec(team);
    match suggest_repair(team, cx.regions.len(), &cx.regions, &formulas, cx.budget, crate::check::repair::MAX_ADDED_BARRIERS) {
        RepairOutcome::Found { added, team: fixed, runs, tried, .. } => {
            let points: Vec<AddedSyncPoint> = added
                .iter()
                .map(|a| {
                    let g = &fixed.groups[a.group];
                    let st = &g.lts.states[a.state];
                    AddedSyncPoint {
                        group: g.name.clone(),
                        state: st.name.clone(),
                        region: cx.regions[st.region].clone(),
                        label: a.label.clone(),
                    }
                })
                .collect();
            let runs: BTreeMap<String, String> = fixed.groups.iter().zip(runs).map(|(g, r)| (g.name.clone(), r)).collect();
            let original: BTreeMap<String, String> =
                team.groups.iter().map(|g| (g.name.clone(), g.run.clone().unwrap_or_else(|| "(lts)".into()))).collect();
            Repair::Found {
                checked: "every swarm conjunct and robot formula holds and no deadlock is reachable on the repaired team (exhaustive, weak fairness)".into(),
                added_sync_points: points,
                runs,
                original_runs: original,
                candidates_tried: tried as u64,
            }
        }
        RepairOutcome::NotFound { tried, reason } => Repair::NotFound { reason, candidates_tried: Some(tried as u64) },
        RepairOutcome::Inconclusive { reason } => Repair::NotFound { reason, candidates_tried: None },
        RepairOutcome::NotNeeded { .. } => {
            Repair::NotFound { reason: "the repair search found the spec holding (internal disagreement)".into(), candidates_tried: None }
        }
    }
}

fn deadlock(cx: &mut Ctx, team: &Team) {
    let id = ObligationId::Deadlock { team: team.name.clone() };
    let comp = match Composition::new(team, cx.regions.len()) {
        Ok(c) => c,
        Err(e) => {
            cx.obligations.push(Obligation::new(
                id,
                DEADLOCK_CLAIM.into(),
                Status::Inconclusive(StopReason::new(StopKind::Limit, format!("the composition could not be built: {e}"))),
                Method::new("breadth-first reachability"),
                Evidence::None,
            ));
            return;
        }
    };
    let outcome = find_deadlock(&comp, cx.budget);
    // Past a limit of the reduced search, interchangeable groups may still
    // fit in the symmetry-reduced one (deadlock freedom only).
    if matches!(outcome, DeadlockOutcome::Inconclusive { .. }) {
        if let Some(symmetry::Explored { states, transitions }) = symmetry::deadlock_free(&comp, cx.budget) {
            let classes = symmetry::classes(&comp);
            let mut method =
                Method::new("symmetry-reduced breadth-first reachability of the asynchronous composition (Ip-Dill orbit representatives)");
            method.states = Some(states as u64);
            method.transitions = Some(transitions as u64);
            method.assumptions.push(format!("interchangeable groups (identical controllers): {}", class_names(&comp, &classes)));
            cx.obligations.push(Obligation::new(
                id,
                DEADLOCK_CLAIM.into(),
                Status::Holds,
                method,
                Evidence::DeadlockFree(DeadlockFreeEvidence { starved_groups: None }),
            ));
            return;
        }
    }
    let mut method = Method::new(
        "breadth-first reachability of the asynchronous composition with persistent sets (one group's steps; every deadlock is kept); starved groups: Couvreur's fair emptiness check of F G (group waits), partial-order reduced, each witness re-checked",
    );
    let deadlock_path = |path: &[(GlobalState, Step)], last: &GlobalState| -> Vec<StateRecord> {
        let mut states: Vec<(&GlobalState, &Step)> = path.iter().map(|(s, st)| (s, st)).collect();
        states.push((last, &Step::Stutter));
        path_views(&comp, &states, None, &Shown { regions: &cx.regions, scope: Scope::Team, group_props: &[] })
    };
    let (status, evidence, files) = match &outcome {
        DeadlockOutcome::Holds { states, transitions, starved } => {
            method.states = Some(*states as u64);
            method.transitions = Some(*transitions as u64);
            let st: Option<Vec<StarvedGroup>> = starved.as_ref().map(|list| {
                list.iter()
                    .map(|s| StarvedGroup {
                        group: comp.group(s.group).name.clone(),
                        waits_forever_in: comp.describe(&s.state, &cx.regions, Scope::Team).groups.iter().map(group_place).collect(),
                    })
                    .collect()
            });
            (Status::Holds, Evidence::DeadlockFree(DeadlockFreeEvidence { starved_groups: st }), Vec::new())
        }
        DeadlockOutcome::Violated { path, deadlock, states, transitions } => {
            method.states = Some(*states as u64);
            method.transitions = Some(*transitions as u64);
            let p = deadlock_path(path, deadlock);
            let file = super::family::counterexample_path(&cx.plan.name, &format!("sync-{}-deadlock.json", team.name));
            cx.files.push(OutputFile::json(file.clone(), &DeadlockCounterexample { obligation: id.to_string(), path: p.clone() }));
            (Status::Refuted, Evidence::DeadlockPath(DeadlockPathEvidence { path: p }), vec![file])
        }
        DeadlockOutcome::Inconclusive { reason, states, transitions } => {
            method.states = Some(*states as u64);
            method.transitions = Some(*transitions as u64);
            (Status::Inconclusive(StopReason::new(StopKind::Limit, reason.clone())), Evidence::None, Vec::new())
        }
    };
    let plan_path = team.groups.first().map(|g| g.json_path.clone()).unwrap_or_default();
    cx.obligations.push(Obligation::new(id, DEADLOCK_CLAIM.into(), status, method, evidence).with_files(files).with_plan_path(plan_path));
}

const DEADLOCK_CLAIM: &str = "no reachable global state in which no group can ever step again (a barrier that can never fill)";

fn class_names(comp: &Composition<'_>, classes: &[Vec<usize>]) -> String {
    let names: Vec<String> =
        classes.iter().map(|c| c.iter().map(|&g| comp.group(g).name.clone()).collect::<Vec<_>>().join(" ~ ")).collect();
    names.join("; ")
}
