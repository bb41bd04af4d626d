//! The LTL parser: text in the Spot/SPIN syntax of docs/plan-format.md ("LTL
//! syntax") to a [`Formula`], with character offsets for every atom and for
//! every error so the caller can underline the offending part of the text.
//!
//! Edge: this file knows the concrete syntax only. It does not know which
//! region names exist (the caller checks atoms against the plan using the
//! [`AtomSpan`]s) and does no I/O.
//!
//! Shape: a hand-written lexer into spanned tokens, then a precedence-climbing
//! recursive-descent parser. Precedence, loosest first: `<->` (right
//! associative), `->` (right associative), `|`, `&`, the binary temporal
//! operators `U R W M` (right associative, as in Spot), then the unary
//! operators `! X F G`. Nesting depth is bounded so that no input can exhaust
//! the stack.
//!
//! Group atoms: a word followed without spaces by `@` and a region
//! (`dA@wardA`), or a team, `.`, a group, `@` and a region
//! (`hospital.dA@wardA`), is one atom whose name is that text; it is never
//! split into operators. Spot has no such word (`@` is not in its syntax),
//! so it reads only the quoted form, `"dA@wardA"`, which is the same atom
//! here ([`crate::ltl::GroupAtom`] reads the name).
//!
//! Words glued to operators, as Spot reads them: a bare word that starts with
//! `X`, `F` or `G` followed by a letter or `_` is that unary operator applied
//! to the rest of the word, again by this rule (`Fp1` is `F p1`, `GFa` is
//! `G F a`, `XFoo` is `X F oo`, `GF` is `G F`; `F1` is an atom). Spot prints
//! formulas that way (`G(p0 -> Fp1)`), so its output reads here as it does in
//! Spot. Inside a plan ([`parse_in_plan`]) a word of two or more letters that
//! is one of the plan's region names is that region instead (`Garage` needs
//! no quotes), and the word is reported as [`Ambiguous`] so the plan can warn
//! that Spot reads it otherwise. A single operator letter is always the
//! operator.

use std::fmt;

use crate::ltl::Formula;

/// One occurrence of an atom in the parsed text; `start..end` are char offsets
/// (quotes included for a quoted atom).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AtomSpan {
    pub name: String,
    pub start: usize,
    pub end: usize,
    /// When the atom is the rest of a word split after operators (`p1` of
    /// `Fp1`): the whole word and its start.
    pub split_from: Option<(String, usize)>,
}

/// A word of a plan's formula that is a region name and that Spot would read
/// as operators applied to the rest (`Garage`: G arage); char offsets.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Ambiguous {
    pub word: String,
    pub start: usize,
    pub end: usize,
    /// How Spot reads it (`G arage`).
    pub spot_reading: String,
}

/// Why a text is not a formula; `start..end` are char offsets into the text
/// (`start == end == len` for "unexpected end of formula").
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParseError {
    pub start: usize,
    pub end: usize,
    pub message: String,
    pub hint: Option<String>,
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} (at character {})", self.message, self.start)?;
        if let Some(hint) = &self.hint {
            write!(f, "; hint: {hint}")?;
        }
        Ok(())
    }
}

impl std::error::Error for ParseError {}

/// Deepest formula tree accepted; deeper inputs are rejected with an error
/// instead of risking a stack overflow in the recursive passes downstream.
pub const MAX_DEPTH: usize = 500;

/// Bound on the recursion of the descent itself (a parenthesis costs four
/// levels, a unary operator one).
const MAX_NESTING: usize = 1000;

/// Parses an LTL formula.
pub fn parse(text: &str) -> Result<Formula, ParseError> {
    parse_with_atoms(text).map(|(f, _)| f)
}

/// Parses an LTL formula and also returns every atom occurrence, in text
/// order, with its char offsets.
pub fn parse_with_atoms(text: &str) -> Result<(Formula, Vec<AtomSpan>), ParseError> {
    parse_in_plan(text, &|_| false).map(|(f, atoms, _)| (f, atoms))
}

