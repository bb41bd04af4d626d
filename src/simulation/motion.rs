//! The continuous half of a control period: each robot's nominal input
//! (section 3.2 of docs/reference.md) towards its goal or the next waypoint
//! of its roadmap route (section 3.4, `route`), filtered by the plan's
//! safety-barrier QP as `barrier::controller` builds and solves it (section
//! 3.3: decentralized (7)-(9) per robot with the exact 2-variable solver,
//! or the centralized QP (6) solved by independent blocks, undivided with
//! clarabel when that fails, and re-checked), on the positions the
//! controller reads (`faults`), integrated by explicit Euler `p += u dt`
//! with the plan's `dt` (a unicycle by its exact arc); then each dynamic
//! obstacle takes its step (`obstacles`).
//!
//! Deadlock mitigation (`controller.deadlock_resolution`, `perturbation` by
//! default): the consistent perturbation of [27] (section 3.4): a
//! robot whose last input was nearly zero (`|u|_inf <= 2 % alpha`) while its
//! nominal input is not, away from its goal, adds half its nominal input
//! turned clockwise; `none` leaves the nominal input as it is. Either way
//! only the nominal input changes, which no barrier proof depends on. With a roadmap, a robot whose straight way to its goal
//! is blocked follows the shortest roadmap path instead.
//!
//! A QP without an accepted solution is a `qp-feasible` failure and the
//! robot applies the plan's `controller.fallback` (see `barrier::fallback`:
//! `stop`, zero input, or `least_violation`; a centralized team falls back
//! all together).
//!
//! Edge: calls `barrier` (nominal input, rows, QP solvers) and `route`;
//! draws the estimate errors and the random walk from the run's RNG.

use super::faults::{executed, measured, stale};
use super::goals::RobotFrame;
use super::outcome::SimulationCheck;
use super::route::Scenery;
use super::run::{Run, STALL_FRACTION};
use crate::barrier::constraints::nominal_input;
use crate::barrier::controller::{Detail, QpOutcome, Situation, Solver};
use crate::barrier::sampling::uniform_in_disc;
use crate::geom::Vec2;
use crate::plan::ControllerMode;

/// Weight of the tangential (clockwise) perturbation added to a stalled robot's nominal input.
const PERTURBATION: f64 = 0.5;

