//! The certification policy: `certified` never rests on a handful of
//! samples. Weak statistical evidence is inconclusive with the reason and the
//! number of trials that would do; the default settings certify the repaired
//! example; recheck refuses a statistical verdict above the certificate's own
//! threshold.

use crate::common;

use swarmcheck::cert::model::{trials_needed, Overall, Policy, StopKind, Verdict};
use swarmcheck::verify::Options;

#[test]
fn ten_samples_and_one_run_are_too_weak_to_certify() {
    let (_, plan) = common::load_file(&common::spec_path("paper-example-2-repaired"));
    let opts = Options { samples: 10, simulation_runs: 1, ..Options::default() };
    let v = common::verify_plan(&plan, &opts);
    assert_eq!(v.certificate.verdict, Overall::Inconclusive);
    let weak: Vec<_> =
        v.certificate.obligations.iter().filter(|o| o.reason.as_ref().is_some_and(|r| r.kind == StopKind::EvidenceTooWeak)).collect();
    assert!(weak.iter().any(|o| o.id.to_string().contains("/sampled/")), "no sampled check was gated");
    assert!(weak.iter().any(|o| o.id.to_string().starts_with("simulation/")), "no simulation check was gated");
    for o in &weak {
        assert_eq!(o.verdict, Verdict::Inconclusive);
        let m = &o.reason.as_ref().unwrap().message;
        assert!(m.starts_with("evidence too weak: bound") && m.contains("> threshold") && m.contains("would do"), "{}: {m}", o.id);
    }
    let sampled = weak.iter().find(|o| o.id.to_string().contains("/sampled/")).unwrap();
    assert!(sampled.reason.as_ref().unwrap().message.contains("4603 failure-free trials would do"), "{:?}", sampled.reason);
    assert_eq!(v.certificate.settings.policy, Policy::default());
}

#[test]
fn the_default_settings_certify_the_repaired_example() {
    // The shipped certificate is what the current code writes (tests/integration/shipped_outputs.rs).
    let text = std::fs::read_to_string("reports/paper-example-2-repaired/certificate.json").unwrap();
    let c: swarmcheck::cert::model::Certificate = serde_json::from_str(&text).unwrap();
    assert_eq!(c.verdict, Overall::Certified);
    assert_eq!(c.settings.policy, Policy::default());
    assert!(c.obligations.iter().any(|o| o.verdict == Verdict::Statistical));
}

#[test]
fn trials_needed_is_the_closed_form() {
    assert_eq!(trials_needed(1e-3, 0.99), 4603);
    assert_eq!(trials_needed(0.25, 0.99), 17);
    // At that many failure-free trials the bound meets the threshold, one fewer does not.
    for (t, c) in [(1e-3, 0.99), (0.25, 0.99), (0.01, 0.95)] {
        let n = trials_needed(t, c);
        let bound = |n: u64| swarmcheck::barrier::clopper_pearson_upper(0, n, c);
        assert!(bound(n) <= t * (1.0 + 1e-9) && bound(n - 1) > t, "{t} {c}: {n}");
    }
}
