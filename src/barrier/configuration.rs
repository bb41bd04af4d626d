//! One team's barrier controller checked on one configuration: the model of
//! what the plan lets a team's robots be doing (which group moves along which
//! transition, where the other groups are), the placement rules of a
//! configuration, and [`evaluate`], which runs the deployed controller
//! (`controller`) on it and checks the properties of section 3.3 of
//! docs/reference.md for one control period `dt`, and what the fallback costs.
//!
//! Frames (`controller::Frame`). A group is AT a region `r` or MOVING between `r1` and `r2`; its
//! frame is its region pair (`plan::RegionPair { from, to }`, equal when AT). A robot of that group is
//! placed in `region(from) ∪ region(to)`, drives to the goal of `to`, and has
//! region-invariance virtual walls on the boundary of that area where it is
//! not a wall and not shared by the two regions (section 3.3.5 and
//! `Plan::frame_boundary`), which it must keep `D_s` from. The campaign's
//! moves are the groups' transitions and, for each region a group has a
//! state in, the group parked AT it. A
//! dynamic obstacle is placed anywhere in its area: the union of the regions
//! the plan says it may be in (`dynamic_obstacles[].regions`, an assumption
//! the certificate prints), or the boundary.
//!
//! Teams together. The robots of the other teams are part of every
//! configuration, as the neighbours they are in the deployed controller:
//! their groups come after the team's own (`TeamModel::guests`), each with
//! its own speed bound `alpha` (so a pair of robots of two teams splits
//! (5) into (7) and (8) with `alpha_i / (alpha_i + alpha_j)`), placed in an
//! occupancy drawn from their own team's reachable occupancies (teams do not
//! synchronize with each other, so the joint occupancies are the product),
//! or, when those are not known, each group AT one of its states' regions.
//! Every property is checked for every robot of the configuration; the
//! team's moves choose what is sampled, the strata focus on its own robots.
//!
//! Properties (one configuration, all robots):
//! - `feasible`: every QP has a solution (decentralized: the exact 2-variable
//!   solver, infeasibility proved by its Farkas certificate; centralized: the
//!   2N QP, by independent blocks (`decomposed_qp`; the re-check solves it
//!   undivided with clarabel), accepted only after our residual re-check; a solver
//!   infeasibility claim is a failure only when some robot's own rows already
//!   have a verifying Farkas certificate, else the sample is undecided);
//! - `rows-hold`: the input satisfies every unpruned row and box, recomputed
//!   (but the rows of segments far enough that every input within 1.5
//!   times the box holds them with room, `controller::Rows::unpruned`);
//! - `step-safe`: after an Euler step of `dt`, each obstacle moving at full
//!   speed straight at each robot, every `h` (robots, obstacles, discs, walls) is `>= 0`;
//! - `region-invariant`: after the step every robot is in its frame's area
//!   (the union of the frame's regions) and `>= D_s` from its virtual walls
//!   (the stretches of the area's boundary that are not walls and not shared
//!   by the frame's two regions);
//! - `nominal-kept`: robots whose nominal input satisfies every row get it
//!   back unchanged (exactly for the exact solver, within 1e-6 for clarabel);
//!   in a centralized team, every robot of a group of coupled robots whose
//!   rows all hold at the nominal inputs (see `kept_groups`), so the check
//!   applies even when some other robot of the team must deviate;
//! - `fallback`: where some QP has no accepted solution, the inputs that run
//!   (`controller::CompiledPlan::applied_inputs`: the plan's fallback for the
//!   robots without a solution, the whole team in centralized mode, and the
//!   solved robots' own inputs) keep every `h` of `step-safe` `>= 0` after
//!   the step; it holds wherever every QP is solved (the fallback does not
//!   run; margin `+inf`, never shown). So its bound is on the probability
//!   that the fallback runs *and* leaves some `h < 0`.
//!
//! As deployed (`TeamModel::deployed`: a robot model, an acceleration
//! limit, a position error or a latency anywhere in the plan), a
//! configuration's positions are the true ones and its [`Draws`] say what
//! the controller read: each robot and obstacle at `p - v_prev L + e`
//! (moved with its previous velocity during the latency `L`, off by its
//! estimate error `e`). Rows, QPs, `feasible`, `rows-hold` and
//! `nominal-kept` are about what it read; `step-safe`, `region-invariant`
//! and `fallback` about the true period ([`TeamModel::moved`]: the
//! acceleration limit from `v_prev`, the unicycle's exact arc from its
//! heading) against the floors where the bodies touch (`robot::margin`),
//! not `D_s`. A failure where the acceleration limit cut an input is
//! undecided: the drawn previous velocity is not shown reachable.
//!
//! Margins (smaller is worse, negative is a violation): feasible: the
//! smallest Chebyshev depth of a robot's input polygon (m/s, [`chebyshev_depth`](super::depth::chebyshev_depth));
//! rows-hold: minus the largest relative violation; step-safe: the smallest
//! post-step `h` (m); region-invariant: the smallest post-step distance to
//! the virtual walls minus `D_s`, or minus the distance to the area when the
//! robot left it (m); nominal-kept: minus the largest
//! deviation from a safe nominal input (m/s); fallback: the smallest
//! post-step `h` under the fallback (m).
//!
//! Edge: pure computation on plain data; sampling, search and certificate
//! rendering live in `campaign`, `worst_case` and `crate::verify::barrier`.

// `!(x <= y)` is deliberate: NaN never passes a check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::borrow::Cow;
use std::collections::BTreeMap;

use super::constraints::{
    max_relative_violation, max_relative_violation_of, nominal_input, prune, relative_violation, speed_box_rows, BarrierParams, RowKind,
    REL_TOL,
};
use super::controller::{CompiledPlan, Decision, Detail, Frame, Rows, Situation, Solver};
use super::decomposed_qp::block_roots;
use super::depth::{chebyshev_depth_below, depth_at};
use super::exact_qp::{solve_exact, ExactOutcome, FarkasCertificate};
use super::joint_farkas::JointFarkas;
use super::sampling::{uniform_in_disc, worst_obstacle_distance};
use crate::geom::{Segment, Vec2};
use crate::plan::{ControllerMode, Plan, RegionPair, RobotModel, Roster, SpeedNorm, TeamEntry};
use crate::robot::margin::reach;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// The sampled properties, in certificate order.
pub use crate::ids::Property;

