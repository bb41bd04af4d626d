//! Tests of the barrier obligations on the reference's example plans and on
//! small plans with known answers.

use super::barrier::*;
use super::barrier_recheck::{recheck, ConfigurationRecheck};
use super::family::Draws;
use crate::barrier::configuration::Draws as Drawn;
use crate::barrier::configuration::{evaluate, Config, Property, PropertyStatus, TeamModel};
use crate::barrier::controller::Solver;
use crate::barrier::worst_case::structured_cases;
use crate::cert::evidence::Configuration;
use crate::cert::evidence::{BarrierCounterexample, DeadlockPreconditionEvidence, Evidence, RoadmapCoverageEvidence, SampledEvidence};
use crate::cert::model::{Family, Obligation, OutputFile, Verdict};
use crate::geom::Vec2;
use crate::plan::{Plan, RegionPair};

fn load(name: &str) -> Plan {
    let path = format!("{}/specs/{name}.json", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).expect("spec file");
    crate::plan::load(&path, &text).expect("valid plan")
}

fn settings(samples: u64) -> BarrierSettings {
    // No certification gate here: these tests pin the campaign's counts and verdicts.
    BarrierSettings {
        seed: 7,
        samples,
        confidence: 0.99,
        budget: crate::limits::Budget::states(5_000_000),
        max_bound: 1.0,
        max_nominal_bound: 1.0,
    }
}

fn sampled(o: &Obligation) -> &SampledEvidence {
    match &o.evidence {
        Evidence::Sampled(e) => e,
        other => panic!("{}: not sampled evidence: {other:?}", o.id),
    }
}

fn precondition(o: &Obligation) -> &DeadlockPreconditionEvidence {
    match &o.evidence {
        Evidence::DeadlockPrecondition(e) => e,
        other => panic!("{}: not deadlock-precondition evidence: {other:?}", o.id),
    }
}

fn coverage(o: &Obligation) -> &RoadmapCoverageEvidence {
    match &o.evidence {
        Evidence::RoadmapCoverage(e) => e,
        other => panic!("{}: not roadmap-coverage evidence: {other:?}", o.id),
    }
}

type Out = (Vec<Obligation>, Vec<OutputFile>);

/// The barrier family's sampled obligations of `plan.teams[team_index]` and
/// their files, every team's reachable occupancies computed with `s.budget`.
fn barrier_obligations(plan: &Plan, team_index: usize, s: &BarrierSettings) -> Out {
    let all: Vec<_> =
        plan.teams.iter().map(|t| crate::skeleton::reachable_occupancies(t, plan.workspace.regions.len(), &s.budget)).collect();
    let why = all[team_index].as_ref().err().cloned().unwrap_or_default();
    let of: Vec<Option<&[Vec<RegionPair>]>> = all.iter().map(|r| r.as_ref().ok().map(|v| v.as_slice())).collect();
    let t = team_sampling(plan, team_index, &of, &why, s, Draws::All);
    (t.obligations, t.files)
}

fn render(r: &Out) -> String {
    let mut s = serde_json::to_string_pretty(&r.0).unwrap();
    for f in &r.1 {
        s.push_str(&f.path);
        s.push_str(&f.contents);
    }
    s
}

fn find<'a>(r: &'a Out, id: &str) -> &'a Obligation {
    r.0.iter()
        .find(|o| o.id.to_string() == id)
        .unwrap_or_else(|| panic!("no obligation {id}: {:?}", r.0.iter().map(|o| &o.id).collect::<Vec<_>>()))
}

/// The file at `name`: its path, or its name inside `counterexamples/<plan>/`.
fn file<'a>(r: &'a Out, name: &str) -> &'a str {
    &r.1.iter().find(|f| f.path == name || f.path.rsplit('/').next() == Some(name)).unwrap_or_else(|| panic!("no file {name}")).contents
}

