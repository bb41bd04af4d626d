//! The barrier family's claims about the robots as deployed (`robot`):
//! `step-safe` with estimate errors, latency, turning and acceleration
//! whenever the plan has any of them, `body-clearance` when the robots have
//! bodies, `actuator-limits` for unicycles, and the tolerances printed
//! beside `step-safe`. Closed forms, decided here and re-checked by
//! `recheck::deployed`.

use crate::cert::evidence::{ActuatorWitness, DeployedCase, DeployedEvidence, Evidence, Measurement, PeriodCounterexample};
use crate::cert::model::{round, round_toward, Method, ObligationId, Status, StopKind, StopReason};
use crate::ids::BarrierClaim;
use crate::plan::{Plan, RobotModel, Team, UnicycleLimits};
use crate::robot::margin::{self, CaseKind, CaseVerdict, Deployment};

use super::decided::Decided;

/// The team's deployment (the obstacles its step query keeps).
pub fn deployment(plan: &Plan, team: &Team) -> Deployment {
    crate::robot::deployment(plan, team, &crate::smt::step_obstacles_for_plan_team(plan, team))
}

/// A model in words.
pub fn model_text(m: &RobotModel) -> String {
    let mut s = match m.unicycle() {
        None => "single integrator".to_string(),
        Some(u) => {
            let limits = match u.limits {
                UnicycleLimits::Direct { max_linear, max_angular } => format!("|v| <= {max_linear} m/s, |omega| <= {max_angular} rad/s"),
                UnicycleLimits::Wheels { wheel_radius, axle_length, max_wheel_speed } => {
                    format!("wheels of radius {wheel_radius} m on an axle of {axle_length} m, at most {max_wheel_speed} rad/s each")
                }
            };
            format!("unicycle through the point {} m ahead of its axle, {limits}", u.projection_distance)
        }
    };
    if let Some(r) = m.body_radius {
        s.push_str(&format!(", body radius {r} m"));
    }
    if let Some(a) = m.max_acceleration {
        s.push_str(&format!(", acceleration <= {a} m/s^2"));
    }
    s
}

fn measurement(name: &str, value: f64, unit: &str, plan_value: f64, larger_is_better: bool, formula: String) -> Measurement {
    let value = round_toward(value, 9, larger_is_better);
    let margin = if larger_is_better { value - plan_value } else { plan_value - value };
    Measurement { name: name.into(), value, unit: unit.into(), plan_value: Some(round(plan_value)), margin: Some(round(margin)), formula }
}

/// The tolerances of the team's step claim: the largest position error,
/// latency and (as deployed) dt with which it still holds, and with bodies
/// the smallest `D_s`; each found by bisection and proved at the printed
/// value (`robot::margin::largest`, `smallest`).
pub fn tolerances(d: &Deployment) -> Vec<Measurement> {
    let mut out = Vec::new();
    let bodies = margin::reach(&d.model).is_some() && d.neighbours.iter().all(|(_, m)| margin::reach(m).is_some());
    let why = if bodies {
        "bisection over the as-deployed step claim with the plan's other numbers, proved at the value (docs/reference.md, Robots as deployed)"
            .to_string()
    } else {
        "no body_radius: the floor is D_s itself, so no estimate error or delay leaves the distance above it".to_string()
    };
    if let Some(v) = margin::largest(d, d.safety_distance, &|x, v| x.position_error = v) {
        out.push(measurement("position_error_max", v, "m", d.position_error, true, why.clone()));
    }
    let speed = margin::point_speed(d.alpha).max(1e-9);
    if let Some(v) = margin::largest(d, d.safety_distance / speed, &|x, v| x.latency = v) {
        out.push(measurement("latency_max", v, "s", d.latency, true, why.clone()));
    }
    if !d.is_ideal() {
        // A shorter period moves nothing closer at dt = 0 itself, so a
        // bisection that ends there found no period that helps: no tolerance.
        if let Some(v) = margin::largest(d, 1.0, &|x, v| x.dt = v).filter(|&v| round_toward(v, 9, true) > 0.0) {
            out.push(measurement("dt_max", v, "s", d.dt, true, why.clone()));
        }
    }
    if bodies {
        let reach = crate::robot::body_slack(d.safety_distance, &d.model, &d.neighbours.iter().map(|n| n.1.clone()).collect::<Vec<_>>())
            .map_or(0.0, |(pair, wall)| d.safety_distance - pair.min(wall));
        if let Some(v) = margin::smallest(d, reach, 10.0 * d.safety_distance, &|x, v| x.safety_distance = v) {
            out.push(measurement("safety_distance_min", v, "m", d.safety_distance, false, why.clone()));
        }
    }
    if !d.is_ideal() {
        let sensing = margin::cases(d)
            .iter()
            .filter(|c| matches!(c.kind, CaseKind::Unsensed { .. }))
            .map(|c| c.floor + c.error + d.dt * c.closing + c.deviation + c.braking)
            .reduce(f64::max);
        if let (Some(r), Some(have)) = (sensing, d.sensing_radius) {
            out.push(measurement(
                "sensing_radius_min",
                r,
                "m",
                have,
                false,
                "floor + E + dt s + deviation + braking of the unsensed cases (step 7)".into(),
            ));
        }
    }
    out
}