/// A transition of one group that the campaign samples, with the occupancies
/// of the whole team (one `RegionPair` per group) it can happen in;
/// `from_state == to_state` is the group parked AT that state's region.
#[derive(Clone, Debug)]
pub struct Move {
    pub group: usize,
    pub from_state: usize,
    pub to_state: usize,
    /// `None`: every other group independently AT any of its states' regions.
    pub occupancies: Option<Vec<Vec<RegionPair>>>,
}

/// Everything about one team that a configuration is checked against: the
/// compiled plan the controller reads, and the team's robots, groups and the
/// moves the campaign samples.
#[derive(Clone, Debug)]
pub struct TeamModel {
    pub compiled: CompiledPlan,
    /// The teams, groups and robots of every configuration: the team's own
    /// first (the roster's team 0, [`TeamModel::own`]), then every other
    /// team's in plan order (see `guests`).
    pub roster: Roster,
    /// `alpha` of each group's team.
    pub group_alpha: Vec<f64>,
    /// The other teams (the roster's teams `1..`), in plan order.
    pub guests: Vec<Guest>,
    /// Per group: its states' region indices, and the states' names.
    pub state_regions: Vec<Vec<usize>>,
    pub state_names: Vec<Vec<String>>,
    /// Distinct regions of each group's states, sorted.
    pub group_regions: Vec<Vec<usize>>,
    pub moves: Vec<Move>,
    /// Transitions with no reachable occupancy (never sampled).
    pub unreachable_moves: usize,
    /// Whether the occupancies came from the temporal check.
    pub reachable_given: bool,
    /// Per cached frame: the wall segments and the virtual walls that come
    /// within `2 D_s` of its area (where the campaign's strata put robots).
    near: BTreeMap<RegionPair, NearSegments>,
    /// `None` for an ideal plan: single integrators without an acceleration
    /// limit, no position error, no latency.
    pub deployed: Option<Deployed>,
}

/// Another team whose robots are neighbours in every configuration.
#[derive(Clone, Debug)]
pub struct Guest {
    /// Its index in the model's roster (its groups are that team's there).
    pub team: usize,
    /// Its reachable occupancies (one region pair per group of that team),
    /// deduplicated and sorted; `None`: not known.
    pub occupancies: Option<Vec<Vec<RegionPair>>>,
}

/// The segments near a frame's area (see [`TeamModel::near_segments`]).
#[derive(Clone, Debug, Default)]
pub struct NearSegments {
    pub walls: Vec<Segment>,
    pub virtual_walls: Vec<Segment>,
    /// Boxes (min, max corner) whose points every segment above passes by
    /// its bounding box as farther than `D_s` (`Segment::box_clear_of_box`):
    /// each polygon of the frame's area inset by a little over `D_s`, where
    /// that holds.
    clear: Vec<(Vec2, Vec2)>,
}

impl NearSegments {
    /// Whether `p` lies in one of the [`NearSegments::clear`] boxes, so that
    /// no segment is within `D_s` of it by its bounding box.
    fn clear_at(&self, p: Vec2) -> bool {
        self.clear.iter().any(|(lo, hi)| lo.x <= p.x && p.x <= hi.x && lo.y <= p.y && p.y <= hi.y)
    }
}

/// A frame and its near segments ([`TeamModel::near_segments`]), looked up
/// again only when the region pair changes: a group's robots are numbered
/// together, so a pass over the robots looks up once per group.
pub struct FrameLookup<'m> {
    model: &'m TeamModel,
    last: Option<(RegionPair, Cow<'m, Frame>, Cow<'m, NearSegments>)>,
}

impl<'m> FrameLookup<'m> {
    pub fn new(model: &'m TeamModel) -> FrameLookup<'m> {
        FrameLookup { model, last: None }
    }

    /// The frame of `pair` and the segments near it.
    pub fn get(&mut self, pair: RegionPair) -> (&Frame, &NearSegments) {
        if self.last.as_ref().is_some_and(|(p, _, _)| *p != pair) {
            self.last = None;
        }
        let model = self.model;
        let (_, frame, near) = self.last.get_or_insert_with(|| (pair, model.compiled.frame(pair), model.near_segments(pair)));
        (frame, near)
    }
}

/// The segments of `segments` that come within `reach` of `area`.
fn near_area(segments: &[Segment], area: &[crate::geom::Polygon], reach: f64) -> Vec<Segment> {
    segments
        .iter()
        .filter(|s| {
            area.iter().any(|poly| poly.contains(s.a) || poly.contains(s.b) || poly.edges().any(|e| e.distance_to_segment(s) <= reach))
        })
        .copied()
        .collect()
}

fn near_segments(cp: &CompiledPlan, frame: &Frame) -> NearSegments {
    let ds = cp.params.safety_distance;
    let reach = 2.0 * ds;
    let walls = near_area(&cp.walls, &frame.area, reach);
    let virtual_walls = near_area(&frame.virtual_walls, &frame.area, reach);
    let inset = ds * (1.0 + 1e-6) + 1e-6;
    let clear = frame
        .area
        .iter()
        .map(|poly| {
            let (lo, hi) = poly.bbox();
            (lo + Vec2::new(inset, inset), hi - Vec2::new(inset, inset))
        })
        .filter(|&(lo, hi)| lo.x <= hi.x && lo.y <= hi.y && walls.iter().chain(&virtual_walls).all(|s| s.box_clear_of_box(lo, hi, ds)))
        .collect();
    NearSegments { walls, virtual_walls, clear }
}

/// A configuration: the move being made, the team's occupancy, positions
/// (the true ones), and, for robots as deployed, what the controller's view
/// and the period's motion draw.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    pub move_index: usize,
    pub occupancy: Vec<RegionPair>,
    pub robots: Vec<Vec2>,
    pub obstacles: Vec<Vec2>,
    /// `None` for an ideal plan (the controller sees the true positions).
    pub deployed: Option<Draws>,
}

/// One element of a configuration that a search moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Moved {
    Robot(usize),
    Obstacle(usize),
}

/// What robots as deployed add to a plan (`TeamModel::deployed`): every
/// position a controller reads is off by at most `position_error` and
/// `latency` old, and each group's team has its robot model.
#[derive(Clone, Debug, PartialEq)]
pub struct Deployed {
    pub position_error: f64,
    pub latency: f64,
    /// Per group (the model's group order): its team's robot model.
    pub models: Vec<RobotModel>,
}

/// The draws of one configuration as deployed (see the module comment):
/// per robot its estimate error, the velocity it applied in the period
/// before, and its heading (0 for a single integrator); per obstacle its
/// estimate error and its velocity before.
#[derive(Clone, Debug, PartialEq)]
pub struct Draws {
    pub errors: Vec<Vec2>,
    pub previous: Vec<Vec2>,
    pub headings: Vec<f64>,
    pub obstacle_errors: Vec<Vec2>,
    pub obstacle_previous: Vec<Vec2>,
}

