//! Automata for LTL checking: the TGBA data type, the translations from LTL
//! (Gastin-Oddoux in `translate`, Couvreur's formula tableau in `tableau`),
//! rewriting by language containment (`contain`), their reductions, lasso acceptance, HOA output and the three-valued monitor
//! of a finite prefix (`monitor`). The checker calls
//! [`ltl_to_tgba`]; nothing here knows plans or skeletons.

pub mod accepts;
pub mod contain;
pub mod hoa;
pub mod monitor;
pub mod reduce;
pub mod scc;
pub mod tableau;
pub mod tgba;
pub mod translate;

#[cfg(test)]
mod tests;

pub use accepts::{accepts_lasso, valuation_of};
pub use hoa::to_hoa;
pub use tgba::*;
pub use translate::{atoms, translate, translate_with_aps, translate_with_options, TranslateError};

use crate::ltl::Formula;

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

/// Normalizes `f` with the LTL stage's rewriting, translates it over the
/// atoms of `f` and reduces the automaton.
///
/// Three inputs are translated: `f` after `crate::ltl::simplify`, that
/// formula further rewritten by language containment (`contain`), and `f` as
/// written. Each is translated by the formula tableau (`tableau`: cube
/// labels; valuation labels; valuation labels with unions of promise sets),
/// and the last two also by the Gastin-Oddoux construction (`translate`;
/// the first always is, first of all). The smallest reduced automaton is
/// returned (fewer states, then edges, then acceptance sets; ties keep the
/// earlier one): all recognise the language of `f`, and none is uniformly
/// smallest.
pub fn ltl_to_tgba(f: &Formula) -> Result<Tgba, TranslateError> {
    let aps = atoms(f);
    let g = crate::ltl::simplify::simplify(&crate::ltl::nnf::nnf(f));
    let h = crate::ltl::simplify::simplify(&crate::ltl::nnf::nnf(&contain::by_containment(&g, &aps)));
    let size = |a: &Tgba| (a.num_states(), a.num_edges(), a.num_acc);
    let mut best = reduce::reduce(&translate_with_aps(&g, &aps)?);
    let options = [(tableau::Labels::Cubes, false), (tableau::Labels::Valuations, false), (tableau::Labels::Valuations, true)];
    let translations = [&g, &h, f].into_iter().enumerate().flat_map(|(i, x)| {
        let go = (i > 0).then(|| translate_with_aps(x, &aps));
        go.into_iter().chain(options.map(|(l, u)| tableau::translate_tableau(x, &aps, l, u)))
    });
    for a in translations.flatten() {
        let a = reduce::reduce(&a);
        if size(&a) < size(&best) {
            best = a;
        }
    }
    Ok(best)
}
