//! Worst-case search: structured configurations where the
//! barrier constraints are tightest, then a local search that minimizes each
//! property's margin (see `configuration`) from the worst starts.
//!
//! Structured cases, built from base configurations of every move (one robot
//! of the moving group is the focus; everything else stays as sampled):
//! - `wall-pin`: the focus robot on `h = 0` of each of its nearest wall or
//!   virtual-wall segments;
//! - `wall-pin+obstacles`: the same, with every dynamic obstacle on `h = 0`
//!   of the robot heading straight in from the open side (fanned out at
//!   multiples of 50 degrees when there are several);
//! - `wall-pin+neighbour`: the same, with the nearest other robot on `h = 0`;
//! - `surrounded`: the focus robot where it was, the obstacles on `h = 0`
//!   evenly around it (two obstacles: opposite sides);
//! - `vertex` and `corner`: the focus robot at `D_s` from a segment endpoint
//!   (polygon vertices, reflex corners) in 12 directions, and at the point
//!   `D_s` from both segments of every corner;
//! - `wall-before-goal`: the focus robot at the foot of the perpendicular from
//!   its goal onto each wall segment, `D_s` out on its own side (point Q of
//!   Fig. 4(a) of the reference), the one-robot-one-wall deadlock.
//!
//! A case that breaks a placement rule is dropped (it is not reachable).
//!
//! Local search: for every property, from the worst few structured or sampled
//! configurations, a seeded random descent: move the worst robot, its nearest
//! neighbour or an obstacle by a Gaussian step whose scale shrinks
//! geometrically, keep the move when the configuration stays valid and the
//! margin drops; stop at a violation. A search that finds nothing proves
//! nothing: its results are evidence beside the sampled bound, and only a
//! re-checked violation becomes an obligation (`crate::verify::barrier`).
//!
//! Determinism: all randomness comes from `campaign::rng_for` streams with
//! the top bit set, and rayon results are collected in input order.

use super::campaign::{place, rng_for};
use super::configuration::{evaluate, Config, Property, PropertyStatus, TeamModel};
use super::controller::{Frame, Solver};
use crate::geom::{Segment, Vec2};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

#[derive(Clone, Copy, Debug)]
pub struct SearchSettings {
    pub seed: u64,
    pub team_index: usize,
    pub bases_per_move: usize,
    pub starts_per_property: usize,
    pub iterations: usize,
    pub max_attempts: usize,
}

/// The worst configuration the search saw for one property.
#[derive(Clone, Debug, PartialEq)]
pub struct Finding {
    pub margin: f64,
    pub status: PropertyStatus,
    pub origin: String,
    pub config: Config,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SearchResult {
    pub structured_cases: u64,
    pub evaluations: u64,
    /// Per property (certificate order): the worst finding, if anything was checked.
    pub worst: Vec<Option<Finding>>,
    /// Structured or searched configurations with a stopped robot whose goal is behind a wall.
    pub stopped_behind_wall: Vec<Config>,
}

const SEARCH_STREAM: u64 = 1 << 63;

fn rot(v: Vec2, deg: f64) -> Vec2 {
    let (s, c) = deg.to_radians().sin_cos();
    Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

fn unit(v: Vec2) -> Option<Vec2> {
    let n = v.norm();
    (n > 1e-12).then(|| v / n)
}

/// The structured cases built from one base configuration.
pub fn structured_cases(model: &TeamModel, base: &Config) -> Vec<(String, Config)> {
    let g = model.moves[base.move_index].group;
    let Some(focus) = model.roster.first_robot(g) else {
        return Vec::new();
    };
    let frame = model.compiled.frame(base.occupancy[g]);
    let segs: Vec<Segment> = model.compiled.walls.iter().chain(&frame.virtual_walls).copied().collect();
    // A hair above h = 0, so that rounding for the certificate (9 digits) keeps the case valid.
    let ds = model.compiled.params.safety_distance * (1.0 + 1e-6);
    let cb = CaseBase { model, base, focus, p0: base.robots[focus], ds, frame: &frame, segs };
    let mut out: Vec<(String, Config)> = Vec::new();
    let pins = cb.wall_pins();
    cb.walls_before_goal(&mut out);
    for (p, n) in &pins {
        cb.pinned(*p, *n, &mut out);
    }
    cb.surrounded(&mut out);
    cb.vertices_and_corners(&mut out);
    out.retain(|(_, c)| model.valid(c));
    out
}

/// What the structured cases of one base configuration are built from: its
/// focus robot (of the moving group) and the walls of its frame.
struct CaseBase<'a> {
    model: &'a TeamModel,
    base: &'a Config,
    focus: usize,
    /// The focus robot's sampled position.
    p0: Vec2,
    ds: f64,
    frame: &'a Frame,
    /// The plan's walls, then the frame's virtual walls.
    segs: Vec<Segment>,
}

impl CaseBase<'_> {
    /// The base with the focus robot moved to `p`.
    fn with_robot(&self, p: Vec2) -> Config {
        let mut c = self.base.clone();
        c.robots[self.focus] = p;
        c
    }

