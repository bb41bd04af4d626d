//! The simulation family's unit tests: one obligation per check and team,
//! refutations with replayed counterexamples, stalls, faults, the trace
//! judged against the formulas, and determinism of the batches.

use super::simulation::*;
use crate::cert::evidence::{Evidence, SimulationEvidence};
use crate::cert::model::{Family, Verdict};
use crate::simulation::*;

fn sim(o: &crate::cert::model::Obligation) -> &SimulationEvidence {
    match &o.evidence {
        Evidence::Simulation(e) => e,
        other => panic!("{}: not simulation evidence: {other:?}", o.id),
    }
}

fn spec(name: &str) -> crate::plan::Plan {
    let path = format!("{}/specs/{name}.json", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).expect("spec file");
    crate::plan::load(&path, &text).expect("valid plan")
}

/// `team_obligations` of a fresh batch of `runs` runs with `seed`.
fn simulation_obligations(
    plan: &crate::plan::Plan,
    team_index: usize,
    seed: u64,
    runs: usize,
    confidence: f64,
    max_bound: f64,
) -> (Vec<crate::cert::model::Obligation>, Vec<(String, String)>) {
    let report = simulate(plan, seed, runs, &crate::limits::Budget::unlimited());
    bare(team_obligations(plan, &report, team_index, confidence, max_bound))
}

/// The obligations and files with every file named as inside `counterexamples/<plan>/`
/// (the name the evidence gives).
fn bare(
    (mut obs, files): (Vec<crate::cert::model::Obligation>, Vec<crate::cert::model::OutputFile>),
) -> (Vec<crate::cert::model::Obligation>, Vec<(String, String)>) {
    let name = |p: &str| p.rsplit('/').next().unwrap_or(p).to_string();
    for o in &mut obs {
        for f in &mut o.files {
            *f = name(f);
        }
    }
    (obs, files.into_iter().map(|f| (name(&f.path), f.contents)).collect())
}

#[test]
#[ignore]
fn figures_for_specs() {
    for name in ["paper-example-1", "paper-example-2-1", "paper-example-2", "paper-example-3"] {
        let plan = spec(name);
        let t0 = std::time::Instant::now();
        let report = simulate(&plan, 1, DEFAULT_RUNS, &crate::limits::Budget::unlimited());
        let el = t0.elapsed();
        for t in 0..plan.teams.len() {
            let (obs, files) = bare(team_obligations(&plan, &report, t, 0.99, 1.0));
            for o in &obs {
                println!("{name} {} {:?} {:?}", o.id, o.verdict, o.evidence);
            }
            for (f, text) in &files {
                println!("FILE {f}: {}", &text[..text.len().min(600)]);
            }
        }
        println!("{name}: {:?} max_steps {}", el, report.world.max_steps);
    }
}

/// Two unit squares side by side, open between them; one team of `groups`
/// groups with `robots` robots each shuttling A <-> B (synchronizing in B).
fn corridor_plan(robots: usize, groups: usize, dt: f64) -> crate::plan::Plan {
    corridor_plan_with_walls(robots, groups, dt, "[]")
}

fn corridor_plan_with_walls(robots: usize, groups: usize, dt: f64, walls: &str) -> crate::plan::Plan {
    corridor_plan_with(robots, groups, dt, walls, "")
}

/// The corridor with `extra` top-level members (`"dynamic_obstacles": [...],`)
/// and controller members (`, "fallback": "least_violation"`) spliced in.
fn corridor_plan_with(robots: usize, groups: usize, dt: f64, walls: &str, extra: &str) -> crate::plan::Plan {
    corridor_plan_full(robots, groups, dt, walls, extra, "")
}

fn corridor_plan_full(robots: usize, groups: usize, dt: f64, walls: &str, extra: &str, controller: &str) -> crate::plan::Plan {
    let gs: Vec<String> = (0..groups).map(|g| format!(r#"{{ "name": "g{g}", "robots": {robots}, "run": "A B*" }}"#)).collect();
    let text = format!(
        r#"{{
  "swarmcheck": 1,
  "name": "corridor",
  "workspace": {{
    "boundary": [[0,0],[2,0],[2,1],[0,1]],
    "regions": {{
      "A": {{ "polygon": [[0,0],[1,0],[1,1],[0,1]] }},
      "B": {{ "polygon": [[1,0],[2,0],[2,1],[1,1]] }}
    }},
    "walls": {walls}
  }},
  "robots": {{ "safety_distance": 0.1, "max_speed": 0.2, "gamma": 50.0 }},
  "controller": {{ "mode": "decentralized", "dt": {dt}, "nominal_gain": 1.0 {controller} }},
  {extra}
  "teams": [{{ "name": "t", "spec": {{ "swarm": "G F B" }}, "groups": [{}] }}]
}}"#,
        gs.join(",")
    );
    crate::plan::load("corridor.json", &text).expect("valid corridor plan")
}

