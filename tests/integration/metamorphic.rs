//! Metamorphic checks: changes of a plan that mean nothing physically change
//! no verdict. On every specs/ plan, for the exhaustive families (geometry,
//! temporal, sync): translating the whole workspace, rotating it by a
//! quarter turn, renaming every group and every region (obligation ids
//! follow the new names), and listing each team's groups in reverse order.
//! For every family, barrier and simulation included: scaling every length
//! and speed by 2 and gamma by 1/4 (so gamma h^3 scales like a speed; 2 is
//! exact in binary floating point, so the scaled plan's numbers are exactly
//! the original's, doubled), with the sampled and simulated counts equal
//! too.

use crate::common;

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

/// Every `[x, y]` pair of numbers under `v`, turned a quarter turn about the origin.
fn rotate(v: &mut Value) {
    match v {
        Value::Array(a) if a.len() == 2 && a.iter().all(Value::is_number) => {
            let (x, y) = (a[0].as_f64().unwrap(), a[1].as_f64().unwrap());
            *v = serde_json::json!([-y, x]);
        }
        Value::Array(a) => a.iter_mut().for_each(rotate),
        Value::Object(o) => o.values_mut().for_each(rotate),
        _ => {}
    }
}

/// Every number under `v` times `k` (points and lengths).
fn scale_all(v: &mut Value, k: f64) {
    match v {
        Value::Number(n) => *v = serde_json::json!(n.as_f64().unwrap() * k),
        Value::Array(a) => a.iter_mut().for_each(|x| scale_all(x, k)),
        Value::Object(o) => o.values_mut().for_each(|x| scale_all(x, k)),
        _ => {}
    }
}

fn scale_field(v: &mut Value, key: &str, k: f64) {
    if let Some(x) = v.get(key).and_then(Value::as_f64) {
        v[key] = serde_json::json!(x * k);
    }
}

