//! What jammed: the class of a closed-loop stall, read off the moment the
//! run gave up on a team's progress (docs/certificate-format.md, "Stall
//! classes").
//!
//! A barrier row blocks a robot when the robot is against it and the
//! nominal input points into it. With `h = ||dp|| - D_s` the row lets the
//! robot close on the other body at most at `gamma h^3` (less its share in
//! decentralized mode, less `beta` for a moving obstacle), so once
//! `gamma h^3 <= 2 % alpha + beta` the row allows less approach than the
//! closed loop's stall threshold and a nominal input towards the body is cut
//! to its component along the row's boundary; rows on two sides cut it to
//! zero. Measured here without the QP (the same for both controller modes):
//! `h <= ((2 % alpha + beta) / gamma)^(1/3)` for the other body (a robot,
//! an obstacle's centre, the nearest point of a wall segment, a disc's
//! surface, or the frame's virtual walls; `beta = 0` but for obstacles), and
//! the nominal input has a component of at least [`INTO`] of its length
//! towards it.
//!
//! A *held* robot belongs to the stalled team, is not where an arrival
//! counts it (outside its arrival radius, or inside it but not settled in
//! the target region, `D_s` from its virtual walls: a robot pinned in a
//! doorway by one standing at the goal), nearly stopped
//! (`|u|_inf <= 2 % alpha`), and has at least one blocking row. The classes, tried in this order:
//!
//! 1. `head-on-doorway`: two groups MOVING between the same two regions in
//!    opposite directions, a held robot of each blocked by a robot of the
//!    other. The place is the opening between the two regions.
//! 1a. `resource-wait`: a group of the team waits AT a state for a resource
//!    (docs/plan-format.md, rule 8) whose holder cannot arrive: a held robot
//!    of a group holding it is blocked by a robot of a group waiting for it
//!    (the waiting robot stands on the holder's way or goal), so neither
//!    moves again. Without such a standoff, when no robot is held and
//!    groups of the team wait for resources, the class is the same (the
//!    holders stopped for a reason no row shows). The place is the
//!    resource's two regions, with the opening between them.
//! 2. `head-on`: held robots of two groups blocking each other (each is
//!    against the other and drives into it), away from a shared doorway:
//!    groups whose ways cross on open floor. The place is the region(s)
//!    the robots are in.
//! 3. `crowd-at-goal`: a held robot driving to a shared point (a goal: the
//!    region has no stations), blocked by a robot driving to it too (held
//!    as well, or already standing at it). The place is the region.
//! 3a. `in-the-way`: a held robot of a MOVING group blocked by a robot of a
//!    group AT a state (waiting at a barrier or for a resource, or
//!    dwelling): the waiting robot stands on the other's way. The place is
//!    the region the waiting robot stands in.
//! 4. `behind-wall`: a held robot blocked by a wall, disc or virtual wall
//!    whose straight way to its goal crosses a wall or disc (the one-robot
//!    deadlock of section 3.4).
//! 5. `pinned-by-obstacle`: a held robot blocked by a dynamic obstacle.
//! 6. `barrier-wait`: a group waits at a sync barrier whose other
//!    participants do not come (no robot is held by a row, or every group
//!    waits).
//! 7. `other`: none of these (for example robots slowed by rows that do not
//!    stop them); the rows found are still listed.

use crate::geom::{Segment, Vec2};
use crate::plan::RegionPair;

/// The nominal input points into a row when its component towards the other
/// body is at least this fraction of its length.
pub const INTO: f64 = 0.1;

/// The kinds of stall, in the order they are tried (the certificate's wire enum).
pub use crate::cert::evidence::StallKind as StallClass;

/// The wire name of a class (docs/certificate-format.md).
pub fn class_name(c: StallClass) -> &'static str {
    match c {
        StallClass::HeadOnDoorway => "head-on-doorway",
        StallClass::ResourceWait => "resource-wait",
        StallClass::HeadOn => "head-on",
        StallClass::CrowdAtGoal => "crowd-at-goal",
        StallClass::InTheWay => "in-the-way",
        StallClass::BehindWall => "behind-wall",
        StallClass::PinnedByObstacle => "pinned-by-obstacle",
        StallClass::BarrierWait => "barrier-wait",
        StallClass::Other => "other",
    }
}

