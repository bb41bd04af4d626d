//! A JSON Schema (draft 7) validator for the keywords the published schemas
//! use, so that the schema tests need no validator crate (one with its
//! dependencies doubled the test build's dependency count). It is strict the
//! other way round: a keyword it does not implement, a `$ref` outside
//! `#/definitions/` or a `pattern` outside the anchored character-class form
//! panics, so a schema that grows a new keyword fails the tests until this
//! file implements it, rather than being half checked.

use serde_json::{Map, Value};

/// Annotations: they never make a document invalid. `format` is one too:
/// draft 7 leaves it to the validator, and the generated schemas' formats
/// (`double`, `uint64`, ...) are not draft 7 formats.
const ANNOTATIONS: &[&str] = &["$schema", "$id", "title", "description", "default", "format", "definitions", "examples"];

/// A compiled schema: the document with its definitions.
pub struct Schema {
    root: Value,
}

impl Schema {
    pub fn new(root: Value) -> Schema {
        Schema { root }
    }

    /// Every violation of `doc`, each as "what at /json/pointer"; empty when it is valid.
    pub fn errors(&self, doc: &Value) -> Vec<String> {
        let mut out = Vec::new();
        self.check(&self.root, doc, "", &mut out);
        out
    }

    fn resolve(&self, reference: &str) -> &Value {
        let name = reference.strip_prefix("#/definitions/").unwrap_or_else(|| panic!("unsupported $ref {reference}"));
        self.root["definitions"].get(name).unwrap_or_else(|| panic!("$ref to a missing definition {reference}"))
    }

    fn valid(&self, schema: &Value, doc: &Value) -> bool {
        let mut out = Vec::new();
        self.check(schema, doc, "", &mut out);
        out.is_empty()
    }

    fn check(&self, schema: &Value, doc: &Value, at: &str, out: &mut Vec<String>) {
        let obj = match schema {
            Value::Bool(true) => return,
            Value::Bool(false) => return out.push(format!("nothing is allowed at {at}")),
            Value::Object(o) => o,
            other => panic!("a schema is an object or a boolean, not {other}"),
        };
        for (key, value) in obj {
            self.keyword(obj, key, value, doc, at, out);
        }
    }

    fn keyword(&self, obj: &Map<String, Value>, key: &str, value: &Value, doc: &Value, at: &str, out: &mut Vec<String>) {
        let mut fail = |what: String| out.push(format!("{what} at {at}"));
        match key {
            k if ANNOTATIONS.contains(&k) => {}
            "$ref" => self.check(self.resolve(value.as_str().expect("$ref is a string")), doc, at, out),
            "type" => {
                let names: Vec<&str> = match value {
                    Value::String(s) => vec![s],
                    Value::Array(a) => a.iter().map(|v| v.as_str().expect("type names")).collect(),
                    other => panic!("type {other}"),
                };
                if !names.iter().any(|n| has_type(doc, n)) {
                    fail(format!("{doc} is not of type {value}"));
                }
            }
            "enum" => {
                if !value.as_array().expect("enum is a list").iter().any(|v| same(v, doc)) {
                    fail(format!("{doc} is not one of {value}"));
                }
            }
            "const" if !same(value, doc) => fail(format!("{doc} is not {value}")),
            "const" => {}
            "minimum" | "maximum" | "exclusiveMinimum" | "exclusiveMaximum" => {
                if let (Some(x), Some(bound)) = (doc.as_f64(), value.as_f64()) {
                    let ok = match key {
                        "minimum" => x >= bound,
                        "maximum" => x <= bound,
                        "exclusiveMinimum" => x > bound,
                        _ => x < bound,
                    };
                    if !ok {
                        fail(format!("{doc} breaks {key} {value}"));
                    }
                }
            }
            "minLength" | "pattern" => self.string_keyword(key, value, doc, &mut fail),
            "minItems" | "maxItems" | "uniqueItems" | "items" => self.array_keyword(key, value, doc, at, out),
            "properties" | "required" | "additionalProperties" | "minProperties" | "propertyNames" => {
                self.object_keyword(obj, key, value, doc, at, out)
            }
            "allOf" | "anyOf" | "oneOf" => {
                let passing = value.as_array().expect("a list of schemas").iter().filter(|s| self.valid(s, doc)).count();
                let ok = match key {
                    "allOf" => passing == value.as_array().unwrap().len(),
                    "anyOf" => passing >= 1,
                    _ => passing == 1,
                };
                if !ok {
                    fail(format!("{key}: {passing} of the schemas match"));
                }
            }
            "not" if self.valid(value, doc) => fail(format!("{doc} matches a `not` schema")),
            "not" => {}
            other => {
                panic!("the validator does not implement the keyword {other:?}: implement it in tests/integration/common/json_schema.rs")
            }
        }
    }

    fn string_keyword(&self, key: &str, value: &Value, doc: &Value, fail: &mut impl FnMut(String)) {
        let Some(s) = doc.as_str() else { return };
        match key {
            "minLength" if (s.chars().count() as u64) < value.as_u64().unwrap() => fail(format!("{doc} is shorter than {value}")),
            "pattern" if !Pattern::parse(value.as_str().unwrap()).matches(s) => fail(format!("{doc} does not match {value}")),
            _ => {}
        }
    }

