//! The SVG drawings of the HTML report: the workspace (regions, walls,
//! discs, goals, roadmap), the floor in no region (`svg_coverage`), the
//! doorways a region's standing points crowd (`svg_doorway_clear`), and one
//! small workspace per state of a lasso, with
//! the regions each group occupies; a barrier counterexample configuration
//! with the rows of its infeasibility certificate; a simulated run's paths
//! (`svg_trajectories`, also written on its own by `swarmcheck simulate`).

use std::collections::BTreeSet;
use std::fmt::Write;

use super::{place_of, place_text};
use crate::cert::evidence::{ConfigurationEntry, CoverageEvidence, DoorwayClearEvidence, GroupPlace, RowSource, StateRecord};
use crate::cert::markup::html_escape as esc;
use crate::geom::Vec2;
use crate::plan::Plan;

pub(super) const GROUP_COLORS: [&str; 8] = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf"];
const REGION_COLORS: [&str; 10] =
    ["#fde2e4", "#e2ece9", "#dfe7fd", "#fff1e6", "#ece4f7", "#f0efeb", "#d8f3dc", "#fbe7c6", "#e0f7fa", "#fdf6d8"];

struct View {
    min: Vec2,
    max_y: f64,
    scale: f64,
    pad: f64,
    width: f64,
    height: f64,
}

impl View {
    fn new(plan: &Plan, width: f64, pad: f64) -> View {
        let mut pts: Vec<Vec2> = plan.workspace.boundary.points().to_vec();
        for r in &plan.workspace.regions {
            pts.extend(r.polygon.points().iter().copied());
        }
        for d in &plan.workspace.discs {
            pts.push(d.center + Vec2::new(d.radius, d.radius));
            pts.push(d.center - Vec2::new(d.radius, d.radius));
        }
        let (mut lo, mut hi) = (Vec2::new(f64::INFINITY, f64::INFINITY), Vec2::new(f64::NEG_INFINITY, f64::NEG_INFINITY));
        for p in pts.iter().filter(|p| p.x.is_finite() && p.y.is_finite()) {
            lo = Vec2::new(lo.x.min(p.x), lo.y.min(p.y));
            hi = Vec2::new(hi.x.max(p.x), hi.y.max(p.y));
        }
        if !(lo.x.is_finite() && hi.x.is_finite()) {
            lo = Vec2::new(0.0, 0.0);
            hi = Vec2::new(1.0, 1.0);
        }
        let (w, h) = ((hi.x - lo.x).max(1e-9), (hi.y - lo.y).max(1e-9));
        let scale = (width - 2.0 * pad) / w;
        View { min: lo, max_y: hi.y, scale, pad, width, height: h * scale + 2.0 * pad }
    }
    fn xy(&self, p: Vec2) -> (f64, f64) {
        (self.pad + (p.x - self.min.x) * self.scale, self.pad + (self.max_y - p.y) * self.scale)
    }
    fn pts(&self, ps: &[Vec2]) -> String {
        ps.iter()
            .map(|p| {
                let (x, y) = self.xy(*p);
                format!("{x:.1},{y:.1}")
            })
            .collect::<Vec<_>>()
            .join(" ")
    }
}

fn region_index(plan: &Plan, name: &str) -> Option<usize> {
    plan.workspace.regions.iter().position(|r| r.name == name)
}

/// The opening tag of a full-width drawing with its class and title.
fn open_figure(v: &View, class: &str, title: &str) -> String {
    format!(
        "<svg class=\"{class}\" width=\"{:.0}\" height=\"{:.0}\" viewBox=\"0 0 {:.0} {:.0}\" role=\"img\"><title>{}</title>",
        v.width,
        v.height,
        v.width,
        v.height,
        esc(title)
    )
}

/// The static layers: boundary, regions (filled when `fill`), walls, discs.
fn svg_base(s: &mut String, plan: &Plan, v: &View, fill: bool, labels: bool, goals: &[Vec2]) {
    svg_base_on(s, plan, v, fill, labels, goals, "#ffffff");
}

