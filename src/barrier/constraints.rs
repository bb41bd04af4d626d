//! The safety barrier constraints of the reference, written once: every linear
//! row `a . u_i <= b` on a robot's velocity input that the decentralized and the
//! centralized QPs use, the speed box, the nominal controller, residuals, and
//! the pruning of rows that cannot be active.
//!
//! Source: docs/reference.md, section 3.3. With
//! `dp = p_i - p_j`, `h = ||dp|| - D_s` (3) and `b_ij = gamma h^3 ||dp||`:
//! - robot pair, decentralized (7): `-dp^T u_i <= alpha_i / (alpha_i + alpha_j) b_ij`;
//! - robot pair, centralized (6): `-dp^T u_i + dp^T u_j <= b_ij`, i.e. the
//!   barrier `B_ij = dp^T / ||dp|| (u_i - u_j) + gamma h^3 >= 0` (5) times `||dp||`;
//! - dynamic obstacle (9): `-dp^T u_i <= b_ij - ||dp|| beta_j`. The term
//!   `||dp|| beta_j` is the largest value of `dp^T v_j` over the obstacle's
//!   velocities `||v_j|| <= beta_j`; for an obstacle whose bound is in the
//!   infinity norm (`speed_norm: linf`) that maximum is `||dp||_1 beta_j`, so the
//!   row uses the dual norm of the obstacle's norm (for `l2` it is (9) exactly);
//! - static disc (section 3.3.4, `beta = 0`) with safe distance `r + D_s`;
//! - wall segment (Theorem 3.1): the segment's closest point to the robot is a
//!   static virtual robot (`beta = 0`);
//! - region invariance (end of 3.3.5): virtual walls on the edges of every
//!   region other than the transition's two; the caller passes those segments;
//! - speed box `|u_x|, |u_y| <= alpha` (the reference's infinity-norm bound).
//!
//! Pruning. Over the speed box the largest value of `a . u` is
//! `alpha (|a_x| + |a_y|)`. A row with `alpha (|a_x| + |a_y|) <= b` holds at
//! every input the box allows, so it can never be active and removing it
//! changes neither the QP's solution nor its feasibility; it is dropped before
//! solving. Because `b_ij` grows like `h^3 ||dp||` while `|a|_1 <= sqrt(2) ||dp||`,
//! every pair farther apart than [`pair_cutoff_distance`] is pruned; that is
//! what lets the centralized problem scale (a grid finds the near pairs).
//! Residual re-checks (`residuals`) are meant to run against the unpruned rows.
//!
//! Edge: this file knows geometry and the formulas; solving is in `exact_qp`
//! and `clarabel_qp`. Sensing radius filters robots and dynamic obstacles only;
//! walls, discs and region boundaries are map knowledge and always present.

// `!(x <= y)` is deliberate: a NaN comparison keeps the row (never prunes on NaN).
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use rayon::prelude::*;

use crate::geom::{Segment, Vec2};
use crate::plan::{Controller, Disc, Robots, SpeedNorm};

/// Which side of the speed box a box row bounds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum BoxSide {
    /// `u_x <= alpha`
    XMax,
    /// `-u_x <= alpha`
    XMin,
    /// `u_y <= alpha`
    YMax,
    /// `-u_y <= alpha`
    YMin,
}

/// Where a row comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum RowKind {
    /// Robot pair (7) with robot `j`.
    Robot { j: usize },
    /// Dynamic obstacle (9) number `j`.
    Obstacle { j: usize },
    /// Wall segment number `segment` of the list the caller passed.
    Wall { segment: usize },
    /// Static disc number `k`.
    Disc { k: usize },
    /// Region-invariance virtual wall, segment number `segment` of the list the caller passed.
    RegionBoundary { segment: usize },
    /// A side of the speed box.
    SpeedBox { side: BoxSide },
}

/// One linear constraint `a . u_i <= b` on a robot's input `u_i`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    /// Coefficient on `u_i`.
    pub a: Vec2,
    pub b: f64,
    pub kind: RowKind,
}

/// The scalar parameters of the barrier constraints.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BarrierParams {
    /// `D_s`.
    pub safety_distance: f64,
    /// `gamma` of `B = dh/dt + gamma h^3`.
    pub gamma: f64,
    /// Decentralized robots see robots and dynamic obstacles within this distance (`None`: all).
    pub sensing_radius: Option<f64>,
    /// `k` of the nominal controller `k (goal - p)`.
    pub nominal_gain: f64,
}

impl BarrierParams {
    pub fn from_plan(robots: &Robots, controller: &Controller) -> Self {
        BarrierParams {
            safety_distance: robots.safety_distance,
            gamma: robots.gamma,
            sensing_radius: controller.sensing_radius,
            nominal_gain: controller.nominal_gain,
        }
    }

    fn senses(&self, distance: f64) -> bool {
        match self.sensing_radius {
            Some(r) => distance <= r,
            None => true,
        }
    }
}

/// A dynamic obstacle's state at one instant: position and velocity bound.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObstacleState {
    pub position: Vec2,
    /// `beta_j`.
    pub max_speed: f64,
    pub speed_norm: SpeedNorm,
}

/// Everything but the robots that a robot's rows are built from.
#[derive(Clone, Copy, Debug)]
pub struct Environment<'a> {
    pub obstacles: &'a [ObstacleState],
    /// Static wall segments (walls and the workspace boundary).
    pub walls: &'a [Segment],
    pub discs: &'a [Disc],
}

/// `h = ||dp|| - safe_distance` (3).
pub fn barrier_h(dp_norm: f64, safe_distance: f64) -> f64 {
    dp_norm - safe_distance
}

/// `b = gamma h^3 ||dp||`, the right-hand side of (6).
pub fn barrier_b(dp_norm: f64, safe_distance: f64, gamma: f64) -> f64 {
    let h = barrier_h(dp_norm, safe_distance);
    gamma * h * h * h * dp_norm
}

