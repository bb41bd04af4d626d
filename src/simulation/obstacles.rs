//! Dynamic obstacles in a run: where they start and how they move.
//!
//! They move by the plan's `motion`: `pursue` (the default)
//! heads for the nearest robot at full speed in its norm (l2: straight at it;
//! linf: each component at full speed, the fastest approach the norm allows),
//! `path` follows its waypoints at full speed, looped, and `random` is a walk
//! at full speed whose heading turns by up to 0.3 rad each step. None yields
//! to a robot, and none leaves its area (its stated `regions`, else the
//! boundary): a move that would is turned by the smallest multiple of 15
//! degrees, up to 90, that stays inside, else the obstacle stands for that
//! step. Walls do not stop an obstacle: the barrier rows assume nothing about
//! where it can go inside its area. A pursuing or random obstacle starts
//! uniformly in its area at least `2 D_s` from every robot; a path obstacle
//! starts at its first waypoint (`placement` keeps the robots at least
//! `2 D_s` from it).
//!
//! Edge: geometry on plain positions and the run's RNG.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::placement::{sample_in_area, PLACEMENT_ATTEMPTS};
use super::world::World;
use crate::barrier::controller::ObstacleInfo;
use crate::geom::Vec2;
use crate::plan::{ObstacleMotion, SpeedNorm};

/// One dynamic obstacle of a run.
pub(super) struct Obstacle {
    pub(super) p: Vec2,
    pub(super) heading: f64,
    /// The waypoint a `path` obstacle heads for.
    pub(super) waypoint: usize,
}

/// Every obstacle's start, in plan order: a path obstacle at its first
/// waypoint, the others drawn uniformly in their area until one is at least
/// `2 D_s` from every robot (`pos`), with a heading drawn after it.
pub(super) fn place_obstacles(world: &World, pos: &[Vec2], rng: &mut ChaCha8Rng) -> Vec<Obstacle> {
    let ds = world.compiled.params.safety_distance;
    let mut obstacles: Vec<Obstacle> = Vec::new();
    for o in &world.compiled.obstacles {
        if let ObstacleMotion::Path(points) = &o.motion {
            obstacles.push(Obstacle { p: points[0], heading: 0.0, waypoint: 1 % points.len() });
            continue;
        }
        let mut p = sample_in_area(&o.area, rng);
        for _ in 0..PLACEMENT_ATTEMPTS {
            if pos.iter().all(|q| (p - q).norm() >= 2.0 * ds) {
                break;
            }
            p = sample_in_area(&o.area, rng);
        }
        obstacles.push(Obstacle { p, heading: rng.gen_range(0.0..std::f64::consts::TAU), waypoint: 0 });
    }
    obstacles
}

impl Obstacle {
    /// One period `dt` of the obstacle's motion (`info.motion`) among the
    /// robots at `robots`, never yielding to one and never leaving its area.
    pub(super) fn advance(&mut self, info: &ObstacleInfo, robots: &[Vec2], dt: f64, rng: &mut ChaCha8Rng) {
        let (beta, norm) = (info.max_speed, info.norm);
        match &info.motion {
            ObstacleMotion::Pursue => {
                let nearest = robots.iter().min_by(|a, b| (*a - self.p).norm().total_cmp(&(*b - self.p).norm()));
                if let Some(&target) = nearest {
                    self.p = towards_inside(info, self.p, step_towards(self.p, target, beta, dt, norm));
                }
            }
            ObstacleMotion::Path(points) => {
                let target = points[self.waypoint];
                self.p = towards_inside(info, self.p, step_towards(self.p, target, beta, dt, norm));
                if (self.p - target).norm() <= 1e-12 {
                    self.waypoint = (self.waypoint + 1) % points.len();
                }
            }
            ObstacleMotion::Random => {
                self.heading += rng.gen_range(-0.3..=0.3);
                for _ in 0..16 {
                    let dir = match norm {
                        SpeedNorm::L2 => Vec2::new(self.heading.cos(), self.heading.sin()),
                        SpeedNorm::Linf => {
                            let d = Vec2::new(self.heading.cos(), self.heading.sin());
                            d / d.amax().max(1e-12)
                        }
                    };
                    let next = self.p + dir * (beta * dt);
                    if info.inside(next) {
                        self.p = next;
                        break;
                    }
                    self.heading = rng.gen_range(0.0..std::f64::consts::TAU);
                }
            }
        }
    }
}

