//! Simple polygons: orientation, area, containment, simplicity, triangulation
//! (ear clipping), interior overlap (separating axes on the triangles) and
//! the pole of inaccessibility (the point farthest from the boundary).
//!
//! Predicates are closed (the boundary counts as inside) with tolerance
//! [`EPS`]; "interiors overlap" means an overlap of positive area.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::segment::{orient, Segment};
use super::{Vec2, EPS};

/// A polygon given by its vertices in order (either orientation), without
/// repeating the first vertex at the end. What containment and sampling ask
/// of every point (the bounding box, the signed area, whose sign is the
/// orientation, whether it is convex) is measured once, when it is made; the
/// vertices cannot change after.
#[derive(Clone, Debug, PartialEq)]
pub struct Polygon {
    points: Vec<Vec2>,
    /// Axis-aligned bounding box: (min, max).
    bbox: (Vec2, Vec2),
    convex: bool,
    /// Whether the polygon is an axis-aligned rectangle (4 vertices, every
    /// edge horizontal or vertical and not empty): then its open bounding
    /// box is inside it (see [`Polygon::strictly_inside_raw`]).
    rectangle: bool,
    /// The signed (shoelace) area, summed over the edges in order.
    signed_area: f64,
}

/// Why a vertex list is not a simple polygon.
#[derive(Clone, Debug, PartialEq)]
pub enum NotSimple {
    TooFewVertices(usize),
    ZeroArea,
    RepeatedVertex(usize, usize),
    /// Edges `i` and `j` (edge `i` joins vertex `i` to `i + 1`) intersect.
    EdgesIntersect(usize, usize, Vec2),
}

/// The boundary of `a` (with `b`, whose interior is disjoint from `a`'s)
/// as segments: every stretch of an edge of either polygon that does not lie
/// on an edge of the other, nor on a segment of `covered`. Where `a` and `b`
/// share an edge the stretch is inside the union and left out.
pub fn union_boundary(a: &Polygon, b: Option<&Polygon>, covered: &[Segment]) -> Vec<Segment> {
    let mut out = Vec::new();
    let mut side = |own: &Polygon, other: Option<&Polygon>| {
        let mut covers = covered.to_vec();
        covers.extend(other.into_iter().flat_map(|o| o.edges()));
        for e in own.edges() {
            out.extend(e.uncovered_by(&covers));
        }
    };
    side(a, b);
    if let Some(b) = b {
        side(b, Some(a));
    }
    out
}

/// Whether the closed segment lies in the union of the closed polygons: the
/// segment is cut at every point where it meets any polygon's boundary, and
/// each piece (its ends and its midpoint) must lie in one of them. A convex
/// polygon holding both end points answers at once.
pub fn union_contains_segment(polys: &[&Polygon], s: &Segment) -> bool {
    // A convex polygon that holds both end points holds the segment; two
    // convex ones, one holding each end, hold it when the part of the
    // segment in the first reaches the part in the second (to within 1e-9 m,
    // far inside the EPS the cut-and-test below allows on a boundary).
    // Anything else is decided by the cut-and-test. (Plan regions are
    // simple polygons, which `is_convex` assumes.)
    // Per polygon, whether it is convex and holds each end, each asked once
    // (on the stack for a frame's two regions).
    let (mut small, mut large) = ([(false, false); 4], Vec::new());
    let held: &mut [(bool, bool)] = if polys.len() <= small.len() {
        &mut small[..polys.len()]
    } else {
        large.resize(polys.len(), (false, false));
        &mut large
    };
    for (h, p) in held.iter_mut().zip(polys) {
        let (ca, cb) = (p.contains(s.a), p.contains(s.b));
        let convex = (ca || cb) && p.is_convex();
        if ca && cb && convex {
            return true;
        }
        *h = (ca && convex, cb && convex);
    }
    let held = &*held;
    let with = |end: fn(&(bool, bool)) -> bool| polys.iter().zip(held).filter(move |(_, h)| end(h)).map(|(p, _)| p);
    for pa in with(|h| h.0) {
        for pb in with(|h| h.1) {
            let (out_of_a, into_b) = (pa.convex_exit(s.a, s.b), 1.0 - pb.convex_exit(s.b, s.a));
            if (into_b - out_of_a) * (s.b - s.a).norm() <= 1e-9 {
                return true;
            }
        }
    }
    cut_and_test(polys, s)
}

