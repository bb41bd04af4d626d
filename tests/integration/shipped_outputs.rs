//! The shipped outputs are what the current code writes: for every plan in
//! specs/, verifying it with the default settings gives exactly the files
//! committed under reports/<plan>/, proofs/<plan>/ and counterexamples/<plan>/
//! (no file missing, none stale, byte for byte), and insta snapshots pin the
//! certificate and report.md. Regenerate with:
//!     for f in specs/*.json; do cargo run -q -- verify "$f" --out .; done

use std::collections::BTreeMap;
use std::path::Path;

use sha2::{Digest, Sha256};
use swarmcheck::cert::output::rendered_files;
use swarmcheck::verify::{remedy, verify_with_progress, Options, Progress};

fn committed_files(plan: &str) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    for dir in ["reports", "proofs", "counterexamples"] {
        let d = Path::new(dir).join(plan);
        let Ok(entries) = std::fs::read_dir(&d) else { continue };
        for e in entries {
            let p = e.unwrap().path();
            let rel = format!("{dir}/{plan}/{}", p.file_name().unwrap().to_string_lossy());
            out.insert(rel, std::fs::read_to_string(&p).unwrap());
        }
    }
    out
}

fn spec_plans() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir("specs")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Verifies `specs/<name>.json` with the default settings and compares every
/// file it writes with the committed one.
fn shipped_outputs_of(name: &str) {
    let path = format!("specs/{name}.json");
    let bytes = std::fs::read(&path).unwrap();
    let text = String::from_utf8(bytes.clone()).unwrap();
    let plan = swarmcheck::plan::load(&path, &text).unwrap_or_else(|e| panic!("{e}"));
    let sha = format!("{:x}", Sha256::digest(&bytes));
    let mut events = Vec::new();
    let v = verify_with_progress(&plan, &sha, &Options::default(), &mut |e| events.push(e));
    remedy_progress_tells_the_certificate(&path, &v, &events);
    let fresh: BTreeMap<String, String> = rendered_files(&v.certificate, &v.files, &plan).into_iter().collect();
    let committed = committed_files(&plan.name);
    let fresh_names: Vec<&String> = fresh.keys().collect();
    let committed_names: Vec<&String> = committed.keys().collect();
    assert_eq!(fresh_names, committed_names, "{path}: the set of output files differs; regenerate (see this file's comment)");
    for (name, contents) in &fresh {
        assert!(committed[name] == *contents, "{name} is not what the current code writes; regenerate (see this file's comment)");
    }
    let report = fresh.iter().find(|(k, _)| k.ends_with("report.md")).map(|(_, v)| v.clone()).unwrap();
    let cert = fresh.iter().find(|(k, _)| k.ends_with("certificate.json")).map(|(_, v)| v.clone()).unwrap();
    insta::assert_snapshot!(format!("{}-certificate", plan.name), cert);
    insta::assert_snapshot!(format!("{}-report", plan.name), report);
}

/// The remedy check reports its start and end exactly when the certificate
/// has a stall cause it checks, with the causes and the number of changes
/// the certificate records as tried.
fn remedy_progress_tells_the_certificate(path: &str, v: &swarmcheck::verify::Verification, events: &[Progress]) {
    let causes = &v.certificate.root_causes;
    let stalls = causes.iter().filter(|c| remedy::checks(c)).count();
    let tried: usize = causes.iter().map(|c| c.checked_remedies.len()).sum();
    let started = events.iter().find_map(|e| if let Progress::RemediesStarted { causes } = e { Some(*causes) } else { None });
    let finished = events.iter().find_map(|e| if let Progress::RemediesFinished { tried, .. } = e { Some(*tried) } else { None });
    assert_eq!(started, (stalls > 0).then_some(stalls), "{path}: {events:?}");
    assert_eq!(finished, (stalls > 0).then_some(tried), "{path}: {events:?}");
    assert_eq!(v.remedy_time.is_some(), stalls > 0, "{path}");
}

/// One test per shipped plan (so that they run side by side), and every
/// plan of specs/ is one of them.
const SHIPPED: [&str; 8] = [
    "paper-example-1",
    "paper-example-1-repaired",
    "paper-example-2",
    "paper-example-2-1",
    "paper-example-2-repaired",
    "paper-example-3",
    "robotarium-unicycles",
    "robotarium-unicycles-slow-wheels",
];

#[test]
fn every_plan_of_specs_has_its_shipped_outputs_test() {
    assert_eq!(spec_plans(), SHIPPED.iter().map(|s| s.to_string()).collect::<Vec<_>>());
}

#[test]
fn shipped_outputs_of_example_1() {
    shipped_outputs_of(SHIPPED[0]);
}

#[test]
fn shipped_outputs_of_example_1_repaired() {
    shipped_outputs_of(SHIPPED[1]);
}

#[test]
fn shipped_outputs_of_example_2() {
    shipped_outputs_of(SHIPPED[2]);
}

#[test]
fn shipped_outputs_of_example_2_1() {
    shipped_outputs_of(SHIPPED[3]);
}

#[test]
fn shipped_outputs_of_example_2_repaired() {
    shipped_outputs_of(SHIPPED[4]);
}

#[test]
fn shipped_outputs_of_example_3() {
    shipped_outputs_of(SHIPPED[5]);
}

#[test]
fn shipped_outputs_of_the_robotarium_unicycles() {
    shipped_outputs_of(SHIPPED[6]);
}

#[test]
fn shipped_outputs_of_the_robotarium_unicycles_with_slow_wheels() {
    shipped_outputs_of(SHIPPED[7]);
}
