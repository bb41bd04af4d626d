//! Behaviour of the barrier obligations: each claim's expected verdict on
//! plans that satisfy and violate it, mutants that must fail, the re-checker
//! rejecting tampered models, and the z3 command-line tool agreeing with the
//! crate on every script written to disk.

use std::collections::BTreeMap;
use std::process::Command;
use std::time::Instant;

use super::model_check::{check_model, ModelCheck};
use super::obligations::{joint_feasibility, obstacle_soundness, wall_closest_point, TeamBarrierContext};
use super::*;
use crate::plan::{DynamicObstacle, ObstacleMotion, Robots, SpeedNorm};

const TIMEOUT_MS: u64 = 60_000;

fn robots() -> Robots {
    Robots::ideal(0.2, 1.0, 1.5)
}

fn obstacle(name: &str, beta: f64, norm: SpeedNorm) -> DynamicObstacle {
    DynamicObstacle { name: name.into(), max_speed: beta, speed_norm: norm, regions: None, motion: ObstacleMotion::Pursue }
}

fn ctx(robot_count: usize, disc_count: usize) -> TeamBarrierContext {
    TeamBarrierContext { disc_count, robot_count }
}

fn find<'a>(obs: &'a [ProofObligation], suffix: &str) -> &'a ProofObligation {
    obs.iter().find(|o| o.id.to_string() == suffix).unwrap_or_else(|| panic!("no obligation {suffix}"))
}

fn refuted(outcome: &SmtOutcome) -> (&BTreeMap<String, String>, &str) {
    match outcome {
        SmtOutcome::Refuted { model, explanation } => (model, explanation.as_str()),
        other => panic!("expected refuted, got {other:?}"),
    }
}

