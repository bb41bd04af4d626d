//! The barrier controller as it is deployed, in one place: the compiled plan
//! it reads ([`CompiledPlan`]), the frame of a transition ([`Frame`]: which
//! regions' edges are virtual walls), the rows of every robot's QP
//! ([`CompiledPlan::rows`]), the QP solve with its outcome as data
//! ([`CompiledPlan::decide`], [`Decision`], [`QpOutcome`]), and the plan's
//! `controller.fallback` when a QP has no solution
//! ([`CompiledPlan::applied_inputs`]). The sampled configurations
//! (`configuration`, and through it the campaign and the worst-case search)
//! and the closed-loop simulation (`crate::simulation`) all go through it
//! for the controller's inputs; what they compute beside it is analysis:
//! `configuration` re-checks the inputs against every row it rebuilds on its
//! own, and solves the static rows alone for the one-robot deadlock test.
//!
//! One control period, for every robot of the plan that is given:
//! 1. Frame. A group AT region `r` has the frame `(r, r)`, a group MOVING
//!    from `r1` to `r2` the frame `(r1, r2)`. Its robots may be in the
//!    frame's regions, drive to the goal of `to`, and have as virtual walls
//!    every stretch of the area's boundary that is not a wall and not shared
//!    by `r1` and `r2`: the edges of the other regions and of space in no
//!    region alike (section 3.3.5 and "Region invariance" of
//!    docs/reference.md: closest-point rows against these keep the robot's
//!    safety disc inside the area).
//! 2. Rows. Decentralized: robot `i`'s rows (7) with each sensed neighbour
//!    (the neighbour's own speed bound in the split), (9) with each sensed
//!    obstacle in its norm, and a row for each wall segment, disc and virtual
//!    wall; rows the speed box implies are pruned. Centralized: the joint QP
//!    (6) over all robots given, with every robot's own rows (no sensing
//!    limit).
//! 3. Solve. [`Solver::Primary`] is what the robots run: the exact
//!    2-variable solver per robot (decentralized), or the joint QP by
//!    independent blocks and, when that fails, undivided with clarabel
//!    (centralized). [`Solver::Recheck`] is the independent re-check:
//!    clarabel for everything. A QP counts as infeasible only with a Farkas
//!    certificate that verifies (a robot's own rows, or all rows of the joint
//!    QP with `joint_farkas`); a solver failure or a rejected residual
//!    without one, or a certificate that does not verify, is a
//!    [`QpOutcome::Doubt`] with the reason, never an infeasibility. A
//!    verified certificate from the block solver is final: the undivided QP
//!    is not tried after it.
//! 4. Fallback. A robot whose QP has no accepted solution applies the plan's
//!    fallback (`fallback`): `stop` or `least_violation` over its own rows; a
//!    centralized team falls back all together.
//!
//! Edge: pure computation on plain data; no I/O.

// `!(x <= y)` is deliberate: NaN never passes a check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::borrow::Cow;

use super::clarabel_qp::{solve_centralized, solve_clarabel};
use super::constraints::{
    can_be_active, centralized_problem, decentralized_rows_among, decentralized_rows_within, environment_rows, neighbours, per_robot_unzip,
    BarrierParams, CentralizedProblem, Environment, JointKind, ObstacleState, Row,
};
use super::decomposed_qp::{solve_by_blocks, BlockOutcome};
use super::exact_qp::{solve_exact, ExactOutcome, FarkasCertificate};
use super::fallback;
use super::joint_farkas::JointFarkas;
use super::row_lists::RowLists;
use crate::geom::{Polygon, Segment, Vec2};
use crate::plan::{ControllerMode, Disc, Fallback, ObstacleMotion, Plan, RegionPair, SpeedNorm};
use crate::workspace::{goals, targets, Obstacles};

/// Which solver computes the inputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Solver {
    /// The plan's controller as the robots run it: exact 2-variable QPs
    /// (decentralized), or the joint QP by blocks, then undivided with
    /// clarabel (centralized).
    Primary,
    /// The independent re-check: clarabel on every decentralized 2-variable
    /// QP and on the undivided joint QP.
    Recheck,
}

