//! Shared timing helper for the benches (plain `harness = false` binaries:
//! each prints its figures; run with `cargo bench`).

use std::time::{Duration, Instant};

/// Runs `f` repeatedly for at least `budget`, returns (iterations, seconds per iteration).
#[allow(dead_code)]
pub fn time_per_call<F: FnMut()>(budget: Duration, mut f: F) -> (u64, f64) {
    let start = Instant::now();
    let mut n = 0u64;
    while start.elapsed() < budget || n == 0 {
        f();
        n += 1;
    }
    (n, start.elapsed().as_secs_f64() / n as f64)
}
