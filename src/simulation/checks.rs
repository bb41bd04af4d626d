//! The state checks after each Euler step, per robot of every team:
//! collision (robot pairs of all teams and dynamic obstacles `>= D_s - TOL`),
//! wall clearance (wall segments, boundary and discs), region invariance (AT
//! `q`: in `region(q)`; MOVING `q -> q'`: in their union; closed
//! containment), with each team's closest approaches to a robot or
//! obstacle and to a wall. An ideal plan's checks are `D_s` between the
//! controlled points; a deployed one's are on its bodies.
//!
//! Edge: reads the run's positions; records failures.

// `!(x <= y)` is deliberate: NaN never passes a check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::outcome::SimulationCheck;
use super::run::Run;
use super::world::World;
use crate::geom::{Measured, Vec2};
use crate::plan::RegionPair;

/// Distance tolerance of the geometric checks (m).
pub(super) const TOL: f64 = 1e-6;

/// A collision seen: its distance, what it is, and the robots involved.
type Collision = (f64, String, Vec<usize>);

/// What robot `i`'s scan of the robots `others` found: the nearest of them
/// (for the team's closest approach) and the first nearest collision (its
/// distance, the other robot, the distance needed, and whether it is
/// between bodies).
#[derive(Clone, Copy)]
struct PairScan {
    nearest: f64,
    collision: Option<(f64, usize, f64, bool)>,
}

/// Where robot `i`'s body is centred (its axle centre for a unicycle).
fn centre_of(world: &World, pos: &[Vec2], headings: &[f64], i: usize) -> Vec2 {
    let l = world.projection(i);
    pos[i] - Vec2::new(headings[i].cos(), headings[i].sin()) * l
}

/// Robot `i`'s body radius when the checks are on bodies (a deployed
/// plan), else `None`.
fn body_of(world: &World, i: usize) -> Option<f64> {
    if world.deployed {
        world.model(i).body_radius
    } else {
        None
    }
}

/// Robot `i` against the robots `others`: reads only the positions and
/// headings, so that the robots' scans can run over the threads.
fn pair_scan(world: &World, pos: &[Vec2], headings: &[f64], i: usize, others: impl Iterator<Item = usize>) -> PairScan {
    let ds = world.compiled.params.safety_distance;
    // Robot `i`'s body and centre, once for all its pairs.
    let body_i = body_of(world, i).map(|a| (a, centre_of(world, pos, headings, i)));
    let mut scan = PairScan { nearest: f64::INFINITY, collision: None };
    for j in others.filter(|&j| j != i) {
        let d = (pos[i] - pos[j]).norm();
        scan.nearest = scan.nearest.min(d);
        let (d, need, bodies) = match (body_i, body_of(world, j)) {
            (Some((a, centre_i)), Some(b)) => ((centre_i - centre_of(world, pos, headings, j)).norm(), a + b, true),
            _ => (d, ds, false),
        };
        if d < need - TOL && scan.collision.is_none_or(|w| d < w.0) {
            scan.collision = Some((d, j, need, bodies));
        }
    }
    scan
}

