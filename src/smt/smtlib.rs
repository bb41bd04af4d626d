//! SMT-LIB2 text helpers: real literals from plan numbers, safe symbols, and
//! the fixed skeleton every obligation script shares.
//!
//! A plan number is printed as the shortest decimal that reads back as the
//! same f64 (the number as written in the plan file), never in exponent form,
//! so the script states exactly the decimal the plan states.

use super::SmtInputError;

/// A real literal for a finite f64: `0.25`, `3.0`, `(- 1.5)`.
pub fn real(x: f64) -> String {
    if x < 0.0 {
        return format!("(- {})", real(-x));
    }
    // Display for f64 never uses exponent notation and round-trips.
    let s = format!("{}", x);
    if s.contains('.') {
        s
    } else {
        format!("{s}.0")
    }
}

/// Rejects NaN and infinities, naming the offending plan field.
pub fn finite(x: f64, what: &str) -> Result<f64, SmtInputError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(SmtInputError::NonFinite { what: what.to_string() })
    }
}

/// A simple SMT-LIB2 symbol derived from a plan name: `<prefix>_<index>_<name>`
/// with every character outside `[A-Za-z0-9_]` replaced by `_`.
pub fn symbol(prefix: &str, index: usize, name: &str) -> String {
    let clean: String = name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect();
    format!("{prefix}_{index}_{clean}")
}

/// Text safe inside a `;` comment line (no newlines, no NUL, ASCII only).
pub fn comment_text(s: &str) -> String {
    s.chars().map(|c| if c.is_ascii_graphic() || c == ' ' { c } else { '?' }).collect()
}

/// Assembles a script: header comments, options, logic, the body
/// (declarations and asserts of the negated claim), check-sat, get-model.
pub fn script(title: &str, claim: &str, logic: &str, body: &str) -> String {
    let mut s = String::new();
    s.push_str(&format!("; swarmcheck proof obligation: {}\n", comment_text(title)));
    for line in claim.lines() {
        s.push_str(&format!("; claim: {}\n", comment_text(line)));
    }
    s.push_str("; this script asserts the NEGATION of the claim: unsat means proved\n");
    s.push_str("(set-option :pp.decimal true)\n");
    s.push_str(&format!("(set-logic {logic})\n"));
    s.push_str(body);
    if !body.ends_with('\n') {
        s.push('\n');
    }
    s.push_str("(check-sat)\n(get-model)\n");
    s
}

/// The part of a script that `Solver::from_string` should load: everything but
/// the option, logic and query commands (which the caller performs itself).
pub fn assertions_only(script: &str) -> String {
    script
        .lines()
        .filter(|l| {
            let t = l.trim_start();
            !(t.starts_with("(set-option") || t.starts_with("(set-logic") || t.starts_with("(check-sat") || t.starts_with("(get-model"))
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The logic named by the script's `(set-logic ...)` line, if any.
pub fn logic_of(script: &str) -> Option<String> {
    script.lines().find_map(|l| {
        let t = l.trim();
        t.strip_prefix("(set-logic ").and_then(|r| r.strip_suffix(')')).map(|r| r.trim().to_string())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn real_literals_are_plain_decimals() {
        assert_eq!(real(0.1), "0.1");
        assert_eq!(real(3.0), "3.0");
        assert_eq!(real(-1.5), "(- 1.5)");
        assert_eq!(real(1e-7), "0.0000001");
        assert_eq!(real(0.0), "0.0");
    }

    #[test]
    fn symbols_are_sanitised() {
        assert_eq!(symbol("violates", 2, "bus-1 (red)"), "violates_2_bus_1__red_");
    }

    #[test]
    fn commands_are_stripped_for_the_api() {
        let s = script("t", "c", "QF_NRA", "(declare-fun x () Real)\n(assert (> x 0.0))");
        assert_eq!(logic_of(&s).as_deref(), Some("QF_NRA"));
        let a = assertions_only(&s);
        assert!(a.contains("(assert (> x 0.0))"));
        assert!(!a.contains("check-sat") && !a.contains("set-logic"));
    }
}