/// Outcome of one property on one configuration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PropertyStatus {
    Holds,
    Fails,
    /// A solver gave no usable answer and nothing proves a failure.
    Undecided,
    NotChecked,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PropertyCheck {
    pub status: PropertyStatus,
    pub margin: f64,
    /// The robot with the worst margin, if any.
    pub robot: Option<usize>,
}

impl PropertyCheck {
    fn new() -> Self {
        PropertyCheck { status: PropertyStatus::Holds, margin: f64::INFINITY, robot: None }
    }
    fn not_checked() -> Self {
        PropertyCheck { status: PropertyStatus::NotChecked, margin: f64::INFINITY, robot: None }
    }
    fn observe(&mut self, margin: f64, robot: usize) {
        if margin < self.margin || self.robot.is_none() && !(margin >= self.margin) {
            self.margin = margin;
            self.robot = Some(robot);
        }
    }
}

#[derive(Clone, Debug)]
pub struct Evaluation {
    pub checks: [PropertyCheck; Property::COUNT],
    /// The QPs' solutions; zero for a robot whose QP has none.
    pub inputs: Vec<Vec2>,
    /// The inputs that run: `inputs`, or the plan's fallback where some QP
    /// has no accepted solution (`controller::CompiledPlan::applied_inputs`).
    pub applied: Vec<Vec2>,
    pub nominal: Vec<Vec2>,
    /// Robots whose QP is proved infeasible, with the verifying certificate.
    pub certificates: Vec<(usize, FarkasCertificate)>,
    /// A centralized team whose joint QP is proved infeasible while no
    /// robot's own rows are: the verifying certificate over all rows.
    pub joint_certificate: Option<JointFarkas>,
    /// Deadlock precondition: input almost zero, nominal not, away from the goal.
    pub stopped: Vec<usize>,
    /// Of the `stopped` robots, those with a static wall or disc cutting the
    /// straight segment to the goal whose QP with its static rows alone
    /// (walls, discs, region boundaries) also returns an almost zero input:
    /// the one-robot-one-wall deadlock. (Only a stopped robot is asked: every
    /// reader wants the stopped robots that are wall-blocked.)
    pub wall_blocked: Vec<usize>,
}

fn signed_margin_min(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.min(b)
    }
}

/// The moves the campaign samples for `team`'s groups, each with its
/// reachable occupancies (`None`: not known), and the number of
/// transitions left out because no reachable occupancy has them.
fn sampled_moves(team: &crate::plan::Team, reachable: Option<&[Vec<RegionPair>]>) -> (Vec<Move>, usize) {
    let mut moves = Vec::new();
    let mut unreachable_moves = 0;
    // The reachable occupancies with group `g` at `pair` (None: not known).
    let occupancies_with = |g: usize, pair: RegionPair| {
        reachable.map(|occ| {
            let mut v: Vec<Vec<RegionPair>> = occ.iter().filter(|o| o.len() == team.groups.len() && o[g] == pair).cloned().collect();
            v.sort();
            v.dedup();
            v
        })
    };
    for (g, grp) in team.groups.iter().enumerate() {
        for (q, succ) in grp.lts.succ.iter().enumerate() {
            for &q2 in succ {
                let occupancies = occupancies_with(g, RegionPair::new(grp.lts.states[q].region, grp.lts.states[q2].region));
                if occupancies.as_ref().is_some_and(|v| v.is_empty()) {
                    unreachable_moves += 1;
                    continue;
                }
                moves.push(Move { group: g, from_state: q, to_state: q2, occupancies });
            }
        }
        // Parked: the group AT each region of its states (the first state
        // there), so that configurations where no group of the team is
        // moving (a single group's stay, every group at a barrier) are
        // sampled too.
        for (q, st) in grp.lts.states.iter().enumerate() {
            if grp.lts.states[..q].iter().any(|s| s.region == st.region) {
                continue;
            }
            let occupancies = occupancies_with(g, RegionPair::at(st.region));
            if occupancies.as_ref().is_some_and(|v| v.is_empty()) {
                continue;
            }
            moves.push(Move { group: g, from_state: q, to_state: q, occupancies });
        }
    }
    (moves, unreachable_moves)
}

impl TeamModel {
    /// Builds the model of `plan.teams[team_index]`; `None` if out of range.
    pub fn new(plan: &Plan, team_index: usize, reachable: Option<&[Vec<RegionPair>]>) -> Option<Self> {
        // The team's own groups, then every other team's, in plan order.
        let order = crate::plan::roster::teams_led_by(plan, team_index)?;
        let (team, roster) = (order[0], Roster::of_teams(&order));
        let all_groups: Vec<(&crate::plan::Group, f64)> =
            order.iter().flat_map(|t| t.groups.iter().map(move |g| (g, t.max_speed))).collect();
        let guests = (1..order.len()).map(|t| Guest { team: t, occupancies: None }).collect();
        let state_regions: Vec<Vec<usize>> = all_groups.iter().map(|(g, _)| g.lts.states.iter().map(|s| s.region).collect()).collect();
        let group_regions: Vec<Vec<usize>> = state_regions
            .iter()
            .map(|v| {
                let mut v = v.clone();
                v.sort_unstable();
                v.dedup();
                v
            })
            .collect();
        let (moves, unreachable_moves) = sampled_moves(team, reachable);
        let compiled = CompiledPlan::new(plan);
        let near = compiled.frames().map(|f| (f.pair, near_segments(&compiled, f))).collect();
        Some(TeamModel {
            compiled,
            roster,
            group_alpha: all_groups.iter().map(|(_, a)| *a).collect(),
            guests,
            state_names: all_groups.iter().map(|(g, _)| g.lts.states.iter().map(|s| s.name.clone()).collect()).collect(),
            state_regions,
            group_regions,
            moves,
            unreachable_moves,
            reachable_given: reachable.is_some(),
            near,
            deployed: Deployed::of(plan, &order),
        })
    }

