//! The exploration study (paper Table 3 and Figure 5): configuration, plan lists, shards, one
//! run per (floor plan, method), summaries, the Table 3 layout and the merge of shard outputs.
//!
//! The binary `explore` is a thin layer over this module; the tests drive the same functions.
//!
//! ## Determinism
//!
//! Every floor plan gets one collision-free start shared by all methods: the configured `start`,
//! or else a [`World`] built with the largest robot radius of the configured methods and a
//! colliding start draws it from `derive_seed(seed, name_stream(plan id))`. With `repeats` the
//! plan ids carry the repeat (`ID#K`), so every repeat has its own episode seeds. Run `(plan, method)` uses the episode seed
//! [`run_seed`]. Results are written in completion order, but summaries are computed in plan-list
//! order, so the same configuration gives the same numbers on any thread count (apart from the
//! measured wall times).

use crate::config::{parse_json, read_json, validate_name};
use crate::output::{
    JsonlWriter, check_foreign_results, drop_cut_off_line, lock_dir, median, read_jsonl,
    read_jsonl_file, write_atomic, write_json_atomic,
};
use anyhow::{Context, Result, anyhow, bail};
use appraise_gridworld::{
    FloorPlan, GeneratorOptions, NearestFrontierConfig, NearestFrontierExplorer, OccupancyGrid,
    RasterOptions, World, try_generate_floor_plan,
};
use appraise_idiom::{derive_seed, name_stream};
use appraise_nav::{NavSettings, run_episode};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The paper's Table 3 row of one method (percentages in percent, collisions per time step as a
/// fraction).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperTable3 {
    /// Floor plans (784).
    pub maps: usize,
    /// Plans not explored beyond 95 %.
    pub not_fully_explored: usize,
    /// Mean explored area, percent.
    pub mean_explored: f64,
    /// Mean explored area of the plans not fully explored, percent.
    pub mean_explored_unfinished: f64,
    /// Plans with at least one collision.
    pub maps_with_collisions: usize,
    /// Collisions over all plans.
    pub collisions: usize,
    /// Collisions per time step (a fraction; the paper prints it per mille).
    pub collisions_per_timestep: f64,
}

/// One method of the study: a name and the full navigation settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MethodConfig {
    /// Column name (`AKS`, `AR`, `AR small`).
    pub name: String,
    /// Everything the robot and its controller need (no goal: exploration).
    pub settings: NavSettings,
    /// The paper's numbers for this method, if it is in the paper.
    #[serde(default)]
    pub paper: Option<PaperTable3>,
    /// Beyond the paper: the method is the greedy nearest-frontier baseline
    /// ([`NearestFrontierExplorer`]) instead of the configured controller: same simulator,
    /// start, lidar, radius, `substeps` and `t_max` (from `settings`), one `World::step` per
    /// decision. Its `step` defaults to the longest action of the planning model, the
    /// half-diagonal of `settings.planning.a_support` (√2 m for [2, 2]). Default `null`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nearest_frontier: Option<NearestFrontierConfig>,
}

impl MethodConfig {
    /// The step of the nearest-frontier baseline: its configured `step`, or else the longest
    /// action of the planning model (`|a_support| / 2`). `None` for other methods.
    pub fn nearest_frontier_step(&self) -> Option<f64> {
        self.nearest_frontier.map(|nf| {
            nf.step.unwrap_or_else(|| {
                let a = self.settings.planning.a_support;
                (a[0] / 2.0).hypot(a[1] / 2.0)
            })
        })
    }
}

/// Where the floor plans come from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum PlanSource {
    /// `count` plans of the gridworld generator; plan `i` (id `gen-iiii`) uses the seed
    /// `seed * 0x9E3779B97F4A7C15 + i` (as `appraise_gridworld::generate_plan_set`).
    Generate {
        /// Number of plans.
        count: usize,
        /// Base seed of the plan set.
        seed: u64,
        /// Generator options (default: the generator's defaults, Table 3's selection).
        #[serde(default)]
        options: Option<GeneratorOptions>,
    },
    /// HouseExpo JSON or ROS map YAML files and directories of them, relative to the config file.
    Files(Vec<String>),
}

/// An exploration study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExploreConfig {
    /// The configuration's name (the default output directory is `results/explore/<name>`).
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub about: String,
    /// Base seed of the starts and the episodes.
    pub seed: u64,
    /// Map resolution, cells per metre (25).
    pub meter2pixel: f64,
    /// The floor plans.
    pub plans: PlanSource,
    /// The methods (table columns), in order.
    pub methods: Vec<MethodConfig>,
    /// Runs per (plan, method), each with its own episode seed (default 1). With `repeats` > 1
    /// the plan list holds every plan `repeats` times, as `ID#K` (K = 0 .. repeats-1), and each
    /// repeat counts as one row of the summary: a many-seed study of few plans.
    #[serde(default = "one")]
    pub repeats: usize,
    /// One start for every plan and repeat (metres in the plans' frame; it must be
    /// collision-free for the largest robot radius on every plan). Default: a start drawn per
    /// plan (and per repeat) from the plan id.
    #[serde(default)]
    pub start: Option<[f64; 2]>,
    /// Runs whose final explored fraction is at most this (in 0 ..= 1) count as stuck, e.g. the
    /// start room's share of a plan: `summary.json` then reports `stuck` per method.
    #[serde(default)]
    pub stuck_explored: Option<f64>,
    /// Make the unknown cells of ROS-map plans walls. A ROS map recovered from a robot's belief
    /// (such as `maps/reference-run/`) marks what that robot never saw as unknown; the simulator
    /// keeps unknown truth unknown (a beam stops there, the belief never learns it, and touching
    /// it is a collision), so an unknown patch open to free space is a frontier that never
    /// resolves. Walls there make the plan what the recording robot saw (explored fractions are
    /// unchanged: they count free cells). Default `false`.
    #[serde(default)]
    pub unseen_as_walls: bool,
}

fn one() -> usize {
    1
}

