//! Printing formulas: [`std::fmt::Display`] in the Spot-style syntax that
//! [`crate::ltl::parse`] reads back to the same tree, and [`to_spin`] for
//! SPIN's `ltl` syntax.
//!
//! Edge: text out only; the printer never rewrites the tree (SPIN's lack of
//! `W` and `M` is met by their textbook expansions, see [`to_spin`]).
//!
//! Display uses minimal parentheses by the parser's precedence (loosest
//! first: `<->`, `->`, `|`, `&`, `U R W M`, unary), keeping the left-nesting of
//! `&`/`|` and the right-nesting of the others without parentheses. Unary
//! temporal operators are followed by a space (`G F a`), `!` is not (`!a`).
//! An atom is quoted with single quotes when it is an operator letter,
//! `true`/`false`, a word the parser (as Spot) splits into operators (`GF`,
//! `Garage`: `X`, `F` or `G` followed by a letter or `_`),
//! or not an identifier; with double quotes if it contains a single quote. A
//! name containing both quote characters cannot be written in the syntax.

use std::fmt;

use crate::ltl::Formula;

/// Binding strength of the formula's top operator (higher binds tighter).
fn precedence(f: &Formula) -> u8 {
    use Formula::*;
    match f {
        Equiv(..) => 1,
        Implies(..) => 2,
        Or(..) => 3,
        And(..) => 4,
        Until(..) | Release(..) | WeakUntil(..) | StrongRelease(..) => 5,
        Not(_) | Next(_) | Finally(_) | Globally(_) => 6,
        True | False | Atom(_) => 7,
    }
}

/// Whether `name` can be written bare and parse back as this atom.
fn is_bare_atom(name: &str) -> bool {
    let mut chars = name.chars();
    let Some(first) = chars.next() else {
        return false;
    };
    if !(first.is_ascii_alphabetic() || first == '_') {
        return false;
    }
    if !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return false;
    }
    if name == "true" || name == "false" {
        return false;
    }
    if name.chars().count() == 1 && matches!(first, 'U' | 'R' | 'V' | 'W' | 'M') {
        return false;
    }
    !(name.chars().all(|c| matches!(c, 'X' | 'F' | 'G')) || crate::ltl::parse::spot_splits(name))
}

/// The atom as it must be written in the Spot-style syntax.
pub fn quote_atom(name: &str) -> String {
    if is_bare_atom(name) {
        name.to_string()
    } else if name.contains('\'') {
        format!("\"{name}\"")
    } else {
        format!("'{name}'")
    }
}

fn write_operand(f: &mut fmt::Formatter<'_>, sub: &Formula, parenthesise: bool) -> fmt::Result {
    if parenthesise {
        write!(f, "({sub})")
    } else {
        write!(f, "{sub}")
    }
}

impl fmt::Display for Formula {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use Formula::*;
        let p = precedence(self);
        match self {
            True => write!(f, "true"),
            False => write!(f, "false"),
            Atom(name) => write!(f, "{}", quote_atom(name)),
            Not(a) | Next(a) | Finally(a) | Globally(a) => {
                let op = match self {
                    Not(_) => "!",
                    Next(_) => "X ",
                    Finally(_) => "F ",
                    _ => "G ",
                };
                write!(f, "{op}")?;
                write_operand(f, a, precedence(a) < p)
            }
            And(a, b) | Or(a, b) | Implies(a, b) | Equiv(a, b) | Until(a, b) | Release(a, b) | WeakUntil(a, b) | StrongRelease(a, b) => {
                let (op, left_assoc) = match self {
                    And(..) => ("&", true),
                    Or(..) => ("|", true),
                    Implies(..) => ("->", false),
                    Equiv(..) => ("<->", false),
                    Until(..) => ("U", false),
                    Release(..) => ("R", false),
                    WeakUntil(..) => ("W", false),
                    _ => ("M", false),
                };
                let (pl, pr) = (precedence(a), precedence(b));
                let (paren_l, paren_r) = if left_assoc { (pl < p, pr <= p) } else { (pl <= p, pr < p) };
                write_operand(f, a, paren_l)?;
                write!(f, " {op} ")?;
                write_operand(f, b, paren_r)
            }
        }
    }
}

