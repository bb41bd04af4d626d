//! Planar primitives: points, segments, simple polygons, closest points and
//! intersections. Knows nothing of plans, regions or robots.

pub mod polygon;
pub mod segment;

pub use polygon::Polygon;
pub use segment::Segment;

/// A point or vector in the plane, in metres.
pub type Vec2 = nalgebra::Vector2<f64>;

/// Tolerance for geometric predicates, in metres (0.1 micrometre).
pub const EPS: f64 = 1e-7;

/// A distance measured at one point, and the bound it gives nearby. The
/// distances it is used for (to the nearest wall, to a region's boundary
/// from inside) are 1-Lipschitz, so at `p` the distance is at least
/// `distance - |p - at|`; [`Measured::at_least`] returns that less
/// [`Measured::SLACK`], which covers the roundings of both measurements
/// many times over, or minus infinity where it promises nothing (no
/// measurement yet, a NaN, coordinates beyond [`Measured::MAX_COORD`]).
#[derive(Clone, Copy, Debug)]
pub struct Measured {
    at: Vec2,
    distance: f64,
}

impl Measured {
    /// Nothing measured yet.
    pub const NONE: Measured = Measured { at: Vec2::new(f64::NAN, f64::NAN), distance: f64::NAN };

    /// The margin subtracted from every bound, in metres (1 micrometre).
    /// Computed distances of points and segments within [`Measured::MAX_COORD`]
    /// of the origin are within about 1e-11 m of the true ones.
    pub const SLACK: f64 = 1e-6;

    /// The largest coordinate for which a bound is given, in metres.
    pub const MAX_COORD: f64 = 1e4;

    /// The distance `distance` measured at `at`.
    pub fn new(at: Vec2, distance: f64) -> Measured {
        Measured { at, distance }
    }

    /// A lower bound on the distance computed at `p` (see the type's comment).
    pub fn at_least(&self, p: Vec2) -> f64 {
        let bounded = |q: Vec2| q.x.abs() <= Self::MAX_COORD && q.y.abs() <= Self::MAX_COORD;
        if !(bounded(p) && bounded(self.at) && self.distance.is_finite()) {
            return f64::NEG_INFINITY;
        }
        self.distance - (p - self.at).norm() - Self::SLACK
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn point() -> impl Strategy<Value = Vec2> {
        (-20.0..20.0f64, -20.0..20.0f64).prop_map(|(x, y)| Vec2::new(x, y))
    }

    /// A step of at most 2 m, sometimes a few nanometres.
    fn step() -> impl Strategy<Value = Vec2> {
        (-2.0..2.0f64, -2.0..2.0f64, prop_oneof![Just(1.0), Just(1e-9)]).prop_map(|(x, y, s)| Vec2::new(x, y) * s)
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, .. ProptestConfig::default() })]

        /// The bound of a wall distance measured nearby never exceeds the
        /// distance measured here, and an L-shaped region holds every point
        /// the bound of its depth inside says it holds.
        #[test]
        fn a_measured_distance_bounds_the_distance_nearby(a in point(), b in point(), c in point(), p0 in point(), d in step()) {
            let walls = [Segment::new(a, b), Segment::new(b, c)];
            let distance = |p: Vec2| walls.iter().map(|s| s.distance_to_point(p)).fold(f64::INFINITY, f64::min);
            let p = p0 + d;
            prop_assert!(distance(p) >= Measured::new(p0, distance(p0)).at_least(p));
            let l = Polygon::new([(-10.0, -10.0), (10.0, -10.0), (10.0, 0.0), (0.0, 0.0), (0.0, 10.0), (-10.0, 10.0)]
                .iter().map(|&(x, y)| Vec2::new(x, y)).collect());
            if l.contains_strictly(p0) && Measured::new(p0, l.boundary_distance(p0)).at_least(p) > 0.0 {
                prop_assert!(l.contains(p) && l.contains_strictly(p));
            }
        }
    }

    #[test]
    fn nothing_measured_or_far_away_bounds_nothing() {
        let p = Vec2::new(1.0, 1.0);
        assert_eq!(Measured::NONE.at_least(p), f64::NEG_INFINITY);
        assert_eq!(Measured::new(p, f64::NAN).at_least(p), f64::NEG_INFINITY);
        assert_eq!(Measured::new(Vec2::new(2e4, 0.0), 5.0).at_least(p), f64::NEG_INFINITY);
        assert_eq!(Measured::new(p, 5.0).at_least(p), 5.0 - Measured::SLACK);
    }
}
