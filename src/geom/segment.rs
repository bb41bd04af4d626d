//! Line segments: closest points, distances, proper and improper intersection.

use super::{Vec2, EPS};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    pub a: Vec2,
    pub b: Vec2,
}

/// Twice the signed area of the triangle (a, b, c): positive when c is left of a->b.
pub fn orient(a: Vec2, b: Vec2, c: Vec2) -> f64 {
    (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x)
}

impl Segment {
    pub fn new(a: Vec2, b: Vec2) -> Self {
        Segment { a, b }
    }

    pub fn length(&self) -> f64 {
        (self.b - self.a).norm()
    }

    /// The point of the segment closest to `p`.
    pub fn closest_point(&self, p: Vec2) -> Vec2 {
        let d = self.b - self.a;
        let len2 = d.norm_squared();
        if len2 <= 0.0 {
            return self.a;
        }
        let t = ((p - self.a).dot(&d) / len2).clamp(0.0, 1.0);
        self.a + d * t
    }

    pub fn distance_to_point(&self, p: Vec2) -> f64 {
        self.squared_distance_to_point(p).sqrt()
    }

    /// The square of [`Segment::distance_to_point`], whose root it is bit for bit.
    pub fn squared_distance_to_point(&self, p: Vec2) -> f64 {
        (p - self.closest_point(p)).norm_squared()
    }

    /// Whether the two closed segments share at least one point (within EPS).
    /// Segments whose bounding boxes are more than `2 EPS` apart are not
    /// measured: their distance is at least that gap, and the measure would
    /// say the same (its rounding is far below `EPS` at the coordinates a
    /// plan may have).
    pub fn intersects(&self, o: &Segment) -> bool {
        if self.box_gap(o) > 2.0 * EPS {
            return false;
        }
        self.distance_to_segment(o) <= EPS
    }

    /// The gap between the bounding boxes of the two segments along the axis
    /// that separates them most (negative when they overlap on both axes; NaN
    /// for a NaN or infinite coordinate, which no comparison passes, so the
    /// measure decides).
    fn box_gap(&self, o: &Segment) -> f64 {
        // Minimum and maximum by comparison, one instruction each where
        // `f64::min` spends several on NaN; NaN is put back at the end, as
        // zero times the coordinates' sum.
        let lo = |a: f64, b: f64| if a < b { a } else { b };
        let hi = |a: f64, b: f64| if a > b { a } else { b };
        let gap = |a0: f64, a1: f64, b0: f64, b1: f64| hi(lo(b0, b1) - hi(a0, a1), lo(a0, a1) - hi(b0, b1));
        let g = hi(gap(self.a.x, self.b.x, o.a.x, o.b.x), gap(self.a.y, self.b.y, o.a.y, o.b.y));
        g + 0.0 * (self.a.x + self.b.x + o.a.x + o.b.x + self.a.y + self.b.y + o.a.y + o.b.y)
    }

    /// Whether `p` is certainly farther than `d` from the segment by its
    /// bounding box alone: the box is more than `d` away, with room for the
    /// rounding of an exact measure (relative 1e-9).
    pub fn box_clear_of(&self, p: Vec2, d: f64) -> bool {
        self.box_clear_of_segment(&Segment::new(p, p), d)
    }

    /// Whether the segment `o` is certainly farther than `d` from this one
    /// by their bounding boxes alone, with the room of
    /// [`Segment::box_clear_of`]: their distance is at least the boxes' gap.
    pub fn box_clear_of_segment(&self, o: &Segment, d: f64) -> bool {
        self.box_gap(o) > d + 1e-9 * (1.0 + d.abs())
    }

    /// Whether every point of the box from `lo` to `hi` passes
    /// [`Segment::box_clear_of`]`(p, d)`: the box's gap to the segment's box
    /// is over the same bound, and a point of the box is at least as far
    /// on each axis (rounded subtraction is monotone).
    pub fn box_clear_of_box(&self, lo: Vec2, hi: Vec2, d: f64) -> bool {
        self.box_clear_of_segment(&Segment::new(lo, hi), d)
    }

    /// Whether the segments cross at a single point interior to both.
    pub fn crosses_properly(&self, o: &Segment) -> bool {
        let d1 = orient(self.a, self.b, o.a);
        let d2 = orient(self.a, self.b, o.b);
        let d3 = orient(o.a, o.b, self.a);
        let d4 = orient(o.a, o.b, self.b);
        let tol = EPS * (self.length() + o.length()).max(1.0);
        ((d1 > tol && d2 < -tol) || (d1 < -tol && d2 > tol)) && ((d3 > tol && d4 < -tol) || (d3 < -tol && d4 > tol))
    }

    pub fn distance_to_segment(&self, o: &Segment) -> f64 {
        if self.crosses_properly(o) {
            return 0.0;
        }
        self.distance_to_point(o.a).min(self.distance_to_point(o.b)).min(o.distance_to_point(self.a)).min(o.distance_to_point(self.b))
    }

    /// The stretch where `o` lies on this segment (both collinear within
    /// `EPS`), when it is longer than `EPS`.
    pub fn collinear_overlap(&self, o: &Segment) -> Option<Segment> {
        let d = self.b - self.a;
        let len2 = d.norm_squared();
        if len2 <= 0.0 {
            return None;
        }
        let len = len2.sqrt();
        let off = |p: Vec2| ((p - self.a).x * d.y - (p - self.a).y * d.x).abs() / len;
        if off(o.a) > EPS || off(o.b) > EPS {
            return None;
        }
        let t = |p: Vec2| (p - self.a).dot(&d) / len2;
        let (t0, t1) = {
            let (u, v) = (t(o.a), t(o.b));
            (u.min(v).max(0.0), u.max(v).min(1.0))
        };
        ((t1 - t0) * len > EPS).then(|| Segment::new(self.a + d * t0, self.a + d * t1))
    }

