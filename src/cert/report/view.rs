//! What the renderings show of one obligation's evidence, read by type:
//! the lasso (a deadlock path is a lasso without a cycle), the repair, the
//! solver's answer, the statistics, and the remaining measurements as
//! labelled lines in the plan's words (region, group and robot names).

use std::collections::BTreeMap;

use super::num;
use crate::cert::evidence::{
    Bound, CapacityEvidence, CapacityFit, ComparedObligation, ConsistencyEvidence, CoverageEvidence, DeployedEvidence,
    DoorwayClearEvidence, Evidence, GoalClearanceEvidence, GroupPlace, LassoRecord, Measurement, MoveRef, RegionLink, Repair,
    RoadmapEvidence, RoadmapFaultRecord, SampledEvidence, SmtAnswer, SmtEvidence,
};

/// Counts and bound of a statistical obligation.
pub(super) struct StatView {
    pub trials: u64,
    pub failures: u64,
    pub confidence: f64,
    pub upper_bound: f64,
    /// What was counted: "samples", "runs", "sampled starts".
    pub unit: &'static str,
    pub worst: Vec<f64>,
}

impl StatView {
    fn new(b: &Bound, unit: &'static str, worst: Vec<f64>) -> StatView {
        StatView { trials: b.trials, failures: b.failures, confidence: b.confidence, upper_bound: b.upper_bound, unit, worst }
    }

    /// The smallest margins as one list, none when there are none.
    pub fn margins(&self) -> Option<String> {
        (!self.worst.is_empty()).then(|| self.worst.iter().map(|x| num(*x)).collect::<Vec<_>>().join(", "))
    }
}

pub(super) struct EvidenceView<'a> {
    pub lasso: Option<LassoRecord>,
    pub replayed: Option<bool>,
    pub repair: Option<&'a Repair>,
    pub smt: Option<&'a SmtEvidence>,
    pub stat: Option<StatView>,
    /// (label, value), in the order shown.
    pub details: Vec<(String, String)>,
}

fn link_text(l: &RegionLink) -> String {
    let [a, b] = l.regions();
    match l {
        RegionLink::Passable { clearance, .. } => format!("{a} and {b} are joined by a passage with clearance {} m", num(*clearance)),
        RegionLink::Blocked { best_clearance: Some(c), shared_length, .. } => format!(
            "{a} and {b} share {} m of boundary, but its best point is only {} m from an obstacle (narrower than the safety distance needs)",
            num(*shared_length),
            num(*c)
        ),
        RegionLink::Blocked { best_clearance: None, shared_length, .. } => {
            format!("{a} and {b} share {} m of boundary, all of it covered by walls", num(*shared_length))
        }
        RegionLink::Disjoint { .. } => format!("{a} and {b} share no boundary"),
    }
}

fn move_text(m: &MoveRef) -> String {
    if m.from == m.to {
        format!("{} parked at {}", m.group, m.from)
    } else {
        format!("{} from {} to {}", m.group, m.from, m.to)
    }
}

fn place_region(p: &GroupPlace) -> String {
    match p {
        GroupPlace::At { region, .. } => format!("in {region}"),
        GroupPlace::Moving { regions, .. } => format!("moving from {} to {}", regions[0], regions[1]),
    }
}

