//! `swarmcheck init` writes a starter plan a newcomer can verify at once:
//! the written file is `certified` at the default settings, it is named
//! after the file, and an existing file is never overwritten.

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
    let (code, out, err) = swarmcheck(&["verify".as_ref(), file.as_os_str(), "--out".as_ref(), dir.path().as_os_str()]);
    assert_eq!(code, 0, "the starter plan is not certified:\n{out}\n{err}");
    assert!(out.contains("verdict: certified"), "{out}");
    assert!(!out.contains("warning:"), "{out}");
    // A second init into the same file refuses and leaves it alone.
    std::fs::write(&file, "mine").unwrap();
    let (code, _, err) = swarmcheck(&["init".as_ref(), file.as_os_str()]);
    assert_eq!(code, 2);
    assert!(err.contains("already exists"), "{err}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine");
}
