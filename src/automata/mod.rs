//! Automata for LTL checking: the TGBA data type, the translations from LTL
//! (Gastin-Oddoux in `translate`, Couvreur's formula tableau in `tableau`),
//! rewriting by language containment (`contain`), their reductions
//! (`reduce`, and `wdba` and `merge`, which are proven by the automaton of
//! the negation), lasso acceptance, HOA output and the three-valued monitor
//! of a finite prefix (`monitor`). The checker calls
//! [`ltl_to_tgba`]; nothing here knows plans or skeletons.

pub mod accepts;
pub mod contain;
pub mod hoa;
pub mod merge;
pub mod monitor;
pub mod reduce;
pub mod scc;
pub mod tableau;
pub mod tgba;
pub mod translate;
pub mod wdba;

#[cfg(test)]
mod tests;

pub use accepts::{accepts_lasso, valuation_of};
pub use hoa::to_hoa;
pub use tgba::*;
pub use translate::{atoms, translate, translate_with_aps, translate_with_options, TranslateError};

use crate::ltl::Formula;
use std::collections::BTreeMap;

/// Size figures of an automaton.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AutomatonStats {
    pub states: usize,
    pub edges: usize,
    pub acc_sets: usize,
}

impl AutomatonStats {
    pub fn of(a: &Tgba) -> AutomatonStats {
        AutomatonStats { states: a.num_states(), edges: a.num_edges(), acc_sets: a.num_acc }
    }
}

/// The most formulas [`ltl_to_tgba`] remembers (then it starts afresh).
const MAX_REMEMBERED: usize = 256;

/// The translations [`ltl_to_tgba`] made in this process, by formula.
static TRANSLATED: std::sync::Mutex<BTreeMap<Formula, Result<Tgba, TranslateError>>> = std::sync::Mutex::new(BTreeMap::new());

/// [`translate_and_reduce`], remembered: the answer is a function of `f`
/// alone, and one `verify` translates a plan's formulas in several families
/// and again for the monitors of every closed-loop world (each remedy
/// candidate builds its own), so each formula is translated once a process
/// (a conjunction of nine `F` takes seconds). A lock that a panic poisoned
/// is passed over: the formula is then translated again.
pub fn ltl_to_tgba(f: &Formula) -> Result<Tgba, TranslateError> {
    if let Some(known) = TRANSLATED.lock().ok().and_then(|m| m.get(f).cloned()) {
        return known;
    }
    let out = translate_and_reduce(f);
    if let Ok(mut m) = TRANSLATED.lock() {
        if m.len() >= MAX_REMEMBERED {
            m.clear();
        }
        m.insert(f.clone(), out.clone());
    }
    out
}

/// Normalizes `f` with the LTL stage's rewriting, translates it over the
/// atoms of `f` and reduces the automaton: the smallest of the reduced
/// [`variants`] (fewer states, then edges, then acceptance sets; ties keep
/// the earlier one; all recognise the language of `f`, and none is
/// uniformly smallest). Then, with the reduced Gastin-Oddoux automaton of
/// `!f` as the judge: the minimal weak deterministic automaton
/// ([`wdba::minimized`]) when it is smaller and proven equal, and state
/// merges proven not to add words ([`merge::merge_states`]). When `!f` does
/// not translate, the first automaton is returned.
pub fn translate_and_reduce(f: &Formula) -> Result<Tgba, TranslateError> {
    let size = |a: &Tgba| (a.num_states(), a.num_edges(), a.num_acc);
    let mut best: Option<Tgba> = None;
    let mut seen: Vec<Tgba> = Vec::new();
    for (_, raw) in variants(f)? {
        // A variant equal to an earlier one reduces to the same automaton,
        // which cannot beat the earlier one.
        if seen.contains(&raw) {
            continue;
        }
        let a = reduce::reduce(&raw);
        seen.push(raw);
        if best.as_ref().is_none_or(|b| size(&a) < size(b)) {
            best = Some(a);
        }
    }
    let best = best.ok_or(TranslateError::TooManyStates(translate::MAX_STATES))?;
    if best.num_states() <= 1 {
        return Ok(best);
    }
    let aps = atoms(f);
    let neg = crate::ltl::simplify::simplify(&crate::ltl::nnf::nnf(&crate::ltl::negate(f)));
    let Ok(neg) = translate_with_aps(&neg, &aps).map(|n| reduce::reduce(&n)) else { return Ok(best) };
    // Only a smaller WDBA is worth its proof.
    let smaller = |w: Tgba| Some(reduce::reduce(&w)).filter(|w| size(w) < size(&best));
    let best = wdba::minimized_with(&best, &neg, smaller).unwrap_or(best);
    Ok(merge::merge_states(&best, &neg))
}

/// The most propositions for which [`variants`] tries the tableau with
/// edges labelled by valuations.
pub const MAX_VALUATION_ATOMS: usize = 6;

/// The unreduced translations [`translate_and_reduce`] chooses from, each with a
/// short name. First the Gastin-Oddoux automaton (`translate`) of `f` after
/// `crate::ltl::simplify` (an error there is returned; later variants that
/// fail are left out), then Gastin-Oddoux on `f` as written and on the
/// negation normal form of `f` rewritten by language containment
/// (`contain`), then the formula tableau (`tableau`) of the simplified
/// formula rewritten by containment, with cube or valuation labels, with or
/// without unions of promise sets, and the tableau of `f` as written with
/// cube labels. (On the Spot pattern benchmark every other combination of
/// these inputs and translations tried gave nothing smaller; the valuation
/// labels with unions cost the most; they are tried up to
/// [`MAX_VALUATION_ATOMS`] propositions.)
pub fn variants(f: &Formula) -> Result<Vec<(String, Tgba)>, TranslateError> {
    let aps = atoms(f);
    let g = crate::ltl::simplify::simplify(&crate::ltl::nnf::nnf(f));
    let h = crate::ltl::simplify::simplify(&crate::ltl::nnf::nnf(&contain::by_containment(&g, &aps)));
    let c = contain::by_containment(&crate::ltl::nnf::nnf(f), &aps);
    let mut out = vec![("go simplified".to_string(), translate_with_aps(&g, &aps)?)];
    for (name, x) in [("written", f), ("nnf contained", &c)] {
        out.extend(translate_with_aps(x, &aps).ok().map(|a| (format!("go {name}"), a)));
    }
    let options = [
        (tableau::Labels::Cubes, false),
        (tableau::Labels::Valuations, false),
        (tableau::Labels::Cubes, true),
        (tableau::Labels::Valuations, true),
    ];
    // Labels per valuation cost 2^|aps| edges a state before reduction: beyond
    // MAX_VALUATION_ATOMS propositions they are not tried (a formula of 7
    // propositions took half a second in them for nothing smaller).
    let options: Vec<_> = options.into_iter().filter(|(l, _)| *l == tableau::Labels::Cubes || aps.len() <= MAX_VALUATION_ATOMS).collect();
    let runs = options.iter().map(|&o| ("contained", &h, o)).chain([("written", f, options[0])]);
    for (name, x, (l, u)) in runs {
        let a = tableau::translate_tableau(x, &aps, l, u).ok();
        out.extend(a.map(|a| (format!("tableau {l:?} unions={u} {name}"), a)));
    }
    Ok(out)
}
