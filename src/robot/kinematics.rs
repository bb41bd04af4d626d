//! The motion of one robot over one control period, as deployed.
//!
//! A single integrator moves its point by `dt u`. A unicycle (axle centre
//! `c`, heading `theta`) is controlled through its look-ahead point
//! `p = c + l (cos theta, sin theta)`: the barrier's input `u` for the point
//! is mapped once per period to `v = cos(theta) u_x + sin(theta) u_y` and
//! `omega = (-sin(theta) u_x + cos(theta) u_y) / l`, scaled down together
//! when a limit cuts (the Robotarium's mapping and saturation), and held for
//! the period. Then `p' = R(theta) (v, l omega)`, and with `(v, l omega) =
//! R(-theta_0) u` unsaturated, `p'(t) = R(omega t) u`: the point's velocity
//! turns at the rate `omega` (docs/reference.md, "Robots as deployed").
//! The motion is integrated exactly (an arc, or a straight line when
//! `omega = 0`).

use crate::geom::Vec2;
use crate::plan::{Unicycle, UnicycleLimits};

/// A unicycle's pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// The axle centre.
    pub centre: Vec2,
    pub heading: f64,
}

impl Pose {
    /// The look-ahead point at distance `l`.
    pub fn point(&self, l: f64) -> Vec2 {
        self.centre + Vec2::new(self.heading.cos(), self.heading.sin()) * l
    }

    /// The pose whose look-ahead point is `p` at `heading`.
    pub fn from_point(p: Vec2, heading: f64, l: f64) -> Pose {
        Pose { centre: p - Vec2::new(heading.cos(), heading.sin()) * l, heading }
    }
}

/// The unicycle's commands for the point input `u` at `heading`, before the limits.
pub fn commands(u: Vec2, heading: f64, l: f64) -> (f64, f64) {
    let (s, c) = heading.sin_cos();
    (c * u.x + s * u.y, (-s * u.x + c * u.y) / l)
}

/// By how much `(v, omega)` must be scaled to meet the limits (1: it meets them).
pub fn limit_scale(v: f64, omega: f64, limits: &UnicycleLimits) -> f64 {
    let ratio = match *limits {
        UnicycleLimits::Direct { max_linear, max_angular } => (v.abs() / max_linear).max(omega.abs() / max_angular),
        UnicycleLimits::Wheels { wheel_radius, axle_length, max_wheel_speed } => {
            (v.abs() + omega.abs() * axle_length / 2.0) / (wheel_radius * max_wheel_speed)
        }
    };
    if ratio > 1.0 {
        1.0 / ratio
    } else {
        1.0
    }
}

/// The unicycle's pose after `dt` with `(v, omega)` held (exact).
pub fn advance(pose: Pose, v: f64, omega: f64, dt: f64) -> Pose {
    let th = pose.heading;
    let centre = if (omega * dt).abs() < 1e-9 {
        let mid = th + omega * dt / 2.0;
        pose.centre + Vec2::new(mid.cos(), mid.sin()) * (v * dt)
    } else {
        let th2 = th + omega * dt;
        pose.centre + Vec2::new(th2.sin() - th.sin(), th.cos() - th2.cos()) * (v / omega)
    };
    Pose { centre, heading: th + omega * dt }
}

/// One period of a unicycle given the point input `u`: the commands after
/// the limits, and the pose at the end.
pub fn unicycle_period(pose: Pose, u: Vec2, model: &Unicycle, dt: f64) -> (f64, f64, Pose) {
    let l = model.projection_distance;
    let (v, w) = commands(u, pose.heading, l);
    let k = limit_scale(v, w, &model.limits);
    let (v, w) = (v * k, w * k);
    (v, w, advance(pose, v, w, dt))
}