impl<'a> EvidenceView<'a> {
    pub fn of(e: &'a Evidence) -> EvidenceView<'a> {
        let mut v = EvidenceView { lasso: None, replayed: None, repair: None, smt: None, stat: None, details: Vec::new() };
        match e {
            Evidence::None | Evidence::Formula(_) => {}
            Evidence::Adjacency(_)
            | Evidence::DeclaredAdjacency(_)
            | Evidence::GoalClearance(_)
            | Evidence::Capacity(_)
            | Evidence::Roadmap(_)
            | Evidence::Coverage(_)
            | Evidence::DoorwayClear(_) => geometry(&mut v, e),
            Evidence::Lasso(l) => {
                v.lasso = Some(l.lasso.clone());
                v.replayed = Some(l.replayed);
                v.repair = l.repair.as_ref();
                if let Some(g) = &l.group {
                    v.details.push(("violated by group".into(), g.clone()));
                }
            }
            Evidence::DeadlockFree(_) | Evidence::DeadlockPath(_) => sync(&mut v, e),
            Evidence::Smt(s) => {
                v.smt = Some(s);
                measurements(&mut v, &s.limits);
            }
            Evidence::Deployed(d) => deployed(&mut v, d),
            Evidence::Sampled(_) | Evidence::WorstCase(_) | Evidence::DeadlockPrecondition(_) | Evidence::RoadmapCoverage(_) => {
                barrier(&mut v, e)
            }
            Evidence::Simulation(_) => simulation(&mut v, e),
            Evidence::Consistency(c) => consistency(&mut v, c),
        }
        v
    }

    /// The solver's answer in one word.
    pub fn smt_word(&self) -> &'static str {
        match self.smt.map(|s| &s.answer) {
            Some(SmtAnswer::Unsat) => "unsat",
            Some(SmtAnswer::Sat { .. }) => "sat",
            Some(SmtAnswer::Unknown) | None => "unknown",
        }
    }

    /// The solver's model, for a `sat` answer.
    pub fn smt_model(&self) -> Option<&'a BTreeMap<String, String>> {
        match self.smt.map(|s| &s.answer) {
            Some(SmtAnswer::Sat { model, .. }) if !model.is_empty() => Some(model),
            _ => None,
        }
    }
}

/// The proofs and the runs a consistency obligation set side by side.
fn consistency(v: &mut EvidenceView<'_>, c: &ConsistencyEvidence) {
    let line = |o: &ComparedObligation| match (o.failures, o.trials) {
        (Some(f), Some(n)) => format!("{} ({f} failing of {n})", o.verdict.as_str()),
        _ => o.verdict.as_str().to_string(),
    };
    for o in c.proofs.iter().chain(&c.runs).chain(&c.sampled) {
        v.details.push((o.id.to_string(), line(o)));
    }
    v.details.push((
        "rule".into(),
        if c.proofs_stand {
            "both proofs stand, so no run may fail the closed-loop checks".into()
        } else {
            "the proofs do not both stand, so the runs contradict nothing".into()
        },
    ));
    for t in &c.contradictions {
        v.details.push(("CONTRADICTION (an internal error of swarmcheck)".into(), t.clone()));
    }
}

/// Closed-form limits and tolerances, each with the plan's value.
fn measurements(v: &mut EvidenceView<'_>, list: &[Measurement]) {
    for l in list {
        let plan = match (l.plan_value, l.margin) {
            (Some(p), Some(m)) if m >= 0.0 => format!("; the plan's {p} meets it by {}", num(m)),
            (Some(p), Some(m)) => format!("; the plan's {p} misses it by {}", num(-m)),
            _ => String::new(),
        };
        v.details.push((format!("limit {}", l.name), format!("{} {}{plan} ({})", num(l.value), l.unit, l.formula)));
    }
}

