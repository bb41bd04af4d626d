//! `swarmcheck init` writes a starter plan a newcomer can verify at once:
//! the written file is `certified` at the default settings, it is named
//! after the file, its notes name that file, and an existing file is never
//! overwritten. And the summary points only at files that were written.

use std::process::Command;

fn swarmcheck(args: &[&std::ffi::OsStr]) -> (i32, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_swarmcheck")).args(args).output().expect("the binary runs");
    (o.status.code().unwrap_or(-1), String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn the_starter_plan_verifies_and_is_never_written_over_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("warehouse.json");
    let (code, out, _) = swarmcheck(&["init".as_ref(), file.as_os_str()]);
    assert_eq!(code, 0, "{out}");
    assert!(out.contains("swarmcheck verify"), "{out}");
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(text.contains("\"name\": \"warehouse\""));
    // The notes name the file that was written, not a generic one.
    assert!(text.contains(&format!("swarmcheck verify {}", file.display())) && !text.contains("starter.json"), "{text}");
    let (code, out, err) = swarmcheck(&["verify".as_ref(), file.as_os_str(), "--out".as_ref(), dir.path().as_os_str()]);
    assert_eq!(code, 0, "the starter plan is not certified:\n{out}\n{err}");
    assert!(out.contains("verdict: certified"), "{out}");
    assert!(!out.contains("warning:"), "{out}");
    // Without a terminal (here, a pipe), standard error has one line per
    // family as it starts and as it ends, with its counts, in order; the
    // barrier and simulation families, which run side by side, both start
    // and then both end.
    let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("swarmcheck: warehouse: ")).collect();
    let order = [
        ("geometry", false),
        ("geometry", true),
        ("temporal", false),
        ("temporal", true),
        ("sync", false),
        ("sync", true),
        ("barrier", false),
        ("simulation", false),
        ("barrier", true),
        ("simulation", true),
    ];
    assert_eq!(lines.len(), order.len(), "{err}");
    for (line, (fam, done)) in lines.iter().zip(order) {
        if !done {
            assert_eq!(*line, format!("swarmcheck: warehouse: {fam} started"), "{err}");
            continue;
        }
        assert!(line.starts_with(&format!("swarmcheck: warehouse: {fam} done in ")) && line.contains(" obligation"), "{err}");
        assert!(!line.contains("refuted") && !line.contains("inconclusive"), "a certified plan: {line}");
    }
    // A second init into the same file refuses and leaves it alone.
    std::fs::write(&file, "mine").unwrap();
    let (code, _, err) = swarmcheck(&["init".as_ref(), file.as_os_str()]);
    assert_eq!(code, 2);
    assert!(err.contains("already exists"), "{err}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine");
}

#[test]
fn no_write_never_points_at_files_it_did_not_write() {
    let plan = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/regions/open-hall.json");
    let args = ["verify".as_ref(), plan.as_os_str(), "--only".as_ref(), "barrier".as_ref(), "--samples".as_ref(), "2000".as_ref()];
    let mut quiet = args.to_vec();
    quiet.push("--no-write".as_ref());
    let (code, out, _) = swarmcheck(&quiet);
    assert_eq!(code, 1, "{out}");
    assert!(!out.contains("(see ") && !out.contains("wrote "), "{out}");
    assert!(out.contains("refuted      barrier/t/joint-feasibility (--no-write: its files were not written)"), "{out}");
    // With files, the path given is the one under --out.
    let dir = tempfile::tempdir().unwrap();
    let mut loud = args.to_vec();
    loud.extend(["--out".as_ref(), dir.path().as_os_str()]);
    let (_, out, _) = swarmcheck(&loud);
    let shown = dir.path().join("proofs/open-hall/t-joint-feasibility.smt2");
    assert!(out.contains(&format!("(see {})", shown.display())) && shown.exists(), "{out}");
}
