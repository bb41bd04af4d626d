#![no_main]
//! Any bytes: `plan::load` must return Ok or Err, never panic.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = swarmcheck::plan::load("fuzz.json", text);
    }
});
