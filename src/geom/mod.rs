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
