//! Group atoms (docs/plan-format.md, "Group atoms"): `group@region` and
//! `team.group@region` in swarm formulas and the plan's `spec`, decided by
//! the temporal family with its reductions, shown in the lasso's
//! propositions and re-checked; bad group atoms are errors at the atom.

use crate::common;

use swarmcheck::cert::model::{Family, Verdict};
use swarmcheck::recheck::{recheck, RecheckOutcome};

fn wards() -> String {
    std::fs::read_to_string(common::data_path("group-atoms/wards.json")).unwrap()
}

/// The delivery groups' runs with a barrier at every stop: they meet in the
/// hall before either enters the other's ward.
fn with_barriers(text: &str) -> String {
    text.replace(r#""run": "wardA hall wardB hall""#, r#""run": "wardA* hall* wardB* hall*""#)
        .replace(r#""run": "wardB hall wardA hall""#, r#""run": "wardB* hall* wardA* hall*""#)
}

fn temporal_and_sync() -> swarmcheck::verify::Options {
    common::only(&[Family::Temporal, Family::Sync])
}

#[test]
fn two_delivery_groups_in_one_ward_are_found_shown_and_rechecked_and_barriers_keep_them_apart() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("wards.json");
    std::fs::write(&file, wards()).unwrap();
    let (out, plan, bytes, v) = common::verify_into_temp(&file, &temporal_and_sync());
    let obs = &v.certificate.obligations;
    let o = common::obligation(obs, "temporal/delivery/swarm/1");
    assert_eq!(o.verdict, Verdict::Refuted, "{o:?}");
    let lasso = &crate::evidence!(o, Lasso).lasso;
    // The state where both are in ward A lists both group atoms, and ward A.
    let both = lasso
        .prefix
        .iter()
        .chain(&lasso.cycle)
        .find(|s| s.true_props.iter().any(|p| p == "dA@wardA") && s.true_props.iter().any(|p| p == "dB@wardA"))
        .expect("a state with both groups in ward A");
    assert!(both.true_props.iter().any(|p| p == "wardA"), "{:?}", both.true_props);
    // The cleaning robot's team and the top-level spec: decided, the spec refuted
    // (the cleaner and dA share ward A on some interleaving).
    assert_eq!(common::verdict(obs, "temporal/cleaning/swarm/1"), Verdict::Holds);
    assert_eq!(common::verdict(obs, "temporal/spec/1"), Verdict::Refuted);
    let report = recheck(&v.certificate, &plan, &bytes, &common::Env(out.path().to_path_buf()));
    for id in ["temporal/delivery/swarm/1", "temporal/spec/1"] {
        let item = report.items.iter().find(|(w, _)| w == id).map(|(_, r)| r);
        assert!(matches!(item, Some(RecheckOutcome::Confirmed(_))), "{id}: {item:?}");
    }
    // A forged proposition list (dB's atom dropped where it holds) is caught.
    let mut forged = v.certificate.clone();
    let fo = forged.obligations.iter_mut().find(|o| o.id.to_string() == "temporal/delivery/swarm/1").unwrap();
    let swarmcheck::cert::evidence::Evidence::Lasso(e) = &mut fo.evidence else { unreachable!() };
    for s in e.lasso.prefix.iter_mut().chain(e.lasso.cycle.iter_mut()) {
        s.true_props.retain(|p| p != "dB@wardA");
    }
    let again = recheck(&forged, &plan, &bytes, &common::Env(out.path().to_path_buf()));
    let item = again.items.iter().find(|(w, _)| w == "temporal/delivery/swarm/1").map(|(_, r)| r);
    assert!(matches!(item, Some(RecheckOutcome::Failed(_))), "{item:?}");

    // With a barrier at every stop the two never share ward A.
    let fixed = common::plan_from(&with_barriers(&wards()));
    let v = common::verify_plan(&fixed, &temporal_and_sync());
    assert_eq!(common::verdict(&v.certificate.obligations, "temporal/delivery/swarm/1"), Verdict::Holds);
    assert_eq!(common::verdict(&v.certificate.obligations, "sync/delivery/deadlock"), Verdict::Holds);
}

/// The error a plan with `from` replaced by `to` gets, as the user reads it.
fn error_with(from: &str, to: &str) -> String {
    common::load_error_with("wards.json", &wards(), from, to)
}

#[test]
fn bad_group_atoms_are_errors_at_the_atom_that_say_what_is_valid() {
    let swarm = r#""swarm": "G !(dA@wardA & dB@wardA)""#;
    let e = error_with(swarm, r#""swarm": "G !(dA@wardA & dC@wardA)""#);
    assert!(e.contains("teams[0].spec.swarm") && e.contains("unknown group \"dC\" of team delivery"), "{e}");
    assert!(e.contains("the team's groups are dA, dB") && e.contains("^^^^^^^^"), "{e}");
    let e = error_with(swarm, r#""swarm": "G !(dA@wardC & dB@wardA)""#);
    assert!(e.contains("unknown region \"wardC\" in the group atom `dA@wardC`") && e.contains("wardA"), "{e}");
    let e = error_with(swarm, r#""swarm": "G !(cleaning.c1@wardA & dB@wardA)""#);
    assert!(e.contains("names team cleaning") && e.contains("plan's `spec`"), "{e}");
    let e = error_with(r#""spec": { "swarm": "G F hall" }"#, r#""spec": { "swarm": "G F hall", "robot": ["G F c1@hall"] }"#);
    assert!(e.contains("teams[1].spec.robot[0]") && e.contains("a robot formula speaks of one robot"), "{e}");
    let e = error_with(swarm, r#""swarm": "G !(dA @wardA)""#);
    assert!(e.contains("unknown character `@`") && e.contains("group@region"), "{e}");
    let e = error_with(swarm, r#""swarm": "G !'dA@ward@A'""#);
    assert!(e.contains("is not a group atom"), "{e}");
    // In the plan's spec a group name two teams share must name its team.
    let e = error_with(r#""name": "c1""#, r#""name": "dA""#);
    let e2 = {
        let text = wards().replacen(r#""name": "c1""#, r#""name": "dA""#, 1).replace("c1@wardA", "dA@wardA");
        swarmcheck::plan::load("wards.json", &text).unwrap_err().to_string()
    };
    assert!(e.contains("unknown group \"c1\""), "{e}");
    assert!(e2.contains("is ambiguous") && e2.contains("delivery.dA@wardA or cleaning.dA@wardA"), "{e2}");
}
