use std::path::PathBuf;

use appraise_gridworld::{FloorPlan, OccupancyGrid, RasterOptions, load_floor_plan};

/// The goal-seeking maps shipped in the repository (`configs/goal_seeking/maps`).
pub fn maps_dir() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../configs/goal_seeking/maps");
    assert!(
        dir.join("scenarios.json").is_file(),
        "goal-seeking maps not found at {} (configs/goal_seeking/maps of the repository)",
        dir.display()
    );
    dir
}

pub fn load_map(name: &str) -> FloorPlan {
    let path = maps_dir().join(name);
    load_floor_plan(&path).unwrap_or_else(|e| panic!("{e}"))
}

pub fn raster(plan: &FloorPlan) -> OccupancyGrid {
    plan.rasterize(&RasterOptions::default())
        .unwrap_or_else(|e| panic!("{e}"))
}

/// A fresh scratch directory under the target dir.
pub fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("gridworld-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

pub struct Scenario {
    pub name: String,
    pub map: String,
    pub start: [f64; 2],
    pub goal: [f64; 2],
    pub robot_radius: f64,
}

pub fn scenarios() -> Vec<Scenario> {
    let text = std::fs::read_to_string(maps_dir().join("scenarios.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let common_r = v["common"]["robot_radius"].as_f64().unwrap();
    let mut out = Vec::new();
    for key in ["scenarios", "extra_scenarios"] {
        for s in v[key].as_array().unwrap() {
            let p = |k: &str| [s[k][0].as_f64().unwrap(), s[k][1].as_f64().unwrap()];
            out.push(Scenario {
                name: s["name"].as_str().unwrap().to_string(),
                map: s["map"].as_str().unwrap().to_string(),
                start: p("start"),
                goal: p("goal"),
                robot_radius: s["robot_radius"].as_f64().unwrap_or(common_r),
            });
        }
    }
    out
}
