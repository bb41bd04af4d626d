//! SARIF 2.1.0 (OASIS Static Analysis Results Interchange Format) for code
//! scanning: one result per refuted obligation (level `error`) and per
//! inconclusive one (level `error` too by default, `warning` with
//! [`InconclusiveAs::Skipped`], as in JUnit), located in the plan file at the
//! obligation's `plan_path` (line 1 when it has none).
//!
//! Edge: renders a certificate only; positions come from
//! [`crate::plan::jsonpos::PositionIndex`] over the plan's text. No I/O.

use serde_json::{json, Value};

use super::junit::InconclusiveAs;
use super::model::{Certificate, Obligation, Verdict};
use crate::plan::jsonpos::PositionIndex;

fn message(o: &Obligation) -> String {
    let why = super::report::evidence_summary(o);
    format!("{} `{}` {}: {} — {}", o.family, o.id, o.verdict.as_str(), o.claim, why)
}

pub fn sarif(c: &Certificate, plan_file: &str, plan_text: &str, inconclusive: InconclusiveAs) -> String {
    let index = PositionIndex::new(plan_text);
    let mut rules: Vec<String> = Vec::new();
    let mut results: Vec<Value> = Vec::new();
    let located = |path: &str| {
        let pos = index.find(path);
        (pos.line, pos.column)
    };
    for (k, cause) in c.root_causes.iter().enumerate() {
        let rule = format!("cause/{}", cause.kind);
        if !rules.contains(&rule) {
            rules.push(rule.clone());
        }
        let (line, column) = located(&cause.plan_path);
        let level = if cause_level_is_error(c, cause, inconclusive) { "error" } else { "warning" };
        results.push(json!({
            "ruleId": rule,
            "level": level,
            "message": { "text": format!("cause {}: {} Remedy: {} (explains {} obligation(s); {})", k + 1, cause.summary, cause.remedy, cause.explains.len(), cause.docs) },
            "locations": [location(plan_file, line, column)],
            "properties": { "explains": cause.explains.iter().map(|id| id.to_string()).collect::<Vec<_>>() }
        }));
    }
    for o in &c.obligations {
        let level = match o.verdict {
            Verdict::Refuted => "error",
            Verdict::Inconclusive if inconclusive == InconclusiveAs::Failure => "error",
            Verdict::Inconclusive => "warning",
            _ => continue,
        };
        let rule = o.id.rule();
        if !rules.contains(&rule) {
            rules.push(rule.clone());
        }
        // Located at the plan element its cause comes from (the obstacle's
        // speed, the doorway's wall), else at what the obligation is about.
        let cause = c.cause_of(&o.id);
        let (line, column) = match (cause, &o.plan_path) {
            (Some((_, cause)), _) => located(&cause.plan_path),
            (None, Some(p)) => located(p),
            (None, None) => (1, 1),
        };
        let text = match cause {
            Some((k, _)) => format!("[cause {k}] {}", message(o)),
            None => message(o),
        };
        results.push(json!({
            "ruleId": rule,
            "level": level,
            "message": { "text": text },
            "locations": [location(plan_file, line, column)],
            "properties": { "obligation": o.id.to_string(), "verdict": o.verdict.as_str() }
        }));
    }
    rules.sort();
    let rules: Vec<Value> =
        rules.iter().map(|r| json!({ "id": r, "shortDescription": { "text": format!("swarmcheck obligation {r}") } })).collect();
    let mut doc = document(&c.tool.name, &c.tool.version, rules, plan_file, results);
    let tolerances = c.tolerance_lines();
    if !tolerances.is_empty() {
        doc["runs"][0]["properties"] = json!({ "tolerances": tolerances });
    }
    text(&doc)
}

/// A cause is an error when one of the obligations it explains is reported as one.
fn cause_level_is_error(c: &Certificate, cause: &super::model::RootCause, inconclusive: InconclusiveAs) -> bool {
    c.obligations
        .iter()
        .filter(|o| cause.explains.contains(&o.id))
        .any(|o| o.verdict == Verdict::Refuted || (o.verdict == Verdict::Inconclusive && inconclusive == InconclusiveAs::Failure))
}

