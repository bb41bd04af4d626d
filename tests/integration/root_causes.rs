//! Root causes on a hospital floor (tests/data/hospital/floor.json): two
//! teams of different speeds, a visitor faster than both in the lobby and
//! the corridor, and 1.0 m doorways that leave one lane at `D_s` 0.35. The
//! fifteen refuted and two inconclusive obligations come from two causes;
//! the outputs state each once with its remedy, every failure is listed
//! under exactly one, and applying the printed remedies removes those
//! causes and leaves only failures a named cause explains.

use crate::common;

use std::path::Path;

use swarmcheck::cert::junit::{junit, InconclusiveAs};
use swarmcheck::cert::model::{CauseKind, Certificate, Verdict};
use swarmcheck::cert::sarif::sarif;
use swarmcheck::verify::Options;

fn floor() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/hospital/floor.json")
}

fn opts() -> Options {
    Options { samples: 20_000, ..Options::default() }
}

/// Every refuted or inconclusive obligation is under exactly one cause, and no other is.
fn each_failure_once(c: &Certificate) {
    for o in &c.obligations {
        let n = c.root_causes.iter().filter(|k| k.explains.contains(&o.id)).count();
        let failing = matches!(o.verdict, Verdict::Refuted | Verdict::Inconclusive);
        assert_eq!(n, usize::from(failing), "{} ({}) is under {n} causes", o.id, o.verdict.as_str());
    }
}

/// The number printed after `marker` in a remedy.
fn number_after(text: &str, marker: &str) -> f64 {
    let at = text.find(marker).unwrap_or_else(|| panic!("{marker:?} not in {text:?}")) + marker.len();
    let digits: String = text[at..].chars().take_while(|c| c.is_ascii_digit() || *c == '.').collect();
    digits.trim_end_matches('.').parse().unwrap_or_else(|_| panic!("no number after {marker:?} in {text:?}"))
}

#[test]
fn the_hospital_floor_has_two_causes_each_with_a_remedy_stated_once_everywhere() {
    let (out, _plan, bytes, v) = common::verify_into_temp(&floor(), &opts());
    let c = &v.certificate;
    let kinds: Vec<CauseKind> = c.root_causes.iter().map(|k| k.kind).collect();
    assert_eq!(kinds, [CauseKind::OneLaneDoorway, CauseKind::ObstacleFaster], "{:#?}", c.root_causes);
    each_failure_once(c);
    let fast = &c.root_causes[1];
    assert_eq!(fast.plan_path, "dynamic_obstacles[0].max_speed");
    assert!(fast.summary.contains("'visitor'") && fast.summary.contains("1 m/s"), "{}", fast.summary);
    assert_eq!(number_after(&fast.remedy, "to at most "), 0.2, "{}", fast.remedy);
    assert!(fast.explains.iter().any(|id| id.to_string() == "barrier/cleaning/feasibility-bound"));
    let door = &c.root_causes[0];
    assert!(door.summary.contains("between corridor and ward") && door.summary.contains("1 m wide"), "{}", door.summary);
    assert_eq!(number_after(&door.remedy, "3 safety_distance = "), 1.05, "{}", door.remedy);
    assert!(door.explains.iter().all(|id| id.to_string().ends_with("/progress")), "{:?}", door.explains);

    // report.md: the causes before the summary table, and no section without its cause.
    let md = std::fs::read_to_string(out.path().join("reports/hospital-floor/report.md")).unwrap();
    let causes_at = md.find("## Root causes").expect("a root-causes section");
    assert!(causes_at < md.find("## Summary").unwrap());
    assert!(!md.contains("No repair was suggested"));
    assert_eq!(md.matches("**Cause 1:**").count(), door.explains.len());
    assert_eq!(md.matches("**Cause 2:**").count(), fast.explains.len());
    let html = std::fs::read_to_string(out.path().join("reports/hospital-floor/report.html")).unwrap();
    assert!(html.find("<h2>Root causes</h2>").unwrap() < html.find("<h2>Summary</h2>").unwrap());

    // SARIF: a result per cause, located at the obstacle's speed, and the obligations it explains there too.
    let text = String::from_utf8(bytes).unwrap();
    let doc: serde_json::Value = serde_json::from_str(&sarif(c, "floor.json", &text, InconclusiveAs::Failure)).unwrap();
    let results = doc["runs"][0]["results"].as_array().unwrap();
    let speed_line = 1 + text[..text.find("\"max_speed\": 1.0").unwrap()].matches('\n').count();
    let line_of = |r: &serde_json::Value| r["locations"][0]["physicalLocation"]["region"]["startLine"].as_u64().unwrap() as usize;
    let cause = results.iter().find(|r| r["ruleId"] == "cause/obstacle-faster").expect("the cause's result");
    assert_eq!(line_of(cause), speed_line);
    let bound = results.iter().find(|r| r["properties"]["obligation"] == "barrier/delivery/feasibility-bound").unwrap();
    assert_eq!(line_of(bound), speed_line, "located at the visitor's speed, not at `robots`");

    // JUnit: the causes once, as properties before the families.
    let xml = junit(c, InconclusiveAs::Failure);
    assert!(xml.find("swarmcheck.root-causes").unwrap() < xml.find("swarmcheck.geometry").unwrap());
    assert_eq!(xml.matches("<property name=\"cause ").count(), 2);
}