fn verdicts(text: &str) -> Vec<(String, Verdict)> {
    let plan = common::plan_from(text);
    let v = common::verify_plan(&plan, &common::only(&[Family::Geometry, Family::Temporal, Family::Sync]));
    v.certificate.obligations.into_iter().map(|o| (o.id.to_string(), o.verdict)).collect()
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

#[test]
fn a_quarter_turn_of_the_workspace_changes_no_verdict() {
    for path in common::spec_paths() {
        let text = std::fs::read_to_string(&path).unwrap();
        let mut v: Value = serde_json::from_str(&text).unwrap();
        rotate(&mut v["workspace"]);
        if v.get("roadmap").is_some() {
            rotate(&mut v["roadmap"]["nodes"]);
        }
        assert_eq!(verdicts(&text), verdicts(&v.to_string()), "{}", path.display());
    }
}

#[test]
fn listing_the_groups_in_another_order_changes_no_verdict() {
    let sorted = |mut v: Vec<(String, Verdict)>| {
        v.sort_by(|a, b| a.0.cmp(&b.0));
        v
    };
    for path in common::spec_paths() {
        let text = std::fs::read_to_string(&path).unwrap();
        let mut v: Value = serde_json::from_str(&text).unwrap();
        for team in v["teams"].as_array_mut().unwrap() {
            team["groups"].as_array_mut().unwrap().reverse();
        }
        assert_eq!(sorted(verdicts(&text)), sorted(verdicts(&v.to_string())), "{}", path.display());
    }
}

/// The formula with every atom renamed, as swarmcheck prints formulas.
fn rename_atoms(text: &str, new: &dyn Fn(&str) -> String) -> String {
    fn go(f: &swarmcheck::ltl::Formula, new: &dyn Fn(&str) -> String) -> swarmcheck::ltl::Formula {
        use swarmcheck::ltl::Formula::*;
        let b = |g: &swarmcheck::ltl::Formula| Box::new(go(g, new));
        match f {
            True => True,
            False => False,
            Atom(a) => Atom(new(a)),
            Not(a) => Not(b(a)),
            Next(a) => Next(b(a)),
            Finally(a) => Finally(b(a)),
            Globally(a) => Globally(b(a)),
            And(x, y) => And(b(x), b(y)),
            Or(x, y) => Or(b(x), b(y)),
            Implies(x, y) => Implies(b(x), b(y)),
            Equiv(x, y) => Equiv(b(x), b(y)),
            Until(x, y) => Until(b(x), b(y)),
            Release(x, y) => Release(b(x), b(y)),
            WeakUntil(x, y) => WeakUntil(b(x), b(y)),
            StrongRelease(x, y) => StrongRelease(b(x), b(y)),
        }
    }
    go(&swarmcheck::ltl::parse(text).unwrap(), new).to_string()
}

#[test]
fn renaming_the_regions_changes_no_verdict() {
    let new = |r: &str| format!("zone_{r}");
    for path in common::spec_paths() {
        let text = std::fs::read_to_string(&path).unwrap();
        let mut v: Value = serde_json::from_str(&text).unwrap();
        let old: Vec<String> = v["workspace"]["regions"].as_object().unwrap().keys().cloned().collect();
        let regions = std::mem::take(v["workspace"]["regions"].as_object_mut().unwrap());
        for (name, r) in regions {
            v["workspace"]["regions"][new(&name)] = r;
        }
        if let Some(adj) = v["workspace"].get_mut("adjacency").and_then(Value::as_array_mut) {
            for pair in adj {
                for r in pair.as_array_mut().unwrap() {
                    *r = Value::from(new(r.as_str().unwrap()));
                }
            }
        }
        let rename_formula = |f: &mut Value| *f = Value::from(rename_atoms(f.as_str().unwrap(), &new));
        if v.get("spec").is_some() {
            rename_formula(&mut v["spec"]);
        }
        for team in v["teams"].as_array_mut().unwrap() {
            rename_formula(&mut team["spec"]["swarm"]);
            if let Some(rs) = team["spec"].get_mut("robot").and_then(Value::as_array_mut) {
                rs.iter_mut().for_each(rename_formula);
            }
            for g in team["groups"].as_array_mut().unwrap() {
                if let Some(run) = g.get("run").and_then(Value::as_str) {
                    // A run's words are REGION, REGION* or REGION*LABEL, between blanks, `->` and `;`.
                    let words: Vec<String> = run
                        .split(' ')
                        .map(|w| {
                            let (r, rest) = w.split_at(w.find('*').unwrap_or(w.len()));
                            if old.iter().any(|o| o == r) {
                                format!("{}{rest}", new(r))
                            } else {
                                w.to_string()
                            }
                        })
                        .collect();
                    g["run"] = Value::from(words.join(" "));
                }
                if let Some(states) = g.get_mut("lts").and_then(|l| l.get_mut("states")).and_then(Value::as_object_mut) {
                    for st in states.values_mut() {
                        let r = st["region"].as_str().unwrap().to_string();
                        st["region"] = Value::from(new(&r));
                    }
                }
            }
        }
        let expected: Vec<(String, Verdict)> = verdicts(&text)
            .into_iter()
            .map(|(id, verdict)| match old.iter().find(|r| id.ends_with(&format!("/{r}"))) {
                Some(r) if id.starts_with("geometry/goal-clearance/") || id.starts_with("geometry/capacity/") => {
                    (format!("{}{}", &id[..id.len() - r.len()], new(r)), verdict)
                }
                _ => (id, verdict),
            })
            .collect();
        assert_eq!(expected, verdicts(&v.to_string()), "{}", path.display());
    }
}

/// Every family, with few samples and runs (the counts are compared, not the policy's gate).
fn everything(text: &str) -> Vec<(String, Verdict, Option<String>, Vec<u64>)> {
    let plan = common::plan_from(text);
    let opts = swarmcheck::verify::Options { samples: 3000, simulation_runs: 3, ..Default::default() };
    let v = common::verify_plan(&plan, &opts);
    v.certificate
        .obligations
        .into_iter()
        .map(|o| {
            use swarmcheck::cert::evidence::Evidence;
            let counts = match &o.evidence {
                Evidence::Sampled(e) => vec![e.samples, e.failures, e.undecided, e.bound.trials],
                Evidence::Simulation(e) => vec![e.runs, e.bound.trials, e.bound.failures],
                _ => Vec::new(),
            };
            (o.id.to_string(), o.verdict, o.reason.map(|r| format!("{:?}", r.kind)), counts)
        })
        .collect()
}

#[test]
#[ignore = "slow: the second step of .ci/run runs it, cargo test --locked -- --ignored"]
fn doubling_lengths_and_speeds_and_quartering_gamma_changes_no_verdict_of_any_family() {
    for path in common::spec_paths() {
        let text = std::fs::read_to_string(&path).unwrap();
        let mut v: Value = serde_json::from_str(&text).unwrap();
        for key in ["boundary", "regions", "walls", "discs"] {
            if let Some(x) = v["workspace"].get_mut(key) {
                scale_all(x, 2.0);
            }
        }
        if v.get("roadmap").is_some() {
            scale_all(&mut v["roadmap"]["nodes"], 2.0);
        }
        scale_field(&mut v["robots"], "safety_distance", 2.0);
        scale_field(&mut v["robots"], "max_speed", 2.0);
        scale_field(&mut v["robots"], "gamma", 0.25);
        scale_field(&mut v["robots"], "position_error", 2.0);
        scale_field(&mut v["controller"], "sensing_radius", 2.0);
        // A robot model's lengths, speeds and accelerations double; its
        // angular limits and the latency, in time, stay.
        let mut team_models: Vec<Value> = v["teams"].as_array().unwrap().iter().map(|t| t["model"].clone()).collect();
        for m in std::iter::once(&mut v["robots"]["model"]).chain(team_models.iter_mut()) {
            for key in ["projection_distance", "body_radius", "wheel_radius", "axle_length", "max_linear", "max_acceleration"] {
                scale_field(m, key, 2.0);
            }
        }
        for (t, m) in v["teams"].as_array_mut().unwrap().iter_mut().zip(team_models) {
            if !m.is_null() {
                t["model"] = m;
            }
        }
        for o in v.get_mut("dynamic_obstacles").and_then(Value::as_array_mut).into_iter().flatten() {
            scale_field(o, "max_speed", 2.0);
        }
        for t in v["teams"].as_array_mut().unwrap() {
            scale_field(t, "max_speed", 2.0);
        }
        assert_eq!(everything(&text), everything(&v.to_string()), "{}", path.display());
    }
}