/// The largest `dp . v` over velocities `v` with `||v|| <= beta` in `norm`.
pub fn worst_closing(dp: Vec2, beta: f64, norm: SpeedNorm) -> f64 {
    norm.dual_norm(dp) * beta
}

/// Row (7) for robot `i` at `p_i` against robot `j` at `p_j`.
pub fn robot_pair_row(p_i: Vec2, p_j: Vec2, alpha_i: f64, alpha_j: f64, j: usize, params: &BarrierParams) -> Row {
    shared_pair_row(p_i, p_j, pair_share(alpha_i, alpha_j), j, params)
}

/// Robot `i`'s share `alpha_i / (alpha_i + alpha_j)` of a pair row (7).
fn pair_share(alpha_i: f64, alpha_j: f64) -> f64 {
    let denom = alpha_i + alpha_j;
    // Two robots that cannot move share nothing; half each keeps the row finite.
    if denom > 0.0 {
        alpha_i / denom
    } else {
        0.5
    }
}

/// [`robot_pair_row`] with robot `i`'s share ([`pair_share`]) given.
fn shared_pair_row(p_i: Vec2, p_j: Vec2, share: f64, j: usize, params: &BarrierParams) -> Row {
    let dp = p_i - p_j;
    let b = barrier_b(dp.norm(), params.safety_distance, params.gamma);
    Row { a: -dp, b: share * b, kind: RowKind::Robot { j } }
}

/// A virtual robot at `p_c` that moves at most `closing` towards robot `i`,
/// i.e. row (9) with `closing = max dp . v_j`: `-dp^T u_i <= b - closing`.
fn virtual_robot_row(p_i: Vec2, p_c: Vec2, safe: f64, gamma: f64, closing: f64, kind: RowKind) -> Row {
    let dp = p_i - p_c;
    Row { a: -dp, b: barrier_b(dp.norm(), safe, gamma) - closing, kind }
}

/// Row (9) for robot `i` against dynamic obstacle `j`.
pub fn obstacle_row(p_i: Vec2, obstacle: &ObstacleState, j: usize, params: &BarrierParams) -> Row {
    let dp = p_i - obstacle.position;
    let closing = worst_closing(dp, obstacle.max_speed, obstacle.speed_norm);
    virtual_robot_row(p_i, obstacle.position, params.safety_distance, params.gamma, closing, RowKind::Obstacle { j })
}

/// Static disc `k`: a virtual robot without input at the centre, safe distance `r + D_s`.
pub fn disc_row(p_i: Vec2, disc: &Disc, k: usize, params: &BarrierParams) -> Row {
    virtual_robot_row(p_i, disc.center, disc.radius + params.safety_distance, params.gamma, 0.0, RowKind::Disc { k })
}

/// A segment's closest point to the robot as a static virtual robot (Theorem 3.1).
pub fn segment_row(p_i: Vec2, segment: &Segment, kind: RowKind, params: &BarrierParams) -> Row {
    let c = segment.closest_point(p_i);
    virtual_robot_row(p_i, c, params.safety_distance, params.gamma, 0.0, kind)
}

/// The four rows of the speed box `|u_x|, |u_y| <= alpha`, in [`BoxSide`] order.
pub fn speed_box_rows(alpha: f64) -> [Row; 4] {
    let side = |a: Vec2, side| Row { a, b: alpha, kind: RowKind::SpeedBox { side } };
    [
        side(Vec2::new(1.0, 0.0), BoxSide::XMax),
        side(Vec2::new(-1.0, 0.0), BoxSide::XMin),
        side(Vec2::new(0.0, 1.0), BoxSide::YMax),
        side(Vec2::new(0.0, -1.0), BoxSide::YMin),
    ]
}

/// The nominal controller `k (goal - p)`, clipped componentwise to the speed box.
pub fn nominal_input(p: Vec2, goal: Vec2, gain: f64, alpha: f64) -> Vec2 {
    let u = (goal - p) * gain;
    Vec2::new(u.x.clamp(-alpha, alpha), u.y.clamp(-alpha, alpha))
}

/// `max over the speed box of a . u`, i.e. `alpha (|a_x| + |a_y|)`.
pub fn box_max(a: Vec2, alpha: f64) -> f64 {
    alpha * (a.x.abs() + a.y.abs())
}

/// Whether some input in the speed box violates or meets the row with equality
/// while the row is not implied by the box. Box rows are always kept.
pub fn can_be_active(row: &Row, alpha: f64) -> bool {
    matches!(row.kind, RowKind::SpeedBox { .. }) || !(box_max(row.a, alpha) <= row.b)
}

/// Drops the rows the speed box already implies (see the module comment).
pub fn prune(rows: Vec<Row>, alpha: f64) -> Vec<Row> {
    rows.into_iter().filter(|r| can_be_active(r, alpha)).collect()
}

/// Beyond this distance a pair row, (7) or (6), is implied by the speed boxes:
/// `|dp|_1 <= sqrt(2) ||dp||`, so `(alpha_i + alpha_j) |dp|_1 <= gamma h^3 ||dp||`
/// as soon as `h^3 >= sqrt(2) (alpha_i + alpha_j) / gamma`. Infinite when `gamma <= 0`.
/// A sensing radius at least this large does not change any decentralized QP.
pub fn pair_cutoff_distance(alpha_i: f64, alpha_j: f64, params: &BarrierParams) -> f64 {
    if params.gamma > 0.0 {
        params.safety_distance + (std::f64::consts::SQRT_2 * (alpha_i + alpha_j) / params.gamma).cbrt()
    } else {
        f64::INFINITY
    }
}

/// Robot `i`'s rows against everything but the other robots, before pruning:
/// (9) for each dynamic obstacle (only those within the sensing radius when
/// `sensing` is set), a disc row for each disc, a wall row for each wall
/// segment and a region-boundary row for each region-invariance segment.
pub fn environment_rows(
    p_i: Vec2,
    env: &Environment<'_>,
    region_boundaries: &[Segment],
    params: &BarrierParams,
    sensing: bool,
) -> Vec<Row> {
    let mut rows = Vec::new();
    environment_rows_into(p_i, env, region_boundaries, params, sensing, &|_| true, f64::INFINITY, &mut rows);
    rows
}