    /// The focus robot's pins on `h = 0` of its three nearest segments, each
    /// with the segment's outward normal towards it.
    fn wall_pins(&self) -> Vec<(Vec2, Vec2)> {
        let p0 = self.p0;
        let mut by_dist: Vec<(f64, usize)> = self.segs.iter().enumerate().map(|(k, s)| (s.distance_to_point(p0), k)).collect();
        by_dist.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut pins: Vec<(Vec2, Vec2)> = Vec::new();
        for &(_, k) in by_dist.iter().take(3) {
            let c = self.segs[k].closest_point(p0);
            if let Some(n) = unit(p0 - c) {
                pins.push((c + n * self.ds, n));
            }
        }
        pins
    }

    /// `wall-before-goal`: the foot of the perpendicular from the goal onto
    /// each wall (point Q), `D_s` out on the far side from the goal.
    fn walls_before_goal(&self, out: &mut Vec<(String, Config)>) {
        for (s, &goal) in self.model.compiled.walls.iter().flat_map(|s| self.frame.targets.iter().map(move |g| (s, g))) {
            let c = s.closest_point(goal);
            let d = s.b - s.a;
            let t = (c - s.a).dot(&d) / d.norm_squared().max(1e-300);
            if !(1e-9..1.0 - 1e-9).contains(&t) {
                continue;
            }
            if let Some(n) = unit(Vec2::new(-d.y, d.x)) {
                for n in [n, -n] {
                    let q = c + n * self.ds;
                    // Q is on the far side of the wall from the goal.
                    if (goal - c).dot(&n) < 0.0 {
                        out.push(("wall-before-goal".into(), self.with_robot(q)));
                    }
                }
            }
        }
    }

    /// `wall-pin` at `p` (normal `n`), with the obstacles fanned out on
    /// `h = 0` from the open side, and with the nearest other robot on `h = 0`.
    fn pinned(&self, p: Vec2, n: Vec2, out: &mut Vec<(String, Config)>) {
        let (ds, m) = (self.ds, self.model.compiled.obstacles.len());
        out.push(("wall-pin".into(), self.with_robot(p)));
        if m > 0 {
            let mut c = self.with_robot(p);
            for j in 0..m {
                let k = (j as f64 / 2.0).ceil() * if j % 2 == 1 { 1.0 } else { -1.0 };
                c.obstacles[j] = p + rot(n, 50.0 * k) * ds;
            }
            out.push(("wall-pin+obstacles".into(), c));
        }
        let robots = &self.base.robots;
        let nearest =
            (0..robots.len()).filter(|&j| j != self.focus).min_by(|&a, &b| (robots[a] - p).norm().total_cmp(&(robots[b] - p).norm()));
        if let Some(j) = nearest {
            for deg in [0.0, 60.0, -60.0] {
                let mut c = self.with_robot(p);
                c.robots[j] = p + rot(n, deg) * ds;
                out.push(("wall-pin+neighbour".into(), c));
            }
        }
    }

    /// `surrounded`: the obstacles on `h = 0` evenly around the focus robot,
    /// at four starting angles.
    fn surrounded(&self, out: &mut Vec<(String, Config)>) {
        let m = self.model.compiled.obstacles.len();
        if m == 0 {
            return;
        }
        for start in [0.0, 45.0, 90.0, 135.0] {
            let mut c = self.base.clone();
            for j in 0..m {
                c.obstacles[j] = self.p0 + rot(Vec2::new(1.0, 0.0), start + 360.0 * j as f64 / m as f64) * self.ds;
            }
            out.push(("surrounded".into(), c));
        }
    }

