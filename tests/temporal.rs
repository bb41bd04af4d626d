//! Temporal and sync obligations through `verify`, on hand-made plans whose
//! answers are known: interchangeable groups are explored once per orbit for
//! invariants and deadlock freedom, and the answer is the unreduced one.

mod common;

use swarmcheck::cert::model::{Family, Verdict};

fn plan(runs: &[&str], swarm: &str) -> swarmcheck::plan::Plan {
    let groups: Vec<String> = runs.iter().enumerate().map(|(g, r)| format!(r#"{{ "name": "g{g}", "robots": 1, "run": "{r}" }}"#)).collect();
    let text = format!(
        r#"{{ "swarmcheck": 1, "name": "sym",
  "workspace": {{ "boundary": [[0,0],[4,0],[4,1],[0,1]],
    "regions": {{ "A": {{ "polygon": [[0,0],[1,0],[1,1],[0,1]] }}, "B": {{ "polygon": [[1,0],[2,0],[2,1],[1,1]] }},
                 "C": {{ "polygon": [[2,0],[3,0],[3,1],[2,1]] }}, "D": {{ "polygon": [[3,0],[4,0],[4,1],[3,1]] }} }} }},
  "robots": {{ "safety_distance": 0.1, "max_speed": 0.2, "gamma": 10 }},
  "controller": {{ "mode": "decentralized", "dt": 0.05, "nominal_gain": 1 }},
  "teams": [{{ "name": "t", "spec": {{ "swarm": "{swarm}" }}, "groups": [{}] }}] }}"#,
        groups.join(", ")
    );
    common::plan_from(&text)
}

fn temporal(p: &swarmcheck::plan::Plan) -> Vec<swarmcheck::cert::model::Obligation> {
    common::verify_plan(p, &common::only(&[Family::Temporal, Family::Sync])).certificate.obligations
}

#[test]
fn interchangeable_groups_are_explored_once_per_orbit() {
    // Four copies of one controller: 6^4 = 1296 global states, 126 orbits.
    let p = plan(&["A B C", "A B C", "A B C", "A B C"], "G !D & G F A");
    let obs = temporal(&p);
    let inv = obs.iter().find(|o| o.id == "temporal/t/swarm/1").unwrap();
    assert_eq!(inv.verdict, Verdict::Holds);
    assert!(inv.method.algorithm.contains("symmetry"), "{}", inv.method.algorithm);
    assert_eq!(inv.method.states, Some(126));
    // The liveness conjunct is not an invariant: the full product check decides it.
    let live = obs.iter().find(|o| o.id == "temporal/t/swarm/2").unwrap();
    assert_eq!(live.verdict, Verdict::Holds);
    assert!(live.method.algorithm.contains("Couvreur"));
    let dl = obs.iter().find(|o| o.id == "sync/t/deadlock").unwrap();
    assert_eq!((dl.verdict, dl.method.states), (Verdict::Holds, Some(126)));
}

#[test]
fn a_violated_invariant_of_symmetric_groups_still_gets_a_replayed_lasso() {
    let p = plan(&["A B C", "A B C", "A B C"], "G !(A & C)");
    let obs = temporal(&p);
    let o = obs.iter().find(|o| o.id == "temporal/t/swarm/1").unwrap();
    assert_eq!(o.verdict, Verdict::Refuted);
    assert!(evidence!(o, Lasso).replayed);
    assert!(!evidence!(o, Lasso).lasso.cycle.is_empty());
}

#[test]
fn crossed_barriers_of_symmetric_groups_are_a_deadlock_with_a_path() {
    // The copies wait at label a first, g2 at label b first: nobody is ever released.
    let p = plan(&["A*a B*b", "A*a B*b", "C*b D*a"], "G !D");
    let obs = temporal(&p);
    let dl = obs.iter().find(|o| o.id == "sync/t/deadlock").unwrap();
    assert_eq!(dl.verdict, Verdict::Refuted);
    assert!(!dl.method.algorithm.contains("symmetry"), "the counterexample comes from the unreduced search");
    assert!(!evidence!(dl, DeadlockPath).path.is_empty());
    // Without the crossing, the same groups synchronize and the reduced search says so.
    let p = plan(&["A*a B*b", "A*a B*b", "C*a D*b"], "G !D");
    let dl = temporal(&p).into_iter().find(|o| o.id == "sync/t/deadlock").unwrap();
    assert_eq!(dl.verdict, Verdict::Holds);
    assert!(dl.method.algorithm.contains("symmetry"));
}
