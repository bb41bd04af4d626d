//! Linear temporal logic: the formula tree ([`ast`]), its concrete syntax
//! ([`parse`], [`print`]), rewriting ([`nnf`], [`simplify`]) and its direct
//! semantics on lasso words ([`eval`]). This module knows nothing of plans or
//! automata; the translator in `crate::automata` consumes its output.

pub mod ast;
pub mod eval;
pub mod nnf;
pub mod parse;
pub mod print;
pub mod simplify;
#[cfg(test)]
pub(crate) mod testgen;

/// The LTL pattern lists shipped with the repository (`tests/data`), each
/// formula with the state counts of Spot's `ltl2tgba` and `ltl2tgba -B`.
#[cfg(test)]
pub(crate) mod test_data {
    /// Dwyer et al., Etessami-Holzmann and Somenzi-Bloem, and their negations
    /// (Spot's `genltl --dac --eh --sb`, duplicates removed): 178 formulas.
    pub fn spot_patterns() -> &'static str {
        include_str!("../../tests/data/ltl-patterns-spot.tsv")
    }

    /// Spot's two other pattern families, Holecek et al. and Pelanek, and
    /// their negations (`genltl --hkrss --p`, without the formulas of the
    /// first list): 142 formulas, which no reduction was tuned on.
    pub fn spot_hkrss_p_patterns() -> &'static str {
        include_str!("../../tests/data/ltl-patterns-spot-hkrss-p.tsv")
    }
}

pub use ast::Formula;
pub use eval::holds_on_lasso;
pub use nnf::{is_nnf, nnf};
pub use parse::{parse, parse_in_plan, parse_with_atoms, render_caret, spot_reading, Ambiguous, AtomSpan, ParseError};
pub use print::{quote_atom, to_spin};
pub use simplify::simplify;

use std::collections::BTreeSet;

/// An atom that names a group (docs/plan-format.md, "Group atoms"):
/// `group@region`, or `team.group@region`. It holds when that group is AT
/// a state in the region or MOVING along a transition that starts or ends
/// there; the plan decides whether the names exist.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GroupAtom<'a> {
    pub team: Option<&'a str>,
    pub group: &'a str,
    pub region: &'a str,
}

impl<'a> GroupAtom<'a> {
    /// The parts of an atom's name, when it has the form of a group atom
    /// (every part an identifier); `None` for a region atom or a name with
    /// `@` that is no group atom (the plan reports that).
    pub fn read(name: &'a str) -> Option<GroupAtom<'a>> {
        let (who, region) = name.split_once('@')?;
        let (team, group) = match who.split_once('.') {
            Some((t, g)) => (Some(t), g),
            None => (None, who),
        };
        let ident = |w: &str| {
            let mut cs = w.chars();
            cs.next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_') && cs.all(|c| c.is_ascii_alphanumeric() || c == '_')
        };
        (team.is_none_or(ident) && ident(group) && ident(region)).then_some(GroupAtom { team, group, region })
    }

    /// Whether the atom names group `group` of team `team`.
    pub fn names(&self, team: &str, group: &str) -> bool {
        self.group == group && self.team.is_none_or(|t| t == team)
    }
}

/// The top-level conjuncts of `f` as written: nested `&` flattened left to
/// right, nothing else rewritten. A formula without a top-level `&` is its
/// own single conjunct.
pub fn conjuncts(f: &Formula) -> Vec<Formula> {
    let mut out = Vec::new();
    let mut stack = vec![f];
    while let Some(g) = stack.pop() {
        match g {
            Formula::And(a, b) => {
                stack.push(b);
                stack.push(a);
            }
            other => out.push(other.clone()),
        }
    }
    out
}

/// The direct subformulas of `f`.
fn children(f: &Formula) -> Vec<&Formula> {
    use Formula::*;
    match f {
        True | False | Atom(_) => vec![],
        Not(a) | Next(a) | Finally(a) | Globally(a) => vec![a],
        And(a, b) | Or(a, b) | Implies(a, b) | Equiv(a, b) | Until(a, b) | Release(a, b) | WeakUntil(a, b) | StrongRelease(a, b) => {
            vec![a, b]
        }
    }
}

/// Whether `f` contains the next-time operator `X` anywhere.
pub fn uses_next(f: &Formula) -> bool {
    let mut stack = vec![f];
    while let Some(g) = stack.pop() {
        if matches!(g, Formula::Next(_)) {
            return true;
        }
        stack.extend(children(g));
    }
    false
}

/// The names of all atoms occurring in `f`.
pub fn atoms(f: &Formula) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut stack = vec![f];
    while let Some(g) = stack.pop() {
        if let Formula::Atom(name) = g {
            out.insert(name.clone());
        }
        stack.extend(children(g));
    }
    out
}

