//! JSON experiment configurations: parsing with errors that name the file, the field and the
//! reason, and resolution of map files.

use anyhow::{Context, Result, anyhow, bail};
use appraise_gridworld::{FloorPlan, OccupancyGrid, RasterOptions, load_floor_plan, load_ros_map};
use appraise_nav::NavSettings;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Where a configuration came from: a file (relative map paths resolve against its directory)
/// or the binary itself (maps resolve against the embedded copies).
#[derive(Clone, Debug)]
pub enum Origin {
    /// A file on disk.
    File(PathBuf),
    /// Embedded in the binary, with the embedded map files by name.
    Embedded {
        /// The config's name for messages.
        name: &'static str,
        /// `(file name, contents)` of the embedded maps.
        maps: &'static [(&'static str, &'static str)],
    },
}

impl Origin {
    /// A printable name.
    pub fn display(&self) -> String {
        match self {
            Origin::File(p) => p.display().to_string(),
            Origin::Embedded { name, .. } => format!("<embedded {name}>"),
        }
    }

    /// Load and rasterise the map `map` (HouseExpo JSON, or ROS map YAML by extension).
    pub fn load_map(&self, map: &str, resolution: f64) -> Result<OccupancyGrid> {
        let opts = RasterOptions {
            resolution,
            ..RasterOptions::default()
        };
        match self {
            Origin::File(p) => {
                let base = p.parent().unwrap_or(Path::new("."));
                let path = base.join(map);
                load_map_file(&path, resolution)
                    .with_context(|| format!("{}: map `{map}`", self.display()))
            }
            Origin::Embedded { maps, .. } => {
                let name = Path::new(map)
                    .file_name()
                    .and_then(|n| n.to_str())
                    .unwrap_or(map);
                let text = maps
                    .iter()
                    .find(|(n, _)| *n == name)
                    .map(|(_, t)| *t)
                    .ok_or_else(|| anyhow!("{}: no embedded map `{map}`", self.display()))?;
                let plan = FloorPlan::from_json_str(text, name)?;
                Ok(plan.rasterize(&opts)?)
            }
        }
    }
}

/// Load a map file: `.yaml`/`.yml` as a ROS map, anything else as HouseExpo JSON.
pub fn load_map_file(path: &Path, resolution: f64) -> Result<OccupancyGrid> {
    let opts = RasterOptions {
        resolution,
        ..RasterOptions::default()
    };
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if matches!(ext, "yaml" | "yml") {
        Ok(load_ros_map(path, resolution, opts.max_cells)?)
    } else {
        Ok(load_floor_plan(path)?.rasterize(&opts)?)
    }
}

/// Parse JSON `text` into `T`; errors name the source, the line/column and serde's reason (which
/// names unknown and missing fields).
pub fn parse_json<T: DeserializeOwned>(text: &str, source: &str) -> Result<T> {
    serde_json::from_str(text).map_err(|e| anyhow!("{source}: {e}"))
}

/// Read and parse a JSON file.
pub fn read_json<T: DeserializeOwned>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the file", path.display()))?;
    parse_json(&text, &path.display().to_string())
}

/// The paper's numbers for one scenario of Table 4.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperDistance {
    /// Mean travelled distance, metres.
    pub mean: f64,
    /// Minimum.
    pub min: f64,
    /// Maximum.
    pub max: f64,
}

/// One goal-seeking scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name (`C_shape`, ...).
    pub name: String,
    /// Map file, relative to the config file (HouseExpo JSON or ROS map YAML).
    pub map: String,
    /// Start position, metres in the floor-plan frame.
    pub start: [f64; 2],
    /// Goal position.
    pub goal: [f64; 2],
    /// Overrides of the robot radius for this scenario.
    #[serde(default)]
    pub robot_radius: Option<f64>,
    /// Override of the lidar range.
    #[serde(default)]
    pub lidar_range: Option<f64>,
    /// Override of `t_max`.
    #[serde(default)]
    pub t_max: Option<usize>,
    /// The paper's AR distances (Table 4), if the scenario is in the paper.
    #[serde(default)]
    pub paper: Option<PaperDistance>,
    /// Distances of the problem-specific methods of Tashtoush et al. (Table 4), same order as
    /// [`GoalSearchConfig::comparison_methods`].
    #[serde(default)]
    pub comparison: Option<Vec<f64>>,
}

