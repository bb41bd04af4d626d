//! Wire types: the plan file exactly as docs/plan-format.md (version 1) writes it.
//!
//! Only serde shapes live here; every meaning (defaults that depend on other
//! fields, cross references, geometry) is decided in `validate`. Unknown
//! fields are rejected everywhere so that a typo cannot weaken a check.

use std::collections::BTreeMap;

use serde::Deserialize;

/// A point `[x, y]`; any other length is rejected with a message that says so.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point(pub [f64; 2]);

impl<'de> Deserialize<'de> for Point {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v: Vec<f64> = Vec::deserialize(d)?;
        match v.as_slice() {
            [x, y] => Ok(Point([*x, *y])),
            _ => Err(serde::de::Error::custom(format!("a point is [x, y] (two numbers), found {} numbers", v.len()))),
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WirePlan {
    pub swarmcheck: u64,
    pub name: String,
    /// Optional free text (provenance of the numbers, design notes); an addition to docs/plan-format.md.
    #[serde(default)]
    pub notes: Vec<String>,
    pub workspace: WireWorkspace,
    pub robots: WireRobots,
    pub controller: WireController,
    #[serde(default)]
    pub dynamic_obstacles: Vec<WireObstacle>,
    pub roadmap: Option<WireRoadmap>,
    pub teams: Vec<WireTeam>,
    pub spec: Option<String>,
    /// Doorways shared as locks by every team's groups. An addition.
    #[serde(default)]
    pub resources: Vec<WireResource>,
}

/// A lock on the passage between two regions (docs/plan-format.md, "Resources").
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WireResource {
    pub name: String,
    pub between: Vec<String>,
    pub capacity: Option<u64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WireWorkspace {
    pub boundary: Vec<Point>,
    pub regions: BTreeMap<String, WireRegion>,
    #[serde(default)]
    pub walls: Vec<Vec<Point>>,
    #[serde(default)]
    pub discs: Vec<WireDisc>,
    pub adjacency: Option<Vec<[String; 2]>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WireRegion {
    pub polygon: Vec<Point>,
    pub goal: Option<Point>,
    /// Points where robots AT the region stand, one robot each. An addition to docs/plan-format.md.
    pub stations: Option<Vec<Point>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WireDisc {
    pub center: Point,
    pub radius: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WireRobots {
    pub safety_distance: f64,
    pub max_speed: f64,
    pub gamma: f64,
    /// The robots' motion model; read by `validate` so that a wrong
    /// combination of fields gets a message naming what each model takes.
    /// An addition to docs/plan-format.md.
    pub model: Option<WireModel>,
    /// m: each robot's estimate of every position is off by at most this. An addition.
    pub position_error: Option<f64>,
}

/// `robots.model` or a team's `model`: `"single_integrator"`, or an object
/// with `type` and the model's fields.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub enum WireModel {
    Name(String),
    Fields(WireModelFields),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WireModelFields {
    #[serde(rename = "type")]
    pub kind: String,
    pub body_radius: Option<f64>,
    pub projection_distance: Option<f64>,
    pub max_linear: Option<f64>,
    pub max_angular: Option<f64>,
    pub wheel_radius: Option<f64>,
    pub axle_length: Option<f64>,
    pub max_wheel_speed: Option<f64>,
    pub max_acceleration: Option<f64>,
}

#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum WireMode {
    Decentralized,
    Centralized,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WireController {
    pub mode: WireMode,
    pub dt: f64,
    pub sensing_radius: Option<f64>,
    pub nominal_gain: f64,
    pub fallback: Option<WireFallback>,
    /// s: the input computed from positions this old is applied this late. An addition.
    pub latency: Option<f64>,
    /// What a stalled robot's nominal input does. An addition.
    pub deadlock_resolution: Option<WireResolution>,
}

#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum WireResolution {
    None,
    Perturbation,
}

#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum WireFallback {
    Stop,
    LeastViolation,
}

#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum WireNorm {
    L2,
    Linf,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WireObstacle {
    pub name: String,
    pub max_speed: f64,
    pub speed_norm: Option<WireNorm>,
    pub regions: Option<Vec<String>>,
    /// `"pursue"`, `"random"` or `{"path": [[x, y], ...]}`; read by
    /// `validate` so that a wrong shape gets a message naming all three.
    pub motion: Option<serde_json::Value>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WireRoadmap {
    pub nodes: BTreeMap<String, Point>,
    #[serde(default)]
    pub edges: Vec<[String; 2]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WireTeam {
    pub name: String,
    pub max_speed: Option<f64>,
    /// Overrides `robots.model` for this team's robots. An addition.
    pub model: Option<WireModel>,
    pub spec: WireTeamSpec,
    pub groups: Vec<WireGroup>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WireTeamSpec {
    pub swarm: String,
    #[serde(default)]
    pub robot: Vec<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WireGroup {
    pub name: String,
    pub robots: serde_json::Value,
    pub run: Option<String>,
    pub lts: Option<WireLts>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WireLts {
    pub initial: String,
    pub states: BTreeMap<String, WireLtsState>,
    #[serde(default)]
    pub transitions: Vec<[String; 2]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WireLtsState {
    pub region: String,
    pub sync: Option<String>,
}
