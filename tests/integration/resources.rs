//! Resources (docs/plan-format.md, "Resources" and rule 8): doorways taken
//! as locks by the groups of every team. Bad declarations are errors at
//! their path; the hospital plan (a delivery team and a slower cleaning
//! robot crossing the same doorways in opposite directions) is decided with
//! the locks over the coupled teams, agrees with SPIN on the export,
//! survives recheck, and makes progress in the closed loop; random plans
//! with resources agree with SPIN.

use crate::common;

use swarmcheck::cert::model::{Family, Verdict};
use swarmcheck::recheck::{recheck, RecheckOutcome};

fn hospital() -> String {
    std::fs::read_to_string(common::data_path("resources/hospital.json")).unwrap()
}

fn error_with(from: &str, to: &str) -> String {
    common::load_error_with("hospital.json", &hospital(), from, to)
}

#[test]
fn bad_resources_are_errors_at_their_path_and_an_unused_one_is_a_warning() {
    let door = r#"{ "name": "doorA", "between": ["wardA", "hall"] }"#;
    let e = error_with(door, r#"{ "name": "doorA", "between": ["wardA", "hal"] }"#);
    assert!(e.contains("resources[0].between[1]") && e.contains("unknown region \"hal\"") && e.contains("did you mean \"hall\""), "{e}");
    let e = error_with(door, r#"{ "name": "doorA", "between": ["hall", "hall"] }"#);
    assert!(e.contains("resources[0].between") && e.contains("twice"), "{e}");
    let e = error_with(door, r#"{ "name": "doorA", "between": ["hall"] }"#);
    assert!(e.contains("names two regions, found 1"), "{e}");
    let e = error_with(door, r#"{ "name": "doorA", "between": ["wardA", "hall"], "capacity": 0 }"#);
    assert!(e.contains("resources[0].capacity") && e.contains("from 1 to 10000"), "{e}");
    let e = error_with(door, r#"{ "name": "doorB", "between": ["wardA", "hall"] }"#);
    assert!(e.contains("resources[1].name") && e.contains("used twice"), "{e}");
    let e = error_with(door, r#"{ "name": "doorA", "between": ["wardB", "hall"] }"#);
    assert!(e.contains("resources[1].between") && e.contains("already joins"), "{e}");
    let e = error_with(door, r#"{ "name": "doorA", "between": ["wardA", "hall"], "capcity": 2 }"#);
    assert!(e.contains("unknown field `capcity`"), "{e}");
    let text = hospital().replacen(door, r#"{ "name": "doorA", "between": ["wardA", "wardB"] }"#, 1);
    let plan = swarmcheck::plan::load("hospital.json", &text).unwrap();
    assert!(plan.warnings.iter().any(|w| w.contains("resource doorA locks nothing")), "{:?}", plan.warnings);
}

#[test]
fn the_hospital_with_its_doorways_as_locks_is_decided_over_both_teams_rechecked_and_moves() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("hospital.json");
    std::fs::write(&file, hospital()).unwrap();
    let (out, plan, bytes, v) = common::verify_into_temp(&file, &swarmcheck::verify::Options::default());
    let obs = &v.certificate.obligations;
    for id in ["temporal/delivery/swarm/1", "temporal/delivery/swarm/2", "temporal/cleaning/swarm/1", "temporal/spec/1"] {
        assert_eq!(common::verdict(obs, id), Verdict::Holds, "{id}");
    }
    let o = common::obligation(obs, "temporal/delivery/swarm/1");
    assert!(o.method.assumptions.iter().any(|a| a.contains("composed with team(s) cleaning")), "{:?}", o.method.assumptions);
    for team in ["delivery", "cleaning"] {
        assert_eq!(common::verdict(obs, &format!("sync/{team}/deadlock")), Verdict::Holds);
        assert_eq!(common::verdict(obs, &format!("simulation/{team}/progress")), Verdict::Statistical, "{team}");
        assert_eq!(common::verdict(obs, &format!("simulation/{team}/collision-free")), Verdict::Statistical, "{team}");
    }
    let report = recheck(&v.certificate, &plan, &bytes, &common::Env(out.path().to_path_buf()));
    let failed: Vec<_> = report.items.iter().filter(|(_, r)| matches!(r, RecheckOutcome::Failed(_))).collect();
    assert!(failed.is_empty(), "{failed:?}");

    // A safety claim the locks do not give: refuted over both teams, the
    // lasso lists both teams' groups, and recheck replays it with the locks.
    let text = hospital().replacen(r#""swarm": "G F wardA & G F wardB" }"#, r#""swarm": "G !(d1@hall & wardB)" }"#, 1);
    let file = dir.path().join("hospital-2.json");
    std::fs::write(&file, &text).unwrap();
    let opts = common::only(&[Family::Temporal, Family::Sync]);
    let (out, plan, bytes, v) = common::verify_into_temp(&file, &opts);
    let o = common::obligation(&v.certificate.obligations, "temporal/delivery/swarm/1");
    assert_eq!(o.verdict, Verdict::Refuted);
    let lasso = &crate::evidence!(o, Lasso).lasso;
    assert!(lasso.prefix.iter().chain(&lasso.cycle).all(|s| s.groups.contains_key("cleaning/c1") && s.groups.contains_key("delivery/d1")));
    let report = recheck(&v.certificate, &plan, &bytes, &common::Env(out.path().to_path_buf()));
    let item = report.items.iter().find(|(w, _)| w == "temporal/delivery/swarm/1").map(|(_, r)| r);
    assert!(matches!(item, Some(RecheckOutcome::Confirmed(_))), "{item:?}");
}

/// Without the fairness of rule 8 SPIN would starve a group before a held
/// doorway; the export assumes it, and SPIN then agrees that every group
/// visits both wards.
#[test]
fn the_hospital_export_agrees_with_spin() {
    let plan = swarmcheck::plan::load("hospital.json", &hospital()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    for (team, selector) in [("delivery", "swarm/1"), ("cleaning", "swarm/2")] {
        let model = swarmcheck::check::promela::export_plan(&plan, Some(team), selector).unwrap();
        assert!(model.contains("h0 < 1") && model.contains("[]<> (m0 || w0 || d0)"), "{model}");
        assert_eq!(crate::spin_differential::spin_violates(&model, dir.path()), Some(false), "{team} {selector}:\n{model}");
    }
}

/// With `deadlock_resolution: none` the hospital stalls on its locks: the
/// cleaning robot holds a doorway and cannot arrive because the delivery
/// robot waiting for that doorway stands in its way. The stall is a
/// `resource-wait` with both robots and the doorway's two regions, and the
/// tool's checked remedy (the perturbation rule) makes every run complete.
#[test]
fn a_lock_holder_stopped_by_the_robot_waiting_for_its_lock_is_a_resource_wait() {
    use swarmcheck::cert::evidence::StallKind;
    let mut v: serde_json::Value = serde_json::from_str(&hospital()).unwrap();
    v["controller"]["deadlock_resolution"] = serde_json::json!("none");
    let plan = swarmcheck::plan::load("hospital.json", &v.to_string()).unwrap();
    let ver = common::verify_plan(&plan, &common::only(&[Family::Simulation]));
    let progress = common::obligation(&ver.certificate.obligations, "simulation/cleaning/progress");
    assert_eq!(progress.verdict, Verdict::Inconclusive);
    let e = crate::evidence!(progress, Simulation);
    let t = e.stalls.iter().find(|t| t.class == StallKind::ResourceWait).expect("a resource wait");
    assert_eq!(t.runs, e.bound.failures, "{:?}", e.stalls);
    assert_eq!(
        (t.robots.clone(), t.regions.clone()),
        (vec!["d1.1".to_string(), "c1.1".to_string()], vec!["hall".to_string(), "wardB".to_string()])
    );
    let stall = e.counterexample.as_ref().and_then(|c| c.stall.as_ref()).unwrap();
    assert!(stall.doorway.is_some() && stall.rows.iter().any(|r| r.robot == "c1.1"), "{stall:?}");
    let cause =
        ver.certificate.root_causes.iter().find(|k| k.explains.iter().any(|id| id.to_string() == "simulation/cleaning/progress")).unwrap();
    assert!(cause.summary.contains("resource-wait in hall/wardB"), "{}", cause.summary);
    let last = cause.checked_remedies.last().unwrap();
    assert!(last.works && last.change.iter().any(|c| c.value.as_deref() == Some("perturbation")), "{:?}", cause.checked_remedies);
}