    /// The wall segments and virtual walls within `2 D_s` of the area of the
    /// frame of `pair` (computed once per cached frame).
    pub fn near_segments(&self, pair: RegionPair) -> Cow<'_, NearSegments> {
        match self.near.get(&pair) {
            Some(n) => Cow::Borrowed(n),
            None => Cow::Owned(near_segments(&self.compiled, &self.compiled.frame(pair))),
        }
    }

    /// The model's own team (the roster's first).
    pub fn own(&self) -> &TeamEntry {
        self.roster.team(0)
    }

    /// The name of the model's own team.
    pub fn team_name(&self) -> &str {
        &self.own().name
    }

    /// Gives the reachable occupancies of the other team `team` (by name),
    /// from which its robots' occupancy is drawn.
    pub fn set_guest_occupancies(&mut self, team: &str, reachable: &[Vec<RegionPair>]) {
        let roster = &self.roster;
        if let Some(g) = self.guests.iter_mut().find(|g| roster.team(g.team).name == team) {
            let groups = roster.team(g.team).groups.len();
            let mut v: Vec<Vec<RegionPair>> = reachable.iter().filter(|o| o.len() == groups).cloned().collect();
            v.sort();
            v.dedup();
            g.occupancies = (!v.is_empty()).then_some(v);
        }
    }

    /// Whether every sampled occupancy is a reachable one: the team's own,
    /// and every other team's.
    pub fn shown_reachable(&self) -> bool {
        self.reachable_given && self.guests.iter().all(|g| g.occupancies.is_some())
    }

    /// The speed bound of robot `i` (its team's `alpha`).
    pub fn alpha_of(&self, i: usize) -> f64 {
        self.group_alpha[self.roster.group_of(i)]
    }

    /// The region pair of the moving group of `move_index`.
    pub fn move_pair(&self, move_index: usize) -> RegionPair {
        let m = &self.moves[move_index];
        let s = &self.state_regions[m.group];
        RegionPair::new(s[m.from_state], s[m.to_state])
    }

    pub fn robots(&self) -> usize {
        self.roster.robots().len()
    }

    /// Whether the configuration obeys every placement rule (see the module comment).
    pub fn valid(&self, c: &Config) -> bool {
        self.valid_apart(c, None)
    }

    /// The part of [`TeamModel::valid`] that does not involve element
    /// `moved` of `c` (every check when `None`), and, [`TeamModel::valid_for`],
    /// the part that does: `valid(c)` is `valid_apart(c, Some(m)) &&
    /// valid_for(c, m)`, and a configuration that differs from another in
    /// element `m` alone has the other's `valid_apart(_, Some(m))`.
    pub fn valid_apart(&self, c: &Config, moved: Option<Moved>) -> bool {
        if !self.structure_ok(c) {
            return false;
        }
        let ds = self.compiled.params.safety_distance;
        let is = |m: Moved| moved == Some(m);
        let finite = |p: &Vec2| p.x.is_finite() && p.y.is_finite();
        let mut lookup = FrameLookup::new(self);
        let robots_ok = c.robots.iter().enumerate().all(|(i, &p)| {
            is(Moved::Robot(i))
                || finite(&p) && {
                    let (frame, near) = lookup.get(c.occupancy[self.roster.group_of(i)]);
                    self.admissible_in(p, frame, near)
                }
        });
        let obstacles_ok = c
            .obstacles
            .iter()
            .zip(&self.compiled.obstacles)
            .enumerate()
            .all(|(o, (p, info))| is(Moved::Obstacle(o)) || finite(p) && info.inside(*p));
        robots_ok
            && obstacles_ok
            && c.robots.iter().enumerate().all(|(i, &p)| {
                is(Moved::Robot(i))
                    || !c.robots[i + 1..].iter().enumerate().any(|(k, q)| !is(Moved::Robot(i + 1 + k)) && (p - q).norm() < ds)
                        && !c.obstacles.iter().enumerate().any(|(o, q)| !is(Moved::Obstacle(o)) && (p - q).norm() < ds)
            })
    }

    /// The part of [`TeamModel::valid`] that involves element `moved`: it is
    /// finite, where it may be, and `D_s` from every robot and obstacle
    /// (see [`TeamModel::valid_apart`]).
    pub fn valid_for(&self, c: &Config, moved: Moved) -> bool {
        let ds = self.compiled.params.safety_distance;
        let finite = |p: &Vec2| p.x.is_finite() && p.y.is_finite();
        match moved {
            Moved::Robot(i) => {
                let Some(&p) = c.robots.get(i) else { return false };
                finite(&p)
                    && self.admissible_robot(c, i)
                    && !c.robots.iter().enumerate().any(|(j, q)| j != i && (p - q).norm() < ds)
                    && !c.obstacles.iter().any(|q| (p - q).norm() < ds)
            }
            Moved::Obstacle(o) => {
                let (Some(&p), Some(info)) = (c.obstacles.get(o), self.compiled.obstacles.get(o)) else { return false };
                finite(&p) && info.inside(p) && !c.robots.iter().any(|q| (*q - p).norm() < ds)
            }
        }
    }

    fn structure_ok(&self, c: &Config) -> bool {
        c.robots.len() == self.robots()
            && c.obstacles.len() == self.compiled.obstacles.len()
            && c.occupancy.len() == self.roster.groups().len()
            && c.move_index < self.moves.len()
    }

    fn admissible_robot(&self, c: &Config, i: usize) -> bool {
        let pair = c.occupancy[self.roster.group_of(i)];
        self.admissible_in(c.robots[i], &self.compiled.frame(pair), &self.near_segments(pair))
    }

    /// `CompiledPlan::admissible(p, frame)` with the segments `near` the
    /// frame's area ([`TeamModel::near_segments`]) in place of every wall and
    /// virtual wall: the answer is the same, since a point of the area is
    /// more than `2 D_s` from the others and the test is `D_s`.
    pub fn admissible_in(&self, p: Vec2, frame: &Frame, near: &NearSegments) -> bool {
        if near.clear_at(p) {
            // No segment is near by its box: none would be measured.
            return self.compiled.admissible_among(p, frame, &[], &[]);
        }
        self.compiled.admissible_among(p, frame, &near.walls, &near.virtual_walls)
    }

    /// [`TeamModel::valid`] as first written, every check in one pass.
    #[cfg(test)]
    pub fn valid_in_one_pass(&self, c: &Config) -> bool {
        let ds = self.compiled.params.safety_distance;
        if c.robots.len() != self.robots()
            || c.obstacles.len() != self.compiled.obstacles.len()
            || c.occupancy.len() != self.roster.groups().len()
            || c.move_index >= self.moves.len()
        {
            return false;
        }
        let all_finite = c.robots.iter().chain(&c.obstacles).all(|p| p.x.is_finite() && p.y.is_finite());
        let obstacle_inside = c.obstacles.iter().zip(&self.compiled.obstacles).all(|(&o, info)| info.inside(o));
        if !all_finite || !obstacle_inside {
            return false;
        }
        for (i, &p) in c.robots.iter().enumerate() {
            let frame = self.compiled.frame(c.occupancy[self.roster.group_of(i)]);
            if !self.compiled.admissible(p, &frame) {
                return false;
            }
            if c.robots[i + 1..].iter().chain(&c.obstacles).any(|q| (p - q).norm() < ds) {
                return false;
            }
        }
        true
    }
}