/// [`environment_rows`], appending to `out` only the rows `keep` accepts.
/// A wall or region-boundary segment whose bounding box is farther than
/// `reach` is passed over without its row being built: the caller gives a
/// distance beyond which `keep` rejects every such row (or infinity).
#[allow(clippy::too_many_arguments)]
fn environment_rows_into(
    p_i: Vec2,
    env: &Environment<'_>,
    region_boundaries: &[Segment],
    params: &BarrierParams,
    sensing: bool,
    keep: &dyn Fn(&Row) -> bool,
    reach: f64,
    out: &mut Vec<Row>,
) {
    let mut push = |r: Row| {
        if keep(&r) {
            out.push(r);
        }
    };
    for (j, o) in env.obstacles.iter().enumerate() {
        if !sensing || params.senses((p_i - o.position).norm()) {
            push(obstacle_row(p_i, o, j, params));
        }
    }
    for (k, d) in env.discs.iter().enumerate() {
        push(disc_row(p_i, d, k, params));
    }
    let near = |seg: &Segment| reach == f64::INFINITY || !seg.box_clear_of(p_i, reach);
    for (s, seg) in env.walls.iter().enumerate() {
        if near(seg) {
            push(segment_row(p_i, seg, RowKind::Wall { segment: s }, params));
        }
    }
    for (s, seg) in region_boundaries.iter().enumerate() {
        if near(seg) {
            push(segment_row(p_i, seg, RowKind::RegionBoundary { segment: s }, params));
        }
    }
}

/// The rows of robot `i`'s decentralized QP before pruning, without the
/// box ((7) for each sensed robot, then [`environment_rows`] with
/// sensing), but those of the wall and region-boundary segments farther
/// than the reach of a still partner at speed `speed`
/// ([`pair_cutoff_distance`]`(speed, 0)`, widened by a relative 1e-6):
/// every input with `|u_x|, |u_y| <= speed` satisfies those rows with a
/// relative slack of at least about 3e-6, so they add nothing to a
/// re-check of such an input (`max_relative_violation` counts a row that
/// holds as 0). With an infinite `speed`, every row. Appended to `out`.
#[allow(clippy::too_many_arguments)]
pub fn decentralized_rows_within(
    i: usize,
    positions: &[Vec2],
    alphas: &[f64],
    env: &Environment<'_>,
    region_boundaries: &[Segment],
    params: &BarrierParams,
    speed: f64,
    out: &mut Vec<Row>,
) {
    let n = positions.len().min(alphas.len());
    robot_rows(i, 0..n, positions, alphas, env, region_boundaries, params, false, still_partner_reach(speed, params), out);
}

/// Robot `i`'s decentralized rows that can be active inside its speed box
/// (`alphas[i]`), without the box rows themselves. Empty if `i` is out of range.
pub fn decentralized_rows(
    i: usize,
    positions: &[Vec2],
    alphas: &[f64],
    env: &Environment<'_>,
    region_boundaries: &[Segment],
    params: &BarrierParams,
) -> Vec<Row> {
    let n = positions.len().min(alphas.len());
    let mut rows = Vec::new();
    decentralized_rows_among(i, 0..n, positions, alphas, env, region_boundaries, params, &mut rows);
    rows
}

/// [`decentralized_rows`] with the other robots taken from `others` (in
/// increasing order; [`neighbours`] gives lists that drop only robots whose
/// rows pruning would drop), appended to `out`.
#[allow(clippy::too_many_arguments)]
pub fn decentralized_rows_among(
    i: usize,
    others: impl Iterator<Item = usize>,
    positions: &[Vec2],
    alphas: &[f64],
    env: &Environment<'_>,
    region_boundaries: &[Segment],
    params: &BarrierParams,
    out: &mut Vec<Row>,
) {
    let reach = alphas.get(i).map_or(f64::INFINITY, |&a| still_partner_reach(a, params));
    robot_rows(i, others, positions, alphas, env, region_boundaries, params, true, reach, out);
}

/// Robot `i`'s rows against the robots `others` and the environment, all of
/// them or (`pruned`) only those that can be active in its speed box (the
/// same rows as `prune` of all of them, built without the rows it drops),
/// appended to `rows`. Wall and region-boundary segments farther than
/// `reach` are passed over (when pruning, the reach of a still partner at
/// `alpha_i`: their rows are implied by the speed box).
#[allow(clippy::too_many_arguments)]
fn robot_rows(
    i: usize,
    others: impl Iterator<Item = usize>,
    positions: &[Vec2],
    alphas: &[f64],
    env: &Environment<'_>,
    region_boundaries: &[Segment],
    params: &BarrierParams,
    pruned: bool,
    reach: f64,
    rows: &mut Vec<Row>,
) {
    let (Some(&p_i), Some(&alpha_i)) = (positions.get(i), alphas.get(i)) else {
        return;
    };
    let keep = |r: &Row| !pruned || can_be_active(r, alpha_i);
    let most = others.size_hint().1.unwrap_or(0) + env.obstacles.len() + env.discs.len() + env.walls.len() + region_boundaries.len();
    rows.reserve(most);
    // The last partner's speed and robot `i`'s share with it: a team's
    // robots mostly share one speed.
    let mut last: Option<(u64, f64)> = None;
    for j in others {
        let (p_j, alpha_j) = (positions[j], alphas[j]);
        if j != i && params.senses((p_i - p_j).norm()) {
            let share = match last {
                Some((bits, share)) if bits == alpha_j.to_bits() => share,
                _ => pair_share(alpha_i, alpha_j),
            };
            last = Some((alpha_j.to_bits(), share));
            let r = shared_pair_row(p_i, p_j, share, j, params);
            if keep(&r) {
                rows.push(r);
            }
        }
    }
    environment_rows_into(p_i, env, region_boundaries, params, true, &keep, reach, rows);
}