/// As [`svg_base`], with the boundary's own fill (what shows where no region is).
fn svg_base_on(s: &mut String, plan: &Plan, v: &View, fill: bool, labels: bool, goals: &[Vec2], floor: &str) {
    let ws = &plan.workspace;
    let _ = write!(s, "<polygon points=\"{}\" fill=\"{floor}\" stroke=\"#555\" stroke-width=\"1.5\"/>", v.pts(ws.boundary.points()));
    for (i, r) in ws.regions.iter().enumerate() {
        let color = if fill { REGION_COLORS[i % REGION_COLORS.len()] } else { "#f6f6f6" };
        let _ = write!(
            s,
            "<polygon points=\"{}\" fill=\"{color}\" stroke=\"#999\" stroke-width=\"0.8\"><title>region {}</title></polygon>",
            v.pts(r.polygon.points()),
            esc(&r.name)
        );
    }
    let wall_w = if labels { 4.0 } else { 2.5 };
    for w in &ws.walls {
        let _ = write!(
            s,
            "<polyline points=\"{}\" fill=\"none\" stroke=\"#222\" stroke-width=\"{wall_w}\" stroke-linecap=\"round\"/>",
            v.pts(&w.points)
        );
    }
    for d in &ws.discs {
        let (x, y) = v.xy(d.center);
        let _ = write!(s, "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"{:.1}\" fill=\"#666\" stroke=\"#222\"/>", d.radius * v.scale);
    }
    if labels {
        let fs = 16.0;
        for (r, g) in ws.regions.iter().zip(goals) {
            let (x, y) = v.xy(*g);
            let _ = write!(
                s,
                "<text x=\"{x:.1}\" y=\"{:.1}\" font-size=\"{fs}\" font-weight=\"bold\" text-anchor=\"middle\" fill=\"#333\">{}</text>",
                y - 8.0,
                esc(&r.name)
            );
        }
    } else {
        for (r, g) in ws.regions.iter().zip(goals) {
            let (x, y) = v.xy(*g);
            let _ = write!(
                s,
                "<text x=\"{x:.1}\" y=\"{:.1}\" font-size=\"9\" text-anchor=\"middle\" fill=\"#888\">{}</text>",
                y - 3.0,
                esc(&r.name)
            );
        }
    }
}

pub(super) fn svg_workspace(plan: &Plan, goals: &[Vec2]) -> String {
    let v = View::new(plan, 600.0, 20.0);
    let mut s = open_figure(&v, "ws", &format!("workspace of {}", plan.name));
    svg_base(&mut s, plan, &v, true, true, goals);
    if let Some(rm) = &plan.roadmap {
        for (a, b) in &rm.edges {
            if let (Some(pa), Some(pb)) = (rm.nodes.get(*a), rm.nodes.get(*b)) {
                let ((x1, y1), (x2, y2)) = (v.xy(pa.1), v.xy(pb.1));
                let _ = write!(s, "<line x1=\"{x1:.1}\" y1=\"{y1:.1}\" x2=\"{x2:.1}\" y2=\"{y2:.1}\" stroke=\"#2a6f97\" stroke-width=\"1.5\" stroke-dasharray=\"6 4\"/>");
            }
        }
        for (name, p) in &rm.nodes {
            let (x, y) = v.xy(*p);
            let _ = write!(
                s,
                "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"4\" fill=\"#ffffff\" stroke=\"#2a6f97\" stroke-width=\"1.5\" stroke-dasharray=\"2 2\"/><text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10\" fill=\"#2a6f97\">{}</text>",
                x + 6.0,
                y + 12.0,
                esc(name)
            );
        }
    }
    for g in goals {
        let (x, y) = v.xy(*g);
        let _ = write!(
            s,
            "<path d=\"M{:.1},{:.1} L{:.1},{:.1} M{:.1},{:.1} L{:.1},{:.1}\" stroke=\"#b00020\" stroke-width=\"2\"/>",
            x - 5.0,
            y - 5.0,
            x + 5.0,
            y + 5.0,
            x - 5.0,
            y + 5.0,
            x + 5.0,
            y - 5.0
        );
    }
    s.push_str("</svg>");
    s
}

