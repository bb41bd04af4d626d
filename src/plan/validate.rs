//! From wire types to the typed [`Plan`]: every cross reference resolved,
//! every polygon checked, every formula and run parsed.
//!
//! Validation collects diagnostics instead of stopping at the first one; it
//! does no I/O (the text is handed in). Geometry that is bad input (polygons
//! that are not simple, regions that overlap or leave the boundary, goals
//! outside their region) is rejected here; geometry that is a finding about
//! the plan (adjacency, clearance, capacity) is the workspace module's.

use std::collections::{BTreeMap, BTreeSet};

use super::diag::{caret, Diagnostic};
use super::jsonpos::{join_index, join_key, PositionIndex};
use super::model::*;
use super::run::parse_run;
use super::wire::*;
use crate::geom::polygon::NotSimple;
use crate::geom::{Polygon, Vec2};
use crate::ltl;

struct Ctx<'a> {
    index: &'a PositionIndex,
    diags: Vec<Diagnostic>,
}

impl Ctx<'_> {
    fn err(&mut self, path: &str, message: impl Into<String>, hint: Option<String>) {
        self.diags.push(Diagnostic {
            path: path.to_string(),
            position: self.index.find(path),
            message: message.into(),
            hint,
            snippet: None,
        });
    }

    /// An error at characters `start..end` of the string at `path`.
    fn err_in_string(&mut self, path: &str, text: &str, start: usize, end: usize, message: impl Into<String>, hint: Option<String>) {
        self.diags.push(Diagnostic {
            path: path.to_string(),
            position: self.index.find_in_string(path, start),
            message: message.into(),
            hint,
            snippet: Some(caret(text, start, end)),
        });
    }
}

fn is_identifier(s: &str) -> bool {
    let mut cs = s.chars();
    matches!(cs.next(), Some(c) if c.is_ascii_alphabetic() || c == '_') && cs.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

fn vec2(p: &Point) -> Vec2 {
    Vec2::new(p.0[0], p.0[1])
}

pub fn validate(w: WirePlan, index: &PositionIndex) -> Result<Plan, Vec<Diagnostic>> {
    let mut cx = Ctx { index, diags: Vec::new() };
    if w.name.is_empty() || !w.name.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_') {
        cx.err("name", format!("plan name {:?} may only use letters, digits, `-` and `_` (it names the output folders)", w.name), None);
    }
    let workspace = workspace(&mut cx, &w.workspace);
    let region_names: Vec<String> = workspace.regions.iter().map(|r| r.name.clone()).collect();
    let robots = robots(&mut cx, &w.robots);
    let controller = controller(&mut cx, &w.controller);
    let dynamic_obstacles = obstacles(&mut cx, &w.dynamic_obstacles);
    let roadmap = w.roadmap.as_ref().map(|r| roadmap(&mut cx, r));
    if w.teams.is_empty() {
        cx.err("teams", "a plan needs at least one team", None);
    }
    let mut teams = Vec::new();
    let mut team_names = BTreeSet::new();
    let mut robot_names = BTreeMap::new();
    for (ti, t) in w.teams.iter().enumerate() {
        let path = join_index("teams", ti);
        if !team_names.insert(t.name.clone()) {
            cx.err(&join_key(&path, "name"), format!("team name {:?} is used twice", t.name), None);
        }
        if !is_identifier(&t.name) {
            cx.err(&join_key(&path, "name"), format!("team name {:?} must be an identifier (letters, digits, `_`)", t.name), None);
        }
        if let Some(team) = team(&mut cx, t, &path, &region_names, robots.max_speed, &mut robot_names) {
            teams.push(team);
        }
    }
    let spec = w.spec.as_ref().and_then(|s| formula(&mut cx, "spec", s, &region_names));
    if cx.diags.is_empty() {
        Ok(Plan { name: w.name, workspace, robots, controller, dynamic_obstacles, roadmap, teams, spec })
    } else {
        Err(cx.diags)
    }
}

