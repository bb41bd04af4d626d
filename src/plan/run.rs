//! The reference's run notation: `G* C G D* G A*`, `A ; G E G A* G B*`.
//!
//! Tokens are separated by blanks or `->`; an optional prefix ends with `;`
//! and the loop after it repeats forever. `R` is a state in region R, `R*` a
//! synchronizing state whose label is its rank among the dotted states of
//! the loop (`1`, `2`, ...) or of the prefix (`p1`, `p2`, ...), `R*name` a
//! state with an explicit label. Parsing does no validation against the
//! plan's regions: it returns the tokens with their character offsets.

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RunState {
    pub region: String,
    pub sync: Option<String>,
    /// Character offsets of the token in the run string.
    pub start: usize,
    pub end: usize,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParsedRun {
    pub prefix: Vec<RunState>,
    pub cycle: Vec<RunState>,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RunError {
    pub start: usize,
    pub end: usize,
    pub message: String,
    pub hint: Option<String>,
}

const RUN_HINT: &str =
    "a run is `[PREFIX ;] LOOP`, states separated by blanks or `->`, each `R`, `R*` (synchronizing) or `R*label`, e.g. `A ; G E* G B*`";

pub fn parse_run(text: &str) -> Result<ParsedRun, RunError> {
    let chars: Vec<char> = text.chars().collect();
    let mut parts: Vec<Vec<RunState>> = vec![Vec::new()];
    let mut semicolons = Vec::new();
    let mut i = 0;
    let err = |start: usize, end: usize, message: String| RunError { start, end, message, hint: Some(RUN_HINT.to_string()) };
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() {
            i += 1;
        } else if c == '-' && chars.get(i + 1) == Some(&'>') {
            i += 2;
        } else if c == ';' {
            semicolons.push(i);
            if semicolons.len() > 1 {
                return Err(err(i, i + 1, "a run has at most one `;` (between the prefix and the loop)".into()));
            }
            parts.push(Vec::new());
            i += 1;
        } else if c.is_ascii_alphabetic() || c == '_' {
            let start = i;
            while i < chars.len() && (chars[i].is_ascii_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            let region: String = chars[start..i].iter().collect();
            let mut sync = None;
            if i < chars.len() && chars[i] == '*' {
                i += 1;
                let ls = i;
                while i < chars.len() && (chars[i].is_ascii_alphanumeric() || chars[i] == '_') {
                    i += 1;
                }
                sync = Some(chars[ls..i].iter().collect::<String>());
            }
            if i < chars.len() && !(chars[i].is_whitespace() || chars[i] == ';' || chars[i] == '-') {
                return Err(err(
                    i,
                    i + 1,
                    format!("unexpected `{}` after the state `{}`", chars[i], &chars[start..i].iter().collect::<String>()),
                ));
            }
            parts.last_mut().expect("parts is never empty").push(RunState { region, sync, start, end: i });
        } else {
            return Err(err(i, i + 1, format!("unexpected `{c}` in a run")));
        }
    }
    let (mut prefix, mut cycle) = if parts.len() == 2 {
        let cycle = parts.pop().unwrap_or_default();
        (parts.pop().unwrap_or_default(), cycle)
    } else {
        (Vec::new(), parts.pop().unwrap_or_default())
    };
    if cycle.is_empty() {
        let at = semicolons.first().map(|s| s + 1).unwrap_or(chars.len());
        return Err(err(at, at + 1, "the run has no loop: at least one state must follow the `;` (or make up the whole run)".into()));
    }
    if !semicolons.is_empty() && prefix.is_empty() {
        return Err(err(semicolons[0], semicolons[0] + 1, "`;` with an empty prefix: leave the `;` out".into()));
    }
    number_dots(&mut prefix, true);
    number_dots(&mut cycle, false);
    Ok(ParsedRun { prefix, cycle })
}

fn number_dots(states: &mut [RunState], in_prefix: bool) {
    let mut k = 0;
    for s in states {
        if let Some(label) = &mut s.sync {
            k += 1;
            if label.is_empty() {
                *label = auto_label(in_prefix, k);
            }
        }
    }
}

/// The label the notation gives the `k`-th (from 1) dotted state of the
/// prefix (`p1`, `p2`, ...) or of the loop (`1`, `2`, ...).
pub fn auto_label(in_prefix: bool, k: usize) -> String {
    if in_prefix {
        format!("p{k}")
    } else {
        k.to_string()
    }
}

/// A run in the notation [`parse_run`] reads: the states as (region,
/// label of a synchronizing state), the first `prefix_len` of them before
/// the `;`. A synchronizing state whose label is the one its rank gives
/// ([`auto_label`]) is written `R*`, any other `R*label`.
pub fn write_run(states: &[(&str, Option<&str>)], prefix_len: usize) -> String {
    let (mut kp, mut kl) = (0, 0);
    let mut tokens = Vec::new();
    for (q, (region, sync)) in states.iter().enumerate() {
        if q == prefix_len && prefix_len > 0 {
            tokens.push(";".to_string());
        }
        let mut tok = region.to_string();
        if let Some(name) = sync {
            let in_prefix = q < prefix_len;
            let k = if in_prefix {
                kp += 1;
                kp
            } else {
                kl += 1;
                kl
            };
            tok.push('*');
            if *name != auto_label(in_prefix, k) {
                tok.push_str(name);
            }
        }
        tokens.push(tok);
    }
    tokens.join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn written_runs_read_back_as_themselves() {
        for text in ["G* C G D* G A*", "A ; G E* G B*", "A* B ; C*x D* E*2", "A*p2 ; B*"] {
            let p = parse_run(text).unwrap();
            let states: Vec<(&str, Option<&str>)> =
                p.prefix.iter().chain(&p.cycle).map(|s| (s.region.as_str(), s.sync.as_deref())).collect();
            let again = parse_run(&write_run(&states, p.prefix.len())).unwrap();
            let strip = |r: &ParsedRun| -> Vec<(String, Option<String>)> {
                r.prefix.iter().chain(&r.cycle).map(|s| (s.region.clone(), s.sync.clone())).collect()
            };
            assert_eq!((strip(&again), again.prefix.len()), (strip(&p), p.prefix.len()), "{text}");
        }
        assert_eq!(write_run(&[("A", Some("p1")), ("B", Some("1")), ("C", Some("r"))], 1), "A* ; B* C*r");
    }

    fn regions(r: &[RunState]) -> Vec<(String, Option<String>)> {
        r.iter().map(|s| (s.region.clone(), s.sync.clone())).collect()
    }

    #[test]
    fn loop_dots_are_numbered_in_order() {
        let r = parse_run("G* C G D* G A*").unwrap();
        assert!(r.prefix.is_empty());
        let got = regions(&r.cycle);
        assert_eq!(got[0], ("G".into(), Some("1".into())));
        assert_eq!(got[3], ("D".into(), Some("2".into())));
        assert_eq!(got[5], ("A".into(), Some("3".into())));
    }

    #[test]
    fn prefix_arrows_and_explicit_labels() {
        let r = parse_run("A* -> B ; G -> E*meet -> G*").unwrap();
        assert_eq!(regions(&r.prefix), vec![("A".into(), Some("p1".into())), ("B".into(), None)]);
        assert_eq!(regions(&r.cycle)[1], ("E".into(), Some("meet".into())));
        assert_eq!(regions(&r.cycle)[2], ("G".into(), Some("2".into())));
    }

    #[test]
    fn errors_point_at_the_problem() {
        assert_eq!(parse_run("A ; ").unwrap_err().start, 3);
        assert_eq!(parse_run("A B % C").unwrap_err().start, 4);
        assert_eq!(parse_run("A ; B ; C").unwrap_err().start, 6);
        assert_eq!(parse_run("").unwrap_err().start, 0);
        assert_eq!(parse_run("A*% B").unwrap_err().start, 2);
    }
}
