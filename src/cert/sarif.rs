//! SARIF 2.1.0 for refuted (error) and inconclusive (warning) obligations,
//! each located at the line of the plan where the formula, run or section it
//! is about is written.

use serde_json::json;

use super::model::{Certificate, Verdict};
use crate::plan::jsonpos::PositionIndex;

pub fn sarif(c: &Certificate, plan_file: &str, plan_text: &str) -> String {
    let index = PositionIndex::new(plan_text);
    let results: Vec<serde_json::Value> = c
        .obligations
        .iter()
        .filter(|o| matches!(o.verdict, Verdict::Refuted | Verdict::Inconclusive))
        .map(|o| {
            let pos = o.plan_path.as_deref().map(|p| index.find(p));
            let (line, column) = pos.map(|p| (p.line, p.column)).unwrap_or((1, 1));
            let why = match o.verdict {
                Verdict::Refuted => "refuted".to_string(),
                _ => format!("inconclusive: {}", o.reason.as_deref().unwrap_or("")),
            };
            json!({
                "ruleId": o.id.split('/').take(2).collect::<Vec<_>>().join("/"),
                "level": if o.verdict == Verdict::Refuted { "error" } else { "warning" },
                "message": { "text": format!("{}: {} ({why})", o.id, o.claim) },
                "locations": [{ "physicalLocation": {
                    "artifactLocation": { "uri": plan_file },
                    "region": { "startLine": line, "startColumn": column }
                }}]
            })
        })
        .collect();
    let doc = json!({
        "$schema": "https://json.schemastore.org/sarif-2.1.0.json",
        "version": "2.1.0",
        "runs": [{
            "tool": { "driver": { "name": "swarmcheck", "version": c.tool.version, "informationUri": "https://swarmcheck.invalid" } },
            "results": results
        }]
    });
    let mut s = serde_json::to_string_pretty(&doc).expect("json");
    s.push('\n');
    s
}
