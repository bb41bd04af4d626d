//! Maps JSON paths to line and column in the plan's text.
//!
//! serde_json's `Value` forgets where things were written, so this module
//! walks the (already syntax-checked) text once and records where every value
//! starts. Paths use the form `teams[0].groups[1].run`; object keys that are
//! not identifiers are written `["key"]`. Used only for diagnostics.
//!
//! The same pass finds what serde_json accepts silently or reports poorly:
//! a key written twice in one object (serde keeps the last), numbers that a
//! 64-bit float cannot hold (too large, or so small they would read as 0),
//! and bare words such as `NaN` or `Infinity` where a value belongs.
//!
//! This is the one place of the plan reader that handles untyped JSON: the
//! first look at the text ([`outline`]: is it JSON, an object, of which
//! format version) reads it as a `serde_json::Value` before the wire types
//! read its shape.

use std::collections::BTreeMap;

/// A 1-based line and column (in characters).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Position {
    pub line: usize,
    pub column: usize,
}

/// Where each value of a JSON document starts, by path.
#[derive(Debug, Default)]
pub struct PositionIndex {
    starts: BTreeMap<String, Position>,
    /// For string values: where the string's content begins (after the quote),
    /// so a caret can point inside a formula.
    string_starts: BTreeMap<String, Position>,
    /// Keys written twice in one object, in the order of the second occurrence.
    pub duplicates: Vec<DuplicateKey>,
    /// Number tokens a 64-bit float does not represent, and bare words that
    /// are not JSON values, in text order.
    pub bad_scalars: Vec<BadScalar>,
}

/// A key that occurs twice in one object.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DuplicateKey {
    /// Path of the object holding the key (empty for the top level).
    pub object: String,
    pub key: String,
    /// Where the first and the second occurrence of the key start (their opening quote).
    pub first: Position,
    pub second: Position,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScalarProblem {
    /// A number above f64's range (serde_json rejects it as out of range).
    Overflow,
    /// A nonzero number below f64's range (serde_json silently reads it as 0).
    Underflow,
    /// `NaN`, `Infinity`, `-Infinity`, `inf` or `nan` (any case): not JSON.
    NonFinite,
    /// Any other bare word where a value belongs (serde_json rejects it).
    NotAValue,
}

/// A scalar token the position pass found suspicious.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BadScalar {
    /// Path of the value.
    pub path: String,
    pub position: Position,
    /// The token as written.
    pub token: String,
    pub problem: ScalarProblem,
}

impl BadScalar {
    /// Whether the token covers (or ends right before) `at`, where serde_json
    /// reports a syntax error.
    pub fn covers(&self, at: Position) -> bool {
        at.line == self.position.line && at.column >= self.position.column && at.column <= self.position.column + self.token.chars().count()
    }
}

/// Appends a key to a path in this module's notation.
pub fn join_key(path: &str, key: &str) -> String {
    let ident = !key.is_empty()
        && key.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    match (path.is_empty(), ident) {
        (true, true) => key.to_string(),
        (false, true) => format!("{path}.{key}"),
        (_, false) => format!("{path}[{key:?}]"),
    }
}

pub fn join_index(path: &str, i: usize) -> String {
    format!("{path}[{i}]")
}

impl PositionIndex {
    /// Indexes `text`; on malformed JSON the index is partial (the caller
    /// reports serde_json's own syntax error instead).
    pub fn new(text: &str) -> Self {
        let mut w = Walker { chars: text.chars().collect(), i: 0, line: 1, col: 1, index: PositionIndex::default() };
        w.skip_ws();
        w.value(String::new());
        w.index
    }

    /// The position of the value at `path`, or of its nearest recorded ancestor.
    pub fn find(&self, path: &str) -> Position {
        let mut p = path.to_string();
        loop {
            if let Some(pos) = self.starts.get(&p) {
                return *pos;
            }
            match parent(&p) {
                Some(q) => p = q,
                None => return Position { line: 1, column: 1 },
            }
        }
    }

