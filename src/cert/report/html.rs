//! report.html: the same sections as report.md with the workspace drawn
//! (see `svg`), self-contained (inline CSS and SVG, no links).

use std::fmt::Write;

use super::svg::{svg_configuration, svg_coverage, svg_doorway_clear, svg_step, svg_workspace, GROUP_COLORS};
use super::view::{EvidenceView, StatView};
use super::{
    anchor, detailed, findings_heading, group_columns, lasso_shape, limits_line, method_line, num, overall_word, place_of, place_text,
    policy_line, read_lasso_against, repair_sentence, shard_line, why, MethodRef, Methods,
};
use crate::cert::evidence::{BarrierCounterexample, Evidence, LassoRecord, Repair, SmtEvidence};
use crate::cert::markup::html_escape as esc;
use crate::cert::model::{Certificate, Obligation, RootCause, Verdict};
use crate::geom::Vec2;
use crate::ids::{GeometryClaim, ObligationId};
use crate::plan::Plan;

/// Escapes `s` and turns `code` spans (as written in the shared sentences) into `<code>`.
fn code_spans(s: &str) -> String {
    let parts: Vec<&str> = s.split('`').collect();
    if parts.len().is_multiple_of(2) {
        return esc(s);
    }
    parts.iter().enumerate().map(|(i, p)| if i % 2 == 1 { format!("<code>{}</code>", esc(p)) } else { esc(p) }).collect()
}

fn badge(v: Verdict) -> String {
    format!("<span class=\"badge v-{}\">{}</span>", v.as_str(), v.as_str())
}

/// Plan coordinates to SVG pixels (y up in the plan, down in SVG).
const CSS: &str = "body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;margin:24px;color:#222;max-width:1150px}\
h1{margin-bottom:4px}h2{border-bottom:1px solid #ddd;padding-bottom:4px;margin-top:32px}\
table{border-collapse:collapse;margin:8px 0}td,th{border:1px solid #ccc;padding:3px 8px;text-align:left;vertical-align:top;font-size:14px}\
th{background:#f3f3f3}code{background:#f4f4f4;padding:1px 4px;border-radius:3px}pre{background:#f6f6f6;padding:8px;overflow:auto}\
.badge{display:inline-block;padding:1px 8px;border-radius:10px;color:#fff;font-weight:bold;font-size:13px}\
.v-holds,.v-proved,.v-certified{background:#2e7d32}.v-statistical{background:#1565c0}.v-refuted{background:#c62828}.v-inconclusive{background:#ef8f00}\
.big{font-size:18px;padding:3px 14px}.why{background:#fff4f4;border-left:4px solid #c62828;padding:6px 10px}\
.fix{background:#f1f8f1;border-left:4px solid #2e7d32;padding:6px 10px}.open{background:#fff8e6;border-left:4px solid #ef8f00;padding:6px 10px}\
.strip{display:flex;flex-wrap:wrap;gap:8px;align-items:flex-start}figure{margin:0;border:1px solid #ddd;padding:4px;background:#fff}\
figure.cyc{border-color:#1565c0}figure.cexfig figcaption{max-width:600px}figure.bad{border:2px solid #c62828}figcaption{font-size:12px;max-width:190px}\
.loop{align-self:center;font-size:13px;color:#1565c0;max-width:120px}.legend span{display:inline-block;margin-right:14px}\
.sw{display:inline-block;width:12px;height:12px;margin-right:4px;vertical-align:middle;border-radius:2px}\
tr.bad td{background:#fdecea}td.id{white-space:nowrap}tr.cycstart td{border-top:3px solid #1565c0}.muted{color:#666;font-size:13px}";

pub fn html(c: &Certificate, plan: &Plan) -> String {
    html_with(c, plan, &[], &[])
}

