//! The layering ARCHITECTURE.md states, as a test that reads the source (in
//! the manner of rust-analyzer's tidy tests): which top-level module may name
//! which (`crate::<module>` paths outside comments and test code), that the
//! re-checker names of `smt` only the claim builders, that only `smt/` names
//! z3 and only `barrier/clarabel_qp.rs` clarabel, that only `main.rs` prints or
//! exits, that only `main.rs` and `cert/output.rs` write files, that serde
//! derives sit on wire types only, and that no producer or renderer handles
//! untyped JSON (`serde_json::Value`, `json!`).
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
const WIRE_TYPES: &[&str] = &["plan/wire.rs", "cert/model.rs", "cert/evidence.rs", "cert/shard.rs"];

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

const RULES: &[(&str, fn(&[Source]) -> Vec<String>)] = &[
    ("typed identity", typed_identity),
    ("verdict set once", verdict_set_once),
    ("layering", layering),
    ("heavy bindings", heavy_bindings),
    ("printing and exiting", printing_and_exiting),
    ("writing files", writing_files),
    ("serde on wire types", serde_on_wire_types_only),
    ("typed JSON", typed_json_only),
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
    // Comments and test modules do not count.
    let ok = file("recheck/temporal.rs", "// see crate::verify::temporal\n#[cfg(test)]\nmod tests {\n use crate::verify::verify;\n}\n");
    assert!(layering(std::slice::from_ref(&ok)).is_empty());
}
