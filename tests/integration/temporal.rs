//! Temporal and sync obligations through `verify`, on hand-made plans whose
//! answers are known: interchangeable groups are explored once per orbit
//! (with the partial-order reduction on top), the deadlock search keeps
//! every deadlock with persistent sets, and the answers are the unreduced
//! ones.

use crate::common;
use crate::evidence;

use swarmcheck::cert::model::{Family, Verdict};
use swarmcheck::check::formula::{check_formula_with_tgba, Outcome, Reduction};
use swarmcheck::skeleton::Scope;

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
    // Four copies of one controller: 6^4 = 1296 global states, 126 orbits;
    // the partial-order reduction keeps fewer still.
    let p = plan(&["A B C", "A B C", "A B C", "A B C"], "G !D & G F A");
    let obs = temporal(&p);
    for id in ["temporal/t/swarm/1", "temporal/t/swarm/2"] {
        let o = obs.iter().find(|o| o.id.to_string() == id).unwrap();
        assert_eq!(o.verdict, Verdict::Holds, "{id}");
        assert!(o.method.algorithm.contains("symmetry") && o.method.algorithm.contains("partial-order"), "{}", o.method.algorithm);
        assert!(o.method.states.unwrap() < 126 * 2, "{id}: {:?}", o.method.states);
        assert!(o.method.assumptions.iter().any(|a| a.contains("g0 ~ g1 ~ g2 ~ g3")), "{:?}", o.method.assumptions);
    }
    // Deadlock freedom with persistent sets: far fewer than the 1296 states.
    let dl = obs.iter().find(|o| o.id.to_string() == "sync/t/deadlock").unwrap();
    assert_eq!(dl.verdict, Verdict::Holds);
    assert!(dl.method.states.unwrap() < 126, "{:?}", dl.method.states);
    assert_eq!(evidence!(dl, DeadlockFree).starved_groups.as_deref().map(|s| s.len()), Some(0));
}

/// Twenty identical groups meeting at two barriers, with a liveness and a
/// mutual-exclusion conjunct: decided over orbit representatives with the
/// partial-order reduction, in a few thousand states.
#[test]
fn twenty_identical_groups_are_decided_in_few_states() {
    let runs = vec!["A* B C* D"; 20];
    let obs = temporal(&plan(&runs, "G F A & G !(B & D)"));
    for id in ["temporal/t/swarm/1", "temporal/t/swarm/2", "sync/t/deadlock"] {
        let o = obs.iter().find(|o| o.id.to_string() == id).unwrap();
        assert_eq!(o.verdict, Verdict::Holds, "{id}");
        assert!(o.method.states.unwrap() < 20_000, "{id}: {:?}", o.method.states);
    }
    // Without the barriers the groups drift apart: the exclusion fails, and
    // the lasso comes from the search without symmetry.
    let runs = vec!["A B C D"; 20];
    let obs = temporal(&plan(&runs, "G !(B & D)"));
    let o = obs.iter().find(|o| o.id.to_string() == "temporal/t/swarm/1").unwrap();
    assert_eq!(o.verdict, Verdict::Refuted);
    assert!(evidence!(o, Lasso).replayed);
}

#[test]
fn a_violated_invariant_of_symmetric_groups_still_gets_a_replayed_lasso() {
    let p = plan(&["A B C", "A B C", "A B C"], "G !(A & C)");
    let obs = temporal(&p);
    let o = obs.iter().find(|o| o.id.to_string() == "temporal/t/swarm/1").unwrap();
    assert_eq!(o.verdict, Verdict::Refuted);
    assert!(evidence!(o, Lasso).replayed);
    assert!(!evidence!(o, Lasso).lasso.cycle.is_empty());
}

