//! The published JSON Schemas (draft-07) of the plan format and of the
//! certificate, both generated from the wire types (`schemars`): the plan's
//! from those that read it (`plan::wire`, with `plan::wire::shapes`), so every
//! field is described as swarmcheck reads it, and the certificate's from
//! those that write it, so every evidence kind is described exactly as it is
//! serialized. `schemas/plan.schema.json` and
//! `schemas/certificate.schema.json` are the generated texts, committed so
//! that other tools can read them; a test keeps each equal to its source.

use super::evidence::{BarrierCounterexample, DeadlockCounterexample, LassoCounterexample, SimulationCounterexample};
use super::model::Certificate;

/// The plan's schema, pretty JSON with a final newline.
pub fn plan_schema() -> String {
    let mut root = crate::plan::wire::shapes::plan_schema();
    root.schema.metadata().title = Some("swarmcheck plan, format version 1 (docs/plan-format.md)".into());
    root.schema.metadata().id = Some("https://swarmcheck.invalid/schemas/plan-1.json".into());
    pretty(&root)
}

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
    pretty(&root)
}

/// A schema as pretty JSON with a final newline.
fn pretty(root: &schemars::schema::RootSchema) -> String {
    let mut s = serde_json::to_string_pretty(root).expect("a schema always serializes");
    s.push('\n');
    s
}
