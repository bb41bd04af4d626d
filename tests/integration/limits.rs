//! Every run ends: `--timeout` bounds the whole run, `--max-memory` and
//! `--max-states` each exploration, and a limit that is hit makes the
//! affected obligations `inconclusive` naming it, while the run still
//! reports the rest, writes its files and exits 3. The binary is run as a
//! user runs it, into a temporary folder.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use swarmcheck::cert::model::{Certificate, Overall, StopKind, Verdict};

/// A 4 x 2 grid of 2 m cells and `groups` one-robot groups, each looping
/// through all 8 cells (8-state loops, no barriers), starting at different
/// cells: the composition has 16^groups states.
fn grid_plan(groups: usize) -> String {
    grid_plan_with(groups, "G F C00 & G !(C00 & C31)")
}

/// Two liveness conjuncts that hold: every search explores its whole
/// (reduced) space, so a large plan meets the limits.
const LIVENESS: &str = "G F C00 & G (C00 -> F C31)";

fn grid_plan_with(groups: usize, spec: &str) -> String {
    let cells: Vec<(usize, usize)> = vec![(0, 0), (1, 0), (2, 0), (3, 0), (3, 1), (2, 1), (1, 1), (0, 1)];
    let name = |(x, y): (usize, usize)| format!("C{x}{y}");
    let regions: Vec<String> = cells
        .iter()
        .map(|&(x, y)| {
            let (x0, y0, x1, y1) = (2 * x, 2 * y, 2 * x + 2, 2 * y + 2);
            format!(r#""{}": {{ "polygon": [[{x0}, {y0}], [{x1}, {y0}], [{x1}, {y1}], [{x0}, {y1}]] }}"#, name((x, y)))
        })
        .collect();
    let groups: Vec<String> = (0..groups)
        .map(|g| {
            let run: Vec<String> = (0..8).map(|k| name(cells[(g + k) % 8])).collect();
            format!(r#"{{ "name": "g{g}", "robots": 1, "run": "{}" }}"#, run.join(" "))
        })
        .collect();
    format!(
        r#"{{
  "swarmcheck": 1,
  "name": "grid",
  "workspace": {{ "boundary": [[0, 0], [8, 0], [8, 4], [0, 4]], "regions": {{ {} }} }},
  "robots": {{ "safety_distance": 0.15, "max_speed": 0.2, "gamma": 50.0 }},
  "controller": {{ "mode": "decentralized", "dt": 0.02, "nominal_gain": 1.0 }},
  "teams": [{{ "name": "t", "spec": {{ "swarm": "{spec}" }}, "groups": [{}] }}]
}}
"#,
        regions.join(", "),
        groups.join(", ")
    )
}

fn verify(plan: &str, dir: &Path, flags: &[&str]) -> (i32, Certificate, f64) {
    let file = dir.join("grid.json");
    std::fs::write(&file, plan).unwrap();
    let t0 = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_swarmcheck"))
        .arg("verify")
        .arg(&file)
        .arg("--out")
        .arg(dir)
        .args(flags)
        .output()
        .expect("the binary runs");
    let secs = t0.elapsed().as_secs_f64();
    let text = std::fs::read_to_string(dir.join("reports/grid/certificate.json"))
        .unwrap_or_else(|e| panic!("no certificate written ({e}); stderr: {}", String::from_utf8_lossy(&out.stderr)));
    (out.status.code().unwrap_or(-1), serde_json::from_str(&text).expect("a certificate"), secs)
}

