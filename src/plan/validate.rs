//! From wire types to the typed [`Plan`]: every cross reference resolved,
//! every polygon checked, every formula and run parsed.
//!
//! Validation collects diagnostics instead of stopping at the first one; it
//! does no I/O (the text is handed in). Geometry that is bad input (polygons
//! that are not simple, regions that overlap or leave the boundary, goals
//! outside their region) is rejected here; geometry that is a finding about
//! the plan (adjacency, clearance, capacity) is the workspace module's.

use std::collections::{BTreeMap, BTreeSet};

use super::diag::{caret, unknown_name_hint, Diagnostic};
use super::jsonpos::{join_index, join_key, PositionIndex};
use super::model::*;
use super::run::parse_run;
use super::show_number;
use super::wire::*;
use crate::geom::polygon::NotSimple;
use crate::geom::{Polygon, Segment, Vec2};
use crate::ltl;

struct Ctx<'a> {
    index: &'a PositionIndex,
    diags: Vec<Diagnostic>,
    /// Warnings found while reading (words read two ways); the plan's own.
    warnings: Vec<String>,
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
    let mut cx = Ctx { index, diags: Vec::new(), warnings: Vec::new() };
    if w.name.is_empty() || !w.name.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_') {
        cx.err("name", format!("plan name {:?} may only use letters, digits, `-` and `_` (it names the output folders)", w.name), None);
    }
    let workspace = workspace(&mut cx, &w.workspace);
    let region_names: Vec<String> = workspace.regions.iter().map(|r| r.name.clone()).collect();
    let robots = robots(&mut cx, &w.robots);
    let controller = controller(&mut cx, &w.controller);
    let dynamic_obstacles = obstacles(&mut cx, &w.dynamic_obstacles, &workspace);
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
        if let Some(team) = team(&mut cx, t, &path, &region_names, &robots, &mut robot_names) {
            teams.push(team);
        }
    }
    let all_groups: Vec<(&str, &str)> =
        w.teams.iter().flat_map(|t| t.groups.iter().map(move |g| (t.name.as_str(), g.name.as_str()))).collect();
    let spec = w.spec.as_ref().and_then(|s| formula(&mut cx, "spec", s, &region_names, &Readers::Plan(all_groups)));
    let resources = resources(&mut cx, &w.resources, &region_names);
    for t in &mut teams {
        t.resources = resources.clone();
    }
    if cx.diags.is_empty() {
        let mut warnings = std::mem::take(&mut cx.warnings);
        warnings.extend(unused_resources(&resources, &teams, &region_names));
        warnings.extend(plausibility(&workspace, &robots, &controller, &teams));
        warnings.extend(teams.iter().flat_map(barrier_participation));
        Ok(Plan { name: w.name, workspace, robots, controller, dynamic_obstacles, roadmap, teams, spec, resources, warnings })
    } else {
        Err(cx.diags)
    }
}

/// Checks every coordinate of `pts` (the list at `path`); false when any is
/// out of range, each bad one reported at its own path.
fn coordinates_ok(cx: &mut Ctx, path: &str, pts: &[Point]) -> bool {
    let mut ok = true;
    for (k, p) in pts.iter().enumerate() {
        ok &= coordinate_ok(cx, &join_index(path, k), p);
    }
    ok
}

/// Checks one point at `path`: both coordinates finite, at most 1e6 m from 0.
fn coordinate_ok(cx: &mut Ctx, path: &str, p: &Point) -> bool {
    let mut ok = true;
    for (k, v) in p.0.iter().enumerate() {
        if !v.is_finite() || v.abs() > MAX_COORDINATE {
            ok = false;
            cx.err(
                &join_index(path, k),
                format!("coordinate {} is out of range: coordinates must be finite numbers from -1e6 to 1e6 (metres)", show_number(*v)),
                Some("a plan's coordinates are in metres (docs/plan-format.md); numbers this large are a unit mistake or a typo".into()),
            );
        }
    }
    ok
}

/// Warnings about a team's barriers that are valid but probably not meant:
/// a barrier only some groups take part in (in run notation, groups with
/// different numbers of dots: the k-th dot of each loop meets the k-th dot
/// of the others), and a participant that can never reach its barrier state
/// from its initial state (the others would wait for it forever).
fn barrier_participation(team: &Team) -> Vec<String> {
    let mut out = Vec::new();
    if team.groups.len() < 2 {
        return out;
    }
    for (label, name) in team.sync_labels.iter().enumerate() {
        let has = |g: &Group| g.lts.states.iter().any(|s| s.sync == Some(label));
        let (takes_part, left_out): (Vec<&Group>, Vec<&Group>) = team.groups.iter().partition(|g| has(g));
        let names = |gs: &[&Group]| gs.iter().map(|g| g.name.as_str()).collect::<Vec<_>>().join(", ");
        if !left_out.is_empty() {
            out.push(format!(
                "team {}: barrier `{name}` synchronizes {} only; {} never wait{} at it{}",
                team.name,
                names(&takes_part),
                names(&left_out),
                if left_out.len() == 1 { "s" } else { "" },
                if team.groups.iter().all(|g| g.run.is_some()) {
                    " (the groups' runs have different numbers of dots: the k-th dot of each loop meets the k-th dot of the others)"
                } else {
                    ""
                }
            ));
        }
        for g in takes_part {
            let reach = reachable_states(&g.lts);
            if !g.lts.states.iter().enumerate().any(|(q, s)| s.sync == Some(label) && reach[q]) {
                out.push(format!(
                    "team {}: group {} has a state with barrier `{name}` but never reaches it from its initial state, so the other participants would wait for it forever",
                    team.name, g.name
                ));
            }
        }
    }
    out
}

fn reachable_states(lts: &Lts) -> Vec<bool> {
    let mut seen = vec![false; lts.states.len()];
    let mut stack = vec![lts.initial];
    while let Some(q) = stack.pop() {
        if q < seen.len() && !seen[q] {
            seen[q] = true;
            stack.extend(lts.succ[q].iter().copied());
        }
    }
    seen
}