/// The part of a picture file name that names a method: its characters other than ASCII
/// letters, digits and `-_.` replaced by `_` (`AR small` gives `AR_small`).
pub fn method_file_slug(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

impl ExploreConfig {
    /// Validate everything; errors name `source` and the field.
    pub fn validate(&self, source: &str) -> Result<()> {
        validate_name(&self.name, source)?;
        if !(self.meter2pixel.is_finite() && self.meter2pixel > 0.0) {
            bail!(
                "{source}: field `meter2pixel`: must be a finite number > 0, got {}",
                self.meter2pixel
            );
        }
        match &self.plans {
            PlanSource::Generate { count, options, .. } => {
                if *count == 0 || *count > MAX_PLANS {
                    bail!(
                        "{source}: field `plans.generate.count` (or --count): must be in 1..={MAX_PLANS}, got {count}"
                    );
                }
                if let Some(o) = options {
                    o.validate()
                        .map_err(|e| anyhow!("{source}: field `plans.generate.options`: {e}"))?;
                }
            }
            PlanSource::Files(f) => {
                if f.is_empty() {
                    bail!(
                        "{source}: field `plans.files`: at least one file or directory is needed"
                    );
                }
            }
        }
        if self.methods.is_empty() {
            bail!("{source}: field `methods`: at least one method is needed");
        }
        if self.repeats == 0 || self.repeats > MAX_PLANS {
            bail!(
                "{source}: field `repeats`: must be in 1..={MAX_PLANS}, got {}",
                self.repeats
            );
        }
        if let PlanSource::Generate { count, .. } = &self.plans
            && count.saturating_mul(self.repeats) > MAX_PLANS
        {
            bail!(
                "{source}: fields `plans.generate.count` x `repeats`: {count} x {} runs per method is more than {MAX_PLANS}",
                self.repeats
            );
        }
        if let Some(st) = self.start
            && !st.iter().all(|v| v.is_finite())
        {
            bail!("{source}: field `start`: must be two finite numbers (metres), got {st:?}");
        }
        if let Some(f) = self.stuck_explored
            && !(0.0..=1.0).contains(&f)
        {
            bail!("{source}: field `stuck_explored`: must be a fraction in 0 ..= 1, got {f}");
        }
        for (i, m) in self.methods.iter().enumerate() {
            if m.name.chars().count() > crate::config::MAX_NAME_LEN {
                bail!(
                    "{source}: field `methods[{i}].name`: {} is too long: at most {} characters",
                    crate::config::quote_name(&m.name),
                    crate::config::MAX_NAME_LEN
                );
            }
            if m.name.trim().is_empty() || self.methods[..i].iter().any(|o| o.name == m.name) {
                bail!(
                    "{source}: field `methods[{i}].name`: must be non-empty and unique, got {}",
                    crate::config::quote_name(&m.name)
                );
            }
            if let Some(o) = self.methods[..i]
                .iter()
                .find(|o| method_file_slug(&o.name) == method_file_slug(&m.name))
            {
                bail!(
                    "{source}: field `methods[{i}].name`: `{}` and `{}` give the same picture file name `{}` (characters other than letters, digits and `-_.` become `_`): rename one",
                    o.name,
                    m.name,
                    method_file_slug(&m.name)
                );
            }
            m.settings.validate().map_err(|e| {
                anyhow!(
                    "{source}: field `methods[{i}].settings.{}` ({}): {}",
                    e.field,
                    m.name,
                    e.reason
                )
            })?;
            if let Some(nf) = &m.nearest_frontier {
                nf.validate().map_err(|(field, reason)| {
                    anyhow!(
                        "{source}: field `methods[{i}].nearest_frontier.{field}` ({}): {reason}",
                        m.name
                    )
                })?;
            }
        }
        Ok(())
    }

    /// The largest robot radius of the methods (the shared start is free for all of them).
    pub fn max_radius(&self) -> f64 {
        self.methods
            .iter()
            .map(|m| m.settings.robot.radius)
            .fold(0.0, f64::max)
    }
}

/// The largest number of floor plans of a study (`plans.generate.count`, `--count`): 100 000.
pub const MAX_PLANS: usize = 100_000;

/// The embedded default configuration (`configs/exploration/paper.json`).
pub const EMBEDDED_PAPER: &str = include_str!("../../../configs/exploration/paper.json");

/// Load an exploration configuration from `path` (or the embedded default) and validate it.
/// Returns the configuration and the directory relative file names resolve against.
pub fn load_explore(path: Option<&Path>) -> Result<(ExploreConfig, PathBuf, String)> {
    let (cfg, base, name): (ExploreConfig, PathBuf, String) = match path {
        Some(p) => (
            crate::config::read_config(p)?,
            p.parent()
                .map(Path::to_path_buf)
                .unwrap_or_else(|| PathBuf::from(".")),
            p.display().to_string(),
        ),
        None => {
            let name = "<embedded configs/exploration/paper.json>".to_string();
            (parse_json(EMBEDDED_PAPER, &name)?, PathBuf::from("."), name)
        }
    };
    cfg.validate(&name)?;
    Ok((cfg, base, name))
}

/// One floor plan of the list.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanRef {
    /// Its id (the generator's `gen-0000`, or the file stem).
    pub id: String,
    /// How to get it.
    pub source: PlanOrigin,
}

/// How a plan is obtained.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlanOrigin {
    /// Generated from a seed.
    Generated {
        /// The generator seed.
        seed: u64,
    },
    /// A file (HouseExpo JSON, or ROS map YAML).
    File(PathBuf),
}

/// A loaded plan: the true occupancy grid and, for HouseExpo plans, the polygon.
#[derive(Clone, Debug)]
pub struct LoadedPlan {
    /// Its id.
    pub id: String,
    /// The true map.
    pub grid: OccupancyGrid,
    /// The floor plan (None for ROS maps).
    pub plan: Option<FloorPlan>,
}

impl LoadedPlan {
    /// True free area in m^2.
    pub fn free_area_m2(&self) -> f64 {
        let (free, _, _) = self.grid.counts();
        free as f64 / (self.grid.spec.resolution * self.grid.spec.resolution)
    }
}

fn is_map_file(p: &Path) -> bool {
    matches!(
        p.extension().and_then(|e| e.to_str()),
        Some("json" | "yaml" | "yml")
    )
}

