//! Differential tests: the exact 2-variable solver against clarabel on random
//! QPs, the centralized QP against hand-solved cases and the unpruned rows,
//! and a speed measurement (ignored by default).

// `!(x <= y)` is deliberate: a NaN comparison keeps the row (never prunes on NaN).
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::*;
use crate::geom::{Segment, Vec2};
use crate::plan::{Disc, SpeedNorm};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn row(a: Vec2, b: f64) -> Row {
    Row { a, b, kind: RowKind::Wall { segment: 0 } }
}

fn params() -> BarrierParams {
    BarrierParams { safety_distance: 0.15, gamma: 100.0, sensing_radius: None, nominal_gain: 1.0 }
}

fn arb_row() -> impl Strategy<Value = Row> {
    prop_oneof![
        4 => (-1.0..1.0f64, -1.0..1.0f64, -0.6..0.6f64).prop_map(|(x, y, b)| row(Vec2::new(x, y), b)),
        // axis-aligned rows, parallel to box sides
        1 => (prop::bool::ANY, -1.0..1.0f64, -0.6..0.6f64)
            .prop_map(|(vx, s, b)| row(if vx { Vec2::new(s, 0.0) } else { Vec2::new(0.0, s) }, b)),
    ]
}

/// Rows plus, sometimes, an exact negation of the first row shifted by `gap`
/// (an antiparallel pair, infeasible when `gap < 0`).
fn arb_problem() -> impl Strategy<Value = (Vec<Row>, f64, Vec2)> {
    (prop::collection::vec(arb_row(), 0..7), prop::option::of(-0.3..0.3f64), 0.05..1.0f64, (-2.0..2.0f64, -2.0..2.0f64)).prop_map(
        |(mut rows, gap, alpha, (x, y))| {
            if let (Some(g), Some(&r)) = (gap, rows.first()) {
                rows.push(row(-r.a, -r.b + g));
            }
            (rows, alpha, Vec2::new(x, y))
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    #[test]
    fn exact_agrees_with_clarabel((rows, alpha, u_hat) in arb_problem()) {
        let exact = solve_exact(&rows, alpha, u_hat).unwrap();
        let cl = solve_clarabel(&rows, alpha, u_hat).unwrap();
        let all = with_speed_box(&rows, alpha);
        match &exact {
            ExactOutcome::Optimal { u, .. } => {
                prop_assert!(max_relative_violation(&all, *u) <= REL_TOL);
                if cl.accepted() {
                    prop_assert!((u - cl.u).norm() <= 1e-5, "exact {} clarabel {}", u, cl.u);
                }
                if max_relative_violation(&all, cl.u) == 0.0 {
                    // Exact is at least as good as any truly feasible point.
                    prop_assert!((u - u_hat).norm() <= (cl.u - u_hat).norm() + 1e-12);
                }
                prop_assert!(!cl.status.claims_infeasible(), "clarabel infeasible, exact found {}", u);
            }
            ExactOutcome::Infeasible { certificate } => {
                prop_assert!(certificate.verifies());
                prop_assert!(certificate.terms.len() <= 3);
                for t in &certificate.terms {
                    prop_assert_eq!(all[t.index], t.row);
                }
                prop_assert!(!cl.accepted() || certificate.margin() < 1e-6,
                    "clarabel {:?} accepted {} but margin {}", cl.status, cl.u, certificate.margin());
            }
            ExactOutcome::Inconclusive { reason } => {
                // Only borderline systems; clarabel must not find a clearly feasible point.
                prop_assert!(!(cl.accepted() && cl.max_relative_violation == 0.0), "{:?}", reason);
            }
        }
    }

    #[test]
    fn near_pairs_grid_matches_brute_force(seed in 0u64..1000, n in 60usize..200) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let positions: Vec<Vec2> = (0..n)
            .map(|_| Vec2::new(rng.gen_range(-3.0..3.0), rng.gen_range(-3.0..3.0)))
            .collect();
        let alphas = vec![0.2; n];
        let p = params();
        let problem = centralized_problem(&positions, &alphas, &vec![Vec2::zeros(); n],
            &Environment { obstacles: &[], walls: &[], discs: &[] }, &[], &p);
        let mut brute = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                let r = centralized_pair_row(positions[i], positions[j], i, j, &p);
                if !(r.box_max(&alphas) <= r.b) {
                    brute.push(r);
                }
            }
        }
        prop_assert_eq!(problem.rows, brute);
    }
}

