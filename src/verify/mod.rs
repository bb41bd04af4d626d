//! `verify(plan, options)`: runs the requested families in the fixed order
//! and assembles the certificate model and the files that go beside it.
//! The barrier and simulation families, which read only the plan and draw
//! from their own seeds, run side by side (the barrier family's z3 calls
//! are serial: the simulation fills the other core meanwhile); their
//! outputs are taken in the fixed order, so the bytes are the same.
//!
//! This is the library's entry point; it does no I/O. Each family module
//! turns one stage's plain results into certificate obligations.

pub mod barrier;
mod barrier_recheck;
#[cfg(test)]
mod barrier_tests;
mod barrier_view;
pub mod causes;
pub mod consistency;
mod decided;
pub mod deployed;
pub mod family;
pub mod geometry;
pub mod remedy;
pub mod shard;
pub mod simulation;
#[cfg(test)]
mod simulation_tests;
pub mod symbolic;
pub mod temporal;

use std::time::{Duration, Instant};

pub use crate::cert::model::OutputFile;
use crate::cert::model::{Certificate, Family, ObligationId, Overall, PlanRef, Policy, Settings, Tool, Verdict, CERTIFICATE_VERSION};
use crate::limits::Budget;
use crate::plan::{Plan, RegionPair};
use family::{Context, Output};

#[derive(Clone, Debug)]
pub struct Options {
    pub families: Vec<Family>,
    /// `--select`: the obligations to run and keep (all by default).
    pub select: crate::ids::Selection,
    pub seed: u64,
    pub samples: u64,
    pub confidence: f64,
    pub max_states: u64,
    /// The bytes an exploration's tables may take, in MiB (`limits::Budget`).
    pub max_memory_mb: u64,
    /// The time limit of one z3 call, in milliseconds (0: none).
    pub solver_timeout_ms: u64,
    /// The wall-clock limit of the whole run (`None`: none).
    pub timeout: Option<Duration>,
    /// Randomized closed-loop runs of the simulation family (per plan; every run simulates all teams).
    pub simulation_runs: usize,
    /// The thresholds statistical verdicts must meet.
    pub policy: Policy,
    /// Draw only this shard's ranges and record the counts (`--shard K/N`).
    pub shard: Option<shard::Shard>,
    /// Draw nothing: the shards' counts, merged (`swarmcheck merge`).
    pub given: Option<std::sync::Arc<shard::Given>>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            families: Family::ALL.to_vec(),
            select: crate::ids::Selection::default(),
            seed: 1,
            samples: 100_000,
            confidence: 0.99,
            max_states: 5_000_000,
            max_memory_mb: 2048,
            solver_timeout_ms: 60_000,
            timeout: None,
            simulation_runs: crate::simulation::DEFAULT_RUNS,
            policy: Policy::default(),
            shard: None,
            given: None,
        }
    }
}

/// What one `verify` produced: the certificate, the files beside it, and the
/// timings (for the summary only).
#[derive(Clone, Debug)]
pub struct Verification {
    pub certificate: Certificate,
    pub files: Vec<OutputFile>,
    /// Wall-clock time per family run (summary and report only; never in the certificate).
    pub timings: Vec<(Family, Duration)>,
    /// Wall-clock time of the remedy check after the families, when the
    /// diagnosis had a stall cause for it to check (summary only).
    pub remedy_time: Option<Duration>,
}

