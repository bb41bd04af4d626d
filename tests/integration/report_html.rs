//! report.html opens without network access in headless Chromium and shows
//! what an auditor needs: the shipped report of paper-example-1 renders, its
//! DOM names the refuted obligation, the reason and the suggested repair, and
//! a screenshot is produced. Needs `chromium` (.ci/run installs it).

use std::path::Path;
use std::process::Command;

fn chromium(args: &[&str], profile: &Path) -> std::process::Output {
    Command::new("chromium")
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(args)
        .output()
        .expect("chromium is installed (.ci/run installs it)")
}

#[test]
fn the_example_report_renders_offline_and_shows_the_failure_and_its_fix() {
    let report = std::fs::canonicalize("reports/paper-example-1/report.html").unwrap();
    let html = std::fs::read_to_string(&report).unwrap();
    for (i, _) in html.match_indices("http") {
        let rest = &html[i..];
        assert!(rest.starts_with("http://www.w3.org/2000/svg"), "no external reference: {}", &rest[..rest.len().min(60)]);
    }
    let url = format!("file://{}", report.display());
    let profile = tempfile::tempdir().unwrap();
    let dom = chromium(&["--dump-dom", &url], profile.path());
    let dom = String::from_utf8_lossy(&dom.stdout);
    assert!(dom.contains("temporal/swarm/swarm/3"), "the refuted obligation is named");
    assert!(dom.contains("Why it fails"), "the reason is shown");
    assert!(dom.contains("What would fix it") && dom.contains("G* C G D* G* A*"), "the verified repair is shown");
    assert!(dom.matches("<svg").count() > 5, "the workspace and the counterexample are drawn");
    let shot = profile.path().join("report.png");
    let out = chromium(&["--window-size=1200,3000", &format!("--screenshot={}", shot.display()), &url], profile.path());
    assert!(shot.exists(), "no screenshot: {}", String::from_utf8_lossy(&out.stderr));
    let bytes = std::fs::read(&shot).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    assert!(bytes.len() > 50_000, "the screenshot is not blank ({} bytes)", bytes.len());
}

/// The report embeds the drawing of the run with the closest approach (and
/// of each simulation counterexample's run): Chromium renders it with every
/// robot's path and the closest approach marked.
#[test]
fn the_report_draws_the_simulated_runs() {
    let report = std::fs::canonicalize("reports/paper-example-1/report.html").unwrap();
    let html = std::fs::read_to_string(&report).unwrap();
    assert!(html.contains("class=\"runfig\""), "a run is drawn in the report");
    let url = format!("file://{}", report.display());
    let profile = tempfile::tempdir().unwrap();
    let dom = chromium(&["--dump-dom", &url], profile.path());
    let dom = String::from_utf8_lossy(&dom.stdout);
    let figure = dom.split("<figure class=\"runfig\">").nth(1).expect("the run figure is in the DOM");
    let figure = &figure[..figure.find("</figure>").unwrap()];
    assert_eq!(figure.matches("class=\"robot-path\"").count(), 12, "every robot's path");
    assert!(figure.contains("class=\"obstacle-path\""), "the person's path");
    assert!(figure.contains("class=\"closest\"") && figure.contains("closest approach:"), "the closest approach is marked");
    let svg = std::fs::canonicalize("counterexamples/paper-example-1/simulation-swarm-run-0.svg").unwrap();
    let shot = profile.path().join("run.png");
    let out = chromium(
        &["--window-size=720,600", &format!("--screenshot={}", shot.display()), &format!("file://{}", svg.display())],
        profile.path(),
    );
    assert!(shot.exists(), "no screenshot: {}", String::from_utf8_lossy(&out.stderr));
    assert!(std::fs::metadata(&shot).unwrap().len() > 20_000, "the drawing is not blank");
}