/// As [`parse_with_atoms`], reading a bare word that `is_region` accepts (and
/// that is longer than one letter) as that region even where Spot would split
/// it; such words are also returned, for a warning.
pub fn parse_in_plan(text: &str, is_region: &dyn Fn(&str) -> bool) -> Result<(Formula, Vec<AtomSpan>, Vec<Ambiguous>), ParseError> {
    let chars: Vec<char> = text.chars().collect();
    let mut ambiguous = Vec::new();
    let tokens = lex(&chars, is_region, &mut ambiguous)?;
    let mut parser = Parser { tokens, pos: 0, len: chars.len(), atoms: Vec::new(), nesting: 0 };
    let (formula, _) = parser.equiv()?;
    if let Some(tok) = parser.peek() {
        let tok = tok.clone();
        return Err(match tok.kind {
            Tok::RParen => ParseError { start: tok.start, end: tok.end, message: "unmatched `)`".to_string(), hint: None },
            _ => {
                let hint = letter_hint(&tok);
                ParseError {
                    start: tok.start,
                    end: tok.end,
                    message: format!("expected a binary operator or the end of the formula, found {}", describe(&tok)),
                    hint,
                }
            }
        });
    }
    Ok((formula, parser.atoms, ambiguous))
}

/// Two lines: `text`, then spaces and carets under chars `err_start..err_end`
/// (at least one caret, placed after the text for an error at its end).
/// Tabs and line breaks in the text are shown as spaces so the caret lines up.
pub fn render_caret(text: &str, err_start: usize, err_end: usize) -> String {
    let shown: String = text.chars().map(|c| if c.is_whitespace() { ' ' } else { c }).collect();
    let width = err_end.saturating_sub(err_start).max(1);
    format!("{shown}\n{}{}", " ".repeat(err_start), "^".repeat(width))
}

// ---------------------------------------------------------------- lexer

#[derive(Clone, Debug, PartialEq, Eq)]
enum Tok {
    True,
    False,
    Atom(String),
    Not,
    And,
    Or,
    Implies,
    Equiv,
    Next,
    Finally,
    Globally,
    Until,
    Release,
    WeakUntil,
    StrongRelease,
    LParen,
    RParen,
}

#[derive(Clone, Debug)]
struct Token {
    kind: Tok,
    start: usize,
    end: usize,
    /// The source text of the token.
    text: String,
    /// For an operator written as a bare letter: the whole word it came from
    /// (`GF` for both tokens of `GF`), so a hint can suggest quoting it.
    word: Option<String>,
    /// For an atom that is the rest of a split word: the word and its start.
    from: Option<(String, usize)>,
}

/// Whether Spot splits the word after its first letter: `X`, `F` or `G`
/// followed by a letter or `_`.
pub(crate) fn spot_splits(word: &str) -> bool {
    let mut cs = word.chars();
    matches!(cs.next(), Some('X' | 'F' | 'G')) && cs.next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
}

/// How Spot reads a bare word: `Garage` is `G arage`, `GF` is `G F`.
pub fn spot_reading(word: &str) -> String {
    let mut parts = Vec::new();
    let mut r = word;
    while spot_splits(r) {
        parts.push(r[..1].to_string());
        r = &r[1..];
    }
    parts.push(r.to_string());
    parts.join(" ")
}

/// The tokens of a bare word starting at char `start` (see the module
/// comment): operators split off its front while Spot would split it, then
/// an atom, a constant or an operator letter.
fn split_word(word: &str, start: usize, is_region: &dyn Fn(&str) -> bool, tokens: &mut Vec<Token>, ambiguous: &mut Vec<Ambiguous>) {
    let chars: Vec<char> = word.chars().collect();
    let whole = Some(word.to_string());
    let mut k = 0;
    loop {
        let rest: String = chars[k..].iter().collect();
        let at = start + k;
        let end = start + chars.len();
        if rest == "true" || rest == "false" {
            let kind = if rest == "true" { Tok::True } else { Tok::False };
            tokens.push(Token { kind, start: at, end, text: rest, word: None, from: None });
            return;
        }
        if chars.len() - k > 1 && is_region(&rest) {
            if spot_splits(&rest) {
                ambiguous.push(Ambiguous { word: rest.clone(), start: at, end, spot_reading: spot_reading(&rest) });
            }
            tokens.push(Token { kind: Tok::Atom(rest.clone()), start: at, end, text: rest, word: None, from: None });
            return;
        }
        if chars.len() - k == 1 {
            if let Some(kind) = op_letter(chars[k]) {
                tokens.push(Token { kind, start: at, end, text: rest, word: whole, from: None });
                return;
            }
        } else if spot_splits(&rest) {
            let kind = op_letter(chars[k]).unwrap_or(Tok::Next);
            tokens.push(Token { kind, start: at, end: at + 1, text: chars[k].to_string(), word: whole.clone(), from: None });
            k += 1;
            continue;
        }
        let from = (k > 0).then(|| (word.to_string(), start));
        tokens.push(Token { kind: Tok::Atom(rest.clone()), start: at, end, text: rest, word: None, from });
        return;
    }
}