/// The floor in no region (hatched) and the stretches where a used region
/// touches it (thick orange), for `geometry/coverage`.
pub(super) fn svg_coverage(plan: &Plan, goals: &[Vec2], ev: &CoverageEvidence) -> String {
    let v = View::new(plan, 600.0, 20.0);
    let mut s = open_figure(&v, "ws", &format!("floor of {} in no region", plan.name));
    s.push_str("<defs><pattern id=\"nofloor\" width=\"8\" height=\"8\" patternUnits=\"userSpaceOnUse\" patternTransform=\"rotate(45)\"><rect width=\"8\" height=\"8\" fill=\"#ffffff\"/><line x1=\"0\" y1=\"0\" x2=\"0\" y2=\"8\" stroke=\"#bbbbbb\" stroke-width=\"3\"/></pattern></defs>");
    svg_base_on(&mut s, plan, &v, true, true, goals, "url(#nofloor)");
    for st in &ev.stretches {
        let ((x1, y1), (x2, y2)) = (v.xy(Vec2::new(st.from[0], st.from[1])), v.xy(Vec2::new(st.to[0], st.to[1])));
        let _ = write!(
            s,
            "<line x1=\"{x1:.1}\" y1=\"{y1:.1}\" x2=\"{x2:.1}\" y2=\"{y2:.1}\" stroke=\"#ff7f0e\" stroke-width=\"5\" stroke-linecap=\"round\"><title>{} faces floor in no region</title></line>",
            esc(&st.region)
        );
    }
    s.push_str("</svg>");
    s
}

/// A `geometry/doorway-clear/<region>` finding: the region outlined, each
/// crossed doorway in orange, each point robots stand at near one in red
/// with the circle (D_s plus the stopping distance) it should keep clear;
/// the region dashed red when groups wait at a barrier in it.
pub(super) fn svg_doorway_clear(plan: &Plan, goals: &[Vec2], region: &str, ev: &DoorwayClearEvidence) -> String {
    let v = View::new(plan, 600.0, 20.0);
    let mut s = open_figure(&v, "ws", &format!("doorways of {region} in {}", plan.name));
    svg_base(&mut s, plan, &v, true, true, goals);
    if let Some(r) = region_index(plan, region) {
        let dash = if ev.waiting.is_empty() { "" } else { " stroke-dasharray=\"8 4\"" };
        let _ = write!(
            s,
            "<polygon points=\"{}\" fill=\"none\" stroke=\"#d62728\" stroke-width=\"2\"{dash}/>",
            v.pts(&plan.workspace.regions[r].polygon.points())
        );
    }
    let xy = |p: &[f64; 2]| v.xy(Vec2::new(p[0], p[1]));
    for n in &ev.near {
        let ((x1, y1), (x2, y2)) = (xy(&n.doorway[0]), xy(&n.doorway[1]));
        let _ = write!(
            s,
            "<line x1=\"{x1:.1}\" y1=\"{y1:.1}\" x2=\"{x2:.1}\" y2=\"{y2:.1}\" stroke=\"#ff7f0e\" stroke-width=\"6\" stroke-linecap=\"round\"><title>doorway to {} that {} cross</title></line>",
            esc(&n.to),
            esc(&n.crossing.join(", "))
        );
    }
    for n in &ev.near {
        let (x, y) = xy(&n.point);
        let what = n.station.map_or_else(|| "the goal".to_string(), |k| format!("station {k}"));
        let _ = write!(
            s,
            "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"{:.1}\" fill=\"none\" stroke=\"#d62728\" stroke-width=\"1.2\" stroke-dasharray=\"4 3\"/><circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"4\" fill=\"#d62728\"><title>{}: {:.3} m from the doorway to {}</title></circle>",
            ev.required * v.scale,
            esc(&what),
            n.distance,
            esc(&n.to)
        );
    }
    s.push_str("</svg>");
    s
}

