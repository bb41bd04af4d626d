//! The readable report: report.md and a self-contained report.html.
//!
//! Owns the human rendering of a [`Certificate`]: a summary table with the
//! verdicts first, then one section per refuted, inconclusive or statistical
//! obligation (claim, why, method, evidence, suggested repair), then what
//! passed. The HTML adds inline SVG: the workspace (regions, walls, discs,
//! goals, roadmap) and one small workspace per lasso state with the regions
//! each group occupies.
//!
//! Rooms: [`view`] reads the typed evidence into what both renderings show;
//! this file holds the words both share (numbers, lasso readings, the "why"
//! sentence); [`markdown`], [`html`] and [`svg`] render. No I/O. Both
//! renderings are deterministic: no time stamps, floats printed with a fixed
//! precision, no external resources (no script, font or image links).

mod html;
mod markdown;
pub mod svg;
#[cfg(test)]
pub(crate) mod tests;
mod view;

use std::collections::BTreeSet;
use std::fmt::Write;

pub use html::{html, html_with};
pub use markdown::markdown;
use view::EvidenceView;

use super::evidence::{Evidence, GroupPlace, LassoRecord, Repair, SmtAnswer, StateRecord};
use super::model::{Obligation, ObligationId, Overall, Policy, Settings, Verdict};
use crate::plan::Plan;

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

/// For a shard's partial certificate, what it covers, as the report's header states it.
pub fn shard_line(c: &crate::cert::model::Certificate) -> Option<String> {
    c.shard.as_ref().map(|r| {
        format!(
            "partial certificate: shard {} of {}; its sampled and simulated checks cover only this shard's seed ranges (merge all {} with `swarmcheck merge`)",
            r.index, r.count, r.count
        )
    })
}

/// The certification policy in one line, as the report's header states it.
fn policy_line(p: &Policy) -> String {
    format!(
        "a statistical verdict counts only with a failure-probability bound of at most {} (sampled barrier checks), {} (nominal-kept) or {} (simulation runs); above that it is inconclusive",
        num(p.max_sampled_bound),
        num(p.max_nominal_bound),
        num(p.max_simulation_bound)
    )
}

/// The run's limits; a check that hit one is inconclusive and names it.
fn limits_line(st: &Settings) -> String {
    let timeout = st.timeout_seconds.map(|t| format!(", the whole run at most {} s", num(t))).unwrap_or_default();
    format!(
        "at most {} states and {} MiB per exploration, {} s per z3 query{timeout}",
        st.max_states,
        st.max_memory_mb,
        num(st.solver_timeout_seconds)
    )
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

fn place_text(p: &GroupPlace) -> String {
    match p {
        GroupPlace::At { region, waiting, .. } => {
            format!("in {region}{}", if *waiting { ", waiting" } else { "" })
        }
        GroupPlace::Moving { regions, .. } => format!("{} -> {}", regions[0], regions[1]),
    }
}

/// The groups of the lasso's team as columns: the plan's order first (the
/// team named in the id, else every team), then any other group the states name.
fn group_columns(plan: &Plan, id: &ObligationId, lasso: &LassoRecord) -> Vec<String> {
    let team = id.team();
    let mut cols: Vec<String> = Vec::new();
    let teams: Vec<_> = match plan.teams.iter().find(|t| Some(t.name.as_str()) == team) {
        Some(t) => vec![t],
        None => plan.teams.iter().collect(),
    };
    let named: BTreeSet<&str> = lasso.states().flat_map(|s| s.groups.keys().map(String::as_str)).collect();
    // States spanning several teams list their groups as team/group.
    let several = lasso.states().any(|s| s.groups.keys().any(|k| k.contains('/')));
    for t in teams {
        for g in &t.groups {
            let key = if several { format!("{}/{}", t.name, g.name) } else { g.name.clone() };
            if named.contains(key.as_str()) && !cols.contains(&key) {
                cols.push(key);
            }
        }
    }
    for s in lasso.states() {
        for g in s.groups.keys() {
            if !cols.contains(g) {
                cols.push(g.clone());
            }
        }
    }
    cols
}

fn place_of<'a>(s: &'a StateRecord, g: &str) -> Option<&'a GroupPlace> {
    s.groups.get(g)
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

