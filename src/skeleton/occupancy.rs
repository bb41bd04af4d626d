//! The reachable occupancies of a team: for every global state the
//! composition reaches, where each group is, as (from_region, to_region)
//! (equal when the group is AT a state, different while it is MOVING).
//! Breadth-first over the composition; the geometry (capacity demands), the
//! barrier sampling (where the other groups are) and the temporal family
//! read it.

use std::collections::BTreeSet;

use super::compose::StateStore;
use super::Composition;
use crate::limits::{vec_bytes, Budget};
use crate::plan::{RegionPair, Team};

/// The most global states the enumeration visits, whatever `--max-states`
/// allows: both readers have a sound answer without it (the static demand
/// of every group that visits a region; other groups anywhere their
/// controllers allow), and beyond this many states the enumeration costs
/// more than the checks that read it (8 groups: 7 s for 5,000,000 states).
pub const MAX_OCCUPANCY_STATES: usize = 1_000_000;

/// Per reachable global state, per group in team order, its (from, to)
/// regions, sorted and without repeats. `Err` with the reason when the team
/// does not compose, more than [`MAX_OCCUPANCY_STATES`] states are reached,
/// or a limit of `budget` is hit (states, the bytes of the packed state
/// table and the occupancy set, the deadline).
pub fn reachable_occupancies(team: &Team, num_regions: usize, budget: &Budget) -> Result<Vec<Vec<RegionPair>>, String> {
    let comp = Composition::new(team, num_regions).map_err(|e| format!("the team does not compose: {e}"))?;
    let k = comp.num_groups();
    // Breadth-first: the store's ids are the queue order.
    let mut store = StateStore::new(k);
    let _ = store.intern(&comp.packed_initial());
    let mut occ: BTreeSet<Vec<RegionPair>> = BTreeSet::new();
    // Each occupancy: k pairs, the vector's header, the tree's share of a node.
    let per_occ = k * std::mem::size_of::<RegionPair>() + 48;
    let (mut cur, mut buf) = (Vec::new(), Vec::new());
    let mut u = 0u32;
    while (u as usize) < store.len() {
        cur.clear();
        cur.extend_from_slice(store.get(u));
        occ.insert(
            (0..k)
                .map(|g| {
                    let [from, to] = comp.code_regions(g, cur[g]);
                    RegionPair { from, to }
                })
                .collect(),
        );
        let mut full = false;
        comp.packed_successors(&cur, &mut buf, |_, t| {
            if !full && store.intern(t).is_none() {
                full = true;
            }
        });
        let bytes = store.bytes() + occ.len() * per_occ + vec_bytes(&buf);
        if store.len() > MAX_OCCUPANCY_STATES && MAX_OCCUPANCY_STATES < budget.max_states {
            return Err(format!("more than {MAX_OCCUPANCY_STATES} reachable global states, where the occupancy enumeration stops"));
        }
        if let Err(limit) = budget.check(store.len(), bytes) {
            return Err(format!("{limit}, exploring the composition"));
        }
        if full {
            return Err(format!("more than {} reachable global states", store.len()));
        }
        u += 1;
    }
    Ok(occ.into_iter().collect())
}
