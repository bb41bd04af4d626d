//! Remedies the tool has checked: for a closed-loop stall (the causes
//! `closed-loop-stall` and `one-lane-doorway`), plan changes simulated on
//! the same seeds before one is proposed (docs/diagnoses.md,
//! "closed-loop-stall").
//!
//! The candidates, in order:
//!
//! 1. when the plan sets `controller.deadlock_resolution` to `none`, the
//!    perturbation rule: it changes only the nominal input;
//! 2. `stations` for the regions the stalls happened in (the `progress`
//!    evidence's stall classes name them), each region alone, most often
//!    named first (by the failing runs whose stall names it; by name among
//!    equals), then all of them together, then every region the team's
//!    groups have a state in, at most [`MAX_TRIED`] station changes; only
//!    regions without stations for which `geometry/capacity` proposed a list
//!    (`workspace::stations`);
//! 3. for a head-on stall in a doorway (`head-on-doorway`), a resource of
//!    capacity 1 between its two regions (one group at a time,
//!    docs/plan-format.md rule 8), alone and then with the stations proposed
//!    for the stall regions.
//!
//! Each candidate plan is simulated with the certificate's seed and number
//! of runs (run `k` is the same run of the same plan but for the change). A
//! change *works* when every run of the team places its robots, is not cut
//! by a limit and fails none of the team's checks. The search stops at the
//! first that works. The cause's `checked_remedies` records each change
//! tried with its counts, and the remedy's text names the one that works,
//! or what the tries showed.
//!
//! Stations and the perturbation rule change only where the robots drive
//! (the nominal input), so no barrier proof changes with them
//! (docs/plan-format.md, "Stations"); the proposed stations keep the
//! clearance `geometry/goal-clearance` asks. A resource changes the discrete
//! runs, so such a change also has the temporal and sync families run again
//! on the changed plan, and works only if nothing they decided becomes
//! refuted. (Nothing can: a run that is fair with the locks is a weakly fair
//! run without them, and locks add no deadlock; the re-check makes sure.)

use std::collections::BTreeMap;

use crate::cert::evidence::{Evidence, Xy};
use crate::cert::model::{CauseKind, CheckedRemedy, Obligation, PlanEdit, ResourceEdit, RootCause};
use crate::ids::{GeometryClaim, ObligationId, SimulationCheck};
use crate::limits::Budget;
use crate::plan::jsonpos::join_key;
use crate::plan::{DeadlockResolution, Plan};

/// The most station changes tried for one cause.
pub const MAX_TRIED: usize = 4;

/// Checks remedies for every stall cause (module comment); `runs` and
/// `seed` are the simulation family's.
pub fn check(plan: &Plan, seed: u64, runs: usize, obligations: &[Obligation], causes: &mut [RootCause], budget: &Budget) {
    for cause in causes.iter_mut().filter(|c| matches!(c.kind, CauseKind::ClosedLoopStall | CauseKind::OneLaneDoorway)) {
        let Some((team_index, progress)) = progress_of(plan, obligations, cause) else { continue };
        let team = &plan.teams[team_index].name;
        let regions = stall_regions(progress);
        let proposals: Vec<(usize, Vec<Xy>)> = regions
            .iter()
            .filter_map(|name| {
                let r = plan.workspace.regions.iter().position(|r| &r.name == name)?;
                (plan.workspace.regions[r].stations.is_empty()).then_some(())?;
                let list = proposed(obligations, team, name)?;
                Some((r, list))
            })
            .collect();
        let mut candidates: Vec<Change> = Vec::new();
        if plan.controller.deadlock_resolution == DeadlockResolution::None {
            candidates.push(Change { perturb: true, ..Change::default() });
        }
        let mut station_tries: Vec<Change> = proposals.iter().map(|p| Change { stations: vec![p.clone()], ..Change::default() }).collect();
        if proposals.len() > 1 {
            station_tries.push(Change { stations: proposals.clone(), ..Change::default() });
        }
        // Every region the team's groups stand in that has a proposal: a crowd
        // relieved in one region often forms again in the next.
        let everywhere = every_proposal(plan, team_index, obligations);
        if everywhere.len() > proposals.len() {
            station_tries.push(Change { stations: everywhere, ..Change::default() });
        }
        station_tries.truncate(MAX_TRIED);
        candidates.extend(station_tries);
        let doors = doorway_stalls(plan, progress);
        if !doors.is_empty() {
            candidates.push(Change { doors: doors.clone(), ..Change::default() });
            if !proposals.is_empty() {
                candidates.push(Change { stations: proposals.clone(), doors, ..Change::default() });
            }
        }
        let mut names: Vec<&str> = Vec::new();
        for change in candidates {
            if budget.check_time().is_err() {
                break;
            }
            names = change.stations.iter().map(|(r, _)| plan.workspace.regions[*r].name.as_str()).collect();
            let tried = simulate_with(plan, team_index, &change, seed, runs, obligations, budget);
            let works = tried.works;
            cause.checked_remedies.push(tried);
            if works {
                break;
            }
        }
        match cause.checked_remedies.last() {
            Some(c) if c.works => cause.remedy = format!("{} {}", give(c, &names), account(team, &cause.checked_remedies)),
            Some(_) => cause.remedy = format!("{} {}", cause.remedy, account(team, &cause.checked_remedies)),
            None => {}
        }
    }
}

