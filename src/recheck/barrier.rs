//! Re-checks barrier obligations: each SMT script is regenerated from the
//! plan with the claim builders of `smt` and must equal the file, and the z3
//! command-line tool (through [`RecheckIo`]) must answer unsat for proved,
//! sat for refuted; a refuted QP feasibility has the rows of each Farkas
//! certificate re-derived from the recorded positions with the reference's
//! formulas and the combination verified.

// `!(x > y)` is deliberate: NaN never passes a check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::{team, RecheckIo, RecheckOutcome};
use crate::cert::evidence::{
    BarrierCounterexample, BoxSideRecord, Configuration, ConfigurationEntry, Evidence, FarkasEvidence, JointFarkasEvidence, JointRowSource,
    RowSource,
};
use crate::cert::model::{Obligation, Verdict};
use crate::geom::{Segment, Vec2};
use crate::ids::BarrierClaim;
use crate::plan::{Plan, RegionPair, SpeedNorm};

fn vec2(p: &[f64; 2]) -> Vec2 {
    Vec2::new(p[0], p[1])
}

pub(super) fn smt(o: &Obligation, plan: &Plan, team_name: &str, claim: &BarrierClaim, env: &dyn RecheckIo) -> RecheckOutcome {
    let Evidence::Smt(ev) = &o.evidence else { return RecheckOutcome::Failed("no SMT evidence".into()) };
    let file = ev.script.as_str();
    let Some(text) = env.read(file) else { return RecheckOutcome::Failed(format!("{file} is missing")) };
    let t = match team(plan, team_name) {
        Ok(t) => t,
        Err(c) => return c,
    };
    let mut stated = crate::smt::obligations_for_plan_team(plan, t).unwrap_or_default();
    stated.extend(crate::smt::reference_findings_for_team(plan, t));
    let regenerated = stated.into_iter().find(|ob| ob.id == *claim).map(|ob| crate::smt::write_smtlib(&ob));
    if regenerated.as_deref() != Some(text.as_str()) {
        return RecheckOutcome::Failed(format!("{file} is not the proof obligation the plan gives"));
    }
    let answer = match env.z3(&text) {
        Ok(a) => a,
        Err(e) => return RecheckOutcome::Failed(format!("z3 could not be run: {e}")),
    };
    // A map-aware joint-feasibility refutation must be realized in the plan.
    let map_aware = *claim == BarrierClaim::JointFeasibility && plan.dynamic_obstacles.iter().any(|d| d.max_speed > 0.0);
    if o.verdict == Verdict::Refuted && map_aware {
        let Some(realized) = &ev.realized else {
            return RecheckOutcome::Failed("a refuted map-aware joint feasibility without a configuration of the plan".into());
        };
        if answer.trim() != "sat" {
            return RecheckOutcome::Failed(format!("z3 {file} answers {}, the certificate says refuted", answer.trim()));
        }
        match env.read(realized).map(|t| serde_json::from_str::<BarrierCounterexample>(&t)) {
            Some(Ok(doc)) if doc.property == "feasible" && doc.team == team_name && doc.plan == plan.name => {}
            _ => return RecheckOutcome::Failed(format!("{realized} is not a feasibility counterexample of team {team_name}")),
        }
        return match certificates_in(realized, plan, team_name, env, true) {
            RecheckOutcome::Confirmed(c) => RecheckOutcome::Confirmed(format!("z3 {file}: sat; {realized}: {c}")),
            RecheckOutcome::NotRechecked(c) => RecheckOutcome::Failed(format!("{realized}: {c}")),
            failed => failed,
        };
    }
    match (o.verdict, answer.trim()) {
        (Verdict::Proved, "unsat") | (Verdict::Refuted, "sat") => RecheckOutcome::Confirmed(format!("z3 {file}: {}", answer.trim())),
        (Verdict::Inconclusive, _) => RecheckOutcome::NotRechecked("inconclusive".into()),
        (v, a) => RecheckOutcome::Failed(format!("z3 {file} answers {a}, the certificate says {}", v.as_str())),
    }
}

