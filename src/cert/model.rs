//! The certificate, as the wire format of docs/certificate-format.md (version 1).
//!
//! These are the serialized types: obligations in a fixed order, each with
//! family, claim, verdict, method and typed evidence ([`super::evidence`]).
//! A verdict is computed once, when the obligation is built from a typed
//! [`Status`] ([`Obligation::new`]); nothing edits it afterwards. Floats are
//! rounded by [`round`] so that snapshots do not depend on the last bits of
//! a solver's arithmetic. No wall-clock value lives here.

use std::fmt;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

pub(crate) use super::evidence::id_text;
pub use super::evidence::{Evidence, Verdict};
pub use crate::ids::ObligationId;
use crate::ids::{BarrierClaim, Property};

pub const CERTIFICATE_VERSION: u64 = 1;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Overall {
    Certified,
    Refuted,
    Inconclusive,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Tool {
    pub name: String,
    pub version: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PlanRef {
    pub name: String,
    pub sha256: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Settings {
    pub seed: u64,
    pub samples: u64,
    pub confidence: f64,
    pub max_states: u64,
    /// The bytes an exploration's tables may take, in MiB.
    pub max_memory_mb: u64,
    /// The time limit of one solver call (z3), in seconds.
    pub solver_timeout_seconds: f64,
    /// The wall-clock limit of the whole run, in seconds, when one was given.
    /// A certificate written under a timeout may differ from run to run
    /// wherever the limit was hit (those obligations say so).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub timeout_seconds: Option<f64>,
    /// The families that were run, in the fixed family order.
    pub families: Vec<Family>,
    /// `--select`: the patterns of the obligations run and kept, when some
    /// were given; such a certificate is never certified. *Addition.*
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub select: Vec<String>,
    /// The certification policy: the largest failure-probability bound a
    /// statistical verdict may rest on.
    pub policy: Policy,
}

/// The certification policy (docs/certificate-format.md, "Certification
/// policy"): a statistical obligation whose Clopper-Pearson bound exceeds its
/// threshold is inconclusive ("evidence too weak"), so `certified` never
/// rests on a handful of samples.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Policy {
    /// For the sampled barrier safety checks (`barrier/<team>/sampled/...`
    /// but `nominal-kept`, `deadlock-precondition`, `roadmap-coverage`).
    pub max_sampled_bound: f64,
    /// For `barrier/<team>/sampled/nominal-kept`, a minimal-interference
    /// property (its failure costs efficiency, not safety), checked only on
    /// the samples whose nominal input is safe.
    pub max_nominal_bound: f64,
    /// For the closed-loop simulation checks (`simulation/<team>/...`).
    pub max_simulation_bound: f64,
}

impl Policy {
    /// The threshold for a statistical obligation, by its id.
    pub fn threshold_for(&self, id: &ObligationId) -> f64 {
        match id {
            ObligationId::Simulation { .. } | ObligationId::Consistency { .. } => self.max_simulation_bound,
            ObligationId::Barrier { claim: BarrierClaim::Sampled(Property::NominalKept), .. } => self.max_nominal_bound,
            _ => self.max_sampled_bound,
        }
    }
}

impl Default for Policy {
    fn default() -> Self {
        Policy { max_sampled_bound: 1e-3, max_nominal_bound: 1e-2, max_simulation_bound: 0.25 }
    }
}

/// The fewest failure-free trials whose Clopper-Pearson bound at `confidence`
/// is at most `max_bound`: 1 - (1 - confidence)^(1/n) <= max_bound.
pub fn trials_needed(max_bound: f64, confidence: f64) -> u64 {
    if !(max_bound > 0.0 && max_bound < 1.0) {
        return if max_bound >= 1.0 { 1 } else { u64::MAX };
    }
    let n = ((1.0 - confidence).ln() / (1.0 - max_bound).ln()).ceil();
    if n.is_finite() && n >= 1.0 {
        // Guard the last bit: the closed form decides, as the bound is computed.
        let mut k = n as u64;
        while 1.0 - (1.0 - confidence).powf(1.0 / k as f64) > max_bound {
            k += 1;
        }
        k
    } else {
        1
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Method {
    pub algorithm: String,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub solver: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub states: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub transitions: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub samples: Option<u64>,
    /// Assumptions the verdict rests on (e.g. weak fairness).
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    pub assumptions: Vec<String>,
}

impl Method {
    pub fn new(algorithm: impl Into<String>) -> Self {
        Method { algorithm: algorithm.into(), solver: None, states: None, transitions: None, samples: None, assumptions: Vec::new() }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Obligation {
    /// The wire id (`barrier/<team>/sampled/feasible`), read and written through [`ObligationId`]'s text.
    #[serde(with = "id_text")]
    #[schemars(with = "String")]
    pub id: ObligationId,
    pub family: Family,
    pub claim: String,
    pub verdict: Verdict,
    /// For inconclusive verdicts: why the search stopped.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub reason: Option<StopReason>,
    pub method: Method,
    pub evidence: Evidence,
    /// Files written beside the certificate for this obligation (relative to the output folder).
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    pub files: Vec<String>,
    /// JSON path in the plan of what the obligation is about (for SARIF).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub plan_path: Option<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Certificate {
    pub swarmcheck_certificate: u64,
    pub tool: Tool,
    pub plan: PlanRef,
    pub settings: Settings,
    pub verdict: Overall,
    pub obligations: Vec<Obligation>,
    /// Findings on the reference's method, checked with the plan's numbers
    /// but about something the controller does not deploy (the printed row
    /// (9) for an infinity-norm obstacle, `barrier/<team>/reference-row/<obstacle>`).
    /// Same shape as an obligation; they never change the verdict or the exit status.
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    pub findings: Vec<Obligation>,
    /// Warnings that do not change a verdict (e.g. `X` under asynchronous execution).
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    pub warnings: Vec<String>,
    /// The causes of the refuted and inconclusive obligations, most upstream
    /// first: each failing obligation is explained by exactly one. Empty for
    /// a certified plan. *Addition.*
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    pub root_causes: Vec<RootCause>,
    /// Present only on a shard's partial certificate (`verify --shard K/N`):
    /// the raw counts `swarmcheck merge` adds up.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub shard: Option<crate::cert::shard::ShardRecord>,
}

/// How an obligation came out, before it becomes a verdict word.
#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    /// Exhaustive exploration found no violation.
    Holds,
    /// An SMT solver showed the negation unsatisfiable.
    Proved,
    /// A bound on a failure probability, to be at most `max_bound` (the
    /// policy's threshold for this kind); the evidence must carry the
    /// [`super::evidence::Bound`].
    Statistical { max_bound: f64 },
    /// A re-checked counterexample is in the evidence.
    Refuted,
    /// Not established, and why.
    Inconclusive(StopReason),
}

impl Obligation {
    /// Builds an obligation; the verdict is computed here, once: a
    /// statistical status whose evidence has no bound, or a bound over no
    /// trial, is inconclusive (a bound over nothing says nothing), and so is
    /// one whose bound exceeds the policy's threshold (evidence too weak).
    pub fn new(id: ObligationId, claim: String, status: Status, method: Method, evidence: Evidence) -> Obligation {
        let family = Family::of(&id);
        let status = match status {
            Status::Statistical { max_bound } => match evidence.bound() {
                Some(b) if b.trials == 0 => {
                    Status::Inconclusive(StopReason::new(StopKind::NoSamples, "no sample was checked, so the bound says nothing"))
                }
                Some(b) if !(b.upper_bound <= max_bound) => Status::Inconclusive(StopReason::new(
                    StopKind::EvidenceTooWeak,
                    format!(
                        "evidence too weak: bound {} > threshold {} with {} trials; {} failure-free trials would do",
                        round(b.upper_bound),
                        max_bound,
                        b.trials,
                        trials_needed(max_bound, b.confidence)
                    ),
                )),
                Some(_) => Status::Statistical { max_bound },
                None => Status::Inconclusive(StopReason::new(StopKind::NoSamples, "a statistical verdict without a bound")),
            },
            s => s,
        };
        let (verdict, reason) = match status {
            Status::Holds => (Verdict::Holds, None),
            Status::Proved => (Verdict::Proved, None),
            Status::Statistical { .. } => (Verdict::Statistical, None),
            Status::Refuted => (Verdict::Refuted, None),
            Status::Inconclusive(r) => (Verdict::Inconclusive, Some(r)),
        };
        Obligation { id, family, claim, verdict, reason, method, evidence, files: Vec::new(), plan_path: None }
    }

    pub fn with_plan_path(mut self, path: impl Into<String>) -> Obligation {
        self.plan_path = Some(path.into());
        self
    }

    pub fn with_files(mut self, files: Vec<String>) -> Obligation {
        self.files = files;
        self
    }

    /// The reason's message, or "" when there is none.
    pub fn reason_text(&self) -> &str {
        self.reason.as_ref().map_or("", |r| r.message.as_str())
    }
}

crate::ids::catalogue! {
    /// The verification families, in certificate order.
    #[derive(Serialize, Deserialize, JsonSchema, clap::ValueEnum)]
    #[serde(rename_all = "lowercase")]
    pub enum Family {
        Geometry = "geometry",
        Temporal = "temporal",
        Sync = "sync",
        Barrier = "barrier",
        Simulation = "simulation",
    }
}

impl Family {
    /// The family an obligation id belongs to.
    pub fn of(id: &ObligationId) -> Family {
        // `family_name` gives one of the five wire names, each a variant here.
        Family::from_name(id.family_name()).expect("an obligation id's family is a family")
    }
}

crate::ids::catalogue! {
    /// What a root cause is (docs/diagnoses.md has a section per kind, named by it).
    #[derive(Serialize, Deserialize, JsonSchema)]
    #[serde(rename_all = "kebab-case")]
    pub enum CauseKind {
        /// The tool's families contradict each other.
        InternalContradiction = "internal-contradiction",
        /// A run stopped at a limit (time, memory, states) or a solver gave up.
        LimitReached = "limit-reached",
        /// A run steps between regions that share no passage.
        NonAdjacentStep = "non-adjacent-step",
        /// The control period is too long for gamma and the speeds.
        PeriodTooLong = "period-too-long",
        /// The robots' bodies reach past the safety distance of their controlled points.
        BodyTooLarge = "body-too-large",
        /// A unicycle's wheels cannot realize the speed box at every heading.
        WheelsTooSlow = "wheels-too-slow",
        /// Estimate errors, latency or the robots' motion exceed what the margins above the bodies allow.
        BeyondTolerance = "beyond-tolerance",
        /// Estimate errors or latency let a controller read positions that leave its QP without a solution.
        EstimatesInfeasible = "estimates-infeasible",
        /// A region cannot hold the robots that settle in it.
        RegionTooSmall = "region-too-small",
        /// A region's goal point is too close to a wall or an edge.
        GoalTooClose = "goal-too-close",
        /// A doorway has room for one lane and groups cross it both ways.
        OneLaneDoorway = "one-lane-doorway",
        /// A wall between a robot and its goal, with no roadmap route around it.
        WallBeforeGoal = "wall-before-goal",
        /// The roadmap leaves some starts without a route.
        RoadmapGap = "roadmap-gap",
        /// A dynamic obstacle is faster than a team's robots.
        ObstacleFaster = "obstacle-faster",
        /// A dynamic obstacle can corner a robot at a wall.
        ObstacleCorners = "obstacle-corners",
        /// A team's controller violates one of its formulas.
        FormulaViolated = "formula-violated",
        /// A team's barriers can deadlock.
        BarrierDeadlock = "barrier-deadlock",
        /// Closed-loop runs in which a team's robots stop short of their goals, with no cause above.
        ClosedLoopStall = "closed-loop-stall",
        /// A statistical bound above the policy: more samples or runs.
        EvidenceTooWeak = "evidence-too-weak",
        /// None of the above: the obligation's own account.
        Other = "other",
    }
}

/// One cause of refuted or inconclusive obligations, in the plan's words. *Addition.*
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RootCause {
    pub kind: CauseKind,
    /// The cause in one sentence, with the plan's names and numbers.
    pub summary: String,
    /// What to change, with a number where one exists, or why there is no remedy.
    pub remedy: String,
    /// JSON path in the plan of the element the cause comes from.
    pub plan_path: String,
    /// The docs section that explains this kind of cause.
    pub docs: String,
    /// The refuted and inconclusive obligations this cause explains, in certificate order.
    #[serde(with = "id_list")]
    #[schemars(with = "Vec<String>")]
    pub explains: Vec<ObligationId>,
    /// Changes of the plan the tool tried for this cause and what the same
    /// closed-loop runs showed with each, in the order tried; the search stops
    /// at the first that worked. *Addition.*
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub checked_remedies: Vec<CheckedRemedy>,
}

/// A plan change the tool simulated on the same seeds before proposing it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CheckedRemedy {
    /// What to set in the plan.
    pub change: Vec<PlanEdit>,
    /// Runs simulated with the change (the seeds of the team's `progress`).
    pub runs: u64,
    /// Of those, the runs in which a check of the team failed (or the robots
    /// could not be placed, or a limit cut the run).
    pub failing_runs: u64,
    /// True when no run failed: every check of the team passed on every run.
    pub works: bool,
}

/// One change of the plan: the region's `stations` set to a list, or a
/// resource added to `resources`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PlanEdit {
    /// The JSON path of the field (`workspace.regions.<R>.stations`, or
    /// `resources` for a resource appended to the list).
    pub path: String,
    /// The stations to write there.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub stations: Vec<super::evidence::Xy>,
    /// The resource to append. *Addition.*
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resource: Option<ResourceEdit>,
    /// A word to write there (`controller.deadlock_resolution` =
    /// `perturbation`). *Addition.*
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<String>,
}

/// A resource as the plan declares it (docs/plan-format.md, "Resources").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ResourceEdit {
    pub name: String,
    pub between: [String; 2],
    pub capacity: u32,
}

impl Certificate {
    /// The root cause that explains an obligation, with its number (from 1).
    pub fn cause_of(&self, id: &ObligationId) -> Option<(usize, &RootCause)> {
        self.root_causes.iter().enumerate().find(|(_, c)| c.explains.contains(id)).map(|(k, c)| (k + 1, c))
    }

    /// Per team with a `step-safe` obligation, the tolerances its evidence
    /// states, as one sentence: "team bots: step-safe holds for position
    /// errors up to 0.00597 m, latency up to 0.0412 s, ...". Numbers are cut
    /// to 3 significant digits towards the safe side.
    pub fn tolerance_lines(&self) -> Vec<String> {
        use crate::cert::evidence::Evidence;
        use crate::ids::BarrierClaim;
        let mut out = Vec::new();
        for o in &self.obligations {
            let ObligationId::Barrier { team, claim: BarrierClaim::StepSafe } = &o.id else { continue };
            let list = match &o.evidence {
                Evidence::Smt(e) => &e.limits,
                Evidence::Deployed(e) => &e.measurements,
                _ => continue,
            };
            let mut parts = Vec::new();
            for (name, words, unit, down) in [
                ("position_error_max", "position errors up to", "m", true),
                ("latency_max", "latency up to", "s", true),
                ("dt_max", "dt up to", "s", true),
                ("safety_distance_min", "D_s down to", "m", false),
                ("sensing_radius_min", "sensing radius down to", "m", false),
            ] {
                if let Some(m) = list.iter().find(|m| m.name == name) {
                    let why = if m.value == 0.0 && m.formula.starts_with("no body_radius") { " (no body_radius stated)" } else { "" };
                    parts.push(format!("{words} {} {unit}{why}", three_digits(m.value, down)));
                }
            }
            if parts.is_empty() {
                continue;
            }
            let verb = if o.verdict == Verdict::Proved { "holds" } else { "would hold" };
            out.push(format!("team {team}: step-safe {verb} for {}", parts.join(", ")));
        }
        out
    }
}

/// `x` with `significant` digits, cut towards `-inf` (`down`) or `+inf`,
/// so that a printed limit still holds.
pub fn round_toward(x: f64, significant: i32, down: bool) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return x;
    }
    let f = 10f64.powi((significant - 1 - x.abs().log10().floor() as i32).clamp(-300, 300));
    if down {
        (x * f).floor() / f
    } else {
        (x * f).ceil() / f
    }
}

