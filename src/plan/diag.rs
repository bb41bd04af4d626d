//! Diagnostics for bad plans: where (JSON path, line and column, a caret
//! under the offending part of a formula or run) and what would be valid.
//!
//! The loader collects as many diagnostics as it can before giving up, so a
//! user fixes several mistakes per run. Rendering is plain text; the binary
//! decides where it goes.

use std::fmt;

use super::jsonpos::Position;

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// JSON path of the offending value (`teams[0].groups[1].run`), empty for the whole file.
    pub path: String,
    pub position: Position,
    pub message: String,
    /// What would be valid, or how to fix it.
    pub hint: Option<String>,
    /// For errors inside a string (formula, run): the string and a caret line.
    pub snippet: Option<String>,
}

/// Every diagnostic found in one plan file; never empty.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PlanError {
    pub file: String,
    pub diagnostics: Vec<Diagnostic>,
}

impl fmt::Display for PlanError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, d) in self.diagnostics.iter().enumerate() {
            if k > 0 {
                writeln!(f)?;
            }
            let at = if d.path.is_empty() { String::new() } else { format!(" (at {})", d.path) };
            writeln!(f, "error: {}:{}:{}{}: {}", self.file, d.position.line, d.position.column, at, d.message)?;
            if let Some(s) = &d.snippet {
                for line in s.lines() {
                    writeln!(f, "    {line}")?;
                }
            }
            if let Some(h) = &d.hint {
                writeln!(f, "  hint: {h}")?;
            }
        }
        if self.diagnostics.len() > 1 {
            writeln!(f, "{} errors in {}", self.diagnostics.len(), self.file)?;
        }
        Ok(())
    }
}

impl std::error::Error for PlanError {}

/// Two lines: `text`, and a caret line under characters `start..end`.
pub fn caret(text: &str, start: usize, end: usize) -> String {
    let width = end.saturating_sub(start).max(1);
    format!("{text}\n{}{}", " ".repeat(start), "^".repeat(width))
}

/// Optimal string alignment distance (Levenshtein with adjacent
/// transpositions counting as one edit), over characters.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, v) in d[0].iter_mut().enumerate() {
        *v = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (d[i - 1][j] + 1).min(d[i][j - 1] + 1).min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(d[i - 2][j - 2] + 1);
            }
            d[i][j] = v;
        }
    }
    d[a.len()][b.len()]
}

/// The known name closest to `name`, when it is close enough to be a likely
/// typo: the same but for letter case, or at most 2 edits away and no more
/// edits than half the longer name (so `K` never suggests `A`). When two
/// names are equally close there is no suggestion (`q2` among `q0`, `q1`).
pub fn did_you_mean<'a>(name: &str, candidates: &[&'a str]) -> Option<&'a str> {
    if let Some(c) = candidates.iter().find(|c| c.eq_ignore_ascii_case(name) && **c != name) {
        return Some(c);
    }
    unique_best(name, candidates, |d, longer, _| d <= 2 && 2 * d <= longer)
}

/// The single candidate at the least distance among those `accept(distance,
/// longer length, candidate)` admits; none when that least distance is shared.
fn unique_best<'a>(name: &str, candidates: &[&'a str], accept: impl Fn(usize, usize, &str) -> bool) -> Option<&'a str> {
    let mut best: Option<(usize, &'a str)> = None;
    let mut tied = false;
    for &c in candidates {
        if c == name {
            continue;
        }
        let d = edit_distance(name, c);
        if !accept(d, name.chars().count().max(c.chars().count()), c) {
            continue;
        }
        match best {
            Some((bd, _)) if d > bd => {}
            Some((bd, _)) if d == bd => tied = true,
            _ => {
                best = Some((d, c));
                tied = false;
            }
        }
    }
    best.filter(|_| !tied).map(|(_, c)| c)
}

/// Like [`did_you_mean`], more forgiving for field and variant names, whose
/// candidates are few and long: also a prefix of at least 4 characters
/// (`safety_dist`) and up to a third of the longer name's length in edits.
pub fn did_you_mean_field<'a>(name: &str, candidates: &[&'a str]) -> Option<&'a str> {
    if let Some(c) = did_you_mean(name, candidates) {
        return Some(c);
    }
    let lower = name.to_ascii_lowercase();
    unique_best(&lower, candidates, |d, longer, c| {
        let prefix = lower.len() >= 4 && c.len() >= 4 && (c.starts_with(&lower) || lower.starts_with(c));
        prefix || 3 * d <= longer
    })
}

/// The hint for an unknown name: the likely intended one, if any, then the
/// list of known ones (`what` says what they are: "the plan's regions").
pub fn unknown_name_hint(name: &str, known: &[&str], what: &str) -> String {
    let list = if known.is_empty() { "none".to_string() } else { known.join(", ") };
    match did_you_mean(name, known) {
        Some(c) => format!("did you mean {c:?}? {what} are {list}"),
        None => format!("{what} are {list}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance_counts_transpositions_once() {
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("Garage", "Garage"), 0);
        assert_eq!(edit_distance("Garage", "Grarge"), 2);
        assert_eq!(edit_distance("ab", "ba"), 1);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }

    #[test]
    fn suggestions_only_for_likely_typos() {
        assert_eq!(did_you_mean("Garag", &["Garage", "Hall"]), Some("Garage"));
        assert_eq!(did_you_mean("a", &["A", "B"]), Some("A"));
        assert_eq!(did_you_mean("K", &["A", "B"]), None);
        assert_eq!(did_you_mean("G2", &["G1", "H"]), Some("G1"));
        assert_eq!(did_you_mean("q2", &["q0", "q1"]), None);
        assert_eq!(did_you_mean("Kitchen", &["Garage", "Hall"]), None);
        assert_eq!(did_you_mean_field("safety_dist", &["safety_distance", "max_speed", "gamma"]), Some("safety_distance"));
        assert_eq!(did_you_mean_field("centralised", &["decentralized", "centralized"]), Some("centralized"));
        assert_eq!(did_you_mean_field("specs", &["name", "spec", "teams"]), Some("spec"));
        assert_eq!(did_you_mean_field("colour", &["name", "spec", "teams"]), None);
        assert_eq!(did_you_mean_field("x", &["mode", "dt", "sensing_radius", "nominal_gain"]), None);
        assert_eq!(did_you_mean_field("nominal_gian", &["mode", "dt", "sensing_radius", "nominal_gain"]), Some("nominal_gain"));
    }

    #[test]
    fn the_hint_names_the_suggestion_and_the_list() {
        assert_eq!(
            unknown_name_hint("Garag", &["Garage", "Hall"], "the plan's regions"),
            "did you mean \"Garage\"? the plan's regions are Garage, Hall"
        );
        assert_eq!(unknown_name_hint("Q", &["A", "B"], "the plan's regions"), "the plan's regions are A, B");
    }
}