/// What holds a robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Blocker {
    Robot(usize),
    Obstacle(usize),
    /// A wall segment of the compiled plan's list (the boundary's edges first).
    Wall(usize),
    Disc(usize),
    /// A virtual wall of the robot's frame (the region's own edge).
    RegionEdge,
}

impl Blocker {
    /// The other robot, when a robot blocks.
    fn robot(self) -> Option<usize> {
        match self {
            Blocker::Robot(j) => Some(j),
            _ => None,
        }
    }
}

/// One blocking row: robot `robot` against `by`, at centre distance `distance`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Block {
    pub robot: usize,
    pub by: Blocker,
    pub distance: f64,
}

/// The classification of one stall.
#[derive(Clone, Debug, PartialEq)]
pub struct Stall {
    pub class: StallClass,
    /// The robots the class is about (world indices, sorted).
    pub robots: Vec<usize>,
    /// The groups those robots belong to, or the waiting groups (sorted).
    pub groups: Vec<usize>,
    /// Region indices: the doorway's two regions, the crowded region, the
    /// region of the robot behind the wall or pinned, the waiting groups' regions.
    pub regions: Vec<usize>,
    /// The opening of a head-on doorway, when the regions share one.
    pub doorway: Option<Segment>,
    /// The blocking rows of the held robots.
    pub rows: Vec<Block>,
}

/// The moment of the stall, as the run saw it.
pub struct Moment<'a> {
    pub team: usize,
    pub ds: f64,
    pub gamma: f64,
    /// Per dynamic obstacle: its speed bound.
    pub obstacle_speeds: &'a [f64],
    pub positions: &'a [Vec2],
    pub obstacles: &'a [Vec2],
    pub inputs: &'a [Vec2],
    pub nominal: &'a [Vec2],
    /// Per robot: the point it drives to, whether that point is shared with
    /// other robots (a goal, not a station), and its arrival radius.
    pub goals: &'a [(Vec2, bool, f64)],
    /// Per robot: whether it stands where an arrival counts it (inside its
    /// group's target region, `D_s` from that region's virtual walls).
    pub settled: &'a [bool],
    /// Per robot: its team, group and speed limit.
    pub robot_team: &'a [usize],
    pub robot_group: &'a [usize],
    pub alphas: &'a [f64],
    /// Per group: its region pair (one region twice when AT); whether it is MOVING; whether it waits at a barrier.
    pub group_regions: &'a [RegionPair],
    pub moving: &'a [bool],
    pub waiting: &'a [bool],
    /// Per group: the resource it holds (MOVING through it), and the
    /// resource it waits for (AT a state, its departure held back by the lock).
    pub holds: &'a [Option<usize>],
    pub waits_for: &'a [Option<usize>],
    /// Per resource: its two regions.
    pub resource_regions: &'a [[usize; 2]],
    /// Per robot: the virtual walls of its frame.
    pub virtual_walls: &'a [&'a [Segment]],
    pub walls: &'a [Segment],
    pub discs: &'a [(Vec2, f64)],
    /// The openings between two regions (for the doorway of a head-on stall).
    pub opening: &'a dyn Fn(usize, usize) -> Option<Segment>,
    /// Whether region `r` contains a point.
    pub region_contains: &'a dyn Fn(usize, Vec2) -> bool,
}

/// Nearly stopped, as the closed loop's stall rule says.
const STALLED: f64 = 0.02;

