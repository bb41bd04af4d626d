//! Every malformed plan under tests/malformed/ is rejected with exit status 2,
//! no certificate, and a first error at the asserted line, column and JSON
//! path, saying what was wrong.

use std::process::Command;

/// (file stem, line, column, JSON path, a phrase the message must contain)
const CASES: &[(&str, usize, usize, &str, &str)] = &[
    ("bad-json-trailing-comma", 99, 1, "", "not valid JSON: trailing comma"),
    ("bad-json-truncated", 19, 4, "", "not valid JSON: EOF"),
    ("bad-mode", 72, 25, "controller.mode", "expected `decentralized` or `centralized`"),
    ("bad-plan-name", 3, 11, "name", "may only use letters, digits"),
    ("bad-run-character", 89, 22, "teams[0].groups[0].run", "unexpected `%` in a run"),
    ("bad-speed-norm", 103, 24, "dynamic_obstacles[0].speed_norm", "expected `l2` or `linf`"),
    ("dangling-operator", 80, 26, "teams[0].spec.swarm", "found the end of the formula"),
    ("duplicate-group-name", 92, 19, "teams[0].groups[1].name", "is used twice"),
    ("goal-outside-region", 43, 17, "workspace.regions.A.goal", "not inside its polygon"),
    ("group-run-and-lts", 86, 9, "teams[0].groups[0]", "has both `run` and `lts`"),
    ("group-without-controller", 86, 9, "teams[0].groups[0]", "has neither `run` nor `lts`"),
    ("lts-unknown-region", 96, 27, "teams[0].groups[0].lts.states.q1.region", "unknown region \"C\""),
    ("lts-unknown-state", 104, 15, "teams[0].groups[0].lts.transitions[1]", "unknown state \"q2\""),
    ("missing-teams", 76, 1, "", "missing field `teams`"),
    ("negative-safety-distance", 67, 24, "robots.safety_distance", "must be a positive number"),
    ("not-an-object", 1, 1, "", "a plan is a JSON object"),
    ("overlapping-regions", 45, 20, "workspace.regions.B.polygon", "regions A and B overlap"),
    ("region-outside-boundary", 45, 20, "workspace.regions.B.polygon", "not inside the workspace boundary"),
    ("run-empty-loop", 89, 24, "teams[0].groups[0].run", "the run has no loop"),
    ("run-two-semicolons", 89, 25, "teams[0].groups[0].run", "at most one `;`"),
    ("self-intersecting-region", 34, 11, "workspace.regions.A.polygon[2]", "the polygon is not simple"),
    ("several-errors", 69, 14, "robots.gamma", "gamma must be a positive number"),
    ("two-vertex-polygon", 25, 20, "workspace.regions.A.polygon", "at least 3 vertices"),
    ("unbalanced-parenthesis", 80, 21, "teams[0].spec.swarm", "unclosed parenthesis"),
    ("unknown-adjacency-region", 68, 9, "workspace.adjacency[0][1]", "unknown region \"C\""),
    ("unknown-group-field", 90, 14, "teams[0].groups[0].rn", "unknown field `rn`"),
    ("unknown-region-in-formula", 80, 31, "teams[0].spec.swarm", "unknown region \"Q\" in the formula"),
    ("unknown-region-in-robot-formula", 82, 16, "teams[0].spec.robot[0]", "unknown region \"Z\""),
    ("unknown-region-in-run", 94, 22, "teams[0].groups[1].run", "unknown region \"K\" in the run"),
    ("unknown-robot-field", 70, 17, "robots.safety_dist", "unknown field `safety_dist`"),
    ("unknown-top-field", 99, 9, "specs", "unknown field `specs`"),
    ("unquoted-operator-letter", 80, 29, "teams[0].spec.swarm", "expected an atom"),
    ("version-2", 2, 17, "swarmcheck", "format version 2 is not supported"),
    ("version-missing", 1, 1, "", "missing the format version field"),
    ("wrong-type-dt", 73, 16, "controller.dt", "invalid type: string \"fast\""),
    ("wrong-type-point", 15, 6, "workspace.boundary[1]", "a point is [x, y]"),
    ("zero-robots", 88, 21, "teams[0].groups[0].robots", "must be a count from 1"),
];

fn run(file: &str, out: &std::path::Path) -> (i32, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_swarmcheck")).args(["verify", file, "--out"]).arg(out).output().expect("the binary runs");
    (o.status.code().unwrap_or(-1), String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn every_malformed_plan_is_rejected_where_the_mistake_is() {
    let dir = std::fs::read_dir("tests/malformed").unwrap();
    let mut stems: Vec<String> = dir.map(|e| e.unwrap().path().file_stem().unwrap().to_string_lossy().into_owned()).collect();
    stems.sort();
    let mut listed: Vec<&str> = CASES.iter().map(|c| c.0).collect();
    listed.sort();
    assert_eq!(stems, listed, "every file in tests/malformed has a row in CASES");
    assert!(CASES.len() >= 30);
    let out = tempfile::tempdir().unwrap();
    for &(stem, line, col, path, phrase) in CASES {
        let file = format!("tests/malformed/{stem}.json");
        let (code, err) = run(&file, out.path());
        assert_eq!(code, 2, "{stem}: exit status\n{err}");
        let first = err.lines().next().unwrap_or_default();
        let at = if path.is_empty() { String::new() } else { format!(" (at {path})") };
        let head = format!("error: {file}:{line}:{col}{at}: ");
        assert!(first.starts_with(&head), "{stem}: expected the first line to start with {head:?}, got {first:?}");
        assert!(first.contains(phrase), "{stem}: expected {phrase:?} in {first:?}");
    }
    assert!(std::fs::read_dir(out.path()).unwrap().next().is_none(), "no certificate is written for bad input");
}

#[test]
fn formula_errors_put_a_caret_under_the_column() {
    let out = tempfile::tempdir().unwrap();
    let (_, err) = run("tests/malformed/unknown-region-in-formula.json", out.path());
    assert!(err.contains("    G F A & G F Q\n                ^\n"), "{err}");
    assert!(err.contains("hint: the plan's regions are A, B"), "{err}");
}

#[test]
fn a_bare_operator_letter_gets_a_hint_to_quote_it() {
    let out = tempfile::tempdir().unwrap();
    let (_, err) = run("tests/malformed/unquoted-operator-letter.json", out.path());
    assert!(err.contains("write 'F' (quoted)"), "{err}");
}

#[test]
fn several_errors_are_reported_together() {
    let out = tempfile::tempdir().unwrap();
    let (_, err) = run("tests/malformed/several-errors.json", out.path());
    assert!(err.contains("3 errors in"), "{err}");
    assert!(err.contains("unknown region \"Q\" in the formula"), "{err}");
    assert!(err.contains("unknown region \"K\" in the run"), "{err}");
}

#[test]
fn a_broken_region_does_not_cascade_into_unknown_region_errors() {
    let out = tempfile::tempdir().unwrap();
    let (_, err) = run("tests/malformed/self-intersecting-region.json", out.path());
    assert!(!err.contains("unknown region"), "{err}");
}
