//! Geometry obligations on hand-made workspaces whose answers are known.

use crate::common::{obligation, plan_from, verdict};
use crate::evidence;
use serde_json::{json, Value};
use swarmcheck::cert::evidence::{CapacityFit, RegionLink, RoadmapFaultRecord};
use swarmcheck::cert::model::{Obligation, Verdict};

/// Two 2 m x 2 m rooms A | B sharing the edge x = 2, a wall on that edge
/// leaving an opening [y0, y1], with `ds` the safety distance.
fn two_rooms(opening: (f64, f64), ds: f64, robots: u64, goal_a: Option<[f64; 2]>) -> Value {
    let mut a = json!({ "polygon": [[0, 0], [2, 0], [2, 2], [0, 2]] });
    if let Some(g) = goal_a {
        a["goal"] = json!(g);
    }
    json!({
        "swarmcheck": 1, "name": "rooms",
        "workspace": {
            "boundary": [[0, 0], [4, 0], [4, 2], [0, 2]],
            "regions": { "A": a, "B": { "polygon": [[2, 0], [4, 0], [4, 2], [2, 2]] } },
            "walls": [ [[2, 0], [2, opening.0]], [[2, opening.1], [2, 2]] ]
        },
        "robots": { "safety_distance": ds, "max_speed": 0.2, "gamma": 50.0 },
        "controller": { "mode": "decentralized", "dt": 0.02, "nominal_gain": 1.0 },
        "teams": [{ "name": "t", "spec": { "swarm": "G F A" },
                    "groups": [{ "name": "g", "robots": robots, "run": "A* B" }] }]
    })
}

/// The geometry family's obligations (not its findings), as `verify --only geometry` gives them.
fn geometry(plan: &Value) -> Vec<Obligation> {
    let opts = swarmcheck::verify::Options {
        families: vec![swarmcheck::cert::model::Family::Geometry],
        max_states: 1_000_000,
        ..Default::default()
    };
    swarmcheck::verify::verify(&plan_from(&plan.to_string()), "0", &opts).certificate.obligations
}