/// A group's frame: its region pair, where its robots may be (`area`), the
/// goal they drive to, and the virtual walls they keep `D_s` from: the
/// stretches of the area's boundary that are not walls and not shared by the
/// frame's two regions (`Plan::frame_boundary`), so the rows keep every robot
/// inside its frame's area wherever the area borders another region or space
/// in no region.
#[derive(Clone, Debug)]
pub struct Frame {
    pub pair: RegionPair,
    pub area: Vec<Polygon>,
    pub goal: Vec2,
    /// Where robots of the frame drive: the `to` region's stations, or its goal.
    pub targets: Vec<Vec2>,
    pub virtual_walls: Vec<Segment>,
}

impl Frame {
    /// The target a robot at `p` drives to in the sampled configurations: the
    /// nearest of the frame's targets (the closed loop assigns stations).
    pub fn target_for(&self, p: Vec2) -> Vec2 {
        crate::workspace::nearest(&self.targets, p)
    }

    /// Whether `p` is in the frame's area (closed).
    pub fn contains(&self, p: Vec2) -> bool {
        self.area.iter().any(|a| a.contains(p))
    }

    /// Distance from `p` to the frame's area (0 inside).
    pub fn distance_outside(&self, p: Vec2) -> f64 {
        if self.contains(p) {
            0.0
        } else {
            self.area.iter().map(|a| a.distance_to_point(p)).fold(f64::INFINITY, f64::min)
        }
    }
}

/// A dynamic obstacle as the plan states it.
#[derive(Clone, Debug)]
pub struct ObstacleInfo {
    pub name: String,
    /// How its area reads in an obligation's method ("inside the boundary").
    pub area_text: String,
    pub max_speed: f64,
    pub norm: SpeedNorm,
    /// Where it may be: its stated regions' polygons, or the boundary.
    pub area: Vec<Polygon>,
    pub motion: ObstacleMotion,
}

impl ObstacleInfo {
    /// Whether `p` is in the obstacle's area.
    pub fn inside(&self, p: Vec2) -> bool {
        self.area.iter().any(|a| a.contains(p))
    }
}

/// The plan compiled for its barrier controller: everything the controller
/// reads, built once. The campaign's team model and the simulation's world
/// each hold one.
#[derive(Clone, Debug)]
pub struct CompiledPlan {
    pub plan_name: String,
    pub mode: ControllerMode,
    pub params: BarrierParams,
    pub dt: f64,
    pub fallback: Fallback,
    pub boundary: Polygon,
    pub region_names: Vec<String>,
    pub regions: Vec<Polygon>,
    /// `goals[r]`: the goal of region `r`.
    pub goals: Vec<Vec2>,
    /// `targets[r]`: the stations of region `r`, or its goal alone.
    pub targets: Vec<Vec<Vec2>>,
    /// Static wall segments: the boundary's edges and the walls.
    pub walls: Vec<Segment>,
    pub discs: Vec<Disc>,
    pub obstacles: Vec<ObstacleInfo>,
    /// Frames of the region pairs some group's controller can be in, built
    /// once, in pair order.
    frames: Vec<Frame>,
    /// `frame_of[from]`: for each cached pair leaving region `from`, its
    /// `to` and its index in `frames` (a region has a few such pairs: a
    /// short scan finds one, where a map over all pairs would search).
    frame_of: Vec<Vec<(usize, usize)>>,
}

