//! Remedies the tool has checked: for a closed-loop stall (the causes
//! `closed-loop-stall` and `one-lane-doorway`), plan changes simulated on
//! the same seeds before one is proposed (docs/diagnoses.md,
//! "closed-loop-stall").
//!
//! The candidates, in order:
//!
//! 1. when the plan sets `controller.deadlock_resolution` to `none`, the
//!    perturbation rule: it changes only the nominal input;
//! 2. for head-on stalls in doorways (`head-on-doorway`) of a team that
//!    shares no resource with another, one group at a time through them:
//!    the requirement [`exclusion_formulas`] (no two groups of the team
//!    MOVING through the doorway in opposite directions at once, as LTL over
//!    group atoms) is added to the team's formulas and the sync family's
//!    repair search (`check::repair`) looks for at most two barriers that
//!    make all of them hold with no deadlock, verified exhaustively; the
//!    barriers found change the groups' runs;
//! 3. `stations` for the regions the stalls happened in (the `progress`
//!    evidence's stall classes name them), each region alone, most often
//!    named first (by the failing runs whose stall names it; by name among
//!    equals), then all of them together, then every region the team's
//!    groups have a state in, at most [`MAX_TRIED`] station changes; only
//!    regions without stations for which `geometry/capacity` proposed a list
//!    (`workspace::stations`);
//! 4. the barriers of 2 with the stations of every region the team stands
//!    in (the barriers make groups wait for each other: stations say where);
//! 5. for a head-on stall in a doorway, a resource of capacity 1 between
//!    its two regions (one group at a time, docs/plan-format.md rule 8),
//!    alone and then with the stations proposed for the stall regions.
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
//! clearance `geometry/goal-clearance` asks. Barriers and a resource change
//! the discrete runs (not the moves, so no barrier or geometry obligation
//! changes), so such a change also has the temporal and sync families run again
//! on the changed plan, and works only if nothing they decided becomes
//! refuted. (Nothing can: a run that is fair with the locks is a weakly fair
//! run without them, and locks add no deadlock; the re-check makes sure.)

use std::collections::BTreeMap;

use rayon::prelude::*;

use crate::cert::evidence::{Evidence, Xy};
use crate::cert::model::{CauseKind, CheckedRemedy, Obligation, PlanEdit, ResourceEdit, RootCause};
use crate::check::repair::{suggest_repair, RepairOutcome, SpecKind, MAX_ADDED_BARRIERS};
use crate::ids::{GeometryClaim, ObligationId, SimulationCheck};
use crate::limits::Budget;
use crate::plan::jsonpos::join_key;
use crate::plan::{DeadlockResolution, Plan, Team};
use crate::simulation::RunResult;

/// The most station changes tried for one cause.
pub const MAX_TRIED: usize = 4;

/// Whether [`check`] looks for a remedy of `cause`: a stall cause.
pub fn checks(cause: &RootCause) -> bool {
    matches!(cause.kind, CauseKind::ClosedLoopStall | CauseKind::OneLaneDoorway)
}

/// Checks remedies for every stall cause (module comment); `runs` and
/// `seed` are the simulation family's.
pub fn check(plan: &Plan, seed: u64, runs: usize, obligations: &[Obligation], causes: &mut [RootCause], budget: &Budget) {
    // The causes side by side: each one's search reads only the plan and the
    // obligations and writes only that cause.
    causes.par_iter_mut().filter(|c| checks(c)).for_each(|cause| check_cause(plan, seed, runs, obligations, cause, budget));
}