fn location(plan_file: &str, line: usize, column: usize) -> Value {
    json!({
        "physicalLocation": {
            "artifactLocation": { "uri": plan_file },
            "region": { "startLine": line, "startColumn": column }
        }
    })
}

/// A SARIF 2.1.0 document with one run of the tool over the plan file, as written.
fn document(name: &str, version: &str, rules: Vec<Value>, plan_file: &str, results: Vec<Value>) -> Value {
    json!({
        "$schema": "https://json.schemastore.org/sarif-2.1.0.json",
        "version": "2.1.0",
        "runs": [{
            "tool": { "driver": { "name": name, "version": version, "rules": rules } },
            "artifacts": [{ "location": { "uri": plan_file } }],
            "results": results
        }]
    })
}

fn text(doc: &Value) -> String {
    let mut s = serde_json::to_string_pretty(doc).unwrap_or_default();
    s.push('\n');
    s
}

/// SARIF for a plan that could not be read: one error result per
/// diagnostic, at its line and column, so CI shows the bad input too.
pub fn bad_input(plan_file: &str, err: &crate::plan::PlanError) -> String {
    let results: Vec<Value> = err
        .diagnostics
        .iter()
        .map(|d| {
            let mut text = d.message.clone();
            if let Some(h) = &d.hint {
                text.push_str(&format!(" (hint: {h})"));
            }
            json!({
                "ruleId": "input/plan",
                "level": "error",
                "message": { "text": text },
                "locations": [{
                    "physicalLocation": {
                        "artifactLocation": { "uri": plan_file },
                        "region": { "startLine": d.position.line.max(1), "startColumn": d.position.column.max(1) }
                    }
                }],
                "properties": { "path": d.path }
            })
        })
        .collect();
    let rules = vec![json!({ "id": "input/plan", "shortDescription": { "text": "the plan is not valid input (exit 2)" } })];
    text(&document("swarmcheck", env!("CARGO_PKG_VERSION"), rules, plan_file, results))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cert::report::tests::{cert, full_cert, spec, SPECS};

    /// The 1-based line on which `needle` first occurs in `text`.
    fn line_of(text: &str, needle: &str) -> usize {
        text.lines().position(|l| l.contains(needle)).map(|i| i + 1).unwrap_or_else(|| panic!("{needle} not in plan"))
    }

    #[test]
    fn rule_ids_drop_team_and_subject() {
        let rule_id = |id: &str| id.parse::<crate::ids::ObligationId>().unwrap().rule();
        assert_eq!(rule_id("temporal/swarm/swarm/3"), "temporal/swarm");
        assert_eq!(rule_id("temporal/t1/robot/1"), "temporal/robot");
        assert_eq!(rule_id("temporal/spec/2"), "temporal/spec");
        assert_eq!(rule_id("geometry/adjacency/swarm/T11"), "geometry/adjacency");
        assert_eq!(rule_id("geometry/roadmap"), "geometry/roadmap");
        assert_eq!(rule_id("barrier/swarm/joint-feasibility"), "barrier/joint-feasibility");
        assert_eq!(rule_id("barrier/swarm/obstacle-soundness/person"), "barrier/obstacle-soundness");
        assert_eq!(rule_id("sync/team2/deadlock"), "sync/deadlock");
    }

    #[test]
    fn results_point_at_the_plan_path() {
        let (text, plan) = spec("paper-example-1");
        let mut c = full_cert(&plan);
        c.obligations[0].plan_path = Some("teams[0].spec.swarm".into());
        c.obligations[3].plan_path = Some("teams[0].groups[1].run".into());
        let out = sarif(&c, "specs/paper-example-1.json", &text, InconclusiveAs::Skipped);
        let v: Value = serde_json::from_str(&out).expect("valid JSON");
        assert_eq!(v["version"], "2.1.0");
        let results = v["runs"][0]["results"].as_array().expect("results");
        assert_eq!(results.len(), 3, "one refuted and two inconclusive");
        let r0 = &results[0];
        assert_eq!(r0["ruleId"], "temporal/swarm");
        assert_eq!(r0["level"], "error");
        let region = &r0["locations"][0]["physicalLocation"]["region"];
        let line = line_of(&text, "\"swarm\": \"G F");
        assert_eq!(region["startLine"], line);
        let col = region["startColumn"].as_u64().expect("column") as usize;
        let l = text.lines().nth(line - 1).unwrap_or_default();
        assert_eq!(l.chars().nth(col - 1), Some('"'), "column {col} of {l:?}");
        assert!(l.chars().skip(col - 1).collect::<String>().starts_with("\"G F"));
        assert_eq!(r0["locations"][0]["physicalLocation"]["artifactLocation"]["uri"], "specs/paper-example-1.json");
        assert!(r0["message"]["text"].as_str().unwrap_or_default().contains("G !"));
        // groups[1].run is T12's run; the obligation without plan_path sits on line 1.
        assert_eq!(results[1]["level"], "warning", "inconclusive, with --inconclusive-as skipped");
        let default: Value = serde_json::from_str(&sarif(&c, "p.json", &text, InconclusiveAs::Failure)).unwrap();
        assert_eq!(default["runs"][0]["results"][1]["level"], "error", "inconclusive is not passed by default");
        assert_eq!(results[1]["locations"][0]["physicalLocation"]["region"]["startLine"], line_of(&text, "\"run\": \"G* C G E* G A*\""));
        assert_eq!(results[2]["locations"][0]["physicalLocation"]["region"]["startLine"], 1);
        let rules: Vec<&str> =
            v["runs"][0]["tool"]["driver"]["rules"].as_array().into_iter().flatten().filter_map(|r| r["id"].as_str()).collect();
        assert_eq!(rules, ["simulation/progress", "sync/deadlock", "temporal/swarm"]);
    }

    #[test]
    fn every_spec_gives_valid_sarif_and_passing_ones_are_absent() {
        for name in SPECS {
            let (text, plan) = spec(name);
            let c = full_cert(&plan);
            let v: Value = serde_json::from_str(&sarif(&c, name, &text, InconclusiveAs::Failure)).expect("valid JSON");
            let ids: Vec<&str> =
                v["runs"][0]["results"].as_array().into_iter().flatten().filter_map(|r| r["properties"]["obligation"].as_str()).collect();
            assert!(!ids.contains(&"geometry/roadmap") && !ids.contains(&"barrier/swarm/sampled/feasible"));
            assert_eq!(ids.len(), 3);
        }
        let c = cert("paper-example-1-barrier.json", "paper-example-1");
        let (text, _) = spec("paper-example-1");
        let v: Value = serde_json::from_str(&sarif(&c, "p.json", &text, InconclusiveAs::Failure)).expect("valid JSON");
        assert_eq!(v["runs"][0]["results"][0]["ruleId"], "barrier/joint-feasibility");
        assert_eq!(v["runs"][0]["results"][0]["locations"][0]["physicalLocation"]["region"]["startLine"], 1);
    }

    #[test]
    fn bad_input_locates_every_diagnostic() {
        let text = "{\n  \"swarmcheck\": 1,\n  \"name\": \"bad name\"\n}\n";
        let err = crate::plan::load("p.json", text).expect_err("an invalid plan");
        let v: Value = serde_json::from_str(&bad_input("p.json", &err)).expect("valid JSON");
        let results = v["runs"][0]["results"].as_array().expect("results");
        assert_eq!(results.len(), err.diagnostics.len());
        assert_eq!(results[0]["level"], "error");
        assert_eq!(results[0]["locations"][0]["physicalLocation"]["region"]["startLine"], err.diagnostics[0].position.line.max(1));
    }
}
