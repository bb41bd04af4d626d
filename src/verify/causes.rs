//! Root causes: the refuted and inconclusive obligations grouped by what
//! made them fail, so that a report states each cause once, in the plan's
//! words, with the element of the plan it comes from and a remedy.
//!
//! The diagnosis reads the plan and the finished obligations; it never
//! changes a verdict. Each cause kind is a rule with two halves: a
//! condition on the plan's numbers (an obstacle faster than a team's
//! robots, a doorway narrower than two lanes) or on an upstream
//! obligation's evidence (a non-adjacent step, a region too small), and the
//! set of downstream obligations such a cause explains. The rules are tried
//! from the most upstream cause to the least, and every failing obligation
//! is claimed by the first rule that explains it, so it is listed under
//! exactly one cause; what no rule explains becomes a cause of its own
//! (`limit-reached`, `evidence-too-weak`, `other`), with the obligation's
//! reason, so that no failure goes unaccounted for. docs/diagnoses.md has a
//! section per kind with the conditions and the remedies' arithmetic.

use std::collections::BTreeSet;

use crate::cert::evidence::{CapacityFit, DeployedEvidence, Evidence, Repair, StallKind, StallTally};
use crate::cert::model::{CauseKind, Obligation, RootCause, StopKind, Verdict};
use crate::geom::Vec2;
use crate::ids::{BarrierClaim, GeometryClaim, ObligationId, Property, SimulationCheck};
use crate::plan::{DynamicObstacle, Plan, Team};
use crate::workspace::adjacency::{self, Link};
use crate::workspace::Obstacles;

/// The flags every limit's message names (`limits::Limit`'s `Display`).
const LIMIT_FLAGS: [&str; 3] = ["(--timeout)", "(--max-states)", "(--max-memory)"];

/// The docs page every cause links into.
const DOCS: &str = "docs/diagnoses.md";

/// Two robots pass side by side through an opening whose best point keeps
/// this many `D_s` from its jambs: `D_s` from each jamb and `D_s` between them.
const TWO_LANES: f64 = 1.5;

/// The causes of the failing obligations, most upstream first.
pub fn diagnose(plan: &Plan, obligations: &[Obligation]) -> Vec<RootCause> {
    let mut d =
        Diagnosis { plan, failing: obligations.iter().filter(|o| failing(o)).collect(), claimed: BTreeSet::new(), causes: Vec::new() };
    d.internal_contradictions();
    // A search stopped by a limit established no failure: the limit is its cause.
    d.limits_reached();
    d.non_adjacent_steps();
    d.periods_too_long();
    d.robots_as_deployed();
    d.regions_too_small();
    d.goals_too_close();
    d.one_lane_doorways();
    d.walls_before_goals();
    d.roadmap_gaps();
    d.obstacles();
    d.estimates_infeasible();
    d.formulas();
    d.barrier_deadlocks();
    d.stalls();
    d.the_rest();
    // The rules run in the catalogue's order, so the causes come in it (most
    // upstream first); within a kind, in the order the rules found them.
    d.causes.sort_by_key(|c| c.kind.index());
    d.causes
}

fn failing(o: &Obligation) -> bool {
    matches!(o.verdict, Verdict::Refuted | Verdict::Inconclusive)
}

struct Diagnosis<'a> {
    plan: &'a Plan,
    failing: Vec<&'a Obligation>,
    claimed: BTreeSet<ObligationId>,
    causes: Vec<RootCause>,
}

/// A dynamic obstacle and the teams whose regions it is in or near.
struct Meeting<'a> {
    /// The obstacle's index in `dynamic_obstacles`.
    index: usize,
    obstacle: &'a DynamicObstacle,
    /// The teams it meets, in the plan's order.
    teams: Vec<&'a Team>,
    /// The regions of those teams it meets, joined by commas.
    shared: String,
    /// Where the obstacle may be, in words (`anywhere` or its regions).
    area: String,
}

impl<'a> Diagnosis<'a> {
    /// Records a cause that explains the unclaimed failing obligations
    /// `explains` accepts; nothing when it explains none.
    fn add(&mut self, kind: CauseKind, summary: String, remedy: String, plan_path: String, explains: &dyn Fn(&ObligationId) -> bool) {
        let ids: Vec<ObligationId> =
            self.failing.iter().map(|o| &o.id).filter(|id| !self.claimed.contains(*id) && explains(id)).cloned().collect();
        if ids.is_empty() {
            return;
        }
        self.claimed.extend(ids.iter().cloned());
        self.causes.push(RootCause {
            kind,
            summary,
            remedy,
            plan_path,
            docs: format!("{DOCS}#{kind}"),
            explains: ids,
            checked_remedies: Vec::new(),
        });
    }

