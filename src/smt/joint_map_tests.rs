//! The map-aware `joint-feasibility` claim on small plans: what the map and
//! the obstacles' stated regions let z3 prove, and what stays refuted.

use super::obligations::{exposure, joint_feasibility};
use super::*;
use crate::plan::Plan;

const TIMEOUT_MS: u64 = 60_000;

/// A 10 m square room with one region `P` in its middle; `obstacles` and
/// the robots' groups as JSON fragments.
fn room(robots: usize, obstacles: &str) -> Plan {
    let text = format!(
        r#"{{
  "swarmcheck": 1,
  "name": "middle",
  "workspace": {{
    "boundary": [[0,0],[10,0],[10,10],[0,10]],
    "regions": {{ "P": {{ "polygon": [[4,4],[6,4],[6,6],[4,6]] }}, "Q": {{ "polygon": [[0,0],[1,0],[1,1],[0,1]] }} }}
  }},
  "robots": {{ "safety_distance": 0.15, "max_speed": 0.2, "gamma": 100.0 }},
  "controller": {{ "mode": "decentralized", "dt": 0.02, "nominal_gain": 1.0 }},
  "dynamic_obstacles": [ {obstacles} ],
  "teams": [{{ "name": "t", "spec": {{ "swarm": "G F P" }}, "groups": [{{ "name": "g", "robots": {robots}, "run": "P*" }}] }}]
}}"#
    );
    crate::plan::load("middle.json", &text).unwrap()
}

fn claim(plan: &Plan) -> ProofObligation {
    let team = &plan.teams[0];
    joint_feasibility::build_map(plan, team.max_speed, &exposure::exposure(plan, team))
}

#[test]
fn a_person_in_the_robots_own_region_can_pin_it_against_the_regions_edge() {
    // P's edges are the virtual walls that keep the robot in P (space in no
    // region lies beyond them), so the person, who may be anywhere in P, can
    // press the robot against one: no lower bound on those rows.
    let plan = room(1, r#"{ "name": "person", "max_speed": 0.1, "regions": ["P"] }"#);
    let ob = claim(&plan);
    assert!(ob.assumptions[0].contains("inside regions P") && ob.assumptions[0].contains("h >= 0.000 m"), "{:?}", ob.assumptions);
    let SmtOutcome::Refuted { explanation, .. } = check(&ob, TIMEOUT_MS) else { panic!("expected refuted: {}", ob.smtlib) };
    assert!(explanation.contains("wall/disc"), "{explanation}");
}

#[test]
fn a_second_robot_can_pin_the_first_against_the_person() {
    let plan = room(2, r#"{ "name": "person", "max_speed": 0.1, "regions": ["P"] }"#);
    let SmtOutcome::Refuted { explanation, .. } = check(&claim(&plan), TIMEOUT_MS) else { panic!("expected refuted") };
    assert!(explanation.contains("robot"), "{explanation}");
}

#[test]
fn two_people_in_the_same_region_can_close_from_opposite_sides() {
    let plan =
        room(1, r#"{ "name": "person", "max_speed": 0.1, "regions": ["P"] }, { "name": "cart", "max_speed": 0.1, "regions": ["P"] }"#);
    assert!(matches!(check(&claim(&plan), TIMEOUT_MS), SmtOutcome::Refuted { .. }));
}

#[test]
fn a_person_anywhere_can_pin_the_robot_against_a_wall() {
    let plan = room(1, r#"{ "name": "person", "max_speed": 0.1 }"#);
    let ob = claim(&plan);
    let SmtOutcome::Refuted { explanation, .. } = check(&ob, TIMEOUT_MS) else { panic!("expected refuted") };
    assert!(explanation.contains("wall/disc"), "{explanation}");
    assert!(ob.assumptions[0].contains("anywhere inside the boundary"), "{:?}", ob.assumptions);
}

#[test]
fn a_person_kept_out_of_reach_of_every_frame_leaves_every_row_satisfied_by_zero() {
    // The robots stay in Q, the person in P, 3 m away.
    let mut plan = room(
        3,
        r#"{ "name": "person", "max_speed": 0.1, "regions": ["P"] }, { "name": "dog", "max_speed": 0.3, "speed_norm": "linf", "regions": ["P"] }"#,
    );
    let q = plan.workspace.regions.iter().position(|r| r.name == "Q").unwrap();
    for s in &mut plan.teams[0].groups[0].lts.states {
        s.region = q;
    }
    let ob = claim(&plan);
    assert_eq!(ob.semantics, Semantics::JointFeasibilityStatic);
    assert_eq!(check(&ob, TIMEOUT_MS), SmtOutcome::Proved, "{}", ob.smtlib);
    let obstacles: Vec<&String> = ob.assumptions.iter().filter(|a| a.starts_with("dynamic obstacle")).collect();
    assert_eq!(obstacles.len(), 2);
    assert!(obstacles.iter().all(|a| a.contains("beyond its reach")), "{:?}", ob.assumptions);
    assert!(ob.assumptions.iter().any(|a| a.contains("every robot in its frame's area") && a.contains("step-safe")));
}

#[test]
fn the_far_claim_is_not_vacuous() {
    // The same script with the distance the map keeps lowered below the reach must be refuted by z3.
    let mut plan = room(1, r#"{ "name": "person", "max_speed": 0.1, "regions": ["P"] }"#);
    let q = plan.workspace.regions.iter().position(|r| r.name == "Q").unwrap();
    plan.teams[0].groups[0].lts.states[0].region = q;
    let team = &plan.teams[0];
    let mut e = exposure::exposure(&plan, team);
    assert!(e.cases.is_empty());
    e.far[0].2 = 0.2;
    let ob = joint_feasibility::build_map(&plan, team.max_speed, &e);
    assert!(matches!(check(&ob, TIMEOUT_MS), SmtOutcome::ModelNotConfirmed { .. } | SmtOutcome::Refuted { .. }));
}

#[test]
fn a_standing_obstacle_next_to_the_person_pins_a_lone_robot() {
    // A pillar (max_speed 0) in the person's region: robot, pillar and person in a line.
    let plan =
        room(1, r#"{ "name": "person", "max_speed": 0.1, "regions": ["P"] }, { "name": "pillar", "max_speed": 0.0, "regions": ["P"] }"#);
    let ob = claim(&plan);
    let SmtOutcome::Refuted { explanation, .. } = check(&ob, TIMEOUT_MS) else { panic!("expected refuted:\n{}", ob.smtlib) };
    assert!(explanation.contains("pillar"), "{explanation}");
}
