//! JSON experiment configurations: parsing with errors that name the file, the field and the
//! reason, and resolution of map files.

use anyhow::{Context, Result, anyhow, bail};
use appraise_gridworld::{FloorPlan, OccupancyGrid, RasterOptions, load_floor_plan, load_ros_map};
use appraise_nav::NavSettings;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

mod overrides;
pub use overrides::{MAX_EXTENDS_DEPTH, apply_overrides, overridden_name, read_config};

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
    if matches!(ext, "pgm" | "png") {
        bail!(
            "{}: an image is not a map file: give the ROS map's .yaml (which names its image) or a HouseExpo .json",
            path.display()
        );
    }
    if matches!(ext, "yaml" | "yml") {
        Ok(load_ros_map(path, resolution, opts.max_cells)?)
    } else {
        Ok(load_floor_plan(path)?.rasterize(&opts)?)
    }
}

/// Parse JSON `text` into `T`; errors name the source, the field's path
/// (`scenarios[0].start`), the line/column and serde's reason (which names unknown and missing
/// fields). A text whose top level is not a JSON object is refused as such.
pub fn parse_json<T: DeserializeOwned>(text: &str, source: &str) -> Result<T> {
    let first = text.trim_start().chars().next();
    if let Some(c) = first
        && c != '{'
    {
        let what = match c {
            '[' => "an array".to_string(),
            '"' => "a string".to_string(),
            c if c == '-' || c.is_ascii_digit() => "a number".to_string(),
            't' | 'f' => "a boolean".to_string(),
            'n' => "null".to_string(),
            c => format!("`{c}`"),
        };
        bail!("{source}: expected a JSON object `{{ ... }}` at the top level, found {what}");
    }
    let mut de = serde_json::Deserializer::from_str(text);
    let v = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        if path.is_empty() || path == "." {
            anyhow!("{source}: {}", e.inner())
        } else {
            anyhow!("{source}: field `{path}`: {}", e.inner())
        }
    })?;
    // Trailing text after the object.
    de.end().map_err(|e| anyhow!("{source}: {e}"))?;
    Ok(v)
}

/// Read and parse a JSON file (a regular file of at most
/// [`MAX_JSON_BYTES`](crate::output::MAX_JSON_BYTES)).
pub fn read_json<T: DeserializeOwned>(path: &Path) -> Result<T> {
    let text = crate::output::read_text_bounded(path, crate::output::MAX_JSON_BYTES)?;
    parse_json(&text, &path.display().to_string())
}

/// The largest number of runs per scenario (`runs`, `--runs`): 100 000.
pub const MAX_RUNS: usize = 100_000;

/// Parse a `--seed` value: a whole number in `0 ..= 2^64-1` (a negative one is named as such,
/// not taken for a flag).
pub fn parse_seed(s: &str) -> std::result::Result<u64, String> {
    s.trim().parse::<u64>().map_err(|_| {
        format!(
            "`{s}` is not a seed: expected a whole number in 0..={}",
            u64::MAX
        )
    })
}

/// Parse a count flag (`--runs`, `--count`, `--threads`, `--decisions`): a whole number
/// `>= 0` (a negative one is named as such, not taken for a flag; each flag checks its range).
pub fn parse_count(s: &str) -> std::result::Result<usize, String> {
    s.trim().parse::<usize>().map_err(|_| {
        let shown = if s.chars().count() > 40 {
            format!("{}...", s.chars().take(40).collect::<String>())
        } else {
            s.to_string()
        };
        format!("`{shown}` is not a count: expected a whole number >= 0")
    })
}

/// Check a configuration `name`: it becomes one component of the default output path, so it
/// must be a non-empty run of `[A-Za-z0-9._+-]`, not `.` or `..`.
pub fn validate_name(name: &str, source: &str) -> Result<()> {
    validate_file_name(name, source, "name", "the output directory")
}

/// The longest name (configuration, scenario, method): 100 characters.
pub const MAX_NAME_LEN: usize = 100;

/// `name` for a message: as it is up to 60 characters, else its first 60 and the length.
pub fn quote_name(name: &str) -> String {
    if name.chars().count() <= 60 {
        format!("`{name}`")
    } else {
        let head: String = name.chars().take(60).collect();
        format!("`{head}...` ({} characters)", name.chars().count())
    }
}

