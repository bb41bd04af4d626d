//! The layering ARCHITECTURE.md states, as a test that reads the source (in
//! the manner of rust-analyzer's tidy tests): which top-level module may name
//! which (`crate::<module>` paths outside comments and test code), that the
//! re-checker names of `smt` only the claim builders, that only `smt/` names
//! z3 and only `barrier/clarabel_qp.rs` clarabel, that only `main.rs` prints or
//! exits, that only `main.rs` and `cert/output.rs` write files, that serde
//! derives sit on wire types only, and that no producer or renderer handles
//! untyped JSON (`serde_json::Value`, `json!`), that no modules import each
//! other (a circle in the file-level import graph, which
//! `print_the_import_graph` prints), and that no function of `src/` is longer
//! than [`MAX_FUNCTION_LINES`].
//!
//! Each rule is a function from the source files to violations, and
//! `the_rules_catch_what_they_forbid` feeds them a forbidden file to show
//! they would fail.

use std::collections::BTreeMap;
use std::path::Path;

/// A source file: its path below `src/` and its text with comments and test
/// code removed.
struct Source {
    rel: String,
    code: String,
}

impl Source {
    /// The top-level module the file belongs to (`cert` for `cert/report/html.rs`).
    fn top(&self) -> &str {
        let first = self.rel.split('/').next().unwrap_or("");
        first.strip_suffix(".rs").unwrap_or(first)
    }
}

fn is_test_file(rel: &str) -> bool {
    let name = rel.rsplit('/').next().unwrap_or(rel);
    matches!(name, "tests.rs" | "testkit.rs" | "testgen.rs") || name.ends_with("_tests.rs")
}

/// Drops `//` comments (not inside string literals: good enough for this
/// code base, which has no `//` inside strings of non-test code but URLs in
/// the SARIF writer, which the rules below do not look for) and everything
/// from an inline `#[cfg(test)] mod ... {` to the end of the file.
fn strip(text: &str) -> String {
    let mut out = String::new();
    let mut lines = text.lines().peekable();
    while let Some(line) = lines.next() {
        let t = line.trim_start();
        if t.starts_with("#[cfg(test)]") {
            if let Some(next) = lines.peek() {
                let n = next.trim_start();
                if (n.starts_with("mod ") || n.starts_with("pub(crate) mod ") || n.starts_with("pub mod ")) && n.trim_end().ends_with('{') {
                    break;
                }
            }
        }
        let code = match line.find("//") {
            Some(i) if !line[..i].contains('"') => &line[..i],
            _ => line,
        };
        out.push_str(code);
        out.push('\n');
    }
    out
}

/// Every `*.rs` file below `dir`, sorted, with its path from `root` and its text.
fn rust_files(dir: &Path, root: &Path) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut entries: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            out.extend(rust_files(&p, root));
        } else if p.extension().is_some_and(|x| x == "rs") {
            let rel = p.strip_prefix(root).unwrap().to_string_lossy().replace('\\', "/");
            out.push((rel, std::fs::read_to_string(&p).unwrap()));
        }
    }
    out
}

fn sources() -> Vec<Source> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    rust_files(&root, &root)
        .into_iter()
        .filter(|(rel, _)| !is_test_file(rel))
        .map(|(rel, text)| Source { code: strip(&text), rel })
        .collect()
}

