//! An impassable 0.20 m doorway (`D_s` 0.15):
//! the verdicts are what the analysis says. Geometry refutes the steps
//! through it (no passage with `D_s` on both sides); the barrier sampling
//! visits the doorway's jambs in its own stratum and finds the rows
//! feasible there (the barrier stops a robot at the jambs, it does not
//! make the QP infeasible); the closed loop shows the robots stuck, which
//! `progress` reports as a possible continuous-level deadlock.

use crate::common;

use std::path::Path;

use swarmcheck::cert::evidence::Evidence;
use swarmcheck::cert::model::Verdict;
use swarmcheck::verify::Options;

#[test]
fn an_impassable_doorway_is_refuted_by_geometry_and_sampled_at_its_jambs() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/narrow/doorway.json");
    let opts = Options { samples: 20_000, simulation_runs: 2, ..Options::default() };
    let (_out, _plan, _bytes, v) = common::verify_into_temp(&path, &opts);
    let find = |id: &str| v.certificate.obligations.iter().find(|o| o.id.to_string() == id).unwrap_or_else(|| panic!("no {id}"));
    assert_eq!(find("geometry/adjacency/t/g").verdict, Verdict::Refuted);
    assert_eq!(find("geometry/adjacency/t/h").verdict, Verdict::Refuted);
    let feasible = find("barrier/t/sampled/feasible");
    assert_eq!(feasible.verdict, Verdict::Statistical);
    let Evidence::Sampled(e) = &feasible.evidence else { panic!("sampled evidence") };
    let walls = e.strata.iter().find(|s| s.stratum == "walls-and-doorways").expect("the walls stratum");
    assert_eq!(walls.samples, 4_000);
    assert!(walls.placement_failures < 100, "{walls:?}");
    assert_eq!(walls.failures, 0);
    assert_eq!(find("simulation/t/progress").verdict, Verdict::Inconclusive);
    assert_ne!(v.certificate.verdict, swarmcheck::cert::model::Overall::Certified);
}