impl CompiledPlan {
    pub fn new(plan: &Plan) -> CompiledPlan {
        let mut compiled = CompiledPlan {
            plan_name: plan.name.clone(),
            mode: plan.controller.mode,
            params: BarrierParams::from_plan(&plan.robots, &plan.controller),
            dt: plan.controller.dt,
            fallback: plan.controller.fallback,
            boundary: plan.workspace.boundary.clone(),
            region_names: plan.workspace.regions.iter().map(|r| r.name.clone()).collect(),
            regions: plan.workspace.regions.iter().map(|r| r.polygon.clone()).collect(),
            goals: goals(plan),
            targets: Vec::new(),
            walls: Obstacles::of(plan).segments,
            discs: plan.workspace.discs.clone(),
            obstacles: plan
                .dynamic_obstacles
                .iter()
                .map(|o| ObstacleInfo {
                    name: o.name.clone(),
                    area_text: plan.obstacle_area_text(o),
                    max_speed: o.max_speed,
                    norm: o.speed_norm,
                    area: plan.obstacle_area(o),
                    motion: o.motion.clone(),
                })
                .collect(),
            frames: Vec::new(),
            frame_of: vec![Vec::new(); plan.workspace.regions.len()],
        };
        compiled.targets = targets(plan, &compiled.goals);
        // Every phase of every group: AT r, and MOVING either way along a transition.
        let pairs: std::collections::BTreeSet<RegionPair> = plan.teams.iter().flat_map(|t| t.frame_pairs()).collect();
        for p in pairs {
            let f = compiled.make_frame(p);
            compiled.frame_of[p.from].push((p.to, compiled.frames.len()));
            compiled.frames.push(f);
        }
        compiled
    }

    fn make_frame(&self, pair: RegionPair) -> Frame {
        let RegionPair { from, to } = pair;
        let mut area = vec![self.regions[from].clone()];
        if to != from {
            area.push(self.regions[to].clone());
        }
        let other = (to != from).then(|| &self.regions[to]);
        Frame {
            pair,
            virtual_walls: crate::geom::polygon::union_boundary(&self.regions[from], other, &self.walls),
            area,
            goal: self.goals[to],
            targets: self.targets[to].clone(),
        }
    }

