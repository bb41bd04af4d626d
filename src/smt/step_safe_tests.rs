//! `step-safe`: the z3 decision agrees with the closed form of the
//! derivation (`gamma dt^3 s^2 <= 1` row by row, `R - dt s >= D_s` for
//! sensing) on every row kind, each refutation replays as a concrete period,
//! and a tampered model is not confirmed.

use std::collections::BTreeMap;

use super::model_check::{check_model, ModelCheck};
use super::obligations::step_safe::{build, StepContext};
use super::*;
use crate::plan::{ControllerMode, DynamicObstacle, ObstacleMotion, Robots, SpeedNorm};

const TIMEOUT_MS: u64 = 60_000;

fn robots(gamma: f64) -> Robots {
    Robots::ideal(0.12, 0.2, gamma)
}

fn context(dt: f64, alpha: f64, neighbours: &[f64], mode: ControllerMode, sensing: Option<f64>) -> StepContext {
    StepContext { dt, mode, sensing_radius: sensing, alpha, neighbour_speeds: neighbours.to_vec() }
}

fn person(beta: f64, norm: SpeedNorm) -> DynamicObstacle {
    DynamicObstacle { name: "person".into(), max_speed: beta, speed_norm: norm, regions: None, motion: ObstacleMotion::Pursue }
}

fn decide(robots: &Robots, c: &StepContext, obstacles: &[DynamicObstacle]) -> (ProofObligation, SmtOutcome) {
    let ob = build(robots, c, obstacles);
    let outcome = check(&ob, TIMEOUT_MS);
    (ob, outcome)
}

/// The closed form: the largest closing speed of each row kind on a diagonal.
fn closed_form_safe(gamma: f64, dt: f64, alpha: f64, neighbours: &[f64], obstacles: &[DynamicObstacle]) -> bool {
    let r2 = std::f64::consts::SQRT_2;
    let mut speeds = vec![r2 * alpha];
    speeds.extend(neighbours.iter().map(|a| r2 * (alpha + a)));
    speeds.extend(obstacles.iter().map(|o| match o.speed_norm {
        SpeedNorm::L2 => r2 * alpha + o.max_speed,
        SpeedNorm::Linf => r2 * (alpha + o.max_speed),
    }));
    speeds.iter().all(|s| gamma * dt.powi(3) * s * s <= 1.0)
}

#[test]
fn the_shipped_controllers_are_proved() {
    // Example 1 (decentralized, sensing 1 m, a person at 0.1 m/s), example 2 (centralized, dt 0.033 s).
    let (_, a) =
        decide(&robots(50.0), &context(0.02, 0.2, &[0.2], ControllerMode::Decentralized, Some(1.0)), &[person(0.1, SpeedNorm::L2)]);
    assert_eq!(a, SmtOutcome::Proved);
    let (_, b) = decide(&robots(50.0), &context(0.033, 0.2, &[0.2], ControllerMode::Centralized, None), &[]);
    assert_eq!(b, SmtOutcome::Proved);
}

#[test]
fn half_a_second_with_gamma_1000_is_refuted_by_a_replayed_period() {
    let (ob, outcome) = decide(&robots(1000.0), &context(0.5, 0.2, &[0.2], ControllerMode::Decentralized, None), &[]);
    match &outcome {
        SmtOutcome::Refuted { explanation, model } => {
            assert!(explanation.contains("replayed at z3's h: robot at (0, 0)"), "{explanation}");
            // One configuration, one h: z3's and the replay's agree.
            let hs: Vec<&str> = explanation.split("h = ").skip(1).map(|t| t.split([')', ';', ' ']).next().unwrap_or("")).collect();
            assert!(hs.len() == 2 && hs[0] == hs[1], "{hs:?} in {explanation}");
            assert!(explanation.contains("< D_s = 0.12"), "{explanation}");
            assert_eq!(check_model(&ob.semantics, model), ModelCheck::Confirmed(explanation.clone()));
        }
        other => panic!("expected a refutation, got {other:?}"),
    }
}

