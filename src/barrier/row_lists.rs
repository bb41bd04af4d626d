//! Every robot's rows of one control period, stored end to end in one
//! buffer (robot `i`'s are `rows[ends[i - 1]..ends[i]]`): a period, or a
//! sampled configuration, allocates once for all its robots instead of once
//! per robot, and the lists are read as slices as before.
//!
//! Edge: plain data over `constraints::Row`; `controller` fills it.

use std::ops::Index;

use rayon::prelude::*;

use super::constraints::{Row, PARALLEL_MIN};

/// Per robot, a list of rows.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RowLists {
    rows: Vec<Row>,
    ends: Vec<usize>,
}

/// Robots per piece when the lists are built over the threads.
const CHUNK: usize = 32;

impl RowLists {
    /// The lists `fill(i, out)` appends for every robot `i < n`, in robot
    /// order: on the rayon pool from [`PARALLEL_MIN`] robots (in pieces of
    /// [`CHUNK`] robots, each with its own buffer, joined in order), one
    /// after another below. Each robot's rows depend only on its own
    /// computation, so the lists are the same for any number of threads.
    pub fn per_robot(n: usize, fill: impl Fn(usize, &mut Vec<Row>) + Sync) -> RowLists {
        if n < PARALLEL_MIN {
            let mut lists = RowLists { rows: Vec::new(), ends: Vec::with_capacity(n) };
            for i in 0..n {
                lists.push_with(|out| fill(i, out));
                if i == 0 {
                    // Room for the others at twice the first's count: most
                    // periods then grow the buffer once at most.
                    lists.rows.reserve(2 * lists.rows.len() * (n - 1));
                }
            }
            return lists;
        }
        let pieces: Vec<RowLists> = (0..n)
            .into_par_iter()
            .fold_chunks(CHUNK, RowLists::default, |mut piece, i| {
                piece.push_with(|out| fill(i, out));
                piece
            })
            .collect();
        let mut lists = RowLists { rows: Vec::with_capacity(pieces.iter().map(|p| p.rows.len()).sum()), ends: Vec::with_capacity(n) };
        for piece in pieces {
            let base = lists.rows.len();
            lists.rows.extend_from_slice(&piece.rows);
            lists.ends.extend(piece.ends.iter().map(|e| base + e));
        }
        lists
    }

    /// Empty, with room for `robots` lists of `rows` rows in all.
    pub fn with_capacity(robots: usize, rows: usize) -> RowLists {
        RowLists { rows: Vec::with_capacity(rows), ends: Vec::with_capacity(robots) }
    }

    /// The next robot's list: the rows `fill` appends.
    pub fn push_with(&mut self, fill: impl FnOnce(&mut Vec<Row>)) {
        fill(&mut self.rows);
        self.ends.push(self.rows.len());
    }

    /// The next robot's list.
    pub fn push(&mut self, rows: impl IntoIterator<Item = Row>) {
        self.push_with(|out| out.extend(rows));
    }

    /// The number of robots.
    pub fn len(&self) -> usize {
        self.ends.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ends.is_empty()
    }

    /// The robots' lists in robot order.
    pub fn iter(&self) -> impl Iterator<Item = &[Row]> + '_ {
        (0..self.len()).map(|i| &self[i])
    }
}

impl Index<usize> for RowLists {
    type Output = [Row];

    fn index(&self, i: usize) -> &[Row] {
        let start = if i == 0 { 0 } else { self.ends[i - 1] };
        &self.rows[start..self.ends[i]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::barrier::constraints::RowKind;
    use crate::geom::Vec2;

    fn row(i: usize, k: usize) -> Row {
        Row { a: Vec2::new(i as f64, k as f64), b: 1.0, kind: RowKind::Robot { j: k } }
    }

    /// Built over the threads or one after another, the lists are each
    /// robot's own rows, in robot order, empty ones included.
    #[test]
    fn the_lists_are_each_robots_rows_in_order_on_any_path() {
        for n in [0, 1, 5, PARALLEL_MIN - 1, PARALLEL_MIN, 3 * CHUNK + 7 + PARALLEL_MIN] {
            let lists = RowLists::per_robot(n, |i, out| out.extend((0..i % 4).map(|k| row(i, k))));
            assert_eq!(lists.len(), n);
            for i in 0..n {
                let own: Vec<Row> = (0..i % 4).map(|k| row(i, k)).collect();
                assert_eq!(&lists[i], own.as_slice(), "robot {i} of {n}");
            }
            assert_eq!(lists.iter().count(), n);
        }
    }
}
