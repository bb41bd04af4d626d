//! The `geometry/...` obligations, in certificate order: adjacency of every
//! group's steps, declared adjacency, goal clearance, capacity, roadmap; and
//! the finding `geometry/coverage` (in the certificate's findings).

use crate::cert::evidence::{
    AdjacencyEvidence, CapacityEvidence, CapacityFit, CoverageEvidence, DeclaredAdjacencyEvidence, DoorwayClearEvidence, Evidence,
    GoalClearanceEvidence, NearDoorwayRecord, NonAdjacentStep, RegionLink, RoadmapEvidence, RoadmapFaultRecord as FaultView, StationPair,
    StationRecord, UncoveredStretch, WaitingRecord, Xy,
};
use crate::cert::model::{point, round, Method, Obligation, ObligationId, Status, StopKind, StopReason};
use crate::ids::GeometryClaim;
use crate::limits::Budget;
use crate::plan::Plan;
use crate::workspace::adjacency::{derive, Link};
use crate::workspace::capacity::{capacities, Fit};
use crate::workspace::clearance::goal_clearances;
use crate::workspace::roadmap::{check_roadmap, RoadmapFault};
use crate::workspace::{goals, Obstacles};

fn ob(id: GeometryClaim, claim: String, status: Status, method: Method, evidence: Evidence) -> Obligation {
    Obligation::new(ObligationId::Geometry(id), claim, status, method, evidence)
}

fn holds_if(ok: bool) -> Status {
    if ok {
        Status::Holds
    } else {
        Status::Refuted
    }
}

fn link_view(plan: &Plan, (i, j): (usize, usize), link: &Link) -> RegionLink {
    let regions = [plan.workspace.regions[i].name.clone(), plan.workspace.regions[j].name.clone()];
    match link {
        Link::Passable { opening, point: p, clearance } => RegionLink::Passable {
            regions,
            opening: [point(opening.a), point(opening.b)],
            passage_point: point(*p),
            clearance: round(*clearance),
        },
        Link::Blocked { best_clearance, shared_length } => {
            RegionLink::Blocked { regions, best_clearance: best_clearance.map(round), shared_length: round(*shared_length) }
        }
        Link::Disjoint => RegionLink::Disjoint { regions },
    }
}

/// The links between every pair of regions, looked up by either order.
struct Links(Vec<((usize, usize), Link)>);

impl Links {
    fn between(&self, a: usize, b: usize) -> Option<&Link> {
        let key = (a.min(b), a.max(b));
        self.0.iter().find(|(k, _)| *k == key).map(|(_, l)| l)
    }
}

/// The JSON path of a region in the plan file (for SARIF).
fn region_path(name: &str) -> String {
    crate::plan::jsonpos::join_key("workspace.regions", name)
}

fn adjacency_method(plan: &Plan) -> Method {
    let ds = plan.robots.safety_distance;
    let mut m = Method::new("shared-boundary stretches minus walls, clearance scan of each opening");
    m.assumptions.push(format!("a passage needs a point at least safety_distance = {ds} m from every static obstacle"));
    m
}

/// The geometry family: its obligations and its findings (coverage, doorways).
pub fn run(cx: &super::family::Context<'_>) -> super::family::Output {
    let mut out = super::family::Output { obligations: obligations(cx.plan, cx.shared, cx.budget), ..Default::default() };
    out.findings.extend(coverage_finding(cx.plan));
    out.findings.extend(doorway_findings(cx.plan));
    out
}

/// The obligations, in certificate order, with the teams' reachable
/// occupancies from `shared` (computed there once per team for every
/// family that reads them; `budget` bounds that search).
fn obligations(plan: &Plan, shared: &super::Explorations, budget: &Budget) -> Vec<Obligation> {
    let obstacles = Obstacles::of(plan);
    let links = Links(derive(plan, &obstacles));
    let mut out = adjacency(plan, &links);
    out.extend(declared_adjacency(plan, &links));
    let goals = goals(plan);
    out.extend(goal_clearance(plan, &obstacles, &goals));
    out.extend(capacity(plan, &obstacles, shared, budget));
    out.extend(roadmap(plan, &obstacles, &goals));
    out
}

