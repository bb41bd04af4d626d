//! `recheck` confirms what the tool wrote and rejects a certificate with one
//! piece of evidence changed, for each family.

use crate::common;

use std::path::Path;

use crate::common::Env;
use serde_json::Value;
use swarmcheck::cert::model::Certificate;
use swarmcheck::recheck::{recheck, RecheckOutcome};
use swarmcheck::verify::Options;

struct Fixture {
    dir: tempfile::TempDir,
    plan: swarmcheck::plan::Plan,
    bytes: Vec<u8>,
    cert: Value,
}

fn fixture(path: &str) -> Fixture {
    let opts = Options { samples: 2000, simulation_runs: 2, ..Options::default() };
    let (dir, plan, bytes, v) = common::verify_into_temp(Path::new(path), &opts);
    let cert = serde_json::to_value(&v.certificate).unwrap();
    Fixture { dir, plan, bytes, cert }
}

fn failures(f: &Fixture, cert: &Value) -> Vec<(String, String)> {
    let c: Certificate = serde_json::from_value(cert.clone()).unwrap();
    let r = recheck(&c, &f.plan, &f.bytes, &Env(f.dir.path().to_path_buf()));
    r.items.into_iter().filter_map(|(w, c)| if let RecheckOutcome::Failed(m) = c { Some((w, m)) } else { None }).collect()
}

fn obligation<'a>(cert: &'a mut Value, id: &str) -> &'a mut Value {
    cert["obligations"].as_array_mut().unwrap().iter_mut().find(|o| o["id"] == id).unwrap_or_else(|| panic!("no {id}"))
}

fn assert_rejected(f: &Fixture, cert: &Value, id: &str) {
    let fails = failures(f, cert);
    assert!(fails.iter().any(|(w, _)| w == id), "expected {id} to fail the re-check, failures: {fails:?}");
}

#[test]
fn untouched_certificates_stand() {
    for p in ["specs/paper-example-1.json", "specs/paper-example-2-1.json"] {
        let f = fixture(p);
        assert!(failures(&f, &f.cert).is_empty(), "{p}: {:?}", failures(&f, &f.cert));
    }
}

#[test]
fn a_changed_lasso_state_is_rejected() {
    let f = fixture("specs/paper-example-1.json");
    let mut c = f.cert.clone();
    let o = obligation(&mut c, "temporal/swarm/swarm/3");
    let st = &mut o["evidence"]["lasso"]["cycle"][2]["groups"]["T13"];
    *st = serde_json::json!({ "at": "l0", "region": "G" });
    assert_rejected(&f, &c, "temporal/swarm/swarm/3");
    // A changed proposition list is caught too.
    let mut c = f.cert.clone();
    obligation(&mut c, "temporal/swarm/swarm/3")["evidence"]["lasso"]["prefix"][0]["true"] = serde_json::json!(["A"]);
    assert_rejected(&f, &c, "temporal/swarm/swarm/3");
}

#[test]
fn a_changed_state_count_of_the_deadlock_search_is_rejected() {
    let f = fixture("specs/paper-example-1.json");
    let mut c = f.cert.clone();
    let o = obligation(&mut c, "sync/swarm/deadlock");
    let n = o["method"]["states"].as_u64().unwrap();
    o["method"]["states"] = serde_json::json!(n + 1);
    assert_rejected(&f, &c, "sync/swarm/deadlock");
}

#[test]
fn a_moved_robot_of_a_capacity_placement_and_a_changed_distance_are_rejected() {
    let f = fixture("specs/paper-example-1.json");
    let mut c = f.cert.clone();
    obligation(&mut c, "geometry/capacity/swarm/A")["evidence"]["fit"]["placement"][1] =
        obligation(&mut f.cert.clone(), "geometry/capacity/swarm/A")["evidence"]["fit"]["placement"][0].clone();
    assert_rejected(&f, &c, "geometry/capacity/swarm/A");
    let mut c = f.cert.clone();
    obligation(&mut c, "geometry/goal-clearance/B")["evidence"]["wall_distance"] = serde_json::json!(0.5);
    assert_rejected(&f, &c, "geometry/goal-clearance/B");
}

