//! `swarmcheck simulate`: each run's trajectory as CSV and SVG. The same plan
//! and seed give the same bytes whatever the number of threads, the CSV has
//! a row per robot and obstacle per written step, and the drawing has a
//! path per robot, a dashed path per obstacle and the closest approach.

use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_swarmcheck");

fn simulate(plan: &str, out: &Path, threads: &str) -> String {
    let o = Command::new(BIN)
        .args(["simulate", plan, "--runs", "3", "--seed", "5", "--every", "25", "--out", out.to_str().unwrap()])
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .expect("the binary runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).unwrap()
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let p = e.unwrap().path();
            (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap())
        })
        .collect();
    v.sort();
    v
}

#[test]
fn the_same_seed_gives_the_same_bytes_with_one_and_two_threads() {
    let tmp = tempfile::tempdir().unwrap();
    let plan = "specs/paper-example-1.json";
    let one = simulate(plan, &tmp.path().join("one"), "1");
    let two = simulate(plan, &tmp.path().join("two"), "2");
    let runs = |s: &str| s.lines().filter(|l| l.starts_with("run ")).map(String::from).collect::<Vec<_>>();
    assert_eq!(runs(&one), runs(&two), "the summary lines");
    let (a, b) = (files(&tmp.path().join("one/simulation/paper-example-1")), files(&tmp.path().join("two/simulation/paper-example-1")));
    let names: Vec<&str> = a.iter().map(|f| f.0.as_str()).collect();
    assert_eq!(names, ["run-0.csv", "run-0.svg", "run-1.csv", "run-1.svg", "run-2.csv", "run-2.svg"]);
    assert!(a == b, "the files differ between 1 and 2 threads");

    // Example 1: 12 robots and the person, a row each per written step.
    let csv = String::from_utf8(a[0].1.clone()).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("t,robot,group,x,y,ux,uy,region,h_min"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert!(rows.iter().all(|r| r.len() == 9));
    assert_eq!(rows.len() % 13, 0, "13 rows per step");
    assert_eq!(rows[0][0], "0.000000");
    assert_eq!(rows[13][0], "0.500000", "every 25th step of 0.02 s");
    let person: Vec<&Vec<&str>> = rows.iter().filter(|r| r[2] == "obstacle").collect();
    assert_eq!(person.len(), rows.len() / 13);
    assert!(person.iter().all(|r| r[1] == "person"));
    // The summary names the run's first failures, as verify's simulation does.
    assert!(one.lines().next().unwrap().starts_with("run 0: "), "{one}");
    assert!(one.contains("collision-free"), "the pursuing person reaches a robot: {one}");

    let svg = String::from_utf8(a[1].1.clone()).unwrap();
    assert_eq!(svg.matches("class=\"robot-path\"").count(), 12);
    assert_eq!(svg.matches("class=\"obstacle-path\"").count(), 1);
    assert_eq!(svg.matches("class=\"closest\"").count(), 1);
    assert!(svg.contains("closest approach: T"), "the closest approach is named");
}

#[test]
fn bad_flags_are_usage_errors() {
    let o = Command::new(BIN).args(["simulate", "specs/paper-example-2-1.json", "--runs", "0", "--no-such"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let tmp = tempfile::tempdir().unwrap();
    let o = Command::new(BIN)
        .args(["simulate", "specs/paper-example-2-1.json", "--runs", "0", "--out", tmp.path().to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("at least 1"));
}

#[test]
fn fault_flags_name_what_is_wrong() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().to_str().unwrap();
    let run = |extra: &[&str]| {
        let runs = if extra.contains(&"T21.1:122:169") { "2" } else { "1" };
        let o = Command::new(BIN)
            .args([&["simulate", "specs/paper-example-2.json", "--runs", runs, "--every", "1000", "--out", out][..], extra].concat())
            .output()
            .unwrap();
        (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned(), String::from_utf8_lossy(&o.stdout).into_owned())
    };
    let (code, err, _) = run(&["--stop", "T99.1:1:2"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("no robot \"T99.1\"") && err.contains("T21.1"), "{err}");
    let (code, err, _) = run(&["--stop", "T21.1:5:2"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("UNTIL must be after FROM"), "{err}");
    let (code, err, _) = run(&["--slow", "T21:0"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("(0, 10]"), "{err}");
    let (code, err, _) = run(&["--slow", "T2:0.5"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("no group \"T2\"") && err.contains("T21, T22, T23"), "{err}");
    let (code, err, _) = run(&["--position-error", "T21.1"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("ROBOT:METRES"), "{err}");
    // The reference's failure: T21.1 stops at 122 s and a neighbour runs into it (in run 1).
    let (code, _, stdout) = run(&["--stop", "T21.1:122:169"]);
    assert_eq!(code, Some(0));
    assert!(stdout.contains("collision-free at 122."), "{stdout}");
}

/// Without `--every`, the CSV has a row per robot every 0.1 s of simulated
/// time (K = ceil(0.1 / dt) periods), not one per control period.
#[test]
fn the_default_stride_is_a_tenth_of_a_second() {
    let tmp = tempfile::tempdir().unwrap();
    let plan = "specs/paper-example-2-1.json";
    let o = Command::new(BIN).args(["simulate", plan, "--runs", "1", "--out", tmp.path().to_str().unwrap()]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(tmp.path().join("simulation/paper-example-2-1/run-0.csv")).unwrap();
    let plan_text = std::fs::read_to_string(plan).unwrap();
    let dt = swarmcheck::plan::load(plan, &plan_text).unwrap().controller.dt;
    let mut times: Vec<f64> = text.lines().skip(1).map(|l| l.split(',').next().unwrap().parse().unwrap()).collect();
    times.dedup();
    let k = (0.1 / dt).ceil();
    assert!((times[1] - k * dt).abs() < 1e-6, "second written time {} with dt {dt}", times[1]);
}
