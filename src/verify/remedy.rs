//! Remedies the tool has checked: for a closed-loop stall (the cause
//! `closed-loop-stall`), plan changes simulated on the same seeds before
//! one is proposed.
//!
//! The candidates are `stations` for the regions the stalls happened in
//! (the `progress` evidence's stall classes name them), each region alone,
//! most often named first (by the failing runs whose stall names it; by
//! name among equals), then all of them together, at most [`MAX_TRIED`]
//! changes; only regions without stations for which `geometry/capacity`
//! proposed a list (`workspace::stations`). Each candidate plan is simulated
//! with the certificate's seed and number of runs (run `k` is the same run
//! of the same plan but for the change). A change *works* when every run of
//! the team places its robots, is not cut by a limit and fails none of the
//! team's checks. The search stops at the first that works. The cause's
//! `checked_remedies` records each change tried with its counts, and the
//! remedy's text names the one that works, or what the tries showed.
//!
//! Stations change only where the robots drive (the nominal input), so no
//! barrier proof changes with them (docs/plan-format.md, "Stations"); the
//! proposed stations keep the clearance `geometry/goal-clearance` asks.

use std::collections::BTreeMap;

use crate::cert::evidence::{Evidence, Xy};
use crate::cert::model::{CauseKind, CheckedRemedy, Obligation, PlanEdit, RootCause};
use crate::ids::{GeometryClaim, ObligationId, SimulationCheck};
use crate::limits::Budget;
use crate::plan::jsonpos::join_key;
use crate::plan::Plan;

/// The most plan changes tried for one cause.
pub const MAX_TRIED: usize = 3;

/// Checks remedies for every stall cause (module comment); `runs` and
/// `seed` are the simulation family's.
pub fn check(plan: &Plan, seed: u64, runs: usize, obligations: &[Obligation], causes: &mut [RootCause], budget: &Budget) {
    for cause in causes.iter_mut().filter(|c| c.kind == CauseKind::ClosedLoopStall) {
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
        let mut candidates: Vec<Vec<(usize, Vec<Xy>)>> = proposals.iter().map(|p| vec![p.clone()]).collect();
        if proposals.len() > 1 {
            candidates.push(proposals.clone());
        }
        let mut names: Vec<&str> = Vec::new();
        for change in candidates.into_iter().take(MAX_TRIED) {
            if budget.check_time().is_err() {
                break;
            }
            names = change.iter().map(|(r, _)| plan.workspace.regions[*r].name.as_str()).collect();
            let tried = simulate_with(plan, team_index, &change, seed, runs, budget);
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

/// The plan with `change` applied, simulated on the same seeds, judged on the team's checks.
fn simulate_with(plan: &Plan, team: usize, change: &[(usize, Vec<Xy>)], seed: u64, runs: usize, budget: &Budget) -> CheckedRemedy {
    let mut changed = plan.clone();
    let mut edits = Vec::new();
    for (r, list) in change {
        let region = &mut changed.workspace.regions[*r];
        region.stations = list.iter().map(|p| crate::geom::Vec2::new(p[0], p[1])).collect();
        let path = join_key(&join_key("workspace.regions", &region.name), "stations");
        edits.push(PlanEdit { path, stations: list.clone() });
    }
    let report = crate::simulation::simulate(&changed, seed, runs, budget);
    let failing = report.runs.iter().filter(|r| !r.placed || r.cut.is_some() || r.teams[team].failures.iter().any(Option::is_some)).count();
    CheckedRemedy {
        change: edits,
        runs: report.runs.len() as u64,
        failing_runs: failing as u64,
        works: failing == 0 && !report.runs.is_empty(),
    }
}

/// A change as the plan diff a user applies: `path` = value, ...
fn show(c: &CheckedRemedy) -> String {
    c.change
        .iter()
        .map(|e| format!("`{}` = {}", e.path, serde_json::to_string(&e.stations).unwrap_or_default()))
        .collect::<Vec<_>>()
        .join(" and ")
}

/// The remedy that works, as an instruction.
fn give(c: &CheckedRemedy, regions: &[&str]) -> String {
    format!("Give {} stations so that its robots stand apart: set {}.", regions.join(" and "), show(c))
}

/// What the tries showed: the change that works, or each change and its failing runs.
fn account(team: &str, tried: &[CheckedRemedy]) -> String {
    match tried.last() {
        Some(last) if last.works => {
            format!(
                "Checked by the tool: with it, all {} runs on the same seeds complete, with no failure of team {team}'s checks.",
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