/// A refuted QP feasibility: for the first recorded configurations, each
/// Farkas term's row is recomputed from the positions with the reference's
/// formulas ((7) for robot neighbours, the deployed row of each dynamic
/// obstacle ((9), with `||dp||_1 beta` for a linf bound), the speed
/// box), and the combination must prove that no input in the speed box
/// satisfies the rows: -sum y b - alpha ||sum y a||_1 > 0.
pub(super) fn infeasible_qp(o: &Obligation, plan: &Plan, team_name: &str, env: &dyn RecheckIo) -> RecheckOutcome {
    match o.files.first() {
        Some(file) => certificates_in(file, plan, team_name, env, false),
        None => RecheckOutcome::Failed("a refutation without its configurations".into()),
    }
}

/// The infeasibility certificates of the counterexample file `file`, re-derived and verified.
///
/// With `require_team`, some verified certificate must be about a robot of
/// the team (a configuration holds every team's robots, and the map-aware
/// joint feasibility is a claim about the team's own).
fn certificates_in(file: &str, plan: &Plan, team_name: &str, env: &dyn RecheckIo, require_team: bool) -> RecheckOutcome {
    let (file, doc, geo) = match counterexample_file(file, plan, team_name, env) {
        Ok(x) => x,
        Err(c) => return c,
    };
    let team_robots: Vec<&String> =
        plan.teams.iter().filter(|t| t.name == team_name).flat_map(|t| t.groups.iter().flat_map(|g| &g.robots)).collect();
    let (mut confirmed, mut skipped, mut own_team) = (0, Vec::new(), 0);
    for (k, c) in doc.configurations.iter().enumerate() {
        if c.farkas.is_empty() && c.joint_farkas.is_none() {
            continue;
        }
        if let Err(e) = geo.placement(team_name, &c.configuration) {
            return RecheckOutcome::Failed(format!("{file}, configuration {k}: {e}"));
        }
        // The rows are those of the positions the controller read.
        let read = seen(plan, &c.configuration);
        let own = c.farkas.iter().map(|f| (team_robots.contains(&&f.robot), geo.certificate(team_name, &read, f)));
        let joint = c.joint_farkas.iter().map(|f| (true, geo.joint_certificate(team_name, &read, f)));
        for (mine, outcome) in own.chain(joint) {
            match outcome {
                Err(e) => return RecheckOutcome::Failed(format!("{file}: {e}")),
                Ok(None) => skipped.push(()),
                Ok(Some(())) => {
                    confirmed += 1;
                    own_team += usize::from(mine);
                }
            }
        }
    }
    if require_team && confirmed > 0 && own_team == 0 {
        return RecheckOutcome::Failed(format!("{file}: no certificate is about a robot of team {team_name}"));
    }
    match confirmed {
        0 if skipped.is_empty() => RecheckOutcome::Failed(format!("{file}: no infeasibility certificate to re-check")),
        0 => RecheckOutcome::NotRechecked(format!("{file}: the certificates use rows this re-checker does not re-derive")),
        n => RecheckOutcome::Confirmed(format!("{n} infeasibility certificate(s) re-derived from the positions and verified")),
    }
}

/// A refuted `fallback`: for each recorded configuration whose failure the
/// tool confirmed, every Farkas certificate is re-derived (so the fallback
/// did have to run), the recorded inputs are what the plan's fallback allows
/// (`stop`: zero for every robot whose QP is proved infeasible, the whole
/// team in centralized mode; `least_violation`: inside the speed box), and
/// one period with those inputs, every obstacle moving at full speed in its
/// norm straight at each robot, is replayed here: some `h` (robot pairs,
/// obstacles, walls, the boundary, discs) must end below 0 and equal the
/// recorded margin. A configuration without a certificate (an undecided
/// QP) is not re-checked here.
pub(super) fn fallback_cost(o: &Obligation, plan: &Plan, team_name: &str, env: &dyn RecheckIo) -> RecheckOutcome {
    let (file, doc, geo) = match counterexample(o, plan, team_name, env) {
        Ok(x) => x,
        Err(c) => return c,
    };
    let walls = plan.wall_segments();
    let mut confirmed = 0;
    for (k, c) in doc.configurations.iter().enumerate().filter(|(_, c)| c.recheck.confirmed) {
        match fallback_configuration(plan, team_name, &geo, &walls, c) {
            Ok(true) => confirmed += 1,
            Ok(false) => {}
            Err(e) => return RecheckOutcome::Failed(format!("{file}, configuration {k}: {e}")),
        }
    }
    match confirmed {
        0 => RecheckOutcome::NotRechecked(format!("{file}: no configuration with a certificate this re-checker re-derives")),
        n => RecheckOutcome::Confirmed(format!(
            "{n} configuration(s): infeasibility re-derived, the fallback's inputs replayed for one period to h < 0"
        )),
    }
}

