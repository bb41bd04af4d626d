//! The Chebyshev depth of a robot's feasible input polygon: the largest `t`
//! such that a disc of radius `t` (in input space, m/s) around some `u` lies in
//! every half-plane `a_k . u <= b_k` and the speed box. It is the feasibility
//! margin of the worst-case search: positive when the QP is strictly feasible,
//! negative when it is infeasible (then `-t` is how far every row would have to
//! move, in the rows' own unit-normal scale, to admit an input).
//!
//! Method: the LP `max t  s.t.  a_k . u + ||a_k|| t <= b_k` in `(u, t)`
//! (Boyd and Vandenberghe, Convex Optimization, section 8.5.1). With the box
//! rows the constraint matrix has rank 3 and `t` is bounded above, so the
//! optimum is a vertex: every triple of rows is solved by Cramer's rule and the
//! largest `t` that satisfies all rows is kept (O(m^4), m is small after pruning;
//! a caller that needs only depths below a floor stops earlier,
//! [`chebyshev_depth_below`]).
//! A row with `a = 0` and `b < 0` makes the depth `b` (negative) directly.

// `!(x > y)` is deliberate: NaN candidates are skipped.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::constraints::speed_box_rows;
use super::constraints::Row;
use crate::geom::Vec2;

fn det3(m: [[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// The depth of `{u : rows, |u|_inf <= alpha}`; see the module comment.
pub fn chebyshev_depth(rows: &[Row], alpha: f64) -> f64 {
    chebyshev_depth_below(rows, alpha, f64::INFINITY)
}

/// [`chebyshev_depth`] when it is below `floor`; otherwise some number at
/// least `floor` (the search stops at the first admitted vertex that
/// reaches it). The depth is the largest `t` over the admitted vertices,
/// whatever order they are tried in, so the order is free: the triples
/// with the speed box's rows come first (its rows are the last), because
/// a robot with room around the origin reaches `alpha` on the box's own
/// vertex. Each triple is solved with its rows in increasing order, as
/// the whole search solves it.
pub fn chebyshev_depth_below(rows: &[Row], alpha: f64, floor: f64) -> f64 {
    let (lines, zero_row_bound) = unit_lines(rows, alpha);
    // With a zero row below the floor the answer is that row's bound or less: no early stop.
    let stop_at = if zero_row_bound >= floor { floor } else { f64::INFINITY };
    let m = lines.len();
    let mut best = f64::NEG_INFINITY;
    for k in (0..m).rev() {
        for j in (0..k).rev() {
            for i in (0..j).rev() {
                if let Some(t) = admitted_depth(&lines, [i, j, k], best) {
                    best = t;
                    if best >= stop_at {
                        return best.min(zero_row_bound);
                    }
                }
            }
        }
    }
    best.min(zero_row_bound)
}

/// The depth of the point `u` in `{u : rows, |u|_inf <= alpha}`: the
/// largest `t` with `(u, t)` in the LP of the module comment, the least
/// `(b_k - a_k . u) / ||a_k||` over the rows and the box (a row with
/// `a = 0` gives its `b`). [`chebyshev_depth`] is the largest over all `u`,
/// so it is at least this for every `u`, up to the search's own rounding.
pub fn depth_at(rows: &[Row], alpha: f64, u: Vec2) -> f64 {
    let box_depth = (alpha - u.x.abs()).min(alpha - u.y.abs());
    rows.iter().fold(box_depth, |d, r| {
        let n = r.a.norm();
        d.min(if n > 0.0 { (r.b - r.a.dot(&u)) / n } else { r.b })
    })
}

/// The rows and the speed box as LP lines `[a_x, a_y, 1, b]` over unit
/// normals, and the least `b` of the rows with `a = 0` (infinity without one).
fn unit_lines(rows: &[Row], alpha: f64) -> (Vec<[f64; 4]>, f64) {
    let speed_box = speed_box_rows(alpha);
    let mut zero_row_bound = f64::INFINITY;
    let mut lines = Vec::with_capacity(rows.len() + speed_box.len());
    for r in rows.iter().chain(&speed_box) {
        let n = r.a.norm();
        if n > 0.0 {
            lines.push([r.a.x / n, r.a.y / n, 1.0, r.b / n]);
        } else {
            zero_row_bound = zero_row_bound.min(r.b);
        }
    }
    (lines, zero_row_bound)
}

/// The depth `t` of the vertex of lines `i < j < k` when it is above `best`
/// and the vertex satisfies every line (within a relative 1e-12).
fn admitted_depth(lines: &[[f64; 4]], [i, j, k]: [usize; 3], best: f64) -> Option<f64> {
    let (p, q, r) = (lines[i], lines[j], lines[k]);
    let a = [[p[0], p[1], p[2]], [q[0], q[1], q[2]], [r[0], r[1], r[2]]];
    let d = det3(a);
    if d.abs() < 1e-12 {
        return None;
    }
    let col = |c: usize| {
        let mut m = a;
        m[0][c] = p[3];
        m[1][c] = q[3];
        m[2][c] = r[3];
        det3(m) / d
    };
    // Each coordinate is its own quotient: `t` is tried first.
    let t = col(2);
    if !(t > best) {
        return None;
    }
    let (ux, uy) = (col(0), col(1));
    lines.iter().all(|l| l[0] * ux + l[1] * uy + t <= l[3] + 1e-12 * (1.0 + l[3].abs())).then_some(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::barrier::constraints::RowKind;
    use crate::geom::Vec2;

    fn row(ax: f64, ay: f64, b: f64) -> Row {
        Row { a: Vec2::new(ax, ay), b, kind: RowKind::Wall { segment: 0 } }
    }

    /// The search as it was first written: triples in increasing order, all of them.
    fn forward_depth(rows: &[Row], alpha: f64) -> f64 {
        let (lines, zero_row_bound) = unit_lines(rows, alpha);
        let mut best = f64::NEG_INFINITY;
        for i in 0..lines.len() {
            for j in i + 1..lines.len() {
                for k in j + 1..lines.len() {
                    if let Some(t) = admitted_depth(&lines, [i, j, k], best) {
                        best = t;
                    }
                }
            }
        }
        best.min(zero_row_bound)
    }

    proptest::proptest! {
        /// The reordered search gives the first search's number bit for bit,
        /// and with a floor, that number when it is below the floor and
        /// something at least the floor otherwise.
        #[test]
        fn the_search_order_and_the_floor_change_no_answer(
            raw in proptest::collection::vec((-2.0f64..2.0, -2.0f64..2.0, -1.0f64..1.5), 0..9),
            zero in proptest::option::of(-1.0f64..1.0),
            alpha in 0.05f64..1.0,
            floor in -1.0f64..1.2,
        ) {
            let mut rows: Vec<Row> = raw.iter().map(|&(x, y, b)| row(x, y, b)).collect();
            if let Some(b) = zero {
                rows.push(row(0.0, 0.0, b));
            }
            let full = forward_depth(&rows, alpha);
            proptest::prop_assert_eq!(chebyshev_depth(&rows, alpha).to_bits(), full.to_bits());
            let below = chebyshev_depth_below(&rows, alpha, floor);
            if full < floor {
                proptest::prop_assert_eq!(below.to_bits(), full.to_bits());
            } else {
                proptest::prop_assert!(below >= floor, "{} < floor {}", below, floor);
            }
        }
    }

    proptest::proptest! {
        /// No point lies deeper than the polygon's depth, and a point of
        /// the largest inscribed disc's centre is as deep as it.
        #[test]
        fn a_point_is_never_deeper_than_its_polygon(
            raw in proptest::collection::vec((-2.0f64..2.0, -2.0f64..2.0, -1.0f64..1.5), 0..9),
            alpha in 0.05f64..1.0,
            (ux, uy) in (-1.2f64..1.2, -1.2f64..1.2),
        ) {
            let rows: Vec<Row> = raw.iter().map(|&(x, y, b)| row(x, y, b)).collect();
            let depth = chebyshev_depth(&rows, alpha);
            let at = depth_at(&rows, alpha, Vec2::new(ux, uy));
            proptest::prop_assert!(at <= depth + 1e-9 * (1.0 + depth.abs()), "point {} deeper than {}", at, depth);
        }
    }

    #[test]
    fn the_depth_of_a_point_is_its_distance_to_the_nearest_side() {
        // In the box [-1, 1]^2 cut by u_x <= 0: (-0.5, 0) is 0.5 from both x sides.
        let rows = [row(2.0, 0.0, 0.0)];
        assert!((depth_at(&rows, 1.0, Vec2::new(-0.5, 0.0)) - 0.5).abs() < 1e-15);
        assert!((depth_at(&rows, 1.0, Vec2::new(-0.25, 0.9)) - 0.1).abs() < 1e-12);
        // Outside: negative, by how far the row is crossed.
        assert!((depth_at(&rows, 1.0, Vec2::new(0.3, 0.0)) + 0.3).abs() < 1e-15);
        assert_eq!(depth_at(&[row(0.0, 0.0, -3.0)], 1.0, Vec2::zeros()), -3.0);
    }

    #[test]
    fn box_alone_has_depth_alpha() {
        assert!((chebyshev_depth(&[], 0.2) - 0.2).abs() < 1e-12);
    }

    #[test]
    fn half_box_and_empty_sets() {
        // u_x <= 0 cuts the box [-1,1]^2 into a 1 x 2 rectangle: depth 0.5.
        assert!((chebyshev_depth(&[row(2.0, 0.0, 0.0)], 1.0) - 0.5).abs() < 1e-12);
        // u_x >= 0.5 and u_x <= -0.5: empty, depth -0.5.
        let d = chebyshev_depth(&[row(-1.0, 0.0, -0.5), row(1.0, 0.0, -0.5)], 1.0);
        assert!((d + 0.5).abs() < 1e-12, "{d}");
        assert_eq!(chebyshev_depth(&[row(0.0, 0.0, -3.0)], 1.0), -3.0);
    }
}