#[test]
fn a_flipped_smt_verdict_and_an_edited_proof_script_are_rejected() {
    let f = fixture("specs/paper-example-1.json");
    let mut c = f.cert.clone();
    obligation(&mut c, "barrier/swarm/joint-feasibility")["verdict"] = serde_json::json!("proved");
    assert_rejected(&f, &c, "barrier/swarm/joint-feasibility");
    let script = Path::new(f.dir.path()).join("proofs/paper-example-1/swarm-decentralized-split.smt2");
    let text = std::fs::read_to_string(&script).unwrap();
    std::fs::write(&script, text.replacen("(assert", "(assert false)\n(assert", 1)).unwrap();
    assert_rejected(&f, &f.cert, "barrier/swarm/decentralized-split");
}

#[test]
fn a_changed_plan_is_rejected() {
    let mut f = fixture("specs/paper-example-2-1.json");
    f.bytes.push(b'\n');
    let fails = failures(&f, &f.cert);
    assert!(fails.iter().any(|(w, _)| w == "plan hash"), "{fails:?}");
}

#[test]
fn a_moved_obstacle_in_an_infeasibility_counterexample_is_rejected() {
    let f = fixture("specs/paper-example-1.json");
    let file = f.dir.path().join("counterexamples/paper-example-1/barrier-swarm-worst-case-feasible.json");
    let mut doc: Value = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    for c in doc["configurations"].as_array_mut().unwrap() {
        c["configuration"]["obstacles"][0]["position"] = serde_json::json!([0.2, 2.2]);
    }
    std::fs::write(&file, serde_json::to_string_pretty(&doc).unwrap()).unwrap();
    assert_rejected(&f, &f.cert, "barrier/swarm/worst-case/feasible");
}

/// Example 1's person reaches a robot that stopped because its QP had no
/// solution: the fallback's cost is re-derived (certificate, inputs, one
/// period replayed), and a stopped robot that "moves" in the file, or a
/// changed margin, is rejected.
#[test]
fn a_tampered_fallback_counterexample_is_rejected() {
    let f = fixture("specs/paper-example-1.json");
    let id = "barrier/swarm/worst-case/fallback";
    let file = f.dir.path().join("counterexamples/paper-example-1/barrier-swarm-worst-case-fallback.json");
    let text = std::fs::read_to_string(&file).unwrap();
    let doc: Value = serde_json::from_str(&text).unwrap();
    let c = &doc["configurations"][0];
    assert!(c["margin"].as_f64().unwrap() < 0.0 && c["recheck"]["confirmed"] == true, "{c}");
    let stopped = c["farkas"][0]["robot"].as_str().unwrap().to_string();
    let k = c["configuration"]["robots"].as_array().unwrap().iter().position(|r| r["name"] == stopped.as_str()).unwrap();
    assert_eq!(c["inputs"][k], serde_json::json!([0.0, 0.0]), "stop: the robot whose QP is infeasible stands");
    let mut moved = doc.clone();
    moved["configurations"][0]["inputs"][k] = serde_json::json!([0.1, 0.0]);
    std::fs::write(&file, serde_json::to_string_pretty(&moved).unwrap()).unwrap();
    assert_rejected(&f, &f.cert, id);
    let mut margin = doc.clone();
    margin["configurations"][0]["margin"] = serde_json::json!(-0.5);
    std::fs::write(&file, serde_json::to_string_pretty(&margin).unwrap()).unwrap();
    assert_rejected(&f, &f.cert, id);
}

/// A sampled check's strata must add up to its counts and carry the bounds
/// their own counts give.
#[test]
fn a_changed_stratum_count_or_bound_is_rejected() {
    let f = fixture("specs/paper-example-1.json");
    let id = "barrier/swarm/sampled/step-safe";
    let strata = obligation(&mut f.cert.clone(), id)["evidence"]["strata"].clone();
    assert_eq!(
        strata.as_array().unwrap().iter().map(|s| s["stratum"].as_str().unwrap().to_string()).collect::<Vec<_>>(),
        ["uniform", "walls-and-doorways", "region-edges", "contact"]
    );
    let mut moved = f.cert.clone();
    obligation(&mut moved, id)["evidence"]["strata"][3]["samples"] = serde_json::json!(1);
    assert_rejected(&f, &moved, id);
    let mut loose = f.cert.clone();
    obligation(&mut loose, id)["evidence"]["strata"][1]["bound"]["upper_bound"] = serde_json::json!(1e-9);
    assert_rejected(&f, &loose, id);
}

