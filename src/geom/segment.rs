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
        (p - self.closest_point(p)).norm()
    }

    /// Whether the two closed segments share at least one point (within EPS).
    pub fn intersects(&self, o: &Segment) -> bool {
        self.distance_to_segment(o) <= EPS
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
