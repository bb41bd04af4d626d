//! Stations (docs/plan-format.md, "Stations"), the stall classes of
//! `progress` and the remedies the tool checks before it proposes them
//! (docs/certificate-format.md, "Stall classes"; docs/diagnoses.md).

use crate::common;

use std::path::Path;

use serde_json::{json, Value};
use swarmcheck::cert::evidence::StallKind;
use swarmcheck::cert::model::{CauseKind, Certificate, Family, Verdict};
use swarmcheck::recheck::{recheck, RecheckOutcome};
use swarmcheck::verify::Options;

fn example_2_1() -> Value {
    serde_json::from_str(&std::fs::read_to_string(common::spec_path("paper-example-2-1")).unwrap()).unwrap()
}

fn load(v: &Value) -> Result<swarmcheck::plan::Plan, String> {
    swarmcheck::plan::load("test.json", &serde_json::to_string_pretty(v).unwrap()).map_err(|e| e.to_string())
}

#[test]
fn stations_outside_their_region_repeated_or_empty_are_bad_input_at_their_path() {
    let mut v = example_2_1();
    v["workspace"]["regions"]["D"]["stations"] = json!([[1, 1], [5, 1]]);
    let e = load(&v).unwrap_err();
    assert!(e.contains("workspace.regions.D.stations[1]") && e.contains("not inside its polygon"), "{e}");
    v["workspace"]["regions"]["D"]["stations"] = json!([[1, 1], [1, 1]]);
    let e = load(&v).unwrap_err();
    assert!(e.contains("workspace.regions.D.stations[1]") && e.contains("repeats station 0"), "{e}");
    v["workspace"]["regions"]["D"]["stations"] = json!([]);
    let e = load(&v).unwrap_err();
    assert!(e.contains("workspace.regions.D.stations") && e.contains("leave `stations` out"), "{e}");
}