fn polygon(cx: &mut Ctx, path: &str, pts: &[Point]) -> Option<Polygon> {
    if pts.iter().flat_map(|p| p.0).any(|v| !v.is_finite()) {
        cx.err(path, "coordinates must be finite numbers", None);
        return None;
    }
    let mut p: Vec<Vec2> = pts.iter().map(vec2).collect();
    if p.len() > 3 && (p[0] - p[p.len() - 1]).norm() == 0.0 {
        p.pop(); // a closed ring repeating its first point is accepted
    }
    let poly = Polygon::new(p);
    match poly.check_simple() {
        Ok(()) => Some(poly),
        Err(e) => {
            let (msg, at) = match e {
                NotSimple::TooFewVertices(n) => (format!("a polygon needs at least 3 vertices, found {n}"), path.to_string()),
                NotSimple::ZeroArea => ("the polygon has zero area".to_string(), path.to_string()),
                NotSimple::RepeatedVertex(i, j) => (format!("vertices {i} and {j} are the same point"), join_index(path, j)),
                NotSimple::EdgesIntersect(i, j, q) => (
                    format!(
                        "the polygon is not simple: edge {i} (from vertex {i}) and edge {j} (from vertex {j}) meet at ({:.4}, {:.4})",
                        q.x, q.y
                    ),
                    join_index(path, j),
                ),
            };
            cx.err(&at, msg, Some("a region or boundary must be a simple polygon: vertices in order around it, edges meeting only at consecutive vertices".into()));
            None
        }
    }
}

fn workspace(cx: &mut Ctx, w: &WireWorkspace) -> Workspace {
    let boundary = polygon(cx, "workspace.boundary", &w.boundary);
    let mut regions: Vec<Region> = Vec::new();
    if w.regions.is_empty() {
        cx.err("workspace.regions", "the workspace needs at least one region", None);
    }
    for (name, r) in &w.regions {
        let path = join_key("workspace.regions", name);
        if !is_identifier(name) {
            cx.err(&path, format!("region name {name:?} must match [A-Za-z_][A-Za-z0-9_]* (region names are the formulas' atoms)"), None);
        }
        let Some(poly) = polygon(cx, &join_key(&path, "polygon"), &r.polygon) else {
            // Keep the name so formulas and runs that use it are not reported as well.
            regions.push(Region { name: name.clone(), polygon: Polygon::new(Vec::new()), declared_goal: None });
            continue;
        };
        if let Some(b) = &boundary {
            if !poly.inside(b) {
                cx.err(&join_key(&path, "polygon"), format!("region {name} is not inside the workspace boundary"), None);
            }
        }
        let goal = r.goal.as_ref().map(vec2);
        if let Some(g) = goal {
            if !poly.contains_strictly(g) {
                cx.err(&join_key(&path, "goal"), format!("the goal ({}, {}) of region {name} is not inside its polygon", g.x, g.y), None);
            }
        }
        regions.push(Region { name: name.clone(), polygon: poly, declared_goal: goal });
    }
    for i in 0..regions.len() {
        for j in i + 1..regions.len() {
            if regions[i].polygon.points.is_empty() || regions[j].polygon.points.is_empty() {
                continue;
            }
            if regions[i].polygon.interiors_overlap(&regions[j].polygon) {
                let path = join_key(&join_key("workspace.regions", &regions[j].name), "polygon");
                cx.err(
                    &path,
                    format!("regions {} and {} overlap (regions must be interior-disjoint)", regions[i].name, regions[j].name),
                    None,
                );
            }
        }
    }
    let mut walls = Vec::new();
    for (k, wl) in w.walls.iter().enumerate() {
        let path = join_index("workspace.walls", k);
        if wl.len() < 2 {
            cx.err(&path, format!("a wall is a polyline of at least 2 points, found {}", wl.len()), None);
        } else if wl.iter().flat_map(|p| p.0).any(|v| !v.is_finite()) {
            cx.err(&path, "coordinates must be finite numbers", None);
        } else {
            walls.push(Wall { points: wl.iter().map(vec2).collect() });
        }
    }
    let mut discs = Vec::new();
    for (k, d) in w.discs.iter().enumerate() {
        let path = join_index("workspace.discs", k);
        if !(d.radius.is_finite() && d.radius > 0.0) {
            cx.err(&join_key(&path, "radius"), format!("a disc radius must be positive, found {}", d.radius), None);
        } else {
            discs.push(Disc { center: vec2(&d.center), radius: d.radius });
        }
    }
    let names: Vec<&str> = regions.iter().map(|r| r.name.as_str()).collect();
    let adjacency = w.adjacency.as_ref().map(|adj| {
        let mut out = BTreeSet::new();
        for (k, [a, b]) in adj.iter().enumerate() {
            let path = join_index("workspace.adjacency", k);
            let ia = region_index(cx, &join_index(&path, 0), a, &names);
            let ib = region_index(cx, &join_index(&path, 1), b, &names);
            if let (Some(ia), Some(ib)) = (ia, ib) {
                if ia == ib {
                    cx.err(&path, format!("adjacency pair [{a:?}, {b:?}] names one region twice"), None);
                } else {
                    out.insert((ia.min(ib), ia.max(ib)));
                }
            }
        }
        out.into_iter().collect()
    });
    let boundary = boundary.unwrap_or_else(|| Polygon::new(Vec::new()));
    Workspace { boundary, regions, walls, discs, adjacency }
}

