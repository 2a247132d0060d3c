//! # appraise-experiments
//!
//! The outermost layer: the experiment binaries (`goal-search`, `explore`, `timing`, `maps`),
//! their JSON configurations and result files. Only this crate reads files, parses flags or
//! prints; the library crates below take validated values.
#![deny(missing_docs)]

pub mod config;
pub mod explore;
pub mod output;
pub mod plot;
pub mod progress;
