//! Automata for LTL checking: the TGBA data type, the translation from LTL,
//! its reductions, lasso acceptance, HOA output and the three-valued monitor
//! of a finite prefix (`monitor`). The checker calls
//! [`ltl_to_tgba`]; nothing here knows plans or skeletons.

pub mod accepts;
pub mod hoa;
pub mod monitor;
pub mod reduce;
pub mod scc;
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
/// The formula is translated twice, after `crate::ltl::simplify` and as
/// written (the translator's own normal form), and the smaller reduced
/// automaton is returned (fewer states, then edges, then acceptance sets,
/// then the simplified variant): both recognise the language of `f`, and
/// neither rewriting is uniformly better.
pub fn ltl_to_tgba(f: &Formula) -> Result<Tgba, TranslateError> {
    let aps = atoms(f);
    let g = crate::ltl::simplify::simplify(&crate::ltl::nnf::nnf(f));
    let size = |a: &Tgba| (a.num_states(), a.num_edges(), a.num_acc);
    let best = reduce::reduce(&translate_with_aps(&g, &aps)?);
    match translate_with_aps(f, &aps) {
        Ok(a) => {
            let a = reduce::reduce(&a);
            Ok(if size(&a) < size(&best) { a } else { best })
        }
        Err(_) => Ok(best),
    }
}