fn ids(obs: &[crate::cert::model::Obligation]) -> Vec<String> {
    obs.iter().map(|o| o.id.to_string()).collect()
}

#[test]
fn specs_give_one_obligation_per_check_and_team_deterministically() {
    for name in ["paper-example-3", "paper-example-2-1"] {
        let plan = spec(name);
        for t in 0..plan.teams.len() {
            let (a, fa) = simulation_obligations(&plan, t, 7, 2, 0.95, 1.0);
            let (b, fb) = simulation_obligations(&plan, t, 7, 2, 0.95, 1.0);
            let team = &plan.teams[t].name;
            let expected: Vec<String> = SimulationCheck::ALL.iter().map(|c| format!("simulation/{team}/{}", c.name())).collect();
            assert_eq!(ids(&a), expected);
            assert_eq!(serde_json::to_string(&a).unwrap(), serde_json::to_string(&b).unwrap(), "{name}: not deterministic");
            assert_eq!(fa, fb);
            for o in &a {
                assert_eq!(o.family, Family::Simulation);
                assert_eq!(sim(o).runs, 2);
                assert!(o.method.assumptions.iter().any(|s| s.contains("that distribution only")));
                assert!(matches!(o.verdict, Verdict::Statistical | Verdict::Refuted | Verdict::Inconclusive), "{}: {:?}", o.id, o.reason);
            }
        }
    }
}

#[test]
fn a_working_plan_is_statistical_with_no_failures() {
    let plan = corridor_plan(2, 2, 0.02);
    let runs = 6;
    let (obs, files) = simulation_obligations(&plan, 0, 3, runs, 0.99, 1.0);
    // No counterexample, only the drawing of the run with the closest approach
    // and the strip of that run's barrier moments.
    let names: Vec<&str> = files.iter().map(|(f, _)| f.as_str()).collect();
    assert!(names.len() == 2 && names[0].starts_with("simulation-t-run-") && names[0].ends_with(".svg"), "{names:?}");
    assert_eq!(names[1], names[0].replace(".svg", "-barriers.svg"));
    assert_eq!(obs[0].files, names, "collision-free lists the drawing and the strip");
    assert_eq!(obs.len(), SimulationCheck::ALL.len());
    let bound = 1.0 - (1.0f64 - 0.99).powf(1.0 / runs as f64);
    for o in &obs {
        assert_eq!(o.verdict, Verdict::Statistical, "{} {:?}", o.id, o.evidence);
        let e = sim(o);
        assert_eq!(e.bound.failures, 0);
        let ub = e.bound.upper_bound;
        assert!((ub - bound).abs() < 1e-8, "{ub} vs {bound}");
        assert!(e.min_distance.unwrap() >= 0.1 - 1e-6);
        assert!(e.transitions_completed >= 2 * 2 * runs as u64);
    }
}

#[test]
fn a_huge_dt_is_refuted_with_a_replayed_counterexample() {
    let plan = corridor_plan(3, 1, 4.0);
    let (obs, files) = simulation_obligations(&plan, 0, 5, 4, 0.99, 1.0);
    let refuted: Vec<String> = obs.iter().filter(|o| o.verdict == Verdict::Refuted).map(|o| o.id.to_string()).collect();
    assert!(refuted.iter().any(|r| r == "simulation/t/wall-clearance" || r == "simulation/t/region-invariance"), "{refuted:?}");
    for o in obs.iter().filter(|o| o.verdict == Verdict::Refuted) {
        assert!(sim(o).counterexample.as_ref().is_some_and(|c| c.replayed));
        let name = &o.files[0];
        let (_, text) = files.iter().find(|(f, _)| f == name).expect("file for refuted obligation");
        assert_eq!(replay_counterexample(&plan, text), Ok(ReplayOutcome::Confirmed));
    }
}

