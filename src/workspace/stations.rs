//! Proposed stations: where a region can hold several robots at once and
//! the plan gives it no `stations`, a list of points the report offers to
//! paste, each with the clearance arrival needs (`safety_distance` from the
//! region's edges and every static obstacle, as `capacity` asks of a
//! placement), chosen away from the region's doorways so that robots
//! standing at them leave the way through free.
//!
//! The search: candidate points on a square grid of side `D_s / 4` over the
//! region's bounding box (coarsened so that at most [`MAX_CANDIDATES`] are
//! visited); of the admissible ones that keep the spacing from every point
//! taken so far, the next taken is the one whose smaller distance, to the
//! nearest doorway or to the nearest point taken, is largest (the first in
//! grid order among equals): the list stands away from the doorways and
//! spreads over the space that leaves. The spacing
//! tried is `2 D_s`, then `1.5 D_s`, then `D_s` (robots at stations exactly
//! `D_s` apart hold their barrier rows at zero, so a wider spacing is
//! preferred when the region has room); with the two wider spacings the
//! points also keep `1.5 D_s` from the region's edges and the obstacles
//! ([`CLEAR`]), with the narrowest only the `D_s` that admission asks. Points are rounded to the
//! millimetre, as a user would paste them, and the rounded list is re-checked
//! by `capacity::placement_is_valid`; a list that fails it is not proposed.

use crate::geom::{Polygon, Segment, Vec2};

use super::capacity::placement_is_valid;
use super::Obstacles;

/// The most grid points the search visits.
pub const MAX_CANDIDATES: f64 = 40_000.0;

/// `want` stations for the region `poly`, away from `doorways`, or `None`
/// when no spacing of at least `D_s` fits them.
pub fn propose(poly: &Polygon, obstacles: &Obstacles, ds: f64, want: usize, doorways: &[Segment]) -> Option<Vec<Vec2>> {
    if want == 0 || !(ds > 0.0) {
        return None;
    }
    let (lo, hi) = poly.bbox();
    let size = hi - lo;
    let mut step = ds / 4.0;
    let cells = |s: f64| ((size.x / s).floor() + 1.0) * ((size.y / s).floor() + 1.0);
    while cells(step) > MAX_CANDIDATES {
        step *= 2.0;
    }
    let (nx, ny) = ((size.x / step).floor() as usize, (size.y / step).floor() as usize);
    // Each candidate with its clearance from the region's edges and the obstacles.
    let mut all: Vec<(f64, f64, Vec2)> = Vec::new();
    for i in 0..=nx {
        for j in 0..=ny {
            let p = round_mm(lo + Vec2::new(i as f64 * step, j as f64 * step));
            let clear = poly.boundary_distance(p).min(obstacles.clearance(p));
            if poly.contains_strictly(p) && clear >= ds {
                let away = doorways.iter().map(|d| d.distance_to_point(p)).fold(f64::INFINITY, f64::min);
                all.push((clear, away, p));
            }
        }
    }
    for factor in [2.0_f64, 1.5, 1.0 + 1e-6] {
        let candidates: Vec<(f64, Vec2)> = all.iter().filter(|c| c.0 >= ds * factor.min(CLEAR)).map(|c| (c.1, c.2)).collect();
        let taken = maximin(&candidates, ds * factor, want);
        if taken.len() == want && placement_is_valid(&taken, poly, obstacles, ds) {
            return Some(taken);
        }
    }
    None
}

/// The clearance, in `D_s`, a proposed station keeps from walls where the
/// region has room (module comment): a robot there stands `D_s / 2` beyond
/// its wall rows' boundary, where `dh/dt >= -gamma h^3` still lets it close
/// in on the station, instead of creeping towards a point on that boundary.
const CLEAR: f64 = 1.5;

/// Up to `want` of the candidates `(distance to the doorways, point)`,
/// `spacing` apart, each the one farthest from the doorways and the points
/// already taken (module comment).
fn maximin(candidates: &[(f64, Vec2)], spacing: f64, want: usize) -> Vec<Vec2> {
    // score[k]: min(distance to the doorways, distance to the points taken); NaN once excluded.
    let mut score: Vec<f64> = candidates.iter().map(|c| c.0).collect();
    let mut taken: Vec<Vec2> = Vec::new();
    while taken.len() < want {
        let mut best: Option<usize> = None;
        for k in 0..candidates.len() {
            if score[k].is_nan() {
                continue;
            }
            if best.is_none_or(|b| score[k] > score[b]) {
                best = Some(k);
            }
        }
        let Some(b) = best else { break };
        let p = candidates[b].1;
        taken.push(p);
        for (k, c) in candidates.iter().enumerate() {
            let d = (c.1 - p).norm();
            if d < spacing {
                score[k] = f64::NAN;
            } else if !score[k].is_nan() {
                score[k] = score[k].min(d);
            }
        }
    }
    taken
}

fn round_mm(p: Vec2) -> Vec2 {
    Vec2::new((p.x * 1e3).round() / 1e3, (p.y * 1e3).round() / 1e3)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn room() -> Polygon {
        Polygon::new(vec![Vec2::new(0.0, 0.0), Vec2::new(3.0, 0.0), Vec2::new(3.0, 2.0), Vec2::new(0.0, 2.0)])
    }

    #[test]
    fn proposed_stations_keep_their_clearance_and_stand_away_from_the_doorway() {
        let obstacles = Obstacles { segments: room().edges().collect(), discs: Vec::new() };
        let door = Segment::new(Vec2::new(0.0, 0.8), Vec2::new(0.0, 1.2));
        let ds = 0.3;
        let s = propose(&room(), &obstacles, ds, 4, &[door]).expect("a 3 m x 2 m room holds four robots");
        assert_eq!(s.len(), 4);
        assert!(placement_is_valid(&s, &room(), &obstacles, ds));
        // Two D_s apart and 1.5 D_s from the walls where the room has space, and none within 1.1 m of the door.
        for (i, a) in s.iter().enumerate() {
            assert!(door.distance_to_point(*a) >= 1.1, "station {a:?} is near the doorway");
            assert!(room().boundary_distance(*a) >= CLEAR * ds - 1e-9, "station {a:?} hugs a wall");
            for b in &s[i + 1..] {
                assert!((a - b).norm() >= 2.0 * ds - 1e-9);
            }
        }
        // The same input gives the same list.
        assert_eq!(propose(&room(), &obstacles, ds, 4, &[door]), Some(s));
    }

    #[test]
    fn no_stations_are_proposed_where_the_robots_do_not_fit() {
        let obstacles = Obstacles { segments: room().edges().collect(), discs: Vec::new() };
        assert_eq!(propose(&room(), &obstacles, 0.3, 200, &[]), None);
    }
}