    /// The frame of a region pair (built on demand when not cached).
    pub fn frame(&self, pair: RegionPair) -> Cow<'_, Frame> {
        let cached = self.frame_of.get(pair.from).and_then(|tos| tos.iter().find(|&&(to, _)| to == pair.to));
        match cached {
            Some(&(_, k)) => Cow::Borrowed(&self.frames[k]),
            None => Cow::Owned(self.make_frame(pair)),
        }
    }

    /// The cached frames, by region pair.
    pub fn frames(&self) -> impl Iterator<Item = &Frame> {
        self.frames.iter()
    }

    /// The obstacles at `positions`, as the rows read them.
    fn obstacle_states(&self, positions: &[Vec2]) -> Vec<ObstacleState> {
        self.obstacles
            .iter()
            .zip(positions)
            .map(|(o, &position)| ObstacleState { position, max_speed: o.max_speed, speed_norm: o.norm })
            .collect()
    }

    /// Distance from `p` to the nearest wall segment or disc surface.
    pub fn wall_distance(&self, p: Vec2) -> f64 {
        // One square root, of the least squared distance: the root is
        // monotone and correctly rounded, so this is the least distance bit
        // for bit (and a NaN is passed over, as `f64::min` passes it over).
        let w = self.walls.iter().map(|s| s.squared_distance_to_point(p)).fold(f64::INFINITY, f64::min).sqrt();
        let d = self.discs.iter().map(|d| (p - d.center).norm() - d.radius).fold(f64::INFINITY, f64::min);
        w.min(d)
    }

    /// Whether a robot of a group in `frame` may stand at `p` (pairwise
    /// distances aside): inside the frame, and `h >= 0` against every wall,
    /// disc and virtual wall of the frame. A segment whose bounding box is
    /// farther than `D_s` is passed without measuring; a NaN distance counts
    /// as clear, as the minimum over them once did (`f64::min` passes NaN over).
    pub fn admissible(&self, p: Vec2, frame: &Frame) -> bool {
        self.admissible_among(p, frame, &self.walls, &frame.virtual_walls)
    }

    /// [`CompiledPlan::admissible`] with `walls` and `virtual_walls` in place
    /// of the plan's walls and the frame's virtual walls (a caller that
    /// knows which of them can come within `D_s` of the frame).
    pub fn admissible_among(&self, p: Vec2, frame: &Frame, walls: &[Segment], virtual_walls: &[Segment]) -> bool {
        let ds = self.params.safety_distance;
        let near = |s: &Segment| !s.box_clear_of(p, ds) && s.distance_to_point(p) - ds < 0.0;
        frame.contains(p)
            && !walls.iter().chain(virtual_walls).any(near)
            && !self.discs.iter().any(|d| (p - d.center).norm() - d.radius - ds < 0.0)
    }

    /// Every robot's rows for one control period (see the module comment).
    pub fn rows<'a>(&'a self, s: &Situation<'_>, detail: Detail) -> Rows<'a> {
        let n = s.positions.len();
        let frames: Vec<Cow<'a, Frame>> = s.frames.iter().map(|&p| self.frame(p)).collect();
        let obstacles = self.obstacle_states(s.obstacles);
        let env = Environment { obstacles: &obstacles, walls: &self.walls, discs: &self.discs };
        let p = &self.params;
        let keep = detail == Detail::WithUnpruned;
        let (active, unpruned, joint) = match self.mode {
            ControllerMode::Decentralized => {
                if keep {
                    let unpruned = RowLists::per_robot(n, |i, out| {
                        let speed = RECHECK_SPEED * s.alphas[i];
                        decentralized_rows_within(i, s.positions, s.alphas, &env, &frames[i].virtual_walls, p, speed, out)
                    });
                    let mut active = RowLists::with_capacity(n, unpruned.iter().map(<[Row]>::len).sum());
                    for (i, all) in unpruned.iter().enumerate() {
                        active.push(all.iter().filter(|r| can_be_active(r, s.alphas[i])).copied());
                    }
                    (active, unpruned, None)
                } else {
                    let near = neighbours(s.positions, s.alphas, p);
                    // Every other robot without the lists (`decentralized_rows`).
                    let all = s.positions.len().min(s.alphas.len());
                    let robot = |i: usize, out: &mut Vec<Row>| {
                        let walls = &frames[i].virtual_walls;
                        match &near {
                            Some(near) => decentralized_rows_among(i, near[i].iter().copied(), s.positions, s.alphas, &env, walls, p, out),
                            None => decentralized_rows_among(i, 0..all, s.positions, s.alphas, &env, walls, p, out),
                        }
                    };
                    (RowLists::per_robot(n, robot), RowLists::default(), None)
                }
            }
            ControllerMode::Centralized => {
                let segs: Vec<&[Segment]> = frames.iter().map(|f| f.virtual_walls.as_slice()).collect();
                let problem = centralized_problem(s.positions, s.alphas, s.nominal, &env, &segs, p);
                // Each robot's own rows, as the joint problem pruned them.
                let mut own = vec![Vec::new(); n];
                for r in &problem.rows {
                    if let JointKind::Own { i, kind } = r.kind {
                        own[i].push(Row { a: r.a_i, b: r.b, kind });
                    }
                }
                let mut active = RowLists::default();
                for rows in own {
                    active.push(rows);
                }
                let mut unpruned = RowLists::default();
                if keep {
                    for (i, frame) in frames.iter().enumerate() {
                        unpruned.push(environment_rows(s.positions[i], &env, &frame.virtual_walls, p, false));
                    }
                }
                (active, unpruned, Some(problem))
            }
        };
        Rows { frames, obstacles, active, unpruned, joint }
    }

    /// Solves every robot's QP of `rows` with `solver` (see the module comment).
    pub fn decide(&self, s: &Situation<'_>, rows: &Rows<'_>, solver: Solver) -> Decision {
        match &rows.joint {
            None => decide_decentralized(s, rows, solver),
            Some(problem) => decide_centralized(s, rows, problem, solver),
        }
    }

    /// The inputs that run: the solved ones, and the plan's fallback for every
    /// robot whose QP has no accepted solution (a centralized team falls back
    /// all together).
    pub fn applied_inputs(&self, s: &Situation<'_>, rows: &Rows<'_>, decision: &Decision) -> Vec<Vec2> {
        if decision.solved() {
            return decision.inputs.clone();
        }
        match &rows.joint {
            Some(problem) => fallback::joint_inputs(self.fallback, problem),
            None => decision
                .outcomes
                .iter()
                .enumerate()
                .map(|(i, o)| match o {
                    QpOutcome::Solved => decision.inputs[i],
                    _ => fallback::own_input(self.fallback, &rows.active[i], s.alphas[i]),
                })
                .collect(),
        }
    }
}