/// As [`html`], drawing the first configuration of every barrier
/// infeasibility counterexample among `counterexamples` (path relative to
/// the output root, document) on the workspace.
pub fn html_with(c: &Certificate, plan: &Plan, counterexamples: &[(String, BarrierCounterexample)], runs: &[(String, String)]) -> String {
    let goals = crate::workspace::goals(plan);
    let drawing = |o: &Obligation| -> Option<String> {
        let (_, doc) = counterexamples.iter().find(|(path, _)| o.files.contains(path))?;
        let entry = doc.configurations.iter().find(|e| !e.farkas.is_empty() || e.joint_farkas.is_some())?;
        Some(svg_configuration(plan, &goals, entry, plan.robots.safety_distance))
    };
    let mut s = String::new();
    html_head(&mut s, c, plan);
    if !c.root_causes.is_empty() {
        root_causes(&mut s, c, &|o| {
            drawing(o).or_else(|| runs.iter().find(|(path, _)| o.files.contains(path)).map(|(_, svg)| svg.clone()))
        });
    } else {
        failing_ids(&mut s, c);
    }
    html_settings(&mut s, c, plan);
    summary_table(&mut s, c);
    let _ = writeln!(
        s,
        "<h2>Workspace</h2>\n<p class=\"muted\">Regions (labelled at their goal, goals as red crosses), walls as thick dark lines, discs in grey{}.</p>",
        if plan.roadmap.is_some() { ", the roadmap dashed in blue" } else { "" }
    );
    s.push_str(&svg_workspace(plan, &goals));
    s.push('\n');
    let methods = Methods::of(c.obligations.iter().filter(|o| detailed(o)).chain(&c.findings));
    for (k, o) in c.obligations.iter().enumerate().filter(|(_, o)| detailed(o)) {
        html_section(&mut s, o, plan, &goals, k, c.cause_of(&o.id), &methods);
        obligation_figures(&mut s, o, drawing(o), runs);
    }
    if !c.findings.is_empty() {
        findings(&mut s, c, plan, &goals, &methods);
    }
    what_passed(&mut s, c);
    if !methods.all().is_empty() {
        s.push_str("<h2>Methods</h2>\n<p class=\"muted\">The accounts the sections above refer to, each written once.</p>\n");
        for (k, m) in methods.all().iter().enumerate() {
            let _ = writeln!(s, "<p id=\"method-{}\"><b>Method {}.</b> {}</p>", k + 1, k + 1, esc(m));
        }
    }
    s.push_str("</body></html>\n");
    s
}

/// The document's head, the title and verdict, and the tolerance lines.
fn html_head(s: &mut String, c: &Certificate, plan: &Plan) {
    let _ = write!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>swarmcheck: {}</title><style>{CSS}</style></head><body>\n",
        esc(&plan.name)
    );
    let ov = overall_word(c.verdict);
    let _ = writeln!(s, "<h1>swarmcheck report: {}</h1>", esc(&plan.name));
    let _ = writeln!(s, "<p>Verdict: <span class=\"badge big v-{ov}\">{}</span></p>", ov.to_uppercase());
    for line in c.tolerance_lines() {
        let _ = writeln!(s, "<p class=\"muted\">Tolerances, {}.</p>", esc(&line));
    }
}

/// For a certificate without causes (written by hand or by an older
/// version): the refuted and the inconclusive ids, linked to their sections.
fn failing_ids(s: &mut String, c: &Certificate) {
    for (v, word) in [(Verdict::Refuted, "Refuted"), (Verdict::Inconclusive, "Inconclusive")] {
        let ids: Vec<String> = c
            .obligations
            .iter()
            .filter(|o| o.verdict == v)
            .map(|o| format!("<a href=\"#{}\"><code>{}</code></a>", anchor(&o.id), esc(&o.id.to_string())))
            .collect();
        if !ids.is_empty() {
            let _ = writeln!(s, "<p><b>{word}:</b> {}</p>", ids.join(", "));
        }
    }
}