#[test]
fn centralized_head_on_pair_meets_in_the_middle() {
    let p = params();
    let positions = [Vec2::new(0.0, 0.0), Vec2::new(0.15, 0.0)];
    let u_hat = [Vec2::new(0.2, 0.0), Vec2::new(-0.2, 0.0)];
    let problem = centralized_problem(&positions, &[0.2, 0.2], &u_hat, &Environment { obstacles: &[], walls: &[], discs: &[] }, &[], &p);
    assert_eq!(problem.rows.len(), 1);
    assert_eq!(problem.rows[0].kind, JointKind::Pair { i: 0, j: 1 });
    let out = solve_centralized(&problem).unwrap();
    assert!(out.accepted(), "{out:?}");
    assert!(out.u[0].norm() < 1e-6 && out.u[1].norm() < 1e-6, "{:?}", out.u);
    // Side-by-side motion is untouched.
    let u_hat = [Vec2::new(0.0, 0.2), Vec2::new(0.0, 0.2)];
    let problem = centralized_problem(&positions, &[0.2, 0.2], &u_hat, &Environment { obstacles: &[], walls: &[], discs: &[] }, &[], &p);
    let out = solve_centralized(&problem).unwrap();
    assert!(out.accepted());
    assert!((out.u[0] - u_hat[0]).norm() < 1e-6 && (out.u[1] - u_hat[1]).norm() < 1e-6, "{:?} {:?}", out.u, out.status);
}

#[test]
fn centralized_single_robot_equals_the_exact_solver() {
    let p = params();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let walls = [Segment::new(Vec2::new(1.0, -1.0), Vec2::new(1.0, 1.0)), Segment::new(Vec2::new(-1.0, 0.4), Vec2::new(1.0, 0.4))];
    let discs = [Disc { center: Vec2::new(0.3, 0.0), radius: 0.05 }];
    let obstacles = [ObstacleState { position: Vec2::new(0.5, -0.2), max_speed: 0.1, speed_norm: SpeedNorm::Linf }];
    let env = Environment { obstacles: &obstacles, walls: &walls, discs: &discs };
    let mut compared = 0;
    for _ in 0..200 {
        let pos = Vec2::new(rng.gen_range(-0.5..0.8), rng.gen_range(-0.5..0.2));
        let u_hat = nominal_input(pos, Vec2::new(2.0, 0.0), 1.0, 0.2);
        let rows = decentralized_rows(0, &[pos], &[0.2], &env, &[], &p);
        let exact = solve_exact(&rows, 0.2, u_hat).unwrap();
        let problem = centralized_problem(&[pos], &[0.2], &[u_hat], &env, &[], &p);
        assert_eq!(problem.rows.len(), rows.len());
        let cen = solve_centralized(&problem).unwrap();
        if let ExactOutcome::Optimal { u, .. } = exact {
            if cen.accepted() {
                assert!((u - cen.u[0]).norm() < 1e-5, "{u} vs {} {:?} {:?}", cen.u[0], cen.status, rows);
                compared += 1;
            }
        }
    }
    assert!(compared > 100);
}

fn jittered_grid(n: usize, spacing: f64, seed: u64) -> Vec<Vec2> {
    let side = (n as f64).sqrt().ceil() as usize;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|k| {
            let (gx, gy) = ((k % side) as f64, (k / side) as f64);
            let j = (spacing - 0.15) / 2.0 * 0.99;
            Vec2::new(gx * spacing + rng.gen_range(-j..j), gy * spacing + rng.gen_range(-j..j))
        })
        .collect()
}

#[test]
fn centralized_thousand_robots_is_sparse_and_every_unpruned_pair_holds() {
    let p = params();
    let n = 1000;
    let positions = jittered_grid(n, 0.22, 3);
    let alphas = vec![0.2; n];
    let centre = Vec2::new(3.5, 3.5);
    let u_hat: Vec<Vec2> = positions.iter().map(|&q| nominal_input(q, centre, 1.0, 0.2)).collect();
    let problem = centralized_problem(&positions, &alphas, &u_hat, &Environment { obstacles: &[], walls: &[], discs: &[] }, &[], &p);
    assert!(problem.rows.len() < 10 * n, "{} rows", problem.rows.len());
    assert!(!problem.rows.is_empty());
    let out = solve_centralized(&problem).unwrap();
    assert!(out.accepted(), "{:?} {}", out.status, out.max_relative_violation);
    // Every pair, pruned or not, holds at the solution.
    let mut worst: f64 = 0.0;
    for i in 0..n {
        for j in i + 1..n {
            let r = centralized_pair_row(positions[i], positions[j], i, j, &p);
            worst = worst.max((r.value(&out.u) - r.b) / (1.0 + r.b.abs()));
        }
    }
    assert!(worst <= CLARABEL_ACCEPT_TOL, "worst pair violation {worst}");
}