/// The modules each top-level module may name, lowest layer first. A module
/// not listed here (a new one) must be added on purpose.
const ALLOWED: &[(&str, &[&str])] = &[
    ("ids", &[]),
    ("geom", &[]),
    ("limits", &[]),
    ("ltl", &[]),
    ("automata", &["ltl"]),
    ("plan", &["geom", "ltl"]),
    ("workspace", &["geom", "limits", "plan"]),
    ("skeleton", &["limits", "plan"]),
    ("robot", &["geom", "plan"]),
    ("check", &["automata", "limits", "ltl", "plan", "skeleton"]),
    ("smt", &["geom", "ids", "plan", "robot"]),
    ("barrier", &["geom", "ids", "limits", "plan", "robot", "workspace"]),
    ("cert", &["geom", "ids", "ltl", "plan", "workspace"]),
    ("simulation", &["automata", "barrier", "cert", "geom", "ids", "limits", "ltl", "plan", "robot", "skeleton", "workspace"]),
    (
        "verify",
        &[
            "automata",
            "barrier",
            "cert",
            "check",
            "geom",
            "ids",
            "limits",
            "ltl",
            "plan",
            "robot",
            "simulation",
            "skeleton",
            "smt",
            "workspace",
        ],
    ),
    ("recheck", &["cert", "geom", "ids", "ltl", "plan", "smt"]),
];

/// What of `smt` the re-checker may name: the claim builders and the script writer.
const RECHECK_SMT: &[&str] = &["obligations_for_plan_team", "reference_findings_for_team", "step_obstacles_for_plan_team", "write_smtlib"];

/// Every `crate::<module>` a file names, with what follows it.
fn crate_paths(code: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        let after = &rest[i + "crate::".len()..];
        let module: String = after.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
        let tail: String = after[module.len()..].chars().take(80).collect();
        out.push((module, tail));
        rest = after;
    }
    out
}

fn layering(sources: &[Source]) -> Vec<String> {
    let allowed: BTreeMap<&str, &[&str]> = ALLOWED.iter().copied().collect();
    let mut bad = Vec::new();
    for s in sources {
        let top = s.top();
        if matches!(top, "lib" | "main") {
            continue;
        }
        let Some(ok) = allowed.get(top) else {
            bad.push(format!("{}: module `{top}` has no place in the layering (add it to ALLOWED and ARCHITECTURE.md)", s.rel));
            continue;
        };
        for (m, tail) in crate_paths(&s.code) {
            if m == top {
                continue;
            }
            if !ok.contains(&m.as_str()) {
                bad.push(format!("{}: `{top}` names `crate::{m}`, which sits above it or beside it", s.rel));
            } else if top == "recheck" && m == "smt" {
                let item: String = tail.trim_start_matches("::").chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
                if !RECHECK_SMT.contains(&item.as_str()) {
                    bad.push(format!("{}: the re-checker names `crate::smt::{item}`; it may use only {RECHECK_SMT:?}", s.rel));
                }
            }
        }
    }
    bad
}

/// Files that may contain `needle`, everything else may not.
fn only_in(sources: &[Source], needles: &[&str], allowed: &dyn Fn(&str) -> bool, what: &str) -> Vec<String> {
    let mut bad = Vec::new();
    for s in sources {
        if allowed(&s.rel) {
            continue;
        }
        for n in needles {
            if s.code.contains(n) {
                bad.push(format!("{}: contains `{n}` ({what})", s.rel));
            }
        }
    }
    bad
}

fn heavy_bindings(sources: &[Source]) -> Vec<String> {
    let mut bad = only_in(sources, &["z3::"], &|r| r.starts_with("smt/"), "only smt/ touches z3");
    bad.extend(only_in(sources, &["clarabel::"], &|r| r == "barrier/clarabel_qp.rs", "only barrier/clarabel_qp.rs touches clarabel"));
    bad
}

fn printing_and_exiting(sources: &[Source]) -> Vec<String> {
    only_in(
        sources,
        &["println!", "eprintln!", "print!(", "eprint!(", "process::exit", "std::io::stdout", "std::io::stderr"],
        &|r| r == "main.rs",
        "only main.rs prints or exits",
    )
}

fn writing_files(sources: &[Source]) -> Vec<String> {
    only_in(
        sources,
        &["fs::write", "File::create", "create_dir", "remove_dir", "remove_file", "OpenOptions"],
        &|r| r == "main.rs" || r == "cert/output.rs",
        "only main.rs and cert/output.rs touch the file system for writing",
    )
}

