//! # appraise-experiments
//!
//! The outermost layer: the experiment binaries (`goal-search`, `explore`, `timing`, `maps`),
//! their JSON configurations and result files. Only this crate reads files, parses flags or
//! prints; the library crates below take validated values.
//!
//! Configurations are read in two stages: a serde mirror with `deny_unknown_fields` (so unknown
//! and missing fields are errors that name the field), then validation that names the file, the
//! field and the reason.
//!
//! ```
//! use appraise_experiments::config::{load_goal_search, parse_json, GoalSearchConfig};
//!
//! // The embedded paper configuration: three scenarios, 100 runs each.
//! let (cfg, origin) = load_goal_search(None).unwrap();
//! assert_eq!(cfg.scenarios.len(), 3);
//! assert!(cfg.validate(&origin.display()).is_ok());
//!
//! // A typo in a field is an error naming it.
//! let err = parse_json::<GoalSearchConfig>(r#"{"nmae": "x"}"#, "my.json").unwrap_err();
//! assert!(err.to_string().contains("my.json") && err.to_string().contains("nmae"));
//! ```
#![deny(missing_docs)]

pub mod config;
pub mod explore;
pub mod freespace;
pub mod fuzzing;
pub mod goal_search;
pub mod output;
pub mod plot;
pub mod progress;
pub mod recording;
pub mod stats;
pub mod study;
