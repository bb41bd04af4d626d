//! Model checking of one LTL formula over the composition of some teams'
//! groups, under weak fairness: negate, translate to a TGBA, search the
//! product for a fair accepting cycle (`check::couvreur`), extract the lasso
//! (`check::lasso`) and re-check it independently (`check::replay`).
//!
//! A lasso that fails its replay is an internal error and yields
//! `Inconclusive`, never a verdict; a search that hits the state limit is
//! `Inconclusive`, never `Holds`.

use crate::automata::Tgba;
use crate::check::couvreur::{couvreur, Emptiness};
use crate::check::lasso::{extract, Lasso};
use crate::check::product::Product;
use crate::check::replay::replay;
use crate::limits::Budget;
use crate::ltl::Formula;
use crate::plan::Team;
use crate::skeleton::{Composition, Scope};

/// The verdict on a formula, with the size of the explored product.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Every weakly fair run satisfies the formula (exhaustive exploration).
    Holds { states: usize, transitions: usize },
    /// A weakly fair run violates it; the lasso has passed its replay.
    /// `scope` says whose propositions were read (for a robot formula: the
    /// group that violates it).
    Violated { lasso: Lasso, scope: Scope, states: usize, transitions: usize },
    /// No verdict, and why (state limit, translation or internal failure).
    Inconclusive { reason: String, cause: Doubt, states: usize, transitions: usize },
}

/// Why a formula check gave no verdict.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Doubt {
    /// A size limit: product states, acceptance marks, atoms.
    Limit,
    /// A counterexample that did not survive its replay, or no lasso where one must exist.
    Internal,
}

impl Outcome {
    pub fn states(&self) -> usize {
        match self {
            Outcome::Holds { states, .. } | Outcome::Violated { states, .. } | Outcome::Inconclusive { states, .. } => *states,
        }
    }

    pub fn transitions(&self) -> usize {
        match self {
            Outcome::Holds { transitions, .. } | Outcome::Violated { transitions, .. } | Outcome::Inconclusive { transitions, .. } => {
                *transitions
            }
        }
    }
}

/// Which reductions the product search may use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reduction {
    /// The full product.
    None,
    /// The partial-order reduction of `check::product` when the formula
    /// has no X (it is then stutter-invariant); the full product otherwise.
    PartialOrder,
}

impl Reduction {
    /// Whether the search of `formula` is reduced.
    pub fn applies(self, formula: &Formula) -> bool {
        self == Reduction::PartialOrder && !crate::ltl::uses_next(formula)
    }
}

fn inconclusive(reason: String) -> Outcome {
    Outcome::Inconclusive { reason, cause: Doubt::Limit, states: 0, transitions: 0 }
}

/// Checks `formula` over the composition of `teams` under `scope`
/// (`Scope::Team` for team and top-level formulas, `Scope::Group(g)` to read
/// the regions of group `g` only), within `budget` (product states,
/// the tables' bytes, the run's deadline), with the partial-order
/// reduction when the formula allows it.
pub fn check_formula<S: AsRef<str>>(
    teams: &[&Team],
    num_regions: usize,
    region_names: &[S],
    formula: &Formula,
    scope: Scope,
    budget: &Budget,
) -> Outcome {
    let negated = crate::ltl::negate(formula);
    match crate::automata::ltl_to_tgba(&negated) {
        Ok(tgba) => check_formula_with_tgba(teams, num_regions, region_names, formula, &tgba, scope, budget, Reduction::PartialOrder),
        Err(e) => inconclusive(format!("the negated formula could not be translated: {e}")),
    }
}