    fn failing_with(&self, pred: &dyn Fn(&ObligationId) -> bool) -> Vec<&'a Obligation> {
        self.failing.iter().copied().filter(|o| !self.claimed.contains(&o.id) && pred(&o.id)).collect()
    }

    fn team(&self, name: &str) -> Option<(usize, &'a Team)> {
        self.plan.teams.iter().enumerate().find(|(_, t)| t.name == name)
    }

    fn internal_contradictions(&mut self) {
        for o in self.failing_with(&|id| matches!(id, ObligationId::Consistency { .. })) {
            let Some(team) = o.id.team().map(str::to_string) else { continue };
            let path = self.team(&team).map_or_else(|| "teams".to_string(), |(k, _)| format!("teams[{k}]"));
            let id = o.id.clone();
            self.add(
                CauseKind::InternalContradiction,
                format!(
                    "For team {team} the barrier proofs and the closed-loop runs of this tool contradict each other, so neither can be trusted."
                ),
                "None in the plan: this is a defect of swarmcheck; please report the plan with the certificate.".into(),
                path,
                &|x| *x == id,
            );
        }
    }

    /// A group's run steps between regions with no passage: the adjacency
    /// obligation, and everything of the team that the impossible step sets off.
    fn non_adjacent_steps(&mut self) {
        let ds = self.plan.robots.safety_distance;
        for o in self.failing_with(&|id| matches!(id, ObligationId::Geometry(GeometryClaim::Adjacency { .. }))) {
            let (ObligationId::Geometry(GeometryClaim::Adjacency { team, group }), Evidence::Adjacency(e)) = (&o.id, &o.evidence) else {
                continue;
            };
            let mut pairs: Vec<(String, String)> = Vec::new();
            for s in &e.non_adjacent_steps {
                let key = if s.from <= s.to { (s.from.clone(), s.to.clone()) } else { (s.to.clone(), s.from.clone()) };
                if !pairs.contains(&key) {
                    pairs.push(key);
                }
            }
            let steps: Vec<String> = pairs.iter().map(|(a, b)| format!("{a} and {b}")).collect();
            let remedies: Vec<String> = pairs.iter().map(|(a, b)| self.step_remedy(a, b, ds)).collect();
            let own = o.id.clone();
            let team = team.clone();
            self.add(
                CauseKind::NonAdjacentStep,
                format!(
                    "Group {group} of team {team} steps directly between {}, which share no passage a robot fits through \
                     (at least safety_distance = {} m from every wall on both sides), so its robots cannot make that move.",
                    steps.join(", between "),
                    num(ds)
                ),
                remedies.join(" "),
                plan_path_of(o),
                &|id| *id == own || (id.team() == Some(team.as_str()) && downstream_of_motion(id)),
            );
        }
    }

    /// How to join two regions: through a region adjacent to both, or by a doorway.
    fn step_remedy(&self, a: &str, b: &str, ds: f64) -> String {
        let regions = &self.plan.workspace.regions;
        let index = |n: &str| regions.iter().position(|r| r.name == n);
        let links = adjacency::derive(self.plan, &Obstacles::of(self.plan));
        let passable = |i: usize, j: usize| {
            let key = (i.min(j), i.max(j));
            links.iter().any(|(k, l)| *k == key && matches!(l, Link::Passable { .. }))
        };
        let via = match (index(a), index(b)) {
            (Some(i), Some(j)) => (0..regions.len()).find(|&k| k != i && k != j && passable(i, k) && passable(k, j)),
            _ => None,
        };
        match via {
            Some(k) => {
                format!("Go from {a} to {b} through {} (write `{a} {} {b}` in the run), ", regions[k].name, regions[k].name)
                    + &format!("or open a doorway at least 2 safety_distance = {} m wide between them.", num(2.0 * ds))
            }
            None => format!(
                "Open a doorway at least 2 safety_distance = {} m wide where {a} and {b} meet (or make them meet), \
                 or insert a region adjacent to both in the run.",
                num(2.0 * ds)
            ),
        }
    }

    /// The claims about the robots as deployed: bodies, wheels, and the
    /// as-deployed `step-safe` with the tolerances its evidence states.
    fn robots_as_deployed(&mut self) {
        self.bodies_too_large();
        self.wheels_too_slow();
        self.beyond_tolerance();
    }

    /// `body-clearance` refuted: the bodies reach past the look-ahead points
    /// by the evidence's smallest slack.
    fn bodies_too_large(&mut self) {
        for o in self.failing_with(&|id| is_barrier(id, &BarrierClaim::BodyClearance)) {
            let (Some(team), Evidence::Deployed(e)) = (o.id.team().map(str::to_string), &o.evidence) else { continue };
            let slack = e.measurements.iter().map(|m| m.value).fold(f64::INFINITY, f64::min);
            let ds = self.plan.robots.safety_distance;
            let id = o.id.clone();
            self.add(
                CauseKind::BodyTooLarge,
                format!(
                    "Team {team}'s robots reach {} m further than D_s = {} m allows: look-ahead points D_s apart can leave the bodies touching.",
                    num(-slack),
                    num(ds)
                ),
                format!(
                    "Raise `robots.safety_distance` from {} m to at least {} m, or shorten `projection_distance`.",
                    num(ds),
                    num_up(ds - slack)
                ),
                "robots.safety_distance".into(),
                &|x| *x == id,
            );
        }
    }

    /// `actuator-limits` refuted: the team's speed box asks more of the
    /// wheels than they give, with the collisions that saturation explains.
    fn wheels_too_slow(&mut self) {
        for o in self.failing_with(&|id| is_barrier(id, &BarrierClaim::ActuatorLimits)) {
            let (Some(team), Evidence::Deployed(e)) = (o.id.team().map(str::to_string), &o.evidence) else { continue };
            let Some(ratio) = e.measurements.iter().find(|m| m.name == "limit_ratio").map(|m| m.value) else { continue };
            let Some((k, t)) = self.team(&team) else { continue };
            let path =
                if t.max_speed == self.plan.robots.max_speed { "robots.max_speed".to_string() } else { format!("teams[{k}].max_speed") };
            let heading = e.actuator.as_ref().map_or(String::new(), |a| format!(" (at heading {} rad)", num(a.heading)));
            let t2 = team.clone();
            self.add(
                CauseKind::WheelsTooSlow,
                format!(
                    "Team {team}'s speed box needs {} times what its wheels give at some headings{heading}: there the wheels saturate and the \
                     barrier's input is not the one applied.",
                    num(ratio)
                ),
                format!(
                    "Lower the team's `max_speed` from {} m/s to at most {} m/s, or give the wheels {} times their speed.",
                    num(t.max_speed),
                    num_down(t.max_speed / ratio),
                    num_up(ratio)
                ),
                path,
                &|x| {
                    x.team() == Some(t2.as_str())
                        && (is_barrier(x, &BarrierClaim::ActuatorLimits)
                            || matches!(x, ObligationId::Simulation { check: SimulationCheck::CollisionFree | SimulationCheck::WallClearance, .. }))
                },
            );
        }
    }

    /// The as-deployed `step-safe` refuted: the estimate errors and latency
    /// exceed what the bodies tolerate.
    fn beyond_tolerance(&mut self) {
        for o in self.failing_with(&|id| is_barrier(id, &BarrierClaim::StepSafe)) {
            let (Some(team), Evidence::Deployed(e)) = (o.id.team().map(str::to_string), &o.evidence) else { continue };
            let (r, c) = (&self.plan.robots, &self.plan.controller);
            let remedy = self.tolerance_remedy(e);
            let t2 = team.clone();
            self.add(
                CauseKind::BeyondTolerance,
                format!(
                    "For team {team} the robots as deployed ({}; position error {} m, latency {} s) can come closer than their bodies allow.",
                    e.model,
                    num(r.position_error),
                    num(c.latency)
                ),
                remedy,
                "robots".into(),
                &|x| {
                    // The feasibility bound as deployed is claimed down to the dips
                    // step-safe proves; without them, down to the floor.
                    x.team() == Some(t2.as_str())
                        && (is_barrier(x, &BarrierClaim::StepSafe)
                            || is_barrier(x, &BarrierClaim::FeasibilityBound)
                            || matches!(x, ObligationId::Simulation { check: SimulationCheck::CollisionFree | SimulationCheck::WallClearance, .. }))
                },
            );
        }
    }

    /// The plan numbers that, each alone, bring the robots back within the
    /// tolerances the as-deployed `step-safe` evidence states.
    fn tolerance_remedy(&self, e: &DeployedEvidence) -> String {
        let m = |name: &str| e.measurements.iter().find(|m| m.name == name);
        let (r, c) = (&self.plan.robots, &self.plan.controller);
        let mut remedy = Vec::new();
        if let Some(t) = m("position_error_max").filter(|t| t.value < r.position_error) {
            remedy.push(format!("lower `robots.position_error` from {} m to at most {} m", num(r.position_error), num_down(t.value)));
        }
        if let Some(t) = m("latency_max").filter(|t| t.value < c.latency) {
            remedy.push(format!("lower `controller.latency` from {} s to at most {} s", num(c.latency), num_down(t.value)));
        }
        if let Some(t) = m("safety_distance_min").filter(|t| t.value > r.safety_distance) {
            remedy.push(format!("raise `robots.safety_distance` from {} m to at least {} m", num(r.safety_distance), num_up(t.value)));
        }
        if let Some(t) = m("dt_max").filter(|t| t.value < c.dt) {
            remedy.push(format!("lower `controller.dt` from {} s to at most {} s", num(c.dt), num_down(t.value)));
        }
        if let Some(t) = m("sensing_radius_min") {
            if c.sensing_radius.is_some_and(|have| have < t.value) {
                remedy.push(format!("raise `controller.sensing_radius` to at least {} m", num_up(t.value)));
            }
        }
        if remedy.is_empty() {
            "No single number of the plan restores it (each tolerance is computed with the others as they are): state a \
             `body_radius` if the robots have one, or lower the errors and the speed together; the evidence lists each row \
             case's floor and dip."
                .to_string()
        } else {
            capitalize(&remedy.join(", or ")) + " (each with the other numbers as they are)."
        }
    }

    /// With estimate errors or a latency, QPs without a solution are a fact
    /// of the deployment, not of the plan's geometry: what the sampling and
    /// the closed loop meet is stated as such, and the `stop` fallback is
    /// the claim that covers it.
    fn estimates_infeasible(&mut self) {
        let (r, c) = (&self.plan.robots, &self.plan.controller);
        if !(r.position_error > 0.0 || c.latency > 0.0) {
            return;
        }
        let remedy = match c.fallback {
            crate::plan::Fallback::Stop => {
                "No number restores every QP: estimates off in opposite directions can make any rows inconsistent. The plan's `stop` \
                 fallback is part of the as-deployed `step-safe` claim (a stopped robot closes nothing), so read that verdict for safety; \
                 smaller errors make these periods rarer."
            }
            crate::plan::Fallback::LeastViolation => {
                "Set `controller.fallback` to `stop`: a stopped robot closes nothing, and the as-deployed `step-safe` claim then covers \
                 these periods; a least-violation input obeys no row."
            }
        };
        // The feasibility bound as deployed: at an estimated depth below D_s
        // a row demands gamma depth^3 more separation speed than at contact.
        for o in self.failing_with(&|id| matches!(id, ObligationId::Barrier { claim: BarrierClaim::FeasibilityBound, .. })) {
            let Some((_, t)) = o.id.team().and_then(|n| self.team(n)) else { continue };
            let Some(depths) = crate::smt::obligations::deployed_depths(self.plan, t, &self.plan.dynamic_obstacles) else { continue };
            let betas = std::iter::once(0.0).chain(self.plan.dynamic_obstacles.iter().map(|o| o.max_speed));
            let room = betas.zip(&depths).filter(|(_, &x)| x > 0.0).map(|(b, &x)| (t.max_speed - b) / x.powi(3)).reduce(f64::min);
            let (Some(g), name) = (room.filter(|g| *g > 0.0), t.name.clone()) else { continue };
            let deepest = depths.iter().copied().fold(0.0, f64::max);
            self.add(
                CauseKind::EstimatesInfeasible,
                format!(
                    "Team {name}'s controllers may read a distance up to {} m below D_s (estimate error and dip): there a row demands \
                     separation faster than the speed box allows.",
                    num(deepest)
                ),
                format!(
                    "Lower `robots.gamma` from {} to at most {}, or lower `robots.position_error` and `controller.latency`.",
                    num(self.plan.robots.gamma),
                    num_down(g)
                ),
                "robots.gamma".into(),
                &|x| x.team() == Some(name.as_str()) && matches!(x, ObligationId::Barrier { claim: BarrierClaim::FeasibilityBound, .. }),
            );
        }
        self.add(
            CauseKind::EstimatesInfeasible,
            format!(
                "Every controller reads positions off by up to {} m and {} s old: a robot seen too close on two sides has no QP solution.",
                num(r.position_error),
                num(c.latency)
            ),
            remedy.to_string(),
            if r.position_error > 0.0 { "robots.position_error".into() } else { "controller.latency".into() },
            &|x| {
                matches!(
                    x,
                    ObligationId::Barrier {
                        claim: BarrierClaim::Sampled(Property::Feasible) | BarrierClaim::WorstCase(Property::Feasible),
                        ..
                    } | ObligationId::Simulation { check: SimulationCheck::QpFeasible, .. }
                )
            },
        );
    }

    /// `step-safe` refuted: one control period can carry a robot through a barrier.
    fn periods_too_long(&mut self) {
        for o in self.failing_with(&|id| matches!(id, ObligationId::Barrier { claim: BarrierClaim::StepSafe, .. })) {
            let (Some(team), Evidence::Smt(e)) = (o.id.team().map(str::to_string), &o.evidence) else { continue };
            let limit = |name: &str| e.limits.iter().find(|m| m.name == name).map(|m| m.value);
            let c = &self.plan.controller;
            let mut remedy = Vec::new();
            if let Some(dt) = limit("dt_max") {
                remedy.push(format!("lower `controller.dt` from {} s to at most {} s", num(c.dt), num_down(dt)));
            }
            if let Some(g) = limit("gamma_max") {
                remedy.push(format!("or `robots.gamma` from {} to at most {}", num(self.plan.robots.gamma), num_down(g)));
            }
            if let (Some(r), Some(have)) = (limit("sensing_radius_min"), c.sensing_radius) {
                if have < r {
                    remedy.push(format!("and raise `controller.sensing_radius` from {} m to at least {} m", num(have), num_up(r)));
                }
            }
            if remedy.is_empty() {
                remedy.push("see the counterexample of step-safe for the period that breaks a barrier".into());
            }
            let t = team.clone();
            self.add(
                CauseKind::PeriodTooLong,
                format!(
                    "For team {team} one control period of dt = {} s at the speeds the rows allow can carry a robot through \
                     a barrier before the next input is computed.",
                    num(c.dt)
                ),
                capitalize(&remedy.join(" ")) + ".",
                "controller.dt".into(),
                &|id| {
                    id.team() == Some(t.as_str())
                        && matches!(
                            id,
                            ObligationId::Barrier { claim: BarrierClaim::StepSafe, .. }
                                | ObligationId::Barrier { claim: BarrierClaim::Sampled(Property::StepSafe), .. }
                                | ObligationId::Barrier { claim: BarrierClaim::WorstCase(Property::StepSafe), .. }
                                | ObligationId::Simulation { check: SimulationCheck::CollisionFree | SimulationCheck::WallClearance, .. }
                        )
                },
            );
        }
    }

    /// Dynamic obstacles in a team's regions: faster than the robots, or
    /// able to corner one at a wall where no input satisfies both rows.
    fn obstacles(&mut self) {
        let plan = self.plan;
        for (k, o) in plan.dynamic_obstacles.iter().enumerate() {
            let Some(meeting) = self.meeting(k, o) else { continue };
            let faster: Vec<&Team> = meeting
                .teams
                .iter()
                .copied()
                .filter(|t| o.max_speed > t.max_speed && self.refuted_unclaimed(t, BarrierClaim::FeasibilityBound))
                .collect();
            let corners = plan.teams.iter().any(|t| {
                self.refuted_unclaimed(t, BarrierClaim::JointFeasibility)
                    || self.refuted_unclaimed(t, BarrierClaim::Sampled(Property::Feasible))
            });
            if !faster.is_empty() {
                self.obstacle_faster(&meeting, &faster);
            }
            if corners {
                self.obstacle_corners(&meeting);
            }
        }
    }

    /// The teams obstacle `k` meets and where; `None`: it meets none.
    fn meeting(&self, k: usize, o: &'a DynamicObstacle) -> Option<Meeting<'a>> {
        let plan = self.plan;
        // Every team's sampled configurations hold every team's robots, so
        // an obstacle that meets one team's robots can fail any team's QPs.
        let meets: Vec<(&Team, Vec<String>)> =
            plan.teams.iter().filter_map(|t| self.shared_regions(t, o.regions.as_deref()).map(|r| (t, r))).collect();
        if meets.is_empty() {
            return None;
        }
        let area = match &o.regions {
            None => "anywhere".to_string(),
            Some(rs) => rs.iter().map(|&r| plan.workspace.regions[r].name.as_str()).collect::<Vec<_>>().join(", "),
        };
        let shared: BTreeSet<&String> = meets.iter().flat_map(|(_, r)| r).collect();
        let shared = shared.into_iter().cloned().collect::<Vec<_>>().join(", ");
        Some(Meeting { index: k, obstacle: o, teams: meets.iter().map(|(t, _)| *t).collect(), shared, area })
    }

    /// Whether an unclaimed barrier obligation `claim` of team `t` is refuted.
    fn refuted_unclaimed(&self, t: &Team, claim: BarrierClaim) -> bool {
        self.failing.iter().any(|f| {
            f.verdict == Verdict::Refuted
                && !self.claimed.contains(&f.id)
                && matches!(&f.id, ObligationId::Barrier { team, claim: c } if *team == t.name && *c == claim)
        })
    }

    /// The obstacle is faster than the robots of the `faster` teams, whose
    /// feasibility bound it refutes.
    fn obstacle_faster(&mut self, m: &Meeting, faster: &[&Team]) {
        let (k, o, shared, area) = (m.index, m.obstacle, &m.shared, &m.area);
        let slowest = faster.iter().map(|t| t.max_speed).fold(f64::INFINITY, f64::min);
        let teams: Vec<String> = faster.iter().map(|t| format!("{} ({} m/s)", t.name, num(t.max_speed))).collect();
        self.add(
            CauseKind::ObstacleFaster,
            format!(
                "Dynamic obstacle '{}' moves at up to {} m/s, faster than the robots of team{} {}, in or next to regions they use ({shared}): \
                 when it comes straight at a robot, no input in the robot's speed box gets out of its way.",
                o.name,
                num(o.max_speed),
                plural(teams.len()),
                teams.join(" and "),
            ),
            format!(
                "Lower `dynamic_obstacles[{k}].max_speed` ('{}') from {} to at most {} m/s, the speed of the slowest of these teams, \
                 or keep '{}' out of the regions the teams use (its `regions`: now {area}); \
                 at a speed at most the robots' it may still corner a robot at a wall (`obstacle-corners`).",
                o.name,
                num(o.max_speed),
                num(slowest),
                o.name
            ),
            format!("dynamic_obstacles[{k}].max_speed"),
            &explained_by_obstacle,
        );
    }

    /// The obstacle can corner the met teams' robots at walls, where no
    /// input keeps a robot off both; it also explains their stalls.
    fn obstacle_corners(&mut self, m: &Meeting) {
        let (k, o, shared, area) = (m.index, m.obstacle, &m.shared, &m.area);
        let met: Vec<&str> = m.teams.iter().map(|t| t.name.as_str()).collect();
        self.add(
            CauseKind::ObstacleCorners,
            format!(
                "Dynamic obstacle '{}' may come within safety_distance of robots of team{} {} in {shared}, where they travel next to walls and region edges: \
                 coming at a robot from the open side it leaves no input that keeps the robot both off the wall and out of its way, \
                 and as it never yields it can hold robots up.",
                o.name,
                plural(met.len()),
                met.join(" and ")
            ),
            format!(
                "Keep '{}' out of the regions the teams use and more than safety_distance = {} m from them \
                 (set `dynamic_obstacles[{k}].regions` to regions they do not enter, with a region between; now {area}), \
                 or route the robots through regions it does not come near.",
                o.name,
                num(self.plan.robots.safety_distance)
            ),
            format!("dynamic_obstacles[{k}].regions"),
            &|id| explained_by_obstacle(id) || (stalled(id) && id.team().is_some_and(|t| met.contains(&t))),
        );
    }

    /// The regions of a team's controllers an obstacle may be in or come
    /// within `safety_distance` of (a robot at such a region's edge is in its
    /// reach); `None`: none.
    fn shared_regions(&self, t: &Team, obstacle: Option<&[usize]>) -> Option<Vec<String>> {
        let regions = &self.plan.workspace.regions;
        let ds = self.plan.robots.safety_distance;
        let near = |r: usize, q: usize| {
            r == q || regions[r].polygon.edges().any(|a| regions[q].polygon.edges().any(|b| a.distance_to_segment(&b) <= ds))
        };
        let used: BTreeSet<usize> = t.groups.iter().flat_map(|g| g.lts.states.iter().map(|s| s.region)).collect();
        let shared: Vec<String> =
            used.into_iter().filter(|&r| obstacle.is_none_or(|o| o.iter().any(|&q| near(r, q)))).map(|r| regions[r].name.clone()).collect();
        (!shared.is_empty()).then_some(shared)
    }

    fn regions_too_small(&mut self) {
        for o in self.failing_with(&|id| matches!(id, ObligationId::Geometry(GeometryClaim::Capacity { .. }))) {
            let (ObligationId::Geometry(GeometryClaim::Capacity { team, region }), Evidence::Capacity(e)) = (&o.id, &o.evidence) else {
                continue;
            };
            let (fit, remedy) = match &e.fit {
                CapacityFit::TooSmall { packing_bound, settled_demand } => (
                    format!("at most {packing_bound} robots fit in it at safety_distance, and {settled_demand} can settle there at once"),
                    format!(
                        "Let at most {packing_bound} robots settle in {region} at once (fewer robots in groups {}, or a barrier that keeps them apart in time), \
                         or enlarge {region}.",
                        e.groups.join(", ")
                    ),
                ),
                CapacityFit::Unknown { placed, packing_bound } => (
                    format!("the placement search put only {placed} of its {} robots, and the packing bound allows {packing_bound}", e.demand),
                    format!("Enlarge {region}, or let fewer than {} robots settle there at once.", e.demand),
                ),
                CapacityFit::Placement { .. } => continue,
            };
            let (team, own) = (team.clone(), o.id.clone());
            let path = self.region_path(region);
            self.add(
                CauseKind::RegionTooSmall,
                format!("Region {region} cannot hold the robots of team {team} that must be in it together: {fit}."),
                remedy,
                path,
                &|id| *id == own || (id.team() == Some(team.as_str()) && downstream_of_motion(id)),
            );
        }
    }

    fn goals_too_close(&mut self) {
        for o in self.failing_with(&|id| matches!(id, ObligationId::Geometry(GeometryClaim::GoalClearance { .. }))) {
            let (ObligationId::Geometry(GeometryClaim::GoalClearance { region }), Evidence::GoalClearance(e)) = (&o.id, &o.evidence) else {
                continue;
            };
            let Some(r) = self.plan.workspace.regions.iter().position(|x| x.name == *region) else { continue };
            let teams: Vec<String> = self
                .plan
                .teams
                .iter()
                .filter(|t| t.groups.iter().any(|g| g.lts.states.iter().any(|s| s.region == r)))
                .map(|t| t.name.clone())
                .collect();
            let own = o.id.clone();
            self.add(
                CauseKind::GoalTooClose,
                format!(
                    "The goal of region {region} at ({}, {}) is {} m from the nearest wall and {} m from the region's edge; \
                     a robot parked there needs {} m.",
                    num(e.goal[0]),
                    num(e.goal[1]),
                    num(e.wall_distance),
                    num(e.edge_distance),
                    num(e.required)
                ),
                format!(
                    "Declare a `goal` for {region} at least {} m from its walls and edges (`{}`), or move the walls.",
                    num(e.required),
                    crate::plan::jsonpos::join_key(&self.region_path(region), "goal")
                ),
                self.region_path(region),
                &|id| *id == own || (id.team().is_some_and(|t| teams.iter().any(|x| x == t)) && downstream_of_motion(id)),
            );
        }
    }

    fn region_path(&self, region: &str) -> String {
        crate::plan::jsonpos::join_key("workspace.regions", region)
    }

    /// Doorways where two robots cannot pass side by side, crossed both ways
    /// by different groups: the head-on meetings the closed loop shows as stalls.
    fn one_lane_doorways(&mut self) {
        let plan = self.plan;
        let ds = plan.robots.safety_distance;
        let obstacles = Obstacles::of(plan);
        for ((i, j), link) in adjacency::derive(plan, &obstacles) {
            let Link::Passable { opening, clearance, .. } = link else { continue };
            if clearance >= TWO_LANES * ds {
                continue;
            }
            let crossing = |from: usize, to: usize| -> Vec<(String, String)> {
                let mut out = Vec::new();
                for t in &plan.teams {
                    for g in &t.groups {
                        let states = &g.lts.states;
                        let steps = g.lts.succ.iter().enumerate().flat_map(|(a, next)| next.iter().map(move |&b| (a, b)));
                        if steps.into_iter().any(|(a, b)| states[a].region == from && states[b].region == to) {
                            out.push((t.name.clone(), g.name.clone()));
                        }
                    }
                }
                out
            };
            let (ij, ji) = (crossing(i, j), crossing(j, i));
            let opposed = ij.iter().any(|a| ji.iter().any(|b| a != b));
            if !opposed {
                continue;
            }
            let teams: BTreeSet<String> = ij.iter().chain(&ji).map(|(t, _)| t.clone()).collect();
            let groups: BTreeSet<String> = ij.iter().chain(&ji).map(|(t, g)| format!("{g} ({t})")).collect();
            let (a, b) = (&plan.workspace.regions[i].name, &plan.workspace.regions[j].name);
            let mid = (opening.a + opening.b) * 0.5;
            self.add(
                CauseKind::OneLaneDoorway,
                format!(
                    "The doorway between {a} and {b} near ({}, {}) is {} m wide: at safety_distance = {} m it leaves one lane, \
                     and groups {} cross it in opposite directions, so their robots meet head-on and stop each other.",
                    num(mid.x),
                    num(mid.y),
                    num(2.0 * clearance),
                    num(ds),
                    groups.into_iter().collect::<Vec<_>>().join(", ")
                ),
                format!(
                    "Widen the doorway to at least 3 safety_distance = {} m (a safety distance from each jamb and between two robots), \
                     or add a barrier so that the groups cross it one direction at a time.",
                    num_up(2.0 * TWO_LANES * ds)
                ),
                nearest_wall(plan, mid),
                &|id| id.team().is_some_and(|t| teams.contains(t)) && stalled(id),
            );
        }
    }

    /// `deadlock-precondition` refuted: robots stopped by a wall on their
    /// straight way to the goal, with no roadmap route (section 3.4).
    fn walls_before_goals(&mut self) {
        for o in self.failing_with(&|id| matches!(id, ObligationId::Barrier { claim: BarrierClaim::DeadlockPrecondition, .. })) {
            let (Some(team), Evidence::DeadlockPrecondition(e)) = (o.id.team().map(str::to_string), &o.evidence) else { continue };
            if o.verdict != Verdict::Refuted {
                continue;
            }
            let remedy = if e.roadmap {
                "Extend the `roadmap` so that it leads around the wall from where the robots stop (the counterexample lists \
                 those configurations): `geometry/roadmap` and `roadmap-coverage` check what you add."
            } else {
                "Add a `roadmap`: nodes from the doorway around the wall's ends to the region's goal, joined by edges that keep \
                 safety_distance from the walls (docs/tutorial.md, step 9); `geometry/roadmap` and `roadmap-coverage` check it."
            };
            let own = o.id.clone();
            self.add(
                CauseKind::WallBeforeGoal,
                format!(
                    "Robots of team {team} can be stopped by a wall on their straight way to their goal, with {}: {} of {} sampled \
                     configurations, and {} of the structured wall-before-goal ones (section 3.4).",
                    if e.roadmap { "no roadmap route around it" } else { "no roadmap to go around it" },
                    e.stopped_behind_wall_unmitigated,
                    e.bound.trials,
                    e.structured_unmitigated
                ),
                remedy.into(),
                if e.roadmap { "roadmap".into() } else { "workspace.walls".into() },
                &|id| *id == own || (id.team() == Some(team.as_str()) && stalled(id)),
            );
        }
    }

    /// `roadmap-coverage` refuted: starts the roadmap gives no route from.
    fn roadmap_gaps(&mut self) {
        for o in self.failing_with(&|id| matches!(id, ObligationId::Barrier { claim: BarrierClaim::RoadmapCoverage, .. })) {
            let (Some(team), Evidence::RoadmapCoverage(e)) = (o.id.team().map(str::to_string), &o.evidence) else { continue };
            if o.verdict != Verdict::Refuted {
                continue;
            }
            let mut what = vec![format!("{} of {} sampled starts have no route", e.bound.failures, e.bound.trials)];
            if !e.clearance_faults.is_empty() {
                what.push(format!("{} node(s) or edge(s) closer than safety_distance to a wall", e.clearance_faults.len()));
            }
            if !e.moves_whose_goal_sees_no_node.is_empty() {
                what.push(format!("{} move(s) whose goal sees no node", e.moves_whose_goal_sees_no_node.len()));
            }
            let own = o.id.clone();
            self.add(
                CauseKind::RoadmapGap,
                format!("The roadmap does not serve team {team}: {} (routes must stay inside the move's two regions).", what.join("; ")),
                "Add nodes and edges that reach the starts the counterexample lists (the other side of a wall, a corner the \
                 edges miss), each safety_distance from the walls."
                    .into(),
                "roadmap".into(),
                &|id| *id == own || (id.team() == Some(team.as_str()) && stalled(id)),
            );
        }
    }

    fn formulas(&mut self) {
        for o in self.failing_with(&|id| matches!(id, ObligationId::Formula { .. } | ObligationId::PlanSpec { .. })) {
            if o.verdict != Verdict::Refuted {
                continue;
            }
            let Evidence::Lasso(l) = &o.evidence else { continue };
            let remedy = match &l.repair {
                Some(r @ Repair::Found { .. }) => crate::cert::report::repair_sentence(r),
                Some(Repair::NotFound { reason, .. }) => format!(
                    "No automatic repair: {reason}. The counterexample shows the global states that break the formula; change the runs there."
                ),
                None => "No automatic repair was searched for; the counterexample shows the global states that break the formula.".into(),
            };
            let (own, team) = (o.id.clone(), o.id.team().map(str::to_string));
            let whose =
                team.as_deref().map_or_else(|| "The plan's controllers violate".to_string(), |t| format!("Team {t}'s controllers violate"));
            self.add(
                CauseKind::FormulaViolated,
                format!("{whose} `{}` in some asynchronous execution ({}).", l.formula, o.id),
                remedy,
                plan_path_of(o),
                &|id| {
                    *id == own
                        || (team.is_some()
                            && id.team() == team.as_deref()
                            && matches!(id, ObligationId::Simulation { check: SimulationCheck::Formulas, .. }))
                },
            );
        }
    }

    fn barrier_deadlocks(&mut self) {
        for o in self.failing_with(&|id| matches!(id, ObligationId::Deadlock { .. })) {
            if o.verdict != Verdict::Refuted {
                continue;
            }
            let Some(team) = o.id.team().map(str::to_string) else { continue };
            let own = o.id.clone();
            self.add(
                CauseKind::BarrierDeadlock,
                format!("Team {team}'s groups can reach a state where none of them can move: each waits at a barrier the others never reach."),
                "The deadlock path in the report ends in that state; let the groups that wait there meet at one barrier, or drop a synchronization point."
                    .into(),
                plan_path_of(o),
                &|id| *id == own || (id.team() == Some(team.as_str()) && stalled(id)),
            );
        }
    }

    /// Closed-loop stalls no rule above explains: one cause per team, with the first run's account.
    fn stalls(&mut self) {
        for o in self.failing_with(&|id| matches!(id, ObligationId::Simulation { check: SimulationCheck::Progress, .. })) {
            if o.reason.as_ref().is_some_and(|r| matches!(r.kind, StopKind::Limit | StopKind::EvidenceTooWeak | StopKind::NoSamples)) {
                continue;
            }
            let Some(team) = o.id.team().map(str::to_string) else { continue };
            let account = o.reason.as_ref().map_or_else(|| crate::cert::report::evidence_summary(o), |r| r.message.clone());
            let top = match &o.evidence {
                // The most frequent class (the first in class order among equals).
                Evidence::Simulation(e) => e.stalls.iter().fold(None, |best: Option<&StallTally>, t| match best {
                    Some(b) if b.runs >= t.runs => Some(b),
                    _ => Some(t),
                }),
                _ => None,
            };
            self.add(
                CauseKind::ClosedLoopStall,
                format!("In the closed-loop runs team {team}'s robots stop short of their goals: {account}."),
                stall_remedy(top),
                plan_path_of(o),
                &|id| id.team() == Some(team.as_str()) && stalled(id),
            );
        }
    }

    /// Obligations stopped at a resource limit or by a solver's unknown, as one cause.
    fn limits_reached(&mut self) {
        let stopped: Vec<&Obligation> = self
            .failing_with(&|_| true)
            .into_iter()
            .filter(|o| {
                o.reason.as_ref().is_some_and(|r| {
                    matches!(r.kind, StopKind::Limit | StopKind::SolverUnknown)
                        // A failure not shown reachable because the reachability search was cut short.
                        || (r.kind == StopKind::NotShownReachable && LIMIT_FLAGS.iter().any(|f| r.message.contains(f)))
                })
            })
            .collect();
        if let Some(first) = stopped.first() {
            let ids: Vec<ObligationId> = stopped.iter().map(|o| o.id.clone()).collect();
            self.add(
                CauseKind::LimitReached,
                format!("{} obligation(s) stopped at a resource limit or a solver's unknown: {}.", ids.len(), first.reason_text()),
                "Raise the limit the reason names (`--timeout`, `--max-states`, `--max-memory`, `--solver-timeout`), or make the plan smaller."
                    .into(),
                "controller".into(),
                &|id| ids.contains(id),
            );
        }
    }

    /// What no rule explains: weak evidence grouped, the rest one cause each.
    fn the_rest(&mut self) {
        let weak: Vec<ObligationId> = self
            .failing_with(&|_| true)
            .into_iter()
            .filter(|o| o.reason.as_ref().is_some_and(|r| matches!(r.kind, StopKind::EvidenceTooWeak | StopKind::NoSamples)))
            .map(|o| o.id.clone())
            .collect();
        if !weak.is_empty() {
            self.add(
                CauseKind::EvidenceTooWeak,
                format!(
                    "{} statistical obligation(s) saw no failure but too few samples or runs to meet the certification policy.",
                    weak.len()
                ),
                "Run with more `--samples` (or `--runs`), or relax the policy (`--max-sampled-bound`, `--max-simulation-bound`).".into(),
                "controller".into(),
                &|id| weak.contains(id),
            );
        }
        for o in self.failing_with(&|_| true) {
            let own = o.id.clone();
            let account = crate::cert::report::evidence_summary(o);
            self.add(
                CauseKind::Other,
                format!("`{}` is {}: {}", o.id, o.verdict.as_str(), account.trim_end_matches('.')),
                "No rule of the diagnosis matches this failure, so no remedy is computed; its section in the report has the evidence."
                    .into(),
                plan_path_of(o),
                &|id| *id == own,
            );
        }
    }
}

