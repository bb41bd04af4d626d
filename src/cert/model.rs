//! The certificate, as the wire format of certificate-format.md (version 1).
//!
//! These are the serialized types: obligations in a fixed order, each with
//! family, claim, verdict, method and evidence. Evidence is a JSON value
//! whose shape depends on the family (documented in the schema); floats in
//! it are rounded by [`round`] so that snapshots do not depend on the last
//! bits of a solver's arithmetic. No wall-clock value lives here.

use serde::{Deserialize, Serialize};

pub const CERTIFICATE_VERSION: u64 = 1;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    Holds,
    Proved,
    Statistical,
    Refuted,
    Inconclusive,
}

impl Verdict {
    pub fn as_str(&self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::Proved => "proved",
            Verdict::Statistical => "statistical",
            Verdict::Refuted => "refuted",
            Verdict::Inconclusive => "inconclusive",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Overall {
    Certified,
    Refuted,
    Inconclusive,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tool {
    pub name: String,
    pub version: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanRef {
    pub name: String,
    pub sha256: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Settings {
    pub seed: u64,
    pub samples: u64,
    pub confidence: f64,
    pub max_states: u64,
    /// The families that were run, in the fixed family order.
    pub families: Vec<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obligation {
    pub id: String,
    pub family: String,
    pub claim: String,
    pub verdict: Verdict,
    /// For inconclusive verdicts: why the search stopped.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub reason: Option<String>,
    pub method: Method,
    pub evidence: serde_json::Value,
    /// Files written beside the certificate for this obligation (relative to the output folder).
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    pub files: Vec<String>,
    /// JSON path in the plan of what the obligation is about (for SARIF).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub plan_path: Option<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Certificate {
    pub swarmcheck_certificate: u64,
    pub tool: Tool,
    pub plan: PlanRef,
    pub settings: Settings,
    pub verdict: Overall,
    pub obligations: Vec<Obligation>,
    /// Warnings that do not change a verdict (e.g. `X` under asynchronous execution).
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    pub warnings: Vec<String>,
}

impl Certificate {
    /// The overall verdict from the obligations: refuted wins, then inconclusive.
    pub fn overall(obligations: &[Obligation]) -> Overall {
        if obligations.iter().any(|o| o.verdict == Verdict::Refuted) {
            Overall::Refuted
        } else if obligations.iter().any(|o| o.verdict == Verdict::Inconclusive) {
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

/// A point as a rounded JSON pair.
pub fn point(p: crate::geom::Vec2) -> serde_json::Value {
    serde_json::json!([round(p.x), round(p.y)])
}
