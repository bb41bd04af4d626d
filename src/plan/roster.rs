//! The roster of a selection of a plan's teams: who is who, numbered once.
//!
//! The teams of the selection come in its order; their groups follow one
//! another team by team (each team's in its `groups` order), and so do the
//! robots, group by group; the sync labels are numbered over all teams (a
//! team's own label `l` is the global label `labels.start + l`: groups of
//! different teams never share a barrier). Per global label the roster
//! holds its participants, the groups whose controller has a state with it
//! (sorted). The barrier model (`TeamModel`), the closed loop's `World` and
//! the discrete `Composition` all read names and indices from here.

use std::ops::Range;

use super::model::{Group, Plan, Team};

/// A team of the roster: its name and the ranges of its groups, robots and
/// sync labels (global indices).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TeamEntry {
    pub name: String,
    pub groups: Range<usize>,
    pub robots: Range<usize>,
    pub labels: Range<usize>,
}

/// A group of the roster: its name, its team (an index into the roster's
/// teams) and the range of its robots.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GroupEntry {
    pub name: String,
    pub team: usize,
    pub robots: Range<usize>,
}

/// A robot of the roster: its name and its group (an index into the
/// roster's groups).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RobotEntry {
    pub name: String,
    pub group: usize,
}

/// The teams, groups and robots of a selection of teams, numbered in its
/// order, with each sync label's participants (see the module comment).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Roster {
    teams: Vec<TeamEntry>,
    groups: Vec<GroupEntry>,
    robots: Vec<RobotEntry>,
    /// Per global label: the groups whose controller has it, sorted.
    participants: Vec<Vec<usize>>,
}

/// The sync labels of a group's controller states, sorted, without duplicates.
fn group_labels(group: &Group) -> Vec<usize> {
    let mut labels: Vec<usize> = group.lts.states.iter().filter_map(|s| s.sync).collect();
    labels.sort_unstable();
    labels.dedup();
    labels
}

/// The teams of `plan` led by `plan.teams[lead]` (that team, then every
/// other in plan order), the order of [`Roster::led_by`]; `None` if `lead`
/// is out of range.
pub fn teams_led_by(plan: &Plan, lead: usize) -> Option<Vec<&Team>> {
    let first = plan.teams.get(lead)?;
    let others = plan.teams.iter().enumerate().filter(|&(k, _)| k != lead).map(|(_, t)| t);
    Some(std::iter::once(first).chain(others).collect())
}

impl Roster {
    /// The roster of `teams`, in the order given. A state's label beyond
    /// its team's `sync_labels` (only in hand-built teams: the loader
    /// rejects it) makes no participant.
    pub fn of_teams(teams: &[&Team]) -> Roster {
        let mut roster = Roster::default();
        for team in teams {
            roster.push(team);
        }
        roster
    }

    /// The roster of every team of `plan`, in plan order (roster index ==
    /// plan index).
    pub fn of_plan(plan: &Plan) -> Roster {
        Roster::of_teams(&plan.teams.iter().collect::<Vec<_>>())
    }

    /// The roster led by `plan.teams[lead]`: that team first, then every
    /// other in plan order; `None` if `lead` is out of range.
    pub fn led_by(plan: &Plan, lead: usize) -> Option<Roster> {
        teams_led_by(plan, lead).map(|teams| Roster::of_teams(&teams))
    }

    fn push(&mut self, team: &Team) {
        let t = self.teams.len();
        let (first_group, first_robot, base) = (self.groups.len(), self.robots.len(), self.participants.len());
        self.participants.extend((0..team.sync_labels.len()).map(|_| Vec::new()));
        for group in &team.groups {
            let g = self.groups.len();
            for l in group_labels(group) {
                if let Some(parts) = self.participants[base..].get_mut(l) {
                    parts.push(g);
                }
            }
            let first = self.robots.len();
            self.robots.extend(group.robots.iter().map(|r| RobotEntry { name: r.clone(), group: g }));
            self.groups.push(GroupEntry { name: group.name.clone(), team: t, robots: first..self.robots.len() });
        }
        self.teams.push(TeamEntry {
            name: team.name.clone(),
            groups: first_group..self.groups.len(),
            robots: first_robot..self.robots.len(),
            labels: base..self.participants.len(),
        });
    }

