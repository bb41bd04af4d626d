#![no_main]
//! Structure-aware: a small plan (2-4 rectangular regions in a row or a 2x2
//! grid, 1-3 groups of 1-3 robots with short runs over those regions, a
//! formula from a few templates, parameters from small valid ranges) is
//! written as plan JSON, loaded, and verified with the cheap families.
//! Neither `plan::load` nor `verify` may panic.
use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use serde_json::json;
use swarmcheck::cert::model::Family;
use swarmcheck::verify::{verify, Options};

const NAMES: [&str; 4] = ["A", "B", "C", "D"];

#[derive(Arbitrary, Debug)]
enum Layout {
    /// 2 + n regions (mod 3) side by side.
    Row(u8),
    Grid2x2,
}

#[derive(Arbitrary, Debug)]
struct Step {
    region: u8,
    /// A synchronizing state (`R*`).
    sync: bool,
    /// An explicit label (`R*m`) when `sync` is set.
    named: bool,
}

/// Fixed-size arrays with a count, rather than `Vec`s: every input byte
/// lands in a field, so short inputs still give several groups and states.
#[derive(Arbitrary, Debug)]
struct Group {
    robots: u8,
    /// Steps before the `;`: `nprefix % 3` of `prefix`.
    nprefix: u8,
    prefix: [Step; 2],
    /// The loop: `1 + nsteps % 5` of `steps`.
    nsteps: u8,
    steps: [Step; 5],
    /// Written with `->` separators instead of blanks.
    arrows: bool,
}

#[derive(Arbitrary, Debug)]
enum Template {
    GF,
    GNotBoth,
    FG,
    Until,
    Response,
    TwoGF,
    Next,
    WeakUntil,
}

#[derive(Arbitrary, Debug)]
struct Input {
    layout: Layout,
    /// `1 + ngroups % 3` of `groups`.
    ngroups: u8,
    groups: [Group; 3],
    formula: Template,
    a: u8,
    b: u8,
    robot_formula: Option<(Template, u8, u8)>,
    top_spec: Option<(Template, u8, u8)>,
    safety: u8,
    speed: u8,
    dt: u8,
    gamma: u8,
    gain: u8,
    centralized: bool,
    with_goals: bool,
    with_adjacency: bool,
    barrier: bool,
}

fn formula(t: &Template, a: &str, b: &str) -> String {
    match t {
        Template::GF => format!("G F {a}"),
        Template::GNotBoth => format!("G !({a} && {b})"),
        Template::FG => format!("F G {b}"),
        Template::Until => format!("({a} U {b})"),
        Template::Response => format!("G ({a} -> F {b})"),
        Template::TwoGF => format!("G F {a} & G F {b}"),
        Template::Next => format!("G ({a} -> X {b})"),
        Template::WeakUntil => format!("{a} W G {b}"),
    }
}

fn pick(vals: &[f64], k: u8) -> f64 {
    vals[k as usize % vals.len()]
}

fn run_text(g: &Group, n: usize) -> String {
    let word = |s: &Step| {
        let r = NAMES[s.region as usize % n];
        match (s.sync, s.named) {
            (false, _) => r.to_string(),
            (true, false) => format!("{r}*"),
            (true, true) => format!("{r}*m"),
        }
    };
    let sep = if g.arrows { " -> " } else { " " };
    let steps: Vec<String> = g.steps.iter().take(1 + g.nsteps as usize % 5).map(word).collect();
    let prefix: Vec<String> = g.prefix.iter().take(g.nprefix as usize % 3).map(word).collect();
    if prefix.is_empty() {
        steps.join(sep)
    } else {
        format!("{} ; {}", prefix.join(sep), steps.join(sep))
    }
}

