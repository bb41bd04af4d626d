//! The symbolic `barrier/<team>/...` obligations: the smt module's claims
//! decided by z3 (through `smt`, the only module that touches it), each with
//! its SMT-LIB2 script written to `proofs/<plan>/<team>-<claim>.smt2` so that
//! `z3 FILE` re-checks it alone.

use crate::cert::evidence::{Evidence, SmtAnswer, SmtEvidence};
use crate::cert::model::{Family, Method, Obligation, OutputFile, Status, StopKind, StopReason};
use crate::plan::{Plan, Team};
use crate::smt::{self, SmtOutcome};

/// z3's time limit per query. Generous, so the verdict does not depend on the
/// machine's speed; a query that hits it is inconclusive, never proved.
pub const Z3_TIMEOUT_MS: u64 = 60_000;

pub fn obligations(plan: &Plan, team: &Team) -> (Vec<Obligation>, Vec<OutputFile>) {
    let mut out = Vec::new();
    let mut files = Vec::new();
    let obs = match smt::obligations_for_plan_team(plan, team) {
        Ok(o) => o,
        Err(e) => {
            out.push(Obligation::new(
                format!("barrier/{}/feasibility-bound", team.name),
                Family::Barrier,
                "the barrier proof obligations can be stated".into(),
                Status::Inconclusive(StopReason::new(StopKind::NotStated, format!("{e:?}"))),
                Method::new("SMT (z3)"),
                Evidence::None,
            ));
            return (out, files);
        }
    };
    let solver = format!("z3 {}", smt::z3_version());
    for ob in obs {
        let file = format!("proofs/{}/{}-{}.smt2", plan.name, team.name, ob.id_suffix.replace('/', "-"));
        let (status, answer) = match smt::check(&ob, Z3_TIMEOUT_MS) {
            SmtOutcome::Proved => (Status::Proved, SmtAnswer::Unsat),
            SmtOutcome::Refuted { model, explanation } => (Status::Refuted, SmtAnswer::Sat { model, explanation }),
            SmtOutcome::Inconclusive { reason } => {
                (Status::Inconclusive(StopReason::new(StopKind::SolverUnknown, reason)), SmtAnswer::Unknown)
            }
            SmtOutcome::ModelNotConfirmed { reason } => {
                (Status::Inconclusive(StopReason::new(StopKind::NumericalDoubt, reason)), SmtAnswer::Unknown)
            }
        };
        let mut method = Method::new("negated claim in QF_NRA, decided by z3; sat models re-checked numerically");
        method.solver = Some(solver.clone());
        let evidence = Evidence::Smt(SmtEvidence { script: file.clone(), answer });
        // Located at the obstacle a claim is about, else at the robots' parameters.
        let plan_path = ob
            .id_suffix
            .strip_prefix("obstacle-soundness/")
            .and_then(|o| plan.dynamic_obstacles.iter().position(|d| d.name == o))
            .map_or_else(|| "robots".to_string(), |k| format!("dynamic_obstacles[{k}]"));
        out.push(
            Obligation::new(format!("barrier/{}/{}", team.name, ob.id_suffix), Family::Barrier, ob.claim.clone(), status, method, evidence)
                .with_files(vec![file.clone()])
                .with_plan_path(plan_path),
        );
        files.push(OutputFile { path: file, contents: smt::write_smtlib(&ob) });
    }
    (out, files)
}
