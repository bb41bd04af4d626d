//! The plan fields that take more than one shape (a point, a robot model, an
//! obstacle's motion, a group's robots), read by hand so that a wrong shape
//! gets a message naming every valid one, and the parts of the plan's JSON
//! Schema the wire types' derives cannot state.
//!
//! A derived `#[serde(untagged)]` enum would answer a wrong shape with "data
//! did not match any variant"; these readers answer with what was found and
//! what would be valid. A message can carry a hint after [`HINT`], which the
//! loader shows as the diagnostic's hint. The schema pieces here describe
//! the same shapes, the ranges of numbers and the patterns of names; the
//! schema itself is generated from the wire types ([`plan_schema`]).

use std::fmt;

use schemars::gen::{SchemaGenerator, SchemaSettings};
use schemars::schema::{InstanceType, RootSchema, Schema, SchemaObject};
use schemars::JsonSchema;
use serde::de::{self, Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};

use super::{Point, WireGroupRobots, WireLtsState, WireModel, WireModelFields, WireMotion, WirePlan, WireRegion};
use super::{MAX_COORDINATE, MAX_GAIN, MAX_ROBOTS_PER_GROUP, MAX_SPEED};

/// Separates a shape error's message from its hint (what would be valid);
/// the loader shows the two parts as a diagnostic's message and hint.
pub const HINT: &str = "\n  hint: ";

/// The pattern of region, team, group, obstacle and resource names.
pub const IDENTIFIER: &str = "^[A-Za-z_][A-Za-z0-9_]*$";
/// The pattern of a plan's name (it names the output folders).
pub const PLAN_NAME: &str = "^[A-Za-z0-9_-]+$";
/// The pattern of an lts state's sync label.
pub const SYNC_LABEL: &str = "^[A-Za-z0-9_]+$";

/// A shape error with its hint.
fn with_hint<E: de::Error>(message: impl fmt::Display, hint: &str) -> E {
    E::custom(format!("{message}{HINT}{hint}"))
}

/// The valid shapes of a robot model, for its messages.
const MODELS: &str = "\"single_integrator\", or an object {\"type\": \"single_integrator\" | \"unicycle\", ...}";
/// The valid shapes of an obstacle's motion, for its messages.
const MOTIONS: &str = r#"valid: "pursue" (the default), "random", or {"path": [[x, y], ...]}"#;
/// What a wrongly shaped motion object is told.
const MOTION_OBJECT: &str = "an obstacle's motion is a string or an object with one key `path`";

/// The numbers of a point, read before their count is checked.
struct Numbers;

impl<'de> Visitor<'de> for Numbers {
    type Value = Vec<f64>;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a point [x, y] (two numbers)")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<f64>, A::Error> {
        let mut out = Vec::new();
        while let Some(x) = seq.next_element()? {
            out.push(x);
        }
        Ok(out)
    }
}

impl<'de> Deserialize<'de> for Point {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        // The count is checked after the list is read, so the error is placed after it.
        let v = d.deserialize_seq(Numbers)?;
        match v.as_slice() {
            [x, y] => Ok(Point([*x, *y])),
            _ => Err(de::Error::custom(format!("a point is [x, y] (two numbers), found {} numbers", v.len()))),
        }
    }
}

/// Reads `"single_integrator"` or a model object; names the valid shapes otherwise.
struct ModelVisitor;

impl<'de> Visitor<'de> for ModelVisitor {
    type Value = WireModel;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "a robot model: {MODELS}")
    }
    fn visit_str<E: de::Error>(self, name: &str) -> Result<WireModel, E> {
        match name {
            "single_integrator" => Ok(WireModel::SingleIntegrator),
            "unicycle" => Err(with_hint(
                "a unicycle needs its numbers: write the model as an object",
                "{\"type\": \"unicycle\", \"projection_distance\": 0.05, \"body_radius\": 0.055, \"max_linear\": 0.2, \"max_angular\": 3.6}",
            )),
            _ => Err(with_hint(format!("unknown robot model {name:?}"), &format!("a model is {MODELS}"))),
        }
    }
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<WireModel, A::Error> {
        WireModelFields::deserialize(de::value::MapAccessDeserializer::new(map)).map(WireModel::Fields)
    }
}

impl<'de> Deserialize<'de> for WireModel {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(ModelVisitor)
    }
}

/// A motion path's waypoints: at least one point.
struct Waypoints(Vec<Point>);