    /// The parts of this segment that no collinear piece of `covers` lies on,
    /// in order from `a` to `b` (pieces of at most `EPS` dropped).
    pub fn uncovered_by(&self, covers: &[Segment]) -> Vec<Segment> {
        let d = self.b - self.a;
        let len2 = d.norm_squared();
        if len2 <= 0.0 {
            return Vec::new();
        }
        let mut covered: Vec<(f64, f64)> = covers
            .iter()
            .filter_map(|w| self.collinear_overlap(w))
            .map(|o| {
                let (u, v) = ((o.a - self.a).dot(&d) / len2, (o.b - self.a).dot(&d) / len2);
                (u.min(v), u.max(v))
            })
            .collect();
        covered.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut out = Vec::new();
        let mut t = 0.0;
        for (u, v) in covered {
            if u > t {
                out.push((t, u));
            }
            t = f64::max(t, v);
        }
        if t < 1.0 {
            out.push((t, 1.0));
        }
        let len = len2.sqrt();
        out.into_iter().filter(|(u, v)| (v - u) * len > EPS).map(|(u, v)| Segment::new(self.a + d * u, self.a + d * v)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Coordinates on a coarse grid with small offsets, so that touching,
    /// collinear and nearly touching segments are common.
    fn coordinate() -> impl Strategy<Value = f64> {
        (-8i32..=8, prop::sample::select(vec![0.0, 1e-9, -1e-9, 5e-8, -5e-8, 1.5e-7, 0.3])).prop_map(|(k, e)| k as f64 * 0.25 + e)
    }

    fn point() -> impl Strategy<Value = Vec2> {
        (coordinate(), coordinate()).prop_map(|(x, y)| Vec2::new(x, y))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4000))]
        /// The bounding-box shortcut never changes the answer of the measure.
        #[test]
        fn intersects_is_the_measure_within_eps(a in point(), b in point(), c in point(), d in point()) {
            let (s, o) = (Segment::new(a, b), Segment::new(c, d));
            prop_assert_eq!(s.intersects(&o), s.distance_to_segment(&o) <= EPS);
        }

        /// A point the box clears is farther than the distance, measured.
        #[test]
        fn box_clear_points_are_clear(a in point(), b in point(), p in point(), d in prop::sample::select(vec![0.0, 0.1, 0.25, 0.5])) {
            let s = Segment::new(a, b);
            if s.box_clear_of(p, d) {
                prop_assert!(s.distance_to_point(p) - d > 0.0);
            }
        }

        /// A segment the boxes clear is farther than the distance, measured.
        #[test]
        fn box_clear_segments_are_clear(a in point(), b in point(), c in point(), e in point(), d in prop::sample::select(vec![0.0, 0.1, 0.25, 0.5])) {
            let (s, o) = (Segment::new(a, b), Segment::new(c, e));
            if s.box_clear_of_segment(&o, d) {
                prop_assert!(s.distance_to_segment(&o) - d > 0.0 && o.distance_to_segment(&s) - d > 0.0);
            }
        }

        /// Every point of a box the segment clears (its corners, its edges'
        /// points, inner points) is a point it clears.
        #[test]
        fn a_cleared_box_clears_its_points(
            a in point(), b in point(), c in point(), e in point(), t in 0.0f64..=1.0, u in 0.0f64..=1.0,
            d in prop::sample::select(vec![0.0, 0.1, 0.25, 0.5])
        ) {
            let s = Segment::new(a, b);
            let (lo, hi) = (c.inf(&e), c.sup(&e));
            if s.box_clear_of_box(lo, hi, d) {
                for p in [lo, hi, Vec2::new(lo.x, hi.y), Vec2::new(hi.x, lo.y), lo + (hi - lo).component_mul(&Vec2::new(t, u))] {
                    let p = p.sup(&lo).inf(&hi);
                    prop_assert!(s.box_clear_of(p, d), "{:?} in {:?}..{:?}", p, lo, hi);
                }
            }
        }
    }

    #[test]
    fn the_box_gap_separates_and_overlaps() {
        let s = Segment::new(Vec2::new(0.0, 0.0), Vec2::new(1.0, 1.0));
        assert!(s.box_gap(&Segment::new(Vec2::new(2.0, 0.0), Vec2::new(3.0, 1.0))) == 1.0);
        assert!(s.box_gap(&Segment::new(Vec2::new(0.5, 0.0), Vec2::new(0.5, 1.0))) < 0.0);
        assert!(s.box_clear_of(Vec2::new(0.5, 2.0), 0.5) && !s.box_clear_of(Vec2::new(0.5, 1.4), 0.5));
    }

    /// A coordinate the box cannot judge (NaN, infinite) clears nothing:
    /// the measure decides, as it would without the shortcut.
    #[test]
    fn a_box_with_a_nan_or_infinite_coordinate_clears_nothing() {
        let s = Segment::new(Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0));
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let far = Segment::new(Vec2::new(5.0, bad), Vec2::new(6.0, 0.0));
            assert!(s.box_gap(&far).is_nan());
            assert!(!s.box_clear_of(Vec2::new(bad, 9.0), 0.5));
            assert_eq!(s.intersects(&far), s.distance_to_segment(&far) <= EPS);
        }
    }
}