/// The plan's fallback as an obligation's method reads it.
pub fn fallback_text(fallback: Fallback, mode: ControllerMode) -> &'static str {
    match (fallback, mode) {
        (Fallback::Stop, _) => "fallback `stop`: a robot whose QP has no accepted solution applies zero input",
        (Fallback::LeastViolation, ControllerMode::Decentralized) => {
            "fallback `least_violation`: a robot whose QP has no accepted solution applies the input in its speed box minimizing its largest row violation"
        }
        (Fallback::LeastViolation, ControllerMode::Centralized) => {
            "fallback `least_violation`: when the joint QP has no accepted solution, the team applies the inputs in the speed boxes minimizing the largest violation of every row"
        }
    }
}

/// What the controller is given for one control period.
#[derive(Clone, Copy, Debug)]
pub struct Situation<'a> {
    /// The robots' positions as their controllers see them.
    pub positions: &'a [Vec2],
    /// Every robot's speed bound (its team's `max_speed`).
    pub alphas: &'a [f64],
    /// Every robot's nominal input.
    pub nominal: &'a [Vec2],
    /// Every robot's frame, as its region pair.
    pub frames: &'a [RegionPair],
    /// The dynamic obstacles' positions.
    pub obstacles: &'a [Vec2],
}

/// How far outside its speed box an input can be for the rows left out of
/// [`Rows::unpruned`] to still hold at it: 1.5 times the bound.
pub const RECHECK_SPEED: f64 = 1.5;

/// Whether [`CompiledPlan::rows`] also keeps the rows before pruning (for a
/// re-check against every row).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Detail {
    Active,
    WithUnpruned,
}

/// Every robot's rows for one control period.
#[derive(Clone, Debug)]
pub struct Rows<'a> {
    pub frames: Vec<Cow<'a, Frame>>,
    pub obstacles: Vec<ObstacleState>,
    /// Per robot, the rows that can be active in its speed box, without the
    /// box rows: decentralized, with its neighbours; centralized, its own
    /// (the pair rows are in `joint`).
    pub active: RowLists,
    /// The same before pruning, when [`Detail::WithUnpruned`] asked for them; else empty.
    /// Decentralized, without the rows of the segments that every input
    /// within [`RECHECK_SPEED`] times the robot's speed bound satisfies with
    /// room (`constraints::decentralized_rows_within`): an accepted input
    /// is within the box up to the solvers' tolerances (1e-7 at most), so
    /// those rows add nothing to its re-check, nor to that of the nominal
    /// input, which is clipped to the box; pruning drops them too.
    pub unpruned: RowLists,
    /// The centralized QP (6), in centralized mode.
    pub joint: Option<CentralizedProblem>,
}

/// One robot's QP, decided.
#[derive(Clone, Debug, PartialEq)]
pub enum QpOutcome {
    /// An accepted solution (its input is in [`Decision::inputs`]).
    Solved,
    /// The robot's own rows are infeasible: the verifying certificate.
    Infeasible(FarkasCertificate),
    /// Centralized: no robot's own rows are infeasible, but the joint QP is,
    /// by [`Decision::joint_certificate`].
    JointlyInfeasible,
    /// Centralized: the joint QP has no solution, proved by another robot's
    /// own certificate; this robot falls back with its team.
    Unsolved,
    /// No accepted solution and no proof of infeasibility: the reason.
    Doubt(String),
}

/// The controller's answer for one control period.
#[derive(Clone, Debug, PartialEq)]
pub struct Decision {
    /// Every robot's solved input; zero where its QP has no accepted solution
    /// (see [`CompiledPlan::applied_inputs`] for what then runs).
    pub inputs: Vec<Vec2>,
    pub outcomes: Vec<QpOutcome>,
    /// Centralized: the verifying certificate over all rows of the joint QP,
    /// when no robot's own rows are infeasible and the joint QP is.
    pub joint_certificate: Option<JointFarkas>,
}