/// [`pair_cutoff_distance`]`(alpha_i, 0)` widened by a relative 1e-6: the
/// reach of a segment's row. A control period asks it for every robot with
/// the same few speeds (one per robot model and group), so a thread keeps
/// its last [`REACHES_KEPT`] answers (the same numbers: the function is pure).
fn still_partner_reach(alpha_i: f64, params: &BarrierParams) -> f64 {
    type Kept = [Option<([u64; 3], f64)>; REACHES_KEPT];
    thread_local! {
        static KEPT: std::cell::Cell<(Kept, usize)> = const { std::cell::Cell::new(([None; REACHES_KEPT], 0)) };
    }
    let key = [alpha_i.to_bits(), params.safety_distance.to_bits(), params.gamma.to_bits()];
    KEPT.with(|kept| {
        let (mut entries, next) = kept.get();
        if let Some((_, reach)) = entries.iter().flatten().find(|(k, _)| *k == key) {
            return *reach;
        }
        let reach = pair_cutoff_distance(alpha_i, 0.0, params) * (1.0 + 1e-6);
        entries[next] = Some((key, reach));
        kept.set((entries, (next + 1) % REACHES_KEPT));
        reach
    })
}

/// How many speeds' reaches [`still_partner_reach`] keeps per thread.
const REACHES_KEPT: usize = 4;

/// `a . u - b` for every row: positive is a violation.
pub fn residuals(rows: &[Row], u: Vec2) -> Vec<f64> {
    rows.iter().map(|r| r.a.dot(&u) - r.b).collect()
}

/// The scale a row's residual is measured against: `1 + |b| + ||a|| ||u||`.
pub fn row_scale(a_norm: f64, b: f64, u_norm: f64) -> f64 {
    1.0 + b.abs() + a_norm * u_norm
}

/// The largest relative violation `max(0, a . u - b) / row_scale` over the rows
/// (0 when all hold). A solution is accepted when this is at most [`REL_TOL`].
pub fn max_relative_violation(rows: &[Row], u: Vec2) -> f64 {
    max_relative_violation_of(rows.iter(), u)
}

/// [`max_relative_violation`] of rows given one after another (the same
/// number as of the rows collected in that order).
pub fn max_relative_violation_of<'r>(rows: impl Iterator<Item = &'r Row>, u: Vec2) -> f64 {
    let un = u.norm();
    rows.map(|r| relative_violation(r, u, un)).fold(0.0, f64::max)
}

/// One row's term of [`max_relative_violation`] (`un` is `||u||`).
///
/// A row that holds (or a NaN residual) gives `0.0` without its scale:
/// `max(0, a . u - b) / scale` is `0 / scale` there, which is `0.0` for
/// every scale but a NaN one, and a NaN scale (a NaN `u`) makes the
/// residual NaN too, which every caller passes over as it passes over 0.
pub fn relative_violation(r: &Row, u: Vec2, un: f64) -> f64 {
    let v = r.a.dot(&u) - r.b;
    if v > 0.0 {
        v / row_scale(r.a.norm(), r.b, un)
    } else {
        0.0
    }
}

/// Relative tolerance on row residuals of a returned input.
pub const REL_TOL: f64 = 1e-9;

/// What a row of the centralized QP (6) constrains.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum JointKind {
    /// `A_ij u <= b_ij` for robots `i < j`: `-dp^T u_i + dp^T u_j <= gamma h^3 ||dp||`.
    Pair { i: usize, j: usize },
    /// A row of robot `i` alone (obstacle, disc, wall, region boundary), as in the decentralized QP.
    Own { i: usize, kind: RowKind },
}

/// A row `sum_t a_t . u_{robot_t} <= b` of the centralized QP, with one or two terms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointRow {
    pub i: usize,
    pub a_i: Vec2,
    /// The second robot and its coefficient (pair rows only).
    pub other: Option<(usize, Vec2)>,
    pub b: f64,
    pub kind: JointKind,
}

impl JointRow {
    /// `alpha_i |a_i|_1 + alpha_j |a_j|_1`, the row's largest value over the speed boxes.
    pub fn box_max(&self, alphas: &[f64]) -> f64 {
        let alpha = |k: usize| alphas.get(k).copied().unwrap_or(0.0);
        box_max(self.a_i, alpha(self.i)) + self.other.map_or(0.0, |(j, a)| box_max(a, alpha(j)))
    }

    pub fn value(&self, u: &[Vec2]) -> f64 {
        let at = |k: usize| u.get(k).copied().unwrap_or_else(Vec2::zeros);
        self.a_i.dot(&at(self.i)) + self.other.map_or(0.0, |(j, a)| a.dot(&at(j)))
    }
}

/// The centralized QP (6) with the environment rows of every robot:
/// `min sum ||u_i - u_hat_i||^2` s.t. `rows`, `|u_i|_inf <= alphas[i]` (the box is implicit).
#[derive(Clone, Debug, PartialEq)]
pub struct CentralizedProblem {
    pub u_hat: Vec<Vec2>,
    pub alphas: Vec<f64>,
    /// Only rows that can be active (see the module comment), pairs first, sorted.
    pub rows: Vec<JointRow>,
}

/// The centralized pair row (6) for robots `i < j`.
pub fn centralized_pair_row(p_i: Vec2, p_j: Vec2, i: usize, j: usize, params: &BarrierParams) -> JointRow {
    let dp = p_i - p_j;
    JointRow {
        i,
        a_i: -dp,
        other: Some((j, dp)),
        b: barrier_b(dp.norm(), params.safety_distance, params.gamma),
        kind: JointKind::Pair { i, j },
    }
}

