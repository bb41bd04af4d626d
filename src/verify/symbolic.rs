//! The symbolic `barrier/<team>/...` obligations: the smt module's claims
//! decided by z3 (through `smt`, the only module that touches it), each with
//! its SMT-LIB2 script written to `proofs/<plan>/<team>-<claim>.smt2` so that
//! `z3 FILE` re-checks it alone.

pub use super::decided::Decided;
use crate::cert::evidence::{Evidence, Measurement, SmtAnswer, SmtEvidence};
use crate::cert::model::{round, Method, Obligation, ObligationId, OutputFile, Status, StopKind, StopReason};
use crate::ids::BarrierClaim;
use crate::limits::Budget;
use crate::plan::{Plan, Team};
use crate::smt::{self, SmtOutcome};

/// The symbolic obligations of `team`. z3's time limit per query is
/// `solver_ms` (default 60 s: generous, so the verdict does not depend on the
/// machine's speed), cut to what is left of the run's deadline; a query that
/// hits it is inconclusive, never proved, and once the deadline has passed
/// the queries are not started.
pub fn obligations(plan: &Plan, team: &Team, budget: &Budget, solver_ms: u64) -> (Vec<Decided>, Vec<OutputFile>) {
    let obs = match smt::obligations_for_plan_team(plan, team) {
        Ok(o) => o,
        Err(e) => {
            let not_stated = Decided {
                id: ObligationId::barrier(&team.name, BarrierClaim::FeasibilityBound),
                claim: "the barrier proof obligations can be stated".into(),
                status: Status::Inconclusive(StopReason::new(StopKind::NotStated, format!("{e:?}"))),
                method: Method::new("SMT (z3)"),
                evidence: Evidence::None,
                files: Vec::new(),
                plan_path: None,
            };
            return (vec![not_stated], Vec::new());
        }
    };
    // The team's robots as deployed, computed once for the claims about them.
    let deployment = super::deployed::deployment(plan, team);
    let (mut decided, files) = decide_all(plan, team, obs, Some(&deployment), budget, solver_ms);
    decided.extend(super::deployed::body_clearance(team, &deployment));
    decided.extend(super::deployed::actuator_limits(plan, team));
    (decided, files)
}

/// The findings on the reference for `team` (`smt::reference_findings_for_team`),
/// decided like the obligations; the caller keeps them out of the verdict.
pub fn reference_findings(plan: &Plan, team: &Team, budget: &Budget, solver_ms: u64) -> (Vec<Obligation>, Vec<OutputFile>) {
    let (decided, files) = decide_all(plan, team, smt::reference_findings_for_team(plan, team), None, budget, solver_ms);
    (decided.into_iter().map(Decided::into_obligation).collect(), files)
}

fn decide_all(
    plan: &Plan,
    team: &Team,
    obs: Vec<smt::ProofObligation>,
    deployment: Option<&crate::robot::Deployment>,
    budget: &Budget,
    solver_ms: u64,
) -> (Vec<Decided>, Vec<OutputFile>) {
    let mut out = Vec::new();
    let mut files = Vec::new();
    let solver = format!("z3 {}", smt::z3_version());
    for ob in obs {
        let deployed = deployment.filter(|d| ob.id == BarrierClaim::StepSafe && !d.is_ideal());
        if let Some(d) = deployed {
            out.push(super::deployed::step_safe(team, d));
            continue;
        }
        let file = format!("proofs/{}/{}-{}.smt2", plan.name, team.name, ob.id.to_string().replace('/', "-"));
        let outcome = match budget.check_time() {
            Err(limit) => Err(limit),
            Ok(()) => Ok(smt::check(&ob, budget.solver_ms(solver_ms))),
        };
        let (status, answer) = match outcome {
            Err(limit) => {
                (Status::Inconclusive(StopReason::new(StopKind::Limit, format!("{limit}: z3 was not started"))), SmtAnswer::Unknown)
            }
            Ok(SmtOutcome::Inconclusive { reason }) if budget.check_time().is_err() => (
                Status::Inconclusive(StopReason::new(StopKind::Limit, format!("{reason} (the run's --timeout cut z3's time)"))),
                SmtAnswer::Unknown,
            ),
            Ok(SmtOutcome::Proved) => (Status::Proved, SmtAnswer::Unsat),
            Ok(SmtOutcome::Refuted { model, explanation }) => (Status::Refuted, SmtAnswer::Sat { model, explanation }),
            Ok(SmtOutcome::Inconclusive { reason }) => {
                (Status::Inconclusive(StopReason::new(StopKind::SolverUnknown, reason)), SmtAnswer::Unknown)
            }
            Ok(SmtOutcome::ModelNotConfirmed { reason }) => {
                (Status::Inconclusive(StopReason::new(StopKind::NumericalDoubt, reason)), SmtAnswer::Unknown)
            }
        };
        let mut method = Method::new("negated claim in QF_NRA, decided by z3; sat models re-checked numerically");
        method.solver = Some(solver.clone());
        method.assumptions = ob.assumptions.clone();
        let limits = match deployment {
            Some(d) if ob.id == BarrierClaim::StepSafe => step_limits(plan, team, d),
            _ => Vec::new(),
        };
        let evidence = Evidence::Smt(SmtEvidence { script: file.clone(), answer, realized: None, limits });
        // Located at the obstacle a claim is about, else at the robots' parameters.
        let plan_path = ob
            .id
            .obstacle()
            .and_then(|o| plan.dynamic_obstacles.iter().position(|d| d.name == o))
            .map_or_else(|| "robots".to_string(), |k| format!("dynamic_obstacles[{k}]"));
        out.push(Decided {
            id: ObligationId::barrier(&team.name, ob.id.clone()),
            claim: ob.claim.clone(),
            status,
            method,
            evidence,
            files: vec![file.clone()],
            plan_path: Some(plan_path),
        });
        files.push(OutputFile { path: file, contents: smt::write_smtlib(&ob) });
    }
    (out, files)
}

