#![no_main]
//! Any UTF-8 text as an LTL formula. On success: negate, print, re-parse the
//! printed text (must succeed), and translate small formulas to a TGBA. On
//! error: render the caret line. Nothing may panic.
use libfuzzer_sys::fuzz_target;
use swarmcheck::ltl::Formula;

/// Temporal operators in the tree (the translation is exponential in them).
fn temporal_ops(f: &Formula) -> usize {
    use Formula::*;
    match f {
        True | False | Atom(_) => 0,
        Not(a) => temporal_ops(a),
        Next(a) | Finally(a) | Globally(a) => 1 + temporal_ops(a),
        And(a, b) | Or(a, b) | Implies(a, b) | Equiv(a, b) => temporal_ops(a) + temporal_ops(b),
        Until(a, b) | Release(a, b) | WeakUntil(a, b) | StrongRelease(a, b) => 1 + temporal_ops(a) + temporal_ops(b),
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match swarmcheck::ltl::parse(text) {
        Ok(f) => {
            let n = swarmcheck::ltl::negate(&f);
            let printed = f.to_string();
            let reparsed = swarmcheck::ltl::parse(&printed);
            assert!(reparsed.is_ok(), "printed formula {printed:?} (from {text:?}) does not parse: {:?}", reparsed.err());
            let _ = n.to_string();
            if text.len() <= 40 && temporal_ops(&f) < 8 {
                let _ = swarmcheck::automata::ltl_to_tgba(&f);
            }
        }
        Err(e) => {
            let _ = swarmcheck::ltl::render_caret(text, e.start, e.end);
        }
    }
});
