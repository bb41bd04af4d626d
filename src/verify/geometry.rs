//! The `geometry/...` obligations, in certificate order: adjacency of every
//! group's steps, declared adjacency, goal clearance, capacity, roadmap.

use serde_json::json;

use crate::cert::model::{point, round, Method, Obligation, Verdict};
use crate::plan::Plan;
use crate::workspace::adjacency::{derive, Link};
use crate::workspace::capacity::{capacities, Fit};
use crate::workspace::clearance::goal_clearances;
use crate::workspace::roadmap::{check_roadmap, RoadmapFault};
use crate::workspace::{goals, Obstacles};

fn ob(id: String, claim: String, verdict: Verdict, method: Method, evidence: serde_json::Value) -> Obligation {
    Obligation { id, family: "geometry".into(), claim, verdict, reason: None, method, evidence, files: Vec::new(), plan_path: None }
}

fn link_json(plan: &Plan, (i, j): (usize, usize), link: &Link) -> serde_json::Value {
    let names = (&plan.workspace.regions[i].name, &plan.workspace.regions[j].name);
    match link {
        Link::Passable { opening, point: p, clearance } => json!({
            "regions": [names.0, names.1], "adjacent": true,
            "opening": [point(opening.a), point(opening.b)], "passage_point": point(*p), "clearance": round(*clearance)
        }),
        Link::Blocked { best_clearance, shared_length } => json!({
            "regions": [names.0, names.1], "adjacent": false,
            "reason": match best_clearance { Some(_) => "shared boundary too narrow for safety_distance clearance", None => "shared boundary covered by walls" },
            "best_clearance": best_clearance.map(round), "shared_length": round(*shared_length)
        }),
        Link::Disjoint => json!({ "regions": [names.0, names.1], "adjacent": false, "reason": "no shared boundary" }),
    }
}

