//! Automata for LTL checking: the TGBA data type, the translations from LTL
//! (Gastin-Oddoux in `translate`, Couvreur's formula tableau in `tableau`),
//! their reductions, lasso acceptance, HOA output and the three-valued monitor
//! of a finite prefix (`monitor`). The checker calls
//! [`ltl_to_tgba`]; nothing here knows plans or skeletons.

pub mod accepts;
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
/// The formula is translated after `crate::ltl::simplify` and as written,
/// each by the Gastin-Oddoux construction (`translate`) and by the formula
/// tableau (`tableau`, with cube labels and with valuation labels), and the
/// smallest reduced automaton is returned (fewer states, then edges, then
/// acceptance sets; ties keep the earlier variant in that order): all of
/// them recognise the language of `f`, and none is uniformly smallest.
pub fn ltl_to_tgba(f: &Formula) -> Result<Tgba, TranslateError> {
    let aps = atoms(f);
    let g = crate::ltl::simplify::simplify(&crate::ltl::nnf::nnf(f));
    let size = |a: &Tgba| (a.num_states(), a.num_edges(), a.num_acc);
    let mut best = reduce::reduce(&translate_with_aps(&g, &aps)?);
    let options = [(tableau::Labels::Cubes, false), (tableau::Labels::Valuations, false), (tableau::Labels::Valuations, true)];
    let tableaux = [&g, f].into_iter().flat_map(|h| options.map(|(l, u)| tableau::translate_tableau(h, &aps, l, u)));
    for a in std::iter::once(translate_with_aps(f, &aps)).chain(tableaux).flatten() {
        let a = reduce::reduce(&a);
        if size(&a) < size(&best) {
            best = a;
        }
    }
    Ok(best)
}
