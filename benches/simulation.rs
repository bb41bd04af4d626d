//! Closed-loop simulation figures: simulated robot-steps per second (one
//! run, one thread: a run is sequential; `verify` runs several in parallel)
//! for 12, 100 and 1000 robots, decentralized and centralized. The plan: two
//! square regions side by side, the robots in groups of about 10 shuttling
//! between them (synchronizing in B), D_s 0.1 m, alpha 0.2 m/s, dt 0.05 s.
//! Each run is given a few seconds of wall clock (its deadline is looked at
//! every 64 steps), so the figure is the rate of the steps it managed.

use std::time::{Duration, Instant};

use swarmcheck::limits::Budget;
use swarmcheck::simulation::{simulate_run, World};

fn plan(robots: usize, mode: &str) -> swarmcheck::plan::Plan {
    let groups = robots.div_ceil(10).max(1);
    let per = robots / groups;
    let side = ((robots as f64) * 0.09).sqrt().max(1.0);
    let gs: Vec<String> = (0..groups)
        .map(|g| {
            let n = if g + 1 == groups { robots - per * (groups - 1) } else { per };
            format!(r#"{{ "name": "g{g}", "robots": {n}, "run": "A B*" }}"#)
        })
        .collect();
    let text = format!(
        r#"{{ "swarmcheck": 1, "name": "bench{robots}",
  "workspace": {{ "boundary": [[0,0],[{w},0],[{w},{side}],[0,{side}]],
    "regions": {{ "A": {{ "polygon": [[0,0],[{side},0],[{side},{side}],[0,{side}]] }},
                  "B": {{ "polygon": [[{side},0],[{w},0],[{w},{side}],[{side},{side}]] }} }} }},
  "robots": {{ "safety_distance": 0.1, "max_speed": 0.2, "gamma": 50.0 }},
  "controller": {{ "mode": "{mode}", "dt": 0.05, "nominal_gain": 1.0 }},
  "teams": [{{ "name": "t", "spec": {{ "swarm": "G F B" }}, "groups": [{}] }}] }}"#,
        gs.join(","),
        w = 2.0 * side,
    );
    swarmcheck::plan::load("bench.json", &text).expect("a valid bench plan")
}

fn main() {
    println!("== closed-loop simulation, one run on one thread");
    for mode in ["decentralized", "centralized"] {
        for robots in [12usize, 100, 1000] {
            let p = plan(robots, mode);
            let world = World::new(&p);
            let limit = if robots >= 1000 { 20.0 } else { 5.0 };
            let budget = Budget::new(usize::MAX, usize::MAX, Some(Duration::from_secs_f64(limit)));
            let t0 = Instant::now();
            let r = simulate_run(&world, 1, 0, &budget);
            let secs = t0.elapsed().as_secs_f64();
            let robot_steps = (r.steps * robots) as f64;
            println!(
                "{mode:>13} {robots:>5} robots: {:>10.0} robot-steps/s ({} steps in {secs:.2} s{}{})",
                robot_steps / secs,
                r.steps,
                if r.placed { "" } else { ", robots not placed" },
                if r.cut.is_some() { ", cut at the bench's deadline" } else { "" }
            );
        }
    }
}
