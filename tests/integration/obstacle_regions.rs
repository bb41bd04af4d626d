//! Joint feasibility with a moving obstacle is decided on the plan's map
//! and the regions the plan says the obstacle stays in:
//! a person kept in a lobby 0.5 m from the robots' rooms and their doorway
//! is certified; the same person anywhere is refuted by a configuration of
//! the plan (a robot between the person and a wall), drawn in the report and
//! re-checked; a person in the robots' own region, in the middle of a room,
//! can pin a robot against the region's edge, which keeps the robot in it.

use crate::common;

use std::path::Path;

use crate::common::Env;
use serde_json::Value;
use swarmcheck::cert::model::{Certificate, Overall};
use swarmcheck::recheck::{recheck, RecheckOutcome};
use swarmcheck::verify::Options;

struct Run {
    _plan_dir: tempfile::TempDir,
    out: tempfile::TempDir,
    plan: swarmcheck::plan::Plan,
    bytes: Vec<u8>,
    cert: Value,
}

/// Verifies the fixture `tests/data/obstacles/<name>.json` changed by
/// `edit`, every family, with 5,000 samples and 4 runs (enough to refute,
/// not to certify).
fn run(name: &str, edit: impl Fn(&mut Value)) -> Run {
    run_with(name, edit, &Options { samples: 5000, simulation_runs: 4, ..Options::default() })
}

fn run_with(name: &str, edit: impl Fn(&mut Value), opts: &Options) -> Run {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/data/obstacles/{name}.json"));
    let mut plan: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    edit(&mut plan);
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join(format!("{name}.json"));
    std::fs::write(&file, serde_json::to_string_pretty(&plan).unwrap()).unwrap();
    let (out, plan, bytes, v) = common::verify_into_temp(&file, opts);
    let cert = serde_json::to_value(&v.certificate).unwrap();
    Run { _plan_dir: dir, out, plan, bytes, cert }
}

fn obligation<'a>(cert: &'a Value, id: &str) -> &'a Value {
    cert["obligations"].as_array().unwrap().iter().find(|o| o["id"] == id).unwrap_or_else(|| panic!("no {id}"))
}

fn failures(r: &Run, cert: &Value) -> Vec<(String, String)> {
    let c: Certificate = serde_json::from_value(cert.clone()).unwrap();
    let out = recheck(&c, &r.plan, &r.bytes, &Env(r.out.path().to_path_buf()));
    out.items.into_iter().filter_map(|(w, c)| if let RecheckOutcome::Failed(m) = c { Some((w, m)) } else { None }).collect()
}

const JOINT: &str = "barrier/t/joint-feasibility";

#[test]
fn a_person_kept_in_the_lobby_is_certified() {
    // The default settings, as `swarmcheck verify` runs them.
    let r = run_with("lobby", |_| {}, &Options::default());
    let c: Certificate = serde_json::from_value(r.cert.clone()).unwrap();
    assert_eq!(
        c.verdict,
        Overall::Certified,
        "{:#?}",
        c.obligations.iter().filter(|o| o.verdict.as_str() != "proved").map(|o| (&o.id, o.verdict)).collect::<Vec<_>>()
    );
    let joint = obligation(&r.cert, JOINT);
    assert_eq!(joint["verdict"], "proved");
    let assumptions = joint["method"]["assumptions"].as_array().unwrap();
    let text = assumptions[0].as_str().unwrap();
    assert!(text.contains("inside regions L") && text.contains("beyond its reach 0.250 m"), "{text}");
    // The map-free statement stays a finding, refuted.
    let findings = r.cert["findings"].as_array().unwrap();
    assert!(findings.iter().any(|f| f["id"] == "barrier/t/generic-joint-feasibility" && f["verdict"] == "refuted"), "{findings:?}");
    let report = std::fs::read_to_string(r.out.path().join("reports/lobby/report.md")).unwrap();
    assert!(report.contains("inside regions L (stated by the plan)"), "the report prints the assumption");
    assert!(failures(&r, &r.cert).is_empty(), "{:?}", failures(&r, &r.cert));
}