/// Plausibility warnings about a plan that is valid but probably not meant
/// as written (unit mistakes, a control period too coarse): sentences for
/// the certificate's `warnings`, never errors.
fn plausibility(workspace: &Workspace, robots: &Robots, controller: &Controller, teams: &[Team]) -> Vec<String> {
    let mut out = Vec::new();
    let pts = workspace.boundary.points();
    if pts.is_empty() {
        return out;
    }
    let extent = |f: fn(&Vec2) -> f64| {
        let (lo, hi) = pts.iter().map(f).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
        hi - lo
    };
    let (width, height) = (extent(|p| p.x), extent(|p| p.y));
    let (larger, larger_word) = if width >= height { (width, "wide") } else { (height, "tall") };
    let (narrower, narrower_word) = if width <= height { (width, "wide") } else { (height, "tall") };
    let d = robots.safety_distance;
    if larger > 1000.0 * d {
        out.push(format!(
            "the boundary is {} units {larger_word} while safety_distance is {}: are the units metres? (a workspace more than 1000 safety distances across is unusual)",
            show_number(larger),
            show_number(d)
        ));
    }
    let dt = controller.dt;
    // One warning per distinct speed (teams without an override share the robots' one).
    let mut speeds: Vec<(f64, Vec<&str>)> = Vec::new();
    for t in teams {
        match speeds.iter_mut().find(|(v, _)| *v == t.max_speed) {
            Some((_, names)) => names.push(&t.name),
            None => speeds.push((t.max_speed, vec![&t.name])),
        }
    }
    for (speed, names) in &speeds {
        let whose = if teams.len() == 1 { String::new() } else { format!(" (team {})", names.join(", ")) };
        let step = speed * dt;
        if step > narrower {
            out.push(format!(
                "max_speed * dt = {} * {} = {} units per control period{whose}, more than the boundary, which is {} units {narrower_word}: are the speed in m/s and dt in seconds?",
                show_number(*speed),
                show_number(dt),
                show_number(step),
                show_number(narrower)
            ));
        }
        // The largest closing speed of a row (step-safe's derivation): a robot
        // neighbour of the fastest speed that can meet this one, or a wall.
        let robots_of = |t: &Team| t.groups.iter().map(|g| g.robots.len()).sum::<usize>();
        let neighbour = teams
            .iter()
            .filter(|t| t.max_speed != *speed || robots_of(t) >= 2 || teams.len() > 1)
            .map(|t| t.max_speed)
            .fold(None, |m: Option<f64>, a| Some(m.map_or(a, |m| m.max(a))));
        let (s, what) = match neighbour {
            Some(a) => (super::model::closing_speed(*speed, a, super::model::SpeedNorm::Linf), "two robots closing on a diagonal"),
            None => (super::model::closing_speed(*speed, 0.0, super::model::SpeedNorm::Linf), "a robot closing on a wall on a diagonal"),
        };
        let overshoot = robots.gamma * dt.powi(3) * s * s;
        if overshoot > 1.0 {
            let sig = |v: f64| show_number(significant(v, 4));
            out.push(format!(
                "gamma * dt^3 * s^2 = {} * {}^3 * {}^2 = {} > 1{whose}, with s = {} m/s the largest closing speed ({what}): one control period may overshoot the barrier condition the continuous-time argument assumes (barrier/<team>/step-safe decides it with the same s); dt at most {} s or gamma at most {} would do",
                show_number(robots.gamma),
                show_number(dt),
                sig(s),
                sig(overshoot),
                sig(s),
                sig((robots.gamma * s * s).powf(-1.0 / 3.0)),
                sig(1.0 / (dt.powi(3) * s * s))
            ));
        }
    }
    out
}

/// `v` to `digits` significant digits (for numbers a message derives).
fn significant(v: f64, digits: i32) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let f = 10f64.powi(digits - 1 - v.abs().log10().floor() as i32);
    (v * f).round() / f
}

