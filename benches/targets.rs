//! Where the tool stands against its performance targets: one line per
//! figure, with the target and the anchors beside it (the first measured
//! figure, the figure before the last round of work, Spot's or SPIN's).
//! Commands are timed as a user runs them: the release binary, end to end,
//! one process per command, each run three times (the fastest and the
//! median are shown). The anchors are constants below, measured on the
//! project's 2-core machine; the new figure is measured now.

mod common;

use std::process::Command;
use std::time::{Duration, Instant};

use swarmcheck::simulation::World;

/// Runs the release binary with `args` (a fresh output folder) and returns
/// the wall time and exit code.
fn timed(args: &[&str]) -> (f64, i32) {
    let out = std::env::temp_dir().join(format!("swarmcheck-targets-{}", std::process::id()));
    let t0 = Instant::now();
    let status =
        Command::new(env!("CARGO_BIN_EXE_swarmcheck")).args(args).arg("--out").arg(&out).output().expect("the swarmcheck binary runs");
    let secs = t0.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&out);
    (secs, status.status.code().unwrap_or(-1))
}

/// Runs the command `RUNS` times: the fastest and the median wall time (a
/// busy machine only adds time, so the fastest is the least disturbed) and
/// the exit code.
fn timed_runs(args: &[&str]) -> (f64, f64, i32) {
    let mut times = Vec::with_capacity(RUNS);
    let mut code = 0;
    for _ in 0..RUNS {
        let (secs, c) = timed(args);
        times.push(secs);
        code = c;
    }
    times.sort_by(f64::total_cmp);
    (times[0], times[RUNS / 2], code)
}

/// How many times each end-to-end command is run.
const RUNS: usize = 3;

fn shown_runs(best: f64, median: f64) -> String {
    format!("{best:.1} s (median {median:.1} s)")
}

fn line(what: &str, now: &str, target: &str, anchors: &str) {
    println!("{what:<58} {now:>22}   target {target:<20} {anchors}");
}

fn specs() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir("specs")
        .expect("specs/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .map(|p| p.display().to_string())
        .collect();
    v.sort();
    v
}

fn barrier_samples() {
    let (best, median, _) = timed_runs(&["verify", "specs/paper-example-1.json", "--only", "barrier", "--samples", "1000000"]);
    line("verify paper-example-1 --only barrier --samples 1000000", &shown_runs(best, median), "<= 8 s", "first 28.4 s, before 6.8 s");
}

fn full_verify() {
    for spec in specs() {
        let (best, median, code) = timed_runs(&["verify", &spec]);
        let before = match spec.trim_start_matches("specs/").trim_end_matches(".json") {
            "paper-example-1" => ", before 2.4 s",
            "paper-example-1-repaired" => ", before 2.3 s",
            "paper-example-2-1" => ", before 2.6 s",
            "paper-example-2" => ", before 1.5 s",
            "paper-example-2-repaired" => ", before 1.2 s",
            "paper-example-3" => ", before 3.0 s",
            _ => ", before 0.4 s",
        };
        line(
            &format!("verify {spec} (exit {code})"),
            &shown_runs(best, median),
            "<= 4 s",
            &format!("first 3.4 to 16.3 s per plan{before}"),
        );
    }
}

fn closed_loop() {
    let anchors =
        [(12, ">= 1M", "first 609k, before 700k"), (100, "-", "first 179k, before 314k"), (1000, ">= 500k", "first 50k, before 242k")];
    for (robots, target, anchor) in anchors {
        let world = World::new(&common::shuttle_plan(robots, "decentralized"));
        // A 1000-robot run is cut at its 20 s; the smaller ones are repeated for 3 s.
        let (limit, total) = if robots >= 1000 { (20.0, 0.0) } else { (5.0, 3.0) };
        let rate = || common::closed_loop_rate(&world, robots, limit, total);
        let shown = |(best, median, runs, _): (f64, f64, usize, swarmcheck::simulation::RunResult)| {
            if runs > 1 {
                format!("{:.0}k robot-steps/s (median {:.0}k, {runs} runs)", best / 1e3, median / 1e3)
            } else {
                format!("{:.0}k robot-steps/s", best / 1e3)
            }
        };
        line(
            &format!("closed loop, decentralized, {robots} robots, fastest run (robots over the threads from 64)"),
            &shown(rate()),
            target,
            anchor,
        );
        // Below 64 robots a run is on one thread anyway.
        if robots >= 64 {
            let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("a one-thread pool");
            line(&format!("same, {robots} robots, on one thread"), &shown(one.install(rate)), "-", "");
        }
    }
}

/// Our automata's total states and Spot's on a pattern list of
/// tests/data, and the number of formulas.
fn pattern_states(path: &str) -> (usize, usize, usize) {
    let rows = common::pattern_rows(path);
    let ours: usize = rows
        .iter()
        .map(|(f, _)| {
            let formula = swarmcheck::ltl::parse(f).expect("pattern parses");
            swarmcheck::automata::translate_and_reduce(&formula).expect("translates").num_states()
        })
        .sum();
    (ours, rows.iter().map(|(_, s)| s).sum(), rows.len())
}

fn automata() {
    let (ours, spot, n) = pattern_states("tests/data/ltl-patterns-spot.tsv");
    line(
        &format!("LTL to automaton, {n} pattern translations, total states"),
        &ours.to_string(),
        &format!("<= {spot} (Spot)"),
        "first 709, before 655",
    );
    line("same, 166 held-out translations", "not in the repository", "<= 752 (Spot)", "first 780");
    // Spot's other two pattern families stand in for the held-out list.
    let (ours, spot, n) = pattern_states("tests/data/ltl-patterns-spot-hkrss-p.tsv");
    line(&format!("same, {n} hkrss and p patterns (never tuned on)"), &ours.to_string(), &format!("<= {spot} (Spot)"), "");
}

fn heterogeneous() {
    for groups in [12, 16, 20] {
        let plan = common::generated_with(groups, 6, false, "G F R0");
        let opts = swarmcheck::verify::Options {
            families: vec![swarmcheck::cert::model::Family::Temporal],
            timeout: Some(Duration::from_secs(10)),
            ..Default::default()
        };
        let t0 = Instant::now();
        let v = swarmcheck::verify::verify(&plan, "0", &opts);
        let secs = t0.elapsed().as_secs_f64();
        let o = &v.certificate.obligations[0];
        let states = o.method.states.unwrap_or(0);
        let target = match groups {
            16 => "within 10 s",
            20 => "reported",
            _ => "-",
        };
        line(
            &format!("{groups} heterogeneous single-robot groups, G F R0"),
            &format!("{:?}, {states} states, {secs:.2} s", o.verdict),
            target,
            if groups == 12 { "first 249,993 states, 0.10 s" } else { "" },
        );
    }
}

fn main() {
    println!("== targets: {:<47} {:>22}   {:<27} anchors", "figure", "now", "");
    barrier_samples();
    full_verify();
    closed_loop();
    automata();
    heterogeneous();
}