#[test]
fn crossed_barriers_of_symmetric_groups_are_a_deadlock_with_a_path() {
    // The copies wait at label a first, g2 at label b first: nobody is ever released.
    let p = plan(&["A*a B*b", "A*a B*b", "C*b D*a"], "G !D");
    let obs = temporal(&p);
    let dl = obs.iter().find(|o| o.id.to_string() == "sync/t/deadlock").unwrap();
    assert_eq!(dl.verdict, Verdict::Refuted);
    assert!(!dl.method.algorithm.contains("symmetry"), "the counterexample comes from the search without symmetry");
    assert!(!evidence!(dl, DeadlockPath).path.is_empty());
    // Without the crossing, the same groups synchronize.
    let p = plan(&["A*a B*b", "A*a B*b", "C*a D*b"], "G !D");
    let dl = temporal(&p).into_iter().find(|o| o.id.to_string() == "sync/t/deadlock").unwrap();
    assert_eq!(dl.verdict, Verdict::Holds);
}

/// The warehouse-style plan of the benchmarks: 8 single-robot groups on
/// loops of 6 to 8 regions, two barriers, a liveness and two mutual
/// exclusion conjuncts. Its unreduced product is beyond the default state
/// limit; the partial-order reduction decides every conjunct.
fn warehouse(keep: Option<&[usize]>) -> swarmcheck::plan::Plan {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/data/warehouse8.json");
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    if let Some(keep) = keep {
        let groups = v["teams"][0]["groups"].as_array().unwrap().clone();
        v["teams"][0]["groups"] = keep.iter().map(|&g| groups[g].clone()).collect();
    }
    common::plan_from(&v.to_string())
}

const WAREHOUSE_CONJUNCTS: [&str; 3] = ["G F R00", "G !(R11 & R22 & R12)", "G !(R03 & R30 & R33)"];

fn check_both(p: &swarmcheck::plan::Plan, text: &str, max_states: usize) -> (Outcome, Outcome) {
    let names: Vec<String> = p.workspace.regions.iter().map(|r| r.name.clone()).collect();
    let f = swarmcheck::ltl::parse(text).unwrap();
    let negated = swarmcheck::automata::ltl_to_tgba(&swarmcheck::ltl::negate(&f)).unwrap();
    let budget = swarmcheck::limits::Budget::states(max_states);
    let teams: Vec<&swarmcheck::plan::Team> = p.teams.iter().collect();
    let run = |r| check_formula_with_tgba(&teams, names.len(), &names, &f, &negated, Scope::Team, &budget, r);
    (run(Reduction::None), run(Reduction::PartialOrder))
}

fn verdict(o: &Outcome) -> &'static str {
    match o {
        Outcome::Holds { .. } => "holds",
        Outcome::Violated { .. } => "violated",
        Outcome::Inconclusive { .. } => "inconclusive",
    }
}

#[test]
fn warehouse_conjuncts_are_decided_with_the_verdicts_of_the_full_product() {
    // Copies with four of the eight groups (both barriers kept), small
    // enough for the full product: the reduced search agrees on each.
    let mut seen = std::collections::BTreeSet::new();
    for keep in [[0, 1, 2, 3], [0, 2, 5, 6], [1, 3, 4, 7]] {
        let p = warehouse(Some(&keep));
        for text in WAREHOUSE_CONJUNCTS {
            let (full, reduced) = check_both(&p, text, 3_000_000);
            assert_ne!(verdict(&full), "inconclusive", "{keep:?} {text}: {full:?}");
            assert_eq!(verdict(&full), verdict(&reduced), "{keep:?} {text}");
            seen.insert(verdict(&full));
        }
    }
    assert_eq!(seen.len(), 2, "{seen:?}");
    // All eight groups: decided with the reduction, far below the limit
    // the unreduced search hits (5,000,000 states without a verdict).
    let p = warehouse(None);
    let obs = temporal(&p);
    let expected = [Verdict::Holds, Verdict::Refuted, Verdict::Refuted];
    for (k, want) in expected.iter().enumerate() {
        let o = obs.iter().find(|o| o.id.to_string() == format!("temporal/t/swarm/{}", k + 1)).unwrap();
        assert_eq!(&o.verdict, want, "{}", o.id);
        assert!(o.method.algorithm.contains("partial-order reduction"), "{}", o.method.algorithm);
        assert!(o.method.states.unwrap() < 200_000, "{}: {:?} states", o.id, o.method.states);
    }
}