#[test]
fn applying_the_printed_remedies_removes_their_causes() {
    let (_out, _plan, bytes, v) = common::verify_into_temp(&floor(), &opts());
    let c = &v.certificate;
    let remedy = |k: CauseKind| &c.root_causes.iter().find(|x| x.kind == k).unwrap().remedy;
    let speed = number_after(remedy(CauseKind::ObstacleFaster), "to at most ");
    let width = number_after(remedy(CauseKind::OneLaneDoorway), "= ");
    let mut plan: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
    plan["dynamic_obstacles"][0]["max_speed"] = speed.into();
    // The doorway between corridor and ward is the gap in the wall x = 6, centred at y = 2.5.
    plan["workspace"]["walls"][2] = serde_json::json!([[6, 0], [6, 2.5 - width / 2.0]]);
    plan["workspace"]["walls"][3] = serde_json::json!([[6, 2.5 + width / 2.0], [6, 5]]);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("floor-remedied.json");
    std::fs::write(&path, serde_json::to_vec_pretty(&plan).unwrap()).unwrap();
    let (_out, _plan, _bytes, v) = common::verify_into_temp(&path, &opts());
    let c = &v.certificate;
    each_failure_once(c);
    let kinds: Vec<CauseKind> = c.root_causes.iter().map(|k| k.kind).collect();
    assert!(!kinds.contains(&CauseKind::ObstacleFaster) && !kinds.contains(&CauseKind::OneLaneDoorway), "{kinds:?}");
    assert!(!kinds.contains(&CauseKind::Other), "every remaining failure has a named cause: {:#?}", c.root_causes);
}

#[test]
fn a_run_between_regions_that_are_not_adjacent_explains_what_follows_from_it() {
    let (bytes, _) = common::load_file(&floor());
    let mut plan: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
    plan["dynamic_obstacles"] = serde_json::json!([]);
    plan["teams"][0]["groups"][0]["run"] = "lobby ward".into();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("floor-jump.json");
    std::fs::write(&path, serde_json::to_vec_pretty(&plan).unwrap()).unwrap();
    let (_out, _plan, _bytes, v) = common::verify_into_temp(&path, &Options { samples: 5_000, simulation_runs: 4, ..Options::default() });
    let c = &v.certificate;
    each_failure_once(c);
    let step = c.root_causes.iter().find(|k| k.kind == CauseKind::NonAdjacentStep).expect("a non-adjacent-step cause");
    assert_eq!(step.plan_path, "teams[0].groups[0].run");
    assert!(step.remedy.contains("`lobby corridor ward`"), "{}", step.remedy);
    assert!(step.explains.iter().any(|id| id.to_string() == "geometry/adjacency/delivery/d"));
    assert!(step.explains.iter().any(|id| id.to_string() == "simulation/delivery/progress"), "{:?}", step.explains);
}