pub(super) fn svg_step(plan: &Plan, goals: &[Vec2], cols: &[String], step: &StateRecord, uid: &str, bad: bool) -> String {
    let v = View::new(plan, 190.0, 6.0);
    let mut s = String::new();
    let _ = write!(
        s,
        "<svg width=\"{:.0}\" height=\"{:.0}\" viewBox=\"0 0 {:.0} {:.0}\"{}><defs>",
        v.width,
        v.height,
        v.width,
        v.height,
        if bad { " class=\"bad\"" } else { "" }
    );
    for (gi, _) in cols.iter().enumerate() {
        let c = GROUP_COLORS[gi % GROUP_COLORS.len()];
        let _ = write!(
            s,
            "<pattern id=\"{uid}-h{gi}\" patternUnits=\"userSpaceOnUse\" width=\"6\" height=\"6\" patternTransform=\"rotate(45)\"><rect width=\"6\" height=\"6\" fill=\"{c}\" fill-opacity=\"0.12\"/><line x1=\"0\" y1=\"0\" x2=\"0\" y2=\"6\" stroke=\"{c}\" stroke-width=\"2.5\"/></pattern>"
        );
    }
    s.push_str("</defs>");
    svg_base(&mut s, plan, &v, false, false, goals);
    let painter = StepPainter { plan, goals, v: &v, uid, groups: cols.len() as f64, shared: shared_regions(step) };
    let mut marks = String::new();
    for (gi, g) in cols.iter().enumerate() {
        match place_of(step, g) {
            Some(p @ GroupPlace::At { .. }) => painter.at(&mut s, &mut marks, gi, g, p),
            Some(GroupPlace::Moving { regions, .. }) => painter.moving(&mut s, &mut marks, gi, regions),
            None => {}
        }
    }
    // Walls again on top of the fills, then the group marks.
    for w in &plan.workspace.walls {
        let _ = write!(s, "<polyline points=\"{}\" fill=\"none\" stroke=\"#222\" stroke-width=\"2.5\"/>", v.pts(&w.points));
    }
    s.push_str(&marks);
    s.push_str("</svg>");
    s
}

/// The regions several groups of a lasso state are AT.
fn shared_regions(step: &StateRecord) -> BTreeSet<&str> {
    let mut at_count: std::collections::BTreeMap<&str, usize> = std::collections::BTreeMap::new();
    for p in step.groups.values() {
        if let GroupPlace::At { region, .. } = p {
            *at_count.entry(region.as_str()).or_default() += 1;
        }
    }
    at_count.iter().filter(|(_, n)| **n > 1).map(|(r, _)| *r).collect()
}

/// Draws the groups of one lasso state: region fills into the drawing,
/// dots and arrows into the marks drawn on top.
struct StepPainter<'a> {
    plan: &'a Plan,
    goals: &'a [Vec2],
    v: &'a View,
    uid: &'a str,
    /// How many groups (columns) share the marks' row.
    groups: f64,
    /// The regions several groups are AT.
    shared: BTreeSet<&'a str>,
}