/// The classification of the moment (see the module comment).
pub fn classify(m: &Moment<'_>) -> Stall {
    let held: Vec<Held> = (0..m.positions.len())
        .filter(|&i| m.robot_team[i] == m.team)
        .filter(|&i| {
            let near = (m.positions[i] - m.goals[i].0).norm() <= m.goals[i].2;
            !(near && m.settled[i]) && m.inputs[i].amax() <= STALLED * m.alphas[i]
        })
        .map(|i| (i, blocks(m, i)))
        .filter(|(_, b)| !b.is_empty())
        .collect();
    let rows: Vec<Block> = held.iter().flat_map(|(_, b)| b.iter().copied()).collect();
    head_on_doorway(m, &held, &rows)
        .or_else(|| resource_wait(m, &held, &rows))
        .or_else(|| head_on(m, &held, &rows))
        .or_else(|| crowd(m, &held, &rows))
        .or_else(|| in_the_way(m, &held))
        .or_else(|| alone(m, &held))
        .or_else(|| barrier_wait(m, &held))
        .unwrap_or_else(|| {
            let robots: Vec<usize> = held.iter().map(|(i, _)| *i).collect();
            let regions = robots.iter().map(|&i| m.group_regions[m.robot_group[i]].to).collect();
            stall(m, StallClass::Other, robots, regions, None, rows)
        })
}

/// A held robot and its blocking rows.
type Held = (usize, Vec<Block>);

/// The stall record: robots and regions sorted and deduplicated, the robots' groups.
fn stall(
    m: &Moment<'_>,
    class: StallClass,
    mut robots: Vec<usize>,
    mut regions: Vec<usize>,
    doorway: Option<Segment>,
    rows: Vec<Block>,
) -> Stall {
    robots.sort_unstable();
    robots.dedup();
    regions.sort_unstable();
    regions.dedup();
    let mut groups: Vec<usize> = robots.iter().map(|&i| m.robot_group[i]).collect();
    groups.sort_unstable();
    groups.dedup();
    Stall { class, robots, groups, regions, doorway, rows }
}

/// Class 1: held robots of two groups moving A -> B and B -> A, blocking each other.
fn head_on_doorway(m: &Moment<'_>, held: &[Held], rows: &[Block]) -> Option<Stall> {
    for (i, bi) in held {
        let gi = m.robot_group[*i];
        for b in bi {
            let Blocker::Robot(j) = b.by else { continue };
            let gj = m.robot_group[j];
            let pair = m.group_regions[gi];
            let RegionPair { from: a, to: c } = pair;
            if m.moving[gi] && m.moving[gj] && !pair.is_parked() && m.group_regions[gj] == pair.reversed() {
                let involved: Vec<Block> = rows.iter().filter(|r| [gi, gj].contains(&m.robot_group[r.robot])).copied().collect();
                let robots: Vec<usize> = involved.iter().map(|r| r.robot).chain([*i, j]).collect();
                let (lo, hi) = (a.min(c), a.max(c));
                return Some(stall(m, StallClass::HeadOnDoorway, robots, vec![lo, hi], (m.opening)(lo, hi), involved));
            }
        }
    }
    None
}

/// Class 1a: a resource's holder held by a robot of a group waiting for it,
/// or, with no robot held, groups of the team waiting for resources.
fn resource_wait(m: &Moment<'_>, held: &[Held], rows: &[Block]) -> Option<Stall> {
    let place = |k: usize| {
        let [a, b] = m.resource_regions[k];
        (vec![a, b], (m.opening)(a.min(b), a.max(b)))
    };
    for (i, bi) in held {
        let Some(k) = m.holds[m.robot_group[*i]] else { continue };
        let waiter = |j: usize| m.waits_for[m.robot_group[j]] == Some(k);
        let standoff: Vec<Block> = bi.iter().filter(|b| matches!(b.by, Blocker::Robot(j) if waiter(j))).copied().collect();
        if standoff.is_empty() {
            continue;
        }
        let holders: Vec<Block> = rows.iter().filter(|r| m.holds[m.robot_group[r.robot]] == Some(k)).copied().collect();
        let robots: Vec<usize> = holders.iter().map(|r| r.robot).chain(standoff.iter().filter_map(|b| b.by.robot())).collect();
        let (regions, doorway) = place(k);
        return Some(stall(m, StallClass::ResourceWait, robots, regions, doorway, holders));
    }
    let waiting: Vec<usize> = (0..m.waits_for.len()).filter(|&g| m.waits_for[g].is_some() && team_of_group(m, g) == Some(m.team)).collect();
    if !held.is_empty() || waiting.is_empty() {
        return None;
    }
    let k = m.waits_for[waiting[0]]?;
    let robots: Vec<usize> = (0..m.positions.len()).filter(|&i| waiting.contains(&m.robot_group[i])).collect();
    let (regions, doorway) = place(k);
    Some(stall(m, StallClass::ResourceWait, robots, regions, doorway, Vec::new()))
}