#[test]
fn a_changed_sample_count_is_rejected() {
    let f = fixture("specs/paper-example-2-1.json");
    let mut c = f.cert.clone();
    let o = obligation(&mut c, "barrier/swarm/sampled/step-safe");
    let n = o["evidence"]["bound"]["trials"].as_u64().unwrap();
    o["evidence"]["bound"]["trials"] = serde_json::json!(n * 10);
    assert_rejected(&f, &c, "barrier/swarm/sampled/step-safe");
}

#[test]
fn a_changed_simulation_count_is_rejected() {
    let f = fixture("specs/paper-example-2-1.json");
    let mut c = f.cert.clone();
    let o = obligation(&mut c, "simulation/swarm/collision-free");
    o["evidence"]["runs"] = serde_json::json!(200);
    assert_rejected(&f, &c, "simulation/swarm/collision-free");
    let mut c = f.cert.clone();
    let o = obligation(&mut c, "simulation/swarm/collision-free");
    o["evidence"]["bound"]["trials"] = serde_json::json!(200);
    assert_rejected(&f, &c, "simulation/swarm/collision-free");
}

#[test]
fn dropping_the_failures_and_claiming_certified_is_rejected() {
    let f = fixture("specs/paper-example-1.json");
    let mut c = f.cert.clone();
    c["obligations"].as_array_mut().unwrap().retain(|o| o["verdict"] != "refuted" && o["verdict"] != "inconclusive");
    c["verdict"] = serde_json::json!("certified");
    let fails = failures(&f, &c);
    assert!(fails.iter().any(|(w, _)| w == "obligation list"), "{fails:?}");
}

#[test]
fn a_swarm_formula_lasso_read_over_one_group_is_rejected() {
    // Forge a refutation of a holding swarm conjunct by reading one group's regions only.
    let f = fixture("specs/paper-example-1.json");
    let mut c = f.cert.clone();
    let lasso = obligation(&mut c, "temporal/swarm/swarm/3")["evidence"]["lasso"].clone();
    let o = obligation(&mut c, "temporal/swarm/swarm/1");
    o["verdict"] = serde_json::json!("refuted");
    o["evidence"]["lasso"] = lasso;
    o["evidence"]["group"] = serde_json::json!("T11");
    assert_rejected(&f, &c, "temporal/swarm/swarm/1");
}

#[test]
fn verdicts_that_contradict_their_own_evidence_are_rejected() {
    let f = fixture("specs/paper-example-1.json");
    let mut c = f.cert.clone();
    obligation(&mut c, "barrier/swarm/sampled/step-safe")["verdict"] = serde_json::json!("holds");
    assert_rejected(&f, &c, "barrier/swarm/sampled/step-safe");
    let mut c = f.cert.clone();
    obligation(&mut c, "geometry/adjacency/swarm/T11")["verdict"] = serde_json::json!("refuted");
    assert_rejected(&f, &c, "geometry/adjacency/swarm/T11");
    let mut c = f.cert.clone();
    obligation(&mut c, "geometry/capacity/swarm/G")["evidence"]["demand"] = serde_json::json!(3);
    assert_rejected(&f, &c, "geometry/capacity/swarm/G");
}

#[test]
fn a_run_restricted_with_only_is_never_certified() {
    let (_, plan) = common::load_file(&common::spec_path("paper-example-2-1"));
    let v = common::verify_plan(&plan, &common::only(&[swarmcheck::cert::model::Family::Geometry]));
    assert_eq!(serde_json::to_value(v.certificate.verdict).unwrap(), "inconclusive");
    assert!(v.certificate.warnings.iter().any(|w| w.contains("only some families")));
}

