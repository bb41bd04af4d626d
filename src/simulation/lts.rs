//! The discrete half of a run: each group steps through its symbolic
//! controller (LTS) as docs/plan-format.md has it (asynchronous groups,
//! sync barriers on arrival), and each departure and arrival is an event of
//! its team's discrete trace, which the team's judge reads (a formula the
//! trace violates is a `formulas` failure).
//!
//! A group AT a state, released from its barrier and done dwelling (0 to
//! 1 s, drawn on arrival), departs towards the successor drawn when it
//! departed towards that state (uniform among the successors), with a speed
//! factor drawn in `[0.5, 1]`; one whose move passes through a full
//! resource waits where it stands, resources granted first come, first
//! served (rule 8).
//!
//! Arrival. A group MOVING `q -> q'` arrives when every robot is inside
//! `region(q')`, at least `D_s` from the virtual walls of that next transition
//! (so its barrier rows start satisfied; while AT `q'` its robots drive to the
//! goal of `q'` under those same virtual walls), and either within
//! `world::arrival_radius` of the goal or nearly stopped (`|u|_inf <= 2 % alpha`).
//!
//! Edge: the run's group states, stations and judges; draws from the run's RNG.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::outcome::{Release, SimulationCheck};
use super::run::{GroupRun, LockWait, Run, STALL_FRACTION};
use super::world::{Phase, World};
use crate::plan::Lts;

/// A successor of `state`, uniform among them (`None` at a terminal state).
fn pick(lts: &Lts, state: usize, rng: &mut ChaCha8Rng) -> Option<usize> {
    let succ = lts.succ.get(state).filter(|s| !s.is_empty())?;
    Some(succ[rng.gen_range(0..succ.len())])
}

/// A barrier round completed: its label and the longest wait of its participants (control steps).
#[derive(Clone, Copy)]
pub(super) struct Completed {
    label: usize,
    longest_wait: usize,
}

/// Releases every participant of `label` at step `now` when all of them wait at it.
fn release(world: &World, states: &mut [GroupRun], team: usize, label: usize, now: usize) -> Option<Completed> {
    let parts = world.roster.participants(team, label)?;
    if !parts.iter().all(|&g| states[g].waiting == Some(label)) {
        return None;
    }
    let mut longest_wait = 0;
    for &g in parts {
        states[g].waiting = None;
        longest_wait = longest_wait.max(now - states[g].since);
    }
    Some(Completed { label, longest_wait })
}

/// Group `g` arrives at `state` at step `now`; the barrier round the arrival completed, if any.
fn arrive(world: &World, states: &mut [GroupRun], g: usize, state: usize, now: usize, rng: &mut ChaCha8Rng) -> Option<Completed> {
    let dwell_max = (1.0 / world.compiled.dt).ceil().clamp(0.0, 1e6) as usize;
    states[g].phase = Phase::At { state };
    states[g].dwell = rng.gen_range(0..=dwell_max);
    let label = world.groups[g].lts.states[state].sync?;
    states[g].waiting = Some(label);
    states[g].since = now;
    release(world, states, world.roster.group(g).team, label, now)
}

/// Every group at its controller's initial state with its first successor
/// drawn, the initial state counting as an arrival (a dotted one waits at
/// its barrier), group by group; with the barrier rounds those arrivals
/// completed, by team.
pub(super) fn initial_states(world: &World, rng: &mut ChaCha8Rng) -> (Vec<GroupRun>, Vec<(usize, Completed)>) {
    let mut states: Vec<GroupRun> = world
        .groups
        .iter()
        .map(|g| GroupRun {
            phase: Phase::At { state: g.lts.initial },
            waiting: None,
            since: 0,
            dwell: 0,
            next: None,
            factor: 1.0,
            transitions: 0,
            lock_wait: None,
        })
        .collect();
    let mut released = Vec::new();
    for g in 0..states.len() {
        let init = world.groups[g].lts.initial;
        states[g].next = pick(&world.groups[g].lts, init, rng);
        released.extend(arrive(world, &mut states, g, init, 0, rng).map(|c| (world.roster.group(g).team, c)));
    }
    (states, released)
}

