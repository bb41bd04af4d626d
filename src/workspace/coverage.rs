//! Coverage: the floor that belongs to no region. The execution semantics
//! place every robot in a region, and the controller keeps it in its
//! frame's area (the edges of the area that border space in no region are
//! virtual walls, `Plan::frame_boundary`), so such space is never used; a
//! plan that leaves holes usually meant to cover the floor, and the holes
//! make the robots keep `D_s` from edges where the user may have expected
//! free passage. A finding, not a failure.
//!
//! The uncovered area is the boundary's area minus the regions' (regions are
//! interior-disjoint and inside the boundary, `plan::validate` checks it);
//! the stretches are the edges of regions some group uses that lie on no
//! other region's edge and no wall, where a robot of that region meets the
//! uncovered space.

use crate::geom::Segment;
use crate::plan::Plan;

/// Where a region borders space in no region.
#[derive(Clone, Debug, PartialEq)]
pub struct Stretch {
    pub region: usize,
    pub segment: Segment,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Coverage {
    pub workspace_area: f64,
    pub region_area: f64,
    /// `workspace_area - region_area`, 0 when that is below the rounding of the areas.
    pub uncovered_area: f64,
    /// The stretches of used regions' edges bordering uncovered space, by region.
    pub stretches: Vec<Stretch>,
}

impl Coverage {
    /// Whether the regions cover the workspace.
    pub fn covered(&self) -> bool {
        self.uncovered_area == 0.0 && self.stretches.is_empty()
    }
}

pub fn coverage(plan: &Plan) -> Coverage {
    let ws = &plan.workspace;
    let workspace_area = ws.boundary.area();
    let region_area: f64 = ws.regions.iter().map(|r| r.polygon.area()).sum();
    let raw = workspace_area - region_area;
    let uncovered_area = if raw > 1e-9 * workspace_area.max(1.0) { raw } else { 0.0 };
    let walls = plan.wall_segments();
    let used = |r: usize| plan.teams.iter().flat_map(|t| &t.groups).any(|g| g.lts.states.iter().any(|s| s.region == r));
    let mut stretches = Vec::new();
    for (ri, r) in ws.regions.iter().enumerate().filter(|(ri, _)| used(*ri)) {
        let mut covers = walls.clone();
        for (k, o) in ws.regions.iter().enumerate() {
            if k != ri {
                covers.extend(o.polygon.edges());
            }
        }
        for e in r.polygon.edges() {
            stretches.extend(e.uncovered_by(&covers).into_iter().map(|segment| Stretch { region: ri, segment }));
        }
    }
    Coverage { workspace_area, region_area, uncovered_area, stretches }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_l_shaped_region_in_a_square_leaves_its_notch_uncovered() {
        let text = r#"{"swarmcheck":1,"name":"l-shape","workspace":{"boundary":[[0,0],[2,0],[2,2],[0,2]],"regions":{"A":{"polygon":[[0,0],[2,0],[2,0.6],[0.6,0.6],[0.6,2],[0,2]],"goal":[1.7,0.3]}}},"robots":{"safety_distance":0.12,"max_speed":0.2,"gamma":50},"controller":{"mode":"decentralized","dt":0.02,"nominal_gain":1},"teams":[{"name":"t","spec":{"swarm":"G F A"},"groups":[{"name":"g","robots":1,"run":"A"}]}]}"#;
        let plan = crate::plan::load("l.json", text).unwrap_or_else(|e| panic!("{e:?}"));
        let c = coverage(&plan);
        assert!((c.uncovered_area - 1.96).abs() < 1e-9, "{c:?}");
        let length: f64 = c.stretches.iter().map(|s| s.segment.length()).sum();
        assert!((length - 2.8).abs() < 1e-9, "the notch's two edges: {c:?}");
        assert!(!c.covered());
    }
}
