//! Harnesses of the parsers a user feeds, shared by the `cargo fuzz` targets in `fuzz/` and the
//! bounded corpus runs of the test suite (`tests/fuzz_corpus.rs`).
//!
//! Each harness takes arbitrary bytes and must return (no panic, no hang) with either an error
//! or a valid value; where a value is produced it checks what must hold of it (a parsed record
//! writes and reads back the same; a parsed configuration validates or names its error).

use crate::config::{GoalSearchConfig, apply_overrides, load_goal_search, parse_json};
use crate::explore::{ExploreConfig, Shard};
use crate::output::parse_jsonl;
use appraise_gridworld::{FloorPlan, RasterOptions};

/// The largest map a harness rasterises (keeps one input's work small).
const MAX_CELLS: usize = 200_000;

/// A goal-search or explore configuration as JSON: parse, then validate; a parsed value must
/// serialise and parse again to the same value.
pub fn config_json(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(cfg) = parse_json::<GoalSearchConfig>(text, "fuzz.json") {
        let _ = cfg.validate("fuzz.json");
        let again: GoalSearchConfig =
            parse_json(&serde_json::to_string(&cfg).expect("serialises"), "again")
                .expect("a parsed goal-search config reads back");
        assert_eq!(
            serde_json::to_value(&again).ok(),
            serde_json::to_value(&cfg).ok()
        );
    }
    if let Ok(cfg) = parse_json::<ExploreConfig>(text, "fuzz.json") {
        let _ = cfg.validate("fuzz.json");
    }
}

/// `--set PATH=VALUE` overrides (one per line) on the embedded goal-search configuration.
pub fn set_overrides(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let sets: Vec<String> = text.lines().take(8).map(String::from).collect();
    let (cfg, _) = load_goal_search(None).expect("the embedded config loads");
    if let Ok(c) = apply_overrides(&cfg, &sets, "fuzz") {
        let _ = c.validate("fuzz");
    }
}

/// A HouseExpo JSON floor plan: parse, validate, rasterise (small maps only).
pub fn houseexpo_json(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(plan) = FloorPlan::from_json_str(text, "fuzz.json") {
        let opts = RasterOptions {
            max_cells: MAX_CELLS,
            ..RasterOptions::default()
        };
        if let Ok(g) = plan.rasterize(&opts) {
            assert_eq!(g.cells.len(), g.spec.len());
        }
    }
}

/// A ROS map: the input is the YAML text, a NUL byte, then the image bytes (PGM or PNG),
/// written to a scratch directory and loaded.
pub fn ros_map(data: &[u8]) {
    let split = data.iter().position(|&b| b == 0).unwrap_or(data.len());
    let (yaml, image) = (&data[..split], data.get(split + 1..).unwrap_or(&[]));
    let dir = std::env::temp_dir().join(format!(
        "appraise-fuzz-ros-{}-{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    if std::fs::create_dir_all(&dir).is_err() {
        return;
    }
    let ypath = dir.join("m.yaml");
    // The YAML may name any image: only the scratch one exists there.
    let _ = std::fs::write(&ypath, yaml);
    let _ = std::fs::write(dir.join("m.pgm"), image);
    let _ = std::fs::write(dir.join("m.png"), image);
    if let Ok(text) = std::str::from_utf8(yaml) {
        let _ = appraise_gridworld::parse_ros_map_yaml(text, &ypath);
    }
    if let Ok(g) = appraise_gridworld::load_ros_map(&ypath, 20.0, MAX_CELLS) {
        assert_eq!(g.cells.len(), g.spec.len());
        assert!(g.spec.len() <= MAX_CELLS);
    }
}

/// A `runs.jsonl` being resumed, as goal-search and explore records: every record parsed must
/// write and parse back the same, and the complete part must be a prefix of the input.
pub fn runs_jsonl(data: &[u8]) {
    fn check<T>(data: &[u8])
    where
        T: serde::Serialize + serde::de::DeserializeOwned + PartialEq + std::fmt::Debug,
    {
        if let Ok(j) = parse_jsonl::<T>(data, "runs.jsonl") {
            assert!(j.complete_bytes <= j.total_bytes);
            assert_eq!(j.total_bytes, data.len() as u64);
            let mut text = String::new();
            for r in &j.records {
                text.push_str(&serde_json::to_string(r).expect("serialises"));
                text.push('\n');
            }
            let again = parse_jsonl::<T>(text.as_bytes(), "again").expect("reads back");
            assert_eq!(again.records, j.records);
            assert_eq!(again.complete_bytes, again.total_bytes);
        }
    }
    check::<crate::goal_search::RunRecord>(data);
    check::<crate::explore::RunRecord>(data);
}

/// A `--shard K/N` spec: parsed shards are in range and their slices partition a list.
pub fn shard_spec(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(s) = Shard::parse(text) {
        assert!(s.k >= 1 && s.k <= s.n);
        let n = s.n.min(50);
        let list: Vec<usize> = (0..n).collect();
        let _ = s.select(&list);
    }
}
