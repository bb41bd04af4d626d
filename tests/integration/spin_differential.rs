//! Differential test against SPIN: random small plans (2 to 4 groups, random
//! runs with dots and prefixes) and random X-free formulas (from the grammar
//! and from templates: mutual exclusion, gathering, response, persistence)
//! are verified by swarmcheck and by SPIN on the exported Promela under weak
//! fairness (`pan -a -f`). Any disagreement fails with the plan printed.
//! A second test runs plans with two teams (whose groups share names)
//! through the export as a user runs it (`export_plan` with `robot/K` and
//! `spec/K`) against `verify`'s own obligations, and re-checks each
//! certificate untouched. Needs `spin` and `cc` (.ci/run installs spin).

use std::process::Command;

use swarmcheck::check::formula::{check_formula, Outcome};
use swarmcheck::check::promela::{export_plan, to_promela, Reading};
use swarmcheck::check::Scope;
use swarmcheck::skeleton::Composition;

const REGIONS: [&str; 4] = ["A", "B", "C", "D"];

/// A small deterministic generator (SplitMix64), so a failing case is reproducible from its index.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

fn random_run(rng: &mut Rng) -> String {
    let token = |rng: &mut Rng| {
        let r = REGIONS[rng.below(4)];
        if rng.below(3) == 0 {
            format!("{r}*")
        } else {
            r.to_string()
        }
    };
    let prefix: Vec<String> = (0..rng.below(3).saturating_sub(1)).map(|_| token(rng)).collect();
    let cycle: Vec<String> = (0..1 + rng.below(4)).map(|_| token(rng)).collect();
    if prefix.is_empty() {
        cycle.join(" ")
    } else {
        format!("{} ; {}", prefix.join(" "), cycle.join(" "))
    }
}

fn random_formula(rng: &mut Rng, depth: usize) -> String {
    let atom = |rng: &mut Rng| REGIONS[rng.below(4)].to_string();
    if depth == 0 {
        return atom(rng);
    }
    let a = random_formula(rng, depth - 1);
    match rng.below(9) {
        0 => format!("!({a})"),
        1 => format!("({a}) & ({})", random_formula(rng, depth - 1)),
        2 => format!("({a}) | ({})", random_formula(rng, depth - 1)),
        3 => format!("F ({a})"),
        4 => format!("G ({a})"),
        5 => format!("({a}) U ({})", random_formula(rng, depth - 1)),
        6 => format!("({a}) R ({})", random_formula(rng, depth - 1)),
        7 => format!("({a}) -> ({})", random_formula(rng, depth - 1)),
        _ => atom(rng),
    }
}

fn template(rng: &mut Rng) -> String {
    let mut r = || REGIONS[rng.below(4)];
    let (a, b, c) = (r(), r(), r());
    match rng.below(5) {
        0 => format!("G !({a} & {b})"),
        1 => format!("G F ({a} & {b} & !{c})"),
        2 => format!("G ({a} -> F {b})"),
        3 => format!("F G ({a} | {b})"),
        _ => format!("G F {a} & G F {b}"),
    }
}

/// A formula with group atoms: `who(rng)` names a group (`g0`, or
/// `t1.g0` in a plan's spec), mixed with region atoms.
fn group_template(rng: &mut Rng, who: &dyn Fn(&mut Rng) -> String) -> String {
    let (g, h) = (who(rng), who(rng));
    let (a, b) = (REGIONS[rng.below(4)], REGIONS[rng.below(4)]);
    match rng.below(6) {
        0 => format!("G !({g}@{a} & {h}@{a})"),
        1 => format!("G F {g}@{a}"),
        2 => format!("G ({g}@{a} -> F {h}@{b})"),
        3 => format!("F G !{g}@{a}"),
        4 => format!("G F ({g}@{a} & !{b})"),
        _ => format!("({g}@{a} U {b}) | G F {h}@{b}"),
    }
}

/// The 2 m x 2 m workspace of four cells A B C D and the robots and
/// controller every random plan shares (JSON members, with a comma after).
const SETTING: &str = r#"
  "workspace": { "boundary": [[0,0],[2,0],[2,2],[0,2]],
    "regions": { "A": { "polygon": [[0,0],[1,0],[1,1],[0,1]] }, "B": { "polygon": [[1,0],[2,0],[2,1],[1,1]] },
                 "C": { "polygon": [[1,1],[2,1],[2,2],[1,2]] }, "D": { "polygon": [[0,1],[1,1],[1,2],[0,2]] } } },
  "robots": { "safety_distance": 0.1, "max_speed": 0.2, "gamma": 10 },
  "controller": { "mode": "decentralized", "dt": 0.05, "nominal_gain": 1 },"#;