    fn array_keyword(&self, key: &str, value: &Value, doc: &Value, at: &str, out: &mut Vec<String>) {
        let Some(items) = doc.as_array() else { return };
        let n = items.len() as u64;
        match key {
            "minItems" if n < value.as_u64().unwrap() => out.push(format!("fewer than {value} items at {at}")),
            "maxItems" if n > value.as_u64().unwrap() => out.push(format!("more than {value} items at {at}")),
            "uniqueItems" if value == &Value::Bool(true) => {
                for (i, a) in items.iter().enumerate() {
                    if items[..i].iter().any(|b| same(a, b)) {
                        out.push(format!("item {i} repeats an earlier one at {at}"));
                    }
                }
            }
            "items" => match value {
                Value::Array(tuple) => {
                    for (i, (s, item)) in tuple.iter().zip(items).enumerate() {
                        self.check(s, item, &format!("{at}/{i}"), out);
                    }
                    assert!(!tuple.is_empty(), "empty tuple `items`");
                }
                s => {
                    for (i, item) in items.iter().enumerate() {
                        self.check(s, item, &format!("{at}/{i}"), out);
                    }
                }
            },
            _ => {}
        }
    }

    fn object_keyword(&self, obj: &Map<String, Value>, key: &str, value: &Value, doc: &Value, at: &str, out: &mut Vec<String>) {
        let Some(fields) = doc.as_object() else { return };
        match key {
            "properties" => {
                for (name, s) in value.as_object().expect("properties is an object") {
                    if let Some(v) = fields.get(name) {
                        self.check(s, v, &format!("{at}/{name}"), out);
                    }
                }
            }
            "required" => {
                for name in value.as_array().expect("required is a list") {
                    if !fields.contains_key(name.as_str().unwrap()) {
                        out.push(format!("{name} is a required property at {at}"));
                    }
                }
            }
            "additionalProperties" => {
                let declared = obj.get("properties").and_then(Value::as_object);
                assert!(!obj.contains_key("patternProperties"), "patternProperties is not implemented");
                for (name, v) in fields {
                    if !declared.is_some_and(|d| d.contains_key(name)) {
                        self.check(value, v, &format!("{at}/{name}"), out);
                    }
                }
            }
            "minProperties" if (fields.len() as u64) < value.as_u64().unwrap() => {
                out.push(format!("fewer than {value} properties at {at}"))
            }
            "minProperties" => {}
            _ => {
                for name in fields.keys() {
                    self.check(value, &Value::String(name.clone()), &format!("{at}/{name}"), out);
                }
            }
        }
    }
}

/// Draft 7's type names; `integer` is any number with no fractional part.
fn has_type(doc: &Value, name: &str) -> bool {
    match name {
        "null" => doc.is_null(),
        "boolean" => doc.is_boolean(),
        "object" => doc.is_object(),
        "array" => doc.is_array(),
        "string" => doc.is_string(),
        "number" => doc.is_number(),
        "integer" => doc.is_i64() || doc.is_u64() || doc.as_f64().is_some_and(|x| x.fract() == 0.0),
        other => panic!("unknown type name {other}"),
    }
}

/// JSON equality, with numbers equal by value (1 and 1.0 are the same).
fn same(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => x.as_f64() == y.as_f64(),
        (Value::Array(x), Value::Array(y)) => x.len() == y.len() && x.iter().zip(y).all(|(a, b)| same(a, b)),
        (Value::Object(x), Value::Object(y)) => x.len() == y.len() && x.iter().all(|(k, v)| y.get(k).is_some_and(|w| same(v, w))),
        _ => a == b,
    }
}

fn unsupported_pattern(text: &str) -> ! {
    panic!("the validator does not implement the pattern {text:?}")
}

/// The patterns the schemas use: `^` then character classes, each once or
/// followed by `*` or `+`, then `$` (`^[A-Za-z_][A-Za-z0-9_]*$`). Anything
/// else panics.
struct Pattern {
    /// Per class: its ranges, and the fewest and most repeats (`None`: no most).
    parts: Vec<(Vec<(char, char)>, usize, Option<usize>)>,
}

impl Pattern {
    fn parse(text: &str) -> Pattern {
        let unsupported = || -> char { unsupported_pattern(text) };
        let body = text.strip_prefix('^').and_then(|t| t.strip_suffix('$')).unwrap_or_else(|| unsupported_pattern(text));
        let mut chars = body.chars().peekable();
        let mut parts = Vec::new();
        while let Some(c) = chars.next() {
            if c != '[' {
                unsupported_pattern(text);
            }
            let mut class = Vec::new();
            loop {
                let lo = chars.next().unwrap_or_else(unsupported);
                if lo == ']' {
                    break;
                }
                if matches!(lo, '\\' | '^' | '[') {
                    unsupported_pattern(text);
                }
                if chars.peek() == Some(&'-') {
                    chars.next();
                    match chars.next() {
                        Some(']') => {
                            class.push((lo, lo));
                            class.push(('-', '-'));
                            break;
                        }
                        Some(hi) => class.push((lo, hi)),
                        None => unsupported_pattern(text),
                    }
                } else {
                    class.push((lo, lo));
                }
            }
            let (min, max) = match chars.peek() {
                Some('*') => (0, None),
                Some('+') => (1, None),
                _ => (1, Some(1)),
            };
            if max.is_none() {
                chars.next();
            }
            parts.push((class, min, max));
        }
        Pattern { parts }
    }

