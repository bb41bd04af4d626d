//! Every malformed plan under tests/malformed/ is rejected with exit status 2,
//! no certificate, and a first error at the asserted line, column and JSON
//! path, saying what was wrong.

use std::process::Command;

/// (file stem, line, column, JSON path, a phrase the message must contain)
const CASES: &[(&str, usize, usize, &str, &str)] = &[
    ("bad-json-trailing-comma", 99, 1, "", "not valid JSON: trailing comma"),
    ("bad-json-truncated", 19, 4, "", "not valid JSON: EOF"),
    ("bad-json-unterminated-string", 3, 11, "", "the string that starts here is not closed on its line"),
    ("bad-mode", 72, 25, "controller.mode", "expected `decentralized` or `centralized`"),
    ("bad-plan-name", 3, 11, "name", "may only use letters, digits"),
    ("bad-run-character", 89, 22, "teams[0].groups[0].run", "unexpected `%` in a run"),
    ("bad-speed-norm", 103, 24, "dynamic_obstacles[0].speed_norm", "expected `l2` or `linf`"),
    ("dangling-operator", 80, 26, "teams[0].spec.swarm", "found the end of the formula"),
    ("duplicate-group-name", 92, 19, "teams[0].groups[1].name", "is used twice"),
    ("duplicate-region", 64, 7, "workspace.regions.A", "duplicate key \"A\" in workspace.regions: it is already at line 24, column 7"),
    ("duplicate-run-key", 95, 11, "teams[0].groups[1].run", "key \"run\" in teams[0].groups[1]: it is already at line 94, column 11"),
    ("goal-outside-region", 43, 17, "workspace.regions.A.goal", "not inside its polygon"),
    ("group-run-and-lts", 86, 9, "teams[0].groups[0]", "has both `run` and `lts`"),
    ("group-without-controller", 86, 9, "teams[0].groups[0]", "has neither `run` nor `lts`"),
    ("huge-coordinate", 56, 13, "workspace.regions.B.polygon[2][1]", "1e300 is out of range: coordinates must be finite numbers from -1e6"),
    ("huge-disc-radius", 71, 19, "workspace.discs[0].radius", "a disc radius is 1e7 m, above the largest accepted value 1e6 m"),
    ("huge-safety-distance", 67, 24, "robots.safety_distance", "safety_distance is 2000000 m, above the largest accepted value 1e6 m"),
    ("infinity-dt", 73, 11, "controller.dt", "`-Infinity` where a number is expected; JSON has no NaN or Infinity"),
    ("lts-unknown-region", 96, 27, "teams[0].groups[0].lts.states.q1.region", "unknown region \"C\""),
    ("lts-unknown-state", 104, 15, "teams[0].groups[0].lts.transitions[1]", "unknown state \"q2\""),
    ("missing-teams", 76, 1, "", "missing field `teams`"),
    ("misspelt-controller-field", 74, 18, "controller.nominal_gian", "unknown field `nominal_gian`"),
    ("misspelt-mode", 72, 25, "controller.mode", "unknown variant `centralised`"),
    ("misspelt-region-in-adjacency", 68, 9, "workspace.adjacency[0][1]", "unknown region \"Hlal\""),
    ("misspelt-region-in-formula", 80, 36, "teams[0].spec.swarm", "unknown region \"Hal\" in the formula"),
    ("misspelt-region-in-lts", 97, 27, "teams[0].groups[0].lts.states.q1.region", "unknown region \"hall\""),
    ("misspelt-region-in-run", 94, 25, "teams[0].groups[1].run", "unknown region \"Garag\" in the run"),
    ("nan-gamma", 69, 14, "robots.gamma", "`NaN` where a number is expected; JSON has no NaN or Infinity"),
    ("negative-safety-distance", 67, 24, "robots.safety_distance", "must be a positive number"),
    ("negative-zero-dt", 73, 11, "controller.dt", "dt must be a positive number, found -0 (negative zero)"),
    ("not-an-object", 1, 1, "", "a plan is a JSON object"),
    ("number-too-large", 74, 21, "controller.nominal_gain", "the number 1e400 is too large for a 64-bit float"),
    ("number-underflow", 67, 24, "robots.safety_distance", "the number 1e-400 is too small for a 64-bit float and would be read as 0"),
    ("overlapping-regions", 45, 20, "workspace.regions.B.polygon", "regions A and B overlap"),
    ("region-outside-boundary", 45, 20, "workspace.regions.B.polygon", "not inside the workspace boundary"),
    ("run-empty-loop", 89, 24, "teams[0].groups[0].run", "the run has no loop"),
    ("run-two-semicolons", 89, 25, "teams[0].groups[0].run", "at most one `;`"),
    ("self-intersecting-region", 34, 11, "workspace.regions.A.polygon[2]", "the polygon is not simple"),
    ("several-errors", 69, 14, "robots.gamma", "gamma must be a positive number"),
    ("subnormal-max-speed", 68, 18, "robots.max_speed", "found 5e-324 (a subnormal float"),
    ("too-many-robots", 93, 21, "teams[0].groups[1].robots", "must be a count from 1 to 10000"),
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
    ("yaml-document-marker", 2, 1, "", "plans are JSON (docs/plan-format.md); this looks like YAML"),
    ("yaml-plan", 1, 1, "", "plans are JSON (docs/plan-format.md); this looks like YAML"),
    ("zero-robots", 88, 21, "teams[0].groups[0].robots", "must be a count from 1"),
];

