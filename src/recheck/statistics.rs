//! Re-checks statistical evidence: the Clopper-Pearson bound (Clopper and
//! Pearson, Biometrika 26, 1934) re-implemented by bisection on the binomial
//! tail and recomputed from the counts; a sampled check can only be
//! statistical (no failure, some trials), refuted or inconclusive.

use super::RecheckOutcome;
use crate::cert::evidence::Evidence;
use crate::cert::model::{Obligation, Policy, Verdict};

/// Clopper-Pearson upper bound, re-implemented: the p with
/// P[Binomial(n, p) <= k] = 1 - confidence, by bisection on the binomial tail.
pub fn clopper_pearson_upper(k: u64, n: u64, confidence: f64) -> f64 {
    if n == 0 {
        return 1.0;
    }
    if k >= n {
        return 1.0;
    }
    let alpha = 1.0 - confidence;
    let cdf = |p: f64| -> f64 {
        // sum_{i<=k} C(n,i) p^i (1-p)^(n-i), in logs
        let ln = |x: f64| x.ln();
        let mut total = 0.0;
        let mut log_c = 0.0; // ln C(n, 0)
        for i in 0..=k {
            if i > 0 {
                log_c += ln((n - i + 1) as f64) - ln(i as f64);
            }
            total += (log_c + i as f64 * ln(p) + (n - i) as f64 * (1.0 - p).ln()).exp();
        }
        total
    };
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..200 {
        let mid = (lo + hi) / 2.0;
        if cdf(mid) > alpha {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// Recomputes the bound of a statistical obligation from its counts, and
/// checks that its verdict is one samples can give. `None` for evidence
/// without a bound.
pub(super) fn statistics(o: &Obligation, policy: &Policy) -> Option<RecheckOutcome> {
    let b = o.evidence.bound()?;
    let (n, k, conf, ub) = (b.trials, b.failures, b.confidence, b.upper_bound);
    // The trials must be the ones the evidence counts elsewhere.
    let consistent = match &o.evidence {
        Evidence::Simulation(e) => n == e.runs,
        Evidence::Sampled(e) => n <= e.samples && k == e.failures + e.undecided,
        Evidence::DeadlockPrecondition(e) => n <= e.samples,
        _ => true,
    };
    if !consistent {
        return Some(RecheckOutcome::Failed(format!(
            "the bound is over {n} trials with {k} failures, which the evidence's counts do not give"
        )));
    }
    if let Evidence::Sampled(e) = &o.evidence {
        if let Some(bad) = strata_disagree(e) {
            return Some(RecheckOutcome::Failed(bad));
        }
    }
    if let Evidence::Simulation(e) = &o.evidence {
        if let Some(bad) = stalls_disagree(e) {
            return Some(RecheckOutcome::Failed(bad));
        }
    }
    let mine = clopper_pearson_upper(k, n, conf);
    if (mine - ub).abs() > 1e-6 * mine.max(1e-3) {
        return Some(RecheckOutcome::Failed(format!(
            "the Clopper-Pearson bound for {k} failures in {n} at {conf} is {mine:.9}, the certificate says {ub}"
        )));
    }
    if !matches!(o.verdict, Verdict::Statistical | Verdict::Refuted | Verdict::Inconclusive) {
        return Some(RecheckOutcome::Failed(format!(
            "a sampled check cannot be {}: samples bound a probability, they prove nothing",
            o.verdict.as_str()
        )));
    }
    let threshold = policy.threshold_for(&o.id);
    if o.verdict == Verdict::Statistical && !(mine <= threshold * (1.0 + 1e-9)) {
        return Some(RecheckOutcome::Failed(format!(
            "statistical with a bound of {mine:.6}, above the certificate's own threshold {threshold}: the evidence is too weak to count"
        )));
    }
    if o.verdict == Verdict::Statistical && (k > 0 || n == 0) {
        return Some(RecheckOutcome::Failed(format!("{k} failures in {n} samples, but the verdict is statistical")));
    }
    Some(RecheckOutcome::Confirmed(format!("bound {mine:.6} for {k} failures in {n} samples recomputed")))
}

/// The sampling strata, as docs/certificate-format.md states them: name and
/// share of the sample numbers.
const STRATA: [(&str, f64); 4] = [("uniform", 0.5), ("walls-and-doorways", 0.2), ("region-edges", 0.15), ("contact", 0.15)];

/// The strata of a sampled check must be the stated ones, add up to its
/// counts, and carry the bounds their own counts give.
fn strata_disagree(e: &crate::cert::evidence::SampledEvidence) -> Option<String> {
    if e.strata.is_empty() {
        return None;
    }
    let names: Vec<(&str, f64)> = e.strata.iter().map(|s| (s.stratum.as_str(), s.share)).collect();
    if names != STRATA {
        return Some(format!("the strata {names:?} are not the stated ones {STRATA:?}"));
    }
    let sum = |f: fn(&crate::cert::evidence::StratumEvidence) -> u64| e.strata.iter().map(|s| u128::from(f(s))).sum::<u128>();
    let (samples, placement, failures, undecided) =
        (sum(|s| s.samples), sum(|s| s.placement_failures), sum(|s| s.failures), sum(|s| s.undecided));
    let whole = (u128::from(e.samples), u128::from(e.placement_failures), u128::from(e.failures), u128::from(e.undecided));
    if (samples, placement, failures, undecided) != whole {
        return Some(format!(
            "the strata count {samples} samples, {placement} not placed, {failures} failures and {undecided} undecided; the check says {}, {}, {} and {}",
            e.samples, e.placement_failures, e.failures, e.undecided
        ));
    }
    for s in &e.strata {
        let b = &s.bound;
        let counted = u128::from(s.failures) + u128::from(s.undecided);
        if u128::from(b.failures) != counted || b.failures > b.trials || b.trials > s.samples.saturating_sub(s.placement_failures) {
            return Some(format!(
                "stratum {}: a bound over {} trials with {} failures, which its counts do not give",
                s.stratum, b.trials, b.failures
            ));
        }
        if b.confidence != e.bound.confidence {
            return Some(format!("stratum {}: confidence {}, the check's is {}", s.stratum, b.confidence, e.bound.confidence));
        }
        let mine = clopper_pearson_upper(b.failures, b.trials, b.confidence);
        if (mine - b.upper_bound).abs() > 1e-6 * mine.max(1e-3) {
            return Some(format!(
                "stratum {}: the Clopper-Pearson bound for {} failures in {} is {mine:.9}, the certificate says {}",
                s.stratum, b.failures, b.trials, b.upper_bound
            ));
        }
    }
    None
}

/// The stall classes of `progress` against the runs: each class counts at
/// least one failing run and at most the runs, all together at most the
/// runs, no class twice, the first run among the runs, a recurrent class
/// alone, and the counterexample's stall among them.
fn stalls_disagree(e: &crate::cert::evidence::SimulationEvidence) -> Option<String> {
    if e.stalls.is_empty() {
        return None;
    }
    let total: u64 = e.stalls.iter().map(|t| t.runs).sum();
    if total > e.runs || e.stalls.iter().any(|t| t.runs == 0 || t.first_run >= e.runs) {
        return Some(format!("the stall classes count {total} runs of {}, or a class counts none", e.runs));
    }
    let mut classes: Vec<_> = e.stalls.iter().map(|t| t.class).collect();
    classes.sort();
    classes.dedup();
    if classes.len() != e.stalls.len() {
        return Some("a stall class is listed twice".into());
    }
    if e.stalls.len() > 1 && e.stalls.iter().any(|t| t.recurrent) {
        return Some("a class is recurrent (every failing run) while another class has failing runs too".into());
    }
    match e.counterexample.as_ref().and_then(|c| c.stall.as_ref()) {
        Some(s) if !e.stalls.iter().any(|t| t.class == s.class) => {
            Some("the counterexample's stall class is not among the classes counted".into())
        }
        _ => None,
    }
}