    /// The position of character `offset` inside the string value at `path`
    /// (valid for strings without escapes or newlines, which formulas are).
    pub fn find_in_string(&self, path: &str, offset: usize) -> Position {
        match self.string_starts.get(path) {
            Some(p) => Position { line: p.line, column: p.column + offset },
            None => self.find(path),
        }
    }
}

fn parent(path: &str) -> Option<String> {
    if path.is_empty() {
        return None;
    }
    let cut = path.rfind(['.', '[']).unwrap_or(0);
    Some(path[..cut].to_string())
}

struct Walker {
    chars: Vec<char>,
    i: usize,
    line: usize,
    col: usize,
    index: PositionIndex,
}

impl Walker {
    fn peek(&self) -> Option<char> {
        self.chars.get(self.i).copied()
    }
    fn bump(&mut self) -> Option<char> {
        let c = self.peek()?;
        self.i += 1;
        if c == '\n' {
            self.line += 1;
            self.col = 1;
        } else {
            self.col += 1;
        }
        Some(c)
    }
    fn pos(&self) -> Position {
        Position { line: self.line, column: self.col }
    }
    fn skip_ws(&mut self) {
        while matches!(self.peek(), Some(c) if c.is_whitespace()) {
            self.bump();
        }
    }
    fn string(&mut self) -> String {
        // at the opening quote
        self.bump();
        let mut s = String::new();
        while let Some(c) = self.bump() {
            match c {
                '"' => break,
                '\\' => match self.bump() {
                    Some('n') => s.push('\n'),
                    Some('t') => s.push('\t'),
                    Some('r') => s.push('\r'),
                    Some('b') => s.push('\u{8}'),
                    Some('f') => s.push('\u{c}'),
                    Some('u') => {
                        let hi = self.hex4();
                        let code = match hi {
                            Some(h) if (0xD800..0xDC00).contains(&h) && self.peek() == Some('\\') => {
                                // a surrogate pair: \uD83D\uDE00
                                let save = (self.i, self.line, self.col);
                                self.bump();
                                match (self.bump(), self.hex4()) {
                                    (Some('u'), Some(lo)) if (0xDC00..0xE000).contains(&lo) => {
                                        Some(0x10000 + ((h - 0xD800) << 10) + (lo - 0xDC00))
                                    }
                                    _ => {
                                        (self.i, self.line, self.col) = save;
                                        None
                                    }
                                }
                            }
                            other => other,
                        };
                        s.push(code.and_then(char::from_u32).unwrap_or('\u{fffd}'));
                    }
                    Some(other) => s.push(other),
                    None => break,
                },
                other => s.push(other),
            }
        }
        s
    }
    fn hex4(&mut self) -> Option<u32> {
        let mut v = 0;
        for _ in 0..4 {
            let d = self.peek()?.to_digit(16)?;
            self.bump();
            v = v * 16 + d;
        }
        Some(v)
    }
    /// Records where the value at `path` starts and walks over it.
    fn value(&mut self, path: String) {
        self.index.starts.insert(path.clone(), self.pos());
        match self.peek() {
            Some('{') => self.object(&path),
            Some('[') => self.array(&path),
            Some('"') => {
                let mut start = self.pos();
                start.column += 1;
                self.index.string_starts.insert(path, start);
                self.string();
            }
            Some(_) => self.scalar(path),
            None => {}
        }
    }

    /// Walks an object's members (at its `{`), noting a key written twice.
    fn object(&mut self, path: &str) {
        self.bump();
        let mut seen: BTreeMap<String, Position> = BTreeMap::new();
        loop {
            self.skip_ws();
            match self.peek() {
                Some('"') => {
                    let at = self.pos();
                    let key = self.string();
                    if let Some(first) = seen.get(&key) {
                        self.index.duplicates.push(DuplicateKey { object: path.to_string(), key: key.clone(), first: *first, second: at });
                    } else {
                        seen.insert(key.clone(), at);
                    }
                    self.skip_ws();
                    if self.peek() == Some(':') {
                        self.bump();
                    }
                    self.skip_ws();
                    self.value(join_key(path, &key));
                    self.skip_ws();
                    if self.peek() == Some(',') {
                        self.bump();
                    }
                }
                Some('}') => {
                    self.bump();
                    return;
                }
                _ => return,
            }
        }
    }

