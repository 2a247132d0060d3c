//! The plan list of a study and loading (or generating) one plan.

use super::config::{ExploreConfig, MAX_PLANS, PlanSource};
use anyhow::{Context, Result, anyhow, bail};
use appraise_gridworld::{
    FloorPlan, GeneratorOptions, OccupancyGrid, RasterOptions, try_generate_floor_plan,
};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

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
