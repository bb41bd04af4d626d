//! The readable report: report.md and a self-contained report.html.
//!
//! Owns the human rendering of a [`Certificate`]: a summary table with the
//! verdicts first, then one section per refuted, inconclusive or statistical
//! obligation (claim, why, method, evidence, suggested repair), then what
//! passed. The HTML adds inline SVG: the workspace (regions, walls, discs,
//! goals, roadmap), one small workspace per lasso state with the regions each
//! group occupies, and a bar chart of sampled margins.
//!
//! Edge: this module reads evidence as JSON values and never trusts its
//! shape; a shape it does not know is shown as pretty JSON. It does no I/O.
//! Both renderings are deterministic: no time stamps, floats printed with a
//! fixed precision, no external resources (no script, font or image links).

use std::collections::BTreeSet;
use std::fmt::Write;

use serde_json::{Map, Value};

use super::model::{Certificate, Obligation, Overall, Verdict};
use crate::geom::Vec2;
use crate::plan::Plan;

// ---------------------------------------------------------------------------
// Evidence, read from JSON into views the renderers share.

/// Where one group is in a lasso state.
#[derive(Clone, Debug, PartialEq)]
enum Place {
    At { state: String, region: String, waiting: bool },
    Moving { from: String, to: String, regions: (String, String) },
    Unknown(String),
}

#[derive(Clone, Debug)]
struct Step {
    moved: Option<String>,
    groups: Vec<(String, Place)>,
    props: Vec<String>,
}

#[derive(Clone, Debug)]
struct Lasso {
    prefix: Vec<Step>,
    cycle: Vec<Step>,
}

impl Lasso {
    fn steps(&self) -> impl Iterator<Item = (usize, &Step)> {
        self.prefix.iter().chain(self.cycle.iter()).enumerate()
    }
    fn len(&self) -> usize {
        self.prefix.len() + self.cycle.len()
    }
}

#[derive(Clone, Debug, Default)]
struct Repair {
    verified: Option<bool>,
    /// (group, state, region)
    added: Vec<(String, String, String)>,
    runs: Vec<(String, String)>,
    /// The runs as the plan writes them, by group (absent in older certificates).
    original: Vec<(String, String)>,
}

#[derive(Clone, Debug)]
struct Histogram {
    lo: f64,
    hi: f64,
    counts: Vec<u64>,
}

#[derive(Clone, Debug, Default)]
struct Stat {
    samples: Option<u64>,
    failures: Option<u64>,
    confidence: Option<f64>,
    upper_bound: Option<f64>,
    worst: Vec<f64>,
}

#[derive(Clone, Debug, Default)]
struct Smt {
    status: Option<String>,
    script: Option<String>,
    model: Vec<(String, String)>,
    explanation: Option<String>,
}

/// The evidence of one obligation, split into the shapes this module knows
/// and the rest.
#[derive(Clone, Debug, Default)]
struct Evidence {
    lasso: Option<Lasso>,
    replayed: Option<bool>,
    repair: Option<Repair>,
    smt: Option<Smt>,
    stat: Option<Stat>,
    histogram: Option<Histogram>,
    /// Keys this module does not know (or could not read), shown as JSON.
    rest: Option<Value>,
}

fn text_of(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Number(n) => n.as_f64().map(num).unwrap_or_else(|| n.to_string()),
        other => other.to_string(),
    }
}

fn read_place(v: &Value) -> Place {
    let s = |k: &str| v.get(k).and_then(Value::as_str).map(str::to_string);
    if let (Some(state), Some(region)) = (s("at"), s("region")) {
        let waiting = v.get("waiting").and_then(Value::as_bool).unwrap_or(false);
        return Place::At { state, region, waiting };
    }
    let pair = |k: &str| {
        let a = v.get(k)?.as_array()?;
        match a.as_slice() {
            [x, y] => Some((x.as_str()?.to_string(), y.as_str()?.to_string())),
            _ => None,
        }
    };
    if let (Some((from, to)), Some(regions)) = (pair("moving"), pair("regions")) {
        return Place::Moving { from, to, regions };
    }
    Place::Unknown(v.to_string())
}

fn read_step(v: &Value) -> Option<Step> {
    let o = v.as_object()?;
    let moved = o.get("moved").and_then(Value::as_str).map(str::to_string);
    let groups = match o.get("groups")? {
        Value::Object(m) => m.iter().map(|(k, g)| (k.clone(), read_place(g))).collect(),
        _ => return None,
    };
    let props = o.get("true").and_then(Value::as_array).map(|a| a.iter().map(text_of).collect()).unwrap_or_default();
    Some(Step { moved, groups, props })
}

fn read_lasso(v: &Value) -> Option<Lasso> {
    let steps = |k: &str| -> Option<Vec<Step>> { v.get(k)?.as_array()?.iter().map(read_step).collect() };
    Some(Lasso { prefix: steps("prefix")?, cycle: steps("cycle").unwrap_or_default() })
}

fn read_repair(v: &Value) -> Option<Repair> {
    let o = v.as_object()?;
    let added = match o.get("added_sync_points") {
        Some(Value::Array(a)) => a
            .iter()
            .map(|p| {
                let f = |k: &str| p.get(k).map(text_of).unwrap_or_default();
                (f("group"), f("state"), f("region"))
            })
            .collect(),
        _ => Vec::new(),
    };
    let runs = match o.get("runs") {
        Some(Value::Object(m)) => m.iter().map(|(k, r)| (k.clone(), text_of(r))).collect(),
        _ => Vec::new(),
    };
    let original = match o.get("original_runs") {
        Some(Value::Object(m)) => m.iter().map(|(k, r)| (k.clone(), text_of(r))).collect(),
        _ => Vec::new(),
    };
    Some(Repair { verified: o.get("verified").and_then(Value::as_bool), added, runs, original })
}

fn read_histogram(v: &Value) -> Option<Histogram> {
    let counts: Option<Vec<u64>> = v.get("counts")?.as_array()?.iter().map(Value::as_u64).collect();
    Some(Histogram { lo: v.get("lo")?.as_f64()?, hi: v.get("hi")?.as_f64()?, counts: counts? })
}

fn read_evidence(v: &Value) -> Evidence {
    let Some(obj) = v.as_object() else {
        return Evidence { rest: if v.is_null() { None } else { Some(v.clone()) }, ..Evidence::default() };
    };
    let mut rest: Map<String, Value> = obj.clone();
    let mut e = Evidence::default();
    if let Some(l) = obj.get("lasso").and_then(read_lasso) {
        e.lasso = Some(l);
        rest.remove("lasso");
    }
    if let Some(b) = obj.get("replayed").and_then(Value::as_bool) {
        e.replayed = Some(b);
        rest.remove("replayed");
    }
    if let Some(r) = obj.get("repair").and_then(read_repair) {
        e.repair = Some(r);
        rest.remove("repair");
    }
    if let Some(h) = obj.get("margin_histogram").and_then(read_histogram) {
        e.histogram = Some(h);
        rest.remove("margin_histogram");
    }
    let status = obj.get("z3").and_then(Value::as_str).map(str::to_string);
    if status.is_some() {
        let model = match obj.get("model") {
            Some(Value::Object(m)) => {
                rest.remove("model");
                m.iter().map(|(k, v)| (k.clone(), text_of(v))).collect()
            }
            _ => Vec::new(),
        };
        let take = |rest: &mut Map<String, Value>, k: &str| {
            let s = obj.get(k).and_then(Value::as_str).map(str::to_string);
            if s.is_some() {
                rest.remove(k);
            }
            s
        };
        rest.remove("z3");
        let script = take(&mut rest, "script");
        let explanation = take(&mut rest, "explanation");
        e.smt = Some(Smt { status, script, model, explanation });
    }
    let u = |k: &str| obj.get(k).and_then(Value::as_u64);
    let f = |k: &str| obj.get(k).and_then(Value::as_f64);
    if u("samples").is_some() || f("upper_bound").is_some() {
        let worst: Option<Vec<f64>> =
            obj.get("worst_margins").and_then(Value::as_array).map(|a| a.iter().filter_map(Value::as_f64).collect());
        e.stat = Some(Stat {
            samples: u("samples"),
            failures: u("failures"),
            confidence: f("confidence"),
            upper_bound: f("upper_bound"),
            worst: worst.unwrap_or_default(),
        });
        for k in ["samples", "failures", "confidence", "upper_bound", "worst_margins"] {
            rest.remove(k);
        }
    }
    if !rest.is_empty() {
        e.rest = Some(Value::Object(rest));
    }
    e
}