fn op_letter(c: char) -> Option<Tok> {
    Some(match c {
        'X' => Tok::Next,
        'F' => Tok::Finally,
        'G' => Tok::Globally,
        'U' => Tok::Until,
        'R' | 'V' => Tok::Release,
        'W' => Tok::WeakUntil,
        'M' => Tok::StrongRelease,
        _ => return None,
    })
}

/// The operator and parenthesis symbols, longest first where one is the
/// prefix of another.
const SYMBOLS: [(&str, Tok); 16] = [
    ("<->", Tok::Equiv),
    ("<=>", Tok::Equiv),
    ("->", Tok::Implies),
    ("=>", Tok::Implies),
    ("<>", Tok::Finally),
    ("[]", Tok::Globally),
    ("&&", Tok::And),
    ("/\\", Tok::And),
    ("||", Tok::Or),
    ("\\/", Tok::Or),
    ("&", Tok::And),
    ("|", Tok::Or),
    ("!", Tok::Not),
    ("~", Tok::Not),
    ("(", Tok::LParen),
    (")", Tok::RParen),
];

/// The spanned tokens of `chars`, words read with `is_region` (the words
/// Spot reads otherwise pushed to `ambiguous`).
fn lex(chars: &[char], is_region: &dyn Fn(&str) -> bool, ambiguous: &mut Vec<Ambiguous>) -> Result<Vec<Token>, ParseError> {
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        if c.is_ascii_alphabetic() || c == '_' {
            i = lex_word(chars, i, is_region, &mut tokens, ambiguous)?;
            continue;
        }
        let token = match symbol_at(chars, i) {
            Some(token) => token,
            None if c == '"' || c == '\'' => quoted_atom(chars, i)?,
            None if c.is_ascii_digit() => constant(chars, i)?,
            None => {
                let hint = (c == '@').then(|| "a group atom is written group@region or team.group@region, without spaces".to_string());
                return Err(ParseError { start: i, end: i + 1, message: format!("unknown character `{c}`"), hint });
            }
        };
        i = token.end;
        tokens.push(token);
    }
    Ok(tokens)
}

/// Lexes the word starting at char `start`: a group atom, or the tokens of
/// a bare word (see [`split_word`]). Returns the char after it.
fn lex_word(
    chars: &[char],
    start: usize,
    is_region: &dyn Fn(&str) -> bool,
    tokens: &mut Vec<Token>,
    ambiguous: &mut Vec<Ambiguous>,
) -> Result<usize, ParseError> {
    let j = identifier_end(chars, start);
    if let Some(end) = group_atom_end(chars, j)? {
        let text: String = chars[start..end].iter().collect();
        tokens.push(Token { kind: Tok::Atom(text.clone()), start, end, text, word: None, from: None });
        return Ok(end);
    }
    let word: String = chars[start..j].iter().collect();
    split_word(&word, start, is_region, tokens, ambiguous);
    Ok(j)
}

/// The operator or parenthesis symbol at char `i`, if one starts there.
fn symbol_at(chars: &[char], i: usize) -> Option<Token> {
    SYMBOLS.iter().find_map(|(sym, kind)| {
        let n = sym.chars().count();
        (i + n <= chars.len() && chars[i..i + n].iter().copied().eq(sym.chars())).then(|| Token {
            kind: kind.clone(),
            start: i,
            end: i + n,
            text: sym.to_string(),
            word: None,
            from: None,
        })
    })
}

/// The quoted atom whose opening quote is char `start`.
fn quoted_atom(chars: &[char], start: usize) -> Result<Token, ParseError> {
    let c = chars[start];
    let mut j = start + 1;
    while j < chars.len() && chars[j] != c {
        j += 1;
    }
    if j >= chars.len() {
        return Err(ParseError {
            start,
            end: chars.len(),
            message: "unterminated quoted atom".to_string(),
            hint: Some(format!("close it with {c}")),
        });
    }
    let name: String = chars[start + 1..j].iter().collect();
    if name.is_empty() {
        return Err(ParseError { start, end: j + 1, message: "empty quoted atom".to_string(), hint: None });
    }
    Ok(Token { kind: Tok::Atom(name), start, end: j + 1, text: chars[start..=j].iter().collect(), word: None, from: None })
}

