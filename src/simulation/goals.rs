//! Where each robot of a run heads: its frame (the virtual walls of its
//! group's phase and its goal region), its goal there (its own station, or
//! the region's goal shared by its group), how near that counts as arrived,
//! and the stations a group takes when it heads for a region (the
//! assignment of least total distance, `assign`; docs/plan-format.md,
//! "Stations").
//!
//! Edge: reads and updates the run's stations; no random draws.

use super::assign::least_total_distance;
use super::run::Run;
use super::world::{arrival_radius, Phase};
use crate::geom::Vec2;
use crate::plan::RegionPair;

/// Where a robot may be and where it drives: the frame of the regions
/// `from` and `to` (whose virtual walls bound it) and its goal region.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct RobotFrame {
    pub(super) from: usize,
    pub(super) to: usize,
    pub(super) goal: usize,
}

impl RobotFrame {
    /// The frame's regions, as `CompiledPlan::frame` takes them.
    pub(super) fn pair(self) -> RegionPair {
        RegionPair::new(self.from, self.to)
    }
}

impl Run<'_> {
    /// Per robot its [`RobotFrame`]: a group AT q may only be in region(q)
    /// (docs/plan-format.md, rule 1), so every other region is walled off; a
    /// group MOVING q -> q' may be in either region.
    pub(super) fn frames(&self) -> Vec<RobotFrame> {
        let mut out = Vec::new();
        self.frames_into(&mut out);
        out
    }

    /// [`Run::frames`] into `out` (emptied first).
    pub(super) fn frames_into(&self, out: &mut Vec<RobotFrame>) {
        out.clear();
        out.extend(self.world.roster.robots().iter().map(|r| {
            let lts = &self.world.groups[r.group].lts;
            match self.states[r.group].phase {
                Phase::At { state } => {
                    let a = lts.states[state].region;
                    RobotFrame { from: a, to: a, goal: a }
                }
                Phase::Moving { from, to } => {
                    RobotFrame { from: lts.states[from].region, to: lts.states[to].region, goal: lts.states[to].region }
                }
            }
        }));
    }

    /// Where robot `i` stands when it has arrived at `region`: its station, or the region's goal.
    pub(super) fn goal_of(&self, i: usize, region: usize) -> Vec2 {
        match self.station[i] {
            Some(k) => self.world.stations[region][k],
            None => self.world.compiled.goals[region],
        }
    }

    /// How near its goal robot `i` counts as arrived: [`arrival_radius`] of
    /// its group at a shared goal, of a single robot at its own station.
    pub(super) fn arrival_radius_of(&self, i: usize) -> f64 {
        let world = self.world;
        let n = if self.station[i].is_some() { 1 } else { world.roster.group(world.roster.group_of(i)).robots.len() };
        arrival_radius(world.compiled.params.safety_distance, n)
    }

    /// Group `g` heads for `region`: its robots give up the stations they
    /// hold and take free stations of `region` by the assignment of least
    /// total distance (`assign`); a robot left without one drives to the
    /// region's goal (docs/plan-format.md, "Stations").
    pub(super) fn take_stations(&mut self, g: usize, region: usize) {
        let world = self.world;
        let robots: Vec<usize> = world.roster.group(g).robots.clone().collect();
        for h in self.holder.iter_mut().flatten() {
            if h.is_some_and(|i| robots.contains(&i)) {
                *h = None;
            }
        }
        let stations = &world.stations[region];
        let free: Vec<usize> = (0..stations.len()).filter(|&k| self.holder[region][k].is_none()).collect();
        let from: Vec<Vec2> = robots.iter().map(|&i| self.pos[i]).collect();
        let to: Vec<Vec2> = free.iter().map(|&k| stations[k]).collect();
        for (&i, pick) in robots.iter().zip(least_total_distance(&from, &to)) {
            let k = pick.map(|j| free[j]);
            if let Some(k) = k {
                self.holder[region][k] = Some(i);
            }
            self.station[i] = k;
        }
    }
}
