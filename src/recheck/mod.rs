//! `swarmcheck recheck CERTIFICATE PLAN`: re-establishes the evidence of a
//! certificate without trusting the code that produced it.
//!
//! Shared with the producers: the plan types and parser, and the claim
//! builders of `smt` (which state the proof obligations; z3's command-line
//! tool decides them here, not the producers' z3 calls). Everything that
//! decides a verdict is re-implemented here: the execution semantics
//! (`skeleton_rules`), the LTL semantics (`ltl_semantics`), distances and
//! placements, the Clopper-Pearson bound. File access and running z3 go
//! through [`RecheckIo`], so this module does no I/O of its own. It reads
//! the certificate's typed evidence (`cert::evidence`) and imports nothing
//! of `verify`, `check`, `skeleton`, `barrier` or `simulation` (a test of
//! the layering holds it to that). One file per family, as in `verify/`.
//!
//! What is re-established, obligation by obligation:
//! - the plan's SHA-256 and name; the overall verdict from the obligations
//!   and the families run; that the certificate lists exactly the
//!   obligations the plan calls for, in the fixed order (so none can be
//!   dropped);
//! - temporal refutations: the lasso is a legal run of the composition from
//!   its initial state, closes, is weakly fair, its listed propositions are
//!   right, and the claim is false on its word; sync deadlocks: the path is
//!   legal and ends where no group can step; deadlock freedom: a fresh
//!   exploration finds none, with the same state count;
//! - geometry: goal distances re-measured and default goals checked against
//!   a grid, capacity demands recomputed from the plan, placements re-checked,
//!   packing bounds recomputed; adjacency and roadmap verdicts must agree with
//!   the faults their evidence lists (the passages are not re-measured);
//! - SMT: each script is regenerated from the plan and must equal the file,
//!   and `z3 FILE` must answer unsat for proved, sat for refuted;
//! - statistics: every Clopper-Pearson bound recomputed from its counts, and
//!   a sampled check can only be statistical, refuted or inconclusive;
//! - QP infeasibility counterexamples: the rows of each Farkas certificate
//!   re-derived from the recorded positions and the combination verified;
//! - consistency: re-derived from the certificate's own barrier proofs and
//!   closed-loop checks (`consistency`).
//!
//! Not re-established (and so reported as "not re-checked", never as
//! failed): `holds` verdicts of temporal formulas (that would need a second
//! model checker) and the samples of the statistical campaigns beyond their
//! counts and their first failure, when recorded.

mod barrier;
mod consistency;
mod deployed;
mod geometry;
pub mod ltl_semantics;
pub mod skeleton_rules;
mod statistics;
mod sync;
mod temporal;

use std::collections::BTreeSet;

use sha2::{Digest, Sha256};

use crate::cert::evidence::Evidence;
use crate::cert::model::{Certificate, Family, Obligation, ObligationId, Overall, Policy, Verdict};
use crate::ids::{BarrierClaim, FormulaKind, GeometryClaim, ObligationId as Id, Property, SimulationCheck};
use crate::plan::{Plan, Team};

pub use statistics::clopper_pearson_upper;

/// What the re-checker needs from the outside world.
pub trait RecheckIo {
    /// The text of a file named relative to the certificate's output root.
    fn read(&self, rel: &str) -> Option<String>;
    /// Runs the z3 command-line tool on a script; its first output line.
    fn z3(&self, script: &str) -> Result<String, String>;
}

/// What the re-checker says of one item.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RecheckOutcome {
    Confirmed(String),
    NotRechecked(String),
    Failed(String),
}

#[derive(Clone, Debug)]
pub struct RecheckReport {
    /// (what, outcome), certificate-level items first, then one per obligation.
    pub items: Vec<(String, RecheckOutcome)>,
}

impl RecheckReport {
    pub fn stands(&self) -> bool {
        !self.items.iter().any(|(_, c)| matches!(c, RecheckOutcome::Failed(_)))
    }
}

pub fn recheck(cert: &Certificate, plan: &Plan, plan_bytes: &[u8], env: &dyn RecheckIo) -> RecheckReport {
    let mut items = vec![plan_hash(cert, plan, plan_bytes), overall_verdict(cert)];
    // With `--select`, the ids of the run's patterns only.
    let selection = crate::ids::Selection::new(cert.settings.select.clone());
    items.push(obligation_list(cert, plan, &selection));
    let mut ids = BTreeSet::new();
    for o in &cert.obligations {
        if !ids.insert(o.id.clone()) {
            items.push((o.id.to_string(), RecheckOutcome::Failed("the obligation id appears twice".into())));
            continue;
        }
        let c = match &o.evidence {
            Evidence::Consistency(_) => consistency::consistency(o, plan, &cert.obligations),
            _ => obligation(o, plan, &cert.settings.policy, env),
        };
        items.push((o.id.to_string(), c));
    }
    items.push(findings_list(cert, plan, &selection));
    for o in &cert.findings {
        if !ids.insert(o.id.clone()) {
            items.push((o.id.to_string(), RecheckOutcome::Failed("the id appears twice".into())));
            continue;
        }
        items.push((o.id.to_string(), obligation(o, plan, &cert.settings.policy, env)));
    }
    RecheckReport { items }
}