#[test]
fn the_same_person_anywhere_is_refuted_by_a_configuration_of_the_plan() {
    let r = run("lobby", |p| {
        p["dynamic_obstacles"][0].as_object_mut().unwrap().remove("regions");
    });
    let joint = obligation(&r.cert, JOINT);
    assert_eq!(joint["verdict"], "refuted", "{joint}");
    let realized = joint["evidence"]["realized"].as_str().expect("a configuration of the plan").to_string();
    assert_eq!(realized, "counterexamples/lobby/barrier-t-sampled-feasible.json");
    assert!(joint["files"].as_array().unwrap().iter().any(|f| f == &Value::from(realized.clone())));
    // The configuration is in the plan's rectangle, with a Farkas certificate.
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(r.out.path().join(&realized)).unwrap()).unwrap();
    let first = &doc["configurations"][0];
    assert!(!first["farkas"].as_array().unwrap().is_empty());
    for p in first["configuration"]["robots"].as_array().unwrap().iter().chain(first["configuration"]["obstacles"].as_array().unwrap()) {
        let (x, y) = (p["position"][0].as_f64().unwrap(), p["position"][1].as_f64().unwrap());
        assert!((0.0..=6.0).contains(&x) && (0.0..=3.0).contains(&y), "{p}");
    }
    // Drawn in the report, under the obligation.
    let html = std::fs::read_to_string(r.out.path().join("reports/lobby/report.html")).unwrap();
    let section = html.split("id=\"barrier-t-joint-feasibility\"").nth(1).unwrap().split("<h2").next().unwrap();
    assert!(section.contains("<svg class=\"cex\""), "the configuration is drawn");
    assert!(failures(&r, &r.cert).is_empty(), "{:?}", failures(&r, &r.cert));
    // Without its configuration, or with one that is not an infeasible QP, the refutation does not stand.
    let mut bare = r.cert.clone();
    let k = bare["obligations"].as_array().unwrap().iter().position(|o| o["id"] == JOINT).unwrap();
    bare["obligations"][k]["evidence"].as_object_mut().unwrap().remove("realized");
    assert!(failures(&r, &bare).iter().any(|(w, _)| w == JOINT));
    let mut other = r.cert.clone();
    other["obligations"][k]["evidence"]["realized"] = Value::from("counterexamples/lobby/barrier-t-sampled-fallback.json");
    assert!(failures(&r, &other).iter().any(|(w, _)| w == JOINT));
    // A configuration the plan does not allow (the person 5 cm from the robot, inside D_s) does not stand either.
    let file = r.out.path().join(&realized);
    let mut forged = doc.clone();
    let robot = forged["configurations"][0]["configuration"]["robots"][0]["position"].clone();
    let x = robot[0].as_f64().unwrap();
    forged["configurations"][0]["configuration"]["obstacles"][0]["position"] = serde_json::json!([x + 0.05, robot[1]]);
    std::fs::write(&file, serde_json::to_string_pretty(&forged).unwrap()).unwrap();
    let fails = failures(&r, &r.cert);
    assert!(fails.iter().any(|(w, m)| w == JOINT && m.contains("starts with h")), "{fails:?}");
}

#[test]
fn a_person_in_the_robots_own_region_pins_one_robot_against_its_edge_and_one_of_two() {
    // P lies in the middle of the room, floor in no region around it: its
    // edges are the robots' virtual walls, and the person, who may be
    // anywhere in P, can press a robot against one. (Before the virtual
    // walls followed the frame's own area, a lone robot was proved safe here
    // because nothing kept it in P: the person pushed it out.)
    let one = run("middle-of-the-room", |_| {});
    let joint = obligation(&one.cert, JOINT);
    assert_eq!(joint["verdict"], "refuted", "{joint}");
    assert!(joint["evidence"]["realized"].is_string(), "a sampled configuration of the plan realizes it: {joint}");
    let text = joint["method"]["assumptions"][0].as_str().unwrap().to_string();
    assert!(text.contains("h >= 0.000 m"), "{text}");
    assert!(failures(&one, &one.cert).is_empty(), "{:?}", failures(&one, &one.cert));
    let two = run("middle-of-the-room", |p| p["teams"][0]["groups"][0]["robots"] = Value::from(2));
    let joint = obligation(&two.cert, JOINT);
    assert_eq!(joint["verdict"], "refuted", "{joint}");
    assert!(joint["evidence"]["realized"].is_string());
    assert!(failures(&two, &two.cert).is_empty(), "{:?}", failures(&two, &two.cert));
}

#[test]
fn a_person_faster_than_the_robots_is_harmless_only_where_the_map_keeps_it_away() {
    // beta 0.3 > alpha 0.2: the reference's feasibility argument needs beta <= alpha.
    let barrier = Options { samples: 2000, families: vec![swarmcheck::cert::model::Family::Barrier], ..Options::default() };
    let fast = |p: &mut Value| p["dynamic_obstacles"][0]["max_speed"] = Value::from(0.3);
    let kept = run_with("lobby", fast, &barrier);
    let bound = obligation(&kept.cert, "barrier/t/feasibility-bound");
    assert_eq!(bound["verdict"], "proved", "{bound}");
    assert!(bound["method"]["assumptions"][0].as_str().unwrap().contains("left out of the query"), "{bound}");
    assert_eq!(obligation(&kept.cert, JOINT)["verdict"], "proved");
    // step-safe leaves the far person out too: it can never come within D_s.
    let step = obligation(&kept.cert, "barrier/t/step-safe");
    assert_eq!(step["verdict"], "proved");
    assert!(!step["claim"].as_str().unwrap().contains("person"), "{step}");
    assert!(step["method"]["assumptions"].as_array().unwrap().iter().any(|a| a.as_str().unwrap().contains("its h stays above 0")));
    assert!(failures(&kept, &kept.cert).is_empty(), "{:?}", failures(&kept, &kept.cert));
    let anywhere = run_with(
        "lobby",
        |p| {
            fast(p);
            p["dynamic_obstacles"][0].as_object_mut().unwrap().remove("regions");
        },
        &barrier,
    );
    assert_eq!(obligation(&anywhere.cert, "barrier/t/feasibility-bound")["verdict"], "refuted");
    assert!(obligation(&anywhere.cert, "barrier/t/step-safe")["claim"].as_str().unwrap().contains("person"));
}