/// The plan list of a configuration (ids must be unique). `files` entries are files or
/// directories (their `.json`, `.yaml` and `.yml` files, sorted by name), relative to `base`.
pub fn plan_list(cfg: &ExploreConfig, base: &Path) -> Result<Vec<PlanRef>> {
    let mut out: Vec<PlanRef> = match &cfg.plans {
        PlanSource::Generate { count, seed, .. } => (0..*count)
            .map(|i| PlanRef {
                id: format!("gen-{i:04}"),
                source: PlanOrigin::Generated {
                    seed: seed
                        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
                        .wrapping_add(i as u64),
                },
            })
            .collect(),
        PlanSource::Files(entries) => {
            let mut out = Vec::new();
            for e in entries {
                let p = base.join(e);
                if p.is_dir() {
                    let mut files: Vec<PathBuf> = std::fs::read_dir(&p)
                        .with_context(|| format!("{}: cannot list the directory", p.display()))?
                        .filter_map(|d| d.ok().map(|d| d.path()))
                        .filter(|f| f.is_file() && is_map_file(f))
                        .collect();
                    files.sort();
                    if files.is_empty() {
                        bail!(
                            "{}: the directory holds no .json, .yaml or .yml map",
                            p.display()
                        );
                    }
                    out.extend(files);
                } else if p.is_file() {
                    out.push(p);
                } else {
                    bail!("{}: no such file or directory", p.display());
                }
            }
            out.into_iter()
                .map(|p| {
                    let id = p
                        .file_stem()
                        .and_then(|s| s.to_str())
                        .ok_or_else(|| {
                            anyhow!(
                                "{}: the file name is not UTF-8 text, so it cannot be a plan id: rename the file",
                                p.display()
                            )
                        })?
                        .to_string();
                    Ok(PlanRef {
                        id,
                        source: PlanOrigin::File(p),
                    })
                })
                .collect::<Result<Vec<_>>>()?
        }
    };
    if cfg.repeats > 1 {
        if out.len().saturating_mul(cfg.repeats) > MAX_PLANS {
            bail!(
                "{} plans x `repeats` {} runs per method is more than {MAX_PLANS}",
                out.len(),
                cfg.repeats
            );
        }
        out = out
            .iter()
            .flat_map(|p| {
                (0..cfg.repeats).map(move |k| PlanRef {
                    id: format!("{}#{k}", p.id),
                    source: p.source.clone(),
                })
            })
            .collect();
    }
    let mut seen = BTreeMap::new();
    for p in &out {
        if let Some(prev) = seen.insert(p.id.clone(), p) {
            let show = |o: &PlanOrigin| match o {
                PlanOrigin::File(f) => f.display().to_string(),
                PlanOrigin::Generated { seed } => format!("generated with seed {seed}"),
            };
            bail!(
                "plan id `{}` appears twice ({} and {}): plan ids (file stems) must be unique",
                p.id,
                show(&prev.source),
                show(&p.source)
            );
        }
    }
    Ok(out)
}

/// The plan a plan-list entry (or a record's `plan`) repeats: `ID` of `ID#K` when the
/// configuration has `repeats` > 1, else the id itself.
pub fn repeated_plan<'a>(cfg: &ExploreConfig, id: &'a str) -> &'a str {
    match id.rsplit_once('#') {
        Some((base, _)) if cfg.repeats > 1 => base,
        _ => id,
    }
}

/// Load or generate one plan.
pub fn load_plan(cfg: &ExploreConfig, plan: &PlanRef) -> Result<LoadedPlan> {
    let opts = RasterOptions {
        resolution: cfg.meter2pixel,
        ..RasterOptions::default()
    };
    match &plan.source {
        PlanOrigin::Generated { seed } => {
            let gen_opts = match &cfg.plans {
                PlanSource::Generate {
                    options: Some(o), ..
                } => o.clone(),
                _ => GeneratorOptions::default(),
            };
            let mut fp = try_generate_floor_plan(&gen_opts, *seed)
                .with_context(|| format!("generating plan {}", plan.id))?;
            fp.id = plan.id.clone();
            let grid = fp
                .rasterize(&opts)
                .with_context(|| format!("rasterising plan {}", plan.id))?;
            Ok(LoadedPlan {
                id: plan.id.clone(),
                grid,
                plan: Some(fp),
            })
        }
        PlanOrigin::File(p) => {
            let ext = p.extension().and_then(|e| e.to_str()).unwrap_or("");
            if matches!(ext, "yaml" | "yml") {
                let mut grid = crate::config::load_map_file(p, cfg.meter2pixel)?;
                if cfg.unseen_as_walls {
                    for c in &mut grid.cells {
                        if *c == appraise_gridworld::UNKNOWN {
                            *c = appraise_gridworld::OCCUPIED;
                        }
                    }
                }
                Ok(LoadedPlan {
                    id: plan.id.clone(),
                    grid,
                    plan: None,
                })
            } else {
                let fp = appraise_gridworld::load_floor_plan(p)?;
                let grid = fp
                    .rasterize(&opts)
                    .with_context(|| format!("{}: rasterising", p.display()))?;
                Ok(LoadedPlan {
                    id: plan.id.clone(),
                    grid,
                    plan: Some(fp),
                })
            }
        }
    }
}

/// A slice `K/N` of a list: element `i` (0-based) belongs to shard `K` (1-based) iff
/// `i % N == K - 1`. Round-robin slicing spreads plans of every size over the shards.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard, `1..=n`.
    pub k: usize,
    /// Number of shards.
    pub n: usize,
}

impl Shard {
    /// Parse `K/N` (1-based: `1/4` .. `4/4`).
    pub fn parse(s: &str) -> Result<Shard> {
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| anyhow!("--shard `{s}`: expected K/N, e.g. 1/4"))?;
        let k: usize = k
            .trim()
            .parse()
            .map_err(|_| anyhow!("--shard `{s}`: K is not a whole number"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| anyhow!("--shard `{s}`: N is not a whole number"))?;
        if n == 0 {
            bail!("--shard `{s}`: N must be at least 1");
        }
        if k == 0 || k > n {
            bail!("--shard `{s}`: K must be in 1..={n} (shards are numbered from 1)");
        }
        Ok(Shard { k, n })
    }

