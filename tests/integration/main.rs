//! The integration tests, in one binary: each module is one capability a
//! user relies on, seen from outside the library (the command line, the
//! written files, the library's entry points). One binary links the crate
//! and its dependencies once, and its tests share the machine's cores.

mod common;
mod deployed;
mod doc_commands;
mod geometry;
mod group_atoms;
mod init;
mod json_schema;
mod layering;
mod limits;
mod ltl_spot_syntax;
mod malformed_plans;
mod metamorphic;
mod narrow_places;
mod obstacle_regions;
mod policy;
mod recheck;
mod region_invariance;
mod report_html;
mod resources;
mod root_causes;
mod schema;
mod shard_merge;
mod shipped_outputs;
mod simulate;
mod spin_differential;
mod stations;
mod teams_together;
mod temporal;
