//! Identity as types: the names the certificate gives to what it checks.
//!
//! [`ObligationId`] is an obligation's (or a finding's) id, one variant per
//! kind of claim with the plan names it is about. Its `Display` is the wire
//! id of the certificate (`barrier/<team>/sampled/feasible`) and `FromStr`
//! reads it back, so no other module builds an id with `format!` or takes
//! one apart with `split('/')`: producers construct the variant, the policy,
//! the renderers and `recheck` match on it.
//!
//! The catalogues (the sampled properties, the closed-loop checks) are
//! written once with [`catalogue!`], which gives each its `ALL` list in
//! certificate order, `COUNT`, `index`, the wire `name` and `from_name`.
//! The lowest layer: names no other module of the crate.

use std::fmt;
use std::str::FromStr;

/// An enum whose variants each have a fixed wire name, in a fixed order:
/// derives the comparisons and gives `ALL`, `COUNT`, `index`, `name`,
/// `from_name` and `Display` (the name).
macro_rules! catalogue {
    (
        $(#[$meta:meta])*
        $vis:vis enum $name:ident {
            $( $(#[$vmeta:meta])* $variant:ident = $text:literal ),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
        $vis enum $name {
            $( $(#[$vmeta])* $variant ),+
        }

        impl $name {
            /// Every variant, in order.
            pub const ALL: &'static [$name] = &[$($name::$variant),+];
            /// How many variants there are.
            pub const COUNT: usize = Self::ALL.len();

            /// The wire name.
            pub fn name(self) -> &'static str {
                match self {
                    $($name::$variant => $text),+
                }
            }

            /// The variant with this wire name.
            pub fn from_name(s: &str) -> Option<$name> {
                Self::ALL.iter().copied().find(|v| v.name() == s)
            }

            /// The position in `ALL`.
            pub fn index(self) -> usize {
                self as usize
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }
    };
}
pub(crate) use catalogue;

catalogue! {
    /// The properties the barrier family samples, in certificate order
    /// (`barrier/<team>/sampled/<property>`, `barrier/<team>/worst-case/<property>`).
    pub enum Property {
        Feasible = "feasible",
        RowsHold = "rows-hold",
        StepSafe = "step-safe",
        RegionInvariant = "region-invariant",
        NominalKept = "nominal-kept",
        /// Where some QP has no accepted solution, the inputs that run (the
        /// plan's fallback) keep every `h >= 0` over one period.
        Fallback = "fallback",
    }
}

catalogue! {
    /// The checks of the closed-loop runs, in certificate order (`simulation/<team>/<check>`).
    pub enum SimulationCheck {
        CollisionFree = "collision-free",
        WallClearance = "wall-clearance",
        RegionInvariance = "region-invariance",
        QpFeasible = "qp-feasible",
        Progress = "progress",
        /// The run's discrete trace against the team's formulas.
        Formulas = "formulas",
        /// Every barrier round a group entered was completed.
        Barriers = "barriers",
    }
}

/// The id of an obligation or a finding. `Display` gives the wire id.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum ObligationId {
    /// `geometry/...`
    Geometry(GeometryClaim),
    /// `temporal/<team>/swarm/<k>`, `temporal/<team>/robot/<k>` (k from 1).
    Formula { team: String, kind: FormulaKind, index: usize },
    /// `temporal/spec/<k>`: a conjunct of the plan's own specification over every team.
    PlanSpec { index: usize },
    /// `sync/<team>/deadlock`.
    Deadlock { team: String },
    /// `barrier/<team>/<claim>`.
    Barrier { team: String, claim: BarrierClaim },
    /// `simulation/<team>/<check>`.
    Simulation { team: String, check: SimulationCheck },
    /// `simulation/<team>/consistency`: the proofs set beside the closed loop.
    Consistency { team: String },
}

/// The geometry family's claims.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum GeometryClaim {
    /// `geometry/adjacency/<team>/<group>`.
    Adjacency { team: String, group: String },
    /// `geometry/declared-adjacency`.
    DeclaredAdjacency,
    /// `geometry/goal-clearance/<region>`.
    GoalClearance { region: String },
    /// `geometry/capacity/<team>/<region>`.
    Capacity { team: String, region: String },
    /// `geometry/roadmap`.
    Roadmap,
    /// `geometry/coverage` (a finding).
    Coverage,
    /// `geometry/doorway-clear/<region>` (a finding).
    DoorwayClear { region: String },
}

catalogue! {
    /// Which of a team's formulas a temporal obligation is about.
    pub enum FormulaKind {
        Swarm = "swarm",
        Robot = "robot",
    }
}

/// The barrier family's claims about one team.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum BarrierClaim {
    FeasibilityBound,
    DecentralizedSplit,
    /// `decentralized-split/<other team>`: the split against a team of another speed.
    DecentralizedSplitWith {
        other: String,
    },
    JointFeasibility,
    /// The map-free statement of joint feasibility (a finding).
    GenericJointFeasibility,
    StepSafe,
    /// Controlled points `D_s` apart keep the robots' bodies apart and off the walls.
    BodyClearance,
    /// Every input of the speed box is within a unicycle's wheel limits at every heading.
    ActuatorLimits,
    WallClosestPoint,
    /// `obstacle-soundness/<obstacle>`: the deployed row of a dynamic obstacle.
    ObstacleSoundness {
        obstacle: String,
    },
    /// `reference-row/<obstacle>`: the reference's printed row (a finding).
    ReferenceRow {
        obstacle: String,
    },
    /// `sampled/<property>`.
    Sampled(Property),
    /// `worst-case/<property>` (only when the search refutes).
    WorstCase(Property),
    DeadlockPrecondition,
    RoadmapCoverage,
}

impl ObligationId {
    pub fn barrier(team: &str, claim: BarrierClaim) -> ObligationId {
        ObligationId::Barrier { team: team.to_string(), claim }
    }

    pub fn simulation(team: &str, check: SimulationCheck) -> ObligationId {
        ObligationId::Simulation { team: team.to_string(), check }
    }

    /// The wire name of the family the id belongs to (`geometry`, `temporal`,
    /// `sync`, `barrier`, `simulation`).
    pub fn family_name(&self) -> &'static str {
        match self {
            ObligationId::Geometry(_) => "geometry",
            ObligationId::Formula { .. } | ObligationId::PlanSpec { .. } => "temporal",
            ObligationId::Deadlock { .. } => "sync",
            ObligationId::Barrier { .. } => "barrier",
            ObligationId::Simulation { .. } | ObligationId::Consistency { .. } => "simulation",
        }
    }

    /// The team the id is about, if it is about one.
    pub fn team(&self) -> Option<&str> {
        match self {
            ObligationId::Geometry(GeometryClaim::Adjacency { team, .. } | GeometryClaim::Capacity { team, .. })
            | ObligationId::Formula { team, .. }
            | ObligationId::Deadlock { team }
            | ObligationId::Barrier { team, .. }
            | ObligationId::Simulation { team, .. }
            | ObligationId::Consistency { team } => Some(team),
            ObligationId::Geometry(_) | ObligationId::PlanSpec { .. } => None,
        }
    }

    /// The rule the id instantiates: its family and kind of claim without
    /// the team, region, obstacle or index (`temporal/swarm`,
    /// `barrier/joint-feasibility`, `geometry/capacity`); SARIF's rule id.
    pub fn rule(&self) -> String {
        let kind = match self {
            ObligationId::Geometry(g) => match g {
                GeometryClaim::Adjacency { .. } => "adjacency",
                GeometryClaim::DeclaredAdjacency => "declared-adjacency",
                GeometryClaim::GoalClearance { .. } => "goal-clearance",
                GeometryClaim::Capacity { .. } => "capacity",
                GeometryClaim::Roadmap => "roadmap",
                GeometryClaim::Coverage => "coverage",
                GeometryClaim::DoorwayClear { .. } => "doorway-clear",
            },
            ObligationId::Formula { kind, .. } => kind.name(),
            ObligationId::PlanSpec { .. } => "spec",
            ObligationId::Deadlock { .. } => "deadlock",
            ObligationId::Barrier { claim, .. } => claim.kind(),
            ObligationId::Simulation { check, .. } => check.name(),
            ObligationId::Consistency { .. } => "consistency",
        };
        format!("{}/{kind}", self.family_name())
    }

    /// The id as a file name: its slashes as dashes (`temporal-t-swarm-1`).
    pub fn file_stem(&self) -> String {
        self.to_string().replace('/', "-")
    }
}

impl BarrierClaim {
    /// The claim's kind, without the names it is about (`sampled`, `obstacle-soundness`).
    pub fn kind(&self) -> &'static str {
        match self {
            BarrierClaim::FeasibilityBound => "feasibility-bound",
            BarrierClaim::DecentralizedSplit | BarrierClaim::DecentralizedSplitWith { .. } => "decentralized-split",
            BarrierClaim::JointFeasibility => "joint-feasibility",
            BarrierClaim::GenericJointFeasibility => "generic-joint-feasibility",
            BarrierClaim::StepSafe => "step-safe",
            BarrierClaim::BodyClearance => "body-clearance",
            BarrierClaim::ActuatorLimits => "actuator-limits",
            BarrierClaim::WallClosestPoint => "wall-closest-point",
            BarrierClaim::ObstacleSoundness { .. } => "obstacle-soundness",
            BarrierClaim::ReferenceRow { .. } => "reference-row",
            BarrierClaim::Sampled(_) => "sampled",
            BarrierClaim::WorstCase(_) => "worst-case",
            BarrierClaim::DeadlockPrecondition => "deadlock-precondition",
            BarrierClaim::RoadmapCoverage => "roadmap-coverage",
        }
    }

    /// The dynamic obstacle the claim is about, if any.
    pub fn obstacle(&self) -> Option<&str> {
        match self {
            BarrierClaim::ObstacleSoundness { obstacle } | BarrierClaim::ReferenceRow { obstacle } => Some(obstacle),
            _ => None,
        }
    }
}

impl fmt::Display for BarrierClaim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BarrierClaim::FeasibilityBound => f.write_str("feasibility-bound"),
            BarrierClaim::DecentralizedSplit => f.write_str("decentralized-split"),
            BarrierClaim::DecentralizedSplitWith { other } => write!(f, "decentralized-split/{other}"),
            BarrierClaim::JointFeasibility => f.write_str("joint-feasibility"),
            BarrierClaim::GenericJointFeasibility => f.write_str("generic-joint-feasibility"),
            BarrierClaim::StepSafe => f.write_str("step-safe"),
            BarrierClaim::BodyClearance => f.write_str("body-clearance"),
            BarrierClaim::ActuatorLimits => f.write_str("actuator-limits"),
            BarrierClaim::WallClosestPoint => f.write_str("wall-closest-point"),
            BarrierClaim::ObstacleSoundness { obstacle } => write!(f, "obstacle-soundness/{obstacle}"),
            BarrierClaim::ReferenceRow { obstacle } => write!(f, "reference-row/{obstacle}"),
            BarrierClaim::Sampled(p) => write!(f, "sampled/{p}"),
            BarrierClaim::WorstCase(p) => write!(f, "worst-case/{p}"),
            BarrierClaim::DeadlockPrecondition => f.write_str("deadlock-precondition"),
            BarrierClaim::RoadmapCoverage => f.write_str("roadmap-coverage"),
        }
    }
}