/// Pairs `i < j` closer than `radius`, sorted ([`near_lists`]).
fn near_pairs(positions: &[Vec2], radius: f64) -> Vec<(usize, usize)> {
    let lists = near_lists(positions, radius);
    lists.iter().enumerate().flat_map(|(i, list)| list.iter().filter(move |&&j| j > i).map(move |&j| (i, j))).collect()
}

/// Per robot, in increasing order, the others closer than `radius` (all of
/// them when `radius` is not finite). From [`NEIGHBOUR_GRID_MIN`] robots a
/// uniform grid of cells `radius / CELL_SPLIT` wide keeps this near-linear
/// for spread-out robots ([`CellRuns`]: a column's cells around a robot are
/// one run, `2 CELL_SPLIT + 1` of them);
/// the lists are then formed robot by robot ([`per_robot`]). Being closer is
/// symmetric and so is being in neighbouring cells, so robot `i` finds in
/// its own cells every `j` whose cells would find `i`.
pub fn near_lists(positions: &[Vec2], radius: f64) -> Vec<Vec<usize>> {
    let n = positions.len();
    // `!(norm >= radius)`, decided on the squared norm (the number the norm
    // is the square root of) where it is clear by far more than the
    // roundings of the root and of `radius^2`; the root only in between.
    // (Not when `radius^2` is subnormal or beyond the floats: rounded by more.)
    let rr = radius * radius;
    let (inside, outside) = if rr.is_normal() { (rr * (1.0 - 1e-12), rr * (1.0 + 1e-12)) } else { (0.0, f64::INFINITY) };
    let close = |p: Vec2, q: Vec2| {
        let s = (p - q).norm_squared();
        s < inside || (!(s > outside) && !(s.sqrt() >= radius))
    };
    if !(radius.is_finite() && radius > 0.0) || n < NEIGHBOUR_GRID_MIN {
        return (0..n).map(|i| (0..n).filter(|&j| j != i && close(positions[i], positions[j])).collect()).collect();
    }
    // Cells of half the radius (exactly: a power of two), so that the
    // cells around a robot cover a 2.5 radius square instead of a 3 radius one.
    let side = radius / CELL_SPLIT as f64;
    let cells: Vec<(i64, i64)> = positions.iter().map(|p| ((p.x / side).floor() as i64, (p.y / side).floor() as i64)).collect();
    let grid = CellRuns::new(&cells);
    // The robots are visited, and their positions read, in the grid's
    // order: neighbours in the plane are neighbours in memory.
    let placed: Vec<Vec2> = grid.order.iter().map(|&j| positions[j]).collect();
    let in_grid_order = per_robot(n, |k| {
        let i = grid.order[k];
        let mut candidates = 0;
        grid.around(cells[i], |run| candidates += run.len());
        let mut mine = Vec::with_capacity(candidates);
        let p = placed[k];
        grid.around(cells[i], |run| {
            for (&j, &q) in grid.order[run.clone()].iter().zip(&placed[run]) {
                if j != i && close(p, q) {
                    mine.push(j);
                }
            }
        });
        // A saturated coordinate names a column twice.
        mine.sort_unstable();
        mine.dedup();
        mine
    });
    let mut lists = vec![Vec::new(); n];
    for (&i, mine) in grid.order.iter().zip(in_grid_order) {
        lists[i] = mine;
    }
    lists
}

/// The robots ordered by grid cell (column by column, each cell's robots
/// in increasing order), so that a column's cells around a cell are
/// one run of `order`. The runs are found from a table of the cells' starts
/// when the robots' cells span a rectangle of at most a few cells per
/// robot, by binary search in the sorted cells otherwise (robots far apart).
struct CellRuns {
    order: Vec<usize>,
    find: RunFinder,
}

enum RunFinder {
    Dense { x0: i64, x1: i64, y0: i64, y1: i64, start: Vec<usize> },
    Sorted(Vec<(i64, i64)>),
}

impl CellRuns {
    fn new(cells: &[(i64, i64)]) -> CellRuns {
        let (x0, x1, y0, y1) =
            cells.iter().fold((i64::MAX, i64::MIN, i64::MAX, i64::MIN), |(a, b, c, d), &(x, y)| (a.min(x), b.max(x), c.min(y), d.max(y)));
        let (width, height) = (x1 as i128 - x0 as i128 + 1, y1 as i128 - y0 as i128 + 1);
        if width * height > 4 * cells.len() as i128 + 1024 {
            let mut sorted: Vec<((i64, i64), usize)> = cells.iter().enumerate().map(|(i, &c)| (c, i)).collect();
            sorted.sort_unstable();
            let (keys, order) = sorted.into_iter().unzip();
            return CellRuns { order, find: RunFinder::Sorted(keys) };
        }
        let (width, height) = (width as i64, height as i64);
        let id = |c: (i64, i64)| ((c.0 - x0) * height + (c.1 - y0)) as usize;
        // A counting sort: cell by cell, each cell's robots in increasing order.
        let mut start = vec![0usize; (width * height) as usize + 1];
        for &c in cells {
            start[id(c) + 1] += 1;
        }
        for k in 1..start.len() {
            start[k] += start[k - 1];
        }
        let mut next = start.clone();
        let mut order = vec![0; cells.len()];
        for (i, &c) in cells.iter().enumerate() {
            order[next[id(c)]] = i;
            next[id(c)] += 1;
        }
        CellRuns { order, find: RunFinder::Dense { x0, x1, y0, y1, start } }
    }

