//! What the atoms of a formula read in a composition (docs/plan-format.md,
//! "Region propositions" and "Group atoms"): a region name holds when some
//! group in scope is AT a state in the region or MOVING along a transition
//! that starts or ends there; a group atom (`group@region`,
//! `team.group@region`, read by [`crate::ltl::GroupAtom`]) holds when the
//! group it names does, whatever the scope.
//!
//! Edge: names to indices only. The plan's loader has already rejected a
//! group atom that names no group, several groups or no region; here such a
//! name resolves to nothing and the caller reports it.

use crate::ltl::{Formula, GroupAtom};
use crate::skeleton::{Composition, Scope};

/// An atom resolved to the composition's indices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Prop {
    /// A region name: read over the groups in scope.
    Region(usize),
    /// A group atom: read over one group.
    Group { group: usize, region: usize },
}

/// What `name` reads in `comp` for a formula read under `scope` (a group
/// atom without its team names a group of the groups the scope reads when
/// one of them has that name: a team's formula composed with other teams
/// names its own groups), or `None` when it names no region (or, for a
/// group atom, no single group or no region).
pub fn resolve<S: AsRef<str>>(comp: &Composition<'_>, region_names: &[S], name: &str, scope: Scope) -> Option<Prop> {
    let region = |n: &str| region_names.iter().position(|r| r.as_ref() == n).filter(|&r| r < comp.num_regions());
    match GroupAtom::read(name) {
        Some(a) => {
            Some(Prop::Group { group: comp.named_group(a.team, a.group, scope.range(comp.num_groups()))?, region: region(a.region)? })
        }
        None => region(name).map(Prop::Region),
    }
}

/// A group atom of a formula and what it reads.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GroupProp {
    /// The atom as the formula writes it.
    pub name: String,
    pub group: usize,
    pub region: usize,
}

/// The group atoms of `f`, in name order, resolved in `comp`; the name of
/// the first one that resolves to nothing as the error.
pub fn group_props<S: AsRef<str>>(comp: &Composition<'_>, region_names: &[S], f: &Formula, scope: Scope) -> Result<Vec<GroupProp>, String> {
    let mut out = Vec::new();
    for name in crate::ltl::atoms(f) {
        if GroupAtom::read(&name).is_none() {
            continue;
        }
        match resolve(comp, region_names, &name, scope) {
            Some(Prop::Group { group, region }) => out.push(GroupProp { name, group, region }),
            _ => return Err(name),
        }
    }
    Ok(out)
}

/// The names of the atoms of `props` that hold in `s`.
pub fn true_group_props<'p>(
    comp: &Composition<'_>,
    s: &[crate::skeleton::GroupState],
    props: &'p [GroupProp],
) -> impl Iterator<Item = &'p str> {
    let held: Vec<bool> = props.iter().map(|p| comp.group_regions(s, p.group).contains(&p.region)).collect();
    props.iter().zip(held).filter(|(_, h)| *h).map(|(p, _)| p.name.as_str())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::testkit::{cycle_group, team};

    #[test]
    fn atoms_resolve_to_regions_and_single_groups() {
        let t1 = team("t1", vec![cycle_group("a", &[(0, None), (1, None)]), cycle_group("b", &[(1, None)])], 0);
        let t2 = team("t2", vec![cycle_group("a", &[(2, None)])], 0);
        let names = ["A", "B", "C"];
        let one = Composition::new(&t1, 3).unwrap();
        assert_eq!(resolve(&one, &names, "B", Scope::Team), Some(Prop::Region(1)));
        assert_eq!(resolve(&one, &names, "a@C", Scope::Team), Some(Prop::Group { group: 0, region: 2 }));
        assert_eq!(resolve(&one, &names, "t1.b@A", Scope::Team), Some(Prop::Group { group: 1, region: 0 }));
        assert_eq!(resolve(&one, &names, "t2.b@A", Scope::Team), None);
        assert_eq!(resolve(&one, &names, "a@Z", Scope::Team), None);
        let both = Composition::from_teams(&[&t1, &t2], 3).unwrap();
        // `a` is a group of both teams: only the qualified atom names one.
        assert_eq!(resolve(&both, &names, "a@A", Scope::Team), None);
        // Read as team t2's formula (its groups first), `a` is t2's.
        assert_eq!(resolve(&both, &names, "a@A", Scope::Groups(2, 3)), Some(Prop::Group { group: 2, region: 0 }));
        assert_eq!(resolve(&both, &names, "t2.a@A", Scope::Team), Some(Prop::Group { group: 2, region: 0 }));
        let f = crate::ltl::parse("G !(t1.a@B & b@B) & F A").unwrap();
        let props = group_props(&both, &names, &f, Scope::Team).unwrap();
        assert_eq!(props.iter().map(|p| (p.group, p.region)).collect::<Vec<_>>(), vec![(1, 1), (0, 1)]);
        // Initially a is AT A, b AT B: only b@B holds.
        let init = both.initial();
        assert_eq!(true_group_props(&both, &init, &props).collect::<Vec<_>>(), vec!["b@B"]);
        assert_eq!(group_props(&both, &names, &crate::ltl::parse("a@A").unwrap(), Scope::Team), Err("a@A".to_string()));
    }
}
