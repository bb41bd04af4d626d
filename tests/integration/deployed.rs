//! Robots as deployed: the Robotarium-sized unicycle plan of specs/ is
//! certified with its tolerances and `recheck` stands; its variant with
//! slower wheels is refuted on `actuator-limits` with the heading, and its
//! closed loop runs saturated; a projection distance too long for `D_s`,
//! a position error of 2 cm, a latency and a braking distance each refute
//! what they break, with the tolerance printed between certified and
//! refuted; a wrong model is a located input error.

use crate::common;

use std::path::Path;

use crate::common::Env;
use serde_json::{json, Value};
use swarmcheck::cert::evidence::{DeployedEvidence, Evidence};
use swarmcheck::cert::model::{CauseKind, Certificate, Overall, Verdict};
use swarmcheck::recheck::{recheck, RecheckOutcome};
use swarmcheck::verify::Options;

fn spec(name: &str) -> Value {
    serde_json::from_str(&std::fs::read_to_string(common::spec_path(name)).unwrap()).unwrap()
}

fn verify(v: &Value) -> Certificate {
    let plan = common::plan_from(&v.to_string());
    common::verify_plan(&plan, &Options { simulation_runs: 4, samples: 5000, ..Options::default() }).certificate
}

fn deployed<'a>(c: &'a Certificate, id: &str) -> (&'a DeployedEvidence, Verdict) {
    let o = common::obligation(&c.obligations, id);
    match &o.evidence {
        Evidence::Deployed(e) => (e, o.verdict),
        other => panic!("{id}: {other:?}"),
    }
}

fn measurement(e: &DeployedEvidence, name: &str) -> f64 {
    e.measurements.iter().find(|m| m.name == name).unwrap_or_else(|| panic!("no {name}: {:?}", e.measurements)).value
}

fn rechecked_failures(path: &Path, tamper: &dyn Fn(&mut Value)) -> Vec<(String, String)> {
    let (dir, plan, bytes, v) = common::verify_into_temp(path, &Options::default());
    let mut cert = serde_json::to_value(&v.certificate).unwrap();
    tamper(&mut cert);
    let c: Certificate = serde_json::from_value(cert).unwrap();
    recheck(&c, &plan, &bytes, &Env(dir.path().to_path_buf()))
        .items
        .into_iter()
        .filter_map(|(w, c)| if let RecheckOutcome::Failed(m) = c { Some((w, m)) } else { None })
        .collect()
}

fn step_safe_of(cert: &mut Value) -> &mut Value {
    cert["obligations"].as_array_mut().unwrap().iter_mut().find(|o| o["id"] == "barrier/bots/step-safe").unwrap()
}

#[test]
fn the_robotarium_unicycles_are_certified_with_their_tolerances_and_recheck_stands() {
    let path = common::spec_path("robotarium-unicycles");
    let (_dir, _plan, _bytes, v) = common::verify_into_temp(&path, &Options::default());
    let c = &v.certificate;
    assert_eq!(c.verdict, Overall::Certified, "{:#?}", c.root_causes);
    let (e, verdict) = deployed(c, "barrier/bots/step-safe");
    assert_eq!(verdict, Verdict::Proved);
    assert!(e.cases.iter().all(|k| k.answer == "holds" && k.distance - k.dip.unwrap() >= k.floor), "{:?}", e.cases);
    let tol = measurement(e, "position_error_max");
    assert!(tol > 0.002 && tol < 0.02, "{tol}");
    assert!(measurement(e, "latency_max") > 0.01);
    assert!(measurement(e, "safety_distance_min") < 0.27);
    assert_eq!(deployed(c, "barrier/bots/body-clearance").1, Verdict::Proved);
    assert_eq!(deployed(c, "barrier/bots/actuator-limits").1, Verdict::Proved);
    assert!(rechecked_failures(&path, &|_| {}).is_empty());
    // A dip the claim does not keep, and a tolerance it does not have, are rejected.
    let f = rechecked_failures(&path, &|c| step_safe_of(c)["evidence"]["cases"][1]["dip"] = json!(0.0001));
    assert!(f.iter().any(|(w, _)| w == "barrier/bots/step-safe"), "{f:?}");
    let f = rechecked_failures(&path, &|c| {
        let m = step_safe_of(c)["evidence"]["measurements"].as_array_mut().unwrap();
        let t = m.iter_mut().find(|m| m["name"] == "position_error_max").unwrap();
        t["value"] = json!(3.0 * tol);
    });
    assert!(f.iter().any(|(w, m)| w == "barrier/bots/step-safe" && m.contains("position_error_max")), "{f:?}");
}

