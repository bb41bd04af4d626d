//! The barrier family's own re-check of a configuration before it is
//! written: rounded as its counterexample file will hold it, placement
//! rules checked, and re-solved with the re-check solver
//! ([`Solver::Recheck`]); a feasibility failure stands only with a verifying
//! Farkas certificate. `recheck` (the crate's module) re-checks the written
//! file again, independently of this code.

use crate::barrier::configuration::{evaluate, Config, Draws, Evaluation, Property, PropertyStatus, TeamModel};
use crate::barrier::controller::Solver;
use crate::barrier::deadlock::RoadmapModel;
use crate::barrier::joint_farkas::JointFarkas;
use crate::cert::model::round;
use crate::geom::Vec2;

/// `c` as its file will hold it: every coordinate rounded by `cert::model::round`.
pub(super) fn rounded(c: &Config) -> Config {
    let r = |p: &Vec2| Vec2::new(round(p.x), round(p.y));
    let all = |v: &[Vec2]| v.iter().map(r).collect();
    Config {
        move_index: c.move_index,
        occupancy: c.occupancy.clone(),
        robots: all(&c.robots),
        obstacles: all(&c.obstacles),
        deployed: c.deployed.as_ref().map(|w| Draws {
            errors: all(&w.errors),
            previous: all(&w.previous),
            headings: w.headings.iter().map(|&t| round(t)).collect(),
            obstacle_errors: all(&w.obstacle_errors),
            obstacle_previous: all(&w.obstacle_previous),
        }),
    }
}

/// What the independent re-check says about one configuration and property.
#[derive(Clone, Debug, PartialEq)]
pub enum ConfigurationRecheck {
    /// The violation is reproduced (feasible: with a verifying Farkas certificate).
    Confirmed { margin: f64 },
    /// The re-solve shows no violation (or the configuration breaks a placement rule).
    NotReproduced { reason: String },
}

/// Re-checks one configuration: placement rules, then the re-check solver
/// ([`Solver::Recheck`]) on the configuration as given (already rounded).
pub fn recheck(model: &TeamModel, c: &Config, property: Property) -> ConfigurationRecheck {
    if !model.valid(c) {
        return ConfigurationRecheck::NotReproduced { reason: "the configuration breaks a placement rule".into() };
    }
    let e = evaluate(model, c, Solver::Recheck);
    let ch = e.checks[property.index()];
    let ok = ch.status == PropertyStatus::Fails
        && (property != Property::Feasible
            || (!e.certificates.is_empty() && e.certificates.iter().all(|(_, c)| c.verifies()))
            || e.joint_certificate.as_ref().is_some_and(JointFarkas::verifies));
    if ok {
        ConfigurationRecheck::Confirmed { margin: ch.margin }
    } else {
        ConfigurationRecheck::NotReproduced { reason: format!("re-solve gives {:?} with margin {}", ch.status, round(ch.margin)) }
    }
}

/// Re-checks a deadlock configuration: a robot stopped with a wall before its goal, uncovered.
pub(super) fn recheck_deadlock(model: &TeamModel, roadmap: Option<&RoadmapModel>, c: &Config) -> bool {
    if !model.valid(c) {
        return false;
    }
    let e = evaluate(model, c, Solver::Recheck);
    deadlocked(model, roadmap, c, &e)
}

/// A robot of `c` stopped by the barrier with a wall before its goal, and no roadmap route from where it is.
pub(super) fn deadlocked(model: &TeamModel, roadmap: Option<&RoadmapModel>, c: &Config, e: &Evaluation) -> bool {
    e.stopped.iter().any(|i| {
        e.wall_blocked.contains(i) && !roadmap.is_some_and(|r| r.covers(model, c.robots[*i], c.occupancy[model.roster.group_of(*i)]))
    })
}