impl Deployed {
    /// The plan's robots as deployed, groups in the order of `teams`;
    /// `None` when the plan is ideal.
    fn of(plan: &Plan, teams: &[&crate::plan::Team]) -> Option<Deployed> {
        let ideal = plan.robots.position_error == 0.0 && plan.controller.latency == 0.0 && teams.iter().all(|t| t.model.is_ideal());
        (!ideal).then(|| Deployed {
            position_error: plan.robots.position_error,
            latency: plan.controller.latency,
            models: teams.iter().flat_map(|t| t.groups.iter().map(|_| t.model.clone())).collect(),
        })
    }
}

/// A velocity uniform in the set of speed bound `beta` in `norm`.
fn uniform_velocity(rng: &mut ChaCha8Rng, beta: f64, norm: SpeedNorm) -> Vec2 {
    match norm {
        SpeedNorm::L2 => uniform_in_disc(rng, beta),
        SpeedNorm::Linf => Vec2::new(rng.gen_range(-beta..=beta), rng.gen_range(-beta..=beta)),
    }
}

impl TeamModel {
    /// The draws of a configuration with these robots as deployed (see the
    /// module comment), in this order: each robot's estimate error, previous
    /// velocity and heading, then each obstacle's error and previous velocity;
    /// a term the plan does not have is not drawn (it is zero).
    pub fn draw(&self, d: &Deployed, robots: usize, rng: &mut ChaCha8Rng) -> Draws {
        let (delta, lat) = (d.position_error, d.latency);
        let mut out = Draws {
            errors: Vec::with_capacity(robots),
            previous: Vec::with_capacity(robots),
            headings: Vec::with_capacity(robots),
            obstacle_errors: Vec::new(),
            obstacle_previous: Vec::new(),
        };
        for i in 0..robots {
            let m = &d.models[self.roster.group_of(i)];
            out.errors.push(if delta > 0.0 { uniform_in_disc(rng, delta) } else { Vec2::zeros() });
            let moved = lat > 0.0 || m.max_acceleration.is_some();
            out.previous.push(if moved { uniform_velocity(rng, self.alpha_of(i), SpeedNorm::Linf) } else { Vec2::zeros() });
            out.headings.push(if m.unicycle().is_some() { rng.gen_range(0.0..std::f64::consts::TAU) } else { 0.0 });
        }
        for o in &self.compiled.obstacles {
            out.obstacle_errors.push(if delta > 0.0 { uniform_in_disc(rng, delta) } else { Vec2::zeros() });
            out.obstacle_previous.push(if lat > 0.0 { uniform_velocity(rng, o.max_speed, o.norm) } else { Vec2::zeros() });
        }
        out
    }

    /// The positions the controller reads: the true ones for an ideal plan;
    /// as deployed, where each robot and obstacle was `latency` ago (moving
    /// with its previous velocity), off by its estimate error.
    pub fn seen<'c>(&self, c: &'c Config) -> Cow<'c, Config> {
        let (Some(d), Some(w)) = (&self.deployed, &c.deployed) else { return Cow::Borrowed(c) };
        let lat = d.latency;
        let mut s = c.clone();
        for (k, p) in s.robots.iter_mut().enumerate() {
            *p += w.errors[k] - w.previous[k] * lat;
        }
        for (k, p) in s.obstacles.iter_mut().enumerate() {
            *p += w.obstacle_errors[k] - w.obstacle_previous[k] * lat;
        }
        s.deployed = None;
        Cow::Owned(s)
    }

    /// The true distance robot `i`'s row with robot `j` must keep, as
    /// deployed (`robot::margin`: the bodies touch; `D_s` without bodies).
    fn floor_pair(&self, d: &Deployed, i: usize, j: usize) -> f64 {
        let ds = self.compiled.params.safety_distance;
        match (reach(&d.models[self.roster.group_of(i)]), reach(&d.models[self.roster.group_of(j)])) {
            (Some(a), Some(b)) => (a + b).min(ds),
            _ => ds,
        }
    }

    /// The same from walls, region edges and discs.
    fn floor_static(&self, d: &Deployed, i: usize) -> f64 {
        let ds = self.compiled.params.safety_distance;
        reach(&d.models[self.roster.group_of(i)]).map_or(ds, |a| a.min(ds))
    }

    /// The same from a dynamic obstacle (taken to have the robot's own body).
    fn floor_obstacle(&self, d: &Deployed, i: usize) -> f64 {
        let ds = self.compiled.params.safety_distance;
        let m = &d.models[self.roster.group_of(i)];
        match (reach(m), m.body_radius) {
            (Some(a), Some(r)) => (a + r).min(ds),
            _ => ds,
        }
    }

    /// Robot `i`'s controlled point after one period with the commanded
    /// input `u`, as deployed: an acceleration limit moves the previous
    /// velocity towards `u` by at most `a dt`, a unicycle follows the exact
    /// arc of its limited commands from its heading; and whether the
    /// acceleration limit cut the input.
    fn moved(&self, d: &Deployed, w: &Draws, p: Vec2, i: usize, u: Vec2) -> (Vec2, bool) {
        let dt = self.compiled.dt;
        let m = &d.models[self.roster.group_of(i)];
        let mut applied = u;
        let mut cut = false;
        if let Some(a) = m.max_acceleration {
            let change = u - w.previous[i];
            if change.norm() > a * dt {
                applied = w.previous[i] + change * (a * dt / change.norm());
                cut = true;
            }
        }
        match m.unicycle() {
            None => (p + applied * dt, cut),
            Some(uni) => {
                let l = uni.projection_distance;
                let pose = crate::robot::kinematics::Pose::from_point(p, w.headings[i], l);
                let (_, _, end) = crate::robot::kinematics::unicycle_period(pose, applied, uni, dt);
                (end.point(l), cut)
            }
        }
    }
}

/// A robot with an input this small (relative to `alpha`) is "stopped".
pub const STOPPED_FRACTION: f64 = 1e-3;