/// Reads a configuration of a counterexample file back (names to indices).
fn parse_config(model: &TeamModel, v: &Configuration) -> Option<Config> {
    let g = model.roster.group_index(&v.mv.group)?;
    let state = |name: &str| model.state_names[g].iter().position(|n| n == name);
    let (from, to) = (state(&v.mv.from)?, state(&v.mv.to)?);
    let move_index = model.moves.iter().position(|m| m.group == g && m.from_state == from && m.to_state == to)?;
    let region = |x: &str| model.compiled.region_names.iter().position(|n| n == x);
    let occupancy = v.occupancy.iter().map(|o| Some(RegionPair::new(region(&o.from)?, region(&o.to)?))).collect::<Option<Vec<_>>>()?;
    let pos = |p: &[f64; 2]| Vec2::new(p[0], p[1]);
    let or_zero = |p: &Option<[f64; 2]>| p.as_ref().map_or(Vec2::zeros(), pos);
    let robots = v.robots.iter().map(|r| pos(&r.position)).collect();
    let obstacles = v.obstacles.iter().map(|o| pos(&o.position)).collect();
    // A plan as deployed reads its draws (absent ones are zero); an ideal plan has none.
    let deployed = model.deployed.as_ref().map(|_| Drawn {
        errors: v.robots.iter().map(|r| or_zero(&r.estimate_error)).collect(),
        previous: v.robots.iter().map(|r| or_zero(&r.previous_velocity)).collect(),
        headings: v.robots.iter().map(|r| r.heading.unwrap_or(0.0)).collect(),
        obstacle_errors: v.obstacles.iter().map(|o| or_zero(&o.estimate_error)).collect(),
        obstacle_previous: v.obstacles.iter().map(|o| or_zero(&o.previous_velocity)).collect(),
    });
    Some(Config { move_index, occupancy, robots, obstacles, deployed })
}

/// Replays a counterexample file written by `barrier_obligations`: one
/// [`ConfigurationRecheck`] per configuration (`None` if the file or the team does not parse).
pub fn recheck_counterexample(plan: &Plan, team_index: usize, text: &str) -> Option<Vec<ConfigurationRecheck>> {
    let model = TeamModel::new(plan, team_index, None)?;
    let doc: BarrierCounterexample = serde_json::from_str(text).ok()?;
    let property = Property::from_name(&doc.property)?;
    let mut out = Vec::new();
    for entry in &doc.configurations {
        // Moves unreachable under `None` do not exist: the static model has every transition.
        let c = parse_config(&model, &entry.configuration)?;
        out.push(recheck(&model, &c, property));
    }
    Some(out)
}

const PROPS: [&str; 6] = ["feasible", "rows-hold", "step-safe", "region-invariant", "nominal-kept", "fallback"];

#[test]
fn every_example_plan_gets_all_obligations_deterministically() {
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    for name in ["paper-example-1", "paper-example-2-1", "paper-example-2", "paper-example-3"] {
        let plan = load(name);
        for (t, team) in plan.teams.iter().enumerate() {
            let s = settings(300);
            let a = barrier_obligations(&plan, t, &s);
            let b = barrier_obligations(&plan, t, &s);
            let c = one.install(|| barrier_obligations(&plan, t, &s));
            assert_eq!(render(&a), render(&b), "{name}: not repeatable");
            assert_eq!(render(&a), render(&c), "{name}: depends on the thread count");
            for p in PROPS {
                let o = find(&a, &format!("barrier/{}/sampled/{p}", team.name));
                assert_eq!(o.family, Family::Barrier);
                let e = sampled(o);
                assert_eq!(e.samples, 300);
                assert!(e.bound.upper_bound > 0.0);
                assert!(e.worst_case.structured_cases > 0, "{name} {p}");
                // Failures and verdict agree; files named by the obligation exist.
                let failures = e.failures;
                assert_eq!(failures == 0, o.verdict == Verdict::Statistical, "{name} {p}: {:?}", o.evidence);
                for f in &o.files {
                    file(&a, f);
                }
            }
            find(&a, &format!("barrier/{}/deadlock-precondition", team.name));
            let has_roadmap = a.0.iter().any(|o| o.id.to_string().ends_with("/roadmap-coverage"));
            assert_eq!(has_roadmap, plan.roadmap.is_some());
            // A different seed changes the samples.
            let d = barrier_obligations(&plan, t, &BarrierSettings { seed: 8, ..s });
            assert_ne!(render(&a), render(&d));
        }
    }
}

