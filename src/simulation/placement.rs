//! Where a run starts: the run's RNG (every random number of a run is drawn
//! from one `ChaCha8Rng`, seeded by the seed on the run's stream), uniform
//! points of a region or an obstacle's area, the robots' initial positions
//! (uniform in their initial region, rejection-sampled, pairwise `>= D_s`,
//! `>= D_s` from walls, discs and the virtual walls of the initial state,
//! `>= 2 D_s` from where path obstacles start) and the unicycles' headings.
//!
//! Edge: sampling on the compiled plan's polygons.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::world::World;
use crate::geom::{Polygon, Vec2};
use crate::plan::{ObstacleMotion, RegionPair};

/// Initial placement attempts per robot before the run is declared unplaceable.
pub(super) const PLACEMENT_ATTEMPTS: usize = 20_000;

/// The run's RNG: `seed` on stream `run`.
pub fn run_rng(seed: u64, run: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(run as u64);
    rng
}

/// A point of the union of `area`, the polygon drawn by area (one polygon:
/// no draw, so a plan without stated regions sees the same stream).
pub(super) fn sample_in_area(area: &[Polygon], rng: &mut ChaCha8Rng) -> Vec2 {
    if let [one] = area {
        return sample_in(one, rng);
    }
    let total: f64 = area.iter().map(Polygon::area).sum();
    let mut x = rng.gen_range(0.0..total.max(f64::MIN_POSITIVE));
    for poly in area {
        if x < poly.area() {
            return sample_in(poly, rng);
        }
        x -= poly.area();
    }
    sample_in(&area[area.len() - 1], rng)
}

/// A uniform point of `poly`, by rejection from its bounding box (its
/// lower corner after 1000 misses).
fn sample_in(poly: &Polygon, rng: &mut ChaCha8Rng) -> Vec2 {
    let (lo, hi) = poly.bbox();
    for _ in 0..1000 {
        let p = Vec2::new(rng.gen_range(lo.x..=hi.x), rng.gen_range(lo.y..=hi.y));
        if poly.contains(p) {
            return p;
        }
    }
    lo
}

/// Initial positions, group by group: uniform in the initial state's region,
/// pairwise and from walls, discs and virtual walls at least D_s; `None`
/// when some robot cannot be placed.
pub(super) fn place_robots(world: &World, rng: &mut ChaCha8Rng) -> Option<Vec<Vec2>> {
    let ds = world.compiled.params.safety_distance;
    let mut pos: Vec<Vec2> = Vec::with_capacity(world.num_robots());
    let path_starts: Vec<Vec2> = world
        .compiled
        .obstacles
        .iter()
        .filter_map(|o| match &o.motion {
            ObstacleMotion::Path(points) => Some(points[0]),
            _ => None,
        })
        .collect();
    for (g, entry) in world.groups.iter().zip(world.roster.groups()) {
        let r = g.lts.states.get(g.lts.initial).map_or(0, |s| s.region);
        let frame = world.compiled.frame(RegionPair::at(r));
        let walls = &frame.virtual_walls;
        for _ in entry.robots.clone() {
            let placed = (0..PLACEMENT_ATTEMPTS).map(|_| sample_in(&world.compiled.regions[r], rng)).find(|&p| {
                world.compiled.regions[r].contains(p)
                    && world.compiled.wall_distance(p) >= ds
                    && walls.iter().all(|s| s.distance_to_point(p) >= ds)
                    && pos.iter().all(|q| (p - q).norm() >= ds)
                    && path_starts.iter().all(|q| (p - q).norm() >= 2.0 * ds)
            });
            pos.push(placed?);
        }
    }
    Some(pos)
}

/// Every robot's initial heading: drawn uniformly for a unicycle, 0 for a
/// single integrator (no draw, so that an ideal plan's runs draw the same
/// random numbers as before).
pub(super) fn initial_headings(world: &World, rng: &mut ChaCha8Rng) -> Vec<f64> {
    (0..world.num_robots())
        .map(|i| if world.model(i).unicycle().is_some() { rng.gen_range(0.0..std::f64::consts::TAU) } else { 0.0 })
        .collect()
}
