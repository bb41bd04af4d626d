//! The published JSON Schemas (draft-07) of the plan format and of the
//! certificate. The plan's is written by hand (`schemas/plan.schema.json`,
//! embedded here); the certificate's is generated from the wire types
//! (`schemars`), so every evidence kind is described exactly as it is
//! serialized. `schemas/certificate.schema.json` is the generated text,
//! committed so that other tools can read it; a test keeps the two equal.

use super::evidence::{BarrierCounterexample, DeadlockCounterexample, LassoCounterexample, SimulationCounterexample};
use super::model::Certificate;

pub const PLAN: &str = include_str!("../../schemas/plan.schema.json");

/// The certificate's schema, pretty JSON with a final newline. The
/// counterexample files' types are included under `definitions`, so the
/// files beside a certificate are described too.
pub fn certificate_schema() -> String {
    let settings = schemars::gen::SchemaSettings::draft07();
    let mut gen = settings.into_generator();
    // Register the counterexample documents so they appear in `definitions`.
    gen.subschema_for::<BarrierCounterexample>();
    gen.subschema_for::<SimulationCounterexample>();
    gen.subschema_for::<LassoCounterexample>();
    gen.subschema_for::<DeadlockCounterexample>();
    let mut root = gen.into_root_schema_for::<Certificate>();
    root.schema.metadata().title = Some("swarmcheck certificate, format version 1".into());
    root.schema.metadata().id = Some("https://swarmcheck.invalid/schemas/certificate-1.json".into());
    let mut s = serde_json::to_string_pretty(&root).expect("a schema always serializes");
    s.push('\n');
    s
}