/// The plan, the tool and the run's settings, limits and policy, the
/// shard's scope and the warnings.
fn html_settings(s: &mut String, c: &Certificate, plan: &Plan) {
    let st = &c.settings;
    let _ = writeln!(
        s,
        "<p class=\"muted\">plan <code>{}</code> (certificate names <code>{}</code>), SHA-256 <code>{}</code><br>{} {}; seed {}, samples {}, confidence {}, max states {}, families {}</p>",
        esc(&plan.name),
        esc(&c.plan.name),
        esc(&c.plan.sha256),
        esc(&c.tool.name),
        esc(&c.tool.version),
        st.seed,
        st.samples,
        num(st.confidence),
        st.max_states,
        esc(&st.families.iter().map(|f| f.name()).collect::<Vec<_>>().join(", "))
    );
    let _ = writeln!(s, "<p class=\"muted\">Limits: {}</p>", esc(&limits_line(st)));
    let _ = writeln!(s, "<p class=\"muted\">Certification policy: {}</p>", esc(&policy_line(&st.policy)));
    if let Some(line) = shard_line(c) {
        let _ = writeln!(s, "<p><strong>{}</strong></p>", esc(&line));
    }
    for w in &c.warnings {
        let _ = writeln!(s, "<p class=\"open\">warning: {}</p>", esc(w));
    }
}

/// The summary table: every obligation's verdict, id (linked when it has a section) and claim.
fn summary_table(s: &mut String, c: &Certificate) {
    let _ = writeln!(s, "<h2>Summary</h2>\n<table><tr><th>verdict</th><th>obligation</th><th>claim</th></tr>");
    for o in &c.obligations {
        let idc = if detailed(o) {
            format!("<a href=\"#{}\"><code>{}</code></a>", anchor(&o.id), esc(&o.id.to_string()))
        } else {
            format!("<code>{}</code>", esc(&o.id.to_string()))
        };
        let _ = writeln!(s, "<tr><td>{}</td><td class=\"id\">{idc}</td><td>{}</td></tr>", badge(o.verdict), esc(&o.claim));
    }
    s.push_str("</table>\n");
}

/// Below an obligation's section: its counterexample configuration's
/// drawing (`drawing`), then the drawings of its simulated runs among `runs`.
fn obligation_figures(s: &mut String, o: &Obligation, drawing: Option<String>, runs: &[(String, String)]) {
    if let Some(svg) = drawing {
        let _ = writeln!(
            s,
            "<figure class=\"cexfig\">{svg}<figcaption>The first listed configuration with an infeasibility certificate, in the plan's coordinates: robots in their group's colour with their inputs (arrows: one second of motion), obstacles as black squares with their D_s disc, the certified robots ringed at D_s, and a dashed red line from each of them to every object whose row the certificate combines (a wall's or region edge's closest point, a disc, an obstacle, a neighbour).</figcaption></figure>"
        );
    }
    for (path, svg) in runs.iter().filter(|(path, _)| o.files.contains(path)) {
        let caption = if path.ends_with("-barriers.svg") {
            "The same run at the moments its barrier rounds completed: every robot in its group's colour, dynamic obstacles as black squares."
        } else {
            "A simulated run, in the plan's coordinates: every robot's path in its group's colour (dot: where it started, ring: where it ended), dynamic obstacles' paths dashed, the run's closest approach ringed in red."
        };
        let _ = writeln!(s, "<figure class=\"runfig\">{svg}<figcaption>{caption}</figcaption></figure>");
    }
}

