//! Shared timing helper for the benches (plain `harness = false` binaries:
//! each prints its figures; run with `cargo bench`).

use std::time::{Duration, Instant};

/// The formulas of a pattern list of tests/data, each with Spot's
/// `ltl2tgba` state count (its second column).
#[allow(dead_code)]
pub fn pattern_rows(path: &str) -> Vec<(String, usize)> {
    let tsv = std::fs::read_to_string(path).expect("a pattern list of tests/data");
    tsv.lines()
        .skip(1)
        .filter_map(|row| {
            let cols: Vec<&str> = row.split('\t').collect();
            Some((cols.first()?.to_string(), cols.get(1)?.parse::<usize>().ok()?))
        })
        .collect()
}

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

/// `symmetric`: every group runs the same loop from the same start (interchangeable groups);
/// one extra region `Rx` that no group visits, for an invariant that holds (`G !Rx`).
#[allow(dead_code)]
pub fn generated_with(groups: usize, len: usize, symmetric: bool, formula: &str) -> swarmcheck::plan::Plan {
    let w = 1.0;
    let mut regions: Vec<String> = (0..len)
        .map(|r| format!(r#""R{r}": {{ "polygon": [[{a},0],[{b},0],[{b},1],[{a},1]] }}"#, a = r as f64 * w, b = (r + 1) as f64 * w))
        .collect();
    regions.push(format!(r#""Rx": {{ "polygon": [[{a},0],[{b},0],[{b},1],[{a},1]] }}"#, a = len as f64 * w, b = (len + 1) as f64 * w));
    let gs: Vec<String> = (0..groups)
        .map(|g| {
            let offset = if symmetric { 0 } else { g };
            let run: Vec<String> = (0..len).map(|i| format!("R{}", (offset + i) % len)).collect();
            format!(r#"{{ "name": "G{g}", "robots": 1, "run": "{}" }}"#, run.join(" "))
        })
        .collect();
    let text = format!(
        r#"{{ "swarmcheck": 1, "name": "generated",
  "workspace": {{ "boundary": [[0,0],[{x},0],[{x},1],[0,1]], "regions": {{ {} }} }},
  "robots": {{ "safety_distance": 0.1, "max_speed": 0.2, "gamma": 10 }},
  "controller": {{ "mode": "decentralized", "dt": 0.05, "nominal_gain": 1 }},
  "teams": [{{ "name": "t", "spec": {{ "swarm": "{formula}" }}, "groups": [{}] }}] }}"#,
        regions.join(", "),
        gs.join(", "),
        x = (len + 1) as f64 * w
    );
    swarmcheck::plan::load("generated.json", &text).expect("generated plan is valid")
}

/// The closed-loop bench plan: two square regions side by side, `robots`
/// robots in groups of about 10 shuttling between them (synchronizing in
/// B), D_s 0.1 m, alpha 0.2 m/s, dt 0.05 s, in `mode`.
#[allow(dead_code)]
pub fn shuttle_plan(robots: usize, mode: &str) -> swarmcheck::plan::Plan {
    let groups = robots.div_ceil(10).max(1);
    let per = robots / groups;
    let side = ((robots as f64) * 0.09).sqrt().max(1.0);
    let gs: Vec<String> = (0..groups)
        .map(|g| {
            let n = if g + 1 == groups { robots - per * (groups - 1) } else { per };
            format!(r#"{{ "name": "g{g}", "robots": {n}, "run": "A B*" }}"#)
        })
        .collect();
    let text = format!(
        r#"{{ "swarmcheck": 1, "name": "bench{robots}",
  "workspace": {{ "boundary": [[0,0],[{w},0],[{w},{side}],[0,{side}]],
    "regions": {{ "A": {{ "polygon": [[0,0],[{side},0],[{side},{side}],[0,{side}]] }},
                  "B": {{ "polygon": [[{side},0],[{w},0],[{w},{side}],[{side},{side}]] }} }} }},
  "robots": {{ "safety_distance": 0.1, "max_speed": 0.2, "gamma": 50.0 }},
  "controller": {{ "mode": "{mode}", "dt": 0.05, "nominal_gain": 1.0 }},
  "teams": [{{ "name": "t", "spec": {{ "swarm": "G F B" }}, "groups": [{}] }}] }}"#,
        gs.join(","),
        w = 2.0 * side,
    );
    swarmcheck::plan::load("bench.json", &text).expect("a valid bench plan")
}

/// Robot-steps per second of the closed-loop run 0 of `world` (seed 1),
/// each run given `limit` seconds: the run repeated (the same work each
/// time) until `total` seconds have gone or, at the least, once; the rates
/// of the fastest run and of the median one, the number of runs and the
/// last run. A 12-robot run lasts a twentieth of a second, so that one
/// run's rate is mostly the machine's noise of the moment (0.48M to 0.93M
/// back to back on the project's machine); the fastest of many is the
/// code's rate.
#[allow(dead_code)] // Not every bench that includes this module uses it.
pub fn closed_loop_rate(
    world: &swarmcheck::simulation::World,
    robots: usize,
    limit: f64,
    total: f64,
) -> (f64, f64, usize, swarmcheck::simulation::RunResult) {
    let start = Instant::now();
    let mut rates = Vec::new();
    loop {
        let budget = swarmcheck::limits::Budget::new(usize::MAX, usize::MAX, Some(Duration::from_secs_f64(limit)));
        let t0 = Instant::now();
        // On a thread of the rayon pool, as `verify` and `simulate` run
        // their runs: the run's robots are spread from there, where a run
        // on the main thread would hand each period's work to the pool
        // and wait for it (a wake-up per parallel step, which made 100
        // robots on two threads slower than on one).
        let r = rayon::join(|| swarmcheck::simulation::simulate_run(world, 1, 0, &budget), || ()).0;
        rates.push((r.steps * robots) as f64 / t0.elapsed().as_secs_f64());
        if start.elapsed().as_secs_f64() >= total {
            rates.sort_by(f64::total_cmp);
            return (rates[rates.len() - 1], rates[rates.len() / 2], rates.len(), r);
        }
    }
}