fn read_lasso_against(claim: &str, lasso: &LassoRecord) -> LassoReading {
    use crate::ltl::{eval::holds_on_lasso, Formula};
    let sets = |v: &[StateRecord]| -> Vec<BTreeSet<String>> { v.iter().map(|s| s.true_props.iter().cloned().collect()).collect() };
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
fn why(o: &Obligation, e: &EvidenceView) -> String {
    let mut parts: Vec<String> = Vec::new();
    if let Some(r) = &o.reason {
        let m = r.message.trim_end();
        parts.push(if m.ends_with('.') { m.to_string() } else { format!("{m}.") });
    }
    if let Some(l) = &e.lasso {
        parts.push(read_lasso_against(&o.claim, l).sentence);
    }
    if let Some(smt) = e.smt {
        match &smt.answer {
            SmtAnswer::Sat { explanation, .. } => parts.push(format!("Counterexample: {explanation}.")),
            SmtAnswer::Unknown if o.verdict == Verdict::Inconclusive => parts.push("The solver gave no answer.".into()),
            _ => {}
        }
    }
    if let Some(st) = &e.stat {
        if o.reason.is_none() && (st.failures > 0 || o.verdict != Verdict::Statistical) {
            parts.push(format!("{} of {} {} fail.", st.failures, st.trials, st.unit));
        }
    }
    if parts.is_empty() {
        parts.push(kind_sentence(o));
    }
    parts.join(" ")
}

/// What a failure of this obligation kind means, when nothing more specific is known.
fn kind_sentence(o: &Obligation) -> String {
    let s = match &o.evidence {
        Evidence::Adjacency(_) => {
            "Some step of the group's controller joins two regions with no passage wide enough for the safety distance."
        }
        Evidence::DeclaredAdjacency(_) => "Some declared adjacency has no passage in the geometry.",
        Evidence::GoalClearance(_) => "The goal is closer than the safety distance to a wall or to one of its region's edges.",
        Evidence::Capacity(_) => "The robots that may be in the region at once do not fit in it with pairwise safety distance.",
        Evidence::Roadmap(_) => "The roadmap comes too close to an obstacle, is disconnected, or some goal sees no node.",
        Evidence::RoadmapCoverage(_) => "The roadmap does not connect every sampled start to its goal inside the move's regions.",
        Evidence::WorstCase(_) => "The worst-case search found a configuration that violates the property.",
        Evidence::DeadlockPrecondition(_) => "A robot can be stopped by a wall between it and its goal with no roadmap route around it.",
        Evidence::Simulation(_) => "A closed-loop run violates the check.",
        Evidence::DoorwayClear(_) => {
            "Robots stand where other groups pass: at a goal or station near a doorway they cross, or waiting at a barrier in a region they pass through."
        }
        Evidence::Coverage(_) => {
            "Some floor belongs to no region: robots never enter it, and the regions' edges that face it are virtual walls."
        }
        Evidence::Consistency(_) => {
            "A closed-loop run contradicts a barrier proof: an internal error of swarmcheck, not a fault of the plan; this certificate cannot be trusted (please report the plan)."
        }
        _ => "The evidence below shows what was found.",
    };
    s.into()
}

/// A one-line account of an obligation's evidence (used by JUnit and SARIF).
pub(crate) fn evidence_summary(o: &Obligation) -> String {
    let e = EvidenceView::of(&o.evidence);
    let mut s = why(o, &e);
    if let Some(l) = &e.lasso {
        let _ = write!(s, " LassoRecord: {} prefix step(s), {} cycle step(s).", l.prefix.len(), l.cycle.len());
    }
    if let Some(st) = &e.stat {
        let _ = write!(s, " Failure probability <= {} at confidence {}.", num(st.upper_bound), num(st.confidence));
    }
    if let Some(r) = e.repair {
        let _ = write!(s, " {}", repair_sentence(r));
    }
    s
}

/// A controller state in words: a run's generated names `l3`, `p0` as the
/// place in the loop or prefix, an `lts` state by its own name.
fn state_words(state: &str) -> String {
    let ordinal = |k: usize| match (k % 10, k % 100) {
        (1, x) if x != 11 => format!("{k}st"),
        (2, x) if x != 12 => format!("{k}nd"),
        (3, x) if x != 13 => format!("{k}rd"),
        _ => format!("{k}th"),
    };
    let numbered = |prefix: char| state.strip_prefix(prefix).and_then(|n| n.parse::<usize>().ok());
    match (numbered('l'), numbered('p')) {
        (Some(k), _) => format!("the {} state of its loop", ordinal(k + 1)),
        (_, Some(k)) => format!("the {} state of its prefix", ordinal(k + 1)),
        _ => format!("its state {state}"),
    }
}

pub(crate) fn repair_sentence(r: &Repair) -> String {
    match r {
        Repair::Found { added_sync_points, .. } => {
            let mut s = String::from("Suggested repair:");
            if added_sync_points.is_empty() {
                s.push_str(" change the runs as below.");
            } else {
                let pts: Vec<String> =
                    added_sync_points.iter().map(|p| format!("{} waits in {} ({})", p.group, p.region, state_words(&p.state))).collect();
                let _ = write!(s, " add a synchronization point: {}.", pts.join("; "));
            }
            s.push_str(" The repaired plan was verified again and passes this obligation.");
            s
        }
        Repair::NotFound { reason, candidates_tried } => match candidates_tried {
            Some(n) => format!("No repair within {n} candidates: {reason}."),
            None => format!("No repair suggested: {reason}."),
        },
    }
}

/// "step 0 is the prefix (run once), steps 1-2 the cycle (repeated forever)".
fn lasso_shape(l: &LassoRecord) -> String {
    let range = |a: usize, b: usize| if a + 1 == b { format!("step {a} is") } else { format!("steps {a}-{} are", b - 1) };
    let (p, n) = (l.prefix.len(), l.len());
    match (p, n - p) {
        (0, 0) => "the run is empty".into(),
        (0, _) => format!("{} the cycle, repeated forever", range(0, n)),
        (_, 0) => format!("{} the whole run, which stops there", range(0, p)),
        _ => format!("{} the prefix, run once; {} the cycle, repeated forever", range(0, p), range(p, n)),
    }
}

/// Method accounts longer than this are written once, in the report's
/// "Methods" part, and each section that uses one refers to it by number.
const LONG_METHOD: usize = 240;

/// The long method accounts of a report's sections, numbered from 1 in the
/// order of first use.
pub(crate) struct Methods(Vec<String>);

/// How a section states its method.
pub(crate) enum MethodRef {
    /// A short account, in full.
    Full(String),
    /// The head of a long account and the number of the full one.
    Shared { head: String, number: usize },
}

impl Methods {
    pub(crate) fn of<'a>(sections: impl Iterator<Item = &'a Obligation>) -> Methods {
        let mut all: Vec<String> = Vec::new();
        for o in sections {
            let line = method_line(o);
            if line.len() > LONG_METHOD && !all.contains(&line) {
                all.push(line);
            }
        }
        Methods(all)
    }

    pub(crate) fn refer(&self, o: &Obligation) -> MethodRef {
        let line = method_line(o);
        match self.0.iter().position(|m| *m == line) {
            Some(k) => MethodRef::Shared { head: method_head(o), number: k + 1 },
            None => MethodRef::Full(line),
        }
    }

    pub(crate) fn all(&self) -> &[String] {
        &self.0
    }
}

