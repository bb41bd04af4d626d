//! The published JSON Schemas accept what the tool reads and writes: every
//! specs/ plan validates against the plan schema, every certificate the tool
//! writes (the shipped ones and fresh ones) against the certificate schema,
//! and the schemas reject a certificate with a wrong verdict word.

use serde_json::Value;

fn validator(text: &str) -> jsonschema::JSONSchema {
    let schema: Value = serde_json::from_str(text).unwrap();
    jsonschema::JSONSchema::compile(&schema).expect("the schema compiles")
}

fn errors(v: &jsonschema::JSONSchema, doc: &Value) -> Vec<String> {
    match v.validate(doc) {
        Ok(()) => Vec::new(),
        Err(errs) => errs.map(|e| format!("{} at {}", e, e.instance_path)).collect(),
    }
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

#[test]
fn every_example_plan_validates_against_the_plan_schema() {
    let v = validator(swarmcheck::cert::schema::PLAN);
    for p in json_files("specs", None) {
        let doc: Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
        assert_eq!(errors(&v, &doc), Vec::<String>::new(), "{}", p.display());
    }
}

#[test]
fn every_written_certificate_validates_against_the_certificate_schema() {
    let v = validator(swarmcheck::cert::schema::CERTIFICATE);
    let shipped = json_files("reports", Some("certificate.json"));
    assert!(shipped.len() >= 4);
    for p in shipped {
        let doc: Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
        assert_eq!(errors(&v, &doc), Vec::<String>::new(), "{}", p.display());
    }
    // A fresh certificate from a plan with a lasso and a repair.
    let text = std::fs::read_to_string("specs/paper-example-2.json").unwrap();
    let plan = swarmcheck::plan::load("x", &text).unwrap();
    let opts = swarmcheck::verify::Options { families: vec!["temporal".into(), "sync".into()], ..Default::default() };
    let cert = serde_json::to_value(swarmcheck::verify::verify(&plan, &"0".repeat(64), &opts).certificate).unwrap();
    assert_eq!(errors(&v, &cert), Vec::<String>::new());
    let mut bad = cert.clone();
    bad["obligations"][0]["verdict"] = Value::from("passed");
    assert!(!errors(&v, &bad).is_empty(), "the schema rejects an unknown verdict");
}