    /// Calls `f` with the run of `order` (its range) that holds the robots
    /// of each column's cells `(x, y - K..=y + K)`, for `x` from `cx - K` to
    /// `cx + K` (within the integers), `K` = [`CELL_SPLIT`]: with cells of
    /// `radius / K`, a robot closer than `radius` is at most `K` cells away
    /// on each axis.
    fn around(&self, (cx, cy): (i64, i64), mut f: impl FnMut(std::ops::Range<usize>)) {
        const K: i64 = CELL_SPLIT;
        for dx in -K..=K {
            let x = cx.saturating_add(dx);
            let run = match &self.find {
                RunFinder::Dense { x0, x1, y0, y1, start } => {
                    let (ylo, yhi) = (cy.saturating_sub(K).max(*y0), cy.saturating_add(K).min(*y1));
                    if x < *x0 || x > *x1 || ylo > yhi {
                        continue;
                    }
                    let column = (x - x0) * (y1 - y0 + 1);
                    start[(column + ylo - y0) as usize]..start[(column + yhi - y0) as usize + 1]
                }
                RunFinder::Sorted(keys) => {
                    let (low, high) = ((x, cy.saturating_sub(K)), (x, cy.saturating_add(K)));
                    keys.partition_point(|&c| c < low)..keys.partition_point(|&c| c <= high)
                }
            };
            f(run);
        }
    }
}

/// The neighbour grid's cells are `radius / CELL_SPLIT` wide ([`near_lists`]).
const CELL_SPLIT: i64 = 2;

/// Least robots for which [`per_robot`] spreads the robots over threads.
pub const PARALLEL_MIN: usize = 64;

/// `work(i)` for every robot `i < n`, in robot order: on the rayon pool from
/// [`PARALLEL_MIN`] robots, one after another below. Each robot's result
/// depends only on its own computation, so the results are the same for any
/// number of threads.
pub fn per_robot<T: Send>(n: usize, work: impl Fn(usize) -> T + Sync) -> Vec<T> {
    if n >= PARALLEL_MIN {
        (0..n).into_par_iter().map(&work).collect()
    } else {
        (0..n).map(work).collect()
    }
}

/// [`per_robot`] for work that gives two results per robot, collected
/// into two lists in robot order.
pub fn per_robot_unzip<A: Send, B: Send>(n: usize, work: impl Fn(usize) -> (A, B) + Sync) -> (Vec<A>, Vec<B>) {
    if n >= PARALLEL_MIN {
        (0..n).into_par_iter().map(&work).unzip()
    } else {
        (0..n).map(work).unzip()
    }
}

/// Least robots for which [`near_lists`], and so [`neighbours`], uses its grid.
pub const NEIGHBOUR_GRID_MIN: usize = 64;

/// Per robot, in increasing order, the other robots whose decentralized pair
/// row can be active or is sensed: those closer than the smaller of the pair
/// cutoff ([`pair_cutoff_distance`] at the largest speed) and the sensing
/// radius, each widened by a relative 1e-6 so that rounding never drops a
/// row pruning would keep (found by [`near_lists`]' grid). `None` below
/// [`NEIGHBOUR_GRID_MIN`] robots or without a finite radius: scan them all.
pub fn neighbours(positions: &[Vec2], alphas: &[f64], params: &BarrierParams) -> Option<Vec<Vec<usize>>> {
    let n = positions.len().min(alphas.len());
    let alpha_max = alphas[..n].iter().copied().fold(0.0, f64::max);
    let radius = pair_cutoff_distance(alpha_max, alpha_max, params).min(params.sensing_radius.unwrap_or(f64::INFINITY)) * (1.0 + 1e-6);
    if n < NEIGHBOUR_GRID_MIN || !radius.is_finite() {
        return None;
    }
    Some(near_lists(&positions[..n], radius))
}

/// Builds the centralized QP: pair rows (6) for every pair that can be active
/// (candidates within [`pair_cutoff_distance`] found by a grid, then the exact
/// box test), and each robot's [`environment_rows`] (no sensing limit: the
/// centralized controller has full information), pruned against its box.
/// `region_boundaries[i]` are robot `i`'s region-invariance segments (may be
/// shorter than the robot list: missing entries mean none).
pub fn centralized_problem(
    positions: &[Vec2],
    alphas: &[f64],
    u_hat: &[Vec2],
    env: &Environment<'_>,
    region_boundaries: &[&[Segment]],
    params: &BarrierParams,
) -> CentralizedProblem {
    let n = positions.len().min(alphas.len()).min(u_hat.len());
    let positions = &positions[..n];
    let alphas = &alphas[..n];
    let alpha_max = alphas.iter().copied().fold(0.0, f64::max);
    let radius = pair_cutoff_distance(alpha_max, alpha_max, params);
    let mut rows: Vec<JointRow> = near_pairs(positions, radius)
        .into_iter()
        .map(|(i, j)| centralized_pair_row(positions[i], positions[j], i, j, params))
        .filter(|r| !(r.box_max(alphas) <= r.b))
        .collect();
    for (i, &p) in positions.iter().enumerate() {
        let segs = region_boundaries.get(i).copied().unwrap_or(&[]);
        for r in prune(environment_rows(p, env, segs, params, false), alphas[i]) {
            rows.push(JointRow { i, a_i: r.a, other: None, b: r.b, kind: JointKind::Own { i, kind: r.kind } });
        }
    }
    CentralizedProblem { u_hat: u_hat[..n].to_vec(), alphas: alphas.to_vec(), rows }
}