/// The finding `geometry/coverage`, only when the regions leave floor
/// uncovered: refuted (a finding: it does not change the verdict) with the
/// uncovered area and the stretches where used regions touch it.
fn coverage_finding(plan: &Plan) -> Option<Obligation> {
    let c = crate::workspace::coverage::coverage(plan);
    if c.covered() {
        return None;
    }
    let names = &plan.workspace.regions;
    let evidence = CoverageEvidence {
        workspace_area: round(c.workspace_area),
        region_area: round(c.region_area),
        uncovered_area: round(c.uncovered_area),
        stretches: c
            .stretches
            .iter()
            .map(|s| UncoveredStretch { region: names[s.region].name.clone(), from: point(s.segment.a), to: point(s.segment.b) })
            .collect(),
    };
    let mut method = Method::new("polygon areas (boundary minus regions); region edges minus walls and the other regions' edges");
    method.assumptions.push(
        "space in no region is never used: the controller keeps every robot in its frame's regions, so the edges facing it are virtual walls (D_s from them, like a wall)".into(),
    );
    ob(
        GeometryClaim::Coverage,
        "the regions cover the workspace (no floor belongs to no region)".into(),
        Status::Refuted,
        method,
        Evidence::Coverage(evidence),
    )
    .with_plan_path("workspace.regions")
    .into()
}

/// `geometry/doorway-clear/<region>` (findings): standing points near crossed
/// doorways and barrier states in passages (`workspace::doorways`).
fn doorway_findings(plan: &Plan) -> Vec<Obligation> {
    let obstacles = Obstacles::of(plan);
    let targets = crate::workspace::targets(plan, &goals(plan));
    let regions = &plan.workspace.regions;
    crate::workspace::doorways::doorway_clear(plan, &obstacles, &targets)
        .into_iter()
        .map(|d| {
            let name = &regions[d.region].name;
            let evidence = DoorwayClearEvidence {
                required: round(d.required),
                near: d
                    .near
                    .iter()
                    .map(|n| NearDoorwayRecord {
                        point: point(n.point),
                        station: n.station.map(|k| k as u64),
                        doorway: [point(n.doorway.a), point(n.doorway.b)],
                        to: regions[n.to].name.clone(),
                        distance: round(n.distance),
                        standing: n.standing.clone(),
                        crossing: n.crossing.clone(),
                    })
                    .collect(),
                waiting: d.waiting.iter().map(|w| WaitingRecord { group: w.group.clone(), passing: w.passing.clone() }).collect(),
            };
            let mut method = Method::new("distance from each station (or the goal) to each doorway a group crosses; barrier states against the groups that pass through the region");
            method.assumptions.push(format!(
                "required: D_s plus the fastest team's stopping distance (alpha dt, plus alpha^2 / (2 a) with an acceleration limit a) = {} m",
                round(d.required)
            ));
            method.assumptions.push("a finding: robots may slide around each other and a waiting group may leave first; `progress` shows what the closed loop does".into());
            ob(
                GeometryClaim::DoorwayClear { region: name.clone() },
                format!("robots standing in {name} leave the way clear for the groups that cross it"),
                Status::Refuted,
                method,
                Evidence::DoorwayClear(evidence),
            )
            .with_plan_path(region_path(name))
        })
        .collect()
}

/// `geometry/adjacency/<team>/<group>`: every step between two regions has a passage.
fn adjacency(plan: &Plan, links: &Links) -> Vec<Obligation> {
    let regions = &plan.workspace.regions;
    let mut out = Vec::new();
    for team in &plan.teams {
        for g in &team.groups {
            let mut bad = Vec::new();
            let mut steps = 0;
            for (q, succ) in g.lts.succ.iter().enumerate() {
                for &q2 in succ {
                    let (r1, r2) = (g.lts.states[q].region, g.lts.states[q2].region);
                    steps += 1;
                    if r1 == r2 {
                        continue;
                    }
                    match links.between(r1, r2) {
                        Some(l @ Link::Passable { .. }) => {
                            let _ = l;
                        }
                        Some(l) => bad.push(NonAdjacentStep {
                            from: regions[r1].name.clone(),
                            to: regions[r2].name.clone(),
                            states: [g.lts.states[q].name.clone(), g.lts.states[q2].name.clone()],
                            link: link_view(plan, (r1.min(r2), r1.max(r2)), l),
                        }),
                        None => {}
                    }
                }
            }
            out.push(
                ob(
                    GeometryClaim::Adjacency { team: team.name.clone(), group: g.name.clone() },
                    format!("every step of group {}'s controller joins adjacent regions", g.name),
                    holds_if(bad.is_empty()),
                    adjacency_method(plan),
                    Evidence::Adjacency(AdjacencyEvidence { steps, non_adjacent_steps: bad }),
                )
                .with_plan_path(g.json_path.clone()),
            );
        }
    }
    out
}

