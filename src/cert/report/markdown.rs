//! report.md: the summary table, a section per obligation that is not
//! simply established, and what passed.

use std::fmt::Write;

use super::view::{EvidenceView, StatView};
use super::{
    detailed, findings_heading, group_columns, lasso_shape, limits_line, mark, method_line, num, overall_word, place_of, place_text,
    policy_line, read_lasso_against, repair_sentence, shard_line, why, MethodRef, Methods,
};
use crate::cert::evidence::{LassoRecord, Repair};
use crate::cert::model::{Certificate, Obligation, RootCause, Verdict};
use crate::plan::Plan;

fn md_cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

pub fn markdown(c: &Certificate, plan: &Plan) -> String {
    let mut s = String::new();
    let st = &c.settings;
    let _ = writeln!(s, "# swarmcheck report: {}\n", plan.name);
    let _ = writeln!(s, "**Verdict: {}**\n", overall_word(c.verdict).to_uppercase());
    let _ = writeln!(s, "- plan: `{}` (certificate names `{}`), SHA-256 `{}`", plan.name, c.plan.name, c.plan.sha256);
    let _ = writeln!(s, "- tool: {} {}", c.tool.name, c.tool.version);
    let _ = writeln!(
        s,
        "- settings: seed {}, samples {}, confidence {}, max states {}, families {}",
        st.seed,
        st.samples,
        num(st.confidence),
        st.max_states,
        st.families.iter().map(|f| f.name()).collect::<Vec<_>>().join(", ")
    );
    let _ = writeln!(s, "- limits: {}", limits_line(st));
    let _ = writeln!(s, "- certification policy: {}\n", policy_line(&st.policy));
    if let Some(line) = shard_line(c) {
        let _ = writeln!(s, "> {line}\n");
    }
    for line in c.tolerance_lines() {
        let _ = writeln!(s, "> Tolerances, {line}.\n");
    }
    if !c.root_causes.is_empty() {
        let _ = writeln!(s, "## Root causes\n");
        let _ = writeln!(s, "Every refuted or inconclusive obligation is explained by one of these, most upstream first.\n");
        for (k, cause) in c.root_causes.iter().enumerate() {
            let _ = writeln!(s, "{}. **{}**", k + 1, cause.summary);
            let _ = writeln!(s, "   - Remedy: {}", cause.remedy);
            let _ = writeln!(s, "   - In the plan: `{}`; explained here: [{}]({})", cause.plan_path, cause.kind, cause.docs);
            let ids: Vec<String> = cause.explains.iter().map(|id| format!("`{id}`")).collect();
            let _ = writeln!(s, "   - Explains: {}", ids.join(", "));
        }
        let _ = writeln!(s);
    } else {
        // A certificate without causes (written by hand or by an older version): the failing ids.
        for (v, word) in [(Verdict::Refuted, "Refuted"), (Verdict::Inconclusive, "Inconclusive")] {
            let ids: Vec<String> = c.obligations.iter().filter(|o| o.verdict == v).map(|o| format!("`{}`", o.id)).collect();
            if !ids.is_empty() {
                let _ = writeln!(s, "**{word}:** {}\n", ids.join(", "));
            }
        }
    }
    for w in &c.warnings {
        let _ = writeln!(s, "> warning: {}\n", w);
    }
    let _ = writeln!(s, "## Summary\n");
    let _ = writeln!(s, "| | obligation | verdict | claim |\n|---|---|---|---|");
    for o in &c.obligations {
        let _ = writeln!(s, "| {} | `{}` | {} | {} |", mark(o.verdict), o.id, o.verdict.as_str(), md_cell(&o.claim));
    }
    let _ = writeln!(s);
    let methods = Methods::of(c.obligations.iter().filter(|o| detailed(o)).chain(&c.findings));
    for o in c.obligations.iter().filter(|o| detailed(o)) {
        md_section(&mut s, o, plan, c.cause_of(&o.id), &methods);
    }
    if !c.findings.is_empty() {
        let (title, note) = findings_heading(c);
        let _ = writeln!(s, "## {title}\n\n{note}\n");
        for o in &c.findings {
            md_section(&mut s, o, plan, None, &methods);
        }
    }
    let passed: Vec<&Obligation> = c.obligations.iter().filter(|o| matches!(o.verdict, Verdict::Holds | Verdict::Proved)).collect();
    let _ = writeln!(s, "## What passed\n");
    if passed.is_empty() {
        let _ = writeln!(s, "Nothing was established exhaustively or proved.\n");
    }
    for o in passed {
        let _ = writeln!(s, "- `{}` {}: {}", o.id, o.verdict.as_str(), method_line(o));
    }
    if !methods.all().is_empty() {
        let _ = writeln!(s, "\n## Methods\n\nThe accounts the sections above refer to, each written once.\n");
        for (k, m) in methods.all().iter().enumerate() {
            let _ = writeln!(s, "### Method {}\n\n{m}\n", k + 1);
        }
    }
    s
}