impl Run<'_> {
    /// Groups AT a state, released and done dwelling, depart towards their
    /// chosen successor; one whose move passes through a full resource
    /// waits where it stands, and resources are granted first come, first
    /// served (rule 8).
    pub(super) fn depart(&mut self) {
        let world = self.world;
        for (g, info) in world.groups.iter().enumerate() {
            let st = &mut self.states[g];
            if let Phase::At { state } = st.phase {
                if st.waiting.is_none() {
                    if st.dwell > 0 {
                        st.dwell -= 1;
                    } else if let Some(to) = st.next {
                        if !self.lock_free(g, state, to) {
                            let now = self.now;
                            self.states[g].lock_wait.get_or_insert(now);
                            continue;
                        }
                        let st = &mut self.states[g];
                        st.lock_wait = None;
                        st.phase = Phase::Moving { from: state, to };
                        st.next = pick(&info.lts, to, &mut self.rng);
                        st.factor = self.rng.gen_range(0.5..=1.0);
                        self.take_stations(g, info.lts.states[to].region);
                        self.event(world.roster.group(g).team, Some(g));
                    }
                }
            }
        }
    }

    /// The resource group `g`'s move `from -> to` passes through, if any.
    fn resource(&self, g: usize, from: usize, to: usize) -> Option<usize> {
        let st = &self.world.groups[g].lts.states;
        let (a, b) = (st[from].region, st[to].region);
        self.world.resources.iter().position(|r| r.crossed_by(a, b))
    }

    /// Whether group `g` may leave `from` for `to` now: the resource on the
    /// way, if any, holds fewer groups (of any team) MOVING through it, plus
    /// those that began waiting for it before `g` (or at the same step with
    /// a lower index), than its capacity (rule 8).
    fn lock_free(&self, g: usize, from: usize, to: usize) -> bool {
        let Some(k) = self.resource(g, from, to) else { return true };
        let mine = (self.states[g].lock_wait.unwrap_or(self.now), g);
        let ahead = (0..self.states.len())
            .filter(|&h| self.holding(h) == Some(k) || self.awaiting(h).is_some_and(|w| w.resource == k && h != g && (w.since, h) < mine))
            .count();
        ahead < self.world.resources[k].capacity as usize
    }

    /// The resource group `g` holds: the one its move passes through.
    pub(super) fn holding(&self, g: usize) -> Option<usize> {
        match self.states[g].phase {
            Phase::Moving { from, to } => self.resource(g, from, to),
            Phase::At { .. } => None,
        }
    }

    /// The resource group `g` waits for AT its state, and since when.
    pub(super) fn awaiting(&self, g: usize) -> Option<LockWait> {
        match (self.states[g].phase, self.states[g].next, self.states[g].lock_wait) {
            (Phase::At { state }, Some(next), Some(since)) => Some(LockWait { resource: self.resource(g, state, next)?, since }),
            _ => None,
        }
    }

    /// A moving group arrives when every robot of it is settled in the target
    /// region and near the goal or nearly stopped.
    pub(super) fn arrivals(&mut self) {
        let world = self.world;
        for g in 0..world.groups.len() {
            if let Phase::Moving { to, .. } = self.states[g].phase {
                let info = &world.groups[g];
                let region = info.lts.states[to].region;
                let team = world.roster.group(g).team;
                let all = world.roster.group(g).robots.clone().all(|i| {
                    world.settled(region, self.pos[i])
                        && ((self.pos[i] - self.goal_of(i, region)).norm() <= self.arrival_radius_of(i)
                            || self.u[i].amax() <= STALL_FRACTION * info.alpha)
                });
                if all {
                    self.states[g].transitions += 1;
                    if let Some(c) = arrive(world, &mut self.states, g, to, self.now, &mut self.rng) {
                        self.barrier_released(team, c);
                    }
                    self.event(team, Some(g));
                }
            }
        }
    }

    /// The team's global state in the composition's terms.
    fn team_state(&self, team: usize) -> Vec<crate::skeleton::GroupState> {
        self.states[self.world.roster.team(team).groups.clone()]
            .iter()
            .map(|s| match s.phase {
                Phase::At { state } => crate::skeleton::GroupState::At { state: state as u32, waiting: s.waiting.is_some() },
                Phase::Moving { from, to } => crate::skeleton::GroupState::Moving { from: from as u32, to: to as u32 },
            })
            .collect()
    }

    /// One event of `team`'s discrete trace (the departure or arrival of
    /// `group`, `None` for the initial state): the judge reads it, and a
    /// formula it violates is a `formulas` failure.
    pub(super) fn event(&mut self, team: usize, group: Option<usize>) {
        let state = self.team_state(team);
        let step = self.now;
        let violated = self.judges[team].observe(&self.world.judged[team], step, state);
        for (k, doubt) in violated {
            let world = self.world;
            let f = &world.judged[team].formulas[k];
            let what = match group {
                Some(g) => {
                    let (info, group) = (&world.groups[g], &world.roster.group(g).name);
                    let regions = &world.judged[team].region_names;
                    let name = |q: usize| format!("{} ({})", info.lts.states[q].name, regions[info.lts.states[q].region]);
                    match self.states[g].phase {
                        Phase::At { state } => format!("group {group} arrived at {}", name(state)),
                        Phase::Moving { from, to } => format!("group {group} left {} for {}", name(from), name(to)),
                    }
                }
                None => "the initial state".into(),
            };
            let detail = format!(
                "{} `{}` is violated by event {} of the discrete trace at t = {:.3} s ({what}): no continuation of the run can satisfy it",
                f.name,
                f.text,
                self.judges[team].path().len() - 1,
                step as f64 * world.compiled.dt
            );
            let culprits = group.map(|g| world.roster.group(g).robots.clone().collect()).unwrap_or_default();
            let mut failure = self.snapshot(step, culprits, detail);
            failure.doubt = doubt;
            self.record(team, SimulationCheck::Formulas, failure);
        }
    }

    /// Barrier bookkeeping after an arrival completed a round of `team`.
    pub(super) fn barrier_released(&mut self, team: usize, c: Completed) {
        self.releases.push(Release { step: self.now, team, label: c.label });
        if let Some(stats) = self.out.teams[team].barriers.get_mut(c.label) {
            stats.rounds += 1;
            stats.longest_wait = stats.longest_wait.max(c.longest_wait);
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::simulation::outcome::empty_result;
    use crate::simulation::placement::{place_robots, run_rng};
    use crate::simulation::run::Run;
    use crate::simulation::world::{Phase, World};

    /// A resource of capacity 1 between the hospital's ward A and hall: in
    /// every control period at most one group (of either team) is MOVING
    /// through it, a group that finds it held waits, and both teams still
    /// complete their transitions.
    #[test]
    fn a_resource_admits_one_group_at_a_time_across_teams() {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/resources/hospital.json")).unwrap();
        let plan = crate::plan::load("hospital.json", &text).unwrap();
        let world = World::new(&plan);
        let mut rng = run_rng(7, 0);
        let pos = place_robots(&world, &mut rng).unwrap();
        let mut r = Run::start(&world, rng, pos, empty_result(&world, 0));
        let (mut waited, mut max_held) = (0, [0usize; 2]);
        for step in 1..=6000 {
            r.depart();
            for (k, max) in max_held.iter_mut().enumerate() {
                let held = (0..r.states.len())
                    .filter(|&g| matches!(r.states[g].phase, Phase::Moving { from, to } if r.resource(g, from, to) == Some(k)))
                    .count();
                *max = (*max).max(held);
            }
            waited += r.states.iter().filter(|s| s.lock_wait.is_some()).count();
            let frames = r.frames();
            r.nominal_inputs(step, &frames);
            r.control(step, &frames);
            r.euler_step();
            r.arrivals();
        }
        assert_eq!(max_held, [1, 1], "at most one group through each doorway, and each was used");
        assert!(waited > 0, "a group found a doorway held and waited");
        assert!(
            r.states.iter().all(|s| s.transitions >= 4),
            "both teams kept moving: {:?}",
            r.states.iter().map(|s| s.transitions).collect::<Vec<_>>()
        );
    }
}