    /// Whether list element `index` (0-based) is in this shard.
    pub fn contains(&self, index: usize) -> bool {
        index % self.n == self.k - 1
    }

    /// The elements of `list` in this shard, in order.
    pub fn select<T: Clone>(&self, list: &[T]) -> Vec<T> {
        list.iter()
            .enumerate()
            .filter(|(i, _)| self.contains(*i))
            .map(|(_, t)| t.clone())
            .collect()
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

/// What an output directory was made from: checked on resume and by [`merge`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// The effective configuration (flags applied).
    pub config: ExploreConfig,
    /// The whole plan list (ids), before sharding.
    pub plans: Vec<String>,
    /// The shard of this directory, if any.
    pub shard: Option<Shard>,
}

/// One line of `runs.jsonl`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Plan id.
    pub plan: String,
    /// Method name.
    pub method: String,
    /// Episode seed.
    pub seed: u64,
    /// The shared start.
    pub start: [f64; 2],
    /// True free area of the plan, m^2.
    pub free_area_m2: f64,
    /// Decisions taken.
    pub steps: usize,
    /// Explored fraction after the first scan (index 0) and after every step.
    pub explored: Vec<f64>,
    /// Explored beyond `explore_done_fraction`.
    pub finished: bool,
    /// Steps whose motion collided.
    pub collisions: usize,
    /// Decision wall times, ms.
    pub decision_ms: Vec<f64>,
    /// Positions after reset and after every step.
    pub trajectory: Vec<[f64; 2]>,
    /// Chosen mechanism per step.
    pub mechanisms: Vec<String>,
    /// Wall time of the episode, s.
    pub wall_time_s: f64,
}

impl RunRecord {
    /// Final explored fraction.
    pub fn final_explored(&self) -> f64 {
        self.explored.last().copied().unwrap_or(0.0)
    }
}

/// Episode seed of `(plan, method)`.
pub fn run_seed(cfg: &ExploreConfig, plan: &str, method: &str) -> u64 {
    derive_seed(
        derive_seed(cfg.seed, name_stream(plan)),
        name_stream(method),
    )
}

/// The start shared by every method on `plan`: the configured `start` (checked to be inside the
/// plan and collision-free for the largest robot radius), or else a collision-free position for
/// the largest robot radius drawn from the plan id.
pub fn shared_start(cfg: &ExploreConfig, plan: &LoadedPlan) -> Result<[f64; 2]> {
    if let Some(st) = cfg.start {
        let r = cfg.max_radius();
        let spec = plan.grid.spec;
        if !spec.contains(st) {
            bail!(
                "field `start`: {st:?} is outside plan {} (it spans {})",
                plan.id,
                crate::config::extent_of(&spec)
            );
        }
        if appraise_gridworld::disc_collides(&plan.grid, st, r) {
            bail!(
                "field `start`: {st:?} is not collision-free on plan {} for the largest robot radius {r} m (it overlaps a wall, unknown space or the map's edge)",
                plan.id
            );
        }
        return Ok(st);
    }
    let mut wc = cfg.methods[0].settings.world_config();
    wc.robot_radius = cfg.max_radius();
    let seed = derive_seed(cfg.seed, name_stream(&plan.id));
    let w = World::new(plan.grid.clone(), wc, [-1e9, -1e9], None, seed)
        .with_context(|| format!("plan {}: choosing the start", plan.id))?;
    Ok(w.start())
}

/// Run method `m` on a loaded plan from `start`.
pub fn run_one(
    cfg: &ExploreConfig,
    plan: &LoadedPlan,
    m: &MethodConfig,
    start: [f64; 2],
) -> Result<RunRecord> {
    run_one_observed(cfg, plan, m, start, |_| {})
}