fn md_section(s: &mut String, o: &Obligation, plan: &Plan, cause: Option<(usize, &RootCause)>, methods: &Methods) {
    let e = EvidenceView::of(&o.evidence);
    let _ = writeln!(s, "## {} `{}`\n", o.verdict.as_str().to_uppercase(), o.id);
    let _ = writeln!(s, "**Claim:** `{}`\n", o.claim.replace('`', "'"));
    if let Some((k, cause)) = cause {
        let _ = writeln!(s, "**Cause {k}:** {} Remedy: {}\n", cause.summary, cause.remedy);
    }
    if o.verdict != Verdict::Statistical {
        let _ = writeln!(s, "**Why:** {}\n", why(o, &e));
    }
    match methods.refer(o) {
        MethodRef::Full(line) => {
            let _ = writeln!(s, "**Method:** {line}\n");
        }
        MethodRef::Shared { head, number } => {
            let _ = writeln!(s, "**Method:** {head}; the full account is [method {number}](#method-{number}).\n");
        }
    }
    if let Some(l) = &e.lasso {
        md_lasso(s, o, plan, l, e.replayed);
    }
    if let Some(smt) = e.smt {
        let _ = writeln!(s, "**Solver answer:** {} (script `{}`)\n", e.smt_word(), smt.script);
        if let Some(model) = e.smt_model() {
            let _ = writeln!(s, "| variable | value |\n|---|---|");
            for (k, v) in model {
                let _ = writeln!(s, "| `{}` | {} |", md_cell(k), md_cell(v));
            }
            let _ = writeln!(s);
        }
    }
    if let Some(st) = &e.stat {
        md_stat(s, st);
    }
    if let Some(r) = e.repair {
        md_repair(s, r);
    }
    if !e.details.is_empty() {
        let _ = writeln!(s, "Evidence:\n");
        for (k, v) in &e.details {
            let _ = writeln!(s, "- {k}: {}", md_cell(v));
        }
        let _ = writeln!(s);
    }
    if !o.files.is_empty() {
        let _ = writeln!(s, "Files: {}\n", o.files.iter().map(|f| format!("`{f}`")).collect::<Vec<_>>().join(", "));
    }
}

fn md_lasso(s: &mut String, o: &Obligation, plan: &Plan, l: &LassoRecord, replayed: Option<bool>) {
    let cols = group_columns(plan, &o.id, l);
    let reading = read_lasso_against(&o.claim, l);
    let _ = writeln!(
        s,
        "**Counterexample:** {}{}:\n",
        lasso_shape(l),
        match replayed {
            Some(true) => "; replayed against the plan semantics",
            Some(false) => "; NOT confirmed by replay",
            None => "",
        }
    );
    let _ = write!(s, "| step | what moved |");
    for g in &cols {
        let _ = write!(s, " {} |", md_cell(g));
    }
    let _ = writeln!(s, " true propositions |");
    let _ = writeln!(s, "|---|---|{}---|", "---|".repeat(cols.len()));
    for (i, st) in l.states().enumerate() {
        let mut label = i.to_string();
        if i == l.prefix.len() {
            label.push_str(" (cycle starts)");
        }
        if reading.bad_steps.contains(&i) {
            label.push_str(" **violates**");
        }
        let _ = write!(s, "| {} | {} |", label, md_cell(st.moved.as_deref().unwrap_or("(start)")));
        for g in &cols {
            let cell = place_of(st, g).map(place_text).unwrap_or_else(|| "-".into());
            let _ = write!(s, " {} |", md_cell(&cell));
        }
        let _ = writeln!(s, " {} |", md_cell(&st.true_props.join(", ")));
    }
    if !l.cycle.is_empty() {
        let _ = writeln!(s, "| ... | back to step {} and repeat forever |{} |", l.prefix.len(), " |".repeat(cols.len()));
    }
    let _ = writeln!(s);
}

fn md_stat(s: &mut String, st: &StatView) {
    let _ = writeln!(
        s,
        "**Statistics:** {} failures in {} {}; failure probability <= {} at confidence {}.\n",
        st.failures,
        st.trials,
        st.unit,
        num(st.upper_bound),
        num(st.confidence)
    );
    if let Some(w) = st.margins() {
        let _ = writeln!(s, "Smallest margins: {w}\n");
    }
}

fn md_repair(s: &mut String, r: &Repair) {
    let _ = writeln!(s, "**{}**\n", repair_sentence(r));
    if let Repair::Found { runs, original_runs, .. } = r {
        let _ = writeln!(s, "Corrected runs:\n\n| group | run in the plan | corrected run |\n|---|---|---|");
        for (g, run) in runs {
            let was = original_runs.get(g).map(|w| format!("`{w}`")).unwrap_or_default();
            let _ = writeln!(s, "| {} | {} | `{}` |", md_cell(g), was, run);
        }
        let _ = writeln!(s);
    }
}
