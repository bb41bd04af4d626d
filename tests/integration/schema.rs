//! The published JSON Schemas accept what the tool reads and writes: every
//! valid plan (specs/ and the test plans) validates against the plan schema,
//! every certificate the tool writes (the shipped ones and fresh ones)
//! against the certificate schema; the plan schema rejects the malformed
//! plans whose mistake a schema can state, the certificate schema a wrong
//! verdict word; and the committed schemas are the generated ones.

use serde_json::Value;

use crate::json_schema::Schema;

fn validator(text: &str) -> Schema {
    Schema::new(serde_json::from_str(text).unwrap())
}

fn errors(v: &Schema, doc: &Value) -> Vec<String> {
    v.errors(doc)
}

fn json_files(dir: &str, name: Option<&str>) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        match name {
            Some(n) if p.is_dir() => out.push(p.join(n)),
            None if p.extension().is_some_and(|x| x == "json") => out.push(p),
            _ => {}
        }
    }
    out.sort();
    out
}

/// Every plan under `dir` and its folders: the JSON files with a format
/// version field (the certificates beside them have none).
fn plans_under(dir: &str, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            plans_under(p.to_str().unwrap(), out);
        } else if p.extension().is_some_and(|x| x == "json") {
            let doc: Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
            if doc.get("swarmcheck").is_some() {
                out.push(p);
            }
        }
    }
    out.sort();
}

#[test]
fn every_valid_plan_validates_against_the_plan_schema() {
    let v = validator(&swarmcheck::cert::schema::plan_schema());
    let mut plans = json_files("specs", None);
    plans.push("tests/valid-base.json".into());
    plans_under("tests/data", &mut plans);
    assert!(plans.len() >= 25, "{plans:?}");
    for p in plans {
        let text = std::fs::read_to_string(&p).unwrap();
        swarmcheck::plan::load(&p.display().to_string(), &text).unwrap_or_else(|e| panic!("{e}"));
        let doc: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(errors(&v, &doc), Vec::<String>::new(), "{}", p.display());
    }
}

/// The malformed plans (tests/malformed) whose mistake a schema can state:
/// the shape, a name's pattern, a number's range, a list's length, a group
/// with both or neither of `run` and `lts`.
const REJECTED_BY_THE_SCHEMA: &[&str] = &[
    "bad-mode",
    "bad-plan-name",
    "bad-speed-norm",
    "group-run-and-lts",
    "group-without-controller",
    "huge-coordinate",
    "huge-disc-radius",
    "huge-safety-distance",
    "missing-teams",
    "misspelt-controller-field",
    "misspelt-mode",
    "negative-safety-distance",
    "negative-zero-dt",
    "not-an-object",
    "number-underflow",
    "several-errors",
    "too-many-robots",
    "two-vertex-polygon",
    "unknown-group-field",
    "unknown-robot-field",
    "unknown-top-field",
    "version-2",
    "version-missing",
    "wrong-type-dt",
    "wrong-type-point",
    "zero-robots",
];

#[test]
fn the_plan_schema_rejects_the_malformed_plans_a_schema_can_tell() {
    let v = validator(&swarmcheck::cert::schema::plan_schema());
    let mut rejected = Vec::new();
    for p in json_files("tests/malformed", None) {
        // Files that are not JSON are the syntax check's, not the schema's.
        let Ok(doc) = serde_json::from_str::<Value>(&std::fs::read_to_string(&p).unwrap()) else { continue };
        if !errors(&v, &doc).is_empty() {
            rejected.push(p.file_stem().unwrap().to_string_lossy().into_owned());
        }
    }
    assert_eq!(rejected, REJECTED_BY_THE_SCHEMA);
}

/// Asserts that `schemas/<which>.schema.json` is the text `swarmcheck schema <which>` prints.
fn assert_committed(which: &str, generated: &str) {
    let file = format!("schemas/{which}.schema.json");
    let committed = std::fs::read_to_string(&file).unwrap();
    assert!(committed == generated, "{file} is stale: regenerate it with `swarmcheck schema {which} > {file}`");
}

#[test]
fn the_committed_plan_schema_is_the_generated_one() {
    assert_committed("plan", &swarmcheck::cert::schema::plan_schema());
}

#[test]
fn the_committed_certificate_schema_is_the_generated_one() {
    assert_committed("certificate", &swarmcheck::cert::schema::certificate_schema());
}

