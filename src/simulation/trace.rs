//! One run's trajectory, for a person to look at (`swarmcheck simulate`):
//! every robot's and obstacle's position, input and smallest barrier value
//! at every control period, as CSV, the paths drawn on the workspace, and
//! a strip of snapshots at the moments its barrier rounds completed.
//!
//! A row per robot and per obstacle per step (step 0 is the initial
//! configuration, with zero input): `t` (s), the robot's name, its group
//! (`obstacle` for an obstacle), `x`, `y` (m), `ux`, `uy` (m/s: the input
//! applied over the period that ends at `t`; an obstacle's velocity), the
//! first region (in name order) that contains the point, empty when none, and
//! `h_min`: for a robot the smallest `h` of its barrier rows, the distance to
//! the nearest other robot, obstacle, wall, disc or virtual wall of its frame
//! minus `D_s`; for an obstacle its distance to the nearest robot minus
//! `D_s`. With unicycles, three more columns: `theta` (rad), `v` (m/s),
//! `omega` (rad/s), empty for single integrators and obstacles; a
//! unicycle's position is its look-ahead point. The run records its rows
//! as it goes (`Run::trace_rows`); numbers are printed with 6 decimals, so the same plan and seed give
//! the same bytes whatever the thread count.
//!
//! Edge: plain data and text; the binary writes the files.

use std::fmt::Write;

use super::outcome::{Failure, Release};
use super::run::Run;
use super::stall::Blocker;
use super::world::World;
use crate::cert::report::svg::{svg_snapshots, svg_trajectories, Snapshot, TracePicture};
use crate::geom::Vec2;
use crate::plan::Plan;

/// What a row is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Subject {
    Robot(usize),
    Obstacle(usize),
}

#[derive(Clone, Debug, PartialEq)]
pub struct TraceRow {
    pub step: usize,
    pub subject: Subject,
    pub position: Vec2,
    pub input: Vec2,
    pub region: Option<usize>,
    pub h_min: f64,
    /// A unicycle's heading (rad) and its (v, omega) over the period that ends at `t`.
    pub unicycle: Option<(f64, f64, f64)>,
}

/// The rows of one run, step by step (robots, then obstacles), and the
/// moments its barrier rounds completed: (control step, team, label).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    pub rows: Vec<TraceRow>,
    pub releases: Vec<Release>,
}

impl Run<'_> {
    /// The trace's rows of `step` (`before`: the obstacles' positions a step
    /// earlier, for their velocity).
    pub(super) fn trace_rows(&self, step: usize, before: &[Vec2], trace: &mut Trace) {
        let world = self.world;
        let ds = world.compiled.params.safety_distance;
        let region = |p: Vec2| world.compiled.regions.iter().position(|r| r.contains(p));
        let frames = self.frames();
        for (i, &p) in self.pos.iter().enumerate() {
            let frame = world.compiled.frame(frames[i].pair());
            let vw = &frame.virtual_walls;
            let others = self.pos.iter().enumerate().filter(|&(j, _)| j != i).map(|(_, q)| (p - q).norm());
            let obstacles = self.obstacles.iter().map(|o| (p - o.p).norm());
            let virtual_walls = vw.iter().map(|s| s.distance_to_point(p));
            let d = others.chain(obstacles).chain(virtual_walls).fold(world.compiled.wall_distance(p), f64::min);
            let input = if step == 0 { Vec2::zeros() } else { self.u[i] };
            let unicycle = world.model(i).unicycle().map(|_| (self.headings[i], self.commands[i].0, self.commands[i].1));
            trace.rows.push(TraceRow { step, subject: Subject::Robot(i), position: p, input, region: region(p), h_min: d - ds, unicycle });
        }
        for (j, o) in self.obstacles.iter().enumerate() {
            let d = self.pos.iter().map(|q| (o.p - q).norm()).fold(f64::INFINITY, f64::min);
            let v = before.get(j).map_or(Vec2::zeros(), |b| (o.p - b) / world.compiled.dt);
            trace.rows.push(TraceRow {
                step,
                subject: Subject::Obstacle(j),
                position: o.p,
                input: v,
                region: region(o.p),
                h_min: d - ds,
                unicycle: None,
            });
        }
    }
}

