//! The plan: wire types for docs/plan-format.md, validation into the typed
//! [`Plan`], and diagnostics that say where and why a plan is rejected.
//!
//! `load` takes the file's text (the binary reads the file): parsing user
//! input does no I/O.

pub mod diag;
pub mod jsonpos;
pub mod model;
pub mod roster;
pub mod run;
pub mod starter;
pub mod validate;
pub mod wire;

pub use diag::{Diagnostic, PlanError};
pub use model::*;
pub use roster::{GroupEntry, RobotEntry, Roster, TeamEntry};

use jsonpos::{Outline, Position, PositionIndex, ScalarProblem};

/// The plan format version this build reads.
pub use wire::FORMAT_VERSION;

/// Parses and validates a plan. `file` names the plan in diagnostics.
///
/// The order of the checks: JSON syntax (with a word for YAML files and for
/// `NaN` and `Infinity`), a top-level object, the format version, keys
/// written twice and numbers a 64-bit float cannot hold, the shape (serde,
/// with a suggestion for a misspelt field), and then the meaning
/// (`validate`), which collects several errors and the plausibility warnings.
pub fn load(file: &str, text: &str) -> Result<Plan, PlanError> {
    let fail = |diagnostics: Vec<Diagnostic>| PlanError { file: file.to_string(), diagnostics };
    let one = |path: &str, position: Position, message: String, hint: Option<String>| {
        fail(vec![Diagnostic { path: path.to_string(), position, message, hint, snippet: None }])
    };
    let outline = match jsonpos::outline(text) {
        Ok(o) => o,
        Err(e) => return Err(fail(vec![syntax_error(text, &e)])),
    };
    let index = PositionIndex::new(text);
    let Outline::Object { version } = outline else {
        return Err(one("", Position { line: 1, column: 1 }, "a plan is a JSON object".into(), None));
    };
    match version {
        None => {
            return Err(one(
                "",
                Position { line: 1, column: 1 },
                "missing the format version field `swarmcheck`".into(),
                Some("start the plan with \"swarmcheck\": 1".into()),
            ))
        }
        Some(v) if v.number != Some(FORMAT_VERSION) => {
            return Err(one(
                "swarmcheck",
                index.find("swarmcheck"),
                format!("plan format version {} is not supported", v.text),
                Some(format!("this swarmcheck reads format version {FORMAT_VERSION}")),
            ))
        }
        Some(_) => {}
    }
    let raw = raw_text_errors(&index);
    if !raw.is_empty() {
        return Err(fail(raw));
    }
    let mut de = serde_json::Deserializer::from_str(text);
    let wire: wire::WirePlan = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let path = if path == "." { String::new() } else { path };
        let inner = e.into_inner();
        // serde_json reports where it noticed the problem; that is the most precise spot.
        let position = if inner.line() > 0 { Position { line: inner.line(), column: inner.column() } } else { index.find(&path) };
        let msg = inner.to_string();
        let msg = msg.split(" at line ").next().unwrap_or(&msg);
        // A hand-read field's message carries its hint (what would be valid).
        let (msg, hint) = match msg.split_once(wire::shapes::HINT) {
            Some((m, h)) => (m.to_string(), Some(h.to_string())),
            None => (msg.to_string(), unknown_name_suggestion(msg)),
        };
        one(&path, position, msg, hint)
    })?;
    validate::validate(wire, &index).map_err(fail)
}

/// Numbers in diagnostics: plain up to a million, scientific beyond.
pub(crate) fn show_number(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e7).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

const NUMBER_RANGE_HINT: &str =
    "numbers must be finite 64-bit floats; coordinates and lengths are in metres, at most 1e6 in absolute value (docs/plan-format.md)";