/// `geometry/declared-adjacency`, when the plan declares its adjacency.
fn declared_adjacency(plan: &Plan, links: &Links) -> Option<Obligation> {
    let regions = &plan.workspace.regions;
    let decl = plan.workspace.adjacency.as_ref()?;
    let mut unsupported = Vec::new();
    for &(a, b) in decl {
        if let Some(l) = links.between(a, b) {
            if !matches!(l, Link::Passable { .. }) {
                unsupported.push(link_view(plan, (a, b), l));
            }
        }
    }
    let derived: Vec<[String; 2]> = links
        .0
        .iter()
        .filter(|(_, l)| matches!(l, Link::Passable { .. }))
        .map(|((i, j), _)| [regions[*i].name.clone(), regions[*j].name.clone()])
        .collect();
    Some(
        ob(
            GeometryClaim::DeclaredAdjacency,
            "every declared adjacency edge is supported by the geometry".into(),
            holds_if(unsupported.is_empty()),
            adjacency_method(plan),
            Evidence::DeclaredAdjacency(DeclaredAdjacencyEvidence { declared: decl.len() as u64, unsupported, derived }),
        )
        .with_plan_path("workspace.adjacency"),
    )
}

/// `geometry/goal-clearance/<region>`: each goal is clear of walls and of its region's edges.
fn goal_clearance(plan: &Plan, obstacles: &Obstacles, goals: &[crate::geom::Vec2]) -> Vec<Obligation> {
    let regions = &plan.workspace.regions;
    let mut out = Vec::new();
    for gc in goal_clearances(plan, obstacles, goals) {
        let name = &regions[gc.region].name;
        let with_stations = !gc.stations.is_empty();
        let mut m = Method::new(if with_stations {
            "distance from each station to static obstacles, to the region's edges and to the other stations"
        } else {
            "distance from the goal to static obstacles and to the region's edges"
        });
        if with_stations {
            m.assumptions
                .push("robots at the region drive to its stations, not to its goal: the goal's distances are stated, not judged".into());
        } else if !gc.declared {
            m.assumptions.push("goal not given: the point farthest from the region's boundary (within 1 mm)".into());
        }
        out.push(
            ob(
                GeometryClaim::GoalClearance { region: name.clone() },
                if with_stations {
                    format!(
                        "a robot at each station of {name} keeps safety_distance = {} m from walls, from the region's edges and from the robots at the other stations",
                        gc.required
                    )
                } else {
                    format!("a robot at the goal of {name} keeps safety_distance = {} m from walls and from the region's edges", gc.required)
                },
                holds_if(gc.holds()),
                m,
                Evidence::GoalClearance(GoalClearanceEvidence {
                    goal: point(gc.goal),
                    declared: gc.declared,
                    wall_distance: round(gc.wall_distance),
                    edge_distance: round(gc.edge_distance),
                    required: gc.required,
                    stations: gc
                        .stations
                        .iter()
                        .map(|st| StationRecord {
                            point: point(st.point),
                            wall_distance: round(st.wall_distance),
                            edge_distance: round(st.edge_distance),
                        })
                        .collect(),
                    closest_stations: gc.closest_stations.map(|(i, j, d)| StationPair { first: i as u64, second: j as u64, distance: round(d) }),
                }),
            )
            .with_plan_path(region_path(name)),
        );
    }
    out
}