/// The constant `1` or `0` written as the alphanumeric run starting with
/// the digit at char `start`; any other such run is an error.
fn constant(chars: &[char], start: usize) -> Result<Token, ParseError> {
    let mut j = start;
    while j < chars.len() && chars[j].is_ascii_alphanumeric() {
        j += 1;
    }
    let text: String = chars[start..j].iter().collect();
    let kind = match text.as_str() {
        "1" => Tok::True,
        "0" => Tok::False,
        _ => {
            return Err(ParseError {
                start,
                end: j,
                message: format!("`{text}` is not an atom or a constant"),
                hint: Some(format!("atoms start with a letter or `_`; write '{text}' (quoted) for a region with that name")),
            })
        }
    };
    Ok(Token { kind, start, end: j, text, word: None, from: None })
}

/// The end of the identifier `[A-Za-z0-9_]*` starting at char `i`.
fn identifier_end(chars: &[char], mut i: usize) -> usize {
    while i < chars.len() && (chars[i].is_ascii_alphanumeric() || chars[i] == '_') {
        i += 1;
    }
    i
}

/// Whether the char at `i` starts an identifier.
fn starts_identifier(chars: &[char], i: usize) -> bool {
    chars.get(i).is_some_and(|c| c.is_ascii_alphabetic() || *c == '_')
}

/// When the word ending at char `j` is the group part of a group atom
/// (`group@region`, `team.group@region`), the end of the atom; `None` when
/// the word stands alone. An `@` without a region after it is an error.
fn group_atom_end(chars: &[char], j: usize) -> Result<Option<usize>, ParseError> {
    let mut at = j;
    if chars.get(at) == Some(&'.') && starts_identifier(chars, at + 1) {
        let k = identifier_end(chars, at + 1);
        if chars.get(k) != Some(&'@') {
            return Ok(None);
        }
        at = k;
    }
    if chars.get(at) != Some(&'@') {
        return Ok(None);
    }
    if !starts_identifier(chars, at + 1) {
        return Err(ParseError {
            start: at,
            end: at + 1,
            message: "`@` must be followed by a region name".to_string(),
            hint: Some("a group atom is written group@region or team.group@region, without spaces".to_string()),
        });
    }
    Ok(Some(identifier_end(chars, at + 1)))
}

fn describe(tok: &Token) -> String {
    format!("`{}`", tok.text)
}

fn is_letter_op(tok: &Token) -> bool {
    tok.word.is_some()
}

/// The hint for a bare operator letter the user may have meant as a region.
fn letter_hint(tok: &Token) -> Option<String> {
    let word = tok.word.as_ref()?;
    if word.chars().count() == 1 {
        Some(format!("`{word}` is an operator; write '{word}' (quoted) for the region named {word}"))
    } else {
        Some(format!("`{word}` is read as {}, as Spot does; write '{word}' (quoted) for the region named {word}", spot_reading(word)))
    }
}

// ---------------------------------------------------------------- parser

struct Parser {
    tokens: Vec<Token>,
    pos: usize,
    len: usize,
    atoms: Vec<AtomSpan>,
    /// Current recursion depth of the descent.
    nesting: usize,
}

/// A parsed subformula with the depth of its tree.
type Parsed = (Formula, usize);

impl Parser {
    fn peek(&self) -> Option<&Token> {
        self.tokens.get(self.pos)
    }

    fn peek_kind(&self) -> Option<&Tok> {
        self.peek().map(|t| &t.kind)
    }

    fn too_deep(&self, at: usize) -> ParseError {
        ParseError {
            start: at.min(self.len),
            end: (at + 1).min(self.len),
            message: format!("formula nested too deeply (more than {MAX_DEPTH} levels)"),
            hint: None,
        }
    }

    fn here(&self) -> usize {
        self.peek().map(|t| t.start).unwrap_or(self.len)
    }

    fn enter(&mut self) -> Result<(), ParseError> {
        self.nesting += 1;
        if self.nesting > MAX_NESTING {
            return Err(self.too_deep(self.here()));
        }
        Ok(())
    }

    fn leave(&mut self) {
        self.nesting -= 1;
    }

    fn node(&self, at: usize, depth: usize, f: Formula) -> Result<Parsed, ParseError> {
        if depth > MAX_DEPTH {
            return Err(self.too_deep(at));
        }
        Ok((f, depth))
    }