/// 24 groups of 8-state loops with two liveness conjuncts (12 groups, which
/// the reductions now decide, were once past the limits) with `--timeout 8` end within
/// 13 s, inconclusive (exit 3), the certificate written, and every
/// inconclusive obligation names its limit.
#[test]
fn a_large_plan_ends_at_its_timeout_with_the_limits_named() {
    let dir = tempfile::tempdir().unwrap();
    let (code, cert, secs) = verify(&grid_plan_with(24, LIVENESS), dir.path(), &["--timeout", "8"]);
    assert!(secs < 13.0, "the run took {secs:.1} s with --timeout 8");
    assert_eq!(code, 3);
    assert_eq!(cert.verdict, Overall::Inconclusive);
    assert_eq!(cert.settings.timeout_seconds, Some(8.0));
    let inconclusive: Vec<_> = cert.obligations.iter().filter(|o| o.verdict == Verdict::Inconclusive).collect();
    assert!(!inconclusive.is_empty());
    // The liveness searches cannot finish: they say which limit stopped them.
    for id in ["temporal/t/swarm/1", "temporal/t/swarm/2"] {
        let o = cert.obligations.iter().find(|o| o.id.to_string() == id).unwrap_or_else(|| panic!("{id} is reported"));
        assert_eq!(o.verdict, Verdict::Inconclusive, "{id}");
        let r = o.reason.as_ref().unwrap();
        assert_eq!(r.kind, StopKind::Limit, "{id}: {}", r.message);
        assert!(
            r.message.contains("--timeout") || r.message.contains("--max-memory") || r.message.contains("--max-states"),
            "{id}: {}",
            r.message
        );
    }
    // What does not need the composition is still established.
    assert!(cert.obligations.iter().any(|o| o.id.to_string().starts_with("geometry/adjacency/") && o.verdict == Verdict::Holds));
    assert!(dir.path().join("reports/grid/report.md").exists());
}

/// A memory limit far below what the search needs stops it, named as such,
/// and so does a timeout that has passed before the search starts.
#[test]
fn memory_and_time_limits_are_named_in_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let (code, cert, _) = verify(&grid_plan_with(12, LIVENESS), dir.path(), &["--only", "temporal,sync", "--max-memory", "1"]);
    assert_eq!(code, 3);
    for id in ["temporal/t/swarm/1", "temporal/t/swarm/2"] {
        assert_eq!(cert.obligations.iter().find(|o| o.id.to_string() == id).unwrap().verdict, Verdict::Inconclusive, "{id}");
    }
    for o in cert.obligations.iter().filter(|o| o.verdict == Verdict::Inconclusive) {
        assert!(o.reason.as_ref().unwrap().message.contains("memory limit"), "{}: {:?}", o.id, o.reason);
    }
    assert_eq!(cert.settings.max_memory_mb, 1);
    let (code, cert, _) =
        verify(&grid_plan_with(12, LIVENESS), dir.path(), &["--only", "temporal,sync,barrier", "--timeout", "0.001", "--samples", "1000"]);
    assert_eq!(code, 3);
    for o in cert.obligations.iter().filter(|o| {
        o.id.to_string().starts_with("temporal/") || o.id.to_string().starts_with("sync/") || o.id.to_string().contains("/sampled/")
    }) {
        assert_eq!(o.verdict, Verdict::Inconclusive, "{}", o.id);
        assert!(o.reason.as_ref().unwrap().message.contains("--timeout"), "{}: {:?}", o.id, o.reason);
    }
}

/// Without limits hit, the same small plan is decided, and its certificate
/// does not change when a generous timeout is given (only the setting).
#[test]
fn a_generous_timeout_changes_no_verdict() {
    let dir = tempfile::tempdir().unwrap();
    let (_, plain, _) = verify(&grid_plan(2), dir.path(), &["--only", "temporal,sync"]);
    let (_, timed, _) = verify(&grid_plan(2), dir.path(), &["--only", "temporal,sync", "--timeout", "600"]);
    assert!(plain.obligations.iter().all(|o| o.verdict != Verdict::Inconclusive));
    assert_eq!(plain.obligations, timed.obligations);
    assert_eq!(timed.settings.timeout_seconds, Some(600.0));
}

