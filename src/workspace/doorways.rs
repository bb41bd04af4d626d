//! Doorways kept clear (`geometry/doorway-clear/<region>`, a finding): where
//! robots stand still in a region, nothing should stand in the way of the
//! groups that pass through it.
//!
//! A *doorway* of region R is an opening onto a neighbour S
//! (`adjacency::openings`: their shared boundary minus the walls on it, at
//! least `2 D_s` long) that some group's controller crosses, a transition
//! between R and S in either direction. Two kinds of items:
//!
//! - a point robots stand at in R (its stations, or its goal) within
//!   `D_s` plus a stopping distance of a doorway of R that a group crosses
//!   other than one that stands in R: a robot parked there blocks the
//!   doorway for the crossing group, whose barrier rows stop it `D_s` short.
//!   The stopping distance is, for the fastest team, one control period at
//!   full speed (`alpha dt`) plus its braking distance `alpha^2 / (2 a)`
//!   when its model has an acceleration limit `a`.
//! - a barrier state of a group in R while another group passes through R
//!   (it has a state in R entered from one region and left for a different
//!   one): the waiting robots stand where the passing group goes.
//!
//! Neither is a proof of a stall (robots slide around each other, and a
//! waiting group may be gone before the other arrives), so this is a finding
//! beside the verdicts, with the groups named; the closed loop's `progress`
//! shows what happens.

use crate::geom::{Segment, Vec2};
use crate::plan::Plan;

use super::Obstacles;

/// A standing point too near a crossed doorway.
#[derive(Clone, Debug, PartialEq)]
pub struct NearDoorway {
    pub point: Vec2,
    /// The station's index, or `None` for the goal.
    pub station: Option<usize>,
    pub doorway: Segment,
    /// The region on the doorway's other side.
    pub to: usize,
    pub distance: f64,
    /// Groups (by name, `team.group`) that stand in the region, and that cross the doorway.
    pub standing: Vec<String>,
    pub crossing: Vec<String>,
}