    /// `implies (<-> equiv)?`
    fn equiv(&mut self) -> Result<Parsed, ParseError> {
        self.enter()?;
        let result = self.equiv_inner();
        self.leave();
        result
    }

    fn equiv_inner(&mut self) -> Result<Parsed, ParseError> {
        let (lhs, dl) = self.implies()?;
        if self.peek_kind() == Some(&Tok::Equiv) {
            let at = self.here();
            self.pos += 1;
            let (rhs, dr) = self.equiv()?;
            return self.node(at, 1 + dl.max(dr), Formula::Equiv(Box::new(lhs), Box::new(rhs)));
        }
        Ok((lhs, dl))
    }

    /// `or (-> implies)?`
    fn implies(&mut self) -> Result<Parsed, ParseError> {
        self.enter()?;
        let result = self.implies_inner();
        self.leave();
        result
    }

    fn implies_inner(&mut self) -> Result<Parsed, ParseError> {
        let (lhs, dl) = self.or()?;
        if self.peek_kind() == Some(&Tok::Implies) {
            let at = self.here();
            self.pos += 1;
            let (rhs, dr) = self.implies()?;
            return self.node(at, 1 + dl.max(dr), Formula::Implies(Box::new(lhs), Box::new(rhs)));
        }
        Ok((lhs, dl))
    }

    /// `and (| and)*`, left-nested.
    fn or(&mut self) -> Result<Parsed, ParseError> {
        let (mut acc, mut d) = self.and()?;
        while self.peek_kind() == Some(&Tok::Or) {
            let at = self.here();
            self.pos += 1;
            let (rhs, dr) = self.and()?;
            let parsed = self.node(at, 1 + d.max(dr), Formula::Or(Box::new(acc), Box::new(rhs)))?;
            acc = parsed.0;
            d = parsed.1;
        }
        Ok((acc, d))
    }

    /// `temporal (& temporal)*`, left-nested.
    fn and(&mut self) -> Result<Parsed, ParseError> {
        let (mut acc, mut d) = self.temporal()?;
        while self.peek_kind() == Some(&Tok::And) {
            let at = self.here();
            self.pos += 1;
            let (rhs, dr) = self.temporal()?;
            let parsed = self.node(at, 1 + d.max(dr), Formula::And(Box::new(acc), Box::new(rhs)))?;
            acc = parsed.0;
            d = parsed.1;
        }
        Ok((acc, d))
    }

    /// `unary ((U|R|W|M) temporal)?`, right associative.
    fn temporal(&mut self) -> Result<Parsed, ParseError> {
        self.enter()?;
        let result = self.temporal_inner();
        self.leave();
        result
    }

    fn temporal_inner(&mut self) -> Result<Parsed, ParseError> {
        let (lhs, dl) = self.unary()?;
        let make: fn(Box<Formula>, Box<Formula>) -> Formula = match self.peek_kind() {
            Some(Tok::Until) => Formula::Until,
            Some(Tok::Release) => Formula::Release,
            Some(Tok::WeakUntil) => Formula::WeakUntil,
            Some(Tok::StrongRelease) => Formula::StrongRelease,
            _ => return Ok((lhs, dl)),
        };
        let at = self.here();
        self.pos += 1;
        let (rhs, dr) = self.temporal()?;
        self.node(at, 1 + dl.max(dr), make(Box::new(lhs), Box::new(rhs)))
    }

    /// `(! | X | F | G) unary | primary`
    fn unary(&mut self) -> Result<Parsed, ParseError> {
        self.enter()?;
        let result = self.unary_inner();
        self.leave();
        result
    }

    fn unary_inner(&mut self) -> Result<Parsed, ParseError> {
        let make: fn(Box<Formula>) -> Formula = match self.peek_kind() {
            Some(Tok::Not) => Formula::Not,
            Some(Tok::Next) => Formula::Next,
            Some(Tok::Finally) => Formula::Finally,
            Some(Tok::Globally) => Formula::Globally,
            _ => return self.primary(),
        };
        let at = self.here();
        self.pos += 1;
        let (sub, d) = self.unary()?;
        self.node(at, 1 + d, make(Box::new(sub)))
    }

