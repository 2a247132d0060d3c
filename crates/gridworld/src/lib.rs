//! # appraise-gridworld
//!
//! The grid-world ("pseudo-SLAM") simulator of the paper's experiments: floor plans become an
//! occupancy grid, a disc robot moves in sub-steps with collision checks, and a 360-beam lidar
//! fills the robot's belief map. Any planner can drive it through the gym-like [`World::reset`] /
//! [`World::step`] interface.
//!
//! ## Place in the layers
//!
//! This crate sits beside the inference and appraisal crates, below the navigation and experiment
//! crates. **Architecture invariant: the simulator knows nothing of appraisals or inference.** It
//! never prints and never parses command lines; files are touched only by the explicit
//! `load_*` / `save_*` / `render_*` functions, which take paths.
//!
//! ## Coordinate convention (used everywhere)
//!
//! Positions are in metres in the floor-plan frame: x along `verts[..][0]`, y along
//! `verts[..][1]`, y increasing upwards. A grid ([`GridSpec`]) has `resolution` cells per metre
//! (25 in the paper) and `origin`, the position of the lower-left corner of cell `(0, 0)`. Cell
//! `(ix, iy)` has `ix` along x and `iy` along y and covers
//! `[origin + ix / resolution, origin + (ix + 1) / resolution)` on each axis; storage is row-major,
//! index `iy * width + ix`. A HouseExpo plan rasterised with a padding of `p` cells has
//! `origin = bbox_min - p / resolution`, so floor-plan coordinates (e.g. the scenario start and goal
//! poses) can be used as they are. Headings are radians counter-clockwise from +x.
//!
//! ## Modules
//!
//! - [`grid`]: [`GridSpec`], [`OccupancyGrid`] (0 free / 0.5 unknown / 1 occupied), the exact ray
//!   traversal [`traverse_ray`].
//! - [`floorplan`]: HouseExpo JSON [`FloorPlan`] loading, writing and rasterising.
//! - [`rosmap`]: ROS `map_server` maps ([`load_ros_map`], [`save_ros_map`]).
//! - [`world`]: [`World`], [`WorldConfig`], motion, lidar, explored fraction.
//! - [`frontier`], [`frontier_explorer`]: frontiers of a belief map, the way to the nearest one,
//!   and the greedy nearest-frontier explorer (the exploration baseline).
//! - [`connectivity`]: configuration space, flood fill, [`reachable`].
//! - [`geodesic`]: the geodesic distance field of a goal ([`GoalDistance`]), freespace paths and
//!   the omniscient [`shortest_path_length`].
//! - [`generator`]: HouseExpo-style multi-room plans ([`generate_floor_plan`]).
//! - [`render`]: PNG / SVG pictures ([`Scene`], [`render_png`], [`render_svg`]).
//!
//! ## Example
//!
//! ```
//! use appraise_gridworld::{FloorPlan, RasterOptions, World, WorldConfig};
//!
//! // A 6 m x 4 m room with a 2 m x 0.5 m pillar joined to the outer wall by a zero-width slit.
//! let json = r#"{"id": "demo", "room_num": 1, "room_category": {},
//!   "bbox": {"min": [0, 0], "max": [6, 4]},
//!   "verts": [[0,0],[6,0],[6,2],[4,2],[4,2.5],[2,2.5],[2,2],[4,2],[6,2],[6,4],[0,4]]}"#;
//! let plan = FloorPlan::from_json_str(json, "demo.json")?;
//! let truth = plan.rasterize(&RasterOptions::default())?;
//! assert!(truth.is_free_i64(truth.spec.cell_of([5.5, 2.0]).0, truth.spec.cell_of([5.5, 2.0]).1));
//!
//! let mut world = World::new(truth, WorldConfig::goal_seeking(), [1.0, 1.0], Some([5.0, 3.5]), 7)?;
//! let first = world.reset();
//! assert_eq!(first.position, [1.0, 1.0]);
//! let before = world.explored_fraction();
//! let out = world.step([1.0, 0.0]);
//! assert!(!out.collided);
//! assert!((out.travelled - 1.0).abs() < 1e-9);
//! assert!(out.explored_fraction >= before);
//! # Ok::<(), appraise_gridworld::GridError>(())
//! ```
#![deny(missing_docs)]

pub mod animation;
pub mod connectivity;
pub mod draw;
pub mod error;
pub mod floorplan;
pub mod free_space;
pub mod freespace_planner;
pub mod frontier;
pub mod frontier_explorer;
pub mod generator;
pub mod geodesic;
pub mod grid;
pub mod render;
pub mod rosmap;
mod search;
pub mod world;

pub use animation::AnimatedPng;
pub use connectivity::{ConfigSpace, disc_collides, reachable};
pub use error::{GridError, Result, short_num};
pub use floorplan::{
    BBox, FloorPlan, MAX_COORD_M, PLAN_KEYS, RasterOptions, load_floor_plan, save_floor_plan,
};
pub use free_space::{
    FreeDistance, RayDirection, traverse_ray_skipping_free, traverse_ray_skipping_free_along,
};
pub use freespace_planner::{FreespacePlanner, PlannerOutcome, motion_along};
pub use frontier::{
    FrontierMap, FrontierPath, FrontierSearch, frontier_clusters, nearest_frontier_path,
    wall_distance,
};
pub use frontier_explorer::{FrontierMove, NearestFrontierConfig, NearestFrontierExplorer};
pub use generator::{
    GeneratorOptions, MAX_GENERATOR_ATTEMPTS, MAX_GENERATOR_RADIUS_M, MAX_GENERATOR_RESOLUTION,
    MAX_GENERATOR_ROOMS, MAX_GENERATOR_SIDE_M, generate_floor_plan, generate_plan_set,
    try_generate_floor_plan,
};
pub use geodesic::{GeodesicOptions, GoalDistance, path_length, shortest_path_length};
pub use grid::{CellClass, FREE, GridSpec, OCCUPIED, OccupancyGrid, UNKNOWN, traverse_ray};
pub use render::{
    Raster, Rgb, Scene, Trajectory, render_png, render_png_bytes, render_raster, render_svg,
    render_svg_string,
};
pub use rosmap::{
    MAX_IMAGE_PIXELS, MAX_YAML_BYTES, MAX_YAML_NESTING, ROS_MAP_KEYS, RosMapMeta, load_ros_map,
    parse_ros_map_yaml, save_ros_map,
};
pub use world::{Observation, StepOutcome, World, WorldConfig};
