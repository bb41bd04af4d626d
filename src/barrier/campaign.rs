//! The statistical campaign over one team's reachable configurations
//! seeded sampling of [`Config`]s, evaluation of each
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
//! For robots as deployed the sample then draws what the controller reads
//! and how the robots move (`TeamModel::draw`: estimate errors, previous
//! velocities, headings); an ideal plan draws nothing more.
//!
//! Strata. Uniform sampling by area almost never puts a
//! robot in a narrow place, so the sample numbers are split into strata by
//! `k mod 20` ([`stratum_of`]): 10 of every 20 are the uniform configuration
//! above; in the others one robot of it, the *focus* (chosen uniformly), is
//! moved, and the sample is re-drawn (up to `max_attempts` times, each from
//! the same configuration) until every placement rule holds:
//! - `walls-and-doorways` (4 of 20): the focus robot at `D_s (1 + u)`, `u`
//!   uniform in `[0, 1)`, from a wall or boundary segment near its frame
//!   (along its normal, either side, at a uniform point), or, one time in
//!   three, from one of the segment's ends (a doorway's jamb) in a uniform
//!   direction: `h` in `[0, D_s)`; the focus is uniform among the robots
//!   with such a segment within `2 D_s` of their frame (none: not placed);
//! - `region-edges` (3 of 20): the same with the frame's virtual walls, the
//!   edges of the regions the robot must keep `D_s` from;
//! - `contact` (3 of 20): the focus robot at `D_s (1 + u / 20)` from another
//!   robot of the team standing in its frame, in a uniform direction (the
//!   pair uniform among such pairs; none: not placed), or, half the time
//!   when the plan has dynamic obstacles, an obstacle moved to that distance
//!   from a uniformly chosen focus robot.
//!
//! A stratum sample that cannot be placed is a placement failure of its
//! stratum. Every stratum has its own counts ([`StratumTally`]); nothing
//! weights one stratum against another: the campaign's overall counts are
//! those of the stated mixture.
//!
//! Determinism: sample `k` uses `ChaCha8Rng` seeded from `(seed, team)` on
//! stream `k`, so any sample can be regenerated alone ([`generate`]), and
//! the samples are drawn in chunks, each collected by rayon in sample
//! order and tallied before the next is drawn: the result does not depend
//! on the thread count.
//!
//! Only the smallest `feasible` margins are kept, so the samples of a chunk
//! are told the `keep_worst`-th smallest of the chunks before it
//! ([`feasible_floor`]), and their depth searches stop once they are
//! known to be above it (`configuration::evaluate_below`). The floor is a
//! function of the samples before the chunk, and a margin above it never
//! enters the list: the kept margins are those of exact evaluations, for
//! any thread count and any shard.

use super::configuration::{evaluate_below, Config, FrameLookup, Moved, NearSegments, Property, PropertyStatus, TeamModel};
use super::controller::Solver;
use super::deadlock::RoadmapModel;
use super::sampling::sample_in;
use crate::geom::{Segment, Vec2};
use crate::limits::{Budget, Limit};
use crate::plan::RegionPair;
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
    let at_some_region = |g: usize, rng: &mut ChaCha8Rng| {
        let rs = &model.group_regions[g];
        RegionPair::at(rs[rng.gen_range(0..rs.len())])
    };
    let mut occupancy: Vec<RegionPair> = match &mv.occupancies {
        Some(occ) => occ[rng.gen_range(0..occ.len())].clone(),
        None => {
            model.own().groups.clone().map(|g| if g == mv.group { model.move_pair(move_index) } else { at_some_region(g, rng) }).collect()
        }
    };
    // The other teams, each in one of its own reachable occupancies.
    for guest in &model.guests {
        match &guest.occupancies {
            Some(occ) => occupancy.extend_from_slice(&occ[rng.gen_range(0..occ.len())]),
            None => occupancy.extend(model.roster.team(guest.team).groups.clone().map(|g| at_some_region(g, rng))),
        }
    }
    let ds = model.compiled.params.safety_distance;
    let mut obstacles = Vec::with_capacity(model.compiled.obstacles.len());
    for o in &model.compiled.obstacles {
        obstacles.push(sample_in(&o.area, rng)?);
    }
    let mut robots: Vec<Vec2> = Vec::with_capacity(model.robots());
    let mut lookup = FrameLookup::new(model);
    for i in 0..model.robots() {
        let (frame, near) = lookup.get(occupancy[model.roster.group_of(i)]);
        let mut placed = None;
        for _ in 0..max_attempts {
            let p = sample_in(&frame.area, rng)?;
            if model.admissible_in(p, frame, near) && robots.iter().chain(&obstacles).all(|q| (p - q).norm() >= ds) {
                placed = Some(p);
                break;
            }
        }
        robots.push(placed?);
    }
    let deployed = model.deployed.as_ref().map(|d| model.draw(d, robots.len(), rng));
    Some(Config { move_index, occupancy, robots, obstacles, deployed })
}

