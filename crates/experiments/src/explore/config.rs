//! The exploration study's configuration: methods, plan sources, validation, loading.

use crate::config::{parse_json, read_config, validate_name};
use anyhow::{Result, anyhow, bail};
use appraise_gridworld::{GeneratorOptions, NearestFrontierConfig};
use appraise_nav::NavSettings;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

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
    /// ([`NearestFrontierExplorer`](appraise_gridworld::NearestFrontierExplorer)) instead of the configured controller: same simulator,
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
pub const EMBEDDED_PAPER: &str = include_str!("../../../../configs/exploration/paper.json");

/// Load an exploration configuration from `path` (or the embedded default) and validate it.
/// Returns the configuration and the directory relative file names resolve against.
pub fn load_explore(path: Option<&Path>) -> Result<(ExploreConfig, PathBuf, String)> {
    let (cfg, base, name): (ExploreConfig, PathBuf, String) = match path {
        Some(p) => (
            read_config(p)?,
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
