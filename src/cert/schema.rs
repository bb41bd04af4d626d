//! The published JSON Schemas (draft-07) of the plan format and of the
//! certificate, kept as files under `schemas/` and embedded here.

pub const PLAN: &str = include_str!("../../schemas/plan.schema.json");
pub const CERTIFICATE: &str = include_str!("../../schemas/certificate.schema.json");