#[test]
fn every_row_kind_alone_decides_as_the_closed_form_says() {
    // Each row kind in turn is the binding one: gamma dt^3 s^2 just below and just above 1.
    let r2 = std::f64::consts::SQRT_2;
    let kinds: Vec<(&str, Vec<f64>, Vec<DynamicObstacle>, ControllerMode, f64)> = vec![
        ("static", vec![], vec![], ControllerMode::Decentralized, r2 * 0.2),
        ("pair-decentralized", vec![0.1], vec![], ControllerMode::Decentralized, r2 * 0.3),
        ("pair-centralized", vec![0.1], vec![], ControllerMode::Centralized, r2 * 0.3),
        ("obstacle-l2", vec![], vec![person(0.3, SpeedNorm::L2)], ControllerMode::Decentralized, r2 * 0.2 + 0.3),
        ("obstacle-linf", vec![], vec![person(0.3, SpeedNorm::Linf)], ControllerMode::Decentralized, r2 * 0.5),
    ];
    for (name, neighbours, obstacles, mode, s) in kinds {
        let gamma = 50.0;
        let critical = (1.0 / (gamma * s * s)).cbrt();
        for (dt, expect_safe) in [(critical * 0.9, true), (critical * 1.1, false)] {
            assert_eq!(closed_form_safe(gamma, dt, 0.2, &neighbours, &obstacles), expect_safe, "{name}");
            let (_, outcome) = decide(&robots(gamma), &context(dt, 0.2, &neighbours, mode, None), &obstacles);
            match (expect_safe, &outcome) {
                (true, SmtOutcome::Proved) => {}
                (false, SmtOutcome::Refuted { explanation, .. }) => assert!(explanation.contains("replayed"), "{name}: {explanation}"),
                _ => panic!("{name} at dt = {dt}: expected safe = {expect_safe}, got {outcome:?}"),
            }
        }
    }
}

#[test]
fn a_sensing_radius_shorter_than_one_period_of_closing_is_refuted() {
    // R - dt s < D_s: two robots at 0.4 m/s closing speed sqrt(2) 0.4 cross 0.13 m unseen in 0.2 s.
    let c = context(0.2, 0.2, &[0.2], ControllerMode::Decentralized, Some(0.2));
    let (_, outcome) = decide(&robots(1.0), &c, &[]);
    match &outcome {
        SmtOutcome::Refuted { explanation, .. } => assert!(explanation.contains("beyond the sensing radius"), "{explanation}"),
        other => panic!("expected refuted, got {other:?}"),
    }
    let wide = context(0.2, 0.2, &[0.2], ControllerMode::Decentralized, Some(0.5));
    assert_eq!(decide(&robots(1.0), &wide, &[]).1, SmtOutcome::Proved);
}

#[test]
fn random_parameters_agree_with_the_closed_form() {
    // A fixed pseudo-random sequence of plans, kept away from the boundary
    // (|gamma dt^3 s^2 - 1| > 5%), where z3 must agree with the derivation.
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut checked = 0;
    while checked < 12 {
        let gamma = 1.0 + 999.0 * next();
        let dt = 0.01 + 0.5 * next();
        let alpha = 0.05 + 0.5 * next();
        let neighbours = vec![0.05 + 0.5 * next()];
        let norm = if next() < 0.5 { SpeedNorm::L2 } else { SpeedNorm::Linf };
        let obstacles = vec![person(0.5 * next(), norm)];
        let r2 = std::f64::consts::SQRT_2;
        let worst = [r2 * alpha, r2 * (alpha + neighbours[0]), r2 * alpha + obstacles[0].max_speed, r2 * (alpha + obstacles[0].max_speed)]
            .iter()
            .map(|s| gamma * dt.powi(3) * s * s)
            .fold(0.0, f64::max);
        if (worst - 1.0).abs() < 0.05 * worst.max(1.0) {
            continue;
        }
        checked += 1;
        let safe = closed_form_safe(gamma, dt, alpha, &neighbours, &obstacles);
        let (_, outcome) = decide(&robots(gamma), &context(dt, alpha, &neighbours, ControllerMode::Decentralized, None), &obstacles);
        match (safe, &outcome) {
            (true, SmtOutcome::Proved) | (false, SmtOutcome::Refuted { .. }) => {}
            _ => panic!("gamma {gamma} dt {dt} alpha {alpha} {neighbours:?} {obstacles:?}: closed form safe = {safe}, z3 {outcome:?}"),
        }
    }
}

