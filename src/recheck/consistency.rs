//! Re-derives `simulation/<team>/consistency` from the certificate's other
//! obligations: the verdicts of the team's two barrier proofs and of its
//! four closed-loop checks, read here on their own terms (the ids listed
//! below, the simulation evidence's failure counts), so the producer's rule
//! is not trusted. The obligation must be refuted exactly when both proofs
//! are proved and some of the four checks is refuted, and must not hold
//! while a failing run stands beside both proofs.

use super::RecheckOutcome;
use crate::cert::evidence::Evidence;
use crate::cert::model::{Obligation, ObligationId, Verdict};
use crate::ids::{BarrierClaim, SimulationCheck};
use crate::plan::Plan;

pub(super) fn consistency(o: &Obligation, plan: &Plan, all: &[Obligation]) -> RecheckOutcome {
    let Evidence::Consistency(ev) = &o.evidence else { return RecheckOutcome::Failed("no consistency evidence".into()) };
    let Some(team) = plan.teams.iter().map(|t| t.name.as_str()).find(|t| o.id == ObligationId::Consistency { team: t.to_string() }) else {
        return RecheckOutcome::Failed(format!("{} is the consistency id of no team of the plan", o.id));
    };
    let get = |id: ObligationId| all.iter().find(|x| x.id == id);
    // actuator-limits, where the team has it, is step-safe's assumption too.
    let proved = [BarrierClaim::JointFeasibility, BarrierClaim::StepSafe]
        .into_iter()
        .all(|p| get(ObligationId::barrier(team, p)).is_some_and(|x| x.verdict == Verdict::Proved))
        && get(ObligationId::barrier(team, BarrierClaim::ActuatorLimits)).is_none_or(|x| x.verdict == Verdict::Proved);
    // As deployed, the stop fallback is part of step-safe's claim and
    // infeasible QPs are no contradiction.
    let as_deployed = plan.teams.iter().find(|t| t.name == team).is_some_and(|t| !super::deployed::ideal(plan, t));
    let checks: Vec<&Obligation> =
        [SimulationCheck::CollisionFree, SimulationCheck::WallClearance, SimulationCheck::RegionInvariance, SimulationCheck::QpFeasible]
            .into_iter()
            .filter(|&c| !(as_deployed && c == SimulationCheck::QpFeasible))
            .filter_map(|c| get(ObligationId::simulation(team, c)))
            .collect();
    let fails = |x: &Obligation| {
        x.verdict == Verdict::Refuted
            || match &x.evidence {
                Evidence::Simulation(s) => s.bound.failures > 0,
                _ => false,
            }
    };
    let refuted_runs = checks.iter().filter(|x| x.verdict == Verdict::Refuted).count();
    let failing_runs = checks.iter().filter(|x| fails(x)).count();
    if ev.proofs_stand != proved {
        let said = if ev.proofs_stand { "stand" } else { "do not stand" };
        return RecheckOutcome::Failed(format!("the evidence says the proofs {said}; the certificate's verdicts say otherwise"));
    }
    let expected = if proved && refuted_runs > 0 {
        Verdict::Refuted
    } else if proved && failing_runs > 0 {
        Verdict::Inconclusive
    } else {
        Verdict::Holds
    };
    if o.verdict != expected {
        return RecheckOutcome::Failed(format!(
            "the verdict is {}, the proofs and the runs give {}",
            o.verdict.as_str(),
            expected.as_str()
        ));
    }
    match expected {
        Verdict::Refuted => RecheckOutcome::Confirmed(format!(
            "both barrier proofs of team {team} stand and {refuted_runs} closed-loop check(s) are refuted: the certificate contradicts itself"
        )),
        _ => RecheckOutcome::Confirmed(format!("the proofs and the {} closed-loop checks of team {team} agree with the verdict", checks.len())),
    }
}