impl fmt::Display for ObligationId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ObligationId::Geometry(g) => match g {
                GeometryClaim::Adjacency { team, group } => write!(f, "geometry/adjacency/{team}/{group}"),
                GeometryClaim::DeclaredAdjacency => f.write_str("geometry/declared-adjacency"),
                GeometryClaim::GoalClearance { region } => write!(f, "geometry/goal-clearance/{region}"),
                GeometryClaim::Capacity { team, region } => write!(f, "geometry/capacity/{team}/{region}"),
                GeometryClaim::Roadmap => f.write_str("geometry/roadmap"),
                GeometryClaim::Coverage => f.write_str("geometry/coverage"),
                GeometryClaim::DoorwayClear { region } => write!(f, "geometry/doorway-clear/{region}"),
            },
            ObligationId::Formula { team, kind, index } => write!(f, "temporal/{team}/{kind}/{index}"),
            ObligationId::PlanSpec { index } => write!(f, "temporal/spec/{index}"),
            ObligationId::Deadlock { team } => write!(f, "sync/{team}/deadlock"),
            ObligationId::Barrier { team, claim } => write!(f, "barrier/{team}/{claim}"),
            ObligationId::Simulation { team, check } => write!(f, "simulation/{team}/{check}"),
            ObligationId::Consistency { team } => write!(f, "simulation/{team}/consistency"),
        }
    }
}