#[test]
fn goal_clearance_judges_a_region_s_stations_and_recheck_remeasures_them() {
    let mut v = example_2_1();
    // 0.1 m apart with D_s = 0.15 m: two robots cannot both stand there.
    v["workspace"]["regions"]["D"]["stations"] = json!([[1, 0.75], [1.1, 0.75], [3, 0.75]]);
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("close-stations.json");
    std::fs::write(&file, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let opts = Options { families: vec![Family::Geometry], ..Options::default() };
    let (out, plan, bytes, ver) = common::verify_into_temp(&file, &opts);
    let o = common::obligation(&ver.certificate.obligations, "geometry/goal-clearance/D");
    assert_eq!(o.verdict, Verdict::Refuted, "{o:?}");
    let e = crate::evidence!(o, GoalClearance);
    assert_eq!(e.stations.len(), 3);
    let pair = e.closest_stations.as_ref().expect("the closest pair");
    assert_eq!((pair.first, pair.second), (0, 1));
    assert!((pair.distance - 0.1).abs() < 1e-9);
    // The region without stations is still judged on its goal.
    assert!(crate::evidence!(common::obligation(&ver.certificate.obligations, "geometry/goal-clearance/A"), GoalClearance)
        .stations
        .is_empty());
    let check = |c: &Certificate| {
        recheck(c, &plan, &bytes, &common::Env(out.path().to_path_buf()))
            .items
            .into_iter()
            .filter(|(w, _)| w == "geometry/goal-clearance/D")
            .map(|(_, r)| r)
            .collect::<Vec<_>>()
    };
    assert!(matches!(check(&ver.certificate).as_slice(), [RecheckOutcome::Confirmed(_)]));
    // A station moved in the certificate is caught.
    let mut forged: Value = serde_json::to_value(&ver.certificate).unwrap();
    let ob = forged["obligations"].as_array_mut().unwrap().iter_mut().find(|o| o["id"] == "geometry/goal-clearance/D").unwrap();
    ob["evidence"]["closest_stations"]["distance"] = json!(0.2);
    let forged: Certificate = serde_json::from_value(forged).unwrap();
    assert!(matches!(check(&forged).as_slice(), [RecheckOutcome::Failed(_)]));
}

/// Example 2.1 stalls in some runs: the stalls are classified, and the
/// remedy the tool checked, applied as printed, makes every run complete.
#[test]
fn example_2_1_s_stalls_are_classified_and_the_checked_remedy_applied_as_printed_makes_it_progress() {
    let (dir, plan, bytes, ver) = common::verify_into_temp(&common::spec_path("paper-example-2-1"), &Options::default());
    let c = &ver.certificate;
    // recheck holds the stall classes to the runs: a class that counts no run is caught.
    let progress_check = |cert: &Certificate| {
        recheck(cert, &plan, &bytes, &common::Env(dir.path().to_path_buf()))
            .items
            .into_iter()
            .find(|(w, _)| w == "simulation/swarm/progress")
            .map(|(_, r)| r)
            .unwrap()
    };
    assert!(!matches!(progress_check(c), RecheckOutcome::Failed(_)));
    let mut forged: Value = serde_json::to_value(c).unwrap();
    let ob = forged["obligations"].as_array_mut().unwrap().iter_mut().find(|o| o["id"] == "simulation/swarm/progress").unwrap();
    ob["evidence"]["stalls"][0]["runs"] = json!(0);
    assert!(matches!(progress_check(&serde_json::from_value(forged).unwrap()), RecheckOutcome::Failed(_)));
    let progress = common::obligation(&c.obligations, "simulation/swarm/progress");
    assert_eq!(progress.verdict, Verdict::Inconclusive);
    let e = crate::evidence!(progress, Simulation);
    let failing: u64 = e.bound.failures;
    assert!(!e.stalls.is_empty() && e.stalls.iter().map(|t| t.runs).sum::<u64>() == failing, "{:?}", e.stalls);
    assert!(e.stalls.iter().any(|t| matches!(t.class, StallKind::HeadOn | StallKind::HeadOnDoorway | StallKind::CrowdAtGoal)));
    let stall = e.counterexample.as_ref().and_then(|x| x.stall.as_ref()).expect("the counterexample's stall");
    assert!(!stall.rows.is_empty(), "the rows that hold the robots are named");
    assert!(progress.files.iter().any(|f| f.ends_with("-stall.svg")), "the moment is drawn: {:?}", progress.files);
    let cause = c.root_causes.iter().find(|k| k.kind == CauseKind::ClosedLoopStall).expect("a stall cause");
    let fixed = applied_as_printed(example_2_1(), cause, "swarm");
    assert_eq!(common::verdict(&fixed.certificate.obligations, "geometry/goal-clearance/D"), Verdict::Holds);
}

/// The plan `v` with the cause's working remedy applied as its text prints
/// it (each path gets its value), verified again: every simulation check of
/// `team` is then statistical and no stall cause is left.
fn applied_as_printed(mut v: Value, cause: &swarmcheck::cert::model::RootCause, team: &str) -> swarmcheck::verify::Verification {
    let last = cause.checked_remedies.last().expect("a remedy was tried");
    assert!(last.works, "{:?}", cause.checked_remedies);
    assert!(cause.remedy.contains("Checked by the tool"), "{}", cause.remedy);
    for edit in &last.change {
        let mut at = &mut v;
        for key in edit.path.split('.') {
            at = &mut at[key];
        }
        if let Some(r) = &edit.resource {
            let printed = format!("`{}` += {}", edit.path, serde_json::to_string(r).unwrap().replace(',', ", ").replace(':', ": "));
            assert!(cause.remedy.contains(&printed), "{printed} in {}", cause.remedy);
            if at.is_null() {
                *at = json!([]);
            }
            at.as_array_mut().expect("a list of resources").push(serde_json::to_value(r).unwrap());
        } else if let Some(word) = &edit.value {
            assert!(cause.remedy.contains(&format!("`{}` = \"{word}\"", edit.path)), "{}", cause.remedy);
            *at = json!(word);
        } else {
            *at = json!(edit.stations);
            assert!(cause.remedy.contains(&format!("`{}` = {}", edit.path, serde_json::to_string(&edit.stations).unwrap())));
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("remedied.json");
    std::fs::write(&file, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let opts = Options { families: vec![Family::Geometry, Family::Simulation], ..Options::default() };
    let (_d, _p, _b, fixed) = common::verify_into_temp(Path::new(&file), &opts);
    for check in ["progress", "collision-free", "wall-clearance", "region-invariance", "qp-feasible", "barriers"] {
        let o = common::obligation(&fixed.certificate.obligations, &format!("simulation/{team}/{check}"));
        assert_eq!(o.verdict, Verdict::Statistical, "{check}: {:?}", o.reason);
    }
    assert!(fixed.certificate.root_causes.iter().all(|k| k.kind != CauseKind::ClosedLoopStall));
    fixed
}

/// The stall cause of `team` in the plan at `path`, whose `progress` tallies
/// a `crowd-at-goal` in `region` as the most frequent class (or one of them).
fn crowd_cause(path: &str, team: &str, region: &str) -> (Value, swarmcheck::cert::model::RootCause) {
    let opts = Options { families: vec![Family::Geometry, Family::Simulation], ..Options::default() };
    let (_d, _p, _b, ver) = common::verify_into_temp(Path::new(path), &opts);
    let progress = common::obligation(&ver.certificate.obligations, &format!("simulation/{team}/progress"));
    assert_eq!(progress.verdict, Verdict::Inconclusive);
    let e = crate::evidence!(progress, Simulation);
    let most = e.stalls.iter().map(|t| t.runs).max().expect("the stalls are classified");
    let crowd = e.stalls.iter().find(|t| t.class == StallKind::CrowdAtGoal).expect("a crowd at a goal");
    assert_eq!((crowd.runs, crowd.regions.clone()), (most, vec![region.to_string()]), "{:?}", e.stalls);
    let cause = ver.certificate.root_causes.iter().find(|k| k.kind == CauseKind::ClosedLoopStall).expect("a stall cause").clone();
    let v = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    (v, cause)
}

/// The warehouse a new user wrote: the corridor, with no goal, is where g1
/// and g2 wait for each other, around the point 1 m in front of the two
/// doorways g3 goes through. The stall is a crowd at the corridor's goal;
/// the stations the tool proposes (the corridor's alone are not enough, so
/// it tries every region the team stands in) and checked make every run
/// complete when applied as printed.
#[test]
fn a_warehouse_corridor_used_as_a_waiting_area_gets_stations_that_make_it_progress() {
    let (v, cause) = crowd_cause("tests/data/stalls/warehouse.json", "pick", "corridor");
    let last = cause.checked_remedies.last().unwrap();
    assert!(last.change.iter().any(|e| e.path == "workspace.regions.corridor.stations"), "{}", cause.remedy);
    applied_as_printed(v, &cause, "pick");
}

/// A corridor mouth: the robot that comes back second is pinned in the
/// mouth by the one standing at the goal in front of it, in every run. The
/// stall is a recurrent crowd at A's goal with both robots (the pinned one
/// is within the arrival radius but not settled in A, so it counts as
/// held); A's proposed stations, applied as printed, make every run complete.
#[test]
fn a_robot_pinned_in_a_corridor_mouth_by_one_at_the_goal_is_a_crowd_and_stations_free_it() {
    let (v, cause) = crowd_cause("tests/data/stalls/corridor-mouth.json", "pair", "A");
    assert!(cause.summary.contains("crowd-at-goal in A in every failing run, robots g.1, g.2 each time"), "{}", cause.summary);
    applied_as_printed(v, &cause, "pair");
}

/// Sixteen decentralized robots driving to one point per half of a hall do
/// not complete a transition: a crowd at the goal. Stations in the region
/// the stalls name are not enough (the crowd forms again in the other
/// half); the tool then tries every region the team stands in, and that
/// change, applied as printed, makes every run complete.
#[test]
fn a_crowd_of_sixteen_robots_gets_stations_in_both_halves_and_progresses() {
    let (v, cause) = crowd_cause("tests/data/stalls/crowd-16.json", "crowd", "East");
    let last = cause.checked_remedies.last().unwrap();
    let paths: Vec<&str> = last.change.iter().map(|e| e.path.as_str()).collect();
    assert_eq!(paths, ["workspace.regions.East.stations", "workspace.regions.West.stations"]);
    assert!(cause.checked_remedies.len() >= 2 && !cause.checked_remedies[0].works, "{:?}", cause.checked_remedies);
    applied_as_printed(v, &cause, "crowd");
}

/// Two robots swapping rooms through a doorway only one fits through meet
/// head-on in it in every run: the stall is classified as such, with both
/// robots, the two regions and the doorway, and recurrent.
#[test]
fn robots_crossing_a_one_lane_doorway_in_opposite_directions_stall_head_on_in_it() {
    let opts = Options { families: vec![Family::Simulation], ..Options::default() };
    let (_d, _p, _b, ver) = common::verify_into_temp(Path::new("tests/data/stalls/head-on-doorway.json"), &opts);
    let progress = common::obligation(&ver.certificate.obligations, "simulation/pair/progress");
    let e = crate::evidence!(progress, Simulation);
    assert_eq!(e.stalls.len(), 1, "{:?}", e.stalls);
    let t = &e.stalls[0];
    assert_eq!(t.class, StallKind::HeadOnDoorway);
    assert!(t.recurrent && t.runs == e.bound.failures && t.runs > 0, "{t:?}");
    assert_eq!(
        (t.robots.clone(), t.regions.clone()),
        (vec!["east.1".to_string(), "west.1".to_string()], vec!["A".to_string(), "B".to_string()])
    );
    let stall = e.counterexample.as_ref().and_then(|c| c.stall.as_ref()).unwrap();
    let [a, b] = stall.doorway.expect("the doorway");
    assert_eq!((a[0], b[0]), (2.0, 2.0), "the opening on x = 2");
    assert!((a[1] - b[1]).abs() > 0.35 && (a[1] - b[1]).abs() < 0.37);
    assert!(stall.rows.iter().any(|r| r.robot == "east.1" && r.by == swarmcheck::cert::evidence::Blocker::Robot("west.1".into())));
    let reason = &progress.reason.as_ref().unwrap().message;
    assert!(reason.contains("head-on-doorway in A/B in every failing run, robots east.1, west.1 each time"), "{reason}");
}

/// The head-on doorway's checked remedy: a lock of capacity 1 on the
/// doorway (a resource), tried on the same seeds with the temporal and sync
/// families decided again; applied as printed, every run completes and no
/// run stalls head-on. (A doorway exactly 2 D_s wide would not do: the wall
/// rows let a robot creep up to its only passing point, h = 0, and never
/// through, so even a lone robot stalls there.)
#[test]
fn robots_meeting_head_on_in_a_doorway_progress_with_the_lock_the_tool_checked() {
    let path = "tests/data/stalls/head-on-doorway.json";
    let opts = Options { families: vec![Family::Geometry, Family::Simulation], ..Options::default() };
    let (_d, _p, _b, ver) = common::verify_into_temp(Path::new(path), &opts);
    let cause = ver.certificate.root_causes.iter().find(|k| k.kind == CauseKind::OneLaneDoorway).expect("a one-lane doorway");
    let last = cause.checked_remedies.last().unwrap();
    let edit = last.change.iter().find_map(|e| e.resource.as_ref()).expect("a lock");
    assert_eq!((edit.name.as_str(), edit.between.clone(), edit.capacity), ("door_A_B", ["A".to_string(), "B".to_string()], 1));
    assert!(cause.remedy.contains("decided again with the lock: none became refuted"), "{}", cause.remedy);
    let v = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let fixed = applied_as_printed(v, cause, "pair");
    let e = crate::evidence!(common::obligation(&fixed.certificate.obligations, "simulation/pair/progress"), Simulation);
    assert!(e.stalls.is_empty() && e.bound.failures == 0, "{:?}", e.stalls);
}

/// The head-on pair with the doorway as a lock and no deadlock resolution:
/// west, holding the lock on its way back to B, is held in A by east, which
/// waits AT A at its barrier on west's way. The stall is `in-the-way` in A
/// with both robots, not `other`.
#[test]
fn a_robot_waiting_at_its_barrier_on_another_s_way_is_in_the_way() {
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string("tests/data/stalls/head-on-doorway.json").unwrap()).unwrap();
    v["resources"] = json!([{ "name": "door", "between": ["A", "B"] }]);
    v["controller"]["deadlock_resolution"] = json!("none");
    let ver = common::verify_plan(&load(&v).unwrap(), &common::only(&[Family::Simulation]));
    let e = crate::evidence!(common::obligation(&ver.certificate.obligations, "simulation/pair/progress"), Simulation);
    assert!(e.bound.failures > 0);
    assert_eq!(e.stalls.len(), 1, "{:?}", e.stalls);
    let t = &e.stalls[0];
    assert_eq!((t.class, t.runs), (StallKind::InTheWay, e.bound.failures));
    assert_eq!((t.robots.clone(), t.regions.clone()), (vec!["east.1".to_string(), "west.1".to_string()], vec!["A".to_string()]));
}

/// One group at a time through a doorway (docs/diagnoses.md): the
/// requirement is decided by the temporal checker over group atoms, reads
/// the direction of the moves (two groups crossing together in the same
/// direction keep it), and on Example 2.1 the repair search enforces it
/// with a barrier in C, which the remedy search then simulates.
#[test]
fn one_group_at_a_time_through_a_doorway_is_decided_on_the_runs_and_enforced_by_barriers() {
    use swarmcheck::check::formula::{check_formula, Outcome};
    use swarmcheck::skeleton::Scope;
    let decide = |v: &Value, door: [&str; 2]| -> Vec<bool> {
        let plan = load(v).unwrap();
        let index = |n: &str| plan.workspace.regions.iter().position(|r| r.name == n).unwrap();
        let names: Vec<&str> = plan.workspace.regions.iter().map(|r| r.name.as_str()).collect();
        let (a, b) = (index(door[0]), index(door[1]));
        let required = swarmcheck::verify::remedy::exclusion_formulas(&plan, 0, &[[a.min(b), a.max(b)]]);
        required
            .iter()
            .map(|text| {
                let f = swarmcheck::ltl::parse(text).unwrap();
                match check_formula(&[&plan.teams[0]], names.len(), &names, &f, Scope::Team, &swarmcheck::limits::Budget::states(1_000_000))
                {
                    Outcome::Holds { .. } => true,
                    Outcome::Violated { .. } => false,
                    other => panic!("{text}: {other:?}"),
                }
            })
            .collect()
    };
    let head_on: Value = serde_json::from_str(&std::fs::read_to_string("tests/data/stalls/head-on-doorway.json").unwrap()).unwrap();
    assert_eq!(decide(&head_on, ["A", "B"]), [false, false], "east and west swap rooms at once");
    let mut together = head_on.clone();
    together["teams"][0]["groups"][1]["run"] = json!("A* B*");
    // Both cross in both directions, but a barrier at each end keeps them
    // going the same way: often between A and B together, never head-on.
    assert_eq!(decide(&together, ["A", "B"]), [true, true], "the direction is read");
    // Example 2.1: g1 and g2 both go D -> C -> D; unsynchronized in C, one comes back while the other goes in.
    let mut e21 = example_2_1();
    assert_eq!(decide(&e21, ["C", "D"]), [false, false]);
    // The barrier the repair search adds in C: both are in C before either leaves.
    e21["teams"][0]["groups"][0]["run"] = json!("D ; A* D* C* D*");
    e21["teams"][0]["groups"][1]["run"] = json!("D ; B* D* C* D*");
    assert_eq!(decide(&e21, ["C", "D"]), [true, true]);
    // The remedy search tried exactly that change first, and recorded it.
    let opts = Options { families: vec![Family::Geometry, Family::Simulation], ..Options::default() };
    let (_d, _p, _b, ver) = common::verify_into_temp(&common::spec_path("paper-example-2-1"), &opts);
    let cause = ver.certificate.root_causes.iter().find(|k| k.kind == CauseKind::ClosedLoopStall).unwrap();
    let first = &cause.checked_remedies[0];
    let runs: Vec<(&str, Option<&str>)> = first.change.iter().map(|e| (e.path.as_str(), e.value.as_deref())).collect();
    assert_eq!(runs, [("teams[0].groups[0].run", Some("D ; A* D* C* D*")), ("teams[0].groups[1].run", Some("D ; B* D* C* D*"))]);
    assert_eq!(first.runs, 20);
}