/// The files ARCHITECTURE.md lists in the invariant that starts with
/// `opening`: every backticked `*.rs` path of that list item.
fn architecture_list(opening: &str) -> Vec<String> {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("ARCHITECTURE.md")).unwrap();
    let start = text.find(opening).unwrap_or_else(|| panic!("ARCHITECTURE.md has no invariant starting {opening:?}"));
    let item = &text[start..];
    let item = &item[..item[1..].find("\n- ").map_or(item.len(), |k| k + 1)];
    item.split('`').skip(1).step_by(2).filter(|w| w.ends_with(".rs") && !w.starts_with("tests/")).map(String::from).collect()
}

/// The files where serde derives may sit (ARCHITECTURE.md's list).
const WIRE_TYPES: &[&str] = &["plan/wire/mod.rs", "cert/model.rs", "cert/evidence.rs", "cert/shard.rs"];

/// The files that may handle untyped JSON (ARCHITECTURE.md's list).
const UNTYPED_JSON: &[&str] = &["cert/sarif.rs", "plan/jsonpos.rs"];

fn serde_on_wire_types_only(sources: &[Source]) -> Vec<String> {
    let wire = |r: &str| WIRE_TYPES.contains(&r);
    let mut bad = Vec::new();
    for s in sources.iter().filter(|s| !wire(&s.rel)) {
        for line in s.code.lines().filter(|l| l.contains("#[derive(")) {
            if line.contains("Serialize") || line.contains("Deserialize") || line.contains("JsonSchema") {
                bad.push(format!("{}: a serde derive outside the wire types: {}", s.rel, line.trim()));
            }
        }
    }
    bad
}

fn typed_json_only(sources: &[Source]) -> Vec<String> {
    // The SARIF writer builds another tool's format; the plan's position
    // index takes the first look at the raw text (is it JSON, an object, of
    // which version) and locates errors by line and column. Everything else,
    // the plan's wire types included, is typed.
    only_in(
        sources,
        &["serde_json::Value", "json!", "Value::Object", "serde_json::Map"],
        &|r| UNTYPED_JSON.contains(&r),
        "evidence and counterexamples are typed (cert::evidence)",
    )
}

/// Every file of `src/`, `tests/` and `benches/` as written (comments kept),
/// with its path from the repository root.
fn raw_files() -> Vec<(String, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    ["src", "tests", "benches"].iter().flat_map(|d| rust_files(&root.join(d), root)).collect()
}

/// A comment that cites an issue tracker: "issue 9", "issue items 4-6", "the issue's".
fn cites_an_issue(comment: &str) -> bool {
    let c = comment.to_lowercase();
    c.match_indices("issue").any(|(k, _)| {
        let rest = c[k + "issue".len()..].trim_start_matches('s');
        let rest = rest.strip_prefix('\'').map_or(rest, |r| r.trim_start_matches('s'));
        let next = rest.trim_start();
        next.starts_with(|ch: char| ch.is_ascii_digit()) || next.starts_with("item") || next.starts_with('#')
    }) || c.contains("the issue's")
}

/// Tidiness of the text: each file of `src/` opens with its module doc, and
/// no comment anywhere cites an issue tracker.
fn tidy(files: &[(String, String)]) -> Vec<String> {
    let mut bad = Vec::new();
    for (rel, text) in files {
        if rel.starts_with("src/") && !text.trim_start().starts_with("//!") {
            bad.push(format!("{rel}: opens without its module doc (`//!`)"));
        }
        // This file states the rule, with examples.
        if rel == "tests/integration/layering.rs" {
            continue;
        }
        for (n, line) in text.lines().enumerate() {
            if let Some(k) = line.find("//") {
                if cites_an_issue(&line[k..]) {
                    bad.push(format!("{rel}:{}: a comment cites an issue tracker, which is not in the repository", n + 1));
                }
            }
        }
    }
    bad
}