fn region_index(cx: &mut Ctx, path: &str, name: &str, names: &[&str]) -> Option<usize> {
    let i = names.iter().position(|n| *n == name);
    if i.is_none() {
        cx.err(path, format!("unknown region {name:?}"), Some(format!("the plan's regions are {}", names.join(", "))));
    }
    i
}

fn positive(cx: &mut Ctx, path: &str, what: &str, v: f64) -> f64 {
    if !(v.is_finite() && v > 0.0) {
        cx.err(path, format!("{what} must be a positive number, found {v}"), None);
    }
    v
}

fn robots(cx: &mut Ctx, r: &WireRobots) -> Robots {
    Robots {
        safety_distance: positive(cx, "robots.safety_distance", "safety_distance", r.safety_distance),
        max_speed: positive(cx, "robots.max_speed", "max_speed", r.max_speed),
        gamma: positive(cx, "robots.gamma", "gamma", r.gamma),
    }
}

fn controller(cx: &mut Ctx, c: &WireController) -> Controller {
    let sensing_radius = c.sensing_radius.map(|s| positive(cx, "controller.sensing_radius", "sensing_radius", s));
    Controller {
        mode: match c.mode {
            WireMode::Decentralized => ControllerMode::Decentralized,
            WireMode::Centralized => ControllerMode::Centralized,
        },
        dt: positive(cx, "controller.dt", "dt", c.dt),
        sensing_radius,
        nominal_gain: positive(cx, "controller.nominal_gain", "nominal_gain", c.nominal_gain),
    }
}

fn obstacles(cx: &mut Ctx, obs: &[WireObstacle]) -> Vec<DynamicObstacle> {
    let mut seen = BTreeSet::new();
    let mut out = Vec::new();
    for (k, o) in obs.iter().enumerate() {
        let path = join_index("dynamic_obstacles", k);
        if !is_identifier(&o.name) {
            cx.err(&join_key(&path, "name"), format!("obstacle name {:?} must be an identifier", o.name), None);
        }
        if !seen.insert(o.name.clone()) {
            cx.err(&join_key(&path, "name"), format!("obstacle name {:?} is used twice", o.name), None);
        }
        if !(o.max_speed.is_finite() && o.max_speed >= 0.0) {
            cx.err(&join_key(&path, "max_speed"), format!("max_speed must be a non-negative number, found {}", o.max_speed), None);
        }
        let speed_norm = match o.speed_norm {
            None | Some(WireNorm::L2) => SpeedNorm::L2,
            Some(WireNorm::Linf) => SpeedNorm::Linf,
        };
        out.push(DynamicObstacle { name: o.name.clone(), max_speed: o.max_speed, speed_norm });
    }
    out
}

fn roadmap(cx: &mut Ctx, r: &WireRoadmap) -> Roadmap {
    let nodes: Vec<(String, Vec2)> = r.nodes.iter().map(|(n, p)| (n.clone(), vec2(p))).collect();
    let mut edges = Vec::new();
    for (k, [a, b]) in r.edges.iter().enumerate() {
        let path = join_index("roadmap.edges", k);
        let find = |n: &str| nodes.iter().position(|(m, _)| m == n);
        match (find(a), find(b)) {
            (Some(i), Some(j)) if i != j => edges.push((i.min(j), i.max(j))),
            (Some(_), Some(_)) => cx.err(&path, format!("roadmap edge [{a:?}, {b:?}] joins a node to itself"), None),
            _ => {
                let names: Vec<&str> = nodes.iter().map(|(n, _)| n.as_str()).collect();
                let bad = if find(a).is_none() { a } else { b };
                cx.err(&path, format!("unknown roadmap node {bad:?}"), Some(format!("the roadmap's nodes are {}", names.join(", "))));
            }
        }
    }
    edges.sort();
    edges.dedup();
    Roadmap { nodes, edges }
}

