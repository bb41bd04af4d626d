//! Whether each team of a run gets through it. Progress: the team's groups
//! all complete their horizon of transitions (`world::LOOPS` times their
//! state count, so at least two full loops) before `T_max`; the team is
//! deadlocked when every group is waiting at a barrier or moving with all
//! robots stopped for 1 s, and stalled when no group of it completed a
//! transition for `world::STALL_FACTOR` times its longest transition
//! estimate, `d / (alpha / 2) + 5 s` with `d` the longest goal-to-goal
//! step; either ends the team's run (`progress` is then inconclusive, never
//! refuted), and what jammed is classified from the moment (`stall`). At
//! the end of a run, a team that has not got through fails `progress`, and
//! a barrier round still open is a `barriers` failure.
//!
//! Edge: reads the run's group states and inputs; records failures.

use super::outcome::SimulationCheck;
use super::run::{LastTransition, Run, DEADLOCK_SECONDS};
use super::stall::{classify, Moment, Stall};
use super::world::{Phase, STALL_FACTOR};
use crate::geom::Vec2;
use crate::plan::RegionPair;

/// A robot is stopped when `|u|_inf <= STOP_FRACTION alpha`.
const STOP_FRACTION: f64 = 1e-3;

impl Run<'_> {
    /// What holds team `t` now (`stall::classify` on the current moment).
    fn stall(&self, t: usize) -> Stall {
        let world = self.world;
        let cp = &world.compiled;
        let frames = self.frames();
        let n = world.num_robots();
        let goals: Vec<(Vec2, bool, f64)> =
            (0..n).map(|i| (self.goal_of(i, frames[i].goal), self.station[i].is_none(), self.arrival_radius_of(i))).collect();
        let group_regions: Vec<RegionPair> = (0..world.groups.len()).map(|g| world.phase_regions(g, self.states[g].phase)).collect();
        let settled: Vec<bool> = (0..n).map(|i| world.settled(group_regions[world.roster.group_of(i)].to, self.pos[i])).collect();
        let frame_walls: Vec<_> = frames.iter().map(|f| cp.frame(f.pair())).collect();
        let virtual_walls: Vec<&[crate::geom::Segment]> = frame_walls.iter().map(|f| f.virtual_walls.as_slice()).collect();
        let obstacles: Vec<Vec2> = self.obstacles.iter().map(|o| o.p).collect();
        let discs: Vec<(Vec2, f64)> = cp.discs.iter().map(|d| (d.center, d.radius)).collect();
        let opening = |a: usize, b: usize| {
            let all = crate::workspace::adjacency::openings_of(&cp.regions[a], &cp.regions[b], &cp.walls, 0.0);
            all.into_iter().max_by(|x, y| x.length().total_cmp(&y.length()))
        };
        let speeds: Vec<f64> = cp.obstacles.iter().map(|o| o.max_speed).collect();
        let holds: Vec<Option<usize>> = (0..world.groups.len()).map(|g| self.holding(g)).collect();
        let waits_for: Vec<Option<usize>> = (0..world.groups.len()).map(|g| self.awaiting(g).map(|w| w.resource)).collect();
        let resource_regions: Vec<[usize; 2]> = world.resources.iter().map(|r| r.regions).collect();
        let moment = Moment {
            team: t,
            ds: cp.params.safety_distance,
            gamma: cp.params.gamma,
            obstacle_speeds: &speeds,
            positions: &self.pos,
            obstacles: &obstacles,
            inputs: &self.u,
            nominal: &self.nominal,
            goals: &goals,
            settled: &settled,
            robot_team: &(0..n).map(|i| world.roster.team_of(i)).collect::<Vec<_>>(),
            robot_group: &world.roster.robots().iter().map(|r| r.group).collect::<Vec<_>>(),
            alphas: &self.alphas,
            group_regions: &group_regions,
            moving: &self.states.iter().map(|s| matches!(s.phase, Phase::Moving { .. })).collect::<Vec<_>>(),
            waiting: &self.states.iter().map(|s| s.waiting.is_some()).collect::<Vec<_>>(),
            holds: &holds,
            waits_for: &waits_for,
            resource_regions: &resource_regions,
            virtual_walls: &virtual_walls,
            walls: &cp.walls,
            discs: &discs,
            opening: &opening,
            region_contains: &|r, p| cp.regions[r].contains(p),
        };
        classify(&moment)
    }

    /// Progress and deadlock, per team; true when every team is done or failed.
    pub(super) fn progress(&mut self, step: usize) -> bool {
        let world = self.world;
        let n = world.num_robots();
        let teams = world.roster.teams().len();
        for t in 0..teams {
            let team_groups = world.roster.team(t).groups.clone();
            let states = &self.states;
            let tr = &mut self.out.teams[t];
            tr.transitions = team_groups.clone().map(|g| states[g].transitions).sum();
            let finished = |g: usize| {
                let s = &states[g];
                let terminal = match s.phase {
                    Phase::At { state } => s.waiting.is_none() && world.groups[g].lts.succ.get(state).is_none_or(|v| v.is_empty()),
                    Phase::Moving { .. } => false,
                };
                s.transitions >= world.groups[g].horizon || terminal
            };
            if !tr.done && team_groups.clone().all(finished) {
                tr.done = true;
            }
            if tr.done || self.progress_failed[t] {
                continue;
            }
            let all_waiting = team_groups.clone().all(|g| states[g].waiting.is_some());
            let stuck = team_groups.clone().all(|g| {
                let s = &states[g];
                let alpha = world.groups[g].alpha;
                s.waiting.is_some()
                    || matches!(s.phase, Phase::Moving { .. })
                        && world.roster.group(g).robots.clone().all(|i| self.u[i].amax() <= STOP_FRACTION * alpha)
            });
            self.stopped_for[t] = if stuck { self.stopped_for[t] + 1 } else { 0 };
            if tr.transitions != self.last_transition[t].count {
                self.last_transition[t] = LastTransition { count: tr.transitions, step };
            }
            let since = step - self.last_transition[t].step;
            let reason = if all_waiting && !team_groups.is_empty() {
                Some(format!("deadlock at step {step}: every group waits at a sync barrier that cannot fill"))
            } else if self.stopped_for[t] >= self.deadlock_steps {
                Some(format!(
                    "deadlock at step {step}: every robot of the team's moving groups stopped for {DEADLOCK_SECONDS} s away from its goal"
                ))
            } else if since >= world.stall_steps[t] {
                Some(format!(
                    "stall at step {step}: no group of the team completed a transition for {:.1} s ({STALL_FACTOR} times its longest transition estimate), {} of its transitions done",
                    since as f64 * world.compiled.dt,
                    tr.transitions
                ))
            } else {
                None
            };
            if let Some(reason) = reason {
                self.progress_failed[t] = true;
                let culprits: Vec<usize> = (0..n).filter(|&i| world.roster.team_of(i) == t).collect();
                let mut f = self.snapshot(step, culprits, reason);
                f.stall = Some(self.stall(t));
                self.record(t, SimulationCheck::Progress, f);
            }
        }
        (0..teams).all(|t| self.out.teams[t].done || self.progress_failed[t])
    }

    /// At the end of a run not cut by a limit, a team that neither finished
    /// nor failed within the horizon fails `progress`.
    pub(super) fn unfinished_horizon(&mut self, t: usize) {
        let world = self.world;
        // A run a limit stopped has not had its steps: no horizon is judged.
        if self.out.cut.is_none() && !self.out.teams[t].done && !self.progress_failed[t] {
            let culprits: Vec<usize> = (0..world.num_robots()).filter(|&i| world.roster.team_of(i) == t).collect();
            let detail = format!(
                "horizon not completed within {} steps ({} of the team's transitions done)",
                world.max_steps, self.out.teams[t].transitions
            );
            let mut f = self.snapshot(self.out.steps, culprits, detail);
            f.stall = Some(self.stall(t));
            self.record(t, SimulationCheck::Progress, f);
        }
    }

    /// Waits still open at the end count towards the longest wait; when the
    /// team did not complete its run (not cut by a limit), an open round is
    /// a `barriers` failure naming who waits and who never came.
    pub(super) fn unfinished_barriers(&mut self, t: usize) {
        let world = self.world;
        let now = self.now;
        for (label, parts) in world.roster.team_participants(t).iter().enumerate() {
            let waiting: Vec<usize> = parts.iter().copied().filter(|&g| self.states[g].waiting == Some(label)).collect();
            for &g in &waiting {
                if let Some(stats) = self.out.teams[t].barriers.get_mut(label) {
                    stats.longest_wait = stats.longest_wait.max(now - self.states[g].since);
                }
            }
            if waiting.is_empty() || self.out.cut.is_some() || self.out.teams[t].done {
                continue;
            }
            let name = &world.judged[t].team.sync_labels[label];
            let since = |g: usize| format!(" since t = {:.3} s", self.states[g].since as f64 * world.compiled.dt);
            let waits: Vec<String> = waiting.iter().map(|&g| format!("{}{}", world.roster.group(g).name, since(g))).collect();
            let absent: Vec<usize> = parts.iter().copied().filter(|g| !waiting.contains(g)).collect();
            let where_: Vec<String> = absent
                .iter()
                .map(|&g| {
                    let (info, group) = (&world.groups[g], &world.roster.group(g).name);
                    // Regions first, as every other message says it; the LTS states after.
                    let name = |q: usize| &info.lts.states[q].name;
                    let region = |q: usize| &world.compiled.region_names[info.lts.states[q].region];
                    match self.states[g].phase {
                        Phase::At { state } => format!("{group} AT {} (state {})", region(state), name(state)),
                        Phase::Moving { from, to } => {
                            format!("{group} MOVING {} -> {} (states {} -> {})", region(from), region(to), name(from), name(to))
                        }
                    }
                })
                .collect();
            let detail = format!(
                "barrier {name} not completed by the end of the run (step {}): {} waiting; not arrived: {}",
                self.out.steps,
                waits.join(", "),
                if where_.is_empty() { "none".to_string() } else { where_.join(", ") }
            );
            let culprits: Vec<usize> = absent.iter().flat_map(|&g| world.roster.group(g).robots.clone()).collect();
            let f = self.snapshot(self.out.steps, culprits, detail);
            self.record(t, SimulationCheck::Barriers, f);
        }
    }
}