/// The obligations an impossible move, or a region that cannot hold its
/// robots, sets off: the team's sampled and closed-loop claims and its deadlock checks.
fn downstream_of_motion(id: &ObligationId) -> bool {
    matches!(
        id,
        ObligationId::Barrier {
            claim: BarrierClaim::Sampled(_)
                | BarrierClaim::WorstCase(_)
                | BarrierClaim::DeadlockPrecondition
                | BarrierClaim::RoadmapCoverage
                | BarrierClaim::JointFeasibility,
            ..
        } | ObligationId::Simulation { .. }
    )
}

/// What an obstacle the robots cannot avoid explains: the barrier claims
/// about the QP having a solution and the closed loop's collisions and infeasible QPs.
fn explained_by_obstacle(id: &ObligationId) -> bool {
    matches!(
        id,
        ObligationId::Barrier {
            claim: BarrierClaim::FeasibilityBound
                | BarrierClaim::JointFeasibility
                | BarrierClaim::Sampled(Property::Feasible | Property::Fallback | Property::RowsHold | Property::StepSafe)
                | BarrierClaim::WorstCase(Property::Feasible | Property::Fallback | Property::RowsHold | Property::StepSafe),
            ..
        } | ObligationId::Simulation { check: SimulationCheck::CollisionFree | SimulationCheck::QpFeasible, .. }
    )
}