    /// `vertex` and `corner`: vertices and corners near the focus robot's
    /// frame, the robot `D_s` from the vertex in 12 directions and `D_s` from
    /// both segments of each corner.
    fn vertices_and_corners(&self, out: &mut Vec<(String, Config)>) {
        let ds = self.ds;
        let mut ends: Vec<Vec2> = self.segs.iter().flat_map(|s| [s.a, s.b]).collect();
        ends.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
        ends.dedup_by(|a, b| (*a - *b).norm() <= 1e-12);
        for v in ends {
            if !self.frame.area.iter().any(|a| a.boundary_distance(v) <= 2.0 * ds || a.contains(v)) {
                continue;
            }
            for k in 0..12 {
                out.push(("vertex".into(), self.with_robot(v + rot(Vec2::new(ds, 0.0), 30.0 * k as f64 + 15.0))));
            }
            let dirs: Vec<Vec2> = self
                .segs
                .iter()
                .filter_map(|s| {
                    if (s.a - v).norm() <= 1e-12 {
                        unit(s.b - v)
                    } else if (s.b - v).norm() <= 1e-12 {
                        unit(s.a - v)
                    } else {
                        None
                    }
                })
                .collect();
            for a in 0..dirs.len() {
                for b in a + 1..dirs.len() {
                    let cos = dirs[a].dot(&dirs[b]).clamp(-1.0, 1.0);
                    let half = cos.acos() / 2.0;
                    if let Some(bis) = unit(dirs[a] + dirs[b]) {
                        if half.sin() > 1e-6 {
                            out.push(("corner".into(), self.with_robot(v + bis * (ds / half.sin()))));
                            out.push(("corner".into(), self.with_robot(v - bis * ds)));
                        }
                    }
                }
            }
        }
    }
}

/// Whether a result `(margin, status)` is worse than the current finding:
/// a failure beats any non-failure, then the smaller margin wins.
fn worse_than(current: &Option<Finding>, margin: f64, status: PropertyStatus) -> bool {
    // A property that holds with no margin to show (the fallback did not run) is no finding.
    if status == PropertyStatus::NotChecked || (status == PropertyStatus::Holds && !margin.is_finite()) {
        return false;
    }
    match current {
        None => true,
        Some(f) => {
            let (new_fails, old_fails) = (status == PropertyStatus::Fails, f.status == PropertyStatus::Fails);
            (new_fails && !old_fails) || (new_fails == old_fails && margin < f.margin)
        }
    }
}

fn descend(model: &TeamModel, start: &Config, prop: usize, rng: &mut ChaCha8Rng, iterations: usize) -> (Config, f64, PropertyStatus, u64) {
    let mut cur = start.clone();
    let e = evaluate(model, &cur, Solver::Primary);
    let mut best = e.checks[prop].margin;
    let mut status = e.checks[prop].status;
    let mut focus = e.checks[prop].robot;
    let mut evals = 1;
    for it in 0..iterations {
        if status == PropertyStatus::Fails {
            break;
        }
        let sigma = 0.05 * 0.95f64.powi(it as i32);
        let mut next = cur.clone();
        let n = next.robots.len();
        let m = next.obstacles.len();
        let pick = rng.gen_range(0..3);
        let step = Vec2::new(rng.gen::<f64>() - 0.5, rng.gen::<f64>() - 0.5) * (2.0 * sigma);
        match (pick, focus) {
            (0, Some(i)) if i < n => next.robots[i] += step,
            (1, Some(i)) if i < n && n > 1 => {
                let p = next.robots[i];
                let j = (0..n)
                    .filter(|&j| j != i)
                    .min_by(|&a, &b| (next.robots[a] - p).norm().total_cmp(&(next.robots[b] - p).norm()))
                    .unwrap_or(i);
                next.robots[j] += step;
            }
            _ if m > 0 => {
                let j = rng.gen_range(0..m);
                next.obstacles[j] += step;
            }
            _ if n > 0 => {
                let i = rng.gen_range(0..n);
                next.robots[i] += step;
            }
            _ => break,
        }
        if !model.valid(&next) {
            continue;
        }
        let e = evaluate(model, &next, Solver::Primary);
        evals += 1;
        let ch = e.checks[prop];
        if ch.status != PropertyStatus::NotChecked && (ch.margin < best || ch.status == PropertyStatus::Fails) {
            best = ch.margin;
            status = ch.status;
            focus = ch.robot;
            cur = next;
        }
    }
    (cur, best, status, evals)
}