#[test]
fn the_source_is_tidy() {
    let files = raw_files();
    let bad = tidy(&files);
    assert!(bad.is_empty(), "tidy violations:\n{}", bad.join("\n"));
    let caught = tidy(&[
        ("src/x.rs".into(), "fn f() {}\n".into()),
        ("tests/y.rs".into(), "//! y\n// see issue 9 item 5\n/// (issue items 4-6)\n".into()),
    ]);
    assert_eq!(caught.len(), 3, "{caught:?}");
    assert!(tidy(&[("src/z.rs".into(), "//! z: the issuer of a token\n".into())]).is_empty());
}

#[test]
fn architecture_md_lists_what_the_rules_enforce() {
    assert_eq!(architecture_list("- Serde derives live on wire types only"), WIRE_TYPES, "the wire types");
    assert_eq!(architecture_list("- Evidence is typed"), UNTYPED_JSON, "the files with untyped JSON");
}

/// Obligation ids and row kinds are types (`ids::ObligationId`,
/// `cert::evidence::RowSource`): no file but `ids.rs`, which defines the
/// wire text, builds an id with `format!` or takes one (or a row kind)
/// apart as text.
fn typed_identity(sources: &[Source]) -> Vec<String> {
    let mut needles: Vec<String> = Vec::new();
    for field in [".id", ".id.to_string()", ".row", ".row.to_string()", ".id_suffix"] {
        for method in ["split(", "rsplit(", "split_once(", "starts_with(", "ends_with(", "strip_prefix(", "strip_suffix(", "contains("] {
            needles.push(format!("{field}.{method}"));
        }
    }
    for family in ["geometry", "temporal", "sync", "barrier", "simulation"] {
        needles.push(format!("format!(\"{family}/"));
        needles.push(format!("\"{family}/{{"));
    }
    needles.extend(["id == format!(", "id == \"", "format!(\"{:?}\", t.row", "format!(\"{:?}\", r.kind"].map(String::from));
    let needles: Vec<&str> = needles.iter().map(String::as_str).collect();
    only_in(sources, &needles, &|r| r == "ids.rs", "identity is typed: build an `ObligationId` or a `RowSource`, match on it")
}

/// An obligation's verdict is computed once, by `Obligation::new` from a
/// typed status: no producer assigns it afterwards.
fn verdict_set_once(sources: &[Source]) -> Vec<String> {
    only_in(
        sources,
        &[".verdict = ", "verdict: Verdict::"],
        &|r| r == "cert/model.rs" || r.ends_with("tests.rs"),
        "a verdict is computed once, by `Obligation::new` from a `Status`; build the obligation when its facts are known",
    )
}

/// The module a file of `src/` is (`verify::barrier` for `verify/barrier.rs`,
/// `verify` for `verify/mod.rs`).
fn module_of(rel: &str) -> String {
    let path = rel.strip_suffix("/mod.rs").or_else(|| rel.strip_suffix(".rs")).unwrap_or(rel);
    path.replace('/', "::")
}

/// The paths a file's code names: every `crate::a::b` and `super::a` (also
/// inside `use super::{a, b::c}` lists), resolved to module paths, not yet
/// to files.
fn named_paths(module: &str, code: &str) -> Vec<Vec<String>> {
    let word = |s: &str| s.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect::<String>();
    let segments = |s: &str| -> Vec<String> {
        let mut out = Vec::new();
        let mut rest = s;
        loop {
            let w = word(rest);
            if w.is_empty() {
                break;
            }
            rest = &rest[w.len()..];
            out.push(w);
            match rest.strip_prefix("::") {
                Some(r) => rest = r,
                None => break,
            }
        }
        out
    };
    // `super` of a file `a::b` is `a`; of `a/b/mod.rs` (module `a::b`) also `a`.
    let mut parent: Vec<String> = module.split("::").map(String::from).collect();
    parent.pop();
    let mut out = Vec::new();
    for (prefix, base) in [("crate::", Vec::new()), ("super::", parent.clone())] {
        let mut rest = code;
        while let Some(i) = rest.find(prefix) {
            // Not the tail of a longer identifier (`my_crate::`).
            let before = rest[..i].chars().last();
            rest = &rest[i + prefix.len()..];
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                continue;
            }
            if let Some(list) = rest.strip_prefix('{') {
                let end = list.find('}').unwrap_or(list.len());
                for item in list[..end].split(',') {
                    let mut p = base.clone();
                    p.extend(segments(item.trim()));
                    out.push(p);
                }
            } else {
                let mut p = base.clone();
                p.extend(segments(rest));
                out.push(p);
            }
        }
    }
    out
}