/// The diagnostic for text serde_json cannot read as JSON.
fn syntax_error(text: &str, e: &serde_json::Error) -> Diagnostic {
    let at = Position { line: e.line(), column: e.column() };
    if let Some(position) = looks_like_yaml(text) {
        return Diagnostic {
            path: String::new(),
            position,
            message: "plans are JSON (docs/plan-format.md); this looks like YAML".into(),
            hint: Some("write the plan as one JSON object, `{\"swarmcheck\": 1, \"name\": ..., ...}`; a YAML file can be converted, e.g. with `yq -o json`".into()),
            snippet: None,
        };
    }
    // The position pass reads broken text too: it knows which value the error is in.
    let index = PositionIndex::new(text);
    if let Some(b) = index.bad_scalars.iter().find(|b| b.covers(at) && b.problem != ScalarProblem::Underflow) {
        let (message, hint) = match b.problem {
            ScalarProblem::NonFinite => (
                format!("not valid JSON: `{}` where a number is expected; JSON has no NaN or Infinity", b.token),
                NUMBER_RANGE_HINT.to_string(),
            ),
            ScalarProblem::Overflow => {
                (format!("not valid JSON: the number {} is too large for a 64-bit float", b.token), NUMBER_RANGE_HINT.to_string())
            }
            _ => (
                format!("not valid JSON: `{}` is not a value", b.token),
                "a value is a number, a string in double quotes, true, false, null, an array or an object".to_string(),
            ),
        };
        return Diagnostic { path: b.path.clone(), position: b.position, message, hint: Some(hint), snippet: None };
    }
    let msg = e.to_string();
    let msg = msg.split(" at line ").next().unwrap_or(&msg).to_string();
    // A string left open: serde_json stops at the line break inside it (column
    // 0 of the next line) or at the end; the user needs the opening quote.
    if msg.starts_with("control character") || msg.starts_with("EOF while parsing a string") {
        if let Some(open) = open_string_start(text, at) {
            return Diagnostic {
                path: String::new(),
                position: open,
                message: "not valid JSON: the string that starts here is not closed on its line (a JSON string cannot hold a line break)"
                    .into(),
                hint: Some("end it with a double quote `\"` before the line ends; write a line break inside a string as \\n".into()),
                snippet: None,
            };
        }
    }
    Diagnostic { path: String::new(), position: at, message: format!("not valid JSON: {msg}"), hint: None, snippet: None }
}

/// The opening quote of the string still open where the parser stopped
/// (`at`, 1-based line; a column of 0 is the line's start), if one is.
fn open_string_start(text: &str, at: Position) -> Option<Position> {
    let (mut line, mut column) = (1usize, 0usize);
    let (mut open, mut escaped): (Option<Position>, bool) = (None, false);
    for c in text.chars() {
        if line > at.line || (line == at.line && column >= at.column) {
            break;
        }
        column += 1;
        match (open.is_some(), c) {
            (true, _) if escaped => escaped = false,
            (true, '\\') => escaped = true,
            (true, '"') => open = None,
            (false, '"') => open = Some(Position { line, column }),
            _ => {}
        }
        if c == '\n' {
            (line, column) = (line + 1, 0);
        }
    }
    open
}

/// Where a text that is not JSON looks like YAML: its first line that is
/// neither blank nor a `#` comment is `---`, `%YAML ...`, or `key: value`
/// (also `key:` and `- key: value`). Text starting like JSON never does.
fn looks_like_yaml(text: &str) -> Option<Position> {
    let bom = text.starts_with('\u{feff}');
    let (k, line) = text.trim_start_matches('\u{feff}').lines().enumerate().find(|(_, l)| {
        let t = l.trim_start();
        !t.is_empty() && !t.starts_with('#')
    })?;
    let trimmed = line.trim_start();
    let column = line.chars().count() - trimmed.chars().count() + 1 + usize::from(k == 0 && bom);
    let at = Position { line: k + 1, column };
    if trimmed.trim_end() == "---" || trimmed.starts_with("--- ") || trimmed.starts_with("%YAML") {
        return Some(at);
    }
    let item = trimmed.strip_prefix("- ").map(str::trim_start).unwrap_or(trimmed);
    let key_end = item.find(':')?;
    let key = item[..key_end].trim_matches(['"', '\'']);
    let after = &item[key_end + 1..];
    let keyish = !key.is_empty() && key.chars().all(|c| c.is_alphanumeric() || matches!(c, '_' | '-' | ' ' | '.'));
    (keyish && !trimmed.starts_with(['{', '[', '"']) && (after.trim().is_empty() || after.starts_with([' ', '\t']))).then_some(at)
}

