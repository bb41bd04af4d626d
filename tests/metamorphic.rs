//! Metamorphic checks: changes of a plan that mean nothing physically change
//! no verdict. Here, on every specs/ plan, for the exhaustive families
//! (geometry, temporal, sync): translating the whole workspace, and
//! renaming every group (obligation ids follow the new names).

mod common;

use serde_json::Value;
use swarmcheck::cert::model::{Family, Verdict};

/// Every `[x, y]` pair of numbers under `v`, shifted.
fn translate(v: &mut Value, dx: f64, dy: f64) {
    match v {
        Value::Array(a) if a.len() == 2 && a.iter().all(Value::is_number) => {
            let (x, y) = (a[0].as_f64().unwrap(), a[1].as_f64().unwrap());
            *v = serde_json::json!([x + dx, y + dy]);
        }
        Value::Array(a) => a.iter_mut().for_each(|x| translate(x, dx, dy)),
        Value::Object(o) => o.values_mut().for_each(|x| translate(x, dx, dy)),
        _ => {}
    }
}

fn verdicts(text: &str) -> Vec<(String, Verdict)> {
    let plan = common::plan_from(text);
    let v = common::verify_plan(&plan, &common::only(&[Family::Geometry, Family::Temporal, Family::Sync]));
    v.certificate.obligations.into_iter().map(|o| (o.id, o.verdict)).collect()
}

#[test]
fn translating_the_workspace_changes_no_verdict() {
    for path in common::spec_paths() {
        let text = std::fs::read_to_string(&path).unwrap();
        let mut v: Value = serde_json::from_str(&text).unwrap();
        translate(&mut v["workspace"], 16.0, -8.0);
        if v.get("roadmap").is_some() {
            translate(&mut v["roadmap"]["nodes"], 16.0, -8.0);
        }
        assert_eq!(verdicts(&text), verdicts(&v.to_string()), "{}", path.display());
    }
}

#[test]
fn renaming_the_groups_changes_no_verdict() {
    for path in common::spec_paths() {
        let text = std::fs::read_to_string(&path).unwrap();
        let mut v: Value = serde_json::from_str(&text).unwrap();
        let mut renames = Vec::new();
        for team in v["teams"].as_array_mut().unwrap() {
            for g in team["groups"].as_array_mut().unwrap() {
                let old = g["name"].as_str().unwrap().to_string();
                let new = format!("Renamed_{old}");
                g["name"] = Value::from(new.clone());
                renames.push((old, new));
            }
        }
        let expected: Vec<(String, Verdict)> = verdicts(&text)
            .into_iter()
            .map(|(id, verdict)| {
                let id = renames.iter().fold(id, |id, (old, new)| {
                    if id.ends_with(&format!("/{old}")) {
                        format!("{}{new}", &id[..id.len() - old.len()])
                    } else {
                        id
                    }
                });
                (id, verdict)
            })
            .collect();
        assert_eq!(expected, verdicts(&v.to_string()), "{}", path.display());
    }
}