// ---------------------------------------------------------------------------
// Words shared by both renderings.

/// Fixed-precision number: integers as integers, small values in scientific
/// notation, others with at most six decimals.
fn num(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == x.trunc() && x.abs() < 1e15 {
        return format!("{}", x as i64);
    }
    if x.abs() < 1e-3 {
        return format!("{x:.3e}");
    }
    let s = format!("{x:.6}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

fn mark(v: Verdict) -> &'static str {
    match v {
        Verdict::Holds | Verdict::Proved => "PASS",
        Verdict::Statistical => "BOUND",
        Verdict::Refuted => "FAIL",
        Verdict::Inconclusive => "OPEN",
    }
}

fn overall_word(o: Overall) -> &'static str {
    match o {
        Overall::Certified => "certified",
        Overall::Refuted => "refuted",
        Overall::Inconclusive => "inconclusive",
    }
}

fn place_text(p: &Place) -> String {
    match p {
        Place::At { state, region, waiting } => {
            format!("AT {state} in {region}{}", if *waiting { " (waiting)" } else { "" })
        }
        Place::Moving { from, to, regions } => {
            format!("MOVING {from}->{to} ({}->{})", regions.0, regions.1)
        }
        Place::Unknown(s) => s.clone(),
    }
}

/// The groups of the lasso's team as columns: the plan's order first (the
/// team named in the id, else every team), then any other group the states name.
fn group_columns(plan: &Plan, id: &str, lasso: &Lasso) -> Vec<String> {
    let team = id.split('/').nth(1);
    let mut cols: Vec<String> = Vec::new();
    let teams: Vec<_> = match plan.teams.iter().find(|t| Some(t.name.as_str()) == team) {
        Some(t) => vec![t],
        None => plan.teams.iter().collect(),
    };
    let named: BTreeSet<&str> = lasso.steps().flat_map(|(_, s)| s.groups.iter().map(|(g, _)| g.as_str())).collect();
    for t in teams {
        for g in &t.groups {
            if named.contains(g.name.as_str()) && !cols.contains(&g.name) {
                cols.push(g.name.clone());
            }
        }
    }
    for (_, s) in lasso.steps() {
        for (g, _) in &s.groups {
            if !cols.contains(g) {
                cols.push(g.clone());
            }
        }
    }
    cols
}

fn place_of<'a>(s: &'a Step, g: &str) -> Option<&'a Place> {
    s.groups.iter().find(|(n, _)| n == g).map(|(_, p)| p)
}

/// What the lasso shows about the claim, decided by the direct LTL
/// semantics: for `G p` with `p` free of temporal operators the steps where
/// `p` is false; for `F p` / `G F p` the fact that `p` never holds again.
struct LassoReading {
    /// Steps (0-based over prefix then cycle) that break the claim.
    bad_steps: Vec<usize>,
    sentence: String,
}

fn is_state_formula(f: &crate::ltl::Formula) -> bool {
    use crate::ltl::Formula::*;
    match f {
        True | False | Atom(_) => true,
        Not(a) => is_state_formula(a),
        And(a, b) | Or(a, b) | Implies(a, b) | Equiv(a, b) => is_state_formula(a) && is_state_formula(b),
        _ => false,
    }
}

fn read_lasso_against(claim: &str, lasso: &Lasso) -> LassoReading {
    use crate::ltl::{eval::holds_on_lasso, Formula};
    let sets = |v: &[Step]| -> Vec<BTreeSet<String>> { v.iter().map(|s| s.props.iter().cloned().collect()).collect() };
    let (prefix, cycle) = (sets(&lasso.prefix), sets(&lasso.cycle));
    let loop_start = prefix.len();
    if cycle.is_empty() {
        return LassoReading {
            bad_steps: vec![],
            sentence: format!(
                "The run stops after step {}: no group can move any more, so the plan deadlocks there.",
                lasso.len().saturating_sub(1)
            ),
        };
    }
    let all: Vec<BTreeSet<String>> = prefix.iter().chain(cycle.iter()).cloned().collect();
    let at = |f: &Formula, i: usize| holds_on_lasso(f, &all[i..i + 1], &cycle);
    let generic = "The run below (the prefix once, then the cycle forever) does not satisfy the claim.".to_string();
    let Ok(f) = crate::ltl::parse(claim) else {
        return LassoReading { bad_steps: vec![], sentence: generic };
    };
    let confirmed = !holds_on_lasso(&f, &prefix, &cycle);
    let tail = if confirmed {
        " (re-checked against the formula's direct semantics)"
    } else {
        " (note: the direct semantics re-check does not confirm this)"
    };
    match &f {
        Formula::Globally(p) if is_state_formula(p) => {
            let bad: Vec<usize> = (0..all.len()).filter(|&i| !at(p, i)).collect();
            let sentence = match bad.first() {
                Some(&i) => format!(
                    "At step {i}{} the propositions {{{}}} hold, which makes `{p}` false, so `G` fails{tail}.",
                    if i >= loop_start { " (in the cycle, so again and again)" } else { "" },
                    all[i].iter().cloned().collect::<Vec<_>>().join(", ")
                ),
                None => format!("{generic}{tail}"),
            };
            LassoReading { bad_steps: bad, sentence }
        }
        Formula::Finally(p) if is_state_formula(p) => LassoReading {
            bad_steps: vec![],
            sentence: format!("`{p}` holds at no step of the run, neither in the prefix nor in the repeating cycle{tail}."),
        },
        Formula::Globally(q) if matches!(&**q, Formula::Finally(p) if is_state_formula(p)) => {
            let p = match &**q {
                Formula::Finally(p) => p.to_string(),
                _ => String::new(),
            };
            LassoReading {
                bad_steps: vec![],
                sentence: format!(
                    "`{p}` holds at no step of the cycle (steps {loop_start}..{}), so from step {loop_start} on it never holds again{tail}.",
                    all.len() - 1
                ),
            }
        }
        _ => LassoReading { bad_steps: vec![], sentence: format!("{generic}{tail}") },
    }
}

/// One or two sentences on why the obligation is not established.
fn why(o: &Obligation, e: &Evidence) -> String {
    let mut parts: Vec<String> = Vec::new();
    if let Some(r) = &o.reason {
        parts.push(r.clone());
    }
    if let Some(l) = &e.lasso {
        parts.push(read_lasso_against(&o.claim, l).sentence);
    }
    if let Some(smt) = &e.smt {
        match (&smt.explanation, smt.status.as_deref()) {
            (Some(x), _) => parts.push(format!("Counterexample: {x}.")),
            (None, Some("sat")) => parts.push("The solver found values for which the claim is false (the model below).".into()),
            (None, Some(s)) if o.verdict == Verdict::Inconclusive => parts.push(format!("The solver answered {s}.")),
            _ => {}
        }
    }
    if let Some(st) = &e.stat {
        if let (Some(f), Some(n)) = (st.failures, st.samples) {
            if f > 0 || o.verdict != Verdict::Statistical {
                parts.push(format!("{f} of {n} sampled configurations fail."));
            }
        }
    }
    if parts.is_empty() {
        parts.push("See the evidence below.".into());
    }
    parts.join(" ")
}

/// A one-line account of an obligation's evidence (used by JUnit).
pub(crate) fn evidence_summary(o: &Obligation) -> String {
    let e = read_evidence(&o.evidence);
    let mut s = why(o, &e);
    if let Some(l) = &e.lasso {
        let _ = write!(s, " Lasso: {} prefix step(s), {} cycle step(s).", l.prefix.len(), l.cycle.len());
    }
    if let Some(st) = &e.stat {
        if let (Some(b), Some(c)) = (st.upper_bound, st.confidence) {
            let _ = write!(s, " Failure probability <= {} at confidence {}.", num(b), num(c));
        }
    }
    if let Some(r) = &e.repair {
        let _ = write!(s, " {}", repair_sentence(r));
    }
    s
}