#[test]
fn a_tampered_counterexample_fails_the_recheck() {
    let plan = corridor_plan(3, 1, 4.0);
    let (obs, files) = simulation_obligations(&plan, 0, 5, 4, 0.99, 1.0);
    let o = obs.iter().find(|o| o.verdict == Verdict::Refuted).expect("something refuted");
    let (_, text) = files.iter().find(|(f, _)| *f == o.files[0]).expect("file");
    let mut doc: serde_json::Value = serde_json::from_str(text).unwrap();
    let x = doc["robots"][0]["position"][0].as_f64().unwrap();
    doc["robots"][0]["position"][0] = serde_json::json!(x + 0.01);
    let tampered = serde_json::to_string(&doc).unwrap();
    assert!(matches!(replay_counterexample(&plan, &tampered), Ok(ReplayOutcome::NotReproduced { .. })));
    let mut doc2: serde_json::Value = serde_json::from_str(text).unwrap();
    doc2["step"] = serde_json::json!(doc2["step"].as_u64().unwrap() + 1);
    assert!(matches!(replay_counterexample(&plan, &serde_json::to_string(&doc2).unwrap()), Ok(ReplayOutcome::NotReproduced { .. })));
    assert!(replay_counterexample(&plan, "{}").is_err());
    // Together, in one batch that shares the replay of their run, each file gets its own answer.
    let step_moved = serde_json::to_string(&doc2).unwrap();
    let together = crate::simulation::replay_counterexamples(&plan, &[text.as_str(), &tampered, "{}", &step_moved, text.as_str()]);
    assert_eq!(together[0], Ok(ReplayOutcome::Confirmed));
    assert!(matches!(together[1], Ok(ReplayOutcome::NotReproduced { .. })));
    assert!(together[2].is_err());
    assert!(matches!(together[3], Ok(ReplayOutcome::NotReproduced { .. })));
    assert_eq!(together[4], Ok(ReplayOutcome::Confirmed));
}

#[test]
fn runs_are_independent_of_the_batch() {
    // Run k of a batch equals run k simulated alone: results do not depend on rayon or batch size.
    let plan = corridor_plan(2, 2, 0.02);
    let report = simulate(&plan, 11, 3, &crate::limits::Budget::unlimited());
    let alone = simulate_run(&report.world, 11, 2, &crate::limits::Budget::unlimited());
    assert_eq!(report.runs[2], alone);
    assert_ne!(report.runs[0].teams[0].min_distance, report.runs[1].teams[0].min_distance);
}

#[test]
fn a_wall_between_robot_and_goal_is_a_progress_failure() {
    // The gap above the wall (0.15 m) is narrower than 2 D_s: the robot stops at the wall.
    let plan = corridor_plan_with_walls(1, 1, 0.02, "[[[1,0],[1,0.85]]]");
    let (obs, files) = simulation_obligations(&plan, 0, 2, 2, 0.99, 1.0);
    let verdict = |c: &str| obs.iter().find(|o| o.id.to_string() == format!("simulation/t/{c}")).map(|o| o.verdict);
    assert_eq!(verdict("progress"), Some(Verdict::Inconclusive));
    assert_eq!(verdict("collision-free"), Some(Verdict::Statistical));
    assert_eq!(verdict("wall-clearance"), Some(Verdict::Statistical));
    let (_, text) = files.iter().find(|(f, _)| f == "simulation-t-progress.json").expect("progress file");
    assert!(text.contains("deadlock") || text.contains("stall at step") || text.contains("horizon not completed"), "{text}");
    assert_eq!(replay_counterexample(&plan, text), Ok(ReplayOutcome::Confirmed));
}

/// A QP failure without an infeasibility certificate (a solver failure, a
/// result that failed its residual check) is a numerical doubt: the
/// obligation is inconclusive with that reason, never refuted, and a certain
/// failure in another run is shown before it.
#[test]
fn a_qp_failure_without_a_certificate_is_a_doubt_never_a_refutation() {
    let plan = corridor_plan(2, 1, 0.05);
    let mut report = simulate(&plan, 3, 2, &crate::limits::Budget::unlimited());
    let qp = SimulationCheck::QpFeasible.index();
    let doubtful = |step: usize| Failure {
        step,
        robots: Vec::new(),
        obstacles: Vec::new(),
        phases: Vec::new(),
        culprits: vec![0],
        detail: "QP of robot g1.1: the solver failed".into(),
        doubt: Some("the solver failed".into()),
        stall: None,
    };
    report.runs[0].teams[0].failures[qp] = Some(doubtful(5));
    let (obs, _) = team_obligations(&plan, &report, 0, 0.99, 1.0);
    let o = obs.iter().find(|o| o.id.to_string().ends_with("/qp-feasible")).unwrap();
    assert_eq!(o.verdict, Verdict::Inconclusive, "{o:?}");
    let r = o.reason.as_ref().unwrap();
    assert_eq!(r.kind, crate::cert::model::StopKind::NumericalDoubt);
    assert!(r.message.contains("not a refutation"), "{}", r.message);
}

