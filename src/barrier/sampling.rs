//! Sampling helpers shared by the campaign and the worst-case search: a
//! point uniform in a union of polygons (area-weighted choice of the polygon,
//! then rejection in its bounding box), and the distance after one control
//! period to an obstacle that moves at full speed, in its norm, towards the
//! robot's next position (the worst case the step-safety check assumes),
//! and a point uniform in a disc (the estimate errors of robots as deployed,
//! drawn here for the campaign and in the closed loop).

use crate::geom::{Polygon, Vec2};
use crate::plan::SpeedNorm;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Whether `p` is inside the polygon (ray casting; boundary points either way).
fn point_in_polygon(poly: &Polygon, p: Vec2) -> bool {
    poly.strictly_inside_raw(p)
}

/// A point drawn uniformly in the disc of `radius` around the origin.
pub fn uniform_in_disc(rng: &mut ChaCha8Rng, radius: f64) -> Vec2 {
    let r = radius * rng.gen::<f64>().sqrt();
    let th = rng.gen_range(0.0..std::f64::consts::TAU);
    Vec2::new(th.cos(), th.sin()) * r
}

pub(crate) fn sample_in(polys: &[Polygon], rng: &mut ChaCha8Rng) -> Option<Vec2> {
    let total: f64 = polys.iter().map(Polygon::area).sum();
    if !(total > 0.0) {
        return None;
    }
    let mut t = rng.gen_range(0.0..total);
    let mut idx = 0;
    for (k, a) in polys.iter().map(Polygon::area).enumerate() {
        idx = k;
        if t < a {
            break;
        }
        t -= a;
    }
    let poly = &polys[idx];
    let (lo, hi) = poly.bbox();
    for _ in 0..1000 {
        let p = Vec2::new(rng.gen_range(lo.x..=hi.x), rng.gen_range(lo.y..=hi.y));
        if point_in_polygon(poly, p) {
            return Some(p);
        }
    }
    None
}

/// Distance after one step from robot position `p_next` to an obstacle at
/// `o` that moves for `dt` at full speed in its norm towards `p_next`.
pub(crate) fn worst_obstacle_distance(p_next: Vec2, o: Vec2, beta: f64, norm: SpeedNorm, dt: f64) -> f64 {
    let w = p_next - o;
    match norm {
        SpeedNorm::L2 => (w.norm() - beta * dt).max(0.0),
        SpeedNorm::Linf => {
            let step = beta * dt;
            Vec2::new(w.x - w.x.clamp(-step, step), w.y - w.y.clamp(-step, step)).norm()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_fall_inside_and_the_worst_obstacle_closes_in() {
        use rand::SeedableRng;
        let square = Polygon::new(vec![Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(1.0, 1.0), Vec2::new(0.0, 1.0)]);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..200 {
            let p = sample_in(std::slice::from_ref(&square), &mut rng).expect("a point");
            assert!(point_in_polygon(&square, p));
        }
        // An obstacle 1 m away closing at 0.5 m/s for 1 s: 0.5 m left (l2); on the diagonal in linf it closes faster.
        assert!((worst_obstacle_distance(Vec2::new(1.0, 0.0), Vec2::zeros(), 0.5, SpeedNorm::L2, 1.0) - 0.5).abs() < 1e-12);
        let d = worst_obstacle_distance(Vec2::new(1.0, 1.0), Vec2::zeros(), 0.5, SpeedNorm::Linf, 1.0);
        assert!((d - 0.5f64.hypot(0.5)).abs() < 1e-12);
    }
}