impl StepPainter<'_> {
    fn poly(&self, r: usize) -> String {
        self.v.pts(&self.plan.workspace.regions[r].polygon.points())
    }

    /// The horizontal offset of group `gi`'s mark.
    fn offset(&self, gi: usize) -> f64 {
        (gi as f64 - (self.groups - 1.0) / 2.0) * 11.0
    }

    /// Group `gi` (named `g`) AT a region: the region filled, a dot at its goal (hollow when waiting).
    fn at(&self, s: &mut String, marks: &mut String, gi: usize, g: &str, p: &GroupPlace) {
        let GroupPlace::At { region, waiting, .. } = p else { return };
        let Some(r) = region_index(self.plan, region) else { return };
        let c = GROUP_COLORS[gi % GROUP_COLORS.len()];
        // A region several groups stand in is shaded grey; the dots say who.
        let (fill, op) = if self.shared.contains(region.as_str()) { ("#888888", 0.3) } else { (c, 0.35) };
        let _ = write!(s, "<polygon points=\"{}\" fill=\"{fill}\" fill-opacity=\"{op}\" stroke=\"none\"/>", self.poly(r));
        let (x, y) = self.v.xy(self.goals[r]);
        let x = x + self.offset(gi);
        let _ = write!(
            marks,
            "<circle cx=\"{x:.1}\" cy=\"{:.1}\" r=\"5\" fill=\"{}\" stroke=\"{c}\" stroke-width=\"2\"><title>{}</title></circle>",
            y + 8.0,
            if *waiting { "#ffffff" } else { c },
            esc(&format!("{g}: {}", place_text(p)))
        );
    }

    /// Group `gi` moving between `regions`: both hatched, an arrow from goal to goal.
    fn moving(&self, s: &mut String, marks: &mut String, gi: usize, regions: &[String; 2]) {
        let (uid, c) = (self.uid, GROUP_COLORS[gi % GROUP_COLORS.len()]);
        let (ra, rb) = (region_index(self.plan, &regions[0]), region_index(self.plan, &regions[1]));
        for r in [ra, rb].into_iter().flatten() {
            let _ = write!(s, "<polygon points=\"{}\" fill=\"url(#{uid}-h{gi})\" stroke=\"none\"/>", self.poly(r));
        }
        let (Some(a), Some(b)) = (ra, rb) else { return };
        let ((x1, y1), (x2, y2)) = (self.v.xy(self.goals[a]), self.v.xy(self.goals[b]));
        let (dx, dy) = (self.offset(gi), 8.0);
        let _ = write!(
            marks,
            "<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"{c}\" stroke-width=\"2.5\" marker-end=\"url(#{uid}-a{gi})\"/>",
            x1 + dx,
            y1 + dy,
            x2 + dx,
            y2 + dy
        );
        let _ = write!(
            marks,
            "<defs><marker id=\"{uid}-a{gi}\" viewBox=\"0 0 10 10\" refX=\"8\" refY=\"5\" markerWidth=\"5\" markerHeight=\"5\" orient=\"auto\"><path d=\"M0,0 L10,5 L0,10 z\" fill=\"{c}\"/></marker></defs>"
        );
    }
}

/// A barrier counterexample configuration on the plan's workspace: every
/// robot (group colours) with its input as an arrow, each obstacle as a
/// black square with its `D_s` disc, and for the robots a Farkas certificate is about,
/// the `D_s` disc and a line to each object whose row takes part (the
/// closest point of a wall or region edge, the disc, the obstacle, the
/// neighbour), in the plan's coordinates. `safety` is `D_s`.
pub(super) fn svg_configuration(plan: &Plan, goals: &[Vec2], entry: &ConfigurationEntry, safety: f64) -> String {
    let v = View::new(plan, 600.0, 20.0);
    let mut s = open_figure(&v, "cex", &format!("counterexample configuration of {}", plan.name));
    s.push_str("<defs><marker id=\"cex-arrow\" viewBox=\"0 0 10 10\" refX=\"8\" refY=\"5\" markerWidth=\"5\" markerHeight=\"5\" orient=\"auto\"><path d=\"M0,0 L10,5 L0,10 z\" fill=\"#222\"/></marker></defs>");
    svg_base(&mut s, plan, &v, true, true, goals);
    let (links, certified) = certificate_links(entry);
    for (p, q, row) in &links {
        let ((x1, y1), (x2, y2)) = (v.xy(*p), v.xy(*q));
        let _ = write!(
            s,
            "<line class=\"row\" x1=\"{x1:.1}\" y1=\"{y1:.1}\" x2=\"{x2:.1}\" y2=\"{y2:.1}\" stroke=\"#c62828\" stroke-width=\"1.5\" stroke-dasharray=\"4 3\"><title>row {}</title></line><circle cx=\"{x2:.1}\" cy=\"{y2:.1}\" r=\"2.5\" fill=\"#c62828\"/>",
            esc(row)
        );
    }
    let r_ds = safety * v.scale;
    for o in &entry.configuration.obstacles {
        let (x, y) = v.xy(xy(&o.position));
        let _ = write!(
            s,
            "<circle class=\"obstacle\" cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"{:.1}\" fill=\"#000\" fill-opacity=\"0.12\" stroke=\"#000\"/><rect x=\"{:.1}\" y=\"{:.1}\" width=\"8\" height=\"8\" fill=\"#000\"><title>obstacle {}</title></rect>",
            r_ds.max(4.0),
            x - 4.0,
            y - 4.0,
            esc(&o.name)
        );
    }
    configuration_robots(&mut s, &v, entry, &certified, r_ds);
    s.push_str("</svg>");
    s
}

