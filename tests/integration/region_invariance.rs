//! Plans whose regions leave floor in no region, and the capacity arrival
//! needs: the verdicts are ones the tool's own closed loop does not
//! contradict (`simulation/<team>/consistency` holds on each), and a forged
//! contradiction is refuted, with exit status 1 from `recheck`.
//!
//! Fixtures in `tests/data/regions/`: an L-shaped region in a square room,
//! a fast cart kept in a bay beside unclaimed floor, two regions in an open
//! hall with a person anywhere, a 0.3 m corridor asked to hold nine robots,
//! and a 0.20 m corridor with `D_s` 0.12.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common::Env;
use swarmcheck::cert::evidence::{CapacityFit, Evidence};
use swarmcheck::cert::model::{Certificate, Overall, Verdict};
use swarmcheck::recheck::{recheck, RecheckOutcome};
use swarmcheck::verify::{Options, Verification};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/regions").join(format!("{name}.json"))
}

fn run(name: &str) -> (tempfile::TempDir, swarmcheck::plan::Plan, Vec<u8>, Verification) {
    let opts = Options { samples: 20_000, ..Options::default() };
    common::verify_into_temp(&fixture(name), &opts)
}

fn failures(v: &Verification) -> impl Fn(&str) -> u64 + '_ {
    move |id: &str| match &common::obligation(&v.certificate.obligations, id).evidence {
        Evidence::Simulation(s) => s.bound.failures,
        Evidence::Sampled(s) => s.bound.failures,
        e => panic!("{id}: {e:?}"),
    }
}

/// The certificate stands under `recheck`.
fn stands(dir: &Path, plan: &swarmcheck::plan::Plan, bytes: &[u8], c: &Certificate) {
    let r = recheck(c, plan, bytes, &Env(dir.to_path_buf()));
    let failed: Vec<_> = r.items.iter().filter(|(_, o)| matches!(o, RecheckOutcome::Failed(_))).collect();
    assert!(failed.is_empty(), "{failed:?}");
}

#[test]
fn an_l_shaped_region_keeps_its_robot_out_of_the_notch() {
    let (dir, plan, bytes, v) = run("l-shape");
    let obs = &v.certificate.obligations;
    let f = failures(&v);
    assert_eq!(common::verdict(obs, "barrier/t/sampled/region-invariant"), Verdict::Statistical);
    assert_eq!(f("simulation/t/region-invariance"), 0, "the simulated robot stays in A");
    assert_eq!(common::verdict(obs, "simulation/t/consistency"), Verdict::Holds);
    assert_eq!(v.certificate.verdict, Overall::Certified);
    let coverage = v.certificate.findings.iter().find(|o| o.id.to_string() == "geometry/coverage").expect("the coverage finding");
    let Evidence::Coverage(c) = &coverage.evidence else { panic!("{:?}", coverage.evidence) };
    assert!((c.uncovered_area - 1.96).abs() < 1e-6 && c.stretches.len() == 2, "{c:?}");
    stands(dir.path(), &plan, &bytes, &v.certificate);
}

#[test]
fn a_fast_cart_in_a_bay_stays_out_of_the_proofs_and_the_loop_agrees() {
    let (dir, plan, bytes, v) = run("notch-cart");
    let obs = &v.certificate.obligations;
    for id in ["barrier/t/feasibility-bound", "barrier/t/joint-feasibility", "barrier/t/step-safe"] {
        assert_eq!(common::verdict(obs, id), Verdict::Proved, "{id}");
    }
    let f = failures(&v);
    for id in ["simulation/t/region-invariance", "simulation/t/qp-feasible", "simulation/t/collision-free"] {
        assert_eq!(f(id), 0, "{id}: the robots do not cut through the unclaimed floor towards the cart");
    }
    assert_eq!(common::verdict(obs, "simulation/t/consistency"), Verdict::Holds);
    let joint = common::obligation(obs, "barrier/t/joint-feasibility");
    assert!(
        joint.method.assumptions.iter().any(|a| a.contains("frame's area") && a.contains("step-safe")),
        "{:?}",
        joint.method.assumptions
    );
    stands(dir.path(), &plan, &bytes, &v.certificate);
}

#[test]
fn a_person_in_an_open_hall_pins_a_robot_against_its_regions_edge() {
    let (dir, plan, bytes, v) = run("open-hall");
    let obs = &v.certificate.obligations;
    // The robots may not leave A and B, so the person can press one against an edge.
    assert_eq!(common::verdict(obs, "barrier/t/joint-feasibility"), Verdict::Refuted);
    assert_eq!(common::verdict(obs, "barrier/t/sampled/feasible"), Verdict::Refuted);
    assert_eq!(failures(&v)("simulation/t/region-invariance"), 0, "no run leaves the regions");
    assert_eq!(common::verdict(obs, "simulation/t/consistency"), Verdict::Holds);
    stands(dir.path(), &plan, &bytes, &v.certificate);
}