/// The import graph of `src/` by file: `a -> b` when a file names an item
/// of module `b` (the longest prefix of the named path that is a file's
/// module). A directory's `mod.rs` is the directory's face: edges between
/// it and its own children are left out (children read the items it
/// shares, it declares and re-exports them).
fn import_graph(sources: &[Source]) -> BTreeMap<String, std::collections::BTreeSet<String>> {
    let modules: std::collections::BTreeSet<String> = sources.iter().map(|s| module_of(&s.rel)).collect();
    let mut graph: BTreeMap<String, std::collections::BTreeSet<String>> = BTreeMap::new();
    for s in sources {
        let from = module_of(&s.rel);
        let edges = graph.entry(from.clone()).or_default();
        for path in named_paths(&from, &s.code) {
            let to = (1..=path.len()).rev().map(|k| path[..k].join("::")).find(|m| modules.contains(m));
            let Some(to) = to else { continue };
            let parent_of = |a: &str, b: &str| b.strip_prefix(a).is_some_and(|r| r.starts_with("::") && !r[2..].contains("::"));
            if to == from || parent_of(&to, &from) || parent_of(&from, &to) {
                continue;
            }
            edges.insert(to);
        }
    }
    graph
}

/// Circles in the import graph: each as its modules in order.
fn circles(graph: &BTreeMap<String, std::collections::BTreeSet<String>>) -> Vec<Vec<String>> {
    // Tarjan's strongly connected components; a component of two or more modules is a circle.
    struct Walk<'g> {
        graph: &'g BTreeMap<String, std::collections::BTreeSet<String>>,
        index: BTreeMap<&'g str, usize>,
        low: BTreeMap<&'g str, usize>,
        stack: Vec<&'g str>,
        on_stack: std::collections::BTreeSet<&'g str>,
        found: Vec<Vec<String>>,
    }
    impl<'g> Walk<'g> {
        fn visit(&mut self, v: &'g str) {
            let k = self.index.len();
            self.index.insert(v, k);
            self.low.insert(v, k);
            self.stack.push(v);
            self.on_stack.insert(v);
            for w in self.graph.get(v).into_iter().flatten() {
                let w = w.as_str();
                if !self.index.contains_key(w) {
                    self.visit(w);
                    let lw = self.low[w];
                    let lv = self.low.get_mut(v).expect("visited");
                    *lv = (*lv).min(lw);
                } else if self.on_stack.contains(w) {
                    let iw = self.index[w];
                    let lv = self.low.get_mut(v).expect("visited");
                    *lv = (*lv).min(iw);
                }
            }
            if self.low[v] == self.index[v] {
                let mut component = Vec::new();
                while let Some(w) = self.stack.pop() {
                    self.on_stack.remove(w);
                    component.push(w.to_string());
                    if w == v {
                        break;
                    }
                }
                if component.len() > 1 {
                    component.sort();
                    self.found.push(component);
                }
            }
        }
    }
    let mut walk =
        Walk { graph, index: BTreeMap::new(), low: BTreeMap::new(), stack: Vec::new(), on_stack: Default::default(), found: Vec::new() };
    for v in graph.keys() {
        if !walk.index.contains_key(v.as_str()) {
            walk.visit(v);
        }
    }
    walk.found
}