/// Errors in the raw text that serde_json would let through: keys written
/// twice (it keeps the last) and numbers too small for a float (it reads 0).
fn raw_text_errors(index: &PositionIndex) -> Vec<Diagnostic> {
    let mut out: Vec<Diagnostic> = index
        .duplicates
        .iter()
        .map(|d| {
            let within = if d.object.is_empty() { "the top-level object".to_string() } else { d.object.clone() };
            Diagnostic {
                path: jsonpos::join_key(&d.object, &d.key),
                position: d.second,
                message: format!(
                    "duplicate key {:?} in {within}: it is already at line {}, column {}",
                    d.key, d.first.line, d.first.column
                ),
                hint: Some("JSON readers keep only one of the two silently; remove one, or rename it if both are meant".into()),
                snippet: None,
            }
        })
        .collect();
    out.extend(index.bad_scalars.iter().filter(|b| b.problem == ScalarProblem::Underflow).map(|b| Diagnostic {
        path: b.path.clone(),
        position: b.position,
        message: format!("the number {} is too small for a 64-bit float and would be read as 0", b.token),
        hint: Some("write 0 if zero is meant; the smallest positive normal float is 2.2e-308".into()),
        snippet: None,
    }));
    out.sort_by_key(|d| d.position);
    out
}

/// For serde's "unknown field `x`, expected one of `a`, `b`" and "unknown
/// variant" messages: the expected name closest to the unknown one.
fn unknown_name_suggestion(msg: &str) -> Option<String> {
    let rest = msg.strip_prefix("unknown field ").or_else(|| msg.strip_prefix("unknown variant "))?;
    let mut quoted = rest.split('`').skip(1).step_by(2);
    let unknown = quoted.next()?;
    let expected: Vec<&str> = quoted.collect();
    diag::did_you_mean_field(unknown, &expected).map(|c| format!("did you mean `{c}`?"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yaml_is_recognized_and_json_is_not_taken_for_yaml() {
        assert_eq!(looks_like_yaml("swarmcheck: 1\nname: x\n"), Some(Position { line: 1, column: 1 }));
        assert_eq!(looks_like_yaml("# a plan\n\n  swarmcheck: 1\n"), Some(Position { line: 3, column: 3 }));
        assert_eq!(looks_like_yaml("---\nswarmcheck: 1\n"), Some(Position { line: 1, column: 1 }));
        assert_eq!(looks_like_yaml("- a\n- b: 1\n"), None);
        assert_eq!(looks_like_yaml("- name: a\n"), Some(Position { line: 1, column: 1 }));
        assert_eq!(looks_like_yaml("{\"swarmcheck\": 1,,}"), None);
        assert_eq!(looks_like_yaml("\"swarmcheck\": 1"), None);
        assert_eq!(looks_like_yaml("hello world"), None);
        assert_eq!(looks_like_yaml("http://x"), None);
    }

    #[test]
    fn unknown_fields_and_variants_get_the_closest_expected_name() {
        let hint = |m: &str| unknown_name_suggestion(m);
        assert_eq!(hint("unknown field `rn`, expected one of `name`, `robots`, `run`, `lts`").as_deref(), Some("did you mean `run`?"));
        assert_eq!(
            hint("unknown variant `centralised`, expected `decentralized` or `centralized`").as_deref(),
            Some("did you mean `centralized`?")
        );
        assert_eq!(hint("unknown field `colour`, expected `name` or `spec`"), None);
        assert_eq!(hint("unknown field `x`, there are no fields"), None);
        assert_eq!(hint("missing field `teams`"), None);
    }

    #[test]
    fn numbers_are_shown_briefly() {
        assert_eq!(show_number(1e300), "1e300");
        assert_eq!(show_number(-0.0), "-0");
        assert_eq!(show_number(0.15), "0.15");
        assert_eq!(show_number(12000.0), "12000");
        assert_eq!(show_number(4e-320), "4e-320");
    }
}