#[test]
fn nine_robots_are_not_placed_in_a_corridor_that_holds_eight() {
    let (_dir, _plan, _bytes, v) = run("corridor-nine");
    let o = common::obligation(&v.certificate.obligations, "geometry/capacity/t/C");
    // The arrival clearance leaves a 0.76 m x 0.06 m clear part: the old
    // placement 0.02 m from A's and B's edges is gone.
    assert_ne!(o.verdict, Verdict::Holds, "{o:?}");
    let Evidence::Capacity(c) = &o.evidence else { panic!() };
    assert!(matches!(c.fit, CapacityFit::Unknown { placed, .. } if placed < 9), "{c:?}");
}

#[test]
fn a_corridor_narrower_than_two_safety_distances_holds_no_robot() {
    let (dir, plan, bytes, v) = run("corridor-narrow");
    let o = common::obligation(&v.certificate.obligations, "geometry/capacity/t/C");
    assert_eq!(o.verdict, Verdict::Refuted, "{o:?}");
    let Evidence::Capacity(c) = &o.evidence else { panic!() };
    assert!(matches!(c.fit, CapacityFit::TooSmall { packing_bound: 0, settled_demand: 1 }), "{c:?}");
    stands(dir.path(), &plan, &bytes, &v.certificate);
}

#[test]
fn a_certificate_that_contradicts_itself_is_refuted_and_recheck_exits_1() {
    let (dir, plan, bytes, v) = run("l-shape");
    // The library's rule on forged obligations: both proofs stand, a run collides.
    let mut forged = v.certificate.obligations.clone();
    let k = forged.iter().position(|o| o.id.to_string() == "simulation/t/collision-free").unwrap();
    let mut value = serde_json::to_value(&forged[k]).unwrap();
    value["verdict"] = "refuted".into();
    value["evidence"]["bound"]["failures"] = 1.into();
    forged[k] = serde_json::from_value(value).unwrap();
    let (ob, _) = swarmcheck::verify::consistency::obligation("t", 0, &forged);
    assert_eq!(ob.verdict, Verdict::Refuted);
    forged.retain(|o| o.id.to_string() != "simulation/t/consistency");
    forged.push(ob);
    assert_eq!(Certificate::overall(&forged, &v.certificate.settings.families), Overall::Refuted, "exit status 1");
    // The same forgery in the written certificate, with the consistency
    // obligation left holding: recheck re-derives the rule and rejects it.
    let path = dir.path().join("reports/l-shape/certificate.json");
    let mut cert: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let collision = cert["obligations"].as_array_mut().unwrap().iter_mut().find(|o| o["id"] == "simulation/t/collision-free").unwrap();
    collision["verdict"] = "refuted".into();
    collision["evidence"]["bound"]["failures"] = 1.into();
    std::fs::write(&path, serde_json::to_string_pretty(&cert).unwrap()).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_swarmcheck"))
        .args(["recheck", &path.display().to_string(), &fixture("l-shape").display().to_string()])
        .output()
        .expect("the binary runs");
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(text.contains("simulation/t/consistency: the verdict is holds, the proofs and the runs give refuted"), "{text}");
    let _ = (plan, bytes);
}

#[test]
fn every_test_plan_passes_the_consistency_rule() {
    // Every plan the tests ship (fewer samples and runs than the defaults:
    // the rule compares what the families found, whatever their size).
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut plans: Vec<PathBuf> = vec![root.join("tests/valid-base.json")];
    for dir in ["narrow", "obstacles", "regions", "teams"] {
        let mut v: Vec<PathBuf> = std::fs::read_dir(root.join("tests/data").join(dir)).unwrap().map(|e| e.unwrap().path()).collect();
        v.sort();
        plans.extend(v.into_iter().filter(|p| p.extension().is_some_and(|x| x == "json")));
    }
    let opts = Options { samples: 5_000, simulation_runs: 5, ..Options::default() };
    for path in plans {
        let (_, plan) = common::load_file(&path);
        let v = common::verify_plan(&plan, &opts);
        for team in &plan.teams {
            let o = common::obligation(&v.certificate.obligations, &format!("simulation/{}/consistency", team.name));
            assert_ne!(o.verdict, Verdict::Refuted, "{}: {o:?}", path.display());
        }
    }
}