/// Class 2: held robots of two groups, each against the other, on open floor.
fn head_on(m: &Moment<'_>, held: &[Held], rows: &[Block]) -> Option<Stall> {
    let mutual = |i: usize, j: usize| held.iter().any(|(k, b)| *k == j && b.iter().any(|r| r.by == Blocker::Robot(i)));
    for (i, bi) in held {
        for b in bi {
            let Blocker::Robot(j) = b.by else { continue };
            let (gi, gj) = (m.robot_group[*i], m.robot_group[j]);
            if gi != gj && mutual(*i, j) {
                let pair = [gi, gj];
                let involved: Vec<Block> = rows
                    .iter()
                    .filter(|r| {
                        pair.contains(&m.robot_group[r.robot]) && matches!(r.by, Blocker::Robot(k) if pair.contains(&m.robot_group[k]))
                    })
                    .copied()
                    .collect();
                let robots: Vec<usize> = involved.iter().map(|r| r.robot).collect();
                let regions = robots.iter().map(|&k| region_of(m, k)).collect();
                return Some(stall(m, StallClass::HeadOn, robots, regions, None, involved));
            }
        }
    }
    None
}

/// Class 3: held robots driving to one shared point, held by robots driving there too.
fn crowd(m: &Moment<'_>, held: &[Held], rows: &[Block]) -> Option<Stall> {
    for (i, bi) in held {
        let (goal, shared, _) = m.goals[*i];
        if !shared {
            continue;
        }
        let same = |j: usize| m.goals[j].1 && (m.goals[j].0 - goal).norm() <= 1e-9;
        if bi.iter().any(|b| matches!(b.by, Blocker::Robot(j) if same(j))) {
            let crowd: Vec<Block> = rows.iter().filter(|r| same(r.robot)).copied().collect();
            let blockers = (0..m.positions.len()).filter(|&j| same(j) && crowd.iter().any(|r| r.by == Blocker::Robot(j)));
            let robots: Vec<usize> = crowd.iter().map(|r| r.robot).chain(blockers).collect();
            let region = m.group_regions[m.robot_group[*i]].to;
            return Some(stall(m, StallClass::CrowdAtGoal, robots, vec![region], None, crowd));
        }
    }
    None
}

/// Class 3a: a held robot of a moving group blocked by a robot whose group is AT a state.
fn in_the_way(m: &Moment<'_>, held: &[Held]) -> Option<Stall> {
    let standing = |j: usize| !m.moving[m.robot_group[j]];
    for (i, bi) in held {
        if !m.moving[m.robot_group[*i]] {
            continue;
        }
        let rows: Vec<Block> = bi.iter().filter(|b| matches!(b.by, Blocker::Robot(j) if standing(j))).copied().collect();
        let Some(Blocker::Robot(first)) = rows.first().map(|b| b.by) else { continue };
        let robots: Vec<usize> = rows.iter().filter_map(|b| b.by.robot()).chain([*i]).collect();
        return Some(stall(m, StallClass::InTheWay, robots, vec![region_of(m, first)], None, rows));
    }
    None
}

