//! Test helpers: hand-built teams, groups and controllers (no plan loading).

use crate::ltl::Formula;
use crate::plan::{Group, Lts, LtsState, Spec, Team};

/// A group whose controller is the cycle `states[0] -> states[1] -> ... ->
/// states[0]`; each entry is `(region, sync label index)`.
pub fn cycle_group(name: &str, states: &[(usize, Option<usize>)]) -> Group {
    let n = states.len();
    let edges: Vec<(usize, usize)> = (0..n).map(|i| (i, (i + 1) % n)).collect();
    lts_group(name, states, 0, &edges)
}

/// A group with an explicit controller.
pub fn lts_group(name: &str, states: &[(usize, Option<usize>)], initial: usize, edges: &[(usize, usize)]) -> Group {
    let mut succ = vec![Vec::new(); states.len()];
    for &(a, b) in edges {
        succ[a].push(b);
    }
    for s in &mut succ {
        s.sort_unstable();
        s.dedup();
    }
    Group {
        name: name.to_string(),
        robots: vec![format!("{name}.1")],
        lts: Lts {
            states: states.iter().enumerate().map(|(i, &(region, sync))| LtsState { name: format!("q{i}"), region, sync }).collect(),
            initial,
            succ,
        },
        json_path: format!("/teams/0/groups/{name}"),
        run: None,
    }
}

/// A team with sync labels `s0 .. s{num_labels-1}`.
pub fn team(name: &str, groups: Vec<Group>, num_labels: usize) -> Team {
    Team {
        name: name.to_string(),
        max_speed: 1.0,
        model: Default::default(),
        swarm: Spec { text: "true".into(), formula: Formula::True, json_path: "/teams/0/spec/swarm".into() },
        robot: Vec::new(),
        groups,
        sync_labels: (0..num_labels).map(|i| format!("s{i}")).collect(),
        resources: Vec::new(),
    }
}

/// A small seeded generator (xorshift64*), so that tests are reproducible.
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// A random team of 1 to `max_groups` groups with 1 to 3 states each over
/// `num_regions` regions and 2 sync labels; some states have no successor.
pub fn random_team(rng: &mut Rng, max_groups: usize, num_regions: usize) -> Team {
    random_team_shaped(rng, Shape { min_groups: 1, max_groups, max_states: 3, num_regions, sync_odds: 3, dead_end_odds: 8 })
}

/// The shape of [`random_team_shaped`]'s teams.
pub struct Shape {
    pub min_groups: usize,
    pub max_groups: usize,
    /// Each group has 1 to this many controller states.
    pub max_states: usize,
    pub num_regions: usize,
    /// One state in this many carries one of the 2 sync labels.
    pub sync_odds: usize,
    /// One state in this many has no successor.
    pub dead_end_odds: usize,
}

/// A random team of the given shape; every other state has 1 or 2
/// successors.
pub fn random_team_shaped(rng: &mut Rng, shape: Shape) -> Team {
    let num_groups = shape.min_groups + rng.below(shape.max_groups + 1 - shape.min_groups);
    let groups: Vec<Group> = (0..num_groups)
        .map(|g| {
            let n = 1 + rng.below(shape.max_states);
            let states: Vec<(usize, Option<usize>)> = (0..n)
                .map(|_| {
                    let sync = if rng.below(shape.sync_odds) == 0 { Some(rng.below(2)) } else { None };
                    (rng.below(shape.num_regions), sync)
                })
                .collect();
            let mut edges = Vec::new();
            for q in 0..n {
                let k = if rng.below(shape.dead_end_odds) == 0 { 0 } else { 1 + rng.below(2) };
                for _ in 0..k {
                    edges.push((q, rng.below(n)));
                }
            }
            lts_group(&format!("g{g}"), &states, 0, &edges)
        })
        .collect();
    team("random", groups, 2)
}