fn repair_sentence(r: &Repair) -> String {
    let mut s = String::from("Suggested repair:");
    if r.added.is_empty() {
        s.push_str(" change the runs as below.");
    } else {
        let pts: Vec<String> = r.added.iter().map(|(g, q, reg)| format!("{g} waits at {q} (in {reg})")).collect();
        let _ = write!(s, " add a synchronization point: {}.", pts.join("; "));
    }
    match r.verified {
        Some(true) => s.push_str(" The repaired plan was verified again and passes this obligation."),
        Some(false) => s.push_str(" The repaired plan was NOT confirmed by a second verification."),
        None => {}
    }
    s
}

/// "step 0 is the prefix (run once), steps 1-2 the cycle (repeated forever)".
fn lasso_shape(l: &Lasso) -> String {
    let range = |a: usize, b: usize| if a + 1 == b { format!("step {a} is") } else { format!("steps {a}-{} are", b - 1) };
    let (p, n) = (l.prefix.len(), l.len());
    match (p, n - p) {
        (0, 0) => "the run is empty".into(),
        (0, _) => format!("{} the cycle, repeated forever", range(0, n)),
        (_, 0) => format!("{} the whole run, which stops there", range(0, p)),
        _ => format!("{} the prefix, run once; {} the cycle, repeated forever", range(0, p), range(p, n)),
    }
}

fn method_line(o: &Obligation) -> String {
    let m = &o.method;
    let mut s = m.algorithm.clone();
    let mut extra = Vec::new();
    if let Some(x) = &m.solver {
        extra.push(format!("solver {x}"));
    }
    if let Some(x) = m.states {
        extra.push(format!("{x} states"));
    }
    if let Some(x) = m.transitions {
        extra.push(format!("{x} transitions"));
    }
    if let Some(x) = m.samples {
        extra.push(format!("{x} samples"));
    }
    if !extra.is_empty() {
        let _ = write!(s, " ({})", extra.join(", "));
    }
    if !m.assumptions.is_empty() {
        let _ = write!(s, "; assuming {}", m.assumptions.join(", "));
    }
    s
}

fn detailed(o: &Obligation) -> bool {
    matches!(o.verdict, Verdict::Refuted | Verdict::Inconclusive | Verdict::Statistical)
}

fn anchor(id: &str) -> String {
    id.chars().map(|c| if c.is_ascii_alphanumeric() { c } else { '-' }).collect()
}

fn pretty(v: &Value) -> String {
    serde_json::to_string_pretty(v).unwrap_or_else(|_| v.to_string())
}