/// A claim about the robots as deployed.
fn deployed(v: &mut EvidenceView<'_>, d: &DeployedEvidence) {
    v.details.push(("robot model".into(), d.model.clone()));
    for c in &d.cases {
        let answer = match (c.answer.as_str(), c.dip, &c.reason) {
            ("holds", Some(dip), _) => format!("holds: the true distance stays >= {} m", num(c.distance - dip)),
            (_, _, Some(r)) => format!("{}: {r}", c.answer),
            (a, _, _) => a.to_string(),
        };
        v.details.push((
            format!("case {}", c.case),
            format!(
                "{answer} (floor {} m, estimate error <= {} m, deviation {} m per period, closing speed <= {} m/s{})",
                num(c.floor),
                num(c.error),
                num(c.deviation),
                num(c.closing),
                if c.braking > 0.0 { format!(", braking {} m", num(c.braking)) } else { String::new() }
            ),
        ));
    }
    measurements(v, &d.measurements);
    if let Some(p) = &d.period {
        let heading = p.heading.map_or_else(String::new, |h| format!(", heading {} rad", num(h)));
        v.details.push((
            "counterexample".into(),
            format!(
                "{}: true offset ({}, {}) m, estimate error ({}, {}) m (bound {} m), input ({}, {}) m/s, object velocity ({}, {}) m/s{heading}: \
                 the true distance falls to {} m, below the floor {} m",
                p.case,
                num(p.offset[0]),
                num(p.offset[1]),
                num(p.estimate_error[0]),
                num(p.estimate_error[1]),
                num(p.error_bound),
                num(p.input[0]),
                num(p.input[1]),
                num(p.partner_velocity[0]),
                num(p.partner_velocity[1]),
                num(p.min_distance),
                num(p.floor)
            ),
        ));
    }
    if let Some(a) = &d.actuator {
        v.details.push((
            "counterexample".into(),
            format!(
                "heading {} rad, input ({}, {}) m/s: v = {} m/s, omega = {} rad/s, {} times what the limits allow",
                num(a.heading),
                num(a.input[0]),
                num(a.input[1]),
                num(a.v),
                num(a.omega),
                num(a.ratio)
            ),
        ));
    }
}

/// The measurements of the geometry kinds.
fn geometry<'a>(v: &mut EvidenceView<'a>, e: &'a Evidence) {
    let mut d = |k: &str, val: String| v.details.push((k.to_string(), val));
    match e {
        Evidence::Adjacency(a) => {
            d("steps of the controller", a.steps.to_string());
            for s in &a.non_adjacent_steps {
                d(&format!("step {} -> {} ({} to {})", s.states[0], s.states[1], s.from, s.to), link_text(&s.link));
            }
        }
        Evidence::DeclaredAdjacency(a) => {
            d("declared edges", a.declared.to_string());
            for l in &a.unsupported {
                d("unsupported", link_text(l));
            }
            let derived: Vec<String> = a.derived.iter().map(|[x, y]| format!("{x}-{y}")).collect();
            d("adjacent in the geometry", derived.join(", "));
        }
        Evidence::GoalClearance(g) => goal_clearance(&mut d, g),
        Evidence::DoorwayClear(dc) => doorway_clear(&mut d, dc),
        Evidence::Coverage(c) => coverage(&mut d, c),
        Evidence::Capacity(c) => capacity(&mut d, c),
        Evidence::Roadmap(r) => roadmap(&mut d, r),
        _ => {}
    }
}

/// A goal's and its stations' distances to walls and edges, and the closest stations.
fn goal_clearance(d: &mut impl FnMut(&str, String), g: &GoalClearanceEvidence) {
    d("goal", format!("({}, {}){}", num(g.goal[0]), num(g.goal[1]), if g.declared { "" } else { " (default)" }));
    d("distance to walls, boundary and discs", format!("{} m", num(g.wall_distance)));
    d("distance to the region's edges", format!("{} m", num(g.edge_distance)));
    d("required", format!("{} m", num(g.required)));
    for (k, st) in g.stations.iter().enumerate() {
        d(
            &format!("station {k}"),
            format!(
                "({}, {}): {} m to walls, boundary and discs, {} m to the region's edges",
                num(st.point[0]),
                num(st.point[1]),
                num(st.wall_distance),
                num(st.edge_distance)
            ),
        );
    }
    if let Some(p) = &g.closest_stations {
        d("closest stations", format!("{} and {}, {} m apart", p.first, p.second, num(p.distance)));
    }
}