/// A candidate change: stations for some regions, resources (capacity 1)
/// between some pairs of regions, the perturbation rule switched on.
#[derive(Default)]
struct Change {
    stations: Vec<(usize, Vec<Xy>)>,
    doors: Vec<[usize; 2]>,
    perturb: bool,
}

/// The proposed stations of every region, without stations, that a group
/// of team `team` has a state in, in region order.
fn every_proposal(plan: &Plan, team: usize, obligations: &[Obligation]) -> Vec<(usize, Vec<Xy>)> {
    let t = &plan.teams[team];
    let used: std::collections::BTreeSet<usize> = t.groups.iter().flat_map(|g| g.lts.states.iter().map(|s| s.region)).collect();
    used.into_iter()
        .filter(|&r| plan.workspace.regions[r].stations.is_empty())
        .filter_map(|r| Some((r, proposed(obligations, &t.name, &plan.workspace.regions[r].name)?)))
        .collect()
}

/// The region pairs of the `head-on-doorway` stalls that no resource
/// joins yet, most failing runs first.
fn doorway_stalls(plan: &Plan, progress: &Obligation) -> Vec<[usize; 2]> {
    let Evidence::Simulation(e) = &progress.evidence else { return Vec::new() };
    let index = |n: &str| plan.workspace.regions.iter().position(|r| r.name == n);
    let mut tallies: Vec<(u64, [usize; 2])> = e
        .stalls
        .iter()
        .filter(|t| t.class == crate::cert::evidence::StallKind::HeadOnDoorway)
        .filter_map(|t| match t.regions.as_slice() {
            [a, b] => Some((t.runs, [index(a)?, index(b)?])),
            _ => None,
        })
        .map(|(runs, [a, b])| (runs, [a.min(b), a.max(b)]))
        .filter(|(_, pair)| pair[0] != pair[1] && !plan.resources.iter().any(|r| r.regions == *pair))
        .collect();
    tallies.sort_by(|x, y| y.0.cmp(&x.0).then(x.1.cmp(&y.1)));
    let mut out: Vec<[usize; 2]> = Vec::new();
    for (_, pair) in tallies {
        if !out.contains(&pair) {
            out.push(pair);
        }
    }
    out
}

/// The team and the `progress` obligation a stall cause explains.
fn progress_of<'a>(plan: &Plan, obligations: &'a [Obligation], cause: &RootCause) -> Option<(usize, &'a Obligation)> {
    let o = obligations
        .iter()
        .find(|o| cause.explains.contains(&o.id) && matches!(o.id, ObligationId::Simulation { check: SimulationCheck::Progress, .. }))?;
    let team = o.id.team()?;
    Some((plan.teams.iter().position(|t| t.name == team)?, o))
}

/// The regions the stalls name, most failing runs first (by name among equals).
fn stall_regions(progress: &Obligation) -> Vec<String> {
    let Evidence::Simulation(e) = &progress.evidence else { return Vec::new() };
    let mut runs: BTreeMap<&str, u64> = BTreeMap::new();
    for t in &e.stalls {
        for r in &t.regions {
            *runs.entry(r.as_str()).or_default() += t.runs;
        }
    }
    let mut v: Vec<(&str, u64)> = runs.into_iter().collect();
    v.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(b.0)));
    v.into_iter().map(|(r, _)| r.to_string()).collect()
}

/// The stations `geometry/capacity/<team>/<region>` proposes, if any.
fn proposed(obligations: &[Obligation], team: &str, region: &str) -> Option<Vec<Xy>> {
    obligations.iter().find_map(|o| match (&o.id, &o.evidence) {
        (ObligationId::Geometry(GeometryClaim::Capacity { team: t, region: r }), Evidence::Capacity(c))
            if t == team && r == region && !c.proposed_stations.is_empty() =>
        {
            Some(c.proposed_stations.clone())
        }
        _ => None,
    })
}