/// Regenerates sample `k` exactly as the campaign drew it (in its stratum).
pub fn generate(model: &TeamModel, s: &CampaignSettings, k: u64) -> Option<Config> {
    let mut rng = rng_for(s.seed, s.team_index, k);
    let c = place(model, &mut rng, s.max_attempts)?;
    match stratum_of(k) {
        Stratum::Uniform => Some(c),
        st => focus(model, &c, st, &mut rng, s.max_attempts),
    }
}

crate::ids::catalogue! {
    /// Where a sample puts its focus robot (see the module comment).
    pub enum Stratum {
        Uniform = "uniform",
        WallsAndDoorways = "walls-and-doorways",
        RegionEdges = "region-edges",
        Contact = "contact",
    }
}

use Stratum::{Contact as C, RegionEdges as R, Uniform as U, WallsAndDoorways as W};
/// The stratum of sample `k` is `PATTERN[k mod 20]`.
const PATTERN: [Stratum; 20] = [U, W, U, R, U, C, U, W, U, R, U, C, U, W, U, R, U, C, U, W];

/// The stratum of sample number `k`.
pub fn stratum_of(k: u64) -> Stratum {
    PATTERN[(k % PATTERN.len() as u64) as usize]
}

impl Stratum {
    /// Why this stratum could place none of `model`'s samples: the
    /// structural reason when the model has one (no partner for contact, no
    /// segment near any frame), else the placement rules.
    pub fn why_not_placed(self, model: &TeamModel) -> String {
        let frames: Vec<RegionPair> = (0..model.moves.len()).map(|m| model.move_pair(m)).collect();
        let none_near = |walls: bool| {
            frames.iter().all(|&f| {
                let n = model.near_segments(f);
                if walls {
                    n.walls.is_empty()
                } else {
                    n.virtual_walls.is_empty()
                }
            })
        };
        match self {
            Stratum::Contact if model.robots() < 2 && model.compiled.obstacles.is_empty() => {
                "the configuration has one robot and no dynamic obstacle: there is nothing to put in contact with it".into()
            }
            Stratum::WallsAndDoorways if none_near(true) => {
                "no wall, boundary edge or disc comes within 2 D_s of a frame of the team".into()
            }
            Stratum::RegionEdges if none_near(false) => {
                "no frame of the team has a virtual wall (its areas border only walls), so there is no region edge to sample near".into()
            }
            _ => {
                "every attempt broke a placement rule (robots in their frames, D_s from walls, virtual walls, robots and obstacles)".into()
            }
        }
    }

    /// The share of the sample numbers in this stratum.
    pub fn share(self) -> f64 {
        PATTERN.iter().filter(|&&p| p == self).count() as f64 / PATTERN.len() as f64
    }

    /// What the stratum's samples are, as a method's assumption reads it.
    pub fn description(self) -> &'static str {
        match self {
            Stratum::Uniform => "every robot uniform in its group's frame",
            Stratum::WallsAndDoorways => "one robot within D_s of a wall or boundary segment or a wall's end (h in [0, D_s))",
            Stratum::RegionEdges => "one robot within D_s of a region edge it must keep D_s from (h in [0, D_s))",
            Stratum::Contact => "one robot in contact with another robot or an obstacle (h in [0, D_s / 20))",
        }
    }
}