/// A group's barrier state in a region another group passes through.
#[derive(Clone, Debug, PartialEq)]
pub struct WaitingInPassage {
    pub group: String,
    pub passing: Vec<String>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct DoorwayClear {
    pub region: usize,
    /// `D_s` plus the stopping distance (m).
    pub required: f64,
    pub near: Vec<NearDoorway>,
    pub waiting: Vec<WaitingInPassage>,
}

/// The stopping distance the finding allows for (module comment).
pub fn stopping_distance(plan: &Plan) -> f64 {
    let dt = plan.controller.dt;
    plan.teams
        .iter()
        .map(|t| t.max_speed * dt + t.model.max_acceleration.map_or(0.0, |a| t.max_speed * t.max_speed / (2.0 * a)))
        .fold(0.0, f64::max)
}

/// Every region with an item, in region order.
pub fn doorway_clear(plan: &Plan, obstacles: &Obstacles, targets: &[Vec<Vec2>]) -> Vec<DoorwayClear> {
    let regions = &plan.workspace.regions;
    let required = plan.robots.safety_distance + stopping_distance(plan);
    let groups: Vec<(String, &crate::plan::Group)> =
        plan.teams.iter().flat_map(|t| t.groups.iter().map(move |g| (format!("{}.{}", t.name, g.name), g))).collect();
    let stands = |g: &crate::plan::Group, r: usize| g.lts.states.iter().any(|s| s.region == r);
    let crosses = |g: &crate::plan::Group, a: usize, b: usize| {
        g.lts.succ.iter().enumerate().any(|(q, succ)| {
            succ.iter().any(|&q2| {
                let (x, y) = (g.lts.states[q].region, g.lts.states[q2].region);
                (x, y) == (a, b) || (x, y) == (b, a)
            })
        })
    };
    let mut out = Vec::new();
    for r in 0..regions.len() {
        let standing: Vec<&String> = groups.iter().filter(|(_, g)| stands(g, r)).map(|(n, _)| n).collect();
        let mut near = Vec::new();
        for s in (0..regions.len()).filter(|&s| s != r) {
            let crossing: Vec<&String> = groups.iter().filter(|(_, g)| crosses(g, r, s)).map(|(n, _)| n).collect();
            if crossing.is_empty() || !crossing.iter().any(|c| standing.iter().any(|h| h != c)) {
                continue;
            }
            for doorway in super::adjacency::openings_between(plan, obstacles, r, s) {
                for (k, &p) in targets[r].iter().enumerate() {
                    let distance = doorway.distance_to_point(p);
                    if distance < required {
                        near.push(NearDoorway {
                            point: p,
                            station: (!regions[r].stations.is_empty()).then_some(k),
                            doorway,
                            to: s,
                            distance,
                            standing: standing.iter().map(|n| n.to_string()).collect(),
                            crossing: crossing.iter().map(|n| n.to_string()).collect(),
                        });
                    }
                }
            }
        }
        let passing: Vec<&String> = groups.iter().filter(|(_, g)| passes_through(g, r)).map(|(n, _)| n).collect();
        let mut waiting = Vec::new();
        for (name, g) in &groups {
            let waits = g.lts.states.iter().any(|st| st.region == r && st.sync.is_some());
            let others: Vec<String> = passing.iter().filter(|p| **p != name).map(|p| p.to_string()).collect();
            if waits && !others.is_empty() {
                waiting.push(WaitingInPassage { group: name.clone(), passing: others });
            }
        }
        if !near.is_empty() || !waiting.is_empty() {
            out.push(DoorwayClear { region: r, required, near, waiting });
        }
    }
    out
}

/// Whether the group enters region `r` from one region and leaves it for another.
fn passes_through(g: &crate::plan::Group, r: usize) -> bool {
    let lts = &g.lts;
    (0..lts.states.len()).filter(|&q| lts.states[q].region == r).any(|q| {
        let before: Vec<usize> =
            (0..lts.states.len()).filter(|&p| lts.succ[p].contains(&q)).map(|p| lts.states[p].region).filter(|&x| x != r).collect();
        let after: Vec<usize> = lts.succ[q].iter().map(|&p| lts.states[p].region).filter(|&x| x != r).collect();
        before.iter().any(|a| after.iter().any(|b| a != b))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rooms A and C either side of a hall B; `goal_a` is A's goal.
    fn plan(goal_a: [f64; 2], runs: [&str; 2]) -> Plan {
        let text = format!(
            r#"{{
  "swarmcheck": 1, "name": "hall",
  "workspace": {{
    "boundary": [[0,0],[6,0],[6,2],[0,2]],
    "regions": {{
      "A": {{ "polygon": [[0,0],[2,0],[2,2],[0,2]], "goal": [{}, {}] }},
      "B": {{ "polygon": [[2,0],[4,0],[4,2],[2,2]] }},
      "C": {{ "polygon": [[4,0],[6,0],[6,2],[4,2]] }}
    }},
    "walls": [[[2,0],[2,0.6]], [[2,1.4],[2,2]]]
  }},
  "robots": {{ "safety_distance": 0.2, "max_speed": 0.5, "gamma": 50 }},
  "controller": {{ "mode": "decentralized", "dt": 0.1, "nominal_gain": 1 }},
  "teams": [{{ "name": "t", "spec": {{ "swarm": "G F C" }}, "groups": [
    {{ "name": "g1", "robots": 1, "run": "{}" }},
    {{ "name": "g2", "robots": 1, "run": "{}" }} ] }}]
}}"#,
            goal_a[0], goal_a[1], runs[0], runs[1]
        );
        crate::plan::load("hall.json", &text).expect("valid")
    }

    fn items(p: &Plan) -> Vec<DoorwayClear> {
        let targets = crate::workspace::targets(p, &crate::workspace::goals(p));
        doorway_clear(p, &Obstacles::of(p), &targets)
    }

    #[test]
    fn a_goal_in_front_of_a_doorway_another_group_crosses_is_named_with_both_groups() {
        // g2 stands in A, g1 crosses the doorway A-B; A's goal 0.15 m in front of it.
        let p = plan([1.85, 1.0], ["A B", "A"]);
        let found = items(&p);
        let a = found.iter().find(|d| d.region == 0).expect("A has an item");
        assert!((a.required - (0.2 + 0.5 * 0.1)).abs() < 1e-12);
        assert_eq!(a.near.len(), 1);
        let n = &a.near[0];
        assert_eq!(
            (n.to, n.station, n.standing.clone(), n.crossing.clone()),
            (1, None, vec!["t.g1".into(), "t.g2".into()], vec!["t.g1".into()])
        );
        assert!((n.distance - 0.15).abs() < 1e-12);
        // The same goal 1 m back is clear.
        assert!(items(&plan([1.0, 1.0], ["A B", "A"])).iter().all(|d| d.region != 0));
        // A doorway only the standing group itself crosses is its own business.
        assert!(items(&plan([1.85, 1.0], ["A B", "C"])).iter().all(|d| d.region != 0));
    }

    #[test]
    fn a_barrier_in_a_hall_another_group_passes_through_is_in_its_way() {
        // g1 goes A -> B -> C and back through B; g2 waits at a barrier in B.
        let p = plan([1.0, 1.0], ["A B C B", "B* C"]);
        let b = items(&p).into_iter().find(|d| d.region == 1).expect("B has an item");
        assert_eq!(b.waiting, vec![WaitingInPassage { group: "t.g2".into(), passing: vec!["t.g1".into()] }]);
    }
}
