//! Deciding one obligation with z3 through the z3 crate (linked to the
//! system's libz3): the script's assertions are loaded with
//! `Solver::from_string`, checked under a timeout, and a model is read back
//! as text and handed to [`crate::smt::model_check`] before it counts.
//!
//! unsat is `Proved`; unknown (including a timeout) is `Inconclusive` with
//! z3's reason; sat is `Refuted` only if the re-check confirms the model.

use std::collections::BTreeMap;

use z3::{Params, SatResult, Solver};

use super::model_check::{check_model, ModelCheck};
use super::smtlib::{assertions_only, logic_of};
use super::{ProofObligation, SmtOutcome};

/// Decides `ob` with a timeout in milliseconds (0 means none).
pub fn check(ob: &ProofObligation, timeout_ms: u64) -> SmtOutcome {
    let solver = logic_of(&ob.smtlib).and_then(|l| Solver::new_for_logic(l.as_str())).unwrap_or_default();
    let mut params = Params::new();
    if timeout_ms > 0 {
        params.set_u32("timeout", timeout_ms.min(u32::MAX as u64) as u32);
    }
    solver.set_params(&params);
    let text = assertions_only(&ob.smtlib);
    if text.contains('\0') {
        return SmtOutcome::Inconclusive { reason: "script contains a NUL byte".into() };
    }
    // A script z3 could not fully parse would check fewer assertions than it states.
    let stated = text.matches("(assert").count();
    solver.from_string(text);
    let loaded = solver.get_assertions().len();
    if loaded == 0 || loaded < stated {
        return SmtOutcome::Inconclusive { reason: format!("z3 loaded {loaded} of the script's {stated} assertions") };
    }
    match solver.check() {
        SatResult::Unsat => SmtOutcome::Proved,
        SatResult::Unknown => SmtOutcome::Inconclusive {
            reason: format!("z3 answered unknown: {}", solver.get_reason_unknown().unwrap_or_else(|| "no reason given".into())),
        },
        SatResult::Sat => {
            let Some(model) = solver.get_model() else {
                return SmtOutcome::Inconclusive { reason: "z3 answered sat but gave no model".into() };
            };
            let values = model_values(&model);
            match check_model(&ob.semantics, &values) {
                ModelCheck::Confirmed(explanation) => SmtOutcome::Refuted { model: values, explanation },
                ModelCheck::NotConfirmed(why) => {
                    SmtOutcome::ModelNotConfirmed { reason: format!("z3 model failed the numeric re-check: {why}") }
                }
            }
        }
    }
}

/// Every constant of the model as text: `p/q` or an integer when z3 gives a
/// rational that fits in i64, else a 40-digit decimal (algebraic numbers),
/// `true`/`false` for Booleans.
fn model_values(model: &z3::Model) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    for decl in model.iter() {
        if decl.arity() != 0 {
            continue;
        }
        let Some(value) = model.eval(&decl.apply(&[]), true) else {
            continue;
        };
        let text = if let Some(r) = value.as_real() {
            match r.as_rational() {
                Some((p, 1)) => format!("{p}"),
                Some((p, q)) => format!("{p}/{q}"),
                None => r.approx(40),
            }
        } else if let Some(b) = value.as_bool().and_then(|b| b.as_bool()) {
            b.to_string()
        } else {
            value.to_string()
        };
        out.insert(decl.name(), text);
    }
    out
}

/// The linked z3's version number (e.g. `4.8.12`), for the certificate's method.
pub fn z3_version() -> String {
    let v = z3::full_version();
    v.split_whitespace().find(|w| w.chars().next().is_some_and(|c| c.is_ascii_digit())).unwrap_or(v).to_string()
}