#[test]
fn example_1_person_pins_robots_against_walls() {
    // Section 3.3.4 shows (9) feasible for one obstacle alone; with a wall on the
    // other side (h = 0 for both) the QP is infeasible: refuted, re-checked, certified.
    let plan = load("paper-example-1");
    let r = barrier_obligations(&plan, 0, &settings(1000));
    let o = find(&r, "barrier/swarm/sampled/feasible");
    assert_eq!(o.verdict, Verdict::Refuted);
    let text = file(&r, "barrier-swarm-sampled-feasible.json");
    let v: BarrierCounterexample = serde_json::from_str(text).unwrap();
    let first = &v.configurations[0];
    assert!(first.recheck.confirmed);
    assert!(!first.farkas.is_empty());
    let re = recheck_counterexample(&plan, 0, text).unwrap();
    assert!(re.iter().all(|x| matches!(x, ConfigurationRecheck::Confirmed { .. })), "{re:?}");
    let w = find(&r, "barrier/swarm/worst-case/feasible");
    assert_eq!(w.verdict, Verdict::Refuted);
    // The roadmap of example 1 covers the sampled starts and keeps its clearance.
    let rm = find(&r, "barrier/swarm/roadmap-coverage");
    assert_eq!(rm.verdict, Verdict::Statistical, "{:?}", rm.evidence);
}

#[test]
fn a_huge_dt_makes_step_safe_refuted() {
    let mut plan = load("paper-example-2-1");
    let small = barrier_obligations(&plan, 0, &settings(300));
    assert_eq!(find(&small, "barrier/swarm/sampled/step-safe").verdict, Verdict::Statistical);
    plan.controller.dt = 5.0;
    let r = barrier_obligations(&plan, 0, &settings(300));
    let o = find(&r, "barrier/swarm/sampled/step-safe");
    assert_eq!(o.verdict, Verdict::Refuted, "{:?}", o.evidence);
    assert!(sampled(o).worst_margins[0].margin < 0.0);
    let text = file(&r, "barrier-swarm-sampled-step-safe.json");
    let re = recheck_counterexample(&plan, 0, text).unwrap();
    assert!(!re.is_empty() && re.iter().all(|x| matches!(x, ConfigurationRecheck::Confirmed { .. })), "{re:?}");
}

const TWO_OBSTACLES: &str = r#"{
  "swarmcheck": 1,
  "name": "two-obstacles",
  "workspace": {
    "boundary": [[0, 0], [4, 0], [4, 2], [0, 2]],
    "regions": {
      "A": { "polygon": [[0, 0], [2, 0], [2, 2], [0, 2]] },
      "B": { "polygon": [[2, 0], [4, 0], [4, 2], [2, 2]] }
    }
  },
  "robots": { "safety_distance": 0.15, "max_speed": 0.2, "gamma": 50.0 },
  "controller": { "mode": "decentralized", "dt": 0.02, "nominal_gain": 1.0 },
  "dynamic_obstacles": [
    { "name": "p1", "max_speed": 0.1 },
    { "name": "p2", "max_speed": 0.1, "speed_norm": "linf" }
  ],
  "teams": [{
    "name": "solo",
    "spec": { "swarm": "G F A & G F B" },
    "groups": [ { "name": "g", "robots": 1, "run": "A B" } ]
  }]
}"#;

#[test]
fn two_obstacles_closing_from_opposite_sides_refute_feasibility_with_a_farkas_certificate() {
    let plan = crate::plan::load("two-obstacles.json", TWO_OBSTACLES).unwrap();
    let r = barrier_obligations(&plan, 0, &settings(200));
    let w = find(&r, "barrier/solo/worst-case/feasible");
    assert_eq!(w.verdict, Verdict::Refuted, "{:?}", w.evidence);
    let text = file(&r, "barrier-solo-worst-case-feasible.json");
    let v: serde_json::Value = serde_json::from_str(text).unwrap();
    let c = &v["configurations"][0];
    assert_eq!(c["recheck"]["confirmed"], true);
    let farkas = c["farkas"].as_array().unwrap();
    assert!(!farkas.is_empty());
    assert!(farkas[0]["margin"].as_f64().unwrap() > 0.0);
    assert!(farkas[0]["terms"].as_array().unwrap().iter().any(|t| t["row"].get("obstacle").is_some()));
    assert_eq!(
        recheck_counterexample(&plan, 0, text).unwrap(),
        vec![ConfigurationRecheck::Confirmed { margin: recheck_margin(&plan, text) }]
    );

    // Tampered: the second obstacle moved away; the configuration stays valid
    // but the independent re-check no longer reproduces the failure.
    let mut t: serde_json::Value = serde_json::from_str(text).unwrap();
    let obstacles = t["configurations"][0]["configuration"]["obstacles"].as_array_mut().unwrap();
    let robot = &v["configurations"][0]["configuration"]["robots"][0]["position"];
    let (rx, ry) = (robot[0].as_f64().unwrap(), robot[1].as_f64().unwrap());
    for o in obstacles.iter_mut() {
        // Far from the robot, inside the boundary.
        o["position"] = serde_json::json!([if rx < 2.0 { 3.8 } else { 0.2 }, if ry < 1.0 { 1.8 } else { 0.2 }]);
    }
    let tampered = serde_json::to_string(&t).unwrap();
    let re = recheck_counterexample(&plan, 0, &tampered).unwrap();
    assert!(matches!(&re[0], ConfigurationRecheck::NotReproduced { .. }), "{re:?}");
}