/// Solves the team's controller on `c` and checks every property.
/// The configuration should be [`TeamModel::valid`]; an invalid one is evaluated anyway.
pub fn evaluate(model: &TeamModel, c: &Config, solver: Solver) -> Evaluation {
    evaluate_below(model, c, solver, f64::INFINITY)
}

/// [`evaluate`], with the `feasible` margin exact only when it is below
/// `depth_floor`: otherwise it is some number at least `depth_floor`, and
/// its robot need not be the one with the least depth (every other
/// check, status and margin is [`evaluate`]'s). A caller that keeps
/// only the margins below a known bound passes the bound.
///
/// A robot whose solved input (zero when its QP has none) lies deeper
/// than the floor by a relative 1e-6 is given that point's depth
/// ([`depth_at`]) without the search: its polygon's depth is at least
/// that. The search's answer agrees up to its own rounding, far below
/// that 1e-6 but on triples of nearly dependent rows.
pub fn evaluate_below(model: &TeamModel, c: &Config, solver: Solver, depth_floor: f64) -> Evaluation {
    let seen = model.seen(c);
    let scene = Scene::new(model, &seen, c);
    let decision = model.compiled.decide(&scene.situation(), &scene.rows, solver);
    let mut checks = [PropertyCheck::new(); Property::COUNT];
    let feasible = &mut checks[Property::Feasible.index()];
    let clear_of_floor = depth_floor + 1e-6 * (1.0 + depth_floor.abs());
    for (i, rows) in scene.rows.active.iter().enumerate() {
        let alpha = model.alpha_of(i);
        let at = if clear_of_floor.is_finite() { depth_at(rows, alpha, decision.inputs[i]) } else { f64::NAN };
        if at >= clear_of_floor {
            feasible.observe(at, i);
            continue;
        }
        // A depth at least the least one so far changes nothing (the check
        // keeps the first robot with the least), so its search may stop there.
        let floor = if feasible.robot.is_some() { feasible.margin.min(depth_floor) } else { depth_floor };
        feasible.observe(chebyshev_depth_below(rows, alpha, floor), i);
    }
    let certificates = decision.certificates();
    if decision.proved_infeasible() {
        checks[Property::Feasible.index()].status = PropertyStatus::Fails;
    } else if !decision.solved() {
        mark_undecided(&mut checks);
    }
    if !decision.solved() {
        for ch in &mut checks[Property::RowsHold.index()..Property::Fallback.index()] {
            *ch = PropertyCheck::not_checked();
        }
        let applied = model.compiled.applied_inputs(&scene.situation(), &scene.rows, &decision);
        let fallback = &mut checks[Property::Fallback.index()];
        let next = scene.next_positions(&applied);
        scene.step_clearance(&next.0, fallback);
        settle(fallback, next.1);
        return Evaluation {
            checks,
            inputs: decision.inputs,
            applied,
            nominal: scene.nominal,
            certificates,
            joint_certificate: decision.joint_certificate,
            stopped: Vec::new(),
            wall_blocked: Vec::new(),
        };
    }
    let nominal_checked = match model.compiled.mode {
        ControllerMode::Decentralized => scene.recheck_decentralized(&decision, solver, &mut checks),
        ControllerMode::Centralized => scene.recheck_centralized(&decision, &mut checks),
    };
    if !nominal_checked {
        checks[Property::NominalKept.index()] = PropertyCheck::not_checked();
    }
    // The fallback does not run: the property holds, with no margin to show.
    let inputs = decision.inputs;
    scene.one_step(&inputs, &mut checks);
    let (stopped, wall_blocked) = scene.deadlock_preconditions(&inputs);
    let applied = inputs.clone();
    Evaluation { checks, inputs, applied, nominal: scene.nominal, certificates, joint_certificate: None, stopped, wall_blocked }
}

/// A check whose margin is negative fails, unless an acceleration limit cut
/// some input of the period: the previous velocity it started from was
/// drawn, not shown reachable, so the failure is undecided.
fn settle(check: &mut PropertyCheck, cut: bool) {
    if !(check.margin >= 0.0) {
        check.status = if cut { PropertyStatus::Undecided } else { PropertyStatus::Fails };
    }
}

/// `feasible` is undecided unless something already decided it.
fn mark_undecided(checks: &mut [PropertyCheck; Property::COUNT]) {
    if checks[Property::Feasible.index()].status == PropertyStatus::Holds {
        checks[Property::Feasible.index()].status = PropertyStatus::Undecided;
    }
}

/// A configuration made ready for the controller: every robot's frame pair,
/// speed bound and nominal input, and the rows the controller builds from
/// them (kept unpruned too, for the re-check against every row), all from
/// the positions it reads (`c`); the period is checked on the true ones.
struct Scene<'a> {
    model: &'a TeamModel,
    c: &'a Config,
    truth: &'a Config,
    n: usize,
    alphas: Vec<f64>,
    pairs: Vec<RegionPair>,
    nominal: Vec<Vec2>,
    rows: Rows<'a>,
}

impl<'a> Scene<'a> {
    fn new(model: &'a TeamModel, c: &'a Config, truth: &'a Config) -> Scene<'a> {
        let cp = &model.compiled;
        let n = c.robots.len();
        let alphas: Vec<f64> = (0..n).map(|i| model.alpha_of(i)).collect();
        let pairs: Vec<RegionPair> = (0..n).map(|i| c.occupancy[model.roster.group_of(i)]).collect();
        let nominal: Vec<Vec2> = (0..n)
            .map(|i| {
                let target = crate::workspace::nearest(&cp.targets[pairs[i].to], c.robots[i]);
                nominal_input(c.robots[i], target, cp.params.nominal_gain, alphas[i])
            })
            .collect();
        let s = Situation { positions: &c.robots, alphas: &alphas, nominal: &nominal, frames: &pairs, obstacles: &c.obstacles };
        let rows = cp.rows(&s, Detail::WithUnpruned);
        Scene { model, c, truth, n, alphas, pairs, nominal, rows }
    }

    fn situation(&self) -> Situation<'_> {
        Situation {
            positions: &self.c.robots,
            alphas: &self.alphas,
            nominal: &self.nominal,
            frames: &self.pairs,
            obstacles: &self.c.obstacles,
        }
    }