impl Run<'_> {
    /// Where robot `i`'s body is centred (its axle centre for a unicycle).
    fn centre(&self, i: usize) -> Vec2 {
        centre_of(self.world, &self.pos, &self.headings, i)
    }

    /// Robot `i`'s body radius when the checks are on bodies (a deployed
    /// plan), else `None`.
    fn body(&self, i: usize) -> Option<f64> {
        body_of(self.world, i)
    }

    /// After the step: distances between robots and to obstacles, walls and
    /// discs, region invariance. An ideal plan's checks are `D_s` between
    /// the controlled points; a deployed one's are its bodies (the floors of
    /// the as-deployed `step-safe`; `D_s` between points without a body).
    pub(super) fn check_state(&mut self, step: usize) {
        let world = self.world;
        let n = world.num_robots();
        // Many robots: the pairs closer than `reach` from a grid (see
        // `World::pair_reach`). A robot whose team already came closer than `reach` needs no pair
        // beyond it, for a collision or for the team's closest approach; the
        // others scan every robot.
        let reach = world.pair_reach;
        let near = (world.pair_grid && n >= crate::barrier::constraints::NEIGHBOUR_GRID_MIN && reach.is_finite())
            .then(|| crate::barrier::constraints::near_lists(&self.pos, reach));
        // When every team already came closer than `reach`, every robot
        // scans only its list: the scans, which read only the positions, run
        // over the threads and are applied below in robot order (a minimum,
        // and each robot's own first nearest collision, whichever thread
        // found them).
        let scans: Option<Vec<PairScan>> = match &near {
            Some(lists) if self.out.teams.iter().all(|t| t.min_distance < reach) => {
                let (pos, headings) = (&self.pos, &self.headings);
                Some(crate::barrier::constraints::per_robot(n, |i| pair_scan(world, pos, headings, i, lists[i].iter().copied())))
            }
            _ => None,
        };
        for i in 0..n {
            let team = world.roster.team_of(i);
            let scan = match (&scans, &near) {
                (Some(scans), _) => scans[i],
                (None, Some(lists)) if self.out.teams[team].min_distance < reach => {
                    pair_scan(world, &self.pos, &self.headings, i, lists[i].iter().copied())
                }
                (None, _) => pair_scan(world, &self.pos, &self.headings, i, 0..n),
            };
            let worst = self.robot_collision(i, scan);
            if let Some((_, detail, culprits)) = self.obstacle_collision(i, worst) {
                let f = self.snapshot(step, culprits, detail);
                self.record(team, SimulationCheck::CollisionFree, f);
            }
            self.check_walls(step, i);
            self.check_region(step, i);
        }
    }

    /// Robot `i`'s scan of the other robots: the team's closest approach,
    /// and the closest pair that collides (nearer than `D_s`, or bodies that
    /// touch).
    fn robot_collision(&mut self, i: usize, scan: PairScan) -> Option<Collision> {
        let world = self.world;
        let tr = &mut self.out.teams[world.roster.team_of(i)];
        tr.min_distance = tr.min_distance.min(scan.nearest);
        let (d, j, need, bodies) = scan.collision?;
        let (a, b) = (&world.roster.robot(i).name, &world.roster.robot(j).name);
        let what = if bodies {
            format!("robots {a} and {b} at distance {d:.6} < {need:.6} (the bodies touch)")
        } else {
            format!("robots {a} and {b} at distance {d:.6} < D_s")
        };
        Some((d, what, vec![i, j]))
    }

    /// Robot `i` and the dynamic obstacles: the team's closest approach, and
    /// `worst` or a nearer collision with an obstacle.
    fn obstacle_collision(&mut self, i: usize, mut worst: Option<Collision>) -> Option<Collision> {
        let world = self.world;
        let ds = world.compiled.params.safety_distance;
        let team = world.roster.team_of(i);
        for (k, o) in self.obstacles.iter().enumerate() {
            let d = (self.pos[i] - o.p).norm();
            let tr = &mut self.out.teams[team];
            tr.min_distance = tr.min_distance.min(d);
            // An obstacle counts as a body of the robot's own radius.
            let (d, need, bound) = match self.body(i) {
                Some(r) => ((self.centre(i) - o.p).norm(), 2.0 * r, format!("{:.6} (the bodies touch)", 2.0 * r)),
                None => (d, ds, "D_s".to_string()),
            };
            if d < need - TOL && worst.as_ref().is_none_or(|w| d < w.0) {
                let what = format!(
                    "robot {} and dynamic obstacle {} at distance {d:.6} < {bound}",
                    world.roster.robot(i).name,
                    world.compiled.obstacles[k].name
                );
                worst = Some((d, what, vec![i]));
            }
        }
        worst
    }

    /// Robot `i`'s wall clearance: the team's closest approach to a wall,
    /// and a `wall-clearance` failure nearer than `D_s` (or its body radius).
    /// No distance is measured when the last measurements (`wall_memo`)
    /// show that neither can change.
    fn check_walls(&mut self, step: usize, i: usize) {
        let world = self.world;
        let ds = world.compiled.params.safety_distance;
        let team = world.roster.team_of(i);
        let body = self.body(i);
        let need = body.unwrap_or(ds) - TOL;
        let [at_pos, at_centre] = self.wall_memo[i];
        let pos_bound = at_pos.at_least(self.pos[i]);
        let unchanged = world.check_memos
            && pos_bound >= self.out.teams[team].min_wall_distance
            && match body {
                Some(_) => at_centre.at_least(self.centre(i)) >= need,
                None => pos_bound >= need,
            };
        if unchanged {
            return;
        }
        let w = world.compiled.wall_distance(self.pos[i]);
        self.wall_memo[i][0] = Measured::new(self.pos[i], w);
        self.out.teams[team].min_wall_distance = self.out.teams[team].min_wall_distance.min(w);
        let (w, bound) = match body {
            Some(r) => {
                let centre = world.compiled.wall_distance(self.centre(i));
                self.wall_memo[i][1] = Measured::new(self.centre(i), centre);
                (centre, format!("{r:.6} (its body touches)"))
            }
            None => (w, "D_s".to_string()),
        };
        if !(w >= need) {
            let f = self.snapshot(
                step,
                vec![i],
                format!("robot {} at distance {w:.6} < {bound} from a wall or disc", world.roster.robot(i).name),
            );
            self.record(team, SimulationCheck::WallClearance, f);
        }
    }

    /// Robot `i` is where its group's phase allows (`region-invariance`).
    /// A robot that was deep enough inside one of the same regions when last
    /// measured (`region_memo`) is inside without a test.
    fn check_region(&mut self, step: usize, i: usize) {
        let world = self.world;
        let team = world.roster.team_of(i);
        let g = world.roster.group_of(i);
        let pair = world.phase_regions(g, self.states[g].phase);
        let p = self.pos[i];
        if world.check_memos && self.region_memo[i].is_some_and(|(was, depth)| was == pair && depth.at_least(p) > 0.0) {
            return;
        }
        if !world.region_ok(g, self.states[g].phase, p) {
            let RegionPair { from: a, to: b } = pair;
            let detail =
                format!("robot {} of group {} left its regions (indices {a}, {b})", world.roster.robot(i).name, world.roster.group(g).name);
            let f = self.snapshot(step, vec![i], detail);
            self.record(team, SimulationCheck::RegionInvariance, f);
            return;
        }
        self.region_memo[i] = pair.regions().iter().find_map(|&r| {
            let region = &world.compiled.regions[r];
            region.contains_strictly(p).then(|| (pair, Measured::new(p, region.boundary_distance(p))))
        });
    }
}