/// The findings' heading and sections, each with its drawing (the floor in
/// no region, a region's crowded doorways) when it has one.
fn findings(s: &mut String, c: &Certificate, plan: &Plan, goals: &[Vec2], methods: &Methods) {
    let (title, note) = findings_heading(c);
    let _ = writeln!(s, "<h2>{title}</h2>\n<p class=\"muted\">{}</p>", esc(&note));
    for (k, o) in c.findings.iter().enumerate() {
        html_section(s, o, plan, goals, c.obligations.len() + k, None, methods);
        if let Evidence::Coverage(ev) = &o.evidence {
            let _ = writeln!(
                s,
                "<figure class=\"cexfig\">{}<figcaption>Hatched: floor in no region, which robots never enter. Orange: where a region robots use faces it (a virtual wall: robots keep D_s from it).</figcaption></figure>",
                svg_coverage(plan, goals, ev)
            );
        }
        if let (Evidence::DoorwayClear(ev), ObligationId::Geometry(GeometryClaim::DoorwayClear { region })) = (&o.evidence, &o.id) {
            let _ = writeln!(
                s,
                "<figure class=\"cexfig\">{}<figcaption>Outlined in red: {}. Orange: doorways other groups cross. Red dots: where robots stand too close to one, each ringed by the distance it should keep (D_s plus the stopping distance). A dashed outline: groups wait at a barrier in this region while others pass through.</figcaption></figure>",
                svg_doorway_clear(plan, goals, region, ev),
                esc(region)
            );
        }
    }
}

/// "What passed": the obligations that hold or are proved, each with its method.
fn what_passed(s: &mut String, c: &Certificate) {
    let passed: Vec<&Obligation> = c.obligations.iter().filter(|o| matches!(o.verdict, Verdict::Holds | Verdict::Proved)).collect();
    s.push_str("<h2>What passed</h2>\n");
    if passed.is_empty() {
        s.push_str("<p>Nothing was established exhaustively or proved.</p>\n");
    } else {
        s.push_str("<ul>\n");
        for o in passed {
            let _ = writeln!(s, "<li>{} <code>{}</code>: {}</li>", badge(o.verdict), esc(&o.id.to_string()), esc(&method_line(o)));
        }
        s.push_str("</ul>\n");
    }
}

/// The first screen: each root cause with its remedy and the obligations it
/// explains, then the one drawing of the first cause's first obligation that has one.
fn root_causes(s: &mut String, c: &Certificate, drawing: &dyn Fn(&Obligation) -> Option<String>) {
    s.push_str("<h2>Root causes</h2>\n<p class=\"muted\">Every refuted or inconclusive obligation is explained by one of these, most upstream first.</p>\n<ol class=\"causes\">\n");
    for cause in &c.root_causes {
        let ids: Vec<String> =
            cause.explains.iter().map(|id| format!("<a href=\"#{}\"><code>{}</code></a>", anchor(id), esc(&id.to_string()))).collect();
        let _ = writeln!(
            s,
            "<li><b>{}</b><br>Remedy: {}<br><span class=\"muted\">In the plan: <code>{}</code> · {} (explained in the repository's <code>{}</code>) · explains {}</span></li>",
            code_spans(&cause.summary),
            code_spans(&cause.remedy),
            esc(&cause.plan_path),
            cause.kind,
            esc(&cause.docs),
            ids.join(", ")
        );
    }
    s.push_str("</ol>\n");
    let first = c.root_causes.iter().enumerate().find_map(|(k, cause)| {
        cause.explains.iter().find_map(|id| c.obligations.iter().find(|o| o.id == *id)).and_then(|o| drawing(o).map(|svg| (k + 1, o, svg)))
    });
    if let Some((k, o, svg)) = first {
        let _ = writeln!(
            s,
            "<figure class=\"cexfig\">{svg}<figcaption>Cause {k}, as <a href=\"#{}\"><code>{}</code></a> shows it (its section explains the drawing).</figcaption></figure>",
            anchor(&o.id),
            esc(&o.id.to_string())
        );
    }
}

