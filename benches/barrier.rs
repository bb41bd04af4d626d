//! Barrier-constraint figures: decentralized 2-variable QP solves per second
//! (exact active-set solver and clarabel), centralized QP time for N = 10,
//! 100, 1000 robots, joint LP Farkas certificates per second for N = 16 and
//! 100, sampled configurations per second for
//! specs/paper-example-1.json (all cores), total z3 time per specs plan, and
//! per specs plan the time of the claims about the robots as deployed
//! (the as-deployed step-safe where it applies, body-clearance,
//! actuator-limits and the tolerances' bisections).

mod common;

use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use swarmcheck::barrier::clarabel_qp::{solve_centralized, solve_clarabel};
use swarmcheck::barrier::constraints::{centralized_problem, nominal_input, robot_pair_row, BarrierParams, Environment, Row};
use swarmcheck::barrier::exact_qp::solve_exact;
use swarmcheck::geom::Vec2;

fn params() -> BarrierParams {
    BarrierParams { safety_distance: 0.12, gamma: 50.0, sensing_radius: None, nominal_gain: 1.0 }
}

/// Random decentralized problems: a robot at the origin and 1-4 neighbours just outside D_s.
fn problems(n: usize) -> Vec<(Vec<Row>, Vec2)> {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    (0..n)
        .map(|_| {
            let k = rng.gen_range(1..=4);
            let rows = (0..k)
                .map(|j| {
                    let th: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
                    let d: f64 = rng.gen_range(0.121..0.3);
                    robot_pair_row(Vec2::zeros(), Vec2::new(d * th.cos(), d * th.sin()), 0.2, 0.2, j, &params())
                })
                .collect();
            let g: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
            (rows, nominal_input(Vec2::zeros(), Vec2::new(g.cos(), g.sin()), 1.0, 0.2))
        })
        .collect()
}

/// Samples per second of the sampling campaign alone on `plan.teams[team]`
/// (20,000 samples, the verify step's other settings).
fn campaign_throughput(plan: &swarmcheck::plan::Plan, team: usize) -> f64 {
    use swarmcheck::barrier::{campaign, configuration::TeamModel, deadlock::RoadmapModel};
    use swarmcheck::verify::barrier::{campaign_settings, BarrierSettings};
    let Some(model) = TeamModel::new(plan, team, None) else { return 0.0 };
    let roadmap = plan.roadmap.as_ref().map(|r| RoadmapModel::new(&model, r));
    let s = BarrierSettings {
        seed: 1,
        samples: 20_000,
        confidence: 0.99,
        budget: swarmcheck::limits::Budget::states(5_000_000),
        max_bound: 1.0,
        max_nominal_bound: 1.0,
    };
    let cs = campaign::CampaignSettings { samples: 20_000, ..campaign_settings(team, model.compiled.mode, &s) };
    let t0 = Instant::now();
    let r = campaign::run(&model, roadmap.as_ref(), &cs, &swarmcheck::limits::Budget::states(1));
    let secs = t0.elapsed().as_secs_f64();
    std::hint::black_box(r);
    s.samples as f64 / secs.max(1e-9)
}

