//! Two teams of different speeds in one region, with a
//! person among them: each team's sampled configurations hold both teams'
//! robots, so a robot pinned between the person and a robot of the other
//! team is found, its certificate names the other team's robot with the
//! alpha_i/(alpha_i+alpha_j) share of its row, and `recheck` re-derives it
//! with each robot's own speed bound.

use crate::common;

use std::path::Path;

use crate::common::Env;
use serde_json::Value;
use swarmcheck::cert::model::Certificate;
use swarmcheck::recheck::{recheck, RecheckOutcome};
use swarmcheck::verify::Options;

#[test]
fn a_robot_pinned_against_the_other_team_is_found_and_re_checked() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/teams/two-speeds.json");
    let mut plan: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    plan["dynamic_obstacles"] = serde_json::json!([{ "name": "person", "max_speed": 0.04 }]);
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("two-speeds.json");
    std::fs::write(&file, serde_json::to_string_pretty(&plan).unwrap()).unwrap();
    let opts = Options { samples: 20_000, families: vec![swarmcheck::cert::model::Family::Barrier], ..Options::default() };
    let (out, plan, bytes, v) = common::verify_into_temp(&file, &opts);
    let c: &Certificate = &v.certificate;
    let slow: Vec<&str> = plan.teams[1].groups.iter().flat_map(|g| g.robots.iter().map(String::as_str)).collect();
    // The fast team's infeasible configurations: some certificate uses the row of a slow robot.
    let text = std::fs::read_to_string(out.path().join("counterexamples/two-speeds/barrier-fast-sampled-feasible.json")).unwrap();
    let doc: Value = serde_json::from_str(&text).unwrap();
    let cross = doc["configurations"].as_array().unwrap().iter().any(|e| {
        let robots = e["configuration"]["robots"].as_array().unwrap();
        e["farkas"].as_array().unwrap().iter().any(|f| {
            f["terms"].as_array().unwrap().iter().any(|t| {
                // A pair row (7) is `{"robot": j}`, j the configuration's robot number.
                let j = t["row"]["robot"].as_u64();
                j.is_some_and(|j| slow.contains(&robots[j as usize]["name"].as_str().unwrap()))
            })
        })
    });
    assert!(cross, "a fast robot is pinned against a slow one: {text}");
    let o = c.obligations.iter().find(|o| o.id.to_string() == "barrier/fast/sampled/feasible").unwrap();
    assert_eq!(o.verdict.as_str(), "refuted");
    let r = recheck(c, &plan, &bytes, &Env(out.path().to_path_buf()));
    let failed: Vec<_> = r.items.iter().filter(|(_, c)| matches!(c, RecheckOutcome::Failed(_))).collect();
    assert!(failed.is_empty(), "{failed:?}");
    let confirmed = r.items.iter().find(|(w, _)| w == "barrier/fast/sampled/feasible").unwrap();
    assert!(matches!(confirmed.1, RecheckOutcome::Confirmed(_)), "{confirmed:?}");
}
