//! What a run's robots and controllers get wrong, and what they read.
//!
//! Faults (`Fault`, injected by `swarmcheck simulate`; `verify` simulates
//! none): a robot that executes no command for a while although every
//! controller assumes it does, a group that moves at a factor of its
//! commands, a robot whose reported position (to its own controller and to
//! the others') is off by a given size. The checks always use the true
//! positions.
//!
//! What a controller reads: the true positions with each reported
//! position's error (`measured`), and with the plan's `controller.latency`
//! where the points were that long ago (`stale`).
//!
//! Edge: plain data and arithmetic on positions.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::geom::Vec2;

/// A fault injected into a simulated run (`swarmcheck simulate --stop`,
/// `--slow`, `--position-error`); `verify` simulates none.
#[derive(Clone, Debug, PartialEq)]
pub enum Fault {
    /// The robot executes no command from `from` until `until` (s): it
    /// stands, while its controller and every other robot's assume it moves
    /// as commanded (the reference's Robotarium failure, Example 2).
    Stop { robot: usize, from: f64, until: f64 },
    /// The group's robots move at `factor` times their commanded input.
    Slow { group: usize, factor: f64 },
    /// The position the robot reports (to its own controller and to the
    /// others') is off by `size` metres, in a direction drawn once per run.
    PositionError { robot: usize, size: f64 },
}

/// Per robot, the error of the position it reports: a `PositionError`
/// fault's size in a direction drawn once per run (one draw per such fault,
/// in fault order), zero without one.
pub(super) fn position_offsets(faults: &[Fault], n: usize, rng: &mut ChaCha8Rng) -> Vec<Vec2> {
    let mut offsets = vec![Vec2::zeros(); n];
    for f in faults {
        if let Fault::PositionError { robot, size } = *f {
            let th = rng.gen_range(0.0..std::f64::consts::TAU);
            if let Some(o) = offsets.get_mut(robot) {
                *o = Vec2::new(th.cos(), th.sin()) * size;
            }
        }
    }
    offsets
}

/// The input robot `robot` of `group` executes at time `t` (s) when it
/// applies `applied`: none while a `Stop` holds it, scaled by a `Slow` of
/// its group.
pub(super) fn executed(faults: &[Fault], robot: usize, group: usize, t: f64, mut applied: Vec2) -> Vec2 {
    for f in faults {
        match *f {
            Fault::Stop { robot: r, from, until } if r == robot && t >= from && t < until => applied = Vec2::zeros(),
            Fault::Slow { group: h, factor } if h == group => applied *= factor,
            _ => {}
        }
    }
    applied
}

/// The positions the controllers see: the true ones, with each reported
/// position's error (borrowed when there is none, as in every `verify` run:
/// no copy on the hot path).
pub(super) fn measured<'a>(pos: &'a [Vec2], offsets: &[Vec2]) -> std::borrow::Cow<'a, [Vec2]> {
    if offsets.iter().all(|e| *e == Vec2::zeros()) {
        std::borrow::Cow::Borrowed(pos)
    } else {
        std::borrow::Cow::Owned(pos.iter().zip(offsets).map(|(p, e)| p + e).collect())
    }
}

/// With a latency of `lag` periods, the positions read now: where the
/// points `now` (with `history`, newest last) were `lag` periods ago,
/// linear between two steps (exact for straight motion), the oldest known
/// before that; `None` without a latency.
pub(super) fn stale(lag: f64, now: &[Vec2], history: &std::collections::VecDeque<Vec<Vec2>>) -> Option<Vec<Vec2>> {
    if lag <= 0.0 {
        return None;
    }
    let k = lag.floor() as usize;
    let frac = lag - k as f64;
    let back = |j: usize| -> &[Vec2] {
        let len = history.len();
        match j {
            0 => now,
            j if j <= len => &history[len - j],
            _ => history.front().map_or(now, |v| v.as_slice()),
        }
    };
    let (a, b) = (back(k), back(k + 1));
    Some(a.iter().zip(b).map(|(p, q)| p + (q - p) * frac).collect())
}
