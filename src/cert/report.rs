//! The readable report: report.md and a self-contained report.html.
//!
//! Deterministic (no timings: those go to the summary only), obligations
//! first as a table with verdicts, then one section per finding.

use std::fmt::Write;

use super::model::{Certificate, Verdict};
use crate::plan::Plan;

fn mark(v: Verdict) -> &'static str {
    match v {
        Verdict::Holds | Verdict::Proved => "PASS",
        Verdict::Statistical => "BOUND",
        Verdict::Refuted => "FAIL",
        Verdict::Inconclusive => "OPEN",
    }
}

pub fn markdown(c: &Certificate, plan: &Plan) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# swarmcheck report: {}\n", plan.name);
    let _ = writeln!(
        s,
        "Verdict: **{:?}**. Plan SHA-256 `{}`; swarmcheck {}; seed {}; families run: {}.\n",
        c.verdict,
        c.plan.sha256,
        c.tool.version,
        c.settings.seed,
        c.settings.families.join(", ")
    );
    for w in &c.warnings {
        let _ = writeln!(s, "> warning: {w}\n");
    }
    let _ = writeln!(s, "| | obligation | verdict | claim |\n|---|---|---|---|");
    for o in &c.obligations {
        let _ = writeln!(s, "| {} | `{}` | {} | {} |", mark(o.verdict), o.id, o.verdict.as_str(), o.claim.replace('|', "\\|"));
    }
    let _ = writeln!(s);
    for o in c.obligations.iter().filter(|o| matches!(o.verdict, Verdict::Refuted | Verdict::Inconclusive)) {
        let _ = writeln!(s, "## {} `{}`\n", o.verdict.as_str(), o.id);
        let _ = writeln!(s, "Claim: {}\n", o.claim);
        if let Some(r) = &o.reason {
            let _ = writeln!(s, "Reason: {r}\n");
        }
        let _ = writeln!(s, "Method: {}\n", o.method.algorithm);
        let _ = writeln!(s, "```json\n{}\n```\n", serde_json::to_string_pretty(&o.evidence).unwrap_or_default());
    }
    s
}

pub fn html(c: &Certificate, plan: &Plan) -> String {
    let md = markdown(c, plan);
    let esc = md.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;");
    format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>swarmcheck: {}</title></head><body><pre>{}</pre></body></html>\n",
        plan.name, esc
    )
}