#[test]
fn bad_limits_are_usage_errors() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("grid.json"), grid_plan(1)).unwrap();
    for (flag, value) in [("--timeout", "0"), ("--timeout", "-3"), ("--timeout", "inf"), ("--max-memory", "0"), ("--solver-timeout", "0")] {
        let out = Command::new(env!("CARGO_BIN_EXE_swarmcheck"))
            .arg("verify")
            .arg(dir.path().join("grid.json"))
            .arg("--no-write")
            .arg(format!("{flag}={value}"))
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{flag}={value}");
        assert!(String::from_utf8_lossy(&out.stderr).contains(flag), "{flag}={value}");
    }
}

/// A plan written in millimetres with `D_s` in metres (a 12,000 x 8,000
/// workspace, `D_s` 0.4): the units warning comes on standard error before
/// any family starts, and the run ends within its `--timeout 10` (the
/// capacity placement stops at the demand and every family asks the
/// deadline), with the certificate written.
#[test]
fn a_plan_in_millimetres_warns_first_and_ends_within_its_timeout() {
    let dir = tempfile::tempdir().unwrap();
    let t0 = std::time::Instant::now();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_swarmcheck"))
        .args(["verify", "tests/data/units/millimetres.json", "--timeout", "10", "--out"])
        .arg(dir.path())
        .output()
        .expect("the binary runs");
    let secs = t0.elapsed().as_secs_f64();
    let err = String::from_utf8_lossy(&out.stderr);
    let warning = err.find("warning: the boundary is 12000 units").unwrap_or_else(|| panic!("no units warning: {err}"));
    let first_family = err.find(" started").unwrap_or_else(|| panic!("no progress lines: {err}"));
    assert!(warning < first_family, "the units warning comes before the work: {err}");
    // Ten seconds of budget and the time to write the outputs and exit.
    assert!(secs < 40.0, "ran {secs:.1} s with --timeout 10");
    assert!(matches!(out.status.code(), Some(0 | 1 | 3)), "{err}");
    assert!(dir.path().join("reports/millimetres/certificate.json").exists(), "the certificate is written");
}

/// No family ignores the run's budget: with a deadline that has already
/// passed, each family alone stops every search it starts and says so. The
/// closed-form checks (adjacency, goal clearance) are not searches and
/// still decide; everything that explores, samples, solves or simulates is
/// `inconclusive` with the limit as its reason and as its root cause.
#[test]
fn every_family_stops_at_a_deadline_that_has_passed() {
    use swarmcheck::cert::model::{CauseKind, Family};
    use swarmcheck::ids::{GeometryClaim, ObligationId};
    let (bytes, plan) = crate::common::load_file(&crate::common::spec_path("paper-example-1"));
    let searches = |id: &ObligationId| {
        !matches!(
            id,
            ObligationId::Geometry(
                GeometryClaim::Adjacency { .. }
                    | GeometryClaim::DeclaredAdjacency
                    | GeometryClaim::GoalClearance { .. }
                    | GeometryClaim::Roadmap
            )
        )
    };
    for &family in Family::ALL {
        let opts = swarmcheck::verify::Options {
            families: vec![family],
            timeout: Some(std::time::Duration::ZERO),
            ..swarmcheck::verify::Options::default()
        };
        let v = swarmcheck::verify::verify(&plan, &crate::common::sha256(&bytes), &opts);
        let c = &v.certificate;
        let stopped: Vec<_> = c.obligations.iter().filter(|o| searches(&o.id)).collect();
        assert!(!stopped.is_empty(), "{family}: no search ran");
        for o in stopped {
            assert_eq!(o.verdict, Verdict::Inconclusive, "{family}: {} ignored the deadline", o.id);
            assert!(o.reason_text().contains("--timeout"), "{family}: {}: {}", o.id, o.reason_text());
            let (_, cause) = c.cause_of(&o.id).expect("a cause");
            assert_eq!(cause.kind, CauseKind::LimitReached, "{family}: {}", o.id);
        }
    }
}