/// [`union_contains_segment`] without its convex shortcuts.
fn cut_and_test(polys: &[&Polygon], s: &Segment) -> bool {
    let d = s.b - s.a;
    let len2 = d.norm_squared();
    let mut ts = vec![0.0, 1.0];
    if len2 > 0.0 {
        for e in polys.iter().flat_map(|p| p.edges()) {
            for q in [e.a, e.b] {
                if s.distance_to_point(q) <= EPS {
                    ts.push(((q - s.a).dot(&d) / len2).clamp(0.0, 1.0));
                }
            }
            if s.crosses_properly(&e) {
                let p = closest_between(s, &e);
                ts.push(((p - s.a).dot(&d) / len2).clamp(0.0, 1.0));
            }
        }
    }
    ts.sort_by(|a, b| a.total_cmp(b));
    let inside = |p: Vec2| polys.iter().any(|poly| poly.contains(p));
    if !inside(s.a) || !inside(s.b) {
        return false;
    }
    ts.windows(2).all(|w| w[1] - w[0] <= 1e-12 || inside(s.a + d * ((w[0] + w[1]) / 2.0)))
}

impl Polygon {
    pub fn new(points: Vec<Vec2>) -> Self {
        let mut lo = Vec2::new(f64::INFINITY, f64::INFINITY);
        let mut hi = Vec2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
        for p in &points {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let mut out = Polygon { points, bbox: (lo, hi), convex: false, rectangle: false, signed_area: 0.0 };
        out.signed_area = out.vertex_pairs().map(|(a, b)| a.x * b.y - b.x * a.y).sum::<f64>() / 2.0;
        out.convex = out.turns_one_way();
        out.rectangle = out.points.len() == 4
            && lo.x < hi.x
            && lo.y < hi.y
            && out.points.iter().all(|p| (p.x == lo.x || p.x == hi.x) && (p.y == lo.y || p.y == hi.y))
            && out.vertex_pairs().all(|(a, b)| (a.x == b.x) != (a.y == b.y));
        out
    }

    /// The vertices in order.
    pub fn points(&self) -> &[Vec2] {
        &self.points
    }

    /// The edges, the last one closing the polygon.
    pub fn edges(&self) -> impl Iterator<Item = Segment> + '_ {
        self.vertex_pairs().map(|(a, b)| Segment::new(a, b))
    }

