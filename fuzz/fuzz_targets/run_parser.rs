#![no_main]
//! Any UTF-8 text as a run: `parse_run` must return Ok or Err, never panic,
//! and error offsets must lie within the text.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let len = text.chars().count();
    match swarmcheck::plan::run::parse_run(text) {
        Ok(run) => {
            assert!(!run.cycle.is_empty(), "a parsed run has a non-empty loop");
            for s in run.prefix.iter().chain(&run.cycle) {
                assert!(s.start <= s.end && s.end <= len, "state offsets {}..{} outside 0..{len}", s.start, s.end);
            }
        }
        Err(e) => {
            assert!(e.start <= e.end && e.end <= len + 1, "error offsets {}..{} outside 0..{len}", e.start, e.end);
        }
    }
});