/// Largest relative violation of the centralized rows and boxes at `u`
/// (each row's scale uses the norms of the inputs it involves).
pub fn joint_max_relative_violation(problem: &CentralizedProblem, u: &[Vec2]) -> f64 {
    let at = |k: usize| u.get(k).copied().unwrap_or_else(Vec2::zeros);
    let mut worst: f64 = 0.0;
    for r in &problem.rows {
        let mut an_un = r.a_i.norm() * at(r.i).norm();
        if let Some((j, a)) = r.other {
            an_un += a.norm() * at(j).norm();
        }
        let v = (r.value(u) - r.b).max(0.0) / (1.0 + r.b.abs() + an_un);
        worst = worst.max(v);
    }
    for (i, &alpha) in problem.alphas.iter().enumerate() {
        worst = worst.max(max_relative_violation(&speed_box_rows(alpha), at(i)));
    }
    if u.len() != problem.alphas.len() {
        return f64::INFINITY;
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> BarrierParams {
        BarrierParams { safety_distance: 0.15, gamma: 100.0, sensing_radius: None, nominal_gain: 1.0 }
    }

    /// [`decentralized_rows_within`] as a list of its own.
    fn within(
        i: usize,
        positions: &[Vec2],
        alphas: &[f64],
        env: &Environment<'_>,
        walls: &[Segment],
        p: &BarrierParams,
        speed: f64,
    ) -> Vec<Row> {
        let mut rows = Vec::new();
        decentralized_rows_within(i, positions, alphas, env, walls, p, speed, &mut rows);
        rows
    }

    /// Robots at distances within a few ulps of the radius, and exactly on
    /// it, in every direction: the grid's lists hold exactly the pairs whose
    /// norm is below the radius, as the scan of every pair decides it.
    #[test]
    fn near_lists_decide_the_radius_as_the_norm_does() {
        let radius = 0.3240000000000001;
        for centre in [Vec2::new(1.7, 2.3), Vec2::new(radius * 5.0, radius * 3.5), Vec2::new(-radius * 2.5, radius * 7.0)] {
            ulps_around(centre, radius);
        }
    }

    /// Robots within a few ulps of `radius` of one at `centre` (which may
    /// lie on a corner of the grid's cells), and one exactly at the radius.
    fn ulps_around(centre: Vec2, radius: f64) {
        let mut positions = vec![centre];
        for k in 0..90 {
            let t = k as f64 * 0.07;
            let scale = radius * (1.0 + (k as f64 - 45.0) * f64::EPSILON);
            positions.push(centre + Vec2::new(t.cos(), t.sin()) * scale);
        }
        positions.push(centre + Vec2::new(radius, 0.0));
        let lists = near_lists(&positions, radius);
        for (i, list) in lists.iter().enumerate() {
            let scan: Vec<usize> = (0..positions.len()).filter(|&j| j != i && !((positions[i] - positions[j]).norm() >= radius)).collect();
            assert_eq!(list, &scan, "robot {i}");
        }
        let around = lists[0].len();
        assert!(around > 10 && around < 90, "both sides of the radius were tried: {around}");
        // Enough robots for the grid.
        assert!(positions.len() >= NEIGHBOUR_GRID_MIN);
    }

    /// Clusters of robots kilometres apart (the grid's sparse form, robots
    /// sorted by cell) and two robots together where the cells saturate:
    /// the lists are the scan of every pair's, and the first cluster's are
    /// those of the dense table of cells for it alone.
    #[test]
    fn near_lists_of_far_apart_clusters_are_the_full_scan() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let radius = 0.3;
        let mut positions = Vec::new();
        for k in 0..4 {
            let corner = Vec2::new(k as f64 * 3000.0, -(k as f64) * 1700.0);
            positions.extend((0..70).map(|_| corner + Vec2::new(rng.gen_range(0.0..2.0), rng.gen_range(0.0..2.0))));
        }
        positions.extend([Vec2::new(1e300, 1e300), Vec2::new(1e300, 1e300)]);
        let lists = near_lists(&positions, radius);
        let scan = |i: usize| -> Vec<usize> {
            (0..positions.len()).filter(|&j| j != i && !((positions[i] - positions[j]).norm() >= radius)).collect()
        };
        for (i, list) in lists.iter().enumerate() {
            assert_eq!(list, &scan(i), "robot {i}");
        }
        assert_eq!(lists[280], vec![281]);
        let alone = near_lists(&positions[..70], radius);
        assert_eq!(alone[..], lists[..70]);
        assert!(lists.iter().map(Vec::len).sum::<usize>() > 100, "the clusters have near pairs");
    }

    /// A crowd of 300 robots of mixed speeds, packed and spread, with and
    /// without a sensing radius: the rows from the grid's neighbour lists
    /// are the rows from scanning every robot, row for row.
    #[test]
    fn neighbour_lists_give_the_rows_of_the_full_scan() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        let env = Environment { obstacles: &[], walls: &[], discs: &[] };
        let mut near_rows = 0;
        for (side, sensing) in [(3.0, None), (3.0, Some(0.4)), (12.0, None), (1.0, Some(2.0))] {
            let p = BarrierParams { sensing_radius: sensing, ..params() };
            let n = 300;
            let positions: Vec<Vec2> = (0..n).map(|_| Vec2::new(rng.gen_range(0.0..side), rng.gen_range(0.0..side))).collect();
            let alphas: Vec<f64> = (0..n).map(|_| rng.gen_range(0.05..0.4)).collect();
            let lists = neighbours(&positions, &alphas, &p).expect("the grid is used");
            for i in 0..n {
                let full = decentralized_rows(i, &positions, &alphas, &env, &[], &p);
                let mut grid = Vec::new();
                decentralized_rows_among(i, lists[i].iter().copied(), &positions, &alphas, &env, &[], &p, &mut grid);
                assert_eq!(full, grid, "robot {i}");
                assert!(lists[i].windows(2).all(|w| w[0] < w[1]));
                near_rows += full.len();
            }
        }
        assert!(near_rows > 300, "the crowds made pair rows: {near_rows}");
        assert!(neighbours(&[Vec2::zeros(); 10], &[0.2; 10], &params()).is_none(), "few robots: scan them all");
    }

    #[test]
    fn pair_row_matches_formula_7() {
        let p = params();
        let r = robot_pair_row(Vec2::new(0.0, 0.0), Vec2::new(0.3, 0.4), 0.2, 0.1, 1, &p);
        // dp = (-0.3, -0.4), ||dp|| = 0.5, h = 0.35
        assert_eq!(r.a, Vec2::new(0.3, 0.4));
        let b = 100.0 * 0.35f64.powi(3) * 0.5;
        assert!((r.b - b * 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(r.kind, RowKind::Robot { j: 1 });
    }

    #[test]
    fn obstacle_row_uses_dual_norm() {
        let p = params();
        let mut o = ObstacleState { position: Vec2::new(0.3, 0.4), max_speed: 0.1, speed_norm: SpeedNorm::L2 };
        let b0 = barrier_b(0.5, 0.15, 100.0);
        let r = obstacle_row(Vec2::zeros(), &o, 0, &p);
        assert!((r.b - (b0 - 0.5 * 0.1)).abs() < 1e-12);
        o.speed_norm = SpeedNorm::Linf;
        let r = obstacle_row(Vec2::zeros(), &o, 0, &p);
        assert!((r.b - (b0 - 0.7 * 0.1)).abs() < 1e-12);
    }

    #[test]
    fn wall_row_uses_closest_point() {
        let p = params();
        let seg = Segment::new(Vec2::new(-1.0, 1.0), Vec2::new(1.0, 1.0));
        let r = segment_row(Vec2::new(0.5, 0.5), &seg, RowKind::Wall { segment: 0 }, &p);
        assert_eq!(r.a, Vec2::new(0.0, 0.5));
        assert!((r.b - barrier_b(0.5, 0.15, 100.0)).abs() < 1e-12);
    }

    #[test]
    fn pruning_drops_exactly_the_rows_the_box_implies() {
        let p = params();
        let alpha = 0.2;
        let cut = pair_cutoff_distance(alpha, alpha, &p);
        for k in 0..200 {
            let d = 0.15 + 0.005 * k as f64;
            for angle in [0.0, 0.3, std::f64::consts::FRAC_PI_4] {
                let pj = Vec2::new(d * f64::cos(angle), d * f64::sin(angle));
                let r = robot_pair_row(Vec2::zeros(), pj, alpha, alpha, 1, &p);
                // Brute force over the box corners (a linear function peaks at a corner).
                let worst = [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
                    .iter()
                    .map(|&(x, y)| r.a.dot(&Vec2::new(x * alpha, y * alpha)))
                    .fold(f64::MIN, f64::max);
                assert_eq!(can_be_active(&r, alpha), worst > r.b);
                if d > cut {
                    assert!(!can_be_active(&r, alpha), "d = {d} beyond cutoff {cut}");
                }
            }
        }
        for r in speed_box_rows(alpha) {
            assert!(can_be_active(&r, alpha));
        }
    }

    #[test]
    fn sensing_radius_filters_robots_and_obstacles_only() {
        let mut p = params();
        p.sensing_radius = Some(0.5);
        let positions = [Vec2::zeros(), Vec2::new(0.4, 0.0), Vec2::new(0.6, 0.0)];
        let alphas = [0.2; 3];
        let obstacles = [
            ObstacleState { position: Vec2::new(0.0, 0.45), max_speed: 0.1, speed_norm: SpeedNorm::L2 },
            ObstacleState { position: Vec2::new(0.0, 0.55), max_speed: 0.1, speed_norm: SpeedNorm::L2 },
        ];
        let discs = [Disc { center: Vec2::new(5.0, 5.0), radius: 0.1 }];
        let walls = [Segment::new(Vec2::new(9.0, 0.0), Vec2::new(9.0, 1.0))];
        let env = Environment { obstacles: &obstacles, walls: &walls, discs: &discs };
        let rows = within(0, &positions, &alphas, &env, &[], &p, f64::INFINITY);
        let kinds: Vec<RowKind> = rows.iter().map(|r| r.kind).collect();
        assert_eq!(kinds, vec![RowKind::Robot { j: 1 }, RowKind::Obstacle { j: 0 }, RowKind::Disc { k: 0 }, RowKind::Wall { segment: 0 }]);
    }

    /// The rows `decentralized_rows_within` leaves out hold at every input
    /// of the widened box (checked on its corners and a grid), and what it
    /// keeps is the rows before pruning in their order, so pruning it gives
    /// the pruned rows.
    #[test]
    fn the_rows_left_out_of_the_recheck_hold_in_the_widened_box() {
        let p = params();
        let positions = [Vec2::new(1.0, 1.0), Vec2::new(1.3, 1.0), Vec2::new(3.0, 3.0)];
        let alphas = [0.2; 3];
        let walls: Vec<Segment> = (0..40)
            .map(|k| {
                let d = 0.1 + 0.02 * k as f64;
                Segment::new(Vec2::new(1.0 + d, 0.0), Vec2::new(1.0 + d, 2.0))
            })
            .collect();
        let boundaries = [Segment::new(Vec2::new(0.0, 1.2), Vec2::new(2.0, 1.2)), Segment::new(Vec2::new(0.0, 2.5), Vec2::new(2.0, 2.5))];
        let env = Environment { obstacles: &[], walls: &walls, discs: &[] };
        let all = within(0, &positions, &alphas, &env, &boundaries, &p, f64::INFINITY);
        let speed = 1.5 * alphas[0];
        let kept = within(0, &positions, &alphas, &env, &boundaries, &p, speed);
        let left_out: Vec<&Row> = all.iter().filter(|r| !kept.contains(r)).collect();
        assert!(left_out.len() > 20 && kept.len() > 5, "{} left out, {} kept", left_out.len(), kept.len());
        assert!(kept.iter().all(|r| all.contains(r)));
        for r in &left_out {
            for x in -10..=10 {
                for y in -10..=10 {
                    let u = Vec2::new(x as f64, y as f64) * (speed / 10.0);
                    assert!(r.a.dot(&u) < r.b, "{r:?} fails at {u}");
                }
            }
        }
        assert_eq!(prune(kept, alphas[0]), prune(all.clone(), alphas[0]));
        assert_eq!(decentralized_rows(0, &positions, &alphas, &env, &boundaries, &p), prune(all, alphas[0]));
    }

    #[test]
    fn nominal_is_clipped_to_box() {
        let u = nominal_input(Vec2::zeros(), Vec2::new(1.0, -0.05), 1.0, 0.2);
        assert_eq!(u, Vec2::new(0.2, -0.05));
    }
}