    /// `rows-hold` (every unpruned row and the box, recomputed) and
    /// `nominal-kept` of the decentralized QPs; whether some robot's nominal
    /// input was safe (so `nominal-kept` was checked).
    fn recheck_decentralized(&self, decision: &Decision, solver: Solver, checks: &mut [PropertyCheck; Property::COUNT]) -> bool {
        let mut nominal_checked = false;
        for i in 0..self.n {
            let alpha = self.alphas[i];
            let (u, nominal) = (decision.inputs[i], self.nominal[i]);
            let speed_box = speed_box_rows(alpha);
            let all = || self.rows.unpruned[i].iter().chain(&speed_box);
            let v = max_relative_violation_of(all(), u);
            checks[Property::RowsHold.index()].observe(-v, i);
            let tol = if solver == Solver::Primary { REL_TOL } else { super::clarabel_qp::CLARABEL_ACCEPT_TOL };
            if !(v <= tol) {
                checks[Property::RowsHold.index()].status = PropertyStatus::Fails;
            }
            // Whether the largest violation is 0: whether no row's is above 0
            // (a row's is at least 0, or NaN, which the largest passes over).
            let nominal_norm = nominal.norm();
            if all().all(|r| !(relative_violation(r, nominal, nominal_norm) > 0.0)) {
                nominal_checked = true;
                let dev = (u - nominal).norm();
                checks[Property::NominalKept.index()].observe(-dev, i);
                let ok = if solver == Solver::Primary { dev == 0.0 } else { dev <= 1e-6 };
                if !ok {
                    checks[Property::NominalKept.index()].status = PropertyStatus::Fails;
                }
            }
        }
        nominal_checked
    }

    /// `rows-hold` of the joint QP (6) against every unpruned row: pairs for
    /// all pairs, own rows, boxes; `nominal-kept` per group of coupled robots
    /// (see `kept_groups`). Whether some robot's nominal input was checked.
    fn recheck_centralized(&self, decision: &Decision, checks: &mut [PropertyCheck; Property::COUNT]) -> bool {
        let (c, p, n) = (self.c, &self.model.compiled.params, self.n);
        let inputs = &decision.inputs;
        let full = full_centralized_rows(c, &self.rows.unpruned, p);
        for i in 0..n {
            let mut v: f64 = max_relative_violation(&speed_box_rows(self.alphas[i]), inputs[i]);
            for r in full.iter().filter(|r| r.robot == i) {
                let val = r.value(inputs);
                let scale = 1.0 + r.b.abs() + r.a.norm() * inputs[i].norm() + r.other.map_or(0.0, |(j, a)| a.norm() * inputs[j].norm());
                v = v.max((val - r.b).max(0.0) / scale);
            }
            checks[Property::RowsHold.index()].observe(-v, i);
            if !(v <= super::clarabel_qp::CLARABEL_ACCEPT_TOL) {
                checks[Property::RowsHold.index()].status = PropertyStatus::Fails;
            }
        }
        let Some(problem) = &self.rows.joint else { return false };
        let kept = kept_groups(problem, &full, &self.nominal);
        for i in (0..n).filter(|&i| kept[i]) {
            let dev = (inputs[i] - self.nominal[i]).norm();
            checks[Property::NominalKept.index()].observe(-dev, i);
            if !(dev <= 1e-6) {
                checks[Property::NominalKept.index()].status = PropertyStatus::Fails;
            }
        }
        kept.contains(&true)
    }

    /// The true positions after one control period with the commanded
    /// `inputs` (an Euler step; as deployed, [`TeamModel::moved`]), and
    /// whether an acceleration limit cut some input.
    fn next_positions(&self, inputs: &[Vec2]) -> (Vec<Vec2>, bool) {
        let (cp, c) = (&self.model.compiled, self.truth);
        match (&self.model.deployed, &c.deployed) {
            (Some(d), Some(w)) => {
                let mut cut = false;
                let next = (0..c.robots.len())
                    .map(|i| {
                        let (q, k) = self.model.moved(d, w, c.robots[i], i, inputs[i]);
                        cut |= k;
                        q
                    })
                    .collect();
                (next, cut)
            }
            _ => (c.robots.iter().zip(inputs).map(|(p, u)| p + u * cp.dt).collect(), false),
        }
    }

    /// The smallest `h` after one control period that ends at `next`
    /// (robot pairs, each obstacle moving at full speed straight at the
    /// robot, walls, discs), observed into `check`. As deployed, `h` is the
    /// true distance minus the row's floor (`TeamModel::floor_pair`, ...),
    /// from the obstacles' true positions.
    fn step_clearance(&self, next: &[Vec2], check: &mut PropertyCheck) {
        let cp = &self.model.compiled;
        let ds = cp.params.safety_distance;
        let d = self.model.deployed.as_ref().filter(|_| self.truth.deployed.is_some());
        let pair_floor = |i: usize, j: usize| d.map_or(ds, |d| self.model.floor_pair(d, i, j));
        let static_floor = |i: usize| d.map_or(ds, |d| self.model.floor_static(d, i));
        for (i, &q) in next.iter().enumerate() {
            // An ideal plan's pair (j, i) is the pair (i, j) observed before
            // it (the same number: the floor is `D_s` both ways), which
            // cannot change the check again; so only `j > i` is measured.
            let first = if d.is_none() { i + 1 } else { 0 };
            for (j, &r) in next.iter().enumerate().skip(first) {
                if j != i {
                    check.observe((q - r).norm() - pair_floor(i, j), i);
                }
            }
            match d {
                None => {
                    for st in &self.rows.obstacles {
                        check.observe(worst_obstacle_distance(q, st.position, st.max_speed, st.speed_norm, cp.dt) - ds, i);
                    }
                }
                Some(d) => {
                    let floor = self.model.floor_obstacle(d, i);
                    for (o, info) in self.truth.obstacles.iter().zip(&cp.obstacles) {
                        check.observe(worst_obstacle_distance(q, *o, info.max_speed, info.norm, cp.dt) - floor, i);
                    }
                }
            }
            for w in &cp.walls {
                check.observe(w.distance_to_point(q) - static_floor(i), i);
            }
            for disc in &cp.discs {
                check.observe((q - disc.center).norm() - disc.radius - static_floor(i), i);
            }
        }
    }

    /// One control period with `inputs`: `step-safe` ([`Scene::step_clearance`])
    /// and `region-invariant` (in the frame's area, `D_s`, as deployed the
    /// static floor, from its virtual walls).
    fn one_step(&self, inputs: &[Vec2], checks: &mut [PropertyCheck; Property::COUNT]) {
        let (next, cut) = self.next_positions(inputs);
        self.step_clearance(&next, &mut checks[Property::StepSafe.index()]);
        let ds = self.model.compiled.params.safety_distance;
        let d = self.model.deployed.as_ref().filter(|_| self.truth.deployed.is_some());
        for (i, &q) in next.iter().enumerate() {
            let floor = d.map_or(ds, |d| self.model.floor_static(d, i));
            let f = &self.rows.frames[i];
            let mut m = f.virtual_walls.iter().map(|w| w.distance_to_point(q) - floor).fold(f64::INFINITY, f64::min);
            if !f.contains(q) {
                m = signed_margin_min(m, -f.distance_outside(q));
            }
            checks[Property::RegionInvariant.index()].observe(m, i);
        }
        for ch in &mut checks[Property::StepSafe.index()..=Property::RegionInvariant.index()] {
            settle(ch, cut);
        }
    }

