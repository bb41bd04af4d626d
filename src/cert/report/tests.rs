//! The renderers' tests: every spec's plan with a certificate built around
//! its own first team, and the example certificates of tests/data/certs.

use std::collections::BTreeMap;

use super::*;
use crate::cert::evidence::{DeadlockPathEvidence, FormulaEvidence, LassoEvidence, RoadmapEvidence};
use crate::cert::markup::html_escape as esc;
use crate::cert::model::{Certificate, Method, Obligation, Status, StopKind, StopReason};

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

fn place(plan: &Plan, g: &crate::plan::Group, q: usize) -> GroupPlace {
    let st = &g.lts.states[q];
    GroupPlace::At { at: st.name.clone(), region: plan.workspace.regions[st.region].name.clone(), waiting: false }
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
    let mut groups0 = BTreeMap::new();
    for g in &t.groups {
        groups0.insert(g.name.clone(), place(plan, g, g.lts.initial));
    }
    let props = |gs: &BTreeMap<String, GroupPlace>| -> Vec<String> {
        let mut set = BTreeSet::new();
        for v in gs.values() {
            match v {
                GroupPlace::At { region, .. } => {
                    set.insert(region.clone());
                }
                GroupPlace::Moving { regions, .. } => set.extend(regions.iter().cloned()),
            }
        }
        set.into_iter().collect()
    };
    let mut groups1 = groups0.clone();
    groups1.insert(
        g0.name.clone(),
        GroupPlace::Moving { moving: [g0.lts.states[q0].name.clone(), g0.lts.states[q1].name.clone()], regions: [rname(q0), rname(q1)] },
    );
    let mut groups2 = groups0.clone();
    groups2.insert(g0.name.clone(), place(plan, g0, q1));
    let step = |moved: Option<String>, gs: &BTreeMap<String, GroupPlace>| StateRecord { moved, groups: gs.clone(), true_props: props(gs) };
    let claim = format!("G !{}", crate::ltl::print::quote_atom(&rname(q1)));
    let lasso = LassoRecord {
        prefix: vec![step(None, &groups0)],
        cycle: vec![step(Some(format!("{} departs", g0.name)), &groups1), step(Some(format!("{} arrives", g0.name)), &groups2)],
        cycle_closes_with: None,
    };
    Obligation::new(
        format!("temporal/{}/swarm/1", t.name).parse().unwrap(),
        claim.clone(),
        Status::Refuted,
        Method::new("test"),
        Evidence::Lasso(LassoEvidence { formula: claim, group: None, lasso, replayed: true, repair: None }),
    )
    .with_plan_path("teams[0].spec.swarm")
}

fn extra_obligations() -> Vec<Obligation> {
    let open = |id: &str| {
        Obligation::new(
            id.parse().unwrap(),
            "no reachable state <without> a move & \"x\"".into(),
            Status::Inconclusive(StopReason::new(StopKind::Limit, "state limit 5000000 reached")),
            Method::new("breadth-first search"),
            Evidence::Formula(FormulaEvidence { formula: "G F 'x'".into() }),
        )
    };
    let holds = Obligation::new(
        "geometry/roadmap".parse().unwrap(),
        "every roadmap edge is clear".into(),
        Status::Holds,
        Method::new("segment clearance"),
        Evidence::Roadmap(RoadmapEvidence { nodes: 3, edges: 2, faults: vec![] }),
    );
    vec![holds, open("sync/swarm/deadlock"), open("simulation/swarm/progress")]
}

/// A certificate for `plan`: its own lasso, the sample statistical
/// obligation, and extra holds / inconclusive obligations.
pub(crate) fn full_cert(plan: &Plan) -> Certificate {
    let mut c = cert("sample-temporal.json", &plan.name);
    let stat = c.obligations[1].clone();
    c.obligations = vec![own_lasso(plan), stat];
    c.obligations.extend(extra_obligations());
    c.verdict = Certificate::overall(&c.obligations, &c.settings.families);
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
        assert!(md.contains("**Inconclusive:** `sync/swarm/deadlock`, `simulation/swarm/progress`"));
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
        // Cells in the plan's words: a moving group is "FROM -> TO" in regions.
        let start = &plan.workspace.regions[t.groups[0].lts.states[t.groups[0].lts.initial].region].name;
        assert!(md.contains(&format!("| {start} -> ")), "{name}");
        assert!(!md.contains("MOVING l"), "{name}: internal state names in a cell");
        // Statistics and the generic fallback.
        assert!(md.contains("0 failures in 1000 samples; failure probability <= 0.00459 at confidence 0.99"));
        assert!(md.contains("## What passed\n\n- `geometry/roadmap` holds"));
        no_links(&md);
    }
}