/// A recorded point as a vector.
fn xy(p: &crate::cert::evidence::Xy) -> Vec2 {
    Vec2::new(p[0], p[1])
}

/// The objects each certified robot's rows refer to, as (robot, object, row)
/// lines: q = p + a for a row -dp^T u <= b with dp = p - q, or the
/// neighbour a joint row names; and the certified robots.
fn certificate_links(entry: &ConfigurationEntry) -> (Vec<(Vec2, Vec2, String)>, BTreeSet<&str>) {
    let position = |name: &str| entry.configuration.robots.iter().find(|r| r.name == name).map(|r| xy(&r.position));
    let mut links: Vec<(Vec2, Vec2, String)> = Vec::new();
    let mut certified: BTreeSet<&str> = BTreeSet::new();
    for f in &entry.farkas {
        if let Some(p) = position(&f.robot) {
            certified.insert(&f.robot);
            for t in f.terms.iter().filter(|t| !matches!(t.row, RowSource::SpeedBox(_))) {
                links.push((p, p + xy(&t.a), t.row.to_string()));
            }
        }
    }
    if let Some(j) = &entry.joint_farkas {
        for t in &j.terms {
            let Some(p) = position(&t.robot) else { continue };
            certified.insert(&t.robot);
            match t.other.as_deref().and_then(position) {
                Some(q) => links.push((p, q, t.row.to_string())),
                None => links.push((p, p + xy(&t.a), t.row.to_string())),
            }
        }
    }
    (links, certified)
}

/// The configuration's robots in their group's colour (groups in the order
/// they first appear), the `certified` ones ringed at `r_ds` pixels, each
/// input as the arrow of one second's displacement.
fn configuration_robots(s: &mut String, v: &View, entry: &ConfigurationEntry, certified: &BTreeSet<&str>, r_ds: f64) {
    let mut groups: Vec<&str> = Vec::new();
    for r in &entry.configuration.robots {
        if !groups.contains(&r.group.as_str()) {
            groups.push(&r.group);
        }
    }
    for (k, r) in entry.configuration.robots.iter().enumerate() {
        let gi = groups.iter().position(|g| *g == r.group).unwrap_or(0);
        let c = GROUP_COLORS[gi % GROUP_COLORS.len()];
        let p = xy(&r.position);
        let (x, y) = v.xy(p);
        if certified.contains(r.name.as_str()) {
            let _ = write!(
                s,
                "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"{:.1}\" fill=\"none\" stroke=\"#c62828\" stroke-width=\"2\"/>",
                r_ds.max(5.0)
            );
        }
        if let Some(u) = entry.inputs.get(k).map(xy).filter(|u| u.norm() > 0.0) {
            // Drawn as the displacement of one second.
            let (x2, y2) = v.xy(p + u);
            let _ = write!(s, "<line x1=\"{x:.1}\" y1=\"{y:.1}\" x2=\"{x2:.1}\" y2=\"{y2:.1}\" stroke=\"#222\" stroke-width=\"1.5\" marker-end=\"url(#cex-arrow)\"/>");
        }
        let _ = write!(
            s,
            "<circle class=\"robot\" cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"4\" fill=\"{c}\" stroke=\"#222\" stroke-width=\"0.8\"><title>{} ({}) at ({}, {})</title></circle>",
            esc(&r.name),
            esc(&r.group),
            r.position[0],
            r.position[1]
        );
    }
}