/// The plan with `change` applied, simulated on the same seeds, judged on
/// the team's checks (and, with a resource, on the temporal and sync
/// families run again: `obligations` are the original plan's).
fn simulate_with(
    plan: &Plan,
    team: usize,
    change: &Change,
    seed: u64,
    runs: usize,
    obligations: &[Obligation],
    budget: &Budget,
) -> CheckedRemedy {
    let mut changed = plan.clone();
    let mut edits = Vec::new();
    for pair in &change.doors {
        let names = [plan.workspace.regions[pair[0]].name.clone(), plan.workspace.regions[pair[1]].name.clone()];
        let name = format!("door_{}_{}", names[0], names[1]);
        let json_path = crate::plan::jsonpos::join_index("resources", changed.resources.len());
        changed.resources.push(crate::plan::Resource { name: name.clone(), regions: *pair, capacity: 1, json_path });
        edits.push(PlanEdit {
            path: "resources".into(),
            stations: Vec::new(),
            resource: Some(ResourceEdit { name, between: names, capacity: 1 }),
            value: None,
        });
    }
    if change.perturb {
        changed.controller.deadlock_resolution = DeadlockResolution::Perturbation;
        edits.push(PlanEdit {
            path: "controller.deadlock_resolution".into(),
            stations: Vec::new(),
            resource: None,
            value: Some(DeadlockResolution::Perturbation.name().into()),
        });
    }
    let resources = changed.resources.clone();
    for t in &mut changed.teams {
        t.resources = resources.clone();
    }
    for (r, list) in &change.stations {
        let region = &mut changed.workspace.regions[*r];
        region.stations = list.iter().map(|p| crate::geom::Vec2::new(p[0], p[1])).collect();
        let path = join_key(&join_key("workspace.regions", &region.name), "stations");
        edits.push(PlanEdit { path, stations: list.clone(), resource: None, value: None });
    }
    let report = crate::simulation::simulate(&changed, seed, runs, budget);
    let failing = report.runs.iter().filter(|r| !r.placed || r.cut.is_some() || r.teams[team].failures.iter().any(Option::is_some)).count();
    let discrete_ok = change.doors.is_empty() || {
        let (after, _, _) = crate::verify::temporal::obligations(&changed, true, true, budget);
        let refuted_before =
            |id: &ObligationId| obligations.iter().any(|o| &o.id == id && o.verdict == crate::cert::model::Verdict::Refuted);
        after.iter().all(|o| o.verdict != crate::cert::model::Verdict::Refuted || refuted_before(&o.id))
    };
    CheckedRemedy {
        change: edits,
        runs: report.runs.len() as u64,
        failing_runs: failing as u64,
        works: failing == 0 && !report.runs.is_empty() && discrete_ok,
    }
}

/// A change as the plan diff a user applies: `path` = value, or
/// `resources` += value, ...
fn show(c: &CheckedRemedy) -> String {
    c.change
        .iter()
        .map(|e| match (&e.resource, &e.value) {
            (Some(r), _) => format!(
                "`{}` += {{\"name\": \"{}\", \"between\": [\"{}\", \"{}\"], \"capacity\": {}}}",
                e.path, r.name, r.between[0], r.between[1], r.capacity
            ),
            (None, Some(v)) => format!("`{}` = \"{v}\"", e.path),
            (None, None) => format!("`{}` = {}", e.path, serde_json::to_string(&e.stations).unwrap_or_default()),
        })
        .collect::<Vec<_>>()
        .join(" and ")
}

/// The remedy that works, as an instruction.
fn give(c: &CheckedRemedy, regions: &[&str]) -> String {
    let doors: Vec<String> =
        c.change.iter().filter_map(|e| e.resource.as_ref()).map(|r| format!("{} and {}", r.between[0], r.between[1])).collect();
    if c.change.iter().any(|e| e.value.is_some()) {
        return format!(
            "Let a robot that its barrier rows hold still away from its goal turn its nominal input aside (section 3.4, after \
             [27]): set {}. Only the nominal input changes, so every barrier proof still holds.",
            show(c)
        );
    }
    match (doors.is_empty(), regions.is_empty()) {
        (true, _) if regions.len() > 1 => {
            format!("Give {} stations so that their robots stand apart: set {}.", regions.join(" and "), show(c))
        }
        (true, _) => format!("Give {} stations so that its robots stand apart: set {}.", regions.join(" and "), show(c)),
        (false, true) => format!("Let one group at a time through the doorway between {}: set {}.", doors.join(", "), show(c)),
        (false, false) => format!(
            "Let one group at a time through the doorway between {}, and give {} stations so that the waiting robots stand apart: set {}.",
            doors.join(", "),
            regions.join(" and "),
            show(c)
        ),
    }
}

/// What the tries showed: the change that works, or each change and its failing runs.
fn account(team: &str, tried: &[CheckedRemedy]) -> String {
    match tried.last() {
        Some(last) if last.works => {
            let discrete = if last.change.iter().any(|e| e.resource.is_some()) {
                " The temporal and sync obligations were decided again with the lock: none became refuted."
            } else {
                ""
            };
            format!(
                "Checked by the tool: with it, all {} runs on the same seeds complete, with no failure of team {team}'s checks.{discrete}",
                last.runs
            )
        }
        _ => {
            let parts: Vec<String> =
                tried.iter().map(|c| format!("{} ({} of {} runs still fail)", show(c), c.failing_runs, c.runs)).collect();
            format!("Tried by the tool on the same seeds, none enough: {}.", parts.join("; "))
        }
    }
}