/// The plan's SHA-256 and name against the certificate's.
fn plan_hash(cert: &Certificate, plan: &Plan, plan_bytes: &[u8]) -> (String, RecheckOutcome) {
    let sha = format!("{:x}", Sha256::digest(plan_bytes));
    (
        "plan hash".to_string(),
        if sha == cert.plan.sha256 && cert.plan.name == plan.name {
            RecheckOutcome::Confirmed(format!("SHA-256 {sha}"))
        } else {
            RecheckOutcome::Failed(format!(
                "the plan's SHA-256 is {sha} and its name {}, the certificate says {} and {}",
                plan.name, cert.plan.sha256, cert.plan.name
            ))
        },
    )
}

/// The overall verdict against what the obligations and the families run give.
fn overall_verdict(cert: &Certificate) -> (String, RecheckOutcome) {
    let any = |v: Verdict| cert.obligations.iter().any(|o| o.verdict == v);
    let all_families = Family::ALL.iter().all(|f| cert.settings.families.contains(f));
    let expected = if any(Verdict::Refuted) {
        "refuted"
    } else if any(Verdict::Inconclusive) || !all_families || !cert.settings.select.is_empty() {
        "inconclusive"
    } else {
        "certified"
    };
    let actual = match cert.verdict {
        Overall::Certified => "certified",
        Overall::Refuted => "refuted",
        Overall::Inconclusive => "inconclusive",
    };
    (
        "overall verdict".to_string(),
        if actual == expected {
            RecheckOutcome::Confirmed(format!("{actual}, as the obligations and the families run give"))
        } else {
            RecheckOutcome::Failed(format!("the certificate says {actual}, its obligations and families give {expected}"))
        },
    )
}

/// Every obligation the plan calls for, for the families run and the
/// selection, in the fixed order (worst cases aside): none dropped, none added.
fn obligation_list(cert: &Certificate, plan: &Plan, selection: &crate::ids::Selection) -> (String, RecheckOutcome) {
    let worst_case = |id: &ObligationId| matches!(id, Id::Barrier { claim: BarrierClaim::WorstCase(_), .. });
    let listed: Vec<&ObligationId> = cert.obligations.iter().map(|o| &o.id).filter(|id| !worst_case(id)).collect();
    let wanted: Vec<ObligationId> = expected_ids(plan, &cert.settings.families)
        .into_iter()
        .filter(|id| selection.is_all() || (selection.selects(id) && !matches!(id, ObligationId::Consistency { .. })))
        .collect();
    (
        "obligation list".to_string(),
        if listed == wanted.iter().collect::<Vec<_>>() {
            RecheckOutcome::Confirmed(format!("all {} obligations the plan calls for, in the fixed order", wanted.len()))
        } else {
            let missing: Vec<String> = wanted.iter().filter(|w| !listed.contains(w)).map(|w| w.to_string()).collect();
            let extra: Vec<String> = listed.iter().filter(|l| !wanted.contains(l)).map(|l| l.to_string()).collect();
            RecheckOutcome::Failed(format!(
                "the obligations differ from what the plan calls for (missing {missing:?}, unexpected {extra:?}, or out of order)"
            ))
        },
    )
}

/// The findings: the floor no region covers and those on the reference,
/// the ones the plan gives (for the families run and the selection), in order.
fn findings_list(cert: &Certificate, plan: &Plan, selection: &crate::ids::Selection) -> (String, RecheckOutcome) {
    let mut wanted: Vec<ObligationId> = Vec::new();
    if cert.settings.families.contains(&Family::Geometry) && !geometry::regions_cover(plan) {
        wanted.push(Id::Geometry(GeometryClaim::Coverage));
    }
    if cert.settings.families.contains(&Family::Geometry) {
        let names = &plan.workspace.regions;
        wanted.extend(
            geometry::doorway_items(plan)
                .into_iter()
                .map(|(r, _, _)| Id::Geometry(GeometryClaim::DoorwayClear { region: names[r].name.clone() })),
        );
    }
    if cert.settings.families.contains(&Family::Barrier) {
        wanted.extend(
            plan.teams
                .iter()
                .flat_map(|t| crate::smt::reference_findings_for_team(plan, t).into_iter().map(move |f| Id::barrier(&t.name, f.id))),
        );
    }
    wanted.retain(|id| selection.selects(id));
    let listed: Vec<ObligationId> = cert.findings.iter().map(|o| o.id.clone()).collect();
    let texts = |ids: &[ObligationId]| ids.iter().map(|i| i.to_string()).collect::<Vec<_>>();
    (
        "findings list".to_string(),
        if listed == wanted {
            RecheckOutcome::Confirmed(format!("all {} findings the plan gives", wanted.len()))
        } else {
            RecheckOutcome::Failed(format!("the findings are {:?}, the plan gives {:?}", texts(&listed), texts(&wanted)))
        },
    )
}