/// The run with the closest approach also comes as a strip of snapshots at
/// the moments its barrier rounds completed: Chromium renders one panel per
/// round (at most eight), each with every robot and its caption; and the
/// stall of `progress` as one panel with its blocking rows.
#[test]
fn the_report_shows_the_barrier_moments_of_the_worst_run() {
    let report = std::fs::canonicalize("reports/paper-example-2-1/report.html").unwrap();
    let url = format!("file://{}", report.display());
    let profile = tempfile::tempdir().unwrap();
    let dom = chromium(&["--dump-dom", &url], profile.path());
    let dom = String::from_utf8_lossy(&dom.stdout);
    let pictures: Vec<&str> = dom
        .split("<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"snapshots\"")
        .skip(1)
        .map(|s| &s[..s.find("</svg>").unwrap()])
        .collect();
    let strip = pictures.iter().find(|s| s.contains(") completed</text>")).expect("the strip is in the DOM");
    // The moment a stalled run was given up is drawn too, with the rows that hold the robots in red.
    let stall = pictures.iter().find(|s| s.contains("blocking rows)</text>")).expect("the stall is in the DOM");
    assert!(stall.matches("class=\"blocking-row\"").count() >= 1, "the blocking rows are drawn");
    assert_eq!(stall.matches("class=\"robot\"").count(), 8);
    let panels = strip.matches("class=\"snapshot\"").count();
    assert!((1..=8).contains(&panels), "{panels} panels");
    // Example 2.1 has 8 robots, each in every panel.
    assert_eq!(strip.matches("class=\"robot\"").count(), 8 * panels);
    assert_eq!(strip.matches(") completed</text>").count(), panels, "every panel has its caption");
    assert!(strip.contains("barrier 1 (g1, g2) completed"));
}

/// A `geometry/doorway-clear/<region>` finding comes with its picture: the
/// doorway another group crosses, the goal standing in front of it with the
/// circle it should keep clear, the region outlined.
#[test]
fn the_report_draws_a_goal_that_crowds_a_crossed_doorway() {
    let text = r#"{ "swarmcheck": 1, "name": "hall",
  "workspace": { "boundary": [[0,0],[6,0],[6,2],[0,2]],
    "regions": { "A": { "polygon": [[0,0],[2,0],[2,2],[0,2]], "goal": [1.85, 1.0] },
                 "B": { "polygon": [[2,0],[4,0],[4,2],[2,2]] }, "C": { "polygon": [[4,0],[6,0],[6,2],[4,2]] } },
    "walls": [[[2,0],[2,0.6]], [[2,1.4],[2,2]]] },
  "robots": { "safety_distance": 0.2, "max_speed": 0.5, "gamma": 50 },
  "controller": { "mode": "decentralized", "dt": 0.1, "nominal_gain": 1 },
  "teams": [{ "name": "t", "spec": { "swarm": "G F C" }, "groups": [
    { "name": "g1", "robots": 1, "run": "A B" }, { "name": "g2", "robots": 1, "run": "A" } ] }] }"#;
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("hall.json");
    std::fs::write(&file, text).unwrap();
    let (out, _, _, v) = crate::common::verify_into_temp(&file, &crate::common::only(&[swarmcheck::cert::model::Family::Geometry]));
    assert!(v.certificate.findings.iter().any(|f| f.id.to_string() == "geometry/doorway-clear/A"));
    let html = std::fs::read_to_string(out.path().join("reports/hall/report.html")).unwrap();
    let figure = html.split("<title>doorways of A in hall</title>").nth(1).expect("the doorway picture of A");
    let figure = &figure[..figure.find("</svg>").unwrap()];
    assert!(figure.contains("stroke=\"#ff7f0e\"") && figure.contains("doorway to B that t.g1 cross"), "the crossed doorway");
    assert!(figure.contains("the goal: 0.150 m from the doorway to B"), "the goal in front of it");
    // The ring has the required radius, D_s plus the stopping distance, at the drawing's scale (560 px for 6 m).
    let ring = format!("r=\"{:.1}\"", (0.2 + 0.5 * 0.1) * 560.0 / 6.0);
    assert!(figure.contains(&ring), "{ring} in {figure}");
}