/// A point `D_s (1 + u)` from segment `s`: off a uniform point along its
/// normal (either side), or, one time in three, off one of its ends in a
/// uniform direction.
fn near_segment(s: &Segment, ds: f64, rng: &mut ChaCha8Rng) -> Vec2 {
    let d = ds * (1.0 + rng.gen_range(0.0..1.0));
    if rng.gen_range(0..3) == 0 {
        let end = if rng.gen_bool(0.5) { s.a } else { s.b };
        let th = rng.gen_range(0.0..std::f64::consts::TAU);
        return end + Vec2::new(th.cos(), th.sin()) * d;
    }
    let t = rng.gen_range(0.0..=1.0);
    let along = s.b - s.a;
    let n = Vec2::new(-along.y, along.x) / along.norm().max(1e-300);
    let side = if rng.gen_bool(0.5) { 1.0 } else { -1.0 };
    s.a + along * t + n * (side * d)
}

/// The focus robot: uniform among the team's own robots the stratum can
/// apply to (for walls and region edges, those with such a segment near
/// their frame, returned as the candidates). For contact with a robot: the
/// other robots, of any team, standing in the focus robot's frame, returned
/// as the others. `None` when the stratum applies to no robot.
fn focus_robot(
    model: &TeamModel,
    base: &Config,
    stratum: Stratum,
    with_obstacle: bool,
    rng: &mut ChaCha8Rng,
) -> Option<(usize, Vec<Segment>, Vec<usize>)> {
    fn pick(near: &NearSegments, walls: bool) -> &[Segment] {
        if walls {
            &near.walls
        } else {
            &near.virtual_walls
        }
    }
    let n = base.robots.len();
    let own = model.own().robots.end.min(n);
    let pair_of = |i: usize| base.occupancy[model.roster.group_of(i)];
    let mut lookup = FrameLookup::new(model);
    let chosen = match stratum {
        Stratum::WallsAndDoorways | Stratum::RegionEdges => {
            let walls = stratum == Stratum::WallsAndDoorways;
            let able: Vec<usize> = (0..own).filter(|&i| !pick(lookup.get(pair_of(i)).1, walls).is_empty()).collect();
            if able.is_empty() {
                return None;
            }
            let i = able[rng.gen_range(0..able.len())];
            (i, pick(lookup.get(pair_of(i)).1, walls).to_vec(), Vec::new())
        }
        Stratum::Contact if !with_obstacle => {
            let mut partners = |i: usize| -> Vec<usize> {
                let (frame, _) = lookup.get(pair_of(i));
                (0..n).filter(|&j| j != i && frame.area.iter().any(|a| a.contains(base.robots[j]))).collect()
            };
            let able: Vec<(usize, Vec<usize>)> = (0..own).map(|i| (i, partners(i))).filter(|(_, js)| !js.is_empty()).collect();
            if able.is_empty() {
                return None;
            }
            let (i, js) = able[rng.gen_range(0..able.len())].clone();
            (i, Vec::new(), js)
        }
        _ => (rng.gen_range(0..own.max(1)), Vec::new(), Vec::new()),
    };
    Some(chosen)
}

