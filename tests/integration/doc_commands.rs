//! Every command in the fenced `sh` blocks of README.md, specs/README.md and
//! docs/*.md runs as written: `swarmcheck ...` and `cargo run ... -- ...`
//! lines run the binary built for this test (with `/tmp/swarmcheck-out`
//! replaced by a temporary folder), from the repository's root, and must
//! not end in a usage error (exit 2) or a crash, and must exit as a
//! `# exits N` comment line before them states; the README's first two
//! verify commands must give the verdicts the README states. `cargo test`,
//! `cargo install` and `cargo bench` are the commands that run, install or
//! time this very build: they are recognised and not run. Any other line
//! fails the test, so a new kind of command gets a rule here.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The command lines of every fenced `sh` block of a markdown text, with
/// their line numbers and the exit status a `# exits N` comment line just
/// before them states.
fn sh_lines(text: &str) -> Vec<(usize, String, Option<i32>)> {
    let mut out = Vec::new();
    let mut inside = false;
    let mut expected = None;
    for (k, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.starts_with("```") {
            inside = !inside && t == "```sh";
            continue;
        }
        if !inside || t.is_empty() {
            continue;
        }
        if let Some(comment) = t.strip_prefix('#') {
            expected = comment.trim().strip_prefix("exits ").map(|n| n.parse().expect("`# exits N` with a number"));
            continue;
        }
        out.push((k + 1, t.to_string(), expected.take()));
    }
    out
}

fn documents() -> Vec<PathBuf> {
    let mut docs = vec![root().join("README.md"), root().join("specs/README.md")];
    let mut pages: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    pages.sort();
    docs.extend(pages);
    docs
}

/// The words of a command line: whitespace-separated, single quotes kept together.
fn words(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    for c in line.chars() {
        match c {
            '\'' => quoted = !quoted,
            c if c.is_whitespace() && !quoted => {
                if !cur.is_empty() {
                    out.push(std::mem::take(&mut cur));
                }
            }
            c => cur.push(c),
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// The arguments of a line that runs the tool, or `None` for a line that is not run.
fn tool_arguments(line: &str, at: &str) -> Option<Vec<String>> {
    let w = words(line);
    let w: Vec<&str> = w.iter().map(String::as_str).collect();
    match w.as_slice() {
        ["swarmcheck", rest @ ..] => Some(rest.iter().map(|s| s.to_string()).collect()),
        ["cargo", "run", rest @ ..] => {
            let dash = rest.iter().position(|s| *s == "--").unwrap_or_else(|| panic!("{at}: `cargo run` without `--`"));
            Some(rest[dash + 1..].iter().map(|s| s.to_string()).collect())
        }
        ["cargo", "test" | "install" | "bench", ..] => None,
        _ => panic!("{at}: the doc test does not know how to run {line:?}; give it a rule in tests/integration/doc_commands.rs"),
    }
}

#[test]
#[ignore = "slow: the second step of .ci/run runs it, cargo test --locked -- --ignored"]
fn every_documented_command_runs_as_written() {
    let out = tempfile::tempdir().unwrap();
    let mut ran = 0;
    let mut verdicts = Vec::new();
    for doc in documents() {
        let text = std::fs::read_to_string(&doc).unwrap();
        let name = doc.strip_prefix(root()).unwrap_or(&doc).display().to_string();
        for (line_no, line, expected) in sh_lines(&text) {
            let at = format!("{name}:{line_no}");
            let Some(args) = tool_arguments(&line, &at) else { continue };
            let args: Vec<String> = args.iter().map(|a| a.replace("/tmp/swarmcheck-out", &out.path().display().to_string())).collect();
            let run = Command::new(env!("CARGO_BIN_EXE_swarmcheck")).args(&args).current_dir(root()).output().unwrap();
            let code = run.status.code().unwrap_or_else(|| panic!("{at}: {line:?} was killed by a signal"));
            assert_ne!(code, 2, "{at}: {line:?} is a usage or input error:\n{}", String::from_utf8_lossy(&run.stderr));
            assert!(matches!(code, 0 | 1 | 3), "{at}: {line:?} exited {code}");
            if let Some(want) = expected {
                assert_eq!(code, want, "{at}: {line:?} exits {code}, the text says {want}");
            }
            if name == "README.md" && args.first().is_some_and(|a| a == "verify") {
                verdicts.push((args[1].clone(), code));
            }
            ran += 1;
        }
    }
    assert!(ran >= 2, "the README's commands were found");
    // What the README says of its first two verify commands.
    assert_eq!(verdicts[0], ("specs/paper-example-2-repaired.json".to_string(), 0), "README: certified, exit 0");
    assert_eq!(verdicts[1], ("specs/paper-example-1.json".to_string(), 1), "README: refuted, exit 1");
    assert!(Path::new(&out.path().join("reports/paper-example-2-repaired/report.html")).exists());
}

/// `.ci/run` runs the README's test commands, in the README's order, and no
/// other `cargo test`: the suite and its slow ignored checks.
#[test]
fn the_ci_script_runs_the_readmes_test_commands() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let tests: Vec<String> = sh_lines(&readme).into_iter().map(|(_, l, _)| l).filter(|l| l.starts_with("cargo test")).collect();
    assert_eq!(tests, ["cargo test --locked", "cargo test --locked -- --ignored"], "the README's test commands");
    let ci = std::fs::read_to_string(root().join(".ci/run")).unwrap();
    let ci_tests: Vec<&str> = ci.lines().map(str::trim).filter(|l| l.starts_with("cargo test")).collect();
    assert_eq!(ci_tests, tests, ".ci/run must run the README's test commands, in order");
}