/// The standing points near a crossed doorway, and the groups waiting in the way.
fn doorway_clear(d: &mut impl FnMut(&str, String), dc: &DoorwayClearEvidence) {
    d("required", format!("{} m from a crossed doorway (D_s plus the stopping distance)", num(dc.required)));
    for n in &dc.near {
        let what = n.station.map_or_else(|| "the goal".to_string(), |k| format!("station {k}"));
        d(
            &format!("{what} ({}, {})", num(n.point[0]), num(n.point[1])),
            format!(
                "{} m from the doorway to {} ({}, {}) - ({}, {}) that {} cross, where {} stand",
                num(n.distance),
                n.to,
                num(n.doorway[0][0]),
                num(n.doorway[0][1]),
                num(n.doorway[1][0]),
                num(n.doorway[1][1]),
                n.crossing.join(", "),
                n.standing.join(", ")
            ),
        );
    }
    for w in &dc.waiting {
        d(&format!("{} waits here", w.group), format!("at a barrier, in the way of {}, which pass through", w.passing.join(", ")));
    }
}

/// The floor in no region, and how much of each region's edges faces it.
fn coverage(d: &mut impl FnMut(&str, String), c: &CoverageEvidence) {
    d(
        "floor in no region",
        format!("{} m^2 of the workspace's {} m^2 (regions: {} m^2)", num(c.uncovered_area), num(c.workspace_area), num(c.region_area)),
    );
    let mut by_region: BTreeMap<&str, f64> = BTreeMap::new();
    for st in &c.stretches {
        let len = ((st.to[0] - st.from[0]).powi(2) + (st.to[1] - st.from[1]).powi(2)).sqrt();
        *by_region.entry(st.region.as_str()).or_default() += len;
    }
    for (r, len) in by_region {
        d(&format!("{r} faces it"), format!("{} m of its edges (virtual walls: robots keep D_s from them)", num(len)));
    }
}

/// The robots a region holds at once, whether they fit, and proposed stations.
fn capacity(d: &mut impl FnMut(&str, String), c: &CapacityEvidence) {
    d(
        "robots at once",
        format!("{} ({}{})", c.demand, c.groups.join(", "), if c.reachable { ", in a reachable state" } else { ", static bound" }),
    );
    match &c.fit {
        CapacityFit::Placement { placement } => d("placement found", format!("{} positions", placement.len())),
        CapacityFit::TooSmall { packing_bound: 0, settled_demand } => d(
            "no clear part",
            format!("no point of the region is D_s from its edges, walls and discs, where {settled_demand} robots AT it must stand"),
        ),
        CapacityFit::TooSmall { packing_bound, settled_demand } => d(
            "disk-packing bound",
            format!(
                "at most {packing_bound} robots fit with D_s from the region's edges, walls and discs; {settled_demand} are AT it at once"
            ),
        ),
        CapacityFit::Unknown { placed, packing_bound } => {
            d("undecided", format!("the lattice placed {placed}, the packing bound allows {packing_bound}"))
        }
    }
    if !c.proposed_stations.is_empty() {
        let list: Vec<String> = c.proposed_stations.iter().map(|p| format!("[{}, {}]", num(p[0]), num(p[1]))).collect();
        d(
            "proposed stations",
            format!(
                "\"stations\": [{}] (paste into the region, docs/plan-format.md, \"Stations\": each robot then stands at its own)",
                list.join(", ")
            ),
        );
    }
}

/// The roadmap's size and its faults.
fn roadmap(d: &mut impl FnMut(&str, String), r: &RoadmapEvidence) {
    d("roadmap", format!("{} nodes, {} edges", r.nodes, r.edges));
    for f in &r.faults {
        let text = match f {
            RoadmapFaultRecord::NodeTooClose { node, clearance } => {
                format!("node {node} is {} m from an obstacle", num(*clearance))
            }
            RoadmapFaultRecord::EdgeTooClose { from, to, clearance } => {
                format!("edge {from}-{to} passes {} m from an obstacle", num(*clearance))
            }
            RoadmapFaultRecord::Disconnected { nodes } => format!("nodes {} are not connected to the rest", nodes.join(", ")),
            RoadmapFaultRecord::GoalSeesNoNode { region } => format!("the goal of {region} sees no node inside {region}"),
        };
        d("fault", text);
    }
}