/// What the fallback costs is measured where it runs: two obstacles closing
/// in from opposite sides leave the robot's QP without a solution; under
/// `stop` it stands, and an obstacle moving straight at it ends the period
/// closer than `D_s`. The counterexample shows the inputs that ran (zero).
#[test]
fn where_the_qp_has_no_solution_the_fallback_is_measured_and_a_stopped_robot_is_hit() {
    let plan = crate::plan::load("two-obstacles.json", TWO_OBSTACLES).unwrap();
    let r = barrier_obligations(&plan, 0, &settings(2000));
    let w = find(&r, "barrier/solo/worst-case/fallback");
    assert_eq!(w.verdict, Verdict::Refuted, "{:?}", w.evidence);
    let text = file(&r, "barrier-solo-worst-case-fallback.json");
    let v: BarrierCounterexample = serde_json::from_str(text).unwrap();
    let first = &v.configurations[0];
    assert!(first.recheck.confirmed && first.margin.unwrap() < 0.0, "{first:?}");
    assert_eq!(first.inputs, vec![[0.0, 0.0]], "stop: the robot stands");
    let re = recheck_counterexample(&plan, 0, text).unwrap();
    assert!(re.iter().all(|x| matches!(x, ConfigurationRecheck::Confirmed { .. })), "{re:?}");
    let s = find(&r, "barrier/solo/sampled/fallback");
    let f = sampled(find(&r, "barrier/solo/sampled/feasible"));
    assert_eq!(sampled(s).fallback_ran, Some(f.failures + f.undecided));
    assert!(s.method.assumptions.iter().any(|a| a.starts_with("fallback `stop`")), "{:?}", s.method.assumptions);
    // Where every QP is solved the fallback never runs, and the property holds there:
    // the bound is over every placed sample.
    assert_eq!(sampled(s).bound.trials, 2000 - sampled(s).placement_failures);
    assert!(sampled(s).failures <= f.failures + f.undecided);
}

/// Without dynamic obstacles every row's right-hand side is nonnegative on
/// the safe set, so zero input is always feasible: the fallback never runs.
#[test]
fn without_obstacles_the_fallback_never_runs_and_holds() {
    let plan = load("paper-example-2-1");
    assert!(plan.dynamic_obstacles.is_empty());
    let r = barrier_obligations(&plan, 0, &settings(500));
    let s = find(&r, "barrier/swarm/sampled/fallback");
    assert_eq!(sampled(s).fallback_ran, Some(0));
    assert_eq!(s.verdict, Verdict::Statistical);
    assert!(sampled(s).worst_margins.is_empty(), "no margin where the fallback did not run");
    assert!(!r.0.iter().any(|o| o.id.to_string() == "barrier/swarm/worst-case/fallback"));
}

fn recheck_margin(plan: &Plan, text: &str) -> f64 {
    match &recheck_counterexample(plan, 0, text).unwrap()[0] {
        ConfigurationRecheck::Confirmed { margin } => *margin,
        r => panic!("{r:?}"),
    }
}