/// Every id a run of these families may give the plan: the obligations it
/// always calls for, the worst cases a search adds when it refutes, and the
/// findings (a superset; what `verify --select` checks a pattern against).
pub fn possible_ids(plan: &Plan, families: &[Family]) -> Vec<ObligationId> {
    let mut ids = expected_ids(plan, families);
    ids.push(Id::Geometry(GeometryClaim::Coverage));
    ids.extend(plan.workspace.regions.iter().map(|r| Id::Geometry(GeometryClaim::DoorwayClear { region: r.name.clone() })));
    for t in &plan.teams {
        ids.extend(Property::ALL.iter().map(|&p| Id::barrier(&t.name, BarrierClaim::WorstCase(p))));
        ids.extend(crate::smt::reference_findings_for_team(plan, t).into_iter().map(|f| Id::barrier(&t.name, f.id)));
    }
    ids
}

/// The obligation ids the plan calls for, in certificate order (the optional
/// `barrier/<team>/worst-case/<property>` ones, emitted only when they refute,
/// left out). The lists of checks are written out here, not taken from the
/// producers' catalogues, so a check the producer drops or reorders shows.
pub fn expected_ids(plan: &Plan, families: &[Family]) -> Vec<ObligationId> {
    let run = |f: Family| families.contains(&f);
    let mut ids = Vec::new();
    if run(Family::Geometry) {
        for t in &plan.teams {
            ids.extend(t.groups.iter().map(|g| Id::Geometry(GeometryClaim::Adjacency { team: t.name.clone(), group: g.name.clone() })));
        }
        if plan.workspace.adjacency.is_some() {
            ids.push(Id::Geometry(GeometryClaim::DeclaredAdjacency));
        }
        ids.extend(plan.workspace.regions.iter().map(|r| Id::Geometry(GeometryClaim::GoalClearance { region: r.name.clone() })));
        for t in &plan.teams {
            for (ri, r) in plan.workspace.regions.iter().enumerate() {
                if t.groups.iter().any(|g| g.lts.states.iter().any(|s| s.region == ri)) {
                    ids.push(Id::Geometry(GeometryClaim::Capacity { team: t.name.clone(), region: r.name.clone() }));
                }
            }
        }
        if plan.roadmap.is_some() {
            ids.push(Id::Geometry(GeometryClaim::Roadmap));
        }
    }
    if run(Family::Temporal) {
        for t in &plan.teams {
            let formula = |kind, index| Id::Formula { team: t.name.clone(), kind, index };
            ids.extend((1..=crate::ltl::conjuncts(&t.swarm.formula).len()).map(|i| formula(FormulaKind::Swarm, i)));
            ids.extend((1..=t.robot.len()).map(|i| formula(FormulaKind::Robot, i)));
        }
        if let Some(s) = &plan.spec {
            ids.extend((1..=crate::ltl::conjuncts(&s.formula).len()).map(|index| Id::PlanSpec { index }));
        }
    }
    if run(Family::Sync) {
        ids.extend(plan.teams.iter().map(|t| Id::Deadlock { team: t.name.clone() }));
    }
    if run(Family::Barrier) {
        use Property::*;
        for t in &plan.teams {
            if let Ok(obs) = crate::smt::obligations_for_plan_team(plan, t) {
                ids.extend(obs.into_iter().map(|o| Id::barrier(&t.name, o.id)));
            }
            // The claims about the robots as deployed: bodies, then wheels.
            let count: usize = t.groups.iter().map(|g| g.robots.len()).sum();
            let neighbours = plan.teams.iter().filter(|o| o.name != t.name || count >= 2);
            if t.model.body_radius.is_some() && neighbours.clone().all(|o| o.model.body_radius.is_some()) {
                ids.push(Id::barrier(&t.name, BarrierClaim::BodyClearance));
            }
            if t.model.unicycle().is_some() {
                ids.push(Id::barrier(&t.name, BarrierClaim::ActuatorLimits));
            }
            for p in [Feasible, RowsHold, StepSafe, RegionInvariant, NominalKept, Fallback] {
                ids.push(Id::barrier(&t.name, BarrierClaim::Sampled(p)));
            }
            ids.push(Id::barrier(&t.name, BarrierClaim::DeadlockPrecondition));
            if plan.roadmap.is_some() {
                ids.push(Id::barrier(&t.name, BarrierClaim::RoadmapCoverage));
            }
        }
    }
    if run(Family::Simulation) {
        use SimulationCheck::*;
        for t in &plan.teams {
            for c in [CollisionFree, WallClearance, RegionInvariance, QpFeasible, Progress, Formulas, Barriers] {
                ids.push(Id::simulation(&t.name, c));
            }
            if run(Family::Barrier) {
                ids.push(Id::Consistency { team: t.name.clone() });
            }
        }
    }
    ids
}