fn plan_json(inp: &Input) -> String {
    // Regions are 2 m squares.
    let cells: Vec<(f64, f64)> = match inp.layout {
        Layout::Row(k) => (0..2 + (k % 3) as usize).map(|i| (2.0 * i as f64, 0.0)).collect(),
        Layout::Grid2x2 => vec![(0.0, 0.0), (2.0, 0.0), (0.0, 2.0), (2.0, 2.0)],
    };
    let n = cells.len();
    let w = cells.iter().map(|c| c.0).fold(0.0, f64::max) + 2.0;
    let h = cells.iter().map(|c| c.1).fold(0.0, f64::max) + 2.0;
    let mut regions = serde_json::Map::new();
    for (i, &(x, y)) in cells.iter().enumerate() {
        let mut r = json!({ "polygon": [[x, y], [x + 2.0, y], [x + 2.0, y + 2.0], [x, y + 2.0]] });
        if inp.with_goals {
            r["goal"] = json!([x + 1.0, y + 1.0]);
        }
        regions.insert(NAMES[i].to_string(), r);
    }
    let mut workspace = json!({ "boundary": [[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]], "regions": regions });
    if inp.with_adjacency {
        let adj: Vec<[&str; 2]> = (0..n - 1).map(|i| [NAMES[i], NAMES[i + 1]]).collect();
        workspace["adjacency"] = json!(adj);
    }
    let name = |k: u8| NAMES[k as usize % n];
    let groups: Vec<serde_json::Value> = inp
        .groups
        .iter()
        .take(1 + inp.ngroups as usize % 3)
        .enumerate()
        .map(|(i, g)| json!({ "name": format!("g{}", i + 1), "robots": 1 + (g.robots % 3) as u64, "run": run_text(g, n) }))
        .collect();
    let mut spec = json!({ "swarm": formula(&inp.formula, name(inp.a), name(inp.b)) });
    if let Some((t, a, b)) = &inp.robot_formula {
        spec["robot"] = json!([formula(t, name(*a), name(*b))]);
    }
    let mut plan = json!({
        "swarmcheck": 1,
        "name": "fuzz",
        "workspace": workspace,
        "robots": {
            "safety_distance": pick(&[0.05, 0.1, 0.15, 0.2, 0.3], inp.safety),
            "max_speed": pick(&[0.1, 0.2, 0.5, 1.0], inp.speed),
            "gamma": pick(&[1.0, 10.0, 50.0, 100.0, 1000.0], inp.gamma),
        },
        "controller": {
            "mode": if inp.centralized { "centralized" } else { "decentralized" },
            "dt": pick(&[0.01, 0.02, 0.033, 0.05, 0.1], inp.dt),
            "nominal_gain": pick(&[0.5, 1.0, 2.0], inp.gain),
        },
        "teams": [{ "name": "t", "spec": spec, "groups": groups }],
    });
    if let Some((t, a, b)) = &inp.top_spec {
        plan["spec"] = json!(formula(t, name(*a), name(*b)));
    }
    serde_json::to_string_pretty(&plan).unwrap()
}

fuzz_target!(|inp: Input| {
    let text = plan_json(&inp);
    let show = std::env::var_os("VERIFY_SMALL_PRINT").is_some();
    let plan = match swarmcheck::plan::load("fuzz.json", &text) {
        Ok(plan) => plan,
        Err(e) => {
            if show {
                eprintln!("{text}\nREJECTED: {e:?}");
            }
            return;
        }
    };
    if show {
        eprintln!("{text}\nLOADED (barrier: {})", inp.barrier);
    }
    let mut families = vec![Family::Geometry, Family::Temporal, Family::Sync];
    // Barrier only for decentralized plans: with samples 50 it takes well under
    // a second there, but its fixed worst-case search makes a centralized plan
    // of 2-9 robots take 1-12 s per input (measured with ASan on 2 busy cores).
    if inp.barrier && !inp.centralized {
        families.push(Family::Barrier);
    }
    let opts = Options { families, samples: 50, max_states: 2000, simulation_runs: 1, ..Options::default() };
    let v = verify(&plan, "0", &opts);
    if show {
        eprintln!("TIMINGS {:?}", v.timings);
    }
});
