//! The symbolic `barrier/<team>/...` obligations: the smt module's claims
//! decided by z3, each with its SMT-LIB2 script written to
//! `proofs/<plan>/<team>-<claim>.smt2` so that `z3 FILE` re-checks it alone.

use serde_json::json;

use super::OutputFile;
use crate::cert::model::{Method, Obligation, Verdict};
use crate::plan::{Plan, Team};
use crate::smt::obligations::decentralized_split;
use crate::smt::{self, ProofObligation, SmtInputError, SmtOutcome, TeamBarrierContext};

/// z3's time limit per query. Generous, so the verdict does not depend on the
/// machine's speed; a query that hits it is inconclusive, never proved.
pub const Z3_TIMEOUT_MS: u64 = 60_000;

/// The proof obligations of one team, in certificate order: the smt
/// module's, plus, right after `decentralized-split`, one
/// `decentralized-split/<other team>` per other team of a different speed
/// sharing the workspace (its robots are neighbours that apply their own
/// share of (7)/(8)). Also used by `recheck` to regenerate the scripts.
pub fn proof_obligations(plan: &Plan, team: &Team) -> Result<Vec<ProofObligation>, SmtInputError> {
    let has_walls = !plan.workspace.walls.is_empty() || !plan.workspace.boundary.points.is_empty();
    let context =
        TeamBarrierContext { disc_count: plan.workspace.discs.len(), robot_count: team.groups.iter().map(|g| g.robots.len()).sum() };
    let mut obs = smt::obligations_for_team(&plan.robots, team.max_speed, &plan.dynamic_obstacles, has_walls, &context)?;
    let at = obs.iter().position(|o| o.id_suffix == "decentralized-split").map_or(obs.len(), |k| k + 1);
    let cross: Vec<ProofObligation> = plan
        .teams
        .iter()
        .filter(|o| o.name != team.name && o.max_speed != team.max_speed)
        .map(|o| {
            let mut ob = decentralized_split::build(&plan.robots, team.max_speed, o.max_speed);
            ob.id_suffix = format!("decentralized-split/{}", o.name);
            ob
        })
        .collect();
    obs.splice(at..at, cross);
    Ok(obs)
}

pub fn obligations(plan: &Plan, team: &Team) -> (Vec<Obligation>, Vec<OutputFile>) {
    let mut out = Vec::new();
    let mut files = Vec::new();
    let obs = match proof_obligations(plan, team) {
        Ok(o) => o,
        Err(e) => {
            out.push(Obligation {
                id: format!("barrier/{}/feasibility-bound", team.name),
                family: "barrier".into(),
                claim: "the barrier proof obligations can be stated".into(),
                verdict: Verdict::Inconclusive,
                reason: Some(format!("{e:?}")),
                method: Method::new("SMT (z3)"),
                evidence: json!({}),
                files: Vec::new(),
                plan_path: None,
            });
            return (out, files);
        }
    };
    for ob in obs {
        let file = format!("proofs/{}/{}-{}.smt2", plan.name, team.name, ob.id_suffix.replace('/', "-"));
        let outcome = smt::check(&ob, Z3_TIMEOUT_MS);
        let (verdict, reason, evidence) = match &outcome {
            SmtOutcome::Proved => (Verdict::Proved, None, json!({ "z3": "unsat", "script": file })),
            SmtOutcome::Refuted { model, explanation } => {
                (Verdict::Refuted, None, json!({ "z3": "sat", "script": file, "model": model, "explanation": explanation }))
            }
            SmtOutcome::Inconclusive { reason } => (Verdict::Inconclusive, Some(reason.clone()), json!({ "script": file })),
        };
        let mut method = Method::new("negated claim in QF_NRA, decided by z3; sat models re-checked numerically");
        method.solver = Some(format!("z3 {}", z3_version()));
        out.push(Obligation {
            id: format!("barrier/{}/{}", team.name, ob.id_suffix),
            family: "barrier".into(),
            claim: ob.claim.clone(),
            verdict,
            reason,
            method,
            evidence,
            files: vec![file.clone()],
            plan_path: None,
        });
        files.push(OutputFile { path: file, contents: smt::write_smtlib(&ob) });
    }
    (out, files)
}

fn z3_version() -> String {
    let v = z3::full_version();
    v.split_whitespace().find(|w| w.chars().next().is_some_and(|c| c.is_ascii_digit())).unwrap_or(v).to_string()
}