#[test]
fn a_moved_robot_in_a_step_counterexample_fails_the_recheck() {
    let mut plan = load("paper-example-2-1");
    plan.controller.dt = 5.0;
    let r = barrier_obligations(&plan, 0, &settings(100));
    let text = file(&r, "barrier-swarm-sampled-step-safe.json");
    let mut v: serde_json::Value = serde_json::from_str(text).unwrap();
    // Put a robot on top of another: a placement rule breaks, nothing is confirmed.
    let robots = v["configurations"][0]["configuration"]["robots"].as_array_mut().unwrap();
    let p0 = robots[0]["position"].clone();
    robots[1]["position"] = p0;
    let re = recheck_counterexample(&plan, 0, &serde_json::to_string(&v).unwrap()).unwrap();
    assert!(matches!(&re[0], ConfigurationRecheck::NotReproduced { .. }), "{re:?}");
}

#[test]
fn a_robot_in_a_corner_between_two_walls_is_safe_and_slides_or_stops() {
    // Example 2.1: the corner of region A at the boundary (0, 3): D_s from both walls.
    let plan = load("paper-example-2-1");
    let model = TeamModel::new(&plan, 0, None).unwrap();
    let base = (0..50u64)
        .find_map(|k| {
            let s = crate::barrier::campaign::CampaignSettings {
                seed: 3,
                team_index: 0,
                samples: 1,
                keep_worst: 1,
                keep_failures: 1,
                max_attempts: 200,
            };
            crate::barrier::campaign::generate(&model, &s, k)
        })
        .unwrap();
    let cases = structured_cases(&model, &base);
    let corners: Vec<&Config> = cases.iter().filter(|(n, _)| n == "corner").map(|(_, c)| c).collect();
    assert!(!corners.is_empty());
    let ds = plan.robots.safety_distance;
    let g = model.moves[base.move_index].group;
    let focus = model.roster.first_robot(g).unwrap();
    for c in corners {
        let p = c.robots[focus];
        let mut d: Vec<f64> = model.compiled.walls.iter().map(|w| w.distance_to_point(p)).collect();
        d.sort_by(f64::total_cmp);
        let e = evaluate(&model, c, Solver::Primary);
        assert_eq!(e.checks[Property::Feasible.index()].status, PropertyStatus::Holds);
        assert_eq!(e.checks[Property::StepSafe.index()].status, PropertyStatus::Holds);
        if (d[0] - ds).abs() < 1e-6 && (d[1] - ds).abs() < 1e-6 {
            // Pinned by two walls: the input never points into either.
            let u = e.inputs[focus];
            for w in &model.compiled.walls {
                let q = w.closest_point(p);
                if (p - q).norm() < ds + 1e-6 {
                    assert!((q - p).dot(&u) <= 1e-9, "input {u} into wall at {q}");
                }
            }
        }
    }
    // The boundary corner itself, built by hand.
    let mut c = base.clone();
    let corner = Vec2::new(ds, 3.0 - ds);
    c.robots[focus] = corner;
    if model.valid(&c) {
        let e = evaluate(&model, &c, Solver::Primary);
        assert_eq!(e.checks[Property::StepSafe.index()].status, PropertyStatus::Holds);
    }
}

#[test]
fn reachable_occupancies_restrict_the_moves() {
    let plan = load("paper-example-2-1");
    // g1 and g2 both AT D (region index 3), and g1 moving D -> A (0) while g2 is at D.
    let reach = vec![vec![RegionPair::at(3), RegionPair::at(3)], vec![RegionPair::new(3, 0), RegionPair::at(3)]];
    let r = (team_sampling(&plan, 0, &[Some(&reach)], "", &settings(200), Draws::All).obligations, Vec::new());
    let o = find(&r, "barrier/swarm/sampled/feasible");
    // D -> A twice in g1's controller (from the prefix state and from the
    // loop), and each group parked AT D (the only region either is AT in a
    // given occupancy).
    assert_eq!(sampled(o).moves, 4);
    assert!(sampled(o).unreachable_moves >= 3);
    assert!(o.method.assumptions[0].contains("temporal check"));
}

#[test]
#[ignore]
fn measure_samples_per_second() {
    let plan = load("paper-example-1");
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let t0 = std::time::Instant::now();
    let r = pool.install(|| barrier_obligations(&plan, 0, &settings(100_000)));
    println!("whole barrier family at 100000 samples: {:?} ({} obligations)", t0.elapsed(), r.0.len());
    for name in ["paper-example-2-1", "paper-example-2", "paper-example-3"] {
        let plan = load(name);
        let t0 = std::time::Instant::now();
        for t in 0..plan.teams.len() {
            pool.install(|| barrier_obligations(&plan, t, &settings(100_000)));
        }
        println!("{name}: whole barrier family at 100000 samples per team: {:?}", t0.elapsed());
    }
}

