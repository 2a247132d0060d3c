//! Helpers shared by the integration tests of this crate.
#![allow(dead_code)] // each test binary uses its own subset

use std::path::{Path, PathBuf};

/// The workspace root, or the tree named by the environment variable `APPRAISE_TREE` when it is
/// set (the configs and maps of another checkout, e.g. a revision before a fix; docs/TESTING.md).
pub fn repo() -> PathBuf {
    match std::env::var_os("APPRAISE_TREE") {
        Some(t) => PathBuf::from(t),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("../.."),
    }
}

/// The `.json` files of `dir`, sorted.
pub fn json_files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    v.sort();
    v
}

/// The binary `name` of this crate: `built` (its `CARGO_BIN_EXE_<name>`), or
/// `$APPRAISE_BIN_DIR/<name>` when that variable is set, to run a test against the binaries of
/// another revision (e.g. one before a fix, to show the test failing there; docs/TESTING.md).
pub fn exe(name: &str, built: &str) -> PathBuf {
    match std::env::var_os("APPRAISE_BIN_DIR") {
        Some(d) => PathBuf::from(d).join(name),
        None => PathBuf::from(built),
    }
}

/// A fresh, empty scratch directory for one test (`prefix` names the test file, `name` the test).
pub fn tmp(prefix: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("appraise-{prefix}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The paper's goal-seeking config cut to its V_shape scenario, `runs` runs of at most `t_max`
/// decisions, changed by `edit`, written to `dir/tiny.json` beside a copy of the V_shape map
/// (scenario maps are read relative to the config).
pub fn tiny_goal_config(
    dir: &Path,
    runs: usize,
    t_max: usize,
    edit: impl Fn(&mut serde_json::Value),
) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("configs/goal_seeking/paper.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["name"] = "tiny".into();
    v["runs"] = runs.into();
    v["settings"]["t_max"] = t_max.into();
    let sc = v["scenarios"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == "V_shape")
        .unwrap()
        .clone();
    v["scenarios"] = serde_json::Value::Array(vec![sc]);
    edit(&mut v);
    let maps = dir.join("maps");
    std::fs::create_dir_all(&maps).unwrap();
    std::fs::copy(
        repo().join("configs/goal_seeking/maps/V_shape.json"),
        maps.join("V_shape.json"),
    )
    .unwrap();
    let path = dir.join("tiny.json");
    std::fs::write(&path, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    path
}