#[test]
fn wheels_that_cannot_realize_the_speed_box_refute_actuator_limits_and_saturate_in_the_closed_loop() {
    let path = common::spec_path("robotarium-unicycles-slow-wheels");
    let (dir, _plan, _bytes, v) = common::verify_into_temp(&path, &Options::default());
    let c = &v.certificate;
    let (e, verdict) = deployed(c, "barrier/bots/actuator-limits");
    assert_eq!(verdict, Verdict::Refuted);
    let w = e.actuator.as_ref().expect("the heading that breaks it");
    assert!(w.ratio > 1.1 && (w.v.abs() + w.omega.abs() * 0.105 / 2.0) > 0.016 * 10.0);
    let cause = c.root_causes.iter().find(|k| k.kind == CauseKind::WheelsTooSlow).expect("wheels-too-slow");
    assert!(cause.remedy.contains("to at most 0.078"), "{}", cause.remedy);
    assert!(rechecked_failures(&path, &|_| {}).is_empty());
    drop(dir);
    // The printed remedy, applied, proves the claim.
    let mut p = spec("robotarium-unicycles-slow-wheels");
    p["robots"]["max_speed"] = json!(0.078);
    assert_eq!(deployed(&verify(&p), "barrier/bots/actuator-limits").1, Verdict::Proved);
    // The closed loop applies the wheel limits: every recorded (v, omega) is within them.
    let out = tempfile::tempdir().unwrap();
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_swarmcheck"))
        .args(["simulate", path.to_str().unwrap(), "--runs", "1", "--every", "1", "--out"])
        .arg(out.path())
        .output()
        .unwrap();
    assert!(status.status.success(), "{}", String::from_utf8_lossy(&status.stderr));
    let csv = std::fs::read_to_string(out.path().join("simulation/robotarium-unicycles-slow-wheels/run-0.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("t,robot,group,x,y,ux,uy,region,h_min,theta,v,omega"));
    let mut saturated = 0;
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        let (v, om): (f64, f64) = (f[10].parse().unwrap(), f[11].parse().unwrap());
        let need = (v.abs() + om.abs() * 0.105 / 2.0) / (0.016 * 10.0);
        assert!(need <= 1.0 + 1e-4, "{l}");
        saturated += usize::from(need > 0.999);
    }
    assert!(saturated > 0, "no period ran at the wheels' limit");
    // The drawing shows the unicycles' headings.
    let svg = std::fs::read_to_string(out.path().join("simulation/robotarium-unicycles-slow-wheels/run-0.svg")).unwrap();
    assert!(svg.matches("class=\"heading\"").count() >= 20, "no heading ticks");
}

#[test]
fn a_projection_distance_too_long_for_the_safety_distance_refutes_body_clearance() {
    let mut p = spec("robotarium-unicycles");
    p["robots"]["model"]["projection_distance"] = json!(0.1);
    let c = verify(&p);
    let (e, verdict) = deployed(&c, "barrier/bots/body-clearance");
    assert_eq!(verdict, Verdict::Refuted);
    assert!((measurement(e, "pair_slack") - (0.27 - 2.0 * 0.155)).abs() < 1e-9);
    let cause = c.root_causes.iter().find(|k| k.kind == CauseKind::BodyTooLarge).expect("body-too-large");
    assert!(cause.remedy.contains("to at least 0.31 m"), "{}", cause.remedy);
}

/// Single integrators with bodies 0.24 m apart at contact and `D_s` 0.25 m.
fn bodies(error: f64, latency: f64) -> Value {
    let mut p = spec("robotarium-unicycles");
    p["robots"]["model"] = json!({ "type": "single_integrator", "body_radius": 0.12 });
    p["robots"]["safety_distance"] = json!(0.25);
    p["robots"]["position_error"] = json!(error);
    p["controller"]["latency"] = json!(latency);
    p
}

#[test]
fn a_plan_certified_without_errors_is_refuted_at_two_centimetres_with_the_tolerance_between() {
    let exact = verify(&bodies(0.0, 0.0));
    let o = common::obligation(&exact.obligations, "barrier/bots/step-safe");
    assert_eq!(o.verdict, Verdict::Proved);
    let Evidence::Smt(s) = &o.evidence else { panic!("an ideal plan's step-safe is z3's: {:?}", o.evidence) };
    let tol = s.limits.iter().find(|m| m.name == "position_error_max").unwrap().value;
    assert!(tol > 0.0 && tol < 0.02, "{tol}");
    let at = |e: f64| deployed(&verify(&bodies(e, 0.0)), "barrier/bots/step-safe").1;
    assert_eq!(at(tol), Verdict::Proved);
    let refuted = verify(&bodies(0.02, 0.0));
    let (e, verdict) = deployed(&refuted, "barrier/bots/step-safe");
    assert_eq!(verdict, Verdict::Refuted);
    let p = e.period.as_ref().expect("a replayed period");
    assert!(p.min_distance < p.floor && (p.estimate_error[0].hypot(p.estimate_error[1])) <= 0.04 + 1e-12);
    let cause = refuted.root_causes.iter().find(|k| k.kind == CauseKind::BeyondTolerance).expect("beyond-tolerance");
    assert!(cause.remedy.contains("`robots.position_error` from 0.02 m to at most"), "{}", cause.remedy);
}

#[test]
fn a_latency_breaks_step_safe() {
    let c = verify(&bodies(0.0, 0.1));
    let (e, verdict) = deployed(&c, "barrier/bots/step-safe");
    assert_eq!(verdict, Verdict::Refuted, "{:?}", e.cases);
    assert!(measurement(e, "latency_max") < 0.1);
}

#[test]
fn a_braking_distance_longer_than_the_sensing_radius_allows_is_refuted() {
    let mut p = bodies(0.0, 0.0);
    p["robots"]["model"]["max_acceleration"] = json!(0.1);
    p["controller"]["sensing_radius"] = json!(0.4);
    let c = verify(&p);
    let (e, verdict) = deployed(&c, "barrier/bots/step-safe");
    assert_eq!(verdict, Verdict::Refuted);
    let unsensed = e.cases.iter().find(|k| k.case.contains("sensing radius")).unwrap();
    assert_eq!(unsensed.answer, "broken");
    assert!(unsensed.braking > 0.15, "{unsensed:?}");
    assert!(measurement(e, "sensing_radius_min") > 0.4);
}

#[test]
fn a_wrong_model_is_an_input_error_that_names_its_place() {
    let mut p = spec("robotarium-unicycles");
    p["robots"]["model"]["max_linear"] = json!(0.2);
    let err = swarmcheck::plan::load("p.json", &serde_json::to_string_pretty(&p).unwrap()).unwrap_err().to_string();
    assert!(err.contains("robots.model") && err.contains("not both"), "{err}");
    let mut p = spec("robotarium-unicycles");
    p["robots"]["model"] = json!("unicycle");
    let err = swarmcheck::plan::load("p.json", &serde_json::to_string_pretty(&p).unwrap()).unwrap_err().to_string();
    assert!(err.contains("robots.model") && err.contains("projection_distance"), "{err}");
    let mut p = spec("robotarium-unicycles");
    p["robots"]["position_error"] = json!(-0.01);
    let err = swarmcheck::plan::load("p.json", &serde_json::to_string_pretty(&p).unwrap()).unwrap_err().to_string();
    assert!(err.contains("robots.position_error") && err.contains("zero or a positive"), "{err}");
}

#[test]
fn with_estimate_errors_an_infeasible_qp_is_the_stop_fallbacks_business_not_a_contradiction() {
    let mut p = spec("robotarium-unicycles");
    p["robots"]["position_error"] = json!(0.006);
    p["teams"][0]["groups"][0]["robots"] = json!(4);
    let c = verify(&p);
    assert_eq!(common::verdict(&c.obligations, "simulation/bots/qp-feasible"), Verdict::Refuted);
    assert_ne!(common::verdict(&c.obligations, "simulation/bots/consistency"), Verdict::Refuted);
    // With the least-violation fallback an infeasible QP's input obeys no row: not decided.
    p["controller"]["fallback"] = json!("least_violation");
    p["robots"]["position_error"] = json!(0.002);
    let lv = verify(&p);
    let (e, verdict) = deployed(&lv, "barrier/bots/step-safe");
    assert_eq!(verdict, Verdict::Inconclusive);
    assert!(e.cases.iter().any(|k| k.reason.as_deref().is_some_and(|r| r.contains("least_violation"))), "{:?}", e.cases);
}

#[test]
fn recheck_refuses_the_ideal_proof_for_robots_that_are_not_ideal() {
    // The ideal plan's certificate (z3's step-safe), re-checked against the
    // same plan with a 2 cm position error: the ideal script proves nothing about it.
    let ideal = common::plan_from(&bodies(0.0, 0.0).to_string());
    let v = common::verify_plan(&ideal, &Options { simulation_runs: 2, samples: 2000, ..Options::default() });
    let dir = tempfile::tempdir().unwrap();
    swarmcheck::cert::output::write(dir.path(), &v.certificate, &v.files, &ideal).unwrap();
    let text = bodies(0.02, 0.0).to_string();
    let erring = common::plan_from(&text);
    let r = recheck(&v.certificate, &erring, text.as_bytes(), &Env(dir.path().to_path_buf()));
    let step = r.items.iter().find(|(w, _)| w == "barrier/bots/step-safe").expect("step-safe re-checked");
    assert!(matches!(&step.1, RecheckOutcome::Failed(m) if m.contains("ideal")), "{:?}", step.1);
}

/// Verifies `v` from a plan file in a fresh folder (so that `recheck` can read its files).
fn verify_in_folder(v: &Value) -> (tempfile::TempDir, swarmcheck::plan::Plan, Vec<u8>, Certificate) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("plan.json");
    std::fs::write(&path, serde_json::to_string_pretty(v).unwrap()).unwrap();
    let (out, plan, bytes, v) = common::verify_into_temp(&path, &Options { simulation_runs: 4, ..Options::default() });
    drop(dir);
    (out, plan, bytes, v.certificate)
}