#[test]
fn a_tampered_model_is_not_confirmed() {
    let (ob, outcome) = decide(&robots(1000.0), &context(0.5, 0.2, &[0.2], ControllerMode::Decentralized, None), &[]);
    let SmtOutcome::Refuted { model, .. } = outcome else { panic!("expected refuted") };
    let flagged: Vec<String> =
        model.iter().filter(|(k, v)| k.ends_with("_violates") && v.as_str() == "true").map(|(k, _)| k.clone()).collect();
    assert!(!flagged.is_empty());
    let var = flagged[0].trim_end_matches("_violates").to_string();
    // A model whose robot stands still and whose partner does not move cannot violate the bound.
    let mut tampered: BTreeMap<String, String> = model.clone();
    for key in ["ux", "uy", "wx", "wy"] {
        tampered.insert(format!("{var}_{key}"), "0.0".into());
    }
    assert!(matches!(check_model(&ob.semantics, &tampered), ModelCheck::NotConfirmed(_)));
    // No case flagged.
    let mut none = model.clone();
    none.insert(flagged[0].clone(), "false".into());
    assert!(matches!(check_model(&ob.semantics, &none), ModelCheck::NotConfirmed(_)));
    // The obligation's own semantics with a smaller dt: the worst period no longer leaves the safe set.
    let Semantics::StepSafe { safety_distance, gamma, alpha, cases, .. } = ob.semantics.clone() else { panic!() };
    let safe = Semantics::StepSafe { safety_distance, gamma, dt: 0.001, alpha, cases };
    assert!(matches!(check_model(&safe, &model), ModelCheck::NotConfirmed(_)));
}

#[test]
fn the_reported_limits_are_where_z3_changes_its_answer() {
    // The limits printed beside the verdict (`limits`): 0.1 % below dt_max
    // (or gamma_max, or above sensing_radius_min) z3 proves the claim, 0.1 %
    // beyond it z3 refutes it.
    use super::obligations::step_safe::limits;
    let person = person(0.15, SpeedNorm::Linf);
    let r = robots(80.0);
    let base = context(0.1, 0.2, &[0.2], ControllerMode::Decentralized, None);
    let l = limits(&r, &base, std::slice::from_ref(&person));
    let s = std::f64::consts::SQRT_2 * (0.2 + 0.2);
    assert!((l.closing_speed - s).abs() < 1e-12, "two robots close fastest: {l:?}");
    for (dt, proved) in [(l.dt_max * 0.999, true), (l.dt_max * 1.001, false)] {
        let (_, outcome) = decide(&r, &context(dt, 0.2, &[0.2], ControllerMode::Decentralized, None), std::slice::from_ref(&person));
        assert_eq!(outcome == SmtOutcome::Proved, proved, "dt {dt} (dt_max {}): {outcome:?}", l.dt_max);
    }
    for (gamma, proved) in [(l.gamma_max * 0.999, true), (l.gamma_max * 1.001, false)] {
        let (_, outcome) = decide(&robots(gamma), &base, std::slice::from_ref(&person));
        assert_eq!(outcome == SmtOutcome::Proved, proved, "gamma {gamma} (gamma_max {}): {outcome:?}", l.gamma_max);
    }
    // The sensing radius: a gentle gamma so that only the unsensed cases bind.
    let gentle = robots(1.0);
    let rmin = limits(&gentle, &base, std::slice::from_ref(&person)).sensing_radius_min.expect("decentralized with neighbours");
    assert!((rmin - (0.12 + 0.1 * s)).abs() < 1e-12, "D_s + dt s_u with s_u = sqrt 2 (0.2 + 0.2): {rmin}");
    for (radius, proved) in [(rmin * 1.001, true), (rmin * 0.999, false)] {
        let c = context(0.1, 0.2, &[0.2], ControllerMode::Decentralized, Some(radius));
        let (_, outcome) = decide(&gentle, &c, std::slice::from_ref(&person));
        assert_eq!(outcome == SmtOutcome::Proved, proved, "radius {radius} (min {rmin}): {outcome:?}");
        // With that radius, dt_max accounts for the unsensed cases too.
        let with = limits(&gentle, &c, std::slice::from_ref(&person));
        assert_eq!(with.dt_max >= 0.1, proved, "{with:?}");
    }
}
