//! Spot's printed syntax reads here as it does in Spot: every formula of the
//! LTL pattern list (tests/data/ltl-patterns-spot.tsv, fully parenthesized),
//! printed the way Spot prints formulas (unary operators glued to what they
//! apply to: `G!p0`, `GFp0`, `Fp1 -> (!p0 U p1)`, `1` and `0` for the
//! constants), parses to the same formula as its parenthesized form, so the
//! automata are the same.

use swarmcheck::ltl::{parse, Formula};

/// Spot's style: `!`, `X`, `F`, `G` written directly before an atom, a
/// constant or another unary operator, and before a parenthesis around a
/// binary subformula; binary operators spaced, their binary operands
/// parenthesized.
fn spot_style(f: &Formula) -> String {
    use Formula::*;
    let operand = |g: &Formula| match g {
        And(..) | Or(..) | Implies(..) | Equiv(..) | Until(..) | Release(..) | WeakUntil(..) | StrongRelease(..) => {
            format!("({})", spot_style(g))
        }
        _ => spot_style(g),
    };
    match f {
        True => "1".into(),
        False => "0".into(),
        Atom(a) => a.clone(),
        Not(a) => format!("!{}", operand(a)),
        Next(a) => format!("X{}", operand(a)),
        Finally(a) => format!("F{}", operand(a)),
        Globally(a) => format!("G{}", operand(a)),
        And(a, b) => format!("{} & {}", operand(a), operand(b)),
        Or(a, b) => format!("{} | {}", operand(a), operand(b)),
        Implies(a, b) => format!("{} -> {}", operand(a), operand(b)),
        Equiv(a, b) => format!("{} <-> {}", operand(a), operand(b)),
        Until(a, b) => format!("{} U {}", operand(a), operand(b)),
        Release(a, b) => format!("{} R {}", operand(a), operand(b)),
        WeakUntil(a, b) => format!("{} W {}", operand(a), operand(b)),
        StrongRelease(a, b) => format!("{} M {}", operand(a), operand(b)),
    }
}

fn patterns() -> Vec<String> {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/ltl-patterns-spot.tsv")).unwrap();
    text.lines().skip(1).filter_map(|l| l.split('\t').next()).filter(|f| !f.is_empty()).map(str::to_string).collect()
}

#[test]
fn every_pattern_as_spot_prints_it_gives_the_automaton_of_its_parenthesized_form() {
    let list = patterns();
    assert!(list.len() >= 170, "the pattern list has {} formulas", list.len());
    let mut glued = 0;
    for text in &list {
        let f = parse(text).unwrap_or_else(|e| panic!("{text}: {e}"));
        let spot = spot_style(&f);
        let g = parse(&spot).unwrap_or_else(|e| panic!("{spot} (Spot's form of {text}): {e}"));
        assert_eq!(g, f, "{spot} reads otherwise than {text}");
        let (a, b) = (swarmcheck::automata::ltl_to_tgba(&f).unwrap(), swarmcheck::automata::ltl_to_tgba(&g).unwrap());
        assert_eq!(swarmcheck::automata::to_hoa(&a, text), swarmcheck::automata::to_hoa(&b, text), "{spot}");
        glued += ["Fp", "Gp", "Xp", "GF", "FG", "G!", "F!", "X!", "XF", "XG"].iter().any(|w| spot.contains(w)) as usize;
    }
    // The test is about glued operators: most patterns have some.
    assert!(glued * 2 > list.len(), "only {glued} of {} Spot forms glue an operator to its operand", list.len());
}

#[test]
fn spot_examples_read_as_in_spot() {
    let same = |a: &str, b: &str| assert_eq!(parse(a).unwrap(), parse(b).unwrap(), "{a} vs {b}");
    same("G(p0 -> Fp1)", "G (p0 -> F p1)");
    same("GFa", "G F a");
    same("XFoo", "X F oo");
    same("F_a", "F _a");
    same("Ftrue", "F true");
    same("G!a", "G !a");
    // A digit after the letter: an atom, as in Spot.
    assert_eq!(parse("F1").unwrap(), Formula::Atom("F1".into()));
    // Binary letters are not split off a word.
    assert_eq!(parse("aUb").unwrap(), Formula::Atom("aUb".into()));
    assert_eq!(parse("Until").unwrap(), Formula::Atom("Until".into()));
}