/// [`run_one`], calling `observe` after every decision (recordings and replays,
/// [`crate::recording`]); the run is the same.
pub fn run_one_observed(
    cfg: &ExploreConfig,
    plan: &LoadedPlan,
    m: &MethodConfig,
    start: [f64; 2],
    observe: impl FnMut(&appraise_nav::StepReport<'_>),
) -> Result<RunRecord> {
    let seed = run_seed(cfg, &plan.id, &m.name);
    let settings = &m.settings;
    let mut world = World::new(
        plan.grid.clone(),
        settings.world_config(),
        start,
        None,
        seed,
    )
    .with_context(|| format!("plan {}, method {}: building the world", plan.id, m.name))?;
    if let (Some(nf), Some(step)) = (m.nearest_frontier, m.nearest_frontier_step()) {
        return Ok(run_nearest_frontier(plan, m, world, seed, nf, step));
    }
    let mut controller = settings
        .controller
        .build::<2, 2>()
        .map_err(|e| anyhow!("method {}: controller: {e}", m.name))?;
    let first = world.explored_fraction();
    let outcome = run_episode(&mut world, settings, controller.as_mut(), seed, observe);
    let mut explored = vec![first];
    explored.extend(outcome.trajectory.iter().map(|t| t.explored));
    Ok(RunRecord {
        plan: plan.id.clone(),
        method: m.name.clone(),
        seed,
        start: outcome.start,
        free_area_m2: plan.free_area_m2(),
        steps: outcome.steps,
        finished: outcome.explored > settings.explore_done_fraction,
        explored,
        collisions: outcome.collisions,
        decision_ms: outcome.trajectory.iter().map(|t| t.decision_ms).collect(),
        trajectory: world.trajectory().to_vec(),
        mechanisms: outcome
            .trajectory
            .iter()
            .map(|t| t.mechanism.clone())
            .collect(),
        wall_time_s: outcome.wall_time_s,
    })
}

/// The mechanism name the nearest-frontier baseline's decisions carry in `runs.jsonl`.
pub const NEAREST_FRONTIER_MECHANISM: &str = "NearestFrontier";

/// Run the nearest-frontier baseline in `world` (built at the shared start) until it has
/// explored beyond the done fraction, `t_max` decisions are taken, or no frontier is reachable.
fn run_nearest_frontier(
    plan: &LoadedPlan,
    m: &MethodConfig,
    mut world: World,
    seed: u64,
    nf: NearestFrontierConfig,
    step: f64,
) -> RunRecord {
    let settings = &m.settings;
    let t0 = std::time::Instant::now();
    let mut explorer = NearestFrontierExplorer::new(step, nf);
    let mut explored = vec![world.explored_fraction()];
    let mut decision_ms = Vec::new();
    let mut mechanisms = Vec::new();
    let mut done = world.explored_fraction() > settings.explore_done_fraction;
    while !done && world.steps() < settings.t_max {
        let d0 = std::time::Instant::now();
        let Some(mv) = explorer.decide(&world) else {
            break;
        };
        decision_ms.push(d0.elapsed().as_secs_f64() * 1e3);
        let out = world.step(mv.action);
        done = out.done;
        explored.push(out.explored_fraction);
        mechanisms.push(NEAREST_FRONTIER_MECHANISM.to_string());
    }
    RunRecord {
        plan: plan.id.clone(),
        method: m.name.clone(),
        seed,
        start: world.start(),
        free_area_m2: plan.free_area_m2(),
        steps: world.steps(),
        finished: world.explored_fraction() > settings.explore_done_fraction,
        explored,
        collisions: world.collisions(),
        decision_ms,
        trajectory: world.trajectory().to_vec(),
        mechanisms,
        wall_time_s: t0.elapsed().as_secs_f64(),
    }
}

/// One method's row of `summary.json` (percentages in percent).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MethodSummary {
    /// Method name.
    pub name: String,
    /// Plans run.
    pub maps: usize,
    /// Plans not explored beyond the done fraction (95 %).
    pub not_fully_explored: usize,
    /// Mean final explored area, percent (null without plans).
    pub mean_explored: Option<f64>,
    /// Mean final explored area of the unfinished plans, percent (null if none).
    pub mean_explored_unfinished: Option<f64>,
    /// Plans with at least one collision.
    pub maps_with_collisions: usize,
    /// Collisions over all plans.
    pub collisions: usize,
    /// Collisions per decision step (a fraction).
    pub collisions_per_timestep: f64,
    /// Median decision wall time over all decisions, ms (a measurement: varies run to run;
    /// null without decisions).
    pub decision_ms_median: Option<f64>,
    /// Standard error of `mean_explored`, percent points (null with fewer than 2 plans).
    #[serde(default)]
    pub std_error_explored: Option<f64>,
    /// Runs whose final explored fraction is at most the configuration's `stuck_explored`
    /// (null if it sets none).
    #[serde(default)]
    pub stuck: Option<usize>,
}

/// `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Configuration name.
    pub config: String,
    /// Plans in the list (all shards).
    pub plans: usize,
    /// One row per method, in config order.
    pub methods: Vec<MethodSummary>,
}

/// Summarise the records of the methods of `cfg` over the plans `plans` (in that order).
pub fn summarise(cfg: &ExploreConfig, plans: &[String], records: &[RunRecord]) -> Summary {
    let by_key: BTreeMap<(&str, &str), &RunRecord> = records
        .iter()
        .map(|r| ((r.plan.as_str(), r.method.as_str()), r))
        .collect();
    let methods = cfg
        .methods
        .iter()
        .map(|m| {
            let runs: Vec<&RunRecord> = plans
                .iter()
                .filter_map(|p| by_key.get(&(p.as_str(), m.name.as_str())).copied())
                .collect();
            let n = runs.len();
            let unfinished: Vec<f64> = runs
                .iter()
                .filter(|r| !r.finished)
                .map(|r| 100.0 * r.final_explored())
                .collect();
            let steps: usize = runs.iter().map(|r| r.steps).sum();
            let collisions: usize = runs.iter().map(|r| r.collisions).sum();
            let ms: Vec<f64> = runs
                .iter()
                .flat_map(|r| r.decision_ms.iter().copied())
                .collect();
            let explored: Vec<f64> = runs.iter().map(|r| 100.0 * r.final_explored()).collect();
            MethodSummary {
                name: m.name.clone(),
                maps: n,
                not_fully_explored: unfinished.len(),
                mean_explored: (n > 0).then(|| {
                    runs.iter().map(|r| 100.0 * r.final_explored()).sum::<f64>() / n as f64
                }),
                mean_explored_unfinished: (!unfinished.is_empty())
                    .then(|| unfinished.iter().sum::<f64>() / unfinished.len() as f64),
                maps_with_collisions: runs.iter().filter(|r| r.collisions > 0).count(),
                collisions,
                collisions_per_timestep: if steps > 0 {
                    collisions as f64 / steps as f64
                } else {
                    0.0
                },
                decision_ms_median: (!ms.is_empty()).then(|| median(&ms)),
                std_error_explored: std_error(&explored),
                stuck: cfg
                    .stuck_explored
                    .map(|f| runs.iter().filter(|r| r.final_explored() <= f).count()),
            }
        })
        .collect();
    Summary {
        config: cfg.name.clone(),
        plans: plans.len(),
        methods,
    }
}

/// Standard error of the mean of `v` (sample standard deviation / sqrt n); None below 2 values.
fn std_error(v: &[f64]) -> Option<f64> {
    let n = v.len();
    if n < 2 {
        return None;
    }
    let mean = v.iter().sum::<f64>() / n as f64;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    Some((var / n as f64).sqrt())
}

fn pct(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.1} %")
    } else {
        "-".into()
    }
}