/// `x` with 3 significant digits, cut towards `-inf` (`down`) or `+inf`.
fn three_digits(x: f64, down: bool) -> String {
    if !x.is_finite() || x == 0.0 {
        return if x == 0.0 { "0".into() } else { x.to_string() };
    }
    let decimals = (2 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{:.*}", decimals, round_toward(x, 3, down))
}

/// A list of obligation ids as their wire texts.
pub(crate) mod id_list {
    use super::ObligationId;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(ids: &[ObligationId], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(ids.iter().map(|id| id.to_string()))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<ObligationId>, D::Error> {
        let texts = Vec::<String>::deserialize(d)?;
        texts.iter().map(|t| t.parse().map_err(serde::de::Error::custom)).collect()
    }
}

/// Why an obligation is inconclusive.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StopReason {
    pub kind: StopKind,
    /// The reason in words, with the numbers.
    pub message: String,
}

impl StopReason {
    pub fn new(kind: StopKind, message: impl Into<String>) -> StopReason {
        StopReason { kind, message: message.into() }
    }
}

impl fmt::Display for StopReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

/// The kinds of [`StopReason`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum StopKind {
    /// A search limit (states, acceptance marks, atoms) was reached.
    Limit,
    /// The SMT solver answered unknown or hit its time limit.
    SolverUnknown,
    /// A numerical result could not be confirmed (residuals, re-solve disagreement).
    NumericalDoubt,
    /// A failure was seen but the independent re-check did not reproduce it.
    NotReproduced,
    /// A failure was found at a configuration not shown reachable.
    NotShownReachable,
    /// A statistical check with no checked sample.
    NoSamples,
    /// A statistical bound above the certification policy's threshold.
    EvidenceTooWeak,
    /// The obligation could not be stated for this plan.
    NotStated,
    /// A finite run's finding that is not a proof (a simulation stall).
    Finding,
}