/// [`check`] for one stall cause.
fn check_cause(plan: &Plan, seed: u64, runs: usize, obligations: &[Obligation], cause: &mut RootCause, budget: &Budget) {
    let Some((team_index, progress)) = progress_of(plan, obligations, cause) else { return };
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
    let candidates = candidates(plan, team_index, progress, obligations, &proposals, budget);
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

/// A candidate change: stations for some regions, resources (capacity 1)
/// between some pairs of regions, the perturbation rule switched on, or the
/// team with the barriers the repair search added (its groups' new runs).
#[derive(Default)]
struct Change {
    stations: Vec<(usize, Vec<Xy>)>,
    doors: Vec<[usize; 2]>,
    perturb: bool,
    repaired: Option<(Team, Vec<(usize, String)>)>,
}

/// The changes to try for team `team`'s stalls, in the order of the module
/// comment; `proposals` are the stations proposed for the regions the
/// stalls name.
fn candidates(
    plan: &Plan,
    team: usize,
    progress: &Obligation,
    obligations: &[Obligation],
    proposals: &[(usize, Vec<Xy>)],
    budget: &Budget,
) -> Vec<Change> {
    let mut out: Vec<Change> = Vec::new();
    if plan.controller.deadlock_resolution == DeadlockResolution::None {
        out.push(Change { perturb: true, ..Change::default() });
    }
    let doors = doorway_stalls(plan, progress);
    // One group at a time through the doorways of head-on stalls, by barriers.
    let barriers = one_at_a_time(plan, team, &doors, budget);
    if let Some(r) = &barriers {
        out.push(Change { repaired: Some(r.clone()), ..Change::default() });
    }
    let mut station_tries: Vec<Change> = proposals.iter().map(|p| Change { stations: vec![p.clone()], ..Change::default() }).collect();
    if proposals.len() > 1 {
        station_tries.push(Change { stations: proposals.to_vec(), ..Change::default() });
    }
    // Every region the team's groups stand in that has a proposal: a crowd
    // relieved in one region often forms again in the next.
    let everywhere = every_proposal(plan, team, obligations);
    if everywhere.len() > proposals.len() {
        station_tries.push(Change { stations: everywhere.clone(), ..Change::default() });
    }
    station_tries.truncate(MAX_TRIED);
    out.extend(station_tries);
    // The barriers make the groups wait for each other: with stations, where they wait.
    if let (Some(r), false) = (barriers, everywhere.is_empty()) {
        out.push(Change { repaired: Some(r), stations: everywhere, ..Change::default() });
    }
    if !doors.is_empty() {
        out.push(Change { doors: doors.clone(), ..Change::default() });
        if !proposals.is_empty() {
            out.push(Change { stations: proposals.to_vec(), doors, ..Change::default() });
        }
    }
    out
}

/// The most ordered group pairs the one-at-a-time requirement names.
const MAX_EXCLUSIONS: usize = 6;

/// The requirement that no two groups of team `team` move through one of
/// `doors` in opposite directions at once, as formulas over group atoms
/// (one per ordered pair of groups with opposite moves through a doorway):
/// `G !(dir(g, A, B) & dir(h, B, A))`, where `g` moves from A to B when
/// `g@A & g@B` holds and keeps holding until `g@B & !g@A` (it arrives AT
/// B; arriving AT A breaks it), so that the formula reads the direction
/// with the atoms the format has. Empty when the groups never cross a
/// doorway in opposite directions or the team shares resources with other
/// teams (the repair search composes one team alone).
pub fn exclusion_formulas(plan: &Plan, team: usize, doors: &[[usize; 2]]) -> Vec<String> {
    if plan.coupled_teams(team).len() > 1 {
        return Vec::new();
    }
    let t = &plan.teams[team];
    let names = |r: usize| plan.workspace.regions[r].name.as_str();
    let moves = |g: &crate::plan::Group, a: usize, b: usize| {
        let st = &g.lts.states;
        g.lts.succ.iter().enumerate().any(|(p, next)| st[p].region == a && next.iter().any(|&q| st[q].region == b))
    };
    let dir = |g: &str, a: &str, b: &str| format!("({g}@{a} & {g}@{b} & (({g}@{a} & {g}@{b}) U ({g}@{b} & !{g}@{a})))");
    let mut out = Vec::new();
    for &[a, b] in doors {
        for g in &t.groups {
            for h in &t.groups {
                if g.name != h.name && moves(g, a, b) && moves(h, b, a) && out.len() < MAX_EXCLUSIONS {
                    out.push(format!("G !({} & {})", dir(&g.name, names(a), names(b)), dir(&h.name, names(b), names(a))));
                }
            }
        }
    }
    out
}

/// Barriers that enforce [`exclusion_formulas`] on team `team` with its own
/// formulas and no deadlock, found and verified by the repair search
/// (`check::repair`); `None` when the requirement names nothing, already
/// holds, or the search finds no repair.
fn one_at_a_time(plan: &Plan, team: usize, doors: &[[usize; 2]], budget: &Budget) -> Option<(Team, Vec<(usize, String)>)> {
    let required = exclusion_formulas(plan, team, doors);
    if required.is_empty() {
        return None;
    }
    let t = &plan.teams[team];
    let mut formulas = crate::check::repair::team_spec(t);
    for text in &required {
        formulas.push((crate::ltl::parse(text).ok()?, SpecKind::Swarm));
    }
    let regions: Vec<&str> = plan.workspace.regions.iter().map(|r| r.name.as_str()).collect();
    match suggest_repair(t, regions.len(), &regions, &formulas, budget, MAX_ADDED_BARRIERS) {
        RepairOutcome::Found { team: fixed, runs, .. } => {
            let changed: Vec<(usize, String)> =
                runs.into_iter().enumerate().filter(|(g, r)| t.groups[*g].run.as_deref() != Some(r.as_str())).collect();
            Some((fixed, changed))
        }
        _ => None,
    }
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
    if let Some((fixed, runs)) = &change.repaired {
        let mut fixed = fixed.clone();
        for (g, run) in runs {
            fixed.groups[*g].run = Some(run.clone());
            edits.push(PlanEdit {
                path: format!("teams[{team}].groups[{g}].run"),
                stations: Vec::new(),
                resource: None,
                value: Some(run.clone()),
            });
        }
        changed.teams[team] = fixed;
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
    // A run fails the change once one of the team's checks fails (a
    // failure, doubtful or certain, is never taken back): it is simulated
    // no further.
    let fails = |r: &RunResult| r.teams[team].failures.iter().any(Option::is_some);
    let report = crate::simulation::simulate_until(&changed, seed, runs, budget, &fails);
    let failing = report.runs.iter().filter(|r| !r.placed || r.cut.is_some() || fails(r)).count();
    let discrete_ok = (change.doors.is_empty() && change.repaired.is_none()) || {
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
    if c.change.iter().any(|e| e.path.ends_with(".run")) {
        let waiting = if regions.is_empty() {
            String::new()
        } else {
            format!(", and give {} stations so that the waiting robots stand apart", regions.join(" and "))
        };
        return format!(
            "Let one group at a time through the doorway the groups meet in{waiting}: with the barriers the repair search found, no \
             two groups cross it in opposite directions at once, the team's formulas hold and no deadlock is reachable (exhaustive, \
             weak fairness): set {}.",
            show(c)
        );
    }
    if c.change.iter().any(|e| e.path == "controller.deadlock_resolution") {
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
            } else if last.change.iter().any(|e| e.path.ends_with(".run")) {
                " The temporal and sync obligations were decided again with the new runs: none became refuted."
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