/// One recorded configuration of a refuted `fallback`, as [`fallback_cost`]
/// re-checks it: `Ok(false)` when no certificate is re-derived (nothing to
/// re-check), `Ok(true)` when the fallback's period is replayed to the
/// recorded margin below 0.
fn fallback_configuration(
    plan: &Plan,
    team_name: &str,
    geo: &QpGeometry<'_>,
    walls: &[Segment],
    c: &ConfigurationEntry,
) -> Result<bool, String> {
    let conf = &c.configuration;
    let names: Vec<&str> = conf.obstacles.iter().map(|o| o.name.as_str()).collect();
    if names != plan.dynamic_obstacles.iter().map(|o| o.name.as_str()).collect::<Vec<_>>() {
        return Err("the obstacles are not the plan's, in its order".into());
    }
    // A configuration that already breaks a distance proves nothing about the fallback.
    let start = one_period_clearance(plan, conf, &vec![Vec2::zeros(); conf.robots.len()], walls, 0.0);
    if !(start >= -1e-9) {
        return Err(format!("the configuration starts with h = {start:e} < 0"));
    }
    let proved = proved_infeasible(team_name, geo, &seen(plan, conf), c)?;
    if proved.is_empty() {
        return Ok(false);
    }
    let inputs = fallback_inputs(plan, geo, c, &proved)?;
    let h = if ideal_plan(plan) {
        one_period_clearance(plan, conf, &inputs, walls, plan.controller.dt)
    } else {
        deployed_period_clearance(plan, conf, &inputs, walls, plan.controller.dt)?
    };
    let recorded = c.margin.unwrap_or(f64::NAN);
    if !(h < 0.0) || !((h - recorded).abs() <= 1e-6 * (1.0 + recorded.abs())) {
        return Err(format!("one period under the fallback gives h = {h:e}, the file says {recorded:e}"));
    }
    Ok(true)
}

/// The robots whose QP the configuration's certificates, re-derived from
/// the positions the controller read (`read`), prove infeasible: each
/// certificate's robot, every robot for a joint one.
fn proved_infeasible(team_name: &str, geo: &QpGeometry<'_>, read: &Configuration, c: &ConfigurationEntry) -> Result<Vec<String>, String> {
    let mut proved = Vec::new();
    for f in &c.farkas {
        if geo.certificate(team_name, read, f)?.is_some() {
            proved.push(f.robot.clone());
        }
    }
    if let Some(f) = &c.joint_farkas {
        if geo.joint_certificate(team_name, read, f)?.is_some() {
            proved.extend(c.configuration.robots.iter().map(|r| r.name.clone()));
        }
    }
    Ok(proved)
}

/// The recorded inputs, checked to be what the plan's fallback allows:
/// inside each robot's speed box, and with `stop` zero for every robot
/// `proved` infeasible (the whole team in centralized mode).
fn fallback_inputs(plan: &Plan, geo: &QpGeometry<'_>, c: &ConfigurationEntry, proved: &[String]) -> Result<Vec<Vec2>, String> {
    let conf = &c.configuration;
    if c.inputs.len() != conf.robots.len() {
        return Err(format!("{} inputs for {} robots", c.inputs.len(), conf.robots.len()));
    }
    let inputs: Vec<Vec2> = c.inputs.iter().map(vec2).collect();
    let mut alphas = Vec::with_capacity(conf.robots.len());
    for r in &conf.robots {
        alphas.push(geo.alpha_of(&r.name)? * (1.0 + 1e-9));
    }
    if inputs.iter().zip(&alphas).any(|(u, &alpha)| !(u.x.abs() <= alpha && u.y.abs() <= alpha)) {
        return Err("an input outside the speed box".into());
    }
    if plan.controller.fallback == crate::plan::Fallback::Stop {
        let centralized = plan.controller.mode == crate::plan::ControllerMode::Centralized;
        let falls_back = |name: &str| centralized || proved.iter().any(|p| p == name);
        if conf.robots.iter().zip(&inputs).any(|(r, u)| falls_back(&r.name) && *u != Vec2::zeros()) {
            return Err("a robot falling back to `stop` moves".into());
        }
    }
    Ok(inputs)
}