fn period_record(x: &margin::Counterexample) -> PeriodCounterexample {
    PeriodCounterexample {
        case: x.case.clone(),
        offset: [x.offset.x, x.offset.y],
        estimate_error: [x.estimate_error.x, x.estimate_error.y],
        error_bound: x.error_bound,
        input: [x.input.x, x.input.y],
        partner_velocity: [x.partner_velocity.x, x.partner_velocity.y],
        heading: x.heading,
        partner_heading: x.partner_heading,
        min_distance: x.min_distance,
        floor: x.floor,
        distance: x.distance,
        braking: x.braking,
        substeps: margin::SUBSTEPS,
    }
}

/// `step-safe` as deployed (`d`, the team's deployment, is not ideal).
pub fn step_safe(team: &Team, d: &Deployment) -> Decided {
    let verdicts = margin::decide_all(d);
    let mut cases = Vec::new();
    let mut period = None;
    let mut undecided = Vec::new();
    for (c, v) in &verdicts {
        let (answer, dip, reason) = match v {
            CaseVerdict::Holds { dip } => ("holds", Some(round_toward(*dip, 9, false)), None),
            CaseVerdict::Broken(x) => {
                period.get_or_insert_with(|| period_record(x));
                ("broken", None, None)
            }
            CaseVerdict::Undecided(why) => {
                undecided.push(format!("{}: {why}", c.describe()));
                ("undecided", None, Some(why.clone()))
            }
        };
        cases.push(DeployedCase {
            case: c.describe(),
            distance: c.distance,
            floor: c.floor,
            error: c.error,
            deviation: c.deviation,
            closing: c.closing,
            cap: c.cap,
            braking: c.braking,
            answer: answer.into(),
            dip,
            reason,
        });
    }
    let status = if period.is_some() {
        Status::Refuted
    } else if let Some(first) = undecided.first() {
        Status::Inconclusive(StopReason::new(StopKind::NumericalDoubt, first.clone()))
    } else {
        Status::Proved
    };
    let claim = format!(
        "One control period of dt = {} s, with every position the controller uses off by up to {} m and {} s old, \
         on the team's robots as deployed ({}), keeps the true distance of every row at or above its floor (the bodies \
         touching; D_s without a body), from every state whose true distances are there: for walls, region edges, discs, \
         robot neighbours, obstacles and what is beyond the sensing radius.",
        d.dt,
        d.position_error,
        d.latency,
        model_text(&d.model)
    );
    let mut method = Method::new("closed form with a branch and bound over h, the worst period replayed; re-checked by recheck");
    method.assumptions = vec![
        "a robot whose QP has no solution applies the stop fallback (estimate errors make such QPs reachable; the claim covers them)"
            .into(),
        "the input is realized by the wheels (actuator-limits)".into(),
        "latency counts as an estimate error of L times the robots' largest speed".into(),
        "an obstacle has a body of the robots' own body radius".into(),
    ];
    let evidence =
        Evidence::Deployed(DeployedEvidence { model: model_text(&d.model), cases, measurements: tolerances(&d), period, actuator: None });
    Decided::new(ObligationId::barrier(&team.name, BarrierClaim::StepSafe), claim, status, method, evidence, Some("robots".into()))
}