fn html_section(
    s: &mut String,
    o: &Obligation,
    plan: &Plan,
    goals: &[Vec2],
    k: usize,
    cause: Option<(usize, &RootCause)>,
    methods: &Methods,
) {
    let e = EvidenceView::of(&o.evidence);
    let _ = writeln!(s, "<h2 id=\"{}\">{} <code>{}</code></h2>", anchor(&o.id), badge(o.verdict), esc(&o.id.to_string()));
    let _ = writeln!(s, "<p><b>Claim:</b> <code>{}</code></p>", esc(&o.claim));
    match o.verdict {
        Verdict::Refuted => {
            let _ = writeln!(s, "<p class=\"why\"><b>Why it fails:</b> {}</p>", code_spans(&why(o, &e)));
        }
        Verdict::Inconclusive => {
            let _ = writeln!(s, "<p class=\"open\"><b>Why it is open:</b> {}</p>", code_spans(&why(o, &e)));
        }
        _ => {}
    }
    if let Some((k, cause)) = cause {
        let _ = writeln!(
            s,
            "<p class=\"cause\"><b>Cause {k}:</b> {} <b>Remedy:</b> {}</p>",
            code_spans(&cause.summary),
            code_spans(&cause.remedy)
        );
    }
    match methods.refer(o) {
        MethodRef::Full(line) => {
            let _ = writeln!(s, "<p><b>Method:</b> {}</p>", esc(&line));
        }
        MethodRef::Shared { head, number } => {
            let _ =
                writeln!(s, "<p><b>Method:</b> {}; the full account is <a href=\"#method-{number}\">method {number}</a>.</p>", esc(&head));
        }
    }
    if let Some(r) = e.repair {
        html_repair(s, r);
    }
    if let Some(l) = &e.lasso {
        html_lasso(s, o, plan, goals, l, e.replayed, k);
    }
    if let Some(smt) = e.smt {
        html_smt(s, &e, smt);
    }
    if let Some(st) = &e.stat {
        html_stat(s, st);
    }
    if !e.details.is_empty() {
        s.push_str("<table class=\"details\">");
        for (k, v) in &e.details {
            let _ = write!(s, "<tr><th>{}</th><td>{}</td></tr>", esc(k), esc(v));
        }
        s.push_str("</table>\n");
    }
    if !o.files.is_empty() {
        let f: Vec<String> = o.files.iter().map(|f| format!("<code>{}</code>", esc(f))).collect();
        let _ = writeln!(s, "<p class=\"muted\">Files: {}</p>", f.join(", "));
    }
}

/// The solver's answer, its script, and the model of a `sat` answer.
fn html_smt(s: &mut String, e: &EvidenceView<'_>, smt: &SmtEvidence) {
    let _ = writeln!(s, "<p><b>Solver answer:</b> <code>{}</code> (script <code>{}</code>)</p>", esc(e.smt_word()), esc(&smt.script));
    if let Some(model) = e.smt_model() {
        s.push_str("<table><tr><th>variable</th><th>value</th></tr>");
        for (k, v) in model {
            let _ = write!(s, "<tr><td><code>{}</code></td><td><code>{}</code></td></tr>", esc(k), esc(v));
        }
        s.push_str("</table>\n");
    }
}

/// A statistical obligation's counts, bound and confidence, then its smallest margins.
fn html_stat(s: &mut String, st: &StatView) {
    let _ = writeln!(
        s,
        "<table><tr><th>{}</th><th>failures</th><th>failure probability bound</th><th>confidence</th></tr><tr><td>{}</td><td>{}</td><td>&le; {}</td><td>{}</td></tr></table>",
        st.unit,
        st.trials,
        st.failures,
        num(st.upper_bound),
        num(st.confidence)
    );
    if let Some(w) = st.margins() {
        let _ = writeln!(s, "<p>Smallest margins: {}</p>", esc(&w));
    }
}

