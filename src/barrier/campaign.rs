//! The statistical campaign over one team's reachable configurations
//! (issue items 4 and 6): seeded sampling of [`Config`]s, evaluation of each
//! by [`evaluate`], and tallies per property with the Clopper-Pearson bound
//! of `clopper_pearson::clopper_pearson_upper`.
//!
//! Sampling distribution: sample `k` picks a move (one transition of one
//! group) uniformly, then an occupancy of the team uniformly among those the
//! temporal check found reachable with that group on that move (or, without
//! them, each other group AT a uniformly chosen region of its states), then
//! the dynamic obstacles uniformly in the workspace boundary, then every robot
//! uniformly (rejection) in its group's frame, keeping `D_s` from walls,
//! discs, virtual walls, obstacles and the robots placed before it. A sample
//! that cannot be placed is counted apart, never as a property failure.
//!
//! Determinism: sample `k` uses `ChaCha8Rng` seeded from `(seed, team)` on
//! stream `k`, so any sample can be regenerated alone ([`generate`]), and
//! tallies are formed in sample order after a rayon `collect`: the result does
//! not depend on the thread count.

use super::configuration::{evaluate, Config, PropertyStatus, TeamModel, NUM_PROPERTIES, PROPERTIES};
use super::controller::Solver;
use super::deadlock::RoadmapModel;
use super::sampling::sample_in;
use crate::limits::{Budget, Limit};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

#[derive(Clone, Copy, Debug)]
pub struct CampaignSettings {
    pub seed: u64,
    pub team_index: usize,
    pub samples: u64,
    pub keep_worst: usize,
    pub keep_failures: usize,
    /// Rejection attempts per robot.
    pub max_attempts: usize,
}