/// At most this many snapshots in a strip.
pub const STRIP_PANELS: usize = 8;

fn num(x: f64) -> String {
    if x.is_finite() {
        let s = format!("{x:.6}");
        // -0.000000 and 0.000000 are one number.
        if s.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
            "0.000000".into()
        } else {
            s
        }
    } else {
        String::new()
    }
}

/// The trace as CSV (see the module comment for the columns), every
/// `every`-th step and the last one.
pub fn csv(world: &World, plan: &Plan, trace: &Trace, every: usize) -> String {
    let unicycles = trace.rows.iter().any(|r| r.unicycle.is_some());
    let mut s = String::from(if unicycles {
        "t,robot,group,x,y,ux,uy,region,h_min,theta,v,omega\n"
    } else {
        "t,robot,group,x,y,ux,uy,region,h_min\n"
    });
    let last = trace.rows.last().map_or(0, |r| r.step);
    for r in trace.rows.iter().filter(|r| r.step % every.max(1) == 0 || r.step == last) {
        let (name, group) = match r.subject {
            Subject::Robot(i) => (world.roster.robot(i).name.as_str(), world.roster.group(world.roster.group_of(i)).name.as_str()),
            Subject::Obstacle(j) => (world.compiled.obstacles[j].name.as_str(), "obstacle"),
        };
        let region = r.region.map_or("", |k| plan.workspace.regions[k].name.as_str());
        let _ = writeln!(
            s,
            "{},{name},{group},{},{},{},{},{region},{}",
            num(r.step as f64 * world.compiled.dt),
            num(r.position.x),
            num(r.position.y),
            num(r.input.x),
            num(r.input.y),
            num(r.h_min)
        );
        if unicycles {
            s.pop();
            match r.unicycle {
                Some((th, v, w)) => {
                    let _ = writeln!(s, ",{},{},{}", num(th), num(v), num(w));
                }
                None => s.push_str(",,,\n"),
            }
        }
    }
    s
}

/// The closest approach of the run: the robot row with the smallest `h_min`
/// (the first such row), as (step, robot, position, h).
pub fn closest_approach(trace: &Trace) -> Option<(usize, usize, Vec2, f64)> {
    let mut best: Option<(usize, usize, Vec2, f64)> = None;
    for r in &trace.rows {
        if let Subject::Robot(i) = r.subject {
            if r.h_min.is_finite() && best.is_none_or(|b| r.h_min < b.3) {
                best = Some((r.step, i, r.position, r.h_min));
            }
        }
    }
    best
}

/// The paths on the workspace: one line per robot in its group's colour,
/// obstacles dashed, the closest approach marked.
pub fn svg(world: &World, plan: &Plan, trace: &Trace, title: &str) -> String {
    let n = world.num_robots();
    let m = world.compiled.obstacles.len();
    let mut robots: Vec<Vec<Vec2>> = vec![Vec::new(); n];
    let mut obstacles: Vec<Vec<Vec2>> = vec![Vec::new(); m];
    let steps = trace.rows.last().map_or(0, |r| r.step) + 1;
    // At most about 800 points per path.
    let every = steps.div_ceil(800).max(1);
    for r in &trace.rows {
        let keep = r.step % every == 0 || r.step + 1 == steps;
        match r.subject {
            Subject::Robot(i) if keep => robots[i].push(r.position),
            Subject::Obstacle(j) if keep => obstacles[j].push(r.position),
            _ => {}
        }
    }
    // A heading tick every 1/20 of a unicycle's path.
    let mut headings: Vec<Vec<(Vec2, f64)>> = vec![Vec::new(); n];
    let tick = steps.div_ceil(20).max(1);
    for r in &trace.rows {
        if let (Subject::Robot(i), Some((th, _, _))) = (r.subject, r.unicycle) {
            if r.step % tick == 0 || r.step + 1 == steps {
                headings[i].push((r.position, th));
            }
        }
    }
    if headings.iter().all(Vec::is_empty) {
        headings.clear();
    }
    let closest = closest_approach(trace).map(|(step, i, p, h)| {
        (p, format!("closest approach: {} at t = {:.2} s, h = {:.4} m", world.roster.robot(i).name, step as f64 * world.compiled.dt, h))
    });
    let picture = TracePicture {
        title: title.to_string(),
        group_names: world.roster.group_names(),
        robots: world.roster.robots().iter().zip(robots).map(|(r, path)| (r.name.clone(), r.group, path)).collect(),
        obstacles: world.compiled.obstacles.iter().zip(obstacles).map(|(o, path)| (o.name.clone(), path)).collect(),
        closest,
        safety_distance: world.compiled.params.safety_distance,
        headings,
    };
    svg_trajectories(plan, &crate::workspace::goals(plan), &picture)
}