fn failed_rechecks(c: &Certificate, plan: &swarmcheck::plan::Plan, bytes: &[u8], dir: &Path) -> Vec<(String, String)> {
    recheck(c, plan, bytes, &Env(dir.to_path_buf()))
        .items
        .into_iter()
        .filter_map(|(w, c)| if let RecheckOutcome::Failed(m) = c { Some((w, m)) } else { None })
        .collect()
}

#[test]
fn the_sampling_reads_estimates_within_the_bound_and_recheck_derives_the_rows_from_them() {
    let (dir, plan, bytes, c) = verify_in_folder(&bodies(0.02, 0.0));
    // Estimates 2 cm off make some QPs infeasible; that is stated as a fact of the deployment.
    let o = common::obligation(&c.obligations, "barrier/bots/sampled/feasible");
    assert_eq!(o.verdict, Verdict::Refuted);
    let cause = c.root_causes.iter().find(|k| k.kind == CauseKind::EstimatesInfeasible).expect("estimates-infeasible");
    assert!(cause.explains.iter().any(|id| id.to_string() == "barrier/bots/sampled/feasible"), "{cause:?}");
    let file = dir.path().join(&o.files[0]);
    let mut doc: Value = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    for conf in doc["configurations"].as_array().unwrap() {
        for r in conf["configuration"]["robots"].as_array().unwrap() {
            let e = &r["estimate_error"];
            assert!(e[0].as_f64().unwrap().hypot(e[1].as_f64().unwrap()) <= 0.02 + 1e-12, "{r}");
            assert!(r["previous_velocity"].is_array(), "latency 0.01 s: the previous velocity is drawn: {r}");
        }
    }
    assert_eq!(failed_rechecks(&c, &plan, &bytes, dir.path()), vec![], "the certificate stands");
    // Read at the true positions instead, the recorded rows are not the controller's: recheck refuses them.
    for conf in doc["configurations"].as_array_mut().unwrap() {
        for r in conf["configuration"]["robots"].as_array_mut().unwrap() {
            r["estimate_error"] = json!([0.0, 0.0]);
        }
    }
    std::fs::write(&file, serde_json::to_string_pretty(&doc).unwrap()).unwrap();
    let failed = failed_rechecks(&c, &plan, &bytes, dir.path());
    assert!(failed.iter().any(|(w, _)| w == "barrier/bots/sampled/feasible"), "{failed:?}");
}