/// Runs the z3 command-line tool on the script and returns its first line.
fn z3_cli(name: &str, script: &str) -> String {
    let dir = std::env::temp_dir().join(format!("swarmcheck-smt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let file = dir.join(format!("{}.smt2", name.replace('/', "_")));
    std::fs::write(&file, script).expect("write script");
    let out = Command::new("z3").arg(&file).output().expect("run z3");
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    if std::env::var_os("SMT_KEEP").is_none() {
        let _ = std::fs::remove_file(&file);
    }
    text.lines().next().unwrap_or("").trim().to_string()
}

#[test]
fn order_of_obligations_follows_the_certificate_format() {
    let obs = obligations_for_team(
        &robots(),
        1.0,
        &[obstacle("bus", 0.5, SpeedNorm::L2), obstacle("cart", 0.3, SpeedNorm::Linf)],
        true,
        &ctx(3, 1),
    )
    .expect("finite input");
    let ids: Vec<String> = obs.iter().map(|o| o.id.to_string()).collect();
    assert_eq!(
        ids,
        [
            "feasibility-bound",
            "decentralized-split",
            "wall-closest-point",
            "obstacle-soundness/bus",
            "obstacle-soundness/cart",
            "joint-feasibility"
        ]
    );
    assert!(obs.iter().all(|o| o.expected == EXPECTED && write_smtlib(o) == o.smtlib));
}

#[test]
fn non_finite_plan_numbers_are_bad_input() {
    let mut r = robots();
    r.gamma = f64::NAN;
    let err = obligations_for_team(&r, 1.0, &[], false, &ctx(2, 0)).unwrap_err();
    assert_eq!(err, SmtInputError::NonFinite { what: "robots.gamma".into() });
}

#[test]
fn feasibility_bound_refuted_when_an_obstacle_is_faster_than_the_robots() {
    let obs = obligations_for_team(
        &robots(),
        1.0,
        &[obstacle("slow", 0.5, SpeedNorm::L2), obstacle("fast", 1.25, SpeedNorm::L2)],
        false,
        &ctx(2, 0),
    )
    .expect("finite input");
    let outcome = check(find(&obs, "feasibility-bound"), TIMEOUT_MS);
    let (model, explanation) = refuted(&outcome);
    assert!(explanation.contains("'fast'"), "{explanation}");
    assert_eq!(model.get("violates_2_fast").map(String::as_str), Some("true"));
    assert_eq!(model.get("violates_1_slow").map(String::as_str), Some("false"));
}

#[test]
fn feasibility_bound_proved_when_every_obstacle_is_at_most_as_fast() {
    let obs = obligations_for_team(
        &robots(),
        1.0,
        &[obstacle("equal", 1.0, SpeedNorm::L2), obstacle("slow", 0.5, SpeedNorm::Linf)],
        false,
        &ctx(2, 0),
    )
    .expect("finite input");
    assert_eq!(check(find(&obs, "feasibility-bound"), TIMEOUT_MS), SmtOutcome::Proved);
}

#[test]
fn decentralized_split_proved_for_equal_and_unequal_speeds() {
    for (ai, aj) in [(1.0, 1.0), (0.3, 2.0)] {
        let ob = obligations::decentralized_split::build(&robots(), ai, aj);
        assert_eq!(check(&ob, TIMEOUT_MS), SmtOutcome::Proved, "{ai} {aj}");
    }
}

#[test]
fn decentralized_split_with_a_flipped_sign_in_8_is_satisfiable_but_not_confirmed() {
    // The mutant script disagrees with the reference's (8); z3 finds a model,
    // and the re-checker, which evaluates (8) as printed, refuses it.
    let mut ob = obligations::decentralized_split::build(&robots(), 1.0, 1.0);
    ob.smtlib = ob.smtlib.replace("(assert (<= (* n ujx)", "(assert (<= (- (* n ujx))");
    assert_eq!(z3_cli("split-mutant", &ob.smtlib), "sat");
    match check(&ob, TIMEOUT_MS) {
        SmtOutcome::ModelNotConfirmed { reason } => assert!(reason.contains("re-check"), "{reason}"),
        other => panic!("expected a model that is not confirmed, got {other:?}"),
    }
}

#[test]
fn wall_theorem_3_1_each_case_proved() {
    for case in [WallCase::Static, WallCase::RateInterior, WallCase::RateEndpoint] {
        let ob = wall_closest_point::build_cases(&robots(), ClosestPointRule::Segment, &[case]);
        assert_eq!(check(&ob, TIMEOUT_MS), SmtOutcome::Proved, "{case:?}");
    }
    assert_eq!(check(&wall_closest_point::build(&robots()), TIMEOUT_MS), SmtOutcome::Proved);
}

#[test]
fn wall_rate_with_the_supporting_line_foot_is_refuted_beyond_an_end() {
    let ob =
        wall_closest_point::build_cases(&robots(), ClosestPointRule::SupportingLine, &[WallCase::RateInterior, WallCase::RateEndpoint]);
    let outcome = check(&ob, TIMEOUT_MS);
    let (model, _) = refuted(&outcome);
    assert_eq!(model.get("violates_re").map(String::as_str), Some("true"));
}

#[test]
fn the_reference_row_is_refuted_for_linf_on_a_diagonal_and_absent_for_l2() {
    let r = robots();
    let l2 = obstacle_soundness::build(&r, &obstacle("round", 0.5, SpeedNorm::L2));
    assert_eq!(check(&l2, TIMEOUT_MS), SmtOutcome::Proved);
    assert!(obstacle_soundness::reference_row(&r, &obstacle("round", 0.5, SpeedNorm::L2)).is_none());
    let linf = obstacle_soundness::reference_row(&r, &obstacle("square", 0.5, SpeedNorm::Linf)).expect("linf differs");
    assert_eq!(linf.id.to_string(), "reference-row/square");
    assert!(linf.claim.contains("||dp||_1 beta") && linf.claim.contains("does not deploy"));
    let outcome = check(&linf, TIMEOUT_MS);
    let (model, _) = refuted(&outcome);
    let dy = model_check::parse_value(&model["dy"]).expect("dy");
    assert!(dy > 0.0, "the counterexample needs dp off the axes: {model:?}");
}

#[test]
fn obstacle_soundness_proves_the_deployed_linf_row() {
    let ob = obstacle_soundness::build(&robots(), &obstacle("square", 0.5, SpeedNorm::Linf));
    assert_eq!(ob.id.to_string(), "obstacle-soundness/square");
    assert_eq!(
        ob.semantics,
        Semantics::ObstacleSoundness { safety_distance: 0.2, gamma: 1.5, beta: 0.5, norm: SpeedNorm::Linf, row: ObstacleRow::L1Corrected }
    );
    assert_eq!(check(&ob, TIMEOUT_MS), SmtOutcome::Proved);
}

#[test]
fn joint_feasibility_refuted_by_two_obstacles_closing_from_opposite_sides() {
    let ob = joint_feasibility::build(
        &robots(),
        1.0,
        &[obstacle("east", 0.4, SpeedNorm::L2), obstacle("west", 0.3, SpeedNorm::L2)],
        false,
        &ctx(1, 0),
    );
    let outcome = check(&ob, TIMEOUT_MS);
    let (model, explanation) = refuted(&outcome);
    assert!(explanation.contains("violates some row"), "{explanation}");
    // The two obstacles must be on (nearly) opposite sides.
    let e = |k: &str| model_check::parse_value(&model[k]).expect("value");
    let dot = e("obs_0_east_ex") * e("obs_1_west_ex") + e("obs_0_east_ey") * e("obs_1_west_ey");
    assert!(dot < 0.0, "{model:?}");
}

#[test]
fn joint_feasibility_refuted_by_an_obstacle_against_a_wall_or_a_robot() {
    for (walls, robots_in_team) in [(true, 1), (false, 2)] {
        let ob = joint_feasibility::build(&robots(), 1.0, &[obstacle("bus", 0.4, SpeedNorm::L2)], walls, &ctx(robots_in_team, 0));
        refuted(&check(&ob, TIMEOUT_MS));
    }
}

#[test]
fn joint_feasibility_proved_for_a_lone_slow_obstacle_in_open_space() {
    let ob = joint_feasibility::build(&robots(), 1.0, &[obstacle("bus", 0.9, SpeedNorm::L2)], false, &ctx(1, 0));
    assert_eq!(check(&ob, TIMEOUT_MS), SmtOutcome::Proved);
}

#[test]
fn joint_feasibility_proved_without_dynamic_obstacles() {
    let ob = joint_feasibility::build(&robots(), 1.0, &[], true, &ctx(5, 3));
    assert_eq!(ob.semantics, Semantics::JointFeasibilityStatic);
    assert_eq!(check(&ob, TIMEOUT_MS), SmtOutcome::Proved);
}

#[test]
fn recheck_catches_tampered_models() {
    // Soundness: an obstacle velocity of 0 cannot make B negative.
    let linf = obstacle_soundness::reference_row(&robots(), &obstacle("square", 0.5, SpeedNorm::Linf)).expect("linf");
    let outcome = check(&linf, TIMEOUT_MS);
    let (model, _) = refuted(&outcome);
    assert!(matches!(check_model(&linf.semantics, model), ModelCheck::Confirmed(_)));
    let mut tampered = model.clone();
    tampered.insert("vx".into(), "0".into());
    tampered.insert("vy".into(), "0".into());
    assert!(matches!(check_model(&linf.semantics, &tampered), ModelCheck::NotConfirmed(_)));

    // Joint feasibility: both obstacles on the same side leave room to escape.
    let ob = joint_feasibility::build(
        &robots(),
        1.0,
        &[obstacle("east", 0.4, SpeedNorm::L2), obstacle("west", 0.3, SpeedNorm::L2)],
        false,
        &ctx(1, 0),
    );
    let outcome = check(&ob, TIMEOUT_MS);
    let (model, _) = refuted(&outcome);
    let mut tampered = model.clone();
    for axis in ["ex", "ey"] {
        let v = model[&format!("obs_0_east_{axis}")].clone();
        tampered.insert(format!("obs_1_west_{axis}"), v);
    }
    assert!(matches!(check_model(&ob.semantics, &tampered), ModelCheck::NotConfirmed(_)));

    // Feasibility bound: far from the obstacle (large h) the bound holds.
    let fb = obligations::feasibility_bound::build(&robots(), 1.0, &[obstacle("fast", 1.25, SpeedNorm::L2)]);
    let outcome = check(&fb, TIMEOUT_MS);
    let (model, _) = refuted(&outcome);
    let mut tampered = model.clone();
    tampered.insert("dx".into(), "10".into());
    assert!(matches!(check_model(&fb.semantics, &tampered), ModelCheck::NotConfirmed(_)));
    // An unreadable value is not a refutation either.
    tampered.insert("dx".into(), "(root-obj (+ x 1) 1)".into());
    assert!(matches!(check_model(&fb.semantics, &tampered), ModelCheck::NotConfirmed(_)));
}

#[test]
fn z3_cli_agrees_with_the_crate_on_every_script_and_typical_team_timing() {
    let teams = [
        ("typical", vec![obstacle("bus", 0.5, SpeedNorm::L2), obstacle("cart", 0.3, SpeedNorm::Linf)], true, ctx(4, 2)),
        ("quiet", vec![], true, ctx(3, 0)),
        (
            "crowd",
            vec![obstacle("a", 0.2, SpeedNorm::L2), obstacle("b", 0.4, SpeedNorm::Linf), obstacle("c", 0.6, SpeedNorm::L2)],
            false,
            ctx(4, 0),
        ),
        ("fast", vec![obstacle("drone", 1.5, SpeedNorm::L2)], false, ctx(1, 0)),
    ];
    for (team, obstacles, walls, c) in teams {
        let obs = obligations_for_team(&robots(), 1.0, &obstacles, walls, &c).expect("finite input");
        let mut total = std::time::Duration::ZERO;
        for ob in &obs {
            let one = Instant::now();
            let outcome = check(ob, TIMEOUT_MS);
            let took = one.elapsed();
            total += took;
            let expected_cli = match &outcome {
                SmtOutcome::Proved => "unsat",
                SmtOutcome::Refuted { .. } => "sat",
                SmtOutcome::Inconclusive { reason } | SmtOutcome::ModelNotConfirmed { reason } => {
                    panic!("{team} {}: {reason}", ob.id)
                }
            };
            eprintln!("{team:8} {:32} crate {took:?}", ob.id);
            if let SmtOutcome::Refuted { model, explanation } = &outcome {
                eprintln!("    {explanation}\n    {model:?}");
            }
            let cli = z3_cli(&format!("{team}-{}", ob.id), &ob.smtlib);
            assert_eq!(cli, expected_cli, "{team} {}", ob.id);
            eprintln!("{team:8} {:32} {}", ob.id, expected_cli);
        }
        eprintln!("{team}: {} obligations, crate z3 time {total:?}", obs.len());
    }
}

#[test]
fn joint_feasibility_with_many_obstacles_uses_the_three_fastest() {
    let obstacles: Vec<DynamicObstacle> =
        (0..12).map(|k| obstacle(&format!("o{k}"), 0.05 * ((k * 7) % 12) as f64, SpeedNorm::Linf)).collect();
    let ob = joint_feasibility::build(&robots(), 1.0, &obstacles, true, &ctx(4, 0));
    let Semantics::JointFeasibility { slots, .. } = &ob.semantics else {
        panic!("expected the Farkas search");
    };
    let names: Vec<String> = slots
        .iter()
        .filter_map(|s| match &s.kind {
            ClaimRowKind::Obstacle { name, .. } => Some(name.clone()),
            _ => None,
        })
        .collect();
    // betas 0.05 * (7k mod 12): the largest are k = 5 (11), 10 (10), 3 (9).
    assert_eq!(names, ["o3", "o5", "o10"]);
    assert_eq!(slots.len(), 6);
    refuted(&check(&ob, TIMEOUT_MS));
}

#[test]
fn the_deployed_feasibility_bound_is_the_ideal_one_at_depth_zero_and_breaks_where_gamma_depth_cubed_exceeds_alpha() {
    let r = Robots::ideal(0.25, 0.1, 300.0);
    let obs = [obstacle("o", 0.05, SpeedNorm::L2)];
    let ideal = obligations::feasibility_bound::build(&r, 0.1, &obs);
    let zero = obligations::feasibility_bound::build_deployed(&r, 0.1, &obs, &[0.0, 0.0]);
    assert_eq!(ideal.smtlib, zero.smtlib, "depth 0 is the ideal script, byte for byte");
    // At h = -x the row needs gamma x^3 <= alpha - beta: 300 x^3 <= 0.05 at x = 0.055 for the obstacle.
    let shallow = obligations::feasibility_bound::build_deployed(&r, 0.1, &obs, &[0.05, 0.05]);
    assert_eq!(check(&shallow, TIMEOUT_MS), SmtOutcome::Proved);
    let deep = obligations::feasibility_bound::build_deployed(&r, 0.1, &obs, &[0.05, 0.06]);
    refuted(&check(&deep, TIMEOUT_MS));
    assert!(deep.claim.contains("o: 0.06"), "{}", deep.claim);
}

mod differential {
    //! z3's verdicts against the closed-form answers, on random plan numbers.
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]

        #[test]
        fn feasibility_bound_is_refuted_exactly_when_some_beta_exceeds_alpha(
            d in 0.05f64..1.0,
            gamma in 0.1f64..5.0,
            alpha in 0.1f64..2.0,
            ratio in 0.2f64..1.8,
        ) {
            let beta = (alpha * ratio * 64.0).round() / 64.0;
            let r = Robots::ideal(d, alpha, gamma);
            let ob = obligations::feasibility_bound::build(&r, alpha, &[obstacle("o", beta, SpeedNorm::L2)]);
            let outcome = check(&ob, TIMEOUT_MS);
            if beta > alpha {
                prop_assert!(matches!(outcome, SmtOutcome::Refuted { .. }), "{:?}", outcome);
            } else {
                prop_assert_eq!(outcome, SmtOutcome::Proved);
            }
        }

        #[test]
        fn the_deployed_row_is_sound_and_the_printed_one_only_for_l2(
            d in 0.05f64..1.0,
            gamma in 0.1f64..5.0,
            beta in 0.01f64..2.0,
            linf in any::<bool>(),
        ) {
            let r = Robots::ideal(d, 1.0, gamma);
            let norm = if linf { SpeedNorm::Linf } else { SpeedNorm::L2 };
            let ob = obstacle_soundness::build(&r, &obstacle("o", beta, norm));
            prop_assert_eq!(check(&ob, TIMEOUT_MS), SmtOutcome::Proved);
            let printed = obstacle_soundness::build_with_row(&r, &obstacle("o", beta, norm), ObstacleRow::Paper);
            let outcome = check(&printed, TIMEOUT_MS);
            if linf {
                prop_assert!(matches!(outcome, SmtOutcome::Refuted { .. }), "{:?}", outcome);
            } else {
                prop_assert_eq!(outcome, SmtOutcome::Proved);
            }
        }
    }
}
