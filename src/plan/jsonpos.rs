//! Maps JSON paths to line and column in the plan's text.
//!
//! serde_json's `Value` forgets where things were written, so this module
//! walks the (already syntax-checked) text once and records where every value
//! starts. Paths use the form `teams[0].groups[1].run`; object keys that are
//! not identifiers are written `["key"]`. Used only for diagnostics.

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
                '\\' => {
                    if let Some(e) = self.bump() {
                        s.push(match e {
                            'n' => '\n',
                            't' => '\t',
                            other => other,
                        });
                    }
                }
                other => s.push(other),
            }
        }
        s
    }
    fn value(&mut self, path: String) {
        self.index.starts.insert(path.clone(), self.pos());
        match self.peek() {
            Some('{') => {
                self.bump();
                loop {
                    self.skip_ws();
                    match self.peek() {
                        Some('"') => {
                            let key = self.string();
                            self.skip_ws();
                            if self.peek() == Some(':') {
                                self.bump();
                            }
                            self.skip_ws();
                            self.value(join_key(&path, &key));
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
            Some('[') => {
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
                            self.value(join_index(&path, k));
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
            Some('"') => {
                let mut start = self.pos();
                start.column += 1;
                self.index.string_starts.insert(path, start);
                self.string();
            }
            Some(_) => {
                while matches!(self.peek(), Some(c) if !(c.is_whitespace() || c == ',' || c == '}' || c == ']')) {
                    self.bump();
                }
            }
            None => {}
        }
    }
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
}