fn no_import_circle(sources: &[Source]) -> Vec<String> {
    circles(&import_graph(sources))
        .into_iter()
        .map(|c| format!("{}: these modules import each other (a circle); move what they share into one of them, lower down", c.join(", ")))
        .collect()
}

/// Prints the import graph of `src/` by file, one module and what it names
/// per line: `cargo test --test integration layering::print_the_import_graph -- --ignored --nocapture`.
#[test]
#[ignore]
fn print_the_import_graph() {
    for (from, to) in import_graph(&sources()) {
        println!("{from} -> {}", to.into_iter().collect::<Vec<_>>().join(", "));
    }
}

/// The longest a function of `src/` may be, from its `fn` line to its closing brace.
const MAX_FUNCTION_LINES: usize = 80;

/// The code of a line with string and character literals blanked, so that
/// braces inside them do not count.
fn without_literals(line: &str, in_string: &mut bool) -> String {
    let mut out = String::new();
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        if *in_string {
            match c {
                '\\' => {
                    chars.next();
                }
                '"' => *in_string = false,
                _ => {}
            }
            continue;
        }
        match c {
            '"' => *in_string = true,
            '\'' => {
                // A character literal ('x', '\n', '{'); a lifetime ('a) has no closing quote right after.
                let rest: String = chars.clone().take(3).collect();
                if rest.starts_with('\\') {
                    let close = rest[1..].find('\'').map_or(0, |k| k + 2);
                    for _ in 0..close {
                        chars.next();
                    }
                } else if rest.chars().nth(1) == Some('\'') {
                    chars.next();
                    chars.next();
                }
            }
            _ => out.push(c),
        }
    }
    out
}

/// Functions longer than [`MAX_FUNCTION_LINES`].
fn short_functions(sources: &[Source]) -> Vec<String> {
    let mut bad = Vec::new();
    for s in sources {
        let lines: Vec<&str> = s.code.lines().collect();
        for (k, line) in lines.iter().enumerate() {
            let t = line.trim_start();
            let header =
                ["fn ", "pub fn ", "pub(crate) fn ", "pub(super) fn ", "const fn ", "pub const fn ", "unsafe fn ", "pub unsafe fn "];
            if !header.iter().any(|h| t.starts_with(h)) {
                continue;
            }
            let name: String = t[t.find("fn ").expect("a header") + 3..].chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
            let (mut depth, mut opened, mut in_string) = (0i64, false, false);
            for (j, l) in lines[k..].iter().enumerate() {
                let code = without_literals(l, &mut in_string);
                if !opened && depth == 0 && code.trim_end().ends_with(';') {
                    break;
                }
                for c in code.chars() {
                    match c {
                        '{' => {
                            depth += 1;
                            opened = true;
                        }
                        '}' => depth -= 1,
                        _ => {}
                    }
                }
                if opened && depth == 0 {
                    if j + 1 > MAX_FUNCTION_LINES {
                        bad.push(format!(
                            "{}:{}: fn {name} is {} lines long (at most {MAX_FUNCTION_LINES}): split it into steps with names",
                            s.rel,
                            k + 1,
                            j + 1
                        ));
                    }
                    break;
                }
            }
        }
    }
    bad
}

const RULES: &[(&str, fn(&[Source]) -> Vec<String>)] = &[
    ("typed identity", typed_identity),
    ("verdict set once", verdict_set_once),
    ("layering", layering),
    ("heavy bindings", heavy_bindings),
    ("printing and exiting", printing_and_exiting),
    ("writing files", writing_files),
    ("serde on wire types", serde_on_wire_types_only),
    ("typed JSON", typed_json_only),
    ("no import circle", no_import_circle),
    ("short functions", short_functions),
];

