//! The derivation of `margin` checked against sampled periods, and the
//! claim's answers at the ends of its tolerances.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::margin::*;
use super::*;
use crate::geom::Vec2;
use crate::plan::{ControllerMode, ModelKind, RobotModel, SpeedNorm, Unicycle, UnicycleLimits};

fn deployment(error: f64, body: Option<f64>) -> Deployment {
    let model = RobotModel { body_radius: body, ..RobotModel::default() };
    Deployment {
        safety_distance: 0.2,
        gamma: 2000.0,
        dt: 0.033,
        mode: ControllerMode::Decentralized,
        sensing_radius: None,
        alpha: 0.2,
        model: model.clone(),
        position_error: error,
        latency: 0.0,
        fallback: crate::plan::Fallback::Stop,
        neighbours: vec![(0.2, model)],
        obstacles: Vec::new(),
    }
}

fn unicycle(body: f64, l: f64) -> RobotModel {
    RobotModel {
        kind: ModelKind::Unicycle(Unicycle {
            projection_distance: l,
            limits: UnicycleLimits::Direct { max_linear: 10.0, max_angular: 1000.0 },
        }),
        body_radius: Some(body),
        max_acceleration: None,
    }
}

#[test]
fn the_ideal_cases_are_the_ideal_closed_form() {
    let d = deployment(0.0, None);
    assert!(d.is_ideal());
    for c in cases(&d) {
        let ideal = d.gamma * d.dt.powi(3) * c.closing * c.closing <= 1.0;
        assert_eq!(dip(&c, d.gamma, d.dt).is_some(), ideal);
    }
}

#[test]
fn without_a_body_any_position_error_is_refuted_with_a_replayed_period() {
    let d = deployment(0.005, None);
    let verdicts = decide_all(&d);
    let broken: Vec<_> = verdicts.iter().filter(|(_, v)| matches!(v, CaseVerdict::Broken(_))).collect();
    assert!(!broken.is_empty(), "{verdicts:?}");
    for (c, v) in broken {
        let CaseVerdict::Broken(x) = v else { unreachable!() };
        assert!(x.estimate_error.norm() <= c.error + 1e-12);
        assert!(x.min_distance < c.floor, "{x:?}");
        assert!(x.offset.norm() >= c.floor - 1e-12);
    }
}

#[test]
fn a_body_gives_a_tolerance_certified_below_it_and_refuted_well_above_it() {
    let d = deployment(0.0, Some(0.085));
    let tol = largest(&d, 0.1, &|x, v| x.position_error = v).expect("holds at 0");
    assert!(tol > 0.001 && tol < 0.015, "{tol}");
    assert!(holds(&deployment(tol, Some(0.085))));
    let far = deployment(0.02, Some(0.085));
    assert!(!holds(&far));
    assert!(decide_all(&far).iter().any(|(_, v)| matches!(v, CaseVerdict::Broken(_))), "{:?}", decide_all(&far));
}

/// Steps 2-4: over sampled true offsets, errors within E, inputs that
/// satisfy the rows on the estimate and the box, and unicycle headings, the
/// true h at every substep is at least `h - tau c(h) - dev`; and where the
/// case holds, a period from `h >= -dip` never ends below `-dip`.
#[test]
fn the_bound_holds_on_sampled_periods() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut d = deployment(0.004, Some(0.03));
    d.model = unicycle(0.03, 0.02);
    d.neighbours = vec![(0.2, d.model.clone())];
    d.latency = 0.01;
    let gamma = d.gamma;
    for c in cases(&d) {
        let dip = dip(&c, gamma, d.dt);
        let m = c.margin();
        let mut checked = 0;
        for _ in 0..20000 {
            let h = rng.gen_range(-m..0.05);
            let n = h + c.distance;
            let th: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
            let e = Vec2::new(th.cos(), th.sin());
            let dp = e * n;
            let r = c.error * rng.gen::<f64>().sqrt();
            let psi: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
            let est = dp + Vec2::new(psi.cos(), psi.sin()) * r;
            let hh = est.norm() - c.distance;
            let b = gamma * hh.powi(3) * est.norm();
            let u = Vec2::new(rng.gen_range(-c.alpha..c.alpha), rng.gen_range(-c.alpha..c.alpha));
            let (w, ok) = match c.kind {
                CaseKind::Static => (Vec2::zeros(), -est.dot(&u) <= b),
                CaseKind::Pair { alpha_j } => {
                    let w = Vec2::new(rng.gen_range(-alpha_j..alpha_j), rng.gen_range(-alpha_j..alpha_j));
                    let k = c.alpha / (c.alpha + alpha_j);
                    (w, -est.dot(&u) <= k * b && est.dot(&w) <= (1.0 - k) * b)
                }
                _ => continue,
            };
            if !ok {
                continue;
            }
            checked += 1;
            let heading = rng.gen_range(0.0..std::f64::consts::TAU);
            let mine = path(&c.model, heading, u, d.dt);
            let theirs: Vec<Vec2> = match &c.partner_model {
                Some(pm) => path(pm, heading + 1.0, w, d.dt),
                None => vec![Vec2::zeros(); SUBSTEPS],
            };
            let bound = f_value(&c, gamma, d.dt, 0.0, h); // h - dev - dt c(h)
            for (k, (a, bb)) in mine.iter().zip(&theirs).enumerate() {
                let tau = d.dt * (k + 1) as f64 / SUBSTEPS as f64;
                let true_h = (dp + a - bb).norm() - c.distance;
                let at_tau = h - (tau / d.dt) * (h - bound - c.deviation) - c.deviation;
                assert!(true_h >= at_tau.min(h - c.deviation) - 1e-12, "{:?} h={h} true={true_h} bound={at_tau}", c.kind);
                if let Some(dip) = dip {
                    if h >= -dip {
                        assert!(true_h >= -dip - 1e-12, "{:?} h={h} true={true_h} dip={dip}", c.kind);
                    }
                }
            }
        }
        if matches!(c.kind, CaseKind::Static | CaseKind::Pair { .. }) {
            assert!(checked > 1000, "{checked}");
        }
    }
}

