//! swarmcheck: certifies robot-swarm plans before they are deployed.
//!
//! The library entry point is [`verify::verify`]: a validated [`plan::Plan`]
//! and options in, a certificate model and its files out. I/O (reading the
//! plan, writing the outputs) happens in the binary and in [`cert::output`].

pub mod automata;
pub mod barrier;
pub mod cert;
pub mod check;
pub mod geom;
pub mod ids;
pub mod limits;
pub mod ltl;
pub mod plan;
pub mod recheck;
pub mod robot;
pub mod simulation;
pub mod skeleton;
pub mod smt;
pub mod verify;
pub mod workspace;