/// `!f`, as a plain wrapper (no rewriting).
pub fn negate(f: &Formula) -> Formula {
    Formula::Not(Box::new(f.clone()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conjuncts_flatten_only_top_level_and() {
        let f = parse("(a & b) & (c | d) & G (e & f)").unwrap();
        let got: Vec<Formula> = conjuncts(&f);
        let want: Vec<Formula> = ["a", "b", "c | d", "G (e & f)"].iter().map(|s| parse(s).unwrap()).collect();
        assert_eq!(got, want);
        assert_eq!(conjuncts(&parse("a | b").unwrap()).len(), 1);
        assert_eq!(conjuncts(&parse("a & (b & c)").unwrap()).len(), 3);
    }

    #[test]
    fn group_atoms_read_as_one_atom() {
        let f = parse("G !(dA@wardA & hospital.dB@wardA) & F 'dA@B'").unwrap();
        let names: Vec<String> = atoms(&f).into_iter().collect();
        assert_eq!(names, vec!["dA@B", "dA@wardA", "hospital.dB@wardA"]);
        let a = GroupAtom::read("hospital.dB@wardA").unwrap();
        assert_eq!((a.team, a.group, a.region), (Some("hospital"), "dB", "wardA"));
        assert!(a.names("hospital", "dB") && !a.names("other", "dB") && !a.names("hospital", "dA"));
        assert!(GroupAtom::read("dA@wardA").unwrap().names("any", "dA"));
        // A group part glued to an operator letter is not split.
        assert_eq!(parse("GdA@B").unwrap(), Formula::Atom("GdA@B".into()));
        assert_eq!(parse("G dA@B").unwrap(), Formula::Globally(Box::new(Formula::Atom("dA@B".into()))));
        for bad in ["A", "a@", "@b", "a@b@c", "a.b.c@d", "1a@b", "a@b c"] {
            assert_eq!(GroupAtom::read(bad), None, "{bad}");
        }
        for bad in ["dA@", "dA @wardA", "dA@ wardA", "t.dA@(B)"] {
            let e = parse(bad).unwrap_err();
            assert!(e.message.contains('@') && e.hint.as_deref().unwrap_or("").contains("group@region"), "{bad}: {e:?}");
        }
        // Printed quoted, so that Spot reads it as one atom, and read back alike.
        assert_eq!(f.to_string(), "G !('dA@wardA' & 'hospital.dB@wardA') & F 'dA@B'");
        assert_eq!(parse(&f.to_string()).unwrap(), f);
    }

    #[test]
    fn atoms_and_next() {
        let f = parse("G (a -> X b) & 'F' U c").unwrap();
        assert!(uses_next(&f));
        assert!(!uses_next(&parse("G F a").unwrap()));
        let names: Vec<String> = atoms(&f).into_iter().collect();
        assert_eq!(names, vec!["F", "a", "b", "c"]);
        assert_eq!(negate(&Formula::True), Formula::Not(Box::new(Formula::True)));
    }
}