    /// Every vertex with the next one, in order, the last with the first
    /// (without a division per vertex, as an index taken modulo would have).
    fn vertex_pairs(&self) -> impl Iterator<Item = (Vec2, Vec2)> + '_ {
        let next = self.points.iter().skip(1).chain(self.points.first());
        self.points.iter().copied().zip(next.copied())
    }

    /// The shoelace area, positive for a counter-clockwise vertex order.
    pub fn signed_area(&self) -> f64 {
        self.signed_area
    }

    pub fn area(&self) -> f64 {
        self.signed_area().abs()
    }

    pub fn perimeter(&self) -> f64 {
        self.edges().map(|e| e.length()).sum()
    }

    /// Axis-aligned bounding box: (min, max).
    pub fn bbox(&self) -> (Vec2, Vec2) {
        self.bbox
    }

    /// Checks that the vertex list is a simple polygon of positive area.
    pub fn check_simple(&self) -> Result<(), NotSimple> {
        let n = self.points.len();
        if n < 3 {
            return Err(NotSimple::TooFewVertices(n));
        }
        for i in 0..n {
            for j in i + 1..n {
                if (self.points[i] - self.points[j]).norm() <= EPS {
                    return Err(NotSimple::RepeatedVertex(i, j));
                }
            }
        }
        let edges: Vec<Segment> = self.edges().collect();
        for i in 0..n {
            for j in i + 1..n {
                let adjacent = j == i + 1 || (i == 0 && j == n - 1);
                if adjacent {
                    // Neighbouring edges share one vertex; they must not fold back onto each other.
                    let (e, f) = if j == i + 1 { (edges[i], edges[j]) } else { (edges[j], edges[i]) };
                    // e.b == f.a: folded when f.b lies on e or e.a lies on f.
                    if e.distance_to_point(f.b) <= EPS || f.distance_to_point(e.a) <= EPS {
                        return Err(NotSimple::EdgesIntersect(i, j, e.b));
                    }
                } else if edges[i].intersects(&edges[j]) {
                    let p = closest_between(&edges[i], &edges[j]);
                    return Err(NotSimple::EdgesIntersect(i, j, p));
                }
            }
        }
        if self.area() <= EPS * EPS {
            return Err(NotSimple::ZeroArea);
        }
        Ok(())
    }

    /// Whether `p` is on the boundary (within EPS). An edge whose bounding
    /// box is farther than that, with room for rounding, is passed without
    /// measuring (`Segment::box_clear_of`): the measure would say the same.
    pub fn on_boundary(&self, p: Vec2) -> bool {
        self.edges().any(|e| !e.box_clear_of(p, EPS) && e.distance_to_point(p) <= EPS)
    }

    /// The crossing-number test alone (ray casting): true inside, either
    /// answer on the boundary. Cheaper than [`Self::contains`]; for sampling.
    ///
    /// An axis-aligned rectangle holds every point of its open bounding box,
    /// and the test says so: the ray from such a point crosses the edge at
    /// `hi.x` (computed as exactly `hi.x`: the edge is vertical) and no
    /// other. So such a point is answered by comparisons, where the test
    /// divides.
    pub fn strictly_inside_raw(&self, p: Vec2) -> bool {
        let (lo, hi) = self.bbox;
        if self.rectangle && lo.x < p.x && p.x < hi.x && lo.y < p.y && p.y < hi.y {
            return true;
        }
        self.crossings_odd(p)
    }

    /// Whether a horizontal ray from `p` crosses the boundary an odd number
    /// of times (the crossing-number test, edge by edge).
    fn crossings_odd(&self, p: Vec2) -> bool {
        let mut inside = false;
        for (a, b) in self.vertex_pairs() {
            if (a.y > p.y) != (b.y > p.y) {
                let x = a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x);
                if p.x < x {
                    inside = !inside;
                }
            }
        }
        inside
    }

    /// Closed containment: inside or on the boundary.
    pub fn contains(&self, p: Vec2) -> bool {
        // A point more than 2 EPS outside the bounding box is neither inside
        // (a horizontal ray from it crosses the boundary an even number of
        // times, or never) nor within EPS of an edge: no need to measure.
        let (lo, hi) = self.bbox();
        let gap = (lo.x - p.x).max(p.x - hi.x).max(lo.y - p.y).max(p.y - hi.y);
        if gap > 2.0 * EPS {
            return false;
        }
        // The cheap crossing test first: the same answer, as either holding suffices.
        self.strictly_inside_raw(p) || self.on_boundary(p)
    }

    /// For a convex polygon holding `p`: the fraction of the way from `p` to
    /// `q` at which the segment leaves it (1 when it does not).
    fn convex_exit(&self, p: Vec2, q: Vec2) -> f64 {
        let d = q - p;
        // 1 for a counter-clockwise vertex order, -1 for clockwise.
        let orientation = if self.signed_area >= 0.0 { 1.0 } else { -1.0 };
        let mut t = 1.0_f64;
        for e in self.edges() {
            let edge = e.b - e.a;
            // Outward normal of a counter-clockwise polygon's edge, flipped for clockwise.
            let n = Vec2::new(edge.y, -edge.x) * orientation;
            let going_out = n.dot(&d);
            if going_out > 0.0 {
                t = t.min((n.dot(&(e.a - p)) / going_out).max(0.0));
            }
        }
        t
    }

    /// Whether the (simple) polygon is convex: every turn between
    /// consecutive edges goes the same way (collinear points allowed).
    pub fn is_convex(&self) -> bool {
        self.convex
    }

    /// Whether every turn between consecutive edges goes the same way.
    fn turns_one_way(&self) -> bool {
        let n = self.points.len();
        let (mut left, mut right) = (false, false);
        for i in 0..n {
            let (a, b, c) = (self.points[i], self.points[(i + 1) % n], self.points[(i + 2) % n]);
            let turn = (b - a).x * (c - b).y - (b - a).y * (c - b).x;
            left |= turn > 0.0;
            right |= turn < 0.0;
        }
        !(left && right)
    }

    /// Open containment: inside and not on the boundary.
    pub fn contains_strictly(&self, p: Vec2) -> bool {
        !self.on_boundary(p) && self.strictly_inside_raw(p)
    }

    /// Distance from `p` to the boundary.
    pub fn boundary_distance(&self, p: Vec2) -> f64 {
        self.edges().map(|e| e.distance_to_point(p)).fold(f64::INFINITY, f64::min)
    }

    /// Distance from `p` to the closed polygon (0 inside).
    pub fn distance_to_point(&self, p: Vec2) -> f64 {
        if self.contains(p) {
            0.0
        } else {
            self.boundary_distance(p)
        }
    }

    /// Distance between two closed simple polygons: 0 when they meet or one
    /// holds the other, else the smallest distance between two edges.
    pub fn distance_to_polygon(&self, other: &Polygon) -> f64 {
        if other.points.first().is_some_and(|&q| self.contains(q)) || self.points.first().is_some_and(|&q| other.contains(q)) {
            return 0.0;
        }
        self.edges().flat_map(|e| other.edges().map(move |f| e.distance_to_segment(&f))).fold(f64::INFINITY, f64::min)
    }

    /// Distance from the closed polygon to the closed segment (0 when they meet).
    pub fn distance_to_segment(&self, s: &Segment) -> f64 {
        if self.contains(s.a) || self.contains(s.b) {
            return 0.0;
        }
        self.edges().map(|e| e.distance_to_segment(s)).fold(f64::INFINITY, f64::min)
    }

    /// Whether the closed segment lies in the closed polygon: the segment is
    /// cut at every point where it meets the boundary and each piece's
    /// midpoint is tested.
    pub fn contains_segment(&self, s: &Segment) -> bool {
        union_contains_segment(&[self], s)
    }

    /// Whether this polygon lies inside `outer` (both simple).
    pub fn inside(&self, outer: &Polygon) -> bool {
        self.edges().all(|e| outer.contains_segment(&e))
    }

    /// Ear-clipping triangulation of a simple polygon (Meisters 1975): n - 2
    /// triangles, O(n^3) worst case, fine for workspace polygons.
    pub fn triangulate(&self) -> Vec<[Vec2; 3]> {
        let mut pts: Vec<Vec2> = self.points.clone();
        if self.signed_area() < 0.0 {
            pts.reverse();
        }
        let mut idx: Vec<usize> = (0..pts.len()).collect();
        let mut out = Vec::new();
        let mut guard = 0;
        while idx.len() > 3 && guard < 10_000 {
            guard += 1;
            let m = idx.len();
            let mut clipped = false;
            for k in 0..m {
                let (ia, ib, ic) = (idx[(k + m - 1) % m], idx[k], idx[(k + 1) % m]);
                let (a, b, c) = (pts[ia], pts[ib], pts[ic]);
                if orient(a, b, c) <= 0.0 {
                    continue;
                }
                let blocked = idx.iter().any(|&j| j != ia && j != ib && j != ic && point_in_triangle(pts[j], a, b, c));
                if !blocked {
                    out.push([a, b, c]);
                    idx.remove(k);
                    clipped = true;
                    break;
                }
            }
            if !clipped {
                // Degenerate input (collinear runs): drop the flattest vertex.
                let k = (0..m)
                    .min_by(|&x, &y| {
                        let f = |k: usize| orient(pts[idx[(k + m - 1) % m]], pts[idx[k]], pts[idx[(k + 1) % m]]).abs();
                        f(x).total_cmp(&f(y))
                    })
                    .unwrap_or(0);
                idx.remove(k);
            }
        }
        if idx.len() == 3 {
            out.push([pts[idx[0]], pts[idx[1]], pts[idx[2]]]);
        }
        out.retain(|t| orient(t[0], t[1], t[2]).abs() > EPS * EPS);
        out
    }

    /// Whether the interiors of two simple polygons overlap in positive area.
    pub fn interiors_overlap(&self, other: &Polygon) -> bool {
        let ta = self.triangulate();
        let tb = other.triangulate();
        ta.iter().any(|x| tb.iter().any(|y| triangles_overlap(x, y)))
    }

    /// The point of the polygon farthest from its boundary, within `precision`
    /// (the pole of inaccessibility; a best-first search over square cells with
    /// an upper bound per cell, after Garcia-Castellanos & Lombardo 2007).
    pub fn pole_of_inaccessibility(&self, precision: f64) -> Vec2 {
        let (lo, hi) = self.bbox();
        let size = (hi - lo).max();
        // A precision below a millionth of the polygon's size buys nothing and
        // would split a long ridge of equally good points into ever more cells.
        let precision = precision.max(size * 1e-6);
        let signed = |p: Vec2| {
            let d = self.boundary_distance(p);
            if self.strictly_inside_raw(p) {
                d
            } else {
                -d
            }
        };
        let mut heap = BinaryHeap::new();
        let h = size / 2.0;
        let mut x = lo.x;
        while x < hi.x {
            let mut y = lo.y;
            while y < hi.y {
                let c = Vec2::new(x + h, y + h);
                heap.push(Cell::new(c, h, signed(c)));
                y += 2.0 * h;
            }
            x += 2.0 * h;
        }
        let centroid = self.centroid();
        let mut best = Cell::new(centroid, 0.0, signed(centroid));
        while let Some(cell) = heap.pop() {
            if cell.d > best.d {
                best = cell.clone();
            }
            if cell.max - best.d <= precision {
                continue;
            }
            let h = cell.h / 2.0;
            for (dx, dy) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
                let c = Vec2::new(cell.c.x + dx * h, cell.c.y + dy * h);
                heap.push(Cell::new(c, h, signed(c)));
            }
        }
        best.c
    }

    /// Area centroid.
    pub fn centroid(&self) -> Vec2 {
        let (mut cx, mut cy, mut a) = (0.0, 0.0, 0.0);
        for (p, q) in self.vertex_pairs() {
            let w = p.x * q.y - q.x * p.y;
            a += w;
            cx += (p.x + q.x) * w;
            cy += (p.y + q.y) * w;
        }
        if a.abs() < 1e-300 {
            return self.points.first().copied().unwrap_or_else(Vec2::zeros);
        }
        Vec2::new(cx / (3.0 * a), cy / (3.0 * a))
    }
}