    pub fn teams(&self) -> &[TeamEntry] {
        &self.teams
    }

    pub fn groups(&self) -> &[GroupEntry] {
        &self.groups
    }

    pub fn robots(&self) -> &[RobotEntry] {
        &self.robots
    }

    pub fn team(&self, t: usize) -> &TeamEntry {
        &self.teams[t]
    }

    pub fn group(&self, g: usize) -> &GroupEntry {
        &self.groups[g]
    }

    pub fn robot(&self, i: usize) -> &RobotEntry {
        &self.robots[i]
    }

    /// The group of robot `i`.
    pub fn group_of(&self, i: usize) -> usize {
        self.robots[i].group
    }

    /// The first robot of group `g`; `None` when it has none or there is no such group.
    pub fn first_robot(&self, g: usize) -> Option<usize> {
        self.groups.get(g).and_then(|e| e.robots.clone().next())
    }

    /// The team of robot `i`.
    pub fn team_of(&self, i: usize) -> usize {
        self.groups[self.robots[i].group].team
    }

    /// The name of group `g`'s team.
    pub fn team_name_of_group(&self, g: usize) -> &str {
        &self.teams[self.groups[g].team].name
    }

    /// The number of sync labels over all teams.
    pub fn num_labels(&self) -> usize {
        self.participants.len()
    }

    /// The global index of team `t`'s own sync label `l`.
    pub fn global_label(&self, t: usize, l: usize) -> usize {
        self.teams[t].labels.start + l
    }

    /// The groups whose controller has the global sync label `label`, sorted.
    pub fn label_participants(&self, label: usize) -> &[usize] {
        &self.participants[label]
    }

    /// The groups whose controller has team `t`'s own sync label `l`,
    /// sorted; `None` when either is out of range.
    pub fn participants(&self, t: usize, l: usize) -> Option<&[usize]> {
        let labels = self.teams.get(t)?.labels.clone();
        self.participants[labels].get(l).map(Vec::as_slice)
    }

    /// Per own sync label of team `t`: its participants (see [`Roster::participants`]).
    pub fn team_participants(&self, t: usize) -> &[Vec<usize>] {
        &self.participants[self.teams[t].labels.clone()]
    }

    /// The groups' names, in roster order.
    pub fn group_names(&self) -> Vec<String> {
        self.groups.iter().map(|g| g.name.clone()).collect()
    }

    /// The robot named `name`, if any.
    pub fn robot_index(&self, name: &str) -> Option<usize> {
        self.robots.iter().position(|r| r.name == name)
    }