/// The smallest `h` after a period `dt` with `inputs`: robot pairs, each
/// obstacle moving at full speed in its norm straight at the robot's new
/// position, `walls` (boundary and wall segments) and discs.
fn one_period_clearance(plan: &Plan, conf: &Configuration, inputs: &[Vec2], walls: &[Segment], dt: f64) -> f64 {
    let ds = plan.robots.safety_distance;
    let next: Vec<Vec2> = conf.robots.iter().zip(inputs).map(|(r, u)| vec2(&r.position) + u * dt).collect();
    let floors = Floors { pair: &|_, _| ds, obstacle: &|_| ds, fixed: &|_| ds };
    clearance(plan, conf, &next, walls, dt, &floors)
}

/// The distances a period's end must keep, per robot index: to another
/// robot, to an obstacle, to a wall or disc.
struct Floors<'f> {
    pair: &'f dyn Fn(usize, usize) -> f64,
    obstacle: &'f dyn Fn(usize) -> f64,
    fixed: &'f dyn Fn(usize) -> f64,
}

/// The smallest distance minus its floor with the robots at `next`, every
/// obstacle having moved `dt` at full speed in its norm straight at each.
fn clearance(plan: &Plan, conf: &Configuration, next: &[Vec2], walls: &[Segment], dt: f64, floors: &Floors) -> f64 {
    let mut h = f64::INFINITY;
    for (i, &p) in next.iter().enumerate() {
        for (k, q) in next.iter().enumerate().skip(i + 1) {
            h = h.min((p - q).norm() - (floors.pair)(i, k));
        }
        for (o, ob) in conf.obstacles.iter().zip(&plan.dynamic_obstacles) {
            let w = p - vec2(&o.position);
            let step = ob.max_speed * dt;
            let left = match ob.speed_norm {
                SpeedNorm::L2 => (w.norm() - step).max(0.0),
                SpeedNorm::Linf => Vec2::new(w.x - w.x.clamp(-step, step), w.y - w.y.clamp(-step, step)).norm(),
            };
            h = h.min(left - (floors.obstacle)(i));
        }
        for s in walls {
            h = h.min((p - closest(p, s)).norm() - (floors.fixed)(i));
        }
        for d in &plan.workspace.discs {
            h = h.min((p - d.center).norm() - d.radius - (floors.fixed)(i));
        }
    }
    h
}

/// Whether the plan's robots are ideal: single integrators without an
/// acceleration limit, exact positions, no latency (else its sampled
/// configurations carry what the controller read, docs/certificate-format.md).
fn ideal_plan(plan: &Plan) -> bool {
    plan.robots.position_error == 0.0 && plan.controller.latency == 0.0 && plan.teams.iter().all(|t| t.model.is_ideal())
}

/// The configuration as the controller read it: each robot and obstacle at
/// `position - previous_velocity * latency + estimate_error` (the true
/// positions for an ideal plan).
fn seen(plan: &Plan, conf: &Configuration) -> Configuration {
    let lat = plan.controller.latency;
    let moved = |p: &[f64; 2], e: &Option<[f64; 2]>, v: &Option<[f64; 2]>| {
        let (e, v) = (e.map_or(Vec2::zeros(), |e| vec2(&e)), v.map_or(Vec2::zeros(), |v| vec2(&v)));
        let q = vec2(p) + e - v * lat;
        [q.x, q.y]
    };
    let mut s = conf.clone();
    for r in &mut s.robots {
        r.position = moved(&r.position, &r.estimate_error, &r.previous_velocity);
    }
    for o in &mut s.obstacles {
        o.position = moved(&o.position, &o.estimate_error, &o.previous_velocity);
    }
    s
}

