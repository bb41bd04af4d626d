//! Which robot drives to which station: the assignment of least total
//! Euclidean distance (docs/plan-format.md, "Stations").
//!
//! Why the least total distance and not, say, each robot in turn taking the
//! nearest free station: in a matching of least total length no two of the
//! straight ways cross (if `a -> s` and `b -> t` crossed, `a -> t` and
//! `b -> s` would be shorter by the triangle inequality), so robots of one
//! group do not drive through each other on their way to their stations,
//! which is where the greedy rule knotted crowds of sixteen robots.
//!
//! The algorithm is the Hungarian method with row and column potentials
//! (Kuhn 1955; Munkres 1957), `O(n^2 m)` for `n` rows and `m >= n`
//! columns, on plain `f64` costs: the same input gives the same matching.
//! When there are fewer columns than rows the problem is solved transposed
//! and the rows left over get none.
//!
//! Edge: plain data in, plain data out.

use crate::geom::Vec2;

/// For each of `from` (robots), the index into `to` (stations) it is
/// assigned, so that the sum of the distances is least; `None` for the
/// robots left over when there are fewer stations than robots.
pub fn least_total_distance(from: &[Vec2], to: &[Vec2]) -> Vec<Option<usize>> {
    let cost = |i: usize, j: usize| (from[i] - to[j]).norm();
    if from.len() <= to.len() {
        hungarian(from.len(), to.len(), &cost).into_iter().map(Some).collect()
    } else {
        let by_station = hungarian(to.len(), from.len(), &|j, i| cost(i, j));
        let mut out = vec![None; from.len()];
        for (j, i) in by_station.into_iter().enumerate() {
            out[i] = Some(j);
        }
        out
    }
}

/// The column of each of `n` rows in a least-cost assignment into `m >= n`
/// columns (module comment).
fn hungarian(n: usize, m: usize, cost: &dyn Fn(usize, usize) -> f64) -> Vec<usize> {
    debug_assert!(n <= m);
    // 1-based arrays with a virtual column 0, as the method is usually stated.
    let mut u = vec![0.0; n + 1];
    let mut v = vec![0.0; m + 1];
    let mut row_of = vec![0usize; m + 1];
    let mut way = vec![0usize; m + 1];
    for i in 1..=n {
        row_of[0] = i;
        let mut j0 = 0;
        let mut min = vec![f64::INFINITY; m + 1];
        let mut used = vec![false; m + 1];
        loop {
            used[j0] = true;
            let i0 = row_of[j0];
            let (mut delta, mut j1) = (f64::INFINITY, 0);
            for j in 1..=m {
                if used[j] {
                    continue;
                }
                let reduced = cost(i0 - 1, j - 1) - u[i0] - v[j];
                if reduced < min[j] {
                    min[j] = reduced;
                    way[j] = j0;
                }
                if min[j] < delta {
                    delta = min[j];
                    j1 = j;
                }
            }
            for j in 0..=m {
                if used[j] {
                    u[row_of[j]] += delta;
                    v[j] -= delta;
                } else {
                    min[j] -= delta;
                }
            }
            j0 = j1;
            if row_of[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            row_of[j0] = row_of[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut col = vec![0; n];
    for j in 1..=m {
        if row_of[j] > 0 {
            col[row_of[j] - 1] = j - 1;
        }
    }
    col
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Segment;
    use proptest::prelude::*;

    fn total(from: &[Vec2], to: &[Vec2], a: &[Option<usize>]) -> f64 {
        a.iter().enumerate().filter_map(|(i, j)| j.map(|j| (from[i] - to[j]).norm())).sum()
    }

    /// The least total over every injective assignment, by enumeration.
    fn brute(from: &[Vec2], to: &[Vec2]) -> f64 {
        fn go(i: usize, from: &[Vec2], to: &[Vec2], used: &mut Vec<bool>, left: usize) -> f64 {
            if i == from.len() {
                return 0.0;
            }
            let mut best = f64::INFINITY;
            // A robot may go without a station only when there are too few for the rest.
            if from.len() - i > left {
                best = go(i + 1, from, to, used, left);
            }
            for j in 0..to.len() {
                if !used[j] {
                    used[j] = true;
                    best = best.min((from[i] - to[j]).norm() + go(i + 1, from, to, used, left - 1));
                    used[j] = false;
                }
            }
            best
        }
        go(0, from, to, &mut vec![false; to.len()], to.len())
    }

    fn points(max: usize) -> impl Strategy<Value = Vec<Vec2>> {
        prop::collection::vec((0.0..10.0f64, 0.0..10.0f64).prop_map(|(x, y)| Vec2::new(x, y)), 1..=max)
    }

    proptest! {
        #[test]
        fn the_assignment_is_injective_least_and_never_crosses(from in points(6), to in points(6)) {
            let a = least_total_distance(&from, &to);
            prop_assert_eq!(a.len(), from.len());
            let given: Vec<usize> = a.iter().flatten().copied().collect();
            prop_assert_eq!(given.len(), from.len().min(to.len()));
            let mut sorted = given.clone();
            sorted.sort_unstable();
            sorted.dedup();
            prop_assert_eq!(sorted.len(), given.len());
            prop_assert!((total(&from, &to, &a) - brute(&from, &to)).abs() <= 1e-9);
            // No two ways cross (strictly: random points are in general position).
            let ways: Vec<Segment> = a.iter().enumerate().filter_map(|(i, j)| j.map(|j| Segment::new(from[i], to[j]))).collect();
            for (k, s) in ways.iter().enumerate() {
                for t in &ways[k + 1..] {
                    let shared = [s.a, s.b].iter().any(|p| *p == t.a || *p == t.b);
                    prop_assert!(shared || !s.intersects(t), "{:?} crosses {:?}", s, t);
                }
            }
        }
    }

    #[test]
    fn crossing_ways_are_uncrossed() {
        // The greedy rule (robot 0 first takes its nearest) costs 3.88 m in all; the least is 3.57 m.
        let from = [Vec2::new(0.0, 0.0), Vec2::new(0.0, 1.0)];
        let to = [Vec2::new(0.4, 0.6), Vec2::new(3.0, 0.0)];
        assert_eq!(least_total_distance(&from, &to), vec![Some(1), Some(0)]);
    }
}
