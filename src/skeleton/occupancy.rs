//! The reachable occupancies of a team: for every global state the
//! composition reaches, where each group is, as (from_region, to_region)
//! (equal when the group is AT a state, different while it is MOVING).
//! Breadth-first over the composition; the geometry (capacity demands), the
//! barrier sampling (where the other groups are) and the temporal family
//! read it.

use std::collections::{BTreeSet, HashSet, VecDeque};

use super::Composition;
use crate::plan::Team;

/// Per reachable global state, per group in team order, its (from, to)
/// regions, sorted and without repeats. `None` when the team does not compose
/// or more than `max_states` global states are reachable.
pub fn reachable_occupancies(team: &Team, num_regions: usize, max_states: usize) -> Option<Vec<Vec<(usize, usize)>>> {
    let comp = Composition::new(team, num_regions).ok()?;
    let mut seen = HashSet::new();
    let mut queue = VecDeque::new();
    let init = comp.initial();
    seen.insert(init.clone());
    queue.push_back(init);
    let mut occ = BTreeSet::new();
    while let Some(s) = queue.pop_front() {
        occ.insert(
            (0..comp.num_groups())
                .map(|g| {
                    let [a, b] = comp.group_regions(&s, g);
                    (a, b)
                })
                .collect::<Vec<_>>(),
        );
        for (_, t) in comp.successors(&s) {
            if seen.insert(t.clone()) {
                if seen.len() > max_states {
                    return None;
                }
                queue.push_back(t);
            }
        }
    }
    Some(occ.into_iter().collect())
}