/// As [`one_period_clearance`], for robots as deployed: each robot's point
/// moves on 4096 substeps of its own equations of motion from its recorded
/// heading, and every distance is measured against its floor, where the
/// bodies touch (`r_i + l_i + r_j + l_j` between two robots, `r + l` from a
/// wall or disc, `r + l + r` from an obstacle; `D_s` without bodies, never
/// more than `D_s`). An input that an acceleration limit would cut from the
/// recorded previous velocity is refused (such a failure is never a
/// refutation).
fn deployed_period_clearance(plan: &Plan, conf: &Configuration, inputs: &[Vec2], walls: &[Segment], dt: f64) -> Result<f64, String> {
    let ds = plan.robots.safety_distance;
    let mut next = Vec::with_capacity(inputs.len());
    let mut reaches = Vec::with_capacity(inputs.len());
    for (r, &u) in conf.robots.iter().zip(inputs) {
        let t = plan
            .teams
            .iter()
            .find(|t| t.groups.iter().any(|g| g.robots.contains(&r.name)))
            .ok_or(format!("the plan has no robot {}", r.name))?;
        let m = &t.model;
        let before = r.previous_velocity.map_or(Vec2::zeros(), |v| vec2(&v));
        if m.max_acceleration.is_some_and(|a| (u - before).norm() > a * dt * (1.0 + 1e-9)) {
            return Err(format!("robot {}'s input needs more than its acceleration limit from its previous velocity", r.name));
        }
        if m.unicycle().is_some() && r.heading.is_none() {
            return Err(format!("robot {} is a unicycle without a heading", r.name));
        }
        let path = super::deployed::motion(m, r.heading, u, dt, 4096);
        next.push(vec2(&r.position) + path.last().copied().unwrap_or_else(Vec2::zeros));
        reaches.push((super::deployed::reach(m), m.body_radius));
    }
    let floor = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (Some(a), Some(b)) => (a + b).min(ds),
        _ => ds,
    };
    let floors = Floors {
        pair: &|i, k| floor(reaches[i].0, reaches[k].0),
        obstacle: &|i| floor(reaches[i].0, reaches[i].1),
        fixed: &|i| reaches[i].0.map_or(ds, |r| r.min(ds)),
    };
    let h = clearance(plan, conf, &next, walls, dt, &floors);
    Ok(h)
}

/// The counterexample file of a refuted barrier obligation, parsed, with the
/// geometry its rows are re-derived from.
fn counterexample<'a>(
    o: &Obligation,
    plan: &'a Plan,
    team_name: &str,
    env: &dyn RecheckIo,
) -> Result<(String, BarrierCounterexample, QpGeometry<'a>), RecheckOutcome> {
    let file = o.files.first().cloned().ok_or_else(|| RecheckOutcome::Failed("a refutation without its configurations".into()))?;
    counterexample_file(&file, plan, team_name, env)
}

/// As [`counterexample`], for the file `file`.
fn counterexample_file<'a>(
    file: &str,
    plan: &'a Plan,
    team_name: &str,
    env: &dyn RecheckIo,
) -> Result<(String, BarrierCounterexample, QpGeometry<'a>), RecheckOutcome> {
    team(plan, team_name)?;
    let file = file.to_string();
    let text = env.read(&file).ok_or_else(|| RecheckOutcome::Failed(format!("{file} is missing")))?;
    let doc: BarrierCounterexample =
        serde_json::from_str(&text).map_err(|e| RecheckOutcome::Failed(format!("{file} is not a barrier counterexample: {e}")))?;
    let geo = QpGeometry { ds: plan.robots.safety_distance, gamma: plan.robots.gamma, walls: plan.wall_segments(), plan };
    Ok((file, doc, geo))
}

struct QpGeometry<'a> {
    ds: f64,
    gamma: f64,
    /// Every wall and boundary edge; with the boundary of a robot's frame's
    /// area, the candidates for its closest-point rows.
    walls: Vec<Segment>,
    plan: &'a Plan,
}