/// Why a text is not an obligation id.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BadId(pub String);

impl fmt::Display for BadId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?} is not an obligation id swarmcheck gives", self.0)
    }
}

impl std::error::Error for BadId {}

/// A plan name inside an id: letters, digits, `_` and `-` (what validation admits).
fn name(s: &str) -> Option<String> {
    (!s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')).then(|| s.to_string())
}

/// A formula's number, from 1, written without leading zeros.
fn ordinal(s: &str) -> Option<usize> {
    let k: usize = s.parse().ok()?;
    (k >= 1 && k.to_string() == s).then_some(k)
}

fn barrier_claim(parts: &[&str]) -> Option<BarrierClaim> {
    Some(match parts {
        ["feasibility-bound"] => BarrierClaim::FeasibilityBound,
        ["decentralized-split"] => BarrierClaim::DecentralizedSplit,
        ["decentralized-split", other] => BarrierClaim::DecentralizedSplitWith { other: name(other)? },
        ["joint-feasibility"] => BarrierClaim::JointFeasibility,
        ["generic-joint-feasibility"] => BarrierClaim::GenericJointFeasibility,
        ["step-safe"] => BarrierClaim::StepSafe,
        ["body-clearance"] => BarrierClaim::BodyClearance,
        ["actuator-limits"] => BarrierClaim::ActuatorLimits,
        ["wall-closest-point"] => BarrierClaim::WallClosestPoint,
        ["obstacle-soundness", o] => BarrierClaim::ObstacleSoundness { obstacle: name(o)? },
        ["reference-row", o] => BarrierClaim::ReferenceRow { obstacle: name(o)? },
        ["sampled", p] => BarrierClaim::Sampled(Property::from_name(p)?),
        ["worst-case", p] => BarrierClaim::WorstCase(Property::from_name(p)?),
        ["deadlock-precondition"] => BarrierClaim::DeadlockPrecondition,
        ["roadmap-coverage"] => BarrierClaim::RoadmapCoverage,
        _ => return None,
    })
}

fn parse(parts: &[&str]) -> Option<ObligationId> {
    Some(match parts {
        ["geometry", rest @ ..] => ObligationId::Geometry(match rest {
            ["adjacency", t, g] => GeometryClaim::Adjacency { team: name(t)?, group: name(g)? },
            ["declared-adjacency"] => GeometryClaim::DeclaredAdjacency,
            ["goal-clearance", r] => GeometryClaim::GoalClearance { region: name(r)? },
            ["capacity", t, r] => GeometryClaim::Capacity { team: name(t)?, region: name(r)? },
            ["roadmap"] => GeometryClaim::Roadmap,
            ["coverage"] => GeometryClaim::Coverage,
            ["doorway-clear", r] => GeometryClaim::DoorwayClear { region: name(r)? },
            _ => return None,
        }),
        ["temporal", "spec", k] => ObligationId::PlanSpec { index: ordinal(k)? },
        ["temporal", t, kind, k] => ObligationId::Formula { team: name(t)?, kind: FormulaKind::from_name(kind)?, index: ordinal(k)? },
        ["sync", t, "deadlock"] => ObligationId::Deadlock { team: name(t)? },
        ["barrier", t, rest @ ..] => ObligationId::Barrier { team: name(t)?, claim: barrier_claim(rest)? },
        ["simulation", t, "consistency"] => ObligationId::Consistency { team: name(t)? },
        ["simulation", t, c] => ObligationId::Simulation { team: name(t)?, check: SimulationCheck::from_name(c)? },
        _ => return None,
    })
}

impl FromStr for ObligationId {
    type Err = BadId;

    fn from_str(s: &str) -> Result<ObligationId, BadId> {
        let parts: Vec<&str> = s.split('/').collect();
        parse(&parts).ok_or_else(|| BadId(s.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn selections_match_globs_over_whole_ids_and_substrings() {
        let sel = |p: &[&str]| Selection::new(p.iter().map(|s| s.to_string()).collect());
        let id = |s: &str| s.parse::<ObligationId>().unwrap();
        let step = id("barrier/cleaning/step-safe");
        assert!(sel(&[]).selects(&step));
        assert!(sel(&["barrier/cleaning/*"]).selects(&step));
        assert!(sel(&["step-safe"]).selects(&step) && sel(&["step-safe"]).selects(&id("barrier/t/sampled/step-safe")));
        assert!(sel(&["*/step-safe"]).selects(&step) && !sel(&["*/step-safe"]).selects(&id("barrier/t/worst-case/feasible")));
        assert!(!sel(&["barrier/delivery/*"]).selects(&step));
        assert!(!sel(&["barrier/cleaning"]).selects(&id("sync/t/deadlock")));
        assert!(sel(&["sync/*", "barrier/cleaning/*"]).selects(&step));
        // Whether a family or a team can be skipped.
        assert!(sel(&["barrier/cleaning/*"]).may_select_under("barrier/cleaning/"));
        assert!(!sel(&["barrier/cleaning/*"]).may_select_under("barrier/delivery/"));
        assert!(!sel(&["barrier/cleaning/*"]).may_select_under("geometry/"));
        assert!(sel(&["*/progress"]).may_select_under("simulation/"));
        assert!(sel(&["progress"]).may_select_under("geometry/"), "a substring can be anywhere");
        assert!(sel(&["sim*"]).may_select_under("simulation/t/"));
        assert!(!sel(&["sim*"]).may_select_under("sync/"));
    }

    fn every_kind() -> Vec<ObligationId> {
        let t = || "team_1".to_string();
        let mut ids = vec![
            ObligationId::Geometry(GeometryClaim::Adjacency { team: t(), group: "g".into() }),
            ObligationId::Geometry(GeometryClaim::DeclaredAdjacency),
            ObligationId::Geometry(GeometryClaim::GoalClearance { region: "dock-2".into() }),
            ObligationId::Geometry(GeometryClaim::Capacity { team: t(), region: "A".into() }),
            ObligationId::Geometry(GeometryClaim::Roadmap),
            ObligationId::Geometry(GeometryClaim::Coverage),
            ObligationId::Geometry(GeometryClaim::DoorwayClear { region: "hall".into() }),
            ObligationId::Formula { team: t(), kind: FormulaKind::Swarm, index: 1 },
            ObligationId::Formula { team: "spec".into(), kind: FormulaKind::Robot, index: 12 },
            ObligationId::PlanSpec { index: 3 },
            ObligationId::Deadlock { team: t() },
            ObligationId::Consistency { team: t() },
        ];
        let claims = [
            BarrierClaim::FeasibilityBound,
            BarrierClaim::DecentralizedSplit,
            BarrierClaim::DecentralizedSplitWith { other: "b".into() },
            BarrierClaim::JointFeasibility,
            BarrierClaim::GenericJointFeasibility,
            BarrierClaim::StepSafe,
            BarrierClaim::BodyClearance,
            BarrierClaim::ActuatorLimits,
            BarrierClaim::WallClosestPoint,
            BarrierClaim::ObstacleSoundness { obstacle: "person".into() },
            BarrierClaim::ReferenceRow { obstacle: "square".into() },
            BarrierClaim::DeadlockPrecondition,
            BarrierClaim::RoadmapCoverage,
        ];
        ids.extend(claims.into_iter().map(|c| ObligationId::barrier("t", c)));
        ids.extend(
            Property::ALL.iter().flat_map(|&p| {
                [ObligationId::barrier("t", BarrierClaim::Sampled(p)), ObligationId::barrier("t", BarrierClaim::WorstCase(p))]
            }),
        );
        ids.extend(SimulationCheck::ALL.iter().map(|&c| ObligationId::simulation("t", c)));
        ids
    }

    #[test]
    fn every_id_reads_back_as_itself() {
        let ids = every_kind();
        for id in &ids {
            let text = id.to_string();
            assert_eq!(text.parse::<ObligationId>().as_ref(), Ok(id), "{text}");
            assert!(text.starts_with(id.family_name()), "{text}");
            assert_eq!(crate::cert::model::Family::of(id).name(), id.family_name(), "{text}");
        }
        let texts: std::collections::BTreeSet<String> = ids.iter().map(|i| i.to_string()).collect();
        assert_eq!(texts.len(), ids.len(), "two kinds of id print alike");
    }

    #[test]
    fn the_wire_ids_are_the_documented_ones() {
        assert_eq!(
            ObligationId::barrier("swarm", BarrierClaim::Sampled(Property::NominalKept)).to_string(),
            "barrier/swarm/sampled/nominal-kept"
        );
        assert_eq!(ObligationId::simulation("team1", SimulationCheck::QpFeasible).to_string(), "simulation/team1/qp-feasible");
        assert_eq!(ObligationId::Formula { team: "t".into(), kind: FormulaKind::Robot, index: 2 }.to_string(), "temporal/t/robot/2");
    }

    #[test]
    fn text_that_is_no_id_is_refused() {
        for bad in [
            "",
            "geometry",
            "geometry/capacity/t",
            "temporal/t/swarm/0",
            "temporal/t/swarm/01",
            "temporal/t/liveness/1",
            "barrier/t/sampled/fast",
            "barrier//step-safe",
            "barrier/t/step-safe/extra",
            "simulation/t/teleport",
            "sync/t/livelock",
            "other/t",
        ] {
            assert!(bad.parse::<ObligationId>().is_err(), "{bad:?} was read as an id");
        }
    }

    #[test]
    fn catalogues_list_their_variants_in_order() {
        assert_eq!(Property::COUNT, 6);
        assert!(Property::ALL.iter().enumerate().all(|(k, p)| p.index() == k && Property::from_name(p.name()) == Some(*p)));
        assert_eq!(SimulationCheck::ALL.last().copied(), Some(SimulationCheck::Barriers));
        assert_eq!(SimulationCheck::from_name("no-such-check"), None);
    }
}

/// `verify --select`: the obligation ids to run and keep. A pattern with
/// `*` is a glob over the whole id (`*` matches any run of characters,
/// slashes included: `barrier/cleaning/*`, `*/progress`); one without is a
/// substring (`step-safe`). An id is selected when any pattern matches it;
/// no patterns select everything.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Selection {
    patterns: Vec<String>,
}

impl Selection {
    pub fn new(patterns: Vec<String>) -> Selection {
        Selection { patterns }
    }

    pub fn patterns(&self) -> &[String] {
        &self.patterns
    }

    /// Whether no pattern restricts anything.
    pub fn is_all(&self) -> bool {
        self.patterns.is_empty()
    }

    pub fn selects(&self, id: &ObligationId) -> bool {
        let text = id.to_string();
        self.is_all()
            || self.patterns.iter().any(|p| {
                let glob = as_glob(p);
                glob_states(&glob, &text).contains(&glob.len())
            })
    }

    /// Whether some id of this family (its wire name: `geometry`, `barrier`)
    /// can be selected: what lets `verify` skip a family.
    pub fn may_select_family(&self, family: &str) -> bool {
        self.may_select_under(&format!("{family}/"))
    }

    /// Whether some id of this family about this team (`barrier/<team>/...`)
    /// can be selected: what lets `verify` skip a team's barrier campaign.
    pub fn may_select_team(&self, family: &str, team: &str) -> bool {
        self.may_select_under(&format!("{family}/{team}/"))
    }

    /// Whether some id that begins with `prefix` (`barrier/cleaning/`) can be selected.
    pub fn may_select_under(&self, prefix: &str) -> bool {
        self.is_all() || self.patterns.iter().any(|p| !glob_states(&as_glob(p), prefix).is_empty())
    }
}

/// A pattern as a glob: a substring pattern is `*pattern*`.
fn as_glob(p: &str) -> Vec<char> {
    if p.contains('*') {
        p.chars().collect()
    } else {
        format!("*{p}*").chars().collect()
    }
}

/// The positions of the glob that some way of matching it against all of
/// `text` can reach (position `glob.len()`: the whole glob matched). A
/// position inside the glob can always be completed by some suffix.
fn glob_states(glob: &[char], text: &str) -> Vec<usize> {
    // Positions reachable without consuming a character: skip over stars.
    let close = |set: &mut Vec<usize>| {
        let mut k = 0;
        while k < set.len() {
            let p = set[k];
            if p < glob.len() && glob[p] == '*' && !set.contains(&(p + 1)) {
                set.push(p + 1);
            }
            k += 1;
        }
        set.sort_unstable();
    };
    let mut states = vec![0];
    close(&mut states);
    for c in text.chars() {
        let mut next = Vec::new();
        for &p in &states {
            if p < glob.len() {
                let step = if glob[p] == '*' { Some(p) } else { (glob[p] == c).then_some(p + 1) };
                if let Some(q) = step {
                    if !next.contains(&q) {
                        next.push(q);
                    }
                }
            }
        }
        close(&mut next);
        states = next;
        if states.is_empty() {
            break;
        }
    }
    states
}