    /// Whether the whole of `s` matches (a backtracking match over the parts).
    fn matches(&self, s: &str) -> bool {
        let chars: Vec<char> = s.chars().collect();
        self.from(0, &chars)
    }

    fn from(&self, part: usize, rest: &[char]) -> bool {
        let Some((class, min, max)) = self.parts.get(part) else { return rest.is_empty() };
        let run = rest.iter().take_while(|c| class.iter().any(|&(lo, hi)| lo <= **c && **c <= hi)).count();
        let most = max.map_or(run, |m| m.min(run));
        (*min..=most).rev().any(|k| self.from(part + 1, &rest[k..]))
    }
}

#[cfg(test)]
mod tests {
    use super::Schema;
    use serde_json::{json, Value};

    fn errors(schema: Value, doc: Value) -> Vec<String> {
        Schema::new(schema).errors(&doc)
    }

    #[test]
    fn it_rejects_what_each_keyword_forbids_and_accepts_the_rest() {
        let schema = json!({
            "type": "object",
            "required": ["name", "count"],
            "properties": {
                "name": { "type": "string", "pattern": "^[A-Za-z_][A-Za-z0-9_]*$", "minLength": 1 },
                "count": { "type": "integer", "minimum": 1, "maximum": 10 },
                "gain": { "type": "number", "exclusiveMinimum": 0.0 },
                "mode": { "enum": ["a", "b"] },
                "points": { "type": "array", "items": { "$ref": "#/definitions/Point" }, "minItems": 1, "maxItems": 2, "uniqueItems": true },
                "either": { "oneOf": [{ "type": "integer" }, { "type": "number", "minimum": 5 }] },
                "tags": { "type": "object", "propertyNames": { "pattern": "^[a-z]+$" }, "minProperties": 1, "additionalProperties": { "type": "boolean" } }
            },
            "additionalProperties": false,
            "definitions": { "Point": { "type": "array", "items": [{ "type": "number" }, { "type": "number" }], "minItems": 2, "maxItems": 2 } }
        });
        let good =
            json!({ "name": "g_1", "count": 3, "gain": 0.5, "mode": "a", "points": [[0, 1.5]], "either": 7.5, "tags": { "x": true } });
        assert_eq!(errors(schema.clone(), good.clone()), Vec::<String>::new());
        let breaks = [
            ("name", json!("1g")),
            ("name", json!("")),
            ("name", json!(7)),
            ("count", json!(0)),
            ("count", json!(11)),
            ("count", json!(2.5)),
            ("gain", json!(0.0)),
            ("mode", json!("c")),
            ("points", json!([])),
            ("points", json!([[0, 1], [0, 1]])),
            ("points", json!([[0, 1], [1, 1], [2, 1]])),
            ("points", json!([[0, "1"]])),
            ("either", json!(7)),
            ("either", json!(1.5)),
            ("tags", json!({})),
            ("tags", json!({ "X": true })),
            ("tags", json!({ "x": 1 })),
            ("extra", json!(1)),
        ];
        for (field, value) in breaks {
            let mut doc = good.clone();
            doc[field] = value.clone();
            assert!(!errors(schema.clone(), doc).is_empty(), "{field} = {value} was accepted");
        }
        let mut doc = good;
        doc.as_object_mut().unwrap().remove("count");
        assert!(!errors(schema, doc).is_empty(), "a missing required field was accepted");
    }

    #[test]
    fn all_any_not_and_boolean_schemas() {
        let schema = json!({ "allOf": [{ "type": "number" }, { "not": { "const": 3 } }], "anyOf": [{ "maximum": 4 }, { "minimum": 10 }] });
        assert!(errors(schema.clone(), json!(2)).is_empty());
        assert!(errors(schema.clone(), json!(12)).is_empty());
        assert!(!errors(schema.clone(), json!(3)).is_empty());
        assert!(!errors(schema.clone(), json!(7)).is_empty());
        assert!(!errors(schema, json!("2")).is_empty());
        assert!(!errors(json!(false), json!(null)).is_empty());
        assert!(errors(json!(true), json!(null)).is_empty());
    }

    #[test]
    #[should_panic(expected = "does not implement the keyword")]
    fn an_unknown_keyword_is_refused_not_ignored() {
        errors(json!({ "dependencies": {} }), json!({}));
    }

    #[test]
    #[should_panic(expected = "does not implement the pattern")]
    fn a_pattern_outside_the_supported_form_is_refused() {
        errors(json!({ "pattern": "^a|b$" }), json!("a"));
    }
}
