//! A seeded Monte Carlo campaign over robot configurations: sample positions
//! in the safe set, solve every robot's decentralized QP with the exact solver,
//! and check the properties section 3.3 of reference/verifiable-swarm-control.txt
//! promises, with a Clopper-Pearson upper bound on each failure probability.
//!
//! Properties, per sample (all robots of all groups, one control period `dt`):
//! 1. `Feasible`: every robot's QP has an optimal input (an infeasibility
//!    certificate or an inconclusive solve is a failure);
//! 2. `RowsHold`: the input satisfies every unpruned row and its box, recomputed;
//! 3. `StepSafe`: after one Euler step of `dt` (all robots move with their
//!    inputs; each dynamic obstacle moves at full speed, in its norm, in the
//!    direction that brings it closest to each robot's next position) every
//!    `h` (robot pairs, obstacles, discs, walls) is `>= 0`;
//! 4. `RegionInvariant`: after the step every robot is still `>= D_s` from its
//!    group's virtual walls and inside none of its forbidden regions;
//! 5. `NominalKept`: when the nominal input satisfies every row (checked only
//!    then), the QP returns it unchanged.
//!
//! Bound: [`clopper_pearson_upper`], the exact one-sided binomial upper
//! confidence limit (Clopper and Pearson, Biometrika 26, 1934): the
//! `confidence` quantile of Beta(x + 1, n - x), by bisection on the
//! regularized incomplete beta function (continued fraction, Numerical
//! Recipes section 6.4; log-gamma by Lanczos' approximation).
//!
//! Determinism: sample `k` of scenario `s` draws from `ChaCha8Rng` seeded with
//! `seed` on stream `(s << 40) | k`, and results are gathered in sample order,
//! so the report does not depend on rayon's thread count.
//!
//! Edge: positions are sampled by rejection inside the given polygons; a sample
//! that cannot be placed within the attempt limit is counted apart
//! (`placement_failures`), never as a property failure.

// `!(x <= y)` is deliberate: a NaN comparison keeps the row (never prunes on NaN).
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::constraints::{
    decentralized_rows_unpruned, max_relative_violation, nominal_input, prune, speed_box_rows, BarrierParams, Environment, ObstacleState,
    REL_TOL,
};
use super::exact_qp::{solve_exact, ExactOutcome, FarkasCertificate};
use crate::geom::{Polygon, Segment, Vec2};
use crate::plan::{Disc, SpeedNorm};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// A group of robots of one scenario.
#[derive(Clone, Debug)]
pub struct SampledGroup {
    pub robots: usize,
    /// Robots are placed uniformly in the union of these polygons (a moving
    /// group: its transition's two regions; a group AT a state: its region).
    pub area: Vec<Polygon>,
    pub goal: Vec2,
    /// Region-invariance virtual walls of this group.
    pub virtual_walls: Vec<Segment>,
    /// Regions this group must not enter.
    pub forbidden: Vec<Polygon>,
}

/// A dynamic obstacle of a scenario; placed uniformly in `area`.
#[derive(Clone, Debug)]
pub struct SampledObstacle {
    pub max_speed: f64,
    pub speed_norm: SpeedNorm,
    pub area: Polygon,
}

#[derive(Clone, Debug)]
pub struct Scenario {
    pub name: String,
    /// The first group is usually the moving one; all are treated alike.
    pub groups: Vec<SampledGroup>,
    pub obstacles: Vec<SampledObstacle>,
    pub walls: Vec<Segment>,
    pub discs: Vec<Disc>,
    /// Speed bound of every robot.
    pub alpha: f64,
}

