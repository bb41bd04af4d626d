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
