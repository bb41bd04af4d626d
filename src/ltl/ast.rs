//! The LTL formula tree shared by every stage: parser, printer, rewriting,
//! direct semantics and translation. It is plain data and knows nothing of
//! plans or automata.

/// An LTL formula over named atomic propositions (region names).
///
/// The constructors are exactly the operators of docs/plan-format.md; derived
/// operators (`->`, `<->`, `W`, `M`, `F`, `G`) are kept as written so the
/// printer can show the user's formula back, and are eliminated by
/// [`crate::ltl::nnf`] when a stage needs the core operators.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Formula {
    True,
    False,
    Atom(String),
    Not(Box<Formula>),
    And(Box<Formula>, Box<Formula>),
    Or(Box<Formula>, Box<Formula>),
    Implies(Box<Formula>, Box<Formula>),
    Equiv(Box<Formula>, Box<Formula>),
    Next(Box<Formula>),
    Finally(Box<Formula>),
    Globally(Box<Formula>),
    /// `a U b`: b eventually holds, a holds until then.
    Until(Box<Formula>, Box<Formula>),
    /// `a R b` (also `V`): b holds until and including a point where a holds, or forever.
    Release(Box<Formula>, Box<Formula>),
    /// `a W b`: weak until, `(a U b) | G a`.
    WeakUntil(Box<Formula>, Box<Formula>),
    /// `a M b`: strong release, `(a R b) & F a`.
    StrongRelease(Box<Formula>, Box<Formula>),
}