    /// Walks an array's items (at its `[`).
    fn array(&mut self, path: &str) {
        self.bump();
        let mut k = 0;
        loop {
            self.skip_ws();
            match self.peek() {
                Some(']') => {
                    self.bump();
                    return;
                }
                None => return,
                _ => {
                    let before = self.i;
                    self.value(join_index(path, k));
                    k += 1;
                    self.skip_ws();
                    if self.peek() == Some(',') {
                        self.bump();
                    }
                    if self.i == before {
                        return;
                    }
                }
            }
        }
    }

    /// Reads a bare token (a number, `true`, `false`, `null`, or a word that
    /// is no JSON value) and notes it when it is suspicious.
    fn scalar(&mut self, path: String) {
        let at = self.pos();
        let mut token = String::new();
        while let Some(c) = self.peek().filter(|c| !(c.is_whitespace() || matches!(c, ',' | '}' | ']' | ':' | '{' | '[' | '"'))) {
            token.push(c);
            self.bump();
        }
        if token.is_empty() {
            // a stray delimiter; the syntax check reports it
            return;
        }
        if let Some(problem) = scalar_problem(&token) {
            self.index.bad_scalars.push(BadScalar { path, position: at, token, problem });
        }
    }
}

/// The top of a plan's text, read before its shape.
#[derive(Debug, PartialEq, Eq)]
pub enum Outline {
    /// The text is JSON but not an object.
    NotAnObject,
    /// An object, with its format version field when it has one.
    Object { version: Option<Version> },
}

/// The format version field as written.
#[derive(Debug, PartialEq, Eq)]
pub struct Version {
    /// The value when it is a non-negative integer.
    pub number: Option<u64>,
    /// The value as compact JSON, for messages.
    pub text: String,
}

/// Reads `text` as JSON and says whether it is an object and what its
/// `swarmcheck` field holds; serde_json's own error when it is not JSON.
pub fn outline(text: &str) -> Result<Outline, serde_json::Error> {
    let value: serde_json::Value = serde_json::from_str(text)?;
    Ok(match value.as_object() {
        None => Outline::NotAnObject,
        Some(obj) => Outline::Object { version: obj.get("swarmcheck").map(|v| Version { number: v.as_u64(), text: v.to_string() }) },
    })
}

/// What is wrong with a bare token, if anything.
fn scalar_problem(token: &str) -> Option<ScalarProblem> {
    if matches!(token, "true" | "false" | "null") {
        return None;
    }
    let unsigned = token.strip_prefix(['-', '+']).unwrap_or(token).to_ascii_lowercase();
    if matches!(unsigned.as_str(), "nan" | "inf" | "infinity") {
        return Some(ScalarProblem::NonFinite);
    }
    if !is_json_number(token) {
        return Some(ScalarProblem::NotAValue);
    }
    let v: f64 = token.parse().ok()?;
    if v.is_infinite() {
        return Some(ScalarProblem::Overflow);
    }
    let mantissa = token.split(['e', 'E']).next().unwrap_or(token);
    if v == 0.0 && mantissa.chars().any(|c| ('1'..='9').contains(&c)) {
        return Some(ScalarProblem::Underflow);
    }
    None
}