/// Check a name that becomes a file or directory name (`what` says which): a non-empty run of
/// at most [`MAX_NAME_LEN`] of `[A-Za-z0-9._+-]`, not `.` or `..`. Errors name `source` and
/// `field`.
pub fn validate_file_name(name: &str, source: &str, field: &str, what: &str) -> Result<()> {
    if name.chars().count() > MAX_NAME_LEN {
        bail!(
            "{source}: field `{field}`: {} is too long: at most {MAX_NAME_LEN} characters",
            quote_name(name)
        );
    }
    if name.is_empty()
        || name == "."
        || name == ".."
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "._+-".contains(c))
    {
        bail!(
            "{source}: field `{field}`: {} is not a valid name: it names {what}, so it must be one path component of letters, digits and `._+-` (not `.` or `..`)",
            quote_name(name)
        );
    }
    Ok(())
}

/// A point `[x, y]`: exactly two finite numbers (serde's fixed-size arrays report a third
/// number as "trailing characters").
mod point2 {
    use serde::{Deserialize, Deserializer, Serializer, de::Error};

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
        let v = Vec::<f64>::deserialize(d)?;
        match v[..] {
            [x, y] => Ok([x, y]),
            _ => Err(D::Error::custom(format!(
                "expected a point [x, y] of 2 numbers, got {} numbers",
                v.len()
            ))),
        }
    }

    pub fn serialize<S: Serializer>(p: &[f64; 2], s: S) -> Result<S::Ok, S::Error> {
        serde::Serialize::serialize(p, s)
    }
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
    /// Start position, metres in the floor-plan frame (collision-free for the robot).
    #[serde(with = "point2")]
    pub start: [f64; 2],
    /// Goal position (inside the map, reachable from the start).
    #[serde(with = "point2")]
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
    /// Runs per scenario (1 ..= [`MAX_RUNS`]).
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
    /// Beyond the paper (issue 33): drive with a textbook planner instead of the controller,
    /// the baseline a robotics user compares with ([`crate::freespace`]). Default `None`: the
    /// controller of `settings`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub planner: Option<crate::freespace::PlannerSpec>,
}