impl Decision {
    /// Whether every robot's QP has an accepted solution.
    pub fn solved(&self) -> bool {
        self.outcomes.iter().all(|o| *o == QpOutcome::Solved)
    }

    /// Whether some QP is proved infeasible.
    pub fn proved_infeasible(&self) -> bool {
        self.outcomes.iter().any(|o| matches!(o, QpOutcome::Infeasible(_) | QpOutcome::JointlyInfeasible))
    }

    /// The robots whose own rows are proved infeasible, with the certificates.
    pub fn certificates(&self) -> Vec<(usize, FarkasCertificate)> {
        self.outcomes
            .iter()
            .enumerate()
            .filter_map(|(i, o)| match o {
                QpOutcome::Infeasible(c) => Some((i, c.clone())),
                _ => None,
            })
            .collect()
    }
}

/// The robot's own rows proved infeasible by the exact solver, if they are.
fn own_certificate(rows: &[Row], alpha: f64, nominal: Vec2) -> Option<FarkasCertificate> {
    match solve_exact(rows, alpha, nominal) {
        Ok(ExactOutcome::Infeasible { certificate }) if certificate.verifies() => Some(certificate),
        _ => None,
    }
}

fn decide_decentralized(s: &Situation<'_>, rows: &Rows<'_>, solver: Solver) -> Decision {
    let robot = |i: usize| {
        let (r, alpha, nominal) = (&rows.active[i], s.alphas[i], s.nominal[i]);
        let mut input = Vec2::zeros();
        let outcome = match solver {
            Solver::Primary => match solve_exact(r, alpha, nominal) {
                Ok(ExactOutcome::Optimal { u, .. }) => {
                    input = u;
                    QpOutcome::Solved
                }
                Ok(ExactOutcome::Infeasible { certificate }) if certificate.verifies() => QpOutcome::Infeasible(certificate),
                Ok(ExactOutcome::Infeasible { .. }) => {
                    QpOutcome::Doubt("the exact solver's infeasibility certificate does not verify".into())
                }
                Ok(ExactOutcome::Inconclusive { .. }) => {
                    QpOutcome::Doubt("the exact solve was inconclusive (no infeasibility certificate)".into())
                }
                Err(e) => QpOutcome::Doubt(format!("bad QP input: {e:?}")),
            },
            Solver::Recheck => match solve_clarabel(r, alpha, nominal) {
                Ok(o) if o.accepted() => {
                    input = o.u;
                    QpOutcome::Solved
                }
                _ => match own_certificate(r, alpha, nominal) {
                    Some(c) => QpOutcome::Infeasible(c),
                    None => QpOutcome::Doubt("clarabel gave no accepted solution and no certificate verifies".into()),
                },
            },
        };
        (input, outcome)
    };
    let (inputs, outcomes) = per_robot_unzip(rows.active.len(), robot);
    Decision { inputs, outcomes, joint_certificate: None }
}