/// A goal-seeking experiment (Table 4).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalSearchConfig {
    /// The configuration's name (the default output directory is `results/goal-search/<name>`).
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub about: String,
    /// Runs per scenario.
    pub runs: usize,
    /// Base seed: run `k` of scenario `s` uses a seed derived from it, `s` and `k`.
    pub seed: u64,
    /// Map resolution, cells per metre (25).
    pub meter2pixel: f64,
    /// Everything the robot and its controller need.
    pub settings: NavSettings,
    /// The scenarios.
    pub scenarios: Vec<Scenario>,
    /// Names of the comparison methods whose distances the scenarios list.
    #[serde(default)]
    pub comparison_methods: Vec<String>,
}

impl GoalSearchConfig {
    /// Validate everything; errors name `source` and the field.
    pub fn validate(&self, source: &str) -> Result<()> {
        if self.runs == 0 {
            bail!("{source}: field `runs`: must be at least 1");
        }
        if !(self.meter2pixel.is_finite() && self.meter2pixel > 0.0) {
            bail!("{source}: field `meter2pixel`: must be a finite number > 0");
        }
        self.settings
            .validate()
            .map_err(|e| anyhow!("{source}: field `settings.{}`: {}", e.field, e.reason))?;
        if self.scenarios.is_empty() {
            bail!("{source}: field `scenarios`: at least one scenario is needed");
        }
        for (i, s) in self.scenarios.iter().enumerate() {
            if s.name.is_empty() || self.scenarios[..i].iter().any(|o| o.name == s.name) {
                bail!("{source}: field `scenarios[{i}].name`: must be non-empty and unique");
            }
            if !s.start.iter().chain(&s.goal).all(|v| v.is_finite()) {
                bail!(
                    "{source}: field `scenarios[{i}]` ({}): start and goal must be finite",
                    s.name
                );
            }
            let settings = self.scenario_settings(s);
            settings.validate().map_err(|e| {
                anyhow!(
                    "{source}: field `scenarios[{i}]` ({}): {}: {}",
                    s.name,
                    e.field,
                    e.reason
                )
            })?;
            if let Some(c) = &s.comparison
                && c.len() != self.comparison_methods.len()
            {
                bail!(
                    "{source}: field `scenarios[{i}].comparison`: {} values for {} comparison_methods",
                    c.len(),
                    self.comparison_methods.len()
                );
            }
        }
        Ok(())
    }

    /// The settings of one scenario (overrides applied).
    pub fn scenario_settings(&self, s: &Scenario) -> NavSettings {
        let mut out = self.settings.clone();
        if let Some(r) = s.robot_radius {
            out.robot.radius = r;
        }
        if let Some(r) = s.lidar_range {
            out.lidar.range = r;
        }
        if let Some(t) = s.t_max {
            out.t_max = t;
        }
        out
    }
}

/// The embedded default goal-seeking configuration (`configs/goal_seeking/paper.json`) and its
/// maps.
pub fn embedded_goal_search() -> (&'static str, Origin) {
    const MAPS: &[(&str, &str)] = &[
        (
            "C_shape.json",
            include_str!("../../../configs/goal_seeking/maps/C_shape.json"),
        ),
        (
            "double_U_shape.json",
            include_str!("../../../configs/goal_seeking/maps/double_U_shape.json"),
        ),
        (
            "V_shape.json",
            include_str!("../../../configs/goal_seeking/maps/V_shape.json"),
        ),
        (
            "U_shape.json",
            include_str!("../../../configs/goal_seeking/maps/U_shape.json"),
        ),
    ];
    (
        include_str!("../../../configs/goal_seeking/paper.json"),
        Origin::Embedded {
            name: "configs/goal_seeking/paper.json",
            maps: MAPS,
        },
    )
}

/// Load a goal-search configuration from `path`, or the embedded default.
pub fn load_goal_search(path: Option<&Path>) -> Result<(GoalSearchConfig, Origin)> {
    let (cfg, origin): (GoalSearchConfig, Origin) = match path {
        Some(p) => (read_json(p)?, Origin::File(p.to_path_buf())),
        None => {
            let (text, origin) = embedded_goal_search();
            (parse_json(text, &origin.display())?, origin)
        }
    };
    cfg.validate(&origin.display())?;
    Ok((cfg, origin))
}