/// The algorithm's first clause, with the counts.
fn method_head(o: &Obligation) -> String {
    let m = &o.method;
    let cut = m.algorithm.find([';', ':', '(']).unwrap_or(m.algorithm.len());
    let mut head = m.algorithm[..cut].trim_end().to_string();
    let counts: Vec<String> = [(m.states, "states"), (m.transitions, "transitions"), (m.samples, "samples")]
        .iter()
        .filter_map(|(x, w)| x.map(|x| format!("{x} {w}")))
        .collect();
    if !counts.is_empty() {
        let _ = write!(head, " ({})", counts.join(", "));
    }
    head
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
    if let Evidence::Smt(e) = &o.evidence {
        let limits: Vec<String> = e
            .limits
            .iter()
            .filter_map(|l| {
                let (word, unit) = match l.name.as_str() {
                    "dt_max" => ("dt <=", " s"),
                    "gamma_max" => ("gamma <=", ""),
                    "sensing_radius_min" => ("sensing radius >=", " m"),
                    _ => return None,
                };
                let plan = l.plan_value.map_or_else(String::new, |p| format!(" (the plan's {}{unit})", num(p)));
                Some(format!("{word} {}{unit}{plan}", num(l.value)))
            })
            .collect();
        if !limits.is_empty() {
            let _ = write!(s, "; closed-form limits: {}", limits.join(", "));
        }
    }
    s
}