// ---------------------------------------------------------------------------
// Markdown.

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
        "- settings: seed {}, samples {}, confidence {}, max states {}, families {}\n",
        st.seed,
        st.samples,
        num(st.confidence),
        st.max_states,
        st.families.join(", ")
    );
    for (v, word) in [(Verdict::Refuted, "Refuted"), (Verdict::Inconclusive, "Inconclusive")] {
        let ids: Vec<String> = c.obligations.iter().filter(|o| o.verdict == v).map(|o| format!("`{}`", o.id)).collect();
        if !ids.is_empty() {
            let _ = writeln!(s, "**{word}:** {}\n", ids.join(", "));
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
    for o in c.obligations.iter().filter(|o| detailed(o)) {
        md_section(&mut s, o, plan);
    }
    let passed: Vec<&Obligation> = c.obligations.iter().filter(|o| matches!(o.verdict, Verdict::Holds | Verdict::Proved)).collect();
    let _ = writeln!(s, "## What passed\n");
    if passed.is_empty() {
        let _ = writeln!(s, "Nothing was established exhaustively or proved.\n");
    }
    for o in passed {
        let _ = writeln!(s, "- `{}` {}: {}", o.id, o.verdict.as_str(), method_line(o));
    }
    s
}

fn md_section(s: &mut String, o: &Obligation, plan: &Plan) {
    let e = read_evidence(&o.evidence);
    let _ = writeln!(s, "## {} `{}`\n", o.verdict.as_str().to_uppercase(), o.id);
    let _ = writeln!(s, "**Claim:** `{}`\n", o.claim.replace('`', "'"));
    if o.verdict != Verdict::Statistical {
        let _ = writeln!(s, "**Why:** {}\n", why(o, &e));
    }
    let _ = writeln!(s, "**Method:** {}\n", method_line(o));
    if let Some(l) = &e.lasso {
        md_lasso(s, o, plan, l, e.replayed);
    }
    if let Some(smt) = &e.smt {
        let _ = writeln!(s, "**Solver answer:** {}", smt.status.as_deref().unwrap_or("?"));
        if let Some(sc) = &smt.script {
            let _ = writeln!(s, "(script `{sc}`)");
        }
        let _ = writeln!(s);
        if !smt.model.is_empty() {
            let _ = writeln!(s, "| variable | value |\n|---|---|");
            for (k, v) in &smt.model {
                let _ = writeln!(s, "| `{}` | {} |", md_cell(k), md_cell(v));
            }
            let _ = writeln!(s);
        }
    }
    if let Some(st) = &e.stat {
        md_stat(s, st, e.histogram.as_ref());
    } else if let Some(h) = &e.histogram {
        md_hist(s, h);
    }
    match &e.repair {
        Some(r) => md_repair(s, r),
        None if o.verdict == Verdict::Refuted => {
            let _ = writeln!(s, "No repair was suggested.\n");
        }
        None => {}
    }
    if let Some(rest) = &e.rest {
        let _ = writeln!(s, "Other evidence:\n\n```json\n{}\n```\n", pretty(rest));
    }
    if !o.files.is_empty() {
        let _ = writeln!(s, "Files: {}\n", o.files.iter().map(|f| format!("`{f}`")).collect::<Vec<_>>().join(", "));
    }
}

fn md_lasso(s: &mut String, o: &Obligation, plan: &Plan, l: &Lasso, replayed: Option<bool>) {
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
    for (i, st) in l.steps() {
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
        let _ = writeln!(s, " {} |", md_cell(&st.props.join(", ")));
    }
    if !l.cycle.is_empty() {
        let _ = writeln!(s, "| ... | back to step {} and repeat forever |{} |", l.prefix.len(), " |".repeat(cols.len()));
    }
    let _ = writeln!(s);
}

fn md_stat(s: &mut String, st: &Stat, h: Option<&Histogram>) {
    let o = |x: Option<u64>| x.map(|v| v.to_string()).unwrap_or_else(|| "?".into());
    let f = |x: Option<f64>| x.map(num).unwrap_or_else(|| "?".into());
    let _ = writeln!(
        s,
        "**Statistics:** {} failures in {} samples; failure probability <= {} at confidence {}.\n",
        o(st.failures),
        o(st.samples),
        f(st.upper_bound),
        f(st.confidence)
    );
    if !st.worst.is_empty() {
        let w: Vec<String> = st.worst.iter().map(|x| num(*x)).collect();
        let _ = writeln!(s, "Smallest margins: {}\n", w.join(", "));
    }
    if let Some(h) = h {
        md_hist(s, h);
    }
}

fn md_hist(s: &mut String, h: &Histogram) {
    let n = h.counts.len().max(1) as f64;
    let w = (h.hi - h.lo) / n;
    let _ = writeln!(s, "| margin from | to | count |\n|---|---|---|");
    for (i, c) in h.counts.iter().enumerate() {
        let _ = writeln!(s, "| {} | {} | {} |", num(h.lo + w * i as f64), num(h.lo + w * (i + 1) as f64), c);
    }
    let _ = writeln!(s);
}

fn md_repair(s: &mut String, r: &Repair) {
    let _ = writeln!(s, "**{}**\n", repair_sentence(r));
    if !r.runs.is_empty() {
        let _ = writeln!(s, "Corrected runs:\n\n| group | run in the plan | corrected run |\n|---|---|---|");
        for (g, run) in &r.runs {
            let was = r.original.iter().find(|(h, _)| h == g).map(|(_, w)| format!("`{w}`")).unwrap_or_default();
            let _ = writeln!(s, "| {} | {} | `{}` |", md_cell(g), was, run);
        }
        let _ = writeln!(s);
    }
}

// ---------------------------------------------------------------------------
// HTML and SVG.

fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// Escapes `s` and turns `code` spans (as written in the shared sentences) into `<code>`.
fn code_spans(s: &str) -> String {
    let parts: Vec<&str> = s.split('`').collect();
    if parts.len().is_multiple_of(2) {
        return esc(s);
    }
    parts.iter().enumerate().map(|(i, p)| if i % 2 == 1 { format!("<code>{}</code>", esc(p)) } else { esc(p) }).collect()
}

const GROUP_COLORS: [&str; 8] = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf"];
const REGION_COLORS: [&str; 10] =
    ["#fde2e4", "#e2ece9", "#dfe7fd", "#fff1e6", "#ece4f7", "#f0efeb", "#d8f3dc", "#fbe7c6", "#e0f7fa", "#fdf6d8"];

fn badge(v: Verdict) -> String {
    format!("<span class=\"badge v-{}\">{}</span>", v.as_str(), v.as_str())
}

/// Plan coordinates to SVG pixels (y up in the plan, down in SVG).
struct View {
    min: Vec2,
    max_y: f64,
    scale: f64,
    pad: f64,
    width: f64,
    height: f64,
}

impl View {
    fn new(plan: &Plan, width: f64, pad: f64) -> View {
        let mut pts: Vec<Vec2> = plan.workspace.boundary.points.clone();
        for r in &plan.workspace.regions {
            pts.extend(r.polygon.points.iter().copied());
        }
        for d in &plan.workspace.discs {
            pts.push(d.center + Vec2::new(d.radius, d.radius));
            pts.push(d.center - Vec2::new(d.radius, d.radius));
        }
        let (mut lo, mut hi) = (Vec2::new(f64::INFINITY, f64::INFINITY), Vec2::new(f64::NEG_INFINITY, f64::NEG_INFINITY));
        for p in pts.iter().filter(|p| p.x.is_finite() && p.y.is_finite()) {
            lo = Vec2::new(lo.x.min(p.x), lo.y.min(p.y));
            hi = Vec2::new(hi.x.max(p.x), hi.y.max(p.y));
        }
        if !(lo.x.is_finite() && hi.x.is_finite()) {
            lo = Vec2::new(0.0, 0.0);
            hi = Vec2::new(1.0, 1.0);
        }
        let (w, h) = ((hi.x - lo.x).max(1e-9), (hi.y - lo.y).max(1e-9));
        let scale = (width - 2.0 * pad) / w;
        View { min: lo, max_y: hi.y, scale, pad, width, height: h * scale + 2.0 * pad }
    }
    fn xy(&self, p: Vec2) -> (f64, f64) {
        (self.pad + (p.x - self.min.x) * self.scale, self.pad + (self.max_y - p.y) * self.scale)
    }
    fn pts(&self, ps: &[Vec2]) -> String {
        ps.iter()
            .map(|p| {
                let (x, y) = self.xy(*p);
                format!("{x:.1},{y:.1}")
            })
            .collect::<Vec<_>>()
            .join(" ")
    }
}

fn region_index(plan: &Plan, name: &str) -> Option<usize> {
    plan.workspace.regions.iter().position(|r| r.name == name)
}

/// The static layers: boundary, regions (filled when `fill`), walls, discs.
fn svg_base(s: &mut String, plan: &Plan, v: &View, fill: bool, labels: bool, goals: &[Vec2]) {
    let ws = &plan.workspace;
    let _ = write!(s, "<polygon points=\"{}\" fill=\"#ffffff\" stroke=\"#555\" stroke-width=\"1.5\"/>", v.pts(&ws.boundary.points));
    for (i, r) in ws.regions.iter().enumerate() {
        let color = if fill { REGION_COLORS[i % REGION_COLORS.len()] } else { "#f6f6f6" };
        let _ = write!(
            s,
            "<polygon points=\"{}\" fill=\"{color}\" stroke=\"#999\" stroke-width=\"0.8\"><title>region {}</title></polygon>",
            v.pts(&r.polygon.points),
            esc(&r.name)
        );
    }
    let wall_w = if labels { 4.0 } else { 2.5 };
    for w in &ws.walls {
        let _ = write!(
            s,
            "<polyline points=\"{}\" fill=\"none\" stroke=\"#222\" stroke-width=\"{wall_w}\" stroke-linecap=\"round\"/>",
            v.pts(&w.points)
        );
    }
    for d in &ws.discs {
        let (x, y) = v.xy(d.center);
        let _ = write!(s, "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"{:.1}\" fill=\"#666\" stroke=\"#222\"/>", d.radius * v.scale);
    }
    if labels {
        let fs = 16.0;
        for (r, g) in ws.regions.iter().zip(goals) {
            let (x, y) = v.xy(*g);
            let _ = write!(
                s,
                "<text x=\"{x:.1}\" y=\"{:.1}\" font-size=\"{fs}\" font-weight=\"bold\" text-anchor=\"middle\" fill=\"#333\">{}</text>",
                y - 8.0,
                esc(&r.name)
            );
        }
    } else {
        for (r, g) in ws.regions.iter().zip(goals) {
            let (x, y) = v.xy(*g);
            let _ = write!(
                s,
                "<text x=\"{x:.1}\" y=\"{:.1}\" font-size=\"9\" text-anchor=\"middle\" fill=\"#888\">{}</text>",
                y - 3.0,
                esc(&r.name)
            );
        }
    }
}

fn svg_workspace(plan: &Plan, goals: &[Vec2]) -> String {
    let v = View::new(plan, 600.0, 20.0);
    let mut s = String::new();
    let _ = write!(
        s,
        "<svg class=\"ws\" width=\"{:.0}\" height=\"{:.0}\" viewBox=\"0 0 {:.0} {:.0}\" role=\"img\"><title>workspace of {}</title>",
        v.width,
        v.height,
        v.width,
        v.height,
        esc(&plan.name)
    );
    svg_base(&mut s, plan, &v, true, true, goals);
    if let Some(rm) = &plan.roadmap {
        for (a, b) in &rm.edges {
            if let (Some(pa), Some(pb)) = (rm.nodes.get(*a), rm.nodes.get(*b)) {
                let ((x1, y1), (x2, y2)) = (v.xy(pa.1), v.xy(pb.1));
                let _ = write!(s, "<line x1=\"{x1:.1}\" y1=\"{y1:.1}\" x2=\"{x2:.1}\" y2=\"{y2:.1}\" stroke=\"#2a6f97\" stroke-width=\"1.5\" stroke-dasharray=\"6 4\"/>");
            }
        }
        for (name, p) in &rm.nodes {
            let (x, y) = v.xy(*p);
            let _ = write!(
                s,
                "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"4\" fill=\"#ffffff\" stroke=\"#2a6f97\" stroke-width=\"1.5\" stroke-dasharray=\"2 2\"/><text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10\" fill=\"#2a6f97\">{}</text>",
                x + 6.0,
                y + 12.0,
                esc(name)
            );
        }
    }
    for g in goals {
        let (x, y) = v.xy(*g);
        let _ = write!(
            s,
            "<path d=\"M{:.1},{:.1} L{:.1},{:.1} M{:.1},{:.1} L{:.1},{:.1}\" stroke=\"#b00020\" stroke-width=\"2\"/>",
            x - 5.0,
            y - 5.0,
            x + 5.0,
            y + 5.0,
            x - 5.0,
            y + 5.0,
            x + 5.0,
            y - 5.0
        );
    }
    s.push_str("</svg>");
    s
}

fn svg_step(plan: &Plan, goals: &[Vec2], cols: &[String], step: &Step, uid: &str, bad: bool) -> String {
    let v = View::new(plan, 190.0, 6.0);
    let mut s = String::new();
    let _ = write!(
        s,
        "<svg width=\"{:.0}\" height=\"{:.0}\" viewBox=\"0 0 {:.0} {:.0}\"{}><defs>",
        v.width,
        v.height,
        v.width,
        v.height,
        if bad { " class=\"bad\"" } else { "" }
    );
    for (gi, _) in cols.iter().enumerate() {
        let c = GROUP_COLORS[gi % GROUP_COLORS.len()];
        let _ = write!(
            s,
            "<pattern id=\"{uid}-h{gi}\" patternUnits=\"userSpaceOnUse\" width=\"6\" height=\"6\" patternTransform=\"rotate(45)\"><rect width=\"6\" height=\"6\" fill=\"{c}\" fill-opacity=\"0.12\"/><line x1=\"0\" y1=\"0\" x2=\"0\" y2=\"6\" stroke=\"{c}\" stroke-width=\"2.5\"/></pattern>"
        );
    }
    s.push_str("</defs>");
    svg_base(&mut s, plan, &v, false, false, goals);
    let poly = |r: usize| v.pts(&plan.workspace.regions[r].polygon.points);
    let n = cols.len() as f64;
    let offset = |gi: usize| (gi as f64 - (n - 1.0) / 2.0) * 11.0;
    let mut marks = String::new();
    let mut at_count: std::collections::BTreeMap<&str, usize> = std::collections::BTreeMap::new();
    for (_, p) in &step.groups {
        if let Place::At { region, .. } = p {
            *at_count.entry(region.as_str()).or_default() += 1;
        }
    }
    let shared: BTreeSet<&str> = at_count.iter().filter(|(_, n)| **n > 1).map(|(r, _)| *r).collect();
    for (gi, g) in cols.iter().enumerate() {
        let c = GROUP_COLORS[gi % GROUP_COLORS.len()];
        match place_of(step, g) {
            Some(Place::At { region, waiting, .. }) => {
                if let Some(r) = region_index(plan, region) {
                    // A region several groups stand in is shaded grey; the dots say who.
                    let (fill, op) = if shared.contains(region.as_str()) { ("#888888", 0.3) } else { (c, 0.35) };
                    let _ = write!(s, "<polygon points=\"{}\" fill=\"{fill}\" fill-opacity=\"{op}\" stroke=\"none\"/>", poly(r));
                    let (x, y) = v.xy(goals[r]);
                    let x = x + offset(gi);
                    let _ = write!(
                        marks,
                        "<circle cx=\"{x:.1}\" cy=\"{:.1}\" r=\"5\" fill=\"{}\" stroke=\"{c}\" stroke-width=\"2\"><title>{}</title></circle>",
                        y + 8.0,
                        if *waiting { "#ffffff" } else { c },
                        esc(&format!("{g}: {}", place_text(place_of(step, g).unwrap_or(&Place::Unknown(String::new())))))
                    );
                }
            }
            Some(Place::Moving { regions, .. }) => {
                let (ra, rb) = (region_index(plan, &regions.0), region_index(plan, &regions.1));
                for r in [ra, rb].into_iter().flatten() {
                    let _ = write!(s, "<polygon points=\"{}\" fill=\"url(#{uid}-h{gi})\" stroke=\"none\"/>", poly(r));
                }
                if let (Some(a), Some(b)) = (ra, rb) {
                    let ((x1, y1), (x2, y2)) = (v.xy(goals[a]), v.xy(goals[b]));
                    let (dx, dy) = (offset(gi), 8.0);
                    let _ = write!(
                        marks,
                        "<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"{c}\" stroke-width=\"2.5\" marker-end=\"url(#{uid}-a{gi})\"/>",
                        x1 + dx,
                        y1 + dy,
                        x2 + dx,
                        y2 + dy
                    );
                    let _ = write!(
                        marks,
                        "<defs><marker id=\"{uid}-a{gi}\" viewBox=\"0 0 10 10\" refX=\"8\" refY=\"5\" markerWidth=\"5\" markerHeight=\"5\" orient=\"auto\"><path d=\"M0,0 L10,5 L0,10 z\" fill=\"{c}\"/></marker></defs>"
                    );
                }
            }
            _ => {}
        }
    }
    // Walls again on top of the fills, then the group marks.
    for w in &plan.workspace.walls {
        let _ = write!(s, "<polyline points=\"{}\" fill=\"none\" stroke=\"#222\" stroke-width=\"2.5\"/>", v.pts(&w.points));
    }
    s.push_str(&marks);
    s.push_str("</svg>");
    s
}

fn svg_histogram(h: &Histogram) -> String {
    let (w, ht, left, bottom, top) = (480.0, 220.0, 50.0, 36.0, 12.0);
    let n = h.counts.len().max(1);
    let max = h.counts.iter().copied().max().unwrap_or(0).max(1) as f64;
    let plot_w = w - left - 12.0;
    let plot_h = ht - bottom - top;
    let bw = plot_w / n as f64;
    let mut s = String::new();
    let _ = write!(s, "<svg width=\"{w}\" height=\"{ht}\" viewBox=\"0 0 {w} {ht}\" role=\"img\"><title>histogram of margins</title>");
    let _ = write!(
        s,
        "<line x1=\"{left}\" y1=\"{top}\" x2=\"{left}\" y2=\"{:.1}\" stroke=\"#333\"/><line x1=\"{left}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#333\"/>",
        top + plot_h,
        top + plot_h,
        left + plot_w,
        top + plot_h
    );
    for (i, c) in h.counts.iter().enumerate() {
        let bh = *c as f64 / max * plot_h;
        let x = left + bw * i as f64;
        let y = top + plot_h - bh;
        let _ = write!(
            s,
            "<rect x=\"{:.1}\" y=\"{y:.1}\" width=\"{:.1}\" height=\"{bh:.1}\" fill=\"#4c78a8\"><title>{c}</title></rect>",
            x + 1.0,
            (bw - 2.0).max(0.5)
        );
    }
    let step = (h.hi - h.lo) / n as f64;
    let every = n.div_ceil(5).max(1);
    for i in (0..=n).step_by(every) {
        let x = left + bw * i as f64;
        let _ = write!(
            s,
            "<text x=\"{x:.1}\" y=\"{:.1}\" font-size=\"11\" text-anchor=\"middle\">{}</text>",
            top + plot_h + 14.0,
            num(h.lo + step * i as f64)
        );
    }
    let _ = write!(
        s,
        "<text x=\"{left}\" y=\"{:.1}\" font-size=\"11\" text-anchor=\"end\" dx=\"-4\">0</text><text x=\"{left}\" y=\"{top}\" font-size=\"11\" text-anchor=\"end\" dx=\"-4\" dy=\"8\">{}</text>",
        top + plot_h,
        max as u64
    );
    let _ = write!(
        s,
        "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"12\" text-anchor=\"middle\">margin</text></svg>",
        left + plot_w / 2.0,
        ht - 4.0
    );
    s
}

const CSS: &str = "body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;margin:24px;color:#222;max-width:1150px}\
h1{margin-bottom:4px}h2{border-bottom:1px solid #ddd;padding-bottom:4px;margin-top:32px}\
table{border-collapse:collapse;margin:8px 0}td,th{border:1px solid #ccc;padding:3px 8px;text-align:left;vertical-align:top;font-size:14px}\
th{background:#f3f3f3}code{background:#f4f4f4;padding:1px 4px;border-radius:3px}pre{background:#f6f6f6;padding:8px;overflow:auto}\
.badge{display:inline-block;padding:1px 8px;border-radius:10px;color:#fff;font-weight:bold;font-size:13px}\
.v-holds,.v-proved,.v-certified{background:#2e7d32}.v-statistical{background:#1565c0}.v-refuted{background:#c62828}.v-inconclusive{background:#ef8f00}\
.big{font-size:18px;padding:3px 14px}.why{background:#fff4f4;border-left:4px solid #c62828;padding:6px 10px}\
.fix{background:#f1f8f1;border-left:4px solid #2e7d32;padding:6px 10px}.open{background:#fff8e6;border-left:4px solid #ef8f00;padding:6px 10px}\
.strip{display:flex;flex-wrap:wrap;gap:8px;align-items:flex-start}figure{margin:0;border:1px solid #ddd;padding:4px;background:#fff}\
figure.cyc{border-color:#1565c0}figure.bad{border:2px solid #c62828}figcaption{font-size:12px;max-width:190px}\
.loop{align-self:center;font-size:13px;color:#1565c0;max-width:120px}.legend span{display:inline-block;margin-right:14px}\
.sw{display:inline-block;width:12px;height:12px;margin-right:4px;vertical-align:middle;border-radius:2px}\
tr.bad td{background:#fdecea}td.id{white-space:nowrap}tr.cycstart td{border-top:3px solid #1565c0}.muted{color:#666;font-size:13px}";

pub fn html(c: &Certificate, plan: &Plan) -> String {
    let goals = crate::workspace::goals(plan);
    let st = &c.settings;
    let mut s = String::new();
    let _ = write!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>swarmcheck: {}</title><style>{CSS}</style></head><body>\n",
        esc(&plan.name)
    );
    let ov = overall_word(c.verdict);
    let _ = writeln!(s, "<h1>swarmcheck report: {}</h1>", esc(&plan.name));
    let _ = writeln!(s, "<p>Verdict: <span class=\"badge big v-{ov}\">{}</span></p>", ov.to_uppercase());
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
        esc(&st.families.join(", "))
    );
    for (v, word) in [(Verdict::Refuted, "Refuted"), (Verdict::Inconclusive, "Inconclusive")] {
        let ids: Vec<String> = c
            .obligations
            .iter()
            .filter(|o| o.verdict == v)
            .map(|o| format!("<a href=\"#{}\"><code>{}</code></a>", anchor(&o.id), esc(&o.id)))
            .collect();
        if !ids.is_empty() {
            let _ = writeln!(s, "<p><b>{word}:</b> {}</p>", ids.join(", "));
        }
    }
    for w in &c.warnings {
        let _ = writeln!(s, "<p class=\"open\">warning: {}</p>", esc(w));
    }
    let _ = writeln!(s, "<h2>Summary</h2>\n<table><tr><th>verdict</th><th>obligation</th><th>claim</th></tr>");
    for o in &c.obligations {
        let idc = if detailed(o) {
            format!("<a href=\"#{}\"><code>{}</code></a>", anchor(&o.id), esc(&o.id))
        } else {
            format!("<code>{}</code>", esc(&o.id))
        };
        let _ = writeln!(s, "<tr><td>{}</td><td class=\"id\">{idc}</td><td>{}</td></tr>", badge(o.verdict), esc(&o.claim));
    }
    s.push_str("</table>\n");
    let _ = writeln!(
        s,
        "<h2>Workspace</h2>\n<p class=\"muted\">Regions (labelled at their goal, goals as red crosses), walls as thick dark lines, discs in grey{}.</p>",
        if plan.roadmap.is_some() { ", the roadmap dashed in blue" } else { "" }
    );
    s.push_str(&svg_workspace(plan, &goals));
    s.push('\n');
    for (k, o) in c.obligations.iter().enumerate().filter(|(_, o)| detailed(o)) {
        html_section(&mut s, o, plan, &goals, k);
    }
    let passed: Vec<&Obligation> = c.obligations.iter().filter(|o| matches!(o.verdict, Verdict::Holds | Verdict::Proved)).collect();
    s.push_str("<h2>What passed</h2>\n");
    if passed.is_empty() {
        s.push_str("<p>Nothing was established exhaustively or proved.</p>\n");
    } else {
        s.push_str("<ul>\n");
        for o in passed {
            let _ = writeln!(s, "<li>{} <code>{}</code>: {}</li>", badge(o.verdict), esc(&o.id), esc(&method_line(o)));
        }
        s.push_str("</ul>\n");
    }
    s.push_str("</body></html>\n");
    s
}