    /// The robots the barrier stops away from their goal (`stopped`), and of
    /// them those whose static rows alone stop them with a wall or disc on
    /// the straight way to the goal (`wall_blocked`, the one-robot deadlock
    /// of section 3.4).
    fn deadlock_preconditions(&self, inputs: &[Vec2]) -> (Vec<usize>, Vec<usize>) {
        let (cp, c) = (&self.model.compiled, self.c);
        let ds = cp.params.safety_distance;
        let mut stopped = Vec::new();
        let mut wall_blocked = Vec::new();
        for i in 0..self.n {
            let alpha = self.alphas[i];
            let goal = self.rows.frames[i].target_for(c.robots[i]);
            let tiny = STOPPED_FRACTION * alpha;
            let stuck = inputs[i].amax() <= tiny && self.nominal[i].amax() > 10.0 * tiny && (c.robots[i] - goal).norm() > ds;
            if !stuck {
                continue;
            }
            stopped.push(i);
            let seg = Segment::new(c.robots[i], goal);
            let crosses =
                cp.walls.iter().any(|w| w.intersects(&seg)) || cp.discs.iter().any(|d| seg.distance_to_point(d.center) < d.radius);
            // One robot, static obstacles only (section 3.4): the QP with the
            // wall, disc and region-boundary rows alone stops the robot too.
            let held = crosses && {
                let statics: Vec<_> = self.rows.unpruned[i]
                    .iter()
                    .filter(|r| matches!(r.kind, RowKind::Wall { .. } | RowKind::Disc { .. } | RowKind::RegionBoundary { .. }))
                    .copied()
                    .collect();
                matches!(solve_exact(&prune(statics, alpha), alpha, self.nominal[i]),
                    Ok(ExactOutcome::Optimal { u, .. }) if u.amax() <= tiny)
            };
            if held {
                wall_blocked.push(i);
            }
        }
        (stopped, wall_blocked)
    }
}

/// All rows of the centralized QP before pruning: `(robot, a_i, other, b)`;
/// pair rows (6) appear under both robots.
/// A row of the centralized QP read from one robot's side:
/// `a . u_robot + a_other . u_other <= b` (no other robot for its own rows).
#[derive(Clone, Copy, Debug)]
struct FullRow {
    robot: usize,
    a: Vec2,
    other: Option<(usize, Vec2)>,
    b: f64,
}

impl FullRow {
    /// The row's left side at the inputs `u`.
    fn value(&self, u: &[Vec2]) -> f64 {
        self.a.dot(&u[self.robot]) + self.other.map_or(0.0, |(j, a)| a.dot(&u[j]))
    }
}

/// The robots of a centralized team whose nominal input the QP must keep.
/// The objective is separable and, after pruning, a row couples at most the
/// two robots of a pair row that can be active, so the QP splits exactly into
/// the connected components of those pairs (`decomposed_qp`); a component
/// whose every row (own rows, its pairs, boxes: the nominal is clipped to the
/// box, and pruned pairs hold for every input in the box) holds at the
/// nominal inputs has the nominal inputs as its unique optimum. Every robot
/// of such a component is marked.
fn kept_groups(problem: &super::constraints::CentralizedProblem, full: &[FullRow], nominal: &[Vec2]) -> Vec<bool> {
    let roots = block_roots(problem);
    let mut safe = vec![true; roots.len()];
    for r in full {
        if r.value(nominal) > r.b {
            safe[roots[r.robot]] = false;
        }
    }
    roots.iter().map(|&c| safe[c]).collect()
}

fn full_centralized_rows(c: &Config, own: &super::row_lists::RowLists, p: &BarrierParams) -> Vec<FullRow> {
    let mut out = Vec::new();
    let n = c.robots.len();
    for i in 0..n {
        for j in i + 1..n {
            let r = super::constraints::centralized_pair_row(c.robots[i], c.robots[j], i, j, p);
            out.push(FullRow { robot: i, a: r.a_i, other: r.other, b: r.b });
            if let Some((j2, a_j)) = r.other {
                out.push(FullRow { robot: j2, a: a_j, other: Some((i, r.a_i)), b: r.b });
            }
        }
    }
    for (i, rows) in own.iter().enumerate() {
        for r in rows {
            out.push(FullRow { robot: i, a: r.a, other: None, b: r.b });
        }
    }
    out
}

#[cfg(test)]
mod kept_group_tests {
    use super::*;
    use crate::barrier::constraints::{centralized_pair_row, centralized_problem, Environment};

    #[test]
    fn a_robot_far_from_a_conflict_keeps_its_nominal_and_the_coupled_pair_does_not() {
        let p = BarrierParams { safety_distance: 0.1, gamma: 50.0, sensing_radius: None, nominal_gain: 1.0 };
        // Robots 0 and 1 head at each other 0.15 m apart; robot 2 is 3 m away.
        let positions = [Vec2::new(0.0, 0.0), Vec2::new(0.15, 0.0), Vec2::new(3.0, 0.0)];
        let nominal = [Vec2::new(0.2, 0.0), Vec2::new(-0.2, 0.0), Vec2::new(0.0, 0.2)];
        let env = Environment { obstacles: &[], walls: &[], discs: &[] };
        let problem = centralized_problem(&positions, &[0.2; 3], &nominal, &env, &[], &p);
        let mut full: Vec<FullRow> = Vec::new();
        for (i, j) in [(0, 1), (0, 2), (1, 2)] {
            let r = centralized_pair_row(positions[i], positions[j], i, j, &p);
            full.push(FullRow { robot: i, a: r.a_i, other: r.other, b: r.b });
        }
        assert_eq!(kept_groups(&problem, &full, &nominal), vec![false, false, true]);
        // Turned away from each other, the pair keeps its nominal too.
        let apart = [Vec2::new(-0.2, 0.0), Vec2::new(0.2, 0.0), Vec2::new(0.0, 0.2)];
        assert_eq!(kept_groups(&problem, &full, &apart), vec![true, true, true]);
    }
}