/// A pursuing obstacle faster than the robots (beta 0.4 > alpha 0.2) runs
/// into one: `collision-free` is refuted, the method says how the obstacle
/// moved, and the counterexample replays from its seed.
#[test]
fn a_pursuing_obstacle_faster_than_the_robots_refutes_collision_freedom() {
    let plan = corridor_plan_with(1, 1, 0.02, "[]", r#""dynamic_obstacles": [{ "name": "chaser", "max_speed": 0.4 }],"#);
    let (obs, files) = simulation_obligations(&plan, 0, 9, 3, 0.99, 1.0);
    let o = obs.iter().find(|o| o.id.to_string() == "simulation/t/collision-free").unwrap();
    assert_eq!(o.verdict, Verdict::Refuted, "{:?}", o.evidence);
    assert!(o.method.assumptions.iter().any(|a| a.contains("chaser") && a.contains("pursues the nearest robot")), "{:?}", o.method);
    let (_, text) = files.iter().find(|(f, _)| *f == o.files[0]).expect("file");
    assert!(text.contains("chaser") || text.contains("obstacle"), "{text}");
    assert_eq!(replay_counterexample(&plan, text), Ok(ReplayOutcome::Confirmed));
    let (again, files_again) = simulation_obligations(&plan, 0, 9, 3, 0.99, 1.0);
    assert_eq!(serde_json::to_string(&obs).unwrap(), serde_json::to_string(&again).unwrap());
    assert_eq!(files, files_again);
}
/// A pursuer slower than the robots (beta 0.1 < alpha 0.2) still catches a
/// robot whose region walls it in: the robot's QP has no solution first (a
/// Farkas certificate), the fallback applies, and the collision follows.
/// With either fallback the plan is refuted on `collision-free`, which is the
/// reference's own caveat about obstacles near walls.
#[test]
fn a_slower_pursuer_traps_a_walled_in_robot_under_either_fallback() {
    for fallback in ["stop", "least_violation"] {
        let plan = corridor_plan_full(
            2,
            2,
            0.02,
            "[]",
            r#""dynamic_obstacles": [{ "name": "chaser", "max_speed": 0.1 }],"#,
            &format!(r#", "fallback": "{fallback}""#),
        );
        let report = simulate(&plan, 9, 10, &crate::limits::Budget::unlimited());
        let mut collided = 0;
        for run in &report.runs {
            let f = &run.teams[0].failures;
            if let Some(c) = &f[SimulationCheck::CollisionFree.index()] {
                collided += 1;
                let qp = f[SimulationCheck::QpFeasible.index()].as_ref().expect("an infeasible QP before the collision");
                assert!(
                    qp.step < c.step && qp.doubt.is_none(),
                    "{fallback}: QP at {} (doubt {:?}), collision at {}",
                    qp.step,
                    qp.doubt,
                    c.step
                );
            }
        }
        assert!(collided > 0, "{fallback}: no run collided");
        let (obs, _) = team_obligations(&plan, &report, 0, 0.99, 1.0);
        let o = obs.iter().find(|o| o.id.to_string() == "simulation/t/collision-free").unwrap();
        assert_eq!(o.verdict, Verdict::Refuted);
        assert!(o.method.assumptions.iter().any(|a| a.contains(&format!("fallback `{fallback}`"))), "{:?}", o.method.assumptions);
    }
}

/// Section 3.4: a wall from the floor to 0.6 m stands between A and B's
/// goal, with a 0.4 m gap above it. Without a roadmap the robots press
/// against the wall (the consistent perturbation slides them down into the
/// corner) and `progress` is inconclusive; with two roadmap nodes either side
/// of the gap they take it and every run completes its transitions.
#[test]
fn a_wall_between_robot_and_goal_stalls_without_the_roadmap_and_arrives_with_it() {
    let wall = "[[[1,0],[1,0.6]]]";
    let roadmap = r#""roadmap": { "nodes": { "a": [0.75, 0.8], "b": [1.25, 0.8] }, "edges": [["a", "b"]] },"#;
    let without = corridor_plan_with(1, 1, 0.02, wall, "");
    let with = corridor_plan_with(1, 1, 0.02, wall, roadmap);
    let verdicts = |plan: &crate::plan::Plan| {
        let (obs, _) = simulation_obligations(plan, 0, 4, 4, 0.99, 1.0);
        obs.iter().map(|o| (o.id.to_string().rsplit('/').next().unwrap().to_string(), o.verdict)).collect::<Vec<_>>()
    };
    let v = verdicts(&without);
    assert!(v.contains(&("progress".into(), Verdict::Inconclusive)), "{v:?}");
    let v = verdicts(&with);
    for check in ["progress", "collision-free", "wall-clearance", "region-invariance", "qp-feasible"] {
        assert!(v.contains(&(check.into(), Verdict::Statistical)), "{check}: {v:?}");
    }
    let report = simulate(&with, 4, 4, &crate::limits::Budget::unlimited());
    assert!(report.runs.iter().all(|r| r.teams[0].done), "every run completes its transitions");
}

/// `controller.deadlock_resolution`: against the wall of the test above,
/// with no roadmap, the perturbation slides the robot along the wall and
/// `none` leaves it pressed where its straight way meets the wall; either way
/// it stalls, the runs differ only in the nominal input, and the method says
/// which rule ran.
#[test]
fn the_deadlock_resolution_rule_is_the_plan_s_and_the_method_names_it() {
    let wall = "[[[1,0],[1,0.6]]]";
    let on = corridor_plan_full(1, 1, 0.02, wall, "", "");
    let off = corridor_plan_full(1, 1, 0.02, wall, "", r#", "deadlock_resolution": "none""#);
    let stall = |plan: &crate::plan::Plan| {
        let report = simulate(plan, 4, 2, &crate::limits::Budget::unlimited());
        let f = report.runs[0].teams[0].failures[SimulationCheck::Progress.index()].clone().expect("the robot stalls at the wall");
        let (obs, _) = team_obligations(plan, &report, 0, 0.99, 1.0);
        let progress = obs.iter().find(|o| o.id.to_string().ends_with("/progress")).unwrap().clone();
        (f, progress)
    };
    let ((f_on, o_on), (f_off, o_off)) = (stall(&on), stall(&off));
    assert_ne!(f_on.robots, f_off.robots, "the rule changes where the robot ends");
    // Held at the wall's face without the perturbation: a little more than D_s from it
    // (the rows let it close ever slower), below its top.
    let p = f_off.robots[0];
    assert!((0.1..0.13).contains(&(1.0 - p.x)) && p.y < 0.6, "{p:?}");
    let says = |o: &crate::cert::model::Obligation, what: &str| o.method.assumptions.iter().any(|a| a.contains(what));
    assert!(says(&o_on, "deadlock_resolution `perturbation`") && says(&o_on, "the barrier proofs hold"));
    assert!(says(&o_off, "deadlock_resolution `none`"));
}

/// Example 2 as the reference ran it on the Robotarium (section 4): at
/// t = 122 s one robot stops executing its commands until t = 169 s. Under
/// the centralized barrier the others collide with it, because the joint QP
/// counts on the stopped robot doing its share; under the decentralized
/// barrier no robot comes closer than D_s, because each keeps its own share.
/// Without the fault the centralized runs are collision-free. This is the
/// reference's account, reproduced.
#[test]
fn example_2_with_one_robot_stopped_collides_centralized_but_not_decentralized() {
    use crate::simulation::closed_loop::Fault;
    let budget = crate::limits::Budget::unlimited();
    let centralized = spec("paper-example-2");
    let mut decentralized = centralized.clone();
    decentralized.controller.mode = crate::plan::ControllerMode::Decentralized;
    let collisions = |plan: &crate::plan::Plan, faulty: bool| {
        let world = World::new(plan);
        let robot = world.roster.robot_index("T21.1").unwrap();
        let world = if faulty { world.with_faults(vec![Fault::Stop { robot, from: 122.0, until: 169.0 }]) } else { world };
        (0..6)
            .filter_map(|k| {
                let r = simulate_run(&world, 1, k, &budget);
                r.teams[0].failures[SimulationCheck::CollisionFree.index()].clone()
            })
            .collect::<Vec<Failure>>()
    };
    let stopped = collisions(&centralized, true);
    assert!(stopped.len() >= 3, "{} of 6 centralized runs collide", stopped.len());
    for f in &stopped {
        let t = f.step as f64 * centralized.controller.dt;
        assert!((122.0..169.0).contains(&t) && f.detail.contains("T21.1"), "collision at {t} s: {}", f.detail);
    }
    assert!(collisions(&centralized, false).is_empty(), "no collision without the fault");
    assert!(collisions(&decentralized, true).is_empty(), "no collision under the decentralized barrier");
}

/// A slowed group takes longer over the same transitions; a robot whose
/// reported position is off by more than D_s runs into its neighbour.
#[test]
fn slowed_groups_and_position_errors_change_the_run() {
    use crate::simulation::closed_loop::Fault;
    let budget = crate::limits::Budget::unlimited();
    let plan = corridor_plan(1, 1, 0.02);
    let world = World::new(&plan);
    let plain = simulate_run(&world, 2, 0, &budget);
    let slow = simulate_run(&world.clone().with_faults(vec![Fault::Slow { group: 0, factor: 0.5 }]), 2, 0, &budget);
    assert!(plain.teams[0].done && slow.teams[0].done);
    assert!(slow.steps as f64 > 1.5 * plain.steps as f64, "{} steps slowed, {} plain", slow.steps, plain.steps);
    let pair = corridor_plan(2, 1, 0.02);
    let world = World::new(&pair);
    let blind = world.clone().with_faults(vec![Fault::PositionError { robot: 0, size: 0.3 }]);
    let failed = |w: &World| {
        (0..4)
            .filter(|&k| {
                let r = simulate_run(w, 2, k, &budget);
                r.teams[0].failures[..3].iter().any(Option::is_some)
            })
            .count()
    };
    assert_eq!(failed(&world), 0);
    assert!(failed(&blind) > 0, "a 0.3 m position error breaks a safety check");
}

/// The corridor's two groups shuttle A <-> B; while one of them travels, A
/// and B hold together (rule 3), so `G !(A & B)` has a bad prefix in every
/// run: refuted, with a replayed counterexample, while `G F B` is witnessed
/// on a cycle of every run, and every run's trace is an execution of the
/// composition.
#[test]
fn a_safety_conjunct_broken_in_the_closed_loop_is_refuted_on_the_trace() {
    let text = serde_json::to_string(&serde_json::json!({
        "swarmcheck": 1, "name": "exclusive",
        "workspace": { "boundary": [[0,0],[2,0],[2,1],[0,1]],
            "regions": { "A": { "polygon": [[0,0],[1,0],[1,1],[0,1]] }, "B": { "polygon": [[1,0],[2,0],[2,1],[1,1]] } } },
        "robots": { "safety_distance": 0.1, "max_speed": 0.2, "gamma": 50.0 },
        "controller": { "mode": "decentralized", "dt": 0.02, "nominal_gain": 1.0 },
        "teams": [{ "name": "t", "spec": { "swarm": "G F B & G !(A & B)", "robot": ["G F A"] },
            "groups": [{ "name": "g0", "robots": 1, "run": "A B*" }, { "name": "g1", "robots": 1, "run": "A B*" }] }]
    }))
    .unwrap();
    let plan = crate::plan::load("exclusive.json", &text).unwrap();
    let runs = 4;
    let report = simulate(&plan, 5, runs, &crate::limits::Budget::unlimited());
    for r in &report.runs {
        let t = &r.teams[0];
        assert!(t.done, "run {} did not complete", r.run);
        assert_eq!(t.illegal, None, "run {}", r.run);
        assert!(t.events >= 2 * 2 * 2, "run {}: {} events", r.run, t.events);
        // The barrier in B: every loop completes it.
        assert!(t.barriers[0].rounds >= 2, "run {}: {:?}", r.run, t.barriers);
    }
    let (obs, files) = bare(team_obligations(&plan, &report, 0, 0.99, 1.0));
    let o = obs.iter().find(|o| o.id.to_string() == "simulation/t/formulas").unwrap();
    assert_eq!(o.verdict, Verdict::Refuted, "{:?}", o.reason);
    let e = sim(o);
    let names: Vec<&str> = e.formulas.iter().map(|t| t.name.as_str()).collect();
    assert_eq!(names, ["swarm conjunct 1", "swarm conjunct 2", "robot formula 1 (group g0)", "robot formula 1 (group g1)"]);
    assert_eq!(e.formulas[0].witnessed, runs as u64, "G F B on a cycle of every run: {:?}", e.formulas[0]);
    assert_eq!(e.formulas[1].violated, runs as u64, "{:?}", e.formulas[1]);
    assert!(e.formulas[1].first_violation.is_some());
    assert_eq!(e.formulas[2].witnessed, runs as u64);
    let c = e.counterexample.as_ref().unwrap();
    assert!(c.replayed && c.detail.contains("swarm conjunct 2"), "{c:?}");
    let (_, text) = files.iter().find(|(f, _)| *f == c.file).unwrap();
    assert_eq!(replay_counterexample(&plan, text), Ok(ReplayOutcome::Confirmed));
    let b = obs.iter().find(|o| o.id.to_string() == "simulation/t/barriers").unwrap();
    assert_eq!(b.verdict, Verdict::Statistical, "{:?}", b.reason);
    assert_eq!(sim(b).barriers[0].participants, ["g0", "g1"]);
}

/// g1 starts in C behind a wall whose gap is narrower than 2 D_s, so it
/// never reaches B, where g0 waits for it: `barriers` is a finding
/// (inconclusive, never refuted) naming who waits and who never came.
#[test]
fn a_barrier_that_never_fills_is_a_finding_naming_the_absent_group() {
    let text = serde_json::to_string(&serde_json::json!({
        "swarmcheck": 1, "name": "walled",
        "workspace": { "boundary": [[0,0],[3,0],[3,1],[0,1]],
            "regions": { "A": { "polygon": [[0,0],[1,0],[1,1],[0,1]] }, "B": { "polygon": [[1,0],[2,0],[2,1],[1,1]] },
                "C": { "polygon": [[2,0],[3,0],[3,1],[2,1]] } },
            "walls": [[[2,0],[2,0.85]]] },
        "robots": { "safety_distance": 0.1, "max_speed": 0.2, "gamma": 50.0 },
        "controller": { "mode": "decentralized", "dt": 0.05, "nominal_gain": 1.0 },
        "teams": [{ "name": "t", "spec": { "swarm": "G F B" },
            "groups": [{ "name": "g0", "robots": 1, "run": "A B*" }, { "name": "g1", "robots": 1, "run": "C B*" }] }]
    }))
    .unwrap();
    let plan = crate::plan::load("walled.json", &text).unwrap();
    let (obs, files) = simulation_obligations(&plan, 0, 2, 2, 0.99, 1.0);
    let b = obs.iter().find(|o| o.id.to_string() == "simulation/t/barriers").unwrap();
    assert_eq!(b.verdict, Verdict::Inconclusive, "{:?}", b.evidence);
    let e = sim(b);
    assert_eq!(e.barriers[0].rounds, 0);
    assert_eq!(e.barriers[0].runs_without_round, 2);
    assert!(e.barriers[0].longest_wait > 0.0);
    let c = e.counterexample.as_ref().unwrap();
    assert!(c.detail.contains("g0") && c.detail.contains("not arrived: g1 MOVING"), "{}", c.detail);
    let (_, text) = files.iter().find(|(f, _)| *f == c.file).unwrap();
    assert_eq!(replay_counterexample(&plan, text), Ok(ReplayOutcome::Confirmed));
    // Nothing of the trace violates `G F B`: the finite run is no refutation of liveness.
    let f = obs.iter().find(|o| o.id.to_string() == "simulation/t/formulas").unwrap();
    assert_eq!(f.verdict, Verdict::Statistical, "{:?}", f.reason);
}

/// Every run of the shipped plans has a discrete trace the composition
/// accepts, and judges every formula.
#[test]
fn shipped_plans_traces_are_executions_of_the_composition() {
    for name in ["paper-example-2-1", "paper-example-3"] {
        let plan = spec(name);
        let report = simulate(&plan, 1, 3, &crate::limits::Budget::unlimited());
        for r in &report.runs {
            for (t, tr) in r.teams.iter().enumerate() {
                assert_eq!(tr.illegal, None, "{name} run {} team {t}", r.run);
                assert!(tr.events > 0);
                assert!(tr.formulas.iter().all(|o| *o != FormulaOutcome::NotJudged), "{name}: {:?}", tr.formulas);
            }
        }
    }
}