#[derive(Clone)]
struct Cell {
    c: Vec2,
    h: f64,
    d: f64,
    max: f64,
}

impl Cell {
    fn new(c: Vec2, h: f64, d: f64) -> Self {
        Cell { c, h, d, max: d + h * std::f64::consts::SQRT_2 }
    }
}

impl PartialEq for Cell {
    fn eq(&self, o: &Self) -> bool {
        self.max == o.max
    }
}
impl Eq for Cell {}
impl PartialOrd for Cell {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Cell {
    fn cmp(&self, o: &Self) -> Ordering {
        self.max.total_cmp(&o.max).then_with(|| o.c.x.total_cmp(&self.c.x)).then_with(|| o.c.y.total_cmp(&self.c.y))
    }
}

/// A point where two intersecting segments meet (or their closest pair's midpoint).
fn closest_between(s: &Segment, t: &Segment) -> Vec2 {
    let cands = [(s.a, t.closest_point(s.a)), (s.b, t.closest_point(s.b)), (s.closest_point(t.a), t.a), (s.closest_point(t.b), t.b)];
    if s.crosses_properly(t) {
        let d1 = orient(t.a, t.b, s.a);
        let d2 = orient(t.a, t.b, s.b);
        let u = d1 / (d1 - d2);
        return s.a + (s.b - s.a) * u;
    }
    let (p, q) = cands.iter().min_by(|x, y| (x.0 - x.1).norm().total_cmp(&(y.0 - y.1).norm())).copied().unwrap_or((s.a, t.a));
    (p + q) / 2.0
}

fn point_in_triangle(p: Vec2, a: Vec2, b: Vec2, c: Vec2) -> bool {
    orient(a, b, p) >= -EPS && orient(b, c, p) >= -EPS && orient(c, a, p) >= -EPS
}

/// Separating axis test on two triangles: true when their interiors overlap
/// by more than EPS along every edge normal.
fn triangles_overlap(x: &[Vec2; 3], y: &[Vec2; 3]) -> bool {
    for tri in [x, y] {
        for k in 0..3 {
            let e = tri[(k + 1) % 3] - tri[k];
            let n = Vec2::new(-e.y, e.x);
            let len = n.norm();
            if len <= 0.0 {
                continue;
            }
            let n = n / len;
            let proj = |t: &[Vec2; 3]| {
                let v = t.map(|p| p.dot(&n));
                (v[0].min(v[1]).min(v[2]), v[0].max(v[1]).max(v[2]))
            };
            let (a0, a1) = proj(x);
            let (b0, b1) = proj(y);
            if a1.min(b1) - a0.max(b0) <= EPS {
                return false;
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn poly(p: &[(f64, f64)]) -> Polygon {
        Polygon::new(p.iter().map(|&(x, y)| Vec2::new(x, y)).collect())
    }

    fn square(x: f64, y: f64, s: f64) -> Polygon {
        poly(&[(x, y), (x + s, y), (x + s, y + s), (x, y + s)])
    }

    /// The convex shortcuts of `union_contains_segment` agree with the
    /// cut-and-test on random segments: two rooms side by side (one
    /// clockwise), a room and a corridor meeting in an L, overlapping ones.
    #[test]
    fn the_convex_shortcuts_agree_with_the_cut_and_test() {
        use rand::{Rng, SeedableRng};
        let rect = |x0: f64, y0: f64, x1: f64, y1: f64| {
            Polygon::new(vec![Vec2::new(x0, y0), Vec2::new(x1, y0), Vec2::new(x1, y1), Vec2::new(x0, y1)])
        };
        let cw = |p: Polygon| Polygon::new(p.points.iter().rev().copied().collect());
        let pairs = [
            (rect(0.0, 0.0, 2.0, 2.0), cw(rect(2.0, 0.0, 4.0, 2.0))),
            (rect(0.0, 0.0, 2.0, 2.0), rect(2.0, 1.5, 5.0, 2.0)),
            (rect(0.0, 0.0, 2.0, 2.0), rect(1.0, 1.0, 3.0, 3.0)),
        ];
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let (mut inside, mut outside) = (0, 0);
        for (a, b) in &pairs {
            for _ in 0..4000 {
                let p = Vec2::new(rng.gen_range(-0.5..5.5), rng.gen_range(-0.5..3.5));
                let q = Vec2::new(rng.gen_range(-0.5..5.5), rng.gen_range(-0.5..3.5));
                let seg = Segment::new(p, q);
                let fast = union_contains_segment(&[a, b], &seg);
                assert_eq!(fast, cut_and_test(&[a, b], &seg), "{p} {q}");
                if fast {
                    inside += 1
                } else {
                    outside += 1
                }
            }
        }
        assert!(inside > 500 && outside > 500, "{inside} {outside}");
    }

    #[test]
    fn bowtie_is_not_simple() {
        let p = poly(&[(0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0)]);
        assert!(matches!(p.check_simple(), Err(NotSimple::EdgesIntersect(0, 2, _))));
        assert!(square(0.0, 0.0, 1.0).check_simple().is_ok());
        assert!(matches!(poly(&[(0.0, 0.0), (1.0, 0.0)]).check_simple(), Err(NotSimple::TooFewVertices(2))));
        assert!(poly(&[(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)]).check_simple().is_err());
    }

    #[test]
    fn touching_squares_do_not_overlap_but_shifted_ones_do() {
        let a = square(0.0, 0.0, 1.0);
        assert!(!a.interiors_overlap(&square(1.0, 0.0, 1.0)));
        assert!(!a.interiors_overlap(&square(1.0, 1.0, 1.0)));
        assert!(a.interiors_overlap(&square(0.5, 0.5, 1.0)));
        assert!(a.interiors_overlap(&a.clone()));
        assert!(a.interiors_overlap(&square(0.25, 0.25, 0.5)));
    }

    #[test]
    fn nonconvex_containment_cuts_segments_at_the_boundary() {
        // A U shape: the segment across the notch leaves the polygon.
        let u = poly(&[(0.0, 0.0), (3.0, 0.0), (3.0, 3.0), (2.0, 3.0), (2.0, 1.0), (1.0, 1.0), (1.0, 3.0), (0.0, 3.0)]);
        assert!(u.check_simple().is_ok());
        assert!(!u.contains_segment(&Segment::new(Vec2::new(0.5, 2.0), Vec2::new(2.5, 2.0))));
        assert!(u.contains_segment(&Segment::new(Vec2::new(0.5, 0.5), Vec2::new(2.5, 0.5))));
        assert!(!square(0.5, 1.5, 2.0).inside(&u));
        assert!(square(0.0, 0.0, 1.0).inside(&u));
    }

    #[test]
    fn pole_of_a_rectangle_is_its_centre() {
        let r = poly(&[(0.0, 0.0), (4.0, 0.0), (4.0, 1.0), (0.0, 1.0)]);
        let p = r.pole_of_inaccessibility(1e-4);
        assert!((r.boundary_distance(p) - 0.5).abs() < 1e-3);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(128))]

        /// An axis-aligned rectangle, in either orientation and from any
        /// vertex, answers `strictly_inside_raw` and `contains` as the
        /// crossing test (and the boundary test) do, inside, outside and on its edges and corners; a
        /// rectangle turned a little is not taken for one.
        #[test]
        fn a_rectangle_contains_what_the_crossing_test_says(
            x0 in -5.0f64..5.0, y0 in -5.0f64..5.0, w in 0.01f64..4.0, h in 0.01f64..4.0,
            start in 0usize..4, clockwise in proptest::bool::ANY,
            points in proptest::collection::vec((-0.2f64..1.2, -0.2f64..1.2, 0usize..4), 64)
        ) {
            let mut corners = vec![Vec2::new(x0, y0), Vec2::new(x0 + w, y0), Vec2::new(x0 + w, y0 + h), Vec2::new(x0, y0 + h)];
            if clockwise {
                corners.reverse();
            }
            corners.rotate_left(start);
            let r = Polygon::new(corners.clone());
            prop_assert!(r.rectangle);
            let (lo, hi) = r.bbox();
            for (u, v, snap) in points {
                // Some points exactly on an edge's line or at a corner.
                let mut p = Vec2::new(lo.x + u * (hi.x - lo.x), lo.y + v * (hi.y - lo.y));
                match snap {
                    1 => p.x = lo.x,
                    2 => p.y = hi.y,
                    3 => p = corners[start % 4],
                    _ => {}
                }
                prop_assert_eq!(r.strictly_inside_raw(p), r.crossings_odd(p), "{:?} in {:?}", p, corners);
                prop_assert_eq!(r.contains(p), r.crossings_odd(p) || r.on_boundary(p), "{:?} in {:?}", p, corners);
            }
            let turned = Polygon::new(vec![corners[0], corners[1], corners[2] + Vec2::new(1e-3, 0.0), corners[3]]);
            prop_assert!(!turned.rectangle);
        }

        /// A star-shaped polygon from sorted angles is simple; its triangles cover its area.
        #[test]
        fn star_polygons_are_simple_and_triangulate_exactly(
            radii in proptest::collection::vec(0.5f64..2.0, 3..12)
        ) {
            let n = radii.len();
            let p = Polygon::new((0..n).map(|k| {
                let t = k as f64 / n as f64 * std::f64::consts::TAU;
                Vec2::new(radii[k] * t.cos(), radii[k] * t.sin())
            }).collect());
            prop_assert!(p.check_simple().is_ok());
            let tri_area: f64 = p.triangulate().iter().map(|t| orient(t[0], t[1], t[2]).abs() / 2.0).sum();
            prop_assert!((tri_area - p.area()).abs() < 1e-9);
            prop_assert!(p.contains(Vec2::zeros()));
            prop_assert!(p.interiors_overlap(&p));
        }

        /// The bounding-box shortcut gives the measured answer, near the
        /// boundary and far from it, for convex and non-convex polygons.
        #[test]
        fn containment_with_the_box_shortcut_is_the_measured_one(
            radii in proptest::collection::vec(0.5f64..2.0, 3..9),
            x in -2.5f64..2.5,
            y in -2.5f64..2.5,
            snap in 0usize..4,
        ) {
            let n = radii.len();
            let p = Polygon::new((0..n).map(|k| {
                let t = k as f64 / n as f64 * std::f64::consts::TAU;
                Vec2::new(radii[k] * t.cos(), radii[k] * t.sin())
            }).collect());
            let (lo, hi) = p.bbox();
            // Points exactly at, or EPS-close to, the box's sides as well as anywhere.
            let q = match snap {
                0 => Vec2::new(x, y),
                1 => Vec2::new(hi.x + 1.5 * EPS, y),
                2 => Vec2::new(x, lo.y - 2.5 * EPS),
                _ => Vec2::new(lo.x - 1e-12, y),
            };
            let measured = p.strictly_inside_raw(q) || p.on_boundary(q);
            prop_assert_eq!(p.contains(q), measured);
        }

        /// Reversing the orientation changes no predicate.
        #[test]
        fn predicates_ignore_orientation(x in -2.0f64..2.0, y in -2.0f64..2.0) {
            let a = square(0.0, 0.0, 1.0);
            let b = Polygon::new(a.points.iter().rev().copied().collect());
            let q = Vec2::new(x, y);
            prop_assert_eq!(a.contains(q), b.contains(q));
            prop_assert_eq!(a.interiors_overlap(&square(x, y, 1.0)), b.interiors_overlap(&square(x, y, 1.0)));
        }

        /// Two axis-aligned squares overlap exactly when their intervals overlap on both axes.
        #[test]
        fn square_overlap_matches_interval_arithmetic(x in -2.0f64..2.0, y in -2.0f64..2.0, s in 0.1f64..2.0) {
            let a = square(0.0, 0.0, 1.0);
            let b = square(x, y, s);
            let ox = (1.0f64).min(x + s) - (0.0f64).max(x);
            let oy = (1.0f64).min(y + s) - (0.0f64).max(y);
            prop_assume!(ox.abs() > 1e-6 && oy.abs() > 1e-6);
            prop_assert_eq!(a.interiors_overlap(&b), ox > 0.0 && oy > 0.0);
        }
    }
}