    /// An atom, a constant or a parenthesised formula.
    fn primary(&mut self) -> Result<Parsed, ParseError> {
        let Some(tok) = self.peek().cloned() else {
            return Err(self.expected_operand(None));
        };
        match &tok.kind {
            Tok::True => {
                self.pos += 1;
                Ok((Formula::True, 1))
            }
            Tok::False => {
                self.pos += 1;
                Ok((Formula::False, 1))
            }
            Tok::Atom(name) => {
                self.pos += 1;
                self.atoms.push(AtomSpan { name: name.clone(), start: tok.start, end: tok.end, split_from: tok.from.clone() });
                Ok((Formula::Atom(name.clone()), 1))
            }
            Tok::LParen => {
                self.pos += 1;
                let inner = self.equiv()?;
                match self.peek() {
                    Some(t) if t.kind == Tok::RParen => {
                        self.pos += 1;
                        Ok(inner)
                    }
                    None => Err(ParseError {
                        start: tok.start,
                        end: tok.end,
                        message: "unclosed parenthesis".to_string(),
                        hint: Some("add a matching `)`".to_string()),
                    }),
                    Some(t) => {
                        let t = t.clone();
                        Err(ParseError {
                            start: t.start,
                            end: t.end,
                            message: format!("expected `)` or a binary operator, found {}", describe(&t)),
                            hint: letter_hint(&t).or_else(|| Some(format!("the `(` at character {} is not closed", tok.start))),
                        })
                    }
                }
            }
            _ => Err(self.expected_operand(Some(&tok))),
        }
    }