fn html_section(s: &mut String, o: &Obligation, plan: &Plan, goals: &[Vec2], k: usize) {
    let e = read_evidence(&o.evidence);
    let _ = writeln!(s, "<h2 id=\"{}\">{} <code>{}</code></h2>", anchor(&o.id), badge(o.verdict), esc(&o.id));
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
    let _ = writeln!(s, "<p><b>Method:</b> {}</p>", esc(&method_line(o)));
    if let Some(r) = &e.repair {
        html_repair(s, r);
    } else if o.verdict == Verdict::Refuted {
        s.push_str("<p class=\"muted\">No repair was suggested.</p>\n");
    }
    if let Some(l) = &e.lasso {
        html_lasso(s, o, plan, goals, l, e.replayed, k);
    }
    if let Some(smt) = &e.smt {
        let _ = write!(s, "<p><b>Solver answer:</b> <code>{}</code>", esc(smt.status.as_deref().unwrap_or("?")));
        if let Some(sc) = &smt.script {
            let _ = write!(s, " (script <code>{}</code>)", esc(sc));
        }
        s.push_str("</p>\n");
        if !smt.model.is_empty() {
            s.push_str("<table><tr><th>variable</th><th>value</th></tr>");
            for (k, v) in &smt.model {
                let _ = write!(s, "<tr><td><code>{}</code></td><td><code>{}</code></td></tr>", esc(k), esc(v));
            }
            s.push_str("</table>\n");
        }
    }
    if let Some(st) = &e.stat {
        let o_ = |x: Option<u64>| x.map(|v| v.to_string()).unwrap_or_else(|| "?".into());
        let f = |x: Option<f64>| x.map(num).unwrap_or_else(|| "?".into());
        let _ = writeln!(
            s,
            "<table><tr><th>samples</th><th>failures</th><th>failure probability bound</th><th>confidence</th></tr><tr><td>{}</td><td>{}</td><td>&le; {}</td><td>{}</td></tr></table>",
            o_(st.samples),
            o_(st.failures),
            f(st.upper_bound),
            f(st.confidence)
        );
        if !st.worst.is_empty() {
            let w: Vec<String> = st.worst.iter().map(|x| num(*x)).collect();
            let _ = writeln!(s, "<p>Smallest margins: {}</p>", esc(&w.join(", ")));
        }
    }
    if let Some(h) = &e.histogram {
        let _ = writeln!(s, "<p><b>Margins of the samples</b> ({} bins from {} to {}):</p>", h.counts.len(), num(h.lo), num(h.hi));
        s.push_str(&svg_histogram(h));
        s.push('\n');
    }
    if let Some(rest) = &e.rest {
        let _ = writeln!(s, "<p>Other evidence:</p><pre>{}</pre>", esc(&pretty(rest)));
    }
    if !o.files.is_empty() {
        let f: Vec<String> = o.files.iter().map(|f| format!("<code>{}</code>", esc(f))).collect();
        let _ = writeln!(s, "<p class=\"muted\">Files: {}</p>", f.join(", "));
    }
}