/// The closed-form limits of `step-safe` (`smt::step_limits_for_plan_team`)
/// as typed measurements, with the plan's values and margins.
fn step_limits(plan: &Plan, team: &Team, deployment: &crate::robot::Deployment) -> Vec<Measurement> {
    let l = smt::step_limits_for_plan_team(plan, team);
    let (gamma, dt, s) = (plan.robots.gamma, plan.controller.dt, l.closing_speed);
    let m = |name: &str, value: f64, unit: &str, plan_value: Option<f64>, margin: Option<f64>, formula: String| Measurement {
        name: name.into(),
        value: round(value),
        unit: unit.into(),
        plan_value: plan_value.map(round),
        margin: margin.map(round),
        formula,
    };
    let mut out = vec![
        m("closing_speed", s, "m/s", None, None, format!("the largest closing speed of a row: {}", l.closing_case)),
        m(
            "dt_max",
            l.dt_max,
            "s",
            Some(dt),
            Some(l.dt_max - dt),
            format!("(gamma s^2)^(-1/3) = ({} * {}^2)^(-1/3), and (R - D_s) / s_u for the unsensed cases", round(gamma), round(s)),
        ),
        m(
            "gamma_max",
            l.gamma_max,
            "1/(m^2 s)",
            Some(gamma),
            Some(l.gamma_max - gamma),
            format!("1 / (dt^3 s^2) = 1 / ({}^3 * {}^2)", round(dt), round(s)),
        ),
    ];
    out.extend(super::deployed::tolerances(deployment));
    if let Some(r) = l.sensing_radius_min {
        let plan_r = plan.controller.sensing_radius;
        out.push(m(
            "sensing_radius_min",
            r,
            "m",
            plan_r,
            plan_r.map(|p| p - r),
            format!(
                "D_s + dt s_u = {} + {} * s_u, s_u the largest closing speed of a robot or obstacle beyond the radius",
                round(plan.robots.safety_distance),
                round(dt)
            ),
        ));
    }
    out
}

/// The team's symbolic obligations, built once every fact they rest on is
/// known: a map-aware `joint-feasibility` refuted by z3 stays refuted only
/// with a re-checked infeasible configuration of the plan from the team's
/// sampled or worst-case `feasible` obligation (`realizing`, from
/// `barrier::TeamSampling`; named in `realized` and drawn with it); without one it is inconclusive (`not-reproduced`), since
/// z3's model leaves the rows' directions free of the map.
pub fn settle(decided: Vec<Decided>, realizing: Option<&str>, team: &Team) -> Vec<Obligation> {
    decided
        .into_iter()
        .map(|mut d| {
            if d.id == ObligationId::barrier(&team.name, BarrierClaim::JointFeasibility) && d.status == Status::Refuted {
                match realizing {
                    Some(file) => {
                        if let Evidence::Smt(ev) = &mut d.evidence {
                            if let SmtAnswer::Sat { explanation, .. } = &mut ev.answer {
                                *explanation = format!(
                                    "the rows conflict in the plan's map: see the re-checked infeasible configurations of {file} \
                                     (the first is drawn with this obligation); z3's model, with the directions free of the map: {explanation}"
                                );
                            }
                            ev.realized = Some(file.to_string());
                        }
                        d.files.push(file.to_string());
                    }
                    None => {
                        d.status = Status::Inconclusive(StopReason::new(
                            StopKind::NotReproduced,
                            "z3's model of the negated claim (row directions free of the map) was confirmed numerically, but no \
                             sampled or worst-case configuration of the plan has a robot whose rows are infeasible: the conflict \
                             may not occur in this map",
                        ));
                    }
                }
            }
            d.into_obligation()
        })
        .collect()
}