fn html_repair(s: &mut String, r: &Repair) {
    let _ = write!(s, "<div class=\"fix\"><p><b>What would fix it:</b> {}</p>", esc(&repair_sentence(r)));
    if let Repair::Found { runs, original_runs, .. } = r {
        s.push_str("<table><tr><th>group</th><th>run in the plan</th><th>corrected run</th></tr>");
        for (g, run) in runs {
            let was = original_runs.get(g).map(String::as_str).unwrap_or("");
            let _ = write!(s, "<tr><td>{}</td><td><code>{}</code></td><td><code>{}</code></td></tr>", esc(g), esc(was), esc(run));
        }
        s.push_str("</table>");
    }
    s.push_str("</div>\n");
}

fn html_lasso(s: &mut String, o: &Obligation, plan: &Plan, goals: &[Vec2], l: &LassoRecord, replayed: Option<bool>, k: usize) {
    let cols = group_columns(plan, &o.id, l);
    let reading = read_lasso_against(&o.claim, l);
    let _ = writeln!(
        s,
        "<p><b>Counterexample run:</b> {}{}.</p>",
        esc(&lasso_shape(l)),
        match replayed {
            Some(true) => "; replayed against the plan semantics",
            Some(false) => "; <b>not</b> confirmed by replay",
            None => "",
        }
    );
    s.push_str("<p class=\"legend\">");
    for (gi, g) in cols.iter().enumerate() {
        let _ =
            write!(s, "<span><span class=\"sw\" style=\"background:{}\"></span>{}</span>", GROUP_COLORS[gi % GROUP_COLORS.len()], esc(g));
    }
    s.push_str("<span class=\"muted\">filled: at; hatched with arrow: moving; hollow dot: waiting</span></p>\n");
    s.push_str("<div class=\"strip\">");
    for (i, st) in l.states().enumerate() {
        let bad = reading.bad_steps.contains(&i);
        let cyc = i >= l.prefix.len();
        let class = match (bad, cyc) {
            (true, _) => " class=\"bad\"",
            (false, true) => " class=\"cyc\"",
            _ => "",
        };
        let _ = write!(s, "<figure{class}>");
        s.push_str(&svg_step(plan, goals, &cols, st, &format!("o{k}s{i}"), bad));
        let _ = write!(
            s,
            "<figcaption><b>step {i}</b>{}{}<br>{}</figcaption></figure>",
            if i == l.prefix.len() { " (cycle starts)" } else { "" },
            if bad { " <b style=\"color:#c62828\">violates</b>" } else { "" },
            esc(st.moved.as_deref().unwrap_or("start"))
        );
    }
    if !l.cycle.is_empty() {
        let _ = write!(s, "<div class=\"loop\">&#8634; back to step {}, forever</div>", l.prefix.len());
    }
    s.push_str("</div>\n<table><tr><th>step</th><th>what moved</th>");
    for g in &cols {
        let _ = write!(s, "<th>{}</th>", esc(g));
    }
    s.push_str("<th>true propositions</th></tr>\n");
    for (i, st) in l.states().enumerate() {
        let mut class = Vec::new();
        if reading.bad_steps.contains(&i) {
            class.push("bad");
        }
        if i == l.prefix.len() && i > 0 {
            class.push("cycstart");
        }
        let cls = if class.is_empty() { String::new() } else { format!(" class=\"{}\"", class.join(" ")) };
        let _ = write!(
            s,
            "<tr{cls}><td>{i}{}</td><td>{}</td>",
            if i == l.prefix.len() { " (cycle starts)" } else { "" },
            esc(st.moved.as_deref().unwrap_or("(start)"))
        );
        for g in &cols {
            let cell = place_of(st, g).map(place_text).unwrap_or_else(|| "-".into());
            let _ = write!(s, "<td>{}</td>", esc(&cell));
        }
        let _ = writeln!(s, "<td>{}</td></tr>", esc(&st.true_props.join(", ")));
    }
    if !l.cycle.is_empty() {
        let _ = writeln!(
            s,
            "<tr><td>&#8634;</td><td colspan=\"{}\">back to step {} and repeat forever</td></tr>",
            cols.len() + 2,
            l.prefix.len()
        );
    }
    s.push_str("</table>\n");
}