#[cfg(test)]
mod tests {
    use crate::limits::Budget;
    use crate::simulation::closed_loop::simulate_run;
    use crate::simulation::world::World;

    /// Seventy robots in groups of ten shuttling from room A to room B.
    fn crowd70() -> crate::plan::Plan {
        let groups: Vec<String> = (0..7).map(|g| format!(r#"{{ "name": "g{g}", "robots": 10, "run": "A B*" }}"#)).collect();
        let text = format!(
            r#"{{ "swarmcheck": 1, "name": "crowd70",
  "workspace": {{ "boundary": [[0,0],[5,0],[5,2.5],[0,2.5]],
    "regions": {{ "A": {{ "polygon": [[0,0],[2.5,0],[2.5,2.5],[0,2.5]] }}, "B": {{ "polygon": [[2.5,0],[5,0],[5,2.5],[2.5,2.5]] }} }} }},
  "robots": {{ "safety_distance": 0.1, "max_speed": 0.2, "gamma": 50.0 }},
  "controller": {{ "mode": "decentralized", "dt": 0.05, "nominal_gain": 1.0 }},
  "teams": [{{ "name": "t", "spec": {{ "swarm": "G F B" }}, "groups": [{}] }}] }}"#,
            groups.join(",")
        );
        crate::plan::load("crowd70.json", &text).unwrap()
    }

    /// Run 0 of the crowd with seed `seed` in its world as built, and in the
    /// world that `off` changes.
    fn with_and_without(seed: u64, off: impl Fn(&mut World)) -> (crate::simulation::RunResult, crate::simulation::RunResult) {
        let plan = crowd70();
        let mut changed = World::new(&plan);
        off(&mut changed);
        let budget = Budget::unlimited();
        (simulate_run(&World::new(&plan), seed, 0, &budget), simulate_run(&changed, seed, 0, &budget))
    }

    /// Seventy robots shuttling between two rooms: the run with the state
    /// checks' pair grid is the run that scans every pair, result for result.
    #[test]
    fn the_pair_grid_gives_the_run_of_the_full_scan() {
        let (a, b) = with_and_without(2, |w| w.pair_grid = false);
        assert!(a.placed && a.steps > 100, "{} steps", a.steps);
        assert!(a.teams[0].min_distance < 0.4, "the grid was used: the team came within 4 D_s");
        assert_eq!(a, b);
    }

    /// The same crowd with the state checks measuring every wall distance
    /// and region every time: the same run, result for result.
    #[test]
    fn the_check_memos_give_the_run_of_measuring_every_time() {
        let (a, b) = with_and_without(1, |w| w.check_memos = false);
        assert!(a.placed && a.steps > 100 && a.teams[0].min_wall_distance < 0.5, "{} steps", a.steps);
        assert_eq!(a, b);
    }

    /// The same crowd (enough robots for the rows, the QPs and the pair
    /// lists to be spread over threads) on one thread and on two: the same
    /// run, result for result.
    #[test]
    fn a_crowd_runs_the_same_on_one_thread_and_on_two() {
        let world = World::new(&crowd70());
        let budget = Budget::unlimited();
        let on = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| simulate_run(&world, 3, 0, &budget))
        };
        let (one, two) = (on(1), on(2));
        assert!(one.placed && one.steps > 100, "{} steps", one.steps);
        assert_eq!(one, two);
    }
}