/// Parses a formula and resolves its atoms against the plan's regions.
fn formula(cx: &mut Ctx, path: &str, text: &str, regions: &[String]) -> Option<Spec> {
    match ltl::parse_with_atoms(text) {
        Err(e) => {
            cx.err_in_string(path, text, e.start, e.end, format!("bad formula: {}", e.message), e.hint.clone());
            None
        }
        Ok((f, atoms)) => {
            let mut ok = true;
            for a in &atoms {
                if !regions.contains(&a.name) {
                    ok = false;
                    cx.err_in_string(
                        path,
                        text,
                        a.start,
                        a.end,
                        format!("unknown region {:?} in the formula", a.name),
                        Some(format!("the plan's regions are {}", regions.join(", "))),
                    );
                }
            }
            ok.then(|| Spec { text: text.to_string(), formula: f, json_path: path.to_string() })
        }
    }
}

fn team(
    cx: &mut Ctx,
    t: &WireTeam,
    path: &str,
    regions: &[String],
    default_speed: f64,
    robot_names: &mut BTreeMap<String, String>,
) -> Option<Team> {
    let max_speed = match t.max_speed {
        Some(v) => positive(cx, &join_key(path, "max_speed"), "max_speed", v),
        None => default_speed,
    };
    let spec_path = join_key(path, "spec");
    let swarm = formula(cx, &join_key(&spec_path, "swarm"), &t.spec.swarm, regions);
    let mut robot = Vec::new();
    for (k, r) in t.spec.robot.iter().enumerate() {
        if let Some(s) = formula(cx, &join_index(&join_key(&spec_path, "robot"), k), r, regions) {
            robot.push(s);
        }
    }
    if t.groups.is_empty() {
        cx.err(&join_key(path, "groups"), "a team needs at least one group", None);
    }
    let mut labels: BTreeSet<String> = BTreeSet::new();
    let mut raw_groups = Vec::new();
    let mut group_names = BTreeSet::new();
    for (gi, g) in t.groups.iter().enumerate() {
        let gp = join_index(&join_key(path, "groups"), gi);
        if !is_identifier(&g.name) {
            cx.err(&join_key(&gp, "name"), format!("group name {:?} must be an identifier", g.name), None);
        }
        if !group_names.insert(g.name.clone()) {
            cx.err(&join_key(&gp, "name"), format!("group name {:?} is used twice in team {}", g.name, t.name), None);
        }
        let robots = group_robots(cx, &gp, g, robot_names);
        let lts = match (&g.run, &g.lts) {
            (Some(run), None) => run_lts(cx, &join_key(&gp, "run"), run, regions),
            (None, Some(l)) => explicit_lts(cx, &join_key(&gp, "lts"), l, regions),
            (Some(_), Some(_)) => {
                cx.err(&gp, format!("group {} has both `run` and `lts`; give exactly one", g.name), None);
                None
            }
            (None, None) => {
                cx.err(
                    &gp,
                    format!("group {} has neither `run` nor `lts`", g.name),
                    Some("add `\"run\": \"A ; B* C\"` or an `lts` object".into()),
                );
                None
            }
        };
        if let Some((lts, names)) = lts {
            labels.extend(names.iter().flatten().cloned());
            let json_path = if g.run.is_some() { join_key(&gp, "run") } else { join_key(&gp, "lts") };
            raw_groups.push((g.name.clone(), robots, lts, names, json_path, g.run.clone()));
        }
    }
    let sync_labels: Vec<String> = labels.into_iter().collect();
    let groups = raw_groups
        .into_iter()
        .map(|(name, robots, mut lts, names, json_path, run)| {
            for (s, label) in lts.states.iter_mut().zip(names) {
                s.sync = label.and_then(|l| sync_labels.iter().position(|x| *x == l));
            }
            Group { name, robots, lts, json_path, run }
        })
        .collect();
    Some(Team { name: t.name.clone(), max_speed, swarm: swarm?, robot, groups, sync_labels })
}

fn group_robots(cx: &mut Ctx, gp: &str, g: &WireGroup, seen: &mut BTreeMap<String, String>) -> Vec<String> {
    let path = join_key(gp, "robots");
    let names: Vec<String> = match &g.robots {
        serde_json::Value::Number(n) => match n.as_u64() {
            Some(k) if (1..=100_000).contains(&k) => (1..=k).map(|i| format!("{}.{}", g.name, i)).collect(),
            _ => {
                cx.err(&path, format!("`robots` must be a count from 1 to 100000 or a list of names, found {n}"), None);
                return Vec::new();
            }
        },
        serde_json::Value::Array(items) if !items.is_empty() => {
            let mut out = Vec::new();
            for (k, it) in items.iter().enumerate() {
                match it.as_str() {
                    Some(s) if !s.is_empty() => out.push(s.to_string()),
                    _ => cx.err(&join_index(&path, k), format!("a robot name must be a non-empty string, found {it}"), None),
                }
            }
            out
        }
        other => {
            cx.err(&path, format!("`robots` must be a positive count or a non-empty list of robot names, found {other}"), None);
            return Vec::new();
        }
    };
    for n in &names {
        if let Some(prev) = seen.insert(n.clone(), g.name.clone()) {
            cx.err(&path, format!("robot {n:?} belongs to group {prev} already; a robot is in one group"), None);
        }
    }
    names
}