/// The largest wheel-limit ratio any input of the speed box `|u_x|, |u_y| <=
/// alpha` needs at any heading (<= 1: every input is realized), and the
/// heading and input that need it. `(v, l omega) = R(-theta) u` turns `u`
/// (norm at most `sqrt 2 alpha`, at a corner) to any direction, so the
/// ratio's maximum is over that circle: `sqrt 2 alpha max(1/max_linear,
/// 1/(l max_angular))` for direct limits, `sqrt 2 alpha sqrt(1 + k^2) /
/// (r w_max)` with `k = axle / (2 l)` for wheels.
pub fn box_demand(alpha: f64, model: &Unicycle) -> (f64, f64, Vec2) {
    let l = model.projection_distance;
    let u = Vec2::new(alpha, alpha);
    let r = std::f64::consts::SQRT_2 * alpha;
    // psi: the direction of (v, l omega) that needs the most.
    let (ratio, psi) = match model.limits {
        UnicycleLimits::Direct { max_linear, max_angular } => {
            if 1.0 / max_linear >= 1.0 / (l * max_angular) {
                (r / max_linear, 0.0)
            } else {
                (r / (l * max_angular), std::f64::consts::FRAC_PI_2)
            }
        }
        UnicycleLimits::Wheels { wheel_radius, axle_length, max_wheel_speed } => {
            let k = axle_length / (2.0 * l);
            (r * (1.0 + k * k).sqrt() / (wheel_radius * max_wheel_speed), k.atan())
        }
    };
    // R(-theta) u has the angle pi/4 - theta; it must be psi.
    (ratio, std::f64::consts::FRAC_PI_4 - psi, u)
}

/// A bound on how far a unicycle's look-ahead point ends from `p + dt u`
/// after one unsaturated period: `||u||^2 dt^2 / (2 l)` (`|omega| <= ||u|| /
/// l`, and `||(R(omega t) - I) u|| <= |omega| t ||u||`), for `||u|| <= speed`.
pub fn arc_deviation(speed: f64, l: f64, dt: f64) -> f64 {
    speed * speed * dt * dt / (2.0 * l)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wheels() -> Unicycle {
        Unicycle {
            projection_distance: 0.05,
            limits: UnicycleLimits::Wheels { wheel_radius: 0.016, axle_length: 0.105, max_wheel_speed: 12.5 },
        }
    }

    #[test]
    fn the_point_follows_the_input_to_first_order_and_the_deviation_bound_holds() {
        let m = Unicycle { projection_distance: 0.05, limits: UnicycleLimits::Direct { max_linear: 10.0, max_angular: 100.0 } };
        for k in 0..64 {
            let th = k as f64 * 0.37;
            let u = Vec2::new((k as f64 * 0.71).cos(), (k as f64 * 1.3).sin()) * 0.2;
            let pose = Pose::from_point(Vec2::new(1.0, 2.0), th, 0.05);
            let dt = 0.033;
            let (_, _, end) = unicycle_period(pose, u, &m, dt);
            let moved = end.point(0.05) - pose.point(0.05);
            let dev = (moved - u * dt).norm();
            assert!(dev <= arc_deviation(u.norm(), 0.05, dt) + 1e-12, "{dev}");
            // Substeps of the same commands agree with the exact arc.
            let (v, w) = commands(u, th, 0.05);
            let mut p = pose;
            for _ in 0..1000 {
                p = advance(p, v, w, dt / 1000.0);
            }
            assert!((p.centre - end.centre).norm() < 1e-9);
        }
    }

    #[test]
    fn the_box_demand_is_the_largest_ratio_over_headings_and_corners() {
        let m = wheels();
        let alpha = 0.15;
        let (ratio, th, u) = box_demand(alpha, &m);
        let (v, w) = commands(u, th, 0.05);
        let at = 1.0 / limit_scale(v, w, &m.limits);
        assert!((at - ratio).abs() < 1e-9, "{at} {ratio}");
        let mut worst: f64 = 0.0;
        for k in 0..3600 {
            let th = k as f64 * std::f64::consts::TAU / 3600.0;
            for (sx, sy) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, 0.0), (0.0, 1.0)] {
                let (v, w) = commands(Vec2::new(sx * alpha, sy * alpha), th, 0.05);
                worst = worst.max(1.0 / limit_scale(v, w, &m.limits));
            }
        }
        assert!(worst <= ratio + 1e-9 && worst >= ratio - 1e-3, "{worst} {ratio}");
    }
}