/// `table.md`: the paper's Table 3 layout (rows: measures; columns: methods, ours beside the
/// paper's).
pub fn table_md(cfg: &ExploreConfig, s: &Summary) -> String {
    let mut t = format!("# explore: {}\n\n", cfg.name);
    let runs = s.methods.first().map(|m| m.maps).unwrap_or(0);
    let what = match &cfg.plans {
        PlanSource::Generate { .. } => "generated floor plans",
        PlanSource::Files(_) => "floor-plan files",
    };
    let ours = if cfg.repeats > 1 {
        format!(
            "{runs} runs ({} seeds on each of {} {what}; every run counts as a plan below)",
            cfg.repeats,
            s.plans / cfg.repeats
        )
    } else {
        format!("{runs} plans ({what})")
    };
    let start = match cfg.start {
        Some(st) => format!(", start ({:.2}, {:.2}) m", st[0], st[1]),
        None => String::new(),
    };
    t.push_str(&format!(
        "Table 3 layout. Ours: {ours}{start}, t_max per method as configured; paper: HouseExpo subset of 784 plans.\n\n"
    ));
    t.push_str("| |");
    for m in &s.methods {
        t.push_str(&format!(" {} (ours) | {} (paper) |", m.name, m.name));
    }
    t.push_str("\n|---|");
    for _ in &s.methods {
        t.push_str("---|---|");
    }
    t.push('\n');
    let paper = |name: &str| {
        cfg.methods
            .iter()
            .find(|m| m.name == name)
            .and_then(|m| m.paper.clone())
    };
    type Row<'a> = (
        &'a str,
        Box<dyn Fn(&MethodSummary) -> String>,
        Box<dyn Fn(&PaperTable3) -> String>,
    );
    let mut rows: Vec<Row> = vec![
        (
            "Floor plans",
            Box::new(|m| m.maps.to_string()),
            Box::new(|p| p.maps.to_string()),
        ),
        (
            "Not fully explored",
            Box::new(|m| m.not_fully_explored.to_string()),
            Box::new(|p| p.not_fully_explored.to_string()),
        ),
        (
            "Mean explored",
            Box::new(|m| m.mean_explored.map(pct).unwrap_or_else(|| "-".into())),
            Box::new(|p| pct(p.mean_explored)),
        ),
        (
            "Standard error of mean explored",
            Box::new(|m| {
                m.std_error_explored
                    .map(|v| format!("{v:.1}"))
                    .unwrap_or_else(|| "-".into())
            }),
            Box::new(|_| "-".into()),
        ),
        (
            "Mean explored of unfinished",
            Box::new(|m| {
                m.mean_explored_unfinished
                    .map(pct)
                    .unwrap_or_else(|| "-".into())
            }),
            Box::new(|p| pct(p.mean_explored_unfinished)),
        ),
        (
            "Plans with collisions",
            Box::new(|m| m.maps_with_collisions.to_string()),
            Box::new(|p| p.maps_with_collisions.to_string()),
        ),
        (
            "Collisions",
            Box::new(|m| m.collisions.to_string()),
            Box::new(|p| p.collisions.to_string()),
        ),
        (
            "Collisions per time step",
            Box::new(|m| format!("{:.2} ‰", 1e3 * m.collisions_per_timestep)),
            Box::new(|p| format!("{:.2} ‰", 1e3 * p.collisions_per_timestep)),
        ),
        (
            "Median decision time",
            Box::new(|m| match m.decision_ms_median {
                Some(v) if v.is_finite() => format!("{v:.0} ms"),
                _ => "-".into(),
            }),
            Box::new(|_| "1.7-5.3 s".into()),
        ),
    ];
    let stuck_label = cfg
        .stuck_explored
        .map(|f| format!("Stuck (explored <= {:.1} %)", 100.0 * f));
    if let Some(label) = &stuck_label {
        rows.push((
            label.as_str(),
            Box::new(|m| m.stuck.map(|n| n.to_string()).unwrap_or_else(|| "-".into())),
            Box::new(|_| "-".into()),
        ));
    }
    for (label, ours, theirs) in &rows {
        t.push_str(&format!("| {label} |"));
        for m in &s.methods {
            let p = paper(&m.name)
                .map(|p| theirs(&p))
                .unwrap_or_else(|| "-".into());
            t.push_str(&format!(" {} | {} |", ours(m), p));
        }
        t.push('\n');
    }
    t
}

/// Options of one study run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Output directory.
    pub out: PathBuf,
    /// Worker threads (0: all cores).
    pub threads: usize,
    /// Only this shard of the plan list.
    pub shard: Option<Shard>,
    /// Progress bar.
    pub quiet: bool,
    /// Record every decision of the runs made (not of those resumed).
    pub recorder: Option<std::sync::Arc<crate::recording::Recorder>>,
}

/// What a study run did.
#[derive(Clone, Debug)]
pub struct RunReport {
    /// Runs made now.
    pub ran: usize,
    /// Runs found done in the output directory.
    pub resumed: usize,
    /// The summary written.
    pub summary: Summary,
    /// Every record of this directory, in plan-list then method order.
    pub records: Vec<RunRecord>,
}