impl<'de> Deserialize<'de> for Waypoints {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Waypoints;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a non-empty list of waypoints [x, y]")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Waypoints, A::Error> {
                let mut out = Vec::new();
                while let Some(p) = seq.next_element()? {
                    out.push(p);
                }
                if out.is_empty() {
                    return Err(with_hint("a path is a non-empty list of waypoints [x, y]", MOTIONS));
                }
                Ok(Waypoints(out))
            }
        }
        d.deserialize_seq(V)
    }
}

/// Reads `"pursue"`, `"random"` or `{"path": [...]}`; names the three otherwise.
struct MotionVisitor;

impl<'de> Visitor<'de> for MotionVisitor {
    type Value = WireMotion;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "an obstacle's motion ({MOTIONS})")
    }
    fn visit_str<E: de::Error>(self, name: &str) -> Result<WireMotion, E> {
        match name {
            "pursue" => Ok(WireMotion::Pursue),
            "random" => Ok(WireMotion::Random),
            _ => Err(with_hint(format!("unknown obstacle motion {name:?}"), MOTIONS)),
        }
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<WireMotion, A::Error> {
        if map.next_key::<String>()?.as_deref() != Some("path") {
            return Err(with_hint(MOTION_OBJECT, MOTIONS));
        }
        let Waypoints(points) = map.next_value()?;
        if map.next_key::<String>()?.is_some() {
            return Err(with_hint(MOTION_OBJECT, MOTIONS));
        }
        Ok(WireMotion::Path(points))
    }
}

impl<'de> Deserialize<'de> for WireMotion {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(MotionVisitor)
    }
}

/// One robot's name in a group's list: a string (`validate` rejects an empty one).
struct RobotName(String);

impl<'de> Deserialize<'de> for RobotName {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RobotName;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a robot name (a non-empty string)")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<RobotName, E> {
                Ok(RobotName(s.to_string()))
            }
        }
        d.deserialize_str(V)
    }
}

/// Reads a group's `robots`, a count or a list of names; the count's range
/// and the list's length are `validate`'s.
struct GroupRobotsVisitor;

impl GroupRobotsVisitor {
    /// The error for a number that is not a count.
    fn not_a_count<E: de::Error>(found: impl fmt::Display) -> E {
        with_hint(
            format!("`robots` must be a count from 1 to {MAX_ROBOTS_PER_GROUP} or a list of names, found {found}"),
            &format!("a group has 1 to {MAX_ROBOTS_PER_GROUP} robots; split a larger swarm into several groups"),
        )
    }
}

impl<'de> Visitor<'de> for GroupRobotsVisitor {
    type Value = WireGroupRobots;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "a count of robots from 1 to {MAX_ROBOTS_PER_GROUP} or a non-empty list of robot names")
    }
    fn visit_u64<E: de::Error>(self, k: u64) -> Result<WireGroupRobots, E> {
        Ok(WireGroupRobots::Count(k))
    }
    fn visit_i64<E: de::Error>(self, k: i64) -> Result<WireGroupRobots, E> {
        match u64::try_from(k) {
            Ok(k) => Ok(WireGroupRobots::Count(k)),
            Err(_) => Err(Self::not_a_count(k)),
        }
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<WireGroupRobots, E> {
        Err(Self::not_a_count(format!("{v:?}")))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<WireGroupRobots, A::Error> {
        let mut out = Vec::new();
        while let Some(RobotName(n)) = seq.next_element()? {
            out.push(n);
        }
        Ok(WireGroupRobots::Names(out))
    }
}

impl<'de> Deserialize<'de> for WireGroupRobots {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(GroupRobotsVisitor)
    }
}

/// A schema with a description.
fn described(mut s: SchemaObject, description: &str) -> Schema {
    s.metadata().description = Some(description.to_string());
    s.into()
}

/// The schema of a number from `low` (excluded when `exclusive`) to `max`.
fn number(low: f64, exclusive: bool, max: f64) -> SchemaObject {
    let mut s = SchemaObject { instance_type: Some(InstanceType::Number.into()), ..Default::default() };
    let n = s.number();
    if exclusive {
        n.exclusive_minimum = Some(low);
    } else {
        n.minimum = Some(low);
    }
    n.maximum = Some(max);
    s
}