/// As [`check_formula`], with `negated` the automaton of `!formula` already
/// built (`formula` itself is what the lasso is replayed against) and the
/// reduction chosen.
#[allow(clippy::too_many_arguments)]
pub fn check_formula_with_tgba<S: AsRef<str>>(
    teams: &[&Team],
    num_regions: usize,
    region_names: &[S],
    formula: &Formula,
    negated: &Tgba,
    scope: Scope,
    budget: &Budget,
    reduction: Reduction,
) -> Outcome {
    let comp = match Composition::from_teams(teams, num_regions) {
        Ok(c) => c,
        Err(e) => return inconclusive(format!("malformed team: {e}")),
    };
    let mut product = match Product::new(&comp, negated, region_names, scope) {
        Ok(p) if reduction.applies(formula) => p.with_partial_order(),
        Ok(p) => p,
        Err(e) => return inconclusive(format!("cannot build the product: {e}")),
    };
    let search = couvreur(&mut product, budget);
    let (states, transitions) = (search.states, search.transitions);
    match search.result {
        Emptiness::Empty => Outcome::Holds { states, transitions },
        Emptiness::LimitReached(limit) => {
            Outcome::Inconclusive { reason: format!("{limit}, exploring the product"), cause: Doubt::Limit, states, transitions }
        }
        Emptiness::Accepting { scc, .. } => {
            let Some(lasso) = extract(&product, &scc) else {
                return Outcome::Inconclusive {
                    reason: "internal error: no lasso through the accepting SCC".into(),
                    cause: Doubt::Internal,
                    states,
                    transitions,
                };
            };
            match replay(teams, region_names, &lasso, formula, scope) {
                Ok(()) => Outcome::Violated { lasso, scope, states, transitions },
                Err(e) => Outcome::Inconclusive {
                    reason: format!("internal error: the counterexample failed its replay: {e}"),
                    cause: Doubt::Internal,
                    states,
                    transitions,
                },
            }
        }
    }
}

/// A robot formula: "for every robot a of the teams, `formula` with every
/// region r read as a is in r". Robots of a group move together, so this is
/// checked group by group under `Scope::Group(g)`. The first violating group
/// (in group order) is reported; sizes are summed over the groups checked.
pub fn check_robot_formula<S: AsRef<str>>(
    teams: &[&Team],
    num_regions: usize,
    region_names: &[S],
    formula: &Formula,
    budget: &Budget,
) -> Outcome {
    let negated = crate::ltl::negate(formula);
    match crate::automata::ltl_to_tgba(&negated) {
        Ok(tgba) => check_robot_formula_with_tgba(teams, num_regions, region_names, formula, &tgba, budget, Reduction::PartialOrder),
        Err(e) => inconclusive(format!("the negated formula could not be translated: {e}")),
    }
}

/// As [`check_robot_formula`], with the automaton of `!formula` given.
pub fn check_robot_formula_with_tgba<S: AsRef<str>>(
    teams: &[&Team],
    num_regions: usize,
    region_names: &[S],
    formula: &Formula,
    negated: &Tgba,
    budget: &Budget,
    reduction: Reduction,
) -> Outcome {
    let num_groups: usize = teams.iter().map(|t| t.groups.len()).sum();
    check_robot_formula_over(teams, num_regions, region_names, formula, negated, budget, reduction, 0..num_groups)
}

/// As [`check_robot_formula_with_tgba`], for the robots of the groups
/// `over` only (one team's, in a composition of several coupled by
/// resources).
#[allow(clippy::too_many_arguments)]
pub fn check_robot_formula_over<S: AsRef<str>>(
    teams: &[&Team],
    num_regions: usize,
    region_names: &[S],
    formula: &Formula,
    negated: &Tgba,
    budget: &Budget,
    reduction: Reduction,
    over: std::ops::Range<usize>,
) -> Outcome {
    let (mut states, mut transitions) = (0, 0);
    let mut doubt: Option<(String, Doubt)> = None;
    let groups: Vec<&crate::plan::Group> = teams.iter().flat_map(|t| t.groups.iter()).collect();
    for g in over {
        let group = groups[g];
        let out = check_formula_with_tgba(teams, num_regions, region_names, formula, negated, Scope::Group(g), budget, reduction);
        states += out.states();
        transitions += out.transitions();
        match out {
            Outcome::Holds { .. } => {}
            Outcome::Violated { lasso, scope, .. } => return Outcome::Violated { lasso, scope, states, transitions },
            Outcome::Inconclusive { reason, cause, .. } => {
                doubt.get_or_insert((format!("group {}: {reason}", group.name), cause));
            }
        }
    }
    match doubt {
        Some((reason, cause)) => Outcome::Inconclusive { reason, cause, states, transitions },
        None => Outcome::Holds { states, transitions },
    }
}