fn plan_json(rng: &mut Rng) -> String {
    let groups: Vec<String> =
        (0..2 + rng.below(3)).map(|g| format!(r#"{{ "name": "g{g}", "robots": 1, "run": "{}" }}"#, random_run(rng))).collect();
    format!(
        r#"{{ "swarmcheck": 1, "name": "random", {SETTING}
  "teams": [{{ "name": "t", "spec": {{ "swarm": "true" }}, "groups": [{}] }}] }}"#,
        groups.join(", ")
    )
}

/// SPIN's verdict: Some(true) when it finds a fair acceptance cycle, None when its search was cut short.
pub(crate) fn spin_violates(model: &str, dir: &std::path::Path) -> Option<bool> {
    std::fs::write(dir.join("m.pml"), model).unwrap();
    let run = |cmd: &str, args: &[&str]| {
        Command::new(cmd).args(args).current_dir(dir).output().unwrap_or_else(|e| panic!("cannot run {cmd}: {e}"))
    };
    let o = run("spin", &["-a", "m.pml"]);
    assert!(o.status.success(), "spin -a failed: {}\n{model}", String::from_utf8_lossy(&o.stdout));
    // -O0: these models are small, so compiling pan.c (1.2 s at -O1, 0.4 s at -O0) costs more than running it.
    let o = run("cc", &["-O0", "-DNOREDUCE", "-DNFAIR=3", "-o", "pan", "pan.c"]);
    assert!(o.status.success(), "cc failed: {}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&run("./pan", &["-a", "-f", "-m2000000"]).stdout).to_string();
    assert!(out.contains("errors:"), "unexpected pan output:\n{out}");
    if !out.contains("errors: 0") {
        // A fair acceptance cycle was found and written as a trail: a violation.
        return Some(true);
    }
    // No error, but a search cut short by the depth bound is no verdict.
    (!out.contains("max search depth too small")).then_some(false)
}

#[test]
#[ignore = "slow: the second step of .ci/run runs it, cargo test --locked -- --ignored"]
fn swarmcheck_and_spin_agree_on_random_plans() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = Rng(0x5eed_2026);
    let cases = 40;
    let mut violated = 0;
    for k in 0..cases {
        let text = plan_json(&mut rng);
        let plan = swarmcheck::plan::load("random.json", &text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        let formula_text = if k % 2 == 0 { template(&mut rng) } else { random_formula(&mut rng, 3) };
        let f = swarmcheck::ltl::parse(&formula_text).unwrap();
        let team = &plan.teams[0];
        let ours = check_formula(&[team], 4, &REGIONS, &f, Scope::Team, &swarmcheck::limits::Budget::states(1_000_000));
        let ours = match ours {
            Outcome::Holds { .. } => false,
            Outcome::Violated { .. } => true,
            Outcome::Inconclusive { reason, .. } => panic!("case {k}: inconclusive ({reason}) on {formula_text}\n{text}"),
        };
        let comp = Composition::new(team, 4).unwrap();
        let model = to_promela(&comp, &REGIONS, Some(&f), Reading::Scope(Scope::Team));
        let spin = spin_violates(&model, dir.path()).unwrap_or_else(|| panic!("case {k}: SPIN's depth bound cut the search\n{text}"));
        assert_eq!(ours, spin, "case {k}: swarmcheck says violated={ours}, SPIN says violated={spin} for {formula_text}\nplan:\n{text}");
        violated += usize::from(ours);
    }
    // Both verdicts occur, so the comparison is not vacuous.
    assert!(violated > 0 && violated < cases, "{violated} of {cases} violated");
}

/// Group atoms (`g0@A`) read one group each: swarmcheck's verdict, with
/// its partial-order and symmetry reductions, against SPIN's on the
/// exported model, on random plans whose groups sometimes share one run (so
/// that they are interchangeable but for the atoms that name them).
#[test]
#[ignore = "slow: the second step of .ci/run runs it, cargo test --locked -- --ignored"]
fn group_atoms_agree_with_spin() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = Rng(0x6a70_5eed);
    let cases = 24;
    let mut violated = 0;
    for k in 0..cases {
        let mut text = plan_json(&mut rng);
        if k % 2 == 0 {
            // Every group on the first group's run: twins.
            let plan = swarmcheck::plan::load("random.json", &text).unwrap();
            let run = random_run(&mut rng);
            let groups: Vec<String> =
                (0..plan.teams[0].groups.len()).map(|g| format!(r#"{{ "name": "g{g}", "robots": 1, "run": "{run}" }}"#)).collect();
            text = format!(
                r#"{{ "swarmcheck": 1, "name": "random", {SETTING}
  "teams": [{{ "name": "t", "spec": {{ "swarm": "true" }}, "groups": [{}] }}] }}"#,
                groups.join(", ")
            );
        }
        let formula_text = group_template(&mut rng, &|rng: &mut Rng| format!("g{}", rng.below(2)));
        let with_formula = text.replace(r#""swarm": "true""#, &format!(r#""swarm": "{formula_text}""#));
        let plan = swarmcheck::plan::load("random.json", &with_formula).unwrap_or_else(|e| {
            panic!(
                "{e}
{with_formula}"
            )
        });
        let opts = swarmcheck::verify::Options { families: vec![swarmcheck::cert::model::Family::Temporal], ..Default::default() };
        let v = swarmcheck::verify::verify(&plan, "0", &opts);
        let o = v.certificate.obligations.iter().find(|o| o.id.to_string() == "temporal/t/swarm/1").expect("the swarm obligation");
        let ours = match o.verdict {
            swarmcheck::cert::model::Verdict::Holds => false,
            swarmcheck::cert::model::Verdict::Refuted => true,
            other => panic!(
                "case {k}: {other:?} on {formula_text}
{with_formula}"
            ),
        };
        let model = export_plan(&plan, None, "swarm/1").unwrap();
        let spin = spin_violates(&model, dir.path()).unwrap_or_else(|| panic!("case {k}: SPIN's depth bound cut the search"));
        assert_eq!(ours, spin, "case {k}: swarmcheck says violated={ours}, SPIN says violated={spin} for {formula_text}\nplan:\n{with_formula}\nmodel:\n{model}");
        violated += usize::from(ours);
    }
    assert!(violated > 0 && violated < cases, "{violated} of {cases} violated");
}

/// Resources (rule 8): random plans with one or two doorways locked at
/// capacity 1 or 2, the swarm formula from the templates and the grammar,
/// decided by `verify` (partial-order and symmetry reductions, locks
/// treated as fair) and by SPIN on the export (the locks as guarded
/// counters, their fairness assumed in the formula).
#[test]
#[ignore = "slow: the second step of .ci/run runs it, cargo test --locked -- --ignored"]
fn resources_agree_with_spin() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = Rng(0x7e50_5eed);
    let cases = 20;
    let mut violated = 0;
    for k in 0..cases {
        let text = plan_json(&mut rng);
        let pairs = [["A", "B"], ["B", "C"], ["C", "D"], ["D", "A"]];
        let first = rng.below(4);
        let mut doors = vec![format!(
            r#"{{ "name": "r0", "between": ["{}", "{}"], "capacity": {} }}"#,
            pairs[first][0],
            pairs[first][1],
            1 + rng.below(2)
        )];
        if rng.below(2) == 0 {
            let second = (first + 1 + rng.below(3)) % 4;
            doors.push(format!(r#"{{ "name": "r1", "between": ["{}", "{}"] }}"#, pairs[second][0], pairs[second][1]));
        }
        let formula_text = if k % 2 == 0 { template(&mut rng) } else { random_formula(&mut rng, 2) };
        let with = text
            .replace(r#""swarm": "true""#, &format!(r#""swarm": "{formula_text}""#))
            .replace(r#""teams": ["#, &format!(r#""resources": [{}], "teams": ["#, doors.join(", ")));
        let plan = swarmcheck::plan::load("random.json", &with).unwrap_or_else(|e| panic!("{e}\n{with}"));
        let opts = swarmcheck::verify::Options { families: vec![swarmcheck::cert::model::Family::Temporal], ..Default::default() };
        let v = swarmcheck::verify::verify(&plan, "0", &opts);
        let Some(o) = v.certificate.obligations.iter().find(|o| o.id.to_string() == "temporal/t/swarm/1") else { continue };
        let ours = match o.verdict {
            swarmcheck::cert::model::Verdict::Holds => false,
            swarmcheck::cert::model::Verdict::Refuted => true,
            other => panic!("case {k}: {other:?} on {formula_text}\n{with}"),
        };
        let model = export_plan(&plan, None, "swarm/1").unwrap();
        let spin = spin_violates(&model, dir.path()).unwrap_or_else(|| panic!("case {k}: SPIN's depth bound cut the search"));
        assert_eq!(
            ours, spin,
            "case {k}: swarmcheck says violated={ours}, SPIN says violated={spin} for {formula_text}\nplan:\n{with}\nmodel:\n{model}"
        );
        violated += usize::from(ours);
    }
    assert!(violated > 0 && violated < cases, "{violated} of {cases} violated");
}

/// Two teams of 1 or 2 groups each, named `g0`, `g1` in both teams, with a
/// robot formula per team and a top-level formula.
fn two_team_plan(rng: &mut Rng) -> String {
    let team = |rng: &mut Rng, name: &str| {
        let groups: Vec<String> = (0..1 + rng.below(2))
            .map(|g| format!(r#"{{ "name": "g{g}", "robots": ["{name}_{g}"], "run": "{}" }}"#, random_run(rng)))
            .collect();
        let robot = if rng.below(2) == 0 { template(rng) } else { random_formula(rng, 2) };
        format!(r#"{{ "name": "{name}", "spec": {{ "swarm": "true", "robot": ["{robot}"] }}, "groups": [{}] }}"#, groups.join(", "))
    };
    let (t1, t2) = (team(rng, "t1"), team(rng, "t2"));
    let spec = match rng.below(3) {
        0 => template(rng),
        1 => random_formula(rng, 3),
        // Group atoms of both teams (whose groups share names), qualified.
        _ => group_template(rng, &|rng: &mut Rng| format!("t{}.g0", 1 + rng.below(2))),
    };
    format!(
        r#"{{ "swarmcheck": 1, "name": "random2", {SETTING}
  "teams": [{t1}, {t2}], "spec": "{spec}" }}"#
    )
}

struct Files(std::path::PathBuf);

impl swarmcheck::recheck::RecheckIo for Files {
    fn read(&self, rel: &str) -> Option<String> {
        std::fs::read_to_string(self.0.join(rel)).ok()
    }
    fn z3(&self, _: &str) -> Result<String, String> {
        Err("no z3 in this test".into())
    }
}

#[test]
#[ignore = "slow: the second step of .ci/run runs it, cargo test --locked -- --ignored"]
fn robot_and_top_level_formulas_of_two_teams_agree_with_spin_through_the_export() {
    use swarmcheck::cert::model::{Family, Verdict};
    let dir = tempfile::tempdir().unwrap();
    let mut rng = Rng(0x2_7ea3);
    let cases = 10;
    let mut violated = 0;
    let mut compared = 0;
    for k in 0..cases {
        let text = two_team_plan(&mut rng);
        let plan = swarmcheck::plan::load("random2.json", &text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        let opts = swarmcheck::verify::Options { families: vec![Family::Temporal], ..Default::default() };
        let sha = {
            use sha2::Digest;
            format!("{:x}", sha2::Sha256::digest(text.as_bytes()))
        };
        let v = swarmcheck::verify::verify(&plan, &sha, &opts);
        for (selector, team, id) in [
            ("robot/1", Some("t1"), "temporal/t1/robot/1"),
            ("robot/1", Some("t2"), "temporal/t2/robot/1"),
            ("spec/1", None, "temporal/spec/1"),
        ] {
            let Some(o) = v.certificate.obligations.iter().find(|o| o.id.to_string() == id) else {
                // A conjunct list may be empty (`true` simplified away): nothing to compare.
                continue;
            };
            let ours = match o.verdict {
                Verdict::Holds => false,
                Verdict::Refuted => true,
                other => panic!("case {k}: {id} is {other:?}\n{text}"),
            };
            let model = export_plan(&plan, team, selector).unwrap_or_else(|e| panic!("case {k}: {selector}: {e}\n{text}"));
            let spin = spin_violates(&model, dir.path()).unwrap_or_else(|| panic!("case {k}: SPIN's depth bound cut the search\n{text}"));
            assert_eq!(
                ours, spin,
                "case {k}: {id}: swarmcheck says violated={ours}, SPIN says violated={spin}\nplan:\n{text}\nmodel:\n{model}"
            );
            violated += usize::from(ours);
            compared += 1;
        }
        // The untouched certificate stands, lassos over both teams included.
        let out = dir.path().join(format!("case{k}"));
        swarmcheck::cert::output::write(&out, &v.certificate, &v.files, &plan).unwrap();
        let report = swarmcheck::recheck::recheck(&v.certificate, &plan, text.as_bytes(), &Files(out));
        let failed: Vec<_> = report.items.iter().filter(|(_, c)| matches!(c, swarmcheck::recheck::RecheckOutcome::Failed(_))).collect();
        assert!(failed.is_empty(), "case {k}: {failed:?}\n{text}");
    }
    assert!(compared >= 2 * cases, "only {compared} comparisons");
    assert!(violated > 0 && violated < compared, "{violated} of {compared} violated");
}