/// `max_states` bounds the reachability search that gives the capacity demands.
pub fn obligations(plan: &Plan, max_states: u64) -> Vec<Obligation> {
    let obstacles = Obstacles::of(plan);
    let links = derive(plan, &obstacles);
    let adjacent = |a: usize, b: usize| -> Option<&Link> {
        let key = (a.min(b), a.max(b));
        links.iter().find(|(k, _)| *k == key).map(|(_, l)| l)
    };
    let ds = plan.robots.safety_distance;
    let regions = &plan.workspace.regions;
    let mut out = Vec::new();
    let adj_method = || {
        let mut m = Method::new("shared-boundary stretches minus walls, clearance scan of each opening");
        m.assumptions.push(format!("a passage needs a point at least safety_distance = {ds} m from every static obstacle"));
        m
    };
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
                    match adjacent(r1, r2) {
                        Some(l @ Link::Passable { .. }) => {
                            let _ = l;
                        }
                        Some(l) => bad.push(json!({
                            "from": g.lts.states[q].name, "to": g.lts.states[q2].name,
                            "link": link_json(plan, (r1.min(r2), r1.max(r2)), l)
                        })),
                        None => {}
                    }
                }
            }
            let verdict = if bad.is_empty() { Verdict::Holds } else { Verdict::Refuted };
            let mut o = ob(
                format!("geometry/adjacency/{}/{}", team.name, g.name),
                format!("every step of group {}'s controller joins adjacent regions", g.name),
                verdict,
                adj_method(),
                json!({ "steps": steps, "non_adjacent_steps": bad }),
            );
            o.plan_path = Some(g.json_path.clone());
            out.push(o);
        }
    }
    if let Some(decl) = &plan.workspace.adjacency {
        let mut unsupported = Vec::new();
        for &(a, b) in decl {
            if let Some(l) = adjacent(a, b) {
                if !matches!(l, Link::Passable { .. }) {
                    unsupported.push(link_json(plan, (a, b), l));
                }
            }
        }
        let derived: Vec<serde_json::Value> = links
            .iter()
            .filter(|(_, l)| matches!(l, Link::Passable { .. }))
            .map(|((i, j), _)| json!([regions[*i].name, regions[*j].name]))
            .collect();
        let mut o = ob(
            "geometry/declared-adjacency".into(),
            "every declared adjacency edge is supported by the geometry".into(),
            if unsupported.is_empty() { Verdict::Holds } else { Verdict::Refuted },
            adj_method(),
            json!({ "declared": decl.len(), "unsupported": unsupported, "derived": derived }),
        );
        o.plan_path = Some("workspace.adjacency".into());
        out.push(o);
    }
    let goals = goals(plan);
    for gc in goal_clearances(plan, &obstacles, &goals) {
        let name = &regions[gc.region].name;
        let mut m = Method::new("distance from the goal to static obstacles and to the region's edges");
        if !gc.declared {
            m.assumptions.push("goal not given: the point farthest from the region's boundary (within 1 mm)".into());
        }
        out.push(ob(
            format!("geometry/goal-clearance/{name}"),
            format!("a robot at the goal of {name} keeps safety_distance = {} m from walls and from the region's edges", gc.required),
            if gc.holds() { Verdict::Holds } else { Verdict::Refuted },
            m,
            json!({ "goal": point(gc.goal), "declared": gc.declared, "wall_distance": round(gc.wall_distance), "edge_distance": round(gc.edge_distance), "required": gc.required }),
        ));
    }
    for team in &plan.teams {
        let occupancies = super::temporal::reachable_occupancies(plan, team, max_states.min(usize::MAX as u64) as usize);
        for c in capacities(plan, team, &obstacles, occupancies.as_deref()) {
            let name = &regions[c.region].name;
            let (verdict, evidence, reason) = match &c.fit {
                Fit::Fits { placement } => (
                    Verdict::Holds,
                    json!({ "demand": c.demand, "groups": c.groups, "placement": placement.iter().map(|p| point(*p)).collect::<Vec<_>>() }),
                    None,
                ),
                Fit::TooSmall { bound } if c.reachable => {
                    (Verdict::Refuted, json!({ "demand": c.demand, "groups": c.groups, "packing_bound": bound, "reachable": true }), None)
                }
                Fit::TooSmall { bound } => (
                    Verdict::Inconclusive,
                    json!({ "demand": c.demand, "groups": c.groups, "packing_bound": bound, "reachable": false }),
                    Some(format!("the static demand {} exceeds the packing bound {bound}, but the reachable states were too many to show that many robots meet there", c.demand)),
                ),
                Fit::Unknown { placed, bound } => (
                    Verdict::Inconclusive,
                    json!({ "demand": c.demand, "groups": c.groups, "placed": placed, "packing_bound": bound }),
                    Some(format!("the lattice placed {placed} of {} robots and the packing bound allows {bound}", c.demand)),
                ),
            };
            let mut o = ob(
                format!("geometry/capacity/{}/{name}", team.name),
                format!("the {} robots that may be in {name} at once fit with pairwise safety_distance and clear of walls", c.demand),
                verdict,
                Method::new("disk-packing area bound (refutation), hexagonal lattice placement (proof)"),
                evidence,
            );
            o.reason = reason;
            out.push(o);
        }
    }
    if let Some(rm) = &plan.roadmap {
        let faults = check_roadmap(plan, rm, &obstacles, &goals);
        let ev: Vec<serde_json::Value> = faults
            .iter()
            .map(|f| match f {
                RoadmapFault::NodeTooClose { node, clearance } => json!({ "node_too_close": node, "clearance": round(*clearance) }),
                RoadmapFault::EdgeTooClose { from, to, clearance } => {
                    json!({ "edge_too_close": [from, to], "clearance": round(*clearance) })
                }
                RoadmapFault::Disconnected { component } => json!({ "disconnected_nodes": component }),
                RoadmapFault::GoalSeesNoNode { region } => json!({ "goal_sees_no_node": region }),
            })
            .collect();
        let mut o = ob(
            "geometry/roadmap".into(),
            "the roadmap keeps safety_distance from walls, is connected, and every region's goal sees a node inside its region".into(),
            if faults.is_empty() { Verdict::Holds } else { Verdict::Refuted },
            Method::new("segment clearance, union-find connectivity, visibility inside the region"),
            json!({ "nodes": rm.nodes.len(), "edges": rm.edges.len(), "faults": ev }),
        );
        o.plan_path = Some("roadmap".into());
        out.push(o);
    }
    out
}