/// Moves the focus robot of `base` (or, for contact, possibly an obstacle)
/// into `stratum`; `None` when no attempt gives a valid configuration.
fn focus(model: &TeamModel, base: &Config, stratum: Stratum, rng: &mut ChaCha8Rng, max_attempts: usize) -> Option<Config> {
    if base.robots.is_empty() {
        return None;
    }
    let ds = model.compiled.params.safety_distance;
    let with_obstacle = stratum == Stratum::Contact && !base.obstacles.is_empty() && rng.gen_bool(0.5);
    let (i, candidates, others) = focus_robot(model, base, stratum, with_obstacle, rng)?;
    // Each attempt moves one element of the base configuration, so only the
    // checks that involve it are made again: the rest is the base's, asked
    // once per element (`TeamModel::valid_apart`). One copy of the base
    // serves every attempt: a failed attempt puts its element back.
    let mut rest: Vec<(Moved, bool)> = Vec::new();
    let mut c = base.clone();
    for _ in 0..max_attempts {
        let moved = match stratum {
            Stratum::Uniform => return Some(c),
            Stratum::WallsAndDoorways | Stratum::RegionEdges => {
                c.robots[i] = near_segment(&candidates[rng.gen_range(0..candidates.len())], ds, rng);
                Moved::Robot(i)
            }
            Stratum::Contact => {
                let th = rng.gen_range(0.0..std::f64::consts::TAU);
                let at = Vec2::new(th.cos(), th.sin()) * (ds * (1.0 + rng.gen_range(0.0..0.05)));
                if with_obstacle {
                    let o = rng.gen_range(0..c.obstacles.len());
                    c.obstacles[o] = c.robots[i] + at;
                    Moved::Obstacle(o)
                } else {
                    let j = others[rng.gen_range(0..others.len())];
                    c.robots[i] = c.robots[j] + at;
                    Moved::Robot(i)
                }
            }
        };
        let apart = match rest.iter().find(|(m, _)| *m == moved) {
            Some(&(_, ok)) => ok,
            None => {
                let ok = model.valid_apart(base, Some(moved));
                rest.push((moved, ok));
                ok
            }
        };
        if apart && model.valid_for(&c, moved) {
            return Some(c);
        }
        match moved {
            Moved::Robot(k) => c.robots[k] = base.robots[k],
            Moved::Obstacle(k) => c.obstacles[k] = base.obstacles[k],
        }
    }
    None
}

/// What the campaign keeps of one sample.
#[derive(Clone, Copy, Debug)]
struct SampleSummary {
    placed: bool,
    status: [PropertyStatus; Property::COUNT],
    margins: [f64; Property::COUNT],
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
    /// The first failing sample numbers of each stratum (at most
    /// `keep_failures` per stratum), ascending.
    pub first_failures: Vec<u64>,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tally {
    pub checked: u64,
    pub failures: u64,
    pub first_failures: Vec<u64>,
}

/// A property's counts in one stratum.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Count {
    pub checked: u64,
    pub failures: u64,
    pub undecided: u64,
}

/// One stratum's counts (see the module comment).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StratumTally {
    /// Sample numbers of the stratum drawn, and how many could not be placed.
    pub samples: u64,
    pub placement_failures: u64,
    /// Per property, in [`Property::ALL`] order.
    pub properties: Vec<Count>,
}

impl Count {
    fn add(&mut self, o: &Count) {
        self.checked += o.checked;
        self.failures += o.failures;
        self.undecided += o.undecided;
    }
}