impl Certificate {
    /// The overall verdict from the obligations and the families run:
    /// refuted wins, then inconclusive; a run of only some families is never
    /// certified.
    pub fn overall(obligations: &[Obligation], families_run: &[Family]) -> Overall {
        if obligations.iter().any(|o| o.verdict == Verdict::Refuted) {
            Overall::Refuted
        } else if obligations.iter().any(|o| o.verdict == Verdict::Inconclusive) || Family::ALL.iter().any(|f| !families_run.contains(f)) {
            Overall::Inconclusive
        } else {
            Overall::Certified
        }
    }
}

/// Rounds a float for the certificate: 9 significant digits at most, so that
/// values agree across platforms' last-bit differences.
pub fn round(x: f64) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return if x.is_finite() { 0.0 } else { x };
    }
    let digits = 9 - (x.abs().log10().floor() as i32) - 1;
    let f = 10f64.powi(digits.clamp(-300, 300));
    let r = (x * f).round() / f;
    if r == 0.0 {
        0.0
    } else {
        r
    }
}

/// A point as a rounded pair.
pub fn point(p: crate::geom::Vec2) -> super::evidence::Xy {
    [round(p.x), round(p.y)]
}

/// A file that goes beside the certificate: a path relative to the output root
/// (`proofs/<plan>/...`, `counterexamples/<plan>/...`) and its bytes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OutputFile {
    pub path: String,
    pub contents: String,
}

impl OutputFile {
    /// A JSON document as written: pretty, with a final newline.
    pub fn json<T: Serialize>(path: String, doc: &T) -> OutputFile {
        let mut contents = serde_json::to_string_pretty(doc).expect("wire types always serialize");
        contents.push('\n');
        OutputFile { path, contents }
    }
}