/// A family's entry point.
pub type Runner = fn(&Context<'_>) -> Output;

/// The families with their entry points, in the order of `Family::ALL` (a unit test checks it).
pub const FAMILIES: [(Family, Runner); 5] = [
    (Family::Geometry, geometry::run),
    (Family::Temporal, temporal::run_temporal),
    (Family::Sync, temporal::run_sync),
    (Family::Barrier, barrier::run),
    (Family::Simulation, simulation::run),
];

/// Explorations of a team's composition that several families read,
/// computed once per team on first use and shared read-only: today the
/// reachable occupancies (capacity demands in geometry, where the other
/// groups are in the barrier sampling), which need every reachable state.
/// The temporal products and the deadlock search do not read it: each
/// explores a reduced graph of its own (the partial-order reduction
/// depends on the propositions each conjunct reads; the deadlock search's
/// persistent sets keep only deadlocks), far smaller than the full
/// composition (8 groups: a few thousand states each, where the full
/// composition exceeds 5,000,000).
pub struct Explorations {
    occupancies: Vec<std::sync::OnceLock<Result<Vec<Vec<RegionPair>>, String>>>,
}

impl Explorations {
    pub fn new(plan: &Plan) -> Explorations {
        Explorations { occupancies: plan.teams.iter().map(|_| std::sync::OnceLock::new()).collect() }
    }

    /// `skeleton::reachable_occupancies` of `plan.teams[team]`, computed with
    /// `budget` the first time it is asked for.
    pub fn occupancies(&self, plan: &Plan, team: usize, budget: &Budget) -> &Result<Vec<Vec<RegionPair>>, String> {
        self.occupancies[team]
            .get_or_init(|| crate::skeleton::reachable_occupancies(&plan.teams[team], plan.workspace.regions.len(), budget))
    }
}

/// Runs the requested families on a validated plan. `plan_sha256` is the
/// hash of the plan file's bytes (the caller read them).
pub fn verify(plan: &Plan, plan_sha256: &str, opts: &Options) -> Verification {
    verify_with_progress(plan, plan_sha256, opts, &mut |_| {})
}

impl Options {
    /// The run's limits, with the deadline starting now.
    pub fn budget(&self) -> Budget {
        let max_states = self.max_states.min(usize::MAX as u64) as usize;
        let max_bytes = self.max_memory_mb.saturating_mul(1 << 20).min(usize::MAX as u64) as usize;
        Budget::new(max_states, max_bytes, self.timeout)
    }
}

/// Every team's `simulation/<team>/consistency` (`consistency`), after the
/// team's last simulation check, and the warnings it gives.
fn add_consistency(plan: &Plan, out: &mut Output) {
    let last = crate::ids::SimulationCheck::ALL[crate::ids::SimulationCheck::COUNT - 1];
    for (ti, team) in plan.teams.iter().enumerate() {
        let (ob, warnings) = consistency::obligation(&team.name, ti, &out.obligations);
        let after = ObligationId::simulation(&team.name, last);
        let at = out.obligations.iter().position(|o| o.id == after).map_or(out.obligations.len(), |k| k + 1);
        out.obligations.insert(at, ob);
        out.warnings.extend(warnings);
    }
}

/// What [`verify_with_progress`] reports as the run goes. The barrier and
/// simulation families run side by side: both start, then both end (their
/// `Finished` events, in that order, once the later of the two has ended).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Progress {
    /// A family starts.
    Started(Family),
    /// A family ended, with the obligations it added and their count by
    /// verdict (the cross-family consistency obligations come after the last).
    Finished { family: Family, obligations: usize, refuted: usize, inconclusive: usize, elapsed: Duration },
    /// The remedy check starts, for this many stall causes.
    RemediesStarted { causes: usize },
    /// The remedy check ended: plan changes simulated, causes given a
    /// change that works, wall time.
    RemediesFinished { tried: usize, working: usize, elapsed: Duration },
}

/// [`remedy::check`] with its progress events; its wall time when some
/// cause was one it checks.
fn check_remedies(
    plan: &Plan,
    opts: &Options,
    obligations: &[crate::cert::model::Obligation],
    root_causes: &mut [crate::cert::model::RootCause],
    budget: &Budget,
    progress: &mut dyn FnMut(Progress),
) -> Option<Duration> {
    let causes = root_causes.iter().filter(|c| remedy::checks(c)).count();
    if causes == 0 {
        return None;
    }
    progress(Progress::RemediesStarted { causes });
    let t0 = Instant::now();
    remedy::check(plan, opts.seed, opts.simulation_runs, obligations, root_causes, budget);
    let elapsed = t0.elapsed();
    let tried = root_causes.iter().map(|c| c.checked_remedies.len()).sum();
    let working = root_causes.iter().filter(|c| c.checked_remedies.last().is_some_and(|r| r.works)).count();
    progress(Progress::RemediesFinished { tried, working, elapsed });
    Some(elapsed)
}

/// `--select`: keeps the selected obligations and findings, the files they
/// name and the causes that explain some of them (restricted to those), and
/// says that the rest was not established.
fn keep_selected(select: &crate::ids::Selection, out: &mut Output, root_causes: &mut Vec<crate::cert::model::RootCause>) {
    for cause in root_causes.iter_mut() {
        cause.explains.retain(|id| select.selects(id));
    }
    root_causes.retain(|c| !c.explains.is_empty());
    out.obligations.retain(|o| select.selects(&o.id));
    out.findings.retain(|o| select.selects(&o.id));
    let named: std::collections::BTreeSet<&String> = out.obligations.iter().chain(&out.findings).flat_map(|o| &o.files).collect();
    out.files.retain(|f| named.contains(&f.path));
    out.warnings.push(format!(
        "only the obligations matching --select {} were run and kept ({} of them); a selection never certifies the plan",
        select.patterns().join(","),
        out.obligations.len()
    ));
}

/// A family's output and its wall time.
fn timed(run: Runner, cx: &Context<'_>) -> (Output, Duration) {
    let t0 = Instant::now();
    let added = run(cx);
    (added, t0.elapsed())
}