fn polygon(cx: &mut Ctx, path: &str, pts: &[Point]) -> Option<Polygon> {
    if !coordinates_ok(cx, path, pts) {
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

/// A region's `stations`: a non-empty list of distinct points strictly inside
/// its polygon (their clearance is a geometric finding, `geometry/goal-clearance`).
fn stations(cx: &mut Ctx, path: &str, name: &str, poly: &Polygon, given: Option<&[Point]>) -> Vec<Vec2> {
    let Some(given) = given else { return Vec::new() };
    let at = join_key(path, "stations");
    if given.is_empty() {
        cx.err(
            &at,
            format!("region {name} has an empty list of stations"),
            Some("give at least one point, or leave `stations` out (robots then share the goal)".into()),
        );
        return Vec::new();
    }
    let mut out: Vec<Vec2> = Vec::new();
    for (k, p) in given.iter().enumerate() {
        let here = join_index(&at, k);
        if !coordinate_ok(cx, &here, p) {
            continue;
        }
        let v = vec2(p);
        if !poly.contains_strictly(v) {
            cx.err(&here, format!("station {k} ({}, {}) of region {name} is not inside its polygon", v.x, v.y), None);
        } else if let Some(j) = out.iter().position(|q| *q == v) {
            cx.err(
                &here,
                format!("station {k} of region {name} repeats station {j}"),
                Some("each station holds one robot: give distinct points".into()),
            );
        }
        out.push(v);
    }
    out
}

/// The workspace's regions: identifiers, simple polygons inside the
/// boundary whose interiors do not overlap, goals and stations inside them.
/// A region whose polygon is bad keeps its name (with an empty polygon), so
/// formulas and runs that use it are not reported as well.
fn regions(cx: &mut Ctx, wire: &BTreeMap<String, WireRegion>, boundary: Option<&Polygon>) -> Vec<Region> {
    let mut regions: Vec<Region> = Vec::new();
    if wire.is_empty() {
        cx.err("workspace.regions", "the workspace needs at least one region", None);
    }
    for (name, r) in wire {
        let path = join_key("workspace.regions", name);
        if !is_identifier(name) {
            cx.err(&path, format!("region name {name:?} must match [A-Za-z_][A-Za-z0-9_]* (region names are the formulas' atoms)"), None);
        }
        let Some(poly) = polygon(cx, &join_key(&path, "polygon"), &r.polygon) else {
            // Keep the name so formulas and runs that use it are not reported as well.
            regions.push(Region { name: name.clone(), polygon: Polygon::new(Vec::new()), declared_goal: None, stations: Vec::new() });
            continue;
        };
        if let Some(b) = boundary {
            if !poly.inside(b) {
                cx.err(&join_key(&path, "polygon"), format!("region {name} is not inside the workspace boundary"), None);
            }
        }
        let goal = r.goal.as_ref().filter(|g| coordinate_ok(cx, &join_key(&path, "goal"), g)).map(vec2);
        if let Some(g) = goal {
            if !poly.contains_strictly(g) {
                cx.err(&join_key(&path, "goal"), format!("the goal ({}, {}) of region {name} is not inside its polygon", g.x, g.y), None);
            }
        }
        let stations = stations(cx, &path, name, &poly, r.stations.as_deref());
        regions.push(Region { name: name.clone(), polygon: poly, declared_goal: goal, stations });
    }
    for i in 0..regions.len() {
        for j in i + 1..regions.len() {
            if regions[i].polygon.points().is_empty() || regions[j].polygon.points().is_empty() {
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
    regions
}

fn workspace(cx: &mut Ctx, w: &WireWorkspace) -> Workspace {
    let boundary = polygon(cx, "workspace.boundary", &w.boundary);
    let regions = regions(cx, &w.regions, boundary.as_ref());
    let mut walls = Vec::new();
    for (k, wl) in w.walls.iter().enumerate() {
        let path = join_index("workspace.walls", k);
        if wl.len() < 2 {
            cx.err(&path, format!("a wall is a polyline of at least 2 points, found {}", wl.len()), None);
        } else if coordinates_ok(cx, &path, wl) {
            walls.push(Wall { points: wl.iter().map(vec2).collect() });
        }
    }
    let mut discs = Vec::new();
    for (k, d) in w.discs.iter().enumerate() {
        let path = join_index("workspace.discs", k);
        let center_ok = coordinate_ok(cx, &join_key(&path, "center"), &d.center);
        let radius_ok = quantity_ok(cx, &join_key(&path, "radius"), "a disc radius", d.radius, Quantity::Length);
        if center_ok && radius_ok {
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
        cx.err(path, format!("unknown region {name:?}"), Some(unknown_name_hint(name, names, "the plan's regions")));
    }
    i
}

fn regions_hint(name: &str, regions: &[String]) -> Option<String> {
    let names: Vec<&str> = regions.iter().map(String::as_str).collect();
    Some(unknown_name_hint(name, &names, "the plan's regions"))
}

/// What a positive number in the plan measures, which sets its unit and range.
#[derive(Clone, Copy)]
enum Quantity {
    Length,
    Speed,
    Time,
    Gain(&'static str),
}

impl Quantity {
    fn unit_and_max(self) -> (&'static str, f64, &'static str) {
        match self {
            Quantity::Length => ("m", MAX_COORDINATE, "1e6"),
            Quantity::Speed => ("m/s", MAX_SPEED, "1e6"),
            Quantity::Time => ("s", MAX_DT, "1e6"),
            Quantity::Gain(unit) => (unit, MAX_GAIN, "1e9"),
        }
    }
}

/// Checks a number that must be positive: finite, not zero or negative
/// zero, not subnormal, not above the quantity's maximum. Reports the
/// accepted range when it is not.
fn quantity_ok(cx: &mut Ctx, path: &str, what: &str, v: f64, q: Quantity) -> bool {
    let (unit, max, max_text) = q.unit_and_max();
    let problem = if v.is_nan() || v.is_infinite() {
        Some(format!("{what} must be a positive number, found {v}, which is not finite"))
    } else if v == 0.0 && v.is_sign_negative() {
        Some(format!("{what} must be a positive number, found -0 (negative zero)"))
    } else if v <= 0.0 {
        Some(format!("{what} must be a positive number, found {}", show_number(v)))
    } else if v.is_subnormal() {
        Some(format!("{what} must be a positive number of normal size, found {} (a subnormal float, below 2.2e-308)", show_number(v)))
    } else if v > max {
        Some(format!("{what} is {} {unit}, above the largest accepted value {max_text} {unit}", show_number(v)))
    } else {
        None
    };
    match problem {
        Some(message) => {
            cx.err(path, message, Some(format!("accepted range: from 2.2e-308 (the smallest normal float) to {max_text} {unit}")));
            false
        }
        None => true,
    }
}

fn positive(cx: &mut Ctx, path: &str, what: &str, v: f64, q: Quantity) -> f64 {
    quantity_ok(cx, path, what, v, q);
    v
}

fn robots(cx: &mut Ctx, r: &WireRobots) -> Robots {
    Robots {
        safety_distance: positive(cx, "robots.safety_distance", "safety_distance", r.safety_distance, Quantity::Length),
        max_speed: positive(cx, "robots.max_speed", "max_speed", r.max_speed, Quantity::Speed),
        gamma: positive(cx, "robots.gamma", "gamma", r.gamma, Quantity::Gain("1/(m^2 s)")),
        model: r.model.as_ref().map_or_else(RobotModel::default, |m| model(cx, "robots.model", m)),
        position_error: r.position_error.map_or(0.0, |v| non_negative(cx, "robots.position_error", "position_error", v, Quantity::Length)),
    }
}

/// A number that may be zero (an error bound, a delay) but not negative.
fn non_negative(cx: &mut Ctx, path: &str, what: &str, v: f64, q: Quantity) -> f64 {
    if v == 0.0 && !v.is_sign_negative() {
        return 0.0;
    }
    if v < 0.0 || v.is_nan() || (v == 0.0 && v.is_sign_negative()) {
        let (unit, _, max_text) = q.unit_and_max();
        cx.err(
            path,
            format!("{what} must be zero or a positive number, found {}", show_number(v)),
            Some(format!("accepted range: 0, or from 2.2e-308 to {max_text} {unit}")),
        );
        return 0.0;
    }
    positive(cx, path, what, v, q)
}

/// `robots.model` or a team's `model` (docs/plan-format.md, "Robot models").
fn model(cx: &mut Ctx, path: &str, m: &WireModel) -> RobotModel {
    let f = match m {
        WireModel::SingleIntegrator => return RobotModel::default(),
        WireModel::Fields(f) => f,
    };
    let body_radius = model_number(cx, path, "body_radius", f.body_radius, Quantity::Length);
    let max_acceleration = model_number(cx, path, "max_acceleration", f.max_acceleration, Quantity::Gain("m/s^2"));
    let kind = match f.kind {
        WireModelKind::SingleIntegrator => {
            let unicycle_fields = [
                ("projection_distance", f.projection_distance),
                ("max_linear", f.max_linear),
                ("max_angular", f.max_angular),
                ("wheel_radius", f.wheel_radius),
                ("axle_length", f.axle_length),
                ("max_wheel_speed", f.max_wheel_speed),
            ];
            for (key, v) in unicycle_fields {
                if v.is_some() {
                    cx.err(
                        &join_key(path, key),
                        format!("`{key}` belongs to a unicycle, not to a single integrator"),
                        Some("a single integrator takes only `body_radius` and `max_acceleration`; or set \"type\": \"unicycle\"".into()),
                    );
                }
            }
            ModelKind::SingleIntegrator
        }
        WireModelKind::Unicycle => ModelKind::Unicycle(unicycle(cx, path, f, body_radius.is_some())),
    };
    RobotModel { kind, body_radius, max_acceleration }
}

/// A model's optional positive number `key`, checked at its own path.
fn model_number(cx: &mut Ctx, path: &str, key: &str, v: Option<f64>, q: Quantity) -> Option<f64> {
    v.map(|v| positive(cx, &join_key(path, key), key, v, q))
}

/// A unicycle's projection distance and its one kind of limits: `max_linear`
/// and `max_angular`, or the wheels. `has_body`: whether it states its
/// `body_radius`, which a unicycle needs.
fn unicycle(cx: &mut Ctx, path: &str, f: &WireModelFields, has_body: bool) -> Unicycle {
    let required = |cx: &mut Ctx, key: &str, v: Option<f64>, q: Quantity| {
        let got = model_number(cx, path, key, v, q);
        if got.is_none() {
            cx.err(path, format!("a unicycle needs `{key}`"), None);
        }
        got.unwrap_or(1.0)
    };
    let l = required(cx, "projection_distance", f.projection_distance, Quantity::Length);
    if !has_body {
        cx.err(path, "a unicycle needs `body_radius` (m, around its axle centre)", None);
    }
    let direct = f.max_linear.is_some() || f.max_angular.is_some();
    let wheels = f.wheel_radius.is_some() || f.axle_length.is_some() || f.max_wheel_speed.is_some();
    let limits = if direct && wheels {
        cx.err(
            path,
            "a unicycle's limits are either `max_linear` and `max_angular` or `wheel_radius`, `axle_length` and `max_wheel_speed`, not both",
            None,
        );
        UnicycleLimits::Direct { max_linear: 1.0, max_angular: 1.0 }
    } else if wheels {
        UnicycleLimits::Wheels {
            wheel_radius: required(cx, "wheel_radius", f.wheel_radius, Quantity::Length),
            axle_length: required(cx, "axle_length", f.axle_length, Quantity::Length),
            max_wheel_speed: required(cx, "max_wheel_speed", f.max_wheel_speed, Quantity::Gain("rad/s")),
        }
    } else if direct {
        UnicycleLimits::Direct {
            max_linear: required(cx, "max_linear", f.max_linear, Quantity::Speed),
            max_angular: required(cx, "max_angular", f.max_angular, Quantity::Gain("rad/s")),
        }
    } else {
        cx.err(
            path,
            "a unicycle needs its limits",
            Some(
                "give `max_linear` (m/s) and `max_angular` (rad/s), or `wheel_radius` (m), `axle_length` (m) and `max_wheel_speed` (rad/s)"
                    .into(),
            ),
        );
        UnicycleLimits::Direct { max_linear: 1.0, max_angular: 1.0 }
    };
    Unicycle { projection_distance: l, limits }
}

fn controller(cx: &mut Ctx, c: &WireController) -> Controller {
    let sensing_radius = c.sensing_radius.map(|s| positive(cx, "controller.sensing_radius", "sensing_radius", s, Quantity::Length));
    Controller {
        mode: match c.mode {
            WireMode::Decentralized => ControllerMode::Decentralized,
            WireMode::Centralized => ControllerMode::Centralized,
        },
        dt: positive(cx, "controller.dt", "dt", c.dt, Quantity::Time),
        sensing_radius,
        nominal_gain: positive(cx, "controller.nominal_gain", "nominal_gain", c.nominal_gain, Quantity::Gain("1/s")),
        fallback: match c.fallback {
            None | Some(WireFallback::Stop) => Fallback::Stop,
            Some(WireFallback::LeastViolation) => Fallback::LeastViolation,
        },
        latency: c.latency.map_or(0.0, |v| non_negative(cx, "controller.latency", "latency", v, Quantity::Time)),
        deadlock_resolution: match c.deadlock_resolution {
            None | Some(WireResolution::Perturbation) => DeadlockResolution::Perturbation,
            Some(WireResolution::None) => DeadlockResolution::None,
        },
    }
}

fn obstacles(cx: &mut Ctx, obs: &[WireObstacle], ws: &Workspace) -> Vec<DynamicObstacle> {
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
        // 0 is a standing obstacle; -0 is the same number, read as 0.
        let max_speed = if o.max_speed == 0.0 { 0.0 } else { o.max_speed };
        if max_speed != 0.0 && !(max_speed > 0.0 && max_speed.is_finite() && !max_speed.is_subnormal() && max_speed <= MAX_SPEED) {
            let found =
                if max_speed.is_subnormal() { format!("{} (a subnormal float)", show_number(max_speed)) } else { show_number(max_speed) };
            cx.err(
                &join_key(&path, "max_speed"),
                format!("max_speed must be a non-negative number, found {found}"),
                Some("accepted range: 0, or from 2.2e-308 (the smallest normal float) to 1e6 m/s".into()),
            );
        }
        let speed_norm = match o.speed_norm {
            None | Some(WireNorm::L2) => SpeedNorm::L2,
            Some(WireNorm::Linf) => SpeedNorm::Linf,
        };
        let regions = o.regions.as_ref().map(|names| obstacle_regions(cx, &join_key(&path, "regions"), names, ws));
        let motion = match &o.motion {
            None | Some(WireMotion::Pursue) => ObstacleMotion::Pursue,
            Some(WireMotion::Random) => ObstacleMotion::Random,
            Some(WireMotion::Path(points)) => obstacle_path(cx, &join_key(&path, "motion"), points, ws, regions.as_deref()),
        };
        out.push(DynamicObstacle { name: o.name.clone(), max_speed, speed_norm, regions, motion });
    }
    out
}

/// The region indices of an obstacle's `regions`, sorted: at least one, each
/// named once.
fn obstacle_regions(cx: &mut Ctx, path: &str, names: &[String], ws: &Workspace) -> Vec<usize> {
    let known: Vec<&str> = ws.regions.iter().map(|r| r.name.as_str()).collect();
    if names.is_empty() {
        cx.err(
            path,
            "an obstacle's regions list is empty",
            Some("name at least one region, or leave `regions` out: the obstacle may then be anywhere inside the boundary".into()),
        );
    }
    let mut out = BTreeSet::new();
    for (k, name) in names.iter().enumerate() {
        let at = join_index(path, k);
        if let Some(i) = region_index(cx, &at, name, &known) {
            if !out.insert(i) {
                cx.err(&at, format!("region {name:?} is named twice"), None);
            }
        }
    }
    out.into_iter().collect()
}

/// An obstacle's `{"path": [[x, y], ...]}` motion (`path` is the motion's):
/// its waypoints and legs (the closing one included: the path loops) lie
/// inside the boundary and, when the obstacle states its regions, inside
/// their union.
fn obstacle_path(cx: &mut Ctx, path: &str, waypoints: &[Point], ws: &Workspace, regions: Option<&[usize]>) -> ObstacleMotion {
    let at = join_key(path, "path");
    let points: Vec<Vec2> = waypoints.iter().map(vec2).collect();
    let allowed: Vec<&Polygon> = match regions {
        Some(rs) => rs.iter().map(|&r| &ws.regions[r].polygon).collect(),
        None => vec![&ws.boundary],
    };
    let within = if regions.is_some() { "inside the union of the obstacle's regions" } else { "inside the boundary" };
    let inside = |p: Vec2| allowed.iter().any(|poly| poly.contains(p));
    for (k, &p) in points.iter().enumerate() {
        if !inside(p) {
            cx.err(&join_index(&at, k), format!("waypoint ({}, {}) is not {within}", show_number(p.x), show_number(p.y)), None);
        } else {
            let q = points[(k + 1) % points.len()];
            if inside(q) && !crate::geom::polygon::union_contains_segment(&allowed, &Segment::new(p, q)) {
                cx.err(
                    &join_index(&at, k),
                    format!("the leg from waypoint {k} to waypoint {} leaves the area {within}", (k + 1) % points.len()),
                    Some("the path loops: its last waypoint leads back to the first".into()),
                );
            }
        }
    }
    ObstacleMotion::Path(points)
}

fn roadmap(cx: &mut Ctx, r: &WireRoadmap) -> Roadmap {
    for (n, p) in &r.nodes {
        coordinate_ok(cx, &join_key("roadmap.nodes", n), p);
    }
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
                let at = join_index(&path, usize::from(find(a).is_some()));
                cx.err(&at, format!("unknown roadmap node {bad:?}"), Some(unknown_name_hint(bad, &names, "the roadmap's nodes")));
            }
        }
    }
    edges.sort();
    edges.dedup();
    Roadmap { nodes, edges }
}

/// Parses a formula and resolves its atoms against the plan's regions. A
/// region name that Spot would read as operators (`Garage`: G arage) is
/// that region here, with a warning.
/// Which groups a formula's group atoms may name (docs/plan-format.md,
/// "Group atoms").
enum Readers<'a> {
    /// A team's swarm formula: that team's groups.
    Team { team: &'a str, groups: Vec<&'a str> },
    /// A robot formula: none (it speaks of one robot).
    Robot,
    /// The plan's `spec`: every team's groups, as (team, group).
    Plan(Vec<(&'a str, &'a str)>),
}

/// Why a group atom names nothing it may name, with a hint; `None` when it
/// names one group it may read (its region is checked with the others).
fn group_atom_error(name: &str, readers: &Readers<'_>) -> Option<(String, Option<String>)> {
    let Some(atom) = ltl::GroupAtom::read(name) else {
        return Some((format!("`{name}` is not a group atom"), Some("write group@region or team.group@region (identifiers)".into())));
    };
    let qualified = |t: &str, g: &str| format!("{t}.{g}@{}", atom.region);
    match readers {
        Readers::Robot => Some((
            format!("the group atom `{name}` names a group, but a robot formula speaks of one robot"),
            Some("write it in the team's swarm formula or in the plan's `spec`".into()),
        )),
        Readers::Team { team, groups } => {
            if let Some(t) = atom.team.filter(|t| t != team) {
                return Some((
                    format!("the group atom `{name}` names team {t}, but a team's formulas read only its own groups"),
                    Some("write it in the plan's `spec`, which reads every team".into()),
                ));
            }
            (!groups.contains(&atom.group)).then(|| {
                (
                    format!("unknown group {:?} of team {team} in the group atom `{name}`", atom.group),
                    Some(unknown_name_hint(atom.group, groups, "the team's groups")),
                )
            })
        }
        Readers::Plan(all) => {
            let named: Vec<&(&str, &str)> = all.iter().filter(|(t, g)| atom.names(t, g)).collect();
            match named.len() {
                1 => None,
                0 => {
                    let known: Vec<String> = all.iter().map(|(t, g)| format!("{t}.{g}")).collect();
                    let known: Vec<&str> = known.iter().map(String::as_str).collect();
                    let who = atom.team.map_or(atom.group.to_string(), |t| format!("{t}.{}", atom.group));
                    Some((
                        format!("unknown group {who:?} in the group atom `{name}`"),
                        Some(unknown_name_hint(&who, &known, "the plan's groups")),
                    ))
                }
                _ => {
                    let forms: Vec<String> = named.iter().map(|(t, g)| qualified(t, g)).collect();
                    Some((
                        format!("the group atom `{name}` is ambiguous: several teams have a group {}", atom.group),
                        Some(format!("name the team: {}", forms.join(" or "))),
                    ))
                }
            }
        }
    }
}

fn formula(cx: &mut Ctx, path: &str, text: &str, regions: &[String], readers: &Readers<'_>) -> Option<Spec> {
    let is_region = |w: &str| regions.iter().any(|r| r == w);
    match ltl::parse_in_plan(text, &is_region) {
        Err(e) => {
            cx.err_in_string(path, text, e.start, e.end, format!("bad formula: {}", e.message), e.hint.clone());
            None
        }
        Ok((f, atoms, ambiguous)) => {
            let mut ok = true;
            for a in &atoms {
                if a.name.contains('@') {
                    let region = ltl::GroupAtom::read(&a.name).map(|g| g.region.to_string());
                    let (message, hint) = match group_atom_error(&a.name, readers) {
                        Some(e) => e,
                        None => match region.filter(|r| !regions.contains(r)) {
                            Some(r) => (format!("unknown region {r:?} in the group atom `{}`", a.name), regions_hint(&r, regions)),
                            None => continue,
                        },
                    };
                    ok = false;
                    cx.err_in_string(path, text, a.start, a.end, message, hint);
                } else if !regions.contains(&a.name) {
                    ok = false;
                    let (message, hint) = match &a.split_from {
                        Some((word, _)) => (
                            format!(
                                "unknown region {:?} in the formula: the word `{word}` is read as {}, as Spot reads it",
                                a.name,
                                ltl::spot_reading(word)
                            ),
                            regions_hint(word, regions).or_else(|| regions_hint(&a.name, regions)),
                        ),
                        None => (format!("unknown region {:?} in the formula", a.name), regions_hint(&a.name, regions)),
                    };
                    let start = a.split_from.as_ref().map_or(a.start, |(_, s)| *s);
                    cx.err_in_string(path, text, start, a.end, message, hint);
                }
            }
            for w in &ambiguous {
                cx.warnings.push(format!(
                    "{path}: `{}` is the region {} here, but Spot reads the word as {}; quote it ('{}') so that both tools read the formula alike",
                    w.word, w.word, w.spot_reading, w.word
                ));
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
    defaults: &Robots,
    robot_names: &mut BTreeMap<String, String>,
) -> Option<Team> {
    let max_speed = match t.max_speed {
        Some(v) => positive(cx, &join_key(path, "max_speed"), "max_speed", v, Quantity::Speed),
        None => defaults.max_speed,
    };
    let team_model = t.model.as_ref().map_or_else(|| defaults.model.clone(), |m| model(cx, &join_key(path, "model"), m));
    let spec_path = join_key(path, "spec");
    let readers = Readers::Team { team: &t.name, groups: t.groups.iter().map(|g| g.name.as_str()).collect() };
    let swarm = formula(cx, &join_key(&spec_path, "swarm"), &t.spec.swarm, regions, &readers);
    let mut robot = Vec::new();
    for (k, r) in t.spec.robot.iter().enumerate() {
        if let Some(s) = formula(cx, &join_index(&join_key(&spec_path, "robot"), k), r, regions, &Readers::Robot) {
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
    Some(Team { name: t.name.clone(), max_speed, model: team_model, swarm: swarm?, robot, groups, sync_labels, resources: Vec::new() })
}

/// A warning per resource no group's transition crosses: it locks nothing.
fn unused_resources(resources: &[Resource], teams: &[Team], regions: &[String]) -> Vec<String> {
    let crossed = |r: &Resource| teams.iter().flat_map(|t| &t.groups).any(|g| g.crosses(r));
    resources
        .iter()
        .filter(|r| !crossed(r))
        .map(|r| {
            format!(
                "{}: no group moves between {} and {}, so resource {} locks nothing",
                r.json_path, regions[r.regions[0]], regions[r.regions[1]], r.name
            )
        })
        .collect()
}

/// The most groups a resource may admit at once.
const MAX_CAPACITY: u64 = 10_000;

/// The plan's `resources` (docs/plan-format.md, "Resources"): unique
/// identifiers, two different regions of the plan, a pair declared once, a
/// capacity from 1 (the default) to [`MAX_CAPACITY`].
fn resources(cx: &mut Ctx, wire: &[WireResource], regions: &[String]) -> Vec<Resource> {
    let mut out: Vec<Resource> = Vec::new();
    for (k, w) in wire.iter().enumerate() {
        let path = join_index("resources", k);
        if !is_identifier(&w.name) {
            cx.err(&join_key(&path, "name"), format!("resource name {:?} must be an identifier", w.name), None);
        } else if out.iter().any(|r| r.name == w.name) {
            cx.err(&join_key(&path, "name"), format!("resource name {:?} is used twice", w.name), None);
        }
        let between = join_key(&path, "between");
        let mut idx = Vec::new();
        for (i, name) in w.between.iter().enumerate() {
            match regions.iter().position(|r| r == name) {
                Some(r) => idx.push(r),
                None => cx.err(&join_index(&between, i), format!("unknown region {name:?}"), regions_hint(name, regions)),
            }
        }
        if w.between.len() != 2 {
            cx.err(
                &between,
                format!("`between` names two regions, found {}", w.between.len()),
                Some("for example [\"hall\", \"wardA\"]".into()),
            );
            continue;
        }
        if idx.len() != 2 {
            continue;
        }
        if idx[0] == idx[1] {
            cx.err(&between, format!("`between` names {} twice: a resource joins two different regions", w.between[0]), None);
            continue;
        }
        let regions = [idx[0].min(idx[1]), idx[0].max(idx[1])];
        if let Some(other) = out.iter().find(|r| r.regions == regions) {
            cx.err(&between, format!("resource {} already joins {} and {}", other.name, w.between[0], w.between[1]), None);
            continue;
        }
        let capacity = match w.capacity {
            None => 1,
            Some(c) if (1..=MAX_CAPACITY).contains(&c) => c as u32,
            Some(c) => {
                cx.err(
                    &join_key(&path, "capacity"),
                    format!("capacity must be a count from 1 to {MAX_CAPACITY}, found {c}"),
                    Some("1 lets one group through at a time".into()),
                );
                continue;
            }
        };
        out.push(Resource { name: w.name.clone(), regions, capacity, json_path: path });
    }
    out
}

/// A group's robot names: `<group>.1` ... for a count, or the names listed;
/// 1 to [`MAX_ROBOTS_PER_GROUP`] of them, each in no other group of the plan.
fn group_robots(cx: &mut Ctx, gp: &str, g: &WireGroup, seen: &mut BTreeMap<String, String>) -> Vec<String> {
    let path = join_key(gp, "robots");
    let names: Vec<String> = match &g.robots {
        WireGroupRobots::Count(k) if (1..=MAX_ROBOTS_PER_GROUP).contains(k) => (1..=*k).map(|i| format!("{}.{}", g.name, i)).collect(),
        WireGroupRobots::Count(k) => {
            cx.err(
                &path,
                format!("`robots` must be a count from 1 to {MAX_ROBOTS_PER_GROUP} or a list of names, found {k}"),
                Some(format!("a group has 1 to {MAX_ROBOTS_PER_GROUP} robots; split a larger swarm into several groups")),
            );
            return Vec::new();
        }
        WireGroupRobots::Names(items) if items.len() as u64 > MAX_ROBOTS_PER_GROUP => {
            cx.err(
                &path,
                format!("a group has at most {MAX_ROBOTS_PER_GROUP} robots, found a list of {} names", items.len()),
                Some("split a larger swarm into several groups".into()),
            );
            return Vec::new();
        }
        WireGroupRobots::Names(items) if items.is_empty() => {
            cx.err(&path, "`robots` must be a positive count or a non-empty list of robot names, found []", None);
            return Vec::new();
        }
        WireGroupRobots::Names(items) => {
            for (k, _) in items.iter().enumerate().filter(|(_, n)| n.is_empty()) {
                cx.err(&join_index(&path, k), "a robot name must be a non-empty string, found \"\"", None);
            }
            items.iter().filter(|n| !n.is_empty()).cloned().collect()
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
                let hint = regions_hint(&s.region, regions);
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
                cx.err(&join_key(&sp, "region"), format!("unknown region {:?}", s.region), regions_hint(&s.region, regions));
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
    let state_names: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
    let states_hint = |bad: &str| Some(unknown_name_hint(bad, &state_names, "the lts's states"));
    let initial = match find(&l.initial) {
        Some(i) => i,
        None => {
            cx.err(&join_key(path, "initial"), format!("unknown initial state {:?}", l.initial), states_hint(&l.initial));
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
                cx.err(&tp, format!("unknown state {bad:?} in a transition"), states_hint(bad));
            }
        }
    }
    ok.then(|| (Lts { states, initial, succ: succ.into_iter().map(|s| s.into_iter().collect()).collect() }, labels))
}

#[cfg(test)]
mod tests {
    use serde_json::{json, Value};

    const BASE: &str = include_str!("../../tests/valid-base.json");

    fn load_with(edit: impl FnOnce(&mut Value)) -> Result<crate::plan::Plan, crate::plan::PlanError> {
        let mut v: Value = serde_json::from_str(BASE).unwrap();
        edit(&mut v);
        crate::plan::load("test.json", &serde_json::to_string_pretty(&v).unwrap())
    }

    fn warnings_with(edit: impl FnOnce(&mut Value)) -> Vec<String> {
        load_with(edit).unwrap_or_else(|e| panic!("{e}")).warnings
    }

    /// Renames region `from` to `to` everywhere the base plan names it.
    fn rename_region(v: &mut Value, from: &str, to: &str) {
        let regions = v["workspace"]["regions"].as_object_mut().unwrap();
        let r = regions.remove(from).unwrap();
        regions.insert(to.to_string(), r);
    }

    #[test]
    fn a_region_name_spot_would_split_is_the_region_with_a_warning() {
        let plan = load_with(|v| {
            rename_region(v, "A", "Garage");
            v["teams"][0]["spec"] = json!({ "swarm": "G F Garage & G F B" });
            v["teams"][0]["groups"][0]["run"] = json!("Garage* B");
            v["teams"][0]["groups"][1]["run"] = json!("B* Garage");
        })
        .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(plan.teams[0].swarm.formula.to_string(), "G F 'Garage' & G F B");
        assert_eq!(plan.warnings.len(), 1, "{:?}", plan.warnings);
        assert!(plan.warnings[0].contains("Spot reads the word as G arage"), "{}", plan.warnings[0]);
    }

    #[test]
    fn spot_glued_operators_read_as_in_spot_in_a_plan() {
        let plan = load_with(|v| v["teams"][0]["spec"] = json!({ "swarm": "GFA & G(B -> FA)" })).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(plan.teams[0].swarm.formula.to_string(), "G F A & G (B -> F A)");
        assert!(plan.warnings.is_empty());
        // A glued word whose rest is no region names the word and how it was read.
        let e = load_with(|v| v["teams"][0]["spec"] = json!({ "swarm": "G F Aa & GFoo" })).unwrap_err().to_string();
        assert!(e.contains("the word `GFoo` is read as G F oo, as Spot reads it"), "{e}");
    }

    fn scale_geometry(v: &mut Value, k: f64) {
        fn scale(v: &mut Value, k: f64) {
            match v {
                Value::Number(n) => *v = json!(n.as_f64().unwrap() * k),
                Value::Array(a) => a.iter_mut().for_each(|x| scale(x, k)),
                Value::Object(o) => o.values_mut().for_each(|x| scale(x, k)),
                _ => {}
            }
        }
        scale(&mut v["workspace"], k);
    }

    #[test]
    fn the_shipped_plans_and_the_test_base_have_no_warnings() {
        let dir = format!("{}/specs", env!("CARGO_MANIFEST_DIR"));
        let mut n = 0;
        for e in std::fs::read_dir(&dir).unwrap() {
            let path = e.unwrap().path();
            if path.extension().is_some_and(|x| x == "json") {
                let text = std::fs::read_to_string(&path).unwrap();
                let plan = crate::plan::load(&path.display().to_string(), &text).unwrap_or_else(|e| panic!("{e}"));
                assert!(plan.warnings.is_empty(), "{}: {:?}", path.display(), plan.warnings);
                n += 1;
            }
        }
        assert!(n >= 4, "read {n} plans");
        assert!(warnings_with(|_| {}).is_empty());
    }

    #[test]
    fn a_barrier_only_some_groups_take_part_in_is_named() {
        // g1 has two dots, g2 one: the second barrier holds g1 alone.
        let w = warnings_with(|v| v["teams"][0]["groups"][0]["run"] = json!("A* B*"));
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].starts_with("team t: barrier `") && w[0].contains("synchronizes g1 only; g2 never waits at it"), "{w:?}");
        assert!(w[0].contains("different numbers of dots"), "{w:?}");
        // A participant whose barrier state is unreachable is named too.
        let w = warnings_with(|v| {
            v["teams"][0]["groups"][1] = json!({ "name": "g2", "robots": 2,
                "lts": { "initial": "q0", "states": { "q0": { "region": "B" }, "q1": { "region": "A", "sync": "k1" } },
                         "transitions": [["q0", "q0"], ["q1", "q0"]] } });
            v["teams"][0]["groups"][0] = json!({ "name": "g1", "robots": 2,
                "lts": { "initial": "p0", "states": { "p0": { "region": "A", "sync": "k1" }, "p1": { "region": "B" } },
                         "transitions": [["p0", "p1"], ["p1", "p0"]] } });
        });
        assert!(w.iter().any(|m| m.contains("group g2 has a state with barrier `k1` but never reaches it")), "{w:?}");
    }

    #[test]
    fn a_workspace_in_millimetres_is_suspected() {
        let w = warnings_with(|v| scale_geometry(v, 1000.0));
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].starts_with("the boundary is 4000 units wide while safety_distance is 0.15: are the units metres?"), "{w:?}");
        // 1000 safety distances exactly is still plausible: 150 m at D_s 0.15.
        assert!(warnings_with(|v| scale_geometry(v, 37.5)).is_empty());
    }

    #[test]
    fn a_tall_boundary_is_measured_by_its_height() {
        let w = warnings_with(|v| {
            v["workspace"]["boundary"] = json!([[0, 0], [4, 0], [4, 3000], [0, 3000]]);
        });
        assert!(w.iter().any(|m| m.starts_with("the boundary is 3000 units tall while safety_distance is 0.15")), "{w:?}");
    }

    #[test]
    fn a_step_longer_than_the_workspace_is_suspected() {
        // dt written in milliseconds: 0.2 m/s * 20 s = 4 m per period, the boundary is 3 m tall.
        let w = warnings_with(|v| {
            v["controller"]["dt"] = json!(20);
            v["robots"]["gamma"] = json!(1e-6);
        });
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(
            w[0].starts_with("max_speed * dt = 0.2 * 20 = 4 units per control period, more than the boundary, which is 3 units tall"),
            "{w:?}"
        );
    }

    #[test]
    fn a_coarse_step_for_the_barrier_gain_is_suspected() {
        // The exact condition of step-safe: s = 2 sqrt 2 * 0.2 for two robots,
        // 1e5 * 0.05^3 * s^2 = 4 (the old (2 alpha)^2 form said 2).
        let w = warnings_with(|v| {
            v["robots"]["gamma"] = json!(1e5);
            v["controller"]["dt"] = json!(0.05);
        });
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].starts_with("gamma * dt^3 * s^2 = 100000 * 0.05^3 * 0.5657^2 = 4 > 1"), "{w:?}");
        assert!(w[0].contains("may overshoot") && w[0].contains("dt at most 0.0315"), "{w:?}");
        // Just below 1: no warning (s^2 = 0.32, so gamma 2.49e4 gives 0.996).
        assert!(warnings_with(|v| {
            v["robots"]["gamma"] = json!(2.49e4);
            v["controller"]["dt"] = json!(0.05);
        })
        .is_empty());
    }

    #[test]
    fn warnings_name_the_team_when_there_are_several() {
        let w = warnings_with(|v| {
            let mut fast = v["teams"][0].clone();
            fast["name"] = json!("fast");
            fast["max_speed"] = json!(200);
            for (k, g) in fast["groups"].as_array_mut().unwrap().iter_mut().enumerate() {
                g["name"] = json!(format!("f{k}"));
            }
            v["teams"].as_array_mut().unwrap().push(fast);
        });
        // The fast team's two warnings, and team t's step: its robots can meet the fast ones.
        assert_eq!(w.len(), 3, "{w:?}");
        assert_eq!(w.iter().filter(|m| m.contains("(team fast)")).count(), 2, "{w:?}");
        assert!(w[0].contains("(team t)") && w[0].contains("two robots closing"), "{w:?}");
    }

    #[test]
    fn extreme_numbers_are_located_errors_with_the_accepted_range() {
        let first = |edit: fn(&mut Value)| {
            let e = load_with(edit).expect_err("rejected");
            let d = e.diagnostics[0].clone();
            (d.path, d.message, d.hint.unwrap_or_default())
        };
        let (path, msg, hint) = first(|v| v["workspace"]["regions"]["A"]["polygon"][1][0] = json!(1e300));
        assert_eq!(path, "workspace.regions.A.polygon[1][0]");
        assert!(msg.contains("coordinate 1e300 is out of range") && msg.contains("-1e6 to 1e6"), "{msg}");
        assert!(hint.contains("metres"), "{hint}");
        let (path, msg, hint) = first(|v| v["robots"]["safety_distance"] = json!(4e-320));
        assert_eq!(path, "robots.safety_distance");
        assert!(msg.contains("subnormal"), "{msg}");
        assert!(hint.contains("accepted range: from 2.2e-308"), "{hint}");
        let (_, msg, _) = first(|v| v["controller"]["dt"] = json!(-0.0));
        assert!(msg.contains("found -0 (negative zero)"), "{msg}");
        let (_, msg, hint) = first(|v| v["robots"]["max_speed"] = json!(3e8));
        assert!(msg.contains("max_speed is 3e8 m/s, above the largest accepted value 1e6 m/s"), "{msg}");
        assert!(hint.contains("to 1e6 m/s"), "{hint}");
        let (path, msg, _) = first(|v| v["teams"][0]["groups"][0]["robots"] = json!(10001));
        assert_eq!(path, "teams[0].groups[0].robots");
        assert!(msg.contains("a count from 1 to 10000"), "{msg}");
        let (path, msg, _) = first(|v| {
            v["teams"][0]["groups"][0]["robots"] = json!((0..10001).map(|k| format!("r{k}")).collect::<Vec<_>>());
        });
        assert_eq!(path, "teams[0].groups[0].robots");
        assert!(msg.contains("at most 10000 robots, found a list of 10001"), "{msg}");
        let (path, msg, _) = first(|v| v["workspace"]["discs"] = json!([{"center": [1, -2e6], "radius": 0.1}]));
        assert_eq!(path, "workspace.discs[0].center[1]");
        assert!(msg.contains("out of range"), "{msg}");
        let (path, _, _) = first(|v| v["workspace"]["walls"] = json!([[[1, 1], [1, 1e7]]]));
        assert_eq!(path, "workspace.walls[0][1][1]");
        let (path, _, _) = first(|v| v["workspace"]["regions"]["A"]["goal"] = json!([1e9, 1]));
        assert_eq!(path, "workspace.regions.A.goal[0]");
        let (path, _, _) = first(|v| v["roadmap"] = json!({"nodes": {"n": [1, 1e12]}}));
        assert_eq!(path, "roadmap.nodes.n[1]");
        let (path, msg, _) = first(|v| v["dynamic_obstacles"] = json!([{"name": "p", "max_speed": 1e-310}]));
        assert_eq!(path, "dynamic_obstacles[0].max_speed");
        assert!(msg.contains("subnormal"), "{msg}");
        // A standing obstacle, written -0 or 0, and 1e6 itself are fine.
        assert!(load_with(|v| v["dynamic_obstacles"] = json!([{"name": "p", "max_speed": -0.0}])).is_ok());
        assert!(load_with(|v| v["workspace"]["walls"] = json!([[[1, 1], [1, 1e6]]])).is_ok());
    }

    #[test]
    fn unknown_names_suggest_a_close_one() {
        let hint = |edit: fn(&mut Value)| load_with(edit).expect_err("rejected").diagnostics[0].hint.clone().unwrap_or_default();
        let rename = |v: &mut Value| {
            rename_region(v, "A", "Garage");
            v["teams"][0]["spec"] = json!({"swarm": "G F Garage & G F B"});
            v["teams"][0]["groups"][0]["run"] = json!("Garage* B");
            v["teams"][0]["groups"][1]["run"] = json!("B* Garage");
        };
        assert!(load_with(rename).is_ok());
        let h = hint(|v| {
            rename_region(v, "A", "Garage");
            v["teams"][0]["spec"] = json!({"swarm": "G F Garag & G F B"});
            v["teams"][0]["groups"][0]["run"] = json!("Garage* B");
            v["teams"][0]["groups"][1]["run"] = json!("B* Garage");
        });
        assert_eq!(h, "did you mean \"Garage\"? the plan's regions are B, Garage");
        let h = hint(|v| {
            v["teams"][0]["groups"][0]["run"] = Value::Null;
            v["teams"][0]["groups"][0]["lts"] = json!({"initial": "home", "states": {"home": {"region": "A"}, "work": {"region": "B"}}, "transitions": [["home", "wrok"], ["work", "home"]]});
        });
        assert_eq!(h, "did you mean \"work\"? the lts's states are home, work");
        let h = hint(|v| v["roadmap"] = json!({"nodes": {"hub": [1, 1], "door": [3, 1]}, "edges": [["hub", "dor"]]}));
        assert_eq!(h, "did you mean \"door\"? the roadmap's nodes are door, hub");
        let h = hint(|v| v["workspace"]["adjacency"] = json!([["A", "b"]]));
        assert_eq!(h, "did you mean \"B\"? the plan's regions are A, B");
    }

    fn diagnostics_of(edit: impl FnOnce(&mut Value)) -> Vec<(String, String, String)> {
        let e = load_with(edit).expect_err("rejected");
        e.diagnostics.iter().map(|d| (d.path.clone(), d.message.clone(), d.hint.clone().unwrap_or_default())).collect()
    }

    /// The fields read by hand answer a wrong shape with what was found and
    /// what would be valid, at the field's own path.
    #[test]
    fn a_wrongly_shaped_field_is_told_every_valid_shape() {
        fn only(edit: impl FnOnce(&mut Value)) -> (String, String, String) {
            let d = diagnostics_of(edit);
            assert_eq!(d.len(), 1, "{d:?}");
            d[0].clone()
        }
        fn obstacle(v: &mut Value, motion: Value) {
            v["dynamic_obstacles"] = json!([{"name": "p", "max_speed": 0.1, "motion": motion}]);
        }
        fn group(v: &mut Value, robots: Value) {
            v["teams"][0]["groups"][0]["robots"] = robots;
        }
        let (path, msg, _) = only(|v| obstacle(v, json!(5)));
        assert_eq!(path, "dynamic_obstacles[0].motion");
        assert!(msg.contains("invalid type: integer `5`") && msg.contains("\"random\"") && msg.contains("{\"path\""), "{msg}");
        let (path, msg, hint) = only(|v| obstacle(v, json!({"paht": [[1, 1]]})));
        assert_eq!(path, "dynamic_obstacles[0].motion");
        assert!(msg.contains("one key `path`") && hint.contains("\"pursue\" (the default)"), "{msg} / {hint}");
        let (path, msg, _) = only(|v| obstacle(v, json!({"path": [[1, 1], "a"]})));
        assert_eq!(path, "dynamic_obstacles[0].motion.path[1]");
        assert!(msg.contains("expected a point [x, y] (two numbers)"), "{msg}");
        let (path, msg, _) = only(|v| group(v, json!("five")));
        assert_eq!(path, "teams[0].groups[0].robots");
        assert!(msg.contains("expected a count of robots from 1 to 10000 or a non-empty list of robot names"), "{msg}");
        let (_, msg, hint) = only(|v| group(v, json!(-3)));
        assert!(msg.contains("found -3") && hint.contains("split a larger swarm"), "{msg} / {hint}");
        let (_, msg, _) = only(|v| group(v, json!(2.5)));
        assert!(msg.contains("found 2.5"), "{msg}");
        let (path, msg, _) = only(|v| group(v, json!(["r1", 7])));
        assert_eq!(path, "teams[0].groups[0].robots[1]");
        assert!(msg.contains("expected a robot name (a non-empty string)"), "{msg}");
        let (path, msg, _) = only(|v| group(v, json!(["r1", ""])));
        assert_eq!((path.as_str(), msg.as_str()), ("teams[0].groups[0].robots[1]", "a robot name must be a non-empty string, found \"\""));
        let (_, msg, _) = only(|v| group(v, json!([])));
        assert!(msg.contains("non-empty list of robot names, found []"), "{msg}");
        let (path, msg, _) = only(|v| v["robots"]["model"] = json!(3));
        assert_eq!(path, "robots.model");
        assert!(msg.contains("expected a robot model: \"single_integrator\", or an object"), "{msg}");
        let (path, msg, hint) = only(|v| v["robots"]["model"] = json!("ideal"));
        assert_eq!(path, "robots.model");
        assert!(msg == "unknown robot model \"ideal\"" && hint.starts_with("a model is \"single_integrator\""), "{msg} / {hint}");
        let (path, msg, hint) = only(|v| v["robots"]["model"] = json!({"type": "unicyle"}));
        assert_eq!(path, "robots.model.type");
        assert!(msg.contains("unknown variant `unicyle`") && hint == "did you mean `unicycle`?", "{msg} / {hint}");
        let (path, msg, hint) = only(|v| v["teams"][0]["model"] = json!({"type": "single_integrator", "body_radus": 0.1}));
        assert_eq!(path, "teams[0].model.body_radus");
        assert!(msg.contains("unknown field `body_radus`") && hint == "did you mean `body_radius`?", "{msg} / {hint}");
    }

    #[test]
    fn obstacle_regions_motion_and_the_fallback_are_read_and_checked() {
        use crate::geom::Vec2;
        use crate::plan::{DeadlockResolution, Fallback, ObstacleMotion};
        let plan = load_with(|v| {
            v["controller"]["fallback"] = json!("least_violation");
            v["dynamic_obstacles"] = json!([
                {"name": "p", "max_speed": 0.1, "regions": ["B"], "motion": {"path": [[2.5, 1], [3.5, 1], [3, 2]]}},
                {"name": "q", "max_speed": 0.1, "motion": "random"},
                {"name": "r", "max_speed": 0.1}
            ]);
        })
        .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(plan.controller.fallback, Fallback::LeastViolation);
        let [p, q, r] = &plan.dynamic_obstacles[..] else { panic!("three obstacles") };
        assert_eq!(p.regions, Some(vec![1]));
        assert_eq!(p.motion, ObstacleMotion::Path(vec![Vec2::new(2.5, 1.0), Vec2::new(3.5, 1.0), Vec2::new(3.0, 2.0)]));
        assert_eq!((q.regions.clone(), q.motion.clone()), (None, ObstacleMotion::Random));
        assert_eq!(r.motion, ObstacleMotion::Pursue, "pursue is the default");
        assert_eq!(load_with(|_| ()).unwrap().controller.fallback, Fallback::Stop, "stop is the default");
        assert_eq!(load_with(|_| ()).unwrap().controller.deadlock_resolution, DeadlockResolution::Perturbation, "the default");
        let off = load_with(|v| v["controller"]["deadlock_resolution"] = json!("none")).unwrap();
        assert_eq!(off.controller.deadlock_resolution, DeadlockResolution::None);
        let e = load_with(|v| v["controller"]["deadlock_resolution"] = json!("wiggle")).expect_err("rejected");
        assert!(e.to_string().contains("controller.deadlock_resolution"), "{e}");

        let d = diagnostics_of(|v| v["dynamic_obstacles"] = json!([{"name": "p", "max_speed": 0.1, "regions": ["b", "A", "A"]}]));
        assert_eq!(d[0].0, "dynamic_obstacles[0].regions[0]");
        assert!(d[0].1.contains("unknown region \"b\"") && d[0].2.contains("did you mean \"B\""), "{d:?}");
        assert_eq!((d[1].0.as_str(), d[1].1.as_str()), ("dynamic_obstacles[0].regions[2]", "region \"A\" is named twice"));
        let d = diagnostics_of(|v| v["dynamic_obstacles"] = json!([{"name": "p", "max_speed": 0.1, "regions": []}]));
        assert!(d[0].1.contains("empty") && d[0].2.contains("anywhere inside the boundary"), "{d:?}");
        let d = diagnostics_of(|v| v["dynamic_obstacles"] = json!([{"name": "p", "max_speed": 0.1, "motion": "chase"}]));
        assert_eq!(d[0].0, "dynamic_obstacles[0].motion");
        assert!(d[0].1.contains("\"chase\"") && d[0].2.contains("\"pursue\"") && d[0].2.contains("path"), "{d:?}");
        let d = diagnostics_of(|v| v["dynamic_obstacles"] = json!([{"name": "p", "max_speed": 0.1, "motion": {"path": [[1, 1, 1]]}}]));
        assert_eq!(d[0].0, "dynamic_obstacles[0].motion.path[0]");
        let d = diagnostics_of(|v| v["dynamic_obstacles"] = json!([{"name": "p", "max_speed": 0.1, "motion": {"path": []}}]));
        assert_eq!(d[0].0, "dynamic_obstacles[0].motion.path");
        // A waypoint outside the stated region, and a closing leg that leaves it.
        let d = diagnostics_of(|v| {
            v["dynamic_obstacles"] = json!([{"name": "p", "max_speed": 0.1, "regions": ["B"], "motion": {"path": [[2.5, 1], [1, 1]]}}])
        });
        assert_eq!(d[0].0, "dynamic_obstacles[0].motion.path[1]");
        assert!(d[0].1.contains("not inside the union of the obstacle's regions"), "{d:?}");
        let d = diagnostics_of(|v| {
            v["workspace"]["regions"]["B"]["polygon"] = json!([[2, 0], [4, 0], [4, 3], [3, 1]]);
            v["dynamic_obstacles"] =
                json!([{"name": "p", "max_speed": 0.1, "regions": ["B"], "motion": {"path": [[3.9, 2.5], [2.5, 0.2]]}}])
        });
        assert!(d.iter().any(|x| x.1.contains("the leg from waypoint 0 to waypoint 1 leaves")), "{d:?}");
        // Both regions together hold the leg that crosses from one to the other.
        assert!(load_with(|v| {
            v["dynamic_obstacles"] = json!([{"name": "p", "max_speed": 0.1, "regions": ["A", "B"], "motion": {"path": [[1, 1], [3, 2]]}}])
        })
        .is_ok());
        let e = load_with(|v| v["controller"]["fallback"] = json!("brake")).expect_err("rejected");
        let text = e.to_string();
        assert!(text.contains("brake") && text.contains("least_violation"), "{text}");
    }
}