fn wall_plan(roadmap: &str) -> Plan {
    let text = format!(
        r#"{{
  "swarmcheck": 1,
  "name": "wall-before-goal",
  "workspace": {{
    "boundary": [[0, 0], [4, 0], [4, 2], [0, 2]],
    "regions": {{
      "A": {{ "polygon": [[0, 0], [2, 0], [2, 2], [0, 2]], "goal": [0.5, 1.0] }},
      "B": {{ "polygon": [[2, 0], [4, 0], [4, 2], [2, 2]], "goal": [3.0, 1.0] }}
    }},
    "walls": [ [[1.0, 0.5], [1.0, 1.5]] ]
  }},
  "robots": {{ "safety_distance": 0.15, "max_speed": 0.2, "gamma": 50.0 }},
  "controller": {{ "mode": "decentralized", "dt": 0.02, "nominal_gain": 1.0 }}
  {roadmap},
  "teams": [{{
    "name": "solo",
    "spec": {{ "swarm": "G F A & G F B" }},
    "groups": [ {{ "name": "g", "robots": 1, "run": "B A" }} ]
  }}]
}}"#
    );
    crate::plan::load("wall.json", &text).unwrap()
}

#[test]
fn a_wall_between_robot_and_goal_is_a_deadlock_unless_the_roadmap_routes_around() {
    // Point Q of Fig. 4(a): D_s behind the wall on the perpendicular from the goal.
    let plan = wall_plan("");
    let r = barrier_obligations(&plan, 0, &settings(200));
    let d = find(&r, "barrier/solo/deadlock-precondition");
    assert_eq!(d.verdict, Verdict::Refuted, "{:?}", d.evidence);
    assert!(precondition(d).structured_unmitigated > 0);
    let text = file(&r, "barrier-solo-deadlock-precondition.json");
    let v: serde_json::Value = serde_json::from_str(text).unwrap();
    let q = v["configurations"].as_array().unwrap().iter().find(|c| c["origin"] == "wall-before-goal").unwrap();
    let p = &q["configuration"]["robots"][0]["position"];
    assert!((p[0].as_f64().unwrap() - 1.15).abs() < 1e-5 && (p[1].as_f64().unwrap() - 1.0).abs() < 1e-5, "{p}");
    assert_eq!(q["recheck"]["confirmed"], true);

    let plan = wall_plan(
        r#", "roadmap": { "nodes": { "n1": [1.5, 1.8], "n2": [0.5, 1.8], "n3": [3.0, 1.8],
                                    "n4": [1.5, 0.2], "n5": [0.5, 0.2], "n6": [3.0, 0.2] },
                         "edges": [["n1", "n2"], ["n1", "n3"], ["n4", "n5"], ["n4", "n6"], ["n1", "n4"]] }"#,
    );
    let r = barrier_obligations(&plan, 0, &settings(200));
    let d = find(&r, "barrier/solo/deadlock-precondition");
    assert_eq!(d.verdict, Verdict::Statistical, "{:?}", d.evidence);
    assert!(precondition(d).structured_wall_before_goal_stopped > 0);
    let c = find(&r, "barrier/solo/roadmap-coverage");
    assert_eq!(c.verdict, Verdict::Statistical, "{:?}", c.evidence);

    // A node too close to the wall is a roadmap fault.
    let plan = wall_plan(r#", "roadmap": { "nodes": { "n1": [1.05, 1.8], "n2": [1.05, 1.0] }, "edges": [["n1", "n2"]] }"#);
    let r = barrier_obligations(&plan, 0, &settings(100));
    let c = find(&r, "barrier/solo/roadmap-coverage");
    assert_eq!(c.verdict, Verdict::Refuted);
    assert!(!coverage(c).clearance_faults.is_empty());
}