/// (file stem, a phrase some `hint:` line of the output must contain): what
/// would be valid, for the cases where the table above checks only the error.
const HINTS: &[(&str, &str)] = &[
    ("duplicate-region", "remove one, or rename it if both are meant"),
    ("huge-coordinate", "coordinates are in metres"),
    ("huge-disc-radius", "accepted range: from 2.2e-308 (the smallest normal float) to 1e6 m"),
    ("huge-safety-distance", "accepted range: from 2.2e-308 (the smallest normal float) to 1e6 m"),
    ("infinity-dt", "numbers must be finite 64-bit floats"),
    ("misspelt-controller-field", "did you mean `nominal_gain`?"),
    ("misspelt-mode", "did you mean `centralized`?"),
    ("misspelt-region-in-adjacency", "did you mean \"Hall\"? the plan's regions are Garage, Hall"),
    ("misspelt-region-in-formula", "did you mean \"Hall\"? the plan's regions are Garage, Hall"),
    ("misspelt-region-in-lts", "did you mean \"Hall\"? the plan's regions are Garage, Hall"),
    ("misspelt-region-in-run", "did you mean \"Garage\"? the plan's regions are Garage, Hall"),
    ("nan-gamma", "at most 1e6 in absolute value"),
    ("negative-zero-dt", "accepted range: from 2.2e-308 (the smallest normal float) to 1e6 s"),
    ("number-too-large", "numbers must be finite 64-bit floats"),
    ("number-underflow", "write 0 if zero is meant"),
    ("subnormal-max-speed", "accepted range: from 2.2e-308 (the smallest normal float) to 1e6 m/s"),
    ("too-many-robots", "split a larger swarm into several groups"),
    ("unknown-robot-field", "did you mean `safety_distance`?"),
    ("unknown-top-field", "did you mean `spec`?"),
    ("unknown-group-field", "did you mean `run`?"),
    ("yaml-plan", "write the plan as one JSON object"),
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
fn rejections_say_what_would_be_valid() {
    let out = tempfile::tempdir().unwrap();
    for &(stem, phrase) in HINTS {
        assert!(CASES.iter().any(|c| c.0 == stem), "{stem} is a case");
        let (_, err) = run(&format!("tests/malformed/{stem}.json"), out.path());
        assert!(err.lines().any(|l| l.starts_with("  hint: ") && l.contains(phrase)), "{stem}: expected a hint with {phrase:?} in\n{err}");
    }
}

#[test]
fn a_suggestion_is_only_made_for_a_likely_typo() {
    let out = tempfile::tempdir().unwrap();
    for stem in ["unknown-region-in-formula", "unknown-region-in-run", "unknown-adjacency-region", "lts-unknown-state"] {
        let (_, err) = run(&format!("tests/malformed/{stem}.json"), out.path());
        assert!(!err.contains("did you mean"), "{stem}: {err}");
    }
}

#[test]
fn a_key_written_twice_is_never_silently_dropped() {
    // Without the check, serde_json keeps the second region A (B's polygon),
    // which then overlaps B: the message would blame the geometry instead.
    let out = tempfile::tempdir().unwrap();
    let (code, err) = run("tests/malformed/duplicate-region.json", out.path());
    assert_eq!(code, 2);
    assert!(!err.contains("overlap"), "{err}");
    assert_eq!(err.lines().filter(|l| l.starts_with("error: ")).count(), 1, "{err}");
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

#[test]
fn bad_input_still_writes_one_failing_junit_case_and_sarif_result() {
    let out = tempfile::tempdir().unwrap();
    let (junit, sarif) = (out.path().join("j.xml"), out.path().join("s.sarif"));
    let o = Command::new(env!("CARGO_BIN_EXE_swarmcheck"))
        .args(["verify", "tests/malformed/huge-coordinate.json", "--out"])
        .arg(out.path())
        .arg("--junit")
        .arg(&junit)
        .arg("--sarif")
        .arg(&sarif)
        .output()
        .expect("the binary runs");
    assert_eq!(o.status.code(), Some(2));
    let j = std::fs::read_to_string(&junit).expect("junit written");
    assert!(j.contains("failures=\"1\"") && j.contains("<failure") && j.contains("out of range"), "{j}");
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&sarif).expect("sarif written")).unwrap();
    let r = &s["runs"][0]["results"][0];
    assert_eq!(r["level"], "error");
    assert!(r["locations"][0]["physicalLocation"]["region"]["startLine"].as_u64().unwrap() > 1);
}