/// Up to `bases_per_move` sampled base configurations per move (at most
/// four times as many placements tried), a placement under another move
/// forced onto this one.
fn base_configs(model: &TeamModel, s: &SearchSettings) -> Vec<Config> {
    let mut bases = Vec::new();
    for mv in 0..model.moves.len() {
        let mut rng = rng_for(s.seed, s.team_index, SEARCH_STREAM | (mv as u64) << 20);
        let mut got = 0;
        for _ in 0..4 * s.bases_per_move {
            if got == s.bases_per_move {
                break;
            }
            if let Some(c) = place(model, &mut rng, s.max_attempts) {
                if c.move_index == mv || model.moves.len() == 1 {
                    got += 1;
                    bases.push(c);
                } else {
                    // Force the move: re-place under this move only.
                    let mut c = c;
                    c.move_index = mv;
                    if model.moves[mv].occupancies.is_none() {
                        c.occupancy[model.moves[mv].group] = model.move_pair(mv);
                    } else if let Some(o) = model.moves[mv].occupancies.as_ref().and_then(|v| v.first()) {
                        // The team's own groups; the other teams' stay as sampled.
                        c.occupancy[..o.len()].clone_from_slice(o);
                    }
                    if model.valid(&c) {
                        got += 1;
                        bases.push(c);
                    }
                }
            }
        }
    }
    bases
}

/// The local search's starts, as (property, start number, configuration):
/// per property the `per_property` worst structured cases (by their
/// margins `evals`), then as many of the worst sampled ones.
fn search_starts(
    cases: &[(String, Config)],
    evals: &[[(f64, PropertyStatus); Property::COUNT]],
    sampled_worst: &[Vec<Config>],
    per_property: usize,
) -> Vec<(usize, usize, Config)> {
    let mut jobs: Vec<(usize, usize, Config)> = Vec::new();
    #[allow(clippy::needless_range_loop)]
    for k in 0..Property::ALL.len() {
        let mut order: Vec<usize> = (0..cases.len()).filter(|&i| evals[i][k].1 != PropertyStatus::NotChecked).collect();
        order.sort_by(|&a, &b| evals[a][k].0.total_cmp(&evals[b][k].0).then(a.cmp(&b)));
        let mut starts: Vec<Config> = order.iter().take(per_property).map(|&i| cases[i].1.clone()).collect();
        if let Some(extra) = sampled_worst.get(k) {
            starts.extend(extra.iter().take(per_property).cloned());
        }
        for (j, c) in starts.into_iter().enumerate() {
            jobs.push((k, j, c));
        }
    }
    jobs
}

/// Runs the structured cases and the local search; `sampled_worst[p]` are the
/// campaign's worst configurations for property `p` (extra starts).
pub fn search(model: &TeamModel, s: &SearchSettings, sampled_worst: &[Vec<Config>]) -> SearchResult {
    let bases = base_configs(model, s);
    let cases: Vec<(String, Config)> = bases.iter().flat_map(|b| structured_cases(model, b)).collect();
    let evals: Vec<[(f64, PropertyStatus); Property::COUNT]> = cases
        .par_iter()
        .map(|(_, c)| {
            let e = evaluate(model, c, Solver::Primary);
            e.checks.map(|ch| (ch.margin, ch.status))
        })
        .collect();
    let stopped_behind_wall: Vec<Config> = cases
        .par_iter()
        .filter(|(name, _)| name == "wall-before-goal")
        .filter_map(|(_, c)| {
            let e = evaluate(model, c, Solver::Primary);
            e.stopped.iter().any(|i| e.wall_blocked.contains(i)).then(|| c.clone())
        })
        .collect();
    let mut evaluations = (cases.len() + cases.iter().filter(|c| c.0 == "wall-before-goal").count()) as u64;
    let mut worst: Vec<Option<Finding>> = vec![None; Property::ALL.len()];
    for (k, w) in worst.iter_mut().enumerate() {
        for ((name, c), e) in cases.iter().zip(&evals) {
            if worse_than(w, e[k].0, e[k].1) {
                *w = Some(Finding { margin: e[k].0, status: e[k].1, origin: name.clone(), config: c.clone() });
            }
        }
    }
    let jobs = search_starts(&cases, &evals, sampled_worst, s.starts_per_property);
    let results: Vec<(usize, Config, f64, PropertyStatus, u64)> = jobs
        .par_iter()
        .map(|(k, j, c)| {
            let mut rng = rng_for(s.seed, s.team_index, SEARCH_STREAM | 1 << 62 | (*k as u64) << 32 | *j as u64);
            let (c, m, st, ev) = descend(model, c, *k, &mut rng, s.iterations);
            (*k, c, m, st, ev)
        })
        .collect();
    for (k, c, m, st, ev) in results {
        evaluations += ev;
        let w = &mut worst[k];
        let replace = worse_than(w, m, st);
        if replace {
            *w = Some(Finding { margin: m, status: st, origin: "local search".into(), config: c });
        }
    }
    SearchResult { structured_cases: cases.len() as u64, evaluations, worst, stopped_behind_wall }
}