    /// "expected an atom ..." at the current token (or the end), with a hint
    /// when a bare operator letter was probably meant as a region name.
    fn expected_operand(&self, found: Option<&Token>) -> ParseError {
        let prev = self.pos.checked_sub(1).and_then(|p| self.tokens.get(p));
        let hint =
            prev.filter(|p| is_letter_op(p)).and_then(letter_hint).or_else(|| found.filter(|t| is_letter_op(t)).and_then(letter_hint));
        let (start, end, what) = match found {
            Some(t) => (t.start, t.end, describe(t)),
            None => (self.len, self.len, "the end of the formula".to_string()),
        };
        ParseError { start, end, message: format!("expected an atom, `(`, `!` or a unary operator, found {what}"), hint }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn atom(s: &str) -> Box<Formula> {
        Box::new(Formula::Atom(s.to_string()))
    }

    fn err(text: &str) -> ParseError {
        match parse(text) {
            Ok(f) => panic!("{text:?} parsed as {f:?}"),
            Err(e) => e,
        }
    }

    #[test]
    fn precedence_and_associativity() {
        use Formula::*;
        let a = || atom("a");
        let b = || atom("b");
        let c = || atom("c");
        assert_eq!(parse("a | b & c").unwrap(), Or(a(), Box::new(And(b(), c()))));
        assert_eq!(parse("a -> b -> c").unwrap(), Implies(a(), Box::new(Implies(b(), c()))));
        assert_eq!(parse("a <-> b <-> c").unwrap(), Equiv(a(), Box::new(Equiv(b(), c()))));
        assert_eq!(parse("a U b R c").unwrap(), Until(a(), Box::new(Release(b(), c()))));
        assert_eq!(parse("a & b U c").unwrap(), And(a(), Box::new(Until(b(), c()))));
        assert_eq!(parse("!a U b").unwrap(), Until(Box::new(Not(a())), b()));
        assert_eq!(parse("a & b & c").unwrap(), And(Box::new(And(a(), b())), c()));
        assert_eq!(parse("a | b -> c <-> a").unwrap(), Equiv(Box::new(Implies(Box::new(Or(a(), b())), c())), a()));
        assert_eq!(parse("a W b M c").unwrap(), WeakUntil(a(), Box::new(StrongRelease(b(), c()))));
    }

    #[test]
    fn alternative_spellings() {
        assert_eq!(parse("[]<> a && ~b || c => d <=> e").unwrap(), parse("G F a & !b | c -> d <-> e").unwrap());
        assert_eq!(parse("a /\\ b \\/ c").unwrap(), parse("a & b | c").unwrap());
        assert_eq!(parse("a V b").unwrap(), parse("a R b").unwrap());
        assert_eq!(parse("1 & 0").unwrap(), parse("true & false").unwrap());
        assert_eq!(parse("1").unwrap(), Formula::True);
    }

    #[test]
    fn unary_juxtaposition() {
        let gfa = Formula::Globally(Box::new(Formula::Finally(atom("a"))));
        assert_eq!(parse("G F a").unwrap(), gfa);
        assert_eq!(parse("GF a").unwrap(), gfa);
        assert_eq!(parse("G(F(a))").unwrap(), gfa);
        assert_eq!(parse("GF(a)").unwrap(), gfa);
        assert_eq!(parse("XX a").unwrap(), Formula::Next(Box::new(Formula::Next(atom("a")))));
        // Spot's rule: X, F or G before a letter or `_` is split off the word.
        assert_eq!(parse("GFa").unwrap(), gfa);
        assert_eq!(parse("Fx").unwrap(), Formula::Finally(atom("x")));
        assert_eq!(parse("F1").unwrap(), Formula::Atom("F1".into()));
        assert_eq!(parse("UR").unwrap(), Formula::Atom("UR".into()));
        // Inside a plan, a region's name is that region, and the word is reported.
        let (f, atoms, amb) = parse_in_plan("G Garage", &|w| w == "Garage").unwrap();
        assert_eq!(f, Formula::Globally(atom("Garage")));
        assert_eq!(atoms[0].split_from, None);
        assert_eq!(amb, vec![Ambiguous { word: "Garage".into(), start: 2, end: 8, spot_reading: "G arage".into() }]);
        let (_, atoms, _) = parse_in_plan("GFoo", &|_| false).unwrap();
        assert_eq!(atoms[0].split_from, Some(("GFoo".into(), 0)));
        assert_eq!((atoms[0].start, atoms[0].end), (2, 4));
    }

    #[test]
    fn quoted_atoms() {
        assert_eq!(parse("'F'").unwrap(), Formula::Atom("F".into()));
        assert_eq!(parse("\"G\"").unwrap(), Formula::Atom("G".into()));
        assert_eq!(parse("'true'").unwrap(), Formula::Atom("true".into()));
        assert_eq!(parse("\"a b\"").unwrap(), Formula::Atom("a b".into()));
        let (f, atoms) = parse_with_atoms("G F ('D' & E & 'F')").unwrap();
        assert_eq!(
            f,
            Formula::Globally(Box::new(Formula::Finally(Box::new(Formula::And(Box::new(Formula::And(atom("D"), atom("E"))), atom("F"))))))
        );
        assert_eq!(
            atoms,
            vec![
                AtomSpan { name: "D".into(), start: 5, end: 8, split_from: None },
                AtomSpan { name: "E".into(), start: 11, end: 12, split_from: None },
                AtomSpan { name: "F".into(), start: 15, end: 18, split_from: None },
            ]
        );
    }

    #[test]
    fn atom_spans_are_char_offsets() {
        let (_, atoms) = parse_with_atoms("\"é\" & b").unwrap();
        assert_eq!(
            atoms,
            vec![
                AtomSpan { name: "é".into(), start: 0, end: 3, split_from: None },
                AtomSpan { name: "b".into(), start: 6, end: 7, split_from: None },
            ]
        );
    }

    #[test]
    fn unexpected_token() {
        let e = err("a & )");
        assert_eq!((e.start, e.end), (4, 5));
        assert_eq!(e.message, "expected an atom, `(`, `!` or a unary operator, found `)`");
        assert_eq!(e.hint, None);
        let e = err("a &");
        assert_eq!((e.start, e.end), (3, 3));
        assert!(e.message.ends_with("found the end of the formula"));
        let e = err("");
        assert_eq!((e.start, e.end), (0, 0));
        let e = err("a b");
        assert_eq!((e.start, e.end), (2, 3));
        assert!(e.message.starts_with("expected a binary operator"));
        let e = err("a)");
        assert_eq!((e.start, e.end, e.message.as_str()), (1, 2, "unmatched `)`"));
    }

    #[test]
    fn operator_letter_hints() {
        let f_hint = Some("`F` is an operator; write 'F' (quoted) for the region named F".to_string());
        let e = err("G F & D");
        assert_eq!((e.start, e.end), (4, 5));
        assert_eq!(e.hint, f_hint);
        let e = err("F U G");
        assert_eq!((e.start, e.end), (2, 3));
        assert_eq!(e.hint, f_hint);
        let e = err("G F");
        assert_eq!((e.start, e.end), (3, 3));
        assert_eq!(e.hint, f_hint);
        let e = err("D & F");
        assert_eq!((e.start, e.end), (5, 5));
        assert_eq!(e.hint, f_hint);
        let e = err("a & U");
        assert_eq!((e.start, e.end), (4, 5));
        assert_eq!(e.hint, Some("`U` is an operator; write 'U' (quoted) for the region named U".to_string()));
        let e = err("D & GF");
        assert_eq!(e.hint, Some("`GF` is read as G F, as Spot does; write 'GF' (quoted) for the region named GF".to_string()));
        // After quoting, the next letter gets the hint.
        let e = err("'F' U G");
        assert_eq!((e.start, e.end), (7, 7));
        assert_eq!(e.hint, Some("`G` is an operator; write 'G' (quoted) for the region named G".to_string()));
        assert!(parse("'F' U 'G'").is_ok());
    }

    #[test]
    fn unclosed_parenthesis_points_at_the_open_one() {
        let e = err("G ((a | b) & c");
        assert_eq!((e.start, e.end), (2, 3));
        assert_eq!(e.message, "unclosed parenthesis");
        let e = err("(a b)");
        assert_eq!((e.start, e.end), (3, 4));
        assert!(e.message.starts_with("expected `)`"));
    }

    #[test]
    fn lexical_errors() {
        let e = err("a & 'F");
        assert_eq!((e.start, e.end), (4, 6));
        assert_eq!(e.message, "unterminated quoted atom");
        let e = err("a & \"F");
        assert_eq!((e.start, e.end), (4, 6));
        let e = err("a # b");
        assert_eq!((e.start, e.end), (2, 3));
        assert_eq!(e.message, "unknown character `#`");
        let e = err("a & 12");
        assert_eq!((e.start, e.end), (4, 6));
        let e = err("a & ''");
        assert_eq!(e.message, "empty quoted atom");
        let e = err("a [ b");
        assert_eq!((e.start, e.end), (2, 3));
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_crash() {
        let deep = format!("{}a{}", "(".repeat(100_000), ")".repeat(100_000));
        assert!(err(&deep).message.contains("nested too deeply"));
        let chain = vec!["a"; 100_000].join(" & ");
        assert!(err(&chain).message.contains("nested too deeply"));
        let nots = format!("{}a", "!".repeat(100_000));
        assert!(err(&nots).message.contains("nested too deeply"));
        let ok = format!("{}a{}", "(".repeat(50), ")".repeat(50));
        assert_eq!(parse(&ok).unwrap(), Formula::Atom("a".into()));
    }

    #[test]
    fn caret_rendering() {
        assert_eq!(render_caret("a & )", 4, 5), "a & )\n    ^");
        assert_eq!(render_caret("G 'Q' & b", 2, 5), "G 'Q' & b\n  ^^^");
        assert_eq!(render_caret("a &", 3, 3), "a &\n   ^");
    }

    #[test]
    fn every_spot_pattern_parses() {
        let mut count = 0;
        let lists = [crate::ltl::test_data::spot_patterns(), crate::ltl::test_data::spot_hkrss_p_patterns()];
        for line in lists.iter().flat_map(|text| text.lines().skip(1)) {
            let formula = line.split('\t').next().unwrap_or("");
            if formula.is_empty() {
                continue;
            }
            if let Err(e) = parse(formula) {
                panic!("{formula}: {e}\n{}", render_caret(formula, e.start, e.end));
            }
            count += 1;
        }
        assert_eq!(count, 178 + 142, "formulas read");
    }

    #[test]
    fn spot_style_parenthesised_output() {
        use Formula::*;
        assert_eq!(parse("G(!(p0))").unwrap(), Globally(Box::new(Not(atom("p0")))));
        assert_eq!(
            parse("(F(p0)) -> ((!(p1)) U (p0))").unwrap(),
            Implies(Box::new(Finally(atom("p0"))), Box::new(Until(Box::new(Not(atom("p1"))), atom("p0"))))
        );
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]
        #[test]
        fn never_panics_on_random_text(chars in proptest::collection::vec(proptest::char::any(), 0..=40)) {
            let s: String = chars.into_iter().collect();
            let _ = parse_with_atoms(&s);
        }

        #[test]
        fn never_panics_on_random_token_soup(
            parts in proptest::collection::vec(
                proptest::sample::select(vec![
                    "a", "F", "G", "X", "U", "R", "W", "M", "(", ")", "!", "&", "|", "->",
                    "<->", "<>", "[]", "'F'", "\"", "'", "true", "0", "1", " ", "GF", "~", "/\\",
                ]),
                0..20,
            )
        ) {
            let s: String = parts.concat();
            if let Err(e) = parse_with_atoms(&s) {
                let len = s.chars().count();
                proptest::prop_assert!(e.start <= e.end && e.end <= len, "{s:?}: {e:?}");
                let _ = render_caret(&s, e.start, e.end);
            }
        }
    }
}