#[test]
#[ignore]
fn measure_exact_vs_clarabel_speed() {
    let p = params();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut problems = Vec::new();
    for _ in 0..5000 {
        let n = 8;
        let positions: Vec<Vec2> = (0..n).map(|_| Vec2::new(rng.gen_range(0.0..0.8), rng.gen_range(0.0..0.8))).collect();
        let alphas = vec![0.2; n];
        let env = Environment { obstacles: &[], walls: &[], discs: &[] };
        let rows = decentralized_rows(0, &positions, &alphas, &env, &[], &p);
        let u_hat = nominal_input(positions[0], Vec2::new(1.0, 1.0), 1.0, 0.2);
        problems.push((rows, u_hat));
    }
    let mean_rows = problems.iter().map(|(r, _)| r.len()).sum::<usize>() as f64 / problems.len() as f64;
    let t = std::time::Instant::now();
    let mut kept = 0;
    for (rows, u_hat) in &problems {
        if let Ok(ExactOutcome::Optimal { nominal_kept: true, .. }) = solve_exact(rows, 0.2, *u_hat) {
            kept += 1;
        }
    }
    let te = t.elapsed().as_secs_f64() / problems.len() as f64;
    let t = std::time::Instant::now();
    for (rows, u_hat) in &problems {
        let _ = solve_clarabel(rows, 0.2, *u_hat);
    }
    let tc = t.elapsed().as_secs_f64() / problems.len() as f64;
    // Only the constrained ones.
    let hard: Vec<_> =
        problems.iter().filter(|(r, u)| !matches!(solve_exact(r, 0.2, *u), Ok(ExactOutcome::Optimal { nominal_kept: true, .. }))).collect();
    let t = std::time::Instant::now();
    for (rows, u_hat) in &hard {
        let _ = solve_exact(rows, 0.2, *u_hat);
    }
    let th = t.elapsed().as_secs_f64() / hard.len().max(1) as f64;
    println!("mean rows after pruning {mean_rows:.2}, nominal kept {kept}/{}", problems.len());
    println!("exact   {:.2} us/solve (all), {:.2} us/solve on {} constrained", te * 1e6, th * 1e6, hard.len());
    println!("clarabel {:.2} us/solve", tc * 1e6);
    let n = 1000;
    let positions = jittered_grid(n, 0.22, 3);
    let alphas = vec![0.2; n];
    let u_hat: Vec<Vec2> = positions.iter().map(|&q| nominal_input(q, Vec2::new(3.5, 3.5), 1.0, 0.2)).collect();
    let t = std::time::Instant::now();
    let problem = centralized_problem(&positions, &alphas, &u_hat, &Environment { obstacles: &[], walls: &[], discs: &[] }, &[], &p);
    let tb = t.elapsed().as_secs_f64();
    let t = std::time::Instant::now();
    let out = solve_centralized(&problem).unwrap();
    println!(
        "centralized N=1000: build {:.1} ms, {} pair/own rows, solve {:.1} ms, {:?}, {} iterations",
        tb * 1e3,
        problem.rows.len(),
        t.elapsed().as_secs_f64() * 1e3,
        out.status,
        out.iterations
    );
}

#[test]
fn random_problems_cover_every_outcome_and_agree() {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let (mut compared, mut infeasible, mut clarabel_infeasible) = (0, 0, 0);
    for _ in 0..2000 {
        let m = rng.gen_range(1..7);
        let mut rows: Vec<Row> =
            (0..m).map(|_| row(Vec2::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)), rng.gen_range(-0.6..0.6))).collect();
        if rng.gen_bool(0.3) {
            let r = rows[0];
            rows.push(row(-r.a, -r.b + rng.gen_range(-0.3..0.3)));
        }
        let alpha = rng.gen_range(0.05..1.0);
        let u_hat = Vec2::new(rng.gen_range(-2.0..2.0), rng.gen_range(-2.0..2.0));
        let exact = solve_exact(&rows, alpha, u_hat).unwrap();
        let cl = solve_clarabel(&rows, alpha, u_hat).unwrap();
        if cl.status.claims_infeasible() {
            clarabel_infeasible += 1;
            assert!(matches!(exact, ExactOutcome::Infeasible { .. }), "{exact:?}");
        }
        match exact {
            ExactOutcome::Optimal { u, .. } if cl.accepted() => {
                assert!((u - cl.u).norm() <= 1e-5);
                compared += 1;
            }
            ExactOutcome::Infeasible { certificate } => {
                assert!(certificate.verifies());
                assert!(!cl.accepted());
                infeasible += 1;
            }
            _ => {}
        }
    }
    assert!(compared > 300 && infeasible > 100 && clarabel_infeasible > 100, "{compared} {infeasible} {clarabel_infeasible}");
}