impl Run<'_> {
    /// Where robot `i`'s nominal controller heads: its goal, or the next
    /// waypoint of its roadmap route when the straight way is blocked
    /// (`route`; a failed plan is tried again after 1 s).
    fn target(&mut self, i: usize, step: usize, frame: RobotFrame) -> Vec2 {
        let world = self.world;
        let goal = self.goal_of(i, frame.goal);
        let Some(routes) = &world.routes else { return goal };
        let pair = frame.pair();
        let scenery = Scenery::of(&world.compiled);
        let frame = world.compiled.frame(pair);
        let vw = frame.virtual_walls.as_slice();
        let p = self.pos[i];
        if self.route_frame[i] != Some(pair) {
            self.route[i].clear();
            self.route_frame[i] = Some(pair);
            self.replan_at[i] = 0;
        }
        if self.route[i].is_empty() && step >= self.replan_at[i] && scenery.blocked(pair, p, goal) {
            match routes.plan(&scenery, pair, vw, p, goal) {
                Some(w) => self.route[i] = w,
                None => self.replan_at[i] = step + ((1.0 / world.compiled.dt).ceil() as usize).max(1),
            }
        }
        let ds = world.compiled.params.safety_distance;
        while let Some(&w) = self.route[i].first() {
            let next = self.route[i].get(1).copied().unwrap_or(goal);
            if (p - w).norm() <= 0.5 * ds || routes.sees(&scenery, pair, vw, p, next) {
                self.route[i].remove(0);
            } else {
                break;
            }
        }
        self.route[i].first().copied().unwrap_or(goal)
    }

    /// The nominal inputs towards the goals, with the consistent perturbation
    /// (section 3.4, after [27]): a robot held still by its barrier rows away
    /// from its goal turns its nominal input to the right.
    pub(super) fn nominal_inputs(&mut self, step: usize, frames: &[RobotFrame]) {
        let world = self.world;
        for (i, r) in world.roster.robots().iter().enumerate() {
            let goal = self.target(i, step, frames[i]);
            let f = self.states[r.group].factor;
            let alpha = self.alphas[i];
            let mut v = nominal_input(self.pos[i] + self.offsets[i], goal, world.compiled.params.nominal_gain, alpha) * f;
            let far = (self.pos[i] - self.goal_of(i, frames[i].goal)).norm() > self.arrival_radius_of(i);
            if world.perturb && step > 1 && far && self.u[i].amax() <= STALL_FRACTION * alpha && v.amax() >= 0.1 * alpha * f {
                let t = v + Vec2::new(v.y, -v.x) * PERTURBATION;
                let a = alpha * f;
                v = Vec2::new(t.x.clamp(-a, a), t.y.clamp(-a, a));
            }
            self.nominal[i] = v;
        }
    }

    /// The barrier controller (`barrier::controller`) gives the inputs. A QP
    /// without an accepted solution gives the plan's fallback input and a
    /// `qp-feasible` failure: certain when a certificate proves the QP
    /// infeasible, a doubt otherwise.
    pub(super) fn control(&mut self, step: usize, frames: &[RobotFrame]) {
        let world = self.world;
        let cp = &world.compiled;
        let read = self.stale_positions();
        let delta = world.position_error;
        // Fresh estimate errors only when the plan has them (an ideal plan's
        // runs neither allocate nor draw here).
        let fresh: Option<Vec<Vec2>> = (delta > 0.0).then(|| {
            self.offsets
                .clone()
                .into_iter()
                .map(|o| {
                    let fresh = o + uniform_in_disc(&mut self.rng, delta);
                    // A fault's offset and the fresh error together stay within the larger bound.
                    let bound = delta.max(o.norm());
                    if fresh.norm() > bound {
                        fresh * (bound / fresh.norm())
                    } else {
                        fresh
                    }
                })
                .collect()
        });
        let seen = measured(read.as_deref().unwrap_or(&self.pos), fresh.as_deref().unwrap_or(&self.offsets));
        let now: Vec<Vec2> = self.obstacles.iter().map(|o| o.p).collect();
        // The obstacles' positions are as old, and estimates too.
        let mut obstacles = stale(self.world.latency_steps, &now, &self.obstacle_history).unwrap_or(now);
        if delta > 0.0 {
            for o in obstacles.iter_mut() {
                *o += uniform_in_disc(&mut self.rng, delta);
            }
        }
        // (The frames' region pairs in a buffer the run keeps.)
        let mut pairs = std::mem::take(&mut self.pairs);
        pairs.clear();
        pairs.extend(frames.iter().map(|f| f.pair()));
        let s = Situation { positions: &seen, alphas: &self.alphas, nominal: &self.nominal, frames: &pairs, obstacles: &obstacles };
        let rows = cp.rows(&s, Detail::Active);
        let decision = cp.decide(&s, &rows, Solver::Primary);
        self.out.qp_solves += match cp.mode {
            ControllerMode::Decentralized => world.num_robots(),
            ControllerMode::Centralized => 1,
        };
        let applied = if decision.solved() { None } else { Some(cp.applied_inputs(&s, &rows, &decision)) };
        drop(rows);
        self.pairs = pairs;
        let Some(applied) = applied else {
            self.u = decision.inputs;
            return;
        };
        self.u = applied;
        let own = match cp.mode {
            ControllerMode::Decentralized => "infeasible (Farkas certificate)",
            ControllerMode::Centralized => "infeasible (Farkas certificate of the robot's own rows)",
        };
        // (robot, what happened, whether it is only a numerical doubt)
        let qp_failed: Vec<(usize, String, bool)> = decision
            .outcomes
            .iter()
            .enumerate()
            .filter_map(|(i, o)| match o {
                QpOutcome::Solved | QpOutcome::Unsolved => None,
                QpOutcome::Infeasible(_) => Some((i, own.to_string(), false)),
                QpOutcome::JointlyInfeasible => {
                    Some((i, "infeasible jointly (Farkas certificate over every row of the joint QP)".into(), false))
                }
                QpOutcome::Doubt(why) => Some((i, why.clone(), true)),
            })
            .collect();
        for (i, why, doubt) in qp_failed {
            let team = world.roster.team_of(i);
            let mut f = self.snapshot(step - 1, vec![i], format!("QP of robot {} at step {}: {why}", world.roster.robot(i).name, step - 1));
            f.doubt = doubt.then(|| why.clone());
            self.record(team, SimulationCheck::QpFeasible, f);
        }
    }

    /// With a latency, the positions the controller reads: where the robots
    /// were `latency` ago (linear between two steps, exact for straight
    /// motion), the initial ones before that; `None` without a latency.
    fn stale_positions(&self) -> Option<Vec<Vec2>> {
        stale(self.world.latency_steps, &self.pos, &self.history)
    }

    /// One period for the robots (a single integrator's straight step, a
    /// unicycle's exact arc with its limits, an acceleration limit on the
    /// commanded velocity first); each obstacle takes one step of its
    /// motion, never yielding to a robot and never leaving its area.
    pub(super) fn euler_step(&mut self) {
        let world = self.world;
        let t = self.now as f64 * world.compiled.dt;
        self.remember_positions();
        for i in 0..self.pos.len() {
            self.move_robot(i, t);
        }
        self.now += 1;
        for (o, info) in self.obstacles.iter_mut().zip(&world.compiled.obstacles) {
            o.advance(info, &self.pos, world.compiled.dt, &mut self.rng);
        }
    }

    /// With a latency, keeps the true positions of robots and obstacles of
    /// the last steps the stale reads reach back to.
    fn remember_positions(&mut self) {
        let world = self.world;
        if world.latency_steps > 0.0 {
            let keep = world.latency_steps.ceil() as usize + 1;
            self.history.push_back(self.pos.clone());
            self.obstacle_history.push_back(self.obstacles.iter().map(|o| o.p).collect());
            while self.history.len() > keep {
                self.history.pop_front();
                self.obstacle_history.pop_front();
            }
        }
    }

    /// Robot `i`'s period from time `t` (s): its input, limited in its
    /// change by the robot's acceleration, as the faults let it execute,
    /// integrated by its model.
    fn move_robot(&mut self, i: usize, t: f64) {
        let world = self.world;
        let dt = world.compiled.dt;
        let mut applied = self.u[i];
        let (model, group) = (world.model(i), world.roster.group_of(i));
        if let Some(a) = model.max_acceleration {
            let change = applied - self.applied[i];
            let most = a * dt;
            if change.norm() > most {
                applied = self.applied[i] + change * (most / change.norm());
            }
        }
        self.applied[i] = applied;
        let applied = executed(&world.faults, i, group, t, applied);
        match model.unicycle() {
            None => self.pos[i] += applied * dt,
            Some(uni) => {
                let l = uni.projection_distance;
                let pose = crate::robot::kinematics::Pose::from_point(self.pos[i], self.headings[i], l);
                let (v, w, end) = crate::robot::kinematics::unicycle_period(pose, applied, uni, dt);
                self.commands[i] = (v, w);
                self.pos[i] = end.point(l);
                self.headings[i] = end.heading;
            }
        }
    }
}