/// Starved groups, or the deadlock path as a lasso without a cycle.
fn sync<'a>(v: &mut EvidenceView<'a>, e: &'a Evidence) {
    let mut d = |k: &str, val: String| v.details.push((k.to_string(), val));
    match e {
        Evidence::DeadlockFree(f) => match &f.starved_groups {
            None => d("starved groups", "not analysed (symmetry reduction, or a limit stopped the analysis)".into()),
            Some(s) if s.is_empty() => d("starved groups", "none".into()),
            Some(s) => {
                for g in s {
                    let at: Vec<String> = g.waits_forever_in.iter().map(|(n, p)| format!("{n} {}", place_region(p))).collect();
                    d(&format!("{} can wait forever", g.group), at.join("; "));
                }
            }
        },
        Evidence::DeadlockPath(p) => {
            v.lasso = Some(LassoRecord { prefix: p.path.clone(), cycle: Vec::new(), cycle_closes_with: None });
            v.replayed = None;
        }
        _ => {}
    }
}

/// Counts, bounds and the worst-case search of the barrier campaigns.
fn barrier<'a>(v: &mut EvidenceView<'a>, e: &'a Evidence) {
    let mut d = |k: &str, val: String| v.details.push((k.to_string(), val));
    match e {
        Evidence::Sampled(s) => {
            v.stat = Some(StatView::new(&s.bound, "samples", s.worst_margins.iter().map(|w| w.margin).collect()));
            sampled(&mut d, s);
        }
        Evidence::WorstCase(w) => {
            d("margin", num(w.margin));
            d("found by", format!("{} ({} structured cases, {} evaluations)", w.origin, w.structured_cases, w.evaluations));
            d("counterexample", w.counterexample.clone());
        }
        Evidence::DeadlockPrecondition(p) => {
            v.stat = Some(StatView::new(&p.bound, "samples", Vec::new()));
            d("samples with a robot stopped by the barrier", p.stopped.to_string());
            d("of them behind a wall with no roadmap route", p.stopped_behind_wall_unmitigated.to_string());
            d(
                "structured wall-before-goal cases",
                format!("{} stopped, {} with no roadmap route", p.structured_wall_before_goal_stopped, p.structured_unmitigated),
            );
            d("roadmap", if p.roadmap { "given".into() } else { "none".into() });
            if let Some(f) = &p.first_failures {
                d("first failures", format!("{} listed, {} confirmed by the re-check, in {}", f.listed, f.confirmed, f.file));
            }
        }
        Evidence::RoadmapCoverage(r) => {
            v.stat = Some(StatView::new(&r.bound, "sampled starts", Vec::new()));
            d("roadmap", format!("{} nodes, {} edges", r.nodes, r.edges));
            for f in &r.clearance_faults {
                d("too close to an obstacle", format!("{} ({} m)", f.what, num(f.clearance)));
            }
            for m in &r.moves_whose_goal_sees_no_node {
                d("goal sees no usable node", move_text(m));
            }
            if let Some(f) = &r.first_failures {
                d("first uncovered starts", format!("{} listed, {} confirmed by the re-check, in {}", f.listed, f.confirmed, f.file));
            }
        }
        _ => {}
    }
}

