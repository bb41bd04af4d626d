//! The plan: wire types for docs/plan-format.md, validation into the typed
//! [`Plan`], and diagnostics that say where and why a plan is rejected.
//!
//! `load` takes the file's text (the binary reads the file): parsing user
//! input does no I/O.

pub mod diag;
pub mod jsonpos;
pub mod model;
pub mod run;
pub mod validate;
pub mod wire;

pub use diag::{Diagnostic, PlanError};
pub use model::*;

use jsonpos::{Position, PositionIndex};

/// The plan format version this build reads.
pub const FORMAT_VERSION: u64 = 1;

/// Parses and validates a plan. `file` names the plan in diagnostics.
pub fn load(file: &str, text: &str) -> Result<Plan, PlanError> {
    let fail = |diagnostics: Vec<Diagnostic>| PlanError { file: file.to_string(), diagnostics };
    let one = |path: &str, position: Position, message: String, hint: Option<String>| {
        fail(vec![Diagnostic { path: path.to_string(), position, message, hint, snippet: None }])
    };
    let value: serde_json::Value = serde_json::from_str(text)
        .map_err(|e| one("", Position { line: e.line(), column: e.column() }, format!("not valid JSON: {e}"), None))?;
    let index = PositionIndex::new(text);
    let Some(obj) = value.as_object() else {
        return Err(one("", Position { line: 1, column: 1 }, "a plan is a JSON object".into(), None));
    };
    match obj.get("swarmcheck") {
        None => {
            return Err(one(
                "",
                Position { line: 1, column: 1 },
                "missing the format version field `swarmcheck`".into(),
                Some("start the plan with \"swarmcheck\": 1".into()),
            ))
        }
        Some(v) if v.as_u64() != Some(FORMAT_VERSION) => {
            return Err(one(
                "swarmcheck",
                index.find("swarmcheck"),
                format!("plan format version {v} is not supported"),
                Some(format!("this swarmcheck reads format version {FORMAT_VERSION}")),
            ))
        }
        Some(_) => {}
    }
    let mut de = serde_json::Deserializer::from_str(text);
    let wire: wire::WirePlan = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let path = if path == "." { String::new() } else { path };
        let inner = e.into_inner();
        // serde_json reports where it noticed the problem; that is the most precise spot.
        let position = if inner.line() > 0 { Position { line: inner.line(), column: inner.column() } } else { index.find(&path) };
        let msg = inner.to_string();
        let msg = msg.split(" at line ").next().unwrap_or(&msg).to_string();
        one(&path, position, msg, None)
    })?;
    validate::validate(wire, &index).map_err(fail)
}