#[test]
fn body_clearance_and_actuator_closed_forms() {
    let m = unicycle(0.055, 0.05);
    let (pair, wall) = body_slack(0.2, &m, &[m.clone()]).unwrap();
    assert!((pair - (0.2 - 2.0 * 0.105)).abs() < 1e-12 && (wall - (0.2 - 0.105)).abs() < 1e-12);
    assert!(body_slack(0.2, &RobotModel::default(), &[]).is_none());
    let (ratio, _, _) = actuator_demand(&m, 0.2).unwrap();
    // direct limits of 10 m/s and 1000 rad/s: the linear one binds at sqrt 2 * 0.2 / 10.
    assert!((ratio - std::f64::consts::SQRT_2 * 0.02).abs() < 1e-12, "{ratio}");
}

#[test]
fn an_unsensed_pair_that_cannot_brake_in_time_is_refuted() {
    let mut d = deployment(0.0, Some(0.05));
    d.sensing_radius = Some(0.3);
    d.model.max_acceleration = Some(0.3);
    d.neighbours = vec![(0.2, d.model.clone())];
    let v = decide_all(&d);
    let (c, verdict) = v.iter().find(|(c, _)| matches!(c.kind, CaseKind::Unsensed { .. })).unwrap();
    let CaseVerdict::Broken(x) = verdict else { panic!("{verdict:?}") };
    assert!(c.braking > 0.1 && x.min_distance < c.floor);
    let _ = SpeedNorm::L2;
}

#[test]
fn an_acceleration_limit_that_reverses_the_input_in_one_period_leaves_nothing_undecided() {
    // S = 0.283 m/s; a dt >= 2 S needs a >= 17.1 m/s^2 at dt = 0.033 s.
    let s = point_speed(0.2);
    assert_eq!(acceleration_lag(s, 2.0 * s / 0.033, 0.033), 0.0);
    assert!((acceleration_lag(s, 1.0, 0.033) - (2.0 * s - 0.033) * 0.033).abs() < 1e-15);
    let with = |a: f64| {
        let mut d = deployment(0.002, Some(0.09));
        d.model.max_acceleration = Some(a);
        d.neighbours = vec![(0.2, d.model.clone())];
        decide_all(&d)
    };
    // A slow limit: the lag is a displacement error, and the walls' case, resting on it, is undecided.
    let slow = with(1.0);
    assert!(slow[0].0.lag && matches!(slow[0].1, CaseVerdict::Undecided(_)), "{slow:?}");
    // A limit fast enough to reverse the input: no case has a lag, and each
    // is decided as without the limit (the walls' case holds).
    let fast = with(20.0);
    assert!(fast.iter().all(|(c, _)| !c.lag && c.deviation == 0.0), "{fast:?}");
    assert!(matches!(fast[0].1, CaseVerdict::Holds { .. }), "{fast:?}");
    let ideal_motion = decide_all(&deployment(0.002, Some(0.09)));
    for ((_, a), (_, b)) in fast.iter().zip(&ideal_motion) {
        assert_eq!(std::mem::discriminant(a), std::mem::discriminant(b));
    }
}