/// Run (or resume) a study in `opts.out`: `manifest.json`, `runs.jsonl` (one line per
/// (plan, method), appended and flushed as runs finish), `summary.json` and `table.md`.
/// A directory holding results of another configuration, plan list or shard is refused.
pub fn run_study(cfg: &ExploreConfig, plans: &[PlanRef], opts: &RunOptions) -> Result<RunReport> {
    let manifest = Manifest {
        config: cfg.clone(),
        plans: plans.iter().map(|p| p.id.clone()).collect(),
        shard: opts.shard,
    };
    if opts.out.exists() && !opts.out.is_dir() {
        bail!(
            "--out {}: exists and is not a directory",
            opts.out.display()
        );
    }
    std::fs::create_dir_all(&opts.out)
        .with_context(|| format!("creating {}", opts.out.display()))?;
    // One process per output directory: a second one would run every run again.
    let _lock = lock_dir(&opts.out)?;
    check_foreign_results(&opts.out, "manifest.json")?;
    let mpath = opts.out.join("manifest.json");
    let mut manifest_exists = mpath.exists();
    let mut differs: Option<&str> = None;
    if manifest_exists {
        let old: Manifest = read_json(&mpath)?;
        // Compare as written: the JSON text round trip is not bit-exact for every float.
        let manifest: Manifest = serde_json::from_str(&serde_json::to_string(&manifest)?)?;
        if old != manifest {
            let what = if old.config != manifest.config {
                "another configuration (or --seed/--count/--maps)"
            } else if old.plans != manifest.plans {
                "another plan list"
            } else {
                "another --shard"
            };
            differs = Some(what);
        }
    }
    let runs_path = opts.out.join("runs.jsonl");
    let contents = read_jsonl_file::<RunRecord>(&runs_path)?;
    let done = &contents.records;
    if let Some(what) = differs {
        // A manifest without a single record is what a run that failed before its first
        // result (a bad plan, a failed start) leaves: it holds no results, so the corrected
        // rerun replaces it.
        if !done.is_empty() || opts.out.join("summary.json").exists() {
            bail!(
                "{}: the directory holds results of {what}: use another --out or remove it",
                opts.out.display()
            );
        }
        manifest_exists = false;
    }
    let mut done_keys: BTreeSet<(String, String)> = BTreeSet::new();
    for r in done {
        if !done_keys.insert((r.plan.clone(), r.method.clone())) {
            bail!(
                "{}: plan {} / method {} appears twice: the file is damaged; use another --out",
                runs_path.display(),
                r.plan,
                r.method
            );
        }
    }
    // A configured start must suit every plan: check it before anything is written.
    if cfg.start.is_some() {
        let mut checked = BTreeSet::new();
        for p in plans {
            if checked.insert(repeated_plan(cfg, &p.id)) {
                shared_start(cfg, &load_plan(cfg, p)?)?;
            }
        }
    }
    // Everything checked: now write.
    if !manifest_exists {
        write_json_atomic(&mpath, &manifest)?;
    }
    drop_cut_off_line(&runs_path, &contents)?;
    let mine: Vec<PlanRef> = match opts.shard {
        Some(s) => s.select(plans),
        None => plans.to_vec(),
    };
    // Jobs grouped by plan (one load and one start per plan), methods inside in parallel.
    let todo: Vec<(PlanRef, Vec<usize>)> = mine
        .iter()
        .map(|p| {
            (
                p.clone(),
                (0..cfg.methods.len())
                    .filter(|&m| !done_keys.contains(&(p.id.clone(), cfg.methods[m].name.clone())))
                    .collect::<Vec<_>>(),
            )
        })
        .filter(|(_, ms)| !ms.is_empty())
        .collect();
    let total: usize = todo.iter().map(|(_, m)| m.len()).sum();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build()?;
    let pb = crate::progress::bar(total as u64, opts.quiet, "explore");
    let writer = Mutex::new(JsonlWriter::append(&runs_path)?);
    let result: Result<()> = pool.install(|| {
        todo.par_iter().try_for_each(|(p, ms)| -> Result<()> {
            let plan = load_plan(cfg, p)?;
            let start = shared_start(cfg, &plan)?;
            ms.par_iter().try_for_each(|&mi| -> Result<()> {
                let m = &cfg.methods[mi];
                let label = crate::recording::RunLabel {
                    name: format!("{}/{}", plan.id, m.name),
                    robot_radius: m.settings.robot.radius,
                    start,
                    goal: None,
                };
                let rec = run_one_observed(cfg, &plan, m, start, |r| {
                    if let Some(recorder) = &opts.recorder {
                        recorder.step(&label, r);
                    }
                })?;
                writer
                    .lock()
                    .map_err(|_| anyhow!("writer poisoned"))?
                    .write(&rec)?;
                pb.set_message(format!(
                    "{} {} {:.0} %",
                    rec.plan,
                    rec.method,
                    100.0 * rec.final_explored()
                ));
                pb.inc(1);
                Ok(())
            })
        })
    });
    pb.finish_and_clear();
    result?;
    let all: Vec<RunRecord> = read_jsonl(&runs_path)?;
    let records = ordered(
        cfg,
        &mine.iter().map(|p| p.id.clone()).collect::<Vec<_>>(),
        &all,
    );
    let summary = summarise(cfg, &manifest.plans, &records);
    write_outputs(cfg, &opts.out, &summary, &records)?;
    Ok(RunReport {
        ran: total,
        resumed: done_keys.len(),
        summary,
        records,
    })
}

/// The records of `plans` x methods, in that order (missing ones skipped).
pub fn ordered(cfg: &ExploreConfig, plans: &[String], all: &[RunRecord]) -> Vec<RunRecord> {
    let by_key: BTreeMap<(&str, &str), &RunRecord> = all
        .iter()
        .map(|r| ((r.plan.as_str(), r.method.as_str()), r))
        .collect();
    plans
        .iter()
        .flat_map(|p| {
            cfg.methods.iter().filter_map(|m| {
                by_key
                    .get(&(p.as_str(), m.name.as_str()))
                    .map(|r| (*r).clone())
            })
        })
        .collect()
}

/// Write `summary.json`, `table.md` and the Figure 5 plot (`figure5.svg`, `figure5.png`).
pub fn write_outputs(
    cfg: &ExploreConfig,
    out: &Path,
    summary: &Summary,
    records: &[RunRecord],
) -> Result<()> {
    write_json_atomic(&out.join("summary.json"), summary)?;
    write_atomic(&out.join("table.md"), table_md(cfg, summary).as_bytes())?;
    let chart = figure5(cfg, records);
    write_atomic(&out.join("figure5.svg"), chart.to_svg().as_bytes())?;
    write_atomic(&out.join("figure5.png"), &chart.to_png()?)?;
    Ok(())
}

/// Moving average of `values` over a centred window of `window` (shrunk at the ends).
pub fn moving_average(values: &[f64], window: usize) -> Vec<f64> {
    let n = values.len();
    let w = window.max(1);
    (0..n)
        .map(|i| {
            let lo = i.saturating_sub(w / 2);
            let hi = (lo + w).min(n);
            let lo = hi.saturating_sub(w);
            values[lo..hi].iter().sum::<f64>() / (hi - lo) as f64
        })
        .collect()
}

