//! # appraise-nav
//!
//! The robot-navigation application of appraise: a disc robot with a 360-beam lidar that decides
//! by SVI over its motor actions and escapes local minima through the affective responses. It
//! implements the idiom traits for the grid-world simulator using only the public APIs of the
//! framework crates:
//!
//! * planning: [`appraise_idiom::GaussianPointModel`] (2-D position, Gaussian current state and
//!   transition, `a = a_support · z_a − a_support/2`);
//! * perception: [`LidarPerception`] over the belief map (map samples along beams, the beam
//!   model, the logistic constraint indicator);
//! * the episode loop [`run_episode`] over an [`appraise_gridworld::World`] with any
//!   [`appraise_affect::Controller`].
//!
//! ```
//! use appraise_gridworld::{GridSpec, OccupancyGrid, World, FREE, OCCUPIED};
//! use appraise_nav::{NavSettings, run_episode};
//!
//! // A walled 6 m x 4 m room; the goal is 3 m to the right of the start.
//! let spec = GridSpec { width: 150, height: 100, resolution: 25.0, origin: [0.0, 0.0] };
//! let mut grid = OccupancyGrid::filled(spec, FREE);
//! for ix in 0..150 { grid.set(ix, 0, OCCUPIED); grid.set(ix, 99, OCCUPIED); }
//! for iy in 0..100 { grid.set(0, iy, OCCUPIED); grid.set(149, iy, OCCUPIED); }
//! let mut settings = NavSettings::paper_goal_seeking();
//! settings.t_max = 30;
//! settings.validate().unwrap();
//! let mut world = World::new(grid, settings.world_config(), [1.5, 2.0], Some([4.5, 2.0]), 1).unwrap();
//! let mut controller = settings.controller.build::<2, 2>().unwrap();
//! let outcome = run_episode(&mut world, &settings, controller.as_mut(), 7, |_| {});
//! assert!(outcome.reached_goal);
//! assert_eq!(outcome.collisions, 0);
//! ```
#![deny(missing_docs)]

mod episode;
mod geodesic;
mod perception;
mod settings;

pub use episode::{
    EpisodeOutcome, NavEnvironment, StepReport, StepSummary, decide, decide_with_perception,
    lidar_perception, map_sample_reach, past_states, planning_model, progress_memory, run_episode,
    safe_prefix, stretched,
};
pub use geodesic::{NavPlanning, interpolated_distance};
pub use perception::{BeamReading, FrontierWay, InformativeBeams, LidarPerception};
pub use settings::{
    FrontierSettings, GeodesicSettings, LidarSettings, MAX_CLUSTER_CELLS, MAX_LENGTH_M,
    MAX_ROBOT_RADIUS_M, MAX_SUBSTEPS, MAX_T_MAX, MIN_RESOLUTION_DEG, NavSettings, PlanningSettings,
    RobotSettings, SettingsError,
};
