//! `simulation/<team>/consistency`: the tool's families checked against each
//! other, decided after every family has run, on their typed obligations.
//!
//! The rule. When `barrier/<team>/joint-feasibility` and
//! `barrier/<team>/step-safe` are both proved, the controller's QPs have a
//! solution in every period and one period of `dt` keeps every `h >= 0`;
//! by induction from the initial placement, no closed-loop run of the
//! verified controller (the runs of `verify` inject no faults) may then
//! come closer than `D_s` to a robot, an obstacle or a wall, leave its
//! frame's area, or meet a QP proved infeasible. A run that does (its
//! simulation check refuted, the failure confirmed by the run's replay)
//! contradicts a proof: an internal error of the tool, never the plan's
//! fault. The obligation is then refuted with both pieces of evidence, so
//! the certificate cannot pass a CI gate (exit status 1), and the summary
//! says so in plain words. A failing run that its replay did not confirm
//! (numerical doubt, not reproduced) leaves the obligation inconclusive.
//!
//! For robots as deployed (a `step-safe` with `deployed` evidence) the
//! proofs keep the bodies apart and the robots in their regions, with the
//! plan's `stop` fallback part of the claim: estimate errors make QPs the
//! closed loop meets infeasible although `joint-feasibility` (about exact
//! positions) is proved, so `qp-feasible` is not among the checks the
//! proofs speak for there.
//!
//! A statistical claim is not a proof: `sampled/region-invariant` with a
//! small bound can meet a run that leaves its regions by chance. That is a
//! warning with both counts, not a refutation.
//!
//! The obligation is only emitted when both the barrier and the simulation
//! families ran; `recheck` re-derives it from the certificate's own
//! obligations.

use crate::cert::evidence::{ComparedObligation, ConsistencyEvidence, Evidence};
use crate::cert::model::{Method, Obligation, ObligationId, Status, StopKind, StopReason, Verdict};
use crate::ids::{BarrierClaim, Property, SimulationCheck};

/// The proofs the rule reads, as `barrier/<team>/<proof>`.
pub const PROOFS: [BarrierClaim; 2] = [BarrierClaim::JointFeasibility, BarrierClaim::StepSafe];

/// The closed-loop checks the proofs speak for, as `simulation/<team>/<check>`.
pub const RUN_CHECKS: [SimulationCheck; 4] =
    [SimulationCheck::CollisionFree, SimulationCheck::WallClearance, SimulationCheck::RegionInvariance, SimulationCheck::QpFeasible];

fn compared(o: &Obligation) -> ComparedObligation {
    let b = o.evidence.bound();
    ComparedObligation { id: o.id.clone(), verdict: o.verdict, failures: b.map(|b| b.failures), trials: b.map(|b| b.trials) }
}

/// Whether a run check or a claim failed: a failing run, or refuted.
fn failing(o: &Obligation) -> bool {
    o.evidence.bound().is_some_and(|b| b.failures > 0) || o.verdict == Verdict::Refuted
}

/// The obligations of one team that the rule compares.
struct RuleInputs<'o> {
    /// The proofs of `PROOFS` the certificate has.
    proofs: Vec<&'o Obligation>,
    /// Every proof of `PROOFS` is there and proved, and actuator-limits too
    /// where the team has it.
    proofs_stand: bool,
    /// `step-safe` is about the robots as deployed.
    deployed: bool,
    /// The run checks of `RUN_CHECKS` the proofs speak for.
    runs: Vec<&'o Obligation>,
    /// `sampled/region-invariant`, the statistical claim the runs may contradict.
    sampled: Option<&'o Obligation>,
    /// The runs' `region-invariance`.
    run_region: Option<&'o Obligation>,
}

impl<'o> RuleInputs<'o> {
    /// Picks out of `obligations` those of `team` the rule reads.
    fn read(team: &str, obligations: &'o [Obligation]) -> Self {
        let find = |id: ObligationId| obligations.iter().find(|o| o.id == id);
        let proofs: Vec<&Obligation> = PROOFS.iter().filter_map(|p| find(ObligationId::barrier(team, p.clone()))).collect();
        // actuator-limits, where the team has it, is step-safe's assumption too.
        let wheels = find(ObligationId::barrier(team, BarrierClaim::ActuatorLimits));
        let proofs_stand = proofs.len() == PROOFS.len()
            && proofs.iter().all(|o| o.verdict == Verdict::Proved)
            && wheels.is_none_or(|o| o.verdict == Verdict::Proved);
        let deployed =
            find(ObligationId::barrier(team, BarrierClaim::StepSafe)).is_some_and(|o| matches!(o.evidence, Evidence::Deployed(_)));
        let runs: Vec<&Obligation> = RUN_CHECKS
            .iter()
            .filter(|&&c| !(deployed && c == SimulationCheck::QpFeasible))
            .filter_map(|&c| find(ObligationId::simulation(team, c)))
            .collect();
        let sampled = find(ObligationId::barrier(team, BarrierClaim::Sampled(Property::RegionInvariant)));
        let run_region = find(ObligationId::simulation(team, SimulationCheck::RegionInvariance));
        RuleInputs { proofs, proofs_stand, deployed, runs, sampled, run_region }
    }