#[test]
fn a_statistical_verdict_above_the_certificates_threshold_is_rejected() {
    let f = fixture("specs/paper-example-2-1.json");
    // The fixture samples 2000 configurations: bound 2.3e-3, above the default 1e-3,
    // so the sampled checks are inconclusive; claiming statistical is refused.
    let mut c = f.cert.clone();
    let o = obligation(&mut c, "barrier/swarm/sampled/step-safe");
    assert_eq!(o["verdict"], "inconclusive");
    assert_eq!(o["reason"]["kind"], "evidence-too-weak");
    o["verdict"] = serde_json::json!("statistical");
    o.as_object_mut().unwrap().remove("reason");
    assert_rejected(&f, &c, "barrier/swarm/sampled/step-safe");
}

/// A shipped plan changed by `edit`, written to a temporary file and verified (barrier family only).
fn edited_fixture(spec: &str, edit: impl Fn(&mut Value)) -> (tempfile::TempDir, Fixture) {
    let mut plan: Value = serde_json::from_str(&std::fs::read_to_string(spec).unwrap()).unwrap();
    edit(&mut plan);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("edited.json");
    std::fs::write(&path, serde_json::to_string_pretty(&plan).unwrap()).unwrap();
    let opts = Options { samples: 2000, families: vec![swarmcheck::cert::model::Family::Barrier], ..Options::default() };
    let (out, plan, bytes, v) = common::verify_into_temp(&path, &opts);
    let cert = serde_json::to_value(&v.certificate).unwrap();
    (dir, Fixture { dir: out, plan, bytes, cert })
}

#[test]
fn half_second_periods_with_gamma_1000_refute_step_safety_and_a_tampered_script_is_rejected() {
    let (_plan_dir, f) = edited_fixture("specs/paper-example-2-1.json", |p| {
        p["robots"]["gamma"] = serde_json::json!(1000.0);
        p["controller"]["dt"] = serde_json::json!(0.5);
    });
    let step = f.cert["obligations"].as_array().unwrap().iter().find(|o| o["id"] == "barrier/swarm/step-safe").unwrap().clone();
    assert_eq!(step["verdict"], "refuted", "{step}");
    let explanation = step["evidence"]["answer"]["explanation"].as_str().unwrap();
    assert!(
        explanation.contains("robot at (0, 0)") && explanation.contains("replayed") && explanation.contains("< D_s = 0.15"),
        "{explanation}"
    );
    assert!(failures(&f, &f.cert).is_empty(), "{:?}", failures(&f, &f.cert));
    let script = f.dir.path().join("proofs/paper-example-2-1/swarm-step-safe.smt2");
    let text = std::fs::read_to_string(&script).unwrap();
    std::fs::write(&script, text.replace("(* 0.5 ", "(* 0.05 ")).unwrap();
    assert_rejected(&f, &f.cert, "barrier/swarm/step-safe");
}

#[test]
fn a_linf_obstacle_proves_its_deployed_row_and_keeps_the_printed_row_as_a_finding() {
    let (_plan_dir, f) = edited_fixture("specs/paper-example-1.json", |p| {
        p["dynamic_obstacles"][0]["speed_norm"] = serde_json::json!("linf");
    });
    let obligations = f.cert["obligations"].as_array().unwrap();
    let soundness = obligations.iter().find(|o| o["id"] == "barrier/swarm/obstacle-soundness/person").unwrap();
    assert_eq!(soundness["verdict"], "proved", "{soundness}");
    assert!(soundness["claim"].as_str().unwrap().contains("||dp||_1 beta"));
    assert!(obligations.iter().all(|o| !o["id"].as_str().unwrap().contains("reference-row")));
    let findings = f.cert["findings"].as_array().expect("findings");
    assert_eq!(findings.len(), 2);
    assert_eq!(findings[0]["id"], "barrier/swarm/reference-row/person");
    assert_eq!(findings[1]["id"], "barrier/swarm/generic-joint-feasibility");
    assert_eq!(findings[0]["verdict"], "refuted");
    assert!(findings[0]["evidence"]["answer"]["model"].is_object());
    assert!(failures(&f, &f.cert).is_empty(), "{:?}", failures(&f, &f.cert));
    // A finding flipped to proved, or dropped, does not stand.
    let mut flipped = f.cert.clone();
    flipped["findings"][0]["verdict"] = serde_json::json!("proved");
    assert_rejected(&f, &flipped, "barrier/swarm/reference-row/person");
    let mut dropped = f.cert.clone();
    dropped.as_object_mut().unwrap().remove("findings");
    assert_rejected(&f, &dropped, "findings list");
}