/// Declares a schema-only type: what a field's number or list is, stated
/// with `#[schemars(with = ...)]` where the Rust type says less. Inlined,
/// never a definition of its own.
macro_rules! schema_only {
    ($(#[$doc:meta])* $name:ident, |$gen:ident| $body:expr) => {
        $(#[$doc])*
        pub struct $name;
        impl JsonSchema for $name {
            fn schema_name() -> String {
                stringify!($name).to_string()
            }
            fn is_referenceable() -> bool {
                false
            }
            fn json_schema($gen: &mut SchemaGenerator) -> Schema {
                $body
            }
        }
    };
}

schema_only!(
    /// The format version field: the integer 1.
    FormatVersion,
    |_gen| SchemaObject { const_value: Some(super::FORMAT_VERSION.into()), ..Default::default() }.into()
);
schema_only!(
    /// A positive length (m), speed (m/s) or time (s), at most 1e6.
    Positive,
    |_gen| number(0.0, true, MAX_SPEED).into()
);
schema_only!(
    /// A positive gain or rate, at most 1e9.
    PositiveGain,
    |_gen| number(0.0, true, MAX_GAIN).into()
);
schema_only!(
    /// A length (m), speed (m/s) or time (s) that may be 0, at most 1e6.
    NonNegative,
    |_gen| number(0.0, false, MAX_SPEED).into()
);
schema_only!(
    /// A non-empty list of distinct names.
    DistinctNames,
    |gen| {
        let mut s = SchemaObject { instance_type: Some(InstanceType::Array.into()), ..Default::default() };
        let a = s.array();
        a.items = Some(gen.subschema_for::<String>().into());
        a.min_items = Some(1);
        a.unique_items = Some(true);
        s.into()
    }
);

/// A map's schema with at least one entry; `keys`, when given, is the
/// pattern of its keys.
fn non_empty_map<T: JsonSchema>(gen: &mut SchemaGenerator, keys: Option<&str>) -> Schema {
    let mut s = gen.subschema_for::<std::collections::BTreeMap<String, T>>().into_object();
    let o = s.object();
    o.min_properties = Some(1);
    if let Some(pattern) = keys {
        let mut names = SchemaObject::default();
        names.string().pattern = Some(pattern.to_string());
        o.property_names = Some(Box::new(names.into()));
    }
    s.into()
}

/// The schema of `workspace.regions`: at least one region, named by identifiers.
pub fn region_map(gen: &mut SchemaGenerator) -> Schema {
    non_empty_map::<WireRegion>(gen, Some(IDENTIFIER))
}

/// The schema of an lts's `states`: at least one state.
pub fn state_map(gen: &mut SchemaGenerator) -> Schema {
    non_empty_map::<WireLtsState>(gen, None)
}

impl JsonSchema for Point {
    fn schema_name() -> String {
        "Point".to_string()
    }
    fn json_schema(_gen: &mut SchemaGenerator) -> Schema {
        let mut s = SchemaObject { instance_type: Some(InstanceType::Array.into()), ..Default::default() };
        let a = s.array();
        a.items = Some(Schema::from(number(-MAX_COORDINATE, false, MAX_COORDINATE)).into());
        (a.min_items, a.max_items) = (Some(2), Some(2));
        described(s, "A point [x, y]: two finite numbers, in metres, each from -1e6 to 1e6.")
    }
}

/// A schema that is one string.
fn word(w: &str) -> SchemaObject {
    SchemaObject { enum_values: Some(vec![w.into()]), ..Default::default() }
}

/// A schema that is exactly one of `parts`.
fn one_of(parts: Vec<Schema>) -> SchemaObject {
    let mut s = SchemaObject::default();
    s.subschemas().one_of = Some(parts);
    s
}

/// A schema that is all of `parts`.
fn all_of(parts: Vec<Schema>) -> Schema {
    let mut s = SchemaObject::default();
    s.subschemas().all_of = Some(parts);
    s.into()
}

/// An object that has every one of `fields`.
fn requires(fields: &[&str]) -> Schema {
    let mut s = SchemaObject::default();
    s.object().required = fields.iter().map(|f| f.to_string()).collect();
    s.into()
}

/// An object that has none of `fields`.
fn has_none_of(fields: &[&str]) -> Schema {
    let mut any = SchemaObject::default();
    any.subschemas().any_of = Some(fields.iter().map(|f| requires(&[f])).collect());
    let mut s = SchemaObject::default();
    s.subschemas().not = Some(Box::new(any.into()));
    s.into()
}

/// A model object whose `type` is `kind`.
fn model_type(kind: &str) -> Schema {
    let mut s = SchemaObject::default();
    s.object().properties.insert("type".to_string(), word(kind).into());
    s.into()
}

/// A unicycle's two kinds of limits, of which it gives exactly one.
const DIRECT_LIMITS: &[&str] = &["max_linear", "max_angular"];
const WHEEL_LIMITS: &[&str] = &["wheel_radius", "axle_length", "max_wheel_speed"];

impl JsonSchema for WireModel {
    fn schema_name() -> String {
        "RobotModel".to_string()
    }
    fn json_schema(gen: &mut SchemaGenerator) -> Schema {
        let unicycle_only = [&["projection_distance"][..], DIRECT_LIMITS, WHEEL_LIMITS].concat();
        let single = described(
            all_of(vec![model_type("single_integrator"), has_none_of(&unicycle_only)]).into_object(),
            "A single integrator takes only `body_radius` and `max_acceleration`.",
        );
        let limits = one_of(vec![
            all_of(vec![requires(DIRECT_LIMITS), has_none_of(WHEEL_LIMITS)]),
            all_of(vec![requires(WHEEL_LIMITS), has_none_of(DIRECT_LIMITS)]),
        ]);
        let unicycle = described(
            all_of(vec![model_type("unicycle"), requires(&["projection_distance", "body_radius"]), limits.into()]).into_object(),
            "A unicycle needs `projection_distance`, `body_radius` and exactly one kind of limits: `max_linear` and `max_angular`, or `wheel_radius`, `axle_length` and `max_wheel_speed`.",
        );
        let mut fields = one_of(vec![single, unicycle]);
        fields.subschemas().all_of = Some(vec![gen.subschema_for::<WireModelFields>()]);
        described(
            one_of(vec![described(word("single_integrator"), "The single integrator, with no body stated."), fields.into()]),
            "The robots' motion model and body: \"single_integrator\", or an object with `type` and the model's numbers.",
        )
    }
}

impl JsonSchema for WireMotion {
    fn schema_name() -> String {
        "ObstacleMotion".to_string()
    }
    fn json_schema(gen: &mut SchemaGenerator) -> Schema {
        let mut path = SchemaObject { instance_type: Some(InstanceType::Object.into()), ..Default::default() };
        let mut waypoints = SchemaObject { instance_type: Some(InstanceType::Array.into()), ..Default::default() };
        waypoints.array().items = Some(gen.subschema_for::<Point>().into());
        waypoints.array().min_items = Some(1);
        let o = path.object();
        o.properties.insert("path".to_string(), described(waypoints, "The waypoints, at least one."));
        o.required.insert("path".to_string());
        o.additional_properties = Some(Box::new(false.into()));
        described(
            one_of(vec![
                described(word("pursue"), "Heads for the nearest robot at full speed in its norm, never yielding."),
                described(word("random"), "A random walk at full speed."),
                described(path, "Visits the waypoints at full speed, looped: every waypoint and every leg, the one back to the first included, lies in the obstacle's area."),
            ]),
            "How the simulation moves an obstacle.",
        )
    }
}

impl JsonSchema for WireGroupRobots {
    fn schema_name() -> String {
        "GroupRobots".to_string()
    }
    fn json_schema(_gen: &mut SchemaGenerator) -> Schema {
        let max = MAX_ROBOTS_PER_GROUP as f64;
        let mut count = SchemaObject { instance_type: Some(InstanceType::Integer.into()), ..Default::default() };
        let n = count.number();
        (n.minimum, n.maximum) = (Some(1.0), Some(max));
        let mut name = SchemaObject { instance_type: Some(InstanceType::String.into()), ..Default::default() };
        name.string().min_length = Some(1);
        let mut names = SchemaObject { instance_type: Some(InstanceType::Array.into()), ..Default::default() };
        let a = names.array();
        a.items = Some(Schema::from(name).into());
        (a.min_items, a.max_items) = (Some(1), Some(MAX_ROBOTS_PER_GROUP as u32));
        described(
            one_of(vec![
                described(count, "A count from 1 to 10000; the robots are named `<group>.1`, `<group>.2`, ..."),
                described(names, "The robots' names, at most 10000. A robot belongs to one group of the whole plan."),
            ]),
            "A group's robots: a count or a list of names.",
        )
    }
}

/// The plan's JSON Schema (draft-07), generated from the wire types.
/// Optional fields are not nullable: the plan format writes no `null`. The
/// one rule no type states, that a group gives exactly one of `run` and
/// `lts`, is added to the group's definition.
pub fn plan_schema() -> RootSchema {
    let settings = SchemaSettings::draft07().with(|s| s.option_add_null_type = false);
    let mut root = settings.into_generator().into_root_schema_for::<WirePlan>();
    if let Some(Schema::Object(group)) = root.definitions.get_mut("Group") {
        group.subschemas().one_of = Some(vec![requires(&["run"]), requires(&["lts"])]);
    }
    root
}