#[test]
fn html_of_every_spec_draws_workspace_and_strip() {
    for name in SPECS {
        let (_, plan) = spec(name);
        let c = full_cert(&plan);
        let h = html(&c, &plan);
        assert!(h.starts_with("<!DOCTYPE html>") && h.ends_with("</html>\n"));
        // Workspace + 3 lasso states.
        assert_eq!(h.matches("<svg").count(), 4, "{name}");
        assert_eq!(h.matches("<svg").count(), h.matches("</svg>").count());
        assert_eq!(h.matches("<figure").count(), 3);
        assert!(h.contains("class=\"badge v-refuted\""));
        assert!(h.contains("class=\"badge big v-refuted\""));
        assert!(h.contains("class=\"badge v-inconclusive\""));
        // Every region is drawn and labelled in the big drawing.
        for r in &plan.workspace.regions {
            assert!(h.contains(&format!("<title>region {}</title>", esc(&r.name))), "{name}: {}", r.name);
        }
        assert_eq!(h.matches("stroke-width=\"4\" stroke-linecap").count(), plan.workspace.walls.len(), "{name}: walls in the big drawing");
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
    assert!(md.contains("| 1 (cycle starts) **violates** | T11 departs l4 -> l5 | G -> A | in E | in F | A, E, F, G |"), "{md}");
    assert!(md.contains("| 0 | (start) | in G, waiting | in G, waiting | in G, waiting | G |"));
    assert!(md.contains("add a synchronization point: T11 waits in G (the 5th state of its loop)"), "{md}");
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
    assert!(!md.contains("No repair was suggested"));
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
    let Evidence::Lasso(l) = &o.evidence else { panic!("a lasso") };
    let path = l.lasso.prefix.clone();
    o.evidence = Evidence::DeadlockPath(DeadlockPathEvidence { path });
    let l = EvidenceView::of(&o.evidence).lasso.expect("lasso");
    let r = read_lasso_against(&o.claim, &l);
    assert!(r.sentence.contains("deadlocks"), "{}", r.sentence);
    let mut c = cert("sample-temporal.json", "paper-example-1");
    c.obligations = vec![o];
    let md = markdown(&c, &plan);
    assert!(!md.contains("repeat forever"));
}

#[test]
fn eventually_claims_explain_that_the_cycle_misses() {
    let c = cert("sample-temporal.json", "x");
    let l = EvidenceView::of(&c.obligations[0].evidence).lasso.expect("lasso");
    let r = read_lasso_against("G F 'C'", &l);
    assert!(r.sentence.contains("`C` holds at no step of the cycle (steps 1..2)"), "{}", r.sentence);
    assert!(r.sentence.contains("re-checked"));
    let r = read_lasso_against("G F 'A'", &l);
    assert!(r.sentence.contains("does not confirm"), "{}", r.sentence);
}

#[test]
fn every_evidence_kind_renders_its_facts() {
    let (_, plan) = spec("paper-example-1");
    let mut c = cert("sample-temporal.json", "paper-example-1");
    c.obligations = extra_obligations();
    let md = markdown(&c, &plan);
    assert!(md.contains("state limit 5000000 reached"), "{md}");
    let h = html(&c, &plan);
    assert!(h.contains("Why it is open:</b> state limit 5000000 reached"), "{h}");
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

#[test]
fn root_causes_come_first_and_each_explained_section_names_its_cause() {
    use crate::cert::model::{CauseKind, RootCause};
    let (_, plan) = spec("paper-example-1");
    let mut c = full_cert(&plan);
    let lasso = c.obligations[0].id.clone();
    c.root_causes = vec![RootCause {
        kind: CauseKind::FormulaViolated,
        summary: "Team swarm's controllers violate the formula.".into(),
        remedy: "Add a synchronization point.".into(),
        plan_path: "teams[0].spec.swarm".into(),
        docs: "docs/diagnoses.md#formula-violated".into(),
        explains: vec![lasso.clone()],
        checked_remedies: Vec::new(),
    }];
    let md = markdown(&c, &plan);
    let top = md.find("## Root causes").expect("the causes");
    assert!(top < md.find("## Summary").unwrap());
    assert!(!md.contains("**Refuted:**"), "the causes replace the list of ids");
    let section = md.find(&format!("## REFUTED `{lasso}`")).unwrap();
    assert!(md[section..].find("**Cause 1:** Team swarm's").is_some());
    assert_eq!(md.matches("**Cause 1:**").count(), 1);
    let h = html(&c, &plan);
    assert!(h.find("<h2>Root causes</h2>").unwrap() < h.find("<h2>Summary</h2>").unwrap());
    assert!(h.contains("<b>Cause 1:</b> Team swarm&#39;s") || h.contains("<b>Cause 1:</b> Team swarm's"));
}

#[test]
fn a_long_method_account_is_written_once_and_each_section_links_to_it() {
    let (_, plan) = spec("paper-example-1");
    let mut c = cert("paper-example-1-barrier.json", "paper-example-1");
    // Two sections with the same long account.
    let mut twin = c.obligations.iter().find(|o| detailed(o)).expect("a detailed section").clone();
    twin.method.assumptions = vec!["an assumption long enough to make the account long; ".repeat(6)];
    let mut other = twin.clone();
    other.id = crate::ids::ObligationId::Deadlock { team: "other".into() };
    c.obligations.extend([twin.clone(), other]);
    let md = markdown(&c, &plan);
    let account = super::method_line(&twin);
    assert_eq!(md.matches(account.as_str()).count(), 1, "the long account once");
    let k = md.matches("](#method-").count();
    assert!(k >= 2, "both sections refer to it");
    assert!(md.contains("## Methods"));
    let h = html(&c, &plan);
    assert!(h.contains("<h2>Methods</h2>") && h.contains("href=\"#method-1\"") && h.contains("id=\"method-1\""));
}