#[test]
fn select_runs_and_keeps_only_the_matching_obligations_and_never_certifies() {
    let (_out, plan, bytes, all) = common::verify_into_temp(&floor(), &opts());
    let select = swarmcheck::ids::Selection::new(vec!["barrier/cleaning/*".into(), "*/progress".into()]);
    let o = Options { select: select.clone(), ..opts() };
    let v = swarmcheck::verify::verify(&plan, &common::sha256(&bytes), &o);
    let c = &v.certificate;
    let want: Vec<String> = all.certificate.obligations.iter().filter(|x| select.selects(&x.id)).map(|x| x.id.to_string()).collect();
    let got: Vec<String> = c.obligations.iter().map(|x| x.id.to_string()).collect();
    assert_eq!(got, want, "the selected ids, in certificate order");
    // The same verdicts as in the full run: the selection changes what runs, not what is found.
    for x in &c.obligations {
        assert_eq!(x.verdict, common::verdict(&all.certificate.obligations, &x.id.to_string()), "{}", x.id);
    }
    assert_eq!(c.settings.select, ["barrier/cleaning/*", "*/progress"]);
    // The causes are the whole run's, restricted to the kept ids.
    let restricted: Vec<(CauseKind, Vec<String>)> = all
        .certificate
        .root_causes
        .iter()
        .map(|k| (k.kind, k.explains.iter().filter(|id| select.selects(id)).map(|id| id.to_string()).collect::<Vec<_>>()))
        .filter(|(_, ids)| !ids.is_empty())
        .collect();
    let kept: Vec<(CauseKind, Vec<String>)> =
        c.root_causes.iter().map(|k| (k.kind, k.explains.iter().map(|id| id.to_string()).collect())).collect();
    assert_eq!(kept, restricted);
    // The selection's certificate stands under the independent re-check.
    let dir = tempfile::tempdir().unwrap();
    swarmcheck::cert::output::write(dir.path(), c, &v.files, &plan).unwrap();
    let cert_path = dir.path().join("reports/hospital-floor/certificate.json");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_swarmcheck"))
        .args(["recheck".as_ref(), cert_path.as_os_str(), floor().as_os_str()])
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stdout));
    // The families set beside each other need both whole: no consistency under a selection.
    let with_consistency = swarmcheck::ids::Selection::new(vec!["consistency".into(), "barrier/*".into()]);
    let v2 = swarmcheck::verify::verify(&plan, &common::sha256(&bytes), &Options { select: with_consistency, ..opts() });
    assert!(v2.certificate.obligations.iter().all(|x| !matches!(x.id, swarmcheck::ids::ObligationId::Consistency { .. })));
    assert!(c.warnings.iter().any(|w| w.contains("a selection never certifies")));
    each_failure_once(c);
    // A selection of obligations that all pass is still not a certificate.
    let passing = swarmcheck::ids::Selection::new(vec!["geometry/goal-clearance/*".into()]);
    let v = swarmcheck::verify::verify(&plan, &common::sha256(&bytes), &Options { select: passing, ..opts() });
    assert!(v.certificate.obligations.iter().all(|x| x.verdict == Verdict::Holds) && !v.certificate.obligations.is_empty());
    assert_eq!(v.certificate.verdict, swarmcheck::cert::model::Overall::Inconclusive);
    assert_eq!(v.certificate.settings.families, [swarmcheck::cert::model::Family::Geometry], "no other family can match");
}

#[test]
fn a_wall_before_the_goal_is_its_own_cause_and_the_roadmap_removes_it() {
    let tutorial = |k: usize| Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("docs/tutorial/step-{k}.json"));
    let (_out, _plan, _bytes, v) = common::verify_into_temp(&tutorial(8), &opts());
    let c = &v.certificate;
    each_failure_once(c);
    let kinds: Vec<CauseKind> = c.root_causes.iter().map(|k| k.kind).collect();
    assert!(!kinds.is_empty() && kinds.iter().all(|k| *k == CauseKind::WallBeforeGoal), "{:#?}", c.root_causes);
    assert!(c.root_causes[0].remedy.contains("`roadmap`"), "{}", c.root_causes[0].remedy);
    let (_out, _plan, _bytes, v) = common::verify_into_temp(&tutorial(9), &opts());
    assert_eq!(v.certificate.verdict, swarmcheck::cert::model::Overall::Certified, "{:#?}", v.certificate.root_causes);
}

#[test]
fn a_select_pattern_that_matches_nothing_is_a_usage_error() {
    for (pattern, says) in [("barier/*", "matches no obligation of this plan"), ("", "non-empty patterns")] {
        let run = std::process::Command::new(env!("CARGO_BIN_EXE_swarmcheck"))
            .args(["verify".as_ref(), floor().as_os_str(), "--no-write".as_ref(), "-k".as_ref(), pattern.as_ref()])
            .output()
            .unwrap();
        assert_eq!(run.status.code(), Some(2), "{pattern:?}");
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(err.contains(says), "{pattern:?}: {err}");
    }
}