#[test]
fn a_joint_infeasibility_of_a_centralized_team_is_certified_and_a_forged_certificate_is_rejected() {
    // Example 2 (centralized) with a person: some samples are infeasible only jointly.
    let (_plan_dir, f) = edited_fixture("specs/paper-example-2.json", |p| {
        p["dynamic_obstacles"] = serde_json::json!([{ "name": "person", "max_speed": 0.15 }]);
    });
    let feasible = f.cert["obligations"].as_array().unwrap().iter().find(|o| o["id"] == "barrier/swarm/sampled/feasible").unwrap().clone();
    assert_eq!(feasible["verdict"], "refuted");
    assert_eq!(feasible["evidence"]["undecided"], 0, "every sample decided: {feasible}");
    let path = f.dir.path().join("counterexamples/paper-example-2/barrier-swarm-sampled-feasible.json");
    let mut doc: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let k = doc["configurations"]
        .as_array()
        .unwrap()
        .iter()
        .position(|c| c.get("joint_farkas").is_some())
        .expect("a joint certificate is listed");
    assert!(doc["configurations"][k]["joint_farkas"]["terms"].as_array().unwrap().iter().any(|t| t["row"] == "pair"));
    assert!(failures(&f, &f.cert).is_empty(), "{:?}", failures(&f, &f.cert));
    // Without its pair rows the combination proves nothing.
    doc["configurations"][k]["joint_farkas"]["terms"].as_array_mut().unwrap().retain(|t| t["row"] != "pair");
    std::fs::write(&path, serde_json::to_string_pretty(&doc).unwrap()).unwrap();
    assert_rejected(&f, &f.cert, "barrier/swarm/sampled/feasible");
}

#[test]
fn the_report_draws_each_infeasibility_counterexample_on_the_workspace() {
    for (spec, edit) in [
        ("specs/paper-example-1.json", serde_json::json!({ "name": "person", "max_speed": 0.1, "speed_norm": "linf" })),
        ("specs/paper-example-2.json", serde_json::json!({ "name": "person", "max_speed": 0.15 })),
    ] {
        let (_plan_dir, f) = edited_fixture(spec, |p| p["dynamic_obstacles"] = serde_json::json!([edit.clone()]));
        let name = f.plan.name.clone();
        let html = std::fs::read_to_string(f.dir.path().join(format!("reports/{name}/report.html"))).unwrap();
        // The sections' drawings (the first screen repeats the first cause's one above the summary).
        let sections = &html[html.find("<h2>Summary</h2>").unwrap()..];
        let drawings: Vec<&str> = sections.split("<svg class=\"cex\"").skip(1).map(|d| d.split("</svg>").next().unwrap()).collect();
        // sampled/feasible and worst-case/feasible are refuted with certificates: one drawing each,
        // and so is each refuted fallback obligation (its configurations carry the certificates
        // that made the fallback run, drawn with the inputs that ran).
        let refuted = |what: &str| {
            f.cert["obligations"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|o| o["verdict"] == "refuted" && o["id"].as_str().unwrap().ends_with(what))
                .count()
        };
        assert_eq!(refuted("/feasible"), 2, "{spec}");
        // joint-feasibility is refuted by a configuration of the plan, drawn too.
        assert_eq!(refuted("/joint-feasibility"), 1, "{spec}");
        assert_eq!(drawings.len(), refuted("/feasible") + refuted("/fallback") + refuted("/joint-feasibility"), "{spec}");
        for d in drawings {
            assert!(d.contains("class=\"obstacle\"") && d.contains("class=\"robot\"") && d.contains("class=\"row\""), "{spec}: {d}");
        }
    }
}