    /// The failing runs under standing proofs: those confirmed (contradictions)
    /// and those their replay did not confirm (doubtful), each in words.
    fn contradictions(&self, team: &str) -> (Vec<String>, Vec<String>) {
        let mut contradictions = Vec::new();
        let mut doubtful = Vec::new();
        if self.proofs_stand {
            for o in self.runs.iter().filter(|o| failing(o)) {
                let (failures, trials) = o.evidence.bound().map_or((0, 0), |b| (b.failures, b.trials));
                let text = format!(
                    "{}: {failures} of {trials} closed-loop runs fail it, while barrier/{team}/joint-feasibility and barrier/{team}/step-safe are proved",
                    o.id
                );
                if o.verdict == Verdict::Refuted {
                    contradictions.push(text);
                } else {
                    doubtful.push(format!("{text} (the failing run was not confirmed: {})", o.reason_text()));
                }
            }
        }
        (contradictions, doubtful)
    }

    /// The warning when runs leave their regions although the sampled
    /// region invariant is statistical; `None` otherwise.
    fn chance_warning(&self, team: &str) -> Option<String> {
        let (Some(s), Some(r)) = (self.sampled, self.run_region) else { return None };
        if !(s.verdict == Verdict::Statistical && failing(r)) {
            return None;
        }
        let (sb, rb) = (s.evidence.bound(), r.evidence.bound());
        Some(format!(
            "team {team}: {} is statistical ({} failures in {} samples, failure probability <= {}), but {} of {} closed-loop runs leave their regions ({}); possible by chance, but look at the run",
            s.id,
            sb.map_or(0, |b| b.failures),
            sb.map_or(0, |b| b.trials),
            sb.map_or(0.0, |b| b.upper_bound),
            rb.map_or(0, |b| b.failures),
            rb.map_or(0, |b| b.trials),
            r.id
        ))
    }

    /// The files of the proofs and the failing runs, when they contradict
    /// each other; none otherwise.
    fn files(&self, contradicted: bool) -> Vec<String> {
        if !contradicted {
            return Vec::new();
        }
        self.proofs.iter().chain(self.runs.iter().filter(|o| failing(o))).flat_map(|o| o.files.clone()).collect()
    }

    /// The evidence: every compared obligation, and the contradictions found.
    fn evidence(&self, contradictions: Vec<String>) -> ConsistencyEvidence {
        ConsistencyEvidence {
            proofs: self.proofs.iter().map(|o| compared(o)).collect(),
            proofs_stand: self.proofs_stand,
            runs: self.runs.iter().map(|o| compared(o)).collect(),
            sampled: self.sampled.into_iter().chain(self.run_region).map(compared).collect(),
            contradictions,
        }
    }
}

/// Refuted on a contradiction, inconclusive on a doubtful failing run, else holds.
fn status(contradictions: &[String], doubtful: &[String]) -> Status {
    if !contradictions.is_empty() {
        Status::Refuted
    } else if !doubtful.is_empty() {
        Status::Inconclusive(StopReason::new(StopKind::NotReproduced, doubtful.join("; ")))
    } else {
        Status::Holds
    }
}

/// The rule's method and assumptions, for exact or as-deployed proofs.
fn method(deployed: bool) -> Method {
    let mut method = Method::new(if deployed {
        "cross-family rule on the certificate's own obligations, decided after every family ran: with joint-feasibility, step-safe (as deployed) and actuator-limits proved, no closed-loop run may fail collision-free, wall-clearance (both between bodies) or region-invariance; an infeasible QP is the stop fallback's, which the claim covers"
    } else {
        "cross-family rule on the certificate's own obligations, decided after every family ran: with joint-feasibility and step-safe proved, no closed-loop run may fail collision-free, wall-clearance, region-invariance or qp-feasible"
    });
    method.assumptions = vec![
        if deployed {
            "the runs of verify inject no faults beyond the plan's own estimate errors and latency, so they execute the controller as deployed"
        } else {
            "the runs of verify inject no faults (no stopped or slowed robot, no position error), so they execute the verified controller"
        }
        .into(),
        "a statistical claim the runs contradict is a warning, not a refutation (a small failure probability allows a failure)".into(),
    ];
    method
}