/// Runs the selected families into `out`, in the fixed order but for the
/// barrier and simulation families, which run side by side (their outputs
/// are taken in that order); the time of each family and the families run.
fn run_families(cx: &Context<'_>, out: &mut Output, progress: &mut dyn FnMut(Progress)) -> (Vec<(Family, Duration)>, Vec<Family>) {
    let opts = cx.opts;
    let (mut timings, mut ran) = (Vec::new(), Vec::new());
    let selected = |fam: Family| opts.families.contains(&fam) && opts.select.may_select_family(fam.name());
    let mut finish = |fam: Family, (added, elapsed): (Output, Duration), progress: &mut dyn FnMut(Progress)| {
        timings.push((fam, elapsed));
        ran.push(fam);
        let count = |v: Verdict| added.obligations.iter().filter(|o| o.verdict == v).count();
        progress(Progress::Finished {
            family: fam,
            obligations: added.obligations.len(),
            refuted: count(Verdict::Refuted),
            inconclusive: count(Verdict::Inconclusive),
            elapsed,
        });
        out.absorb(added);
    };
    for (fam, run) in FAMILIES.into_iter().filter(|&(fam, _)| selected(fam)) {
        match fam {
            // Run side by side (below), each on its own draws.
            Family::Simulation if selected(Family::Barrier) => continue,
            Family::Barrier if selected(Family::Simulation) => {
                progress(Progress::Started(Family::Barrier));
                progress(Progress::Started(Family::Simulation));
                let (barrier, simulation) = rayon::join(|| timed(run, cx), || timed(simulation::run, cx));
                finish(Family::Barrier, barrier, progress);
                finish(Family::Simulation, simulation, progress);
            }
            _ => {
                progress(Progress::Started(fam));
                finish(fam, timed(run, cx), progress);
            }
        }
    }
    (timings, ran)
}

/// As [`verify`], calling `progress` as each family starts and ends (the
/// binary shows a spinner on a terminal and one line per event otherwise).
pub fn verify_with_progress(plan: &Plan, plan_sha256: &str, opts: &Options, progress: &mut dyn FnMut(Progress)) -> Verification {
    // The plan's plausibility warnings (likely unit mistakes) come first.
    let mut out = Output { warnings: plan.warnings.clone(), ..Output::default() };
    let budget = opts.budget();
    let shared = Explorations::new(plan);
    let cx = Context { plan, opts, budget: &budget, shared: &shared, draws: opts.draws() };
    let (timings, ran) = run_families(&cx, &mut out, progress);
    // The families set beside each other need both whole: a selection leaves them out.
    if ran.contains(&Family::Barrier) && ran.contains(&Family::Simulation) && opts.select.is_all() {
        add_consistency(plan, &mut out);
    }
    let skipped: Vec<&str> = Family::ALL.iter().filter(|f| !ran.contains(f)).map(|f| f.name()).collect();
    if !skipped.is_empty() {
        let why = if opts.select.is_all() { "--only" } else { "--only, or no id of theirs can match --select" };
        out.warnings.push(format!("only some families were run ({why}); not established: {}", skipped.join(", ")));
    }
    // Diagnosed on everything that ran, so that a selected failure keeps its upstream cause.
    let mut root_causes = causes::diagnose(plan, &out.obligations);
    // Remedies are simulated on the certificate's own seeds; a shard's partial certificate has not all of them.
    let remedy_time = (ran.contains(&Family::Simulation) && opts.shard.is_none())
        .then(|| check_remedies(plan, opts, &out.obligations, &mut root_causes, &budget, progress))
        .flatten();
    if !opts.select.is_all() {
        keep_selected(&opts.select, &mut out, &mut root_causes);
    }
    let certificate = Certificate {
        swarmcheck_certificate: CERTIFICATE_VERSION,
        tool: Tool { name: "swarmcheck".into(), version: env!("CARGO_PKG_VERSION").into() },
        plan: PlanRef { name: plan.name.clone(), sha256: plan_sha256.to_string() },
        settings: Settings {
            seed: opts.seed,
            samples: opts.samples,
            confidence: opts.confidence,
            max_states: opts.max_states,
            max_memory_mb: opts.max_memory_mb,
            solver_timeout_seconds: opts.solver_timeout_ms as f64 / 1000.0,
            timeout_seconds: opts.timeout.map(|t| t.as_secs_f64()),
            families: ran.clone(),
            select: opts.select.patterns().to_vec(),
            policy: opts.policy,
        },
        verdict: match Certificate::overall(&out.obligations, &ran) {
            Overall::Certified if !opts.select.is_all() => Overall::Inconclusive,
            v => v,
        },
        obligations: out.obligations,
        findings: out.findings,
        warnings: out.warnings,
        root_causes,
        shard: opts.shard.map(|sh| shard::record(sh, opts.simulation_runs as u64, out.campaigns, out.simulation)),
    };
    Verification { certificate, files: out.files, timings, remedy_time }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_families_run_in_the_certificate_s_order() {
        let order: Vec<Family> = FAMILIES.iter().map(|(f, _)| *f).collect();
        assert_eq!(order, Family::ALL.to_vec());
    }
}