#[test]
fn sampled_periods_as_deployed_are_judged_on_the_true_positions_against_the_bodies() {
    // Bodies that fill D_s leave no margin: estimates 1 cm off let a pair
    // close below D_s, and the sampled step-safe finds such a period.
    let mut p = bodies(0.01, 0.0);
    p["robots"]["model"]["body_radius"] = json!(0.125);
    let (_dir, _plan, _bytes, c) = verify_in_folder(&p);
    assert_eq!(common::verdict(&c.obligations, "barrier/bots/step-safe"), Verdict::Refuted);
    let o = common::obligation(&c.obligations, "barrier/bots/sampled/step-safe");
    assert_eq!(o.verdict, Verdict::Refuted, "{:?}", o.evidence);
    // With room for the errors (floor 0.24 m, estimates 2 mm off) no sampled period reaches the bodies.
    let (_dir, _plan, _bytes, c) = verify_in_folder(&bodies(0.002, 0.0));
    assert_eq!(common::verdict(&c.obligations, "barrier/bots/sampled/step-safe"), Verdict::Statistical);
    let step = common::obligation(&c.obligations, "barrier/bots/feasibility-bound");
    assert_eq!(step.verdict, Verdict::Proved);
    assert!(step.claim.contains("robots as deployed"), "{}", step.claim);
}