/// `f` in SPIN's LTL syntax, fully parenthesised, with each atom written as
/// `atom(name)` (SPIN needs atoms to be lower-case names or macros, so the
/// caller decides). `None` when `f` uses `X`, which SPIN rejects for
/// stutter-invariance reasons. `a W b` is written as `b V (a || b)` and
/// `a M b` as `b U (a && b)`.
pub fn to_spin(f: &Formula, atom: &dyn Fn(&str) -> String) -> Option<String> {
    use Formula::*;
    Some(match f {
        True => "true".to_string(),
        False => "false".to_string(),
        Atom(name) => atom(name),
        Not(a) => format!("(! {})", to_spin(a, atom)?),
        Next(_) => return None,
        Finally(a) => format!("(<> {})", to_spin(a, atom)?),
        Globally(a) => format!("([] {})", to_spin(a, atom)?),
        And(a, b) => format!("({} && {})", to_spin(a, atom)?, to_spin(b, atom)?),
        Or(a, b) => format!("({} || {})", to_spin(a, atom)?, to_spin(b, atom)?),
        Implies(a, b) => format!("({} -> {})", to_spin(a, atom)?, to_spin(b, atom)?),
        Equiv(a, b) => format!("({} <-> {})", to_spin(a, atom)?, to_spin(b, atom)?),
        Until(a, b) => format!("({} U {})", to_spin(a, atom)?, to_spin(b, atom)?),
        Release(a, b) => format!("({} V {})", to_spin(a, atom)?, to_spin(b, atom)?),
        WeakUntil(a, b) => {
            let (sa, sb) = (to_spin(a, atom)?, to_spin(b, atom)?);
            format!("({sb} V ({sa} || {sb}))")
        }
        StrongRelease(a, b) => {
            let (sa, sb) = (to_spin(a, atom)?, to_spin(b, atom)?);
            format!("({sb} U ({sa} && {sb}))")
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltl::parse;
    use crate::ltl::testgen::formula_strategy;

    fn shows(text: &str, want: &str) {
        let f = parse(text).unwrap();
        assert_eq!(f.to_string(), want, "printing {text}");
        assert_eq!(parse(want).unwrap(), f);
    }

    #[test]
    fn minimal_parentheses() {
        shows("G F ('D' & 'E' & 'F')", "G F (D & E & 'F')");
        shows("G !((A | B) & (D | E | 'F'))", "G !((A | B) & (D | E | 'F'))");
        shows("(a & b) & c", "a & b & c");
        shows("a & (b & c)", "a & (b & c)");
        shows("(a -> b) -> c", "(a -> b) -> c");
        shows("a -> (b -> c)", "a -> b -> c");
        shows("(a U b) U c", "(a U b) U c");
        shows("a U (b W c)", "a U b W c");
        shows("(!a) U (X b)", "!a U X b");
        shows("!(a U b)", "!(a U b)");
        shows("(F(p0)) -> ((!(p1)) U (p0))", "F p0 -> !p1 U p0");
        shows("a | b & c", "a | b & c");
        shows("(a | b) & c", "(a | b) & c");
        shows("1 | 0", "true | false");
        shows("a <-> b <-> c", "a <-> b <-> c");
        shows("a M b R c", "a M b R c");
        shows("!!a", "!!a");
    }

    #[test]
    fn atoms_are_quoted_when_needed() {
        let show = |name: &str| Formula::Atom(name.to_string()).to_string();
        assert_eq!(show("F"), "'F'");
        assert_eq!(show("V"), "'V'");
        assert_eq!(show("GF"), "'GF'");
        assert_eq!(show("true"), "'true'");
        assert_eq!(show("a b"), "'a b'");
        assert_eq!(show("it's"), "\"it's\"");
        assert_eq!(show("9lives"), "'9lives'");
        assert_eq!(show("Fa"), "'Fa'");
        assert_eq!(show("Garage"), "'Garage'");
        assert_eq!(show("F1"), "F1");
        assert_eq!(show("room_1"), "room_1");
    }

    #[test]
    fn spin_syntax() {
        let up = |s: &str| s.to_lowercase();
        let f = parse("G F ('D' & E) -> !a U (b W c) | (a M b)").unwrap();
        assert_eq!(to_spin(&f, &up).unwrap(), "(([] (<> (d && e))) -> (((! a) U (c V (b || c))) || (b U (a && b))))");
        assert_eq!(to_spin(&parse("a R b <-> true").unwrap(), &up).unwrap(), "((a V b) <-> true)");
        assert_eq!(to_spin(&parse("G (a -> X b)").unwrap(), &up), None);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]
        #[test]
        fn print_parse_round_trip(f in formula_strategy()) {
            let text = f.to_string();
            let back = parse(&text);
            proptest::prop_assert_eq!(back, Ok(f), "{}", text);
        }
    }
}