/// The obligation's claim, for exact or as-deployed proofs.
fn claim(team: &str, deployed: bool) -> String {
    if deployed {
        format!(
            "the closed-loop runs of team {team} do not contradict its barrier proofs: when joint-feasibility, step-safe (as deployed) and actuator-limits are proved, no run's bodies touch each other or a wall, and no run leaves its regions"
        )
    } else {
        format!(
            "the closed-loop runs of team {team} do not contradict its barrier proofs: when joint-feasibility and step-safe are proved, no run collides, comes closer than D_s to a wall, leaves its regions or meets an infeasible QP"
        )
    }
}

/// The consistency obligation of `team` over the certificate's `obligations`,
/// and the warnings the statistical comparison gives.
pub fn obligation(team: &str, team_index: usize, obligations: &[Obligation]) -> (Obligation, Vec<String>) {
    let c = RuleInputs::read(team, obligations);
    let (contradictions, doubtful) = c.contradictions(team);
    let warnings: Vec<String> = c.chance_warning(team).into_iter().collect();
    let status = status(&contradictions, &doubtful);
    let files = c.files(!contradictions.is_empty());
    let evidence = c.evidence(contradictions);
    let ob = Obligation::new(
        ObligationId::Consistency { team: team.to_string() },
        claim(team, c.deployed),
        status,
        method(c.deployed),
        Evidence::Consistency(evidence),
    )
    .with_files(files)
    .with_plan_path(format!("teams[{team_index}]"));
    (ob, warnings)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cert::evidence::{Bound, SimulationEvidence};
    use crate::cert::model::Certificate;

    fn proof(team: &str, name: &str, status: Status) -> Obligation {
        Obligation::new(format!("barrier/{team}/{name}").parse().unwrap(), "c".into(), status, Method::new("z3"), Evidence::None)
    }

    fn runs(team: &str, check: &str, failures: u64, status: Status) -> Obligation {
        let evidence = SimulationEvidence {
            runs: 20,
            unplaced_runs: 0,
            bound: Bound { trials: 20, failures, confidence: 0.99, upper_bound: if failures == 0 { 0.206 } else { 0.5 } },
            steps_simulated: 1000,
            qp_solves: 1000,
            transitions_completed: 10,
            horizon_transitions: Default::default(),
            max_steps: 1000,
            dt: 0.02,
            min_distance: None,
            min_wall_distance: None,
            counterexample: None,
            formulas: Vec::new(),
            barriers: Vec::new(),
            stalls: Vec::new(),
        };
        Obligation::new(
            format!("simulation/{team}/{check}").parse().unwrap(),
            "c".into(),
            status,
            Method::new("sim"),
            Evidence::Simulation(evidence),
        )
    }

    fn plan_of(proofs: [Status; 2], collision: (u64, Status)) -> Vec<Obligation> {
        let [a, b] = proofs;
        let mut v = vec![proof("t", "joint-feasibility", a), proof("t", "step-safe", b)];
        v.push(runs("t", "collision-free", collision.0, collision.1));
        for c in ["wall-clearance", "region-invariance", "qp-feasible"] {
            v.push(runs("t", c, 0, Status::Statistical { max_bound: 0.25 }));
        }
        v
    }

    #[test]
    fn a_run_that_collides_while_both_proofs_stand_refutes_the_certificate() {
        let obs = plan_of([Status::Proved, Status::Proved], (1, Status::Refuted));
        let (ob, _) = obligation("t", 0, &obs);
        assert_eq!(ob.verdict, Verdict::Refuted);
        let Evidence::Consistency(e) = &ob.evidence else { panic!("{:?}", ob.evidence) };
        assert!(e.proofs_stand && e.contradictions.len() == 1 && e.contradictions[0].contains("simulation/t/collision-free"));
        let mut all = obs.clone();
        all.push(ob);
        assert_eq!(Certificate::overall(&all, crate::cert::model::Family::ALL), crate::cert::model::Overall::Refuted);
    }

    #[test]
    fn a_collision_is_no_contradiction_when_a_proof_does_not_stand() {
        let obs = plan_of([Status::Refuted, Status::Proved], (1, Status::Refuted));
        let (ob, _) = obligation("t", 0, &obs);
        assert_eq!(ob.verdict, Verdict::Holds);
        let obs = plan_of([Status::Proved, Status::Proved], (0, Status::Statistical { max_bound: 0.25 }));
        assert_eq!(obligation("t", 0, &obs).0.verdict, Verdict::Holds);
    }

    #[test]
    fn an_unconfirmed_failing_run_under_standing_proofs_is_inconclusive() {
        let why = StopReason::new(StopKind::NumericalDoubt, "residual");
        let obs = plan_of([Status::Proved, Status::Proved], (1, Status::Inconclusive(why)));
        let (ob, _) = obligation("t", 0, &obs);
        assert_eq!(ob.verdict, Verdict::Inconclusive);
    }
}