type LtsAndLabels = (Lts, Vec<Option<String>>);

fn run_lts(cx: &mut Ctx, path: &str, text: &str, regions: &[String]) -> Option<LtsAndLabels> {
    let run = match parse_run(text) {
        Ok(r) => r,
        Err(e) => {
            cx.err_in_string(path, text, e.start, e.end, format!("bad run: {}", e.message), e.hint);
            return None;
        }
    };
    let mut states = Vec::new();
    let mut labels = Vec::new();
    let mut ok = true;
    let all: Vec<(String, &super::run::RunState)> = run
        .prefix
        .iter()
        .enumerate()
        .map(|(k, s)| (format!("p{k}"), s))
        .chain(run.cycle.iter().enumerate().map(|(k, s)| (format!("l{k}"), s)))
        .collect();
    for (name, s) in &all {
        match regions.iter().position(|r| *r == s.region) {
            Some(ri) => states.push(LtsState { name: name.clone(), region: ri, sync: None }),
            None => {
                ok = false;
                let hint = Some(format!("the plan's regions are {}", regions.join(", ")));
                cx.err_in_string(path, text, s.start, s.end, format!("unknown region {:?} in the run", s.region), hint);
            }
        }
        labels.push(s.sync.clone());
    }
    if !ok {
        return None;
    }
    let np = run.prefix.len();
    let n = states.len();
    let succ = (0..n).map(|q| vec![if q + 1 < n { q + 1 } else { np }]).collect();
    Some((Lts { states, initial: 0, succ }, labels))
}

fn explicit_lts(cx: &mut Ctx, path: &str, l: &WireLts, regions: &[String]) -> Option<LtsAndLabels> {
    let names: Vec<&String> = l.states.keys().collect();
    let mut states = Vec::new();
    let mut labels = Vec::new();
    let mut ok = true;
    if names.is_empty() {
        cx.err(&join_key(path, "states"), "an lts needs at least one state", None);
        return None;
    }
    for (name, s) in &l.states {
        let sp = join_key(&join_key(path, "states"), name);
        match regions.iter().position(|r| *r == s.region) {
            Some(ri) => states.push(LtsState { name: name.clone(), region: ri, sync: None }),
            None => {
                ok = false;
                cx.err(
                    &join_key(&sp, "region"),
                    format!("unknown region {:?}", s.region),
                    Some(format!("the plan's regions are {}", regions.join(", "))),
                );
            }
        }
        if let Some(label) = &s.sync {
            if !is_identifier(label) && !label.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') || label.is_empty() {
                ok = false;
                cx.err(&join_key(&sp, "sync"), format!("sync label {label:?} may only use letters, digits and `_`"), None);
            }
        }
        labels.push(s.sync.clone());
    }
    let find = |n: &str| names.iter().position(|m| *m == n);
    let state_list = || names.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", ");
    let initial = match find(&l.initial) {
        Some(i) => i,
        None => {
            cx.err(
                &join_key(path, "initial"),
                format!("unknown initial state {:?}", l.initial),
                Some(format!("the lts's states are {}", state_list())),
            );
            ok = false;
            0
        }
    };
    let mut succ = vec![BTreeSet::new(); names.len()];
    for (k, [a, b]) in l.transitions.iter().enumerate() {
        let tp = join_index(&join_key(path, "transitions"), k);
        match (find(a), find(b)) {
            (Some(i), Some(j)) => {
                succ[i].insert(j);
            }
            _ => {
                ok = false;
                let bad = if find(a).is_none() { a } else { b };
                cx.err(&tp, format!("unknown state {bad:?} in a transition"), Some(format!("the lts's states are {}", state_list())));
            }
        }
    }
    ok.then(|| (Lts { states, initial, succ: succ.into_iter().map(|s| s.into_iter().collect()).collect() }, labels))
}
