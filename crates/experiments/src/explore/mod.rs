//! The exploration study (paper Table 3 and Figure 5): configuration, plan lists, shards, one
//! run per (floor plan, method), summaries, the Table 3 layout and the merge of shard outputs.
//!
//! The binary `explore` is a thin layer over this module; the tests drive the same functions.
//!
//! ## Determinism
//!
//! Every floor plan gets one collision-free start shared by all methods: the configured `start`,
//! or else a [`World`](appraise_gridworld::World) built with the largest robot radius of the configured methods and a
//! colliding start draws it from `derive_seed(seed, name_stream(plan id))`. With `repeats` the
//! plan ids carry the repeat (`ID#K`), so every repeat has its own episode seeds. Run `(plan, method)` uses the episode seed
//! [`run_seed`]. Results are written in completion order, but summaries are computed in plan-list
//! order, so the same configuration gives the same numbers on any thread count (apart from the
//! measured wall times).

mod config;
mod pictures;
mod plans;
mod run;
mod study;
mod summary;

pub use crate::study::Shard;
pub use config::{
    EMBEDDED_PAPER, ExploreConfig, MAX_PLANS, MethodConfig, PaperTable3, PlanSource, load_explore,
    method_file_slug,
};
pub use pictures::{ReplayRequest, read_overlay, render_all, render_repeats, replay_plan};
pub use plans::{LoadedPlan, PlanOrigin, PlanRef, load_plan, plan_list, repeated_plan};
pub use run::{
    NEAREST_FRONTIER_MECHANISM, RunRecord, run_one, run_one_observed, run_seed, shared_start,
};
pub use study::{Manifest, RunOptions, RunReport, merge, ordered, run_study, write_outputs};
pub use summary::{MethodSummary, Summary, figure5, moving_average, summarise, table_md};
