//! Temporal checking side by side with SPIN on the exported model (`pan -a
//! -f`, with its partial-order reduction and with `-DNOREDUCE`, when `spin`
//! and `cc` are installed): generated plans of 4 to 6 groups on 6-state
//! loops (the holding liveness formula `G F R0`, full and reduced), 8 to 12
//! heterogeneous groups, 12 to 30 identical groups meeting at two barriers
//! (liveness and mutual exclusion); then symmetric invariants, and the time
//! to verify each specs/ plan's temporal and sync families; first, the
//! seconds per family of a full verify of benches/data/warehouse8.json.

mod common;

use std::process::Command;
use std::time::Instant;

use swarmcheck::check::promela::to_promela;
use swarmcheck::check::Scope;
use swarmcheck::skeleton::Composition;

use common::generated_with;

fn generated(groups: usize, len: usize) -> swarmcheck::plan::Plan {
    generated_with(groups, len, false, "G F R0")
}

/// SPIN on the exported model, `pan -a -f` (weak fairness), with its
/// partial-order reduction (`reduce`) or `-DNOREDUCE`, killed after
/// `limit_s` seconds: (states stored, seconds, memory in MB, whether it
/// found an acceptance cycle), `None` when SPIN or cc is missing or pan
/// did not finish.
fn spin(plan: &swarmcheck::plan::Plan, depth: usize, reduce: bool, limit_s: u64) -> Option<(u64, f64, f64, bool)> {
    let dir = tempfile_dir();
    let names: Vec<&str> = plan.workspace.regions.iter().map(|r| r.name.as_str()).collect();
    let comp = Composition::new(&plan.teams[0], names.len()).ok()?;
    let model = to_promela(&comp, &names, Some(&plan.teams[0].swarm.formula), swarmcheck::check::promela::Reading::Scope(Scope::Team));
    std::fs::write(dir.join("m.pml"), model).ok()?;
    let ok = |c: &mut Command| c.current_dir(&dir).output().ok().filter(|o| o.status.success());
    ok(Command::new("spin").args(["-a", "m.pml"]))?;
    let mut cc = vec!["-O2", "-DNFAIR=3", "-DMEMLIM=16000", "-o", "pan", "pan.c"];
    if !reduce {
        cc.insert(0, "-DNOREDUCE");
    }
    ok(Command::new("cc").args(&cc))?;
    let depth = format!("-m{}", depth);
    let t0 = Instant::now();
    let out = Command::new("timeout").args([&format!("{limit_s}"), "./pan", "-a", "-f", &depth, "-w26"]).current_dir(&dir).output().ok()?;
    let secs = t0.elapsed().as_secs_f64();
    let text = String::from_utf8_lossy(&out.stdout);
    let _ = std::fs::remove_dir_all(&dir);
    let stored = text.lines().find(|l| l.contains("states, stored"))?.split_whitespace().next()?.parse().ok()?;
    let mem = text
        .lines()
        .find(|l| l.contains("total actual memory usage"))
        .and_then(|l| l.split_whitespace().next()?.parse().ok())
        .unwrap_or(f64::NAN);
    let cycle = text.contains("acceptance cycle");
    Some((stored, secs, mem, cycle))
}

/// One formula of a generated plan, searched by us (partial-order reduced
/// or not; with `symmetric`, over orbit representatives too) within
/// `limit_s` seconds: (verdict, states, seconds, table MB). Under symmetry
/// an accepting cycle is "no answer" (it may come from an unfair run).
fn ours(plan: &swarmcheck::plan::Plan, formula: &str, reduce: bool, symmetric: bool, limit_s: u64) -> (&'static str, usize, f64, f64) {
    let names: Vec<String> = plan.workspace.regions.iter().map(|r| r.name.clone()).collect();
    let f = swarmcheck::ltl::parse(formula).expect("formula");
    let tgba = swarmcheck::automata::ltl_to_tgba(&swarmcheck::ltl::negate(&f)).expect("translation");
    let comp = Composition::new(&plan.teams[0], names.len()).expect("composition");
    let budget = swarmcheck::limits::Budget::new(50_000_000, 12 << 30, Some(std::time::Duration::from_secs(limit_s)));
    let t0 = Instant::now();
    let product = swarmcheck::check::product::Product::new(&comp, &tgba, &names, Scope::Team).expect("product");
    let mut product = if reduce { product.with_partial_order() } else { product };
    if symmetric {
        product = product.with_symmetry(&swarmcheck::check::symmetry::classes(&comp));
    }
    let search = swarmcheck::check::couvreur::couvreur(&mut product, &budget);
    let secs = t0.elapsed().as_secs_f64();
    let verdict = match search.result {
        swarmcheck::check::couvreur::Emptiness::Empty => "holds",
        swarmcheck::check::couvreur::Emptiness::Accepting { .. } if symmetric => "no answer",
        swarmcheck::check::couvreur::Emptiness::Accepting { .. } => "violated",
        swarmcheck::check::couvreur::Emptiness::LimitReached(_) => "limit",
    };
    (verdict, search.states, secs, product.bytes() as f64 / 1e6)
}