fn obligation(o: &Obligation, plan: &Plan, policy: &Policy, env: &dyn RecheckIo) -> RecheckOutcome {
    if Family::of(&o.id) != o.family {
        return RecheckOutcome::Failed(format!("family {} does not match the id", o.family));
    }
    let stats = statistics::statistics(o, policy);
    if let Some(c @ RecheckOutcome::Failed(_)) = stats {
        return c;
    }
    let specific = family_check(o, plan, env);
    match (stats, specific) {
        (_, c @ RecheckOutcome::Failed(_)) => c,
        (Some(RecheckOutcome::Confirmed(a)), RecheckOutcome::Confirmed(b)) => RecheckOutcome::Confirmed(format!("{a}; {b}")),
        (Some(c), RecheckOutcome::NotRechecked(_)) => c,
        (_, c) => c,
    }
}

fn family_check(o: &Obligation, plan: &Plan, env: &dyn RecheckIo) -> RecheckOutcome {
    let refuted = o.verdict == Verdict::Refuted;
    match (&o.id, &o.evidence) {
        (Id::Formula { team, kind, index }, _) => temporal::temporal(o, plan, Some(team), Some(*kind), *index),
        (Id::PlanSpec { index }, _) => temporal::temporal(o, plan, None, None, *index),
        (Id::Deadlock { team }, _) => sync::deadlock(o, plan, team),
        (Id::Geometry(GeometryClaim::GoalClearance { region }), _) => geometry::goal_clearance(o, plan, region),
        (Id::Geometry(GeometryClaim::Capacity { team, region }), _) => geometry::capacity(o, plan, team, region),
        (Id::Geometry(GeometryClaim::Adjacency { .. } | GeometryClaim::DeclaredAdjacency | GeometryClaim::Roadmap), _) => {
            geometry::listed_faults(o)
        }
        (Id::Geometry(GeometryClaim::Coverage), _) => geometry::coverage(o, plan),
        (Id::Geometry(GeometryClaim::DoorwayClear { region }), _) => geometry::doorway_clear(o, plan, region),
        (Id::Barrier { team, claim: claim @ BarrierClaim::StepSafe }, Evidence::Smt(ev)) => {
            match (barrier::smt(o, plan, team, claim, env), self::team(plan, team)) {
                (_, Ok(t)) if !deployed::ideal(plan, t) => RecheckOutcome::Failed(
                    "z3's ideal step-safe for a team with a robot model, estimate errors or latency (the as-deployed claim is the one)"
                        .into(),
                ),
                (RecheckOutcome::Confirmed(c), Ok(t)) => match deployed::tolerances(plan, t, &ev.limits, false) {
                    Ok(()) => RecheckOutcome::Confirmed(format!("{c}; tolerances proved at their values")),
                    Err(why) => RecheckOutcome::Failed(why),
                },
                (other, _) => other,
            }
        }
        (Id::Barrier { team, claim }, Evidence::Smt(_)) => barrier::smt(o, plan, team, claim, env),
        (Id::Barrier { team, claim }, Evidence::Deployed(_)) => deployed::deployed(o, plan, team, claim),
        (Id::Barrier { team, claim: BarrierClaim::Sampled(Property::Feasible) | BarrierClaim::WorstCase(Property::Feasible) }, _)
            if refuted =>
        {
            barrier::infeasible_qp(o, plan, team, env)
        }
        (Id::Barrier { team, claim: BarrierClaim::Sampled(Property::Fallback) | BarrierClaim::WorstCase(Property::Fallback) }, _)
            if refuted =>
        {
            barrier::fallback_cost(o, plan, team, env)
        }
        _ => RecheckOutcome::NotRechecked("no independent re-check for this obligation's evidence".into()),
    }
}

pub(super) fn team<'a>(plan: &'a Plan, name: &str) -> Result<&'a Team, RecheckOutcome> {
    plan.teams.iter().find(|t| t.name == name).ok_or_else(|| RecheckOutcome::Failed(format!("the plan has no team {name}")))
}
