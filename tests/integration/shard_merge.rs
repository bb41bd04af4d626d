//! `verify --shard K/N` and `swarmcheck merge`: the N partial certificates
//! of a plan merge into exactly the files one run with the same seeds
//! writes (every byte of every file), and parts that do not belong together
//! are rejected with a message that says why.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use swarmcheck::barrier::campaign::{self, CampaignSettings};
use swarmcheck::barrier::configuration::TeamModel;
use swarmcheck::verify::shard::shard_range;

const BIN: &str = env!("CARGO_BIN_EXE_swarmcheck");
const SMALL: [&str; 4] = ["--samples", "20000", "--runs", "8"];

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).env("NO_COLOR", "1").output().expect("the binary runs")
}

fn certificate(dir: &Path, plan: &str) -> PathBuf {
    dir.join("reports").join(plan).join("certificate.json")
}

/// Every file below `root`, relative, sorted, with its bytes.
fn tree(root: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    fn walk(dir: &Path, root: &Path, out: &mut Vec<(PathBuf, Vec<u8>)>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, root, out);
            } else {
                out.push((p.strip_prefix(root).unwrap().to_path_buf(), std::fs::read(&p).unwrap()));
            }
        }
    }
    let mut out = Vec::new();
    walk(root, root, &mut out);
    out.sort();
    out
}

#[test]
#[ignore = "slow: the second step of .ci/run runs it, cargo test --locked -- --ignored"]
fn four_shards_merge_into_the_single_run_byte_for_byte_and_strangers_are_rejected() {
    let tmp = tempfile::tempdir().unwrap();
    let plan = common::spec_path("paper-example-1");
    let plan = plan.to_str().unwrap();
    let name = "paper-example-1";
    let single = tmp.path().join("single");
    let out = run(&[&["verify", plan, "--out", single.to_str().unwrap()], &SMALL[..]].concat());
    let single_status = out.status.code();
    let mut parts = Vec::new();
    for k in 1..=4 {
        let dir = tmp.path().join(format!("shard{k}"));
        let shard = format!("{k}/4");
        let o = run(&[&["verify", plan, "--shard", &shard, "--out", dir.to_str().unwrap()], &SMALL[..]].concat());
        assert!(String::from_utf8_lossy(&o.stdout).contains(&format!("partial certificate: shard {k} of 4")));
        let cert: serde_json::Value = serde_json::from_slice(&std::fs::read(certificate(&dir, name)).unwrap()).unwrap();
        assert_eq!(cert["shard"]["index"], k);
        parts.push(certificate(&dir, name).to_str().unwrap().to_string());
    }
    // Merged in any order given.
    let merged = tmp.path().join("merged");
    let mut args: Vec<&str> = vec!["merge", "--plan", plan, "--out", merged.to_str().unwrap()];
    args.extend([&parts[2], &parts[0], &parts[3], &parts[1]].map(String::as_str));
    let o = run(&args);
    assert_eq!(o.status.code(), single_status, "{}", String::from_utf8_lossy(&o.stderr));
    let (a, b) = (tree(&single), tree(&merged));
    assert_eq!(a.iter().map(|f| &f.0).collect::<Vec<_>>(), b.iter().map(|f| &f.0).collect::<Vec<_>>());
    for ((path, x), (_, y)) in a.iter().zip(&b) {
        assert!(x == y, "{} differs between the single run and the merge", path.display());
    }
    // The merge's samples are the single run's: 20000 per team, and the
    // sampled feasibility failures of Example 1 are all there.
    let cert: serde_json::Value = serde_json::from_slice(&std::fs::read(certificate(&merged, name)).unwrap()).unwrap();
    assert!(cert.get("shard").is_none());
    let feasible = cert["obligations"].as_array().unwrap().iter().find(|o| o["id"] == "barrier/swarm/sampled/feasible").unwrap();
    assert_eq!(feasible["verdict"], "refuted");

    let reject = |args: &[&str], why: &str| {
        let o = run(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(why), "{args:?}: expected {why:?} in {err}");
    };
    let p = |k: usize| parts[k].as_str();
    reject(&["merge", "--plan", plan, "--no-write", p(0), p(1), p(1), p(3)], "shard 2/4 is given twice");
    reject(&["merge", "--plan", plan, "--no-write", p(0), p(1), p(2)], "shards missing: 4/4");
    let other = common::spec_path("paper-example-1-repaired");
    reject(&["merge", "--plan", other.to_str().unwrap(), "--no-write", p(0), p(1), p(2), p(3)], "is a shard of another plan");
    let whole = certificate(&single, name);
    reject(&["merge", "--plan", plan, "--no-write", whole.to_str().unwrap()], "is not a shard's certificate");
    // A shard drawn with another seed, and a shard of a three-way split.
    let odd = tmp.path().join("odd");
    run(&[&["verify", plan, "--shard", "2/4", "--seed", "7", "--out", odd.to_str().unwrap()], &SMALL[..]].concat());
    let odd_cert = certificate(&odd, name);
    reject(&["merge", "--plan", plan, "--no-write", p(0), odd_cert.to_str().unwrap(), p(2), p(3)], "different settings");
    let third = tmp.path().join("third");
    run(&[&["verify", plan, "--shard", "2/3", "--out", third.to_str().unwrap()], &SMALL[..]].concat());
    let third_cert = certificate(&third, name);
    reject(&["merge", "--plan", plan, "--no-write", p(0), third_cert.to_str().unwrap(), p(2), p(3)], "not parts of one run");
    reject(&["verify", plan, "--shard", "5/4", "--no-write"], "1 <= K <= N");
}

/// The ranges of `K/N` tile `0..total` whatever the numbers.
#[test]
fn shard_ranges_tile_the_samples() {
    for total in [0u64, 1, 7, 100, 100_000, u64::MAX / 3] {
        for count in [1u64, 2, 3, 4, 7, 64] {
            let mut at = 0;
            for k in 1..=count {
                let r = shard_range(k, count, total);
                assert_eq!(r.start, at, "{k}/{count} of {total}");
                assert!(r.end >= r.start);
                at = r.end;
            }
            assert_eq!(at, total, "{count} shards of {total}");
        }
    }
}

/// The campaign's counts over uneven ranges, merged, are the campaign over
/// all of them: a centralized plan (the joint QP) and a decentralized one.
#[test]
fn campaign_parts_merge_into_the_whole_campaign() {
    for name in ["paper-example-2", "paper-example-3"] {
        let (_, plan) = common::load_file(&common::spec_path(name));
        let model = TeamModel::new(&plan, 0, None).unwrap();
        let s = CampaignSettings { seed: 3, team_index: 0, samples: 3000, keep_worst: 4, keep_failures: 3, max_attempts: 200 };
        let budget = swarmcheck::limits::Budget::unlimited();
        let whole = campaign::run(&model, None, &s, &budget);
        let cuts = [0u64, 1, 1000, 2999, 3000];
        let parts: Vec<_> = cuts.windows(2).map(|w| campaign::run_range(&model, None, &s, w[0]..w[1], &budget)).collect();
        assert_eq!(campaign::merge(&parts, &s), whole, "{name}");
        assert!(whole.properties.iter().any(|p| !p.worst.is_empty()), "{name}: nothing to merge");
    }
}