/// JSON's number grammar: `-? (0 | [1-9][0-9]*) (. [0-9]+)? ([eE] [+-]? [0-9]+)?`.
fn is_json_number(t: &str) -> bool {
    let b = t.as_bytes();
    let mut i = 0;
    let digits = |i: &mut usize| {
        let s = *i;
        while *i < b.len() && b[*i].is_ascii_digit() {
            *i += 1;
        }
        *i > s
    };
    if b.first() == Some(&b'-') {
        i += 1;
    }
    if b.get(i) == Some(&b'0') {
        i += 1;
    } else if !digits(&mut i) {
        return false;
    }
    if b.get(i) == Some(&b'.') {
        i += 1;
        if !digits(&mut i) {
            return false;
        }
    }
    if matches!(b.get(i), Some(b'e' | b'E')) {
        i += 1;
        if matches!(b.get(i), Some(b'+' | b'-')) {
            i += 1;
        }
        if !digits(&mut i) {
            return false;
        }
    }
    i == b.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_nested_values_and_string_offsets() {
        let text = "{\n  \"a\": [1, {\"b\": \"G F x\"}],\n  \"weird key\": 3\n}";
        let idx = PositionIndex::new(text);
        assert_eq!(idx.find("a[1].b"), Position { line: 2, column: 18 });
        assert_eq!(idx.find_in_string("a[1].b", 2), Position { line: 2, column: 21 });
        assert_eq!(idx.find("[\"weird key\"]"), Position { line: 3, column: 16 });
        // unknown child falls back to the nearest ancestor
        assert_eq!(idx.find("a[1].b.c"), Position { line: 2, column: 18 });
    }

    #[test]
    fn duplicate_keys_are_found_in_every_object() {
        let text = "{\n  \"a\": {\"x\": 1, \"y\": 2, \"x\": 3},\n  \"b\": [{\"k\": 1, \"\\u006b\": 2}],\n  \"a\": 0\n}";
        let idx = PositionIndex::new(text);
        let got: Vec<(&str, &str, Position, Position)> =
            idx.duplicates.iter().map(|d| (d.object.as_str(), d.key.as_str(), d.first, d.second)).collect();
        assert_eq!(
            got,
            vec![
                ("a", "x", Position { line: 2, column: 9 }, Position { line: 2, column: 25 }),
                ("b[0]", "k", Position { line: 3, column: 10 }, Position { line: 3, column: 18 }),
                ("", "a", Position { line: 2, column: 3 }, Position { line: 4, column: 3 }),
            ]
        );
    }

    #[test]
    fn bad_scalars_are_classified() {
        let text = "{\"a\": [NaN, -Infinity, 1e400, 1e-400, 0e-999, 4e-320, -0.0, nul, 12]}";
        let idx = PositionIndex::new(text);
        let got: Vec<(&str, &str, ScalarProblem)> =
            idx.bad_scalars.iter().map(|b| (b.path.as_str(), b.token.as_str(), b.problem)).collect();
        assert_eq!(
            got,
            vec![
                ("a[0]", "NaN", ScalarProblem::NonFinite),
                ("a[1]", "-Infinity", ScalarProblem::NonFinite),
                ("a[2]", "1e400", ScalarProblem::Overflow),
                ("a[3]", "1e-400", ScalarProblem::Underflow),
                ("a[7]", "nul", ScalarProblem::NotAValue),
            ]
        );
        assert_eq!(idx.bad_scalars[0].position, Position { line: 1, column: 8 });
        assert!(idx.bad_scalars[0].covers(Position { line: 1, column: 8 }));
        assert!(idx.bad_scalars[1].covers(Position { line: 1, column: 14 }));
    }

    #[test]
    fn the_walker_survives_broken_text() {
        for text in [
            "",
            "{",
            "{\"a\"",
            "{\"a\": ",
            "[1, 2",
            "{\"a\": [}",
            "\"abc",
            "{\"a\": \"\\u12",
            "{,,,}",
            "[,,]",
            "{\"a\" 1 \"b\": 2}",
            "}{",
            "\"\\uD800\\u0041\"",
        ] {
            let _ = PositionIndex::new(text);
        }
    }
}