#[derive(Clone, Copy, Debug)]
pub struct CampaignConfig {
    pub seed: u64,
    pub samples: u64,
    pub dt: f64,
    pub params: BarrierParams,
    /// E.g. 0.99.
    pub confidence: f64,
    pub keep_worst: usize,
    pub keep_failures: usize,
    /// Rejection-sampling attempts per robot or obstacle.
    pub max_attempts: usize,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Property {
    Feasible,
    RowsHold,
    StepSafe,
    RegionInvariant,
    NominalKept,
}

const PROPERTIES: [Property; 5] =
    [Property::Feasible, Property::RowsHold, Property::StepSafe, Property::RegionInvariant, Property::NominalKept];

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PropertyCount {
    pub property: Property,
    /// Samples on which the property was checked.
    pub checked: u64,
    pub failures: u64,
    /// Clopper-Pearson upper bound on the failure probability at the campaign's confidence.
    pub upper_bound: f64,
}

/// A sample on which some property failed, with enough to replay it.
#[derive(Clone, Debug, PartialEq)]
pub struct FailingSample {
    pub sample: u64,
    pub properties: Vec<Property>,
    pub robots: Vec<Vec2>,
    pub obstacles: Vec<Vec2>,
    /// Robots whose QP is infeasible, with the verified Farkas certificate.
    pub certificates: Vec<(usize, FarkasCertificate)>,
    /// Robots whose exact solve was inconclusive (numerically borderline).
    pub inconclusive: Vec<usize>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct CampaignReport {
    pub scenario: String,
    pub samples: u64,
    pub placement_failures: u64,
    pub counts: Vec<PropertyCount>,
    /// The smallest post-step margins `min h` (metres), with their sample, ascending.
    pub worst_margins: Vec<(f64, u64)>,
    pub first_failures: Vec<FailingSample>,
}

/// Result of one sample.
struct SampleResult {
    placed: bool,
    /// Per property: `None` not checked, `Some(ok)`.
    verdicts: [Option<bool>; 5],
    margin: f64,
    robots: Vec<Vec2>,
    obstacles: Vec<Vec2>,
    certificates: Vec<(usize, FarkasCertificate)>,
    inconclusive: Vec<usize>,
}

/// Whether `p` is inside the polygon (ray casting; boundary points either way).
pub fn point_in_polygon(poly: &Polygon, p: Vec2) -> bool {
    poly.strictly_inside_raw(p)
}

pub(crate) fn sample_in(polys: &[Polygon], rng: &mut ChaCha8Rng) -> Option<Vec2> {
    let areas: Vec<f64> = polys.iter().map(Polygon::area).collect();
    let total: f64 = areas.iter().sum();
    if !(total > 0.0) {
        return None;
    }
    let mut t = rng.gen_range(0.0..total);
    let mut idx = 0;
    for (k, a) in areas.iter().enumerate() {
        idx = k;
        if t < *a {
            break;
        }
        t -= a;
    }
    let poly = &polys[idx];
    let (mut lo, mut hi) = (Vec2::repeat(f64::INFINITY), Vec2::repeat(f64::NEG_INFINITY));
    for p in &poly.points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    for _ in 0..1000 {
        let p = Vec2::new(rng.gen_range(lo.x..=hi.x), rng.gen_range(lo.y..=hi.y));
        if point_in_polygon(poly, p) {
            return Some(p);
        }
    }
    None
}

/// Clearance `min h` of a robot at `p` against the static world and its virtual walls.
fn static_clearance(p: Vec2, s: &Scenario, g: &SampledGroup, ds: f64) -> f64 {
    let walls = s.walls.iter().chain(&g.virtual_walls).map(|w| w.distance_to_point(p) - ds);
    let discs = s.discs.iter().map(|d| (p - d.center).norm() - d.radius - ds);
    walls.chain(discs).fold(f64::INFINITY, f64::min)
}

fn place(s: &Scenario, cfg: &CampaignConfig, rng: &mut ChaCha8Rng) -> Option<(Vec<Vec2>, Vec<usize>, Vec<Vec2>)> {
    let ds = cfg.params.safety_distance;
    let mut obstacles = Vec::new();
    for o in &s.obstacles {
        obstacles.push(sample_in(std::slice::from_ref(&o.area), rng)?);
    }
    let (mut robots, mut group_of) = (Vec::new(), Vec::new());
    for (gi, g) in s.groups.iter().enumerate() {
        for _ in 0..g.robots {
            let mut placed = None;
            for _ in 0..cfg.max_attempts {
                let Some(p) = sample_in(&g.area, rng) else {
                    break;
                };
                let ok = static_clearance(p, s, g, ds) >= 0.0 && robots.iter().chain(&obstacles).all(|q: &Vec2| (p - q).norm() >= ds);
                if ok {
                    placed = Some(p);
                    break;
                }
            }
            robots.push(placed?);
            group_of.push(gi);
        }
    }
    Some((robots, group_of, obstacles))
}

/// Distance after one step from robot position `p_next` to an obstacle at
/// `o` that moves for `dt` at full speed in its norm towards `p_next`.
pub(crate) fn worst_obstacle_distance(p_next: Vec2, o: Vec2, beta: f64, norm: SpeedNorm, dt: f64) -> f64 {
    let w = p_next - o;
    match norm {
        SpeedNorm::L2 => (w.norm() - beta * dt).max(0.0),
        SpeedNorm::Linf => {
            let step = beta * dt;
            Vec2::new(w.x - w.x.clamp(-step, step), w.y - w.y.clamp(-step, step)).norm()
        }
    }
}

fn run_sample(s: &Scenario, cfg: &CampaignConfig, rng: &mut ChaCha8Rng) -> SampleResult {
    let Some((robots, group_of, obstacles)) = place(s, cfg, rng) else {
        return SampleResult {
            placed: false,
            verdicts: [None; 5],
            margin: f64::INFINITY,
            robots: Vec::new(),
            obstacles: Vec::new(),
            certificates: Vec::new(),
            inconclusive: Vec::new(),
        };
    };
    let p = &cfg.params;
    let ds = p.safety_distance;
    let states: Vec<ObstacleState> = s
        .obstacles
        .iter()
        .zip(&obstacles)
        .map(|(o, &position)| ObstacleState { position, max_speed: o.max_speed, speed_norm: o.speed_norm })
        .collect();
    let env = Environment { obstacles: &states, walls: &s.walls, discs: &s.discs };
    let alphas = vec![s.alpha; robots.len()];
    let (mut feasible, mut rows_hold) = (true, true);
    let mut nominal: Option<bool> = None;
    let mut inputs = Vec::with_capacity(robots.len());
    let (mut certificates, mut inconclusive) = (Vec::new(), Vec::new());
    for (i, &pi) in robots.iter().enumerate() {
        let g = &s.groups[group_of[i]];
        let mut all = decentralized_rows_unpruned(i, &robots, &alphas, &env, &g.virtual_walls, p);
        let rows = prune(all.clone(), s.alpha);
        all.extend_from_slice(&speed_box_rows(s.alpha));
        let u_hat = nominal_input(pi, g.goal, p.nominal_gain, s.alpha);
        match solve_exact(&rows, s.alpha, u_hat) {
            Ok(ExactOutcome::Optimal { u, .. }) => {
                rows_hold &= max_relative_violation(&all, u) <= REL_TOL;
                if max_relative_violation(&all, u_hat) == 0.0 {
                    nominal = Some(nominal.unwrap_or(true) && u == u_hat);
                }
                inputs.push(u);
            }
            Ok(ExactOutcome::Infeasible { certificate }) => {
                feasible = false;
                certificates.push((i, certificate));
                inputs.push(Vec2::zeros());
            }
            Ok(ExactOutcome::Inconclusive { .. }) | Err(_) => {
                feasible = false;
                inconclusive.push(i);
                inputs.push(Vec2::zeros());
            }
        }
    }
    let next: Vec<Vec2> = robots.iter().zip(&inputs).map(|(p, u)| p + u * cfg.dt).collect();
    let mut margin = f64::INFINITY;
    let mut invariant = true;
    for (i, &q) in next.iter().enumerate() {
        for &r in &next[i + 1..] {
            margin = margin.min((q - r).norm() - ds);
        }
        for (o, st) in obstacles.iter().zip(&states) {
            margin = margin.min(worst_obstacle_distance(q, *o, st.max_speed, st.speed_norm, cfg.dt) - ds);
        }
        let g = &s.groups[group_of[i]];
        let world =
            s.walls.iter().map(|w| w.distance_to_point(q) - ds).chain(s.discs.iter().map(|d| (q - d.center).norm() - d.radius - ds));
        margin = world.fold(margin, f64::min);
        let virt = g.virtual_walls.iter().map(|w| w.distance_to_point(q) - ds);
        invariant &= virt.fold(f64::INFINITY, f64::min) >= 0.0;
        invariant &= !g.forbidden.iter().any(|f| point_in_polygon(f, q));
    }
    let checked = feasible.then_some(());
    SampleResult {
        placed: true,
        verdicts: [
            Some(feasible),
            checked.map(|_| rows_hold),
            checked.map(|_| margin >= 0.0),
            checked.map(|_| invariant),
            checked.and(nominal),
        ],
        margin,
        robots,
        obstacles,
        certificates,
        inconclusive,
    }
}

/// Runs every scenario for `cfg.samples` samples; see the module comment.
pub fn run_campaign(scenarios: &[Scenario], cfg: &CampaignConfig) -> Vec<CampaignReport> {
    scenarios
        .iter()
        .enumerate()
        .map(|(si, s)| {
            let results: Vec<SampleResult> = (0..cfg.samples)
                .into_par_iter()
                .map(|k| {
                    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
                    rng.set_stream(((si as u64) << 40) | k);
                    run_sample(s, cfg, &mut rng)
                })
                .collect();
            let mut counts: Vec<PropertyCount> =
                PROPERTIES.iter().map(|&property| PropertyCount { property, checked: 0, failures: 0, upper_bound: 1.0 }).collect();
            let mut worst: Vec<(f64, u64)> = Vec::new();
            let mut first_failures = Vec::new();
            let mut placement_failures = 0;
            for (k, r) in results.into_iter().enumerate() {
                if !r.placed {
                    placement_failures += 1;
                    continue;
                }
                let mut failed = Vec::new();
                for (c, v) in counts.iter_mut().zip(r.verdicts) {
                    if let Some(ok) = v {
                        c.checked += 1;
                        if !ok {
                            c.failures += 1;
                            failed.push(c.property);
                        }
                    }
                }
                if r.margin.is_finite() {
                    worst.push((r.margin, k as u64));
                    worst.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                    worst.truncate(cfg.keep_worst);
                }
                if !failed.is_empty() && first_failures.len() < cfg.keep_failures {
                    first_failures.push(FailingSample {
                        sample: k as u64,
                        properties: failed,
                        robots: r.robots,
                        obstacles: r.obstacles,
                        certificates: r.certificates,
                        inconclusive: r.inconclusive,
                    });
                }
            }
            for c in &mut counts {
                c.upper_bound = clopper_pearson_upper(c.failures, c.checked, cfg.confidence);
            }
            CampaignReport {
                scenario: s.name.clone(),
                samples: cfg.samples,
                placement_failures,
                counts,
                worst_margins: worst,
                first_failures,
            }
        })
        .collect()
}

/// ln Gamma(x) for x > 0 (Lanczos, g = 7, 9 terms; relative error ~1e-15).
fn ln_gamma(x: f64) -> f64 {
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection.
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + 7.5;
    for (k, c) in C.iter().enumerate().skip(1) {
        a += c / (x + k as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Continued fraction for the incomplete beta function (modified Lentz).
fn beta_cf(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..10_000 {
        let m = m as f64;
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        d = if d.abs() < TINY { TINY } else { d };
        c = 1.0 + aa / c;
        c = if c.abs() < TINY { TINY } else { c };
        d = 1.0 / d;
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        d = if d.abs() < TINY { TINY } else { d };
        c = 1.0 + aa / c;
        c = if c.abs() < TINY { TINY } else { c };
        d = 1.0 / d;
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// The regularized incomplete beta function `I_x(a, b)`, `a, b > 0`.
pub fn regularized_incomplete_beta(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    let front = ln_front.exp();
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_cf(a, b, x) / a
    } else {
        1.0 - front * beta_cf(b, a, 1.0 - x) / b
    }
}

/// The exact one-sided upper confidence bound on a failure probability after
/// `failures` in `n` trials: the `confidence` quantile of Beta(failures + 1, n - failures).
/// 1 when nothing was checked or every trial failed.
pub fn clopper_pearson_upper(failures: u64, n: u64, confidence: f64) -> f64 {
    if n == 0 || failures >= n {
        return 1.0;
    }
    let (a, b) = ((failures + 1) as f64, (n - failures) as f64);
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if regularized_incomplete_beta(mid, a, b) < confidence {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clopper_pearson_with_no_failures_is_closed_form() {
        for &n in &[1u64, 10, 100, 1000, 100_000] {
            for &conf in &[0.9, 0.95, 0.99] {
                let exact = 1.0 - (1.0f64 - conf).powf(1.0 / n as f64);
                let got = clopper_pearson_upper(0, n, conf);
                assert!((got - exact).abs() <= 1e-9 * exact.max(1e-12), "n {n} conf {conf}: {got} vs {exact}");
            }
        }
        assert_eq!(clopper_pearson_upper(5, 5, 0.95), 1.0);
        assert_eq!(clopper_pearson_upper(0, 0, 0.95), 1.0);
    }

    #[test]
    fn clopper_pearson_matches_binomial_tail() {
        // The bound p satisfies P(X <= x | n, p) = 1 - conf.
        for &(x, n) in &[(1u64, 10u64), (3, 50), (10, 1000)] {
            let p = clopper_pearson_upper(x, n, 0.95);
            let mut cdf = 0.0;
            let mut term = (1.0 - p).powi(n as i32);
            for k in 0..=x {
                cdf += term;
                term *= (n - k) as f64 / (k + 1) as f64 * p / (1.0 - p);
            }
            assert!((cdf - 0.05).abs() < 1e-9, "x {x} n {n}: p {p}, tail {cdf}");
        }
        // Known value: 1 failure of 10 at 95%: 0.3941633...
        assert!((clopper_pearson_upper(1, 10, 0.95) - 0.394_163_3).abs() < 1e-6);
    }

    fn square(x0: f64, y0: f64, x1: f64, y1: f64) -> Polygon {
        Polygon::new(vec![Vec2::new(x0, y0), Vec2::new(x1, y0), Vec2::new(x1, y1), Vec2::new(x0, y1)])
    }

    fn scenario() -> Scenario {
        let boundary = square(0.0, 0.0, 3.0, 1.0);
        let c = square(2.0, 0.0, 3.0, 1.0);
        Scenario {
            name: "corridor".into(),
            groups: vec![
                SampledGroup {
                    robots: 6,
                    area: vec![square(0.0, 0.0, 1.0, 1.0), square(1.0, 0.0, 2.0, 1.0)],
                    goal: Vec2::new(1.5, 0.5),
                    virtual_walls: c.edges().collect(),
                    forbidden: vec![c.clone()],
                },
                SampledGroup {
                    robots: 3,
                    area: vec![c.clone()],
                    goal: Vec2::new(2.5, 0.5),
                    virtual_walls: square(0.0, 0.0, 2.0, 1.0).edges().collect(),
                    forbidden: vec![square(0.0, 0.0, 2.0, 1.0)],
                },
            ],
            obstacles: vec![SampledObstacle { max_speed: 0.1, speed_norm: SpeedNorm::L2, area: boundary.clone() }],
            walls: boundary.edges().collect(),
            discs: vec![Disc { center: Vec2::new(0.5, 0.5), radius: 0.05 }],
            alpha: 0.2,
        }
    }

    fn config(samples: u64) -> CampaignConfig {
        CampaignConfig {
            seed: 42,
            samples,
            dt: 0.02,
            params: BarrierParams { safety_distance: 0.15, gamma: 100.0, sensing_radius: None, nominal_gain: 1.0 },
            confidence: 0.99,
            keep_worst: 5,
            keep_failures: 3,
            max_attempts: 2000,
        }
    }

    #[test]
    fn campaign_on_a_corridor_is_deterministic_and_bounded() {
        let s = [scenario()];
        let cfg = config(200);
        let a = run_campaign(&s, &cfg);
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let b = pool.install(|| run_campaign(&s, &cfg));
        assert_eq!(a, b);
        let r = &a[0];
        assert!(r.placement_failures < 20, "{}", r.placement_failures);
        let get = |p| r.counts.iter().find(|c| c.property == p).unwrap();
        // Row re-check, region invariance and the nominal property always hold
        // for feasible samples; record what happened to the rest.
        assert!(get(Property::Feasible).checked > 150);
        assert_eq!(get(Property::RowsHold).failures, 0);
        assert_eq!(get(Property::RegionInvariant).failures, 0);
        assert_eq!(get(Property::NominalKept).failures, 0);
        assert_eq!(get(Property::StepSafe).failures, 0, "{:?}", r.first_failures);
        assert!(get(Property::NominalKept).checked > 0);
        assert!(r.worst_margins.windows(2).all(|w| w[0].0 <= w[1].0));
        assert_eq!(r.worst_margins.len(), 5);
        println!("{r:#?}");
    }

    #[test]
    fn two_closing_obstacles_make_infeasible_samples_that_are_reported() {
        // Robots and fast obstacles packed in a small box: some samples trap a robot.
        let mut s = scenario();
        s.groups.truncate(1);
        s.groups[0].robots = 1;
        s.groups[0].area = vec![square(0.0, 0.0, 0.4, 0.4)];
        s.groups[0].virtual_walls.clear();
        s.discs.clear();
        s.walls.clear();
        s.obstacles =
            (0..3).map(|_| SampledObstacle { max_speed: 0.2, speed_norm: SpeedNorm::L2, area: square(-0.2, -0.2, 0.6, 0.6) }).collect();
        let r = &run_campaign(&[s], &config(300))[0];
        let feasible = r.counts[0];
        assert!(feasible.failures > 0, "{r:?}");
        assert!(feasible.upper_bound > feasible.failures as f64 / feasible.checked as f64);
        assert!(!r.first_failures.is_empty());
        assert!(r.first_failures[0].properties.contains(&Property::Feasible));
        for f in &r.first_failures {
            assert!(f.inconclusive.is_empty());
            assert!(!f.certificates.is_empty());
            assert!(f.certificates.iter().all(|(_, c)| c.verifies()));
        }
    }

    #[test]
    fn point_in_polygon_basics() {
        let q = square(0.0, 0.0, 1.0, 1.0);
        assert!(point_in_polygon(&q, Vec2::new(0.5, 0.5)));
        assert!(!point_in_polygon(&q, Vec2::new(1.5, 0.5)));
    }
}