/// A plan of `groups` groups on the loop R0 .. R5; `barriers`: every group
/// runs `R0* R1 R2* R3 R4 R5` (identical groups meeting at R0 and R2),
/// otherwise group g starts at R(g mod 6) (heterogeneous, no barrier).
fn loops(groups: usize, barriers: bool, formula: &str) -> swarmcheck::plan::Plan {
    if !barriers {
        return generated_with(groups, 6, false, formula);
    }
    let text = serde_json::json!({
        "swarmcheck": 1, "name": "identical",
        "workspace": { "boundary": [[0,0],[7,0],[7,1],[0,1]],
            "regions": (0..7).map(|r| (if r < 6 { format!("R{r}") } else { "Rx".to_string() },
                serde_json::json!({ "polygon": [[r,0],[r+1,0],[r+1,1],[r,1]] }))).collect::<serde_json::Map<_, _>>() },
        "robots": { "safety_distance": 0.1, "max_speed": 0.2, "gamma": 10 },
        "controller": { "mode": "decentralized", "dt": 0.05, "nominal_gain": 1 },
        "teams": [{ "name": "t", "spec": { "swarm": formula },
            "groups": (0..groups).map(|g| serde_json::json!({ "name": format!("G{g}"), "robots": 1, "run": "R0* R1 R2* R3 R4 R5" })).collect::<Vec<_>>() }]
    });
    swarmcheck::plan::load("identical.json", &text.to_string()).expect("valid plan")
}

fn row(label: &str, plan: &swarmcheck::plan::Plan, formula: &str, unreduced: bool, symmetric: bool, limit_s: u64) {
    let show = |(v, n, t, mb): (&str, usize, f64, f64)| format!("{v:>8} {n:>10} {t:>7.2} {mb:>7.1}");
    let full = if unreduced { show(ours(plan, formula, false, false, limit_s)) } else { format!("{:>35}", "-") };
    let red = ours(plan, formula, true, symmetric, limit_s);
    let depth = 2 * red.1.max(1_000_000) + 1000;
    let spin_show = |r: Option<(u64, f64, f64, bool)>| match r {
        Some((n, t, mb, cycle)) => format!("{:>8} {n:>10} {t:>7.2} {mb:>7.1}", if cycle { "violated" } else { "holds" }),
        None if !spin_installed() => format!("{:>35}", "(spin or cc not installed)"),
        None => format!("{:>35}", format!("(no answer within {limit_s} s)")),
    };
    println!(
        "{label:<22} | {full} | {} | {} | {}",
        show(red),
        spin_show(spin(plan, depth, true, limit_s)),
        if unreduced { spin_show(spin(plan, depth, false, limit_s)) } else { format!("{:>35}", "-") }
    );
}

/// Whether `spin` and `cc` can be run at all.
fn spin_installed() -> bool {
    let runs = |c: &str, a: &str| Command::new(c).arg(a).output().is_ok_and(|o| o.status.success());
    runs("spin", "-V") && runs("cc", "--version")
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
        println!("   {:<12} {:>7.2} s", family.name(), d.as_secs_f64());
    }
}

fn main() {
    warehouse();
    println!("== temporal, side by side (pan -a -f; 60 s limit each; MB: our product tables, SPIN's total memory; identical groups: ours also over orbit representatives)");
    println!(
        "{:<22} | {:>35} | {:>35} | {:>35} | {:>35}",
        "plan / formula", "ours, full product", "ours, partial-order reduced", "SPIN, partial-order reduction", "SPIN, -DNOREDUCE"
    );
    let cols = "verdict     states       s      MB";
    println!("{:<22} | {cols} | {cols} | {cols} | {cols}", "");
    for groups in [4, 5, 6] {
        row(&format!("{groups}x6 loops, G F R0"), &generated(groups, 6), "G F R0", true, false, 60);
    }
    for groups in [8, 10, 12] {
        row(&format!("{groups} heterogeneous, G F R0"), &generated(groups, 6), "G F R0", false, false, 60);
    }
    for groups in [12, 20, 30] {
        row(&format!("{groups} identical, G F R0"), &loops(groups, true, "G F R0"), "G F R0", false, true, 60);
        row(&format!("{groups} identical, mutex"), &loops(groups, true, "G !(R1 & R4)"), "G !(R1 & R4)", false, true, 60);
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
        let spin_fig = spin(&plan, 20_000_000, true, 60)
            .map(|(s, t, _, _)| format!("{s:>12} {t:>9.2}"))
            .unwrap_or_else(|| "(spin not available)".into());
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