/// Classes 4 and 5, one robot each: blocked by a static row with a wall or
/// disc across its straight way (behind a wall), then by a dynamic obstacle.
fn alone(m: &Moment<'_>, held: &[Held]) -> Option<Stall> {
    let region = |i: usize| vec![m.group_regions[m.robot_group[i]].to];
    for (i, bi) in held {
        let statics = bi.iter().any(|b| matches!(b.by, Blocker::Wall(_) | Blocker::Disc(_) | Blocker::RegionEdge));
        let way = Segment::new(m.positions[*i], m.goals[*i].0);
        let crosses = m.walls.iter().any(|w| w.intersects(&way)) || m.discs.iter().any(|(c, r)| way.distance_to_point(*c) < *r);
        if statics && crosses {
            return Some(stall(m, StallClass::BehindWall, vec![*i], region(*i), None, bi.clone()));
        }
    }
    let (i, bi) = held.iter().find(|(_, bi)| bi.iter().any(|b| matches!(b.by, Blocker::Obstacle(_))))?;
    Some(stall(m, StallClass::PinnedByObstacle, vec![*i], region(*i), None, bi.clone()))
}

/// Class 6: no robot held, and groups of the team wait at a barrier.
fn barrier_wait(m: &Moment<'_>, held: &[Held]) -> Option<Stall> {
    let waiting: Vec<usize> = (0..m.waiting.len()).filter(|&g| m.waiting[g] && team_of_group(m, g) == Some(m.team)).collect();
    if waiting.is_empty() || !held.is_empty() {
        return None;
    }
    let robots: Vec<usize> = (0..m.positions.len()).filter(|&i| waiting.contains(&m.robot_group[i])).collect();
    let regions = waiting.iter().map(|&g| m.group_regions[g].to).collect();
    let mut s = stall(m, StallClass::BarrierWait, robots, regions, None, Vec::new());
    s.groups = waiting;
    Some(s)
}

/// The region robot `i` stands in (the `from` region of a moving group when it is still there).
fn region_of(m: &Moment<'_>, i: usize) -> usize {
    let RegionPair { from: a, to: b } = m.group_regions[m.robot_group[i]];
    if (m.region_contains)(a, m.positions[i]) {
        a
    } else {
        b
    }
}

fn team_of_group(m: &Moment<'_>, g: usize) -> Option<usize> {
    (0..m.robot_group.len()).find(|&i| m.robot_group[i] == g).map(|i| m.robot_team[i])
}