/// Figure 5: final explored area per plan (plans sorted by true free area) and its moving
/// average (window 100 plans, or the number of plans if fewer), one colour per method.
pub fn figure5(cfg: &ExploreConfig, records: &[RunRecord]) -> crate::plot::Chart {
    let mut areas: BTreeMap<&str, f64> = BTreeMap::new();
    for r in records {
        areas.insert(&r.plan, r.free_area_m2);
    }
    let mut order: Vec<(&str, f64)> = areas.into_iter().collect();
    order.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(b.0)));
    let rank: BTreeMap<&str, usize> = order
        .iter()
        .enumerate()
        .map(|(i, (p, _))| (*p, i))
        .collect();
    let window = order.len().clamp(1, 100);
    let mut chart = crate::plot::Chart::new(
        "Explored area per floor plan (sorted by true free area)",
        "floor plans sorted by free area",
        "explored area [%]",
    );
    chart.y_range = Some((0.0, 100.0));
    chart.x_integer = true;
    for (mi, m) in cfg.methods.iter().enumerate() {
        let mut pts: Vec<(f64, f64)> = records
            .iter()
            .filter(|r| r.method == m.name)
            .filter_map(|r| {
                rank.get(r.plan.as_str())
                    .map(|&i| (i as f64, 100.0 * r.final_explored()))
            })
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let ys: Vec<f64> = pts.iter().map(|p| p.1).collect();
        let avg = moving_average(&ys, window);
        let colour = crate::plot::PALETTE[mi % crate::plot::PALETTE.len()];
        chart.scatter(&m.name, colour, pts.clone());
        chart.line(
            &format!("{} (moving average, {window})", m.name),
            colour,
            pts.iter().zip(avg).map(|(p, a)| (p.0, a)).collect(),
        );
    }
    chart
}

/// Combine shard directories into `out`: the manifests must agree on the configuration and the
/// plan list, the shards must be slices `K/N` of one split (the same `N`, each `K` once; an
/// unsharded directory merges alone), and no (plan, method) may appear in two of them. `out`
/// may be new, empty or an earlier merge of the same study; a directory holding other results
/// is refused. Everything is checked before anything is written. Writes `manifest.json` (no
/// shard), the combined `runs.jsonl`, `summary.json`, `table.md` and the Figure 5 plot.
/// Returns the summary and the number of (plan, method) runs still missing.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<(Summary, usize)> {
    if dirs.is_empty() {
        bail!("merge: name at least one shard directory");
    }
    let mut first: Option<(PathBuf, Manifest)> = None;
    let mut owner: BTreeMap<(String, String), PathBuf> = BTreeMap::new();
    let mut shards: BTreeMap<usize, PathBuf> = BTreeMap::new();
    let mut all = Vec::new();
    for d in dirs {
        let mpath = d.join("manifest.json");
        if !mpath.exists() {
            bail!(
                "{}: no manifest.json: not an explore output directory",
                d.display()
            );
        }
        let m: Manifest = read_json(&mpath)?;
        if let Some((fd, fm)) = &first {
            if fm.config != m.config {
                bail!(
                    "{} and {}: the shards were made with different configurations",
                    fd.display(),
                    d.display()
                );
            }
            if fm.plans != m.plans {
                bail!(
                    "{} and {}: the shards were made from different plan lists",
                    fd.display(),
                    d.display()
                );
            }
            match (fm.shard, m.shard) {
                (Some(a), Some(b)) if a.n != b.n => bail!(
                    "{} (--shard {a}) and {} (--shard {b}): the shards split the plan list different ways; merge shards of one split K/{}",
                    fd.display(),
                    d.display(),
                    a.n
                ),
                (Some(_), Some(_)) => {}
                _ => bail!(
                    "{} and {}: an unsharded directory holds every plan already: it cannot be merged with others",
                    fd.display(),
                    d.display()
                ),
            }
        } else {
            first = Some((d.clone(), m.clone()));
        }
        if let Some(sh) = m.shard
            && let Some(prev) = shards.insert(sh.k, d.clone())
        {
            bail!(
                "{} and {}: both are shard {sh}: overlapping shards cannot be merged (each shard once)",
                prev.display(),
                d.display()
            );
        }
        let recs: Vec<RunRecord> = read_jsonl(&d.join("runs.jsonl"))?;
        for r in recs {
            if let Some(sh) = m.shard
                && !m
                    .plans
                    .iter()
                    .position(|p| *p == r.plan)
                    .is_some_and(|i| sh.contains(i))
            {
                bail!(
                    "{}: plan {} is not in shard {sh} of the plan list: the directory is damaged",
                    d.display(),
                    r.plan
                );
            }
            if let Some(prev) = owner.insert((r.plan.clone(), r.method.clone()), d.clone()) {
                bail!(
                    "plan {} / method {} is in {} and in {}: overlapping shards cannot be merged",
                    r.plan,
                    r.method,
                    prev.display(),
                    d.display()
                );
            }
            all.push(r);
        }
    }
    let (_, m) = first.expect("at least one dir");
    let cfg = m.config.clone();
    let merged = Manifest {
        shard: None,
        ..m.clone()
    };
    if out.exists() && !out.is_dir() {
        bail!("--out {}: exists and is not a directory", out.display());
    }
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let _lock = lock_dir(out)?;
    check_foreign_results(out, "manifest.json")?;
    let mpath = out.join("manifest.json");
    if mpath.exists() {
        let old: Manifest = read_json(&mpath)?;
        let merged: Manifest = serde_json::from_str(&serde_json::to_string(&merged)?)?;
        if old != merged {
            bail!(
                "{}: holds results of another study (its manifest.json differs from the shards'): use another --out or remove it",
                out.display()
            );
        }
        // Records already there (an unsharded run of the same study, an earlier merge of more
        // shards) are never dropped: the merge would replace runs.jsonl with the shards' records.
        let rpath = out.join("runs.jsonl");
        if rpath.exists() {
            let have: Vec<RunRecord> = read_jsonl(&rpath)?;
            let lost = have
                .iter()
                .filter(|r| !owner.contains_key(&(r.plan.clone(), r.method.clone())))
                .count();
            if lost > 0 {
                bail!(
                    "{}: holds {lost} of its {} records in runs.jsonl that the shards given do not have: merging there would drop them; choose another --out (an empty or new directory)",
                    out.display(),
                    have.len()
                );
            }
        }
    }
    let records = ordered(&cfg, &m.plans, &all);
    let missing = m.plans.len() * cfg.methods.len() - records.len();
    write_json_atomic(&mpath, &merged)?;
    let mut text = String::new();
    for r in &records {
        text.push_str(&serde_json::to_string(r)?);
        text.push('\n');
    }
    write_atomic(&out.join("runs.jsonl"), text.as_bytes())?;
    let summary = summarise(&cfg, &m.plans, &records);
    write_outputs(&cfg, out, &summary, &records)?;
    Ok((summary, missing))
}