impl GoalSearchConfig {
    /// Validate everything; errors name `source` and the field.
    pub fn validate(&self, source: &str) -> Result<()> {
        validate_name(&self.name, source)?;
        if self.runs == 0 || self.runs > MAX_RUNS {
            bail!(
                "{source}: field `runs`: must be in 1..={MAX_RUNS}, got {}",
                self.runs
            );
        }
        if !(self.meter2pixel.is_finite() && self.meter2pixel > 0.0) {
            bail!("{source}: field `meter2pixel`: must be a finite number > 0");
        }
        self.settings
            .validate()
            .map_err(|e| anyhow!("{source}: field `settings.{}`: {}", e.field, e.reason))?;
        if let Some(p) = &self.planner {
            p.validate(&self.settings)
                .map_err(|reason| anyhow!("{source}: field `planner`: {reason}"))?;
        }
        if self.scenarios.is_empty() {
            bail!("{source}: field `scenarios`: at least one scenario is needed");
        }
        for (i, s) in self.scenarios.iter().enumerate() {
            validate_file_name(
                &s.name,
                source,
                &format!("scenarios[{i}].name"),
                "the scenario's picture file (`<name>.png`)",
            )?;
            if self.scenarios[..i].iter().any(|o| o.name == s.name) {
                bail!(
                    "{source}: field `scenarios[{i}].name`: {} appears twice: names must be unique",
                    quote_name(&s.name)
                );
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

/// The rectangle a grid covers, for messages: `x X0 .. X1, y Y0 .. Y1 m`.
pub fn extent_of(spec: &appraise_gridworld::GridSpec) -> String {
    let size = spec.size_m();
    format!(
        "x {:.2} .. {:.2}, y {:.2} .. {:.2} m",
        spec.origin[0],
        spec.origin[0] + size[0],
        spec.origin[1],
        spec.origin[1] + size[1]
    )
}

/// Check scenario `i` against its loaded map `grid`: the start must be collision-free for the
/// robot (a start given in the config is never replaced by a random one), and the goal inside
/// the map and reachable from the start at the robot's radius (some configuration-space cell
/// connected to the start lies within `goal_radius` of it). Errors name `source`, the scenario
/// and the field.
pub fn check_scenario_on_map(
    cfg: &GoalSearchConfig,
    i: usize,
    grid: &OccupancyGrid,
    source: &str,
) -> Result<()> {
    let s = &cfg.scenarios[i];
    let settings = cfg.scenario_settings(s);
    let r = settings.robot.radius;
    let spec = grid.spec;
    let extent = format!("the map `{}` spans {}", s.map, extent_of(&spec));
    let at = |field: &str| {
        format!(
            "{source}: field `scenarios[{i}].{field}` (scenario {})",
            s.name
        )
    };
    if !spec.contains(s.start) {
        bail!(
            "{}: {:?} is outside the map: {extent}",
            at("start"),
            s.start
        );
    }
    if appraise_gridworld::disc_collides(grid, s.start, r) {
        bail!(
            "{}: {:?} is not collision-free for the robot of radius {r} m (it overlaps a wall, unknown space or the map's edge)",
            at("start"),
            s.start
        );
    }
    if !spec.contains(s.goal) {
        bail!("{}: {:?} is outside the map: {extent}", at("goal"), s.goal);
    }
    let cs = appraise_gridworld::ConfigSpace::new(grid, r);
    let reach = cs
        .snap(s.start)
        .map(|c| cs.flood_fill(c))
        .unwrap_or_else(|| vec![false; spec.len()]);
    // Cells whose centre lies within goal_radius of the goal.
    let g = settings.goal_radius;
    let (gx, gy) = spec.cell_of(s.goal);
    let k = ((g * spec.resolution).ceil() as i64).saturating_add(1);
    let (w, h) = (spec.width as i64, spec.height as i64);
    let mut reachable = false;
    'cells: for iy in gy.saturating_sub(k).max(0)..=gy.saturating_add(k).min(h - 1) {
        for ix in gx.saturating_sub(k).max(0)..=gx.saturating_add(k).min(w - 1) {
            if let Some((x, y)) = spec.checked_cell(ix, iy) {
                let c = spec.cell_center(x, y);
                if reach[spec.index(x, y)] && (c[0] - s.goal[0]).hypot(c[1] - s.goal[1]) <= g {
                    reachable = true;
                    break 'cells;
                }
            }
        }
    }
    if !reachable {
        let free = spec
            .checked_cell(gx, gy)
            .is_some_and(|(x, y)| grid.is_free(x, y));
        let why = if free {
            "it lies in a region the robot cannot reach from the start"
        } else {
            "it lies in a wall (or unknown space)"
        };
        bail!(
            "{}: {:?} is not reachable from the start {:?} at robot radius {r} m within goal_radius {g} m: {why}",
            at("goal"),
            s.goal,
            s.start
        );
    }
    Ok(())
}

/// The embedded default goal-seeking configuration (`configs/goal_seeking/paper.json`) and its
/// maps.
pub fn embedded_goal_search() -> (&'static str, Origin) {
    const MAPS: &[(&str, &str)] = &[
        (
            "C_shape.json",
            include_str!("../../../../configs/goal_seeking/maps/C_shape.json"),
        ),
        (
            "double_U_shape.json",
            include_str!("../../../../configs/goal_seeking/maps/double_U_shape.json"),
        ),
        (
            "V_shape.json",
            include_str!("../../../../configs/goal_seeking/maps/V_shape.json"),
        ),
        (
            "U_shape.json",
            include_str!("../../../../configs/goal_seeking/maps/U_shape.json"),
        ),
    ];
    (
        include_str!("../../../../configs/goal_seeking/paper.json"),
        Origin::Embedded {
            name: "configs/goal_seeking/paper.json",
            maps: MAPS,
        },
    )
}

/// Load a goal-search configuration from `path`, or the embedded default.
pub fn load_goal_search(path: Option<&Path>) -> Result<(GoalSearchConfig, Origin)> {
    let (cfg, origin): (GoalSearchConfig, Origin) = match path {
        Some(p) => (read_config(p)?, Origin::File(p.to_path_buf())),
        None => {
            let (text, origin) = embedded_goal_search();
            (parse_json(text, &origin.display())?, origin)
        }
    };
    cfg.validate(&origin.display())?;
    Ok((cfg, origin))
}
