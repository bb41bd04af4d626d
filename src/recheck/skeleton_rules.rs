//! The execution semantics of docs/plan-format.md, restated for the re-checker:
//! group states by name, one step at a time, barrier release by arrival
//! counting. Written apart from `skeleton::compose` so that a lasso or a
//! deadlock path is re-checked against the rules, not against the code that
//! produced it.

use std::collections::{BTreeMap, BTreeSet, VecDeque};

use crate::cert::evidence::{GroupPlace, StateRecord};
use crate::plan::{Group, Team};

/// What one group is doing, by controller state index.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum G {
    At(usize, bool),
    Moving(usize, usize),
}

/// The groups taking part: the teams' groups in order, with each group's team index.
pub struct Rules<'a> {
    pub groups: Vec<(usize, &'a Group)>,
    pub teams: Vec<&'a Team>,
}

impl<'a> Rules<'a> {
    pub fn new(teams: &[&'a Team]) -> Self {
        let groups = teams.iter().enumerate().flat_map(|(t, team)| team.groups.iter().map(move |g| (t, g))).collect();
        Rules { groups, teams: teams.to_vec() }
    }

    /// The sync label of group `g`'s state `q`, qualified by team: `(team, label)`.
    fn label(&self, g: usize, q: usize) -> Option<(usize, usize)> {
        let (t, gr) = self.groups[g];
        gr.lts.states[q].sync.map(|l| (t, l))
    }

    /// Releases every barrier whose participants all wait at it.
    fn release(&self, s: &mut [G]) {
        let mut labels = BTreeSet::new();
        for (g, x) in s.iter().enumerate() {
            if let G::At(q, true) = x {
                if let Some(l) = self.label(g, *q) {
                    labels.insert(l);
                }
            }
        }
        for l in labels {
            let participants: Vec<usize> =
                (0..self.groups.len()).filter(|&g| (0..self.groups[g].1.lts.states.len()).any(|q| self.label(g, q) == Some(l))).collect();
            let full = participants.iter().all(|&g| matches!(s[g], G::At(q, true) if self.label(g, q) == Some(l)));
            if full {
                for g in participants {
                    if let G::At(q, _) = s[g] {
                        s[g] = G::At(q, false);
                    }
                }
            }
        }
    }

    pub fn initial(&self) -> Vec<G> {
        let mut s: Vec<G> = self.groups.iter().map(|(_, g)| G::At(g.lts.initial, g.lts.states[g.lts.initial].sync.is_some())).collect();
        self.release(&mut s);
        s
    }

    pub fn enabled(&self, s: &[G], g: usize) -> bool {
        match s[g] {
            G::At(q, false) => self.groups[g].1.lts.succ[q].iter().any(|&q2| self.passage_free(s, g, q, q2)),
            G::At(_, true) => false,
            G::Moving(..) => true,
        }
    }

    /// Whether group `g` is able to step by its own state (for fairness: a
    /// lock only defers it).
    pub fn ready(&self, s: &[G], g: usize) -> bool {
        match s[g] {
            G::At(q, false) => !self.groups[g].1.lts.succ[q].is_empty(),
            G::At(_, true) => false,
            G::Moving(..) => true,
        }
    }

    /// The regions of group `g`'s move `q -> q2`, as an unordered pair.
    fn passage(&self, g: usize, q: usize, q2: usize) -> (usize, usize) {
        let st = &self.groups[g].1.lts.states;
        let (a, b) = (st[q].region, st[q2].region);
        (a.min(b), a.max(b))
    }

    /// Whether group `g` may start the move `q -> q2` in `s`: when a
    /// resource of the plan joins the two regions, fewer groups than its
    /// capacity are MOVING between them (either way).
    fn passage_free(&self, s: &[G], g: usize, q: usize, q2: usize) -> bool {
        let (a, b) = self.passage(g, q, q2);
        let resources = self.teams.first().map_or(&[][..], |t| &t.resources[..]);
        let Some(r) = resources.iter().find(|r| a != b && r.regions[0] == a && r.regions[1] == b) else { return true };
        let moving = (0..s.len()).filter(|&h| matches!(s[h], G::Moving(x, y) if self.passage(h, x, y) == (a, b))).count();
        moving < r.capacity as usize
    }

    /// Every state one step of some group leads to (a deadlock leads to itself).
    pub fn successors(&self, s: &[G]) -> Vec<Vec<G>> {
        let mut out: Vec<Vec<G>> = (0..s.len()).flat_map(|g| self.group_successors(s, g)).collect();
        if out.is_empty() {
            out.push(s.to_vec());
        }
        out
    }

    /// Every state one step of group `g` leads to.
    fn group_successors(&self, s: &[G], g: usize) -> Vec<Vec<G>> {
        match s[g] {
            G::At(q, false) => self.groups[g].1.lts.succ[q]
                .iter()
                .filter(|&&q2| self.passage_free(s, g, q, q2))
                .map(|&q2| {
                    let mut t = s.to_vec();
                    t[g] = G::Moving(q, q2);
                    t
                })
                .collect(),
            G::Moving(_, q2) => {
                let mut t = s.to_vec();
                t[g] = G::At(q2, self.groups[g].1.lts.states[q2].sync.is_some());
                self.release(&mut t);
                vec![t]
            }
            G::At(_, true) => Vec::new(),
        }
    }

    /// The regions true in `s`: of every group, or of group `only`.
    /// The regions group `g` occupies in `s` (twice the same when AT).
    pub fn regions_of(&self, s: &[G], g: usize) -> [usize; 2] {
        let st = &self.groups[g].1.lts.states;
        match &s[g] {
            G::At(q, _) => [st[*q].region; 2],
            G::Moving(a, b) => [st[*a].region, st[*b].region],
        }
    }

    pub fn true_regions(&self, s: &[G], only: Option<usize>, names: &[String]) -> BTreeSet<String> {
        let mut out = BTreeSet::new();
        for (g, x) in s.iter().enumerate() {
            if only.is_some_and(|o| o != g) {
                continue;
            }
            let st = &self.groups[g].1.lts.states;
            match x {
                G::At(q, _) => {
                    out.insert(names[st[*q].region].clone());
                }
                G::Moving(a, b) => {
                    out.insert(names[st[*a].region].clone());
                    out.insert(names[st[*b].region].clone());
                }
            }
        }
        out
    }

    /// Reads a certificate state: every group of the plan, AT a state or MOVING between two.
    pub fn parse_state(&self, v: &StateRecord) -> Result<Vec<G>, String> {
        let groups = &v.groups;
        if groups.len() != self.groups.len() {
            return Err(format!("a state lists {} groups, the plan has {}", groups.len(), self.groups.len()));
        }
        let mut s = Vec::new();
        for (t, g) in &self.groups {
            // Listed by name, or by team/name when the state spans several teams.
            let key = if self.teams.len() > 1 { format!("{}/{}", self.teams[*t].name, g.name) } else { g.name.clone() };
            let x = groups.get(&key).ok_or_else(|| format!("a state does not list group {key}"))?;
            let find = |n: &str| -> Result<usize, String> {
                g.lts.states.iter().position(|st| st.name == n).ok_or_else(|| format!("group {} has no state {n:?}", g.name))
            };
            match x {
                GroupPlace::At { at, waiting, .. } => s.push(G::At(find(at)?, *waiting)),
                GroupPlace::Moving { moving: [a, b], .. } => s.push(G::Moving(find(a)?, find(b)?)),
            }
        }
        Ok(s)
    }

    /// The most robots in `region` at once over the reachable states (a group
    /// AT a state there or, unless `settled_only`, MOVING from or to it
    /// counts), or None past `limit`.
    pub fn max_in_region(&self, region: usize, settled_only: bool, limit: usize) -> Option<usize> {
        let count = |s: &[G]| -> usize {
            s.iter()
                .enumerate()
                .filter(|(g, x)| {
                    let st = &self.groups[*g].1.lts.states;
                    match x {
                        G::At(q, _) => st[*q].region == region,
                        G::Moving(a, b) => !settled_only && (st[*a].region == region || st[*b].region == region),
                    }
                })
                .map(|(g, _)| self.groups[g].1.robots.len())
                .sum()
        };
        let init = self.initial();
        let mut seen: BTreeMap<Vec<G>, ()> = BTreeMap::new();
        seen.insert(init.clone(), ());
        let mut queue = VecDeque::from([init]);
        let mut best = 0;
        while let Some(s) = queue.pop_front() {
            best = best.max(count(&s));
            for t in self.successors(&s) {
                if !seen.contains_key(&t) {
                    if seen.len() >= limit {
                        return None;
                    }
                    seen.insert(t.clone(), ());
                    queue.push_back(t);
                }
            }
        }
        Some(best)
    }

    /// As [`Self::explore`], expanding from each state only the steps of
    /// one group: of the groups that can step, the one with the fewest
    /// steps, the first of them in order (the producer's persistent sets,
    /// docs/certificate-format.md). Its count is the producer's.
    pub fn explore_persistent(&self, limit: usize) -> Option<(usize, bool)> {
        self.breadth_first(limit, |s| {
            let steps = |g: usize| match s[g] {
                G::At(q, false) => self.groups[g].1.lts.succ[q].len(),
                G::At(_, true) => 0,
                G::Moving(..) => 1,
            };
            match (0..s.len()).filter(|&g| self.enabled(s, g)).min_by_key(|&g| (steps(g), g)) {
                Some(g) => self.group_successors(s, g),
                None => Vec::new(),
            }
        })
    }

    /// Breadth-first reachability: the number of states and whether a deadlock exists, or None past `limit`.
    pub fn explore(&self, limit: usize) -> Option<(usize, bool)> {
        self.breadth_first(limit, |s| self.successors(s))
    }

    /// Breadth-first search from the initial state over `expand`: the number
    /// of states and whether one has no group able to step, or None past `limit`.
    fn breadth_first(&self, limit: usize, expand: impl Fn(&[G]) -> Vec<Vec<G>>) -> Option<(usize, bool)> {
        let init = self.initial();
        let mut seen: BTreeMap<Vec<G>, ()> = BTreeMap::new();
        seen.insert(init.clone(), ());
        let mut queue = VecDeque::from([init]);
        let mut deadlock = false;
        while let Some(s) = queue.pop_front() {
            if (0..s.len()).all(|g| !self.enabled(&s, g)) {
                deadlock = true;
            }
            for t in expand(&s) {
                if !seen.contains_key(&t) {
                    if seen.len() >= limit {
                        return None;
                    }
                    seen.insert(t.clone(), ());
                    queue.push_back(t);
                }
            }
        }
        Some((seen.len(), deadlock))
    }
}