/// One run's paths, as `simulation::trace` hands them to the drawing.
pub struct TracePicture {
    pub title: String,
    pub group_names: Vec<String>,
    /// Per robot: its name, its group's index and its path.
    pub robots: Vec<(String, usize, Vec<Vec2>)>,
    /// Per obstacle: its name and its path.
    pub obstacles: Vec<(String, Vec<Vec2>)>,
    /// Where the closest approach happened, and what it was.
    pub closest: Option<(Vec2, String)>,
    pub safety_distance: f64,
    /// Unicycles: per robot, headings along its path (point, heading in
    /// rad), drawn as ticks; empty for single integrators.
    pub headings: Vec<Vec<(Vec2, f64)>>,
}

/// The workspace with every robot's path in its group's colour (a dot where
/// it started, a ring where it ended), the obstacles' paths dashed, the
/// closest approach ringed in red with its text, and a legend of the groups.
pub fn svg_trajectories(plan: &Plan, goals: &[Vec2], pic: &TracePicture) -> String {
    let v = View::new(plan, 700.0, 20.0);
    let legend = 18.0 * (pic.group_names.len() + 2) as f64;
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"trajectories\" width=\"{:.0}\" height=\"{:.0}\" viewBox=\"0 0 {:.0} {:.0}\" role=\"img\"><title>{}</title>",
        v.width,
        v.height + legend,
        v.width,
        v.height + legend,
        esc(&pic.title)
    );
    svg_base(&mut s, plan, &v, true, true, goals);
    for (name, path) in &pic.obstacles {
        if path.is_empty() {
            continue;
        }
        let _ = write!(
            s,
            "<polyline class=\"obstacle-path\" points=\"{}\" fill=\"none\" stroke=\"#000\" stroke-width=\"1.2\" stroke-dasharray=\"5 4\"><title>obstacle {}</title></polyline>",
            v.pts(path),
            esc(name)
        );
    }
    for (k, (name, g, path)) in pic.robots.iter().enumerate() {
        let c = GROUP_COLORS[g % GROUP_COLORS.len()];
        let group = pic.group_names.get(*g).map_or("", String::as_str);
        let _ = write!(
            s,
            "<polyline class=\"robot-path\" points=\"{}\" fill=\"none\" stroke=\"{c}\" stroke-width=\"1.2\" stroke-opacity=\"0.8\"><title>{} ({})</title></polyline>",
            v.pts(path),
            esc(name),
            esc(group)
        );
        for &(p, th) in pic.headings.get(k).into_iter().flatten() {
            let ((x1, y1), (x2, y2)) = (v.xy(p), v.xy(p + Vec2::new(th.cos(), th.sin()) * (12.0 / v.scale)));
            let _ = write!(
                s,
                "<line class=\"heading\" x1=\"{x1:.1}\" y1=\"{y1:.1}\" x2=\"{x2:.1}\" y2=\"{y2:.1}\" stroke=\"{c}\" stroke-width=\"1.5\"/>"
            );
        }
        if let (Some(a), Some(b)) = (path.first(), path.last()) {
            let ((x1, y1), (x2, y2)) = (v.xy(*a), v.xy(*b));
            let _ = write!(s, "<circle cx=\"{x1:.1}\" cy=\"{y1:.1}\" r=\"3\" fill=\"{c}\"/><circle cx=\"{x2:.1}\" cy=\"{y2:.1}\" r=\"4\" fill=\"none\" stroke=\"{c}\" stroke-width=\"1.5\"/>");
        }
    }
    if let Some((p, text)) = &pic.closest {
        let (x, y) = v.xy(*p);
        let _ = write!(
            s,
            "<circle class=\"closest\" cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"{:.1}\" fill=\"none\" stroke=\"#c62828\" stroke-width=\"2.5\"><title>{}</title></circle>",
            (pic.safety_distance * v.scale).max(8.0),
            esc(text)
        );
    }
    let mut y = v.height + 14.0;
    for (g, name) in pic.group_names.iter().enumerate() {
        let c = GROUP_COLORS[g % GROUP_COLORS.len()];
        let _ = write!(
            s,
            "<line x1=\"20\" y1=\"{:.1}\" x2=\"44\" y2=\"{:.1}\" stroke=\"{c}\" stroke-width=\"3\"/><text x=\"50\" y=\"{y:.1}\" font-size=\"12\">group {}</text>",
            y - 4.0,
            y - 4.0,
            esc(name)
        );
        y += 18.0;
    }
    if let Some((_, text)) = &pic.closest {
        let _ = write!(s, "<text class=\"closest-label\" x=\"20\" y=\"{y:.1}\" font-size=\"12\" fill=\"#c62828\">{}</text>", esc(text));
    }
    s.push_str("</svg>");
    s
}

