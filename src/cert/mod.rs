//! The certificate: its wire model, its renderings (JSON, report.md,
//! report.html, JUnit, SARIF) and writing them to an output folder.
//! Re-checking lives apart, in `recheck`, and trusts none of this module's
//! producers.

pub mod evidence;
pub mod junit;
pub mod markup;
pub mod model;
pub mod output;
pub mod report;
pub mod sarif;
pub mod schema;
pub mod shard;