/// Every `kind` the schema allows for evidence, read from the schema itself.
fn evidence_kinds(schema: &Value) -> Vec<String> {
    let one_of = schema["definitions"]["Evidence"]["oneOf"].as_array().expect("Evidence is a oneOf");
    one_of.iter().filter_map(|v| v["properties"]["kind"]["enum"][0].as_str().map(String::from)).collect()
}

#[test]
fn every_written_certificate_validates_against_the_certificate_schema() {
    let text = swarmcheck::cert::schema::certificate_schema();
    let v = validator(&text);
    let schema: Value = serde_json::from_str(&text).unwrap();
    let kinds = evidence_kinds(&schema);
    // Every evidence kind is described (the schema is generated from the types).
    for k in [
        "none",
        "adjacency",
        "declared-adjacency",
        "goal-clearance",
        "capacity",
        "roadmap",
        "formula",
        "lasso",
        "deadlock-free",
        "deadlock-path",
        "smt",
        "sampled",
        "worst-case",
        "deadlock-precondition",
        "roadmap-coverage",
        "simulation",
    ] {
        assert!(kinds.iter().any(|x| x == k), "evidence kind {k} not in the schema: {kinds:?}");
    }
    let shipped = json_files("reports", Some("certificate.json"));
    assert!(shipped.len() >= 4);
    let mut seen = std::collections::BTreeSet::new();
    for p in shipped {
        let doc: Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
        assert_eq!(errors(&v, &doc), Vec::<String>::new(), "{}", p.display());
        for o in doc["obligations"].as_array().unwrap() {
            seen.insert(o["evidence"]["kind"].as_str().unwrap().to_string());
        }
    }
    // The shipped certificates exercise most kinds (the rest are pinned by unit tests).
    assert!(seen.len() >= 10, "{seen:?}");
    // A fresh certificate from a plan with a lasso and a repair.
    let text = std::fs::read_to_string("specs/paper-example-2.json").unwrap();
    let plan = swarmcheck::plan::load("x", &text).unwrap();
    use swarmcheck::cert::model::Family;
    let opts = swarmcheck::verify::Options { families: vec![Family::Temporal, Family::Sync], ..Default::default() };
    let cert = serde_json::to_value(swarmcheck::verify::verify(&plan, &"0".repeat(64), &opts).certificate).unwrap();
    assert_eq!(errors(&v, &cert), Vec::<String>::new());
    let mut bad = cert.clone();
    bad["obligations"][0]["verdict"] = Value::from("passed");
    assert!(!errors(&v, &bad).is_empty(), "the schema rejects an unknown verdict");
    let mut bad = cert.clone();
    bad["obligations"][0]["evidence"]["kind"] = Value::from("hearsay");
    assert!(!errors(&v, &bad).is_empty(), "the schema rejects an unknown evidence kind");
}

#[test]
fn every_shipped_counterexample_file_validates_against_its_definition() {
    let text = swarmcheck::cert::schema::certificate_schema();
    let schema: Value = serde_json::from_str(&text).unwrap();
    let for_def = |name: &str| {
        let mut s = schema.clone();
        s["$ref"] = Value::from(format!("#/definitions/{name}"));
        s.as_object_mut().unwrap().remove("properties");
        s.as_object_mut().unwrap().remove("required");
        s.as_object_mut().unwrap().remove("type");
        s.as_object_mut().unwrap().remove("additionalProperties");
        Schema::new(s)
    };
    let mut checked = 0;
    for dir in json_files("counterexamples", Some("")) {
        for f in json_files(dir.to_str().unwrap(), None) {
            let name = f.file_name().unwrap().to_str().unwrap().to_string();
            let def = if name.starts_with("barrier-") {
                "BarrierCounterexample"
            } else if name.starts_with("simulation-") {
                "SimulationCounterexample"
            } else if name.starts_with("sync-") {
                "DeadlockCounterexample"
            } else {
                "LassoCounterexample"
            };
            let doc: Value = serde_json::from_str(&std::fs::read_to_string(&f).unwrap()).unwrap();
            assert_eq!(errors(&for_def(def), &doc), Vec::<String>::new(), "{}", f.display());
            checked += 1;
        }
    }
    assert!(checked > 0);
}
