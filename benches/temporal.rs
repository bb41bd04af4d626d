//! Temporal checking throughput: states explored per second on a generated
//! plan (6 groups, 6-state loops, no sync, the holding liveness formula
//! `G F R0`, so the whole product is explored), side by side with SPIN on the
//! exported model (`pan -a -f`, when `spin` and `cc` are installed); and the
//! time to verify each specs/ plan's temporal and sync families; first, the
//! seconds per family of a full verify of benches/data/warehouse8.json.

mod common;

use std::process::Command;
use std::time::Instant;

use swarmcheck::check::formula::check_formula;
use swarmcheck::check::promela::to_promela;
use swarmcheck::check::Scope;
use swarmcheck::skeleton::Composition;

fn generated(groups: usize, len: usize) -> swarmcheck::plan::Plan {
    generated_with(groups, len, false, "G F R0")
}

/// `symmetric`: every group runs the same loop from the same start (interchangeable groups);
/// one extra region `Rx` that no group visits, for an invariant that holds (`G !Rx`).
fn generated_with(groups: usize, len: usize, symmetric: bool, formula: &str) -> swarmcheck::plan::Plan {
    let w = 1.0;
    let mut regions: Vec<String> = (0..len)
        .map(|r| format!(r#""R{r}": {{ "polygon": [[{a},0],[{b},0],[{b},1],[{a},1]] }}"#, a = r as f64 * w, b = (r + 1) as f64 * w))
        .collect();
    regions.push(format!(r#""Rx": {{ "polygon": [[{a},0],[{b},0],[{b},1],[{a},1]] }}"#, a = len as f64 * w, b = (len + 1) as f64 * w));
    let gs: Vec<String> = (0..groups)
        .map(|g| {
            let offset = if symmetric { 0 } else { g };
            let run: Vec<String> = (0..len).map(|i| format!("R{}", (offset + i) % len)).collect();
            format!(r#"{{ "name": "G{g}", "robots": 1, "run": "{}" }}"#, run.join(" "))
        })
        .collect();
    let text = format!(
        r#"{{ "swarmcheck": 1, "name": "generated",
  "workspace": {{ "boundary": [[0,0],[{x},0],[{x},1],[0,1]], "regions": {{ {} }} }},
  "robots": {{ "safety_distance": 0.1, "max_speed": 0.2, "gamma": 10 }},
  "controller": {{ "mode": "decentralized", "dt": 0.05, "nominal_gain": 1 }},
  "teams": [{{ "name": "t", "spec": {{ "swarm": "{formula}" }}, "groups": [{}] }}] }}"#,
        regions.join(", "),
        gs.join(", "),
        x = (len + 1) as f64 * w
    );
    swarmcheck::plan::load("generated.json", &text).expect("generated plan is valid")
}

fn spin(plan: &swarmcheck::plan::Plan, states: usize) -> Option<(u64, f64)> {
    let dir = tempfile_dir();
    let names: Vec<&str> = plan.workspace.regions.iter().map(|r| r.name.as_str()).collect();
    let comp = Composition::new(&plan.teams[0], names.len()).ok()?;
    let model = to_promela(&comp, &names, Some(&plan.teams[0].swarm.formula), swarmcheck::check::promela::Reading::Scope(Scope::Team));
    std::fs::write(dir.join("m.pml"), model).ok()?;
    let ok = |c: &mut Command| c.current_dir(&dir).output().ok().filter(|o| o.status.success());
    ok(Command::new("spin").args(["-a", "m.pml"]))?;
    ok(Command::new("cc").args(["-O2", "-DNFAIR=3", "-DNOREDUCE", "-DMEMLIM=16000", "-o", "pan", "pan.c"]))?;
    let depth = format!("-m{}", 2 * states + 1000);
    let t0 = Instant::now();
    let out = Command::new("./pan").args(["-a", "-f", &depth, "-w26"]).current_dir(&dir).output().ok()?;
    let secs = t0.elapsed().as_secs_f64();
    let text = String::from_utf8_lossy(&out.stdout);
    let stored = text.lines().find(|l| l.contains("states, stored"))?.split_whitespace().next()?.parse().ok()?;
    let _ = std::fs::remove_dir_all(&dir);
    Some((stored, secs))
}

fn tempfile_dir() -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("swarmcheck-bench-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// Seconds per family of a full `verify` of benches/data/warehouse8.json (8
/// single-robot groups on loops of 6-8 regions of a 4x4 grid, two barriers
/// shared by 4 groups, a liveness and two safety conjuncts), and its verdict.
fn warehouse() {
    let text = std::fs::read_to_string("benches/data/warehouse8.json").expect("benches/data/warehouse8.json");
    let plan = swarmcheck::plan::load("warehouse8.json", &text).expect("valid plan");
    let t0 = Instant::now();
    let v = swarmcheck::verify::verify(&plan, &"0".repeat(64), &swarmcheck::verify::Options::default());
    println!("== warehouse8: full verify, default settings: {:.1} s, verdict {:?}", t0.elapsed().as_secs_f64(), v.certificate.verdict);
    for (family, d) in &v.timings {
        println!("   {:<12} {:>7.2} s", family.as_str(), d.as_secs_f64());
    }
}

fn main() {
    warehouse();
    println!("== temporal: generated plans (no sync, G F R0 holds, full exploration)");
    println!(
        "{:>6} {:>12} {:>9} {:>12} | {:>12} {:>9} {:>12}",
        "groups", "states", "seconds", "states/s", "spin stored", "seconds", "states/s"
    );
    for groups in [4, 5, 6] {
        let plan = generated(groups, 6);
        let names: Vec<String> = plan.workspace.regions.iter().map(|r| r.name.clone()).collect();
        let t0 = Instant::now();
        let out = check_formula(
            &[&plan.teams[0]],
            names.len(),
            &names,
            &plan.teams[0].swarm.formula,
            Scope::Team,
            &swarmcheck::limits::Budget::states(50_000_000),
        );
        let secs = t0.elapsed().as_secs_f64();
        let states = out.states();
        let spin_fig = spin(&plan, states)
            .map(|(s, t)| format!("{s:>12} {t:>9.2} {:>12.0}", s as f64 / t))
            .unwrap_or_else(|| "(spin not available)".into());
        println!("{groups:>6} {states:>12} {secs:>9.2} {:>12.0} | {spin_fig}", states as f64 / secs);
    }
    println!("== symmetric plans: identical groups, the invariant G !Rx (holds), symmetry-reduced reachability");
    println!("{:>6} {:>14} {:>9} | {:>12} {:>9}", "groups", "orbits", "seconds", "spin stored", "seconds");
    for groups in [4, 5, 6] {
        let plan = generated_with(groups, 6, true, "G !Rx");
        let opts = swarmcheck::verify::Options { families: vec![swarmcheck::cert::model::Family::Temporal], ..Default::default() };
        let t0 = Instant::now();
        let v = swarmcheck::verify::verify(&plan, "0", &opts);
        let secs = t0.elapsed().as_secs_f64();
        let o = &v.certificate.obligations[0];
        assert!(o.method.algorithm.contains("symmetry"), "{}", o.method.algorithm);
        let states = o.method.states.unwrap_or(0) as usize;
        let spin_fig = spin(&plan, 20_000_000).map(|(s, t)| format!("{s:>12} {t:>9.2}")).unwrap_or_else(|| "(spin not available)".into());
        println!("{groups:>6} {states:>14} {secs:>9.3} | {spin_fig}");
    }
    println!("== time to verify each specs/ plan (temporal + sync families)");
    let mut specs: Vec<_> = std::fs::read_dir("specs")
        .expect("specs/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    specs.sort();
    for p in specs {
        let text = std::fs::read_to_string(&p).expect("read");
        let plan = swarmcheck::plan::load("x", &text).expect("valid");
        let opts = swarmcheck::verify::Options {
            families: vec![swarmcheck::cert::model::Family::Temporal, swarmcheck::cert::model::Family::Sync],
            ..Default::default()
        };
        let (n, t) = common::time_per_call(std::time::Duration::from_millis(500), || {
            std::hint::black_box(swarmcheck::verify::verify(&plan, "0", &opts));
        });
        println!("{:<40} {:>9.2} ms ({n} runs)", p.display(), t * 1e3);
    }
}