/// The closed-loop claims a jam fails: progress, and the barrier rounds a group never arrived at.
/// What to change for the most frequent stall class (docs/diagnoses.md, closed-loop-stall).
fn stall_remedy(top: Option<&StallTally>) -> String {
    let Some(t) = top else {
        return "The counterexample of `progress` names the robots that stopped and where (drawn in the report).".into();
    };
    let at = t.regions.join(" and ");
    match t.class {
        StallKind::CrowdAtGoal => format!(
            "The robots pack around the one goal point of {at}: give {at} `stations` (docs/plan-format.md, \"Stations\"); geometry/capacity proposes a list to paste."
        ),
        StallKind::HeadOnDoorway => format!(
            "Two groups meet in the doorway between {at}: let them cross one at a time (a barrier before the doorway) or give them separate lanes (a region between, a wider opening, a `roadmap`)."
        ),
        StallKind::ResourceWait => format!(
            "A group waits for the doorway between {at} while the group holding it cannot arrive (a waiting robot stands in its way): give {at} `stations` away from the doorway, so that a robot waits beside the way, not on it."
        ),
        StallKind::HeadOn => format!(
            "Two groups' ways cross in {at} and their robots hold each other: spread the robots before they leave (`stations` for {at}), or let the groups leave one at a time (a barrier)."
        ),
        StallKind::InTheWay => format!(
            "A robot waiting in {at} (at a barrier, for a resource, or dwelling) stands on another group's way: give {at} `stations` away from the doorways, so that robots wait beside the ways, not on them."
        ),
        StallKind::BehindWall => format!("A wall stands between a robot in {at} and its goal: add `roadmap` nodes around it, or move the goal."),
        StallKind::PinnedByObstacle => format!("A dynamic obstacle holds a robot in {at}: keep the obstacle's `regions` away from the robots' way."),
        StallKind::BarrierWait => format!(
            "Groups wait at a barrier in {at} for partners that do not come: the team's `barriers` check names who never arrived."
        ),
        StallKind::Other => "The counterexample of `progress` names the robots that stopped and where (drawn in the report).".into(),
    }
}