/// `dynamic_obstacles[].regions` is an assumption the sampling honours:
/// every sampled obstacle lies in its stated region, and a configuration
/// with the obstacle elsewhere breaks the placement rules.
#[test]
fn an_obstacle_with_stated_regions_is_only_placed_there() {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(format!("{}/specs/paper-example-1.json", env!("CARGO_MANIFEST_DIR"))).unwrap())
            .unwrap();
    v["dynamic_obstacles"][0]["regions"] = serde_json::json!(["E"]);
    let plan = crate::plan::load("person-in-e.json", &v.to_string()).unwrap();
    let e = plan.workspace.regions.iter().position(|r| r.name == "E").unwrap();
    let model = TeamModel::new(&plan, 0, None).unwrap();
    let s = crate::barrier::campaign::CampaignSettings {
        seed: 5,
        team_index: 0,
        samples: 1,
        keep_worst: 1,
        keep_failures: 1,
        max_attempts: 200,
    };
    let configs: Vec<Config> = (0..300u64).filter_map(|k| crate::barrier::campaign::generate(&model, &s, k)).collect();
    assert!(configs.len() > 100, "{} placed", configs.len());
    for c in &configs {
        assert!(plan.workspace.regions[e].polygon.contains(c.obstacles[0]), "{:?}", c.obstacles[0]);
        assert!(model.valid(c));
    }
    // The same configuration with the obstacle moved to a point of A that is
    // clear of every robot: only the stated region rules it out.
    let a = &plan.workspace.regions.iter().find(|r| r.name == "A").unwrap().polygon;
    let (lo, hi) = a.bbox();
    let c = &configs[0];
    let ds = plan.robots.safety_distance;
    let clear = (0..400)
        .map(|k| Vec2::new(lo.x + (hi.x - lo.x) * (k % 20) as f64 / 19.0, lo.y + (hi.y - lo.y) * (k / 20) as f64 / 19.0))
        .find(|p| a.contains(*p) && !plan.workspace.regions[e].polygon.contains(*p) && c.robots.iter().all(|q| (p - q).norm() >= ds))
        .expect("a clear point in A");
    let mut outside = c.clone();
    outside.obstacles[0] = clear;
    assert!(!model.valid(&outside));
    let mut unstated = v.clone();
    unstated["dynamic_obstacles"][0].as_object_mut().unwrap().remove("regions");
    let anywhere = TeamModel::new(&crate::plan::load("person.json", &unstated.to_string()).unwrap(), 0, None).unwrap();
    assert!(anywhere.valid(&outside), "without the assumption the same configuration is allowed");
}

/// Sixteen robots under the centralized controller with a person among
/// them: every sample's joint QP is decided, solved or
/// proved infeasible with a certificate (none is left undecided), and
/// `nominal-kept` is checked per group of coupled robots on most samples.
#[test]
fn sixteen_centralized_robots_with_a_person_are_decided_on_every_sample() {
    let text = r#"{
  "swarmcheck": 1,
  "name": "sixteen",
  "workspace": {
    "boundary": [[0,0],[4,0],[4,2],[0,2]],
    "regions": {
      "A": { "polygon": [[0,0],[2,0],[2,2],[0,2]] },
      "B": { "polygon": [[2,0],[4,0],[4,2],[2,2]] }
    }
  },
  "robots": { "safety_distance": 0.15, "max_speed": 0.2, "gamma": 50.0 },
  "controller": { "mode": "centralized", "dt": 0.02, "nominal_gain": 1.0 },
  "dynamic_obstacles": [ { "name": "person", "max_speed": 0.15 } ],
  "teams": [{
    "name": "t",
    "spec": { "swarm": "G F A & G F B" },
    "groups": [ { "name": "g", "robots": 8, "run": "A B*" }, { "name": "h", "robots": 8, "run": "B A*" } ]
  }]
}"#;
    let plan = crate::plan::load("sixteen.json", text).unwrap();
    let r = barrier_obligations(&plan, 0, &settings(1000));
    let feasible = find(&r, "barrier/t/sampled/feasible");
    let e = sampled(feasible);
    assert_eq!(e.undecided, 0, "every joint QP decided: {:?}", e);
    assert!(e.bound.trials > 900, "{:?}", e.bound);
    if e.failures > 0 {
        assert_eq!(feasible.verdict, Verdict::Refuted);
        let text = file(&r, "barrier-t-sampled-feasible.json");
        let v: BarrierCounterexample = serde_json::from_str(text).unwrap();
        assert!(v.configurations.iter().all(|c| !c.farkas.is_empty() || c.joint_farkas.is_some()), "each failure has a certificate");
        let re = recheck_counterexample(&plan, 0, text).unwrap();
        assert!(re.iter().all(|x| matches!(x, ConfigurationRecheck::Confirmed { .. })), "{re:?}");
    }
    let kept = sampled(find(&r, "barrier/t/sampled/nominal-kept"));
    assert!(kept.bound.trials > 500, "nominal-kept checked per coupled group: {:?}", kept.bound);
    assert_eq!(kept.failures, 0);
}

