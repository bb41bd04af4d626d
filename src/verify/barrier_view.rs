//! The barrier family's configurations and infeasibility certificates in
//! the certificate's words: names for indices, rounded numbers, and the
//! controller's row kinds mapped variant by variant onto the wire's
//! `RowSource`.

use crate::barrier::configuration::{Config, TeamModel};
use crate::barrier::constraints::{BoxSide, JointKind, RowKind};
use crate::barrier::exact_qp::FarkasCertificate;
use crate::barrier::joint_farkas::JointFarkas;
use crate::cert::evidence::{
    BoxSideRecord, Configuration, FarkasEvidence, FarkasTermRecord, GroupOccupancy, JointFarkasEvidence, JointFarkasTermRecord,
    JointRowSource, MoveRef, PlacedObstacle, PlacedRobot, RowSource,
};
use crate::cert::model::{point, round};
use crate::plan::RegionPair;

/// The certificate's name for a controller row kind, written out variant by
/// variant so that renaming one in the controller changes no certificate byte.
fn row_source(kind: RowKind) -> RowSource {
    match kind {
        RowKind::Robot { j } => RowSource::Robot(j),
        RowKind::Obstacle { j } => RowSource::Obstacle(j),
        RowKind::Wall { segment } => RowSource::Wall(segment),
        RowKind::Disc { k } => RowSource::Disc(k),
        RowKind::RegionBoundary { segment } => RowSource::RegionBoundary(segment),
        RowKind::SpeedBox { side } => RowSource::SpeedBox(match side {
            BoxSide::XMax => BoxSideRecord::XMax,
            BoxSide::XMin => BoxSideRecord::XMin,
            BoxSide::YMax => BoxSideRecord::YMax,
            BoxSide::YMin => BoxSideRecord::YMin,
        }),
    }
}

/// An infeasibility certificate of one robot's QP in the certificate's words.
pub(super) fn farkas_view(model: &TeamModel, robot: usize, c: &FarkasCertificate) -> FarkasEvidence {
    FarkasEvidence {
        robot: model.roster.robot(robot).name.clone(),
        margin: round(c.margin()),
        terms: c
            .terms
            .iter()
            .map(|t| FarkasTermRecord { row: row_source(t.row.kind), a: point(t.row.a), b: round(t.row.b), y: round(t.y) })
            .collect(),
    }
}

/// An infeasibility certificate of a joint QP in the certificate's words.
pub(super) fn joint_farkas_view(model: &TeamModel, c: &JointFarkas) -> JointFarkasEvidence {
    let name = |i: usize| model.roster.robots().get(i).map(|r| r.name.clone()).unwrap_or_else(|| format!("robot {i}"));
    JointFarkasEvidence {
        margin: round(c.margin()),
        terms: c
            .terms
            .iter()
            .map(|(r, y)| JointFarkasTermRecord {
                row: match r.kind {
                    JointKind::Pair { .. } => JointRowSource::Pair,
                    JointKind::Own { kind, .. } => JointRowSource::Own(row_source(kind)),
                },
                robot: name(r.i),
                a: point(r.a_i),
                other: r.other.map(|(j, _)| name(j)),
                a_other: r.other.map(|(_, a)| point(a)),
                b: round(r.b),
                y: round(*y),
            })
            .collect(),
    }
}

/// A move by its group's and states' names.
pub(super) fn move_ref(model: &TeamModel, move_index: usize) -> MoveRef {
    let mv = &model.moves[move_index];
    MoveRef {
        group: model.roster.group(mv.group).name.clone(),
        from: model.state_names[mv.group][mv.from_state].clone(),
        to: model.state_names[mv.group][mv.to_state].clone(),
    }
}

/// A configuration as the certificate shows it (region and state names, rounded positions).
pub fn config_view(model: &TeamModel, c: &Config) -> Configuration {
    let w = c.deployed.as_ref();
    let region = |r: usize| model.compiled.region_names[r].clone();
    Configuration {
        mv: move_ref(model, c.move_index),
        occupancy: c
            .occupancy
            .iter()
            .enumerate()
            .map(|(g, &RegionPair { from: a, to: b })| GroupOccupancy {
                group: model.roster.group(g).name.clone(),
                from: region(a),
                to: region(b),
            })
            .collect(),
        robots: c
            .robots
            .iter()
            .enumerate()
            .map(|(i, p)| PlacedRobot {
                name: model.roster.robot(i).name.clone(),
                group: model.roster.group(model.roster.group_of(i)).name.clone(),
                position: point(*p),
                estimate_error: w.map(|w| point(w.errors[i])),
                previous_velocity: w.map(|w| point(w.previous[i])),
                heading: w
                    .zip(model.deployed.as_ref())
                    .filter(|(_, d)| d.models[model.roster.group_of(i)].unicycle().is_some())
                    .map(|(w, _)| round(w.headings[i])),
            })
            .collect(),
        obstacles: c
            .obstacles
            .iter()
            .enumerate()
            .map(|(j, p)| PlacedObstacle {
                name: model.compiled.obstacles[j].name.clone(),
                position: point(*p),
                estimate_error: w.map(|w| point(w.obstacle_errors[j])),
                previous_velocity: w.map(|w| point(w.obstacle_previous[j])),
            })
            .collect(),
    }
}