impl Default for StratumTally {
    fn default() -> Self {
        StratumTally { samples: 0, placement_failures: 0, properties: vec![Count::default(); Property::COUNT] }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct CampaignResult {
    pub samples: u64,
    pub placement_failures: u64,
    pub properties: Vec<PropertyTally>,
    /// Per stratum, in [`Stratum::ALL`] order.
    pub strata: Vec<StratumTally>,
    /// Samples with some stopped robot (the deadlock precondition).
    pub stopped: Tally,
    /// Samples with a stopped robot whose goal is behind a wall and not reachable by the roadmap.
    pub deadlock_faults: Tally,
    /// Sampled starts checked against the roadmap (present when the plan has one).
    pub coverage: Option<Tally>,
    /// The limit that ended the campaign before `samples` reached the number asked for.
    pub cut: Option<Limit>,
}

/// One sample's summary; its `feasible` margin is exact when below
/// `depth_floor` (see [`feasible_floor`]).
fn summarize(model: &TeamModel, roadmap: Option<&RoadmapModel>, c: &Config, depth_floor: f64) -> SampleSummary {
    let e = evaluate_below(model, c, Solver::Primary, depth_floor);
    let mut status = [PropertyStatus::NotChecked; Property::COUNT];
    let mut margins = [f64::INFINITY; Property::COUNT];
    for (k, ch) in e.checks.iter().enumerate() {
        status[k] = ch.status;
        margins[k] = ch.margin;
    }
    let fault = e.stopped.iter().any(|i| {
        e.wall_blocked.contains(i) && !roadmap.is_some_and(|r| r.covers(model, c.robots[*i], c.occupancy[model.roster.group_of(*i)]))
    });
    let start_covered = roadmap.and_then(|r| {
        let g = model.moves[c.move_index].group;
        let i = model.roster.first_robot(g)?;
        Some(r.covers(model, c.robots[i], c.occupancy[g]))
    });
    SampleSummary { placed: true, status, margins, stopped: !e.stopped.is_empty(), deadlock_fault: fault, start_covered }
}

/// Adds sample `k`'s margin `m` to the `keep` smallest so far, `worst`
/// (ascending, ties by sample number), when it enters them: `k` is larger
/// than every number in the list, so a margin not below the last kept one
/// (by `total_cmp`, the sort's order) ranks after a full list.
fn push_worst(worst: &mut Vec<(f64, u64)>, m: f64, k: u64, keep: usize) {
    if !m.is_finite() || worst.len() >= keep && worst.last().is_some_and(|&(last, _)| m.total_cmp(&last).is_ge()) {
        return;
    }
    worst.push((m, k));
    keep_worst(worst, keep);
}

/// A bound the `feasible` margins of the samples after those of `worst`
/// (the `keep` smallest so far, [`push_worst`]) need to be exact below:
/// a later sample (a larger number) whose margin is at least the `keep`-th
/// smallest so far is ranked after it, so it never enters the kept list,
/// whatever number at least the bound it is given. Infinity while fewer
/// are kept, and for a zero bound (`total_cmp` ranks `-0.0` before `0.0`,
/// which `>=` does not tell apart).
fn feasible_floor(worst: &[(f64, u64)], keep: usize) -> f64 {
    match worst.get(keep.wrapping_sub(1)) {
        Some(&(m, _)) if worst.len() == keep && m != 0.0 => m,
        _ => f64::INFINITY,
    }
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

/// As [`merge_first_failures`], keeping the `keep` first of each stratum.
fn merge_first_failures_per_stratum(into: &mut Vec<u64>, more: &[u64], keep: usize) {
    into.extend(more);
    into.sort_unstable();
    let mut seen = [0usize; Stratum::ALL.len()];
    into.retain(|&k| {
        let n = &mut seen[stratum_of(k).index()];
        *n += 1;
        *n <= keep
    });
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
    let mut out = CampaignResult::empty(roadmap.is_some());
    // A chunk's summaries, tallied in sample order once the chunk is drawn.
    let mut summaries: Vec<SampleSummary> = Vec::with_capacity(CHUNK as usize);
    let mut start = range.start;
    let mut feasible_worst = Vec::new();
    while start < range.end {
        if let Err(limit) = budget.check_time() {
            out.cut = Some(limit);
            break;
        }
        let end = (start + CHUNK).min(range.end);
        let floor = feasible_floor(&feasible_worst, s.keep_worst);
        summaries.clear();
        summaries.par_extend((start..end).into_par_iter().map(|k| match generate(model, s, k) {
            Some(c) => summarize(model, roadmap, &c, floor),
            None => SampleSummary {
                placed: false,
                status: [PropertyStatus::NotChecked; Property::COUNT],
                margins: [f64::INFINITY; Property::COUNT],
                stopped: false,
                deadlock_fault: false,
                start_covered: None,
            },
        }));
        for (k, r) in (start..).zip(&summaries) {
            push_worst(&mut feasible_worst, r.margins[Property::Feasible.index()], k, s.keep_worst);
            out.add_sample(k, r, s);
        }
        start = end;
    }
    out
}

impl CampaignResult {
    /// No samples yet (with a coverage tally when the plan has a roadmap).
    fn empty(coverage: bool) -> CampaignResult {
        CampaignResult {
            samples: 0,
            placement_failures: 0,
            properties: vec![PropertyTally::default(); Property::ALL.len()],
            strata: vec![StratumTally::default(); Stratum::ALL.len()],
            stopped: Tally::default(),
            deadlock_faults: Tally::default(),
            coverage: coverage.then(Tally::default),
            cut: None,
        }
    }

    /// Counts sample `k`'s summary: samples are added in increasing order.
    fn add_sample(&mut self, k: u64, r: &SampleSummary, s: &CampaignSettings) {
        self.samples += 1;
        let stratum = &mut self.strata[stratum_of(k).index()];
        stratum.samples += 1;
        if !r.placed {
            self.placement_failures += 1;
            stratum.placement_failures += 1;
            return;
        }
        for (p, t) in self.properties.iter_mut().enumerate() {
            let count = &mut stratum.properties[p];
            match r.status[p] {
                PropertyStatus::NotChecked => continue,
                PropertyStatus::Holds => {}
                PropertyStatus::Fails => {
                    t.failures += 1;
                    if count.failures < s.keep_failures as u64 {
                        t.first_failures.push(k);
                    }
                    count.failures += 1;
                }
                PropertyStatus::Undecided => {
                    t.undecided += 1;
                    count.undecided += 1;
                }
            }
            t.checked += 1;
            count.checked += 1;
            push_worst(&mut t.worst, r.margins[p], k, s.keep_worst);
        }
        tally(&mut self.stopped, r.stopped, k, s.keep_failures);
        tally(&mut self.deadlock_faults, r.deadlock_fault, k, s.keep_failures);
        if let (Some(t), Some(cov)) = (self.coverage.as_mut(), r.start_covered) {
            tally(t, !cov, k, s.keep_failures);
        }
    }
}

/// The campaign over the union of the parts' sample ranges: counts add up,
/// the worst margins and the first failures are the smallest of all parts'
/// (ties by sample number), so the parts of `0..n` merge into exactly what
/// one run over `0..n` gives. The parts' ranges must be disjoint and not cut.
pub fn merge(parts: &[CampaignResult], s: &CampaignSettings) -> CampaignResult {
    let mut out = CampaignResult::empty(parts.first().is_some_and(|p| p.coverage.is_some()));
    fn add(into: &mut Tally, t: &Tally, keep: usize) {
        into.checked += t.checked;
        into.failures += t.failures;
        merge_first_failures(&mut into.first_failures, &t.first_failures, keep);
    }
    for p in parts {
        out.samples += p.samples;
        out.placement_failures += p.placement_failures;
        for (into, t) in out.strata.iter_mut().zip(&p.strata) {
            into.samples += t.samples;
            into.placement_failures += t.placement_failures;
            for (a, b) in into.properties.iter_mut().zip(&t.properties) {
                a.add(b);
            }
        }
        for (into, t) in out.properties.iter_mut().zip(&p.properties) {
            into.checked += t.checked;
            into.failures += t.failures;
            into.undecided += t.undecided;
            merge_first_failures_per_stratum(&mut into.first_failures, &t.first_failures, s.keep_failures);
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

#[cfg(test)]
mod strata_tests {
    use super::*;

    proptest::proptest! {
        /// Passing over a margin that cannot enter the list keeps the list
        /// the one every margin pushed, sorted and cut gives: ties (many
        /// equal margins, both zeros) included.
        #[test]
        fn push_worst_keeps_the_smallest(
            margins in proptest::collection::vec(proptest::sample::select(vec![-1.0, -0.0, 0.0, 0.5, 0.5, 1.0, 2.0, f64::INFINITY, f64::NAN]), 0..40),
            keep in 0usize..5,
        ) {
            let mut fast = Vec::new();
            let mut all = Vec::new();
            for (k, &m) in margins.iter().enumerate() {
                push_worst(&mut fast, m, k as u64, keep);
                if m.is_finite() {
                    all.push((m, k as u64));
                }
            }
            keep_worst(&mut all, keep);
            proptest::prop_assert_eq!(fast.iter().map(|(m, k)| (m.to_bits(), *k)).collect::<Vec<_>>(), all.iter().map(|(m, k)| (m.to_bits(), *k)).collect::<Vec<_>>());
        }
    }

    /// Two rooms joined by a 0.20 m doorway in the wall x = 2 (impassable
    /// with D_s = 0.15), two groups going A -> B -> A and B -> A -> B.
    fn doorway() -> TeamModel {
        let text = r#"{
  "swarmcheck": 1,
  "name": "doorway",
  "workspace": {
    "boundary": [[0,0],[4,0],[4,2],[0,2]],
    "regions": {
      "A": { "polygon": [[0,0],[2,0],[2,2],[0,2]] },
      "B": { "polygon": [[2,0],[4,0],[4,2],[2,2]] }
    },
    "walls": [ [[2,0],[2,0.9]], [[2,1.1],[2,2]] ]
  },
  "robots": { "safety_distance": 0.15, "max_speed": 0.2, "gamma": 50.0 },
  "controller": { "mode": "decentralized", "dt": 0.02, "nominal_gain": 1.0 },
  "dynamic_obstacles": [ { "name": "person", "max_speed": 0.1 } ],
  "teams": [{ "name": "t", "spec": { "swarm": "G F B" },
    "groups": [ { "name": "g", "robots": 2, "run": "A B*" }, { "name": "h", "robots": 1, "run": "B A*" } ] }]
}"#;
        let plan = crate::plan::load("doorway.json", text).unwrap_or_else(|e| panic!("{e:?}"));
        TeamModel::new(&plan, 0, None).unwrap()
    }

    fn settings(samples: u64) -> CampaignSettings {
        CampaignSettings { seed: 3, team_index: 0, samples, keep_worst: 3, keep_failures: 3, max_attempts: 200 }
    }

    /// The smallest h of the configuration's robots against walls and the
    /// boundary, against the other robots and obstacles, and (per robot)
    /// against its frame's virtual walls.
    fn closest(model: &TeamModel, c: &Config) -> (f64, f64, f64) {
        let cp = &model.compiled;
        let ds = cp.params.safety_distance;
        let (mut wall, mut contact, mut edge) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
        for (i, &p) in c.robots.iter().enumerate() {
            wall = wall.min(cp.walls.iter().map(|s| s.distance_to_point(p) - ds).fold(f64::INFINITY, f64::min));
            let others = c.robots.iter().enumerate().filter(|&(j, _)| j != i).map(|(_, q)| q).chain(&c.obstacles);
            contact = contact.min(others.map(|q| (p - q).norm() - ds).fold(f64::INFINITY, f64::min));
            let f = cp.frame(c.occupancy[model.roster.group_of(i)]);
            edge = edge.min(f.virtual_walls.iter().map(|s| s.distance_to_point(p) - ds).fold(f64::INFINITY, f64::min));
        }
        (wall, contact, edge)
    }

    /// Split in the part apart from one element and the part that involves
    /// it, the placement rules are the rules checked in one pass, and the
    /// part apart from an element does not change when the element moves.
    #[test]
    fn the_placement_rules_split_around_a_moved_element_are_the_rules() {
        let model = doorway();
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let (mut valid, mut invalid) = (0, 0);
        for _ in 0..400 {
            let Some(base) = place(&model, &mut rng, 200) else { continue };
            let mut c = base.clone();
            let moved = if rng.gen_bool(0.7) {
                let i = rng.gen_range(0..c.robots.len());
                c.robots[i] = Vec2::new(rng.gen_range(-0.2..4.2), rng.gen_range(-0.2..2.2));
                Moved::Robot(i)
            } else {
                c.obstacles[0] = Vec2::new(rng.gen_range(-0.2..4.2), rng.gen_range(-0.2..2.2));
                Moved::Obstacle(0)
            };
            let whole = model.valid_in_one_pass(&c);
            assert_eq!(model.valid(&c), whole);
            assert_eq!(model.valid_apart(&c, Some(moved)) && model.valid_for(&c, moved), whole);
            assert_eq!(model.valid_apart(&c, Some(moved)), model.valid_apart(&base, Some(moved)));
            assert_eq!(model.valid(&base), model.valid_in_one_pass(&base));
            if whole {
                valid += 1;
            } else {
                invalid += 1;
            }
        }
        assert!(valid > 20 && invalid > 20, "{valid} valid, {invalid} invalid moves");
    }

    #[test]
    fn each_stratum_puts_a_robot_where_it_says_and_keeps_every_placement_rule() {
        let model = doorway();
        let s = settings(400);
        let ds = model.compiled.params.safety_distance;
        let (mut near_jamb, mut drawn) = ([0usize; 4], [0usize; 4]);
        for k in 0..400u64 {
            let st = stratum_of(k);
            let Some(c) = generate(&model, &s, k) else { continue };
            drawn[st.index()] += 1;
            assert!(model.valid(&c), "sample {k} ({}) breaks a placement rule", st.name());
            let (wall, contact, edge) = closest(&model, &c);
            match st {
                Stratum::WallsAndDoorways => assert!((0.0..ds).contains(&wall), "sample {k}: h to the walls {wall}"),
                Stratum::RegionEdges => assert!((0.0..ds).contains(&edge), "sample {k}: h to the region edges {edge}"),
                Stratum::Contact => assert!((0.0..ds / 20.0).contains(&contact), "sample {k}: h at contact {contact}"),
                Stratum::Uniform => {}
            }
            // A robot within 2 D_s of the doorway's jambs (2, 0.9) and (2, 1.1).
            let jamb = c.robots.iter().any(|p| [Vec2::new(2.0, 0.9), Vec2::new(2.0, 1.1)].iter().any(|j| (p - j).norm() < 2.0 * ds));
            near_jamb[st.index()] += jamb as usize;
        }
        // Uniform placement by area seldom visits the doorway; the wall stratum
        // does, on its own samples (rates: the strata have different shares).
        let rate = |st: Stratum| near_jamb[st.index()] as f64 / drawn[st.index()].max(1) as f64;
        assert!(rate(Stratum::WallsAndDoorways) > 2.0 * rate(Stratum::Uniform), "{near_jamb:?} of {drawn:?}");
    }

    #[test]
    fn the_strata_take_their_stated_shares_and_their_counts_add_up() {
        let total: f64 = Stratum::ALL.iter().map(|s| s.share()).sum();
        assert!((total - 1.0).abs() < 1e-12);
        assert_eq!(
            Stratum::ALL.iter().map(|s| s.share()).collect::<Vec<_>>(),
            [0.5, 0.2, 0.15, 0.15],
            "uniform, walls-and-doorways, region-edges, contact"
        );
        let model = doorway();
        let r = run(&model, None, &settings(2000), &Budget::unlimited());
        assert!(r.samples == 2000 && r.placement_failures < 200, "{} drawn, {} not placed", r.samples, r.placement_failures);
        assert!(r.properties[0].checked > 1800);
        assert_eq!(r.strata.iter().map(|t| t.samples).sum::<u64>(), r.samples);
        assert_eq!(r.strata.iter().map(|t| t.placement_failures).sum::<u64>(), r.placement_failures);
        for (p, t) in r.properties.iter().enumerate() {
            let sum = |f: fn(&Count) -> u64| r.strata.iter().map(|s| f(&s.properties[p])).sum::<u64>();
            assert_eq!((sum(|c| c.checked), sum(|c| c.failures), sum(|c| c.undecided)), (t.checked, t.failures, t.undecided));
        }
        for &st in Stratum::ALL {
            assert_eq!(r.strata[st.index()].samples as f64, st.share() * 2000.0, "{}", st.name());
        }
        // A shard's strata merge into the whole campaign's.
        let parts = [
            run_range(&model, None, &settings(2000), 0..700, &Budget::unlimited()),
            run_range(&model, None, &settings(2000), 700..2000, &Budget::unlimited()),
        ];
        assert_eq!(merge(&parts, &settings(2000)).strata, r.strata);
    }

    /// The campaign passes the worst `feasible` margins so far to the
    /// next chunk's samples as a floor; the kept worst margins are still
    /// those of every sample evaluated exactly, in one run and in shards
    /// whose chunks start elsewhere.
    #[test]
    fn the_feasible_floor_keeps_the_exact_worst_margins() {
        let model = doorway();
        let n = 2 * CHUNK + 700;
        let s = settings(n);
        let f = Property::Feasible.index();
        let mut exact = Vec::new();
        for k in 0..n {
            if let Some(c) = generate(&model, &s, k) {
                push_worst(&mut exact, crate::barrier::configuration::evaluate(&model, &c, Solver::Primary).checks[f].margin, k, 3);
            }
        }
        assert!(feasible_floor(&exact, 3).is_finite(), "the floor is used: {exact:?}");
        let whole = run(&model, None, &s, &Budget::unlimited());
        assert_eq!(whole.properties[f].worst, exact);
        let parts = [
            run_range(&model, None, &s, 0..CHUNK + 100, &Budget::unlimited()),
            run_range(&model, None, &s, CHUNK + 100..n, &Budget::unlimited()),
        ];
        assert_eq!(merge(&parts, &s).properties[f].worst, exact);
    }
}