/// One step of at most `beta dt` in the norm towards `target` (it lands on
/// the target when that is closer).
fn step_towards(p: Vec2, target: Vec2, beta: f64, dt: f64, norm: SpeedNorm) -> Vec2 {
    let d = target - p;
    let reach = beta * dt;
    match norm {
        SpeedNorm::L2 => {
            let len = d.norm();
            if len <= reach {
                d
            } else {
                d * (reach / len)
            }
        }
        // Each component at full speed: the fastest approach the norm allows.
        SpeedNorm::Linf => Vec2::new(d.x.clamp(-reach, reach), d.y.clamp(-reach, reach)),
    }
}

/// `v` turned by `degrees` counter-clockwise.
fn rotate(v: Vec2, degrees: f64) -> Vec2 {
    let (s, c) = degrees.to_radians().sin_cos();
    Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// The obstacle's move `step` from `p`, turned by the smallest multiple of
/// 15 degrees (up to 90) that keeps it in its area; it stands when none does.
fn towards_inside(info: &ObstacleInfo, p: Vec2, step: Vec2) -> Vec2 {
    for k in 0..=6 {
        for sign in [1.0, -1.0] {
            let next = p + rotate(step, sign * 15.0 * k as f64);
            if info.inside(next) {
                return next;
            }
            if k == 0 {
                break;
            }
        }
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulation::outcome::empty_result;
    use crate::simulation::placement::{place_robots, run_rng};
    use crate::simulation::run::Run;

    /// Each motion, confined to region B, stays in B for a whole run while it
    /// chases or wanders (the robot shuttles between A and B).
    #[test]
    fn obstacles_never_leave_their_area() {
        let text = r#"{
  "swarmcheck": 1, "name": "confined",
  "workspace": { "boundary": [[0,0],[2,0],[2,1],[0,1]],
    "regions": { "A": { "polygon": [[0,0],[1,0],[1,1],[0,1]] }, "B": { "polygon": [[1,0],[2,0],[2,1],[1,1]] } } },
  "robots": { "safety_distance": 0.1, "max_speed": 0.2, "gamma": 50.0 },
  "controller": { "mode": "decentralized", "dt": 0.05, "nominal_gain": 1.0 },
  "dynamic_obstacles": [
    { "name": "pursuer", "max_speed": 0.3, "regions": ["B"] },
    { "name": "walker", "max_speed": 0.3, "speed_norm": "linf", "regions": ["B"], "motion": "random" },
    { "name": "cart", "max_speed": 0.3, "regions": ["B"], "motion": { "path": [[1.2, 0.2], [1.8, 0.2], [1.8, 0.8]] } }
  ],
  "teams": [{ "name": "t", "spec": { "swarm": "G F B" }, "groups": [{ "name": "g", "robots": 1, "run": "A B*" }] }]
}"#;
        let plan = crate::plan::load("confined.json", text).unwrap();
        let world = World::new(&plan);
        let b = &world.compiled.regions[1];
        let mut rng = run_rng(4, 0);
        let pos = place_robots(&world, &mut rng).unwrap();
        let mut r = Run::start(&world, rng, pos, empty_result(&world, 0));
        let mut pursuer_gap = f64::INFINITY;
        let mut cart_visits = [false; 3];
        for step in 1..=2000 {
            r.depart();
            let frames = r.frames();
            r.nominal_inputs(step, &frames);
            r.control(step, &frames);
            r.euler_step();
            for (k, o) in r.obstacles.iter().enumerate() {
                assert!(b.contains(o.p), "step {step}: obstacle {k} at {:?} left B", o.p);
            }
            pursuer_gap = pursuer_gap.min((r.obstacles[0].p - r.pos[0]).norm());
            if let ObstacleMotion::Path(points) = &world.compiled.obstacles[2].motion {
                for (k, p) in points.iter().enumerate() {
                    cart_visits[k] |= (r.obstacles[2].p - p).norm() < 1e-9;
                }
            }
            r.arrivals();
        }
        // It closes in (the robot may keep out of B, where the pursuer must stay).
        assert!(pursuer_gap <= 0.3, "the pursuer did not close in: {pursuer_gap}");
        assert_eq!(cart_visits, [true; 3], "the cart did not go round its path");
    }

    #[test]
    fn a_pursuing_step_is_full_speed_in_its_norm() {
        let p = Vec2::new(0.0, 0.0);
        let l2 = step_towards(p, Vec2::new(3.0, 4.0), 1.0, 0.5, SpeedNorm::L2);
        assert!((l2 - Vec2::new(0.3, 0.4)).norm() < 1e-12);
        let linf = step_towards(p, Vec2::new(3.0, 4.0), 1.0, 0.5, SpeedNorm::Linf);
        assert_eq!(linf, Vec2::new(0.5, 0.5));
        // Close to the target, it lands on it.
        assert_eq!(step_towards(p, Vec2::new(0.1, 0.0), 1.0, 0.5, SpeedNorm::L2), Vec2::new(0.1, 0.0));
    }
}
