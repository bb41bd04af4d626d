//! `verify(plan, options)`: runs the requested families in the fixed order
//! and assembles the certificate model and the files that go beside it.
//!
//! This is the library's entry point; it does no I/O. Each family module
//! turns one stage's plain results into certificate obligations.

pub mod barrier;
#[cfg(test)]
mod barrier_tests;
pub mod geometry;
pub mod symbolic;
pub mod temporal;

use std::time::{Duration, Instant};

use crate::cert::model::{Certificate, Obligation, Overall, PlanRef, Settings, Tool, Verdict, CERTIFICATE_VERSION};
use crate::plan::Plan;

/// The verification families, in certificate order.
pub const FAMILIES: [&str; 5] = ["geometry", "temporal", "sync", "barrier", "simulation"];

/// Families this build implements; the others are reported as not run.
pub const IMPLEMENTED: [&str; 5] = ["geometry", "temporal", "sync", "barrier", "simulation"];

#[derive(Clone, Debug)]
pub struct Options {
    pub families: Vec<String>,
    pub seed: u64,
    pub samples: u64,
    pub confidence: f64,
    pub max_states: u64,
    /// Randomized closed-loop runs of the simulation family (per plan; every run simulates all teams).
    pub simulation_runs: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            families: FAMILIES.iter().map(|s| s.to_string()).collect(),
            seed: 1,
            samples: 100_000,
            confidence: 0.99,
            max_states: 5_000_000,
            simulation_runs: crate::simulation::DEFAULT_RUNS,
        }
    }
}

/// A file that goes beside the certificate: a path relative to the output root
/// (`proofs/<plan>/...`, `counterexamples/<plan>/...`) and its bytes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OutputFile {
    pub path: String,
    pub contents: String,
}

#[derive(Clone, Debug)]
pub struct Verification {
    pub certificate: Certificate,
    pub files: Vec<OutputFile>,
    /// Wall-clock time per family run (summary and report only; never in the certificate).
    pub timings: Vec<(String, Duration)>,
    /// Requested families this build cannot run yet.
    pub not_run: Vec<String>,
}

/// Puts a family's counterexample files, named bare by the family, under
/// `counterexamples/<plan>/`, in the obligations' `files` too.
fn place_counterexamples(plan: &Plan, obligations: &mut [Obligation], named: Vec<(String, String)>, files: &mut Vec<OutputFile>) {
    let path = |name: &str| format!("counterexamples/{}/{name}", plan.name);
    for ob in obligations.iter_mut() {
        for name in &mut ob.files {
            *name = path(name);
        }
    }
    files.extend(named.into_iter().map(|(name, contents)| OutputFile { path: path(&name), contents }));
}

/// A statistical verdict needs samples: one whose bound rests on no checked
/// sample (every sample unplaceable, or a property conditional on a failed one)
/// says nothing and becomes inconclusive.
fn guard_statistics(o: &mut Obligation) {
    if o.verdict != Verdict::Statistical {
        return;
    }
    let e = &o.evidence;
    let n = e.get("checked").or_else(|| e.get("samples")).or_else(|| e.get("runs")).and_then(|v| v.as_u64());
    if n.unwrap_or(0) == 0 {
        o.verdict = Verdict::Inconclusive;
        o.reason = Some("no sample was checked, so the bound says nothing".into());
    }
}

/// Runs the requested families on a validated plan. `plan_sha256` is the
/// hash of the plan file's bytes (the caller read them).
pub fn verify(plan: &Plan, plan_sha256: &str, opts: &Options) -> Verification {
    verify_with_progress(plan, plan_sha256, opts, &mut |_| {})
}

/// As [`verify`], calling `progress` with each family's name as it starts
/// (the binary shows it on a terminal).
pub fn verify_with_progress(plan: &Plan, plan_sha256: &str, opts: &Options, progress: &mut dyn FnMut(&str)) -> Verification {
    let mut obligations: Vec<Obligation> = Vec::new();
    let mut files = Vec::new();
    let mut timings = Vec::new();
    let mut ran = Vec::new();
    let mut not_run = Vec::new();
    let mut warnings = Vec::new();
    for fam in FAMILIES {
        if !opts.families.iter().any(|f| f == fam) {
            continue;
        }
        if !IMPLEMENTED.contains(&fam) {
            not_run.push(fam.to_string());
            continue;
        }
        progress(fam);
        let t0 = Instant::now();
        match fam {
            "geometry" => obligations.extend(geometry::obligations(plan, opts.max_states)),
            "temporal" | "sync" => {
                let (o, f, w) = temporal::obligations(plan, fam == "temporal", fam == "sync", opts.max_states);
                obligations.extend(o);
                files.extend(f);
                warnings.extend(w);
            }
            "barrier" => {
                let settings = barrier::BarrierSettings { seed: opts.seed, samples: opts.samples, confidence: opts.confidence };
                for (ti, team) in plan.teams.iter().enumerate() {
                    let (o, f) = symbolic::obligations(plan, team);
                    obligations.extend(o);
                    files.extend(f);
                    let reachable = temporal::reachable_occupancies(plan, team, opts.max_states.min(usize::MAX as u64) as usize)
                        .map(|occupancies| barrier::Reachable { occupancies });
                    let (mut o, f) = barrier::barrier_obligations(plan, ti, reachable.as_ref(), &settings);
                    if reachable.is_none() {
                        // Configurations were placed without knowing they are reachable: a
                        // failure there is no counterexample to the plan.
                        for ob in o.iter_mut().filter(|ob| ob.verdict == Verdict::Refuted && ob.evidence.get("script").is_none()) {
                            ob.verdict = Verdict::Inconclusive;
                            ob.reason = Some(format!(
                                "a failure was found, but the reachable occupancies were not computed (more than {} global states), so the configuration is not shown reachable",
                                opts.max_states
                            ));
                        }
                    }
                    place_counterexamples(plan, &mut o, f, &mut files);
                    obligations.extend(o);
                }
            }
            "simulation" => {
                let report = crate::simulation::simulate(plan, opts.seed, opts.simulation_runs);
                for ti in 0..plan.teams.len() {
                    let (mut o, f) = crate::simulation::team_obligations(plan, &report, ti, opts.confidence);
                    place_counterexamples(plan, &mut o, f, &mut files);
                    obligations.extend(o);
                }
            }
            _ => unreachable!("IMPLEMENTED lists only families handled here"),
        }
        timings.push((fam.to_string(), t0.elapsed()));
        ran.push(fam.to_string());
    }
    for o in &mut obligations {
        guard_statistics(o);
    }
    let skipped: Vec<&str> = FAMILIES.iter().copied().filter(|f| !opts.families.iter().any(|g| g == f)).collect();
    if !skipped.is_empty() {
        warnings.push(format!("only some families were run (--only); not established: {}", skipped.join(", ")));
    }
    if !not_run.is_empty() {
        warnings.push(format!(
            "families requested but not built in this version, so nothing about them is established: {}",
            not_run.join(", ")
        ));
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
            families: ran,
        },
        verdict: match Certificate::overall(&obligations) {
            Overall::Certified if !not_run.is_empty() || !skipped.is_empty() => Overall::Inconclusive,
            v => v,
        },
        obligations,
        warnings,
    };
    Verification { certificate, files, timings, not_run }
}