/// Whether `id` is a barrier obligation of the claim `c`.
fn is_barrier(id: &ObligationId, c: &BarrierClaim) -> bool {
    matches!(id, ObligationId::Barrier { claim, .. } if claim == c)
}

/// The plural ending for `n` things.
fn plural(n: usize) -> &'static str {
    if n > 1 {
        "s"
    } else {
        ""
    }
}

fn stalled(id: &ObligationId) -> bool {
    matches!(id, ObligationId::Simulation { check: SimulationCheck::Progress | SimulationCheck::Barriers, .. })
}

/// Where in the plan an obligation is about, for a cause that comes from it.
fn plan_path_of(o: &Obligation) -> String {
    o.plan_path.clone().unwrap_or_else(|| "teams".into())
}

/// The JSON path of the wall (or the boundary) nearest a point.
fn nearest_wall(plan: &Plan, p: Vec2) -> String {
    let mut best = (f64::INFINITY, "workspace.boundary".to_string());
    for (k, w) in plan.workspace.walls.iter().enumerate() {
        for s in w.points.windows(2) {
            let d = crate::geom::Segment::new(s[0], s[1]).distance_to_point(p);
            if d < best.0 {
                best = (d, format!("workspace.walls[{k}]"));
            }
        }
    }
    best.1
}

/// A number as the remedies print it: at most 3 decimals, no trailing zeros.
fn num(x: f64) -> String {
    let s = format!("{x:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// An upper limit printed so that the printed value still meets it (rounded down).
fn num_down(x: f64) -> String {
    num((x * 1000.0).floor() / 1000.0)
}

/// A lower limit printed so that the printed value still meets it (rounded up).
fn num_up(x: f64) -> String {
    num((x * 1000.0).ceil() / 1000.0)
}

fn capitalize(s: &str) -> String {
    let mut c = s.chars();
    c.next().map_or_else(String::new, |f| f.to_uppercase().collect::<String>() + c.as_str())
}