/// `body-clearance`, when the team's robots and their neighbours have bodies.
pub fn body_clearance(team: &Team, d: &Deployment) -> Option<Decided> {
    let partners: Vec<RobotModel> = d.neighbours.iter().map(|n| n.1.clone()).collect();
    // Only when every neighbour has a body too: without one the floor is D_s.
    if partners.iter().any(|m| m.body_radius.is_none()) {
        return None;
    }
    let (pair, wall) = crate::robot::body_slack(d.safety_distance, &d.model, &partners)?;
    let ok = pair >= 0.0 && wall >= 0.0;
    let m = |name: &str, v: f64, formula: &str| Measurement {
        name: name.into(),
        value: round(v),
        unit: "m".into(),
        plan_value: None,
        margin: None,
        formula: formula.into(),
    };
    let claim = format!(
        "Controlled points D_s = {} m apart keep the bodies apart, and D_s from a wall keep them off it, at every heading \
         (bodies are l_i + l_j closer than their points when both face away from each other, l closer to a wall).",
        d.safety_distance
    );
    let evidence = Evidence::Deployed(DeployedEvidence {
        model: model_text(&d.model),
        cases: Vec::new(),
        measurements: vec![
            m("pair_slack", pair, "D_s - (r_i + l_i) - (r_j + l_j); negative: the shortfall"),
            m("wall_slack", wall, "D_s - (r + l); negative: the shortfall"),
        ],
        period: None,
        actuator: None,
    });
    let status = if ok { Status::Proved } else { Status::Refuted };
    let method = Method::new("closed form (body radius plus projection distance against D_s); re-checked by recheck");
    Some(Decided::new(
        ObligationId::barrier(&team.name, BarrierClaim::BodyClearance),
        claim,
        status,
        method,
        evidence,
        Some("robots.model".into()),
    ))
}

/// `actuator-limits`, for a team of unicycles.
pub fn actuator_limits(plan: &Plan, team: &Team) -> Option<Decided> {
    let (ratio, heading, u) = crate::robot::actuator_demand(&team.model, team.max_speed)?;
    let uni = team.model.unicycle()?;
    let (v, omega) = crate::robot::kinematics::commands(u, heading, uni.projection_distance);
    let claim = format!(
        "Every input of the speed box |u_x|, |u_y| <= {} m/s maps, at every heading, to v and omega within the \
         unicycle's limits ({}), so the barrier's input is the one applied.",
        team.max_speed,
        model_text(&team.model)
    );
    let status = if ratio <= 1.0 { Status::Proved } else { Status::Refuted };
    let evidence = Evidence::Deployed(DeployedEvidence {
        model: model_text(&team.model),
        cases: Vec::new(),
        measurements: vec![Measurement {
            name: "limit_ratio".into(),
            value: round(ratio),
            unit: "".into(),
            plan_value: None,
            margin: Some(round(1.0 - ratio)),
            formula: "the largest share of the limits a box input needs over every heading (<= 1: realized)".into(),
        }],
        period: None,
        actuator: (ratio > 1.0).then_some(ActuatorWitness { heading, input: [u.x, u.y], v, omega, ratio }),
    });
    let path = match team.model == plan.robots.model {
        true => "robots.model".to_string(),
        false => format!("teams[{}].model", plan.teams.iter().position(|t| t.name == team.name).unwrap_or(0)),
    };
    let method = Method::new("closed form over the headings and the box's corners; re-checked by recheck");
    Some(Decided::new(ObligationId::barrier(&team.name, BarrierClaim::ActuatorLimits), claim, status, method, evidence, Some(path)))
}