/// `geometry/capacity/<team>/<region>`: the robots that may be in a region at once fit in it.
fn capacity(plan: &Plan, obstacles: &Obstacles, shared: &super::Explorations, budget: &Budget) -> Vec<Obligation> {
    let regions = &plan.workspace.regions;
    let mut out = Vec::new();
    for (ti, team) in plan.teams.iter().enumerate() {
        let occupancies = shared.occupancies(plan, ti, budget);
        let why_not = occupancies.as_ref().err().cloned().unwrap_or_default();
        for c in capacities(plan, team, obstacles, occupancies.as_ref().ok().map(|v| v.as_slice()), budget) {
            let name = &regions[c.region].name;
            let (status, fit) = match &c.fit {
                Fit::Fits { placement } => (Status::Holds, CapacityFit::Placement { placement: placement.iter().map(|p| point(*p)).collect() }),
                Fit::TooSmall { bound, settled } if c.reachable => {
                    (Status::Refuted, CapacityFit::TooSmall { packing_bound: *bound as u64, settled_demand: *settled as u64 })
                }
                Fit::TooSmall { bound, settled } => (
                    Status::Inconclusive(StopReason::new(
                        StopKind::Limit,
                        format!("the static demand {settled} exceeds the packing bound {bound}, but the reachable states were not enumerated ({why_not}), so that many robots are not shown to meet there"),
                    )),
                    CapacityFit::TooSmall { packing_bound: *bound as u64, settled_demand: *settled as u64 },
                ),
                Fit::Unknown { placed, bound } => (
                    Status::Inconclusive(StopReason::new(
                        StopKind::Limit,
                        format!("the lattice placed {placed} of {} robots and the packing bound allows {bound}", c.demand),
                    )),
                    CapacityFit::Unknown { placed: *placed as u64, packing_bound: *bound as u64 },
                ),
                Fit::Stopped { limit, placed, bound } => (
                    Status::Inconclusive(StopReason::new(
                        StopKind::Limit,
                        format!("{limit}: the lattice search stopped after placing {placed} of {} robots (the packing bound allows {bound})", c.demand),
                    )),
                    CapacityFit::Unknown { placed: *placed as u64, packing_bound: *bound as u64 },
                ),
            };
            out.push(
                ob(
                    GeometryClaim::Capacity { team: team.name.clone(), region: name.clone() },
                    format!("the {} robots that may be in {name} at once fit with pairwise safety_distance, and safety_distance from {name}'s edges, walls and discs (the clearance a robot AT {name} keeps)", c.demand),
                    status,
                    Method::new("disk-packing area bound on the region's clear part, counted on a grid of cells (refutation, robots AT the region), hexagonal lattice placement (proof)"),
                    Evidence::Capacity(CapacityEvidence {
                        demand: c.demand as u64,
                        groups: c.groups.clone(),
                        proposed_stations: proposed_stations(plan, obstacles, &c),
                        reachable: c.reachable,
                        fit,
                    }),
                )
                .with_plan_path(region_path(name)),
            );
        }
    }
    out
}

/// Stations for a region more than one robot may stand in and that has
/// none, away from its openings (`workspace::stations`), when they fit.
fn proposed_stations(plan: &Plan, obstacles: &Obstacles, c: &crate::workspace::capacity::Capacity) -> Vec<Xy> {
    let region = &plan.workspace.regions[c.region];
    if c.demand < 2 || !region.stations.is_empty() || !matches!(c.fit, Fit::Fits { .. }) {
        return Vec::new();
    }
    let doors = crate::workspace::adjacency::openings(plan, obstacles, c.region);
    let found = crate::workspace::stations::propose(&region.polygon, obstacles, plan.robots.safety_distance, c.demand, &doors);
    found.unwrap_or_default().into_iter().map(point).collect()
}

/// `geometry/roadmap`, when the plan has one.
fn roadmap(plan: &Plan, obstacles: &Obstacles, goals: &[crate::geom::Vec2]) -> Option<Obligation> {
    let rm = plan.roadmap.as_ref()?;
    let faults = check_roadmap(plan, rm, obstacles, goals);
    let views: Vec<FaultView> = faults
        .iter()
        .map(|f| match f {
            RoadmapFault::NodeTooClose { node, clearance } => FaultView::NodeTooClose { node: node.clone(), clearance: round(*clearance) },
            RoadmapFault::EdgeTooClose { from, to, clearance } => {
                FaultView::EdgeTooClose { from: from.clone(), to: to.clone(), clearance: round(*clearance) }
            }
            RoadmapFault::Disconnected { component } => FaultView::Disconnected { nodes: component.clone() },
            RoadmapFault::GoalSeesNoNode { region } => FaultView::GoalSeesNoNode { region: region.clone() },
        })
        .collect();
    Some(
        ob(
            GeometryClaim::Roadmap,
            "the roadmap keeps safety_distance from walls, is connected, and every region's goal sees a node inside its region".into(),
            holds_if(faults.is_empty()),
            Method::new("segment clearance, union-find connectivity, visibility inside the region"),
            Evidence::Roadmap(RoadmapEvidence { nodes: rm.nodes.len() as u64, edges: rm.edges.len() as u64, faults: views }),
        )
        .with_plan_path("roadmap"),
    )
}
