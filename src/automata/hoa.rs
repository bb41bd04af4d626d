//! Printing a TGBA in the Hanoi Omega-Automata format, version 1
//! (Babiak et al., "The Hanoi Omega-Automata Format", CAV 2015;
//! <https://adl.github.io/hoaf/>), with explicit cube labels and
//! transition-based generalized Buchi acceptance. Output only; the text is a
//! pure function of the automaton.

use crate::automata::tgba::{Cube, Tgba};
use std::fmt::Write;

fn quote(s: &str) -> String {
    let mut out = String::from("\"");
    for ch in s.chars() {
        if ch == '"' || ch == '\\' {
            out.push('\\');
        }
        out.push(ch);
    }
    out.push('"');
    out
}

/// `t` or a conjunction of literals over AP indices, e.g. `0&!1`.
pub fn label_text(c: &Cube, num_aps: usize) -> String {
    let mut lits = Vec::new();
    for i in 0..num_aps.min(64) {
        if c.pos & (1 << i) != 0 {
            lits.push(format!("{i}"));
        } else if c.neg & (1 << i) != 0 {
            lits.push(format!("!{i}"));
        }
    }
    if lits.is_empty() {
        "t".to_string()
    } else {
        lits.join("&")
    }
}

/// The automaton in HOA v1.
pub fn to_hoa(a: &Tgba, name: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "HOA: v1");
    let _ = writeln!(s, "name: {}", quote(name));
    let _ = writeln!(s, "States: {}", a.num_states());
    let _ = writeln!(s, "Start: {}", a.initial);
    let aps: Vec<String> = a.aps.iter().map(|p| quote(p)).collect();
    if aps.is_empty() {
        let _ = writeln!(s, "AP: 0");
    } else {
        let _ = writeln!(s, "AP: {} {}", aps.len(), aps.join(" "));
    }
    let _ = writeln!(s, "acc-name: generalized-Buchi {}", a.num_acc);
    if a.num_acc == 0 {
        let _ = writeln!(s, "Acceptance: 0 t");
    } else {
        let conj: Vec<String> = (0..a.num_acc).map(|k| format!("Inf({k})")).collect();
        let _ = writeln!(s, "Acceptance: {} {}", a.num_acc, conj.join("&"));
    }
    let _ = writeln!(s, "properties: trans-labels explicit-labels trans-acc");
    let _ = writeln!(s, "--BODY--");
    for (q, es) in a.edges.iter().enumerate() {
        let _ = writeln!(s, "State: {q}");
        for e in es {
            let _ = write!(s, "[{}] {}", label_text(&e.label, a.aps.len()), e.dst);
            if e.acc != 0 {
                let sets: Vec<String> = (0..64).filter(|k| e.acc & (1u64 << k) != 0).map(|k| k.to_string()).collect();
                let _ = write!(s, " {{{}}}", sets.join(" "));
            }
            s.push('\n');
        }
    }
    let _ = writeln!(s, "--END--");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::automata::tgba::Edge;

    #[test]
    fn prints_gfa() {
        let a = Tgba {
            aps: vec!["a".into(), "b".into()],
            initial: 0,
            num_acc: 1,
            edges: vec![vec![Edge { dst: 0, label: Cube { pos: 1, neg: 2 }, acc: 1 }, Edge { dst: 0, label: Cube::TRUE, acc: 0 }]],
        };
        let expected = "HOA: v1\nname: \"GFa\"\nStates: 1\nStart: 0\nAP: 2 \"a\" \"b\"\n\
acc-name: generalized-Buchi 1\nAcceptance: 1 Inf(0)\n\
properties: trans-labels explicit-labels trans-acc\n--BODY--\nState: 0\n\
[0&!1] 0 {0}\n[t] 0\n--END--\n";
        assert_eq!(to_hoa(&a, "GFa"), expected);
    }

    #[test]
    fn prints_no_acceptance_as_t() {
        let a = Tgba { aps: vec![], initial: 0, num_acc: 0, edges: vec![vec![]] };
        let h = to_hoa(&a, "x\"y");
        assert!(h.contains("name: \"x\\\"y\"\n"));
        assert!(h.contains("AP: 0\n"));
        assert!(h.contains("Acceptance: 0 t\n"));
        assert!(h.contains("acc-name: generalized-Buchi 0\n"));
    }
}