/// The moment a team's run was given up for lack of progress: every robot
/// and obstacle where they stood, the stall's blocking rows marked in red
/// from each held robot to what holds it.
pub fn stall_picture(world: &World, plan: &Plan, failure: &Failure, title: &str) -> Option<String> {
    let stall = failure.stall.as_ref()?;
    let cp = &world.compiled;
    let marks = stall
        .rows
        .iter()
        .map(|b| {
            let p = failure.robots[b.robot];
            let q = match b.by {
                Blocker::Robot(j) => failure.robots[j],
                Blocker::Obstacle(j) => failure.obstacles[j],
                Blocker::Wall(k) => cp.walls[k].closest_point(p),
                Blocker::Disc(k) => {
                    let d = &cp.discs[k];
                    let n = (p - d.center).norm();
                    if n > 0.0 {
                        d.center + (p - d.center) * (d.radius / n)
                    } else {
                        d.center
                    }
                }
                // Towards the region's edge the robot is against: its distance along the nominal way is not recorded.
                Blocker::RegionEdge => p,
            };
            (p, q)
        })
        .filter(|(p, q)| p != q)
        .collect();
    let names: Vec<String> = world.roster.group_names();
    let panel = Snapshot {
        caption: format!(
            "t = {:.1} s: {} ({} blocking rows)",
            failure.step as f64 * cp.dt,
            super::stall::class_name(stall.class),
            stall.rows.len()
        ),
        robots: world.roster.robots().iter().zip(&failure.robots).map(|(r, p)| (r.group, *p)).collect(),
        obstacles: failure.obstacles.clone(),
        marks,
    };
    Some(svg_snapshots(plan, &crate::workspace::goals(plan), title, &names, &[panel]))
}

/// The strip of snapshots at the moments `team`'s barrier rounds completed
/// (the first [`STRIP_PANELS`]): every robot in its group's colour and every
/// obstacle where they were at that step. `None` when the run completed none.
pub fn barrier_strip(world: &World, plan: &Plan, trace: &Trace, team: usize, title: &str) -> Option<String> {
    let moments: Vec<&Release> = trace.releases.iter().filter(|m| m.team == team).collect();
    if moments.is_empty() {
        return None;
    }
    let labels = &world.judged[team].team.sync_labels;
    let snapshots = moments
        .iter()
        .take(STRIP_PANELS)
        .map(|&&Release { step, team: t, label }| {
            let parts: Vec<&str> = world.roster.team_participants(t)[label].iter().map(|&g| world.roster.group(g).name.as_str()).collect();
            let mut robots = Vec::new();
            let mut obstacles = Vec::new();
            // Rows come in step order.
            let start = trace.rows.partition_point(|r| r.step < step);
            for r in trace.rows[start..].iter().take_while(|r| r.step == step) {
                match r.subject {
                    Subject::Robot(i) => robots.push((world.roster.group_of(i), r.position)),
                    Subject::Obstacle(_) => obstacles.push(r.position),
                }
            }
            Snapshot {
                caption: format!(
                    "t = {:.1} s: barrier {} ({}) completed",
                    step as f64 * world.compiled.dt,
                    labels[label],
                    parts.join(", ")
                ),
                robots,
                obstacles,
                marks: Vec::new(),
            }
        })
        .collect::<Vec<_>>();
    let more = moments.len().saturating_sub(STRIP_PANELS);
    let title = if more > 0 { format!("{title}: the first {STRIP_PANELS} of {} barrier rounds", moments.len()) } else { title.to_string() };
    let names: Vec<String> = world.roster.group_names();
    Some(svg_snapshots(plan, &crate::workspace::goals(plan), &title, &names, &snapshots))
}