/// A sampled campaign's counts, strata, fallback runs, worst-case search and first failures.
fn sampled(d: &mut impl FnMut(&str, String), s: &SampledEvidence) {
    d(
        "configurations sampled",
        format!("{} of {} requested ({} could not be placed)", s.samples, s.samples_requested, s.placement_failures),
    );
    d("moves", format!("{} ({} unreachable)", s.moves, s.unreachable_moves));
    if s.undecided > 0 {
        d("undecided samples (counted as failures)", s.undecided.to_string());
    }
    for st in &s.strata {
        d(
            &format!("stratum {} ({} %)", st.stratum, (st.share * 100.0).round()),
            match &st.not_placed {
                Some(why) => format!("{} samples, none placed: {why}", st.samples),
                None => format!(
                    "{} samples ({} not placed), {} failures, {} undecided; failure probability <= {} at confidence {}",
                    st.samples,
                    st.placement_failures,
                    st.failures,
                    st.undecided,
                    num(st.bound.upper_bound),
                    st.bound.confidence
                ),
            },
        );
    }
    if let Some(n) = s.fallback_ran {
        d("samples on which the fallback ran", format!("{n} (the property holds on the others)"));
    }
    let w = &s.worst_case;
    d(
        "worst-case search",
        match w.worst_margin {
            Some(m) => format!(
                "{} structured cases, {} evaluations, smallest margin {} ({}){}",
                w.structured_cases,
                w.evaluations,
                num(m),
                w.worst_origin.as_deref().unwrap_or("-"),
                if w.violation_found { ": a violation" } else { "" }
            ),
            None => format!("{} structured cases, {} evaluations, nothing found", w.structured_cases, w.evaluations),
        },
    );
    if let Some(f) = &s.first_failures {
        d("first failures", format!("{} listed, {} confirmed by the re-check, in {}", f.listed, f.confirmed, f.file));
    }
}

/// The closed-loop runs.
fn simulation<'a>(v: &mut EvidenceView<'a>, e: &'a Evidence) {
    let mut d = |k: &str, val: String| v.details.push((k.to_string(), val));
    match e {
        Evidence::Simulation(s) => {
            v.stat = Some(StatView::new(&s.bound, "runs", Vec::new()));
            if s.unplaced_runs > 0 {
                d("runs that could not place their robots", s.unplaced_runs.to_string());
            }
            d(
                "simulated",
                format!(
                    "{} steps of {} s, {} QP solves, {} transitions completed",
                    s.steps_simulated,
                    num(s.dt),
                    s.qp_solves,
                    s.transitions_completed
                ),
            );
            let h: Vec<String> = s.horizon_transitions.iter().map(|(g, n)| format!("{g} {n}")).collect();
            d("transitions per run (horizon)", h.join(", "));
            if let Some(m) = s.min_distance {
                d("closest approach between robots or obstacles", format!("{} m", num(m)));
            }
            if let Some(m) = s.min_wall_distance {
                d("closest approach to walls", format!("{} m", num(m)));
            }
            if let Some(c) = &s.counterexample {
                d(
                    "first failing run",
                    format!(
                        "run {}, step {}: {} ({}; {})",
                        c.run,
                        c.step,
                        c.detail,
                        c.file,
                        if c.replayed { "replayed from its seed" } else { "NOT reproduced by its replay" }
                    ),
                );
            }
            for t in &s.formulas {
                let mut text = match &t.not_judged {
                    Some(why) => format!("not judged: {why}"),
                    None => format!(
                        "violated in {} runs, satisfied in {}, witnessed on a cycle in {}, open in {}",
                        t.violated, t.satisfied, t.witnessed, t.open
                    ),
                };
                if let Some(m) = &t.first_violation {
                    text.push_str(&format!(" (first: run {} at t = {} s)", m.run, num(m.time)));
                }
                d(&format!("{} `{}`", t.name, t.formula), text);
            }
            for b in &s.barriers {
                d(
                    &format!("barrier {} ({})", b.label, b.participants.join(", ")),
                    format!(
                        "{} rounds completed, {} runs without one, longest wait {} s",
                        b.rounds,
                        b.runs_without_round,
                        num(b.longest_wait)
                    ),
                );
            }
        }
        _ => {}
    }
}
