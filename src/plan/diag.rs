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