/// One panel of a strip: a caption, robots as (group, position), obstacles,
/// and marked segments (a stall's blocking rows: from the held robot to what holds it).
pub struct Snapshot {
    pub caption: String,
    pub robots: Vec<(usize, Vec2)>,
    pub obstacles: Vec<Vec2>,
    pub marks: Vec<(Vec2, Vec2)>,
}

/// Panels of the workspace side by side, three to a row, each with every
/// robot as a dot in its group's colour and every obstacle as a black square.
pub fn svg_snapshots(plan: &Plan, goals: &[Vec2], title: &str, group_names: &[String], panels: &[Snapshot]) -> String {
    let v = View::new(plan, 300.0, 12.0);
    let cols = panels.len().clamp(1, 3);
    let rows = panels.len().div_ceil(3).max(1);
    let (pw, ph) = (v.width + 10.0, v.height + 24.0);
    let legend = 18.0 * group_names.len() as f64 + 6.0;
    let (w, h) = (pw * cols as f64, ph * rows as f64 + legend);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"snapshots\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.0} {h:.0}\" role=\"img\"><title>{}</title>",
        esc(title)
    );
    for (k, p) in panels.iter().enumerate() {
        let (x0, y0) = (pw * (k % 3) as f64, ph * (k / 3) as f64);
        let _ = write!(s, "<g class=\"snapshot\" transform=\"translate({x0:.1},{y0:.1})\">");
        svg_base(&mut s, plan, &v, true, false, goals);
        for o in &p.obstacles {
            let (x, y) = v.xy(*o);
            let _ = write!(s, "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"6\" height=\"6\" fill=\"#000\"/>", x - 3.0, y - 3.0);
        }
        for (a, b) in &p.marks {
            let ((x1, y1), (x2, y2)) = (v.xy(*a), v.xy(*b));
            let _ = write!(
                s,
                "<line class=\"blocking-row\" x1=\"{x1:.1}\" y1=\"{y1:.1}\" x2=\"{x2:.1}\" y2=\"{y2:.1}\" stroke=\"#d62728\" stroke-width=\"2\"/>"
            );
        }
        for (g, r) in &p.robots {
            let (x, y) = v.xy(*r);
            let c = GROUP_COLORS[g % GROUP_COLORS.len()];
            let _ = write!(s, "<circle class=\"robot\" cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"3\" fill=\"{c}\"/>");
        }
        let _ = write!(s, "<text x=\"6\" y=\"{:.1}\" font-size=\"11\">{}</text></g>", v.height + 14.0, esc(&p.caption));
    }
    let mut y = ph * rows as f64 + 14.0;
    for (g, name) in group_names.iter().enumerate() {
        let c = GROUP_COLORS[g % GROUP_COLORS.len()];
        let _ = write!(
            s,
            "<circle cx=\"26\" cy=\"{:.1}\" r=\"4\" fill=\"{c}\"/><text x=\"36\" y=\"{y:.1}\" font-size=\"12\">group {}</text>",
            y - 4.0,
            esc(name)
        );
        y += 18.0;
    }
    s.push_str("</svg>");
    s
}