/// The rows that block robot `i` (module comment), robots first, each by index.
fn blocks(m: &Moment<'_>, i: usize) -> Vec<Block> {
    let p = m.positions[i];
    let u = m.nominal[i];
    let len = u.norm();
    if !(len > 0.0) {
        return Vec::new();
    }
    let mut out = Vec::new();
    // The h below which a row lets the robot close at most at the stall threshold.
    let reach = |beta: f64| {
        let r = ((STALLED * m.alphas[i] + beta) / m.gamma).cbrt();
        if r.is_finite() {
            r
        } else {
            0.0
        }
    };
    let still = reach(0.0);
    // Against a body at `q` within `h_max` of the row's boundary, the input pointing towards it.
    let against = |q: Vec2, h_max: f64| {
        let d = (q - p).norm();
        d > 0.0 && d - m.ds <= h_max && (q - p).dot(&u) >= INTO * len * d
    };
    for j in 0..m.positions.len() {
        if j != i && against(m.positions[j], still) {
            out.push(Block { robot: i, by: Blocker::Robot(j), distance: (m.positions[j] - p).norm() });
        }
    }
    for (k, &o) in m.obstacles.iter().enumerate() {
        if against(o, reach(m.obstacle_speeds.get(k).copied().unwrap_or(0.0))) {
            out.push(Block { robot: i, by: Blocker::Obstacle(k), distance: (o - p).norm() });
        }
    }
    for (k, w) in m.walls.iter().enumerate() {
        let q = w.closest_point(p);
        if against(q, still) {
            out.push(Block { robot: i, by: Blocker::Wall(k), distance: (q - p).norm() });
        }
    }
    for (k, &(c, r)) in m.discs.iter().enumerate() {
        let d = (c - p).norm();
        if d > 0.0 {
            let q = c + (p - c) * (r / d);
            if against(q, still) {
                out.push(Block { robot: i, by: Blocker::Disc(k), distance: (q - p).norm() });
            }
        }
    }
    if let Some(d) =
        m.virtual_walls[i].iter().map(|s| s.closest_point(p)).filter(|&q| against(q, still)).map(|q| (q - p).norm()).reduce(f64::min)
    {
        out.push(Block { robot: i, by: Blocker::RegionEdge, distance: d });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Scene {
        positions: Vec<Vec2>,
        nominal: Vec<Vec2>,
        goals: Vec<(Vec2, bool, f64)>,
        group: Vec<usize>,
        regions: Vec<RegionPair>,
        moving: Vec<bool>,
        walls: Vec<Segment>,
    }

    fn classify_scene(s: &Scene) -> Stall {
        classify_settled(s, &vec![true; s.positions.len()])
    }

    /// As `classify_scene`, with whether each robot is settled in its target region.
    fn classify_settled(s: &Scene, settled: &[bool]) -> Stall {
        let none = vec![None; s.regions.len()];
        classify_locked(s, settled, &none, &none)
    }

    /// As `classify_settled`, with the resource (region pair 0-1) each group holds or waits for.
    fn classify_locked(s: &Scene, settled: &[bool], holds: &[Option<usize>], waits_for: &[Option<usize>]) -> Stall {
        let n = s.positions.len();
        let none: &[Segment] = &[];
        let vw: Vec<&[Segment]> = vec![none; n];
        let opening = |_: usize, _: usize| Some(Segment::new(Vec2::new(1.0, -0.5), Vec2::new(1.0, 0.5)));
        let m = Moment {
            team: 0,
            ds: 0.2,
            gamma: 1e6,
            obstacle_speeds: &[],
            positions: &s.positions,
            obstacles: &[],
            inputs: &vec![Vec2::zeros(); n],
            nominal: &s.nominal,
            goals: &s.goals,
            settled,
            robot_team: &vec![0; n],
            robot_group: &s.group,
            alphas: &vec![0.2; n],
            group_regions: &s.regions,
            moving: &s.moving,
            waiting: &vec![false; s.regions.len()],
            holds,
            waits_for,
            resource_regions: &[[0, 1]],
            virtual_walls: &vw,
            walls: &s.walls,
            discs: &[],
            opening: &opening,
            region_contains: &|r, p| if r == 0 { p.x <= 1.0 } else { p.x >= 1.0 },
        };
        classify(&m)
    }

    #[test]
    fn class_names_are_the_wire_names() {
        for c in [
            StallClass::HeadOnDoorway,
            StallClass::ResourceWait,
            StallClass::HeadOn,
            StallClass::CrowdAtGoal,
            StallClass::InTheWay,
            StallClass::BehindWall,
            StallClass::PinnedByObstacle,
            StallClass::BarrierWait,
            StallClass::Other,
        ] {
            assert_eq!(serde_json::to_string(&c).unwrap(), format!("\"{}\"", class_name(c)));
        }
    }

    #[test]
    fn two_groups_crossing_one_doorway_in_opposite_directions_meet_head_on() {
        let s = Scene {
            positions: vec![Vec2::new(0.9, 0.0), Vec2::new(1.1, 0.0)],
            nominal: vec![Vec2::new(0.2, 0.0), Vec2::new(-0.2, 0.0)],
            goals: vec![(Vec2::new(2.0, 0.0), true, 0.3), (Vec2::new(0.0, 0.0), true, 0.3)],
            group: vec![0, 1],
            regions: vec![RegionPair::new(0, 1), RegionPair::new(1, 0)],
            moving: vec![true, true],
            walls: Vec::new(),
        };
        let st = classify_scene(&s);
        assert_eq!(st.class, StallClass::HeadOnDoorway);
        assert_eq!((st.robots.clone(), st.groups.clone(), st.regions.clone()), (vec![0, 1], vec![0, 1], vec![0, 1]));
        assert!(st.doorway.is_some());
        assert_eq!(st.rows.len(), 2);
    }

    /// The holder of the lock drives to B's goal, where the group waiting
    /// for the lock stands: a standoff only the lock explains. Without the
    /// lock the same scene is a crowd at the goal.
    #[test]
    fn a_lock_holder_held_by_the_robot_waiting_for_its_lock_is_a_resource_wait() {
        let goal = Vec2::new(1.6, 0.0);
        let s = Scene {
            positions: vec![Vec2::new(1.399, 0.0), goal],
            nominal: vec![Vec2::new(0.2, 0.0), Vec2::zeros()],
            goals: vec![(goal, true, 0.1), (goal, true, 0.1)],
            group: vec![0, 1],
            regions: vec![RegionPair::new(0, 1), RegionPair::new(1, 1)],
            moving: vec![true, false],
            walls: Vec::new(),
        };
        let st = classify_locked(&s, &[false, true], &[Some(0), None], &[None, Some(0)]);
        assert_eq!(st.class, StallClass::ResourceWait);
        assert_eq!((st.robots.clone(), st.groups.clone(), st.regions.clone()), (vec![0, 1], vec![0, 1], vec![0, 1]));
        assert!(st.doorway.is_some());
        assert_eq!(st.rows.iter().map(|r| (r.robot, r.by)).collect::<Vec<_>>(), [(0, Blocker::Robot(1))]);
        assert!((st.rows[0].distance - 0.201).abs() < 1e-12);
        assert_eq!(classify_settled(&s, &[false, true]).class, StallClass::CrowdAtGoal);
        // No robot held and a group waiting for a lock: still the lock's stall.
        let idle = Scene { nominal: vec![Vec2::zeros(), Vec2::zeros()], ..s };
        let st = classify_locked(&idle, &[false, true], &[Some(0), None], &[None, Some(0)]);
        assert_eq!((st.class, st.robots), (StallClass::ResourceWait, vec![1]));
    }

    /// A group leaving A for B is held by a robot of a group waiting AT A
    /// on its way (a barrier wait): in the way, in A.
    #[test]
    fn a_robot_waiting_on_another_s_way_is_in_the_way() {
        let s = Scene {
            positions: vec![Vec2::new(0.5, 0.0), Vec2::new(0.701, 0.0)],
            nominal: vec![Vec2::new(0.2, 0.0), Vec2::zeros()],
            goals: vec![(Vec2::new(1.6, 0.0), true, 0.1), (Vec2::new(0.7, 0.0), true, 0.1)],
            group: vec![0, 1],
            regions: vec![RegionPair::new(0, 1), RegionPair::new(0, 0)],
            moving: vec![true, false],
            walls: Vec::new(),
        };
        let st = classify_settled(&s, &[false, true]);
        assert_eq!((st.class, st.robots.clone(), st.regions.clone()), (StallClass::InTheWay, vec![0, 1], vec![0]));
        assert_eq!(st.rows.len(), 1);
    }

    #[test]
    fn groups_whose_ways_cross_on_open_floor_meet_head_on_there() {
        let s = Scene {
            positions: vec![Vec2::new(0.3, 0.0), Vec2::new(0.5, 0.0)],
            nominal: vec![Vec2::new(0.2, 0.05), Vec2::new(-0.2, 0.05)],
            goals: vec![(Vec2::new(0.9, 1.0), true, 0.1), (Vec2::new(-0.9, 1.0), true, 0.1)],
            group: vec![0, 1],
            regions: vec![RegionPair::new(0, 2), RegionPair::new(0, 3)],
            moving: vec![true, true],
            walls: Vec::new(),
        };
        let st = classify_scene(&s);
        assert_eq!(st.class, StallClass::HeadOn);
        assert_eq!((st.robots.clone(), st.regions.clone()), (vec![0, 1], vec![0]));
    }

    #[test]
    fn robots_driving_to_one_goal_point_are_a_crowd_and_robots_at_their_own_stations_are_not() {
        let goal = Vec2::new(0.0, 0.0);
        let mut s = Scene {
            positions: vec![Vec2::new(-0.6, 0.1), Vec2::new(-0.6, -0.1), Vec2::new(-0.8, 0.0)],
            nominal: vec![Vec2::new(0.2, 0.0); 3],
            goals: vec![(goal, true, 0.3); 3],
            group: vec![0, 0, 1],
            regions: vec![RegionPair::new(0, 0), RegionPair::new(1, 0)],
            moving: vec![false, true],
            walls: Vec::new(),
        };
        s.positions[0] = Vec2::new(-0.4, 0.0);
        s.positions[1] = Vec2::new(-0.6, 0.0);
        let st = classify_scene(&s);
        assert_eq!(st.class, StallClass::CrowdAtGoal);
        assert_eq!(st.regions, vec![0]);
        assert!(st.robots.contains(&1) && st.robots.contains(&0));
        // The same robots each with a station of its own: no crowd.
        s.goals = vec![(Vec2::new(0.0, 1.0), false, 0.3), (Vec2::new(0.0, -1.0), false, 0.3), (Vec2::new(0.0, 2.0), false, 0.3)];
        s.nominal = vec![Vec2::new(0.2, 0.0); 3];
        assert_ne!(classify_scene(&s).class, StallClass::CrowdAtGoal);
    }

    #[test]
    fn a_robot_near_the_goal_but_not_yet_settled_in_the_region_is_held_by_the_one_at_the_goal() {
        // Robot 0 stands at the goal; robot 1, of the same group coming in,
        // is within the arrival radius but still in the doorway (unsettled).
        let goal = Vec2::new(0.0, 0.0);
        let s = Scene {
            positions: vec![goal, Vec2::new(0.2005, 0.0)],
            nominal: vec![Vec2::zeros(), Vec2::new(-0.2, 0.0)],
            goals: vec![(goal, true, 0.6); 2],
            group: vec![0, 0],
            regions: vec![RegionPair::new(1, 0)],
            moving: vec![true],
            walls: Vec::new(),
        };
        let st = classify_settled(&s, &[true, false]);
        assert_eq!((st.class, st.robots.clone(), st.regions.clone()), (StallClass::CrowdAtGoal, vec![0, 1], vec![0]));
        // Settled, robot 1 counts as arrived: nothing holds it.
        assert_ne!(classify_settled(&s, &[true, true]).class, StallClass::CrowdAtGoal);
    }

    #[test]
    fn a_robot_against_a_wall_that_crosses_its_way_is_behind_the_wall() {
        let s = Scene {
            positions: vec![Vec2::new(0.8, 0.0)],
            nominal: vec![Vec2::new(0.2, 0.0)],
            goals: vec![(Vec2::new(2.0, 0.0), true, 0.3)],
            group: vec![0],
            regions: vec![RegionPair::new(0, 0)],
            moving: vec![false],
            walls: vec![Segment::new(Vec2::new(1.0, -1.0), Vec2::new(1.0, 1.0))],
        };
        let st = classify_scene(&s);
        assert_eq!(st.class, StallClass::BehindWall);
        assert_eq!(st.rows.len(), 1);
        assert_eq!((st.rows[0].robot, st.rows[0].by), (0, Blocker::Wall(0)));
        assert!((st.rows[0].distance - 0.2).abs() < 1e-12);
    }

    #[test]
    fn a_robot_moving_away_from_its_neighbour_is_not_blocked_by_it() {
        let s = Scene {
            positions: vec![Vec2::new(0.0, 0.0), Vec2::new(0.2, 0.0)],
            nominal: vec![Vec2::new(-0.2, 0.0), Vec2::new(0.2, 0.0)],
            goals: vec![(Vec2::new(-2.0, 0.0), true, 0.3), (Vec2::new(2.0, 0.0), true, 0.3)],
            group: vec![0, 1],
            regions: vec![RegionPair::new(0, 1), RegionPair::new(1, 0)],
            moving: vec![true, true],
            walls: Vec::new(),
        };
        let st = classify_scene(&s);
        assert_eq!(st.class, StallClass::Other);
        assert!(st.rows.is_empty());
    }
}