impl QpGeometry<'_> {
    /// The groups in the order a team's configurations list them: the
    /// team's own, then every other team's, in plan order.
    fn group_order(&self, team: &str) -> Vec<&crate::plan::Group> {
        let own = self.plan.teams.iter().filter(|t| t.name == team);
        let others = self.plan.teams.iter().filter(|t| t.name != team);
        own.chain(others).flat_map(|t| &t.groups).collect()
    }

    /// Per robot of `conf` (in its order), the region pair of its group's frame.
    fn frames(&self, team: &str, conf: &Configuration) -> Result<Vec<RegionPair>, String> {
        let groups = self.group_order(team);
        if conf.occupancy.len() != groups.len() {
            return Err(format!("{} group occupancies for {} groups", conf.occupancy.len(), groups.len()));
        }
        let region =
            |name: &str| self.plan.workspace.regions.iter().position(|r| r.name == name).ok_or(format!("the plan has no region {name}"));
        conf.robots
            .iter()
            .map(|r| {
                let g = groups.iter().position(|g| g.robots.contains(&r.name)).ok_or(format!("the plan has no robot {}", r.name))?;
                let o = &conf.occupancy[g];
                if o.group != groups[g].name {
                    return Err(format!("occupancy {g} is of group {}, not {}", o.group, groups[g].name));
                }
                Ok(RegionPair::new(region(&o.from)?, region(&o.to)?))
            })
            .collect()
    }

    /// The segments robot `i`'s closest-point rows come from: walls,
    /// boundary edges, and the boundary of its frame's area (the union of
    /// the frame's regions) where the two regions do not share it. Derived
    /// here on its own terms, not with the producers' interval arithmetic:
    /// each edge of the frame's polygons is cut at every vertex of them and
    /// every wall end lying on it, and a piece is kept unless the points just
    /// beside its midpoint, on both sides, are in the area. Pieces lying on a
    /// wall are kept too (the wall gives the same rows).
    fn segments_of(&self, frame: RegionPair) -> Vec<Segment> {
        let mut v = self.walls.clone();
        let regions = &self.plan.workspace.regions;
        let polys: Vec<&crate::geom::Polygon> = if frame.is_parked() {
            vec![&regions[frame.from].polygon]
        } else {
            vec![&regions[frame.from].polygon, &regions[frame.to].polygon]
        };
        let breaks: Vec<Vec2> =
            polys.iter().flat_map(|p| p.points().iter().copied()).chain(self.walls.iter().flat_map(|s| [s.a, s.b])).collect();
        let in_area = |x: Vec2| polys.iter().any(|p| p.contains(x));
        for poly in &polys {
            for e in poly.edges() {
                let d = e.b - e.a;
                let len = d.norm();
                if !(len > 0.0) {
                    continue;
                }
                let mut ts = vec![0.0, 1.0];
                for q in &breaks {
                    let r = q - e.a;
                    let (t, off) = (r.dot(&d) / (len * len), (r.x * d.y - r.y * d.x) / len);
                    if off.abs() <= 1e-9 * (1.0 + len) && t > 0.0 && t < 1.0 {
                        ts.push(t);
                    }
                }
                ts.sort_by(f64::total_cmp);
                ts.dedup();
                let normal = Vec2::new(-d.y, d.x) / len;
                for w in ts.windows(2) {
                    let (a, b) = (e.a + d * w[0], e.a + d * w[1]);
                    let (m, eps) = ((a + b) / 2.0, 1e-6 * (1.0 + len));
                    if !(in_area(m + normal * eps) && in_area(m - normal * eps)) {
                        v.push(Segment::new(a, b));
                    }
                }
            }
        }
        v
    }

    /// A configuration the plan allows: every robot in its frame's regions
    /// and at least `D_s` from its frame's boundary (the virtual walls), every obstacle in its
    /// area, every distance at least `D_s` (robots, obstacles, walls, discs).
    fn placement(&self, team: &str, conf: &Configuration) -> Result<(), String> {
        const TOL: f64 = 1e-8;
        let frames = self.frames(team, conf)?;
        for (r, &RegionPair { from: a, to: b }) in conf.robots.iter().zip(&frames) {
            let p = vec2(&r.position);
            let regions = &self.plan.workspace.regions;
            if !(regions[a].polygon.distance_to_point(p) <= TOL || regions[b].polygon.distance_to_point(p) <= TOL) {
                return Err(format!("robot {} is outside its frame's regions", r.name));
            }
            let edge = self.segments_of(RegionPair::new(a, b)).iter().map(|s| (p - closest(p, s)).norm()).fold(f64::INFINITY, f64::min);
            if !(edge >= self.ds - TOL) {
                return Err(format!("robot {} is closer than D_s to a wall or region edge", r.name));
            }
        }
        if conf.obstacles.len() != self.plan.dynamic_obstacles.len() {
            return Err("the obstacles are not the plan's".into());
        }
        for (o, d) in conf.obstacles.iter().zip(&self.plan.dynamic_obstacles) {
            let q = vec2(&o.position);
            let inside = match &d.regions {
                Some(rs) => rs.iter().any(|&k| self.plan.workspace.regions[k].polygon.distance_to_point(q) <= TOL),
                None => self.plan.workspace.boundary.distance_to_point(q) <= TOL,
            };
            if o.name != d.name || !inside {
                return Err(format!("obstacle {} is not where the plan says it may be", o.name));
            }
        }
        let zeros = vec![Vec2::zeros(); conf.robots.len()];
        let h = one_period_clearance(self.plan, conf, &zeros, &self.walls, 0.0);
        if !(h >= -TOL) {
            return Err(format!("the configuration starts with h = {h:e} < 0"));
        }
        Ok(())
    }

    /// The speed bound of the robot `name`: its team's `max_speed` (a
    /// configuration holds the robots of every team).
    fn alpha_of(&self, name: &str) -> Result<f64, String> {
        self.plan
            .teams
            .iter()
            .find(|t| t.groups.iter().any(|g| g.robots.iter().any(|r| r == name)))
            .map(|t| t.max_speed)
            .ok_or(format!("the plan has no robot {name}"))
    }

    /// The row of a static or moving point q for the robot at p:
    /// -dp^T u <= share b - ||dp||_* beta, with the dual norm of the
    /// obstacle's speed bound (`||dp||_2` for l2, `||dp||_1` for linf).
    fn pair(&self, p: Vec2, q: Vec2, safe: f64, share: f64, beta: f64, norm: SpeedNorm) -> (Vec2, f64) {
        let dp = p - q;
        let n = dp.norm();
        let h = n - safe;
        (-dp, share * self.gamma * h.powi(3) * n - norm.dual_norm(dp) * beta)
    }

    /// The row of one recorded term, recomputed from the positions (the
    /// robot at `p`, speed bound `alpha`): a robot neighbour (7) with its
    /// share `alpha / (alpha + alpha_j)` of b, a dynamic
    /// obstacle, a wall or region edge (matched against the recorded row
    /// `ra . u <= rb`), a disc or a box side. `Ok(None)` for a kind not
    /// re-derived here.
    #[allow(clippy::too_many_arguments)]
    fn own_or_robot_row(
        &self,
        kind: RowSource,
        alpha: f64,
        segments: &[Segment],
        p: Vec2,
        robots: &[(String, Vec2)],
        obstacles: &[Vec2],
        ra: Vec2,
        rb: f64,
    ) -> Result<(Vec2, f64), String> {
        let row = match kind {
            RowSource::Robot(j) => {
                let (name, q) = robots.get(j).ok_or(format!("row {kind} names no robot"))?;
                let share = alpha / (alpha + self.alpha_of(name)?);
                self.pair(p, *q, self.ds, share, 0.0, SpeedNorm::L2)
            }
            RowSource::Obstacle(j) => {
                let (Some(q), Some(ob)) = (obstacles.get(j), self.plan.dynamic_obstacles.get(j)) else {
                    return Err(format!("row {kind} names no obstacle"));
                };
                self.pair(p, *q, self.ds, 1.0, ob.max_speed, ob.speed_norm)
            }
            RowSource::Wall(_) | RowSource::RegionBoundary(_) => {
                // The row of the closest point of some real segment, matching the recorded one.
                let found = segments
                    .iter()
                    .map(|s| self.pair(p, closest(p, s), self.ds, 1.0, 0.0, SpeedNorm::L2))
                    .find(|(a, b)| (a - ra).norm() <= 1e-6 && (b - rb).abs() <= 1e-6 * (1.0 + rb.abs()));
                found.ok_or(format!("row {kind} is not the closest-point row of any wall or region edge"))?
            }
            RowSource::Disc(k) => {
                let d = self.plan.workspace.discs.get(k).ok_or(format!("row {kind} names no disc"))?;
                self.pair(p, d.center, d.radius + self.ds, 1.0, 0.0, SpeedNorm::L2)
            }
            RowSource::SpeedBox(BoxSideRecord::XMax) => (Vec2::new(1.0, 0.0), alpha),
            RowSource::SpeedBox(BoxSideRecord::XMin) => (Vec2::new(-1.0, 0.0), alpha),
            RowSource::SpeedBox(BoxSideRecord::YMax) => (Vec2::new(0.0, 1.0), alpha),
            RowSource::SpeedBox(BoxSideRecord::YMin) => (Vec2::new(0.0, -1.0), alpha),
        };
        Ok(row)
    }

    /// A centralized team's certificate over all rows: each pair row (6)
    /// and each robot's own row recomputed from the positions, then
    /// `-s - sum_i alpha ||g_i||_1 > 0` with `g_i` the combination's
    /// coefficient on robot i and `s` its right-hand side.
    fn joint_certificate(&self, team: &str, conf: &Configuration, f: &JointFarkasEvidence) -> Result<Option<()>, String> {
        let frames = self.frames(team, conf)?;
        let robots: Vec<(String, Vec2)> = conf.robots.iter().map(|r| (r.name.clone(), vec2(&r.position))).collect();
        let obstacles: Vec<Vec2> = conf.obstacles.iter().map(|o| vec2(&o.position)).collect();
        let at =
            |name: &str| robots.iter().position(|(m, _)| m == name).ok_or(format!("a joint certificate names the unknown robot {name}"));
        let alphas = robots.iter().map(|(name, _)| self.alpha_of(name)).collect::<Result<Vec<f64>, String>>()?;
        let mut g = vec![Vec2::zeros(); robots.len()];
        let mut s = 0.0;
        if f.terms.is_empty() {
            return Err("an empty joint certificate".into());
        }
        for term in &f.terms {
            let y = term.y;
            if !(y.is_finite() && y >= 0.0) {
                return Err("a negative or non-finite Farkas multiplier".into());
            }
            let i = at(&term.robot)?;
            let p = robots[i].1;
            match (&term.other, term.row) {
                (Some(other), JointRowSource::Pair) => {
                    let j = at(other)?;
                    let dp = p - robots[j].1;
                    let n = dp.norm();
                    let h = n - self.ds;
                    g[i] -= dp * y;
                    g[j] += dp * y;
                    s += self.gamma * h.powi(3) * n * y;
                }
                (None, JointRowSource::Own(own)) => {
                    if matches!(own, RowSource::Robot(_)) {
                        return Err(format!("row {} of a centralized team is not an own row", term.row));
                    }
                    let segments = self.segments_of(frames[i]);
                    let (a, b) = self.own_or_robot_row(own, alphas[i], &segments, p, &robots, &obstacles, vec2(&term.a), term.b)?;
                    g[i] += a * y;
                    s += b * y;
                }
                _ => return Err(format!("row {} does not match its robots", term.row)),
            }
        }
        let margin = -s - g.iter().zip(&alphas).map(|(gi, alpha)| alpha * (gi.x.abs() + gi.y.abs())).sum::<f64>();
        if !(margin > 1e-9) {
            return Err(format!("the joint Farkas combination does not prove infeasibility (margin {margin:e})"));
        }
        Ok(Some(()))
    }

    /// Ok(Some) when the certificate is re-derived and proves infeasibility,
    /// Ok(None) when it uses a row kind not re-derived here, Err when it is wrong.
    fn certificate(&self, team: &str, conf: &Configuration, f: &FarkasEvidence) -> Result<Option<()>, String> {
        let frames = self.frames(team, conf)?;
        let robots: Vec<(String, Vec2)> = conf.robots.iter().map(|r| (r.name.clone(), vec2(&r.position))).collect();
        let obstacles: Vec<Vec2> = conf.obstacles.iter().map(|o| vec2(&o.position)).collect();
        let me = robots.iter().position(|(m, _)| *m == f.robot).ok_or("a certificate for an unknown robot")?;
        let p = robots[me].1;
        let alpha = self.alpha_of(&f.robot)?;
        let segments = self.segments_of(frames[me]);
        let (mut sa, mut sb) = (Vec2::zeros(), 0.0);
        for term in &f.terms {
            let kind = term.row;
            let y = term.y;
            if y < 0.0 {
                return Err("a negative Farkas multiplier".into());
            }
            let (a, b) = self.own_or_robot_row(kind, alpha, &segments, p, &robots, &obstacles, vec2(&term.a), term.b)?;
            sa += a * y;
            sb += b * y;
        }
        let margin = -sb - alpha * (sa.x.abs() + sa.y.abs());
        if !(margin > 1e-9) {
            return Err(format!("the Farkas combination for {} does not prove infeasibility (margin {margin:e})", robots[me].0));
        }
        Ok(Some(()))
    }
}

fn closest(p: Vec2, s: &Segment) -> Vec2 {
    let d = s.b - s.a;
    let t = if d.norm_squared() > 0.0 { ((p - s.a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
    s.a + d * t
}
