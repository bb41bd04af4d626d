//! Re-checks `sync/<team>/deadlock`: a deadlock path is replayed against
//! the rules to a state where no group can step; deadlock freedom is
//! re-established by a fresh exploration with the same state count: with
//! the same persistent sets when the producer used them (this module's own
//! implementation of the rule the certificate format states), the
//! unreduced space when the producer used the symmetry reduction.

use super::skeleton_rules::{Rules, G};
use super::{team, RecheckOutcome};
use crate::cert::evidence::Evidence;
use crate::cert::model::{Obligation, Verdict};
use crate::plan::Plan;

pub(super) fn deadlock(o: &Obligation, plan: &Plan, team_name: &str) -> RecheckOutcome {
    let t = match team(plan, team_name) {
        Ok(t) => t,
        Err(c) => return c,
    };
    let rules = Rules::new(&[t]);
    match o.verdict {
        Verdict::Holds if o.method.algorithm.contains("symmetry") => {
            // The count is of orbit representatives; re-explore the unreduced space instead.
            match rules.explore(5_000_000) {
                Some((n, false)) => RecheckOutcome::Confirmed(format!("re-explored the unreduced {n} states, no deadlock")),
                Some((_, true)) => RecheckOutcome::Failed("re-exploration found a deadlock".into()),
                None => RecheckOutcome::NotRechecked("the unreduced space has more than 5000000 states".into()),
            }
        }
        Verdict::Holds => {
            let Some(states) = o.method.states else { return RecheckOutcome::Failed("no state count".into()) };
            let explored = if o.method.algorithm.contains("persistent sets") {
                rules.explore_persistent(states as usize + 1)
            } else {
                rules.explore(states as usize + 1)
            };
            match explored {
                Some((n, false)) if n as u64 == states => RecheckOutcome::Confirmed(format!("re-explored {n} states, no deadlock")),
                Some((n, false)) => RecheckOutcome::Failed(format!("re-exploration found {n} states, the certificate says {states}")),
                Some((_, true)) => RecheckOutcome::Failed("re-exploration found a deadlock".into()),
                None => RecheckOutcome::Failed(format!("more than {states} states are reachable")),
            }
        }
        Verdict::Refuted => {
            let Evidence::DeadlockPath(p) = &o.evidence else { return RecheckOutcome::Failed("a refutation without a path".into()) };
            let path = &p.path;
            let states: Result<Vec<Vec<G>>, String> = path.iter().map(|v| rules.parse_state(v)).collect();
            let states = match states {
                Ok(s) if !s.is_empty() => s,
                Ok(_) => return RecheckOutcome::Failed("an empty path".into()),
                Err(e) => return RecheckOutcome::Failed(e),
            };
            if states[0] != rules.initial() {
                return RecheckOutcome::Failed("the path does not start in the initial state".into());
            }
            for w in states.windows(2) {
                if !rules.successors(&w[0]).contains(&w[1]) {
                    return RecheckOutcome::Failed("a step of the path is not a step of the composition".into());
                }
            }
            let last = states.last().expect("non-empty");
            if (0..last.len()).any(|g| rules.enabled(last, g)) {
                return RecheckOutcome::Failed("some group can still step at the end of the path".into());
            }
            RecheckOutcome::Confirmed(format!("path of {} states replayed to a state where no group can step", states.len()))
        }
        _ => RecheckOutcome::NotRechecked("no evidence".into()),
    }
}
