//! The resource limits of one run: how many states an exploration may
//! generate, how many bytes its tables may take, and the wall-clock deadline
//! of the whole run. Every search of the composition or the product, every
//! sampling and simulation loop and every solver call asks its [`Budget`];
//! a limit that is hit is a [`Limit`], which the family turns into an
//! `inconclusive` obligation naming it (never a verdict).
//!
//! Bytes are the exploration's own tables (packed states, hash slots, the
//! depth-first stacks), as each search estimates them from its vectors'
//! capacities: not the process's resident size, but what grows with the
//! state space. The deadline is shared by everything in the run, so a
//! `--timeout` bounds the run as a whole: once it has passed, every check
//! still to come stops at its first look at the clock and says so.

use std::fmt;
use std::time::{Duration, Instant};

/// The limits of one run. Cheap to copy; the deadline is absolute.
#[derive(Clone, Copy, Debug)]
pub struct Budget {
    pub max_states: usize,
    pub max_bytes: usize,
    timeout: Option<Duration>,
    deadline: Option<Instant>,
}

/// A limit that was hit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Limit {
    /// More than `limit` states.
    States { limit: usize },
    /// The tables exceed `limit` bytes.
    Bytes { limit: usize },
    /// The run's `timeout` has passed.
    Time { timeout: Duration },
}

impl fmt::Display for Limit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Limit::States { limit } => write!(f, "state limit reached: more than {limit} states (--max-states)"),
            Limit::Bytes { limit } => {
                write!(f, "memory limit reached: the search's tables exceed {} MiB (--max-memory)", limit / (1 << 20))
            }
            Limit::Time { timeout } => write!(f, "timeout: the run's {} s were used up (--timeout)", timeout.as_secs_f64()),
        }
    }
}

impl Budget {
    /// Limits starting now: the deadline is `timeout` from this call.
    pub fn new(max_states: usize, max_bytes: usize, timeout: Option<Duration>) -> Budget {
        Budget { max_states, max_bytes, timeout, deadline: timeout.map(|t| Instant::now() + t) }
    }

    /// Only a state limit (no memory limit, no deadline): tests and the re-checker.
    pub fn states(max_states: usize) -> Budget {
        Budget::new(max_states, usize::MAX, None)
    }

    /// No limit at all: replays, which re-run what a bounded run produced.
    pub fn unlimited() -> Budget {
        Budget::new(usize::MAX, usize::MAX, None)
    }

    /// `Err` when `states` exceeds the state limit, `bytes` the memory limit,
    /// or the deadline has passed (reading the clock costs some 25 ns, small
    /// beside generating a state).
    pub fn check(&self, states: usize, bytes: usize) -> Result<(), Limit> {
        if states > self.max_states {
            return Err(Limit::States { limit: self.max_states });
        }
        if bytes > self.max_bytes {
            return Err(Limit::Bytes { limit: self.max_bytes });
        }
        self.check_time()
    }

    /// `Err` when the deadline has passed.
    pub fn check_time(&self) -> Result<(), Limit> {
        match (self.deadline, self.timeout) {
            (Some(d), Some(timeout)) if Instant::now() >= d => Err(Limit::Time { timeout }),
            _ => Ok(()),
        }
    }

    /// The time left before the deadline (`None`: no deadline).
    pub fn remaining(&self) -> Option<Duration> {
        self.deadline.map(|d| d.saturating_duration_since(Instant::now()))
    }

    /// A solver's time limit in milliseconds: `per_call_ms` (0 = none), cut
    /// to the time left before the deadline (at least 1 ms, so that 0 never
    /// means "unlimited" by accident).
    pub fn solver_ms(&self, per_call_ms: u64) -> u64 {
        match self.remaining() {
            None => per_call_ms,
            Some(left) => {
                let left = (left.as_millis().min(u64::MAX as u128) as u64).max(1);
                if per_call_ms == 0 {
                    left
                } else {
                    per_call_ms.min(left)
                }
            }
        }
    }
}

/// Bytes held by a vector's buffer.
pub fn vec_bytes<T>(v: &Vec<T>) -> usize {
    v.capacity() * std::mem::size_of::<T>()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_limit_is_named_when_hit() {
        let b = Budget::new(10, 100, None);
        assert_eq!(b.check(10, 100), Ok(()));
        assert_eq!(b.check(11, 0), Err(Limit::States { limit: 10 }));
        assert_eq!(b.check(1, 101), Err(Limit::Bytes { limit: 100 }));
        let past = Budget::new(10, 100, Some(Duration::ZERO));
        assert_eq!(past.check(0, 0), Err(Limit::Time { timeout: Duration::ZERO }));
        assert_eq!(past.check_time(), Err(Limit::Time { timeout: Duration::ZERO }));
        assert!(Limit::Bytes { limit: 1 << 30 }.to_string().contains("1024 MiB"));
    }

    #[test]
    fn solver_limits_are_cut_to_the_deadline_and_never_zero() {
        assert_eq!(Budget::states(1).solver_ms(60_000), 60_000);
        assert_eq!(Budget::states(1).solver_ms(0), 0);
        let past = Budget::new(1, 1, Some(Duration::ZERO));
        assert_eq!(past.solver_ms(60_000), 1);
        assert_eq!(past.solver_ms(0), 1);
        let later = Budget::new(1, 1, Some(Duration::from_secs(3600)));
        assert_eq!(later.solver_ms(60_000), 60_000);
    }
}