fn html_repair(s: &mut String, r: &Repair) {
    let _ = write!(s, "<div class=\"fix\"><p><b>What would fix it:</b> {}</p>", esc(&repair_sentence(r)));
    if !r.runs.is_empty() {
        s.push_str("<table><tr><th>group</th><th>run in the plan</th><th>corrected run</th></tr>");
        for (g, run) in &r.runs {
            let was = r.original.iter().find(|(h, _)| h == g).map(|(_, w)| w.as_str()).unwrap_or("");
            let _ = write!(s, "<tr><td>{}</td><td><code>{}</code></td><td><code>{}</code></td></tr>", esc(g), esc(was), esc(run));
        }
        s.push_str("</table>");
    }
    s.push_str("</div>\n");
}

fn html_lasso(s: &mut String, o: &Obligation, plan: &Plan, goals: &[Vec2], l: &Lasso, replayed: Option<bool>, k: usize) {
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
    for (i, st) in l.steps() {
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
    for (i, st) in l.steps() {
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
        let _ = writeln!(s, "<td>{}</td></tr>", esc(&st.props.join(", ")));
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

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::cert::model::{Method, Obligation};
    use serde_json::json;

    pub(crate) const SPECS: [&str; 4] = ["paper-example-1", "paper-example-2", "paper-example-2-1", "paper-example-3"];

    fn read(rel: &str) -> String {
        let p = format!("{}/{rel}", env!("CARGO_MANIFEST_DIR"));
        std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{p}: {e}"))
    }

    pub(crate) fn spec(name: &str) -> (String, Plan) {
        let text = read(&format!("specs/{name}.json"));
        let plan = crate::plan::load(name, &text).unwrap_or_else(|e| panic!("{name}: {e:?}"));
        (text, plan)
    }

    pub(crate) fn cert(file: &str, plan_name: &str) -> Certificate {
        let mut c: Certificate = serde_json::from_str(&read(&format!("tests/data/certs/{file}"))).expect("example certificate");
        c.plan.name = plan_name.to_string();
        c
    }

    fn place_json(plan: &Plan, g: &crate::plan::Group, q: usize) -> Value {
        let st = &g.lts.states[q];
        json!({ "at": st.name, "region": plan.workspace.regions[st.region].name })
    }

    /// A refuted temporal obligation whose lasso is built from the plan's own
    /// first team: everyone at the start, then group 0 moves to its next state.
    /// The claim `G !'R'` (R the region group 0 moves to) fails at steps 1 and 2.
    pub(crate) fn own_lasso(plan: &Plan) -> Obligation {
        let t = &plan.teams[0];
        let g0 = &t.groups[0];
        let q0 = g0.lts.initial;
        let q1 = g0.lts.succ[q0].first().copied().unwrap_or(q0);
        let rname = |q: usize| plan.workspace.regions[g0.lts.states[q].region].name.clone();
        let mut groups0 = Map::new();
        for g in &t.groups {
            groups0.insert(g.name.clone(), place_json(plan, g, g.lts.initial));
        }
        let props = |gs: &Map<String, Value>| -> Vec<String> {
            let mut set = BTreeSet::new();
            for v in gs.values() {
                if let Some(r) = v.get("region").and_then(Value::as_str) {
                    set.insert(r.to_string());
                }
                for r in v.get("regions").and_then(Value::as_array).into_iter().flatten() {
                    set.insert(text_of(r));
                }
            }
            set.into_iter().collect()
        };
        let mut groups1 = groups0.clone();
        groups1.insert(
            g0.name.clone(),
            json!({ "moving": [g0.lts.states[q0].name, g0.lts.states[q1].name], "regions": [rname(q0), rname(q1)] }),
        );
        let mut groups2 = groups0.clone();
        groups2.insert(g0.name.clone(), place_json(plan, g0, q1));
        let step = |moved: Value, gs: &Map<String, Value>| json!({ "moved": moved, "groups": gs, "true": props(gs) });
        Obligation {
            id: format!("temporal/{}/swarm/1", t.name),
            family: "temporal".into(),
            claim: format!("G !{}", crate::ltl::print::quote_atom(&rname(q1))),
            verdict: Verdict::Refuted,
            reason: None,
            method: Method::new("test"),
            evidence: json!({ "lasso": {
                "prefix": [step(Value::Null, &groups0)],
                "cycle": [step(json!(format!("{} departs", g0.name)), &groups1), step(json!(format!("{} arrives", g0.name)), &groups2)]
            }, "replayed": true }),
            files: vec![],
            plan_path: Some("teams[0].spec.swarm".into()),
        }
    }

    fn extra_obligations() -> Vec<Obligation> {
        let mut open = Obligation {
            id: "sync/swarm/deadlock".into(),
            family: "sync".into(),
            claim: "no reachable state <without> a move & \"x\"".into(),
            verdict: Verdict::Inconclusive,
            reason: Some("state limit 5000000 reached".into()),
            method: Method::new("breadth-first search"),
            evidence: json!({ "explored": 5000000, "frontier": [1, 2] }),
            files: vec![],
            plan_path: None,
        };
        let holds = Obligation {
            id: "geometry/roadmap".into(),
            family: "geometry".into(),
            claim: "every roadmap edge is clear".into(),
            verdict: Verdict::Holds,
            reason: None,
            method: Method::new("segment clearance"),
            evidence: Value::Null,
            files: vec![],
            plan_path: None,
        };
        let mut v = vec![holds, open.clone()];
        open.id = "simulation/swarm/reach".into();
        open.family = "simulation".into();
        v.push(open);
        v
    }

    /// A certificate for `plan`: its own lasso, the sample statistical
    /// obligation, and extra holds / inconclusive obligations.
    pub(crate) fn full_cert(plan: &Plan) -> Certificate {
        let mut c = cert("sample-temporal.json", &plan.name);
        let stat = c.obligations[1].clone();
        c.obligations = vec![own_lasso(plan), stat];
        c.obligations.extend(extra_obligations());
        c.verdict = Certificate::overall(&c.obligations);
        c
    }

    fn no_links(s: &str) {
        let cleaned = s.replace("http://www.w3.org/2000/svg", "");
        assert!(!cleaned.contains("http://") && !cleaned.contains("https://"), "external link in output");
        assert!(!s.contains("<script src") && !s.contains("<link") && !s.contains("<img"));
    }

    #[test]
    fn markdown_of_every_spec_has_summary_lasso_table_and_sections() {
        for name in SPECS {
            let (_, plan) = spec(name);
            let c = full_cert(&plan);
            let md = markdown(&c, &plan);
            for o in &c.obligations {
                assert!(md.contains(&format!("`{}`", o.id)), "{name}: {} missing", o.id);
            }
            assert!(md.contains("**Verdict: REFUTED**"), "{name}");
            assert!(md.contains(&format!("**Refuted:** `temporal/{}/swarm/1`", plan.teams[0].name)));
            assert!(md.contains("**Inconclusive:** `sync/swarm/deadlock`, `simulation/swarm/reach`"));
            assert!(md.contains("| FAIL | `temporal/"), "{name}");
            assert!(md.contains("## REFUTED `temporal/"));
            assert!(md.contains("## INCONCLUSIVE `sync/swarm/deadlock`"));
            assert!(md.contains("## STATISTICAL `barrier/swarm/sampled/feasible`"));
            assert!(md.contains("Reason: ") || md.contains("state limit 5000000 reached"));
            // The lasso table: one header column per group of the first team.
            let t = &plan.teams[0];
            let header = format!(
                "| step | what moved | {} | true propositions |",
                t.groups.iter().map(|g| g.name.clone()).collect::<Vec<_>>().join(" | ")
            );
            assert!(md.contains(&header), "{name}: {header}");
            assert!(md.contains("| 0 | (start) |"), "{name}");
            assert!(md.contains("| 1 (cycle starts) **violates** |"), "{name}\n{md}");
            assert!(md.contains("| 2 **violates** |"), "{name}");
            assert!(md.contains("back to step 1 and repeat forever"));
            assert!(md.contains(&format!("MOVING {}->", t.groups[0].lts.states[t.groups[0].lts.initial].name)));
            // Statistics and the generic fallback.
            assert!(md.contains("0 failures in 1000 samples; failure probability <= 0.00459 at confidence 0.99"));
            assert!(md.contains("```json\n{\n  \"explored\": 5000000"));
            assert!(md.contains("## What passed\n\n- `geometry/roadmap` holds"));
            no_links(&md);
        }
    }

    #[test]
    fn html_of_every_spec_draws_workspace_strip_and_histogram() {
        for name in SPECS {
            let (_, plan) = spec(name);
            let c = full_cert(&plan);
            let h = html(&c, &plan);
            assert!(h.starts_with("<!DOCTYPE html>") && h.ends_with("</html>\n"));
            // Workspace + 3 lasso states + histogram.
            assert_eq!(h.matches("<svg").count(), 5, "{name}");
            assert_eq!(h.matches("<svg").count(), h.matches("</svg>").count());
            assert_eq!(h.matches("<figure").count(), 3);
            assert!(h.contains("class=\"badge v-refuted\""));
            assert!(h.contains("class=\"badge big v-refuted\""));
            assert!(h.contains("class=\"badge v-inconclusive\""));
            // Every region is drawn and labelled in the big drawing.
            for r in &plan.workspace.regions {
                assert!(h.contains(&format!("<title>region {}</title>", esc(&r.name))), "{name}: {}", r.name);
            }
            assert_eq!(
                h.matches("stroke-width=\"4\" stroke-linecap").count(),
                plan.workspace.walls.len(),
                "{name}: walls in the big drawing"
            );
            // Histogram: one bar per bin.
            assert_eq!(h.matches("fill=\"#4c78a8\"").count(), 10);
            // Group 0 moves at step 1: hatched fills for both regions.
            assert_eq!(h.matches("fill=\"url(#o0s1-h0)\"").count(), 2, "{name}");
            // Escaping of a claim with markup characters.
            assert!(h.contains("no reachable state &lt;without&gt; a move &amp; &quot;x&quot;"));
            assert!(!h.contains("<without>"));
            no_links(&h);
        }
    }

    #[test]
    fn renderings_are_deterministic() {
        let (_, plan) = spec("paper-example-3");
        let c = full_cert(&plan);
        assert_eq!(markdown(&c, &plan), markdown(&c.clone(), &plan));
        assert_eq!(html(&c, &plan), html(&c.clone(), &plan));
    }

    #[test]
    fn sample_temporal_names_the_violating_step_and_the_repair() {
        let (_, plan) = spec("paper-example-1");
        let c = cert("sample-temporal.json", "paper-example-1");
        let md = markdown(&c, &plan);
        assert!(md.contains("At step 1 (in the cycle, so again and again) the propositions {A, E, F, G} hold"), "{md}");
        assert!(md.contains("re-checked against the formula's direct semantics"));
        assert!(
            md.contains(
                "| 1 (cycle starts) **violates** | T11 departs l4 -> l5 | MOVING l4->l5 (G->A) | AT l3 in E | AT l3 in F | A, E, F, G |"
            ),
            "{md}"
        );
        assert!(md.contains("| 0 | (start) | AT l0 in G (waiting) | AT l0 in G (waiting) | AT l0 in G (waiting) | G |"));
        assert!(md.contains("add a synchronization point: T11 waits at l4 (in G)"));
        assert!(md.contains("| T11 | `G* C G D* G A*` | `G* C G D* G* A*` |"), "{md}");
        let h = html(&c, &plan);
        assert!(h.contains("What would fix it:"));
        assert!(h.contains("<code>G* C G F* G* B*</code>"));
        assert!(h.contains("Why it fails:</b> At step 1"));
        assert!(h.contains("which makes <code>!((A | B) &amp; (D | E | &#39;F&#39;))</code> false"), "{h}");
        assert!(h.contains("step 0 is the prefix, run once; steps 1-2 are the cycle, repeated forever"));
        // Step 0: all three groups stand in G, which is shaded grey, not in one group's colour.
        assert!(h.contains("fill=\"#888888\" fill-opacity=\"0.3\""));
        no_links(&h);
        std::fs::write(std::env::temp_dir().join("swarmcheck-report-sample.html"), &h).expect("write /tmp/report-sample.html");
        std::fs::write(std::env::temp_dir().join("swarmcheck-report-sample.md"), &md).expect("write /tmp/report-sample.md");
        // Both example certificates together, for a look at the SMT section too.
        let mut both = c.clone();
        both.obligations.extend(cert("paper-example-1-barrier.json", "paper-example-1").obligations);
        std::fs::write(std::env::temp_dir().join("swarmcheck-report-sample-both.html"), html(&both, &plan)).expect("write");
    }

    #[test]
    fn smt_model_and_explanation_are_shown() {
        let (_, plan) = spec("paper-example-1");
        let c = cert("paper-example-1-barrier.json", "paper-example-1");
        let md = markdown(&c, &plan);
        assert!(md.contains("## REFUTED `barrier/swarm/joint-feasibility`"));
        assert!(md.contains("**Why:** Counterexample: robot at (0, 0)"));
        assert!(md.contains("| `zyp` | 0.4371936470079667948697069983288693058069 |"));
        assert!(md.contains("No repair was suggested."));
        // The proved ones are listed as passed, not as sections.
        assert!(!md.contains("## PROVED"));
        assert!(md.contains("- `barrier/swarm/feasibility-bound` proved: negated claim in QF_NRA"));
        let h = html(&c, &plan);
        assert!(h.contains("<td><code>static_2_y</code></td><td><code>29</code></td>"));
        assert_eq!(h.matches("<svg").count(), 1);
        no_links(&h);
    }

    #[test]
    fn deadlock_lasso_without_cycle_says_so() {
        let (_, plan) = spec("paper-example-1");
        let mut o = own_lasso(&plan);
        o.evidence["lasso"]["cycle"] = json!([]);
        let l = read_evidence(&o.evidence).lasso.expect("lasso");
        let r = read_lasso_against(&o.claim, &l);
        assert!(r.sentence.contains("deadlocks"), "{}", r.sentence);
        let mut c = cert("sample-temporal.json", "paper-example-1");
        c.obligations = vec![o];
        let md = markdown(&c, &plan);
        assert!(!md.contains("repeat forever"));
    }

    #[test]
    fn eventually_claims_explain_that_the_cycle_misses() {
        let l = read_evidence(&cert("sample-temporal.json", "x").obligations[0].evidence).lasso.expect("lasso");
        let r = read_lasso_against("G F 'C'", &l);
        assert!(r.sentence.contains("`C` holds at no step of the cycle (steps 1..2)"), "{}", r.sentence);
        assert!(r.sentence.contains("re-checked"));
        let r = read_lasso_against("G F 'A'", &l);
        assert!(r.sentence.contains("does not confirm"), "{}", r.sentence);
    }

    /// Every node of the sample evidence, replaced in turn by values of other
    /// types: rendering never panics and the HTML stays balanced.
    #[test]
    fn mangled_evidence_never_breaks_the_renderers() {
        fn paths(v: &Value, at: String, out: &mut Vec<String>) {
            out.push(at.clone());
            match v {
                Value::Object(m) => m.iter().for_each(|(k, x)| paths(x, format!("{at}/{k}"), out)),
                Value::Array(a) => a.iter().enumerate().for_each(|(i, x)| paths(x, format!("{at}/{i}"), out)),
                _ => {}
            }
        }
        let (text, plan) = spec("paper-example-1");
        let base = cert("sample-temporal.json", "paper-example-1");
        let mut all = Vec::new();
        for k in 0..base.obligations.len() {
            let mut ps = Vec::new();
            paths(&base.obligations[k].evidence, String::new(), &mut ps);
            all.extend(ps.into_iter().map(|p| (k, p)));
        }
        assert!(all.len() > 50);
        for (k, p) in all {
            for repl in [Value::Null, json!(-3.5), json!("<&>"), json!([]), json!({}), json!(["Z", "G"])] {
                let mut c = base.clone();
                if let Some(slot) = c.obligations[k].evidence.pointer_mut(&p) {
                    *slot = repl;
                }
                let h = html(&c, &plan);
                assert_eq!(h.matches("<svg").count(), h.matches("</svg>").count(), "{p}");
                assert!(!h.contains("<&>"), "{p}: unescaped");
                let _ = markdown(&c, &plan);
                let _ = crate::cert::junit::junit(&c);
                let _ = crate::cert::sarif::sarif(&c, "p.json", &text);
            }
        }
    }

    #[test]
    fn unknown_evidence_shapes_fall_back_to_json() {
        let e = read_evidence(&json!({ "lasso": 3, "z": [1] }));
        assert!(e.lasso.is_none());
        assert_eq!(e.rest, Some(json!({ "lasso": 3, "z": [1] })));
        let e = read_evidence(&json!("text"));
        assert_eq!(e.rest, Some(json!("text")));
        assert!(read_evidence(&Value::Null).rest.is_none());
    }

    #[test]
    fn numbers_have_fixed_precision() {
        assert_eq!(num(3.0), "3");
        assert_eq!(num(0.99), "0.99");
        assert_eq!(num(0.00459), "0.00459");
        assert_eq!(num(0.0000459), "4.590e-5");
        assert_eq!(num(1.0 / 3.0), "0.333333");
        assert_eq!(num(-2.5), "-2.5");
    }
}