/// What the findings section is, in both renderings.
const REFERENCE_NOTE: &str = "Statements of the reference checked with this plan's numbers but not about the \
     controller as this plan deploys it: the printed row (9) for an obstacle whose speed is bounded in the \
     infinity norm (the controller uses the ||dp||_1 row, proved above), and joint feasibility stated \
     without the map (walls and obstacles anywhere; the verdict's joint-feasibility uses the plan's map \
     and the obstacles' stated regions).";

const COVERAGE_NOTE: &str = "geometry/coverage: floor that belongs to no region. Robots never use it: the \
     controller keeps every robot in its frame's regions, so a region's edges that face it are virtual walls \
     (robots keep D_s from them, as from a wall). Cover the floor with regions if robots should pass there.";

const DOORWAY_NOTE: &str = "geometry/doorway-clear: robots that stand still where other groups pass. A goal or station \
     closer to a doorway that another group crosses than D_s plus a stopping distance holds that group's robots back, and \
     a group waiting at a barrier in a region others pass through stands in their way. Move the goal or the stations \
     away from the doorway (docs/plan-format.md, \"Stations\"), or put the barrier in a region nobody passes through.";

/// The findings section's title and note, for the findings the certificate has.
pub(super) fn findings_heading(c: &crate::cert::model::Certificate) -> (&'static str, String) {
    let coverage = c.findings.iter().any(|f| matches!(f.evidence, Evidence::Coverage(_)));
    let doorways = c.findings.iter().any(|f| matches!(f.evidence, Evidence::DoorwayClear(_)));
    let reference = c.findings.iter().any(|f| !matches!(f.evidence, Evidence::Coverage(_) | Evidence::DoorwayClear(_)));
    let mut note = Vec::new();
    if coverage {
        note.push(COVERAGE_NOTE);
    }
    if doorways {
        note.push(DOORWAY_NOTE);
    }
    if reference {
        note.push(REFERENCE_NOTE);
    }
    note.push("Findings do not change the verdict.");
    let title = if coverage || doorways { "Findings (not part of the verdict)" } else { "Findings on the reference" };
    (title, note.join(" "))
}

fn detailed(o: &Obligation) -> bool {
    matches!(o.verdict, Verdict::Refuted | Verdict::Inconclusive | Verdict::Statistical)
}

fn anchor(id: &ObligationId) -> String {
    id.to_string().chars().map(|c| if c.is_ascii_alphanumeric() { c } else { '-' }).collect()
}