    /// The first group named `name`, if any (group names are unique only
    /// within a team).
    pub fn group_index(&self, name: &str) -> Option<usize> {
        self.groups.iter().position(|g| g.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::{Lts, LtsState, Resource, RobotModel, Spec};

    fn state(region: usize, sync: Option<usize>) -> LtsState {
        LtsState { name: format!("q{region}"), region, sync }
    }

    fn group(name: &str, robots: usize, states: Vec<LtsState>) -> Group {
        let n = states.len();
        let lts = Lts { states, initial: 0, succ: (0..n).map(|q| vec![(q + 1) % n]).collect() };
        let robots = (0..robots).map(|k| format!("{name}.{k}")).collect();
        Group { name: name.into(), robots, lts, json_path: String::new(), run: None }
    }

    fn team(name: &str, groups: Vec<Group>, labels: usize) -> Team {
        let spec = Spec { text: "true".into(), formula: crate::ltl::Formula::True, json_path: String::new() };
        Team {
            name: name.into(),
            max_speed: 0.2,
            model: RobotModel::default(),
            swarm: spec,
            robot: Vec::new(),
            groups,
            sync_labels: (0..labels).map(|l| format!("s{l}")).collect(),
            resources: Vec::<Resource>::new(),
        }
    }

    /// Team `a`: groups a0 (2 robots, label 0 twice and label 1) and a1 (1
    /// robot, label 0); team `b`: b0 (3 robots, no label) and b1 (1 robot, label 0).
    fn two_teams() -> (Team, Team) {
        let a = team(
            "a",
            vec![
                group("a0", 2, vec![state(0, Some(0)), state(1, Some(1)), state(2, Some(0))]),
                group("a1", 1, vec![state(0, Some(0)), state(1, None)]),
            ],
            2,
        );
        let b = team("b", vec![group("b0", 3, vec![state(0, None)]), group("b1", 1, vec![state(1, Some(0))])], 1);
        (a, b)
    }

    #[test]
    fn teams_groups_robots_and_labels_are_numbered_across_teams() {
        let (a, b) = two_teams();
        let r = Roster::of_teams(&[&a, &b]);
        let t = r.teams();
        assert_eq!((t[0].name.as_str(), t[0].groups.clone(), t[0].robots.clone(), t[0].labels.clone()), ("a", 0..2, 0..3, 0..2));
        assert_eq!((t[1].name.as_str(), t[1].groups.clone(), t[1].robots.clone(), t[1].labels.clone()), ("b", 2..4, 3..7, 2..3));
        let groups: Vec<(&str, usize, Range<usize>)> = r.groups().iter().map(|g| (g.name.as_str(), g.team, g.robots.clone())).collect();
        assert_eq!(groups, [("a0", 0, 0..2), ("a1", 0, 2..3), ("b0", 1, 3..6), ("b1", 1, 6..7)]);
        let robots: Vec<(&str, usize)> = r.robots().iter().map(|x| (x.name.as_str(), x.group)).collect();
        assert_eq!(robots, [("a0.0", 0), ("a0.1", 0), ("a1.0", 1), ("b0.0", 2), ("b0.1", 2), ("b0.2", 2), ("b1.0", 3)]);
        assert_eq!((r.group_of(4), r.team_of(4), r.team_name_of_group(3)), (2, 1, "b"));
        assert_eq!((r.first_robot(2), r.first_robot(4)), (Some(3), None));
        assert_eq!((r.robot_index("b1.0"), r.group_index("a1"), r.group_index("c")), (Some(6), Some(1), None));
    }

    #[test]
    fn participants_are_per_team_label_sorted_and_deduplicated() {
        let (a, b) = two_teams();
        let r = Roster::of_teams(&[&a, &b]);
        assert_eq!(r.num_labels(), 3);
        assert_eq!(r.participants(0, 0), Some(&[0, 1][..]));
        assert_eq!(r.participants(0, 1), Some(&[0][..]));
        assert_eq!(r.participants(1, 0), Some(&[3][..]));
        assert_eq!((r.participants(1, 1), r.participants(2, 0)), (None, None));
        assert_eq!(r.global_label(1, 0), 2);
        assert_eq!(r.label_participants(2), [3]);
        assert_eq!(r.team_participants(0), [vec![0, 1], vec![0]]);
        // A label beyond the team's list (a hand-built team) makes no participant.
        let odd = team("odd", vec![group("g", 1, vec![state(0, Some(5))])], 1);
        assert_eq!(Roster::of_teams(&[&odd]).team_participants(0), [Vec::<usize>::new()]);
    }

    #[test]
    fn a_roster_led_by_a_team_puts_it_first_and_the_others_in_plan_order() {
        let (a, b) = two_teams();
        let c = team("c", vec![group("c0", 1, vec![state(0, None)])], 0);
        let mut plan = crate::plan::load("starter.json", &crate::plan::starter::starter_plan("starter", "starter.json"))
            .expect("the starter plan is valid");
        plan.teams = vec![a, b, c];
        let names = |r: &Roster| r.teams().iter().map(|t| t.name.clone()).collect::<Vec<_>>();
        assert_eq!(names(&Roster::led_by(&plan, 1).unwrap()), ["b", "a", "c"]);
        assert_eq!(names(&Roster::led_by(&plan, 2).unwrap()), ["c", "a", "b"]);
        assert_eq!(Roster::led_by(&plan, 0).unwrap(), Roster::of_plan(&plan));
        assert!(Roster::led_by(&plan, 3).is_none());
        let led = Roster::led_by(&plan, 1).unwrap();
        assert_eq!((led.team(0).groups.clone(), led.team(1).groups.clone(), led.participants(1, 0)), (0..2, 2..4, Some(&[2, 3][..])));
    }
}