#[test]
fn the_source_keeps_the_stated_layering() {
    let src = sources();
    assert!(src.len() > 50, "read {} files", src.len());
    let mut all = Vec::new();
    for (name, rule) in RULES {
        all.extend(rule(&src).into_iter().map(|v| format!("[{name}] {v}")));
    }
    assert!(all.is_empty(), "layering violations:\n{}", all.join("\n"));
}

#[test]
fn the_rules_catch_what_they_forbid() {
    let file = |rel: &str, code: &str| Source { rel: rel.into(), code: strip(code) };
    let cases: Vec<(&str, Source)> = vec![
        ("layering", file("recheck/temporal.rs", "use crate::verify::FAMILIES;\n")),
        ("layering", file("recheck/barrier.rs", "let r = crate::smt::check(&ob, 10);\n")),
        ("layering", file("cert/output.rs", "use crate::verify::Verification;\n")),
        ("layering", file("geom/polygon.rs", "use crate::plan::Plan;\n")),
        ("layering", file("newmodule/mod.rs", "fn f() {}\n")),
        ("heavy bindings", file("verify/symbolic.rs", "let v = z3::full_version();\n")),
        ("heavy bindings", file("barrier/exact_qp.rs", "use clarabel::solver::*;\n")),
        ("printing and exiting", file("verify/mod.rs", "println!(\"hello\");\n")),
        ("writing files", file("verify/mod.rs", "std::fs::write(p, s).unwrap();\n")),
        ("serde on wire types", file("barrier/campaign.rs", "#[derive(Clone, Serialize)]\nstruct X;\n")),
        ("typed JSON", file("verify/geometry.rs", "let e = json!({\"a\": 1});\n")),
        ("typed identity", file("recheck/mod.rs", "let parts: Vec<&str> = o.id.split('/').collect();\n")),
        ("verdict set once", file("verify/symbolic.rs", "ob.verdict = Verdict::Inconclusive;\n")),
        ("typed identity", file("cert/report/svg.rs", "if t.row.starts_with(\"SpeedBox\") {}\n")),
        ("typed identity", file("verify/barrier.rs", "let id = format!(\"barrier/{team}/sampled/{p}\");\n")),
        ("typed identity", file("cert/model.rs", "if id.to_string() == \"x\" || o.id.to_string().ends_with(\"/nominal-kept\") {}\n")),
    ];
    for (name, src) in cases {
        let rule = RULES.iter().find(|(n, _)| *n == name).unwrap().1;
        assert!(!rule(std::slice::from_ref(&src)).is_empty(), "rule {name} misses {}: {}", src.rel, src.code);
    }
    let long = format!("fn f() {{\n{}}}\n", "    let x = 1;\n".repeat(MAX_FUNCTION_LINES));
    assert!(!short_functions(&[file("verify/mod.rs", &long)]).is_empty(), "a long function passes");
    let braces = "fn g() {\n    let s = \"}}}\";\n    let c = '{';\n}\nfn h<'a>(x: &'a str) -> &'a str {\n    x\n}\n";
    assert!(short_functions(&[file("verify/mod.rs", braces)]).is_empty(), "literals and lifetimes miscount");
    let circle =
        [file("simulation/a.rs", "use super::b::X;\n"), file("simulation/b.rs", "use super::{c, a::Y};\n"), file("simulation/c.rs", "")];
    assert_eq!(circles(&import_graph(&circle)), vec![vec!["simulation::a".to_string(), "simulation::b".to_string()]]);
    let face = [file("verify/mod.rs", "use family::Output;\n"), file("verify/family.rs", "use super::Options;\n")];
    assert!(no_import_circle(&face).is_empty(), "a directory's mod.rs and its children are no circle");
    // Comments and test modules do not count.
    let ok = file("recheck/temporal.rs", "// see crate::verify::temporal\n#[cfg(test)]\nmod tests {\n use crate::verify::verify;\n}\n");
    assert!(layering(std::slice::from_ref(&ok)).is_empty());
}