fn two_speeds() -> Plan {
    let path = format!("{}/tests/data/teams/two-speeds.json", env!("CARGO_MANIFEST_DIR"));
    crate::plan::load("two-speeds.json", &std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Two teams of different speeds in one region: each
/// team's samples hold the other team's robots too, in their own frames,
/// with their own speed bound; the contact stratum puts robots of the two
/// teams in contact; nothing fails without an obstacle.
#[test]
fn two_teams_of_different_speeds_are_sampled_together() {
    let plan = two_speeds();
    let model = TeamModel::new(&plan, 0, None).unwrap();
    assert_eq!((model.own().robots.len(), model.robots()), (3, 6));
    assert_eq!((model.alpha_of(0), model.alpha_of(3)), (0.2, 0.05));
    assert_eq!(model.guests.len(), 1);
    let cs = campaign_settings(0, model.compiled.mode, &settings(400));
    let mut cross_contact = 0;
    for k in 0..400 {
        let Some(c) = crate::barrier::campaign::generate(&model, &cs, k) else { continue };
        assert_eq!(c.robots.len(), 6);
        assert!(model.valid(&c), "sample {k}: every robot, of either team, in its frame and D_s apart");
        let near = (0..3).any(|i| (3..6).any(|j| (c.robots[i] - c.robots[j]).norm() < 1.05 * plan.robots.safety_distance));
        cross_contact += usize::from(near);
    }
    assert!(cross_contact > 10, "robots of the two teams meet at contact: {cross_contact}");
    // A fast robot closing on a slow one at h = 0.01: its row (7) has the share 0.2 / 0.25 of b.
    let a = RegionPair::at(model.compiled.region_names.iter().position(|r| r == "A").unwrap());
    let c = Config {
        move_index: 0,
        occupancy: vec![model.move_pair(0), a],
        robots: vec![
            Vec2::new(0.5, 1.0),
            Vec2::new(0.5, 0.3),
            Vec2::new(1.5, 1.7),
            Vec2::new(0.66, 1.0),
            Vec2::new(1.5, 0.3),
            Vec2::new(0.3, 1.7),
        ],
        obstacles: vec![],
        deployed: None,
    };
    assert!(model.valid(&c));
    let e = evaluate(&model, &c, Solver::Primary);
    assert_eq!(e.checks[Property::Feasible.index()].status, PropertyStatus::Holds);
    assert_eq!(e.checks[Property::StepSafe.index()].status, PropertyStatus::Holds);
    let (ds, gamma) = (plan.robots.safety_distance, plan.robots.gamma);
    let (dp, n) = (c.robots[0] - c.robots[3], 0.16);
    let b = gamma * (n - ds).powi(3) * n;
    // The fast robot may approach at most its share of b; the slow one at most its own.
    assert!(-dp.dot(&e.inputs[0]) <= 0.8 * b * (1.0 + 1e-9) + 1e-12, "{:?}", e.inputs[0]);
    assert!(dp.dot(&e.inputs[3]) <= 0.2 * b * (1.0 + 1e-9) + 1e-12, "{:?}", e.inputs[3]);
    let r = barrier_obligations(&plan, 0, &settings(2000));
    let feasible = find(&r, "barrier/fast/sampled/feasible");
    assert_eq!(feasible.verdict, Verdict::Statistical);
    assert_eq!(sampled(feasible).failures, 0);
    assert!(feasible.method.assumptions.iter().any(|a| a.contains("the 3 robots of team slow (alpha = 0.05)")), "{:?}", feasible.method);
    assert!(!feasible.method.assumptions.iter().any(|a| a.contains("only this team's robots")));
}