fn decide_centralized(s: &Situation<'_>, rows: &Rows<'_>, problem: &CentralizedProblem, solver: Solver) -> Decision {
    let n = rows.active.len();
    // Block-wise first (primary); the undivided problem with clarabel when
    // that fails and always for the re-check. Its multipliers are the
    // candidate joint certificate when it claims infeasibility.
    let mut proved_by_blocks = false;
    let blocks = match solver {
        Solver::Primary => match solve_by_blocks(problem) {
            BlockOutcome::Solved { u } if u.len() == n => Some(u),
            BlockOutcome::Infeasible { certificate, .. } => {
                proved_by_blocks = certificate.verifies();
                None
            }
            _ => None,
        },
        Solver::Recheck => None,
    };
    let (solved, whole) = match blocks {
        Some(u) => (Some(u), None),
        None if proved_by_blocks => (None, None),
        None => match solve_centralized(problem) {
            Ok(o) if o.accepted() && o.u.len() == n => (Some(o.u), None),
            Ok(o) => (None, Some(o)),
            Err(_) => (None, None),
        },
    };
    if let Some(inputs) = solved {
        return Decision { inputs, outcomes: vec![QpOutcome::Solved; n], joint_certificate: None };
    }
    // Proof of infeasibility: some robot's own rows (a subset of the joint
    // rows), else a certificate over all rows.
    let own: Vec<Option<FarkasCertificate>> = (0..n).map(|i| own_certificate(&rows.active[i], s.alphas[i], s.nominal[i])).collect();
    let any_own = own.iter().any(Option::is_some);
    let joint_certificate = match &whole {
        Some(o) if !any_own && o.status.claims_infeasible() => JointFarkas::from_dual(problem, &o.dual).filter(JointFarkas::verifies),
        _ => None,
    };
    let outcomes = own
        .into_iter()
        .map(|c| match c {
            Some(c) => QpOutcome::Infeasible(c),
            None if any_own => QpOutcome::Unsolved,
            None if joint_certificate.is_some() => QpOutcome::JointlyInfeasible,
            None => QpOutcome::Doubt("the solver failed or its result failed the residual re-check (no infeasibility certificate)".into()),
        })
        .collect();
    Decision { inputs: vec![Vec2::zeros(); n], outcomes, joint_certificate }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::Plan;

    /// Two unit squares A and B side by side; one group of two robots shuttling A <-> B.
    fn plan(mode: &str, fallback: &str) -> Plan {
        let text = format!(
            r#"{{
  "swarmcheck": 1,
  "name": "controller-unit",
  "workspace": {{
    "boundary": [[0,0],[2,0],[2,1],[0,1]],
    "regions": {{
      "A": {{ "polygon": [[0,0],[1,0],[1,1],[0,1]] }},
      "B": {{ "polygon": [[1,0],[2,0],[2,1],[1,1]] }}
    }},
    "walls": []
  }},
  "robots": {{ "safety_distance": 0.1, "max_speed": 0.2, "gamma": 10.0 }},
  "controller": {{ "mode": "{mode}", "dt": 0.05, "nominal_gain": 1.0, "fallback": "{fallback}" }},
  "teams": [{{ "name": "t", "spec": {{ "swarm": "G F B" }}, "groups": [{{ "name": "g", "robots": 2, "run": "A B*" }}] }}]
}}"#
        );
        crate::plan::load("controller-unit.json", &text).unwrap_or_else(|e| panic!("{e:?}"))
    }

    fn decide(cp: &CompiledPlan, positions: &[Vec2], nominal: &[Vec2], solver: Solver) -> (Decision, Vec<Vec2>) {
        let alphas = vec![0.2; positions.len()];
        let frames = vec![RegionPair::new(0, 1); positions.len()];
        let s = Situation { positions, alphas: &alphas, nominal, frames: &frames, obstacles: &[] };
        let rows = cp.rows(&s, Detail::Active);
        let d = cp.decide(&s, &rows, solver);
        let applied = cp.applied_inputs(&s, &rows, &d);
        (d, applied)
    }

    #[test]
    fn a_frame_walls_off_its_area_boundary_and_drives_to_the_goal_of_to() {
        let cp = CompiledPlan::new(&plan("decentralized", "stop"));
        let at_a = cp.frame(RegionPair::new(0, 0));
        // A's three other edges lie on the boundary, whose own rows keep them.
        assert_eq!(at_a.virtual_walls, vec![Segment::new(Vec2::new(1.0, 0.0), Vec2::new(1.0, 1.0))], "the edge A shares with B");
        assert_eq!(at_a.area.len(), 1);
        let moving = cp.frame(RegionPair::new(0, 1));
        assert!(moving.virtual_walls.is_empty(), "A and B together fill the boundary");
        assert_eq!(moving.goal, cp.goals[1]);
        assert!(cp.admissible(Vec2::new(1.5, 0.5), &moving) && !cp.admissible(Vec2::new(1.5, 0.5), &at_a));
    }

    #[test]
    fn an_area_bordering_space_in_no_region_is_walled_off_there() {
        // An L-shaped region A in a 2 m square: the notch [0.6, 2] x [0.6, 2]
        // belongs to no region, and its two edges are A's virtual walls.
        let text = r#"{"swarmcheck":1,"name":"l-shape","workspace":{"boundary":[[0,0],[2,0],[2,2],[0,2]],"regions":{"A":{"polygon":[[0,0],[2,0],[2,0.6],[0.6,0.6],[0.6,2],[0,2]],"goal":[1.7,0.3]}}},"robots":{"safety_distance":0.12,"max_speed":0.2,"gamma":50},"controller":{"mode":"decentralized","dt":0.02,"nominal_gain":1},"teams":[{"name":"t","spec":{"swarm":"G F A"},"groups":[{"name":"g","robots":1,"run":"A"}]}]}"#;
        let cp = CompiledPlan::new(&crate::plan::load("l.json", text).unwrap_or_else(|e| panic!("{e:?}")));
        let f = cp.frame(RegionPair::new(0, 0));
        let want = [Segment::new(Vec2::new(2.0, 0.6), Vec2::new(0.6, 0.6)), Segment::new(Vec2::new(0.6, 0.6), Vec2::new(0.6, 2.0))];
        assert_eq!(f.virtual_walls.len(), 2, "{:?}", f.virtual_walls);
        for (got, want) in f.virtual_walls.iter().zip(&want) {
            assert!((got.a - want.a).norm() < 1e-12 && (got.b - want.b).norm() < 1e-12, "{got:?} vs {want:?}");
        }
        // Near the corner of the notch (0.07 m from it) a robot is not admissible; 0.42 m away it is.
        assert!(!cp.admissible(Vec2::new(0.55, 0.55), &f) && cp.admissible(Vec2::new(0.3, 0.3), &f));
        assert!(!f.contains(Vec2::new(1.0, 1.0)) && f.distance_outside(Vec2::new(1.0, 1.0)) > 0.39);
    }

    #[test]
    fn both_modes_and_both_solvers_agree_on_a_free_configuration() {
        let positions = [Vec2::new(0.5, 0.3), Vec2::new(0.5, 0.7)];
        let nominal = [Vec2::new(0.2, 0.0), Vec2::new(0.2, 0.0)];
        for mode in ["decentralized", "centralized"] {
            let cp = CompiledPlan::new(&plan(mode, "stop"));
            for solver in [Solver::Primary, Solver::Recheck] {
                let (d, applied) = decide(&cp, &positions, &nominal, solver);
                assert!(d.solved(), "{mode} {solver:?}: {:?}", d.outcomes);
                for (u, v) in applied.iter().zip(&nominal) {
                    assert!((u - v).norm() <= 1e-6, "{mode} {solver:?}: the nominal input is kept, {u:?}");
                }
            }
        }
    }

    #[test]
    fn an_infeasible_robot_is_proved_so_and_falls_back() {
        // Robot 0 is 0.02 m from the boundary's left edge (h = -0.08): its
        // wall row needs u_x >= gamma |h|^3 = 0.00512. Robot 1 is 0.06 m to
        // its right (h = -0.04): robot 0's share of the pair row (7) needs
        // u_x <= -0.00032. Its own rows leave no input.
        let positions = [Vec2::new(0.02, 0.5), Vec2::new(0.08, 0.5)];
        let nominal = [Vec2::new(-0.2, 0.0), Vec2::new(-0.2, 0.0)];
        for (mode, fallback) in [("decentralized", Fallback::Stop), ("decentralized", Fallback::LeastViolation)] {
            let name = if fallback == Fallback::Stop { "stop" } else { "least_violation" };
            let cp = CompiledPlan::new(&plan(mode, name));
            let (d, applied) = decide(&cp, &positions, &nominal, Solver::Primary);
            assert!(d.proved_infeasible(), "{:?}", d.outcomes);
            let (i, c) = d.certificates().into_iter().next().expect("a certificate");
            assert!(c.verifies());
            assert_eq!(d.inputs[i], Vec2::zeros());
            match fallback {
                Fallback::Stop => assert_eq!(applied[i], Vec2::zeros()),
                Fallback::LeastViolation => assert!(applied[i].amax() <= 0.2 + 1e-9 && applied[i] != Vec2::zeros()),
            }
        }
    }
}