#[test]
fn a_gap_narrower_than_twice_the_safety_distance_is_not_a_passage() {
    // Opening of 0.28 m with D_s = 0.15: the best point is 0.14 m from both wall ends.
    let obs = geometry(&two_rooms((0.86, 1.14), 0.15, 1, None));
    assert_eq!(verdict(&obs, "geometry/adjacency/t/g"), Verdict::Refuted);
    let o = obligation(&obs, "geometry/adjacency/t/g");
    match &evidence!(o, Adjacency).non_adjacent_steps[0].link {
        RegionLink::Blocked { best_clearance: Some(c), .. } => assert!((c - 0.14).abs() < 1e-6, "{c}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_gap_of_exactly_twice_the_safety_distance_passes() {
    let obs = geometry(&two_rooms((0.85, 1.15), 0.15, 1, None));
    assert_eq!(verdict(&obs, "geometry/adjacency/t/g"), Verdict::Holds);
}

#[test]
fn a_fully_walled_shared_edge_is_not_a_passage() {
    let obs = geometry(&two_rooms((1.0, 1.0), 0.15, 1, None));
    assert_eq!(verdict(&obs, "geometry/adjacency/t/g"), Verdict::Refuted);
}

#[test]
fn a_goal_too_close_to_a_wall_is_refuted_and_the_default_goal_is_clear() {
    let obs = geometry(&two_rooms((0.5, 1.5), 0.15, 1, Some([0.1, 1.0])));
    assert_eq!(verdict(&obs, "geometry/goal-clearance/A"), Verdict::Refuted);
    let o = obligation(&obs, "geometry/goal-clearance/A");
    assert!((evidence!(o, GoalClearance).wall_distance - 0.1).abs() < 1e-9);
    // B's goal is the point farthest from its boundary: its centre, 1 m from every side.
    assert_eq!(verdict(&obs, "geometry/goal-clearance/B"), Verdict::Holds);
    let b = obligation(&obs, "geometry/goal-clearance/B");
    assert!((evidence!(b, GoalClearance).edge_distance - 1.0).abs() < 1e-3);
}

#[test]
fn a_region_too_small_for_its_group_is_refuted_by_the_packing_bound() {
    // 2 m x 2 m with D_s = 0.5: the packing bound allows (4 + 8*0.25 + pi/16)/(pi/16) ~ 31.
    let obs = geometry(&two_rooms((0.5, 1.5), 0.5, 40, None));
    assert_eq!(verdict(&obs, "geometry/capacity/t/A"), Verdict::Refuted);
}

#[test]
fn a_region_that_fits_its_group_gets_a_checked_placement() {
    let obs = geometry(&two_rooms((0.5, 1.5), 0.3, 9, None));
    assert_eq!(verdict(&obs, "geometry/capacity/t/A"), Verdict::Holds);
    let o = obligation(&obs, "geometry/capacity/t/A");
    let CapacityFit::Placement { placement } = &evidence!(o, Capacity).fit else { panic!("no placement") };
    let pts: Vec<(f64, f64)> = placement.iter().map(|p| (p[0], p[1])).collect();
    assert_eq!(pts.len(), 9);
    for (i, a) in pts.iter().enumerate() {
        // inside A, 0.3 m from the boundary walls
        assert!(a.0 >= 0.3 - 1e-6 && a.1 >= 0.3 - 1e-6 && a.1 <= 1.7 + 1e-6 && a.0 < 2.0);
        for b in &pts[i + 1..] {
            assert!(((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt() >= 0.3 - 1e-6);
        }
    }
}

#[test]
fn a_declared_edge_without_a_passage_is_a_finding() {
    let mut p = two_rooms((1.0, 1.0), 0.15, 1, None);
    p["workspace"]["adjacency"] = json!([["A", "B"]]);
    let obs = geometry(&p);
    assert_eq!(verdict(&obs, "geometry/declared-adjacency"), Verdict::Refuted);
}

#[test]
fn groups_that_never_meet_in_a_region_do_not_add_up_in_its_demand() {
    // g2's state in A is unreachable: only g1's 40 robots can be in A at once, not 80
    // (80 would exceed the packing bound of about 74 at D_s = 0.3 and be refuted).
    let mut p = two_rooms((0.5, 1.5), 0.3, 40, None);
    p["teams"][0]["groups"].as_array_mut().unwrap().push(json!({
        "name": "g2", "robots": 40,
        "lts": { "initial": "q0", "states": { "q0": { "region": "B" }, "q1": { "region": "A" } }, "transitions": [["q0", "q0"], ["q1", "q0"]] }
    }));
    let obs = geometry(&p);
    let o = obligation(&obs, "geometry/capacity/t/A");
    assert_eq!(evidence!(o, Capacity).demand, 40);
    assert_eq!(evidence!(o, Capacity).groups, ["g"]);
    assert_ne!(o.verdict, Verdict::Refuted);
}

#[test]
fn a_roadmap_with_an_isolated_node_is_refuted_and_a_connected_one_holds() {
    let mut p = two_rooms((0.5, 1.5), 0.15, 1, None);
    p["roadmap"] = json!({ "nodes": { "a": [1.0, 1.0], "b": [3.0, 1.0], "c": [1.0, 1.6] }, "edges": [["a", "b"]] });
    let obs = geometry(&p);
    let o = obligation(&obs, "geometry/roadmap");
    assert_eq!(o.verdict, Verdict::Refuted);
    assert_eq!(evidence!(o, Roadmap).faults[0], RoadmapFaultRecord::Disconnected { nodes: vec!["c".into()] });
    p["roadmap"]["edges"] = json!([["a", "b"], ["a", "c"]]);
    assert_eq!(verdict(&geometry(&p), "geometry/roadmap"), Verdict::Holds);
}