fn main() {
    let ps = problems(2000);
    let mut k = 0;
    let (n_exact, t_exact) = common::time_per_call(Duration::from_secs(1), || {
        let (rows, u) = &ps[k % ps.len()];
        std::hint::black_box(solve_exact(rows, 0.2, *u).ok());
        k += 1;
    });
    let mut k = 0;
    let (n_cl, t_cl) = common::time_per_call(Duration::from_secs(1), || {
        let (rows, u) = &ps[k % ps.len()];
        std::hint::black_box(solve_clarabel(rows, 0.2, *u).ok());
        k += 1;
    });
    println!("== decentralized 2-variable QP");
    println!("exact:    {:>10.0} solves/s ({:.2} us/solve, {n_exact} solves)", 1.0 / t_exact, t_exact * 1e6);
    println!("clarabel: {:>10.0} solves/s ({:.2} us/solve, {n_cl} solves)", 1.0 / t_cl, t_cl * 1e6);
    println!("exact is {:.1}x faster", t_cl / t_exact);

    println!("== centralized QP (robots on a jittered grid at 1.5 D_s, nominal inputs toward the centre)");
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for n in [10usize, 100, 1000] {
        let side = (n as f64).sqrt().ceil() as usize;
        let pos: Vec<Vec2> = (0..n)
            .map(|i| Vec2::new((i % side) as f64 * 0.18 + rng.gen_range(0.0..0.01), (i / side) as f64 * 0.18 + rng.gen_range(0.0..0.01)))
            .collect();
        let centre = pos.iter().fold(Vec2::zeros(), |a, p| a + p) / n as f64;
        let u_hat: Vec<Vec2> = pos.iter().map(|p| nominal_input(*p, centre, 1.0, 0.2)).collect();
        let alphas = vec![0.2; n];
        let env = Environment { obstacles: &[], walls: &[], discs: &[] };
        let t0 = Instant::now();
        let reps = if n >= 1000 { 3 } else { 20 };
        let mut status = String::new();
        for _ in 0..reps {
            let prob = centralized_problem(&pos, &alphas, &u_hat, &env, &[], &params());
            let out = solve_centralized(&prob).expect("well-formed");
            status = format!("{:?}, {} rows", out.status, out.solver_rows);
        }
        println!("N = {n:>5}: {:>9.2} ms per build+solve ({status})", t0.elapsed().as_secs_f64() * 1e3 / reps as f64);
    }

    println!("== centralized joint infeasibility: LP Farkas certificates per second");
    println!("   (N robots in a line pressed against a wall by an obstacle: each robot's own rows are feasible, together they are not)");
    for n in [16usize, 100] {
        use swarmcheck::barrier::constraints::ObstacleState;
        use swarmcheck::barrier::joint_farkas::JointFarkas;
        let h = 1e-4;
        let step = params().safety_distance + h;
        let pos: Vec<Vec2> = (0..n).map(|k| Vec2::new((k + 1) as f64 * step, 1.0)).collect();
        let obstacles = [ObstacleState {
            position: Vec2::new((n + 1) as f64 * step, 1.0),
            max_speed: 0.15,
            speed_norm: swarmcheck::plan::SpeedNorm::L2,
        }];
        let walls = [swarmcheck::geom::Segment::new(Vec2::new(0.0, 0.0), Vec2::new(0.0, 2.0))];
        let env = Environment { obstacles: &obstacles, walls: &walls, discs: &[] };
        let u_hat = vec![Vec2::zeros(); n];
        let mut verified = 0usize;
        let (calls, t) = common::time_per_call(Duration::from_secs(2), || {
            let prob = centralized_problem(&pos, &vec![0.2; n], &u_hat, &env, &[], &params());
            let out = solve_centralized(&prob).expect("well-formed");
            if JointFarkas::from_dual(&prob, &out.dual).is_some_and(|c| c.verifies()) {
                verified += 1;
            }
        });
        println!("N = {n:>4}: {:>8.0} certificates/s ({:.2} ms per build+solve+verify, {verified} of {calls} verified)", 1.0 / t, t * 1e3);
    }

    println!("== sampled configurations per second (barrier campaign, all cores)");
    let text = std::fs::read_to_string("specs/paper-example-1.json").expect("specs");
    let plan = swarmcheck::plan::load("x", &text).expect("valid");
    println!("paper-example-1: {:.0} samples/s on {} threads", campaign_throughput(&plan, 0), rayon::current_num_threads());

    println!("== total z3 time per plan (symbolic barrier obligations)");
    let mut specs: Vec<_> = std::fs::read_dir("specs")
        .expect("specs/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    specs.sort();
    for p in specs {
        let text = std::fs::read_to_string(&p).expect("read");
        let plan = swarmcheck::plan::load("x", &text).expect("valid");
        let t0 = Instant::now();
        for team in &plan.teams {
            std::hint::black_box(swarmcheck::verify::symbolic::obligations(&plan, team, &swarmcheck::limits::Budget::states(1), 60_000));
        }
        println!("{:<40} {:>8.1} ms", p.display(), t0.elapsed().as_secs_f64() * 1e3);
        let t0 = Instant::now();
        for team in &plan.teams {
            use swarmcheck::verify::deployed;
            let d = deployed::deployment(&plan, team);
            if !d.is_ideal() {
                std::hint::black_box(deployed::step_safe(team, &d));
            }
            std::hint::black_box(deployed::tolerances(&d));
            std::hint::black_box(deployed::body_clearance(team, &d));
            std::hint::black_box(deployed::actuator_limits(&plan, team));
        }
        println!("{:<40} {:>8.1} ms as deployed (claims and tolerances)", "", t0.elapsed().as_secs_f64() * 1e3);
    }
}
