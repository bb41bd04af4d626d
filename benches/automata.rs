//! Automaton sizes against Spot: for every pattern formula (Dwyer et al.,
//! Etessami-Holzmann, Somenzi-Bloem: tests/data/ltl-patterns-spot.tsv;
//! Holecek et al. and Pelanek: tests/data/ltl-patterns-spot-hkrss-p.tsv)
//! and the reference's formulas and their negations, the states of our TGBA
//! beside Spot's `ltl2tgba`; and the translation time.

use std::time::Instant;

mod common;

/// Our states beside Spot's on one pattern list, the formulas where ours
/// are more, and the translation time.
fn pattern_list(path: &str) {
    let (mut ours, mut spot, mut worse, mut better, mut n) = (0usize, 0usize, 0, 0, 0);
    let mut larger = Vec::new();
    let mut slowest: Option<(f64, String)> = None;
    let t0 = Instant::now();
    for (f, s) in common::pattern_rows(path) {
        let formula = swarmcheck::ltl::parse(&f).expect("pattern parses");
        let t = Instant::now();
        let a = swarmcheck::automata::translate_and_reduce(&formula).expect("translates");
        let took = t.elapsed().as_secs_f64();
        if slowest.as_ref().is_none_or(|(s, _)| took > *s) {
            slowest = Some((took, f.to_string()));
        }
        ours += a.num_states();
        spot += s;
        n += 1;
        match a.num_states().cmp(&s) {
            std::cmp::Ordering::Greater => {
                worse += 1;
                larger.push(format!("{:>3} vs Spot {s:>3}  {f}", a.num_states()));
            }
            std::cmp::Ordering::Less => better += 1,
            _ => {}
        }
    }
    let secs = t0.elapsed().as_secs_f64();
    println!("== automata: {n} pattern formulas of {path}");
    println!("total states: ours {ours}, Spot ltl2tgba {spot}, ratio {:.3} (target: no more than Spot)", ours as f64 / spot as f64);
    println!("ours larger on {worse}, smaller on {better}; translation of all {n}: {:.1} ms", secs * 1e3);
    if let Some((secs, f)) = &slowest {
        println!("slowest translation: {:.1} ms, {f}", secs * 1e3);
    }
    for row in &larger {
        println!("  larger: {row}");
    }
}

fn main() {
    pattern_list("tests/data/ltl-patterns-spot.tsv");
    pattern_list("tests/data/ltl-patterns-spot-hkrss-p.tsv");
    println!("== the reference's formulas (and negations)");
    for f in [
        "G F (A & B & !C & !D) & G !(C & (A | B))",
        "G F ('D' & 'E' & 'F' & !A & !B & !C & !'G')",
        "G F (A & B & !C & !'D' & !'E' & !'F' & !'G')",
        "G !((A | B) & ('D' | 'E' | 'F'))",
        "G F C",
        "G !(E & D)",
        "G !(('G' | H | I) & (A | B))",
        "G F (C & 'D')",
    ] {
        let p = swarmcheck::ltl::parse(f).expect("parses");
        let a = swarmcheck::automata::ltl_to_tgba(&p).expect("translates");
        let na = swarmcheck::automata::ltl_to_tgba(&swarmcheck::ltl::negate(&p)).expect("translates");
        println!("{f:<50} states {:>2}, negation {:>2}", a.num_states(), na.num_states());
    }
}
