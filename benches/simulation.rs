//! Closed-loop simulation figures: simulated robot-steps per second (one
//! run, on a thread of the rayon pool as `verify` runs its runs; from 64
//! robots its rows, QPs and neighbour lists are spread over the pool,
//! `RAYON_NUM_THREADS=1` keeps it on one thread; `verify` runs several
//! runs in parallel) for 12, 100 and 1000 robots,
//! decentralized and centralized. The plan: two square regions side by
//! side, the robots in groups of about 10 shuttling between them
//! (synchronizing in B), D_s 0.1 m, alpha 0.2 m/s, dt 0.05 s.
//! Each run is given a few seconds of wall clock (its deadline is looked at
//! every 64 steps), so the figure is the rate of the steps it managed; runs
//! shorter than that are repeated for 3 s and the fastest is the figure
//! (one 12-robot run lasts a twentieth of a second: its rate alone is
//! mostly the machine's noise), with the median beside it.
//!
//! Arguments after `--` keep only the rows of the modes and robot counts
//! they name (`cargo bench --bench simulation -- decentralized 1000`), to
//! profile one row.

use swarmcheck::simulation::World;

mod common;
use common::shuttle_plan as plan;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with('-')).collect();
    let (counts, modes): (Vec<&String>, Vec<&String>) = args.iter().partition(|a| a.parse::<usize>().is_ok());
    let kept = |names: &[&String], what: &str| names.is_empty() || names.iter().any(|n| *n == what);
    println!("== closed-loop simulation, one run (robots over the rayon pool from 64)");
    for mode in ["decentralized", "centralized"].into_iter().filter(|m| kept(&modes, m)) {
        for robots in [12usize, 100, 1000].into_iter().filter(|r| kept(&counts, &r.to_string())) {
            let p = plan(robots, mode);
            let world = World::new(&p);
            // A 1000-robot run is cut at its 20 s; the smaller ones are repeated for 3 s.
            let (limit, total) = if robots >= 1000 { (20.0, 0.0) } else { (5.0, 3.0) };
            let (best, median, runs, r) = common::closed_loop_rate(&world, robots, limit, total);
            println!(
                "{mode:>13} {robots:>5} robots: {best:>10.0} robot-steps/s, fastest of {runs} runs (median {median:.0}; {} steps a run{}{})",
                r.steps,
                if r.placed { "" } else { ", robots not placed" },
                if r.cut.is_some() { ", cut at the bench's deadline" } else { "" }
            );
        }
    }
}