/// The RNG of sample `k` (also used, on other streams, by the worst-case search).
pub fn rng_for(seed: u64, team_index: usize, stream: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ (team_index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    rng.set_stream(stream);
    rng
}

/// Places one configuration with `rng`; `None` if some robot or obstacle could not be placed.
pub fn place(model: &TeamModel, rng: &mut ChaCha8Rng, max_attempts: usize) -> Option<Config> {
    if model.moves.is_empty() {
        return None;
    }
    let move_index = rng.gen_range(0..model.moves.len());
    let mv = &model.moves[move_index];
    let occupancy: Vec<(usize, usize)> = match &mv.occupancies {
        Some(occ) => occ[rng.gen_range(0..occ.len())].clone(),
        None => (0..model.group_names.len())
            .map(|g| {
                if g == mv.group {
                    model.move_pair(move_index)
                } else {
                    let rs = &model.group_regions[g];
                    let r = rs[rng.gen_range(0..rs.len())];
                    (r, r)
                }
            })
            .collect(),
    };
    let ds = model.compiled.params.safety_distance;
    let mut obstacles = Vec::with_capacity(model.compiled.obstacles.len());
    for o in &model.compiled.obstacles {
        obstacles.push(sample_in(&o.area, rng)?);
    }
    let mut robots: Vec<crate::geom::Vec2> = Vec::with_capacity(model.robots());
    for i in 0..model.robots() {
        let frame = model.compiled.frame(occupancy[model.group_of[i]]);
        let mut placed = None;
        for _ in 0..max_attempts {
            let p = sample_in(&frame.area, rng)?;
            if model.compiled.admissible(p, &frame) && robots.iter().chain(&obstacles).all(|q| (p - q).norm() >= ds) {
                placed = Some(p);
                break;
            }
        }
        robots.push(placed?);
    }
    Some(Config { move_index, occupancy, robots, obstacles })
}

/// Regenerates sample `k` exactly as the campaign drew it.
pub fn generate(model: &TeamModel, s: &CampaignSettings, k: u64) -> Option<Config> {
    place(model, &mut rng_for(s.seed, s.team_index, k), s.max_attempts)
}

/// What the campaign keeps of one sample.
#[derive(Clone, Copy, Debug)]
struct SampleSummary {
    placed: bool,
    status: [PropertyStatus; NUM_PROPERTIES],
    margins: [f64; NUM_PROPERTIES],
    stopped: bool,
    /// Stopped, the straight way to the goal crosses a wall, and the roadmap does not help.
    deadlock_fault: bool,
    /// For the first robot of the moving group: whether the roadmap covers its start.
    start_covered: Option<bool>,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct PropertyTally {
    /// Samples on which the property was checked (feasible samples for all but `feasible`).
    pub checked: u64,
    pub failures: u64,
    pub undecided: u64,
    /// The smallest margins and their sample numbers, ascending.
    pub worst: Vec<(f64, u64)>,
    /// The first failing sample numbers.
    pub first_failures: Vec<u64>,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tally {
    pub checked: u64,
    pub failures: u64,
    pub first_failures: Vec<u64>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct CampaignResult {
    pub samples: u64,
    pub placement_failures: u64,
    pub properties: Vec<PropertyTally>,
    /// Samples with some stopped robot (the deadlock precondition).
    pub stopped: Tally,
    /// Samples with a stopped robot whose goal is behind a wall and not reachable by the roadmap.
    pub deadlock_faults: Tally,
    /// Sampled starts checked against the roadmap (present when the plan has one).
    pub coverage: Option<Tally>,
    /// The limit that ended the campaign before `samples` reached the number asked for.
    pub cut: Option<Limit>,
}

fn summarize(model: &TeamModel, roadmap: Option<&RoadmapModel>, c: &Config) -> SampleSummary {
    let e = evaluate(model, c, Solver::Primary);
    let mut status = [PropertyStatus::NotChecked; NUM_PROPERTIES];
    let mut margins = [f64::INFINITY; NUM_PROPERTIES];
    for (k, ch) in e.checks.iter().enumerate() {
        status[k] = ch.status;
        margins[k] = ch.margin;
    }
    let fault = e
        .stopped
        .iter()
        .any(|i| e.wall_blocked.contains(i) && !roadmap.is_some_and(|r| r.covers(model, c.robots[*i], c.occupancy[model.group_of[*i]])));
    let start_covered = roadmap.and_then(|r| {
        let g = model.moves[c.move_index].group;
        let i = model.group_of.iter().position(|&x| x == g)?;
        Some(r.covers(model, c.robots[i], c.occupancy[g]))
    });
    SampleSummary { placed: true, status, margins, stopped: !e.stopped.is_empty(), deadlock_fault: fault, start_covered }
}

fn push_worst(worst: &mut Vec<(f64, u64)>, m: f64, k: u64, keep: usize) {
    if !m.is_finite() {
        return;
    }
    worst.push((m, k));
    keep_worst(worst, keep);
}

/// The `keep` smallest margins, ascending, ties by sample number.
fn keep_worst(worst: &mut Vec<(f64, u64)>, keep: usize) {
    worst.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    worst.truncate(keep);
}

/// `into` and `more` together: the `keep` first failing sample numbers.
fn merge_first_failures(into: &mut Vec<u64>, more: &[u64], keep: usize) {
    into.extend(more);
    into.sort_unstable();
    into.truncate(keep);
}

fn tally(t: &mut Tally, failed: bool, k: u64, keep: usize) {
    t.checked += 1;
    if failed {
        t.failures += 1;
        if t.first_failures.len() < keep {
            t.first_failures.push(k);
        }
    }
}

/// Samples drawn between two looks at the run's deadline.
const CHUNK: u64 = 4096;

/// Runs the campaign; see the module comment. The samples are drawn in
/// chunks of [`CHUNK`], and the deadline of `budget` is looked at between
/// chunks: when it has passed, the campaign ends with the samples drawn so
/// far (a prefix `0..n` of the sample numbers, so the counts stay those of
/// a run asked for `n` samples) and says so in `cut`.
pub fn run(model: &TeamModel, roadmap: Option<&RoadmapModel>, s: &CampaignSettings, budget: &Budget) -> CampaignResult {
    run_range(model, roadmap, s, 0..s.samples, budget)
}

/// As [`run`], over the sample numbers `range` only (a shard of the
/// campaign: sample `k` is drawn from its own stream whichever range it is
/// in, so the shards of `0..samples` together draw exactly what one run does).
pub fn run_range(
    model: &TeamModel,
    roadmap: Option<&RoadmapModel>,
    s: &CampaignSettings,
    range: std::ops::Range<u64>,
    budget: &Budget,
) -> CampaignResult {
    let mut summaries: Vec<SampleSummary> = Vec::new();
    let mut cut = None;
    let mut start = range.start;
    while start < range.end {
        if let Err(limit) = budget.check_time() {
            cut = Some(limit);
            break;
        }
        let end = (start + CHUNK).min(range.end);
        summaries.par_extend((start..end).into_par_iter().map(|k| match generate(model, s, k) {
            Some(c) => summarize(model, roadmap, &c),
            None => SampleSummary {
                placed: false,
                status: [PropertyStatus::NotChecked; NUM_PROPERTIES],
                margins: [f64::INFINITY; NUM_PROPERTIES],
                stopped: false,
                deadlock_fault: false,
                start_covered: None,
            },
        }));
        start = end;
    }
    let mut properties = vec![PropertyTally::default(); PROPERTIES.len()];
    let mut stopped = Tally::default();
    let mut deadlock_faults = Tally::default();
    let mut coverage = roadmap.map(|_| Tally::default());
    let mut placement_failures = 0;
    for (k, r) in summaries.iter().enumerate() {
        let k = range.start + k as u64;
        if !r.placed {
            placement_failures += 1;
            continue;
        }
        for (p, t) in properties.iter_mut().enumerate() {
            match r.status[p] {
                PropertyStatus::NotChecked => continue,
                PropertyStatus::Holds => {}
                PropertyStatus::Fails => {
                    t.failures += 1;
                    if t.first_failures.len() < s.keep_failures {
                        t.first_failures.push(k);
                    }
                }
                PropertyStatus::Undecided => t.undecided += 1,
            }
            t.checked += 1;
            push_worst(&mut t.worst, r.margins[p], k, s.keep_worst);
        }
        tally(&mut stopped, r.stopped, k, s.keep_failures);
        tally(&mut deadlock_faults, r.deadlock_fault, k, s.keep_failures);
        if let (Some(t), Some(cov)) = (coverage.as_mut(), r.start_covered) {
            tally(t, !cov, k, s.keep_failures);
        }
    }
    CampaignResult { samples: summaries.len() as u64, placement_failures, properties, stopped, deadlock_faults, coverage, cut }
}

/// The campaign over the union of the parts' sample ranges: counts add up,
/// the worst margins and the first failures are the smallest of all parts'
/// (ties by sample number), so the parts of `0..n` merge into exactly what
/// one run over `0..n` gives. The parts' ranges must be disjoint and not cut.
pub fn merge(parts: &[CampaignResult], s: &CampaignSettings) -> CampaignResult {
    let mut out = CampaignResult {
        samples: 0,
        placement_failures: 0,
        properties: vec![PropertyTally::default(); PROPERTIES.len()],
        stopped: Tally::default(),
        deadlock_faults: Tally::default(),
        coverage: parts.first().and_then(|p| p.coverage.as_ref()).map(|_| Tally::default()),
        cut: None,
    };
    fn add(into: &mut Tally, t: &Tally, keep: usize) {
        into.checked += t.checked;
        into.failures += t.failures;
        merge_first_failures(&mut into.first_failures, &t.first_failures, keep);
    }
    for p in parts {
        out.samples += p.samples;
        out.placement_failures += p.placement_failures;
        for (into, t) in out.properties.iter_mut().zip(&p.properties) {
            into.checked += t.checked;
            into.failures += t.failures;
            into.undecided += t.undecided;
            merge_first_failures(&mut into.first_failures, &t.first_failures, s.keep_failures);
            into.worst.extend(&t.worst);
            keep_worst(&mut into.worst, s.keep_worst);
        }
        add(&mut out.stopped, &p.stopped, s.keep_failures);
        add(&mut out.deadlock_faults, &p.deadlock_faults, s.keep_failures);
        if let (Some(into), Some(t)) = (out.coverage.as_mut(), p.coverage.as_ref()) {
            add(into, t, s.keep_failures);
        }
    }
    out
}
